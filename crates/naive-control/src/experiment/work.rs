//! What a piece of work costs before it runs: an upper bound on its RK4 steps (every grid step
//! and every restart landing, as if no run stopped early) and on the memory it holds at once
//! (the delay lines and recorded responses of the runs in flight, the recorded trajectories,
//! and the results and their JSON until they are written), so that work far beyond the machine
//! is refused before it starts instead of running for hours or running out of memory.
//!
//! ```
//! use naive_control::control::ControllerId;
//! use naive_control::experiment::{Study, WorkLimits};
//! use naive_control::sim::SimConfig;
//!
//! let pd = ControllerId::Pd.build_nominal().unwrap();
//! let study = Study::nominal(vec![pd], SimConfig::default());
//! let work = study.work().unwrap();
//! // ten simulated runs (the other ten are mirror images) of 200 000 steps each
//! assert_eq!(work.steps, 2e6);
//! assert!(WorkLimits::default().check(&work).is_ok());
//! ```

use super::initial::point_text;
use super::{plan_runs, Condition, RunRecord, Study, LANES};
use crate::base::InitialPoint;
use crate::base::StateVector;
use crate::engine::{check_distinct_names, AnyController};
use crate::error::{ConfigError, Field, Setting};
use crate::params::format_number;
use crate::plant::{Plant, PlantSet, PlantVisitor, MAX_RATE_STEP};
use crate::sensor::{point_bytes, DelayLine};
use crate::sim::{Outcome, RunResult, Signal, SimConfig, MAX_STEPS};

/// An upper bound on the cost of some work.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Work {
    /// RK4 steps, counting every run to the horizon
    pub steps: f64,
    /// bytes held at once by the runs in flight
    pub peak_bytes: f64,
}

impl Work {
    /// `self` followed by `other`: the steps add up, the peak is the larger one.
    pub fn then(self, other: Work) -> Work {
        Work {
            steps: self.steps + other.steps,
            peak_bytes: self.peak_bytes.max(other.peak_bytes),
        }
    }

    /// `self` done `times` times in a row.
    pub fn repeated(self, times: f64) -> Work {
        Work {
            steps: self.steps * times,
            peak_bytes: self.peak_bytes,
        }
    }
}

/// The default step limit: about an hour on two cores at the laws' typical 30–100 ns per step
/// (the `pow`-based laws cost up to 200 ns, so their hour is shorter).
pub const DEFAULT_MAX_STEPS: f64 = 1e11;

/// The default memory limit, bytes (8 GiB).
pub const DEFAULT_MAX_BYTES: f64 = 8.0 * 1024.0 * 1024.0 * 1024.0;

/// The limits work is checked against before it starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkLimits {
    /// the most RK4 steps a command may take (default: [`DEFAULT_MAX_STEPS`])
    pub max_steps: f64,
    /// the most bytes its runs may hold at once (default: [`DEFAULT_MAX_BYTES`])
    pub max_bytes: f64,
}

impl Default for WorkLimits {
    fn default() -> Self {
        WorkLimits {
            max_steps: DEFAULT_MAX_STEPS,
            max_bytes: DEFAULT_MAX_BYTES,
        }
    }
}

impl WorkLimits {
    /// Refuse `work` beyond the limits, naming the estimate and the limit it exceeds.
    pub fn check(&self, work: &Work) -> Result<(), ConfigError> {
        if work.steps > self.max_steps {
            return Err(ConfigError::TooMuchWork {
                estimate: format!("{} RK4 steps", format_number(round3(work.steps))).into(),
                limit: if self.max_steps == DEFAULT_MAX_STEPS {
                    format!(
                        "{} steps, about an hour on two cores",
                        format_number(self.max_steps)
                    )
                } else {
                    format!("{} steps", format_number(self.max_steps))
                }
                .into(),
                name: Setting::MaxSteps.into(),
                step: Setting::Dt.into(),
                horizon: Setting::Horizon.into(),
            });
        }
        if work.peak_bytes > self.max_bytes {
            return Err(ConfigError::TooMuchWork {
                estimate: format!("{} of memory at once", gib(work.peak_bytes)).into(),
                limit: gib(self.max_bytes).into(),
                name: Setting::MaxMemory.into(),
                step: Setting::Dt.into(),
                horizon: Setting::Horizon.into(),
            });
        }
        Ok(())
    }
}

