//! Fuzzing in-process, where nothing is simulated: random command lines through the argument
//! parser, and random and mutated study files through the study-file reader and the work
//! estimate that every command checks before it runs. Neither may panic; every refusal is one
//! line that says why, and every case is bounded in time.
//!
//! `PROPTEST_CASES` sets how many command lines and how many study files are tried (by default
//! 10000 and 2500, a few seconds); the documented long run sets 100000.

use clap::Parser;
use naive_control::error::ConfigError;
use naive_control::study_file::StudyFile;
use naive_control_cli::args::Cli;
use naive_control_cli::{clap_prints_itself, exit_status, one_line, refusal};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// The longest one case may take: parsing and estimating run no simulation, so anything near
/// this is a hang.
const CASE_LIMIT: Duration = Duration::from_secs(5);

/// `PROPTEST_CASES`, else `default`.
fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(default)
}

fn runner(cases: u32) -> TestRunner {
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    })
}

/// A word of a command line: a command, a flag, a value of the kind flags take, or noise.
fn word() -> impl Strategy<Value = String> {
    let words: Vec<&'static str> = vec![
        "list",
        "nominal",
        "sweep",
        "run",
        "simulate",
        "tune",
        "margins",
        "montecarlo",
        "worst-case",
        "merge",
        "reproduce",
        "mass",
        "delay",
        "noise",
        "appendage",
        "relay",
        "disturbance-step",
        "command-sine",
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
        "--full-horizon",
        "--budget",
        "--params",
        "--every",
        "--q1",
        "--q2",
        "--integrator",
        "--max-steps",
        "--max-memory",
        "--dry-run",
        "--format",
        "--objective",
        "--out",
        "--tests",
        "--tol",
        "--samples",
        "--uncertain",
        "--shard",
        "--sample",
        "--at",
        "--study",
        "--all",
        "--no-mirror",
        "--help",
        "--version",
        "json",
        "table",
        "csv",
        "markdown",
        "pd",
        "pd,pd",
        "pd,csmc",
        "pd.k1=2",
        "pd.k1=-1",
        "mass=uniform:0.5:2",
        "mass=normal:1:0.1:0.5:2",
        "mass=1",
        "delay=uniform:0.3:0.01",
        "0/8",
        "8/8",
        "1e-9",
        "5e-324",
        "1e308",
        "-0",
        "nan",
        "inf",
        "",
        " ",
        "=",
        "--",
        "-",
        "\0",
        "é∞",
    ];
    prop_oneof![
        4 => prop::sample::select(words).prop_map(str::to_string),
        1 => any::<f64>().prop_map(|v| v.to_string()),
        1 => any::<i64>().prop_map(|v| v.to_string()),
        1 => "[a-z0-9.,=:/-]{0,12}",
        1 => any::<String>(),
    ]
}

/// A command and its positional words, for lines made mostly of flags and their values.
fn command() -> impl Strategy<Value = Vec<&'static str>> {
    prop::sample::select(vec![
        vec!["nominal"],
        vec!["sweep", "mass"],
        vec!["sweep", "disturbance-step"],
        vec!["sweep", "command-sine"],
        vec!["run", "studies/example.toml"],
        vec!["simulate", "--controller", "pd", "--q1", "1", "--q2", "0"],
        vec!["tune", "--controller", "pd"],
        vec!["margins"],
        vec![
            "montecarlo",
            "--samples",
            "8",
            "--uncertain",
            "mass=uniform:0.5:2",
        ],
        vec!["worst-case", "--uncertain", "mass=uniform:0.5:2"],
        vec!["reproduce"],
        vec!["list"],
    ])
}

/// A command followed by flags, each with a value (as one word `--flag=value` or two), or
/// random words.
fn command_line() -> impl Strategy<Value = Vec<String>> {
    let flagged = (
        command(),
        prop::collection::vec((word(), word(), any::<bool>()), 0..5),
    )
        .prop_map(|(command, flags)| {
            let mut line: Vec<String> = command.iter().map(|w| w.to_string()).collect();
            for (flag, value, as_one) in flags {
                let flag = if flag.starts_with("--") {
                    flag
                } else {
                    format!("--{flag}")
                };
                if as_one {
                    line.push(format!("{flag}={value}"));
                } else {
                    line.extend([flag, value]);
                }
            }
            line
        });
    prop_oneof![
        3 => flagged,
        1 => prop::collection::vec(word(), 0..8),
    ]
}

/// Random command lines are parsed or refused, never a panic: a refusal is one non-empty line
/// and exit status 2 (help and the version print themselves).
#[test]
fn the_argument_parser_takes_any_command_line() {
    let mut runner = runner(cases(10_000));
    let lines = command_line();
    let [parsed, refused] = [AtomicU32::new(0), AtomicU32::new(0)];
    runner
        .run(&lines, |words| {
            let started = Instant::now();
            let line = std::iter::once("naive-control".to_string()).chain(words.iter().cloned());
            let outcome = Cli::try_parse_from(line);
            let count = if outcome.is_ok() { &parsed } else { &refused };
            count.fetch_add(1, Ordering::Relaxed);
            if let Err(error) = outcome {
                if !clap_prints_itself(&error) {
                    let error = refusal(error);
                    let message = one_line(&error);
                    prop_assert!(!message.trim().is_empty(), "{words:?}: an empty message");
                    prop_assert!(!message.contains('\n'), "{words:?}: {message}");
                    prop_assert_eq!(exit_status(&error), 2);
                }
            }
            prop_assert!(started.elapsed() < CASE_LIMIT, "{words:?} took too long");
            Ok(())
        })
        .unwrap();
    eprintln!(
        "command lines: {} parsed, {} refused",
        parsed.into_inner(),
        refused.into_inner()
    );
}

