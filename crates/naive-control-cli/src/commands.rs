//! The commands: each turns validated arguments into a library call and prints the result.

use crate::args::{
    Cli, Command, ListFormat, ObjectiveArg, RunOptions, Selection, StudyFormat, TrajectoryFormat,
};
use crate::render;
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use naive_control::control::ControllerId;
use naive_control::error::ConfigError;
use naive_control::experiment::suite::{SignalOptions, TestId};
use naive_control::experiment::{run_observed, run_study_with_progress, Study};
use naive_control::params::parse_number;
use naive_control::plant::DoubleIntegrator;
use naive_control::report::tuning::{tuning_markdown, write_tuning_report};
use naive_control::report::{reproduce, ReproduceOptions};
use naive_control::setup::{
    build_controllers, overrides_from_toml, parse_controller_list_or, Override,
};
use naive_control::sim::{SimConfig, TrajectoryRecorder};
use naive_control::tuning::{tune, Objective, TuneRequest};
use std::io::{IsTerminal, Write};

/// Run one command.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::List { format } => list(format),
        Command::Nominal {
            selection,
            run,
            format,
        } => nominal(&selection, &run, format),
        Command::Sweep {
            test,
            selection,
            values,
            m0,
            seed,
            frequency,
            amplitude,
            run,
            format,
        } => {
            let signals = SignalOptions {
                frequency: parse_number("--frequency", &frequency)?,
                amplitude: parse_number("--amplitude", &amplitude)?,
            };
            sweep(
                &test,
                &selection,
                values.as_deref(),
                m0.as_deref(),
                &seed,
                &signals,
                &run,
                format,
            )
        }
        Command::Simulate {
            controller,
            q1,
            q2,
            set,
            config,
            run,
            every,
            format,
            svg,
        } => {
            let overrides = overrides(config.as_deref(), &set)?;
            simulate(&controller, &q1, &q2, &overrides, &run, every, format, svg)
        }
        Command::Reproduce {
            out,
            tune_budget,
            run,
        } => reproduce_command(out, &tune_budget, &run),
        Command::Tune {
            controller,
            all,
            params,
            budget,
            seed,
            objective,
            set,
            config,
            out,
            run,
            format,
        } => {
            let overrides = overrides(config.as_deref(), &set)?;
            let settings = TuneSettings {
                params: params.as_deref(),
                budget: &budget,
                seed: &seed,
                objective,
                run: &run,
                format,
            };
            match (controller, all) {
                (Some(id), false) => tune_one(&id, &overrides, &settings),
                _ => tune_every(&overrides, &settings, &out),
            }
        }
    }
}

fn sim_config(run: &RunOptions) -> Result<SimConfig> {
    let dt = parse_number("--dt", &run.dt)?;
    let horizon = parse_number("--horizon", &run.horizon)?;
    let mut config = SimConfig::new(dt, horizon)?;
    config.early_stop = !run.full_horizon;
    Ok(config)
}

/// The overrides of a config file (if any) followed by the `--set` items, which win.
fn overrides(config: Option<&std::path::Path>, set: &[String]) -> Result<Vec<Override>> {
    let mut all = match config {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Malformed {
                what: "--config file",
                text: path.display().to_string(),
                reason: e.to_string(),
            })?;
            overrides_from_toml(&text).map_err(|e| ConfigError::Malformed {
                what: "--config file",
                text: path.display().to_string(),
                reason: e.to_string(),
            })?
        }
        None => Vec::new(),
    };
    for item in set {
        all.push(item.parse::<Override>()?);
    }
    Ok(all)
}

fn stdout_is_terminal() -> bool {
    std::io::stdout().is_terminal()
}

/// A progress bar on a terminal; hidden when stderr is piped.
fn progress(total: usize, what: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} runs ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

fn print(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        // A closed pipe (`| head`) is not a failure of ours.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other.context("cannot write to standard output"),
    }
}

fn list(format: Option<ListFormat>) -> Result<()> {
    let format = format.unwrap_or(if stdout_is_terminal() {
        ListFormat::Table
    } else {
        ListFormat::Json
    });
    match format {
        ListFormat::Table => print(&render::controller_table()),
        ListFormat::Json => print(&render::controller_json()?),
    }
}

fn selected_controllers(
    selection: &Selection,
    default: &[ControllerId],
) -> Result<Vec<naive_control::control::AnyController>> {
    let ids = parse_controller_list_or(selection.controllers.as_deref(), default)?;
    let overrides = overrides(selection.config.as_deref(), &selection.set)?;
    let controllers = build_controllers(&ids, &overrides)?;
    match &selection.integrator {
        None => Ok(controllers),
        Some(text) => {
            let gain = parse_number("--integrator", text)?;
            Ok(controllers
                .into_iter()
                .map(|c| c.with_integrator(gain))
                .collect::<Result<Vec<_>, _>>()?)
        }
    }
}

fn nominal(selection: &Selection, run: &RunOptions, format: Option<StudyFormat>) -> Result<()> {
    let config = sim_config(run)?;
    let study = Study::nominal(
        selected_controllers(selection, ControllerId::TABLE1)?,
        config,
    );
    print_study(&study, "nominal", format)
}

