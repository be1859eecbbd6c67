//! `tune`: one built-in law, every one (`--all`), a study file's law (`--study`), or the ad
//! hoc integrator's gain of one law (`--objective integrator`).

use super::{admit, list_format_or_default, names, print, run_settings, shell_word};
use crate::args::{ListFormat, ObjectiveArg, TuneArgs};
use crate::render;
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use naive_control::error::{ConfigError, Field, Setting};
use naive_control::params::format_number;
use naive_control::report::tuning::{tuning_markdown, write_tuning_report};
use naive_control::request::tune::{GainJob, TuneJob, TuneSettings};
use naive_control::request::{overrides, set_items, SettingsFrom};
use naive_control::tuning::integrator::{tune_gain, GainTuning};
use naive_control::tuning::{tune as tune_law, Objective, TuneResult};
use std::io::IsTerminal;

pub(super) fn tune(args: TuneArgs) -> Result<()> {
    let objective = match args.objective {
        ObjectiveArg::Nominal => Objective::Nominal,
        ObjectiveArg::Robust => Objective::Robust,
        ObjectiveArg::Integrator => return tune_integrator_gain(args),
    };
    if let Some(k) = args.integrator {
        return Err(ConfigError::Malformed {
            what: Setting::Integrator.into(),
            text: format_number(k),
            reason: "only --objective integrator starts from a gain".into(),
        }
        .into());
    }
    let settings = TuneSettings {
        params: args.params.clone(),
        budget: args.budget.unwrap_or(naive_control::tuning::DEFAULT_BUDGET),
        seed: args.seed,
        objective,
        max_chattering: args.max_chattering,
        run: run_settings(&args.run),
    };
    let job = if let Some(path) = args.study.clone() {
        TuneJob::File {
            path,
            name: args.controller.clone().unwrap_or_default(),
            set: set_items::<String>(&args.set)?,
        }
    } else {
        let overrides = overrides(args.config.as_deref(), &args.set, names())?;
        match (args.controller.clone(), args.all) {
            (Some(_), false) if args.out.is_some() => {
                return Err(ConfigError::Malformed {
                    what: Setting::Out.into(),
                    text: args.out.unwrap_or_default().display().to_string(),
                    reason: "only tune --all writes files; one tuning prints to stdout".into(),
                }
                .into())
            }
            (Some(controller), false) => TuneJob::One {
                controller,
                overrides,
            },
            _ => TuneJob::All {
                overrides,
                out: args
                    .out
                    .clone()
                    .unwrap_or_else(|| naive_control::report::default_out_dir().to_path_buf()),
            },
        }
    };
    let prepared = job.prepare(&settings, names())?;
    let json = args.format == Some(ListFormat::Json);
    if !admit(&prepared.work, &args.run.limits, prepared.from, json)? {
        return Ok(());
    }
    let format = list_format_or_default(args.format);
    match &job {
        TuneJob::One { .. } => {
            let request = &prepared.requests[0];
            let what = format!("tune {}", request.law.name());
            let result = searched(request.budget, &what, |on_evaluation| {
                let result = tune_law(request, on_evaluation)?;
                Ok((result.evaluations, result))
            })?;
            match format {
                ListFormat::Table => print(&render::tune_table(
                    &result,
                    "paper",
                    &nominal_command(&result),
                )),
                ListFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
            }
        }
        TuneJob::File { name, .. } => {
            let request = &prepared.requests[0];
            let file = prepared.file.as_ref().map_or("", |f| f.file.as_str());
            let what = format!("tune {name} of {file}");
            let result = searched(request.budget, &what, |on_evaluation| {
                let result = tune_law(request, on_evaluation)?;
                Ok((result.evaluations, result))
            })?;
            match format {
                ListFormat::Table => {
                    let mut command = format!("naive-control run {}", shell_word(file));
                    for arg in &result.set_args {
                        command.push_str(&format!(" --set {}", shell_word(arg)));
                    }
                    command.push_str("   (the file's study, with the tuned values)");
                    print(&render::tune_table(&result, "file", &command))
                }
                ListFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
            }
        }
        TuneJob::All { out, .. } => {
            let requests = &prepared.requests;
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
    }
}

/// `tune --objective integrator`: the ad hoc integrator's gain of one built-in law, which
/// takes none of the options that shape a tuning of the law's own parameters.
fn tune_integrator_gain(args: TuneArgs) -> Result<()> {
    let overrides = overrides(args.config.as_deref(), &args.set, names())?;
    let elsewhere = [
        ("--all", args.all),
        ("--study", args.study.is_some()),
        ("--params", args.params.is_some()),
        ("--out", args.out.is_some()),
        ("--max-chattering", args.max_chattering.is_some()),
    ];
    if let Some((flag, _)) = elsewhere.iter().find(|(_, given)| *given) {
        return Err(ConfigError::Malformed {
            what: Field::named("--objective"),
            text: "integrator".into(),
            reason: format!("it tunes one built-in controller's k_I, without {flag}"),
        }
        .into());
    }
    let job = GainJob {
        controller: args.controller.clone().unwrap_or_default(),
        overrides,
        start: args.integrator,
        budget: args.budget,
        seed: args.seed,
        run: run_settings(&args.run),
    };
    let (request, work) = job.prepare()?;
    let json = args.format == Some(ListFormat::Json);
    if !admit(&work, &args.run.limits, SettingsFrom::Arguments, json)? {
        return Ok(());
    }
    let what = format!("tune the ad hoc integrator of {}", request.law.name());
    let result = searched(request.budget, &what, |on_evaluation| {
        let result = tune_gain(&request, on_evaluation)?;
        Ok((result.evaluations, result))
    })?;
    match list_format_or_default(args.format) {
        ListFormat::Table => print(&render::gain_table(&result, &sweep_command(&result))),
        ListFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
    }
}

/// The command line that reproduces `result`'s tuned NAST: the nominal study of the law with
/// its tuned values.
pub(super) fn nominal_command(result: &TuneResult) -> String {
    let mut line = format!("naive-control nominal --controllers {}", result.id);
    for arg in &result.set_args {
        line.push_str(&format!(" --set {arg}"));
    }
    line
}

/// The command line that simulates the disturbance steps of `result`'s tuned gain again.
fn sweep_command(result: &GainTuning) -> String {
    format!(
        "naive-control sweep disturbance-step --controllers {} --integrator {}",
        result.id, result.gain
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