/// Study files whole, from which the mutations start.
const SEEDS: &[&str] = &[
    include_str!("../../../studies/example.toml"),
    include_str!("../../../studies/uncertain-mass-delay.toml"),
    include_str!("../../../studies/lead-vs-pd.toml"),
    include_str!("../../../studies/paper/appendage.toml"),
    "[[controller]]\nid = \"pd\"\n",
    "[simulation]\ndt = 0.01\nhorizon = 20.0\n[initial_conditions]\npoints = [[5.0, 0.0]]\n\
     [[controller]]\nname = \"lead\"\ntf = { num = [-1.0, -2.0], den = [1.0, 10.0] }\n\
     integrator = 0.05\n[condition]\ndisturbance = { step = 0.0 }\n[sweep]\nmass = [0.5, 2.0]\n",
];

/// What a mutation puts into a file: TOML's punctuation, control characters, keys and values
/// at the edges of their ranges.
const PIECES: &[&str] = &[
    "\0",
    "\u{1}",
    "\u{7f}",
    "\u{feff}",
    "é",
    "\"",
    "'",
    "[",
    "]",
    "[[",
    "]]",
    "{",
    "}",
    "=",
    ",",
    ".",
    "\n",
    "\r\n",
    "#",
    " ",
    "\t",
    "0",
    "-1",
    "1e300",
    "-1e300",
    "5e-324",
    "1e-9",
    "nan",
    "inf",
    "-inf",
    "true",
    "1979-05-27",
    "[]",
    "[[1e300, 0.0]]",
    "[[0.0, -1e20]]",
    "{}",
    "dt",
    "horizon",
    "points",
    "circle",
    "grid",
    "radius",
    "count",
    "mass",
    "delay",
    "id",
    "name",
    "integrator",
    "state_space",
    "tf",
    "measure",
    "sweep",
    "uncertain",
    "output",
    "\"pd\"",
    "\"pd\"\n[[controller]]\nid = \"pd\"",
];

/// One edit of a file: where (a fraction of its length), what, and how.
#[derive(Debug, Clone)]
enum Edit {
    Insert(f64, usize),
    Replace(f64, usize, usize),
    Delete(f64, usize),
    Truncate(f64),
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = 0.0..1.0f64;
    let piece = 0..PIECES.len();
    prop_oneof![
        3 => (at.clone(), piece.clone()).prop_map(|(a, p)| Edit::Insert(a, p)),
        3 => (at.clone(), 1..12usize, piece).prop_map(|(a, n, p)| Edit::Replace(a, n, p)),
        2 => (at.clone(), 1..40usize).prop_map(|(a, n)| Edit::Delete(a, n)),
        1 => at.prop_map(Edit::Truncate),
    ]
}

/// The char boundary of `text` nearest below the fraction `at` of its length.
fn boundary(text: &str, at: f64) -> usize {
    let mut k = ((text.len() as f64) * at) as usize;
    while !text.is_char_boundary(k) {
        k -= 1;
    }
    k
}

/// The char boundary of `text` at most `n` bytes after `from`.
fn boundary_after(text: &str, from: usize, n: usize) -> usize {
    let mut k = (from + n).min(text.len());
    while !text.is_char_boundary(k) {
        k -= 1;
    }
    k
}

fn apply(mut text: String, edits: &[Edit]) -> String {
    for edit in edits {
        match *edit {
            Edit::Insert(at, p) => text.insert_str(boundary(&text, at), PIECES[p]),
            Edit::Replace(at, n, p) => {
                let from = boundary(&text, at);
                let to = boundary_after(&text, from, n);
                text.replace_range(from..to, PIECES[p]);
            }
            Edit::Delete(at, n) => {
                let from = boundary(&text, at);
                let to = boundary_after(&text, from, n);
                text.replace_range(from..to, "");
            }
            Edit::Truncate(at) => text.truncate(boundary(&text, at)),
        }
    }
    text
}

fn study_text() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (0..SEEDS.len(), prop::collection::vec(edit(), 1..6))
            .prop_map(|(seed, edits)| apply(SEEDS[seed].to_string(), &edits)),
        1 => any::<String>(),
        1 => "[\\[\\]a-z_=\\. \n0-9\"{},-]{0,80}",
    ]
}

/// Random and mutated study files are read or refused, never a panic: a refusal names the
/// file's line (within the file) and says why; a file that reads has its work estimated, as
/// every command does before it runs, without a panic.
#[test]
fn the_study_file_reader_takes_any_text() {
    let mut runner = runner(cases(2500));
    let [read, refused] = [AtomicU32::new(0), AtomicU32::new(0)];
    runner
        .run(&study_text(), |text| {
            let started = Instant::now();
            let outcome = StudyFile::parse("fuzz.toml", &text, &[]);
            let count = if outcome.is_ok() { &read } else { &refused };
            count.fetch_add(1, Ordering::Relaxed);
            match outcome {
                Ok(file) => {
                    let _ = file.study.work();
                }
                Err(ConfigError::StudyFile {
                    file,
                    line,
                    key,
                    reason,
                }) => {
                    prop_assert_eq!(file.as_str(), "fuzz.toml");
                    prop_assert!(
                        !reason.to_string().trim().is_empty(),
                        "{text:?}: {key}: no reason"
                    );
                    let lines = text.split('\n').count();
                    prop_assert!((1..=lines).contains(&line), "{text:?}: line {line}");
                }
                Err(other) => {
                    prop_assert!(!other.to_string().trim().is_empty(), "{text:?}");
                }
            }
            prop_assert!(started.elapsed() < CASE_LIMIT, "{text:?} took too long");
            Ok(())
        })
        .unwrap();
    eprintln!(
        "study files: {} read, {} refused",
        read.into_inner(),
        refused.into_inner()
    );
}
