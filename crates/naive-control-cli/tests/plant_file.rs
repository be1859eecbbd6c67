//! Study files with a `[plant]` of one's own through the binary (conventions §1.10, §6.6): each
//! bad plant, law or initial condition refused with exit 2 and one line `FILE:LINE: KEY:
//! reason` before anything runs, and one run of each form of initial conditions.

mod common;

use common::run_within;
use serde_json::Value;
use std::path::Path;
use std::process::Output;
use std::time::Duration;

fn naive_control(args: &[&str]) -> Output {
    run_within(args, Duration::from_secs(300))
}

/// The double integrator behind an actuator lag of pole −10, position and velocity measured.
const LAGGED: &str = "[plant]\nname = \"lagged\"\n\
                      state_space = { a = [[0, 1, 0], [0, 0, 1], [0, 0, -10]], b = [[0], [0], [10]], c = [[1, 0, 0], [0, 1, 0]] }\n\
                      settle = [0, 1]\n";

/// Short runs, so that every accepted file here runs in a moment.
const FAST: &str = "[simulation]\ndt = 0.01\nhorizon = 40.0\n";

const PD: &str = "[[controller]]\nid = \"pd\"\n";

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// The one line `run FILE` prints for `text`, refused with exit 2 before any output.
fn refusal(dir: &Path, text: &str) -> String {
    let path = write(dir, "bad.toml", text);
    let out = naive_control(&["run", &path, "--format", "json"]);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{text}\n{stderr}");
    assert!(out.stdout.is_empty(), "{text}: printed results");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    stderr
        .trim_end()
        .strip_prefix(&format!("error: {path}:"))
        .unwrap_or_else(|| panic!("{stderr} does not start with the file"))
        .to_string()
}

#[test]
fn a_bad_plant_is_refused_with_the_line_key_and_reason() {
    let dir = tempfile::tempdir().unwrap();
    let seventeen = format!(
        "[plant]\nstate_space = {{ a = {:?}, b = {:?}, c = {:?} }}\n{PD}",
        vec![vec![0; 17]; 17],
        vec![vec![1; 1]; 17],
        vec![vec![1; 17]; 1]
    );
    let cases: Vec<(String, &str)> = vec![
        (
            format!("[plant]\nstate_space = {{ a = [[0, 1]], b = [[0]], c = [[1]] }}\n{PD}"),
            "2: plant.state_space.a: malformed plant matrix 'a': expected 1 × 1 (square), found \
             1 × 2",
        ),
        (
            format!(
                "[plant]\nstate_space = {{ a = [[0, 1], [0, 0]],\n  b = [[0, 1], [1, 0]], c = [[1, 0]] }}\n{PD}"
            ),
            "3: plant.state_space.b: malformed plant matrix 'b': expected 2 × 1",
        ),
        (
            format!(
                "[plant]\nstate_space = {{ a = [[0, 1], [0, 0]], b = [[0], [1]],\n  c = [[1, 0, 0]] }}\n{PD}"
            ),
            "3: plant.state_space.c: malformed plant matrix 'c': expected p × 2",
        ),
        (seventeen, "2: plant.state_space.a: malformed plant matrix 'a': expected 1 to 16 rows"),
        (
            format!(
                "[plant]\nstate_space = {{ a = [[0, 1], [0, 0]], b = [[0], [inf]], c = [[1, 0]] }}\n{PD}"
            ),
            "2: plant.state_space.b[1][0]: expected a finite number, found inf",
        ),
        (
            format!(
                "[plant]\nstate_space = {{ a = [[0, 1], [-4000000, 0]], b = [[0], [1]], c = [[1, 0], [0, 1]] }}\n{PD}"
            ),
            "2: plant.state_space.a: the plant's fastest mode |λ| = 2000 rad/s is not resolved \
             by the step dt = 0.001 s",
        ),
        (
            format!(
                "[plant]\nstate_space = {{ a = [[0, 1], [0, 0]], b = [[0], [1]], c = [[1, 0], [0, 1]] }}\nsettle = [0, 2]\n{PD}"
            ),
            "3: plant.settle[1]: malformed settled state '2': a state index must be below the \
             plant's 2 states",
        ),
        (
            format!("[plant]\ntf = {{ num = [1, 0, 0], den = [1, 0, 0] }}\n{PD}"),
            "2: plant.tf.num: malformed plant numerator '[1, 0, 0]': the transfer function must \
             be strictly proper",
        ),
    ];
    for (text, expected) in &cases {
        let line = refusal(dir.path(), text);
        assert!(line.starts_with(expected), "{line}\nis not\n{expected}");
    }
}

#[test]
fn initial_conditions_out_of_the_plants_states_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "points = [[1, 0, 0], [1, 0]]",
            "initial_conditions.points[1]: expected 3 numbers",
        ),
        (
            "circle = { radius = 1.0, count = 4, plane = [0, 3] }",
            "initial_conditions.circle.plane[1]: state 3 is out of range: the plant has 3 \
             states, 0 to 2",
        ),
        (
            "grid = { states = [0, 7], lo = [-1, -1], hi = [1, 1], count = [3, 3] }",
            "initial_conditions.grid.states[1]: state 7 is out of range",
        ),
        (
            "grid = { states = [0, 2], lo = [-1, 1], hi = [1, -1], count = [3, 3] }",
            "initial_conditions.grid.hi: state 2: lo = 1 is above hi = -1",
        ),
        (
            "box = { lo = [-1, 2, 0], hi = [1, 1, 0], count = 5 }",
            "initial_conditions.box.hi: state 1: lo = 2 is above hi = 1",
        ),
        (
            "box = { lo = [-1, -1], hi = [1, 1], count = 5 }",
            "initial_conditions.box.lo: expected 3 numbers",
        ),
    ];
    for (initial, expected) in cases {
        let text = format!("{LAGGED}[initial_conditions]\n{initial}\n{PD}");
        let line = refusal(dir.path(), &text);
        let expected = format!("7: {expected}");
        assert!(line.starts_with(&expected), "{line}\nis not\n{expected}");
    }
}

