//! The memory estimate (`--max-memory`, conventions §6.7) bounds what a command holds: work
//! over the limit is refused before it starts, and a command's measured peak stays within its
//! estimate plus what the program itself takes. Every command runs with a wall-clock bound.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const MIB: f64 = 1024.0 * 1024.0;

/// How a child process ended: its status, its stdout and stderr, and its peak resident memory
/// (`ru_maxrss`, bytes).
struct Ended {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    peak_bytes: f64,
}

/// Run the binary with a wall-clock bound, its output into files (so that no pipe can fill and
/// block it), and reap it with `wait4` for its peak memory.
// The child is reaped by `wait4`, which `Child::wait` cannot do: it gives no resource usage.
#[allow(clippy::zombie_processes)]
fn run_within(args: &[&str], limit: Duration) -> Ended {
    let dir = tempfile::tempdir().unwrap();
    let (out, err) = (dir.path().join("stdout"), dir.path().join("stderr"));
    let child = Command::new(env!("CARGO_BIN_EXE_naive-control"))
        .args(args)
        .stdout(Stdio::from(std::fs::File::create(&out).unwrap()))
        .stderr(Stdio::from(std::fs::File::create(&err).unwrap()))
        .spawn()
        .expect("the binary runs");
    let pid = child.id() as libc::pid_t;
    let started = Instant::now();
    let mut status = 0;
    // SAFETY: `rusage` is plain data, written by `wait4`.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    loop {
        // SAFETY: `pid` is our child, not yet reaped (`child` is never waited on).
        let reaped = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        assert!(reaped >= 0, "wait4 failed");
        if reaped == pid {
            break;
        }
        if started.elapsed() > limit {
            // SAFETY: signalling our own unreaped child.
            unsafe { libc::kill(pid, libc::SIGKILL) };
            panic!("{args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Ended {
        code: libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status)),
        stdout: std::fs::read_to_string(&out).unwrap(),
        stderr: std::fs::read_to_string(&err).unwrap(),
        peak_bytes: usage.ru_maxrss as f64 * 1024.0,
    }
}

/// The memory estimate `--dry-run` prints for `args`, bytes, and the dry run's peak: what the
/// program takes to read and check the command, running nothing.
fn estimate_and_idle(args: &[&str]) -> (f64, f64) {
    let mut dry = args.to_vec();
    dry.push("--dry-run");
    let ended = run_within(&dry, Duration::from_secs(30));
    assert_eq!(ended.code, Some(0), "{dry:?}: {}", ended.stderr);
    // A command asked for JSON prints its dry run as JSON.
    if let Ok(report) = serde_json::from_str::<serde_json::Value>(&ended.stdout) {
        let bytes = report["memory_bytes"].as_f64().expect("memory_bytes");
        return (bytes, ended.peak_bytes);
    }
    let text = ended.stdout.split(" and ").nth(1).expect("an estimate");
    let mut words = text.split_whitespace();
    let value: f64 = words.next().unwrap().parse().unwrap();
    let unit = match words.next().unwrap() {
        "bytes" => 1.0,
        "KiB" => 1024.0,
        "MiB" => 1024.0 * 1024.0,
        "GiB" => 1024.0 * 1024.0 * 1024.0,
        other => panic!("unit {other}"),
    };
    (value * unit, ended.peak_bytes)
}

/// The memory estimate `--dry-run` prints for `args`, bytes.
fn estimate(args: &[&str]) -> f64 {
    estimate_and_idle(args).0
}

/// The margin the estimate puts on a recording (`RECORDING_MARGIN`).
const MARGIN: f64 = 1.0625;

/// What running takes whatever the work, which the estimate does not count (conventions §6.7):
/// the worker threads' stacks and allocator arenas.
const RUNNING: f64 = 4.0 * MIB;

