//! The settle map: each initial condition of a study drawn where it starts, in the plane of
//! two plant states, coloured by its achieved settling time (viridis, dark is fast, one scale
//! for every panel), with the runs that do not settle and those that diverge marked apart, so
//! that a region of attraction shows at a glance. One panel per controller and sweep point
//! (at most [`MAX_SETTLE_MAP_PANELS`]), drawn from the study's results: nothing more is
//! simulated.
//!
//! The marks are written by hand over plotters' frame, each a `circle` (settled: filled; not
//! settled: a ring) or a `path` (diverged: a cross) with the class `settled`, `not-settled` or
//! `diverged`, a settled mark's AST in `data-ast`, and a hover title naming the point and how
//! its run ended.

use super::font::FAMILY;
use super::frame::{
    chart, failed, mesh, plot_error, titled, write_svg_layered, xml_escaped, Area, Layout, Title,
};
use super::heat_map::{colour_of, draw_scale};
use super::plane::Plane;
use crate::base::InitialPoint;
use crate::error::OutputError;
use crate::experiment::{RunOutcome, StudyResult};
use crate::params::format_number;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// A settle map has at most this many panels: every controller, each at as many sweep points
/// (evenly spaced through the sweep) as fit, and at least one.
pub const MAX_SETTLE_MAP_PANELS: usize = 12;

/// The colour of a run that did not settle (a ring)...
const NOT_SETTLED: RGBColor = RGBColor(90, 90, 90);
/// ...and of one that diverged (a cross).
const DIVERGED: RGBColor = RGBColor(214, 39, 40);

/// How the run from an initial condition ended, as its mark shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkClass {
    /// it settled: a disc coloured by its AST
    Settled,
    /// it neither settled nor diverged: a grey ring
    NotSettled,
    /// it diverged: a red cross
    Diverged,
}

impl MarkClass {
    /// The mark's class attribute in the SVG.
    pub fn class(self) -> &'static str {
        match self {
            MarkClass::Settled => "settled",
            MarkClass::NotSettled => "not-settled",
            MarkClass::Diverged => "diverged",
        }
    }
}

impl From<RunOutcome> for MarkClass {
    fn from(outcome: RunOutcome) -> Self {
        match outcome {
            RunOutcome::Settled => MarkClass::Settled,
            RunOutcome::NotSettled => MarkClass::NotSettled,
            RunOutcome::Diverged => MarkClass::Diverged,
        }
    }
}

/// One initial condition on the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark {
    /// where it starts, in the plane
    pub at: (f64, f64),
    /// how its run ended
    pub class: MarkClass,
    /// its achieved settling time, s (settled runs only)
    pub ast: Option<f64>,
}

/// One panel: a controller at one sweep point.
#[derive(Debug, Clone, PartialEq)]
pub struct SettlePanel {
    /// the controller's id
    pub id: String,
    /// the sweep point, in words (`None` without a sweep)
    pub point: Option<String>,
    /// a mark per initial condition, in the study's order
    pub marks: Vec<Mark>,
}

impl SettlePanel {
    /// The panel's caption: the controller, the sweep point and how many runs settle.
    fn caption(&self) -> String {
        let settled = self
            .marks
            .iter()
            .filter(|m| m.class == MarkClass::Settled)
            .count();
        let point = self
            .point
            .as_ref()
            .map_or(String::new(), |p| format!(" ({p})"));
        format!("{}{point} — {settled}/{} settle", self.id, self.marks.len())
    }
}

/// The sweep points a map shows for `controllers` controllers of a sweep of `points` points:
/// all of them, or as many as [`MAX_SETTLE_MAP_PANELS`] leaves per controller (at least one),
/// evenly spaced.
pub fn shown_points(points: usize, controllers: usize) -> Vec<usize> {
    let per = (MAX_SETTLE_MAP_PANELS / controllers.max(1)).clamp(1, points.max(1));
    if points <= per {
        return (0..points).collect();
    }
    (0..per).map(|k| k * points / per).collect()
}

/// The panels of `result` at the sweep points `shown` (indices into each controller's
/// points), the marks at `initial` projected on `plane`; `point_words(k)` describes point
/// `k`. Refused (as a plotting failure on `path`) where a point's runs are not one per
/// initial condition.
pub fn settle_panels(
    path: &Path,
    result: &StudyResult,
    initial: &[InitialPoint],
    plane: Plane,
    shown: &[usize],
    point_words: impl Fn(usize) -> Option<String>,
) -> Result<Vec<SettlePanel>, OutputError> {
    let mut panels = Vec::new();
    for controller in &result.controllers {
        for &k in shown {
            let point = controller.points.get(k).ok_or_else(|| {
                plot_error(path, format!("{} has no sweep point {k}", controller.id))
            })?;
            if point.runs.len() != initial.len() {
                return Err(plot_error(
                    path,
                    format!(
                        "{} has {} runs at a point, not one per initial condition ({})",
                        controller.id,
                        point.runs.len(),
                        initial.len()
                    ),
                ));
            }
            let marks = point
                .runs
                .iter()
                .zip(initial)
                .map(|(run, start)| Mark {
                    at: plane.of(start.as_slice()),
                    class: run.outcome.into(),
                    ast: run.ast,
                })
                .collect();
            panels.push(SettlePanel {
                id: controller.id.to_string(),
                point: point_words(k),
                marks,
            });
        }
    }
    Ok(panels)
}

