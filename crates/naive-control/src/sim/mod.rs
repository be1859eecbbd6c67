//! The driver: the closed loop's right-hand side, fixed-step RK4, restart instants, divergence
//! and the per-run metrics. It owns no physics: plant, sensor, controller and actuator are
//! passed in, and the loop is generic over plant and controller so every combination is
//! compiled to its own allocation-free step loop.
//!
//! **Integration** (conventions §1.2). Classical RK4 on the joint state `(plant, controller,
//! energy, integral)` with a fixed step `dt` on the grid `t_n = n·dt`; the plant's state and
//! the controller's own states advance together, and the energy `∫ sat(u)² dt` and the ad hoc
//! integrator's state `∫ y1 dt` (Fig. 9) are quadrature states of the same order. A restart
//! instant of a time-varying law that falls inside a step splits that step in two, so the
//! integrator lands exactly on it; the grid itself is unchanged. The last step is shortened to
//! land on the horizon.
//!
//! **Files.** `config` holds the settings ([`SimConfig`]), `observer` what a run hands out
//! while it integrates ([`Observer`], [`Sample`]). The driver itself is `closed_loop` (the
//! right-hand side: measurement, actuator chain, plant and law derivative), `joint` (the state
//! RK4 integrates), `lane` (one run's set-up, state and result), `stopping` (divergence and
//! the rules that end a decided run early), `clock` (the time grid and the restart instants)
//! and `stepper` (the RK4 stages). This file chooses the compiled loop for an environment and
//! puts those pieces together.
//!
//! What the step loop calls is `#[inline(always)]`, so each compiled loop is one function in
//! which the loop's settings (the law's sensing, the actuator's memory, the stopping
//! thresholds, the clock) are local values rather than reads through a reference at every
//! stage. A lane's set-up and its result, once per run, are ordinary calls.

mod clock;
mod closed_loop;
mod config;
mod environment;
mod joint;
mod lane;
mod law_update;
mod observer;
mod outcome;
mod sampling;
mod signal;
mod stepper;
mod stopping;
mod trajectory;

pub use crate::base::StateVector;
pub use config::{SimConfig, MAX_STEPS};
pub use environment::Environment;
pub use observer::{NoObserver, Observer, Sample};
pub use outcome::{Outcome, RunResult};
pub use sampling::{Jitter, Sampling, JITTER_BOUND};
pub use signal::Signal;
pub use trajectory::{Row, Trajectory, TrajectoryRecorder};

use crate::base::InitialPoint;
use crate::control::Controller;
use crate::plant::Plant;
use closed_loop::ClosedLoop;
use lane::Lane;

/// The share of the horizon at its end over which the steady-state error is measured.
pub const STEADY_STATE_SHARE: f64 = 0.2;

/// Simulate one run of `law` on `plant` from the initial point `initial` (`[q10, q20]` on the
/// paper's plants) under nominal conditions.
pub fn simulate<P: Plant, C: Controller, O: Observer>(
    plant: &P,
    law: &C,
    config: &SimConfig,
    initial: impl Into<InitialPoint>,
    observer: &mut O,
) -> RunResult {
    simulate_in(
        plant,
        law,
        config,
        &Environment::NOMINAL,
        initial,
        0,
        observer,
    )
}

/// Simulate one run under `env`; `run_index` selects the run's noise stream.
pub fn simulate_in<P: Plant, C: Controller, O: Observer>(
    plant: &P,
    law: &C,
    config: &SimConfig,
    env: &Environment,
    initial: impl Into<InitialPoint>,
    run_index: u64,
    observer: &mut O,
) -> RunResult {
    let initial = initial.into();
    let [result] = simulate_lanes(plant, law, config, env, [initial], [run_index], observer);
    result
}

