//! A command line of one's own (`examples/own_cli.rs`: the PTOS law as `ptos`, the plant with
//! Coulomb friction as `coulomb`): every command takes them by name, the commands it prints to
//! re-run a result run in it and give the same numbers, and `naive-control` itself has
//! neither.

mod common;

use common::{output_within, run_within};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

/// The example's binary, beside the `naive-control` under test (`cargo test` builds the
/// examples with the tests, unless told to build one test alone).
fn own_cli_path() -> PathBuf {
    let binary = Path::new(env!("CARGO_BIN_EXE_naive-control"));
    let path = binary
        .parent()
        .expect("the binary is in a folder")
        .join("examples")
        .join(format!("own_cli{}", std::env::consts::EXE_SUFFIX));
    assert!(
        path.is_file(),
        "no {}: `cargo test` builds the examples unless given --test; build it with \
         `cargo build --release -p naive-control-cli --example own_cli`",
        path.display()
    );
    path
}

fn own_cli(args: &[&str]) -> Output {
    output_within(
        Command::new(own_cli_path()).args(args),
        Duration::from_secs(600),
    )
}

fn succeed(args: &[&str]) -> String {
    let output = own_cli(args);
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("UTF-8")
}

fn json(args: &[&str]) -> Value {
    serde_json::from_str(&succeed(args)).expect("JSON")
}

/// The one line of a refusal (exit 2).
fn refusal(output: Output) -> String {
    assert_eq!(output.status.code(), Some(2));
    let text = String::from_utf8_lossy(&output.stderr).trim().to_string();
    assert_eq!(text.lines().count(), 1, "{text}");
    text
}

/// The words of a printed command line: the program's name, then its arguments (none of
/// which the tests' commands quote).
fn words(line: &str) -> Vec<&str> {
    line.split_whitespace().collect()
}

/// The command the table of `tune` prints to check its result, run as JSON: its NAST must be
/// the tuned NAST `tune --format json` gives, bit for bit.
fn check_tuned(tune: &[&str]) {
    let mut as_json = tune.to_vec();
    as_json.extend(["--format", "json"]);
    let tuned = json(&as_json);
    let mut as_table = tune.to_vec();
    as_table.extend(["--format", "table"]);
    let table = succeed(&as_table);
    let line = table
        .lines()
        .find_map(|line| line.find("own_cli nominal").map(|at| &line[at..]))
        .unwrap_or_else(|| panic!("no check command in:\n{table}"));
    let command = words(line);
    let mut rerun: Vec<&str> = command[1..].to_vec();
    rerun.extend(["--format", "json"]);
    let study = json(&rerun);
    let controller = &study["controllers"][0];
    assert_eq!(controller["id"], tuned["id"]);
    assert_eq!(
        controller["points"][0]["nast"], tuned["nast"],
        "{line} gives the tuned NAST"
    );
    assert!(tuned["nast"].is_number(), "{tuned}");
}

