//! Hostile input: inputs that would hang, abort or run for hours exit quickly with a clear
//! message (or run bounded), every command line is judged before any work, and random command
//! lines and config files never crash the tool.
//!
//! The fuzzing runs `NAIVE_CONTROL_FUZZ_CASES` command lines (default 2000; the documented long
//! run sets 100000) through the binary with `--dry-run`, which validates everything and prints
//! the work estimate but runs nothing.

mod common;

use common::{binary, run_within};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::io::Read;
use std::process::{Child, Stdio};
use std::time::Duration;

/// Exits 2 within a few seconds, with a one-line message holding every part of `names`.
fn assert_refused_quickly(args: &[&str], names: &[&str]) {
    let output = run_within(args, Duration::from_secs(20));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    for name in names {
        assert!(stderr.contains(name), "{args:?}: no '{name}' in: {stderr}");
    }
    assert!(output.stdout.is_empty(), "{args:?} printed results");
}

#[test]
fn restart_periods_far_below_the_step_are_refused() {
    for args in [
        &[
            "nominal",
            "--controllers",
            "trap-door",
            "--set",
            "trap-door.K=1e16",
        ][..],
        &[
            "nominal",
            "--controllers",
            "trap-door",
            "--set",
            "trap-door.m=1e-20",
        ],
        &[
            "simulate",
            "--controller",
            "trap-door",
            "--q1",
            "5",
            "--q2",
            "0",
            "--set",
            "trap-door.K=1e16",
        ],
    ] {
        assert_refused_quickly(args, &["trap-door restart period", "restart"]);
    }
}

#[test]
fn work_beyond_the_limit_is_refused_naming_the_estimate_and_the_flag() {
    let many_values: String = (1..=10_000)
        .map(|k| format!("{}", 0.5 + k as f64 * 1e-4))
        .collect::<Vec<_>>()
        .join(",");
    for args in [
        &["nominal", "--dt", "1e-7"][..],
        &["nominal", "--horizon", "1e6", "--full-horizon"],
        &["sweep", "mass", "--values", &many_values],
        &[
            "tune",
            "--controller",
            "pd",
            "--budget",
            "18446744073709551615",
        ],
        &["reproduce", "--dt", "1e-6", "--out", "never-written"],
    ] {
        assert_refused_quickly(args, &["RK4 steps", "--max-steps"]);
    }
    assert!(!std::path::Path::new("never-written").exists());
    // Raising the limit admits the work: the dry run says so and runs nothing.
    let output = run_within(
        &[
            "nominal",
            "--dt",
            "1e-7",
            "--max-steps",
            "1e12",
            "--dry-run",
        ],
        Duration::from_secs(20),
    );
    assert!(output.status.success());
    assert!(String::from_utf8_lossy(&output.stdout).contains("2.6e11 RK4 steps"));
}

#[test]
fn memory_beyond_the_limit_is_refused_before_anything_runs() {
    // A 100 s delay at dt = 1e-5 holds 1e7 history points (400 MB) per run in flight.
    assert_refused_quickly(
        &[
            "sweep",
            "delay",
            "--controllers",
            "pd",
            "--values",
            "100",
            "--dt",
            "1e-5",
            "--max-memory",
            "0.25",
        ],
        &["of memory", "--max-memory"],
    );
    // A delay as long as the horizon holds nothing: the line keeps only what a read reaches.
    let output = run_within(
        &[
            "sweep",
            "delay",
            "--controllers",
            "pd",
            "--values",
            "200",
            "--dt",
            "1e-7",
            "--dry-run",
        ],
        Duration::from_secs(20),
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}");
    assert!(stdout.contains("KiB of memory"), "{stdout}");
}

#[test]
fn values_the_step_cannot_resolve_are_refused() {
    assert_refused_quickly(
        &[
            "sweep",
            "pole-imag",
            "--controllers",
            "pd",
            "--values",
            "1e308",
        ],
        &["omega_n = 1e308", "|λ|·dt"],
    );
    assert_refused_quickly(
        &[
            "sweep",
            "pole-real",
            "--controllers",
            "pd",
            "--values",
            "-1e200",
        ],
        &["a = -1e200"],
    );
    for frequency in ["1e308", "501"] {
        assert_refused_quickly(
            &[
                "sweep",
                "disturbance-sine",
                "--controllers",
                "pd",
                "--frequency",
                frequency,
            ],
            &["frequency", "Nyquist"],
        );
    }
}

