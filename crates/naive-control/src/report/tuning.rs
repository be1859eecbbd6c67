//! The tuning report: for every controller, the paper's tuning next to the tuner's,
//! with the nominal NAST and energy and the robust worst case of each, and the command that
//! reproduces each tuned NAST.

use super::manifest;
use super::output;
use super::section::{Cost, SectionSteps};
use super::table::{Cell, Column, Table};
use super::{ReproduceOptions, SectionSummary};
use crate::control::ControllerId;
use crate::error::{ConfigError, Field, OutputError, Role};
use crate::experiment::Provenance;
use crate::experiment::{initial_conditions, Work};
use crate::tuning::{
    robust_conditions, tune, Figures, ParamValues, TuneRequest, TuneResult, TunedCommand,
};
use serde::Serialize;
use std::borrow::Cow;
use std::path::Path;

/// The request `reproduce` tunes `id` with: its budget, seed 0.
fn report_request(id: ControllerId, options: &ReproduceOptions) -> TuneRequest {
    TuneRequest {
        budget: options.tune_budget,
        config: options.config,
        ..TuneRequest::new(id)
    }
}

fn seconds(value: Option<f64>) -> String {
    value.map_or("—".to_string(), |v| format!("{v:.2}"))
}

fn params_text(values: &ParamValues, free: &[Cow<str>], at_bounds: &[Cow<str>]) -> String {
    values
        .0
        .iter()
        .filter(|(name, _)| free.contains(name))
        .map(|(name, value)| {
            let mark = if at_bounds.contains(name) { " ‡" } else { "" };
            format!("{name} = {}{mark}", short(*value))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Four significant digits for tables (the JSON and the `--set` lines keep every digit).
fn short(value: f64) -> String {
    if value == 0.0 || value.fract() == 0.0 && value.abs() < 1e6 {
        return format!("{value}");
    }
    let digits = (3 - value.abs().log10().floor() as i32).max(0) as usize;
    format!("{value:.digits$}")
}

fn nast_cell(f: &Figures) -> String {
    match f.nast {
        Some(v) => format!("{v:.2}"),
        None => format!("— ({}/20)", f.settled),
    }
}

fn robust_cell(f: &Figures) -> String {
    match f.robust_nast {
        Some(v) => format!("{v:.2}"),
        None => format!("— ({}/{})", f.robust_settled, f.robust_runs),
    }
}

fn change(result: &TuneResult) -> String {
    match (result.baseline_nast, result.nast) {
        (Some(before), Some(after)) => format!("{:+.1} %", 100.0 * (after - before) / before),
        (None, Some(_)) => "now settles".to_string(),
        (Some(_), None) => "no longer settles".to_string(),
        (None, None) => "neither settles".to_string(),
    }
}

/// How many of `results` settle faster with the tuner's parameters than with the paper's.
fn settle_faster(results: &[TuneResult]) -> usize {
    results
        .iter()
        .filter(|r| matches!((r.baseline_nast, r.nast), (Some(b), Some(a)) if a < b))
        .count()
}

/// The tuning table, on the report's web page and in [`tuning_markdown`]; a parameter on an
/// end of its search range is marked ‡.
pub fn tuning_table(results: &[TuneResult]) -> Table {
    let rows = results
        .iter()
        .map(|r| {
            let change_value = match (r.baseline_nast, r.nast) {
                (Some(before), Some(after)) => Some((after - before) / before),
                _ => None,
            };
            vec![
                Cell::code(&*r.id),
                Cell::text(params_text(&r.baseline_params, &r.free, &[])),
                Cell::number(nast_cell(&r.baseline), r.baseline.nast),
                Cell::number(seconds(r.baseline.energy), r.baseline.energy),
                Cell::number(robust_cell(&r.baseline), r.baseline.robust_nast),
                Cell::text(params_text(&r.params, &r.free, &r.at_bounds)),
                Cell::number(nast_cell(&r.tuned), r.tuned.nast),
                Cell::number(seconds(r.tuned.energy), r.tuned.energy),
                Cell::number(robust_cell(&r.tuned), r.tuned.robust_nast),
                Cell::number(change(r), change_value),
                Cell::number(r.evaluations.to_string(), Some(r.evaluations as f64)),
            ]
        })
        .collect();
    Table::new(
        "tuning",
        format!(
            "Tuning — the paper's hand tuning against the tuner's: {} of {} controllers settle \
             faster with the tuner's parameters (‡: on an end of its search range)",
            settle_faster(results),
            results.len()
        ),
        [
            "controller",
            "paper's tuning",
            "NAST (s)",
            "energy",
            "robust (s)",
            "tuned",
            "NAST (s)",
            "energy",
            "robust (s)",
            "NAST change",
            "evaluations",
        ]
        .into_iter()
        .map(Column::left)
        .collect(),
        rows,
    )
}

/// The report as Markdown, each tuned NAST's command worded by `command`.
pub fn tuning_markdown(results: &[TuneResult], command: TunedCommand) -> String {
    let mut md = String::from("# Tuning: the paper's hand tuning against the tuner's\n\n");
    if let Some(first) = results.first() {
        md.push_str(&format!(
            "Objective: **{}** — the worst settling time over the 20 initial conditions{}. Every controller gets \
             the same search (a particle swarm over each tunable parameter's search range, then a Nelder–Mead polish \
             from the best point; a run that does not settle scores as a bad value), the same budget of {} evaluations \
             and seed {}. The mass model `m` and `u_max` stay fixed, as in the paper. Every NAST below is a full \
             re-simulation, the one `naive-control nominal --set …` runs (commands at the end). Robust: the worst AST \
             over {}.\n\n",
            first.objective,
            if first.objective == crate::tuning::Objective::Robust {
                " on the nominal plant and the robust conditions"
            } else {
                " on the nominal plant (the paper's objective)"
            },
            first.budget,
            first.seed,
            robust_conditions()
                .iter()
                .map(|c| c.label)
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    md.push_str(&tuning_table(results).to_markdown());
    md.push_str(&format!(
        "\n{} of {} controllers settle faster with the tuner's parameters than with the paper's.\n",
        settle_faster(results),
        results.len()
    ));
    let bounded: Vec<String> = results
        .iter()
        .filter(|r| !r.at_bounds.is_empty())
        .map(|r| format!("`{}` ({})", r.id, r.at_bounds.join(", ")))
        .collect();
    if !bounded.is_empty() {
        md.push_str(&format!(
            "‡ on an end of its search range (see `naive-control list`): {}. There the nominal objective keeps asking \
             for a more aggressive law — higher gains, a steeper switch — than the range allows, so the optimum lies \
             beyond it; the range stops the search where the law turns bang-bang or the weights turn extreme.\n",
            bounded.join("; ")
        ));
    }
    let robust_worse: Vec<&str> = results
        .iter()
        .filter(|r| match (r.baseline.robust_nast, r.tuned.robust_nast) {
            (Some(b), Some(a)) => a > b,
            (Some(_), None) => true,
            _ => false,
        })
        .map(|r| &*r.id)
        .collect();
    if !robust_worse.is_empty() {
        md.push_str(&format!(
            "Tuning for nominal speed costs robustness for {}: their robust worst case is worse than with the paper's \
             tuning (`tune --objective robust` trades some nominal speed back).\n",
            robust_worse
                .iter()
                .map(|id| format!("`{id}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    md.push_str("\n## Reproduce each tuned NAST\n\n```sh\n");
    for r in results {
        md.push_str(&command(r));
        md.push('\n');
    }
    md.push_str("```\n");
    md
}

/// The report as data.
#[derive(Debug, Serialize)]
struct TuningReport<'a> {
    #[serde(flatten)]
    provenance: Provenance,
    robust_conditions: Vec<&'static str>,
    controllers: &'a [TuneResult],
}

/// The files of the tuning report, as `tune --all` writes them into its folder.
pub const TUNING_FILES: [&str; 2] = ["tuning.md", "tuning.json"];

/// The tuning report's files (named as in [`TUNING_FILES`]) with their content, each tuned
/// NAST's command worded by `command`.
fn tuning_files(
    results: &[TuneResult],
    command: TunedCommand,
) -> Result<Vec<(&'static str, Vec<u8>)>, OutputError> {
    let mut json = serde_json::to_string_pretty(&TuningReport {
        provenance: Provenance::library(),
        robust_conditions: robust_conditions().iter().map(|c| c.label).collect(),
        controllers: results,
    })
    .map_err(|e| OutputError::Serialize {
        what: "tuning.json".to_string(),
        reason: e.to_string(),
    })?;
    json.push('\n');
    Ok(vec![
        (
            TUNING_FILES[0],
            tuning_markdown(results, command).into_bytes(),
        ),
        (TUNING_FILES[1], json.into_bytes()),
    ])
}

/// The tuning report's files with their descriptions.
fn tuning_descriptions() -> Vec<(String, String)> {
    vec![
        (
            TUNING_FILES[0].to_string(),
            "the paper's tuning against the tuner's, nominal and robust".to_string(),
        ),
        (TUNING_FILES[1].to_string(), "the same as data".to_string()),
    ]
}

/// Write `tuning.md` and `tuning.json` into `dir`, each tuned NAST's command worded by
/// `command`; returns the files with descriptions.
pub fn write_tuning(
    dir: &Path,
    results: &[TuneResult],
    command: TunedCommand,
) -> Result<Vec<(String, String)>, OutputError> {
    for (name, bytes) in tuning_files(results, command)? {
        output::write_atomic(&dir.join(name), &bytes)?;
    }
    Ok(tuning_descriptions())
}

/// Check, before any work, that `tune --all` can write its files into the output folder `dir`:
/// as [`output::check_output_dir`], each of [`TUNING_FILES`] already there may be replaced (a
/// regular file or a link), and is one the tool wrote, unchanged (see [`manifest`]). `what` is
/// what the message blames.
pub fn check_tuning_dir(what: &Field, dir: &Path) -> Result<(), ConfigError> {
    output::check_output_dir(what, dir)?;
    output::check_output_files_in(what, dir, &TUNING_FILES)?;
    output::check_output_files_in(what, dir, &[manifest::MANIFEST_FILE])?;
    manifest::check_ours(what, dir, manifest::Replacing::Files(&TUNING_FILES))
}

/// Write `tuning.md` and `tuning.json` into the output folder `dir` (created if missing; its
/// parent must exist), as `tune --all` does, and record them in the folder's manifest. The
/// folder is locked while writing (see [`super::staged::lock_folder`]), so the files never land
/// in a report being swapped, and any report a killed swap left aside is put back first; under
/// the lock the folder is checked again ([`check_tuning_dir`]: only files of ours, unchanged,
/// are replaced). Each file is written whole; they are two files, one after the other, so a
/// kill between them leaves the new `tuning.md` beside the old `tuning.json`, both listed in
/// the manifest. Each tuned NAST's command is worded by `command`, the front end's.
pub fn write_tuning_report(
    dir: &Path,
    results: &[TuneResult],
    command: TunedCommand,
) -> Result<Vec<(String, String)>, OutputError> {
    let _lock = super::staged::lock_folder(dir)?;
    check_tuning_dir(&Role::OutputFolder.into(), dir)?;
    output::create_folder(dir)?;
    manifest::replace_files(dir, &tuning_files(results, command)?)?;
    Ok(tuning_descriptions())
}

/// The tuning report as a section of `reproduce`: the paper's thirteen controllers, the
/// budget of [`ReproduceOptions::tune_budget`], seed 0, nominal objective. (The integral laws,
/// which have no paper tuning, carry the tuner's result and its command beside their parameter
/// tables; `tune --all` retunes all.)
pub struct TuningSection;

/// The runs of one objective evaluation of `request`: every initial condition under each of
/// the objective's conditions.
fn runs_per_evaluation(request: &TuneRequest) -> usize {
    request.objective.conditions().len() * initial_conditions().len()
}

impl Cost for TuneRequest {
    /// At most `budget` evaluations, as progress counts them.
    fn run_count(&self) -> usize {
        self.budget * runs_per_evaluation(self)
    }

    fn work(&self) -> Result<Work, ConfigError> {
        crate::tuning::work(self)
    }
}

/// What the tuning section measured.
#[derive(Debug, Clone, Serialize)]
pub struct TuningData {
    /// evaluations per controller
    pub budget: usize,
    /// each controller's tuning, in the order of Table 1
    pub results: Vec<TuneResult>,
    /// how the front end words the command that reproduces a tuned NAST
    #[serde(skip)]
    pub command: TunedCommand,
}

/// The tuning section's tunings.
#[derive(Debug, Clone)]
pub struct TuningPlan {
    /// evaluations per controller
    budget: usize,
    /// one request per controller
    requests: Vec<TuneRequest>,
    /// how the front end words the command that reproduces a tuned NAST
    command: TunedCommand,
}

impl SectionSteps for TuningSection {
    type Plan = TuningPlan;
    type Data = TuningData;

    const TITLE: &'static str = "Tuning: a fair optimiser for every controller";

    fn plan(&self, options: &ReproduceOptions) -> Result<TuningPlan, ConfigError> {
        Ok(TuningPlan {
            budget: options.tune_budget,
            requests: ControllerId::table1()
                .iter()
                .map(|&id| report_request(id, options))
                .collect(),
            command: options.tuned_command,
        })
    }

    fn parts<'p>(&self, plan: &'p TuningPlan) -> Vec<&'p dyn Cost> {
        plan.requests
            .iter()
            .map(|request| request as &dyn Cost)
            .collect()
    }

    fn run(
        &self,
        plan: &TuningPlan,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<TuningData, ConfigError> {
        let results = plan
            .requests
            .iter()
            .map(|request| {
                let runs = runs_per_evaluation(request);
                let on_evaluation = || (0..runs).for_each(|_| on_run());
                tune(request, &on_evaluation)
            })
            .collect::<Result<_, _>>()?;
        Ok(TuningData {
            budget: plan.budget,
            results,
            command: plan.command,
        })
    }

    fn render(&self, data: &TuningData, dir: &Path) -> Result<SectionSummary, OutputError> {
        let files = write_tuning(dir, &data.results, data.command)?;
        let summary = format!(
            "With the same search and budget ({} evaluations) for every controller, {} of {} settle faster \
             than with the paper's hand tuning.",
            data.budget,
            settle_faster(&data.results),
            data.results.len()
        );
        Ok(SectionSummary {
            title: Self::TITLE.to_string(),
            files,
            summary,
            display: None,
            tables: vec![tuning_table(&data.results)],
            charts: Vec::new(),
            seconds: 0.0,
        })
    }
}
