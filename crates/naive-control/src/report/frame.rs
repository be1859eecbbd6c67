//! The frame the report's plots share: a white SVG canvas in the bundled font, written
//! atomically; an optional title band; charts with a caption, axis descriptions and a light
//! mesh; and the legend box. Each plot module draws only its data inside it.

use super::font::{ensure_registered, FAMILY};
use super::output::write_atomic;
use crate::error::OutputError;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt::Display;
use std::path::Path;

/// A drawing area of an SVG canvas.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A chart of `f64` against `f64` (either axis may be logarithmic).
pub type Chart<'a, 'b, X = RangedCoordf64, Y = RangedCoordf64> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>;

/// A plotting failure on `path`, as a typed error.
pub fn plot_error(path: &Path, e: impl Display) -> OutputError {
    OutputError::Plot {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// [`plot_error`] on `path`, for `map_err`.
pub fn failed<E: Display>(path: &Path) -> impl Fn(E) -> OutputError + '_ {
    move |e| plot_error(path, e)
}

/// Draw an SVG canvas of `size` pixels, white, with `draw`, and write it to `path` atomically.
pub fn write_svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    ensure_registered()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(failed(path))?;
        draw(&root)?;
        root.present().map_err(failed(path))?;
    }
    write_atomic(path, svg.as_bytes())
}

/// [`write_svg`] with a layer of elements written by hand over the drawing: `draw` draws on
/// the canvas and returns the layer's markup, placed last in the document (so on top), for
/// elements plotters cannot address, such as marks with a class and a hover title.
pub fn write_svg_layered(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<String, OutputError>,
) -> Result<(), OutputError> {
    ensure_registered()?;
    let mut svg = String::new();
    let layer = {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(failed(path))?;
        let layer = draw(&root)?;
        root.present().map_err(failed(path))?;
        layer
    };
    let end = svg
        .rfind("</svg>")
        .ok_or_else(|| plot_error(path, "the drawing has no closing </svg>"))?;
    svg.insert_str(end, &layer);
    write_atomic(path, svg.as_bytes())
}

/// `text` with the characters XML gives a meaning to written as entities, for the text of a
/// hand-written element or attribute.
pub fn xml_escaped(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A title band at the top of a canvas.
#[derive(Debug, Clone, Copy)]
pub struct Title<'t> {
    /// the text
    pub text: &'t str,
    /// its size, px
    pub size: u32,
    /// where it starts inside the band, px
    pub at: (i32, i32),
    /// the band's height, px
    pub height: u32,
}

/// Draw `title` in a band at the top of `area`; returns the area below it.
pub fn titled<'a>(path: &Path, area: &Area<'a>, title: Title<'_>) -> Result<Area<'a>, OutputError> {
    let (band, body) = area.split_vertically(title.height);
    band.draw_text(
        title.text,
        &TextStyle::from((FAMILY, title.size)).color(&BLACK),
        title.at,
    )
    .map_err(failed(path))?;
    Ok(body)
}

/// How a chart sits in its area.
#[derive(Debug, Clone, Copy)]
pub struct Layout<'t> {
    /// the caption above the chart and its size, px
    pub caption: Option<(&'t str, u32)>,
    /// the margin around the chart, px
    pub margin: u32,
    /// the height of the x axis labels, px
    pub x_labels: u32,
    /// the width of the y axis labels, px
    pub y_labels: u32,
}

/// A chart on `area` laid out by `layout`, over the ranges `x` and `y`.
pub fn chart<'a, 'b, X: AsRangedCoord, Y: AsRangedCoord>(
    path: &Path,
    area: &'a Area<'b>,
    layout: &Layout<'_>,
    x: X,
    y: Y,
) -> Result<Chart<'a, 'b, X::CoordDescType, Y::CoordDescType>, OutputError> {
    let mut builder = ChartBuilder::on(area);
    if let Some((caption, size)) = layout.caption {
        builder.caption(caption, (FAMILY, size));
    }
    builder
        .margin(layout.margin)
        .x_label_area_size(layout.x_labels)
        .y_label_area_size(layout.y_labels)
        .build_cartesian_2d(x, y)
        .map_err(failed(path))
}

/// Draw the mesh of `chart`, light grid lines, with the axes described as `x_desc` and
/// `y_desc`.
pub fn mesh<X, Y>(
    path: &Path,
    chart: &mut Chart<'_, '_, X, Y>,
    x_desc: &str,
    y_desc: &str,
) -> Result<(), OutputError>
where
    X: Ranged + ValueFormatter<X::ValueType>,
    Y: Ranged + ValueFormatter<Y::ValueType>,
{
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FAMILY, 12))
        .axis_desc_style((FAMILY, 13))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(failed(path))
}

/// The legend box of a chart.
pub struct Legend {
    /// where it sits
    pub position: SeriesLabelPosition,
    /// the size of its text, px
    pub font: u32,
    /// the opacity of its white background
    pub opacity: f64,
}

impl Legend {
    /// The legend of most plots at `position`: 12 px text on a white background of opacity
    /// 0.85.
    pub const fn at(position: SeriesLabelPosition) -> Self {
        Legend {
            position,
            font: 12,
            opacity: 0.85,
        }
    }
}

/// Draw the legend of `chart`'s labelled series as `legend` says.
pub fn legend<'a, 'b: 'a, X, Y>(
    path: &Path,
    chart: &mut Chart<'a, 'b, X, Y>,
    legend: Legend,
) -> Result<(), OutputError>
where
    X: Ranged,
    Y: Ranged,
{
    chart
        .configure_series_labels()
        .label_font((FAMILY, legend.font))
        .background_style(WHITE.mix(legend.opacity))
        .border_style(RGBColor(200, 200, 200))
        .position(legend.position)
        .draw()
        .map_err(failed(path))
}
