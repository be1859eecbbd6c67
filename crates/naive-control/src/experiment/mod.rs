//! Experiments: a grid of conditions × the 20 initial conditions × controllers, run in
//! parallel and gathered in a fixed order, so one thread and many give the same bits.

mod header;
mod initial;
mod kind;
pub mod mirror;
mod results;
mod runner;
mod screen;
pub mod suite;
mod work;

pub use crate::scenario::Condition;
pub use header::{ConfigEcho, Provenance};
pub use initial::{
    check_initial_conditions, circle, initial_conditions, initial_conditions_of,
    initial_state_problem, INITIAL_COUNT, INITIAL_RADIUS,
};
pub use kind::StudyKind;
pub use results::{ControllerResult, PointResult, RunOutcome, RunRecord, StudyResult};
pub use runner::{ConditionRunner, Interrupted, NoStop, Runner};
pub use screen::{screen, Screening, Suspect};
pub use work::{
    approximately, check_plant_resolved, check_plant_runs, check_reads, check_reference, check_run,
    check_sampling, delay_lines_in_flight, delayed_width, gib, recorded_rows, recorded_run,
    result_bytes_per_run, run_steps, sample_bytes, single_run, Work, WorkLimits, DEFAULT_MAX_BYTES,
    DEFAULT_MAX_STEPS,
};

pub use crate::engine::LANES;

use crate::base::InitialPoint;
use crate::engine::AnyController;
use crate::plant::{PlantModel, PlantSet};
use crate::sim::SimConfig;
use runner::{plan_runs, simulate_batch, streams_of};

/// A study: which test, its conditions, the controllers and the run settings, on the plant
/// set `S` (by default the paper's plants).
#[derive(Debug, Clone)]
pub struct Study<S: PlantSet = PlantModel> {
    /// the experiment: nominal or a test (conventions §3.1)
    pub test: StudyKind,
    /// the swept parameter's name, `None` for the nominal study
    pub parameter: Option<String>,
    /// one condition per grid value
    pub conditions: Vec<Condition<S>>,
    /// the controllers, each built and validated
    pub controllers: Vec<AnyController<S>>,
    /// the run settings
    pub config: SimConfig,
    /// the initial conditions
    pub initial: Vec<InitialPoint>,
    /// Of each pair of initial conditions that are negations of each other in an odd loop,
    /// simulate one run and mirror the other (see [`mirror`]; bit for bit the simulated run,
    /// tested). `false` simulates both, to verify the shortcut or to time equal work
    /// (default: `true`).
    pub mirror_pairs: bool,
}

impl Study {
    /// The nominal study (conventions §3.1, row `nominal`): Table 1 and Figs. 1–3.
    pub fn nominal(controllers: Vec<AnyController>, config: SimConfig) -> Self {
        Study::nominal_on(PlantModel::default(), controllers, config)
    }
}

impl<S: PlantSet> Study<S> {
    /// The nominal study on `plant`: the ideal sensor and actuator, the 20 initial conditions
    /// (in the plane of the plant's first two states, the others zero:
    /// [`initial_conditions_of`]).
    pub fn nominal_on(plant: S, controllers: Vec<AnyController<S>>, config: SimConfig) -> Self {
        let initial = initial_conditions_of(plant.initial_dimension());
        Study {
            test: StudyKind::Nominal,
            parameter: None,
            conditions: vec![Condition::on(plant)],
            controllers,
            config,
            initial,
            mirror_pairs: true,
        }
    }

    /// The number of runs the study makes.
    pub fn run_count(&self) -> usize {
        self.controllers.len() * self.conditions.len() * self.initial.len()
    }
}
