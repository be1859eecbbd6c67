//! Line charts for the report's web page, drawn as inline SVG from the same data as the
//! figure files, so that a reader can show or hide a controller by clicking its legend entry
//! and read a point's value by hovering it (an SVG `<title>`, which needs no script). Each
//! series differs from its neighbours by colour and also by marker and dash, so the lines stay
//! apart in grey print and for colour-blind readers. Without JavaScript every series is shown.
//!
//! Written by hand, not with plotters: the page needs elements it can address (a group per
//! series, a button per legend entry), which plotters' SVG output does not give.

use super::sweep_plot::LinePoint;
use crate::params::format_number;
use maud::{html, Markup, PreEscaped};

/// One series of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// its name in the legend
    pub label: String,
    /// its points; `None` breaks the line (a value where it has no y)
    pub points: Vec<(f64, Option<f64>)>,
    /// what hovering each point says, one per point
    pub notes: Vec<String>,
    /// drawn dashed (e.g. an integral version beside its law)
    pub dashed: bool,
    /// its colour (`#rrggbb`), where it is not the series' own (e.g. a law and its integral
    /// version share one)
    pub colour: Option<&'static str>,
}

/// How a [`Curve`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    /// a solid line
    Solid,
    /// a dashed line
    Dashed,
}

/// The scale of a chart's x axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum XScale {
    /// evenly spaced values
    Linear,
    /// evenly spaced powers of ten (for a grid that spans decades)
    Logarithmic,
}

/// A curve of [`Chart::of_curves`].
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// its name in the legend
    pub label: String,
    /// its points
    pub points: Vec<(f64, f64)>,
    /// how it is drawn
    pub stroke: Stroke,
}

impl Curve {
    /// The curve `label` through `points`, drawn with `stroke`.
    pub fn new(label: &str, points: Vec<(f64, f64)>, stroke: Stroke) -> Self {
        Curve {
            label: label.to_string(),
            points,
            stroke,
        }
    }
}

/// A chart: series over a linear or logarithmic x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// the figure file it stands for (linked below it)
    pub file: String,
    /// its title
    pub title: String,
    /// the x axis
    pub x_label: String,
    /// the y axis
    pub y_label: String,
    /// a logarithmic x axis
    pub log_x: bool,
    /// a marker (with its hover note) on every point; off for long time histories
    pub markers: bool,
    /// the series
    pub series: Vec<Series>,
}

impl Chart {
    /// The chart of a sweep plot's lines (see [`super::sweep_plot::sweep_lines`]): NAST
    /// against the swept value, drawn where every run settles; a value where not all settle
    /// breaks the line, and hovering it says how many did.
    pub fn of_sweep(
        file: &str,
        title: &str,
        x_label: &str,
        lines: &[(&str, Vec<LinePoint>)],
        scale: XScale,
    ) -> Self {
        let series = lines
            .iter()
            .map(|(id, points)| Series {
                label: id.to_string(),
                points: points.iter().map(|p| (p.value, p.nast)).collect(),
                notes: points
                    .iter()
                    .map(|p| match p.nast {
                        Some(nast) => format!(
                            "{id}: {x_label} = {}, NAST {nast:.2} s",
                            format_number(p.value)
                        ),
                        None => format!(
                            "{id}: {x_label} = {}, {}/{} runs settle (no NAST)",
                            format_number(p.value),
                            p.settled,
                            p.runs
                        ),
                    })
                    .collect(),
                dashed: false,
                colour: None,
            })
            .collect();
        Chart {
            file: file.to_string(),
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: "NAST (s) — drawn where all runs settle".into(),
            log_x: scale == XScale::Logarithmic,
            markers: true,
            series,
        }
    }

    /// A chart of `curves` without markers, each thinned to at most
    /// [`MAX_CURVE_POINTS`] points (evenly, keeping the last).
    pub fn of_curves(
        file: &str,
        title: &str,
        (x_label, y_label): (&str, &str),
        curves: Vec<Curve>,
    ) -> Self {
        let series = curves
            .into_iter()
            .map(|curve| Series {
                label: curve.label,
                points: thinned(&curve.points),
                notes: Vec::new(),
                dashed: curve.stroke == Stroke::Dashed,
                colour: None,
            })
            .collect();
        Chart {
            file: file.to_string(),
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            log_x: false,
            markers: false,
            series,
        }
    }
}

