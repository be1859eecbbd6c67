//! A study's figures in a chosen plane and its settle map: every figure file is well-formed
//! XML, the map has one mark per initial condition with the class of its run's outcome, at
//! its coordinates in the plane and coloured in the order of its AST, the default plane is the
//! body's `(q1, q2)` bit for bit, and a bad `plane` is refused with its key and line.

use naive_control::base::InitialPoint;
use naive_control::control::ControllerId;
use naive_control::engine::PhasePathRecorder;
use naive_control::error::ConfigError;
use naive_control::experiment::{Condition, RunOutcome, Runner, Study, StudyResult};
use naive_control::params::format_number;
use naive_control::plant::{FlexibleAppendage, LinearPlantMatrices, PlantModel};
use naive_control::report::plane::Plane;
use naive_control::report::study_figures::StudyFigures;
use naive_control::sim::{SimConfig, TrajectoryRecorder};
use naive_control::study_file::StudyFile;
use std::collections::HashMap;
use std::path::Path;

/// One element of a parsed document: its name, its attributes, its text (its descendants'
/// included), and the `data-controller` of the nearest enclosing element that has one.
#[derive(Debug)]
struct Element {
    name: String,
    attributes: HashMap<String, String>,
    text: String,
    controller: Option<String>,
}

/// The entities a document may use: XML's own and character references.
fn check_entities(text: &str) -> Result<(), String> {
    let mut rest = text;
    while let Some(at) = rest.find('&') {
        let tail = &rest[at + 1..];
        let end = tail
            .find(';')
            .ok_or_else(|| format!("unterminated entity in {text:?}"))?;
        let name = &tail[..end];
        let known = matches!(name, "amp" | "lt" | "gt" | "quot" | "apos")
            || name
                .strip_prefix("#x")
                .is_some_and(|h| !h.is_empty() && h.chars().all(|c| c.is_ascii_hexdigit()))
            || name
                .strip_prefix('#')
                .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()));
        if !known {
            return Err(format!("unknown entity &{name}; in {text:?}"));
        }
        rest = &tail[end + 1..];
    }
    Ok(())
}

/// The attributes of a start tag's inside (after its name), each quoted once.
fn attributes(mut inside: &str) -> Result<HashMap<String, String>, String> {
    let mut found = HashMap::new();
    loop {
        inside = inside.trim_start();
        if inside.is_empty() {
            return Ok(found);
        }
        let eq = inside
            .find('=')
            .ok_or_else(|| format!("attribute without a value: {inside:?}"))?;
        let name = inside[..eq].trim();
        if name.is_empty() || name.contains(char::is_whitespace) {
            return Err(format!("bad attribute name {name:?}"));
        }
        let after = inside[eq + 1..].trim_start();
        let quote = after
            .chars()
            .next()
            .filter(|&q| q == '"' || q == '\'')
            .ok_or_else(|| format!("unquoted value of {name}"))?;
        let close = after[1..]
            .find(quote)
            .ok_or_else(|| format!("unterminated value of {name}"))?;
        let value = &after[1..1 + close];
        if value.contains('<') {
            return Err(format!("'<' in the value of {name}"));
        }
        check_entities(value)?;
        if found.insert(name.to_string(), value.to_string()).is_some() {
            return Err(format!("attribute {name} given twice"));
        }
        inside = &after[close + 2..];
    }
}

