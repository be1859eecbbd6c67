//! The commands: each turns validated arguments into a library call and prints the result.

use crate::args::{
    Cli, Command, LimitOptions, ListFormat, MarginsFormat, ObjectiveArg, RunOptions, Selection,
    StudyFormat, TrajectoryFormat, WorstCaseFormat,
};
use crate::render;
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use naive_control::control::ControllerId;
use naive_control::error::ConfigError;
use naive_control::experiment::suite::{Grid, SignalOptions, TestId};
use naive_control::experiment::{
    approximately, gib, initial_conditions, recorded_rows, recorded_run, single_run, Condition,
    Runner, Study, StudyResult, Work, WorkLimits,
};
use naive_control::merge::{study_part_digests, take_points, MergeError};
use naive_control::params::format_number;
use naive_control::plant::PlantModel;
use naive_control::report::output::check_output_dir;
use naive_control::report::tuning::{tuning_markdown, write_tuning_report};
use naive_control::report::{reproduce, reproduce_work, ReproduceOptions};
use naive_control::robustness::montecarlo::{
    shard_range, MonteCarlo, MonteCarloSettings, SummaryBuilder, Uncertainty,
};
use naive_control::robustness::parts;
use naive_control::robustness::{
    margins_work, sides_of, MarginSetting, MarginSide, MarginsResult, Tolerance, WorstCaseSearch,
    WorstCaseSettings,
};
use naive_control::scenario::{ConditionSpec, Knob};
use naive_control::setup::{
    build_controllers, check_no_repeats, list_items, overrides_from_toml, parse_controller_list_or,
    Override,
};
use naive_control::sim::{Row, Trajectory};
use naive_control::sim::{SimConfig, TrajectoryRecorder};
use naive_control::study_file::{OutputFormat, StudyFile};
use naive_control::tuning::{tune, Objective, TuneRequest};
use std::cell::RefCell;
use std::io::{IsTerminal, Write};
use std::rc::Rc;

/// Run one command.
pub fn run(cli: Cli) -> Result<()> {
    // Each command validates all its input and bounds its work before running any of it.
    match cli.command {
        Command::List { format } => list(format),
        Command::Nominal {
            selection,
            run,
            no_mirror,
            format,
        } => nominal(&selection, &run, !no_mirror, format),
        Command::Sweep {
            test,
            selection,
            values,
            m0,
            seed,
            frequency,
            amplitude,
            run,
            shard,
            no_mirror,
            format,
        } => {
            let test: TestId = test.parse()?;
            let signals = signal_options(test, frequency, amplitude)?;
            let seed = match seed {
                Some(seed) if test != TestId::Noise => {
                    return Err(ConfigError::Malformed {
                        what: "--seed",
                        text: seed.to_string(),
                        reason: format!("only the noise test draws random numbers, not '{test}'"),
                    }
                    .into())
                }
                Some(seed) => seed,
                None => 0,
            };
            sweep(
                test,
                &selection,
                values.as_deref(),
                m0.as_deref(),
                seed,
                &signals,
                &run,
                !no_mirror,
                format,
                shard,
            )
        }
        Command::Run {
            file,
            set,
            figures,
            shard,
            limits,
            no_mirror,
            format,
        } => {
            let given = set_items::<String>(&set)?;
            let output = FileOutput {
                format,
                figures,
                mirror_pairs: !no_mirror,
                shard,
            };
            run_file(&file, &given, limits, output)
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
            html,
        } => {
            let overrides = overrides(config.as_deref(), &set)?;
            let pictures = Pictures { svg, html };
            simulate(
                &controller,
                [q1, q2],
                &overrides,
                &run,
                every,
                format,
                pictures,
            )
        }
        Command::Margins {
            selection,
            tests,
            m0,
            tol,
            seed,
            study,
            run,
            format,
        } => {
            let request = MarginsRequest {
                tests: tests.as_deref(),
                m0: m0.as_deref(),
                tol,
                seed,
                format,
            };
            match study {
                Some(path) => margins_of_file(&path, &selection.set, &request, run.limits),
                None => margins(&selection, &request, &run),
            }
        }
        Command::Montecarlo {
            file,
            samples,
            seed,
            uncertain,
            selection,
            run,
            shard,
            sample,
        } => {
            let request = MonteCarloRequest {
                samples,
                seed,
                shard,
                sample,
            };
            montecarlo(file.as_deref(), &uncertain, &selection, &run, &request)
        }
        Command::WorstCase {
            file,
            uncertain,
            budget,
            seed,
            at,
            selection,
            run,
            format,
        } => {
            let request = WorstCaseRequest {
                budget,
                seed,
                at: &at,
                format,
            };
            worst_case(file.as_deref(), &uncertain, &selection, &run, &request)
        }
        Command::Merge { out, parts } => merge(&out, &parts),
        Command::Reproduce {
            out,
            tune_budget,
            margin_tol,
            run,
        } => reproduce_command(out, tune_budget, margin_tol, &run),
        Command::Tune {
            controller,
            study,
            all,
            params,
            budget,
            seed,
            objective,
            max_chattering,
            integrator,
            set,
            config,
            out,
            run,
            format,
        } => {
            let objective = match objective {
                ObjectiveArg::Nominal => Objective::Nominal,
                ObjectiveArg::Robust => Objective::Robust,
                ObjectiveArg::Integrator => {
                    let gain = GainOptions {
                        controller: controller.as_deref(),
                        elsewhere: [
                            ("--all", all),
                            ("--study", study.is_some()),
                            ("--params", params.is_some()),
                            ("--out", out.is_some()),
                            ("--max-chattering", max_chattering.is_some()),
                        ],
                        start: integrator,
                        budget,
                        seed,
                    };
                    return tune_integrator_gain(
                        &gain,
                        &overrides(config.as_deref(), &set)?,
                        &run,
                        format,
                    );
                }
            };
            if let Some(k) = integrator {
                return Err(ConfigError::Malformed {
                    what: "--integrator",
                    text: format_number(k),
                    reason: "only --objective integrator starts from a gain".into(),
                }
                .into());
            }
            let settings = TuneSettings {
                params: params.as_deref(),
                budget: budget.unwrap_or(naive_control::tuning::DEFAULT_BUDGET),
                seed,
                objective,
                max_chattering,
                run: &run,
                format,
            };
            if let Some(path) = study {
                let name = controller.unwrap_or_default();
                return tune_file(&path, &name, &set_items::<String>(&set)?, &settings);
            }
            let overrides = overrides(config.as_deref(), &set)?;
            match (controller, all) {
                (Some(_), false) if out.is_some() => Err(ConfigError::Malformed {
                    what: "--out",
                    text: out.unwrap_or_default().display().to_string(),
                    reason: "only tune --all writes files; one tuning prints to stdout".into(),
                }
                .into()),
                (Some(id), false) => tune_one(&id, &overrides, &settings),
                _ => tune_every(
                    &overrides,
                    &settings,
                    out.as_deref()
                        .unwrap_or(naive_control::report::default_out_dir()),
                ),
            }
        }
    }
}