/// The range of AST over every settled mark, widened when it is one value.
fn ast_range(panels: &[SettlePanel]) -> Option<(f64, f64)> {
    let (lo, hi) = panels
        .iter()
        .flat_map(|p| p.marks.iter().filter_map(|m| m.ast))
        .filter(|a| a.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return None;
    }
    Some(if hi - lo < 1e-9 {
        ((lo - 0.5).max(0.0), hi + 0.5)
    } else {
        (lo, hi)
    })
}

/// The window of the marks, padded by 5 % (by 1 on an axis where every mark is at one value).
fn window(panels: &[SettlePanel]) -> ((f64, f64), (f64, f64)) {
    let points = || panels.iter().flat_map(|p| p.marks.iter().map(|m| m.at));
    let span = |values: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = values
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if !lo.is_finite() {
            (-1.0, 1.0)
        } else if hi - lo < 1e-12 * lo.abs().max(1.0) {
            (lo - 1.0, hi + 1.0)
        } else {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        }
    };
    (
        span(&mut points().map(|p| p.0)),
        span(&mut points().map(|p| p.1)),
    )
}

/// The radius of a mark, px: about a third of the spacing of `count` marks spread over a
/// square plot `side` pixels wide, from 1.5 to 5.
fn mark_radius(count: usize, side: f64) -> f64 {
    (0.35 * side / (count.max(1) as f64).sqrt()).clamp(1.5, 5.0)
}

/// Draw the settle map of `panels` (marks in the plane whose axes are called `labels`, across
/// then up) to `path`, titled `title`, written atomically.
pub fn draw_settle_map(
    path: &Path,
    title: &str,
    panels: &[SettlePanel],
    labels: &[String; 2],
) -> Result<(), OutputError> {
    if panels.is_empty() {
        return Err(plot_error(path, "a settle map needs a controller"));
    }
    let scale = ast_range(panels);
    let (xr, yr) = window(panels);
    let cols = panels.len().min(3);
    let rows = panels.len().div_ceil(cols);
    let (panel_w, panel_h, key_w, title_h) = (440u32, 400u32, 150u32, 50u32);
    let size = (
        panel_w * cols as u32 + key_w,
        panel_h * rows as u32 + title_h,
    );
    write_svg_layered(path, size, |root| {
        let body = titled(
            path,
            root,
            Title {
                text: title,
                size: 20,
                at: (20, 14),
                height: title_h,
            },
        )?;
        let (grid, key) = body.split_horizontally(panel_w * cols as u32);
        let mut layer = String::new();
        for (panel, area) in panels.iter().zip(grid.split_evenly((rows, cols)).iter()) {
            draw_panel(path, area, panel, (xr, yr), labels, scale, &mut layer)?;
        }
        draw_key(path, &key, scale)?;
        Ok(layer)
    })
}

