//! Phase portraits (Figs. 1–3): the 20 nominal trajectories of each controller in the
//! `(q1, q2)` plane, with the circle of initial conditions and the settling circle; a study
//! of one's own draws them in the plane of two plant states it chooses ([`Plane`]).

use super::frame::{chart, failed, legend, mesh, titled, write_svg, Area, Layout, Legend, Title};
use super::plane::{Plane, StateNames};
use crate::base::InitialPoint;
use crate::engine::{AnyController, PhasePathRecorder};
use crate::error::OutputError;
use crate::experiment::{initial_conditions, Condition, Runner};
use crate::sim::{Outcome, SimConfig};
use plotters::prelude::*;
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// Points closer than this to the last kept one (in phase-plane units) are dropped, which keeps
/// the SVG small without visible change at the scale of the plot.
const PATH_RESOLUTION: f64 = 0.01;

/// The plotted window is at most this wide in `q1` (either side of zero)...
const MAX_Q1: f64 = 25.0;
/// ...and this in `q2`; trajectories leaving it are clipped.
const MAX_Q2: f64 = 10.0;

/// What a phase figure's axes say: each axis's state, and how the settling circle's norm is
/// written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PhaseAxes {
    /// the names of the states across and up
    pub labels: [String; 2],
    /// the settled states' norm in the settling circle's legend entry, e.g. `|q|`
    pub norm: &'static str,
}

impl PhaseAxes {
    /// The axes of `plane`, its states called as `names` says.
    pub fn of(plane: Plane, names: StateNames) -> Self {
        PhaseAxes {
            labels: plane.labels(names),
            norm: match names {
                StateNames::Body => "|q|",
                StateNames::Indexed => "|x|",
            },
        }
    }

    /// The paper's axes: `q1 (position)` across, `q2 (velocity)` up.
    pub fn body() -> Self {
        Self::of(Plane::default(), StateNames::Body)
    }
}

/// The trajectories of one controller from the 20 initial conditions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhasePortrait {
    /// the law's id
    pub id: &'static str,
    /// the law's name in the paper (its id for a law not in the paper)
    pub name: &'static str,
    /// one path per initial condition
    pub paths: Vec<Vec<(f64, f64)>>,
    /// how each run ended
    pub outcomes: Vec<Outcome>,
    /// the radius of the settling circle the runs were judged by
    pub settle_radius: f64,
}

/// Simulate and record the portraits of `controllers` on the nominal plant from the paper's
/// 20 initial conditions (in parallel).
pub fn record_portraits(controllers: &[AnyController], config: &SimConfig) -> Vec<PhasePortrait> {
    record_portraits_under(
        &Condition::nominal(),
        controllers,
        config,
        &initial_conditions(),
        Plane::default(),
    )
}

/// Simulate and record the portraits of `controllers` under `condition` from `initial` (in
/// parallel), each path in `plane`; run `i` draws noise stream `i`, as in a study of that one
/// condition.
pub fn record_portraits_under(
    condition: &Condition,
    controllers: &[AnyController],
    config: &SimConfig,
    initial: &[InitialPoint],
    plane: Plane,
) -> Vec<PhasePortrait> {
    if initial.is_empty() {
        return Vec::new();
    }
    let runs: Vec<(Vec<(f64, f64)>, Outcome)> = (0..controllers.len() * initial.len())
        .into_par_iter()
        .map(|i| {
            let mut recorder = PhasePathRecorder::in_plane(PATH_RESOLUTION, plane.indices());
            let run = Runner::condition(condition, &controllers[i / initial.len()], config)
                .stream((i % initial.len()) as u64)
                .record(initial[i % initial.len()], &mut recorder);
            (recorder.finish(), run.outcome)
        })
        .collect();
    controllers
        .iter()
        .zip(runs.chunks(initial.len()))
        .map(|(c, chunk)| PhasePortrait {
            id: c.name(),
            name: c.definition().properties().map_or(c.name(), |p| p.name),
            paths: chunk.iter().map(|(p, _)| p.clone()).collect(),
            outcomes: chunk.iter().map(|(_, o)| *o).collect(),
            settle_radius: config.settle_radius,
        })
        .collect()
}