/// The most points a curve of [`Chart::of_curves`] keeps: enough for a smooth line across the
/// chart's width, few enough to keep the page light.
pub const MAX_CURVE_POINTS: usize = 2000;

/// `points` thinned evenly to at most [`MAX_CURVE_POINTS`], the last one kept.
pub fn thinned(points: &[(f64, f64)]) -> Vec<(f64, Option<f64>)> {
    let stride = points.len().div_ceil(MAX_CURVE_POINTS).max(1);
    let mut kept: Vec<(f64, Option<f64>)> = points
        .iter()
        .step_by(stride)
        .map(|&(x, y)| (x, Some(y)))
        .collect();
    if let Some(&(x, y)) = points.last() {
        if points.len() > 1 && !(points.len() - 1).is_multiple_of(stride) {
            kept.push((x, Some(y)));
        }
    }
    kept
}

/// The colours of the series (those of the figure files).
const COLOURS: [&str; 13] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#5a5a5a",
    "#bcbd22", "#17becf", "#000080", "#800000", "#006400",
];
/// Dash patterns, cycled with the markers so neighbours differ in more than colour.
const DASHES: [&str; 3] = ["none", "7 4", "2 3"];

const WIDTH: f64 = 900.0;
const HEIGHT: f64 = 480.0;
const LEFT: f64 = 64.0;
const RIGHT: f64 = 230.0;
const TOP: f64 = 16.0;
const BOTTOM: f64 = 52.0;

/// About five round steps over `lo..hi`.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return vec![lo];
    }
    let raw = span / 5.0;
    let exponent = raw.log10().floor() as i32;
    let magnitude = 10f64.powi(exponent);
    let mantissa = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|m| span / (m * magnitude) <= 6.0)
        .unwrap_or(10.0);
    let step = mantissa * magnitude;
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    // `k · m` is a whole number, and a whole number divided by an exact power of ten rounds
    // once, onto the double nearest the decimal tick (`0.6`, where `3 × 0.2` is
    // `0.6000000000000001`), so each label prints in its shortest form.
    (first..=last)
        .map(|k| {
            let whole = k as f64 * mantissa;
            if exponent >= 0 {
                whole * magnitude
            } else {
                whole / 10f64.powi(-exponent)
            }
        })
        .collect()
}

/// Powers of ten over `lo..hi` (a logarithmic axis), or its ends when there are fewer than two.
fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let powers: Vec<f64> = (lo.log10().ceil() as i32..=hi.log10().floor() as i32)
        .map(|k| 10f64.powi(k))
        .collect();
    if powers.len() >= 2 {
        powers
    } else {
        vec![lo, hi]
    }
}

/// A marker of kind `k` at `(x, y)`: circle, square, triangle, diamond.
fn marker(k: usize, x: f64, y: f64, colour: &str) -> Markup {
    let r = 4.0;
    match k % 4 {
        0 => html! { circle cx=(x) cy=(y) r=(r) fill=(colour) {} },
        1 => html! { rect x=(x - r) y=(y - r) width=(2.0 * r) height=(2.0 * r) fill=(colour) {} },
        2 => html! {
            polygon points=(format!("{},{} {},{} {},{}", x, y - r - 1.0, x - r - 1.0, y + r, x + r + 1.0, y + r)) fill=(colour) {}
        },
        _ => html! {
            polygon points=(format!("{},{} {},{} {},{} {},{}", x, y - r - 1.0, x + r + 1.0, y, x, y + r + 1.0, x - r - 1.0, y)) fill=(colour) {}
        },
    }
}

