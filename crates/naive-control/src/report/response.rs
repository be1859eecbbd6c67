//! Disturbance rejection and command following as a section of `reproduce`: the four tests of
//! Fig. 9 for the suite's controllers and their integral versions, Table 3 from them (see
//! [`super::table3`] for the rule), and the response figures (Figs. 11–14 and two disturbance
//! responses).

use super::measured::Sweep;
use super::output;
use super::response_figures::{
    draw_figure, figure_chart, figure_data, plan_figures, FigureRuns, ResponseFigure,
};
use super::section::{Cost, SectionSteps};
use super::table3::{integral_version, label, Measurements, Table3, Table3Row};
use super::{ReproduceOptions, SectionSummary};
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, OutputError};
use crate::experiment::suite::TestId;
use crate::experiment::{run_study_with_progress, Study, StudyResult};
use crate::rating::ResponseRule;
use serde::Serialize;
use std::path::Path;

/// The four tests of the section, one value of `T` each.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseTests<T> {
    /// `disturbance-step`
    pub disturbance_step: T,
    /// `disturbance-sine`
    pub disturbance_sine: T,
    /// `command-step`
    pub command_step: T,
    /// `command-sine`
    pub command_sine: T,
}

impl<T> ResponseTests<T> {
    /// `make` of each test, in the order of [`TestId::RESPONSE`].
    pub fn try_new<E>(mut make: impl FnMut(TestId) -> Result<T, E>) -> Result<Self, E> {
        Ok(ResponseTests {
            disturbance_step: make(TestId::DisturbanceStep)?,
            disturbance_sine: make(TestId::DisturbanceSine)?,
            command_step: make(TestId::CommandStep)?,
            command_sine: make(TestId::CommandSine)?,
        })
    }

    /// Each test with its value, in the order of [`TestId::RESPONSE`].
    pub fn each(&self) -> [(TestId, &T); 4] {
        [
            (TestId::DisturbanceStep, &self.disturbance_step),
            (TestId::DisturbanceSine, &self.disturbance_sine),
            (TestId::CommandStep, &self.command_step),
            (TestId::CommandSine, &self.command_sine),
        ]
    }

    /// Each test with its value, taken, in the order of [`TestId::RESPONSE`].
    pub fn into_each(self) -> [(TestId, T); 4] {
        [
            (TestId::DisturbanceStep, self.disturbance_step),
            (TestId::DisturbanceSine, self.disturbance_sine),
            (TestId::CommandStep, self.command_step),
            (TestId::CommandSine, self.command_sine),
        ]
    }

    /// `f` of each test's value, in the order of [`TestId::RESPONSE`].
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> ResponseTests<U> {
        ResponseTests {
            disturbance_step: f(&self.disturbance_step),
            disturbance_sine: f(&self.disturbance_sine),
            command_step: f(&self.command_step),
            command_sine: f(&self.command_sine),
        }
    }
}

/// The section's simulations.
#[derive(Debug, Clone)]
pub struct ResponsePlan {
    /// the suite's controllers, in its order
    ids: Vec<ControllerId>,
    /// the name of each one's integral version
    integral_labels: Vec<String>,
    /// each test for the suite's controllers followed by their integral versions
    tests: ResponseTests<Study>,
    /// the integral versions on the nominal plant
    nominal_integral: Study,
    figures: FigureRuns,
}

/// What the section's runs measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseData {
    /// Table 3
    pub table: Table3,
    /// each test's results
    pub sweeps: Vec<Sweep>,
    /// the response figures
    pub figures: Vec<ResponseFigure>,
}

/// Table 3 and Figs. 11–14 as a section of `reproduce`.
pub struct ResponseSection;

impl ResponseSection {
    /// The suite's controllers and their integral versions.
    fn controllers() -> Result<(Vec<AnyController>, Vec<AnyController>), ConfigError> {
        let base = ControllerId::suite()
            .iter()
            .map(|id| id.build_nominal())
            .collect::<Result<_, _>>()?;
        let integral = ControllerId::suite()
            .iter()
            .map(|&id| integral_version(id))
            .collect::<Result<_, _>>()?;
        Ok((base, integral))
    }
}

