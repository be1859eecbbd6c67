//! The report's web page in a real browser: `reproduce` (and `report` of four study files,
//! one of them on a plant of its own) writes a quick report, headless Chromium opens its
//! `index.html` from disk at 1280 × 800, and the test fails on any console
//! error or failed resource, a figure of zero size, an anchor or a file link that does not
//! resolve, a missing table, a page wider than the window, or a column that does not sort.
//! Screenshots of the top of the page, of each table and of the first interactive chart are
//! saved under `target/tmp/report-screenshots/`. A page broken on purpose shows that such
//! problems are seen.
//!
//! The browser is `$NAIVE_CONTROL_CHROMIUM`, or `chromium` (or `chromium-browser`,
//! `google-chrome`) on the PATH; when none is found, `scripts/install-chromium.sh` installs the
//! Debian package and the search is made again. No browser is a failure, never a skip.

mod cdp;

use cdp::Page;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

const BROWSERS: &[&str] = &["chromium", "chromium-browser", "google-chrome"];

fn on_path(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|dir| dir.join(name))
            .find(|candidate| candidate.is_file())
    })
}

fn find_browser() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("NAIVE_CONTROL_CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    BROWSERS.iter().find_map(|name| on_path(name))
}

/// The browser, installed by the project's script if it is missing. The tests of this file
/// run side by side: the first to get here installs it, the others wait for that install
/// rather than start one of their own.
fn browser_path() -> PathBuf {
    static BROWSER: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let found = BROWSER.get_or_init(|| {
        if let Some(path) = find_browser() {
            return Ok(path);
        }
        let script =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/install-chromium.sh");
        let status = Command::new("bash").arg(&script).status();
        find_browser().ok_or_else(|| {
            format!(
                "no Chromium for the browser test: {} ran with {status:?}; install it \
                 (apt-get install chromium) or set NAIVE_CONTROL_CHROMIUM",
                script.display()
            )
        })
    });
    match found {
        Ok(path) => path.clone(),
        Err(why) => panic!("{why}"),
    }
}

/// A quick report (seconds, not minutes): the same sections and files as the full one.
fn quick_report(dir: &Path) -> PathBuf {
    let out = dir.join("report");
    let out_arg = out.to_str().expect("a UTF-8 path");
    succeed(&[
        "reproduce",
        "--out",
        out_arg,
        "--dt",
        "0.01",
        "--horizon",
        "60",
        "--tune-budget",
        "30",
        "--margin-tol",
        "0.1",
    ]);
    out
}

