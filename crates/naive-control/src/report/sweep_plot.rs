//! Degradation plots (Figs. 4–8 and the input-nonlinearity tests): NAST against the swept
//! parameter, one line per controller. As in the paper, a controller's line is drawn only where
//! it settles from every initial condition, so a line ends (or has a gap) where it stops
//! settling.

use super::chart::XScale;
use super::frame::{chart, failed, legend, mesh, plot_error, write_svg, Chart, Layout, Legend};
use crate::error::OutputError;
use crate::experiment::{PointResult, StudyResult};
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::prelude::*;
use std::path::Path;

/// Thirteen colours far apart from one another (one per controller, in the order of Table 1).
const PALETTE: [RGBColor; 13] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(90, 90, 90),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 128),
    RGBColor(128, 0, 0),
    RGBColor(0, 100, 0),
];

/// A distinct colour per controller.
pub fn colour(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// One point of a controller's line: the swept value, the NAST where every run settles, and
/// how many of how many runs settled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinePoint {
    /// the swept value
    pub value: f64,
    /// NAST, s (`None` unless every run settles)
    pub nast: Option<f64>,
    /// runs that settled
    pub settled: usize,
    /// runs
    pub runs: usize,
}

/// Each controller's points of `study` (only those of `family`, if given), sorted by value:
/// what a sweep plot draws, for the SVG file and the web page alike.
pub fn sweep_lines<'a>(
    study: &'a StudyResult,
    family: Option<(&str, f64)>,
) -> Vec<(&'a str, Vec<LinePoint>)> {
    let in_family = |p: &PointResult| match (family, &p.family) {
        (None, _) => true,
        (Some((k, v)), Some(f)) => f.get(k) == Some(&v),
        (Some(_), None) => false,
    };
    study
        .controllers
        .iter()
        .map(|c| {
            let mut points: Vec<LinePoint> = c
                .points
                .iter()
                .filter(|p| in_family(p))
                .filter_map(|p| {
                    Some(LinePoint {
                        value: p.value?,
                        nast: p.nast,
                        settled: p.settled,
                        runs: p.runs.len(),
                    })
                })
                .collect();
            points.sort_by(|a, b| a.value.total_cmp(&b.value));
            (&*c.id, points)
        })
        .collect()
}

/// Draw `study` (only its points of `family`, if given) to `path`.
pub fn draw_sweep(
    path: &Path,
    title: &str,
    x_label: &str,
    study: &StudyResult,
    family: Option<(&str, f64)>,
    scale: XScale,
) -> Result<(), OutputError> {
    let log_x = scale == XScale::Logarithmic;
    let lines = sweep_lines(study, family);
    let xs: Vec<f64> = lines
        .iter()
        .flat_map(|(_, points)| points.iter().map(|p| p.value))
        .collect();
    let (x_lo, x_hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if !x_lo.is_finite() {
        return Err(plot_error(path, "no grid values to plot"));
    }
    let y_hi = lines
        .iter()
        .flat_map(|(_, points)| points.iter().filter_map(|p| p.nast))
        .fold(10.0_f64, f64::max)
        * 1.08;
    let pad = if log_x {
        0.0
    } else {
        (x_hi - x_lo).max(1e-9) * 0.03
    };
    let layout = Layout {
        caption: Some((title, 18)),
        margin: 14,
        x_labels: 44,
        y_labels: 56,
    };
    let lines = Lines {
        path,
        x_label,
        lines: &lines,
    };
    write_svg(path, (900, 600), |root| {
        if log_x {
            let x = (x_lo * 0.8..x_hi * 1.25).log_scale();
            lines.draw(&mut chart(path, root, &layout, x, 0.0..y_hi)?)
        } else {
            lines.draw(&mut chart(
                path,
                root,
                &layout,
                x_lo - pad..x_hi + pad,
                0.0..y_hi,
            )?)
        }
    })
}

/// The lines of a sweep plot: one per controller, through the points of the family drawn.
struct Lines<'a> {
    path: &'a Path,
    x_label: &'a str,
    lines: &'a [(&'a str, Vec<LinePoint>)],
}

impl Lines<'_> {
    /// Draw the mesh, every controller's line and the legend on `chart`.
    fn draw<'a, 'b: 'a, X>(&self, chart: &mut Chart<'a, 'b, X>) -> Result<(), OutputError>
    where
        X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let path = self.path;
        mesh(
            path,
            chart,
            self.x_label,
            "NAST (s) — drawn where all 20 runs settle",
        )?;
        for (k, (id, points)) in self.lines.iter().enumerate() {
            let id = *id;
            let color = colour(k);
            let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for p in points {
                match p.nast {
                    None => pieces.push(Vec::new()),
                    Some(y) => {
                        if let Some(piece) = pieces.last_mut() {
                            piece.push((p.value, y));
                        }
                    }
                }
            }
            let mut labelled = false;
            let pieces: Vec<Vec<(f64, f64)>> =
                pieces.into_iter().filter(|p| !p.is_empty()).collect();
            if pieces.is_empty() {
                // No grid value where every run settles: say so in the legend rather than
                // leave the controller out silently.
                chart
                    .draw_series(LineSeries::new(Vec::<(f64, f64)>::new(), color))
                    .map_err(failed(path))?
                    .label(format!("{id} — never all 20 settle"))
                    .legend(move |(x, y)| Cross::new((x + 9, y), 4, color.stroke_width(2)));
            }
            for piece in pieces {
                chart
                    .draw_series(piece.iter().map(|&p| Circle::new(p, 3, color.filled())))
                    .map_err(failed(path))?;
                let series = chart
                    .draw_series(LineSeries::new(piece, color.stroke_width(2)))
                    .map_err(failed(path))?;
                if !labelled {
                    series.label(id).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
                    labelled = true;
                }
            }
        }
        legend(path, chart, Legend::at(SeriesLabelPosition::UpperLeft))
    }
}