/// The signals of a response test; `--frequency` and `--amplitude` are refused where the test
/// has no signal they would shape.
fn signal_options(
    test: TestId,
    frequency: Option<f64>,
    amplitude: Option<f64>,
) -> Result<SignalOptions> {
    let mut signals = SignalOptions::default();
    let sine = matches!(test, TestId::DisturbanceSine | TestId::CommandSine);
    let unused = |flag: &'static str, value: f64, takes: &str| ConfigError::Malformed {
        what: flag,
        text: format_number(value),
        reason: format!("only {takes} take {flag}, not '{test}'"),
    };
    if let Some(frequency) = frequency {
        if !sine {
            return Err(unused(
                "--frequency",
                frequency,
                "disturbance-sine and command-sine",
            )
            .into());
        }
        signals.frequency = frequency;
    }
    if let Some(amplitude) = amplitude {
        if !test.follows_a_command() {
            return Err(unused("--amplitude", amplitude, "command-step and command-sine").into());
        }
        signals.amplitude = amplitude;
    }
    Ok(signals)
}

/// The work limits of `--max-steps` and `--max-memory`.
fn work_limits(run: &RunOptions) -> WorkLimits {
    WorkLimits {
        max_steps: run.limits.max_steps,
        max_bytes: run.limits.max_memory * 1024.0 * 1024.0 * 1024.0,
    }
}

/// Work above this many steps is long enough to say so before it starts.
const LONG_WORK_STEPS: f64 = 1e9;

/// Refuse `work` beyond the limits of `run`; announce long work on stderr when no progress bar
/// shows it (stderr is not a terminal). Whether to go on: not for `--dry-run`, which prints
/// the estimate instead, as a JSON document when the command was asked for JSON (`json`).
fn admit(work: &Work, run: &RunOptions, json: bool) -> Result<bool> {
    let limits = work_limits(run);
    limits.check(work)?;
    if run.limits.dry_run && json {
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
    if run.limits.dry_run {
        print(&format!("valid; {estimate}\n"))?;
        return Ok(false);
    }
    if work.steps >= LONG_WORK_STEPS && !std::io::stderr().is_terminal() {
        eprintln!("estimate: {estimate}");
    }
    Ok(true)
}

fn sim_config(run: &RunOptions) -> Result<SimConfig> {
    let mut config = SimConfig::new(run.dt, run.horizon)?;
    config.early_stop = !run.full_horizon;
    Ok(config)
}

/// The overrides of a config file (if any) followed by the `--set` items, which win.
fn overrides(config: Option<&std::path::Path>, set: &[String]) -> Result<Vec<Override>> {
    let mut all = match config {
        Some(path) => {
            let text = naive_control::input::read_text(
                "--config file",
                path,
                naive_control::setup::MAX_CONFIG_BYTES,
            )?;
            overrides_from_toml(&text).map_err(|e| ConfigError::Malformed {
                what: "--config file",
                text: path.display().to_string(),
                reason: match e {
                    ConfigError::Malformed { reason, .. } => reason,
                    other => other.to_string(),
                },
            })?
        }
        None => Vec::new(),
    };
    all.extend(set_items::<ControllerId>(set)?);
    Ok(all)
}

fn stdout_is_terminal() -> bool {
    std::io::stdout().is_terminal()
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

/// `format`, or by default a table on a terminal and JSON otherwise.
fn list_format_or_default(format: Option<ListFormat>) -> ListFormat {
    format.unwrap_or(if stdout_is_terminal() {
        ListFormat::Table
    } else {
        ListFormat::Json
    })
}

fn list(format: Option<ListFormat>) -> Result<()> {
    match list_format_or_default(format) {
        ListFormat::Table => print(&render::controller_table()),
        ListFormat::Json => print(&render::controller_json()?),
    }
}

fn selected_controllers(
    selection: &Selection,
    default: &[ControllerId],
) -> Result<Vec<naive_control::engine::AnyController>> {
    let ids = parse_controller_list_or(selection.controllers.as_deref(), default)?;
    let overrides = overrides(selection.config.as_deref(), &selection.set)?;
    let controllers = build_controllers(&ids, &overrides)?;
    match selection.integrator {
        None => Ok(controllers),
        Some(gain) => Ok(controllers
            .into_iter()
            .map(|c| c.with_integrator(gain))
            .collect::<Result<Vec<_>, _>>()?),
    }
}

fn nominal(
    selection: &Selection,
    run: &RunOptions,
    mirror_pairs: bool,
    format: Option<StudyFormat>,
) -> Result<()> {
    let config = sim_config(run)?;
    let study = Study {
        mirror_pairs,
        ..Study::nominal(
            selected_controllers(selection, ControllerId::table1())?,
            config,
        )
    };
    if !admit(&study.work()?, run, format == Some(StudyFormat::Json))? {
        return Ok(());
    }
    print_study(&study, "nominal", format, None)
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    test: TestId,
    selection: &Selection,
    values: Option<&[f64]>,
    m0: Option<&[f64]>,
    seed: u64,
    signals: &SignalOptions,
    run: &RunOptions,
    mirror_pairs: bool,
    format: Option<StudyFormat>,
    shard: Option<(u64, u64)>,
) -> Result<()> {
    let config = sim_config(run)?;
    let study = Study {
        mirror_pairs,
        ..test
            .study(selected_controllers(selection, ControllerId::suite())?)
            .config(config)
            .grid(Grid { values, m0 })
            .seed(seed)
            .signals(signals)
            .build()?
    };
    if !admit(&study.work()?, run, format == Some(StudyFormat::Json))? {
        return Ok(());
    }
    print_study(&study, test.as_str(), format, shard)
}

/// What `margins` was asked for, besides the controllers and the run settings.
struct MarginsRequest<'a> {
    tests: Option<&'a str>,
    m0: Option<&'a [f64]>,
    tol: f64,
    /// the noise test's base seed, if given (the default is 0)
    seed: Option<u64>,
    format: Option<MarginsFormat>,
}

impl MarginsRequest<'_> {
    /// The sides to search, every test and mass checked.
    fn sides(&self, horizon: f64) -> Result<Vec<MarginSide>> {
        let tests: Vec<TestId> = match self.tests {
            Some(list) => list_items("tests", list)?
                .into_iter()
                .map(str::parse)
                .collect::<Result<_, _>>()?,
            None => TestId::ALL
                .iter()
                .copied()
                .filter(|t| t.has_grid())
                .collect(),
        };
        if self.m0.is_some() && !tests.contains(&TestId::Appendage) {
            return Err(ConfigError::Malformed {
                what: "m0",
                text: self
                    .m0
                    .unwrap_or_default()
                    .iter()
                    .map(|&m| format_number(m))
                    .collect::<Vec<_>>()
                    .join(","),
                reason: "only the appendage test has appendage masses".into(),
            }
            .into());
        }
        if let Some(seed) = self.seed.filter(|_| !tests.contains(&TestId::Noise)) {
            return Err(ConfigError::Malformed {
                what: "--seed",
                text: seed.to_string(),
                reason: "only the noise test draws random numbers, and the tests searched do not \
                         include it"
                    .into(),
            }
            .into());
        }
        let m0 = self.m0.unwrap_or(&TestId::DEFAULT_APPENDAGE_MASSES);
        Ok(sides_of(&tests, m0, horizon)?)
    }
}

