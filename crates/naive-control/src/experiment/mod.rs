//! Experiments: a grid of conditions × the 20 initial conditions × controllers, run in
//! parallel and gathered in a fixed order, so one thread and many give the same bits.

mod initial;
mod results;

pub use initial::{initial_conditions, INITIAL_COUNT, INITIAL_RADIUS};
pub use results::{ControllerResult, PointResult, RunRecord, StudyResult};

use crate::control::{AnyController, Controller, LawVisitor};
use crate::plant::DoubleIntegrator;
use crate::sim::{simulate, NoObserver, Observer, RunResult, SimConfig};
use rayon::prelude::*;

/// One condition of a study: the plant (and, in later tests, sensor and actuator) for one grid
/// value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition {
    /// the swept value, `None` for the nominal study
    pub value: Option<f64>,
    /// the plant under this condition
    pub plant: DoubleIntegrator,
}

/// A study: which test, its conditions, the controllers and the run settings.
#[derive(Debug, Clone)]
pub struct Study {
    /// the test id (SPEC §3)
    pub test: String,
    /// the swept parameter's name, `None` for the nominal study
    pub parameter: Option<String>,
    /// one condition per grid value
    pub conditions: Vec<Condition>,
    /// the controllers, each built and validated
    pub controllers: Vec<AnyController>,
    /// the run settings
    pub config: SimConfig,
    /// the initial conditions
    pub initial: Vec<[f64; 2]>,
}

impl Study {
    /// The nominal study of SPEC §3 (row `nominal`): Table 1 and Figs. 1–3.
    pub fn nominal(controllers: Vec<AnyController>, config: SimConfig) -> Self {
        Study {
            test: "nominal".to_string(),
            parameter: None,
            conditions: vec![Condition {
                value: None,
                plant: DoubleIntegrator::nominal(),
            }],
            controllers,
            config,
            initial: initial_conditions().to_vec(),
        }
    }

    /// The number of runs the study makes.
    pub fn run_count(&self) -> usize {
        self.controllers.len() * self.conditions.len() * self.initial.len()
    }
}

/// Simulate one run of `controller` on `plant` with an observer.
pub fn run_observed<O: Observer>(
    plant: &DoubleIntegrator,
    controller: &AnyController,
    config: &SimConfig,
    initial: [f64; 2],
    observer: &mut O,
) -> RunResult {
    controller.visit(RunVisitor {
        plant,
        config,
        initial,
        observer,
    })
}

struct RunVisitor<'a, O> {
    plant: &'a DoubleIntegrator,
    config: &'a SimConfig,
    initial: [f64; 2],
    observer: &'a mut O,
}

impl<O: Observer> LawVisitor for RunVisitor<'_, O> {
    type Output = RunResult;
    fn visit<C: Controller>(self, law: &C) -> RunResult {
        simulate(self.plant, law, self.config, self.initial, self.observer)
    }
}

/// Simulate one run of `controller` on `plant`.
pub fn run_one(
    plant: &DoubleIntegrator,
    controller: &AnyController,
    config: &SimConfig,
    initial: [f64; 2],
) -> RunResult {
    run_observed(plant, controller, config, initial, &mut NoObserver)
}

/// Run a study in parallel; results come back in the study's order.
pub fn run_study(study: &Study) -> StudyResult {
    run_study_with_progress(study, &|| {})
}

/// Run a study in parallel, calling `on_run` after each run (for a progress bar).
pub fn run_study_with_progress(study: &Study, on_run: &(dyn Fn() + Sync)) -> StudyResult {
    let per_controller = study.conditions.len() * study.initial.len();
    let runs: Vec<RunResult> = (0..study.run_count())
        .into_par_iter()
        .map(|index| {
            let controller = &study.controllers[index / per_controller];
            let within = index % per_controller;
            let condition = &study.conditions[within / study.initial.len()];
            let initial = study.initial[within % study.initial.len()];
            let run = run_one(&condition.plant, controller, &study.config, initial);
            on_run();
            run
        })
        .collect();
    StudyResult::gather(study, &runs)
}

/// Run a study on the calling thread only (for determinism checks and profiling).
pub fn run_study_serial(study: &Study) -> StudyResult {
    let mut runs = Vec::with_capacity(study.run_count());
    for controller in &study.controllers {
        for condition in &study.conditions {
            for &initial in &study.initial {
                runs.push(run_one(
                    &condition.plant,
                    controller,
                    &study.config,
                    initial,
                ));
            }
        }
    }
    StudyResult::gather(study, &runs)
}
