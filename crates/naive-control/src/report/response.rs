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
use super::table3::{
    integral_variant, integral_version, label, IntegralRuns, Measurements, Table3, Table3Row,
};
use super::{ReproduceOptions, SectionSummary};
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, OutputError};
use crate::experiment::suite::TestId;
use crate::experiment::{Runner, Study, StudyResult};
use crate::rating::ResponseRule;
use serde::Serialize;
use std::path::Path;

/// The body at rest at the origin: where Integrator Added's second verdict starts the
/// disturbance steps.
const AT_REST: [f64; 2] = [0.0, 0.0];

/// The file of the disturbance steps from rest.
const STEP_FROM_REST_FILE: &str = "sweep-disturbance-step-from-rest.json";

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
    /// the documented variants of integral versions: the suite index of the law each belongs
    /// to, and its name
    variants: Vec<(usize, String)>,
    /// each test for the suite's controllers, then their integral versions, then the variants
    tests: ResponseTests<Study>,
    /// the integral versions, then the variants, on the nominal plant
    nominal_integral: Study,
    /// the disturbance steps from rest at the origin, controllers as in `tests`
    step_from_rest: Study,
    figures: FigureRuns,
}

/// What the section's runs measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseData {
    /// Table 3
    pub table: Table3,
    /// each test's results
    pub sweeps: Vec<Sweep>,
    /// the disturbance steps from rest at the origin
    pub step_from_rest: StudyResult,
    /// the response figures
    pub figures: Vec<ResponseFigure>,
}

/// Table 3 and Figs. 11–14 as a section of `reproduce`.
pub struct ResponseSection;

/// The suite's controllers, their integral versions, and the documented variants with the
/// suite index of the law each belongs to.
type SectionControllers = (
    Vec<AnyController>,
    Vec<AnyController>,
    Vec<(usize, AnyController)>,
);

impl ResponseSection {
    /// The suite's controllers, their integral versions and the variants.
    fn controllers() -> Result<SectionControllers, ConfigError> {
        let suite = ControllerId::suite();
        let base = suite
            .iter()
            .map(|id| id.build_nominal())
            .collect::<Result<_, _>>()?;
        let integral = suite
            .iter()
            .map(|&id| integral_version(id))
            .collect::<Result<_, _>>()?;
        let variants = suite
            .iter()
            .enumerate()
            .filter_map(|(k, &id)| integral_variant(id).map(|v| (k, v)))
            .map(|(k, v)| Ok((k, v.build_nominal()?)))
            .collect::<Result<_, ConfigError>>()?;
        Ok((base, integral, variants))
    }
}

/// Table 3 from the tests' results: for the `n` suite controllers `ids`, the first `n`
/// controllers of each study, their integral versions the next `n`, then the variants (of
/// the nominal study: the integral versions, then the variants).
fn table(
    plan: &ResponsePlan,
    tests: &ResponseTests<StudyResult>,
    nominal_integral: &StudyResult,
    step_from_rest: &StudyResult,
) -> Table3 {
    let n = plan.ids.len();
    let step = &tests.disturbance_step.controllers;
    let rest = &step_from_rest.controllers;
    let nominal = &nominal_integral.controllers;
    let integral_runs = |k: usize| IntegralRuns {
        reject_step: &step[n + k].points,
        nominal: &nominal[k].points[0],
        reject_step_from_rest: &rest[n + k].points,
    };
    let rule = ResponseRule::default();
    let rows = plan
        .ids
        .iter()
        .zip(&plan.integral_labels)
        .enumerate()
        .map(|(k, (&id, integral))| {
            let variant = plan.variants.iter().position(|(law, _)| *law == k);
            let measured = Measurements {
                id,
                reject_step: &step[k].points,
                reject_sine: &tests.disturbance_sine.controllers[k].points,
                follow_step: &tests.command_step.controllers[k].points[0],
                reject_step_from_rest: &rest[k].points,
                integral: integral_runs(k),
                variant: variant.map(|j| integral_runs(n + j)),
            };
            let variant_label = variant.map(|j| plan.variants[j].1.clone());
            Table3Row::rate(&measured, integral.clone(), variant_label, &rule)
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
        let (base, integral, variants) = Self::controllers()?;
        let mut integral_and_variants = integral.clone();
        integral_and_variants.extend(variants.iter().map(|(_, c)| c.clone()));
        let mut all = base.clone();
        all.extend(integral_and_variants.iter().cloned());
        let config = options.config;
        let mut step_from_rest = TestId::DisturbanceStep
            .study(all.clone())
            .config(config)
            .build()?;
        step_from_rest.initial = vec![AT_REST.into()];
        Ok(ResponsePlan {
            ids: base.iter().filter_map(|c| c.builtin()).collect(),
            integral_labels: integral.iter().map(label).collect(),
            variants: variants.iter().map(|(k, c)| (*k, label(c))).collect(),
            tests: ResponseTests::try_new(|test| test.study(all.clone()).config(config).build())?,
            nominal_integral: Study::nominal(integral_and_variants, config),
            step_from_rest,
            figures: plan_figures(&base, &integral, &config)?,
        })
    }

    fn parts<'p>(&self, plan: &'p ResponsePlan) -> Vec<&'p dyn Cost> {
        let mut parts: Vec<&dyn Cost> = vec![&plan.nominal_integral, &plan.step_from_rest];
        parts.extend(plan.tests.each().map(|(_, study)| study as &dyn Cost));
        parts.push(&plan.figures);
        parts
    }

    fn run(
        &self,
        plan: &ResponsePlan,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<ResponseData, ConfigError> {
        let run = |study: &Study| Runner::new(study).on_run(on_run).run();
        let tests = plan.tests.map(|study| run(study));
        let nominal_integral = run(&plan.nominal_integral);
        let step_from_rest = run(&plan.step_from_rest);
        let figures = figure_data(&plan.figures, on_run);
        Ok(ResponseData {
            table: table(plan, &tests, &nominal_integral, &step_from_rest),
            step_from_rest,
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
        output::write_json(&dir.join(STEP_FROM_REST_FILE), &data.step_from_rest)?;
        files.push((
            STEP_FROM_REST_FILE.to_string(),
            "the disturbance-step test from rest at the origin, every run".to_string(),
        ));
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
            tables: vec![data.table.table()],
            charts: data.figures.iter().map(figure_chart).collect(),
            seconds: 0.0,
        })
    }
}