/// A comma-separated list of numbers, each checked.
fn parse_list(what: &'static str, text: &str) -> Result<Vec<f64>> {
    let items: Vec<&str> = text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if items.is_empty() {
        return Err(ConfigError::Malformed {
            what,
            text: text.to_string(),
            reason: "the list is empty".into(),
        }
        .into());
    }
    Ok(items
        .into_iter()
        .map(|item| parse_number(what, item))
        .collect::<Result<Vec<_>, _>>()?)
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    test: &str,
    selection: &Selection,
    values: Option<&str>,
    m0: Option<&str>,
    seed: &str,
    signals: &SignalOptions,
    run: &RunOptions,
    format: Option<StudyFormat>,
) -> Result<()> {
    let test: TestId = test.parse()?;
    let config = sim_config(run)?;
    let values = values.map(|v| parse_list("--values", v)).transpose()?;
    let m0 = m0.map(|v| parse_list("--m0", v)).transpose()?;
    let seed: u64 = seed.trim().parse().map_err(|_| ConfigError::Malformed {
        what: "--seed",
        text: seed.to_string(),
        reason: "not a non-negative integer".into(),
    })?;
    let study = test.study_with(
        selected_controllers(selection, ControllerId::SUITE)?,
        config,
        values.as_deref(),
        m0.as_deref(),
        seed,
        signals,
    )?;
    print_study(&study, test.as_str(), format)
}

fn print_study(study: &Study, what: &str, format: Option<StudyFormat>) -> Result<()> {
    let bar = progress(study.run_count(), what);
    let result = run_study_with_progress(study, &|| bar.inc(1));
    bar.finish_and_clear();
    let format = format.unwrap_or(if stdout_is_terminal() {
        StudyFormat::Table
    } else {
        StudyFormat::Json
    });
    match format {
        StudyFormat::Table => print(&render::study_table(&result)),
        StudyFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
        StudyFormat::Csv => print(&render::study_csv(&result)),
    }
}

#[allow(clippy::too_many_arguments)]
fn simulate(
    controller: &str,
    q1: &str,
    q2: &str,
    overrides: &[Override],
    run: &RunOptions,
    every: u64,
    format: TrajectoryFormat,
    svg: Option<std::path::PathBuf>,
) -> Result<()> {
    let config = sim_config(run)?;
    let id: ControllerId = controller.parse()?;
    let q10 = parse_number("--q1", q1)?;
    let q20 = parse_number("--q2", q2)?;
    if every == 0 {
        return Err(ConfigError::OutOfRange {
            name: "--every".into(),
            value: 0.0,
            allowed: "an integer ≥ 1".into(),
        }
        .into());
    }
    let law = build_controllers(&[id], overrides)?.remove(0);
    if let Some(path) = &svg {
        naive_control::report::output::check_output_file("--svg", path)?;
    }
    let expected = (config.horizon / config.dt) as usize;
    const MAX_ROWS: usize = 20_000_000;
    if expected / every as usize > MAX_ROWS {
        return Err(ConfigError::OutOfRange {
            name: "--every".into(),
            value: every as f64,
            allowed: format!(
                "at least {} for {} steps (at most {MAX_ROWS} output rows)",
                expected / MAX_ROWS + 1,
                expected
            ),
        }
        .into());
    }
    let mut recorder = TrajectoryRecorder::new(every, expected);
    let result = run_observed(
        &DoubleIntegrator::nominal(),
        &law,
        &config,
        [q10, q20],
        &mut recorder,
    );
    let trajectory = recorder.finish();
    if let Some(path) = &svg {
        let title = format!(
            "{} ({id}) from ({q10}, {q20}): {}",
            id.properties().name,
            result.outcome
        );
        naive_control::report::trajectory_plot::draw_trajectory(path, &title, &trajectory)?;
    }
    eprintln!("{id} from ({q10}, {q20}): {}", result.outcome);
    match format {
        TrajectoryFormat::Csv => print(&render::trajectory_csv(&trajectory)),
        TrajectoryFormat::Json => print(&render::trajectory_json(
            &law,
            &config,
            &result,
            &trajectory,
        )?),
    }
}

fn reproduce_command(out: std::path::PathBuf, tune_budget: &str, run: &RunOptions) -> Result<()> {
    let config = sim_config(run)?;
    let tune_budget: usize = tune_budget
        .trim()
        .parse()
        .map_err(|_| ConfigError::Malformed {
            what: "--tune-budget",
            text: tune_budget.to_string(),
            reason: "not a positive integer".into(),
        })?;
    naive_control::tuning::check_budget(ControllerId::TABLE1, tune_budget, "--tune-budget")?;
    naive_control::report::check_report_dir("--out", &out)?;
    let options = ReproduceOptions {
        out_dir: out.clone(),
        config,
        tune_budget,
    };
    let total: usize = naive_control::report::sections()
        .iter()
        .map(|s| s.run_count(&options))
        .sum();
    let bar = progress(total, "reproduce");
    let started = std::time::Instant::now();
    let summaries = reproduce(&options, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let mut text = String::new();
    for s in &summaries {
        text.push_str(&format!("{}\n  {}\n", s.title, s.summary));
        for (file, _) in &s.files {
            text.push_str(&format!("  wrote {}\n", out.join(file).display()));
        }
    }
    text.push_str(&format!(
        "report written to {} in {:.1} s (start at {})\n",
        out.display(),
        started.elapsed().as_secs_f64(),
        out.join("index.md").display()
    ));
    eprint!("{text}");
    for s in &summaries {
        if let Some(display) = &s.display {
            print(display)?;
        }
    }
    Ok(())
}

/// The `tune` options shared by one controller and `--all`.
struct TuneSettings<'a> {
    params: Option<&'a str>,
    budget: &'a str,
    seed: &'a str,
    objective: ObjectiveArg,
    run: &'a RunOptions,
    format: Option<ListFormat>,
}

