//! Running a study, or runs of one controller under one condition, configured by a builder.
//!
//! [`Runner::new`] runs a whole [`Study`] (or a range of its points), in parallel by default,
//! with an optional progress callback and stop; [`Runner::condition`] runs one controller
//! under one [`Condition`]: a batch of initial conditions, one run alone, or one run recorded.
//! Every configuration gives the same bits: the order of the results is fixed, and a run's
//! numbers depend only on its initial condition and noise stream, not on the thread that
//! simulates it or on the runs beside it.

use super::{mirror, Condition, Study, StudyResult};
use crate::base::InitialPoint;
use crate::engine::{AnyController, Recording, LANES};
use crate::metrics::{step_info, StepInfo};
use crate::plant::PlantSet;
use crate::sim::{Outcome, RunResult, Signal, SimConfig, TrajectoryRecorder};
use rayon::prelude::*;
use std::cell::RefCell;
use std::convert::Infallible;
use std::ops::Range;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Runs with their step-response figures (`None` but under a step reference), in order.
type RunsWithSteps = Vec<(RunResult, Option<StepInfo>)>;

/// A study stopped before its end by the caller's stop (see [`Runner::stop`]): its results
/// are dropped, none is returned in part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("interrupted before the end of the study")]
pub struct Interrupted;

/// The stop of a [`Runner`] that nothing stops: its [`Runner::run`] returns the results
/// themselves.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoStop;

/// Runs a study: all its points or a range of them, in parallel or on the calling thread,
/// telling a callback of each run and asking a stop before each group of runs.
///
/// Point `c·P + p` of a study of `P` conditions is controller `c` under condition `p`. The
/// results hold every controller, each with the points run, in the study's order; each point's
/// runs are bit for bit the whole study's (they keep their noise streams), so the parts of a
/// study split into consecutive ranges, put back in order, are the whole study.
///
/// ```
/// use naive_control::control::ControllerId;
/// use naive_control::experiment::{Interrupted, Runner, Study};
/// use naive_control::sim::SimConfig;
/// use std::sync::atomic::{AtomicUsize, Ordering};
///
/// let laws = vec![ControllerId::Pd.build_nominal()?, ControllerId::MinimumTime.build_nominal()?];
/// let study = Study::nominal(laws, SimConfig::new(1e-2, 60.0)?);
/// // The whole study, in parallel.
/// let whole = Runner::new(&study).run();
/// assert_eq!(whole.controllers[0].points[0].settled, 20);
/// // Its second point (the second law) on this thread, counting the runs.
/// let runs = AtomicUsize::new(0);
/// let part = Runner::new(&study)
///     .points(1..2)
///     .on_run(&|| {
///         runs.fetch_add(1, Ordering::Relaxed);
///     })
///     .serial()
///     .run();
/// assert_eq!(runs.into_inner(), 20);
/// assert_eq!(part.controllers[1].points, whole.controllers[1].points);
/// // A stop that says yes ends the study without results.
/// assert_eq!(Runner::new(&study).stop(&|| true).run(), Err(Interrupted));
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
#[derive(Clone)]
pub struct Runner<'a, S: PlantSet, T = NoStop> {
    study: &'a Study<S>,
    points: Range<usize>,
    on_run: &'a (dyn Fn() + Sync),
    stop: T,
    serial: bool,
}

impl<'a, S: PlantSet> Runner<'a, S> {
    /// A runner of every point of `study`, in parallel, with no callback and no stop.
    pub fn new(study: &'a Study<S>) -> Self {
        Runner {
            study,
            points: 0..study.controllers.len() * study.conditions.len(),
            on_run: &|| {},
            stop: NoStop,
            serial: false,
        }
    }

    /// A runner of `controller` under `condition` with the settings `config`: see
    /// [`ConditionRunner`].
    pub fn condition(
        condition: &'a Condition<S>,
        controller: &'a AnyController<S>,
        config: &'a SimConfig,
    ) -> ConditionRunner<'a, S> {
        ConditionRunner {
            condition,
            controller,
            config,
            first_run: 0,
            serial: false,
        }
    }

    /// Run the study and return its results.
    pub fn run(self) -> StudyResult {
        let Ok(result) = self.execute(&|| Ok::<(), Infallible>(()));
        result
    }
}