/// Parse `svg` as XML: one root element `svg`, every tag closed in order, attributes quoted,
/// entities known. Returns its elements in document order.
fn parse_xml(svg: &str) -> Result<Vec<Element>, String> {
    let mut elements: Vec<Element> = Vec::new();
    // the open elements: their index in `elements`
    let mut open: Vec<usize> = Vec::new();
    let mut roots = 0;
    let mut rest = svg;
    while let Some(lt) = rest.find('<') {
        let text = &rest[..lt];
        check_entities(text)?;
        if open.is_empty() && !text.trim().is_empty() {
            return Err(format!("text outside the root: {text:?}"));
        }
        for &ancestor in &open {
            elements[ancestor].text.push_str(text);
        }
        rest = &rest[lt..];
        if let Some(after) = rest.strip_prefix("<?") {
            let end = after.find("?>").ok_or("unterminated declaration")?;
            rest = &after[end + 2..];
        } else if let Some(after) = rest.strip_prefix("<!--") {
            let end = after.find("-->").ok_or("unterminated comment")?;
            rest = &after[end + 3..];
        } else if let Some(after) = rest.strip_prefix("</") {
            let end = after.find('>').ok_or("unterminated end tag")?;
            let name = after[..end].trim();
            let top = open
                .pop()
                .ok_or_else(|| format!("</{name}> closes nothing"))?;
            if elements[top].name != name {
                return Err(format!("</{name}> closes <{}>", elements[top].name));
            }
            rest = &after[end + 1..];
        } else {
            let end = rest.find('>').ok_or("unterminated start tag")?;
            let tag = &rest[1..end];
            let (tag, empty) = match tag.strip_suffix('/') {
                Some(t) => (t, true),
                None => (tag, false),
            };
            let name_end = tag.find(char::is_whitespace).unwrap_or(tag.len());
            let name = &tag[..name_end];
            if name.is_empty()
                || !name
                    .chars()
                    .all(|c| c.is_alphanumeric() || "-_:".contains(c))
            {
                return Err(format!("bad element name {name:?}"));
            }
            if open.is_empty() {
                roots += 1;
            }
            let attributes = attributes(&tag[name_end..])?;
            let controller = attributes.get("data-controller").cloned().or_else(|| {
                open.last()
                    .and_then(|&parent| elements[parent].controller.clone())
            });
            elements.push(Element {
                name: name.to_string(),
                attributes,
                text: String::new(),
                controller,
            });
            if !empty {
                open.push(elements.len() - 1);
            }
            rest = &rest[end + 1..];
        }
    }
    if let Some(&unclosed) = open.last() {
        return Err(format!("<{}> is never closed", elements[unclosed].name));
    }
    if roots != 1 || elements.first().map(|e| e.name.as_str()) != Some("svg") {
        return Err(format!("expected one root <svg>, found {roots} roots"));
    }
    Ok(elements)
}

/// The figure at `path`, parsed (a failure names the file).
fn figure(path: &Path) -> Vec<Element> {
    let text = std::fs::read_to_string(path).unwrap();
    parse_xml(&text).unwrap_or_else(|e| panic!("{} is not well-formed: {e}", path.display()))
}