/// Run the binary with `args`; it must succeed.
fn succeed(args: &[&str]) {
    let output = Command::new(env!("CARGO_BIN_EXE_naive-control"))
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// What the page holds, measured in the page once every image has loaded.
const INSPECT: &str = r##"
Promise.all(Array.from(document.images).map(function (i) {
  return i.complete ? null : new Promise(function (done) { i.onload = i.onerror = done; });
})).then(function () {
  var box = function (e) { var r = e.getBoundingClientRect(); return [r.width, r.height]; };
  return JSON.stringify({
    width: document.documentElement.scrollWidth,
    window: window.innerWidth,
    tables: Array.from(document.querySelectorAll("table")).map(function (t) {
      return { id: t.id, rows: t.tBodies[0].rows.length, box: box(t) };
    }),
    images: Array.from(document.images).map(function (i) {
      return { src: i.getAttribute("src"), loaded: i.complete && i.naturalWidth > 0,
               alt: i.alt, box: box(i) };
    }),
    charts: Array.from(document.querySelectorAll("svg.chart")).map(function (c) {
      return { id: c.id, box: box(c), series: c.querySelectorAll("g.series").length,
               legend: c.querySelectorAll("g.legend-item").length,
               notes: c.querySelectorAll("g.point title").length,
               points: c.querySelectorAll("g.point").length,
               hovers: c.querySelectorAll("circle.hover title").length };
    }),
    anchors: Array.from(document.querySelectorAll('a[href^="#"]')).map(function (a) {
      return a.getAttribute("href").slice(1);
    }).filter(function (id) { return !document.getElementById(id); }),
    links: Array.from(document.querySelectorAll('a[href]:not([href^="#"])')).map(function (a) {
      return a.getAttribute("href");
    })
  });
})
"##;

/// Sort Table 1 by its NAST column and return the column's sort keys, top to bottom.
const SORT_NAST: &str = r#"
(function () {
  var table = document.getElementById("table1");
  table.tHead.rows[0].cells[2].click();
  return JSON.stringify(Array.from(table.tBodies[0].rows).map(function (r) {
    var key = parseFloat(r.cells[2].getAttribute("data-sort"));
    return isFinite(key) ? key : 1e300;
  }));
})()
"#;

/// Click the first legend entry of the first chart twice; whether its series shows before,
/// between and after.
const TOGGLE: &str = r#"
(function () {
  var chart = document.querySelector("svg.chart");
  var item = chart.querySelector("g.legend-item");
  var series = chart.querySelector('g.series[data-series="' + item.getAttribute("data-series") + '"]');
  var shown = function () { return getComputedStyle(series).display !== "none"; };
  var before = shown();
  item.dispatchEvent(new MouseEvent("click", { bubbles: true }));
  var hidden = shown();
  item.dispatchEvent(new MouseEvent("click", { bubbles: true }));
  return JSON.stringify([before, hidden, shown()]);
})()
"#;

/// Save a screenshot of the element `id` (at most 1280 × 2400 px of it) to `path`.
fn photograph(page: &mut Page, id: &str, path: &Path) {
    let clip = evaluate(
        page,
        &format!(
            "(function () {{ var t = document.getElementById('{id}'); \
             t.scrollIntoView(); var r = t.getBoundingClientRect(); \
             return JSON.stringify([r.left + scrollX, r.top + scrollY, \
             Math.min(r.width, 1280), Math.min(r.height, 2400)]); }})()"
        ),
        false,
    );
    let clip: [f64; 4] = serde_json::from_value(clip).unwrap();
    std::fs::write(path, page.screenshot(Some(clip))).unwrap();
}

/// Evaluate `script`, which returns JSON text, and parse what it returns.
fn evaluate(page: &mut Page, script: &str, promise: bool) -> Value {
    let text = page.evaluate(script, promise);
    let text = text.as_str().expect("the script returns JSON text");
    serde_json::from_str(text).expect("valid JSON")
}

/// Open `file` in headless Chromium at 1280 × 800, recording every problem it reports.
fn open(file: &Path) -> Page {
    let mut page = Page::launch(&browser_path(), 1280, 800);
    page.navigate(&format!(
        "file://{}",
        file.canonicalize().unwrap().display()
    ));
    page
}

/// The page is no wider than the window.
fn assert_fits(facts: &Value) {
    let (width, window) = (
        facts["width"].as_f64().unwrap(),
        facts["window"].as_f64().unwrap(),
    );
    assert!(
        width <= window,
        "the page is {width} px wide in a {window} px window"
    );
}

/// Every image loaded, with a size and a description.
fn assert_images_load(images: &[Value]) {
    for image in images {
        assert_eq!(image["loaded"], true, "{image} did not load");
        assert!(
            image["box"][0].as_f64().unwrap() > 0.0 && image["box"][1].as_f64().unwrap() > 0.0,
            "{image} has zero size"
        );
        assert!(
            !image["alt"].as_str().unwrap().is_empty(),
            "{image} has no alt text"
        );
    }
}

/// Every anchor resolves, and every link names a file of the report in `report`.
fn assert_links_resolve(facts: &Value, report: &Path) {
    assert_eq!(
        facts["anchors"],
        serde_json::json!([]),
        "anchors without targets"
    );
    for link in facts["links"].as_array().unwrap() {
        let file = link.as_str().unwrap();
        assert!(report.join(file).is_file(), "the link {file} names no file");
    }
}

/// A click on the first legend entry hides its series, a second shows it again.
fn assert_legend_toggles(page: &mut Page) {
    let toggled: Vec<bool> = serde_json::from_value(evaluate(page, TOGGLE, false)).unwrap();
    assert_eq!(
        toggled,
        [true, false, true],
        "a legend click shows and hides its series"
    );
}

/// Nothing went wrong while the page loaded and ran.
fn assert_quiet(page: &mut Page) {
    let problems = page.problems();
    assert!(problems.is_empty(), "{problems:#?}");
}

/// Save a screenshot of the window as `name` in the screenshot folder; returns the folder.
fn save_top(page: &mut Page, name: &str) -> PathBuf {
    let shots = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report-screenshots");
    std::fs::create_dir_all(&shots).unwrap();
    std::fs::write(shots.join(name), page.screenshot(None)).unwrap();
    shots
}

#[test]
fn the_report_page_loads_whole_in_chromium() {
    let dir = tempfile::tempdir().unwrap();
    let report = quick_report(dir.path());
    let index = report.join("index.html");
    assert!(index.is_file(), "reproduce wrote no index.html");

    let mut page = open(&index);
    let facts = evaluate(&mut page, INSPECT, true);
    let shots = save_top(&mut page, "top.png");

    // every table of the report, with rows, none of zero size; each photographed without the
    // navigation bar over its top
    page.evaluate(
        "document.querySelector('nav').style.position = 'static'",
        false,
    );
    let tables = facts["tables"].as_array().unwrap();
    for id in ["table1", "table1-properties", "table2", "table3", "tuning"] {
        let table = tables
            .iter()
            .find(|t| t["id"] == id)
            .unwrap_or_else(|| panic!("no table {id}"));
        assert!(table["rows"].as_u64().unwrap() > 0, "{id} has no rows");
        assert!(table["box"][0].as_f64().unwrap() > 0.0, "{id} has no width");
        photograph(&mut page, id, &shots.join(format!("{id}.png")));
    }
    // every figure loaded (a file or an interactive chart), with a size and a description
    let images = facts["images"].as_array().unwrap();
    let charts = facts["charts"].as_array().unwrap();
    assert!(
        images.len() + charts.len() >= 14,
        "only {} figures",
        images.len() + charts.len()
    );
    assert!(
        charts.len() >= 10,
        "only {} interactive charts",
        charts.len()
    );
    for chart in charts {
        assert!(
            chart["box"][0].as_f64().unwrap() > 0.0 && chart["box"][1].as_f64().unwrap() > 0.0,
            "{chart} has zero size"
        );
        assert!(
            chart["series"].as_u64().unwrap() > 0,
            "{chart} has no series"
        );
        assert_eq!(
            chart["series"], chart["legend"],
            "{chart}: a legend entry per series"
        );
        assert_eq!(
            chart["notes"], chart["points"],
            "{chart}: every point says its value"
        );
    }
    photograph(&mut page, "chart-1", &shots.join("chart-1.png"));
    let last = charts.last().unwrap()["id"].as_str().unwrap();
    photograph(&mut page, last, &shots.join("chart-last.png"));
    assert_legend_toggles(&mut page);
    assert_images_load(images);
    assert_links_resolve(&facts, &report);
    assert_fits(&facts);
    // a click on a header sorts the column
    let keys: Vec<f64> = serde_json::from_value(evaluate(&mut page, SORT_NAST, false)).unwrap();
    assert!(
        keys.len() == 13 && keys.windows(2).all(|w| w[0] <= w[1]),
        "{keys:?}"
    );
    // nothing went wrong on the way
    assert_quiet(&mut page);
}

/// `report` of the repository's study file `name` into a folder of `dir`, quickly (a coarse
/// margin tolerance, few samples, a short tuning): the same sections and files as by default.
fn study_report(dir: &Path, name: &str) -> PathBuf {
    let out = dir.join(name.trim_end_matches(".toml"));
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../studies")
        .join(name);
    succeed(&[
        "report",
        file.to_str().expect("a UTF-8 path"),
        "--out",
        out.to_str().expect("a UTF-8 path"),
        "--margin-tol",
        "0.2",
        "--samples",
        "12",
        "--tune-budget",
        "20",
    ]);
    out
}

/// The page of a study file's report opens cleanly: the tables `tables` with rows, every
/// figure loaded and sized, every chart with a legend entry per series, every anchor and link
/// resolving, no wider than the window, nothing reported by the browser.
fn assert_study_page(report: &Path, tables: &[&str], shot: &str) {
    let mut page = open(&report.join("index.html"));
    let facts = evaluate(&mut page, INSPECT, true);
    save_top(&mut page, shot);
    let found = facts["tables"].as_array().unwrap();
    for id in tables {
        let table = found
            .iter()
            .find(|t| t["id"] == *id)
            .unwrap_or_else(|| panic!("{}: no table {id}", report.display()));
        assert!(table["rows"].as_u64().unwrap() > 0, "{id} has no rows");
        assert!(table["box"][0].as_f64().unwrap() > 0.0, "{id} has no width");
    }
    let images = facts["images"].as_array().unwrap();
    let charts = facts["charts"].as_array().unwrap();
    assert!(!images.is_empty() || !charts.is_empty(), "no figure");
    assert_images_load(images);
    for chart in charts {
        assert!(
            chart["box"][0].as_f64().unwrap() > 0.0 && chart["box"][1].as_f64().unwrap() > 0.0,
            "{chart} has zero size"
        );
        assert_eq!(
            chart["series"], chart["legend"],
            "{chart}: a legend entry per series"
        );
    }
    assert_links_resolve(&facts, report);
    assert_fits(&facts);
    assert_quiet(&mut page);
}

/// `report` of the study file `name` opens cleanly with the tables `tables` (see
/// [`assert_study_page`]); its top is saved as `shot`. Returns the folder's temporary parent
/// and the report.
fn check_study(name: &str, tables: &[&str], shot: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let report = study_report(dir.path(), name);
    assert_study_page(&report, tables, shot);
    (dir, report)
}

#[test]
fn the_report_of_the_example_study_loads_whole() {
    check_study(
        "example.toml",
        &["nominal", "sweep", "margins"],
        "study-example.png",
    );
}

#[test]
fn the_report_of_a_two_key_sweep_with_a_tuning_loads_whole() {
    let tables = ["nominal", "sweep", "margins", "tuning"];
    check_study("mass-delay.toml", &tables, "study-mass-delay.png");
}

#[test]
fn the_report_of_an_uncertain_box_loads_whole() {
    let tables = ["nominal", "margins", "montecarlo", "worst-case"];
    check_study("uncertain-mass-delay.toml", &tables, "study-uncertain.png");
}

#[test]
fn the_report_of_a_plant_of_ones_own_loads_whole() {
    let tables = ["nominal", "margins"];
    let (_dir, report) = check_study("unstable-plant.toml", &tables, "study-own-plant.png");
    let map = report.join("settle-map.svg");
    assert!(map.is_file(), "a grid of starts draws the settle map");
}

/// How long the page took from navigation to its load event, in ms, as the browser measured
/// it (every image loaded).
const LOAD_TIME: &str = r#"
JSON.stringify(performance.getEntriesByType("navigation")[0].loadEventEnd)
"#;

#[test]
fn the_report_of_twenty_controllers_over_ten_points_stays_light() {
    let dir = tempfile::tempdir().unwrap();
    let ids: Vec<String> = {
        let list = Command::new(env!("CARGO_BIN_EXE_naive-control"))
            .args(["list", "--format", "json"])
            .output()
            .expect("the binary runs");
        let list: Value = serde_json::from_slice(&list.stdout).unwrap();
        list["controllers"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["id"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(ids.len(), 20);
    let mut text = String::from("[simulation]\ndt = 0.002\nhorizon = 100.0\n\n");
    for id in &ids {
        text.push_str(&format!("[[controller]]\nid = \"{id}\"\n\n"));
    }
    text.push_str(
        "[sweep]\nmass = [0.5, 0.6, 0.7, 0.8, 0.9, 1.1, 1.25, 1.5, 1.75, 2.0]\n\n\
         [report]\nmargins = []\n",
    );
    let file = dir.path().join("twenty.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("twenty");
    succeed(&[
        "report",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    // what the page loads: itself and its images
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let mut page = open(&out.join("index.html"));
    let facts = evaluate(&mut page, INSPECT, true);
    let mut bytes = html.len() as u64;
    for image in facts["images"].as_array().unwrap() {
        let src = image["src"].as_str().unwrap();
        bytes += std::fs::metadata(out.join(src)).unwrap().len();
        assert_eq!(image["loaded"], true, "{image} did not load");
    }
    assert!(bytes < 5 << 20, "the page loads {bytes} bytes");
    let loaded: f64 = serde_json::from_value(evaluate(&mut page, LOAD_TIME, false)).unwrap();
    eprintln!("20 controllers × 10 points: the page loads {bytes} bytes in {loaded:.0} ms");
    // nothing fetched from anywhere else
    for outside in ["src=\"http", "href=\"http", "url(http"] {
        assert!(!html.contains(outside), "the page loads {outside}…");
    }
    assert_fits(&facts);
    assert_quiet(&mut page);
}

#[test]
fn the_page_of_one_run_shows_its_charts() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("run.html");
    succeed(&[
        "simulate",
        "--controller",
        "trap-door",
        "--q1",
        "5",
        "--q2",
        "0",
        "--html",
        page.to_str().expect("a UTF-8 path"),
    ]);
    let mut browser = open(&page);
    let facts = evaluate(&mut browser, INSPECT, true);
    let charts = facts["charts"].as_array().unwrap();
    assert_eq!(charts.len(), 3, "state, input and phase portrait");
    for chart in charts {
        assert!(
            chart["box"][0].as_f64().unwrap() > 0.0,
            "{chart} has zero size"
        );
        assert!(chart["series"].as_u64().unwrap() > 0);
        assert!(
            chart["hovers"].as_u64().unwrap() > 0,
            "{chart}: no values on hover"
        );
    }
    assert_fits(&facts);
    assert_legend_toggles(&mut browser);
    save_top(&mut browser, "simulate-top.png");
    let text = std::fs::read_to_string(&page).unwrap();
    assert!(text.contains("settled") && text.contains("Trap Door"));
    assert_quiet(&mut browser);
}

#[test]
fn a_broken_page_is_caught() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("broken.html");
    std::fs::write(
        &file,
        "<!doctype html><title>broken</title><img src=\"missing.png\" alt=\"none\">\
         <script>console.error(\"by design\"); undefined_function();</script>",
    )
    .unwrap();
    let mut page = open(&file);
    let problems = page.problems().join("\n");
    for expected in ["console error", "by design", "exception", "missing.png"] {
        assert!(
            problems.contains(expected),
            "{expected:?} not among the problems: {problems}"
        );
    }
}
