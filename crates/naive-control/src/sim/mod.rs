//! The driver: the closed loop's right-hand side, fixed-step RK4, restart instants, divergence
//! and the per-run metrics. It owns no physics: plant, sensor, controller and actuator are
//! passed in, and the loop is generic over plant and controller so every combination is
//! compiled to its own allocation-free step loop.
//!
//! **Integration** (SPEC §1). Classical RK4 on the joint state `(plant, controller, energy)`
//! with a fixed step `dt` on the grid `t_n = n·dt`; the plant's state and the controller's own
//! states advance together, and the energy `∫ sat(u)² dt` is a quadrature state of the same
//! order. A restart instant of a time-varying law that falls inside a step splits that step in
//! two, so the integrator lands exactly on it; the grid itself is unchanged. The last step is
//! shortened to land on the horizon.

mod environment;
mod outcome;
mod signal;
mod trajectory;

pub use crate::base::StateVector;
pub use environment::Environment;
pub use outcome::{Outcome, RunResult};
pub use signal::Signal;
pub use trajectory::{Row, Trajectory, TrajectoryRecorder};

use crate::actuator::ActuatorMemory;
use crate::base::{Measurement, Sensing};
use crate::control::Controller;
use crate::error::ConfigError;
use crate::metrics::{ChatterCounter, SettlingTracker};
use crate::params::format_number;
use crate::plant::{minimum_time_to_origin, Plant};

/// How often (in grid steps) the reachability stop is checked; checking later only stops later.
const REACH_CHECK_EVERY: u64 = 64;
use crate::sensor::{measure, DelayLine, NoiseSource};

/// Settings of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// integration step (default: `1e-3` s)
    pub dt: f64,
    /// simulated time (default: `200` s)
    pub horizon: f64,
    /// radius of the settling circle in the `(q1, q2)` plane (default: `0.01`)
    pub settle_radius: f64,
    /// an AST later than this fraction of the horizon counts as not settled (default: `0.9`)
    pub late_fraction: f64,
    /// a plant state beyond this norm has diverged (default: `1e6`)
    pub divergence_norm: f64,
    /// chattering is counted from this time on (default: `1` s)
    pub chatter_from: f64,
    /// Stop a run once it is at rest deep inside the settling circle (default: `true`).
    ///
    /// **Rule.** At a grid point where the body is inside the settling circle, every plant
    /// state is within `quiet_ratio · settle_radius` of zero, the law reports itself quiescent
    /// ([`Controller::is_quiescent`]: its own states small, its gains stabilising), a
    /// rate limiter's held output is as small, and — under a measurement delay — all this has
    /// held for at least the delay (so the controller sees only the quiet past), the run stops:
    /// nothing after that instant can move the last inward crossing. Never under noise,
    /// backlash, a dead zone or a relay ([`Environment::allows_early_stop`]). The test
    /// `early_stop_gives_the_full_horizon_ast` checks that every nominal run gives bit-for-bit
    /// the same outcome and AST with and without the rule. Chattering is then rated over
    /// `[1 s, end of run]`.
    ///
    /// The same switch stops a run found outside the circle after `late_fraction` of the
    /// horizon: any later entry would count as not settled, so the outcome is already decided;
    /// and, on a pure double integrator ([`Plant::control_authority`]), a run that even the
    /// minimum-time law could not bring into the circle before that time.
    pub early_stop: bool,
    /// see `early_stop` (default: `1e-2`)
    pub quiet_ratio: f64,
    /// For searches (the tuner): a run still outside the settling circle at this time stops and
    /// counts as not settled, since its AST, if it ever settled, would be later than this
    /// (default: infinity, i.e. off). Studies never set it.
    pub give_up_after: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            dt: 1e-3,
            horizon: 200.0,
            settle_radius: 0.01,
            late_fraction: 0.9,
            divergence_norm: 1e6,
            chatter_from: 1.0,
            early_stop: true,
            quiet_ratio: 1e-2,
            give_up_after: f64::INFINITY,
        }
    }
}

/// The largest number of steps a run may take (keeps a mistyped `--dt` from hanging).
pub const MAX_STEPS: f64 = 2e9;