#[test]
fn list_shows_the_law_of_ones_own_after_the_builtin_ones() {
    let list = json(&["list", "--format", "json"]);
    let laws = list["controllers"].as_array().unwrap();
    let last = laws.last().unwrap();
    assert_eq!(last["id"], "ptos");
    assert!(last["properties"].is_null());
    let params: Vec<&str> = last["params"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(params, ["k1", "alpha", "m"]);
    assert_eq!(laws[0]["id"], "pd");
    let table = succeed(&["list", "--format", "table"]);
    assert!(table.contains("ptos"), "{table}");
    assert!(table.contains("`own_cli tune`"), "{table}");
}

#[test]
fn the_law_and_the_plant_go_by_name_through_the_commands() {
    let nominal = json(&[
        "nominal",
        "--controllers",
        "ptos,pd",
        "--set",
        "ptos.k1=2",
        "--dt",
        "0.01",
        "--horizon",
        "60",
        "--format",
        "json",
    ]);
    let ptos = &nominal["controllers"][0];
    assert_eq!(ptos["id"], "ptos");
    assert_eq!(ptos["points"][0]["settled"], 20, "{ptos}");
    // on the plant with friction, and under a delay
    let sweep = json(&[
        "sweep",
        "delay",
        "--controllers",
        "ptos",
        "--plant",
        "coulomb",
        "--values",
        "0,0.05",
        "--dt",
        "0.01",
        "--horizon",
        "60",
        "--format",
        "json",
    ]);
    assert_eq!(
        sweep["controllers"][0]["points"].as_array().unwrap().len(),
        2
    );
    let rigid = nominal["controllers"][0]["points"][0]["nast"].as_f64();
    let friction = json(&[
        "nominal",
        "--controllers",
        "ptos",
        "--set",
        "ptos.k1=2",
        "--plant",
        "coulomb",
        "--dt",
        "0.01",
        "--horizon",
        "60",
        "--format",
        "json",
    ]);
    let friction = friction["controllers"][0]["points"][0]["nast"].as_f64();
    assert!(rigid.is_some() && friction.is_some() && rigid != friction);
    let run = succeed(&[
        "simulate",
        "--controller",
        "ptos",
        "--q1",
        "2",
        "--q2",
        "0",
        "--dt",
        "0.01",
        "--horizon",
        "30",
    ]);
    assert!(run.starts_with("t,"), "{}", &run[..run.len().min(200)]);
    let margins = json(&[
        "margins",
        "--controllers",
        "ptos",
        "--plant",
        "coulomb",
        "--tests",
        "mass",
        "--tol",
        "0.05",
        "--dt",
        "0.01",
        "--horizon",
        "60",
        "--format",
        "json",
    ]);
    assert_eq!(margins["controllers"][0]["id"], "ptos", "{margins}");
    let sampled = succeed(&[
        "montecarlo",
        "--samples",
        "4",
        "--controllers",
        "ptos,pd",
        "--plant",
        "coulomb",
        "--uncertain",
        "mass=uniform:0.5:2",
        "--dt",
        "0.01",
        "--horizon",
        "100",
    ]);
    let summary: Value = serde_json::from_str(sampled.lines().last().unwrap()).unwrap();
    assert!(summary.to_string().contains("\"ptos\""), "{summary}");
    let worst = json(&[
        "worst-case",
        "--controllers",
        "ptos",
        "--plant",
        "coulomb",
        "--uncertain",
        "mass=uniform:0.5:2",
        "--budget",
        "12",
        "--dt",
        "0.01",
        "--horizon",
        "100",
        "--format",
        "json",
    ]);
    let rerun = worst.to_string();
    assert!(rerun.contains("own_cli worst-case"), "{rerun}");
    assert!(rerun.contains("--plant coulomb"), "{rerun}");
}

#[test]
fn the_tuners_check_commands_run_in_the_program_that_printed_them() {
    let base = [
        "tune",
        "--controller",
        "ptos",
        "--budget",
        "24",
        "--dt",
        "0.01",
        "--horizon",
        "60",
    ];
    check_tuned(&base);
    let mut on_plant = base.to_vec();
    on_plant.extend(["--plant", "coulomb"]);
    check_tuned(&on_plant);
}

#[test]
fn a_study_file_names_the_law_and_the_plant_and_reports_on_them() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/own-cli.toml");
    let dir = tempfile::tempdir().unwrap();
    let ran = json(&["run", file, "--format", "json"]);
    assert_eq!(ran["plant"]["name"], "coulomb", "{}", ran["plant"]);
    let out = dir.path().join("report");
    let out = out.to_str().unwrap();
    succeed(&[
        "report",
        file,
        "--out",
        out,
        "--tune-budget",
        "16",
        "--margin-tol",
        "0.05",
    ]);
    let page = std::fs::read_to_string(dir.path().join("report/index.html")).unwrap();
    for text in ["ptos", "coulomb", "PTOS against PD"] {
        assert!(page.contains(text), "the page names {text}");
    }
    let markdown = std::fs::read_to_string(dir.path().join("report/index.md")).unwrap();
    assert!(
        markdown.contains("own_cli report"),
        "the provenance names the program"
    );
}

#[test]
fn unknown_names_are_refused_with_the_known_ones() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/own-cli.toml");
    let budget = refusal(own_cli(&[
        "report",
        file,
        "--tune-budget",
        "12",
        "--dry-run",
    ]));
    assert!(
        budget.starts_with("error: --tune-budget = 12 is out of range: at least 14"),
        "{budget}"
    );
    let law = refusal(own_cli(&["nominal", "--controllers", "pd,nope"]));
    assert!(law.contains("unknown controller 'nope'"), "{law}");
    assert!(law.ends_with(", ptos)"), "{law}");
    let plant = refusal(own_cli(&["nominal", "--plant", "nope"]));
    assert_eq!(
        plant,
        "error: malformed --plant 'nope': unknown plant (known: coulomb)"
    );
}

#[test]
fn naive_control_itself_has_no_plants_and_hides_the_flag() {
    let plant = run_within(&["nominal", "--plant", "coulomb"], Duration::from_secs(60));
    let plant = refusal(plant);
    assert!(plant.contains("has no plants of its own"), "{plant}");
    let help = run_within(&["nominal", "--help"], Duration::from_secs(60));
    let help = String::from_utf8(help.stdout).unwrap();
    assert!(!help.contains("--plant"), "{help}");
    let own_help = succeed(&["nominal", "--help"]);
    assert!(own_help.contains("--plant"), "{own_help}");
    let law = refusal(run_within(
        &["nominal", "--controllers", "ptos"],
        Duration::from_secs(60),
    ));
    assert!(law.contains("unknown controller 'ptos'"), "{law}");
}