#[test]
fn laws_and_conditions_the_plant_cannot_take_are_refused_at_their_keys() {
    let dir = tempfile::tempdir().unwrap();
    let one_output = "[plant]\nname = \"lag\"\ntf = { num = [10], den = [1, 10, 0, 0] }\n";
    let pd = refusal(
        dir.path(),
        &format!("{one_output}[[controller]]\nid = \"pd\"\n"),
    );
    assert!(
        pd.starts_with(
            "4: controller[0]: the controller 'pd' cannot run on the plant 'lag': the law reads \
             position and velocity (outputs 1 and 2), 2 outputs, and the plant has 1 output"
        ),
        "{pd}"
    );
    let wide = refusal(
        dir.path(),
        &format!(
            "{LAGGED}[[controller]]\nname = \"wide\"\nstate_space = {{ d = [[-1, -1, -1]] }}\n"
        ),
    );
    assert!(
        wide.starts_with(
            "7: controller[0].state_space.d: malformed state-space matrix 'd': expected 1 × 2"
        ),
        "{wide}"
    );
    let reads_three = refusal(
        dir.path(),
        &format!(
            "{LAGGED}[[controller]]\nname = \"three\"\nmeasure = \"full-state\"\nstate_space = {{ d = [[-1, -1]] }}\n\
             [[controller]]\nid = \"pd\"\n[condition]\npole_imag = 1.0\n"
        ),
    );
    assert!(
        reads_three.starts_with("15: condition.pole_imag:"),
        "{reads_three}"
    );
    for (condition, line) in [
        (
            "appendage = { m0 = 0.2, k = 4.0 }",
            "7: condition.appendage.m0:",
        ),
        ("pole_real = 0.5", "7: condition.pole_real:"),
    ] {
        let refused = refusal(
            dir.path(),
            &format!("{LAGGED}[condition]\n{condition}\n{PD}"),
        );
        assert!(refused.starts_with(line), "{refused}");
    }
    let swept = refusal(
        dir.path(),
        &format!("{LAGGED}{PD}[sweep]\npole_imag = [0.5, 1.0]\n"),
    );
    assert!(
        swept.starts_with("9: sweep.pole_imag: at pole_imag = 0.5:"),
        "{swept}"
    );
    // a plant whose first output is not its first settled state cannot follow a reference
    let reference = refusal(
        dir.path(),
        &format!(
            "[plant]\nstate_space = {{ a = [[0, 1], [0, 0]], b = [[0], [1]], c = [[0, 1], [1, 0]] }}\n\
             {PD}[condition]\nreference = {{ step = 1.0 }}\n"
        ),
    );
    assert!(
        reference.starts_with("6: condition.reference.step:")
            && reference.contains("a reference needs"),
        "{reference}"
    );
}

fn run_json(dir: &Path, text: &str) -> Value {
    let path = write(dir, "study.toml", text);
    let out = naive_control(&["run", &path, "--format", "json"]);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The runs of the first controller at the first point.
fn runs(doc: &Value) -> &Vec<Value> {
    doc["controllers"][0]["points"][0]["runs"]
        .as_array()
        .unwrap()
}

#[test]
fn each_form_of_initial_conditions_runs_on_a_plant() {
    let dir = tempfile::tempdir().unwrap();
    let forms = [
        ("points = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]", 3),
        ("circle = { radius = 2.0, count = 6, plane = [0, 2] }", 6),
        (
            "grid = { states = [0, 1], lo = [-1, -0.5], hi = [1, 0.5], count = [3, 2] }",
            6,
        ),
        (
            "box = { lo = [-1, -1, -1], hi = [1, 1, 1], count = 8, seed = 3 }",
            8,
        ),
    ];
    for (initial, count) in forms {
        let text = format!("{FAST}{LAGGED}[initial_conditions]\n{initial}\n{PD}");
        let doc = run_json(dir.path(), &text);
        assert_eq!(runs(&doc).len(), count, "{initial}");
        assert_eq!(
            doc["plant"],
            serde_json::json!({ "name": "lagged", "states": 3, "outputs": 2 })
        );
        assert!(
            runs(&doc).iter().all(|r| r["outcome"] == "settled"),
            "{initial}: the paper's PD settles the lagged plant from near the origin"
        );
    }
    // the box's points are the seed's: the same file twice gives the same runs
    let text = format!(
        "{FAST}{LAGGED}[initial_conditions]\nbox = {{ lo = [-1, -1, -1], hi = [1, 1, 1], count = 8, seed = 3 }}\n{PD}"
    );
    assert_eq!(
        runs(&run_json(dir.path(), &text)),
        runs(&run_json(dir.path(), &text))
    );
}

#[test]
fn a_file_without_a_plant_names_none() {
    let dir = tempfile::tempdir().unwrap();
    let doc = run_json(
        dir.path(),
        &format!("{FAST}[initial_conditions]\npoints = [[1, 0]]\n{PD}"),
    );
    assert!(doc.get("plant").is_none(), "{}", doc["plant"]);
}