fn margins(selection: &Selection, request: &MarginsRequest<'_>, run: &RunOptions) -> Result<()> {
    let config = sim_config(run)?;
    let controllers = selected_controllers(selection, ControllerId::suite())?;
    let sides = request.sides(config.horizon)?;
    let tolerance = Tolerance::relative(request.tol)?;
    let initial = initial_conditions();
    let work = margins_work(&controllers, &sides, &config, &initial)?;
    if !admit(&work, run, request.format == Some(MarginsFormat::Json))? {
        return Ok(());
    }
    let base = PlantModel::default();
    let setting = MarginSetting {
        base: &base,
        config: &config,
        initial: &initial,
        seed: request.seed.unwrap_or(0),
        tolerance,
    };
    print_margins(&controllers, &sides, &setting, request.format)
}

/// `margins --study FILE`: the file's controllers, initial conditions and run settings.
fn margins_of_file(
    path: &std::path::Path,
    set: &[String],
    request: &MarginsRequest<'_>,
    limits: LimitOptions,
) -> Result<()> {
    let file = read_study_file(path, &set_items::<String>(set)?)?;
    if let Some(condition) = file.condition.describe(&[]) {
        return Err(ConfigError::Malformed {
            what: "--study",
            text: path.display().to_string(),
            reason: format!(
                "its [condition] sets {condition}: margins start from the nominal plant, so the \
                 file must have no [condition]"
            ),
        }
        .into());
    }
    if !file.swept.is_empty() {
        return Err(ConfigError::Malformed {
            what: "--study",
            text: path.display().to_string(),
            reason: format!(
                "it sweeps {}: margins search each test's parameter themselves, so the file \
                 must have no [sweep]",
                file.swept.join(", ")
            ),
        }
        .into());
    }
    let run = file_run_options(&file, limits);
    let config = file.study.config;
    let sides = request.sides(config.horizon)?;
    let tolerance = Tolerance::relative(request.tol)?;
    let controllers = &file.study.controllers;
    let work = margins_work(controllers, &sides, &config, &file.study.initial)?;
    if !admit_file(&work, &run, request.format == Some(MarginsFormat::Json))? {
        return Ok(());
    }
    let base = PlantModel::default();
    let setting = MarginSetting {
        base: &base,
        config: &config,
        initial: &file.study.initial,
        seed: request.seed.unwrap_or(0),
        tolerance,
    };
    print_margins(controllers, &sides, &setting, request.format)
}

/// Find the margins with a progress bar (one tick per search) and print them.
fn print_margins(
    controllers: &[naive_control::engine::AnyController],
    sides: &[MarginSide],
    setting: &MarginSetting<'_, PlantModel>,
    format: Option<MarginsFormat>,
) -> Result<()> {
    let bar = progress_of(controllers.len() * sides.len(), "margins", "searches");
    let result = MarginsResult::find(controllers, sides, setting, &|| bar.inc(1));
    bar.finish_and_clear();
    let format = format.unwrap_or(if stdout_is_terminal() {
        MarginsFormat::Table
    } else {
        MarginsFormat::Json
    });
    match format {
        MarginsFormat::Table => print(&render::margins_table(&result)),
        MarginsFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
        MarginsFormat::Markdown => print(&result.to_markdown()),
    }
}

/// What `montecarlo` was asked to run, besides the study.
struct MonteCarloRequest {
    samples: u64,
    seed: u64,
    shard: Option<(u64, u64)>,
    sample: Option<u64>,
}

