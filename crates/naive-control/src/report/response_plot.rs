//! Time responses (Figs. 11–14 and the disturbance responses): one line per controller, its
//! integral version dashed beside it (in the legend too), and the reference in black.

use super::frame::{chart, failed, legend, mesh, write_svg, Layout, Legend};
use crate::error::OutputError;
use plotters::prelude::*;
use serde::Serialize;
use std::path::Path;

/// One line of a response figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseLine {
    /// legend text
    pub label: String,
    /// `(t, y)` samples
    pub points: Vec<(f64, f64)>,
    /// index of the colour (lines of one controller share it)
    pub colour: usize,
    /// drawn dashed (the integral versions)
    pub dashed: bool,
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
];

/// Draw `lines` (and `reference`, if any) against time to `path`, written atomically.
pub fn draw_responses(
    path: &Path,
    title: &str,
    y_label: &str,
    lines: &[ResponseLine],
    reference: Option<&[(f64, f64)]>,
) -> Result<(), OutputError> {
    let all = lines
        .iter()
        .flat_map(|l| l.points.iter())
        .chain(reference.into_iter().flatten());
    let (mut t_hi, mut lo, mut hi) = (1e-9_f64, f64::INFINITY, f64::NEG_INFINITY);
    for &(t, y) in all {
        if y.is_finite() {
            t_hi = t_hi.max(t);
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    // keep runaway responses from flattening the others
    let (lo, hi) = (lo.max(-5.0), hi.min(5.0));
    let pad = ((hi - lo) * 0.06).max(1e-3);
    let layout = Layout {
        caption: Some((title, 18)),
        margin: 14,
        x_labels: 44,
        y_labels: 56,
    };
    write_svg(path, (900, 560), |root| {
        let mut chart = chart(path, root, &layout, 0.0..t_hi, lo - pad..hi + pad)?;
        mesh(path, &mut chart, "t (s)", y_label)?;
        if let Some(reference) = reference {
            chart
                .draw_series(LineSeries::new(
                    reference.iter().copied(),
                    BLACK.stroke_width(1),
                ))
                .map_err(failed(path))?
                .label("reference")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK));
        }
        for line in lines {
            let color = COLOURS[line.colour % COLOURS.len()];
            let clipped = line
                .points
                .iter()
                .map(|&(t, y)| (t, y.clamp(lo - pad, hi + pad)));
            let series = if line.dashed {
                chart
                    .draw_series(DashedLineSeries::new(clipped, 6, 4, color.stroke_width(2)))
                    .map_err(failed(path))?
            } else {
                chart
                    .draw_series(LineSeries::new(clipped, color.stroke_width(2)))
                    .map_err(failed(path))?
            };
            // The legend's swatch is drawn as the line is: two dashes, or one stroke.
            let dashed = line.dashed;
            series.label(line.label.clone()).legend(move |(x, y)| {
                let style = color.stroke_width(2);
                let (first_end, second_start) = if dashed { (7, 11) } else { (18, 18) };
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (first_end, 0)], style)
                    + PathElement::new(vec![(second_start, 0), (18, 0)], style)
            });
        }
        legend(
            path,
            &mut chart,
            Legend::at(SeriesLabelPosition::LowerRight),
        )
    })
}
