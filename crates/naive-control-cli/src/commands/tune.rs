//! `tune`: one built-in law, every one (`--all`), a study file's law (`--study`), or the ad
//! hoc integrator's gain of one law (`--objective integrator`).

use super::{admit, list_format_or_default, print, run_settings, shell_word};
use crate::args::{ListFormat, ObjectiveArg, TuneArgs};
use crate::render;
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use naive_control::control::ControllerId;
use naive_control::error::ConfigError;
use naive_control::report::tuning::{tuning_markdown, write_tuning_report};
use naive_control::request::tune::{PreparedTune, TuneObjective, TuneSpec, TuneTarget};
use naive_control::request::SettingsFrom;
use naive_control::tuning::integrator::{tune_gain, GainRequest, GainTuning};
use naive_control::tuning::{tune as tune_law, Objective, TuneRequest, TuneResult};
use std::io::IsTerminal;
use std::path::Path;

pub(super) fn tune(args: TuneArgs) -> Result<()> {
    let objective = match args.objective {
        ObjectiveArg::Nominal => TuneObjective::Law(Objective::Nominal),
        ObjectiveArg::Robust => TuneObjective::Law(Objective::Robust),
        ObjectiveArg::Integrator => TuneObjective::Integrator,
    };
    let target = if args.all {
        TuneTarget::All
    } else {
        TuneTarget::Named(args.controller.clone().unwrap_or_default())
    };
    let spec = TuneSpec {
        study: args.study.clone(),
        set: args.set.clone(),
        config: args.config.clone(),
        params: args.params.clone(),
        budget: args.budget,
        seed: args.seed,
        max_chattering: args.max_chattering,
        integrator: args.integrator,
        out: args.out.clone(),
        run: run_settings(&args.run),
        problem: super::problem(&args.plant)?,
        ..TuneSpec::new(objective, target)
    };
    let json = args.format == Some(ListFormat::Json);
    let format = list_format_or_default(args.format);
    let prepared = match spec.prepare()? {
        PreparedTune::Laws(prepared) => *prepared,
        PreparedTune::Gain { request, work } => {
            if !admit(&work, &args.run.limits, SettingsFrom::Arguments, json)? {
                return Ok(());
            }
            return tune_gain_of(&request, format);
        }
    };
    if !admit(&prepared.work, &args.run.limits, prepared.from, json)? {
        return Ok(());
    }
    if let TuneTarget::All = spec.target {
        let out = args
            .out
            .unwrap_or_else(|| naive_control::report::default_out_dir().to_path_buf());
        return tune_all(&prepared.requests, &out, format);
    }
    let request = &prepared.requests[0];
    match &prepared.file {
        None => {
            let what = format!("tune {}", request.law.name());
            let result = searched(request.budget, &what, |on_evaluation| {
                let result = tune_law(request, on_evaluation)?;
                Ok((result.evaluations, result))
            })?;
            match format {
                ListFormat::Table => print(&render::tune_table(
                    &result,
                    // a built-in law starts from the paper's tuning, one's own from its nominal
                    if result.id.parse::<ControllerId>().is_ok() {
                        "paper"
                    } else {
                        "nominal"
                    },
                    &nominal_command(&result),
                )),
                ListFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
            }
        }
        Some(file) => {
            let name = args.controller.unwrap_or_default();
            let file = file.file.as_str();
            let what = format!("tune {name} of {file}");
            let result = searched(request.budget, &what, |on_evaluation| {
                let result = tune_law(request, on_evaluation)?;
                Ok((result.evaluations, result))
            })?;
            match format {
                ListFormat::Table => {
                    let mut command = format!("{} run {}", crate::program(), shell_word(file));
                    for arg in &result.set_args {
                        command.push_str(&format!(" --set {}", shell_word(arg)));
                    }
                    command.push_str("   (the file's study, with the tuned values)");
                    print(&render::tune_table(&result, "file", &command))
                }
                ListFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
            }
        }
    }
}

/// `tune --all`: every built-in law's search in turn behind one progress bar, the report
/// written into `out`.
fn tune_all(requests: &[TuneRequest], out: &Path, format: ListFormat) -> Result<()> {
    let total = requests.iter().map(|r| r.budget).sum();
    let bar = evaluation_progress(total, "tune --all");
    let started = std::time::Instant::now();
    let mut results = Vec::new();
    for request in requests {
        bar.set_message(format!("tune {}", request.law.name()));
        let one = std::time::Instant::now();
        let result = tune_law(request, &|| bar.inc(1))?;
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
    let files = write_tuning_report(out, &results, nominal_command)?;
    for (file, _) in &files {
        eprintln!("wrote {}", out.join(file).display());
    }
    eprintln!("tuned all in {:.1} s", started.elapsed().as_secs_f64());
    match format {
        ListFormat::Table => print(&tuning_markdown(&results, nominal_command)),
        ListFormat::Json => print(&(serde_json::to_string_pretty(&results)? + "\n")),
    }
}

/// `tune --objective integrator`: the search of the ad hoc integrator's gain of one law.
fn tune_gain_of(request: &GainRequest, format: ListFormat) -> Result<()> {
    let what = format!("tune the ad hoc integrator of {}", request.law.name());
    let result = searched(request.budget, &what, |on_evaluation| {
        let result = tune_gain(request, on_evaluation)?;
        Ok((result.evaluations, result))
    })?;
    match format {
        ListFormat::Table => print(&render::gain_table(&result, &sweep_command(&result))),
        ListFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
    }
}

/// The command line that reproduces `result`'s tuned NAST: the nominal study of the law with
/// its tuned values.
pub(super) fn nominal_command(result: &TuneResult) -> String {
    let mut line = format!("{} nominal --controllers {}", crate::program(), result.id);
    for arg in &result.set_args {
        line.push_str(&format!(" --set {arg}"));
    }
    line.push_str(&super::run_words());
    line
}

/// The command line that simulates the disturbance steps of `result`'s tuned gain again.
fn sweep_command(result: &GainTuning) -> String {
    format!(
        "{} sweep disturbance-step --controllers {} --integrator {}{}",
        crate::program(),
        result.id,
        result.gain,
        super::run_words()
    )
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