/// This command line without the flags `flags` and their values: what the merged output says
/// ran it (without `--shard`), or the command a worst point is simulated again by (without
/// `--at`, `--budget` and `--seed`).
fn command_without(flags: &[&str]) -> String {
    let mut words = vec!["naive-control".to_string()];
    let mut args = std::env::args().skip(1);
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

/// What a Monte Carlo or a worst-case search runs: a study file's `[uncertain]` table,
/// controllers, initial conditions, run settings and `[condition]`, or the flags'.
struct UncertainSource {
    base: ConditionSpec,
    uncertain: Vec<Uncertainty>,
    controllers: Vec<naive_control::engine::AnyController>,
    config: SimConfig,
    initial: Vec<[f64; 2]>,
    /// the run settings and limits the work is admitted by
    run: RunOptions,
    /// whether the study file gave it (its limits' messages name its keys)
    from_file: bool,
}

impl UncertainSource {
    fn read(
        file: Option<&std::path::Path>,
        uncertain: &[String],
        selection: &Selection,
        run: &RunOptions,
    ) -> Result<Self> {
        match file {
            Some(path) => {
                let file = read_study_file(path, &set_items::<String>(&selection.set)?)?;
                if file.uncertain.is_empty() {
                    return Err(ConfigError::Malformed {
                        what: "study file",
                        text: path.display().to_string(),
                        reason: "it has no [uncertain] table of keys and their ranges".into(),
                    }
                    .into());
                }
                Ok(UncertainSource {
                    run: file_run_options(&file, run.limits),
                    base: file.condition.clone(),
                    uncertain: file.uncertain.clone(),
                    controllers: file.study.controllers.clone(),
                    config: file.study.config,
                    initial: file.study.initial.clone(),
                    from_file: true,
                })
            }
            None if uncertain.is_empty() => Err(ConfigError::Malformed {
                what: "--uncertain",
                text: String::new(),
                reason: "give at least one KEY=DISTRIBUTION (e.g. mass=uniform:0.5:2) or a \
                         study file with an [uncertain] table"
                    .into(),
            }
            .into()),
            None => Ok(UncertainSource {
                config: sim_config(run)?,
                uncertain: uncertain
                    .iter()
                    .map(|u| Uncertainty::from_item("--uncertain", u))
                    .collect::<Result<Vec<_>, _>>()?,
                controllers: selected_controllers(selection, ControllerId::suite())?,
                base: ConditionSpec::default(),
                initial: initial_conditions().to_vec(),
                run: RunOptions { ..*run },
                from_file: false,
            }),
        }
    }
}

/// Admit `work` by a study file's limits (`from_file`) or the flags'.
fn admit_source(work: &Work, run: &RunOptions, from_file: bool, json: bool) -> Result<bool> {
    if from_file {
        admit_file(work, run, json)
    } else {
        admit(work, run, json)
    }
}

fn montecarlo(
    file: Option<&std::path::Path>,
    uncertain: &[String],
    selection: &Selection,
    run: &RunOptions,
    request: &MonteCarloRequest,
) -> Result<()> {
    let source = UncertainSource::read(file, uncertain, selection, run)?;
    let (run, from_file) = (source.run, source.from_file);
    let study = MonteCarlo::new(MonteCarloSettings {
        plant: PlantModel::default(),
        base: source.base,
        uncertain: source.uncertain,
        controllers: source.controllers,
        config: source.config,
        initial: source.initial,
        samples: request.samples,
        seed: request.seed,
    })?;
    let range = match (request.sample, request.shard) {
        (Some(k), _) if k >= request.samples => {
            return Err(ConfigError::OutOfRange {
                name: "--sample".into(),
                value: k as f64,
                allowed: format!(
                    "0 to {}: the samples are numbered from 0",
                    request.samples - 1
                ),
            }
            .into())
        }
        (Some(k), _) => k..k + 1,
        (None, Some((index, count))) => study.shard(index, count),
        (None, None) => 0..request.samples,
    };
    let work = study.work(range.end - range.start)?;
    if !admit_source(&work, &run, from_file, false)? {
        return Ok(());
    }
    if request.sample.is_some() {
        let record = study.run_sample(range.start);
        return print(&(serde_json::to_string(&record)? + "\n"));
    }
    let command = command_without(&["--shard"]);
    let bar = progress_of((range.end - range.start) as usize, "montecarlo", "samples");
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    let mut failed: Option<std::io::Error> = None;
    let write_line = |out: &mut dyn Write, text: String, failed: &mut Option<std::io::Error>| {
        if failed.is_none() {
            if let Err(e) = writeln!(out, "{text}") {
                *failed = Some(e);
            }
        }
    };
    let header =
        serde_json::to_string(&serde_json::json!({ "montecarlo": study.header(&command) }))?;
    let header_digest = parts::digest_of_line(&header);
    write_line(&mut out, header, &mut failed);
    let mut lines_digest = parts::LinesDigest::new();
    let ids = study
        .controllers
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    let mut summary = SummaryBuilder::new(ids);
    study.run_range(range, &mut |record| {
        summary.add_record(&record);
        bar.inc(1);
        match serde_json::to_string(&record) {
            Ok(line) => {
                lines_digest.line(&line);
                write_line(&mut out, line, &mut failed)
            }
            Err(e) => failed = failed.take().or(Some(std::io::Error::other(e))),
        }
    });
    bar.finish_and_clear();
    let last = match request.shard {
        Some((index, count)) => serde_json::json!({
            "part": {
                "index": index,
                "count": count,
                "samples": request.samples,
                "header_sha256": header_digest,
                "lines_sha256": lines_digest.hex(),
            }
        }),
        None => serde_json::json!({ "summary": summary.finish(&command) }),
    };
    write_line(&mut out, serde_json::to_string(&last)?, &mut failed);
    let flushed = out.flush();
    crate::check_stdout_open()?;
    failed.map_or(flushed, Err).map_err(crate::stdout_error)
}

/// What `worst-case` was asked to run, besides the box.
struct WorstCaseRequest<'a> {
    budget: Option<usize>,
    seed: Option<u64>,
    at: &'a [String],
    format: Option<WorstCaseFormat>,
}

/// A point's key from `--at KEY=VALUE`.
fn at_item(text: &str) -> Result<(Knob, f64)> {
    let (knob, value) = Knob::split_item("--at", text, "KEY=VALUE (e.g. mass=1.5)")?;
    let value = crate::args::finite(value).map_err(|reason| ConfigError::Malformed {
        what: "--at",
        text: text.to_string(),
        reason,
    })?;
    Ok((knob, value))
}

fn worst_case(
    file: Option<&std::path::Path>,
    uncertain: &[String],
    selection: &Selection,
    run: &RunOptions,
    request: &WorstCaseRequest<'_>,
) -> Result<()> {
    if !request.at.is_empty() {
        let searched = [
            ("--budget", request.budget.map(|b| b.to_string())),
            ("--seed", request.seed.map(|s| s.to_string())),
        ];
        if let Some((flag, Some(value))) = searched.into_iter().find(|(_, v)| v.is_some()) {
            return Err(ConfigError::Malformed {
                what: flag,
                text: value,
                reason: format!(
                    "--at simulates the point it is given and searches nothing, so it takes no \
                     {flag}"
                ),
            }
            .into());
        }
    }
    let source = UncertainSource::read(file, uncertain, selection, run)?;
    let (run, from_file) = (source.run, source.from_file);
    let search = WorstCaseSearch::new(WorstCaseSettings {
        plant: PlantModel::default(),
        base: source.base,
        uncertain: source.uncertain,
        controllers: source.controllers,
        config: source.config,
        initial: source.initial,
        budget: request
            .budget
            .unwrap_or(naive_control::robustness::worst_case::DEFAULT_BUDGET),
        seed: request.seed.unwrap_or(0),
    })?;
    let point = if request.at.is_empty() {
        None
    } else {
        let items = request
            .at
            .iter()
            .map(|a| at_item(a))
            .collect::<Result<Vec<_>>>()?;
        Some(search.point_of(&items)?)
    };
    let points = if point.is_some() { 0 } else { search.budget };
    let json = request.format == Some(WorstCaseFormat::Json);
    if !admit_source(&search.work(points)?, &run, from_file, json)? {
        return Ok(());
    }
    // The output names the command that ran it, `--at` included; a worst point's command
    // simulates that point alone, without the search's flags.
    let command = command_without(&[]);
    let rerun_base = command_without(&["--at", "--budget", "--seed"]);
    let found = match &point {
        Some(values) => search.run_at(values),
        None => {
            let bar = progress_of(
                search.budget * search.controllers.len(),
                "worst case",
                "points",
            );
            let found = search.run(&|| bar.inc(1));
            bar.finish_and_clear();
            found
        }
    };
    let result = search.result(&command, &rerun_base, found);
    let format = request.format.unwrap_or(if stdout_is_terminal() {
        WorstCaseFormat::Table
    } else {
        WorstCaseFormat::Json
    });
    match format {
        WorstCaseFormat::Table => print(&render::worst_case_table(&result)),
        WorstCaseFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
    }
}

