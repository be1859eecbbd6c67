//! Table 1 and Figs. 1–3 as a section of `reproduce`: the nominal study of the paper's thirteen
//! controllers, the same at half the step (convergence), and their phase portraits.

use super::measured::Measured;
use super::output;
use super::phase::{draw_phase_figure, record_portraits, PhaseAxes, PhasePortrait};
use super::section::{Cost, SectionSteps, SingleRuns};
use super::table1::Table1;
use super::{ReproduceOptions, SectionSummary};
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, OutputError};
use crate::experiment::{initial_conditions, Study, StudyResult};
use crate::sim::SimConfig;
use serde::Serialize;
use std::path::Path;

/// The grouping of the nominal phase portraits into the report's three figures.
pub const PHASE_FIGURES: [(&str, &[ControllerId]); 3] = [
    (
        "fig1-phase-portraits.svg",
        &[
            ControllerId::Pd,
            ControllerId::LqgFullState,
            ControllerId::LqgOutput,
            ControllerId::MinimumTime,
        ],
    ),
    (
        "fig2-phase-portraits.svg",
        &[
            ControllerId::MinimumEnergyOpenLoop,
            ControllerId::MinimumEnergyClosedLoop,
            ControllerId::Saturation,
            ControllerId::TrapDoor,
        ],
    ),
    (
        "fig3-phase-portraits.svg",
        &[
            ControllerId::DiscontinuousSlidingMode,
            ControllerId::ContinuousSlidingMode,
            ControllerId::Homogeneous,
            ControllerId::DirectAdaptive,
            ControllerId::Universal,
        ],
    ),
];

/// The paper's thirteen controllers, with their nominal tuning.
pub(super) fn table1_controllers() -> Result<Vec<AnyController>, ConfigError> {
    ControllerId::table1()
        .iter()
        .map(|id| id.build_nominal())
        .collect()
}

/// Table 1 and Figs. 1–3: the nominal study.
pub struct NominalSection;

/// The nominal section's simulations.
#[derive(Debug, Clone)]
pub struct NominalPlan {
    /// the nominal study of the paper's controllers
    study: Study,
    /// the same at half the step
    half_step: Study,
    /// the portraits' runs: each controller from every initial condition
    portraits: SingleRuns,
}

/// What the nominal section's runs measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NominalData {
    /// Table 1
    pub table: Table1,
    /// the nominal study, every run
    pub nominal: StudyResult,
    /// each controller's phase portrait
    pub portraits: Vec<PhasePortrait>,
}

impl SectionSteps for NominalSection {
    type Plan = NominalPlan;
    type Data = NominalData;

    const TITLE: &'static str = "Nominal performance: Table 1 and Figs. 1–3";

    fn plan(&self, options: &ReproduceOptions) -> Result<NominalPlan, ConfigError> {
        let controllers = table1_controllers()?;
        let half_config = SimConfig {
            dt: options.config.dt / 2.0,
            ..options.config
        };
        Ok(NominalPlan {
            study: Study::nominal(controllers.clone(), options.config),
            half_step: Study::nominal(controllers.clone(), half_config),
            portraits: SingleRuns {
                controllers,
                times: initial_conditions().len(),
                config: options.config,
            },
        })
    }

    fn parts<'p>(&self, plan: &'p NominalPlan) -> Vec<&'p dyn Cost> {
        vec![&plan.study, &plan.half_step, &plan.portraits]
    }

    fn run(
        &self,
        plan: &NominalPlan,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<NominalData, ConfigError> {
        let nominal = Measured::run(&plan.study, on_run);
        let half = Measured::run(&plan.half_step, on_run);
        let runs = &plan.portraits;
        let portraits = record_portraits(&runs.controllers, &runs.config);
        for _ in 0..runs.run_count() {
            on_run();
        }
        Ok(NominalData {
            table: Table1::build(&nominal, Some(&half)),
            nominal: nominal.result,
            portraits,
        })
    }

    fn render(&self, data: &NominalData, dir: &Path) -> Result<SectionSummary, OutputError> {
        let table = &data.table;
        let markdown = table.to_markdown();
        output::write_atomic(&dir.join("table1.md"), markdown.as_bytes())?;
        output::write_json(&dir.join("table1.json"), table)?;
        output::write_json(&dir.join("nominal.json"), &data.nominal)?;
        let mut files = vec![
            (
                "table1.md".to_string(),
                "Table 1, ours next to the paper's, differences explained".to_string(),
            ),
            ("table1.json".to_string(), "the same as data".to_string()),
            (
                "nominal.json".to_string(),
                "the nominal study, every run (docs/conventions.md §6.3)".to_string(),
            ),
        ];
        for (k, (file, ids)) in PHASE_FIGURES.iter().enumerate() {
            let chosen: Vec<&PhasePortrait> = ids
                .iter()
                .filter_map(|id| data.portraits.iter().find(|p| p.id == id.as_str()))
                .collect();
            draw_phase_figure(
                &dir.join(file),
                &format!(
                    "Fig. {} — nominal phase portraits (20 initial conditions on |q| = 5)",
                    k + 1
                ),
                &chosen,
                &PhaseAxes::body(),
            )?;
            let names: Vec<&str> = ids.iter().map(|i| i.as_str()).collect();
            files.push((
                file.to_string(),
                format!("phase portraits of {}", names.join(", ")),
            ));
        }
        let converged = table
            .rows
            .iter()
            .filter(|r| r.converged == Some(true))
            .count();
        let summary = format!(
            "{} of {} Table 1 values (NAST and maximum energy) agree with the paper within {:.0} %; {} of {} NASTs are converged (dt vs dt/2). See `table1.md` for each difference and its cause.",
            table.agreements,
            table.compared,
            100.0 * table.tolerance,
            converged,
            table.rows.len()
        );
        Ok(SectionSummary {
            title: Self::TITLE.to_string(),
            files,
            summary,
            display: Some(markdown),
            tables: table.tables(),
            charts: Vec::new(),
            seconds: 0.0,
        })
    }
}
