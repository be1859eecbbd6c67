//! End-to-end tests of the `naive-control` binary: output contracts (conventions §6), study files
//! (`run`, conventions §6.6) and exit codes.

mod common;

use common::run_within;
use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};
use std::time::Duration;

/// The binary run with `args`; a run that has not ended after ten minutes (the longest here is
/// a rough `reproduce`) is a hang, and fails the test.
fn naive_control(args: &[&str]) -> Output {
    run_within(args, Duration::from_secs(600))
}

fn stdout_json(output: &Output) -> Value {
    assert!(
        output.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("stdout is one JSON document")
}

/// Check a study's JSON against its contract (conventions §6.3–§6.4, the shape scripts rely
/// on): the top-level fields, every controller's points and runs with their types, the outcome
/// names, and that `settled` and `nast` agree with the runs.
fn assert_conforms_to_spec(json: &[u8]) {
    let doc: Value = serde_json::from_slice(json).expect("one JSON document");
    let number = |v: &Value, at: &str| {
        assert!(v.is_number(), "{at}: {v} is not a number");
        assert!(v.as_f64().unwrap().is_finite(), "{at}: non-finite number");
    };
    let number_or_null = |v: &Value, at: &str| {
        if !v.is_null() {
            number(v, at);
        }
    };
    let field = |obj: &Value, key: &str, at: &str| -> Value {
        obj.get(key)
            .cloned()
            .unwrap_or_else(|| panic!("{at}: missing '{key}'"))
    };
    assert!(field(&doc, "test", "$").is_string());
    assert!(field(&doc, "version", "$").is_string());
    number(&field(&doc, "dt", "$"), "$.dt");
    number(&field(&doc, "horizon", "$"), "$.horizon");
    let controllers = field(&doc, "controllers", "$");
    for (i, c) in controllers
        .as_array()
        .expect("controllers")
        .iter()
        .enumerate()
    {
        let at = format!("$.controllers[{i}]");
        assert!(field(c, "id", &at).is_string(), "{at}.id");
        for (j, p) in field(c, "points", &at)
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
        {
            let at = format!("{at}.points[{j}]");
            for key in ["value", "nast", "max_energy"] {
                number_or_null(&field(p, key, &at), &format!("{at}.{key}"));
            }
            let settled = field(p, "settled", &at).as_u64().expect("settled count");
            assert!(field(p, "diverged", &at).is_u64(), "{at}.diverged");
            let runs = field(p, "runs", &at);
            let runs = runs.as_array().expect("runs");
            let mut settled_runs = 0;
            let mut asts = Vec::new();
            for (k, r) in runs.iter().enumerate() {
                let at = format!("{at}.runs[{k}]");
                number(&field(r, "q10", &at), &at);
                number(&field(r, "q20", &at), &at);
                for key in ["ast", "energy", "peak_u", "chattering"] {
                    number_or_null(&field(r, key, &at), &format!("{at}.{key}"));
                }
                let outcome = field(r, "outcome", &at);
                let outcome = outcome.as_str().expect("outcome is text");
                assert!(
                    ["settled", "not_settled", "diverged"].contains(&outcome),
                    "{at}.outcome: '{outcome}'"
                );
                let ast = r["ast"].as_f64();
                if outcome == "settled" {
                    settled_runs += 1;
                    assert!(ast.is_some(), "{at}: settled without an ast");
                }
                asts.push(ast);
            }
            if !runs.is_empty() {
                assert_eq!(settled, settled_runs, "{at}.settled");
                if let Some(nast) = p["nast"].as_f64() {
                    let worst = asts
                        .iter()
                        .map(|a| a.expect("every run settled when nast is given"))
                        .fold(f64::NEG_INFINITY, f64::max);
                    assert!(
                        (worst - nast).abs() <= 1e-9,
                        "{at}.nast is not the runs' maximum"
                    );
                }
            }
        }
    }
}

/// Every case exits 2 before printing anything, with a message naming what is wrong.
fn assert_refused(cases: &[(&[&str], &str)]) {
    for (args, name) in cases {
        let output = naive_control(args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(name),
            "{args:?}: message does not name '{name}': {stderr}"
        );
        assert!(output.stdout.is_empty(), "{args:?} printed results");
    }
}

#[test]
fn nominal_json_follows_the_spec() {
    let output = naive_control(&[
        "nominal",
        "--controllers",
        "pd,trap-door,universal",
        "--horizon",
        "100",
        "--format",
        "json",
    ]);
    let doc = stdout_json(&output);
    assert_eq!(doc["test"], "nominal");
    assert_eq!(doc["dt"], 0.001);
    assert_eq!(doc["horizon"], 100.0);
    assert!(doc["version"].is_string());
    let controllers = doc["controllers"].as_array().unwrap();
    let ids: Vec<&str> = controllers
        .iter()
        .map(|c| c["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["pd", "trap-door", "universal"]);
    for c in controllers {
        let points = c["points"].as_array().unwrap();
        assert_eq!(points.len(), 1);
        let point = &points[0];
        assert!(point["value"].is_null());
        let runs = point["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 20);
        let settled = runs.iter().filter(|r| r["outcome"] == "settled").count();
        assert_eq!(point["settled"].as_u64().unwrap() as usize, settled);
        for r in runs {
            for key in ["q10", "q20", "peak_u", "chattering"] {
                assert!(r[key].is_number(), "{key} in {r}");
            }
            assert!(
                ["settled", "not_settled", "diverged"].contains(&r["outcome"].as_str().unwrap())
            );
            assert_eq!(r["ast"].is_null(), r["outcome"] != "settled");
        }
        if settled == 20 {
            let max_ast = runs
                .iter()
                .map(|r| r["ast"].as_f64().unwrap())
                .fold(0.0, f64::max);
            assert_eq!(point["nast"].as_f64().unwrap(), max_ast);
        } else {
            assert!(point["nast"].is_null());
        }
    }
    // PD settles from every initial condition; the universal controller from none.
    assert_eq!(controllers[0]["points"][0]["settled"], 20);
    assert_eq!(controllers[2]["points"][0]["settled"], 0);

    assert_conforms_to_spec(&output.stdout);
}

#[test]
fn set_overrides_change_the_result() {
    let base = stdout_json(&naive_control(&[
        "nominal",
        "--controllers",
        "pd",
        "--format",
        "json",
    ]));
    let tuned = stdout_json(&naive_control(&[
        "nominal",
        "--controllers",
        "pd",
        "--set",
        "pd.k2=2",
        "--format",
        "json",
    ]));
    assert_eq!(tuned["controllers"][0]["params"]["k2"], 2.0);
    assert_ne!(
        base["controllers"][0]["points"][0]["nast"],
        tuned["controllers"][0]["points"][0]["nast"]
    );
}

#[test]
fn bad_input_exits_2_with_one_message_naming_it() {
    let cases: &[(&[&str], &str)] = &[
        (&["nominal", "--set", "pd.k9=1"], "k9"),
        (&["nominal", "--set", "pd.k1=-1"], "pd.k1"),
        (&["nominal", "--set", "pd.k1=abc"], "pd.k1=abc"),
        (&["nominal", "--set", "pd.k1"], "pd.k1"),
        (&["nominal", "--set", "nope.k1=1"], "nope"),
        (
            &["nominal", "--controllers", "pd", "--set", "csmc.eps=0.3"],
            "csmc",
        ),
        (&["nominal", "--controllers", "pd,nope"], "nope"),
        (
            &["nominal", "--set", "saturation.eps=0.6"],
            "saturation.eps",
        ),
        (
            &["nominal", "--set", "homogeneous.alpha=1"],
            "homogeneous.alpha",
        ),
        (&["nominal", "--set", "trap-door.n=0.5"], "trap-door.n"),
        (&["nominal", "--dt", "0"], "dt"),
        (&["nominal", "--dt", "fast"], "--dt"),
        (&["nominal", "--horizon", "-5"], "horizon"),
        (
            &["simulate", "--controller", "nope", "--q1", "1", "--q2", "0"],
            "nope",
        ),
        (
            &["simulate", "--controller", "pd", "--q1", "x", "--q2", "0"],
            "--q1",
        ),
        (&["nominal", "--format", "xml"], "xml"),
    ];
    assert_refused(cases);
}

#[test]
fn list_names_all_twenty_with_their_ranges() {
    let doc = stdout_json(&naive_control(&["list", "--format", "json"]));
    let controllers = doc["controllers"].as_array().unwrap();
    // the paper's thirteen and the seven integral-augmented laws
    assert_eq!(controllers.len(), 20);
    assert!(controllers.iter().any(|c| c["id"] == "homogeneous-3"));
    let saturation = controllers
        .iter()
        .find(|c| c["id"] == "saturation")
        .unwrap();
    assert_eq!(saturation["properties"]["umax_choosable"], true);
    assert!(saturation["params"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p["name"] == "eps"));
    let table = naive_control(&["list", "--format", "table"]);
    assert!(String::from_utf8_lossy(&table.stdout).contains("trap-door"));
}

#[test]
fn simulate_prints_the_trajectory_and_draws_it() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("pd.svg");
    let output = naive_control(&[
        "simulate",
        "--controller",
        "lqg-of",
        "--q1",
        "-2",
        "--q2",
        "1",
        "--horizon",
        "20",
        "--every",
        "100",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8(output.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "t,q1,q2,xc1,xc2,u,u_applied");
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(&first[..3], &[0.0, -2.0, 1.0]);
    assert!(text.lines().count() > 150);
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(drawn.starts_with("<svg") && drawn.contains("q1 (position)"));

    let json = stdout_json(&naive_control(&[
        "simulate",
        "--controller",
        "pd",
        "--q1",
        "5",
        "--q2",
        "0",
        "--format",
        "json",
    ]));
    assert_eq!(json["outcome"], "settled");
    let t = json["samples"]["t"].as_array().unwrap();
    assert_eq!(
        t.len(),
        json["samples"]["u_applied"].as_array().unwrap().len()
    );
    assert!(json["samples"]["u_applied"]
        .as_array()
        .unwrap()
        .iter()
        .all(|u| u.as_f64().unwrap().abs() <= 1.0));
}

#[test]
fn reproduce_writes_table1_and_the_phase_portraits() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let output = naive_control(&[
        "reproduce",
        "--out",
        out.to_str().unwrap(),
        "--dt",
        "0.005",
        "--horizon",
        "120",
        "--tune-budget",
        "30",
        "--margin-tol",
        "0.1",
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    for file in [
        "table1.md",
        "table1.json",
        "nominal.json",
        "index.md",
        "index.html",
        "fig1-phase-portraits.svg",
        "fig2-phase-portraits.svg",
        "fig3-phase-portraits.svg",
        "tuning.md",
        "tuning.json",
    ] {
        assert!(out.join(file).exists(), "{file} missing");
    }
    let table: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("table1.json")).unwrap()).unwrap();
    assert_eq!(table["rows"].as_array().unwrap().len(), 13);
    let md = std::fs::read_to_string(out.join("table1.md")).unwrap();
    assert!(md.contains("NAST ours") && md.contains("NAST paper"));
    // the web page shows the numbers of the Markdown: one source
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    for row in table["rows"].as_array().unwrap().iter().take(4) {
        let nast = format!("{:.2}", row["nast"].as_f64().unwrap());
        let energy = format!("{:.2}", row["max_energy"].as_f64().unwrap());
        for shown in [&nast, &energy] {
            assert!(
                md.contains(&format!("| {shown}")),
                "table1.md lacks {shown}"
            );
            assert!(
                page.contains(&format!(">{shown}")),
                "index.html lacks {shown}"
            );
        }
    }
    assert!(String::from_utf8_lossy(&output.stdout).contains("Table 1"));
    let margins = std::fs::read_to_string(out.join("margins.md")).unwrap();
    assert!(margins.contains("10 %"), "the tolerance used is stated");
    let refused = naive_control(&["reproduce", "--margin-tol", "0.7", "--out", "unused"]);
    assert_eq!(refused.status.code(), Some(2));
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(
        message.contains("--margin-tol") && message.contains("0.7"),
        "{message}"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn config_file_overrides_and_set_wins() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("tuning.toml");
    std::fs::write(&config, "[pd]\nk1 = 2\nk2 = 1.5\n").unwrap();
    let doc = stdout_json(&naive_control(&[
        "nominal",
        "--controllers",
        "pd",
        "--config",
        config.to_str().unwrap(),
        "--set",
        "pd.k2=2",
        "--horizon",
        "100",
        "--format",
        "json",
    ]));
    assert_eq!(doc["controllers"][0]["params"]["k1"], 2.0);
    assert_eq!(doc["controllers"][0]["params"]["k2"], 2.0);
    let missing = naive_control(&["nominal", "--config", "/nonexistent/tuning.toml"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/tuning.toml"));
    std::fs::write(&config, "[pd]\nk1 = -1\n").unwrap();
    let bad = naive_control(&["nominal", "--config", config.to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("pd.k1"));
}

#[test]
fn sweep_json_follows_the_spec_with_one_point_per_value() {
    let output = naive_control(&[
        "sweep",
        "mass",
        "--controllers",
        "pd,csmc",
        "--values",
        "0.5,2",
        "--horizon",
        "120",
        "--format",
        "json",
    ]);
    let doc = stdout_json(&output);
    assert_eq!(doc["test"], "mass");
    assert_eq!(doc["parameter"], "m");
    for c in doc["controllers"].as_array().unwrap() {
        let values: Vec<f64> = c["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["value"].as_f64().unwrap())
            .collect();
        assert_eq!(values, [0.5, 2.0]);
    }
    assert_conforms_to_spec(&output.stdout);
    let appendage = stdout_json(&naive_control(&[
        "sweep",
        "appendage",
        "--controllers",
        "pd",
        "--values",
        "4",
        "--m0",
        "0.2,0.5",
        "--horizon",
        "100",
        "--format",
        "json",
    ]));
    let points = appendage["controllers"][0]["points"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    assert_eq!(points[1]["family"]["m0"], 0.5);
}

#[test]
fn sweep_bad_input_exits_2_naming_it() {
    let cases: &[(&[&str], &str)] = &[
        (&["sweep", "delay", "--values", "-0.1"], "delay"),
        (&["sweep", "mass", "--values", "0"], "mass"),
        (&["sweep", "backlash", "--values", "-0.02"], "backlash"),
        (&["sweep", "dead-zone", "--values", "-1"], "dead-zone"),
        (&["sweep", "mass", "--values", ","], "--values"),
        (&["sweep", "wobble"], "wobble"),
        (&["sweep", "mass", "--m0", "0.2"], "--m0"),
        (&["sweep", "noise", "--seed", "-3"], "--seed"),
        (&["sweep", "relay", "--values", "1"], "relay"),
        (
            &["sweep", "disturbance-sine", "--frequency", "0"],
            "frequency",
        ),
        (&["sweep", "command-sine", "--frequency", "-1"], "frequency"),
        (&["sweep", "disturbance-step", "--values", "inf"], "inf"),
        (
            &["sweep", "command-sine", "--amplitude", "nan"],
            "--amplitude",
        ),
        (&["sweep", "command-step", "--values", "1"], "command-step"),
        (&["nominal", "--integrator", "-1"], "--integrator"),
        (
            &["sweep", "disturbance-step", "--integrator", "-0.5"],
            "--integrator",
        ),
    ];
    assert_refused(cases);
}

#[test]
fn tune_pd_beats_its_baseline_and_nominal_set_reproduces_its_nast_exactly() {
    let output = naive_control(&[
        "tune",
        "--controller",
        "pd",
        "--seed",
        "1",
        "--format",
        "json",
    ]);
    let tuned = stdout_json(&output);
    for key in [
        "id",
        "objective",
        "params",
        "nast",
        "baseline_nast",
        "baseline_params",
        "evaluations",
    ] {
        assert!(tuned.get(key).is_some(), "missing {key}");
    }
    assert_eq!(tuned["id"], "pd");
    assert_eq!(tuned["objective"], "nominal");
    let nast = tuned["nast"].as_f64().unwrap();
    // the baseline is our run of the nominal gains, not the paper's Table 1
    let baseline = tuned["baseline_nast"].as_f64().unwrap();
    assert!(nast < baseline, "tuned {nast} vs baseline {baseline}");
    assert_eq!(tuned["baseline_params"]["k1"], 1.0);
    assert!(tuned["evaluations"].as_u64().unwrap() <= 300);

    let mut args = vec!["nominal", "--controllers", "pd", "--format", "json"];
    let sets: Vec<String> = tuned["set_args"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect();
    assert_eq!(sets.len(), 2, "{sets:?}");
    for s in &sets {
        args.push("--set");
        args.push(s);
    }
    let nominal = stdout_json(&naive_control(&args));
    let again = nominal["controllers"][0]["points"][0]["nast"]
        .as_f64()
        .unwrap();
    assert_eq!(again.to_bits(), nast.to_bits(), "{again} vs {nast}");
}

#[test]
fn tune_all_writes_the_tuning_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tuned");
    let output = naive_control(&[
        "tune",
        "--all",
        "--budget",
        "30",
        "--dt",
        "0.01",
        "--horizon",
        "80",
        "--out",
        out.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let all = stdout_json(&output);
    assert_eq!(all.as_array().unwrap().len(), 20);
    let report: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("tuning.json")).unwrap()).unwrap();
    assert_eq!(report["controllers"].as_array().unwrap().len(), 20);
    let md = std::fs::read_to_string(out.join("tuning.md")).unwrap();
    assert!(md.contains("| `pd` |") && md.contains("naive-control nominal --controllers pd"));
}

#[test]
fn tune_bad_input_exits_2_naming_it() {
    let cases: &[(&[&str], &str)] = &[
        (&["tune", "--controller", "nope"], "nope"),
        (&["tune", "--controller", "pd", "--params", "zz"], "zz"),
        (
            &["tune", "--controller", "saturation", "--params", "umax"],
            "umax",
        ),
        (&["tune", "--controller", "pd", "--params", "m"], "m"),
        (&["tune", "--controller", "pd", "--budget", "3"], "budget"),
        (
            &["tune", "--controller", "pd", "--budget", "many"],
            "--budget",
        ),
        (&["tune", "--controller", "pd", "--seed", "-1"], "--seed"),
        (
            &["tune", "--controller", "pd", "--set", "csmc.eps=0.3"],
            "csmc",
        ),
        (
            &["tune", "--controller", "pd", "--set", "pd.k1=-2"],
            "pd.k1",
        ),
        (
            &["tune", "--controller", "pd", "--objective", "fast"],
            "fast",
        ),
        (&["tune"], "--controller"),
        (
            &["tune", "--controller", "pd", "--max-chattering", "-1"],
            "--max-chattering = -1 is out of range",
        ),
        (
            &["tune", "--controller", "pd", "--max-chattering", "lots"],
            "--max-chattering",
        ),
        (
            &[
                "tune",
                "--controller",
                "pd",
                "--objective",
                "integrator",
                "--max-chattering",
                "5",
            ],
            "--max-chattering",
        ),
        (
            &["tune", "--controller", "pd", "--integrator", "0.1"],
            "--integrator",
        ),
        (&["tune", "--all", "--objective", "integrator"], "--all"),
        (
            &[
                "tune",
                "--controller",
                "pd",
                "--objective",
                "integrator",
                "--params",
                "k1",
            ],
            "--params",
        ),
        (
            &[
                "tune",
                "--controller",
                "pd",
                "--objective",
                "integrator",
                "--integrator",
                "0",
            ],
            "integrator",
        ),
        (
            &[
                "tune",
                "--controller",
                "pd",
                "--objective",
                "integrator",
                "--integrator",
                "-1",
            ],
            "integrator",
        ),
        (
            &[
                "tune",
                "--controller",
                "pd",
                "--objective",
                "integrator",
                "--budget",
                "5",
            ],
            "budget",
        ),
        (
            &[
                "tune",
                "--controller",
                "pd",
                "--objective",
                "integrator",
                "--set",
                "csmc.eps=0.3",
            ],
            "csmc",
        ),
    ];
    assert_refused(cases);
}

#[test]
fn disturbance_and_command_sweeps_report_errors_and_step_figures() {
    let output = naive_control(&[
        "sweep",
        "disturbance-step",
        "--controllers",
        "pd,pid",
        "--values",
        "0.25",
        "--horizon",
        "100",
        "--format",
        "json",
    ]);
    assert_conforms_to_spec(&output.stdout);
    let doc = stdout_json(&output);
    let pd = &doc["controllers"][0]["points"][0];
    let e = pd["max_steady_state_error"].as_f64().unwrap();
    assert!((e - 0.25).abs() < 1e-3, "PD keeps d/k1 = 0.25: {e}");
    let output = naive_control(&[
        "sweep",
        "command-step",
        "--controllers",
        "pd",
        "--integrator",
        "0",
        "--format",
        "json",
    ]);
    assert_conforms_to_spec(&output.stdout);
    let doc = stdout_json(&output);
    let run = &doc["controllers"][0]["points"][0]["runs"][0];
    assert_eq!(doc["controllers"][0]["integrator"], 0.0);
    for key in ["RiseTime", "Overshoot", "PeakTime", "SettlingTime"] {
        assert!(run["step_info"][key].as_f64().is_some(), "{key}");
    }
    assert!(run["steady_state_error"].as_f64().unwrap() < 1e-6);
}

/// A study file of the repository's `studies/` folder.
fn studies(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../studies")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn the_mass_file_gives_the_runs_of_sweep_mass() {
    let file = stdout_json(&naive_control(&[
        "run",
        &studies("paper/mass.toml"),
        "--format",
        "json",
    ]));
    let sweep = stdout_json(&naive_control(&["sweep", "mass", "--format", "json"]));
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
    let set = stdout_json(&naive_control(&["run", &example, "--set", "pd.k1=2"]));
    assert_eq!(set["controllers"][0]["params"]["k1"], 2.0);
    // The file asks for JSON ([output] format = "json"): so does its dry run's verdict.
    let dry = stdout_json(&naive_control(&["run", &example, "--dry-run"]));
    assert_eq!(dry["valid"], true);
    let dry = naive_control(&["run", &example, "--dry-run", "--format", "table"]);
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

/// The one line `args` print on stderr, refused with exit 2 before any output.
fn refusal_line(args: &[&str]) -> String {
    let out = naive_control(args);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?} printed results");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    stderr.trim_end().to_string()
}

#[test]
fn a_files_uncertain_key_is_blamed_by_file_line_and_key_and_arguments_by_flag() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("box.toml");
    std::fs::write(
        &file,
        "[simulation]\ndt = 0.01\n\n[[controller]]\nid = \"pd\"\n\n[uncertain]\n\
         mass = { uniform = [0.5, 2.0] }\ndelay = { uniform = [0.001, 0.3] }\n",
    )
    .unwrap();
    let path = file.to_str().unwrap();
    let expected = format!(
        "error: {path}:9: uncertain.delay: at 0.001: delay tau = 0.001 is out of range: 0, or \
         at least the step dt = 0.01 s"
    );
    for job in ["montecarlo", "worst-case"] {
        let mut args = vec![job, path];
        if job == "montecarlo" {
            args.extend(["--samples", "3"]);
        }
        assert_eq!(refusal_line(&args), expected);
    }
    assert_eq!(
        refusal_line(&[
            "montecarlo",
            "--samples",
            "3",
            "--uncertain",
            "mass=uniform:-1:2",
        ]),
        "error: malformed --uncertain 'mass = uniform [-1, 2]': at -1: mass = -1 is out of \
         range: (0, inf): the true mass must be positive"
    );
    assert_eq!(
        refusal_line(&[
            "montecarlo",
            "--samples",
            "3000000000",
            "--uncertain",
            "mass=uniform:1:2",
        ]),
        "error: --samples = 3e9 is out of range: 1 to 100000000"
    );
    let example = studies("example.toml");
    let tuned = refusal_line(&["tune", "--study", &example, "--controller", "nope"]);
    assert!(
        tuned.starts_with("error: malformed --controller 'nope': the study file "),
        "{tuned}"
    );
}

#[test]
fn run_draws_the_figures_and_tune_tunes_a_law_of_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("grid.toml");
    std::fs::write(
        &file,
        "[simulation]\ndt = 0.01\nhorizon = 60.0\n\
         [initial_conditions]\ncircle = { radius = 5.0, count = 6 }\n\
         [[controller]]\nid = \"pd\"\n\
         [[controller]]\nname = \"mine\"\nmeasure = \"full-state\"\n\
         state_space = { d = [[-1.0, -1.25]] }\n\
         tune = { \"d[0][0]\" = [-4.0, -0.1], \"d[0][1]\" = [-4.0, -0.1] }\n\
         [sweep]\nmass = [0.5, 1.0]\ndelay = [0.0, 0.1]\n",
    )
    .unwrap();
    let file = file.to_str().unwrap();
    let figures = dir.path().join("figs");
    let out = naive_control(&["run", file, "--figures", figures.to_str().unwrap()]);
    let doc = stdout_json(&out);
    assert_eq!(doc["sweep"]["points"].as_array().unwrap().len(), 4);
    let svg = std::fs::read_to_string(figures.join("nast-heat-map.svg")).unwrap();
    let nast = doc["controllers"][1]["points"][3]["nast"].as_f64().unwrap();
    assert!(
        svg.contains(&format!("\n{nast:.1}\n")),
        "the heat map lacks {nast:.1}"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("nast-heat-map.svg"));

    let tuned = stdout_json(&naive_control(&[
        "tune",
        "--study",
        file,
        "--controller",
        "mine",
        "--budget",
        "40",
        "--format",
        "json",
    ]));
    assert_eq!(tuned["id"], "mine");
    assert_eq!(tuned["free"], serde_json::json!(["d[0][0]", "d[0][1]"]));
    let set_args: Vec<String> = tuned["set_args"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap().to_string())
        .collect();
    assert!(!set_args.is_empty() && set_args.iter().all(|a| a.starts_with("mine.d[0][")));
    // the tuned values go back into the file's study with --set
    let mut args = vec!["run", file];
    for arg in &set_args {
        args.extend(["--set", arg.as_str()]);
    }
    let again = stdout_json(&naive_control(&args));
    assert_eq!(
        again["controllers"][1]["params"]["d[0][0]"],
        tuned["params"]["d[0][0]"]
    );

    assert_refused(&[
        (
            &["tune", "--study", file, "--controller", "nobody"],
            "nobody",
        ),
        (
            &[
                "tune",
                "--study",
                file,
                "--controller",
                "mine",
                "--dt",
                "0.1",
            ],
            "--dt",
        ),
        (
            &["run", file, "--figures", "no-such-folder/figs"],
            "--figures",
        ),
        (&["run", file, "--set", "mine.e[0][0]=1"], "e[0][0]"),
        (&["run", file, "--max-steps", "10"], "simulation.dt"),
    ]);
}

#[test]
fn margins_are_bracketed_and_printed_as_json_and_markdown() {
    let quick = ["--dt", "0.01", "--horizon", "60"];
    let mut args = vec![
        "margins",
        "--controllers",
        "pd",
        "--tests",
        "delay,rate-limit",
    ];
    args.extend(quick);
    args.extend(["--format", "json"]);
    let doc = stdout_json(&naive_control(&args));
    assert_eq!(doc["dt"], 0.01);
    let margins = doc["controllers"][0]["margins"].as_array().unwrap();
    let labels: Vec<&str> = margins
        .iter()
        .map(|m| m["side"]["label"].as_str().unwrap())
        .collect();
    assert_eq!(labels, ["τ*", "R*"]);
    for m in margins {
        assert_eq!(m["bound"], "found", "{m}");
        let (margin, failure) = (
            m["margin"].as_f64().unwrap(),
            m["first_failure"].as_f64().unwrap(),
        );
        assert!(margin > 0.0 && failure > 0.0 && margin != failure, "{m}");
        assert!(m["witness"].as_array().is_some_and(|w| w.len() == 2), "{m}");
        assert!(m["at_90"]["nast"].as_f64().is_some(), "{m}");
    }
    // the delay margin is a sweep's boundary: all settle at it, not all at the first failure
    let sweep = |tau: f64| {
        let value = tau.to_string();
        let mut args = vec!["sweep", "delay", "--controllers", "pd", "--values", &value];
        args.extend(quick);
        args.extend(["--format", "json"]);
        stdout_json(&naive_control(&args))["controllers"][0]["points"][0]["settled"]
            .as_u64()
            .unwrap()
    };
    assert_eq!(sweep(margins[0]["margin"].as_f64().unwrap()), 20);
    assert!(sweep(margins[0]["first_failure"].as_f64().unwrap()) < 20);
    let mut args = vec!["margins", "--controllers", "pd", "--tests", "backlash"];
    args.extend(quick);
    args.extend(["--format", "markdown"]);
    let output = naive_control(&args);
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(
        text.starts_with("# Margins") && text.contains("| `pd` |"),
        "{text}"
    );
}

#[test]
fn margins_bad_input_exits_2_naming_it() {
    let file = tempfile::NamedTempFile::new().unwrap();
    std::fs::write(
        file.path(),
        "[[controller]]\nid = \"pd\"\n[condition]\ndelay = 0.1\n",
    )
    .unwrap();
    let path = file.path().to_str().unwrap().to_string();
    let cases: &[(&[&str], &str)] = &[
        (&["margins", "--tests", "relay"], "--tests"),
        (&["margins", "--tests", "command-step"], "--tests"),
        (&["margins", "--tests", "mass,mass"], "--tests"),
        (&["margins", "--tests", "wobble"], "wobble"),
        (&["margins", "--tol", "0"], "--tol"),
        (&["margins", "--tol", "nan"], "--tol"),
        (&["margins", "--m0", "0.2", "--tests", "mass"], "--m0"),
        (&["margins", "--m0", "-1"], "--m0"),
        (&["margins", "--controllers", "nope"], "nope"),
        (&["margins", "--study", &path], "[condition]"),
        (&["margins", "--study", &path, "--dt", "0.01"], "--dt"),
    ];
    assert_refused(cases);
}

fn as_str(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// The arguments of a quick Monte Carlo of `samples` samples.
fn quick_montecarlo(samples: &str) -> Vec<String> {
    [
        "montecarlo",
        "--samples",
        samples,
        "--seed",
        "11",
        "--controllers",
        "pd,homogeneous",
        "--uncertain",
        "mass=log-uniform:0.5:2",
        "--uncertain",
        "delay=uniform:0.01:0.4",
        "--uncertain",
        "noise.sigma=normal:0.01:0.01:0:0.05",
        "--dt",
        "0.01",
        "--horizon",
        "60",
    ]
    .map(String::from)
    .to_vec()
}

#[test]
fn montecarlo_shards_merge_into_the_unsharded_output_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let args = quick_montecarlo("40");
    let whole = naive_control(&as_str(&args));
    assert!(
        whole.status.success(),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );
    let lines: Vec<&str> = std::str::from_utf8(&whole.stdout)
        .unwrap()
        .lines()
        .collect();
    assert_eq!(lines.len(), 42, "header, 40 samples, summary");
    let summary: Value = serde_json::from_str(lines[41]).unwrap();
    let samples: Vec<Value> = lines[1..41]
        .iter()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    for (j, c) in summary["summary"].as_array().unwrap().iter().enumerate() {
        let (settled, count) = (
            c["settled"].as_u64().unwrap(),
            c["samples"].as_u64().unwrap(),
        );
        assert_eq!(count, 40);
        // the count is the samples' own
        let counted = samples
            .iter()
            .filter(|s| {
                assert_eq!(s["controllers"][j]["id"], c["id"]);
                s["controllers"][j]["settled"].as_bool().unwrap()
            })
            .count();
        assert_eq!(settled, counted as u64, "{c}");
        // The 95 % Wilson score interval in closed form, z the normal's 0.975 quantile:
        // (k + z²/2 ± z·√(k(n − k)/n + z²/4)) / (n + z²).
        let (k, n, z) = (settled as f64, 40.0, 1.959_963_984_540_054_f64);
        let centre = (k + z * z / 2.0) / (n + z * z);
        let half = z * (k * (n - k) / n + z * z / 4.0).sqrt() / (n + z * z);
        let [lo, hi] = [0, 1].map(|i| c["wilson_95"][i].as_f64().unwrap());
        assert!((lo - (centre - half)).abs() < 1e-12, "{c}: lo {lo}");
        assert!((hi - (centre + half)).abs() < 1e-12, "{c}: hi {hi}");
        assert_eq!(c["probability"].as_f64().unwrap(), k / n);
        // the worst sample, re-run alone, is the line the study printed
        let k = c["worst_sample"].as_u64().unwrap();
        let rerun: Vec<String> = c["rerun"]
            .as_str()
            .unwrap()
            .split(' ')
            .skip(1)
            .map(String::from)
            .collect();
        let again = naive_control(&as_str(&rerun));
        assert!(again.status.success());
        assert_eq!(
            std::str::from_utf8(&again.stdout).unwrap().trim_end(),
            lines[1 + k as usize]
        );
    }
    for n in [1, 3, 7] {
        let mut parts = Vec::new();
        for i in (0..n).rev() {
            let mut sharded = args.clone();
            sharded.extend(["--shard".to_string(), format!("{i}/{n}")]);
            let part = naive_control(&as_str(&sharded));
            assert!(part.status.success());
            let path = dir.path().join(format!("part-{i}-of-{n}.jsonl"));
            std::fs::write(&path, &part.stdout).unwrap();
            parts.push(path.to_str().unwrap().to_string());
        }
        let out = dir.path().join(format!("merged-{n}.jsonl"));
        let mut merge = vec!["merge".to_string(), out.to_str().unwrap().to_string()];
        merge.extend(parts.iter().cloned());
        let merged = naive_control(&as_str(&merge));
        assert!(
            merged.status.success(),
            "{}",
            String::from_utf8_lossy(&merged.stderr)
        );
        assert!(std::fs::read(&out).unwrap() == whole.stdout, "{n} shards");
        if n == 7 {
            // the same shards, one process each, two at a time, by the repository's script
            let script = concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../deploy/montecarlo-local.sh"
            );
            let out = dir.path().join("local.jsonl");
            let status = Command::new("bash")
                .arg(script)
                .arg(&out)
                .args(["7", "2", "--"])
                .args(&args[1..])
                .env("NAIVE_CONTROL", env!("CARGO_BIN_EXE_naive-control"))
                .status()
                .unwrap();
            assert!(status.success());
            assert!(std::fs::read(&out).unwrap() == whole.stdout, "xargs -P");
        }
        if n == 3 {
            // a part missing, or given twice, is refused
            let short = vec!["merge", out.to_str().unwrap(), &parts[0], &parts[1]];
            let refused = naive_control(&short);
            assert_eq!(refused.status.code(), Some(2));
            let twice = vec![
                "merge",
                out.to_str().unwrap(),
                &parts[0],
                &parts[0],
                &parts[1],
            ];
            assert_eq!(naive_control(&twice).status.code(), Some(2));
        }
    }
}

#[test]
fn montecarlo_bad_distributions_and_boxes_exit_2() {
    let cases: &[(&[&str], &str)] = &[
        (
            &[
                "montecarlo",
                "--samples",
                "10",
                "--uncertain",
                "mass=uniform:2:1",
            ],
            "--uncertain",
        ),
        (
            &[
                "montecarlo",
                "--samples",
                "10",
                "--uncertain",
                "mass=uniform:0:1",
            ],
            "mass",
        ),
        (
            &[
                "montecarlo",
                "--samples",
                "10",
                "--uncertain",
                "mass=beta:1:2",
            ],
            "--uncertain",
        ),
        (
            &[
                "montecarlo",
                "--samples",
                "10",
                "--uncertain",
                "wobble=uniform:1:2",
            ],
            "wobble",
        ),
        (
            &[
                "montecarlo",
                "--samples",
                "10",
                "--uncertain",
                "delay=uniform:0:0.2",
            ],
            "delay",
        ),
        (
            &[
                "montecarlo",
                "--samples",
                "10",
                "--uncertain",
                "delay=log-uniform:-1:0.2",
            ],
            "--uncertain",
        ),
        (
            &[
                "montecarlo",
                "--samples",
                "10",
                "--uncertain",
                "noise.sigma=normal:0:0:0:1",
            ],
            "--uncertain",
        ),
        (
            &[
                "montecarlo",
                "--samples",
                "10",
                "--uncertain",
                "mass=uniform:1:2",
                "--uncertain",
                "mass=uniform:1:3",
            ],
            "twice",
        ),
        (&["montecarlo", "--samples", "10"], "uncertain"),
        (
            &[
                "montecarlo",
                "--samples",
                "0",
                "--uncertain",
                "mass=uniform:1:2",
            ],
            "--samples",
        ),
        (
            &[
                "montecarlo",
                "--samples",
                "10",
                "--uncertain",
                "mass=uniform:1:2",
                "--shard",
                "3/3",
            ],
            "--shard",
        ),
        (
            &[
                "montecarlo",
                "--samples",
                "10",
                "--uncertain",
                "mass=uniform:1:2",
                "--sample",
                "10",
            ],
            "--sample",
        ),
        (
            &["merge", "/tmp/out.jsonl", "/nonexistent/part"],
            "/nonexistent/part",
        ),
    ];
    assert_refused(cases);
}

/// Run `args` as `n` shards and merge them; the merged file's bytes.
fn sharded_and_merged(args: &[String], n: usize, dir: &std::path::Path) -> Vec<u8> {
    let mut merge = vec!["merge".to_string()];
    let out = dir.join(format!("merged-{n}.json"));
    merge.push(out.to_str().unwrap().to_string());
    for i in 0..n {
        let mut sharded = args.to_vec();
        sharded.extend(["--shard".to_string(), format!("{i}/{n}")]);
        let part = naive_control(&as_str(&sharded));
        assert!(
            part.status.success(),
            "{}",
            String::from_utf8_lossy(&part.stderr)
        );
        let path = dir.join(format!("part-{i}-of-{n}.json"));
        std::fs::write(&path, &part.stdout).unwrap();
        merge.push(path.to_str().unwrap().to_string());
    }
    merge[2..].reverse();
    let merged = naive_control(&as_str(&merge));
    assert!(
        merged.status.success(),
        "{}",
        String::from_utf8_lossy(&merged.stderr)
    );
    std::fs::read(&out).unwrap()
}

#[test]
fn sweep_and_study_file_shards_merge_into_the_unsharded_json_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let sweep: Vec<String> = [
        "sweep",
        "noise",
        "--controllers",
        "pd,homogeneous,csmc",
        "--values",
        "0.001,0.01,0.03",
        "--seed",
        "5",
        "--dt",
        "0.01",
        "--horizon",
        "60",
        "--format",
        "json",
    ]
    .map(String::from)
    .to_vec();
    let whole = naive_control(&as_str(&sweep));
    assert!(whole.status.success());
    for n in [1, 3, 7] {
        assert!(
            sharded_and_merged(&sweep, n, dir.path()) == whole.stdout,
            "sweep, {n} shards"
        );
    }
    let file: Vec<String> = ["run", &studies("mass-delay.toml"), "--format", "json"]
        .map(String::from)
        .to_vec();
    // The file asks for figures (a sharded part draws none): into the temporary folder, not
    // the current one.
    let figures = dir.path().join("figures");
    let mut whole_file = file.clone();
    whole_file.extend([
        "--figures".to_string(),
        figures.to_str().unwrap().to_string(),
    ]);
    let whole = naive_control(&as_str(&whole_file));
    assert!(whole.status.success());
    assert!(
        sharded_and_merged(&file, 3, dir.path()) == whole.stdout,
        "study file"
    );
    // a part alone, or parts of two runs, are refused
    let mut other = sweep.clone();
    other[5] = "0.001,0.02,0.03".into();
    other.extend(["--shard".to_string(), "1/2".to_string()]);
    let part = naive_control(&as_str(&other));
    let foreign = dir.path().join("foreign.json");
    std::fs::write(&foreign, &part.stdout).unwrap();
    let out = dir.path().join("refused.json");
    let mine = dir.path().join("part-0-of-3.json");
    for parts in [vec![&mine], vec![&mine, &foreign]] {
        let mut args = vec!["merge".to_string(), out.to_str().unwrap().to_string()];
        args.extend(parts.iter().map(|p| p.to_str().unwrap().to_string()));
        assert_eq!(
            naive_control(&as_str(&args)).status.code(),
            Some(2),
            "{parts:?}"
        );
    }
    assert!(!out.exists());
    let table = naive_control(&["sweep", "mass", "--shard", "0/2", "--format", "table"]);
    assert_eq!(table.status.code(), Some(2));
}

/// The arguments of a quick worst-case search over mass × delay.
fn quick_worst_case() -> Vec<String> {
    [
        "worst-case",
        "--controllers",
        "pd,homogeneous",
        "--uncertain",
        "mass=log-uniform:0.5:2",
        "--uncertain",
        "delay=uniform:0.01:0.4",
        "--budget",
        "40",
        "--seed",
        "5",
        "--dt",
        "0.01",
        "--horizon",
        "60",
        "--format",
        "json",
    ]
    .map(String::from)
    .to_vec()
}

/// `args` without the search's `--budget` and `--seed`, which a point given by `--at` refuses.
fn without_search(args: &[String]) -> Vec<String> {
    let mut kept = Vec::new();
    let mut words = args.iter();
    while let Some(word) = words.next() {
        if word == "--budget" || word == "--seed" {
            words.next();
        } else {
            kept.push(word.clone());
        }
    }
    kept
}

#[test]
fn worst_case_points_simulate_again_to_the_same_figures_and_beat_the_corners() {
    let args = quick_worst_case();
    let found = stdout_json(&naive_control(&as_str(&args)));
    let controllers = found["controllers"].as_array().unwrap();
    assert_eq!(controllers.len(), 2);
    for c in controllers {
        assert!(c["evaluations"].as_u64().unwrap() <= 40, "{c}");
        let rerun: Vec<String> = c["rerun"]
            .as_str()
            .unwrap()
            .split(' ')
            .skip(1)
            .map(String::from)
            .collect();
        let again = stdout_json(&naive_control(&as_str(&rerun)));
        let same = again["controllers"]
            .as_array()
            .unwrap()
            .iter()
            .find(|a| a["id"] == c["id"])
            .unwrap();
        for key in ["point", "nast", "settled", "failures"] {
            assert_eq!(same[key], c[key], "{key} of {}", c["id"]);
        }
        assert_eq!(same["evaluations"], 0);
        // The corners were evaluated first: none of them is worse than the point found.
        let worst = c["nast"].as_f64().unwrap_or(f64::INFINITY);
        for (mass, delay) in [("0.5", "0.01"), ("0.5", "0.4"), ("2", "0.01"), ("2", "0.4")] {
            let mut at = without_search(&args);
            at.extend(["--at".into(), format!("mass={mass}")]);
            at.extend(["--at".into(), format!("delay={delay}")]);
            let corner = stdout_json(&naive_control(&as_str(&at)));
            let corner = corner["controllers"]
                .as_array()
                .unwrap()
                .iter()
                .find(|a| a["id"] == c["id"])
                .unwrap()["nast"]
                .as_f64()
                .unwrap_or(f64::INFINITY);
            assert!(corner <= worst, "{}: corner {mass}, {delay}", c["id"]);
        }
    }
}

#[test]
fn worst_case_bad_points_budgets_and_boxes_exit_2() {
    let base = quick_worst_case();
    let with = |extra: &[&str]| {
        let mut args = if extra.contains(&"--at") {
            without_search(&base)
        } else {
            base.clone()
        };
        args.extend(extra.iter().map(|s| s.to_string()));
        args
    };
    let cases = [
        (with(&["--at", "mass=3", "--at", "delay=0.1"]), "--at"),
        (with(&["--at", "mass=1"]), "--at"),
        (
            with(&[
                "--at",
                "mass=1",
                "--at",
                "delay=0.1",
                "--at",
                "backlash=0.1",
            ]),
            "--at",
        ),
        (with(&["--at", "weight=1"]), "--at"),
        (with(&["--budget", "4"]), "budget"),
        (with(&["--uncertain", "mass=uniform:1:2"]), "twice"),
        (vec!["worst-case".to_string()], "--uncertain"),
    ];
    for (args, needle) in cases {
        let out = naive_control(&as_str(&args));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}
