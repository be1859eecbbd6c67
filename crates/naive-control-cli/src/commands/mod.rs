//! The commands: each builds the library's request from its arguments, has it validated and
//! its work admitted (printing the estimate for `--dry-run`), runs it behind a progress bar
//! and renders the result.

mod merge;
mod report;
mod robustness;
mod simulate;
mod study;
mod tune;

use crate::args::{Cli, Command, LimitOptions, ListFormat, PlantOption, RunOptions, Selection};
use crate::flags;
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use naive_control::engine::Registry;
use naive_control::error::ConfigError;
use naive_control::experiment::{approximately, gib, Work};
use naive_control::params::format_number;
use naive_control::request::{
    ControllerSelection, Limits, Problem, RunSettings, Setting, SettingsFrom,
};
use std::io::IsTerminal;

/// Run one command.
pub fn run(cli: Cli) -> Result<()> {
    // Each command validates all its input and bounds its work before running any of it.
    match cli.command {
        Command::List(args) => study::list(args),
        Command::Nominal(args) => study::nominal(args),
        Command::Sweep(args) => study::sweep(args),
        Command::Run(args) => study::run_file(args),
        Command::Simulate(args) => simulate::simulate(args),
        Command::Margins(args) => robustness::margins(args),
        Command::Montecarlo(args) => robustness::montecarlo(args),
        Command::WorstCase(args) => robustness::worst_case(args),
        Command::Merge(args) => merge::merge(&args.out, &args.parts),
        Command::Reproduce(args) => report::reproduce(args),
        Command::Report(args) => report::report(args),
        Command::Tune(args) => tune::tune(args),
    }
}

/// The controllers of `selection`, as the library's request takes them.
fn selection(selection: &Selection) -> ControllerSelection {
    ControllerSelection {
        ids: selection.controllers.clone(),
        set: selection.set.clone(),
        config: selection.config.clone(),
        integrator: selection.integrator,
    }
}

/// The plant `--plant` names, registered by the program, else the paper's.
fn problem(option: &PlantOption) -> Result<Problem, ConfigError> {
    let Some(name) = &option.plant else {
        return Ok(Problem::default());
    };
    let name = name.trim();
    let plant = Registry::installed()
        .plant(name)
        .map_err(|reason| ConfigError::Malformed {
            what: Setting::Plant.into(),
            text: name.to_string(),
            reason,
        })?;
    Ok(Problem::on(plant.clone(), name))
}

/// The options of this command line that say how its runs ran (`--dt`, `--horizon`,
/// `--full-horizon`, `--plant`), each with its value, as given, each word after a space: the
/// end of a printed command that re-runs a result as this command ran it.
fn run_words() -> String {
    const WITH_VALUE: &[&str] = &["--dt", "--horizon", "--plant"];
    const SWITCHES: &[&str] = &["--full-horizon"];
    let mut words = String::new();
    let mut args = crate::arguments().into_iter();
    while let Some(arg) = args.next() {
        let named = |flag: &&str| {
            arg == *flag
                || arg
                    .strip_prefix(flag)
                    .is_some_and(|rest| rest.starts_with('='))
        };
        if WITH_VALUE.iter().any(named) {
            words.push(' ');
            words.push_str(&shell_word(&arg));
            if !arg.contains('=') {
                if let Some(value) = args.next() {
                    words.push(' ');
                    words.push_str(&shell_word(&value));
                }
            }
        } else if SWITCHES.contains(&arg.as_str()) {
            words.push(' ');
            words.push_str(&arg);
        }
    }
    words
}

/// The integration settings of `run`.
fn run_settings(run: &RunOptions) -> RunSettings {
    RunSettings {
        dt: run.dt,
        horizon: run.horizon,
        full_horizon: run.full_horizon,
    }
}

/// The work limits of `--max-steps` and `--max-memory`.
fn limits(limits: &LimitOptions) -> Limits {
    Limits {
        max_steps: limits.max_steps,
        max_memory_gib: limits.max_memory,
    }
}