impl SimConfig {
    /// The default settings with step `dt` and horizon `horizon`, validated.
    pub fn new(dt: f64, horizon: f64) -> Result<Self, ConfigError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: "dt".into(),
                value: dt,
                allowed: "(0, inf) seconds".into(),
            });
        }
        if !(horizon.is_finite() && horizon > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: "horizon".into(),
                value: horizon,
                allowed: "(0, inf) seconds".into(),
            });
        }
        if dt > horizon {
            return Err(ConfigError::OutOfRange {
                name: "dt".into(),
                value: dt,
                allowed: format!("at most the horizon ({horizon} s)"),
            });
        }
        if horizon / dt > MAX_STEPS {
            // Blame whichever of the two was moved off its default in the direction of more
            // steps: a long horizon, or else a short step.
            let err = if horizon > SimConfig::default().horizon {
                ConfigError::OutOfRange {
                    name: "horizon".into(),
                    value: horizon,
                    allowed: format!(
                        "at most {} steps of dt = {} s per run, i.e. at most {} s",
                        format_number(MAX_STEPS),
                        format_number(dt),
                        format_number(dt * MAX_STEPS)
                    ),
                }
            } else {
                ConfigError::OutOfRange {
                    name: "dt".into(),
                    value: dt,
                    allowed: format!(
                        "at least horizon/{} = {} s (at most {} steps per run)",
                        format_number(MAX_STEPS),
                        format_number(horizon / MAX_STEPS),
                        format_number(MAX_STEPS)
                    ),
                }
            };
            return Err(err);
        }
        Ok(SimConfig {
            dt,
            horizon,
            ..SimConfig::default()
        })
    }
}

/// One sample of a trajectory, handed to an [`Observer`] at every integration point.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// which run of a batch (0 for a single run)
    pub lane: usize,
    /// time, s
    pub t: f64,
    /// the body's `(q1, q2)`
    pub body: [f64; 2],
    /// the full plant state
    pub plant: &'a [f64],
    /// the controller's states
    pub controller: &'a [f64],
    /// the command `u`
    pub command: f64,
    /// the applied input `sat(u)`
    pub applied: f64,
}

/// Receives the samples of a run (trajectory recording, plots). Studies use [`NoObserver`],
/// which compiles away.
pub trait Observer {
    /// Whether the driver should produce samples at all.
    const ACTIVE: bool;
    /// One sample.
    fn record(&mut self, sample: &Sample<'_>);
}

/// An observer that records nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn record(&mut self, _sample: &Sample<'_>) {}
}

/// The joint state integrated by RK4.
#[derive(Debug, Clone, Copy)]
struct Joint<PS, CS> {
    plant: PS,
    law: CS,
    energy: f64,
}

impl<PS: StateVector, CS: StateVector> Joint<PS, CS> {
    #[inline(always)]
    fn zero() -> Self {
        Joint {
            plant: PS::zero(),
            law: CS::zero(),
            energy: 0.0,
        }
    }

    #[inline(always)]
    fn add_scaled(&self, h: f64, k: &Self) -> Self {
        Joint {
            plant: self.plant.add_scaled(h, &k.plant),
            law: self.law.add_scaled(h, &k.law),
            energy: self.energy + h * k.energy,
        }
    }

    /// The RK4 update with `sixth = h/6` computed once per step.
    #[inline(always)]
    fn rk4_update(&self, sixth: f64, k1: &Self, k2: &Self, k3: &Self, k4: &Self) -> Self {
        Joint {
            plant: self
                .plant
                .rk4_update(sixth, &k1.plant, &k2.plant, &k3.plant, &k4.plant),
            law: self
                .law
                .rk4_update(sixth, &k1.law, &k2.law, &k3.law, &k4.law),
            energy: self.energy + sixth * (k1.energy + 2.0 * (k2.energy + k3.energy) + k4.energy),
        }
    }

    #[inline(always)]
    fn is_finite(&self) -> bool {
        self.plant.is_finite() && self.law.is_finite() && self.energy.is_finite()
    }
}

