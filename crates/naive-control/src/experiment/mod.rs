//! Experiments: a grid of conditions × the 20 initial conditions × controllers, run in
//! parallel and gathered in a fixed order, so one thread and many give the same bits.

mod header;
mod initial;
mod kind;
pub mod mirror;
mod results;
mod screen;
pub mod suite;
mod work;

pub use header::{Provenance, RunSettings};
pub use initial::{
    check_initial_conditions, circle, initial_conditions, initial_state_problem, INITIAL_COUNT,
    INITIAL_RADIUS,
};
pub use kind::StudyKind;
pub use results::{ControllerResult, PointResult, RunOutcome, RunRecord, StudyResult};
pub use screen::{screen, Screening, Suspect};
pub use work::{
    approximately, check_run, delay_lines_in_flight, gib, recorded_rows, recorded_run,
    result_bytes_per_run, run_steps, sample_bytes, single_run, Work, WorkLimits, DEFAULT_MAX_BYTES,
    DEFAULT_MAX_STEPS,
};

use crate::engine::{AnyController, Recording};
use crate::metrics::{step_info, StepInfo};
use crate::plant::{DoubleIntegrator, PlantModel, PlantSet};
use crate::sim::{Environment, Outcome, RunResult, Signal, SimConfig, TrajectoryRecorder};
use rayon::prelude::*;
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};

/// One condition of a study: the plant, sensor and actuator for one grid value. The plant is
/// one of the plant set `S` (by default the paper's plants).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition<S = PlantModel> {
    /// the swept value, `None` for the nominal study
    pub value: Option<f64>,
    /// a second, fixed parameter that groups points into families (the appendage's `m0`)
    pub family: Option<(&'static str, f64)>,
    /// the plant under this condition
    pub plant: S,
    /// the sensor and actuator under this condition
    pub env: Environment,
}

impl Condition {
    /// The nominal plant and environment.
    pub fn nominal() -> Self {
        Condition::on(PlantModel::default())
    }
}

impl<S> Condition<S> {
    /// `plant` in the nominal environment (ideal sensor and actuator, no signals).
    pub fn on(plant: S) -> Self {
        Condition {
            value: None,
            family: None,
            plant,
            env: Environment::NOMINAL,
        }
    }
}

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
    pub initial: Vec<[f64; 2]>,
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
    /// The nominal study on `plant`: the ideal sensor and actuator, the 20 initial conditions.
    pub fn nominal_on(plant: S, controllers: Vec<AnyController<S>>, config: SimConfig) -> Self {
        Study {
            test: StudyKind::Nominal,
            parameter: None,
            conditions: vec![Condition::on(plant)],
            controllers,
            config,
            initial: initial_conditions().to_vec(),
            mirror_pairs: true,
        }
    }

    /// The number of runs the study makes.
    pub fn run_count(&self) -> usize {
        self.controllers.len() * self.conditions.len() * self.initial.len()
    }
}

/// Simulate one run of `controller` on the rigid `plant`, recording it.
pub fn run_observed(
    plant: &DoubleIntegrator,
    controller: &AnyController,
    config: &SimConfig,
    initial: [f64; 2],
    recorder: &mut TrajectoryRecorder,
) -> RunResult {
    let condition = Condition::on(PlantModel::Rigid(*plant));
    run_condition_observed(&condition, controller, config, initial, 0, recorder)
}

/// Simulate one run of `controller` under `condition`, recording it; `run_index` selects the
/// run's noise stream.
pub fn run_condition_observed<S: PlantSet>(
    condition: &Condition<S>,
    controller: &AnyController<S>,
    config: &SimConfig,
    initial: [f64; 2],
    run_index: u64,
    recorder: &mut TrajectoryRecorder,
) -> RunResult {
    let recording = Recording::Trajectory(recorder);
    run_recorded(condition, controller, config, initial, run_index, recording)
}

/// Simulate one run of `controller` under `condition` into `recording`; `run_index` selects
/// the run's noise stream.
pub fn run_recorded<S: PlantSet>(
    condition: &Condition<S>,
    controller: &AnyController<S>,
    config: &SimConfig,
    initial: [f64; 2],
    run_index: u64,
    recording: Recording<'_>,
) -> RunResult {
    controller.law().simulate_recorded(
        controller.integrator(),
        &condition.plant,
        &condition.env,
        config,
        initial,
        run_index,
        recording,
    )
}

