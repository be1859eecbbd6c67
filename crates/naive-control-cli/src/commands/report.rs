//! `reproduce`: the paper's report into a folder; `report`: a study file's.

use super::{admit, print, progress, progress_of, run_settings, shell_word};
use crate::args::{ReportArgs, ReproduceArgs};
use anyhow::Result;
use naive_control::report::reproduce as reproduce_report;
use naive_control::request::report::{default_report_dir, ReportRequest, ReportWords};
use naive_control::request::reproduce::ReproduceRequest;
use naive_control::request::SettingsFrom;

pub(super) fn reproduce(args: ReproduceArgs) -> Result<()> {
    let out = args.out;
    let request = ReproduceRequest {
        out: out.clone(),
        tune_budget: args.tune_budget,
        margin_tol: args.margin_tol,
        run: run_settings(&args.run),
        // The report names the command line that made it, word for word.
        command: std::iter::once(crate::program().to_string())
            .chain(crate::arguments())
            .map(|a| shell_word(&a))
            .collect::<Vec<_>>()
            .join(" "),
        tuned_command: super::tune::nominal_command,
    };
    let (options, work) = request.prepare()?;
    if !admit(&work, &args.run.limits, SettingsFrom::Arguments, false)? {
        return Ok(());
    }
    let total: usize = naive_control::report::sections()
        .iter()
        .map(|s| s.run_count(&options))
        .sum();
    let bar = progress(total, "reproduce");
    let started = std::time::Instant::now();
    let summaries = reproduce_report(&options, &|| bar.inc(1))?;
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

/// The commands a study file's report names, as this command line words them.
const WORDS: ReportWords = ReportWords {
    margins: |file, items, keys, tol| {
        let mut line = format!("{} margins {}", crate::program(), shell_word(file));
        if keys {
            for key in items {
                line.push_str(&format!(" --key {}", shell_word(key)));
            }
        } else {
            line.push_str(&format!(" --tests {}", shell_word(&items.join(","))));
        }
        line.push_str(&format!(" --tol {tol}"));
        line
    },
    montecarlo: |file, samples| {
        format!(
            "{} montecarlo {} --samples {samples}",
            crate::program(),
            shell_word(file)
        )
    },
    rerun: super::robustness::rerun_sample,
    worst_case: |file| format!("{} worst-case {}", crate::program(), shell_word(file)),
    worst_point: |file, worst| {
        let at: Vec<String> = worst
            .point
            .0
            .iter()
            .map(|(key, value)| format!("--at {key}={value:?}"))
            .collect();
        (
            format!(
                "{} worst-case {} {}",
                crate::program(),
                shell_word(file),
                at.join(" ")
            ),
            at,
        )
    },
    tuned_run: |file, result| {
        let mut line = format!("{} run {}", crate::program(), shell_word(file));
        for arg in &result.set_args {
            line.push_str(&format!(" --set {}", shell_word(arg)));
        }
        line
    },
    tune_again: |file, result| {
        format!(
            "{} tune --study {} --controller {} --budget {} --seed {}",
            crate::program(),
            shell_word(file),
            shell_word(&result.id),
            result.budget,
            result.seed
        )
    },
};

pub(super) fn report(args: ReportArgs) -> Result<()> {
    let out = args.out.unwrap_or_else(|| default_report_dir(&args.file));
    let request = ReportRequest {
        path: args.file,
        set: args.set,
        out: out.clone(),
        margin_tol: args.margin_tol,
        tune_budget: args.tune_budget,
        samples: args.samples,
        command: std::iter::once(crate::program().to_string())
            .chain(crate::arguments())
            .map(|a| shell_word(&a))
            .collect::<Vec<_>>()
            .join(" "),
        made_at: humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
        words: WORDS,
    };
    let prepared = request.prepare()?;
    if !admit(&prepared.work, &args.limits, SettingsFrom::StudyFile, false)? {
        return Ok(());
    }
    let bar = progress_of(prepared.steps(), "report", "steps");
    let started = std::time::Instant::now();
    let sections = prepared.write(&|| bar.inc(1))?;
    bar.finish_and_clear();
    let mut text = String::new();
    for s in &sections {
        text.push_str(&format!("{}\n  {}\n", s.title, s.summary));
    }
    text.push_str(&format!(
        "report written to {} in {:.1} s (open {})\n",
        out.display(),
        started.elapsed().as_secs_f64(),
        out.join(naive_control::report::INDEX_HTML).display()
    ));
    eprint!("{text}");
    Ok(())
}
