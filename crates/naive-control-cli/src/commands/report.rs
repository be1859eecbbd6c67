//! `reproduce`: the paper's report into a folder.

use super::{admit, print, progress, run_settings, shell_word};
use crate::args::ReproduceArgs;
use anyhow::Result;
use naive_control::report::reproduce as reproduce_report;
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
        command: std::iter::once("naive-control".to_string())
            .chain(std::env::args().skip(1))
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
