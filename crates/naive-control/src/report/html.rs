//! The report as one web page, `index.html`: every section's tables (ours next to the paper's,
//! each disagreement marked `≠` and its explanation one click away in a `<details>`), its
//! figures beside them, a navigation bar and the run's provenance. The page is self-contained
//! and works opened straight from disk: the style sheet and the sorting script are inline, the
//! figures are the report's own SVG files linked relatively, and nothing is fetched from
//! anywhere else. Without JavaScript everything is still shown; with it, a click on a column
//! header sorts the table.
//!
//! The tables are each table's [`Table`], the values its Markdown is written from, so the
//! numbers have one source. The page is written with `maud`, whose
//! `html!` templates are checked at compile time and escape every interpolated string.

use super::table::{Cell, Table};
use maud::{html, Markup, PreEscaped, DOCTYPE};

/// A figure of the report: an SVG file of the folder and what it shows.
#[derive(Debug, Clone, PartialEq)]
pub struct HtmlFigure {
    /// the file, relative to the report folder
    pub file: String,
    /// what it shows (its caption and alternative text)
    pub caption: String,
    /// the same figure as an interactive chart, shown instead of the file where there is one
    pub chart: Option<super::chart::Chart>,
}

/// One section of the page.
#[derive(Debug, Clone, PartialEq)]
pub struct HtmlSection {
    /// its anchor
    pub id: String,
    /// its title
    pub title: String,
    /// its summary paragraph
    pub summary: String,
    /// its tables
    pub tables: Vec<Table>,
    /// its figures, shown after its tables
    pub figures: Vec<HtmlFigure>,
    /// the other files it wrote, linked
    pub files: Vec<(String, String)>,
    /// a text shown as written, after everything else (a study file)
    pub verbatim: Option<String>,
}

/// Where the page came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// the library's version
    pub version: &'static str,
    /// the integration step, s
    pub dt: f64,
    /// the horizon, s
    pub horizon: f64,
    /// the command line that made it
    pub command: String,
    /// how long it took, s
    pub seconds: f64,
    /// when it was made, as the front end writes the time (`None`: not shown)
    pub made_at: Option<String>,
}