/// Everything one run of a batch carries through the step loop.
struct Lane<PS, CS> {
    x: Joint<PS, CS>,
    active: bool,
    settling: SettlingTracker,
    chatter: ChatterCounter,
    peak_applied: f64,
    peak_command: f64,
    steps: u64,
    diverged_at: Option<f64>,
    end_time: f64,
    /// the stateful actuator blocks, and their output held over the current step
    memory: ActuatorMemory,
    held: f64,
    last_update: f64,
    history: Option<DelayLine>,
    /// the delay line's read at `delayed_at` (the current instant once a step has been taken)
    delayed: [f64; 2],
    delayed_at: Option<f64>,
    noise: Option<NoiseSource>,
    held_noise: [f64; 2],
    quiet_since: Option<f64>,
    /// peak `|q1 − r|` over the last 20 % of the horizon
    steady_error: f64,
}

/// What settling is judged on: the body's `(q1, q2)`, or `(q1 − r, q2 − ṙ)` when a reference
/// drives the loop (SPEC §3).
#[inline(always)]
fn tracking_error<P: Plant, C: Controller, const IDEAL: bool, const DRIVEN: bool>(
    closed_loop: &ClosedLoop<'_, P, C, IDEAL, DRIVEN>,
    body: [f64; 2],
    t: f64,
) -> [f64; 2] {
    if !closed_loop.driven() {
        return body;
    }
    let r = &closed_loop.env.reference;
    [body[0] - r.value(t), body[1] - r.rate(t)]
}

/// The share of the horizon at its end over which the steady-state error is measured.
pub const STEADY_STATE_SHARE: f64 = 0.2;

/// The closed loop's right-hand side. `IDEAL` compiles a loop with an ideal sensor and
/// actuator (no delay, noise or input nonlinearity), whose checks for them vanish; an ideal
/// loop is driven by a disturbance or a reference exactly when `DRIVEN`, so the nominal loop
/// carries no trace of the signals. A non-ideal loop (`DRIVEN` unused) reads `driven`.
struct ClosedLoop<'a, P, C, const IDEAL: bool, const DRIVEN: bool> {
    plant: &'a P,
    law: &'a C,
    env: &'a Environment,
    sensing: Sensing,
    memory: bool,
    noisy: bool,
    /// whether a disturbance or a reference drives a non-ideal loop
    driven: bool,
}

/// The disturbance and the reference at one instant (zero unless the loop is driven).
#[derive(Debug, Clone, Copy, Default)]
struct Exogenous {
    disturbance: f64,
    reference: f64,
}