/// One panel's frame, drawn by plotters, and its marks, appended to `layer` as markup.
fn draw_panel(
    path: &Path,
    area: &Area<'_>,
    panel: &SettlePanel,
    ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)),
    labels: &[String; 2],
    scale: Option<(f64, f64)>,
    layer: &mut String,
) -> Result<(), OutputError> {
    let caption = panel.caption();
    let layout = Layout {
        caption: Some((&caption, 15)),
        margin: 10,
        x_labels: 36,
        y_labels: 48,
    };
    let mut chart = chart(path, area, &layout, x0..x1, y0..y1)?;
    mesh(path, &mut chart, &labels[0], &labels[1])?;
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let side = f64::from((xs.end - xs.start).min(ys.end - ys.start).max(1));
    let r = mark_radius(panel.marks.len(), side);
    let _ = write!(
        layer,
        r#"<g class="settle-map-panel" data-controller="{}">"#,
        xml_escaped(&panel.id)
    );
    for mark in &panel.marks {
        if !(mark.at.0.is_finite() && mark.at.1.is_finite()) {
            continue;
        }
        let (px, py) = chart.backend_coord(&mark.at);
        let (cx, cy) = (f64::from(px), f64::from(py));
        let ended = match (mark.class, mark.ast) {
            (MarkClass::Settled, Some(ast)) => format!("settled at {} s", format_number(ast)),
            (MarkClass::Settled, None) => "settled".to_string(),
            (MarkClass::NotSettled, _) => "not settled".to_string(),
            (MarkClass::Diverged, _) => "diverged".to_string(),
        };
        let note = xml_escaped(&format!(
            "{} = {}, {} = {}: {ended}",
            labels[0],
            format_number(mark.at.0),
            labels[1],
            format_number(mark.at.1)
        ));
        let class = mark.class.class();
        let _ = match (mark.class, mark.ast, scale) {
            (MarkClass::Settled, Some(ast), Some(range)) => {
                let RGBColor(red, green, blue) = colour_of(ast, range);
                write!(
                    layer,
                    r##"<circle class="{class}" cx="{cx}" cy="{cy}" r="{r:.2}" fill="#{red:02X}{green:02X}{blue:02X}" data-ast="{}"><title>{note}</title></circle>"##,
                    format_number(ast)
                )
            }
            (MarkClass::Diverged, _, _) => {
                let d = r * 0.9;
                write!(
                    layer,
                    r##"<path class="{class}" d="M{:.2},{:.2}L{:.2},{:.2}M{:.2},{:.2}L{:.2},{:.2}" stroke="#{:02X}{:02X}{:02X}" stroke-width="1.5" fill="none"><title>{note}</title></path>"##,
                    cx - d,
                    cy - d,
                    cx + d,
                    cy + d,
                    cx - d,
                    cy + d,
                    cx + d,
                    cy - d,
                    DIVERGED.0,
                    DIVERGED.1,
                    DIVERGED.2
                )
            }
            _ => write!(
                layer,
                r##"<circle class="{class}" cx="{cx}" cy="{cy}" r="{:.2}" fill="none" stroke="#{:02X}{:02X}{:02X}" stroke-width="1"><title>{note}</title></circle>"##,
                (r - 0.5).max(1.0),
                NOT_SETTLED.0,
                NOT_SETTLED.1,
                NOT_SETTLED.2
            ),
        };
    }
    layer.push_str("</g>");
    Ok(())
}

/// The key beside the panels: the AST scale, then a ring for a run that does not settle and a
/// cross for one that diverges.
fn draw_key(path: &Path, area: &Area<'_>, scale: Option<(f64, f64)>) -> Result<(), OutputError> {
    let (bar, key) = area.split_vertically(area.dim_in_pixel().1.saturating_sub(90));
    let text = TextStyle::from((FAMILY, 11)).color(&BLACK);
    key.draw(&Circle::new((22, 20), 5, NOT_SETTLED.stroke_width(1)))
        .map_err(failed(path))?;
    key.draw_text("not settled", &text, (34, 14))
        .map_err(failed(path))?;
    for (from, to) in [((17, 45), (27, 55)), ((17, 55), (27, 45))] {
        key.draw(&PathElement::new(vec![from, to], DIVERGED.stroke_width(2)))
            .map_err(failed(path))?;
    }
    key.draw_text("diverged", &text, (34, 44))
        .map_err(failed(path))?;
    match scale {
        Some(scale) => draw_scale(path, &bar, scale, "AST (s)"),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_sweep_shows_evenly_spaced_points_within_the_panel_bound() {
        assert_eq!(shown_points(1, 3), [0]);
        assert_eq!(shown_points(4, 3), [0, 1, 2, 3]);
        assert_eq!(shown_points(10, 2), [0, 1, 3, 5, 6, 8]);
        assert_eq!(shown_points(10, 40), [0]);
        assert!(shown_points(100, 5).len() * 5 <= MAX_SETTLE_MAP_PANELS);
    }

    #[test]
    fn a_window_of_one_value_is_widened() {
        let panel = SettlePanel {
            id: "pd".into(),
            point: None,
            marks: vec![
                Mark {
                    at: (2.0, -1.0),
                    class: MarkClass::Settled,
                    ast: Some(3.0),
                },
                Mark {
                    at: (2.0, 3.0),
                    class: MarkClass::Diverged,
                    ast: None,
                },
            ],
        };
        let ((x0, x1), (y0, y1)) = window(std::slice::from_ref(&panel));
        assert_eq!((x0, x1), (1.0, 3.0));
        assert!(y0 < -1.0 && y1 > 3.0);
        assert_eq!(ast_range(&[panel]), Some((2.5, 3.5)));
        assert_eq!(panel_caption_for_test(), "pd (mass = 2) — 0/0 settle");
    }

    fn panel_caption_for_test() -> String {
        SettlePanel {
            id: "pd".into(),
            point: Some("mass = 2".into()),
            marks: Vec::new(),
        }
        .caption()
    }
}