/// An estimate as text: three significant digits, shortest form (`2.6e11`).
pub fn approximately(x: f64) -> String {
    format_number(round3(x))
}

/// A number to three significant digits, for estimates.
fn round3(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    // Dividing by an exact power of ten, not multiplying by an inexact one (0.01), keeps
    // 3.05 from coming out as 3.0500000000000003.
    let digits = 2 - x.abs().log10().floor() as i32;
    if digits >= 0 {
        let scale = 10f64.powi(digits);
        (x * scale).round() / scale
    } else {
        let scale = 10f64.powi(-digits);
        (x / scale).round() * scale
    }
}

/// Bytes in the largest binary unit that keeps the figure at least 1, to three significant
/// digits (`12.3 GiB`, `40 KiB`).
pub fn gib(bytes: f64) -> String {
    const UNITS: [&str; 5] = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    format!("{} {}", format_number(round3(value)), UNITS[unit])
}

/// What the cost of a run depends on in a law: its restart period and its number of states
/// (the ad hoc integrator's included).
fn law_shape<S: PlantSet>(controller: &AnyController<S>) -> (Option<f64>, usize) {
    let law = controller.law();
    let integrator = usize::from(controller.integrator().is_some());
    (law.restart_period(), law.state_count() + integrator)
}

/// `env` with the sampling `controller` runs under: a discrete-time law's own period where
/// the condition does not sample.
fn sampled_env<S: PlantSet>(
    controller: &AnyController<S>,
    env: &crate::sim::Environment,
) -> crate::sim::Environment {
    match (controller.law().discrete_period(), env.sampling) {
        (Some(period), None) => crate::sim::Environment {
            sampling: Some(crate::sim::Sampling::every(period)),
            ..*env
        },
        _ => *env,
    }
}

/// Refuse a discrete-time law (conventions §3.11) whose period the run cannot take (below the
/// step, beyond the horizon) or that differs from the condition's `sample_period`: a
/// difference equation is designed for its own period.
pub fn check_sampling<S: PlantSet>(
    controller: &AnyController<S>,
    env: &crate::sim::Environment,
    config: &SimConfig,
) -> Result<(), ConfigError> {
    let Some(period) = controller.law().discrete_period() else {
        return Ok(());
    };
    if !(period >= config.dt && period <= config.horizon) {
        return Err(ConfigError::OutOfRange {
            name: Field::named(format!("controller '{}': dt", controller.name())),
            value: period,
            allowed: format!(
                "[dt, horizon] = [{}, {}] s: the step must resolve a discrete-time law's hold, \
                 and the run must hold a period",
                format_number(config.dt),
                format_number(config.horizon)
            ),
        });
    }
    match env.sampling {
        Some(sampling) if (sampling.period - period).abs() > 1e-12 * period => {
            Err(ConfigError::OutOfRange {
                name: Field::named("sample_period"),
                value: sampling.period,
                allowed: format!(
                    "{} s, the period of the discrete-time law '{}': it runs as a difference \
                     equation at its own period",
                    format_number(period),
                    controller.name()
                ),
            })
        }
        _ => Ok(()),
    }
}

/// The RK4 steps of one run of `controller` to the horizon: the grid's steps and one more for
/// each restart instant inside a step.
pub fn run_steps<S: PlantSet>(controller: &AnyController<S>, config: &SimConfig) -> f64 {
    let grid = (config.horizon / config.dt).ceil();
    let restarts = law_shape(controller)
        .0
        .map_or(0.0, |p| (config.horizon / p).floor());
    grid + restarts
}