impl<P: Plant, C: Controller, const IDEAL: bool, const DRIVEN: bool>
    ClosedLoop<'_, P, C, IDEAL, DRIVEN>
{
    /// Whether a disturbance or a reference drives the loop.
    #[inline(always)]
    fn driven(&self) -> bool {
        if IDEAL {
            DRIVEN
        } else {
            self.driven
        }
    }

    /// The controller's measurement at time `t` with the plant in state `plant_state`.
    #[inline(always)]
    fn measure(
        &self,
        history: &Option<DelayLine>,
        held_noise: [f64; 2],
        t: f64,
        plant_state: &P::State,
    ) -> Measurement {
        let delayed = match history {
            Some(line) if !IDEAL => line.delayed(t),
            _ => [0.0; 2],
        };
        let exogenous = self.exogenous(t);
        self.measure_from(
            history.is_some(),
            delayed,
            held_noise,
            exogenous,
            plant_state,
        )
    }

    /// The disturbance and the reference at time `t`.
    #[inline(always)]
    fn exogenous(&self, t: f64) -> Exogenous {
        if !self.driven() {
            return Exogenous::default();
        }
        Exogenous {
            disturbance: self.env.disturbance.value(t),
            reference: self.env.reference.value(t),
        }
    }

    /// The controller's measurement given the delay line's read `delayed` at this instant
    /// (used only when `has_delay`): RK4's second and third stages share one read, and a
    /// step's last stage shares its read with the next step's first.
    #[inline(always)]
    fn measure_from(
        &self,
        has_delay: bool,
        delayed: [f64; 2],
        held_noise: [f64; 2],
        exogenous: Exogenous,
        plant_state: &P::State,
    ) -> Measurement {
        if IDEAL {
            let mut body = self.plant.body(plant_state);
            if DRIVEN {
                body[0] -= exogenous.reference;
            }
            return measure(self.sensing, body);
        }
        let mut body = if has_delay {
            delayed
        } else {
            self.plant.body(plant_state)
        };
        if self.noisy {
            body[0] += held_noise[0];
            body[1] += held_noise[1];
        }
        if self.driven() {
            body[0] -= exogenous.reference;
        }
        measure(self.sensing, body)
    }

    /// `dx/dt` for the command's law-state rate `law_rate` and the force `applied`.
    #[inline(always)]
    fn derivative(
        &self,
        x: &Joint<P::State, C::State>,
        law_rate: C::State,
        applied: f64,
        exogenous: Exogenous,
    ) -> Joint<P::State, C::State> {
        let force = if self.driven() {
            applied + exogenous.disturbance
        } else {
            applied
        };
        Joint {
            plant: self.plant.derivative(&x.plant, force),
            law: law_rate,
            energy: applied * applied,
        }
    }

    /// An RK4 stage after the first, `delayed` the delay line's read for its instant: the
    /// actuator's memory (if any) is held.
    #[inline(always)]
    fn stage(
        &self,
        lane: &Lane<P::State, C::State>,
        tau: f64,
        delayed: [f64; 2],
        exogenous: Exogenous,
        x: &Joint<P::State, C::State>,
    ) -> Joint<P::State, C::State> {
        let y = self.measure_from(
            lane.history.is_some(),
            delayed,
            lane.held_noise,
            exogenous,
            &x.plant,
        );
        let (command, law_rate) = self.law.evaluate(tau, &x.law, &y);
        let signal = if self.memory { lane.held } else { command };
        self.derivative(x, law_rate, self.force(signal), exogenous)
    }

    /// The actuator chain and the unit saturation.
    #[inline(always)]
    fn force(&self, signal: f64) -> f64 {
        if IDEAL {
            crate::actuator::unit_saturation(signal)
        } else {
            self.env.actuator.apply(signal)
        }
    }
}

/// Simulate one run of `law` on `plant` from `(q10, q20)` under nominal conditions.
pub fn simulate<P: Plant, C: Controller, O: Observer>(
    plant: &P,
    law: &C,
    config: &SimConfig,
    initial: [f64; 2],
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
    initial: [f64; 2],
    run_index: u64,
    observer: &mut O,
) -> RunResult {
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
    initial: [[f64; 2]; L],
    run_index: [u64; L],
    observer: &mut O,
) -> [RunResult; L] {
    // Recorded runs (figures) take the general path when driven, so that the driven loop is
    // compiled only for studies; its results are the same (tested).
    match (env.is_ideal(), env.has_no_signals()) {
        (true, true) => simulate_lanes_in::<P, C, O, L, true, false>(
            plant, law, config, env, initial, run_index, observer,
        ),
        (true, false) if !O::ACTIVE => simulate_lanes_in::<P, C, O, L, true, true>(
            plant, law, config, env, initial, run_index, observer,
        ),
        _ => simulate_lanes_in::<P, C, O, L, false, false>(
            plant, law, config, env, initial, run_index, observer,
        ),
    }
}