/// `merge OUT PARTS…`: the parts of a sharded run back into the unsharded output, by the
/// library's merge (a refusal exits 2, a failure to write 1).
fn merge(out: &std::path::Path, paths: &[std::path::PathBuf]) -> Result<()> {
    naive_control::merge::merge(out, paths).map_err(|error| match error {
        MergeError::Refused(error) => error.into(),
        MergeError::Output(error) => error.into(),
        MergeError::Io(error) => error.into(),
    })
}

fn print_study(
    study: &Study,
    what: &str,
    format: Option<StudyFormat>,
    shard: Option<(u64, u64)>,
) -> Result<()> {
    print_study_as(study, what, format, shard, |result| {
        Ok(serde_json::to_string_pretty(result)?)
    })
    .map(|_| ())
}

/// Run `study` with a progress bar and print its results in `format` (default: table on a
/// terminal, json otherwise); `json` makes the JSON document from the results. Returns the
/// results.
fn print_study_as(
    study: &Study,
    what: &str,
    format: Option<StudyFormat>,
    shard: Option<(u64, u64)>,
    json: impl FnOnce(&StudyResult) -> Result<String>,
) -> Result<StudyResult> {
    if let Some((index, count)) = shard {
        if let Some(other) = format.filter(|f| *f != StudyFormat::Json) {
            return Err(ConfigError::Malformed {
                what: "--format",
                text: format!("{other:?}").to_lowercase(),
                reason: "a shard prints its part as JSON, for merge".into(),
            }
            .into());
        }
        let total = study.controllers.len() * study.conditions.len();
        let range = shard_range(total as u64, index, count);
        let points = range.start as usize..range.end as usize;
        let bar = progress(points.len() * study.initial.len(), what);
        let result = Runner::new(study)
            .points(points)
            .on_run(&|| bar.inc(1))
            .run();
        bar.finish_and_clear();
        let mut part: serde_json::Value = serde_json::from_str(&json(&result)?)?;
        let mut header = part.clone();
        let points = take_points(&mut header);
        let (header_digest, points_digest) = study_part_digests(&header, &points);
        part["shard"] = serde_json::json!({
            "index": index,
            "count": count,
            "points": total,
            "header_sha256": header_digest,
            "points_sha256": points_digest,
        });
        print(&(serde_json::to_string_pretty(&part)? + "\n"))?;
        return Ok(result);
    }
    let bar = progress(study.run_count(), what);
    let result = Runner::new(study).on_run(&|| bar.inc(1)).run();
    bar.finish_and_clear();
    let format = format.unwrap_or(if stdout_is_terminal() {
        StudyFormat::Table
    } else {
        StudyFormat::Json
    });
    match format {
        StudyFormat::Table => print(&render::study_table(&result))?,
        StudyFormat::Json => print(&(json(&result)? + "\n"))?,
        StudyFormat::Csv => print_bytes(&render::study_csv(&result)?)?,
    }
    Ok(result)
}

/// The `--set` items, each parsed with its controller named as `C` (a built-in id or a study
/// file's name); a parameter set twice is refused.
fn set_items<C>(set: &[String]) -> Result<Vec<Override<C>>>
where
    C: std::str::FromStr + PartialEq + std::fmt::Display,
    ConfigError: From<C::Err>,
{
    let given: Vec<Override<C>> = set
        .iter()
        .map(|item| item.parse::<Override<C>>())
        .collect::<Result<_, _>>()?;
    check_no_repeats(&given)?;
    Ok(given)
}

/// Read and check the study file at `path`, with `overrides` applied; nothing runs.
fn read_study_file(path: &std::path::Path, overrides: &[Override<String>]) -> Result<StudyFile> {
    Ok(StudyFile::read(path, overrides)?)
}

/// The run options of a study file's settings, with the command line's work `limits`.
fn file_run_options(file: &StudyFile, limits: LimitOptions) -> RunOptions {
    RunOptions {
        dt: file.study.config.dt,
        horizon: file.study.config.horizon,
        full_horizon: !file.study.config.early_stop,
        limits,
    }
}

/// [`admit`] for a study file: too much work is blamed on the file's settings, not on flags.
fn admit_file(work: &Work, run: &RunOptions, json: bool) -> Result<bool> {
    admit(work, run, json).map_err(|error| match error.downcast::<ConfigError>() {
        Ok(ConfigError::TooMuchWork {
            estimate,
            limit,
            name,
            ..
        }) => ConfigError::TooMuchWork {
            estimate,
            limit,
            name,
            step: "simulation.dt",
            horizon: "simulation.horizon",
        }
        .into(),
        Ok(other) => other.into(),
        Err(other) => other,
    })
}

/// How `run` writes a study file's results.
struct FileOutput {
    /// the format asked for on the command line (else the file's)
    format: Option<StudyFormat>,
    /// the folder of the figures asked for on the command line (else the file's default)
    figures: Option<std::path::PathBuf>,
    /// whether to mirror runs of mirror pairs
    mirror_pairs: bool,
    /// the shard to run, if any (then no figures are drawn: they need every point)
    shard: Option<(u64, u64)>,
}

/// The figures folder of `file` by default: its name without `.toml`, then `-figures`.
fn default_figure_dir(path: &std::path::Path) -> std::path::PathBuf {
    let stem = path
        .file_stem()
        .map_or("study".into(), |s| s.to_string_lossy().into_owned());
    std::path::PathBuf::from(format!("{stem}-figures"))
}