/// Refuse a controller that would restart more than [`MAX_STEPS`] times in a run: each
/// restart instant inside a step splits it, so a restart period far below the step (e.g.
/// `trap-door` with a huge `K`) multiplies the steps. Returns the run's steps.
pub fn check_run<S: PlantSet>(
    controller: &AnyController<S>,
    config: &SimConfig,
) -> Result<f64, ConfigError> {
    let (period, _) = law_shape(controller);
    let restarts = period.map_or(0.0, |p| (config.horizon / p).floor());
    if let (Some(period), true) = (period, restarts > MAX_STEPS) {
        return Err(ConfigError::OutOfRange {
            name: Field::named(format!("{} restart period", controller.name())),
            value: period,
            allowed: format!(
                "at least horizon/{} = {} s: every restart adds an RK4 step, and this law would \
                 restart {} times in {} s (change its parameters)",
                format_number(MAX_STEPS),
                format_number(config.horizon / MAX_STEPS),
                format_number(round3(restarts)),
                format_number(config.horizon),
            ),
        });
    }
    check_law_resolved(controller, config)?;
    Ok(run_steps(controller, config))
}

/// Refuse a law that reads more outputs than `plant` has ([`Sensing::problem`]): a
/// full-state law on a plant of one output, a law of one's own with more columns than the
/// plant has outputs.
///
/// [`Sensing::problem`]: crate::base::Sensing::problem
pub fn check_reads<S: PlantSet>(
    controller: &AnyController<S>,
    plant: &S,
) -> Result<(), ConfigError> {
    match controller.law().sensing().problem(plant.output_count()) {
        None => Ok(()),
        Some(reason) => Err(ConfigError::Malformed {
            what: Field::named("controller for this plant"),
            text: controller.name().to_string(),
            reason,
        }),
    }
}

/// Refuse a plant whose fastest mode the step does not resolve, `|λ|·dt >` [`MAX_RATE_STEP`]
/// (conventions §1.9): its runs would describe the integrator, not the plant. The paper's
/// conditions are checked as they are built, naming the test; this covers a plant of one's
/// own handed to a study or a search as it is.
pub fn check_plant_resolved<S: PlantSet>(plant: &S, config: &SimConfig) -> Result<(), ConfigError> {
    let rate = plant.fastest_rate();
    if rate * config.dt <= MAX_RATE_STEP {
        return Ok(());
    }
    Err(ConfigError::OutOfRange {
        name: Field::named("plant fastest mode"),
        value: rate,
        allowed: format!(
            "a plant whose fastest mode the step resolves, |λ|·dt ≤ {MAX_RATE_STEP}: here \
             |λ| = {} rad/s, at most {} for dt = {} s: try dt ≤ {} s",
            format_number(rate),
            format_number(MAX_RATE_STEP / config.dt),
            format_number(config.dt),
            format_number(largest_step(rate)),
        ),
    })
}

/// Refuse what no run of `controllers` on `plant` from `initial` under `config` can start
/// with, before any work: an initial point of another length than the plant's, or beyond the
/// divergence bound ([`check_initial_conditions`](super::check_initial_conditions)), a plant
/// mode the step does not resolve ([`check_plant_resolved`]) and a law reading more outputs
/// than the plant has ([`check_reads`]). Every study and search (a study's work, margins,
/// Monte Carlo, worst case, the tuner through its study) checks this.
pub fn check_plant_runs<S: PlantSet>(
    plant: &S,
    controllers: &[AnyController<S>],
    initial: &[InitialPoint],
    config: &SimConfig,
) -> Result<(), ConfigError> {
    super::check_initial_conditions(initial, plant.initial_dimension(), config)?;
    check_plant_resolved(plant, config)?;
    for controller in controllers {
        check_reads(controller, plant)?;
    }
    Ok(())
}

