//! One run's time histories as an SVG: position and velocity, and the command next to the
//! applied (saturated) input.

use super::frame::{chart, failed, legend, mesh, titled, write_svg, Layout, Legend, Title};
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

/// The web page's charts of `trajectory` (`simulate --html`): the state against time, the
/// input against time (the command clipped to ±10 as in the figure file), and the phase
/// portrait.
pub fn trajectory_charts(trajectory: &Trajectory) -> Vec<super::chart::Chart> {
    use super::chart::{Chart, Curve, Stroke};
    let over_time = |values: &mut dyn Iterator<Item = f64>| -> Vec<(f64, f64)> {
        trajectory.t.iter().copied().zip(values).collect()
    };
    vec![
        Chart::of_curves(
            "",
            "The state: position q1 and velocity q2",
            ("t (s)", "state"),
            vec![
                Curve::new(
                    "q1",
                    over_time(&mut trajectory.body.iter().map(|b| b[0])),
                    Stroke::Solid,
                ),
                Curve::new(
                    "q2",
                    over_time(&mut trajectory.body.iter().map(|b| b[1])),
                    Stroke::Solid,
                ),
            ],
        ),
        Chart::of_curves(
            "",
            "The input: the command u (clipped to ±10) and the applied sat(u)",
            ("t (s)", "input"),
            vec![
                Curve::new(
                    "u",
                    over_time(&mut trajectory.command.iter().map(|u| u.clamp(-10.0, 10.0))),
                    Stroke::Dashed,
                ),
                Curve::new(
                    "sat(u)",
                    over_time(&mut trajectory.applied.iter().copied()),
                    Stroke::Solid,
                ),
            ],
        ),
        Chart::of_curves(
            "",
            "The phase portrait (q1, q2)",
            ("q1 (position)", "q2 (velocity)"),
            vec![Curve::new(
                "trajectory",
                trajectory.body.iter().map(|b| (b[0], b[1])).collect(),
                Stroke::Solid,
            )],
        ),
    ]
}

/// Draw `trajectory` (titled `title`) to `path`, written atomically.
pub fn draw_trajectory(
    path: &Path,
    title: &str,
    trajectory: &Trajectory,
) -> Result<(), OutputError> {
    let t_end = trajectory.t.last().copied().unwrap_or(1.0).max(1e-9);
    let state_range = range(trajectory.body.iter().flat_map(|b| [b[0], b[1]]));
    let input_range = range(
        trajectory
            .command
            .iter()
            .chain(trajectory.applied.iter())
            .copied()
            .map(|u| u.clamp(-10.0, 10.0)),
    );
    let layout = Layout {
        caption: None,
        margin: 12,
        x_labels: 36,
        y_labels: 52,
    };
    write_svg(path, (900, 700), |root| {
        let title = Title {
            text: title,
            size: 18,
            at: (16, 10),
            height: 40,
        };
        let (top, bottom) = titled(path, root, title)?.split_vertically(330);
        let panels = [
            (&top, "state", state_range, state_series(trajectory)),
            (&bottom, "input", input_range, input_series(trajectory)),
        ];
        for (area, y_desc, (lo, hi), series) in panels {
            let mut chart = chart(path, area, &layout, 0.0..t_end, lo..hi)?;
            mesh(path, &mut chart, "t (s)", y_desc)?;
            for (label, color, points) in series {
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(1)))
                    .map_err(failed(path))?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color));
            }
            legend(
                path,
                &mut chart,
                Legend::at(SeriesLabelPosition::MiddleRight),
            )?;
        }
        Ok(())
    })
}

/// Position and velocity against time.
fn state_series(trajectory: &Trajectory) -> [Series; 2] {
    let body = |k: usize| -> Vec<(f64, f64)> {
        trajectory
            .t
            .iter()
            .zip(&trajectory.body)
            .map(|(&t, b)| (t, b[k]))
            .collect()
    };
    [
        ("q1 (position)", BLUE, body(0)),
        ("q2 (velocity)", RGBColor(220, 110, 0), body(1)),
    ]
}

/// The command (clipped to ±10) and the applied input against time.
fn input_series(trajectory: &Trajectory) -> [Series; 2] {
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
}