impl<'a, S: PlantSet, F: Fn() -> bool + Sync> Runner<'a, S, &'a F> {
    /// Run the study, asking the stop before each group of runs (at most [`LANES`] side by
    /// side): once it says yes, no further group starts, the groups under way finish, and the
    /// study returns [`Interrupted`] instead of its results.
    pub fn run(self) -> Result<StudyResult, Interrupted> {
        let stop = self.stop;
        self.execute(&|| if stop() { Err(Interrupted) } else { Ok(()) })
    }
}

impl<'a, S: PlantSet, T> Runner<'a, S, T> {
    /// Run only the points `points` (see [`Runner`]); points past the study's end are none.
    pub fn points(self, points: Range<usize>) -> Self {
        Runner { points, ..self }
    }

    /// Call `on_run` once for each run as its group finishes, mirrored runs included (for a
    /// progress bar).
    pub fn on_run(self, on_run: &'a (dyn Fn() + Sync)) -> Self {
        Runner { on_run, ..self }
    }

    /// Ask `stop` before each group of runs; for an interrupt from a front end (Ctrl-C), it
    /// reads a flag the front end sets. The run then returns `Result<_, Interrupted>`.
    pub fn stop<F: Fn() -> bool + Sync>(self, stop: &'a F) -> Runner<'a, S, &'a F> {
        Runner {
            study: self.study,
            points: self.points,
            on_run: self.on_run,
            stop,
            serial: self.serial,
        }
    }

    /// Simulate on the calling thread only (for determinism checks and profiling): the same
    /// groups of runs, one after the other.
    pub fn serial(self) -> Self {
        Runner {
            serial: true,
            ..self
        }
    }

    /// Run the points, asking `check` before each group of runs; its first error ends the
    /// study.
    fn execute<E: Send>(
        &self,
        check: &(dyn Fn() -> Result<(), E> + Sync),
    ) -> Result<StudyResult, E> {
        let study = self.study;
        let per_controller = study.conditions.len().max(1);
        let pairs: Vec<(usize, usize)> = self
            .points
            .clone()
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
        // One lane group per task: small enough for rayon to balance laws of very different
        // cost.
        let batches: Vec<(usize, &[usize])> = simulated
            .iter()
            .enumerate()
            .flat_map(|(k, runs)| runs.chunks(LANES).map(move |chunk| (k, chunk)))
            .collect();
        let stopped = AtomicBool::new(false);
        let group = |(k, chunk): (usize, &[usize])| -> Result<_, E> {
            if stopped.load(Ordering::Relaxed) {
                return Ok(Vec::new());
            }
            if let Err(e) = check() {
                stopped.store(true, Ordering::Relaxed);
                return Err(e);
            }
            let (c, p) = pairs[k];
            let runs = run_study_batch(study, c, p, chunk);
            let mirrors = plans[k]
                .iter()
                .filter(|m| m.is_some_and(|j| chunk.contains(&j)))
                .count();
            for _ in 0..chunk.len() + mirrors {
                (self.on_run)();
            }
            Ok(runs)
        };
        let groups: Vec<Result<RunsWithSteps, E>> = if self.serial {
            batches.into_iter().map(group).collect()
        } else {
            batches.into_par_iter().map(group).collect()
        };
        let mut results = Vec::with_capacity(groups.len());
        for group in groups {
            results.push(group?);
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
}

/// Runs of one controller under one condition (made by [`Runner::condition`]): a batch of
/// initial conditions ([`batch`](Self::batch)), one run alone ([`run`](Self::run)) or one run
/// recorded ([`record`](Self::record)). Run `i` of a batch draws noise stream `first_run + i`
/// ([`stream`](Self::stream), 0 unless set), a lone run stream `first_run`.
///
/// ```
/// use naive_control::control::ControllerId;
/// use naive_control::experiment::{initial_conditions, Condition, Runner};
/// use naive_control::sim::{SimConfig, TrajectoryRecorder};
///
/// let pd = ControllerId::Pd.build_nominal()?;
/// let config = SimConfig::new(1e-2, 60.0)?;
/// let nominal = Condition::nominal();
/// let runner = Runner::condition(&nominal, &pd, &config);
/// // The 20 initial conditions, ten side by side.
/// let batch = runner.batch(&initial_conditions());
/// assert_eq!(batch.len(), 20);
/// // The first alone, then recorded: the same run.
/// let [x0, ..] = initial_conditions();
/// assert_eq!(runner.run(x0), batch[0]);
/// let mut recorder = TrajectoryRecorder::new(10, 1000);
/// assert_eq!(runner.record(x0, &mut recorder), batch[0]);
/// assert!(!recorder.finish().t.is_empty());
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
pub struct ConditionRunner<'a, S: PlantSet> {
    condition: &'a Condition<S>,
    controller: &'a AnyController<S>,
    config: &'a SimConfig,
    first_run: u64,
    serial: bool,
}

// By hand: a derive would ask the plant set to be `Copy`, where the runner holds it by
// reference.
impl<S: PlantSet> Clone for ConditionRunner<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S: PlantSet> Copy for ConditionRunner<'_, S> {}

impl<'a, S: PlantSet> ConditionRunner<'a, S> {
    /// Draw noise streams from `first_run` on (see [`ConditionRunner`]).
    pub fn stream(self, first_run: u64) -> Self {
        ConditionRunner { first_run, ..self }
    }