/// How many components a delay line of a run on `plant` stores per point: the width of the
/// plant's outputs as the step loop holds them (a linear plant's size, which may exceed its
/// outputs).
pub fn delayed_width<S: PlantSet>(plant: &S) -> usize {
    step_loop_widths(plant).outputs
}

/// How many outputs and states the step loop holds for a run on `plant`.
struct StepLoopWidths {
    outputs: usize,
    states: usize,
}

fn step_loop_widths<S: PlantSet>(plant: &S) -> StepLoopWidths {
    struct Widths;
    impl PlantVisitor for Widths {
        type Output = StepLoopWidths;
        fn visit<P: Plant + 'static>(self, _: &P) -> StepLoopWidths {
            StepLoopWidths {
                outputs: P::Output::DIM,
                states: P::State::DIM,
            }
        }
    }
    plant.visit(Widths)
}

/// Refuse a condition whose reference its plant cannot follow
/// ([`Plant::reference_problem`](crate::plant::Plant::reference_problem)).
pub fn check_reference<S: PlantSet>(condition: &Condition<S>) -> Result<(), ConfigError> {
    if condition.env.reference == Signal::Zero {
        return Ok(());
    }
    match condition.plant.reference_problem() {
        None => Ok(()),
        Some(reason) => Err(ConfigError::Malformed {
            what: Field::named("condition for this plant"),
            text: "a reference".to_string(),
            reason,
        }),
    }
}

/// Refuse a law whose own fastest mode ([`Controller::fastest_rate`](crate::control::Controller::fastest_rate))
/// the step does not resolve, `|λ|·dt >` [`MAX_RATE_STEP`] (conventions §1.9): its runs would
/// diverge by the integrator's instability, not the law's. A rate that is not known passes.
fn check_law_resolved<S: PlantSet>(
    controller: &AnyController<S>,
    config: &SimConfig,
) -> Result<(), ConfigError> {
    let Some(rate) = controller.law().fastest_rate() else {
        return Ok(());
    };
    if rate * config.dt <= MAX_RATE_STEP {
        return Ok(());
    }
    Err(ConfigError::OutOfRange {
        name: Field::named(format!("{} fastest mode", controller.name())),
        value: rate,
        allowed: format!(
            "the step does not resolve this law: its own dynamics must move at most \
             |λ| = {} rad/s for dt = {} s (|λ|·dt ≤ {MAX_RATE_STEP}): try dt ≤ {} s, or change \
             its parameters",
            format_number(MAX_RATE_STEP / config.dt),
            format_number(config.dt),
            format_number(largest_step(rate)),
        ),
    })
}

/// How many steps of a run's start [`check_start_resolved`] simulates.
pub const START_STEPS: f64 = 1000.0;

/// Refuse a law whose rate is not known in advance ([`Controller::fastest_rate`] `None`) and
/// whose run from `initial` under `condition` diverges within its first [`START_STEPS`] steps
/// while its own states move faster at the start than the step resolves
/// ([`starting_rate`](crate::control::starting_rate), `|λ|·dt >` [`MAX_RATE_STEP`]): from the
/// circle of radius 5 and with the plant's input bounded by the saturation, only an
/// integrator made unstable by too long a step diverges that fast, and its runs would
/// describe the step, not the law (conventions §1.9). A law without states, or one that
/// diverges while its start is resolved, is left to its runs.
///
/// [`Controller::fastest_rate`]: crate::control::Controller::fastest_rate
pub fn check_start_resolved<S: PlantSet>(
    controller: &AnyController<S>,
    condition: &Condition<S>,
    initial: InitialPoint,
    config: &SimConfig,
) -> Result<(), ConfigError> {
    let law = controller.law();
    if law.fastest_rate().is_some() || law.state_count() == 0 {
        return Ok(());
    }
    let start = SimConfig {
        horizon: config.horizon.min(START_STEPS * config.dt),
        early_stop: false,
        give_up_after: f64::INFINITY,
        ..*config
    };
    let run = law.simulate_batch(
        controller.integrator(),
        &condition.plant,
        &condition.env,
        &start,
        &[initial],
        &[0],
    );
    let Some(Outcome::Diverged { at }) = run.first().map(|r| r.outcome) else {
        return Ok(());
    };
    let Some(rate) = law.starting_rate(&initial_outputs(&condition.plant, initial)) else {
        return Ok(());
    };
    if rate * config.dt <= MAX_RATE_STEP {
        return Ok(());
    }
    Err(ConfigError::OutOfRange {
        name: Field::named(format!("{} fastest mode", controller.name())),
        value: rate,
        allowed: format!(
            "the step does not resolve this loop: its run from {} diverges at t = {} s, and \
             the law's own states move at |λ| = {} rad/s at its start, more than {} for \
             dt = {} s (|λ|·dt ≤ {MAX_RATE_STEP}): try dt ≤ {} s",
            point_text(initial.as_slice()),
            format_number(at),
            format_number(rate),
            format_number(MAX_RATE_STEP / config.dt),
            format_number(config.dt),
            format_number(largest_step(rate)),
        ),
    })
}

