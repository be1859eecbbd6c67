//! `list`, `nominal`, `sweep` and `run FILE`: studies, whole or a shard, as a table, CSV or
//! JSON.

use super::{
    admit, format_or_default, list_format_or_default, print, print_bytes, progress, run_settings,
    selection,
};
use crate::args::{ListArgs, ListFormat, NominalArgs, RunArgs, StudyFormat, SweepArgs};
use crate::render;
use anyhow::Result;
use naive_control::error::{ConfigError, Field};
use naive_control::experiment::{Runner, Study, StudyResult};
use naive_control::merge::{study_part_digests, take_points};
use naive_control::request::file::FileRequest;
use naive_control::request::study::{point_total, shard_points, StudyJob, StudyRequest, Sweep};
use naive_control::request::SettingsFrom;
use naive_control::study_file::OutputFormat;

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
    print_study_as(&study, request.name(), format, shard, |result| {
        Ok(serde_json::to_string_pretty(result)?)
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
    let result = print_study_as(&file.study, &file.file, format, request.shard, |result| {
        Ok(serde_json::to_string_pretty(&file.result(result))?)
    })?;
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
        let mut part: serde_json::Value = serde_json::from_str(&json(&result)?)?;
        let mut header = part.clone();
        let points = take_points(&mut header);
        let (header_digest, points_digest) = study_part_digests(&header, &points);
        part["shard"] = serde_json::json!({
            "index": index,
            "count": count,
            "points": point_total(study),
            "header_sha256": header_digest,
            "points_sha256": points_digest,
        });
        print(&(serde_json::to_string_pretty(&part)? + "\n"))?;
        return Ok(result);
    }
    let bar = progress(study.run_count(), what);
    let result = Runner::new(study).on_run(&|| bar.inc(1)).run();
    bar.finish_and_clear();
    match format_or_default(format, StudyFormat::Table, StudyFormat::Json) {
        StudyFormat::Table => print(&render::study_table(&result))?,
        StudyFormat::Json => print(&(json(&result)? + "\n"))?,
        StudyFormat::Csv => print_bytes(&render::study_csv(&result)?)?,
    }
    Ok(result)
}