#[test]
fn negative_numbers_reach_their_flags_and_are_judged() {
    assert_refused_quickly(&["sweep", "appendage", "--m0", "-1"], &["m0", "-1"]);
    assert_refused_quickly(
        &["tune", "--controller", "pd", "--budget", "-1"],
        &["--budget", "-1"],
    );
    assert_refused_quickly(
        &[
            "simulate",
            "--controller",
            "pd",
            "--q1",
            "1",
            "--q2",
            "0",
            "--every",
            "-1",
        ],
        &["--every", "-1"],
    );
    assert_refused_quickly(&["nominal", "--max-steps", "-5"], &["--max-steps"]);
}

#[test]
fn lists_flags_and_repeats_are_judged_not_dropped() {
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["nominal", "--controllers", ""],
            &["--controllers", "empty"],
        ),
        (
            &["sweep", "mass", "--controllers", "pd", "--values", "1,,2"],
            &["'1,,2' for '--values", "item 2 of 3 is empty"],
        ),
        (
            &["nominal", "--controllers", "pd,,csmc"],
            &["--controllers", "empty"],
        ),
        (
            &["sweep", "mass", "--controllers", "pd", "--frequency", "0.2"],
            &["--frequency", "mass"],
        ),
        (
            &["sweep", "disturbance-step", "--amplitude", "2"],
            &["--amplitude"],
        ),
        (&["sweep", "mass", "--seed", "7"], &["--seed", "noise"]),
        (
            &["tune", "--controller", "pd", "--out", "somewhere"],
            &["--out", "--all"],
        ),
        (
            &[
                "nominal",
                "--controllers",
                "pd",
                "--set",
                "pd.k1=1",
                "--set",
                "pd.k1=2",
            ],
            &["pd.k1=2", "already set"],
        ),
        (
            &["sweep", "relay", "--values", "1"],
            &["--values '1'", "no grid"],
        ),
        (&["nominal", "--horizon", "1e12"], &["horizon = 1e12"]),
        (
            &["nominal", "--controllers", "pd", "--set", "pd.k1=-1e300"],
            &["pd.k1 = -1e300"],
        ),
        (
            &["tune", "--all", "--params", "k1", "--budget", "20"],
            &["k1"],
        ),
    ];
    for (args, names) in cases {
        assert_refused_quickly(args, names);
    }
}

#[test]
fn config_files_are_reported_with_their_place() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.toml");
    let missing = missing.to_str().unwrap();
    assert_refused_quickly(
        &["nominal", "--config", missing],
        &["cannot read --config file", "missing.toml"],
    );
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[pd]\nk1 = 1.0\nk2 = = 3\n").unwrap();
    assert_refused_quickly(
        &["nominal", "--config", bad.to_str().unwrap()],
        &["bad.toml", "line 3"],
    );
}

#[test]
fn io_errors_print_the_os_text_once() {
    let output = run_within(
        &["nominal", "--config", "/nonexistent/naive-control.toml"],
        Duration::from_secs(20),
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.matches("(os error 2)").count(), 1, "{stderr}");
}

/// Peak resident memory of a running process, from `/proc`.
fn peak_rss_kib(child: &Child) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
fn long_trajectories_stream_instead_of_filling_memory() {
    // 2 000 001 rows (about 100 MB of CSV): held in memory they would take well over 100 MB.
    let mut child = binary()
        .args([
            "simulate",
            "--controller",
            "pd",
            "--q1",
            "5",
            "--q2",
            "0",
            "--dt",
            "1e-4",
            "--every",
            "1",
            "--full-horizon",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut buffer = vec![0u8; 1 << 16];
    let (mut bytes, mut lines, mut peak) = (0usize, 0usize, 0u64);
    loop {
        let n = stdout.read(&mut buffer).unwrap();
        if n == 0 {
            break;
        }
        bytes += n;
        lines += buffer[..n].iter().filter(|&&b| b == b'\n').count();
        // While the writer waits on this pipe it is alive, so its peak can be read.
        peak = peak.max(peak_rss_kib(&child).unwrap_or(0));
    }
    assert!(child.wait().unwrap().success());
    assert_eq!(lines, 2_000_002, "header and every step");
    assert!(bytes > 50_000_000);
    assert!(peak > 0 && peak < 64 * 1024, "peak RSS {peak} KiB");
}

/// Values to put after a flag: valid, extreme and malformed.
fn flag_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("1".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("1e-320".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("".to_string()),
        Just(" ".to_string()),
        Just("1,,2".to_string()),
        Just("0.1,0.2".to_string()),
        Just("pd".to_string()),
        Just("pd,csmc".to_string()),
        Just("pd.k1=2".to_string()),
        Just("trap-door.K=1e16".to_string()),
        Just("18446744073709551616".to_string()),
        Just("/nonexistent/dir/x".to_string()),
        Just("é∞\u{7f}".to_string()),
        any::<f64>().prop_map(|v| v.to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
        "[a-z0-9.,=-]{0,12}",
    ]
}

fn flag() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "--controllers",
        "--controller",
        "--set",
        "--values",
        "--m0",
        "--seed",
        "--frequency",
        "--amplitude",
        "--dt",
        "--horizon",
        "--budget",
        "--params",
        "--every",
        "--q1",
        "--q2",
        "--integrator",
        "--max-steps",
        "--max-memory",
        "--format",
        "--objective",
        "--max-chattering",
        "--out",
        "--svg",
        "--config",
        "--tune-budget",
        "--margin-tol",
        "--tests",
        "--tol",
        "--samples",
        "--uncertain",
        "--shard",
        "--sample",
    ])
}