fn run_file(
    path: &std::path::Path,
    overrides: &[Override<String>],
    limits: LimitOptions,
    output: FileOutput,
) -> Result<()> {
    let mut file = read_study_file(path, overrides)?;
    if !file.uncertain.is_empty() {
        return Err(ConfigError::Malformed {
            what: "study file",
            text: path.display().to_string(),
            reason: "it has an [uncertain] table: sample it with `naive-control montecarlo FILE \
                     --samples N`"
                .into(),
        }
        .into());
    }
    file.study.mirror_pairs = output.mirror_pairs;
    let figures = output
        .figures
        .or_else(|| file.figures.then(|| default_figure_dir(path)))
        .filter(|_| output.shard.is_none());
    let mut work = file.study.work()?;
    if let Some(dir) = &figures {
        check_output_dir("--figures", dir)?;
        naive_control::report::output::check_output_files_in(
            "--figures",
            dir,
            &naive_control::study_file::FIGURE_FILES,
        )?;
        if file.swept.len() > naive_control::study_file::MAX_FIGURE_KEYS {
            return Err(ConfigError::Malformed {
                what: "--figures",
                text: dir.display().to_string(),
                reason: format!(
                    "figures show a sweep of up to {} keys, and {} sweeps {}",
                    naive_control::study_file::MAX_FIGURE_KEYS,
                    file.file,
                    file.swept.len()
                ),
            }
            .into());
        }
        work = work.then(file.figure_work()?);
    }
    let format = output.format.or(file.format.map(|f| match f {
        OutputFormat::Json => StudyFormat::Json,
        OutputFormat::Csv => StudyFormat::Csv,
        OutputFormat::Table => StudyFormat::Table,
    }));
    let json = format == Some(StudyFormat::Json);
    if !admit_file(&work, &file_run_options(&file, limits), json)? {
        return Ok(());
    }
    let result = print_study_as(&file.study, &file.file, format, output.shard, |result| {
        Ok(serde_json::to_string_pretty(&file.result(result))?)
    })?;
    if let Some(dir) = figures {
        for figure in file.write_figures(&dir, &result)? {
            eprintln!(
                "wrote {} ({})",
                dir.join(&figure.file).display(),
                figure.what
            );
        }
    }
    Ok(())
}

/// The most rows `simulate` writes as CSV (about 4 GB) or holds for JSON.
const MAX_CSV_ROWS: f64 = 2e7;
const MAX_JSON_ROWS: f64 = 2e6;
/// The most points a `--svg` plot keeps: a longer run is thinned further for the figure.
const MAX_PLOT_POINTS: u64 = 100_000;
/// What drawing one figure of `simulate` holds besides its rows: the figure's text, built
/// whole before it is written, and the drawing's paths, per row plotted (measured at about 110
/// bytes for an SVG of 100 000 rows), and its fonts and page (about 1 MiB).
const DRAWING_BYTES_PER_ROW: f64 = 160.0;
const DRAWING_BYTES: f64 = 2.0 * 1024.0 * 1024.0;

/// The pictures `simulate` draws of its run besides its rows.
struct Pictures {
    /// the time histories as an SVG file
    svg: Option<std::path::PathBuf>,
    /// one web page of the run
    html: Option<std::path::PathBuf>,
}