/// Work above this many steps is long enough to say so before it starts.
const LONG_WORK_STEPS: f64 = 1e9;

/// Refuse `work` beyond the limits of `options` (blamed on the flags or on a study file's
/// settings, as `from` says); announce long work on stderr when no progress bar shows it
/// (stderr is not a terminal). Whether to go on: not for `--dry-run`, which prints the
/// estimate instead, as a JSON document when the command was asked for JSON (`json`).
fn admit(work: &Work, options: &LimitOptions, from: SettingsFrom, json: bool) -> Result<bool> {
    let admitted = limits(options).admit(work, from)?;
    let limits = admitted.limits;
    if options.dry_run && json {
        let verdict = serde_json::json!({
            "valid": true,
            "steps": work.steps,
            "memory_bytes": work.peak_bytes,
            "max_steps": limits.max_steps,
            "max_memory_bytes": limits.max_bytes,
        });
        print(&(serde_json::to_string_pretty(&verdict)? + "\n"))?;
        return Ok(false);
    }
    let estimate = format!(
        "up to {} RK4 steps (every run counted to the horizon; most stop earlier) and {} of memory; limits {} steps (--max-steps), {} (--max-memory)",
        approximately(work.steps),
        gib(work.peak_bytes),
        format_number(limits.max_steps),
        gib(limits.max_bytes)
    );
    if options.dry_run {
        print(&format!("valid; {estimate}\n"))?;
        return Ok(false);
    }
    if work.steps >= LONG_WORK_STEPS && !std::io::stderr().is_terminal() {
        eprintln!("estimate: {estimate}");
    }
    Ok(true)
}

fn stdout_is_terminal() -> bool {
    std::io::stdout().is_terminal()
}

/// `format`, or by default `table` on a terminal and `json` otherwise.
fn format_or_default<F>(format: Option<F>, table: F, json: F) -> F {
    format.unwrap_or(if stdout_is_terminal() { table } else { json })
}

/// `format`, or by default a table on a terminal and JSON otherwise.
fn list_format_or_default(format: Option<ListFormat>) -> ListFormat {
    format_or_default(format, ListFormat::Table, ListFormat::Json)
}

/// A progress bar of runs on a terminal; hidden when stderr is piped.
fn progress(total: usize, what: &str) -> ProgressBar {
    progress_of(total, what, "runs")
}

/// A progress bar counting `unit` on a terminal; hidden when stderr is piped.
fn progress_of(total: usize, what: &str, unit: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total as u64);
    let template = format!("{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{elapsed}})");
    bar.set_style(
        ProgressStyle::with_template(&template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

fn print(text: &str) -> Result<()> {
    print_bytes(text.as_bytes())
}

fn print_bytes(bytes: &[u8]) -> Result<()> {
    crate::write_stdout(bytes)
}

/// `text` as one word of a POSIX shell command: quoted when it holds anything but letters,
/// digits and `-_./=:,+`.
fn shell_word(text: &str) -> String {
    let plain = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+".contains(c));
    if plain {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

/// This command line without the flags `flags` and their values: what the merged output says
/// ran it (without `--shard`), or the command a worst point is simulated again by (without
/// `--at`, `--budget` and `--seed`).
fn command_without(flags: &[&str]) -> String {
    let mut words = vec![crate::program().to_string()];
    let mut args = crate::arguments().into_iter();
    while let Some(arg) = args.next() {
        if flags.contains(&arg.as_str()) {
            args.next();
        } else if !flags.iter().any(|flag| {
            arg.strip_prefix(flag)
                .is_some_and(|rest| rest.starts_with('='))
        }) {
            words.push(shell_word(&arg));
        }
    }
    words.join(" ")
}

/// How the command line words the settings a request names: by their flags.
fn names() -> naive_control::request::Names {
    flags::flag
}