/// Simulate one run of `controller` under `condition` from `initial` on noise stream
/// `run_index`, alone (never mirrored).
pub fn run_condition_one<S: PlantSet>(
    condition: &Condition<S>,
    controller: &AnyController<S>,
    config: &SimConfig,
    initial: [f64; 2],
    run_index: u64,
) -> RunResult {
    simulate_batch(condition, controller, config, &[initial], &[run_index]).remove(0)
}

/// Simulate one run of `controller` on the rigid `plant`.
pub fn run_one(
    plant: &DoubleIntegrator,
    controller: &AnyController,
    config: &SimConfig,
    initial: [f64; 2],
) -> RunResult {
    let condition = Condition::on(PlantModel::Rigid(*plant));
    run_condition_one(&condition, controller, config, initial, 0)
}

/// Run a study in parallel; results come back in the study's order.
pub fn run_study<S: PlantSet>(study: &Study<S>) -> StudyResult {
    run_study_with_progress(study, &|| {})
}

pub use crate::engine::LANES;

/// Simulate a batch of initial conditions of one controller on the nominal-environment plant
/// `plant`, [`LANES`] at a time.
pub fn run_batch(
    plant: &DoubleIntegrator,
    controller: &AnyController,
    config: &SimConfig,
    initial: &[[f64; 2]],
) -> Vec<RunResult> {
    let condition = Condition::on(PlantModel::Rigid(*plant));
    run_condition_batch(&condition, controller, config, initial, 0)
}

/// Simulate a batch of initial conditions of one controller under `condition`, [`LANES`] at a
/// time; run `i` of the batch uses noise stream `first_run + i`. Of a mirror pair of initial
/// conditions in an odd loop only the first is simulated (see [`mirror`]).
pub fn run_condition_batch<S: PlantSet>(
    condition: &Condition<S>,
    controller: &AnyController<S>,
    config: &SimConfig,
    initial: &[[f64; 2]],
    first_run: u64,
) -> Vec<RunResult> {
    let (plan, simulated) = plan_runs(condition, controller, initial, true);
    let starts: Vec<[f64; 2]> = simulated.iter().map(|&i| initial[i]).collect();
    let streams = streams_of(&simulated, first_run);
    let runs = simulate_batch(condition, controller, config, &starts, &streams);
    expand_mirrors(&plan, &simulated, &runs, initial)
}

/// The mirror plan of `initial` for `controller` under `condition` (see [`mirror`]) and the
/// indices of the runs to simulate.
fn plan_runs<S: PlantSet>(
    condition: &Condition<S>,
    controller: &AnyController<S>,
    initial: &[[f64; 2]],
    mirror_pairs: bool,
) -> (Vec<Option<usize>>, Vec<usize>) {
    let odd = mirror_pairs && mirror::is_odd_loop(controller, &condition.plant, &condition.env);
    let plan = mirror::mirror_plan(initial, odd);
    let simulated = (0..initial.len()).filter(|&i| plan[i].is_none()).collect();
    (plan, simulated)
}

/// [`run_condition_batch`] with its lane groups spread over the thread pool.
pub fn run_condition_parallel<S: PlantSet>(
    condition: &Condition<S>,
    controller: &AnyController<S>,
    config: &SimConfig,
    initial: &[[f64; 2]],
    first_run: u64,
) -> Vec<RunResult> {
    let (plan, simulated) = plan_runs(condition, controller, initial, true);
    let runs: Vec<RunResult> = simulated
        .par_chunks(LANES)
        .flat_map_iter(|chunk| {
            let starts: Vec<[f64; 2]> = chunk.iter().map(|&i| initial[i]).collect();
            let streams = streams_of(chunk, first_run);
            simulate_batch(condition, controller, config, &starts, &streams)
        })
        .collect();
    expand_mirrors(&plan, &simulated, &runs, initial)
}