/// The plant's outputs at the start of a run from `x0`, as many as the plant has.
fn initial_outputs<S: PlantSet>(plant: &S, x0: InitialPoint) -> Vec<f64> {
    struct Start(InitialPoint);
    impl PlantVisitor for Start {
        type Output = Vec<f64>;
        fn visit<P: Plant + 'static>(self, plant: &P) -> Vec<f64> {
            let y = plant.outputs(&plant.initial_state(self.0.as_slice()));
            y.as_slice()[..plant.output_count()].to_vec()
        }
    }
    plant.visit(Start(x0))
}

/// The largest step that resolves a mode of rate `rate`, to three significant digits and
/// rounded down where rounding to nearest would not pass the check (`0` for a rate that no
/// step resolves).
fn largest_step(rate: f64) -> f64 {
    let exact = MAX_RATE_STEP / rate;
    if !(exact.is_finite() && exact > 0.0) {
        return 0.0;
    }
    let three_digits = |x: f64| format!("{x:.2e}").parse::<f64>().unwrap_or(x);
    let nearest = three_digits(exact);
    if nearest * rate <= MAX_RATE_STEP {
        return nearest;
    }
    let unit = 10f64.powi(nearest.log10().floor() as i32 - 2);
    let below = three_digits(nearest - unit);
    if below > 0.0 && below * rate <= MAX_RATE_STEP {
        below
    } else {
        exact
    }
}

/// The bytes one run of `controller` holds under the sensor and controller conditions `env`
/// on a plant whose delay line stores `outputs` components ([`delayed_width`]), whose
/// response is recorded when `recorded` (the step-response figures).
fn run_bytes<S: PlantSet>(
    controller: &AnyController<S>,
    config: &SimConfig,
    (env, outputs): (&crate::sim::Environment, usize),
    recorded: bool,
) -> f64 {
    let landings = env.landing_period(law_shape(controller).0);
    let line = if env.delay > 0.0 {
        let point = point_bytes(outputs);
        (DelayLine::capacity_for(env.delay, config.dt, config.horizon, landings) * point) as f64
    } else {
        0.0
    };
    // a step response keeps the time and the position of every step
    let steps = run_steps(controller, config) + env.scheduled_instants(config.horizon);
    let recording = if recorded {
        recorded_rows(steps, 1) * 2.0 * std::mem::size_of::<f64>() as f64 * RECORDING_MARGIN
    } else {
        0.0
    };
    line + recording
}

/// The margin on a recording's bytes: the slack of the allocator and of the vectors' growth
/// beyond the rows reserved for them, measured at under 3 % of a long recording.
pub const RECORDING_MARGIN: f64 = 1.0625;

/// The bytes one kept sample of a recording holds (a [`crate::sim::Trajectory`] row): the
/// time, `(q1, q2)`, the command, the applied input, the plant's `plant_states` (as the step
/// loop holds them) and the law's `law_states`.
pub fn sample_bytes(plant_states: usize, law_states: usize) -> f64 {
    ((5 + plant_states + law_states) * std::mem::size_of::<f64>()) as f64
}

