//! `list`, `nominal`, `sweep` and `run FILE`: studies, whole or a shard, as a table, CSV or
//! JSON.

use super::{
    admit, format_or_default, list_format_or_default, print, print_bytes, problem, progress,
    run_settings, selection,
};
use crate::args::{ListArgs, ListFormat, NominalArgs, RunArgs, StudyFormat, SweepArgs};
use crate::render;
use anyhow::Result;
use naive_control::error::{ConfigError, Field};
use naive_control::experiment::{Runner, Study, StudyResult};
use naive_control::merge::study_part_text;
use naive_control::request::file::FileRequest;
use naive_control::request::study::{point_total, shard_points, StudyJob, StudyRequest, Sweep};
use naive_control::request::SettingsFrom;
use naive_control::study_file::OutputFormat;
use serde::Serialize;

pub(super) fn list(args: ListArgs) -> Result<()> {
    match list_format_or_default(args.format) {
        ListFormat::Table => print(&render::controller_table()),
        ListFormat::Json => print(&render::controller_json()?),
    }
}

pub(super) fn nominal(args: NominalArgs) -> Result<()> {
    let request = StudyRequest {
        job: StudyJob::Nominal,
        selection: selection(&args.selection),
        run: run_settings(&args.run),
        mirror_pairs: !args.no_mirror,
        problem: problem(&args.plant)?,
    };
    run_study(&request, &args.run.limits, args.format, None)
}

pub(super) fn sweep(args: SweepArgs) -> Result<()> {
    let request = StudyRequest {
        job: StudyJob::Sweep(Sweep {
            test: args.test,
            values: args.values,
            m0: args.m0,
            seed: args.seed,
            frequency: args.frequency,
            amplitude: args.amplitude,
        }),
        selection: selection(&args.selection),
        run: run_settings(&args.run),
        mirror_pairs: !args.no_mirror,
        problem: problem(&args.plant)?,
    };
    run_study(&request, &args.run.limits, args.format, args.shard)
}

/// Check, admit, run and print the study of `request`.
fn run_study(
    request: &StudyRequest,
    limits: &crate::args::LimitOptions,
    format: Option<StudyFormat>,
    shard: Option<(u64, u64)>,
) -> Result<()> {
    let study = request.study(request.default_controllers())?;
    let json = format == Some(StudyFormat::Json);
    if !admit(&study.work()?, limits, SettingsFrom::Arguments, json)? {
        return Ok(());
    }
    print_study_as(&study, request.name(), format, shard, |result, part| {
        document_json(result, part)
    })
    .map(|_| ())
}

pub(super) fn run_file(args: RunArgs) -> Result<()> {
    let request = FileRequest {
        path: args.file,
        set: args.set,
        figures: args.figures,
        shard: args.shard,
        mirror_pairs: !args.no_mirror,
    };
    let prepared = request.prepare()?;
    let file = &prepared.file;
    let format = args.format.or(file.format.map(|f| match f {
        OutputFormat::Json => StudyFormat::Json,
        OutputFormat::Csv => StudyFormat::Csv,
        OutputFormat::Table => StudyFormat::Table,
    }));
    let json = format == Some(StudyFormat::Json);
    if !admit(&prepared.work, &args.limits, SettingsFrom::StudyFile, json)? {
        return Ok(());
    }
    let result = print_study_as(
        &file.study,
        &file.file,
        format,
        request.shard,
        |result, part| document_json(&file.result(result), part),
    )?;
    if let Some(dir) = &prepared.figures {
        for figure in file.write_figures(dir, &result)? {
            eprintln!(
                "wrote {} ({})",
                dir.join(&figure.file).display(),
                figure.what
            );
        }
    }
    Ok(())
}

/// Where a shard's part belongs: shard `index` of `count`, of a run of `points` points.
#[derive(Debug, Clone, Copy)]
struct PartOf {
    index: u64,
    count: u64,
    points: u64,
}

/// The JSON text of `doc`, a study's document: the whole run's, or with `part` the part of a
/// shard, digested and recorded for merge.
fn document_json<T: Serialize>(doc: &T, part: Option<PartOf>) -> Result<String> {
    Ok(match part {
        Some(part) => study_part_text(doc, part.index, part.count, part.points)?,
        None => serde_json::to_string_pretty(doc)? + "\n",
    })
}

/// Run `study` with a progress bar and print its results in `format` (default: table on a
/// terminal, json otherwise); `json` makes the JSON text from the results, of a shard's part
/// where it is given one (see [`document_json`]). Returns the results.
fn print_study_as(
    study: &Study,
    what: &str,
    format: Option<StudyFormat>,
    shard: Option<(u64, u64)>,
    json: impl FnOnce(&StudyResult, Option<PartOf>) -> Result<String>,
) -> Result<StudyResult> {
    if let Some((index, count)) = shard {
        if let Some(other) = format.filter(|f| *f != StudyFormat::Json) {
            return Err(ConfigError::Malformed {
                what: Field::named("--format"),
                text: format!("{other:?}").to_lowercase(),
                reason: "a shard prints its part as JSON, for merge".into(),
            }
            .into());
        }
        let points = shard_points(study, (index, count));
        let bar = progress(points.len() * study.initial.len(), what);
        let result = Runner::new(study)
            .points(points)
            .on_run(&|| bar.inc(1))
            .run();
        bar.finish_and_clear();
        let part = PartOf {
            index,
            count,
            points: point_total(study) as u64,
        };
        print(&json(&result, Some(part))?)?;
        return Ok(result);
    }
    let bar = progress(study.run_count(), what);
    let result = Runner::new(study).on_run(&|| bar.inc(1)).run();
    bar.finish_and_clear();
    match format_or_default(format, StudyFormat::Table, StudyFormat::Json) {
        StudyFormat::Table => {
            // the paper's figures are of its plant: beside another they would mislead
            let papers_plant = study
                .conditions
                .iter()
                .all(|c| naive_control::plant::PlantSet::is_the_papers(&c.plant));
            print(&render::study_table(&result, papers_plant))?
        }
        StudyFormat::Json => print(&json(&result, None)?)?,
        StudyFormat::Csv => print_bytes(&render::study_csv(&result)?)?,
    }
    Ok(result)
}