fn command_line() -> impl Strategy<Value = Vec<String>> {
    let command = prop::sample::select(vec![
        vec!["nominal"],
        vec!["sweep", "mass"],
        vec!["sweep", "delay"],
        vec!["sweep", "noise"],
        vec!["sweep", "appendage"],
        vec!["sweep", "relay"],
        vec!["sweep", "disturbance-sine"],
        vec!["sweep", "command-step"],
        vec!["sweep", "nope"],
        vec!["simulate", "--controller", "pd", "--q1", "1", "--q2", "0"],
        vec!["tune", "--controller", "pd"],
        vec!["tune", "--all"],
        vec!["margins"],
        vec!["margins", "--tests", "delay,mass"],
        vec![
            "montecarlo",
            "--samples",
            "10",
            "--uncertain",
            "mass=uniform:0.5:2",
        ],
        vec![
            "montecarlo",
            "--samples",
            "1000",
            "--uncertain",
            "delay=uniform:0.01:0.3",
        ],
        vec!["reproduce", "--out", "/nonexistent/report"],
    ]);
    let flags = prop::collection::vec((flag(), flag_value(), any::<bool>()), 0..5);
    (command, flags).prop_map(|(command, flags)| {
        let mut line: Vec<String> = command.iter().map(|s| s.to_string()).collect();
        for (flag, value, as_one) in flags {
            if as_one {
                line.push(format!("{flag}={value}"));
            } else {
                line.push(flag.to_string());
                line.push(value);
            }
        }
        line.push("--dry-run".to_string());
        line
    })
}

