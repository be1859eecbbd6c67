//! `margins`, `montecarlo` and `worst-case`: what the paper's grids cannot answer.

use super::{
    admit, command_without, format_or_default, names, print, problem, progress_of, run_settings,
    selection,
};
use crate::args::{
    MarginsArgs, MarginsFormat, MonteCarloArgs, PlantOption, RunOptions, Selection, WorstCaseArgs,
    WorstCaseFormat,
};
use crate::render;
use anyhow::Result;
use naive_control::error::ConfigError;
use naive_control::request::key_margins::KeyMarginsRequest;
use naive_control::request::margins::{MarginsRequest, MarginsSource};
use naive_control::request::montecarlo::MonteCarloRequest;
use naive_control::request::uncertain::UncertainFrom;
use naive_control::request::worst_case::{AtItem, WorstCaseRequest};
use naive_control::request::{Controllers, Setting};
use naive_control::robustness::parts;
use naive_control::robustness::ControllerWorst;
use std::io::Write;
use std::path::PathBuf;

/// The command that re-runs sample `sample` of the Monte Carlo run by `command`: the same
/// command line with the sample's flag.
pub(super) fn rerun_sample(command: &str, sample: u64) -> String {
    format!("{command} {} {sample}", names()(Setting::Sample))
}

pub(super) fn margins(args: MarginsArgs) -> Result<()> {
    let source = match args.study.clone().or(args.file.clone()) {
        Some(path) => MarginsSource::StudyFile {
            path,
            set: args.selection.set.clone(),
        },
        None => MarginsSource::Arguments {
            controllers: Controllers::Selected(selection(&args.selection)),
            run: run_settings(&args.run),
            problem: problem(&args.plant)?,
        },
    };
    if !args.keys.is_empty() {
        return key_margins(args, source);
    }
    let request = MarginsRequest {
        source,
        tests: args.tests,
        m0: args.m0,
        tol: args.tol,
        seed: args.seed,
    };
    let prepared = request.prepare()?;
    let json = args.format == Some(MarginsFormat::Json);
    if !admit(&prepared.work, &args.run.limits, prepared.from, json)? {
        return Ok(());
    }
    let bar = progress_of(prepared.searches(), "margins", "searches");
    let result = prepared.run(&|| bar.inc(1));
    bar.finish_and_clear();
    match format_or_default(args.format, MarginsFormat::Table, MarginsFormat::Json) {
        MarginsFormat::Table => print(&render::margins_table(&result)),
        MarginsFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
        MarginsFormat::Markdown => print(&result.to_markdown()),
    }
}

/// `margins --key KEY`: the margins over condition keys.
fn key_margins(args: MarginsArgs, source: MarginsSource) -> Result<()> {
    let request = KeyMarginsRequest {
        source,
        keys: args.keys,
        tol: args.tol,
    };
    let prepared = request.prepare()?;
    let json = args.format == Some(MarginsFormat::Json);
    if !admit(&prepared.work, &args.run.limits, prepared.from, json)? {
        return Ok(());
    }
    let bar = progress_of(prepared.searches(), "margins", "searches");
    let result = prepared.run(&|| bar.inc(1));
    bar.finish_and_clear();
    match format_or_default(args.format, MarginsFormat::Table, MarginsFormat::Json) {
        MarginsFormat::Table => print(&render::key_margins_table(&result, false)),
        MarginsFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
        MarginsFormat::Markdown => print(&render::key_margins_table(&result, true)),
    }
}

/// Where a Monte Carlo or a worst case takes its box and study from: the study file, or the
/// flags.
fn uncertain_from(
    file: Option<PathBuf>,
    uncertain: Vec<String>,
    selection: &Selection,
    plant: &PlantOption,
    run: &RunOptions,
) -> Result<UncertainFrom, ConfigError> {
    Ok(match file {
        Some(path) => UncertainFrom::StudyFile {
            path,
            set: selection.set.clone(),
        },
        None => UncertainFrom::Arguments {
            uncertain,
            controllers: Controllers::Selected(super::selection(selection)),
            run: run_settings(run),
            problem: problem(plant)?,
        },
    })
}

pub(super) fn montecarlo(args: MonteCarloArgs) -> Result<()> {
    let request = MonteCarloRequest {
        source: uncertain_from(
            args.file,
            args.uncertain,
            &args.selection,
            &args.plant,
            &args.run,
        )?,
        samples: args.samples,
        seed: args.seed,
        shard: args.shard,
        sample: args.sample,
    };
    let prepared = request.prepare()?;
    if !admit(&prepared.work, &args.run.limits, prepared.from, false)? {
        return Ok(());
    }
    let (study, range) = (&prepared.study, prepared.range.clone());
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
    let summary = prepared.run(
        &command,
        rerun_sample,
        &mut |record| {
            bar.inc(1);
            match serde_json::to_string(&record) {
                Ok(line) => {
                    lines_digest.line(&line);
                    write_line(&mut out, line, &mut failed)
                }
                Err(e) => failed = failed.take().or(Some(std::io::Error::other(e))),
            }
        },
        // Nothing stops the command line's run but the process's end.
        &|| false,
    )?;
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
        None => serde_json::json!({ "summary": summary }),
    };
    write_line(&mut out, serde_json::to_string(&last)?, &mut failed);
    let flushed = out.flush();
    crate::check_stdout_open()?;
    failed.map_or(flushed, Err).map_err(crate::stdout_error)
}

/// The `--at` arguments that simulate `worst`'s point again, one per uncertain key.
fn at_args(worst: &ControllerWorst) -> Vec<String> {
    worst
        .point
        .0
        .iter()
        .map(|(key, value)| format!("--at {key}={value:?}"))
        .collect()
}

pub(super) fn worst_case(args: WorstCaseArgs) -> Result<()> {
    let request = WorstCaseRequest {
        source: uncertain_from(
            args.file,
            args.uncertain,
            &args.selection,
            &args.plant,
            &args.run,
        )?,
        budget: args.budget,
        seed: args.seed,
        at: args.at.into_iter().map(AtItem::Text).collect(),
    };
    let prepared = request.prepare()?;
    let json = args.format == Some(WorstCaseFormat::Json);
    if !admit(&prepared.work, &args.run.limits, prepared.from, json)? {
        return Ok(());
    }
    // The output names the command that ran it, `--at` included; a worst point's command
    // simulates that point alone, without the search's flags.
    let command = command_without(&[]);
    let rerun_base = command_without(&["--at", "--budget", "--seed"]);
    let found = if prepared.point.is_some() {
        prepared.run(&|| {})
    } else {
        let bar = progress_of(prepared.evaluations(), "worst case", "points");
        let found = prepared.run(&|| bar.inc(1));
        bar.finish_and_clear();
        found
    };
    let mut result = prepared.search.result(&command, found);
    for worst in &mut result.controllers {
        worst.at_args = at_args(worst);
        worst.rerun = format!("{rerun_base} {}", worst.at_args.join(" "));
    }
    match format_or_default(args.format, WorstCaseFormat::Table, WorstCaseFormat::Json) {
        WorstCaseFormat::Table => print(&render::worst_case_table(&result)),
        WorstCaseFormat::Json => print(&(serde_json::to_string_pretty(&result)? + "\n")),
    }
}