/// [`simulate_lanes`], compiled for an ideal environment (undriven or driven) or a non-ideal one.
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
    config: &SimConfig,
    env: &Environment,
    initial: [[f64; 2]; L],
    run_index: [u64; L],
    observer: &mut O,
) -> [RunResult; L] {
    let sensing = law.sensing();
    let closed_loop = ClosedLoop::<P, C, IDEAL, DRIVEN> {
        plant,
        law,
        env,
        sensing,
        memory: !IDEAL && env.actuator.has_memory(),
        noisy: !IDEAL && env.noise_sigma > 0.0,
        driven: !IDEAL && !env.has_no_signals(),
    };
    let dt = config.dt;
    let horizon = config.horizon;
    let period = law.restart_period();
    let mut lanes: [Lane<P::State, C::State>; L] = std::array::from_fn(|l| {
        let plant0 = plant.initial_state(initial[l][0], initial[l][1]);
        let history =
            (!IDEAL && env.delay > 0.0).then(|| DelayLine::new(env.delay, dt, horizon, period));
        let noise = (!IDEAL && env.noise_sigma > 0.0)
            .then(|| NoiseSource::new(env.noise_sigma, env.seed, run_index[l]).ok())
            .flatten();
        let mut lane = Lane {
            x: Joint {
                plant: plant0,
                law: C::State::zero(),
                energy: 0.0,
            },
            active: true,
            settling: SettlingTracker::new(
                config.settle_radius,
                tracking_error(&closed_loop, plant.body(&plant0), 0.0),
            ),
            steady_error: 0.0,
            chatter: ChatterCounter::new(config.chatter_from),
            peak_applied: 0.0,
            peak_command: 0.0,
            steps: 0,
            diverged_at: None,
            end_time: horizon,
            memory: ActuatorMemory::default(),
            held: 0.0,
            last_update: 0.0,
            history,
            delayed: [0.0; 2],
            delayed_at: None,
            noise,
            held_noise: [0.0, 0.0],
            quiet_since: None,
        };
        if let Some(noise) = lane.noise.as_mut() {
            lane.held_noise = noise.sample();
        }
        let y0 = closed_loop.measure(&lane.history, lane.held_noise, 0.0, &plant0);
        lane.x.law = law.initial_state(&y0);
        lane
    });

    let grid_points = (horizon / dt - 1e-9).ceil() as u64;
    // Two instants closer than this are the same instant (rounding of n·dt against k·t_f).
    let same_instant = dt * 1e-6;
    let mut restarts: u64 = 0;
    let mut cycle_start = 0.0;
    let mut next_restart = period.unwrap_or(f64::INFINITY);
    let divergence2 = config.divergence_norm * config.divergence_norm;
    let quiet = config.quiet_ratio * config.settle_radius;
    let early_stop = config.early_stop && env.allows_early_stop();
    let late_time = config.late_fraction * horizon;
    // Reachability stop: no input within the unit saturation can bring a pure double
    // integrator to the settling circle sooner than the minimum-time solution allows, so a run
    // that cannot get there before the late time cannot settle. `reach_slack` bounds the
    // minimum time from any point of the circle to the origin (triangle inequality of minimum
    // time), so the test is conservative.
    // A driven run's steady-state error needs the whole horizon: no stop decides it early.
    let decisive_stops = config.early_stop && env.has_no_signals();
    let steady_from = (1.0 - STEADY_STATE_SHARE) * horizon;
    let authority = if decisive_stops {
        plant.control_authority()
    } else {
        None
    };
    let reach_slack = authority.map_or(0.0, |a| {
        let r = config.settle_radius;
        r / a + 2.0 * (r / a + r * r / (2.0 * a * a)).sqrt()
    });

    let mut k1 = [Joint::<P::State, C::State>::zero(); L];
    let mut k2 = k1;
    let mut k3 = k1;
    let mut k4 = k1;
    let mut n: u64 = 0;
    let mut t = 0.0;
    let mut first_step = true;
    let mut exogenous_start = closed_loop.exogenous(0.0);
    while n < grid_points && lanes.iter().any(|lane| lane.active) {
        let grid_next = if n + 1 >= grid_points {
            horizon
        } else {
            (n + 1) as f64 * dt
        };
        let (t_next, lands_on_grid, restarts_after) = if next_restart < grid_next - same_instant {
            (next_restart, false, true)
        } else if next_restart <= grid_next + same_instant {
            (grid_next, true, true)
        } else {
            (grid_next, true, false)
        };
        let h = t_next - t;
        let tau = t - cycle_start;
        // The exogenous signals at the stages' instants, once per step for every lane (the
        // step's start is the previous step's end).
        let exogenous_mid = closed_loop.exogenous(t + 0.5 * h);
        let exogenous_end = closed_loop.exogenous(t_next);

        // Stage 1: the command at the step's start drives the actuator's memory, the metrics
        // sample it, and the delay line records the body.
        for (l, lane) in lanes.iter_mut().enumerate() {
            if !lane.active {
                continue;
            }
            if !IDEAL && !first_step {
                if let Some(noise) = lane.noise.as_mut() {
                    lane.held_noise = noise.sample();
                }
            }
            if let (false, Some(line)) = (IDEAL, lane.history.as_ref()) {
                if lane.delayed_at != Some(t) {
                    lane.delayed = line.delayed(t);
                }
            }
            let y = closed_loop.measure_from(
                lane.history.is_some(),
                lane.delayed,
                lane.held_noise,
                exogenous_start,
                &lane.x.plant,
            );
            let (command, law_rate) = law.evaluate(tau, &lane.x.law, &y);
            let signal = if closed_loop.memory {
                lane.held = env
                    .actuator
                    .update(&mut lane.memory, command, t - lane.last_update);
                lane.last_update = t;
                lane.held
            } else {
                command
            };
            let applied = closed_loop.force(signal);
            k1[l] = closed_loop.derivative(&lane.x, law_rate, applied, exogenous_start);
            if let (false, Some(line)) = (IDEAL, lane.history.as_mut()) {
                line.push(t, plant.body(&lane.x.plant), plant.body(&k1[l].plant));
            }
            if O::ACTIVE {
                observer.record(&Sample {
                    lane: l,
                    t,
                    body: plant.body(&lane.x.plant),
                    plant: lane.x.plant.as_slice(),
                    controller: lane.x.law.as_slice(),
                    command,
                    applied,
                });
            }
            lane.chatter.sample(t, applied);
            lane.peak_applied = lane.peak_applied.max(applied.abs());
            lane.peak_command = lane.peak_command.max(command.abs());
        }
        first_step = false;
        let half = 0.5 * h;
        let sixth = h / 6.0;
        // A step that ends on a restart ends its cycle exactly at the period: `k·t_f` and
        // `(k+1)·t_f` rounded separately can differ by one ulp more than `t_f`, which would
        // show the last stage the law's shut-off branch instead of its left limit.
        let tau_end = match period {
            Some(period) if restarts_after => period,
            _ => tau + h,
        };
        // The delay line's reads at mid-step and at the step's end, once per step.
        let mut delayed_mid = [[0.0; 2]; L];
        let mut delayed_end = [[0.0; 2]; L];
        if !IDEAL {
            for (l, lane) in lanes.iter().enumerate() {
                if let (true, Some(line)) = (lane.active, lane.history.as_ref()) {
                    delayed_mid[l] = line.delayed(t + half);
                    delayed_end[l] = line.delayed(t_next);
                }
            }
        }
        for (l, lane) in lanes.iter().enumerate() {
            if lane.active {
                k2[l] = closed_loop.stage(
                    lane,
                    tau + half,
                    delayed_mid[l],
                    exogenous_mid,
                    &lane.x.add_scaled(half, &k1[l]),
                );
            }
        }
        for (l, lane) in lanes.iter().enumerate() {
            if lane.active {
                k3[l] = closed_loop.stage(
                    lane,
                    tau + half,
                    delayed_mid[l],
                    exogenous_mid,
                    &lane.x.add_scaled(half, &k2[l]),
                );
            }
        }
        for (l, lane) in lanes.iter().enumerate() {
            if lane.active {
                k4[l] = closed_loop.stage(
                    lane,
                    tau_end,
                    delayed_end[l],
                    exogenous_end,
                    &lane.x.add_scaled(h, &k3[l]),
                );
            }
        }

        for (l, lane) in lanes.iter_mut().enumerate() {
            if !lane.active {
                continue;
            }
            let next = lane.x.rk4_update(sixth, &k1[l], &k2[l], &k3[l], &k4[l]);
            lane.steps += 1;
            lane.delayed = delayed_end[l];
            lane.delayed_at = Some(t_next);
            let plant_norm2: f64 = next.plant.as_slice().iter().map(|v| v * v).sum();
            if !next.is_finite() || plant_norm2 > divergence2 {
                lane.diverged_at = Some(t_next);
                lane.end_time = t_next;
                lane.active = false;
                lane.x = next;
                continue;
            }
            let body_next = plant.body(&next.plant);
            lane.settling.step(
                t,
                tracking_error(&closed_loop, plant.body(&lane.x.plant), t),
                lane.x.energy,
                t_next,
                tracking_error(&closed_loop, body_next, t_next),
                next.energy,
            );
            if closed_loop.driven() && lands_on_grid && t_next >= steady_from {
                let error = (body_next[0] - exogenous_end.reference).abs();
                lane.steady_error = lane.steady_error.max(error);
            }
            lane.x = next;
            if restarts_after {
                let y = closed_loop.measure_from(
                    lane.history.is_some(),
                    lane.delayed,
                    lane.held_noise,
                    exogenous_end,
                    &lane.x.plant,
                );
                lane.x.law = law.restart(&lane.x.law, &y);
            }
            // Outside the circle after the late fraction of the horizon, the run can no longer
            // settle (a later entry counts as not settled): nothing after this changes the
            // outcome, which is decided here exactly as at the horizon.
            if lands_on_grid
                && lane.settling.entry().is_none()
                && ((decisive_stops && t_next >= late_time) || t_next >= config.give_up_after)
            {
                lane.active = false;
                lane.end_time = t_next;
                continue;
            }
            if let (Some(a), true) = (
                authority,
                lands_on_grid && n.is_multiple_of(REACH_CHECK_EVERY),
            ) {
                if lane.settling.entry().is_none()
                    && t_next + minimum_time_to_origin(body_next, a) - reach_slack > late_time
                {
                    lane.active = false;
                    lane.end_time = t_next;
                    continue;
                }
            }
            if early_stop && lands_on_grid {
                let quiet_now = lane.settling.entry().is_some()
                    && lane.x.plant.as_slice().iter().all(|v| v.abs() <= quiet)
                    && law.is_quiescent(&lane.x.law, quiet)
                    && (!closed_loop.memory || lane.memory.output(&env.actuator).abs() <= quiet);
                if quiet_now {
                    let since = *lane.quiet_since.get_or_insert(t_next);
                    if t_next - since >= env.delay {
                        lane.active = false;
                        lane.end_time = t_next;
                    }
                } else {
                    lane.quiet_since = None;
                }
            }
        }
        t = t_next;
        exogenous_start = exogenous_end;
        if lands_on_grid {
            n += 1;
        }
        if restarts_after {
            if let Some(period) = period {
                restarts += 1;
                cycle_start = next_restart;
                next_restart = (restarts + 1) as f64 * period;
            }
        }
    }

    std::array::from_fn(|l| {
        let lane = &mut lanes[l];
        if lane.active {
            lane.end_time = t;
        }
        if O::ACTIVE && lane.diverged_at.is_none() {
            let y =
                closed_loop.measure(&lane.history, lane.held_noise, lane.end_time, &lane.x.plant);
            let (command, _) = law.evaluate(lane.end_time - cycle_start, &lane.x.law, &y);
            let signal = if closed_loop.memory {
                lane.held
            } else {
                command
            };
            observer.record(&Sample {
                lane: l,
                t: lane.end_time,
                body: plant.body(&lane.x.plant),
                plant: lane.x.plant.as_slice(),
                controller: lane.x.law.as_slice(),
                command,
                applied: closed_loop.force(signal),
            });
        }
        let (outcome, energy) = match (lane.diverged_at, lane.settling.entry()) {
            (Some(at), _) => (Outcome::Diverged { at }, None),
            (None, Some((at, energy))) if at <= config.late_fraction * horizon => {
                (Outcome::Settled { at }, Some(energy))
            }
            (None, entry) => (
                Outcome::NotSettled {
                    late_entry: entry.map(|(at, _)| at),
                },
                None,
            ),
        };
        RunResult {
            q10: initial[l][0],
            q20: initial[l][1],
            outcome,
            energy,
            peak_applied: lane.peak_applied,
            peak_command: lane.peak_command,
            chattering: lane.chatter.rate(lane.end_time),
            steps: lane.steps,
            end_time: lane.end_time,
            final_body: plant.body(&lane.x.plant),
            steady_state_error: (closed_loop.driven() && lane.diverged_at.is_none())
                .then_some(lane.steady_error),
        }
    })
}