fn fuzz_cases() -> u32 {
    std::env::var("NAIVE_CONTROL_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

/// Random command lines never panic or hang: they exit 0 (valid, nothing run) or 2 (bad
/// input) with one line that says what is wrong.
#[test]
fn random_command_lines_exit_cleanly() {
    let mut runner = TestRunner::new(Config {
        cases: fuzz_cases(),
        failure_persistence: None,
        ..Config::default()
    });
    let checked = std::sync::atomic::AtomicU32::new(0);
    runner
        .run(&command_line(), |line| {
            let args: Vec<&str> = line.iter().map(String::as_str).collect();
            let output = run_within(&args, Duration::from_secs(30));
            let stderr = String::from_utf8_lossy(&output.stderr);
            let code = output.status.code();
            prop_assert!(
                matches!(code, Some(0) | Some(2)),
                "{args:?} exited {code:?}: {stderr}"
            );
            if code == Some(2) {
                prop_assert!(!stderr.trim().is_empty(), "{args:?}: silent refusal");
                prop_assert!(output.stdout.is_empty(), "{args:?}: refused after printing");
            }
            let done = checked.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            if done.is_multiple_of(10_000) {
                eprintln!("fuzzed {done} command lines");
            }
            Ok(())
        })
        .unwrap();
    eprintln!("fuzzed {} command lines", checked.into_inner());
}

/// Random config files never panic: each is taken, or refused on one line that gives its exact
/// reason. A file that does not parse, or whose tables are not laws' parameters, is refused
/// naming the file; a parameter of a law that the file names is refused like a `--set` of it.
#[test]
fn random_config_files_are_taken_or_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("random.toml");
    let in_file = format!("error: malformed --config file '{}': ", path.display());
    let known = "pd, lqg-fsf, lqg-of, min-time, min-energy-ol, min-energy-cl, saturation, \
                 trap-door, dsmc, csmc, homogeneous, direct-adaptive, universal, pid, lqg-fsf-i, \
                 lqg-of-i, saturation-3, saturation-3-aw, homogeneous-3, direct-adaptive-i";
    let run = |text: &str| {
        std::fs::write(&path, text).unwrap();
        let args = [
            "nominal",
            "--controllers",
            "pd",
            "--config",
            path.to_str().unwrap(),
            "--dry-run",
        ];
        let output = run_within(&args, Duration::from_secs(30));
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        (output.status.code(), stderr)
    };
    // Files whose reason is known, each with the exact message.
    let cases: [(&str, Option<String>); 7] = [
        ("[pd]\nk1 = 1.5\n", None),
        (
            "[pd]\nk1 = \"x\"\n",
            Some(format!("{in_file}pd.k1 must be a number, not string")),
        ),
        (
            "pd = 3\n",
            Some(format!(
                "{in_file}'pd' must be a table of parameters, e.g. [pd]"
            )),
        ),
        (
            "[nope]\nk1 = 1\n",
            Some(format!(
                "{in_file}unknown controller 'nope' (known: {known})"
            )),
        ),
        (
            "[pd]\nk9 = 1\n",
            Some("error: controller 'pd' has no parameter 'k9' (its parameters: k1, k2)".into()),
        ),
        (
            "[pd]\nk1 = -1e400\n",
            Some("error: pd.k1 = -inf is out of range: (0, inf)".into()),
        ),
        (
            "[a\n",
            Some(format!(
                "{in_file}line 1, column 3: invalid table header expected `.`, `]`"
            )),
        ),
    ];
    for (text, reason) in &cases {
        let (code, stderr) = run(text);
        match reason {
            None => assert_eq!((code, stderr.as_str()), (Some(0), ""), "{text:?}"),
            Some(reason) => {
                assert_eq!(code, Some(2), "{text:?}: {stderr}");
                assert_eq!(stderr, format!("{reason}\n"), "{text:?}");
            }
        }
    }
    // Random files: a refusal is one line, in one of the forms above.
    let text = "[a-z\\[\\]=\\. \n0-9\"-]{0,60}";
    let mut runner = TestRunner::new(Config {
        cases: fuzz_cases() / 4,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&text, |text| {
            let (code, stderr) = run(&text);
            match code {
                Some(0) => prop_assert!(stderr.is_empty(), "{text:?}: {stderr}"),
                Some(2) => {
                    prop_assert_eq!(stderr.lines().count(), 1, "{:?}: {}", text, stderr);
                    let line = stderr.trim_end();
                    let of_a_parameter = line
                        .strip_prefix("error: controller 'pd' has no parameter '")
                        .is_some_and(|rest| rest.ends_with("' (its parameters: k1, k2)"))
                        || ["error: pd.k1 = ", "error: pd.k2 = "].iter().any(|start| {
                            line.starts_with(start) && line.ends_with(" is out of range: (0, inf)")
                        });
                    prop_assert!(
                        (line.len() > in_file.len() && line.starts_with(&in_file))
                            || of_a_parameter,
                        "{:?}: {}",
                        text,
                        stderr
                    );
                }
                other => prop_assert!(false, "{text:?} exited {other:?}: {stderr}"),
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn a_study_file_with_two_laws_of_one_name_is_refused_by_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let mine = "[[controller]]\nname = \"mine\"\nmeasure = \"full-state\"\n\
                state_space = { d = [[-1.0, -1.25]] }\n";
    let write = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let twice = write("twice.toml", &format!("{mine}{mine}"));
    let sampled = write(
        "sampled.toml",
        &format!("{mine}{mine}[uncertain]\nmass = {{ uniform = [0.5, 2.0] }}\n"),
    );
    let builtin = write(
        "builtin.toml",
        "[[controller]]\nname = \"pd\"\nmeasure = \"full-state\"\n\
         state_space = { d = [[-1.0, -1.25]] }\n",
    );
    let second = ["controller[1]", "a second controller named 'mine'"];
    assert_refused_quickly(&["run", &twice], &second);
    assert_refused_quickly(&["margins", "--study", &twice], &second);
    assert_refused_quickly(&["montecarlo", &sampled, "--samples", "4"], &second);
    assert_refused_quickly(&["worst-case", &sampled], &second);
    assert_refused_quickly(
        &["tune", "--study", &twice, "--controller", "mine"],
        &second,
    );
    assert_refused_quickly(
        &["run", &builtin],
        &["controller[0].name", "'pd' is a built-in controller's id"],
    );
}

#[cfg(unix)]
#[test]
fn arguments_of_bytes_that_are_not_text_are_refused_not_crashed_on() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    // the commands that record their own command line (a report's provenance, a Monte Carlo's
    // header, a worst point's re-run), given a file named by bytes that are not UTF-8
    let file = OsStr::from_bytes(b"/nonexistent/\xff.toml");
    for command in [
        &["report"][..],
        &["montecarlo", "--samples", "3"][..],
        &["worst-case"][..],
        &["run"][..],
    ] {
        let output = common::output_within(
            binary().args(command).arg(file).arg("--dry-run"),
            Duration::from_secs(60),
        );
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{command:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{command:?}: {stderr}");
        assert!(stderr.contains("\u{fffd}.toml"), "{command:?}: {stderr}");
    }
}
