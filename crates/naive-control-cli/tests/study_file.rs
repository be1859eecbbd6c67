//! `naive-control run STUDY.toml` end to end: the paper's mass test as a file gives the runs
//! of `sweep mass`, flags override the file, and a bad file exits 2 with one line naming the
//! key and the line.

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn naive_control(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_naive-control"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(output: &Output) -> Value {
    assert!(
        output.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("stdout is one JSON document")
}

fn studies(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../studies")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn the_mass_file_gives_the_runs_of_sweep_mass() {
    let file = json(&naive_control(&[
        "run",
        &studies("paper/mass.toml"),
        "--format",
        "json",
    ]));
    let sweep = json(&naive_control(&["sweep", "mass", "--format", "json"]));
    let points = |doc: &Value| -> Vec<String> {
        doc["controllers"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|c| c["points"].as_array().unwrap().clone())
            .map(|p| p["runs"].to_string())
            .collect()
    };
    assert_eq!(points(&file).len(), 11 * 6);
    assert_eq!(points(&file), points(&sweep));
    assert_eq!(file["sweep"]["parameters"], serde_json::json!(["mass"]));
    assert_eq!(file["sweep"]["points"][2]["mass"], 0.5);
    assert!(file["study_file"]["text"]
        .as_str()
        .unwrap()
        .contains("[sweep]"));
}

#[test]
fn flags_override_the_file() {
    let example = studies("example.toml");
    let csv = naive_control(&["run", &example, "--format", "csv"]);
    assert!(csv.status.success());
    let text = String::from_utf8(csv.stdout).unwrap();
    assert!(
        text.starts_with("test,id,"),
        "{}",
        &text[..80.min(text.len())]
    );
    assert_eq!(text.lines().count(), 1 + 2 * 9 * 20);
    let set = json(&naive_control(&["run", &example, "--set", "pd.k1=2"]));
    assert_eq!(set["controllers"][0]["params"]["k1"], 2.0);
    let dry = naive_control(&["run", &example, "--dry-run"]);
    assert!(dry.status.success());
    assert!(String::from_utf8_lossy(&dry.stdout).starts_with("valid;"));
}

#[test]
fn a_bad_file_exits_2_with_the_key_and_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "[[controller]]\nid = \"pd\"\n[condition]\ndelay = -1\n",
            ":4: condition.delay:",
        ),
        (
            "[[controller]]\nname = \"mine\"\nmeasure = \"position\"\nstate_space = { d = [[1.0, 2.0]] }\n",
            ":4: controller[0].state_space.d:",
        ),
        ("[[controller]]\nid = \"pd\"\n[sweep]\nmass = [0.5, \"x\"]\n", ":4: sweep.mass[1]:"),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = naive_control(&["run", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{text}");
        assert!(out.stdout.is_empty());
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(expected), "{stderr} lacks {expected}");
    }
    let missing = naive_control(&["run", "no-such-study.toml"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no-such-study.toml"));
    let unknown = naive_control(&["run", &studies("example.toml"), "--set", "pid.ki=1"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("pid.ki"));
}