/// The chart as inline SVG with its legend (`n` numbers it on the page, for unique ids).
pub fn chart(chart: &Chart, n: usize) -> Markup {
    let xs: Vec<f64> = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .filter(|x| x.is_finite() && (!chart.log_x || *x > 0.0))
        .collect();
    let (x_lo, x_hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let (x_lo, x_hi) = match (x_lo.is_finite(), chart.log_x) {
        (false, _) => (0.0, 1.0),
        (true, true) => (x_lo / 1.25, x_hi * 1.25),
        (true, false) => {
            let pad = ((x_hi - x_lo) * 0.03).max(1e-9);
            (x_lo - pad, x_hi + pad)
        }
    };
    // the y axis holds 0 and every value, with a margin
    let (y_min, y_max) = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().filter_map(|p| p.1))
        .filter(|y| y.is_finite())
        .fold((0.0_f64, 0.0_f64), |(a, b), y| (a.min(y), b.max(y)));
    let y_pad = 0.08 * (y_max - y_min).max(1.0);
    let y_lo = if y_min < 0.0 { y_min - y_pad } else { 0.0 };
    let y_hi = y_max + y_pad;
    let (plot_w, plot_h) = (WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM);
    let to_x = |x: f64| {
        let t = if chart.log_x {
            (x.log10() - x_lo.log10()) / (x_hi.log10() - x_lo.log10())
        } else {
            (x - x_lo) / (x_hi - x_lo)
        };
        LEFT + t * plot_w
    };
    let to_y = |y: f64| TOP + plot_h * (1.0 - (y - y_lo) / (y_hi - y_lo));
    let x_ticks = if chart.log_x {
        log_ticks(x_lo, x_hi)
    } else {
        ticks(x_lo, x_hi)
    };
    let y_ticks = ticks(y_lo, y_hi);
    let id = format!("chart-{n}");
    html! {
        svg.chart id=(id) viewBox=(format!("0 0 {WIDTH} {HEIGHT}")) role="img"
            aria-labelledby={ (id) "-title" } xmlns="http://www.w3.org/2000/svg" {
            title id={ (id) "-title" } { (chart.title) }
            rect x=(LEFT) y=(TOP) width=(plot_w) height=(plot_h) fill="white" stroke="#999" {}
            @for t in &x_ticks {
                line x1=(to_x(*t)) x2=(to_x(*t)) y1=(TOP) y2=(TOP + plot_h) stroke="#eee" {}
                text x=(to_x(*t)) y=(TOP + plot_h + 16.0) text-anchor="middle" font-size="11" { (format_number(*t)) }
            }
            @for t in &y_ticks {
                line x1=(LEFT) x2=(LEFT + plot_w) y1=(to_y(*t)) y2=(to_y(*t)) stroke="#eee" {}
                text x=(LEFT - 6.0) y=(to_y(*t) + 4.0) text-anchor="end" font-size="11" { (format_number(*t)) }
            }
            text x=(LEFT + plot_w / 2.0) y=(HEIGHT - 12.0) text-anchor="middle" font-size="13" { (chart.x_label) }
            text x="14" y=(TOP + plot_h / 2.0) text-anchor="middle" font-size="13"
                transform=(format!("rotate(-90 14 {})", TOP + plot_h / 2.0)) { (chart.y_label) }
            @for (k, s) in chart.series.iter().enumerate() {
                @let colour = s.colour.unwrap_or(COLOURS[k % COLOURS.len()]);
                @let dash = if s.dashed { "7 4" } else if s.colour.is_some() { "none" } else { DASHES[k % DASHES.len()] };
                g.series data-series=(k) {
                    @for piece in pieces(&s.points) {
                        polyline fill="none" stroke=(colour) stroke-width="2" stroke-dasharray=(dash)
                            points=(piece.iter().map(|&(x, y)| format!("{:.1},{:.1}", to_x(x), to_y(y))).collect::<Vec<_>>().join(" ")) {}
                    }
                    @if !chart.markers {
                        // a curve has no markers; a few invisible ones carry its values
                        @for &(x, y) in s.points.iter().step_by(s.points.len().div_ceil(HOVER_POINTS).max(1)) {
                            @if let Some(y) = y.filter(|y| x.is_finite() && y.is_finite()) {
                                circle.hover cx=(format!("{:.1}", to_x(x))) cy=(format!("{:.1}", to_y(y))) r="6" fill="transparent" {
                                    title { (s.label) ": " (chart.x_label) " = " (format_number(round4(x))) ", " (chart.y_label) " = " (format_number(round4(y))) }
                                }
                            }
                        }
                    }
                    @for (i, &(x, y)) in s.points.iter().enumerate() {
                        @if chart.markers && x.is_finite() && (!chart.log_x || x > 0.0) {
                            @let note = s.notes.get(i).cloned().unwrap_or_default();
                            @match y {
                                Some(y) => g.point { title { (note) } (marker(k, to_x(x), to_y(y), colour)) },
                                None => g.point {
                                    title { (note) }
                                    text x=(to_x(x)) y=(TOP + plot_h - 4.0) text-anchor="middle" font-size="12" fill=(colour) { "×" }
                                },
                            }
                        }
                    }
                }
            }
            @for (k, s) in chart.series.iter().enumerate() {
                @let colour = s.colour.unwrap_or(COLOURS[k % COLOURS.len()]);
                @let dash = if s.dashed { "7 4" } else if s.colour.is_some() { "none" } else { DASHES[k % DASHES.len()] };
                @let y = TOP + 8.0 + 18.0 * k as f64;
                g.legend-item data-series=(k) role="button" tabindex="0" aria-pressed="true" {
                    title { "show or hide " (s.label) }
                    rect x=(WIDTH - RIGHT + 12.0) y=(y - 9.0) width=(RIGHT - 16.0) height="17" fill="white" {}
                    line x1=(WIDTH - RIGHT + 16.0) x2=(WIDTH - RIGHT + 40.0) y1=(y) y2=(y) stroke=(colour) stroke-width="2" stroke-dasharray=(dash) {}
                    (marker(k, WIDTH - RIGHT + 28.0, y, colour))
                    text x=(WIDTH - RIGHT + 46.0) y=(y + 4.0) font-size="12" { (legend_text(&s.label)) }
                }
            }
        }
    }
}