/// The radius of the circle every path starts on, if they share one.
fn start_circle(portrait: &PhasePortrait) -> Option<f64> {
    let radii: Vec<f64> = portrait
        .paths
        .iter()
        .filter_map(|p| p.first())
        .map(|&(a, b)| a.hypot(b))
        .collect();
    let first = *radii.first()?;
    radii
        .iter()
        .all(|r| (r - first).abs() <= 1e-9 * first.max(1.0))
        .then_some(first)
}

/// Split a path into the pieces that lie inside the window.
fn clipped(path: &[(f64, f64)], x: f64, y: f64) -> Vec<Vec<(f64, f64)>> {
    let mut pieces = vec![Vec::new()];
    for &(a, b) in path {
        if a.abs() <= x && b.abs() <= y {
            if let Some(piece) = pieces.last_mut() {
                piece.push((a, b));
            }
        } else if pieces.last().is_some_and(|p| !p.is_empty()) {
            pieces.push(Vec::new());
        }
    }
    pieces.retain(|p| p.len() > 1);
    pieces
}

/// The points of `piece` whose pixel (`pixels`, one per point) differs from the pixel of the
/// point kept before it, and the last point: the same picture, without the points that fall
/// on their predecessor's pixel.
fn distinct_pixels(piece: &[(f64, f64)], pixels: &[(i32, i32)]) -> Vec<(f64, f64)> {
    let mut kept: Vec<(f64, f64)> = Vec::new();
    let mut last: Option<(i32, i32)> = None;
    for (k, (&point, &pixel)) in piece.iter().zip(pixels).enumerate() {
        if last != Some(pixel) || k + 1 == piece.len() {
            kept.push(point);
            last = Some(pixel);
        }
    }
    kept
}

/// Draw one figure (a grid of panels, one per portrait) as an SVG, written atomically, its
/// axes named by `axes`.
pub fn draw_phase_figure(
    path: &Path,
    title: &str,
    portraits: &[&PhasePortrait],
    axes: &PhaseAxes,
) -> Result<(), OutputError> {
    let (q1_max, q2_max) = portraits
        .iter()
        .flat_map(|p| p.paths.iter().flatten())
        .fold((5.5_f64, 5.5_f64), |(x, y), &(a, b)| {
            (x.max(a.abs()), y.max(b.abs()))
        });
    let (xr, yr) = ((q1_max * 1.05).min(MAX_Q1), (q2_max * 1.05).min(MAX_Q2));
    let cols = if portraits.len() <= 4 { 2 } else { 3 };
    let rows = portraits.len().div_ceil(cols).max(1);
    let (panel_w, panel_h) = (560u32, 420u32);
    let size = (panel_w * cols as u32, panel_h * rows as u32 + 50);
    write_svg(path, size, |root| {
        let title = Title {
            text: title,
            size: 22,
            at: (20, 14),
            height: 50,
        };
        let body = titled(path, root, title)?;
        let panels = body.split_evenly((rows, cols));
        for (portrait, panel) in portraits.iter().zip(panels.iter()) {
            draw_panel(path, panel, portrait, (xr, yr), axes)?;
        }
        Ok(())
    })
}

/// The caption of a portrait's panel: the controller and its NAST, or how many runs settle.
fn panel_caption(portrait: &PhasePortrait) -> String {
    let settled = portrait
        .outcomes
        .iter()
        .filter(|o| matches!(o, Outcome::Settled { .. }))
        .count();
    let nast = portrait
        .outcomes
        .iter()
        .map(|o| o.ast())
        .collect::<Option<Vec<f64>>>()
        .and_then(|a| a.into_iter().reduce(f64::max));
    match nast {
        Some(nast) => format!("{} ({}) — NAST {nast:.2} s", portrait.name, portrait.id),
        None => format!(
            "{} ({}) — {settled}/{} settle",
            portrait.name,
            portrait.id,
            portrait.outcomes.len()
        ),
    }
}

