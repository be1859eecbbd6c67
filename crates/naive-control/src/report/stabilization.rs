//! Table 2 and Figs. 4–8 as a section of `reproduce`: the off-nominal stabilization suite (every
//! test of [`TestId::ALL`] on its default grid) for the suite's controllers, rated against the
//! nominal study, with one degradation plot per test.

use super::chart::{Chart, XScale};
use super::measured::{Measured, Sweep};
use super::nominal::table1_controllers;
use super::output;
use super::section::{Cost, SectionSteps};
use super::sweep_plot::{draw_sweep, sweep_lines};
use super::table2::Table2;
use super::{ReproduceOptions, SectionSummary};
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, OutputError};
use crate::experiment::suite::{GridScale, TestId};
use crate::experiment::Study;
use crate::rating::RatingRule;
use serde::Serialize;
use std::path::Path;

/// Table 2 and Figs. 4–8: the off-nominal stabilization suite.
pub struct StabilizationSection;

/// The suite's controllers: those of [`ControllerId::suite()`] among the paper's thirteen.
fn suite_controllers() -> Result<Vec<AnyController>, ConfigError> {
    Ok(table1_controllers()?
        .into_iter()
        .filter(|c| {
            c.builtin()
                .is_some_and(|id| ControllerId::suite().contains(&id))
        })
        .collect())
}

/// The file name (without extension) and title of each test's degradation plot.
fn sweep_figure(test: TestId) -> (String, String) {
    let stem = match test.paper_figure() {
        Some(fig) => format!("{}-{}", fig.replace("Fig. ", "fig"), test.as_str()),
        None => test.as_str().to_string(),
    };
    let title = match test.paper_figure() {
        Some(fig) => format!("{fig} — NAST under {}", test.parameter_label()),
        None => format!("NAST under {}", test.parameter_label()),
    };
    (stem, title)
}

/// The stabilization section's simulations.
#[derive(Debug, Clone)]
pub struct StabilizationPlan {
    /// the suite's controllers on the nominal plant, which the slowdowns are relative to
    nominal: Study,
    /// each test's study
    sweeps: Vec<(TestId, Study)>,
}

/// What the stabilization section's runs measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilizationData {
    /// Table 2
    pub table: Table2,
    /// each test's results
    pub sweeps: Vec<Sweep>,
}

/// Files written, each with a one-line description.
type Files = Vec<(String, String)>;

/// Draw the degradation plots of `sweep` into `dir` (none for a test without a grid, the relay);
/// returns the files with descriptions, and the web page's charts of the same lines.
fn draw_plots(dir: &Path, sweep: &Sweep) -> Result<(Files, Vec<Chart>), OutputError> {
    let test = sweep.test;
    if !test.has_grid() {
        return Ok((Vec::new(), Vec::new()));
    }
    let mut charts = Vec::new();
    let (stem, title) = sweep_figure(test);
    let label = test.parameter_label();
    let scale = match test.scale() {
        GridScale::Linear => XScale::Linear,
        GridScale::Logarithmic => XScale::Logarithmic,
    };
    let mut files = Vec::new();
    if test.has_families() {
        let parameter = test.parameter().unwrap_or(label);
        for m0 in TestId::DEFAULT_APPENDAGE_MASSES {
            let file = format!("{stem}-m0-{m0}.svg");
            let title = format!("{title}, appendage mass m0 = {m0}");
            draw_sweep(
                &dir.join(&file),
                &title,
                label,
                &sweep.result,
                Some(("m0", m0)),
                scale,
            )?;
            let lines = sweep_lines(&sweep.result, Some(("m0", m0)));
            charts.push(Chart::of_sweep(&file, &title, label, &lines, scale));
            files.push((file, format!("NAST against {parameter} for m0 = {m0}")));
        }
    } else {
        let file = format!("{stem}.svg");
        draw_sweep(&dir.join(&file), &title, label, &sweep.result, None, scale)?;
        let lines = sweep_lines(&sweep.result, None);
        charts.push(Chart::of_sweep(&file, &title, label, &lines, scale));
        files.push((file, format!("NAST against {label}")));
    }
    Ok((files, charts))
}

impl SectionSteps for StabilizationSection {
    type Plan = StabilizationPlan;
    type Data = StabilizationData;

    const TITLE: &'static str = "Off-nominal stabilization: Table 2 and Figs. 4–8";

    fn plan(&self, options: &ReproduceOptions) -> Result<StabilizationPlan, ConfigError> {
        let controllers = suite_controllers()?;
        let sweeps = TestId::ALL
            .iter()
            .map(|&test| {
                let study = test
                    .study(controllers.clone())
                    .config(options.config)
                    .build()?;
                Ok((test, study))
            })
            .collect::<Result<_, ConfigError>>()?;
        Ok(StabilizationPlan {
            nominal: Study::nominal(controllers, options.config),
            sweeps,
        })
    }

    fn parts<'p>(&self, plan: &'p StabilizationPlan) -> Vec<&'p dyn Cost> {
        let mut parts: Vec<&dyn Cost> = vec![&plan.nominal];
        parts.extend(plan.sweeps.iter().map(|(_, study)| study as &dyn Cost));
        parts
    }

    fn run(
        &self,
        plan: &StabilizationPlan,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<StabilizationData, ConfigError> {
        let nominal = Measured::run(&plan.nominal, on_run);
        let measured: Vec<(TestId, Measured)> = plan
            .sweeps
            .iter()
            .map(|(test, study)| (*test, Measured::run(study, on_run)))
            .collect();
        let table = Table2::build(&nominal, &measured, RatingRule::default());
        let sweeps = measured
            .into_iter()
            .map(|(test, m)| Sweep {
                test,
                result: m.result,
            })
            .collect();
        Ok(StabilizationData { table, sweeps })
    }

    fn render(&self, data: &StabilizationData, dir: &Path) -> Result<SectionSummary, OutputError> {
        let table = &data.table;
        let markdown = table.to_markdown();
        output::write_atomic(&dir.join("table2.md"), markdown.as_bytes())?;
        output::write_json(&dir.join("table2.json"), table)?;
        let mut charts = Vec::new();
        let mut files = vec![
            (
                "table2.md".to_string(),
                "Table 2, our ratings next to the paper's, disagreements explained".to_string(),
            ),
            (
                "table2.json".to_string(),
                "the same as data, with every test's measurements".to_string(),
            ),
        ];
        for sweep in &data.sweeps {
            let json = sweep.file_name();
            output::write_json(&dir.join(&json), &sweep.result)?;
            files.push((
                json,
                format!(
                    "the {} sweep, every run (docs/conventions.md §6.3)",
                    sweep.test
                ),
            ));
            let (plots, sweep_charts) = draw_plots(dir, sweep)?;
            files.extend(plots);
            charts.extend(sweep_charts);
        }
        let summary = format!(
            "{} of {} Table 2 cells agree with the paper's letters ({} within one grade), by the written rule in `table2.md`.",
            table.agreements, table.compared, table.within_one_grade
        );
        let display = markdown
            .lines()
            .take_while(|l| !l.starts_with("## The rule"))
            .collect::<Vec<_>>()
            .join("\n")
            + "\n";
        Ok(SectionSummary {
            title: Self::TITLE.to_string(),
            files,
            summary,
            display: Some(display),
            tables: vec![table.table(), table.sensitivity_table()],
            charts,
            seconds: 0.0,
        })
    }
}