/// The runs of all `initial` conditions from those of the `simulated` ones (`runs`, in the same
/// order) and the mirror `plan`.
fn expand_mirrors(
    plan: &[Option<usize>],
    simulated: &[usize],
    runs: &[RunResult],
    initial: &[[f64; 2]],
) -> Vec<RunResult> {
    let mut position = vec![0; plan.len()];
    for (k, &i) in simulated.iter().enumerate() {
        position[i] = k;
    }
    plan.iter()
        .enumerate()
        .map(|(i, mirror_of)| match *mirror_of {
            None => runs[position[i]],
            Some(j) => mirror::mirrored(&runs[position[j]], initial[i]),
        })
        .collect()
}

/// [`expand_mirrors`] for runs that carry step figures: a step reference is never an odd
/// loop, so mirrored runs have none.
fn with_mirrors(
    plan: &[Option<usize>],
    simulated: &[usize],
    runs: Vec<(RunResult, Option<StepInfo>)>,
    initial: &[[f64; 2]],
) -> Vec<(RunResult, Option<StepInfo>)> {
    let (runs, infos): (Vec<RunResult>, Vec<Option<StepInfo>>) = runs.into_iter().unzip();
    let mut infos = infos.into_iter();
    expand_mirrors(plan, simulated, &runs, initial)
        .into_iter()
        .zip(plan)
        .map(|(run, mirror_of)| {
            let info = if mirror_of.is_none() {
                infos.next().flatten()
            } else {
                None
            };
            (run, info)
        })
        .collect()
}

/// [`run_condition_batch`] without looking for mirror pairs.
fn simulate_batch<S: PlantSet>(
    condition: &Condition<S>,
    controller: &AnyController<S>,
    config: &SimConfig,
    initial: &[[f64; 2]],
    run_index: &[u64],
) -> Vec<RunResult> {
    controller.law().simulate_batch(
        controller.integrator(),
        &condition.plant,
        &condition.env,
        config,
        initial,
        run_index,
    )
}

/// The noise streams of initial conditions `which` of a condition whose run `i` draws stream
/// `first_run + i`.
fn streams_of(which: &[usize], first_run: u64) -> Vec<u64> {
    which.iter().map(|&i| first_run + i as u64).collect()
}

/// Run a study in parallel, calling `on_run` after each run (for a progress bar).
pub fn run_study_with_progress<S: PlantSet>(
    study: &Study<S>,
    on_run: &(dyn Fn() + Sync),
) -> StudyResult {
    run_study_points(
        study,
        0..study.controllers.len() * study.conditions.len(),
        on_run,
    )
}

/// Run the points `points` of a study (point `c·P + p` is controller `c` under condition `p`,
/// `P` conditions): its results hold every controller, each with only those of its points.
/// Each point's runs are bit for bit the whole study's (they keep their noise streams), so the
/// parts of a study split into consecutive ranges, put back in order, are the whole study.
pub fn run_study_points<S: PlantSet>(
    study: &Study<S>,
    points: std::ops::Range<usize>,
    on_run: &(dyn Fn() + Sync),
) -> StudyResult {
    match run_study_points_until(study, points, on_run, &|| false) {
        Ok(result) => result,
        Err(Interrupted) => unreachable!("a stop that never says yes cannot interrupt"),
    }
}

/// A study stopped before its end by the caller's `stop` (see [`run_study_until`]): its
/// results are dropped, none is returned in part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("interrupted before the end of the study")]
pub struct Interrupted;