/// Draw one portrait into `panel`, over `−xr..xr × −yr..yr`.
fn draw_panel(
    path: &Path,
    panel: &Area<'_>,
    portrait: &PhasePortrait,
    (xr, yr): (f64, f64),
    axes: &PhaseAxes,
) -> Result<(), OutputError> {
    let caption = panel_caption(portrait);
    let layout = Layout {
        caption: Some((&caption, 16)),
        margin: 10,
        x_labels: 36,
        y_labels: 44,
    };
    let mut chart = chart(path, panel, &layout, -xr..xr, -yr..yr)?;
    mesh(path, &mut chart, &axes.labels[0], &axes.labels[1])?;
    let circle = |r: f64| {
        (0..=180).map(move |k| {
            let a = k as f64 / 180.0 * std::f64::consts::TAU;
            (r * a.cos(), r * a.sin())
        })
    };
    if let Some(radius) = start_circle(portrait) {
        chart
            .draw_series(LineSeries::new(circle(radius), RGBColor(170, 170, 170)))
            .map_err(failed(path))?;
    }
    for (k, trajectory) in portrait.paths.iter().enumerate() {
        let color = HSLColor(k as f64 / portrait.paths.len() as f64, 0.75, 0.42);
        for piece in clipped(trajectory, xr, yr) {
            // The figure's pixels are whole numbers: a point on the pixel of the one before
            // draws nothing, and a long settling path has thousands of them.
            let pixels: Vec<(i32, i32)> = piece.iter().map(|p| chart.backend_coord(p)).collect();
            let shown = distinct_pixels(&piece, &pixels);
            chart
                .draw_series(LineSeries::new(shown, color.stroke_width(1)))
                .map_err(failed(path))?;
        }
        if let Some(&start) = trajectory.first() {
            chart
                .draw_series(std::iter::once(Circle::new(start, 3, color.filled())))
                .map_err(failed(path))?;
        }
    }
    chart
        .draw_series(LineSeries::new(
            circle(portrait.settle_radius),
            RED.stroke_width(2),
        ))
        .map_err(failed(path))?
        .label(format!(
            "settling circle {} = {}",
            axes.norm,
            crate::params::format_number(portrait.settle_radius)
        ))
        .legend(|(x, y)| Circle::new((x + 8, y), 3, RED.stroke_width(2)));
    let box_style = Legend {
        font: 11,
        opacity: 0.8,
        ..Legend::at(SeriesLabelPosition::LowerRight)
    };
    legend(path, &mut chart, box_style)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_on_the_pixel_before_them_are_left_out_but_the_last() {
        let piece = [(0.0, 0.0), (0.1, 0.0), (0.2, 0.0), (1.0, 0.0), (1.1, 0.0)];
        let pixels = [(0, 0), (0, 0), (0, 0), (1, 0), (1, 0)];
        assert_eq!(
            distinct_pixels(&piece, &pixels),
            [(0.0, 0.0), (1.0, 0.0), (1.1, 0.0)]
        );
        // a return to an earlier pixel is drawn
        let pixels = [(0, 0), (1, 0), (0, 0), (0, 0), (2, 0)];
        assert_eq!(distinct_pixels(&piece, &pixels).len(), 4);
    }

    #[test]
    fn clipping_drops_points_outside_and_splits_the_path() {
        let path = [(0.0, 0.0), (1.0, 0.0), (30.0, 0.0), (2.0, 0.0), (3.0, 0.0)];
        let pieces = clipped(&path, 25.0, 10.0);
        assert_eq!(
            pieces,
            vec![vec![(0.0, 0.0), (1.0, 0.0)], vec![(2.0, 0.0), (3.0, 0.0)]]
        );
    }
}