    /// Simulate a batch on the calling thread, as one call of the engine (by default its
    /// groups of [`LANES`] are spread over the thread pool).
    pub fn serial(self) -> Self {
        ConditionRunner {
            serial: true,
            ..self
        }
    }

    /// Simulate the runs from `initial`, [`LANES`] at a time; of a mirror pair of initial
    /// conditions in an odd loop only the first is simulated and the other mirrored (see
    /// [`mirror`]).
    pub fn batch(&self, initial: &[InitialPoint]) -> Vec<RunResult> {
        let (condition, controller) = (self.condition, self.controller);
        let (plan, simulated) = plan_runs(condition, controller, initial, true);
        let simulate = |which: &[usize]| {
            let starts: Vec<InitialPoint> = which.iter().map(|&i| initial[i]).collect();
            let streams = streams_of(which, self.first_run);
            simulate_batch(condition, controller, self.config, &starts, &streams)
        };
        let runs = if self.serial {
            simulate(&simulated)
        } else {
            simulated
                .par_chunks(LANES)
                .flat_map_iter(simulate)
                .collect()
        };
        expand_mirrors(&plan, &simulated, &runs, initial)
    }

    /// Simulate one run from `initial`, alone (never mirrored).
    pub fn run(&self, initial: impl Into<InitialPoint>) -> RunResult {
        let (condition, controller) = (self.condition, self.controller);
        simulate_batch(
            condition,
            controller,
            self.config,
            &[initial.into()],
            &[self.first_run],
        )
        .remove(0)
    }

    /// Simulate one run from `initial` into `recording` (a [`TrajectoryRecorder`], a phase-plane
    /// path or nothing; see [`Recording`]).
    pub fn record<'r>(
        &self,
        initial: impl Into<InitialPoint>,
        recording: impl Into<Recording<'r>>,
    ) -> RunResult {
        let (condition, controller) = (self.condition, self.controller);
        controller.law().simulate_recorded(
            controller.integrator(),
            &condition.plant,
            &condition.env,
            self.config,
            initial.into(),
            self.first_run,
            recording.into(),
        )
    }
}

/// The mirror plan of `initial` for `controller` under `condition` (see [`mirror`]) and the
/// indices of the runs to simulate.
pub(super) fn plan_runs<S: PlantSet>(
    condition: &Condition<S>,
    controller: &AnyController<S>,
    initial: &[InitialPoint],
    mirror_pairs: bool,
) -> (Vec<Option<usize>>, Vec<usize>) {
    let oddness =
        if mirror_pairs && mirror::is_odd_loop(controller, &condition.plant, &condition.env) {
            mirror::Oddness::Odd
        } else {
            mirror::Oddness::NotOdd
        };
    let plan = mirror::mirror_plan(initial, oddness);
    let simulated = (0..initial.len()).filter(|&i| plan[i].is_none()).collect();
    (plan, simulated)
}

