//! Input the command line must refuse, or answer by the same rules as any other: a controller
//! named twice, a flag the command would ignore, a zero-size signal, a dry run asked for JSON,
//! numbers in messages, initial conditions beyond the divergence bound and a study file's syntax
//! error. Every run is bounded in wall-clock time: a hang fails the test.

mod common;

use common::run_within;
use serde_json::Value;
use std::time::Duration;

/// Refused with exit 2 and one line on stderr holding every one of `parts`, nothing on stdout.
fn refused(args: &[&str], parts: &[&str]) -> String {
    let output = run_within(args, Duration::from_secs(20));
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    for part in parts {
        assert!(stderr.contains(part), "{args:?}: no '{part}' in: {stderr}");
    }
    assert!(output.stdout.is_empty(), "{args:?} printed results");
    stderr
}

/// Succeeds within `limit`, and stdout is one JSON document.
fn json_of(args: &[&str], limit: Duration) -> Value {
    let output = run_within(args, limit);
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?}: not one JSON document ({e}): {}",
            String::from_utf8_lossy(&output.stdout)
        )
    })
}

fn study_file(dir: &tempfile::TempDir, name: &str, text: &[u8]) -> String {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn a_controller_named_twice_is_refused_by_every_command() {
    let twice = ["--controllers", "pd,pd"];
    let lines: [&[&str]; 6] = [
        &["nominal"],
        &["sweep", "mass"],
        &["margins"],
        &[
            "montecarlo",
            "--samples",
            "4",
            "--uncertain",
            "mass=uniform:0.5:2",
        ],
        &["worst-case", "--uncertain", "mass=uniform:0.5:2"],
        &["sweep", "delay", "--controllers", "csmc, pd ,csmc"],
    ];
    for (k, line) in lines.iter().enumerate() {
        let mut args: Vec<&str> = line.to_vec();
        if k < 5 {
            args.extend(twice);
        }
        args.push("--dry-run");
        let expected = if k < 5 {
            "malformed --controllers 'pd,pd': item 2 of 2, 'pd', repeats item 1"
        } else {
            "malformed --controllers 'csmc, pd ,csmc': item 3 of 3, 'csmc', repeats item 1"
        };
        refused(&args, &[expected]);
    }
}

#[test]
fn flags_a_command_would_ignore_are_refused() {
    refused(
        &["margins", "--tests", "mass", "--seed", "5", "--dry-run"],
        &["--seed '5'", "noise"],
    );
    // The noise test draws random numbers, so there the seed is taken.
    let output = run_within(
        &["margins", "--tests", "noise", "--seed", "5", "--dry-run"],
        Duration::from_secs(20),
    );
    assert_eq!(output.status.code(), Some(0));
    let box_ = ["--controllers", "pd", "--uncertain", "mass=uniform:0.5:2"];
    for (flag, value) in [("--budget", "50"), ("--seed", "3")] {
        let mut args = vec!["worst-case"];
        args.extend(box_);
        args.extend(["--at", "mass=1", flag, value, "--dry-run"]);
        refused(&args, &[&format!("{flag} '{value}'"), "--at"]);
    }
}

#[test]
fn a_worst_point_is_simulated_again_by_the_command_it_prints() {
    let limit = Duration::from_secs(120);
    let search = [
        "worst-case",
        "--controllers",
        "pd",
        "--uncertain",
        "mass=uniform:0.5:2",
        "--horizon",
        "20",
        "--dt",
        "0.01",
        "--budget",
        "12",
        "--seed",
        "3",
        "--format",
        "json",
    ];
    let found = json_of(&search, limit);
    assert_eq!(
        found["command"],
        format!("naive-control {}", search.join(" "))
    );
    let worst = &found["controllers"][0];
    let rerun = worst["rerun"].as_str().unwrap().to_string();
    assert!(
        !rerun.contains("--budget") && !rerun.contains("--seed"),
        "{rerun}"
    );
    let words: Vec<&str> = rerun.split(' ').skip(1).collect();
    let again = json_of(&words, limit);
    // The output of a point given names the point: running its command runs it again.
    assert_eq!(again["command"], rerun);
    let simulated = &again["controllers"][0];
    assert_eq!(simulated["point"], worst["point"]);
    assert_eq!(simulated["nast"], worst["nast"]);
    assert_eq!(simulated["rerun"], rerun);
}

#[test]
fn a_zero_size_signal_is_simulated_by_the_rules_of_every_size() {
    let limit = Duration::from_secs(60);
    let quick = ["--horizon", "20", "--dt", "0.01", "--format", "json"];
    let mut steps = vec![
        "sweep",
        "disturbance-step",
        "--controllers",
        "pd",
        "--values",
        "0,0.5",
    ];
    steps.extend(quick);
    let mut command = vec![
        "sweep",
        "command-step",
        "--controllers",
        "pd",
        "--amplitude",
        "0",
    ];
    command.extend(quick);
    for args in [steps, command] {
        let doc = json_of(&args, limit);
        let horizon = doc["horizon"].as_f64().unwrap();
        let points = doc["controllers"][0]["points"].as_array().unwrap();
        for point in points {
            assert!(point["max_steady_state_error"].is_number(), "{args:?}");
            for run in point["runs"].as_array().unwrap() {
                assert_eq!(run["end_time"].as_f64(), Some(horizon), "{args:?}: {run}");
                assert!(run["steady_state_error"].is_number(), "{args:?}: {run}");
            }
        }
    }
}

#[test]
fn a_dry_run_asked_for_json_prints_json() {
    let limit = Duration::from_secs(20);
    let dir = tempfile::tempdir().unwrap();
    let file = study_file(&dir, "pd.toml", b"[[controller]]\nid = \"pd\"\n");
    let lines: [&[&str]; 7] = [
        &["nominal", "--controllers", "pd"],
        &["sweep", "mass", "--controllers", "pd"],
        &["margins", "--controllers", "pd", "--tests", "mass"],
        &[
            "worst-case",
            "--controllers",
            "pd",
            "--uncertain",
            "mass=uniform:0.5:2",
        ],
        &["simulate", "--controller", "pd", "--q1", "1", "--q2", "0"],
        &["tune", "--controller", "pd"],
        &["run", &file],
    ];
    for line in lines {
        let mut args = line.to_vec();
        args.extend(["--dry-run", "--format", "json"]);
        let verdict = json_of(&args, limit);
        assert_eq!(verdict["valid"], true, "{args:?}");
        assert!(verdict["steps"].as_f64().unwrap() > 0.0, "{args:?}");
        assert_eq!(verdict["max_steps"].as_f64(), Some(1e11), "{args:?}");
        assert_eq!(
            verdict["max_memory_bytes"].as_f64(),
            Some(8.0 * 1024.0 * 1024.0 * 1024.0),
            "{args:?}"
        );
    }
    // Ten runs (the other ten are mirror images) of horizon/dt = 200 000 steps each.
    let nominal = json_of(
        &[
            "nominal",
            "--controllers",
            "pd",
            "--dry-run",
            "--format",
            "json",
        ],
        limit,
    );
    assert_eq!(nominal["steps"].as_f64(), Some(10.0 * 200.0 / 0.001));
    let text = run_within(
        &[
            "nominal",
            "--controllers",
            "pd",
            "--dry-run",
            "--format",
            "table",
        ],
        limit,
    );
    assert!(String::from_utf8_lossy(&text.stdout).starts_with("valid; "));
}

#[test]
fn numbers_in_messages_are_in_shortest_form() {
    let stderr = refused(
        &["nominal", "--controllers", "pd", "--horizon", "1e-9"],
        &["--dt = 0.001 is out of range: at most the horizon (1e-9 s)"],
    );
    assert!(!stderr.contains("0.000000001"), "{stderr}");
    let stderr = refused(
        &["nominal", "--controllers", "pd", "--horizon", "5e-324"],
        &["(5e-324 s)"],
    );
    assert!(stderr.len() < 120, "{stderr}");
    let stderr = refused(
        &[
            "simulate",
            "--controller",
            "pd",
            "--q1",
            "1e308",
            "--q2",
            "0",
        ],
        &["--q1 = 1e308", "|(1e308, 0)|"],
    );
    assert!(stderr.len() < 220, "{stderr}");
    // The summary line of a run that was simulated.
    let output = run_within(
        &[
            "simulate",
            "--controller",
            "pd",
            "--q1",
            "2.5e-7",
            "--q2",
            "-1e-5",
            "--horizon",
            "1",
            "--dt",
            "0.01",
        ],
        Duration::from_secs(20),
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(stderr.starts_with("pd from (2.5e-7, -1e-5): "), "{stderr}");
}

#[test]
fn initial_conditions_beyond_the_divergence_bound_are_refused() {
    let bound = "beyond the divergence bound 1e6";
    refused(
        &[
            "simulate",
            "--controller",
            "pd",
            "--q1",
            "1e20",
            "--q2",
            "0",
        ],
        &["--q1 = 1e20 is out of range", bound],
    );
    refused(
        &[
            "simulate",
            "--controller",
            "pd",
            "--q1",
            "3",
            "--q2",
            "-2e6",
        ],
        &["--q2 = -2e6 is out of range", bound],
    );
    let dir = tempfile::tempdir().unwrap();
    let file = study_file(
        &dir,
        "far.toml",
        b"[[controller]]\nid = \"pd\"\n\n[initial_conditions]\npoints = [[1e300, 0.0]]\n",
    );
    refused(
        &["run", &file, "--dry-run"],
        &["far.toml:5: initial_conditions.points[0]: ", bound],
    );
}

#[test]
fn a_nul_byte_in_a_study_file_is_refused_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    let file = study_file(
        &dir,
        "nul.toml",
        b"[[controller]]\nid = \"pd\"\n\n[simulation]\ndt = 0.01\nhorizon = 20.0\n# \0\n",
    );
    let stderr = refused(&["run", &file, "--dry-run"], &["nul.toml:7: (syntax): "]);
    assert!(stderr.contains("U+0000"), "{stderr}");
}