impl TuneSettings<'_> {
    /// The request for `id`, its starting point the paper's tuning with `overrides` applied.
    fn request(&self, id: ControllerId, overrides: &[Override]) -> Result<TuneRequest> {
        let mine: Vec<Override> = overrides
            .iter()
            .filter(|o| o.controller == id)
            .cloned()
            .collect();
        let base = build_controllers(&[id], &mine)?.remove(0).params().clone();
        let budget: usize = self
            .budget
            .trim()
            .parse()
            .map_err(|_| ConfigError::Malformed {
                what: "--budget",
                text: self.budget.to_string(),
                reason: "not a positive integer".into(),
            })?;
        let seed: u64 = self
            .seed
            .trim()
            .parse()
            .map_err(|_| ConfigError::Malformed {
                what: "--seed",
                text: self.seed.to_string(),
                reason: "not a non-negative integer".into(),
            })?;
        let free = self.params.map(|p| {
            p.split(',')
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect::<Vec<_>>()
        });
        if free.as_ref().is_some_and(|f| f.is_empty()) {
            return Err(ConfigError::Malformed {
                what: "--params",
                text: self.params.unwrap_or_default().to_string(),
                reason: "the list is empty".into(),
            }
            .into());
        }
        Ok(TuneRequest {
            id,
            base,
            free,
            objective: match self.objective {
                ObjectiveArg::Nominal => Objective::Nominal,
                ObjectiveArg::Robust => Objective::Robust,
            },
            budget,
            seed,
            config: sim_config(self.run)?,
        })
    }

    fn format(&self) -> ListFormat {
        self.format.unwrap_or(if stdout_is_terminal() {
            ListFormat::Table
        } else {
            ListFormat::Json
        })
    }
}

/// A progress bar counting evaluations; hidden when stderr is piped.
fn evaluation_progress(total: usize, what: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} evaluations ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

fn tune_one(id: &str, overrides: &[Override], settings: &TuneSettings<'_>) -> Result<()> {
    let id: ControllerId = id.parse()?;
    if let Some(stray) = overrides.iter().find(|o| o.controller != id) {
        return Err(ConfigError::Malformed {
            what: "--set item",
            text: format!("{}.{}={}", stray.controller, stray.param, stray.value),
            reason: format!("only {id} is being tuned"),
        }
        .into());
    }
    let request = settings.request(id, overrides)?;
    let bar = evaluation_progress(request.budget, &format!("tune {id}"));
    let started = std::time::Instant::now();
    let result = tune(&request, &|| bar.inc(1))?;
    bar.finish_and_clear();
    eprintln!(
        "tuned {id} in {:.1} s ({} evaluations)",
        started.elapsed().as_secs_f64(),
        result.evaluations
    );
    match settings.format() {
        ListFormat::Table => print(&render::tune_table(&result)),
        ListFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
    }
}

fn tune_every(
    overrides: &[Override],
    settings: &TuneSettings<'_>,
    out: &std::path::Path,
) -> Result<()> {
    naive_control::report::output::check_output_dir("--out", out)?;
    let requests = ControllerId::ALL
        .iter()
        .map(|&id| settings.request(id, overrides))
        .collect::<Result<Vec<_>>>()?;
    let total = requests.iter().map(|r| r.budget).sum();
    let bar = evaluation_progress(total, "tune --all");
    let started = std::time::Instant::now();
    let mut results = Vec::new();
    for request in &requests {
        bar.set_message(format!("tune {}", request.id));
        let one = std::time::Instant::now();
        let result = tune(request, &|| bar.inc(1))?;
        bar.suspend(|| {
            eprintln!(
                "tuned {} in {:.1} s ({} evaluations)",
                request.id,
                one.elapsed().as_secs_f64(),
                result.evaluations
            )
        });
        results.push(result);
    }
    bar.finish_and_clear();
    let files = write_tuning_report(out, &results)?;
    for (file, _) in &files {
        eprintln!("wrote {}", out.join(file).display());
    }
    eprintln!("tuned all in {:.1} s", started.elapsed().as_secs_f64());
    match settings.format() {
        ListFormat::Table => print(&tuning_markdown(&results)),
        ListFormat::Json => print(&(serde_json::to_string_pretty(&results)? + "\n")),
    }
}