#[test]
fn the_checker_refuses_what_is_not_well_formed() {
    assert!(parse_xml(r#"<svg a="1"><g><circle r="2"/></g><text>x &amp; y</text></svg>"#).is_ok());
    for bad in [
        r#"<svg><g></svg>"#,
        r#"<svg a=1></svg>"#,
        r#"<svg a="1" a="2"></svg>"#,
        r#"<svg>a & b</svg>"#,
        r#"<svg></svg><svg></svg>"#,
        r#"<svg><g></h></svg>"#,
    ] {
        assert!(parse_xml(bad).is_err(), "{bad}");
    }
}

fn parse(text: &str) -> StudyFile {
    StudyFile::parse("map.toml", text, &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// A grid of `(q1, q2)` starts from which the paper's PD always settles and the open-loop
/// minimum-energy law (planned for one start, blind to the others) mostly does not; with a
/// small divergence bound, some of its runs diverge.
const GRID: &str = "[simulation]\ndt = 0.01\nhorizon = 40.0\n\
                    [initial_conditions]\ngrid = { q1 = [-8.0, 8.0, 7], q2 = [-4.0, 4.0, 5] }\n\
                    [[controller]]\nid = \"pd\"\n[[controller]]\nid = \"min-energy-ol\"\n";

/// The luminance of a `#RRGGBB` colour.
fn luminance(colour: &str) -> f64 {
    let channel =
        |k: usize| f64::from(u8::from_str_radix(&colour[1 + 2 * k..3 + 2 * k], 16).unwrap());
    0.3 * channel(0) + 0.59 * channel(1) + 0.11 * channel(2)
}

/// The class a run's mark must have.
fn class_of(outcome: RunOutcome) -> &'static str {
    match outcome {
        RunOutcome::Settled => "settled",
        RunOutcome::NotSettled => "not-settled",
        RunOutcome::Diverged => "diverged",
    }
}

/// The marks of a settle map, by controller, in document order.
fn marks(elements: &[Element]) -> Vec<&Element> {
    elements
        .iter()
        .filter(|e| {
            e.attributes
                .get("class")
                .is_some_and(|c| ["settled", "not-settled", "diverged"].contains(&c.as_str()))
        })
        .collect()
}

/// The centre of a mark: a circle's, or the middle of a cross's first stroke.
fn centre(mark: &Element) -> (f64, f64) {
    let number = |key: &str| mark.attributes[key].parse::<f64>().unwrap();
    if mark.name == "circle" {
        return (number("cx"), number("cy"));
    }
    let d = &mark.attributes["d"];
    let numbers: Vec<f64> = d
        .split(['M', 'L', ','])
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    (
        (numbers[0] + numbers[2]) / 2.0,
        (numbers[1] + numbers[3]) / 2.0,
    )
}

#[test]
fn the_settle_map_marks_every_start_by_its_outcome_in_the_chosen_plane() {
    let dir = tempfile::tempdir().unwrap();
    let mut file = parse(&format!("{GRID}[output]\nfigures = true\nplane = [1, 0]\n"));
    file.study.config.divergence_norm = 15.0;
    let result = Runner::new(&file.study).run();
    let outcomes: Vec<RunOutcome> = result
        .controllers
        .iter()
        .flat_map(|c| c.points[0].runs.iter().map(|r| r.outcome))
        .collect();
    for needed in [
        RunOutcome::Settled,
        RunOutcome::NotSettled,
        RunOutcome::Diverged,
    ] {
        assert!(
            outcomes.contains(&needed),
            "no {needed:?} run: {outcomes:?}"
        );
    }
    let written = file.write_figures(dir.path(), &result).unwrap();
    let files: Vec<&str> = written.iter().map(|f| f.file.as_str()).collect();
    assert_eq!(files, ["phase-portraits.svg", "settle-map.svg"]);
    let portraits = figure(&dir.path().join("phase-portraits.svg"));
    let texts: Vec<&str> = portraits.iter().map(|e| e.text.trim()).collect();
    assert!(texts.contains(&"q2 (velocity)") && texts.contains(&"q1 (position)"));
    let map = figure(&dir.path().join("settle-map.svg"));
    let marks = marks(&map);
    let starts = &file.study.initial;
    assert_eq!(marks.len(), starts.len() * result.controllers.len());
    for (c, controller) in result.controllers.iter().enumerate() {
        let own = &marks[c * starts.len()..(c + 1) * starts.len()];
        for ((mark, run), start) in own.iter().zip(&controller.points[0].runs).zip(starts) {
            assert_eq!(mark.controller.as_deref(), Some(controller.id.as_ref()));
            assert_eq!(mark.attributes["class"], class_of(run.outcome));
            match run.ast {
                Some(ast) => {
                    let shown: f64 = mark.attributes["data-ast"].parse().unwrap();
                    assert_eq!(shown, ast);
                }
                None => assert!(!mark.attributes.contains_key("data-ast")),
            }
            // the hover note names the start in the plane: q2 across, q1 up
            let [q1, q2] = [start.as_slice()[0], start.as_slice()[1]];
            let note = format!(
                "q2 (velocity) = {}, q1 (position) = {}: ",
                format_number(q2),
                format_number(q1)
            );
            assert!(mark.text.starts_with(&note), "{} {note}", mark.text);
        }
        // across is q2 and up is q1 (pixels grow downwards)
        for (a, b) in own
            .iter()
            .zip(starts)
            .flat_map(|p| own.iter().zip(starts).map(move |q| (p, q)))
        {
            let ((ma, sa), (mb, sb)) = (a, b);
            let (sa, sb) = (sa.as_slice(), sb.as_slice());
            let (pa, pb) = (centre(ma), centre(mb));
            if sa[1] < sb[1] {
                assert!(pa.0 < pb.0, "{sa:?} {sb:?}");
            }
            if sa[0] < sb[0] {
                assert!(pa.1 > pb.1, "{sa:?} {sb:?}");
            }
        }
    }
    // one colour scale, dark (fast) to light (slow)
    let mut settled: Vec<(f64, f64)> = marks
        .iter()
        .filter(|m| m.attributes["class"] == "settled")
        .map(|m| {
            (
                m.attributes["data-ast"].parse().unwrap(),
                luminance(&m.attributes["fill"]),
            )
        })
        .collect();
    settled.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(settled.windows(2).all(|w| w[0].1 <= w[1].1), "{settled:?}");
    let (first, last) = (settled[0], settled[settled.len() - 1]);
    assert!(first.0 < last.0 && first.1 < last.1);
    assert!(map.iter().any(|e| e.text.trim() == "AST (s)"));
}

#[test]
fn the_map_follows_the_starts_unless_the_file_says() {
    let dir = tempfile::tempdir().unwrap();
    let circle = "[simulation]\ndt = 0.01\nhorizon = 30.0\n\
                  [initial_conditions]\ncircle = { radius = 5.0, count = 4 }\n\
                  [[controller]]\nid = \"pd\"\n[output]\nfigures = true\n";
    let files = |text: &str| -> Vec<String> {
        let file = parse(text);
        let result: StudyResult = Runner::new(&file.study).run();
        file.write_figures(dir.path(), &result)
            .unwrap()
            .into_iter()
            .map(|f| f.file)
            .collect()
    };
    assert_eq!(files(circle), ["phase-portraits.svg"]);
    assert_eq!(
        files(&format!("{circle}settle_map = true\n")),
        ["phase-portraits.svg", "settle-map.svg"]
    );
    let grid = format!("{GRID}[output]\nfigures = true\nsettle_map = false\n");
    assert_eq!(files(&grid), ["phase-portraits.svg"]);
    // with a sweep, each controller's panels at the sweep's points
    let swept = format!("{GRID}[sweep]\nmass = [0.5, 2.0]\n[output]\nfigures = true\n");
    assert_eq!(files(&swept), ["nast.svg", "settle-map.svg"]);
    let map = figure(&dir.path().join("settle-map.svg"));
    let captions: Vec<&str> = map
        .iter()
        .filter(|e| e.name == "text")
        .map(|e| e.text.trim())
        .filter(|t| t.contains("settle") && t.contains("mass = "))
        .collect();
    assert_eq!(captions.len(), 4, "{captions:?}");
    assert!(captions[0].starts_with("pd (mass = 0.5)") && captions[1].starts_with("pd (mass = 2)"));
    assert_eq!(marks(&map).len(), 4 * 35);
    assert!(figure(&dir.path().join("nast.svg")).len() > 1);
}

#[test]
fn the_default_plane_is_the_body_bit_for_bit() {
    let config = SimConfig {
        dt: 0.01,
        horizon: 20.0,
        ..SimConfig::default()
    };
    let appendage = Condition::on(PlantModel::Appendage(
        FlexibleAppendage::new(0.5, 2.0).unwrap(),
    ));
    for condition in [Condition::nominal(), appendage] {
        for law in [ControllerId::Pd, ControllerId::Homogeneous] {
            let controller = law.build_nominal().unwrap();
            let runner = Runner::condition(&condition, &controller, &config);
            let mut body = PhasePathRecorder::new(0.01);
            let mut plane = PhasePathRecorder::in_plane(0.01, [0, 1]);
            runner.record([3.0, -2.0], &mut body);
            runner.record([3.0, -2.0], &mut plane);
            let (body, plane) = (body.finish(), plane.finish());
            assert!(body.len() > 10);
            let bits = |p: &[(f64, f64)]| -> Vec<(u64, u64)> {
                p.iter().map(|&(a, b)| (a.to_bits(), b.to_bits())).collect()
            };
            assert_eq!(bits(&body), bits(&plane), "{law:?}");
        }
    }
}

/// The key, line and reason of a refused file.
fn refusal(text: &str) -> (String, usize, String) {
    match StudyFile::parse("bad.toml", text, &[]) {
        Err(ConfigError::StudyFile {
            file,
            line,
            key,
            reason,
        }) => {
            assert_eq!(file, "bad.toml");
            (key, line, reason.to_string())
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn a_bad_plane_is_refused_with_its_key_and_line() {
    let base = "[[controller]]\nid = \"pd\"\n[output]\nfigures = true\n";
    let (key, line, reason) = refusal(&format!("{base}plane = [0, 2]\n"));
    assert_eq!((key.as_str(), line), ("output.plane", 5));
    assert!(
        reason.contains("state index 2 is out of range") && reason.contains("0 to 1"),
        "{reason}"
    );
    let (key, _, reason) = refusal(&format!("{base}plane = [1, 1]\n"));
    assert_eq!(key, "output.plane");
    assert!(reason.contains("two different states"), "{reason}");
    let (key, _, reason) = refusal(&format!("{base}plane = [0]\n"));
    assert_eq!(key, "output.plane");
    assert!(reason.contains("two state indices"), "{reason}");
    let (key, _, _) = refusal(&format!("{base}plane = [0, -1]\n"));
    assert_eq!(key, "output.plane[1]");
    let (key, _, reason) = refusal(&format!("{base}settle_map = 1\n"));
    assert_eq!(key, "output.settle_map");
    assert!(reason.contains("true or false"), "{reason}");
}

#[test]
fn a_linear_plant_is_drawn_in_the_plane_of_its_chosen_states() {
    let dir = tempfile::tempdir().unwrap();
    // the double integrator behind a first-order actuator lag of pole −10
    let plant = LinearPlantMatrices::new(
        vec![
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
            vec![0.0, 0.0, -10.0],
        ],
        vec![vec![0.0], vec![0.0], vec![10.0]],
        vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]],
        vec![0, 1],
    )
    .unwrap()
    .build();
    let config = SimConfig {
        dt: 0.01,
        horizon: 40.0,
        ..SimConfig::default()
    };
    let mut study = Study::nominal_on(
        PlantModel::Linear(plant),
        vec![ControllerId::Pd.build_nominal().unwrap()],
        config,
    );
    study.initial = [-2.0, 0.0, 2.0]
        .iter()
        .flat_map(|&x0| [-1.0, 0.5, 3.0].map(|x2| InitialPoint::new(&[x0, 0.0, x2]).unwrap()))
        .collect();
    let result = Runner::new(&study).run();
    let figures = StudyFigures {
        file: "lagged",
        study: &study,
        fixed: None,
        swept: &[],
        swept_values: &[],
        plane: Plane::new([2, 0], 3).unwrap(),
        settle_map: None,
    };
    let written = figures.write(dir.path(), &result).unwrap();
    assert_eq!(written.len(), 2);
    let portraits = figure(&dir.path().join("phase-portraits.svg"));
    let texts: Vec<&str> = portraits.iter().map(|e| e.text.trim()).collect();
    assert!(texts.contains(&"x2") && texts.contains(&"x0"), "{texts:?}");
    assert!(texts
        .iter()
        .any(|t| t.starts_with("settling circle |x| = ")));
    let map = figure(&dir.path().join("settle-map.svg"));
    let marks = marks(&map);
    assert_eq!(marks.len(), study.initial.len());
    for ((mark, start), run) in marks
        .iter()
        .zip(&study.initial)
        .zip(&result.controllers[0].points[0].runs)
    {
        let x = start.as_slice();
        let note = format!(
            "x2 = {}, x0 = {}: ",
            format_number(x[2]),
            format_number(x[0])
        );
        assert!(mark.text.starts_with(&note), "{} {note}", mark.text);
        assert_eq!(mark.attributes["class"], class_of(run.outcome));
    }
}

#[test]
fn a_trajectory_keeps_the_whole_plant_state_of_each_kept_sample() {
    let config = SimConfig {
        dt: 0.01,
        horizon: 10.0,
        ..SimConfig::default()
    };
    let condition = Condition::on(PlantModel::Appendage(
        FlexibleAppendage::new(0.5, 2.0).unwrap(),
    ));
    let law = ControllerId::Pd.build_nominal().unwrap();
    let mut recorder = TrajectoryRecorder::new(7, 1_000);
    Runner::condition(&condition, &law, &config).record([3.0, -2.0], &mut recorder);
    let trajectory = recorder.finish();
    assert_eq!(trajectory.plant_dim, 4);
    assert_eq!(trajectory.plant.len(), 4 * trajectory.len());
    // the appendage starts at rest relative to the hub, and then moves apart from it
    assert_eq!(trajectory.plant_state(0), [3.0, -2.0, 3.0, -2.0]);
    let mut apart = false;
    for i in 0..trajectory.len() {
        let row = trajectory.row(i);
        assert_eq!(row.plant[..2], row.body, "sample {i}");
        apart |= row.plant[2] != row.plant[0];
    }
    assert!(apart);
}