/// Table 3 from the tests' results: for the `n` suite controllers `ids`, the first `n`
/// controllers of each study, their integral versions the next `n`.
fn table(
    ids: &[ControllerId],
    integral_labels: &[String],
    tests: &ResponseTests<StudyResult>,
    nominal_integral: &StudyResult,
) -> Table3 {
    let n = ids.len();
    let (step, step_integral) = tests.disturbance_step.controllers.split_at(n);
    let rule = ResponseRule::default();
    let rows = ids
        .iter()
        .zip(integral_labels)
        .enumerate()
        .map(|(k, (&id, integral))| {
            let measured = Measurements {
                id,
                reject_step: &step[k].points,
                reject_sine: &tests.disturbance_sine.controllers[k].points,
                follow_step: &tests.command_step.controllers[k].points[0],
                integral_reject_step: &step_integral[k].points,
                integral_nominal: &nominal_integral.controllers[k].points[0],
            };
            Table3Row::rate(&measured, integral.clone(), &rule)
        })
        .collect();
    Table3::new(rows)
}

impl SectionSteps for ResponseSection {
    type Plan = ResponsePlan;
    type Data = ResponseData;

    const TITLE: &'static str =
        "Disturbance rejection and command following: Table 3 and Figs. 11–14";

    fn plan(&self, options: &ReproduceOptions) -> Result<ResponsePlan, ConfigError> {
        let (base, integral) = Self::controllers()?;
        let mut all = base.clone();
        all.extend(integral.iter().cloned());
        let config = options.config;
        Ok(ResponsePlan {
            ids: base.iter().filter_map(|c| c.builtin()).collect(),
            integral_labels: integral.iter().map(label).collect(),
            tests: ResponseTests::try_new(|test| test.study(all.clone(), config, None, None, 0))?,
            nominal_integral: Study::nominal(integral.clone(), config),
            figures: plan_figures(&base, &integral, &config)?,
        })
    }

    fn parts<'p>(&self, plan: &'p ResponsePlan) -> Vec<&'p dyn Cost> {
        let mut parts: Vec<&dyn Cost> = vec![&plan.nominal_integral];
        parts.extend(plan.tests.each().map(|(_, study)| study as &dyn Cost));
        parts.push(&plan.figures);
        parts
    }

    fn run(
        &self,
        plan: &ResponsePlan,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<ResponseData, ConfigError> {
        let tests = plan
            .tests
            .map(|study| run_study_with_progress(study, on_run));
        let nominal_integral = run_study_with_progress(&plan.nominal_integral, on_run);
        let figures = figure_data(&plan.figures, on_run);
        Ok(ResponseData {
            table: table(&plan.ids, &plan.integral_labels, &tests, &nominal_integral),
            sweeps: tests
                .into_each()
                .into_iter()
                .map(|(test, result)| Sweep { test, result })
                .collect(),
            figures,
        })
    }

    fn render(&self, data: &ResponseData, dir: &Path) -> Result<SectionSummary, OutputError> {
        let markdown = data.table.to_markdown();
        output::write_atomic(&dir.join("table3.md"), markdown.as_bytes())?;
        output::write_json(&dir.join("table3.json"), &data.table.rows)?;
        let mut files = vec![
            (
                "table3.md".to_string(),
                "Table 3, ours next to the paper's, each row's measured responses".to_string(),
            ),
            ("table3.json".to_string(), "the same as data".to_string()),
        ];
        for sweep in &data.sweeps {
            let file = sweep.file_name();
            output::write_json(&dir.join(&file), &sweep.result)?;
            files.push((
                file,
                format!(
                    "the {} test, every run (docs/conventions.md §6.3)",
                    sweep.test
                ),
            ));
        }
        for figure in &data.figures {
            files.push(draw_figure(dir, figure)?);
        }
        Ok(SectionSummary {
            title: Self::TITLE.to_string(),
            files,
            summary: format!(
                "Table 3 by a written rule: {} of {} cells agree with the paper's letters.",
                data.table.agreements, data.table.compared
            ),
            display: Some(markdown),
            tables: vec![data.table.to_html()],
            charts: data.figures.iter().map(figure_chart).collect(),
            seconds: 0.0,
        })
    }
}