/// Simulate `L` runs that differ only in their initial condition (and noise stream) side by
/// side, one RK4 stage of every run after another.
///
/// Each run is computed with exactly the operations it would get alone — the runs share the
/// time grid and the restart instants (which depend only on the law), never values — so the
/// results are bit-for-bit those of [`simulate_in`]. Interleaving independent runs lets the
/// processor overlap their dependency chains, which a single RK4 step, a chain of four
/// dependent stages, leaves mostly idle.
pub fn simulate_lanes<P: Plant, C: Controller, O: Observer, const L: usize>(
    plant: &P,
    law: &C,
    config: &SimConfig,
    env: &Environment,
    initial: [InitialPoint; L],
    run_index: [u64; L],
    observer: &mut O,
) -> [RunResult; L] {
    let runs = BatchRuns {
        initial,
        run_index,
        live: L,
    };
    simulate_live_lanes(plant, law, None, config, env, runs, observer)
}

/// The runs of a batch: each lane's initial condition and noise stream, and how many of the
/// lanes, the first ones, are simulated.
pub(crate) struct BatchRuns<const L: usize> {
    pub initial: [InitialPoint; L],
    pub run_index: [u64; L],
    pub live: usize,
}

/// [`simulate_lanes`] with only the first `runs.live` lanes simulated, and the ad hoc
/// integrator of gain `integrator` (Fig. 9) if one is given. The lanes beyond `runs.live`
/// (whatever their initial conditions, typically copies of a live lane's) are stopped before
/// the first step and their results mean nothing. A batch of fewer than `L` runs so costs the
/// law's evaluation on all `L` lanes but the step's bookkeeping only on the live ones, through
/// the same compiled loop as a full batch.
pub(crate) fn simulate_live_lanes<P: Plant, C: Controller, O: Observer, const L: usize>(
    plant: &P,
    law: &C,
    integrator: Option<f64>,
    config: &SimConfig,
    env: &Environment,
    runs: BatchRuns<L>,
    observer: &mut O,
) -> [RunResult; L] {
    // Runs with an active observer (recorded runs, and a study's lone runs through
    // `engine::Recording`) take the general path, so that the ideal loops are compiled only
    // for batches; their results are the same (tested). The test is an `if` on the constant
    // alone, which the compiler resolves before it instantiates the loops in the other branch.
    if O::ACTIVE {
        return simulate_lanes_in::<P, C, O, L, false, false>(
            plant, law, integrator, config, env, runs, observer,
        );
    }
    // The library's own unit tests compile only the general loop: it gives the ideal loops'
    // results bit for bit (the integration tests, built against the library as released,
    // check it), and the unit tests' build, which compiles every plant and law pair's loops a
    // second time, so compiles half as many.
    // A sampled controller, continuous or discrete-time, takes the ideal loop when nothing
    // else is off the nominal.
    #[cfg(not(test))]
    if env.is_ideal_but_sampled() {
        return if env.has_no_signals() {
            simulate_lanes_in::<P, C, O, L, true, false>(
                plant, law, integrator, config, env, runs, observer,
            )
        } else {
            simulate_lanes_in::<P, C, O, L, true, true>(
                plant, law, integrator, config, env, runs, observer,
            )
        };
    }
    simulate_lanes_in::<P, C, O, L, false, false>(
        plant, law, integrator, config, env, runs, observer,
    )
}

/// [`simulate_lanes`], compiled for an ideal environment (undriven or driven) or a non-ideal one:
/// set up the lanes, integrate them, and collect their results.
fn simulate_lanes_in<
    P: Plant,
    C: Controller,
    O: Observer,
    const L: usize,
    const IDEAL: bool,
    const DRIVEN: bool,
>(
    plant: &P,
    law: &C,
    integrator: Option<f64>,
    config: &SimConfig,
    env: &Environment,
    runs: BatchRuns<L>,
    observer: &mut O,
) -> [RunResult; L] {
    let closed_loop = ClosedLoop::<P, C, IDEAL, DRIVEN>::new(plant, law, integrator, env);
    let mut lanes: [Lane<P::State, C::State, P::Output>; L] = std::array::from_fn(|l| {
        let mut lane = Lane::new(&closed_loop, config, runs.initial[l], runs.run_index[l]);
        if l >= runs.live {
            lane.stop(0.0);
        }
        lane
    });
    let end = stepper::integrate(&closed_loop, config, &mut lanes, observer);
    std::array::from_fn(|l| lanes[l].finish(&closed_loop, config, end, l, observer))
}