#[test]
fn memory_over_the_limit_is_refused_naming_the_flag_the_estimate_and_the_limit() {
    // simulate's JSON holds every row until it is written: 200 s at dt = 1e-4, every step,
    // the first and the last, seven numbers of 8 bytes each (the time, (q1, q2), the command,
    // the applied input and the plant's two states; pd has no states), with the estimate's
    // margin, printed to three significant digits.
    let rows = 200.0 / 1e-4 + 2.0;
    let held = rows * 7.0 * 8.0 * MARGIN;
    let mib = held / MIB;
    assert!((100.0..1000.0).contains(&mib), "{mib}");
    let ended = run_within(
        &[
            "simulate",
            "--controller",
            "pd",
            "--q1",
            "5",
            "--q2",
            "0",
            "--format",
            "json",
            "--every",
            "1",
            "--full-horizon",
            "--dt",
            "0.0001",
            "--max-memory",
            "0.01",
        ],
        Duration::from_secs(30),
    );
    assert_eq!(ended.code, Some(2), "{}", ended.stderr);
    assert!(ended.stdout.is_empty());
    for part in [
        format!("{mib:.0} MiB of memory"),
        format!("{:.1} MiB", 0.01 * 1024.0),
        "--max-memory".to_string(),
    ] {
        assert!(
            ended.stderr.contains(&part),
            "no '{part}' in {}",
            ended.stderr
        );
    }
    assert_eq!(
        ended.stderr.trim_end().lines().count(),
        1,
        "{}",
        ended.stderr
    );
    // The same run as CSV streams its rows: it holds none of them.
    let csv = estimate(&[
        "simulate",
        "--controller",
        "pd",
        "--q1",
        "5",
        "--q2",
        "0",
        "--every",
        "1",
        "--full-horizon",
        "--dt",
        "0.0001",
    ]);
    assert_eq!(csv, 0.0);

    // A command-step run keeps the time and the position of each of its 2e7 steps (dt = 1e-5
    // over 200 s) for its step-response figures: 340 MB with the margin, over a limit of
    // 0.25 GiB.
    let ended = run_within(
        &[
            "sweep",
            "command-step",
            "--controllers",
            "pd",
            "--dt",
            "0.00001",
            "--max-memory",
            "0.25",
        ],
        Duration::from_secs(30),
    );
    assert_eq!(ended.code, Some(2), "{}", ended.stderr);
    let response = (200.0 / 1e-5 + 2.0) * 16.0 * MARGIN;
    assert!(
        ended.stderr.contains("--max-memory") && ended.stderr.contains("256 MiB"),
        "{}",
        ended.stderr
    );
    let estimated = estimate(&[
        "sweep",
        "command-step",
        "--controllers",
        "pd",
        "--dt",
        "0.00001",
    ]);
    // three significant digits
    assert!(
        (estimated - response).abs() < 0.01 * response,
        "{estimated} for a response of {response} bytes"
    );
}

#[test]
fn the_estimate_bounds_the_measured_peak() {
    let figure = tempfile::tempdir().unwrap();
    let svg = figure.path().join("run.svg");
    let cases: [&[&str]; 5] = [
        // rows held until the JSON is written: 2e6 rows of 40 bytes
        &[
            "simulate",
            "--controller",
            "pd",
            "--q1",
            "5",
            "--q2",
            "0",
            "--format",
            "json",
            "--every",
            "1",
            "--full-horizon",
            "--dt",
            "0.0001",
        ],
        // a step response of 2e6 steps, 16 bytes each
        &[
            "sweep",
            "command-step",
            "--controllers",
            "pd",
            "--dt",
            "0.0001",
            "--format",
            "json",
        ],
        // delay lines of 2 s at dt = 1e-4 for the runs in flight, and 60 runs' results
        &[
            "sweep",
            "delay",
            "--controllers",
            "pd",
            "--values",
            "2,0.5,0.1",
            "--dt",
            "0.0001",
            "--horizon",
            "20",
            "--format",
            "json",
        ],
        // CSV streams its rows; the figure keeps 100 000 of them and is drawn in memory
        &[
            "simulate",
            "--controller",
            "pd",
            "--q1",
            "5",
            "--q2",
            "0",
            "--every",
            "1",
            "--full-horizon",
            "--dt",
            "0.0001",
            "--svg",
            svg.to_str().unwrap(),
        ],
        // 40 runs' results
        &[
            "nominal",
            "--controllers",
            "pd,homogeneous",
            "--dt",
            "0.01",
            "--format",
            "json",
        ],
    ];
    for args in cases {
        // what the program takes besides the work: its peak checking the command
        let (estimated, idle) = estimate_and_idle(args);
        let ended = run_within(args, Duration::from_secs(300));
        assert_eq!(ended.code, Some(0), "{args:?}: {}", ended.stderr);
        let held = ended.peak_bytes - idle;
        // the estimate prints three significant digits: up to 0.5 % below its value
        assert!(
            held <= estimated * 1.005 + RUNNING,
            "{args:?}: held {:.1} MiB, estimated {:.1} MiB",
            held / MIB,
            estimated / MIB
        );
    }
}