fn simulate(
    controller: &str,
    [q10, q20]: [f64; 2],
    overrides: &[Override],
    run: &RunOptions,
    every: u64,
    format: TrajectoryFormat,
    pictures: Pictures,
) -> Result<()> {
    let Pictures { svg, html } = pictures;
    let config = sim_config(run)?;
    if let Some(problem) = naive_control::experiment::initial_state_problem([q10, q20], &config) {
        // The flag of the larger component: the one that puts the state beyond the bound.
        let (flag, value) = if q10.abs() >= q20.abs() {
            ("--q1", q10)
        } else {
            ("--q2", q20)
        };
        return Err(ConfigError::OutOfRange {
            name: flag.into(),
            value,
            allowed: problem,
        }
        .into());
    }
    let id: ControllerId = controller.parse()?;
    let law = build_controllers(&[id], overrides)?.remove(0);
    let steps = single_run(&law, &config)?.steps;
    let rows = steps / every as f64;
    let max_rows = match format {
        TrajectoryFormat::Csv => MAX_CSV_ROWS,
        TrajectoryFormat::Json => MAX_JSON_ROWS,
    };
    if rows > max_rows {
        return Err(ConfigError::OutOfRange {
            name: "--every".into(),
            value: every as f64,
            allowed: format!(
                "at least {} for up to {} steps (at most {} output rows{})",
                format_number((steps / max_rows).ceil()),
                format_number(steps),
                format_number(max_rows),
                match format {
                    TrajectoryFormat::Json => "; CSV streams up to ten times more",
                    TrajectoryFormat::Csv => "",
                }
            ),
        }
        .into());
    }
    if let Some(path) = &svg {
        naive_control::report::output::check_output_file("--svg", path)?;
    }
    if let Some(path) = &html {
        naive_control::report::output::check_output_file("--html", path)?;
    }
    let outputs: Vec<(&'static str, &std::path::Path)> = [("--svg", &svg), ("--html", &html)]
        .into_iter()
        .filter_map(|(flag, path)| Some((flag, path.as_deref()?)))
        .collect();
    naive_control::report::output::check_distinct_outputs(&outputs)?;
    let plot_stride = (rows as u64) / MAX_PLOT_POINTS + 1;
    // JSON holds every kept row until it is written; the figures hold one row in a stride
    // (and the latest other one); CSV rows go out as they are kept.
    let held = match format {
        TrajectoryFormat::Json => recorded_rows(steps, every),
        TrajectoryFormat::Csv => 0.0,
    } + if svg.is_some() || html.is_some() {
        recorded_rows(steps, every * plot_stride) + 1.0
    } else {
        0.0
    };
    let figures = f64::from(u8::from(svg.is_some()) + u8::from(html.is_some()));
    let drawing = figures
        * (recorded_rows(steps, every * plot_stride) * DRAWING_BYTES_PER_ROW + DRAWING_BYTES);
    let mut work = recorded_run(&law, &config, held)?;
    work.peak_bytes += drawing;
    if !admit(&work, run, format == TrajectoryFormat::Json)? {
        return Ok(());
    }
    let mut plot = (svg.is_some() || html.is_some()).then(|| PlotRows::new(plot_stride));
    // CSV rows go out as the run records them; JSON needs them all before it can print.
    let stream = (format == TrajectoryFormat::Csv).then(|| {
        Rc::new(RefCell::new(CsvStream {
            out: render::TrajectoryCsv::new(std::io::stdout().lock()),
            error: None,
            plot: None,
        }))
    });
    let mut recorder = match &stream {
        Some(stream) => {
            stream.borrow_mut().plot = plot.take();
            let sink = Rc::clone(stream);
            TrajectoryRecorder::streaming(every, move |row| sink.borrow_mut().row(row))
        }
        None => TrajectoryRecorder::new(every, rows as usize),
    };
    let result =
        Runner::condition(&Condition::nominal(), &law, &config).record([q10, q20], &mut recorder);
    let trajectory = recorder.finish();
    let plot = match stream {
        Some(stream) => {
            let mut stream = stream.borrow_mut();
            stream.finish()?;
            stream.plot.take()
        }
        None => {
            let mut out = std::io::BufWriter::new(std::io::stdout().lock());
            match render::write_trajectory_json(&mut out, &law, &config, &result, &trajectory)
                .and_then(|()| out.flush())
            {
                // A closed pipe (`| head`) is not a failure of ours.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
                other => other.context("cannot write to standard output")?,
            }
            plot.map(|mut p| {
                for i in 0..trajectory.len() {
                    p.keep(&trajectory.row(i));
                }
                p
            })
        }
    };
    let title = format!(
        "{} ({id}) from ({q10}, {q20}): {}",
        id.properties().name,
        result.outcome
    );
    let plotted = plot.map(PlotRows::finish);
    if let (Some(path), Some(plotted)) = (&svg, &plotted) {
        // Under the lock of its name, which also removes the temporaries of killed runs.
        let _lock = naive_control::report::staged::lock_folder(path)?;
        naive_control::report::trajectory_plot::draw_trajectory(path, &title, plotted)?;
    }
    if let (Some(path), Some(plotted)) = (&html, &plotted) {
        let params = law
            .params()
            .iter()
            .map(|(name, value)| format!("{name} = {}", format_number(value)))
            .collect::<Vec<_>>()
            .join(", ");
        let facts = [
            ("controller", format!("{} ({id})", id.properties().name)),
            ("parameters", params),
            ("initial condition", format!("q1 = {q10}, q2 = {q20}")),
            ("outcome", result.outcome.to_string()),
            (
                "settling time (AST)",
                result
                    .ast()
                    .map_or("—".to_string(), |ast| format!("{ast:.3} s")),
            ),
            (
                "integration",
                format!("RK4, dt = {} s, horizon {} s", config.dt, config.horizon),
            ),
            (
                "version",
                format!("naive-control {}", naive_control::VERSION),
            ),
        ];
        let page = naive_control::report::html::run_page(
            &title,
            &facts,
            &naive_control::report::trajectory_plot::trajectory_charts(plotted),
        );
        let _lock = naive_control::report::staged::lock_folder(path)?;
        naive_control::report::output::write_atomic(path, page.as_bytes())?;
    }
    eprintln!(
        "{id} from ({}, {}): {}",
        format_number(q10),
        format_number(q20),
        result.outcome
    );
    Ok(())
}

/// The rows of a `--svg` figure: every `stride`-th row handed to it, and the last.
struct PlotRows {
    stride: u64,
    seen: u64,
    kept: Trajectory,
    /// the latest row not kept (at most one)
    last: Trajectory,
}

impl PlotRows {
    fn new(stride: u64) -> Self {
        PlotRows {
            stride,
            seen: 0,
            kept: Trajectory::default(),
            last: Trajectory::default(),
        }
    }

    fn keep(&mut self, row: &Row<'_>) {
        self.last.clear();
        if self.seen.is_multiple_of(self.stride) {
            self.kept.push(row);
        } else {
            self.last.push(row);
        }
        self.seen += 1;
    }

    fn finish(mut self) -> Trajectory {
        if !self.last.is_empty() {
            self.kept.push(&self.last.row(0));
        }
        self.kept
    }
}

/// CSV rows written to stdout as a run records them; the first write error is kept and stops
/// the writing (a closed pipe ends the command quietly, see [`crate::ClosedPipe`]).
struct CsvStream {
    out: render::TrajectoryCsv<std::io::StdoutLock<'static>>,
    error: Option<csv::Error>,
    plot: Option<PlotRows>,
}

impl CsvStream {
    fn row(&mut self, row: &Row<'_>) {
        if let Some(plot) = self.plot.as_mut() {
            plot.keep(row);
        }
        if self.error.is_none() {
            self.error = self.out.row(row).err();
        }
    }

    fn finish(&mut self) -> Result<()> {
        crate::check_stdout_open()?;
        if let Some(error) = self.error.take() {
            if !matches!(error.kind(), csv::ErrorKind::Io(_)) {
                return Err(error).context("cannot write to standard output");
            }
            if let csv::ErrorKind::Io(e) = error.into_kind() {
                return Err(crate::stdout_error(e));
            }
        }
        self.out.flush().map_err(crate::stdout_error)
    }
}

fn reproduce_command(
    out: std::path::PathBuf,
    tune_budget: usize,
    margin_tol: f64,
    run: &RunOptions,
) -> Result<()> {
    let config = sim_config(run)?;
    naive_control::tuning::check_budget(ControllerId::table1(), tune_budget, "--tune-budget")?;
    let margin_tolerance = Tolerance::relative(margin_tol).map_err(|error| match error {
        ConfigError::OutOfRange { value, allowed, .. } => ConfigError::OutOfRange {
            name: "--margin-tol".into(),
            value,
            allowed,
        },
        other => other,
    })?;
    naive_control::report::check_report_dir("--out", &out)?;
    let options = ReproduceOptions {
        out_dir: out.clone(),
        config,
        tune_budget,
        margin_tolerance,
        command: std::iter::once("naive-control".to_string())
            .chain(std::env::args().skip(1))
            .map(|a| shell_word(&a))
            .collect::<Vec<_>>()
            .join(" "),
    };
    if !admit(&reproduce_work(&options)?, run, false)? {
        return Ok(());
    }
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
        text.push_str(&format!(
            "{} ({:.1} s)\n  {}\n",
            s.title, s.seconds, s.summary
        ));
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
    budget: usize,
    seed: u64,
    objective: Objective,
    max_chattering: Option<f64>,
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
        let free = self
            .params
            .map(|p| list_items("params", p))
            .transpose()?
            .map(|items| items.into_iter().map(str::to_string).collect());
        Ok(TuneRequest {
            law: id.definition(),
            plant: PlantModel::default(),
            base,
            free,
            objective: self.objective,
            budget: self.budget,
            seed: self.seed,
            config: sim_config(self.run)?,
            max_chattering: self.max_chattering,
        })
    }

    fn format(&self) -> ListFormat {
        list_format_or_default(self.format)
    }
}

