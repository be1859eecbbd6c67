//! One run's time histories as an SVG: position and velocity, and the command next to the
//! applied (saturated) input.

use super::font::{ensure_registered, plot_error, FAMILY};
use crate::error::OutputError;
use crate::sim::Trajectory;
use plotters::prelude::*;
use std::path::Path;

/// A labelled, coloured line.
type Series = (&'static str, RGBColor, Vec<(f64, f64)>);

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-3);
    (lo - pad, hi + pad)
}

/// Draw `trajectory` (titled `title`) to `path`, written atomically.
pub fn draw_trajectory(
    path: &Path,
    title: &str,
    trajectory: &Trajectory,
) -> Result<(), OutputError> {
    ensure_registered()?;
    let t_end = trajectory.t.last().copied().unwrap_or(1.0).max(1e-9);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
        let (header, body) = root.split_vertically(40);
        header
            .draw_text(
                title,
                &TextStyle::from((FAMILY, 18)).color(&BLACK),
                (16, 10),
            )
            .map_err(|e| plot_error(path, e))?;
        let (top, bottom) = body.split_vertically(330);
        let state_range = range(trajectory.body.iter().flat_map(|b| [b[0], b[1]]));
        let input_range = range(
            trajectory
                .command
                .iter()
                .chain(trajectory.applied.iter())
                .copied()
                .map(|u| u.clamp(-10.0, 10.0)),
        );
        let panels: [(&DrawingArea<_, _>, &str, (f64, f64)); 2] = [
            (&top, "state", state_range),
            (&bottom, "input", input_range),
        ];
        for (k, (area, y_desc, (lo, hi))) in panels.into_iter().enumerate() {
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(52)
                .build_cartesian_2d(0.0..t_end, lo..hi)
                .map_err(|e| plot_error(path, e))?;
            chart
                .configure_mesh()
                .x_desc("t (s)")
                .y_desc(y_desc)
                .label_style((FAMILY, 12))
                .axis_desc_style((FAMILY, 13))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(|e| plot_error(path, e))?;
            let series: [Series; 2] = if k == 0 {
                [
                    (
                        "q1 (position)",
                        BLUE,
                        trajectory
                            .t
                            .iter()
                            .zip(&trajectory.body)
                            .map(|(&t, b)| (t, b[0]))
                            .collect(),
                    ),
                    (
                        "q2 (velocity)",
                        RGBColor(220, 110, 0),
                        trajectory
                            .t
                            .iter()
                            .zip(&trajectory.body)
                            .map(|(&t, b)| (t, b[1]))
                            .collect(),
                    ),
                ]
            } else {
                [
                    (
                        "u (command, clipped to ±10)",
                        RGBColor(150, 150, 150),
                        trajectory
                            .t
                            .iter()
                            .zip(&trajectory.command)
                            .map(|(&t, &u)| (t, u.clamp(-10.0, 10.0)))
                            .collect(),
                    ),
                    (
                        "sat(u) (applied)",
                        RGBColor(200, 0, 0),
                        trajectory
                            .t
                            .iter()
                            .zip(&trajectory.applied)
                            .map(|(&t, &u)| (t, u))
                            .collect(),
                    ),
                ]
            };
            for (label, color, points) in series {
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(1)))
                    .map_err(|e| plot_error(path, e))?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
            }
            chart
                .configure_series_labels()
                .label_font((FAMILY, 12))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(200, 200, 200))
                .draw()
                .map_err(|e| plot_error(path, e))?;
        }
        root.present().map_err(|e| plot_error(path, e))?;
    }
    super::output::write_atomic(path, svg.as_bytes())
}
