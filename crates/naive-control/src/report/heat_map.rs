//! Heat maps of NAST over a two-parameter sweep: one panel per controller, the first swept
//! parameter across, the second up, every panel on one colour scale (viridis: dark is fast, so
//! the panels compare at a glance). A cell where not every run settles has no NAST; it is drawn
//! grey with the count of runs that settled.

use super::font::FAMILY;
use super::frame::{chart, failed, plot_error, titled, write_svg, Area, Layout, Title};
use crate::error::OutputError;
use crate::experiment::{ControllerResult, StudyResult};
use crate::params::format_number;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One axis of a heat map: the swept key and its values, in sweep order.
#[derive(Debug, Clone, Copy)]
pub struct Axis<'a> {
    /// the key, e.g. `mass`
    pub key: &'a str,
    /// its values
    pub values: &'a [f64],
}

/// Cells are labelled with their NAST when a panel has at most this many columns...
const MAX_LABELLED_COLUMNS: usize = 12;
/// ...and rows.
const MAX_LABELLED_ROWS: usize = 16;
/// The colour of a cell where not every run settles.
const UNSETTLED: RGBColor = RGBColor(222, 222, 222);

/// The range of NAST over every settled cell of every controller, widened when it is one value.
fn nast_range(study: &StudyResult) -> Option<(f64, f64)> {
    let (lo, hi) = study
        .controllers
        .iter()
        .flat_map(|c| c.points.iter().filter_map(|p| p.nast))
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

/// Draw the heat maps of `study`, a sweep over `x` × `y` (point `i·len(y) + j` at
/// `(x[i], y[j])`, the first key varying slowest), to `path`.
pub fn draw_nast_heat_map(
    path: &Path,
    title: &str,
    study: &StudyResult,
    x: Axis<'_>,
    y: Axis<'_>,
) -> Result<(), OutputError> {
    let cells = x.values.len() * y.values.len();
    if cells == 0 || study.controllers.is_empty() {
        return Err(plot_error(
            path,
            "a heat map needs a controller and a value of each key",
        ));
    }
    if let Some(c) = study.controllers.iter().find(|c| c.points.len() != cells) {
        return Err(plot_error(
            path,
            format!(
                "{} has {} points, not {} × {}",
                c.id,
                c.points.len(),
                x.values.len(),
                y.values.len()
            ),
        ));
    }
    let scale = nast_range(study);
    let count = study.controllers.len();
    let cols = count.min(3);
    let rows = count.div_ceil(cols);
    let (panel_w, panel_h, bar_w, title_h) = (440u32, 380u32, 120u32, 50u32);
    let size = (
        panel_w * cols as u32 + bar_w,
        panel_h * rows as u32 + title_h,
    );
    write_svg(path, size, |root| {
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
        let (grid, bar) = body.split_horizontally(panel_w * cols as u32);
        for (controller, panel) in study
            .controllers
            .iter()
            .zip(grid.split_evenly((rows, cols)).iter())
        {
            draw_panel(path, panel, controller, x, y, scale)?;
        }
        draw_colour_bar(path, &bar, scale)
    })
}

/// The colour of `nast` on the scale `lo..hi` (viridis: dark is low); the settle map colours
/// its marks by AST on it too.
pub(super) fn colour_of(nast: f64, (lo, hi): (f64, f64)) -> RGBColor {
    ViridisRGB.get_color_normalized(nast as f32, lo as f32, hi as f32)
}

/// The pixel margins of a panel around its grid of cells: left (the second key's values and
/// name), right, top (the controller) and bottom (the first key's values and name).
const MARGINS: (i32, i32, i32, i32) = (70, 14, 34, 48);
/// At most this many values are written along an axis (every k-th beyond it).
const MAX_AXIS_LABELS: usize = 16;

/// One controller's panel: a cell per sweep point, drawn in pixels (not on a chart's axes, so
/// that a key swept over one value still gets its cell).
fn draw_panel(
    path: &Path,
    panel: &Area<'_>,
    controller: &ControllerResult,
    x: Axis<'_>,
    y: Axis<'_>,
    scale: Option<(f64, f64)>,
) -> Result<(), OutputError> {
    let (nx, ny) = (x.values.len(), y.values.len());
    let (width, height) = panel.dim_in_pixel();
    let (left, right, top, bottom) = MARGINS;
    let grid_w = (width as i32 - left - right).max(nx as i32);
    let grid_h = (height as i32 - top - bottom).max(ny as i32);
    let column = |i: usize| left + (grid_w as f64 * i as f64 / nx as f64).round() as i32;
    // the first value of the second key at the bottom
    let row = |j: usize| top + grid_h - (grid_h as f64 * j as f64 / ny as f64).round() as i32;
    let text = |size: u32, h: HPos, v: VPos| {
        TextStyle::from((FAMILY, size))
            .color(&BLACK)
            .pos(Pos::new(h, v))
    };
    panel
        .draw_text(
            &controller.id,
            &text(16, HPos::Center, VPos::Center),
            (left + grid_w / 2, top / 2),
        )
        .map_err(failed(path))?;
    let labelled = nx <= MAX_LABELLED_COLUMNS && ny <= MAX_LABELLED_ROWS;
    for (index, point) in controller.points.iter().enumerate() {
        let (i, j) = (index / ny, index % ny);
        let (fill, label, ink) = match (point.nast, scale) {
            (Some(nast), Some(range)) => {
                // light text on the dark end of the scale, dark on the light end
                let dark = (nast - range.0) / (range.1 - range.0) < 0.6;
                let ink = if dark { WHITE } else { BLACK };
                (colour_of(nast, range), format!("{nast:.1}"), ink)
            }
            _ => (
                UNSETTLED,
                format!("{}/{}", point.settled, point.runs.len()),
                RGBColor(90, 90, 90),
            ),
        };
        let (x0, x1, y0, y1) = (column(i), column(i + 1), row(j + 1), row(j));
        panel
            .draw(&Rectangle::new([(x0, y0), (x1, y1)], fill.filled()))
            .map_err(failed(path))?;
        if labelled {
            panel
                .draw_text(
                    &label,
                    &text(11, HPos::Center, VPos::Center).color(&ink),
                    ((x0 + x1) / 2, (y0 + y1) / 2),
                )
                .map_err(failed(path))?;
        }
    }
    let stride = |n: usize| n.div_ceil(MAX_AXIS_LABELS).max(1);
    for (i, value) in x.values.iter().enumerate().step_by(stride(nx)) {
        panel
            .draw_text(
                &format_number(*value),
                &text(11, HPos::Center, VPos::Top),
                ((column(i) + column(i + 1)) / 2, top + grid_h + 6),
            )
            .map_err(failed(path))?;
    }
    for (j, value) in y.values.iter().enumerate().step_by(stride(ny)) {
        panel
            .draw_text(
                &format_number(*value),
                &text(11, HPos::Right, VPos::Center),
                (left - 6, (row(j) + row(j + 1)) / 2),
            )
            .map_err(failed(path))?;
    }
    panel
        .draw_text(
            x.key,
            &text(13, HPos::Center, VPos::Bottom),
            (left + grid_w / 2, height as i32 - 4),
        )
        .map_err(failed(path))?;
    panel
        .draw_text(
            y.key,
            &text(13, HPos::Center, VPos::Top).transform(FontTransform::Rotate270),
            (4, top + grid_h / 2),
        )
        .map_err(failed(path))?;
    Ok(())
}

/// The colour bar: the NAST scale, and the colour of a cell that does not settle.
fn draw_colour_bar(
    path: &Path,
    area: &Area<'_>,
    scale: Option<(f64, f64)>,
) -> Result<(), OutputError> {
    let (body, key) = area.split_vertically(area.dim_in_pixel().1.saturating_sub(70));
    key.draw(&Rectangle::new([(14, 10), (34, 30)], UNSETTLED.filled()))
        .map_err(failed(path))?;
    key.draw_text(
        "not all settle",
        &TextStyle::from((FAMILY, 11)).color(&BLACK),
        (14, 36),
    )
    .map_err(failed(path))?;
    let Some(scale) = scale else {
        return Ok(());
    };
    draw_scale(path, &body, scale, "NAST (s)")
}

/// A vertical colour scale over `lo..hi` on `area`, with values up its side and `caption`
/// above it.
pub(super) fn draw_scale(
    path: &Path,
    area: &Area<'_>,
    (lo, hi): (f64, f64),
    caption: &str,
) -> Result<(), OutputError> {
    let layout = Layout {
        caption: Some((caption, 13)),
        margin: 14,
        x_labels: 0,
        y_labels: 48,
    };
    let mut bar = chart(path, area, &layout, 0.0..1.0, lo..hi)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .label_style((FAMILY, 11))
        .draw()
        .map_err(failed(path))?;
    const STEPS: usize = 64;
    bar.draw_series((0..STEPS).map(|k| {
        let a = lo + (hi - lo) * k as f64 / STEPS as f64;
        let b = lo + (hi - lo) * (k + 1) as f64 / STEPS as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            colour_of(0.5 * (a + b), (lo, hi)).filled(),
        )
    }))
    .map_err(failed(path))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_runs_dark_to_light() {
        let (lo, hi) = (2.0, 10.0);
        let luminance = |c: RGBColor| 0.3 * c.0 as f64 + 0.59 * c.1 as f64 + 0.11 * c.2 as f64;
        let steps: Vec<f64> = (0..=8)
            .map(|k| luminance(colour_of(lo + (hi - lo) * k as f64 / 8.0, (lo, hi))))
            .collect();
        assert!(steps.windows(2).all(|w| w[0] < w[1]), "{steps:?}");
    }
}
