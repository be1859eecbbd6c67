//! Experiments: a grid of conditions × the 20 initial conditions × controllers, run in
//! parallel and gathered in a fixed order, so one thread and many give the same bits.

mod initial;
mod results;

pub use initial::{initial_conditions, INITIAL_COUNT, INITIAL_RADIUS};
pub use results::{ControllerResult, PointResult, RunRecord, StudyResult};

use crate::control::{AnyController, Controller, LawVisitor};
use crate::plant::DoubleIntegrator;
use crate::sim::{simulate, simulate_lanes, NoObserver, Observer, RunResult, SimConfig};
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

/// How many runs are simulated side by side (see [`simulate_lanes`]).
pub const LANES: usize = 4;

/// Simulate a batch of initial conditions of one controller on one plant, [`LANES`] at a time.
pub fn run_batch(
    plant: &DoubleIntegrator,
    controller: &AnyController,
    config: &SimConfig,
    initial: &[[f64; 2]],
) -> Vec<RunResult> {
    controller.visit(BatchVisitor {
        plant,
        config,
        initial,
    })
}

struct BatchVisitor<'a> {
    plant: &'a DoubleIntegrator,
    config: &'a SimConfig,
    initial: &'a [[f64; 2]],
}

impl LawVisitor for BatchVisitor<'_> {
    type Output = Vec<RunResult>;
    fn visit<C: Controller>(self, law: &C) -> Vec<RunResult> {
        let env = crate::sim::Environment::NOMINAL;
        let mut out = Vec::with_capacity(self.initial.len());
        let mut chunks = self.initial.chunks_exact(LANES);
        for chunk in chunks.by_ref() {
            let initial: [[f64; 2]; LANES] = std::array::from_fn(|l| chunk[l]);
            out.extend(simulate_lanes(
                self.plant,
                law,
                self.config,
                &env,
                initial,
                [0; LANES],
                &mut NoObserver,
            ));
        }
        for &initial in chunks.remainder() {
            out.push(simulate(
                self.plant,
                law,
                self.config,
                initial,
                &mut NoObserver,
            ));
        }
        out
    }
}

/// Run a study in parallel, calling `on_run` after each run (for a progress bar).
pub fn run_study_with_progress(study: &Study, on_run: &(dyn Fn() + Sync)) -> StudyResult {
    let per_point = study.initial.len();
    let chunk = LANES * per_point.div_ceil(LANES).div_ceil(LANES).max(1);
    let batches: Vec<(usize, usize, usize)> = (0..study.controllers.len())
        .flat_map(|c| (0..study.conditions.len()).map(move |p| (c, p)))
        .flat_map(|(c, p)| {
            (0..per_point)
                .step_by(chunk)
                .map(move |start| (c, p, start))
        })
        .collect();
    let runs: Vec<RunResult> = batches
        .into_par_iter()
        .flat_map_iter(|(c, p, start)| {
            let end = (start + chunk).min(per_point);
            let runs = run_batch(
                &study.conditions[p].plant,
                &study.controllers[c],
                &study.config,
                &study.initial[start..end],
            );
            for _ in start..end {
                on_run();
            }
            runs
        })
        .collect();
    StudyResult::gather(study, &runs)
}

/// Run a study on the calling thread only (for determinism checks and profiling).
pub fn run_study_serial(study: &Study) -> StudyResult {
    let mut runs = Vec::with_capacity(study.run_count());
    for controller in &study.controllers {
        for condition in &study.conditions {
            runs.extend(run_batch(
                &condition.plant,
                controller,
                &study.config,
                &study.initial,
            ));
        }
    }
    StudyResult::gather(study, &runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;

    /// Side-by-side runs must be bit-for-bit the runs made alone, for every law.
    #[test]
    fn batched_runs_equal_single_runs() {
        let config = SimConfig::new(2e-3, 60.0).unwrap();
        let initial: Vec<[f64; 2]> = initial_conditions().iter().copied().take(7).collect();
        for &id in ControllerId::ALL {
            let law = id.build_nominal().unwrap();
            let batch = run_batch(&DoubleIntegrator::nominal(), &law, &config, &initial);
            for (run, &ic) in batch.iter().zip(&initial) {
                let alone = run_one(&DoubleIntegrator::nominal(), &law, &config, ic);
                assert_eq!(*run, alone, "{id} from {ic:?}");
            }
        }
    }
}