/// Refuse `--set` items for any controller but `id`, the one being tuned.
fn only_overrides_of(id: ControllerId, overrides: &[Override]) -> Result<()> {
    match overrides.iter().find(|o| o.controller != id) {
        Some(stray) => Err(ConfigError::Malformed {
            what: "--set item",
            text: format!("{}.{}={}", stray.controller, stray.param, stray.value),
            reason: format!("only {id} is being tuned"),
        }
        .into()),
        None => Ok(()),
    }
}

/// Run one search of `budget` evaluations behind a progress bar, then say on stderr how long
/// `what` ("tune pd") took; `search` returns its evaluation count with its result.
fn searched<T>(
    budget: usize,
    what: &str,
    search: impl FnOnce(&(dyn Fn() + Sync)) -> std::result::Result<(usize, T), ConfigError>,
) -> Result<T> {
    let bar = evaluation_progress(budget, what);
    let started = std::time::Instant::now();
    let (evaluations, result) = search(&|| bar.inc(1))?;
    bar.finish_and_clear();
    eprintln!(
        "{what}: done in {:.1} s ({evaluations} evaluations)",
        started.elapsed().as_secs_f64()
    );
    Ok(result)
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
    only_overrides_of(id, overrides)?;
    let request = settings.request(id, overrides)?;
    let json = settings.format == Some(ListFormat::Json);
    if !admit(&naive_control::tuning::work(&request)?, settings.run, json)? {
        return Ok(());
    }
    let result = searched(request.budget, &format!("tune {id}"), |on_evaluation| {
        let result = tune(&request, on_evaluation)?;
        Ok((result.evaluations, result))
    })?;
    match settings.format() {
        ListFormat::Table => print(&render::tune_table(
            &result,
            "paper",
            &result.nominal_command(),
        )),
        ListFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
    }
}

/// What `tune --objective integrator` was given.
struct GainOptions<'a> {
    controller: Option<&'a str>,
    /// the options that do not go with it, and whether each was given
    elsewhere: [(&'static str, bool); 5],
    start: Option<f64>,
    budget: Option<usize>,
    seed: u64,
}

/// Tune the ad hoc integrator's gain of one built-in law (with `overrides` applied).
fn tune_integrator_gain(
    options: &GainOptions<'_>,
    overrides: &[Override],
    run: &RunOptions,
    format: Option<ListFormat>,
) -> Result<()> {
    use naive_control::tuning::integrator::{gain_work, tune_gain, GainRequest};
    if let Some((flag, _)) = options.elsewhere.iter().find(|(_, given)| *given) {
        return Err(ConfigError::Malformed {
            what: "--objective",
            text: "integrator".into(),
            reason: format!("it tunes one built-in controller's k_I, without {flag}"),
        }
        .into());
    }
    let id: ControllerId = options.controller.unwrap_or_default().parse()?;
    only_overrides_of(id, overrides)?;
    let request = GainRequest {
        law: build_controllers(&[id], overrides)?.remove(0),
        start: options
            .start
            .unwrap_or(naive_control::report::table3::AD_HOC_GAIN),
        budget: options
            .budget
            .unwrap_or(naive_control::tuning::integrator::DEFAULT_GAIN_BUDGET),
        seed: options.seed,
        config: sim_config(run)?,
    };
    if !admit(&gain_work(&request)?, run, format == Some(ListFormat::Json))? {
        return Ok(());
    }
    let what = format!("tune the ad hoc integrator of {id}");
    let result = searched(request.budget, &what, |on_evaluation| {
        let result = tune_gain(&request, on_evaluation)?;
        Ok((result.evaluations, result))
    })?;
    match list_format_or_default(format) {
        ListFormat::Table => print(&render::gain_table(&result)),
        ListFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
    }
}

/// Tune the controller `name` of the study file at `path` (with `overrides` applied).
fn tune_file(
    path: &std::path::Path,
    name: &str,
    overrides: &[Override<String>],
    settings: &TuneSettings<'_>,
) -> Result<()> {
    let file = read_study_file(path, overrides)?;
    let mut request = file.tune_request(name)?;
    request.free = settings
        .params
        .map(|p| list_items("params", p))
        .transpose()?
        .map(|items| items.into_iter().map(str::to_string).collect());
    request.objective = settings.objective;
    request.max_chattering = settings.max_chattering;
    request.budget = settings.budget;
    request.seed = settings.seed;
    let run = file_run_options(&file, settings.run.limits);
    let json = settings.format == Some(ListFormat::Json);
    if !admit_file(&naive_control::tuning::work(&request)?, &run, json)? {
        return Ok(());
    }
    let what = format!("tune {name} of {}", file.file);
    let result = searched(request.budget, &what, |on_evaluation| {
        let result = tune(&request, on_evaluation)?;
        Ok((result.evaluations, result))
    })?;
    match settings.format() {
        ListFormat::Table => {
            let mut command = format!("naive-control run {}", shell_word(&file.file));
            for arg in &result.set_args {
                command.push_str(&format!(" --set {}", shell_word(arg)));
            }
            command.push_str("   (the file's study, with the tuned values)");
            print(&render::tune_table(&result, "file", &command))
        }
        ListFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
    }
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

fn tune_every(
    overrides: &[Override],
    settings: &TuneSettings<'_>,
    out: &std::path::Path,
) -> Result<()> {
    naive_control::report::tuning::check_tuning_dir("--out", out)?;
    let requests = ControllerId::ALL
        .iter()
        .map(|&id| settings.request(id, overrides))
        .collect::<Result<Vec<_>>>()?;
    let work = requests.iter().try_fold(Work::default(), |sum, r| {
        naive_control::tuning::work(r).map(|w| sum.then(w))
    })?;
    if !admit(
        &work,
        settings.run,
        settings.format == Some(ListFormat::Json),
    )? {
        return Ok(());
    }
    let total = requests.iter().map(|r| r.budget).sum();
    let bar = evaluation_progress(total, "tune --all");
    let started = std::time::Instant::now();
    let mut results = Vec::new();
    for request in &requests {
        bar.set_message(format!("tune {}", request.law.name()));
        let one = std::time::Instant::now();
        let result = tune(request, &|| bar.inc(1))?;
        bar.suspend(|| {
            eprintln!(
                "tuned {} in {:.1} s ({} evaluations)",
                request.law.name(),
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