/// How many states a run on `plant` records per sample: its state as the step loop holds it
/// (a linear plant's size, which may exceed its order).
pub fn recorded_plant_states<S: PlantSet>(plant: &S) -> usize {
    step_loop_widths(plant).states
}

/// The samples a recording of a run of `steps` steps keeps at every `every`-th step: those, the
/// initial one and the last.
pub fn recorded_rows(steps: f64, every: u64) -> f64 {
    (steps / every.max(1) as f64).ceil() + 2.0
}

/// The most bytes one run's record holds from its end until the study's output is written:
/// the run's result, its JSON record, and that record as text and as a tree of values (a
/// shard parses its JSON once more). The text of a record is at most 24 keys of at most
/// 24-character numbers, each on a line indented at most 12 spaces (about 1.5 KiB, the
/// step-response figures' 9 keys included), and a parsed key and value take about 100
/// bytes: 2 KiB for the text, twice over (written, then written again by a shard), and
/// 3 KiB for the tree.
pub fn result_bytes_per_run() -> f64 {
    (std::mem::size_of::<RunResult>() + std::mem::size_of::<RunRecord>()) as f64
        + 2.0 * 2048.0
        + 3072.0
}

/// How many runs are in flight at once: a lane group per worker thread.
fn runs_in_flight() -> f64 {
    (rayon::current_num_threads() * LANES) as f64
}

/// The bytes the delay lines of the runs in flight hold at once, each run delayed by at most
/// `delay` (a law without restarts: the searches' and samples' conditions) and storing
/// `outputs` components per point ([`delayed_width`]).
pub fn delay_lines_in_flight(delay: f64, outputs: usize, config: &SimConfig) -> f64 {
    let line =
        DelayLine::capacity_for(delay, config.dt, config.horizon, None) * point_bytes(outputs);
    line as f64 * runs_in_flight()
}

impl<S: PlantSet> Study<S> {
    /// The study's cost, after checking that it can run: every initial point fits every
    /// condition's plant ([`check_initial_conditions`](super::check_initial_conditions)), no
    /// two controllers share a name ([`check_distinct_names`]), the step resolves every plant
    /// ([`check_plant_resolved`]), every plant follows the reference its condition asks for
    /// ([`check_reference`]), every law reads only outputs the plants have
    /// ([`check_reads`]), no run would take more than [`MAX_STEPS`] steps and the step
    /// resolves every law ([`check_run`]; for a law whose rate is not known in advance, the
    /// first steps of its first run, [`check_start_resolved`]). Mirror images are not
    /// simulated, so they cost nothing.
    pub fn work(&self) -> Result<Work, ConfigError> {
        // the checks of [`check_plant_runs`], each where it blames what the study gives
        for condition in &self.conditions {
            let dimension = condition.plant.initial_dimension();
            super::check_initial_conditions(&self.initial, dimension, &self.config)?;
        }
        check_distinct_names(&self.controllers)?;
        for condition in &self.conditions {
            check_reference(condition)?;
            check_plant_resolved(&condition.plant, &self.config)?;
        }
        let mut steps = 0.0;
        let mut largest_run: f64 = 0.0;
        let mut runs = 0.0;
        for controller in &self.controllers {
            for condition in &self.conditions {
                check_reads(controller, &condition.plant)?;
                check_sampling(controller, &condition.env, &self.config)?;
            }
            let per_run = check_run(controller, &self.config)?;
            if let (Some(condition), Some(&initial)) =
                (self.conditions.first(), self.initial.first())
            {
                check_start_resolved(controller, condition, initial, &self.config)?;
            }
            for condition in &self.conditions {
                let (_, simulated) =
                    plan_runs(condition, controller, &self.initial, self.mirror_pairs);
                let count = simulated.len() as f64;
                let env = sampled_env(controller, &condition.env);
                steps += count * (per_run + env.scheduled_instants(self.config.horizon));
                runs += count;
                let recorded = matches!(condition.env.reference, Signal::Step { .. });
                largest_run = largest_run.max(run_bytes(
                    controller,
                    &self.config,
                    (&env, delayed_width(&condition.plant)),
                    recorded,
                ));
            }
        }
        Ok(Work {
            steps,
            peak_bytes: largest_run * runs.min(runs_in_flight())
                + self.run_count() as f64 * result_bytes_per_run(),
        })
    }
}