/// The most characters of a legend entry that fit beside the chart; a longer label is cut
/// with an ellipsis (its entry's title holds it whole).
const MAX_LEGEND_CHARS: usize = 28;

fn legend_text(label: &str) -> String {
    if label.chars().count() <= MAX_LEGEND_CHARS {
        label.to_string()
    } else {
        let cut: String = label.chars().take(MAX_LEGEND_CHARS - 1).collect();
        format!("{cut}…")
    }
}

/// How many points of a curve carry a hover note.
const HOVER_POINTS: usize = 60;

/// `v` to four significant digits, for a hover note.
fn round4(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(3 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

/// The unbroken runs of points with a y value.
fn pieces(points: &[(f64, Option<f64>)]) -> Vec<Vec<(f64, f64)>> {
    let mut pieces = vec![Vec::new()];
    for &(x, y) in points {
        match y {
            Some(y) if x.is_finite() && y.is_finite() => {
                if let Some(piece) = pieces.last_mut() {
                    piece.push((x, y));
                }
            }
            _ => pieces.push(Vec::new()),
        }
    }
    pieces.retain(|p| !p.is_empty());
    pieces
}

/// The legend's script: a click (or Enter, Space) on an entry shows or hides its series.
pub const SCRIPT: PreEscaped<&str> = PreEscaped(
    r#"
document.querySelectorAll("svg.chart").forEach(function (svg) {
  svg.querySelectorAll("g.legend-item").forEach(function (item) {
    function toggle() {
      var on = item.getAttribute("aria-pressed") !== "true";
      item.setAttribute("aria-pressed", on ? "true" : "false");
      item.classList.toggle("off", !on);
      svg.querySelectorAll('g.series[data-series="' + item.getAttribute("data-series") + '"]')
        .forEach(function (g) { g.classList.toggle("off", !on); });
    }
    item.addEventListener("click", toggle);
    item.addEventListener("keydown", function (e) {
      if (e.key === "Enter" || e.key === " ") { e.preventDefault(); toggle(); }
    });
  });
});
"#,
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        assert_eq!(ticks(0.0, 10.0), [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = ticks(0.37, 2.9);
        assert!(
            t.iter().all(|&v| (0.37..=2.9).contains(&v)) && t.len() >= 3,
            "{t:?}"
        );
        assert_eq!(log_ticks(0.5, 200.0), [1.0, 10.0, 100.0]);
        // every label in shortest form, however the step falls
        for (lo, hi) in [
            (0.0, 1.2),
            (-0.37, 0.93),
            (0.0, 0.07),
            (1e-4, 7e-4),
            (0.3, 2.9),
        ] {
            for t in ticks(lo, hi) {
                let label = format_number(t);
                assert!(label.len() <= 7, "{lo}..{hi}: tick {label}");
            }
        }
        assert_eq!(ticks(0.0, 1.2)[3], 0.6);
    }

    #[test]
    fn long_legend_labels_are_cut() {
        assert_eq!(legend_text("pd"), "pd");
        let long = legend_text("min-time + ad hoc integrator (k_I = 0.05)");
        assert_eq!(long.chars().count(), MAX_LEGEND_CHARS);
        assert!(long.ends_with('…'));
    }

    #[test]
    fn a_missing_value_breaks_the_line() {
        let p = pieces(&[
            (0.0, Some(1.0)),
            (1.0, None),
            (2.0, Some(2.0)),
            (3.0, Some(3.0)),
        ]);
        assert_eq!(p, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}
