//! [`StudyLaw`]: the object-safe face of a law, implemented once for every
//! [`Controller`] by a blanket impl that calls the generic driver.

use super::Recording;
use crate::base::StateVector;
use crate::base::{InitialPoint, Sensing};
use crate::control::Controller;
use crate::plant::{Plant, PlantSet, PlantVisitor};
use crate::sim::{simulate_live_lanes, BatchRuns, Environment, NoObserver, RunResult, SimConfig};

/// How many runs are simulated side by side (see [`simulate_lanes`](crate::sim::simulate_lanes)).
///
/// Ten: the laws that spend their step in `tanh` or powers are bound by those functions'
/// latency, and ten lanes (two and a half AVX2 vectors) keep enough independent work in flight
/// to hide it; and the paper's twenty initial conditions are ten mirror pairs, so an odd loop
/// simulates exactly one full batch per condition.
pub const LANES: usize = 10;

/// The smallest group of runs simulated as a (partly filled) batch of [`LANES`]; smaller
/// groups run one at a time, where the law's evaluation on idle lanes would cost more than it
/// saves, through the loop of recorded runs (recording nothing), so that lone runs add no
/// compiled loop of their own.
pub(crate) const PADDED_FROM: usize = 3;

/// What a study needs of a law, whatever its type: runs on the plant set `S`, and the facts
/// that plan them. Every [`Controller`] implements it.
pub trait StudyLaw<S>: Send + Sync {
    /// Simulate runs from `initial` on `plant` under `env`, [`LANES`] at a time, with the ad
    /// hoc integrator of gain `integrator` (Fig. 9) if one is given; run `i` uses noise stream
    /// `run_index[i]`. One result per pair of the two slices: where one is longer, its extra
    /// entries are not simulated.
    fn simulate_batch(
        &self,
        integrator: Option<f64>,
        plant: &S,
        env: &Environment,
        config: &SimConfig,
        initial: &[InitialPoint],
        run_index: &[u64],
    ) -> Vec<RunResult>;

    /// Simulate one run from `initial` on noise stream `run_index`, recording it.
    #[allow(clippy::too_many_arguments)]
    fn simulate_recorded(
        &self,
        integrator: Option<f64>,
        plant: &S,
        env: &Environment,
        config: &SimConfig,
        initial: InitialPoint,
        run_index: u64,
        recording: Recording<'_>,
    ) -> RunResult;

    /// See [`Controller::sensing`].
    fn sensing(&self) -> Sensing;

    /// See [`Controller::is_odd`].
    fn is_odd(&self) -> bool;

    /// See [`Controller::restart_period`].
    fn restart_period(&self) -> Option<f64>;

    /// See [`Controller::discrete_period`].
    fn discrete_period(&self) -> Option<f64>;

    /// See [`Controller::fastest_rate`].
    fn fastest_rate(&self) -> Option<f64>;

    /// See [`starting_rate`](crate::control::starting_rate).
    fn starting_rate(&self, outputs: &[f64]) -> Option<f64>;

    /// The number of the law's own states.
    fn state_count(&self) -> usize;
}

impl<S: PlantSet, C: Controller + 'static> StudyLaw<S> for C {
    fn simulate_batch(
        &self,
        integrator: Option<f64>,
        plant: &S,
        env: &Environment,
        config: &SimConfig,
        initial: &[InitialPoint],
        run_index: &[u64],
    ) -> Vec<RunResult> {
        plant.visit(Batch {
            law: self,
            integrator,
            env,
            config,
            initial,
            run_index,
        })
    }

    fn simulate_recorded(
        &self,
        integrator: Option<f64>,
        plant: &S,
        env: &Environment,
        config: &SimConfig,
        initial: InitialPoint,
        run_index: u64,
        recording: Recording<'_>,
    ) -> RunResult {
        plant.visit(Recorded {
            law: self,
            integrator,
            env,
            config,
            initial,
            run_index,
            recording,
        })
    }

    fn sensing(&self) -> Sensing {
        Controller::sensing(self)
    }

    fn is_odd(&self) -> bool {
        Controller::is_odd(self)
    }

    fn restart_period(&self) -> Option<f64> {
        Controller::restart_period(self)
    }

    fn discrete_period(&self) -> Option<f64> {
        Controller::discrete_period(self)
    }

    fn fastest_rate(&self) -> Option<f64> {
        Controller::fastest_rate(self)
    }

    fn starting_rate(&self, outputs: &[f64]) -> Option<f64> {
        crate::control::starting_rate(self, outputs)
    }

    fn state_count(&self) -> usize {
        C::State::DIM
    }
}

/// A batch of runs of the law `C`, handed the concrete plant.
struct Batch<'a, C> {
    law: &'a C,
    integrator: Option<f64>,
    env: &'a Environment,
    config: &'a SimConfig,
    initial: &'a [InitialPoint],
    run_index: &'a [u64],
}

impl<C: Controller> PlantVisitor for Batch<'_, C> {
    type Output = Vec<RunResult>;

    fn visit<P: Plant + 'static>(self, plant: &P) -> Vec<RunResult> {
        let mut out = Vec::with_capacity(self.initial.len());
        for (chunk, runs) in self.initial.chunks(LANES).zip(self.run_index.chunks(LANES)) {
            let live = chunk.len().min(runs.len());
            if live < PADDED_FROM {
                for (&initial, &run) in chunk.iter().zip(runs) {
                    out.push(simulate_alone(
                        plant,
                        self.law,
                        self.integrator,
                        self.config,
                        self.env,
                        initial,
                        run,
                        &mut Recording::Nothing,
                    ));
                }
                continue;
            }
            // A short last group fills the batch with copies of its last run, never simulated.
            let runs = BatchRuns::<LANES> {
                initial: std::array::from_fn(|l| chunk[l.min(live - 1)]),
                run_index: std::array::from_fn(|l| runs[l.min(live - 1)]),
                live,
            };
            let results = simulate_live_lanes(
                plant,
                self.law,
                self.integrator,
                self.config,
                self.env,
                runs,
                &mut NoObserver,
            );
            out.extend_from_slice(&results[..live]);
        }
        out
    }
}

/// One recorded run of the law `C`, handed the concrete plant.
struct Recorded<'a, 'r, C> {
    law: &'a C,
    integrator: Option<f64>,
    env: &'a Environment,
    config: &'a SimConfig,
    initial: InitialPoint,
    run_index: u64,
    recording: Recording<'r>,
}

impl<C: Controller> PlantVisitor for Recorded<'_, '_, C> {
    type Output = RunResult;

    fn visit<P: Plant + 'static>(mut self, plant: &P) -> RunResult {
        simulate_alone(
            plant,
            self.law,
            self.integrator,
            self.config,
            self.env,
            self.initial,
            self.run_index,
            &mut self.recording,
        )
    }
}

/// One run of `law` on `plant` through the loop of recorded runs.
#[allow(clippy::too_many_arguments)]
fn simulate_alone<P: Plant, C: Controller>(
    plant: &P,
    law: &C,
    integrator: Option<f64>,
    config: &SimConfig,
    env: &Environment,
    initial: InitialPoint,
    run_index: u64,
    recording: &mut Recording<'_>,
) -> RunResult {
    let runs = BatchRuns::<1> {
        initial: [initial],
        run_index: [run_index],
        live: 1,
    };
    let [result] = simulate_live_lanes(plant, law, integrator, config, env, runs, recording);
    result
}