/// [`run_study_with_progress`], asking `stop` before each group of runs (at most
/// [`LANES`] side by side): once it says yes, no further group starts, the groups under way
/// finish, and the study returns [`Interrupted`] instead of its results. For an interrupt
/// from a front end (Ctrl-C), `stop` reads a flag the front end sets.
pub fn run_study_until<S: PlantSet>(
    study: &Study<S>,
    on_run: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<StudyResult, Interrupted> {
    run_study_points_until(
        study,
        0..study.controllers.len() * study.conditions.len(),
        on_run,
        stop,
    )
}

/// [`run_study_points`], asking `stop` before each group of runs (see [`run_study_until`]).
pub fn run_study_points_until<S: PlantSet>(
    study: &Study<S>,
    points: std::ops::Range<usize>,
    on_run: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<StudyResult, Interrupted> {
    let stopped = AtomicBool::new(false);
    let per_controller = study.conditions.len().max(1);
    let pairs: Vec<(usize, usize)> = points
        .filter(|&k| k / per_controller < study.controllers.len())
        .map(|k| (k / per_controller, k % per_controller))
        .collect();
    // Per controller and condition: which runs mirror others, and which to simulate.
    let (plans, simulated): (Vec<Vec<Option<usize>>>, Vec<Vec<usize>>) = pairs
        .iter()
        .map(|&(c, p)| {
            let (condition, controller) = (&study.conditions[p], &study.controllers[c]);
            plan_runs(condition, controller, &study.initial, study.mirror_pairs)
        })
        .unzip();
    // One lane group per task: small enough for rayon to balance laws of very different cost.
    let batches: Vec<(usize, &[usize])> = simulated
        .iter()
        .enumerate()
        .flat_map(|(k, runs)| runs.chunks(LANES).map(move |chunk| (k, chunk)))
        .collect();
    let results: Vec<Vec<(RunResult, Option<StepInfo>)>> = batches
        .into_par_iter()
        .map(|(k, chunk)| {
            if stopped.load(Ordering::Relaxed) || stop() {
                stopped.store(true, Ordering::Relaxed);
                return Vec::new();
            }
            let (c, p) = pairs[k];
            let runs = run_study_batch(study, c, p, chunk);
            let mirrors = plans[k]
                .iter()
                .filter(|m| m.is_some_and(|j| chunk.contains(&j)))
                .count();
            for _ in 0..chunk.len() + mirrors {
                on_run();
            }
            runs
        })
        .collect();
    if stopped.into_inner() {
        return Err(Interrupted);
    }
    // Back in the study's order, the mirror images filled in.
    let mut batch_results = results.into_iter();
    let mut runs = Vec::with_capacity(study.run_count());
    for (plan, simulated) in plans.iter().zip(&simulated) {
        let mut simulated_runs = Vec::with_capacity(simulated.len());
        while simulated_runs.len() < simulated.len() {
            simulated_runs.extend(batch_results.next().unwrap_or_default());
        }
        runs.extend(with_mirrors(
            plan,
            simulated,
            simulated_runs,
            &study.initial,
        ));
    }
    Ok(gather_with_step_info(study, &pairs, runs))
}

/// Runs initial conditions `which` of controller `c` under condition `p` of `study`, each on
/// its own noise stream; under a step reference each run also records its position and carries
/// python-control's step-response figures (one pass: the recording changes no result).
fn run_study_batch<S: PlantSet>(
    study: &Study<S>,
    c: usize,
    p: usize,
    which: &[usize],
) -> Vec<(RunResult, Option<StepInfo>)> {
    let condition = &study.conditions[p];
    let controller = &study.controllers[c];
    let first_run = p * study.initial.len();
    if !matches!(condition.env.reference, Signal::Step { .. }) {
        let starts: Vec<[f64; 2]> = which.iter().map(|&i| study.initial[i]).collect();
        let streams = streams_of(which, first_run as u64);
        return simulate_batch(condition, controller, &study.config, &starts, &streams)
            .into_iter()
            .map(|run| (run, None))
            .collect();
    }
    let expected = (study.config.horizon / study.config.dt) as usize + 2;
    which
        .iter()
        .map(|&r| {
            // The figures need the time and the position alone: the recorder hands each row
            // to them as it is kept, so a run holds two numbers a step (conventions §6.7).
            let response = Rc::new(RefCell::new(StepResponse {
                t: Vec::with_capacity(expected),
                q1: Vec::with_capacity(expected),
            }));
            let sink = Rc::clone(&response);
            // The figures' recorder type: no further instance of the step loop to compile.
            let mut recorder = TrajectoryRecorder::streaming(1, move |row| {
                let mut response = sink.borrow_mut();
                response.t.push(row.t);
                response.q1.push(row.body[0]);
            });
            let run = run_condition_observed(
                condition,
                controller,
                &study.config,
                study.initial[r],
                (first_run + r) as u64,
                &mut recorder,
            );
            // Finishing hands on the last row, then lets go of the sink.
            recorder.finish();
            let response = response.take();
            let info = match run.outcome {
                Outcome::Diverged { .. } => None,
                _ => step_info(&response.t, &response.q1),
            };
            (run, info)
        })
        .collect()
}

/// A recorded step response: the sample times and the position at each.
#[derive(Default)]
struct StepResponse {
    t: Vec<f64>,
    q1: Vec<f64>,
}

/// Gather the runs of the points `pairs` (controller, condition), in order, and attach their
/// step-response figures.
fn gather_with_step_info<S: PlantSet>(
    study: &Study<S>,
    pairs: &[(usize, usize)],
    runs: Vec<(RunResult, Option<StepInfo>)>,
) -> StudyResult {
    let (runs, infos): (Vec<RunResult>, Vec<Option<StepInfo>>) = runs.into_iter().unzip();
    let mut result = StudyResult::gather_points(study, pairs, &runs);
    let records = result
        .controllers
        .iter_mut()
        .flat_map(|c| c.points.iter_mut())
        .flat_map(|p| p.runs.iter_mut());
    for (record, info) in records.zip(infos) {
        record.step_info = info;
    }
    result
}

/// Run a study on the calling thread only (for determinism checks and profiling).
pub fn run_study_serial<S: PlantSet>(study: &Study<S>) -> StudyResult {
    let mut runs = Vec::with_capacity(study.run_count());
    for c in 0..study.controllers.len() {
        for p in 0..study.conditions.len() {
            let (plan, simulated) = plan_runs(
                &study.conditions[p],
                &study.controllers[c],
                &study.initial,
                study.mirror_pairs,
            );
            let batch = run_study_batch(study, c, p, &simulated);
            runs.extend(with_mirrors(&plan, &simulated, batch, &study.initial));
        }
    }
    let pairs: Vec<(usize, usize)> = (0..study.controllers.len())
        .flat_map(|c| (0..study.conditions.len()).map(move |p| (c, p)))
        .collect();
    gather_with_step_info(study, &pairs, runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;
    use crate::engine::PADDED_FROM;

    #[test]
    fn a_stop_ends_a_study_without_results_and_no_stop_changes_none() {
        let config = SimConfig::new(1e-2, 40.0).unwrap();
        let laws = [ControllerId::Pd, ControllerId::Homogeneous]
            .iter()
            .map(|id| id.build_nominal().unwrap())
            .collect();
        let study = Study::nominal(laws, config);
        let asked = std::sync::atomic::AtomicUsize::new(0);
        let whole = run_study_until(&study, &|| {}, &|| {
            asked.fetch_add(1, Ordering::Relaxed);
            false
        });
        assert_eq!(whole, Ok(run_study(&study)));
        assert!(asked.into_inner() >= 2, "asked before each group of runs");
        let stopped = run_study_until(&study, &|| {}, &|| true);
        assert_eq!(stopped, Err(Interrupted));
    }

    /// Side-by-side runs must be bit-for-bit the runs made alone, for every law, in full
    /// batches, in partly filled ones and in groups too small for a batch.
    #[test]
    fn batched_runs_equal_single_runs() {
        let config = SimConfig::new(2e-3, 60.0).unwrap();
        // Seven angles of the circle, at three radii: no two points mirror each other, so
        // every run is simulated.
        let circle = || initial_conditions().into_iter().take(7);
        let points = circle()
            .chain(circle().map(|[q1, q2]| [0.5 * q1, 0.5 * q2]))
            .chain(circle().map(|[q1, q2]| [0.8 * q1, 0.8 * q2]));
        let all: Vec<[f64; 2]> = points.collect();
        // A full batch, then a group one short of a partly filled batch, then the smallest
        // partly filled batch.
        let counts = [LANES + PADDED_FROM - 1, LANES + PADDED_FROM];
        assert!(counts[1] <= all.len());
        for count in counts {
            let initial = &all[..count];
            for &id in ControllerId::ALL {
                let law = id.build_nominal().unwrap();
                let batch = run_batch(&DoubleIntegrator::nominal(), &law, &config, initial);
                for (run, &ic) in batch.iter().zip(initial) {
                    let alone = run_one(&DoubleIntegrator::nominal(), &law, &config, ic);
                    assert_eq!(*run, alone, "{id} from {ic:?} in a study of {count}");
                }
            }
        }
    }
}