/// The page's style: readable at 1280 px, wide tables scrolled inside their own box so the
/// page never is wider than the window, and a print layout without the navigation.
const STYLE: &str = r#"
:root { color-scheme: light; --ink: #1d1d1f; --muted: #5b5b66; --rule: #d8d8de; --differs: #fde8e8; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; color: var(--ink); }
nav { position: sticky; top: 0; z-index: 1; background: #f6f6f8; border-bottom: 1px solid var(--rule); padding: 0.3rem 1rem; display: flex; flex-wrap: wrap; gap: 0.2rem 1.2rem; font-size: 0.9rem; }
nav a { color: #0b57d0; text-decoration: none; }
nav a:hover, nav a:focus { text-decoration: underline; }
main { max-width: 1240px; margin: 0 auto; padding: 0 1rem 3rem; }
h1 { font-size: 1.6rem; margin: 1.2rem 0 0.4rem; }
[id] { scroll-margin-top: 5.5rem; }
h2 { font-size: 1.3rem; margin: 2.2rem 0 0.4rem; border-bottom: 1px solid var(--rule); padding-bottom: 0.2rem; }
.provenance { color: var(--muted); font-size: 0.9rem; }
.provenance code { white-space: pre-wrap; word-break: break-all; }
.scroll { overflow-x: auto; max-width: 100%; margin: 0.6rem 0 1rem; }
table { border-collapse: collapse; font-size: 0.85rem; font-variant-numeric: tabular-nums; }
caption { text-align: left; font-weight: 600; padding: 0.3rem 0; }
th, td { border-bottom: 1px solid var(--rule); padding: 0.25rem 0.5rem; vertical-align: top; text-align: left; }
td.num { text-align: right; white-space: nowrap; }
th { background: #f0f0f4; position: relative; }
th.sortable { cursor: pointer; }
th[aria-sort="ascending"]::after { content: " ▲"; }
th[aria-sort="descending"]::after { content: " ▼"; }
td.differs { background: var(--differs); }
.mark { font-weight: 700; color: #a50e0e; }
details summary { cursor: pointer; color: #0b57d0; }
details ul { margin: 0.3rem 0; padding-left: 1.1rem; max-width: 40rem; }
figure { margin: 1rem 0; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--rule); }
figcaption { color: var(--muted); font-size: 0.9rem; }
svg.chart { width: 100%; max-width: 900px; height: auto; border: 1px solid var(--rule); font-family: inherit; }
svg.chart .legend-item { cursor: pointer; }
svg.chart .legend-item.off { opacity: 0.35; }
svg.chart .legend-item:focus { outline: 2px solid #0b57d0; }
svg.chart g.series.off { display: none; }
.files { font-size: 0.9rem; }
pre.verbatim { background: #f6f6f8; border: 1px solid var(--rule); padding: 0.6rem; overflow-x: auto; font-size: 0.85rem; }
@media print {
  nav { display: none; }
  main { max-width: none; }
  .scroll { overflow: visible; }
  h2 { break-before: page; }
  figure { break-inside: avoid; }
}
"#;

/// Sorting by a column header: numbers by their `data-sort`, text by its letters; a second
/// click reverses. Rows keep their order among equal keys (the sort is stable).
const SCRIPT: &str = r#"
document.querySelectorAll("table.sortable").forEach(function (table) {
  var heads = table.tHead.rows[0].cells;
  Array.prototype.forEach.call(heads, function (th, column) {
    th.classList.add("sortable");
    th.tabIndex = 0;
    th.title = "sort by this column";
    function sort() {
      var up = th.getAttribute("aria-sort") !== "ascending";
      var body = table.tBodies[0];
      var rows = Array.prototype.slice.call(body.rows);
      rows.sort(function (a, b) {
        var x = a.cells[column], y = b.cells[column];
        var kx = x.getAttribute("data-sort"), ky = y.getAttribute("data-sort");
        var order = (kx !== null && ky !== null)
          ? (parseFloat(kx) - parseFloat(ky)) || 0
          : x.textContent.localeCompare(y.textContent);
        return up ? order : -order;
      });
      rows.forEach(function (row) { body.appendChild(row); });
      Array.prototype.forEach.call(heads, function (h) { h.removeAttribute("aria-sort"); });
      th.setAttribute("aria-sort", up ? "ascending" : "descending");
    }
    th.addEventListener("click", sort);
    th.addEventListener("keydown", function (e) {
      if (e.key === "Enter" || e.key === " ") { e.preventDefault(); sort(); }
    });
  });
});
"#;

fn cell(cell: &Cell) -> Markup {
    let numeric = cell.sort.is_some();
    let class = match (numeric, cell.differs) {
        (true, true) => Some("num differs"),
        (true, false) => Some("num"),
        (false, true) => Some("differs"),
        (false, false) => None,
    };
    let sort = cell.sort.map(|v| {
        if v.is_finite() {
            format!("{v}")
        } else {
            "Infinity".to_string()
        }
    });
    html! {
        td class=[class] data-sort=[sort] {
            @if cell.code { code { (cell.text) } } @else { (cell.text) }
            @if cell.differs { " " span.mark title="differs from the paper" { "≠" } }
            @if !cell.details.is_empty() {
                details {
                    summary { "why" }
                    ul { @for line in &cell.details { li { (line) } } }
                }
            }
        }
    }
}

/// A paragraph's text as the Markdown files write it, with its code spans (`` `table2.md` ``)
/// set as code: the summaries are written once for `index.md` and shown here too. Only code
/// spans are read (the summaries use no other Markdown); an unpaired backtick stays as text,
/// and every piece is escaped.
pub fn inline(text: &str) -> Markup {
    let pieces: Vec<&str> = text.split('`').collect();
    // an even number of pieces means one backtick has no partner: the last stays text
    let paired = pieces.len() - usize::from(pieces.len().is_multiple_of(2));
    html! {
        @for (k, piece) in pieces.iter().enumerate() {
            @if k % 2 == 1 && k < paired { code { (piece) } }
            @else if k % 2 == 1 { "`" (piece) }
            @else { (piece) }
        }
    }
}

/// The markup of one table.
pub fn table(table: &Table) -> Markup {
    html! {
        div.scroll {
            table.sortable id=(table.id) {
                caption { (table.caption) }
                thead { tr { @for c in &table.columns { th scope="col" { (c.heading) } } } }
                tbody { @for row in &table.rows { tr { @for c in row { (cell(c)) } } } }
            }
        }
    }
}

/// The `<head>` of a page: its title and the inline style sheet.
fn head(title: &str) -> Markup {
    html! {
        head {
            meta charset="utf-8";
            meta name="viewport" content="width=device-width, initial-scale=1";
            title { (title) }
            style { (PreEscaped(STYLE)) }
        }
    }
}

/// The whole page.
pub fn page(title: &str, intro: &str, provenance: &Provenance, sections: &[HtmlSection]) -> String {
    let mut charts = 0;
    let markup = html! {
        (DOCTYPE)
        html lang="en" {
            (head(title))
            body {
                nav aria-label="sections" {
                    a href="#top" { "Top" }
                    @for s in sections { a href={ "#" (s.id) } { (s.title) } }
                }
                main {
                    h1 id="top" { (title) }
                    p { (inline(intro)) }
                    p.provenance {
                        "naive-control " (provenance.version) " · RK4, dt = " (provenance.dt)
                        " s, horizon " (provenance.horizon) " s · made in "
                        (format!("{:.1}", provenance.seconds)) " s by "
                        code { (provenance.command) }
                        @if let Some(at) = &provenance.made_at { " at " (at) }
                    }
                    @for s in sections {
                        section aria-labelledby=(s.id) {
                            h2 id=(s.id) { (s.title) }
                            p { (inline(&s.summary)) }
                            @for t in &s.tables { (table(t)) }
                            @for f in &s.figures {
                                figure {
                                    @match &f.chart {
                                        Some(c) => {
                                            (super::chart::chart(c, { charts += 1; charts }))
                                            figcaption { (c.title) ": " (f.caption) " — click a legend entry to show or hide it, hover a point for its value (the figure file: " a href=(f.file) { (f.file) } ")" }
                                        }
                                        None => {
                                            a href=(f.file) { img src=(f.file) alt=(f.caption) title=(f.caption); }
                                            figcaption { (f.caption) " (" a href=(f.file) { (f.file) } ")" }
                                        }
                                    }
                                }
                            }
                            @if !s.files.is_empty() {
                                ul.files { @for (file, what) in &s.files { li { a href=(file) { (file) } " — " (what) } } }
                            }
                            @if let Some(text) = &s.verbatim { pre.verbatim { (text) } }
                        }
                    }
                }
                script { (PreEscaped(SCRIPT)) (super::chart::SCRIPT) }
            }
        }
    };
    markup.into_string()
}

/// The page of one run (`simulate --html`): what ran and how it ended, then its charts (the
/// position and velocity, the input, the phase portrait), on the report's style.
pub fn run_page(title: &str, facts: &[(&str, String)], charts: &[super::chart::Chart]) -> String {
    html! {
        (DOCTYPE)
        html lang="en" {
            (head(title))
            body {
                main {
                    h1 id="top" { (title) }
                    div.scroll {
                        table id="run" {
                            caption { "The run" }
                            tbody { @for (what, value) in facts { tr { th scope="row" { (what) } td { (value) } } } }
                        }
                    }
                    @for (n, c) in charts.iter().enumerate() {
                        figure {
                            (super::chart::chart(c, n + 1))
                            figcaption { (c.title) " — click a legend entry to show or hide it" }
                        }
                    }
                }
                script { (super::chart::SCRIPT) }
            }
        }
    }
    .into_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::table::Column;

    #[test]
    fn cells_escape_their_text_and_mark_differences() {
        let t = Table::new(
            "t",
            "T — a table",
            vec![Column::right("a<b")],
            vec![vec![Cell::number("1.5", Some(1.5))
                .differing(true)
                .with_details(vec!["because <x>".into()])]],
        );
        let text = table(&t).into_string();
        assert!(text.contains("a&lt;b") && text.contains("because &lt;x&gt;"));
        assert!(
            text.contains(r#"class="num differs" data-sort="1.5""#),
            "{text}"
        );
        assert!(text.contains("≠") && text.contains("<details>"));
        let missing = table(&Table {
            rows: vec![vec![Cell::number("—", None)]],
            ..t
        })
        .into_string();
        assert!(missing.contains(r#"data-sort="Infinity""#));
    }

    #[test]
    fn code_spans_of_a_summary_are_code_and_everything_is_escaped() {
        let text = |t: &str| inline(t).into_string();
        assert_eq!(
            text("see `table2.md` and `x<y`"),
            "see <code>table2.md</code> and <code>x&lt;y</code>"
        );
        assert_eq!(text("a ` lone <b>"), "a ` lone &lt;b&gt;");
        assert_eq!(text("`a` then `b"), "<code>a</code> then `b");
        assert_eq!(text("plain"), "plain");
    }
}