/// The runs of all `initial` conditions from those of the `simulated` ones (`runs`, in the same
/// order) and the mirror `plan`.
fn expand_mirrors(
    plan: &[Option<usize>],
    simulated: &[usize],
    runs: &[RunResult],
    initial: &[InitialPoint],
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
    runs: RunsWithSteps,
    initial: &[InitialPoint],
) -> RunsWithSteps {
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

/// Simulate the runs from `initial` on noise streams `run_index`, without looking for mirror
/// pairs.
pub(super) fn simulate_batch<S: PlantSet>(
    condition: &Condition<S>,
    controller: &AnyController<S>,
    config: &SimConfig,
    initial: &[InitialPoint],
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
pub(super) fn streams_of(which: &[usize], first_run: u64) -> Vec<u64> {
    which.iter().map(|&i| first_run + i as u64).collect()
}

/// Runs initial conditions `which` of controller `c` under condition `p` of `study`, each on
/// its own noise stream; under a step reference each run also records its position and carries
/// python-control's step-response figures (one pass: the recording changes no result).
fn run_study_batch<S: PlantSet>(
    study: &Study<S>,
    c: usize,
    p: usize,
    which: &[usize],
) -> RunsWithSteps {
    let condition = &study.conditions[p];
    let controller = &study.controllers[c];
    let first_run = p * study.initial.len();
    if !matches!(condition.env.reference, Signal::Step { .. }) {
        let starts: Vec<InitialPoint> = which.iter().map(|&i| study.initial[i]).collect();
        let streams = streams_of(which, first_run as u64);
        return simulate_batch(condition, controller, &study.config, &starts, &streams)
            .into_iter()
            .map(|run| (run, None))
            .collect();
    }
    let expected = (study.config.horizon / study.config.dt) as usize + 2;
    let runner = Runner::condition(condition, controller, &study.config);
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
            let run = runner
                .stream((first_run + r) as u64)
                .record(study.initial[r], &mut recorder);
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
    runs: RunsWithSteps,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;
    use crate::engine::PADDED_FROM;
    use crate::experiment::initial_conditions;

    #[test]
    fn a_stop_ends_a_study_without_results_and_no_stop_changes_none() {
        let config = SimConfig::new(1e-2, 40.0).unwrap();
        let laws = [ControllerId::Pd, ControllerId::Homogeneous]
            .iter()
            .map(|id| id.build_nominal().unwrap())
            .collect();
        let study = Study::nominal(laws, config);
        let asked = std::sync::atomic::AtomicUsize::new(0);
        let count = || {
            asked.fetch_add(1, Ordering::Relaxed);
            false
        };
        let whole = Runner::new(&study).stop(&count).run();
        assert_eq!(whole, Ok(Runner::new(&study).run()));
        assert!(asked.into_inner() >= 2, "asked before each group of runs");
        let stopped = Runner::new(&study).stop(&|| true).run();
        assert_eq!(stopped, Err(Interrupted));
        let stopped = Runner::new(&study).stop(&|| true).serial().run();
        assert_eq!(stopped, Err(Interrupted));
    }

    /// The serial runner and the parallel one give the same results, of a whole study and of
    /// a range of its points, and tell the callback of every run, mirrored ones included.
    #[test]
    fn serial_and_parallel_runs_agree_and_count_every_run() {
        let config = SimConfig::new(1e-2, 40.0).unwrap();
        let laws = [
            ControllerId::Pd,
            ControllerId::MinimumTime,
            ControllerId::DiscontinuousSlidingMode,
        ]
        .iter()
        .map(|id| id.build_nominal().unwrap())
        .collect();
        let study = Study::nominal(laws, config);
        let runs = std::sync::atomic::AtomicUsize::new(0);
        let count = || {
            runs.fetch_add(1, Ordering::Relaxed);
        };
        let parallel = Runner::new(&study).on_run(&count).run();
        assert_eq!(runs.swap(0, Ordering::Relaxed), study.run_count());
        assert_eq!(Runner::new(&study).serial().run(), parallel);
        let part = Runner::new(&study)
            .points(1..3)
            .on_run(&count)
            .serial()
            .run();
        assert_eq!(runs.into_inner(), 2 * study.initial.len());
        assert!(part.controllers[0].points.is_empty());
        assert_eq!(part.controllers[1..], parallel.controllers[1..]);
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
            .chain(circle().map(|p| p.first_two().map(|v| 0.5 * v).into()))
            .chain(circle().map(|p| p.first_two().map(|v| 0.8 * v).into()));
        let all: Vec<InitialPoint> = points.collect();
        // A full batch, then a group one short of a partly filled batch, then the smallest
        // partly filled batch.
        let counts = [LANES + PADDED_FROM - 1, LANES + PADDED_FROM];
        assert!(counts[1] <= all.len());
        let nominal = Condition::nominal();
        for count in counts {
            let initial = &all[..count];
            for &id in ControllerId::ALL {
                let law = id.build_nominal().unwrap();
                let runner = Runner::condition(&nominal, &law, &config);
                let batch = runner.serial().batch(initial);
                assert_eq!(runner.batch(initial), batch, "{id}: parallel and serial");
                for (run, &ic) in batch.iter().zip(initial) {
                    let alone = runner.run(ic);
                    assert_eq!(*run, alone, "{id} from {ic:?} in a study of {count}");
                }
            }
        }
    }
}