/// The cost of one trajectory of `controller` (`simulate`), after [`check_run`], keeping
/// nothing of it.
pub fn single_run<S: PlantSet>(
    controller: &AnyController<S>,
    config: &SimConfig,
) -> Result<Work, ConfigError> {
    Ok(Work {
        steps: check_run(controller, config)?,
        peak_bytes: 0.0,
    })
}

/// The cost of one trajectory of `controller` on `plant`, after [`check_run`], that holds
/// `rows` samples at once ([`recorded_rows`]; `simulate`'s JSON holds every kept sample until
/// it is written, its figures one in a stride).
pub fn recorded_run<S: PlantSet>(
    plant: &S,
    controller: &AnyController<S>,
    config: &SimConfig,
    rows: f64,
) -> Result<Work, ConfigError> {
    let bytes = sample_bytes(recorded_plant_states(plant), law_shape(controller).1);
    Ok(Work {
        steps: check_run(controller, config)?,
        peak_bytes: rows * bytes * RECORDING_MARGIN,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;
    use crate::experiment::suite::TestId;
    use crate::sensor::POINT_BYTES;
    use crate::setup::{build_controllers, Override};

    #[test]
    fn restart_landings_count_and_huge_counts_are_refused() {
        let config = SimConfig::default();
        let nominal = ControllerId::TrapDoor.build_nominal().unwrap();
        let period = FRAC_PI_2_SQRT7;
        assert_eq!(
            run_steps(&nominal, &config),
            200_000.0 + (200.0 / period).floor()
        );
        let stiff: Override = "trap-door.K=1e16".parse().unwrap();
        let law = build_controllers(&[ControllerId::TrapDoor], &[stiff])
            .unwrap()
            .remove(0);
        let error = check_run(&law, &config).unwrap_err().to_string();
        assert!(error.contains("trap-door restart period"), "{error}");
        assert!(Study::nominal(vec![law], config).work().is_err());
    }

    const FRAC_PI_2_SQRT7: f64 = std::f64::consts::FRAC_PI_2 * 2.6457513110645907;

    #[test]
    fn delay_lines_and_limits_are_estimated() {
        let pd = vec![ControllerId::Pd.build_nominal().unwrap()];
        let config = SimConfig::new(1e-5, 200.0).unwrap();
        let study = TestId::Delay
            .study(pd)
            .config(config)
            .values(&[100.0])
            .build()
            .unwrap();
        let work = study.work().unwrap();
        // a 100 s window of 1e-5 s steps, 40-byte points, ten runs at most in flight
        let per_run = (1e7 + 8.0) * POINT_BYTES as f64;
        // and every one of the 20 runs' results until the JSON is written
        assert_eq!(
            work.peak_bytes,
            per_run * 10f64.min(runs_in_flight()) + 20.0 * result_bytes_per_run()
        );
        let tight = WorkLimits {
            max_bytes: per_run,
            ..WorkLimits::default()
        };
        let error = tight.check(&work).unwrap_err().to_string();
        assert!(error.contains("with max_memory"), "{error}");
        let steps = WorkLimits {
            max_steps: 1e6,
            ..WorkLimits::default()
        };
        let error = steps.check(&work).unwrap_err().to_string();
        assert!(
            error.contains("2e8 RK4 steps") && error.contains("with max_steps"),
            "{error}"
        );
    }
}
