//! A law whose own dynamics the step does not resolve is refused before anything runs, as a
//! plant's are (conventions §1.9): exit 2, one line naming the law, its rate and the step to
//! use, nothing on stdout.

mod common;

use common::run_within;
use std::time::Duration;

fn assert_refused(args: &[&str], parts: &[&str]) {
    let output = run_within(args, Duration::from_secs(20));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    for part in parts {
        assert!(stderr.contains(part), "{args:?}: no '{part}' in: {stderr}");
    }
    assert!(output.stdout.is_empty(), "{args:?} printed results");
}

/// A study file with one state-space law, a filtered PD whose filter pole is at `−pole`, run
/// at `dt`.
fn filtered_pd_file(dir: &std::path::Path, pole: f64, dt: f64) -> std::path::PathBuf {
    let path = dir.join(format!("filter-{pole}.toml"));
    std::fs::write(
        &path,
        format!(
            "[simulation]\ndt = {dt}\n\n[[controller]]\nname = \"fast-filter\"\n\
             measure = \"full-state\"\n\
             state_space = {{ a = [[-{pole}]], b = [[0, {pole}]], c = [[-1]], d = [[-1, 0]] }}\n"
        ),
    )
    .unwrap();
    path
}

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "naive-control-law-step-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_state_space_law_faster_than_the_step_is_refused() {
    let dir = scratch("fast");
    let fast = filtered_pd_file(&dir, 1000.0, 0.01);
    assert_refused(
        &["run", fast.to_str().unwrap()],
        &[
            "fast-filter fastest mode = 1000",
            "dt = 0.01",
            "try dt ≤ 0.0005 s",
        ],
    );
    // the same law with its pole at −20 runs
    let slow = filtered_pd_file(&dir, 20.0, 0.01);
    let output = run_within(&["run", slow.to_str().unwrap()], Duration::from_secs(60));
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_lqg_observer_faster_than_the_step_is_refused() {
    assert_refused(
        &[
            "nominal",
            "--controllers",
            "lqg-of",
            "--set",
            "lqg-of.v=1e-300",
        ],
        &["lqg-of fastest mode", "the step does not resolve this law"],
    );
    assert_refused(
        &[
            "simulate",
            "--controller",
            "lqg-of",
            "--set",
            "lqg-of.v=1e-300",
            "--q1",
            "1",
            "--q2",
            "0",
        ],
        &["lqg-of fastest mode"],
    );
}
