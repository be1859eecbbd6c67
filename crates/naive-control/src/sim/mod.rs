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

mod outcome;
mod state;
mod trajectory;

pub use outcome::{Outcome, RunResult};
pub use state::StateVector;
pub use trajectory::{Trajectory, TrajectoryRecorder};

use crate::actuator::unit_saturation;
use crate::control::{Controller, Sensing};
use crate::error::ConfigError;
use crate::metrics::{ChatterCounter, SettlingTracker};
use crate::plant::Plant;
use crate::sensor::measure;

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
    /// **Rule.** At a grid point where the body is inside the settling circle, within
    /// `quiet_ratio · settle_radius` of the origin, and the law reports itself quiescent
    /// ([`Controller::is_quiescent`]: its own states small, its gains stabilising), the run
    /// stops: nothing after that instant can move the last inward crossing. The test
    /// `early_stop_gives_the_full_horizon_ast` checks that every nominal run gives bit-for-bit
    /// the same outcome and AST with and without the rule. Chattering is then rated over
    /// `[1 s, end of run]`.
    pub early_stop: bool,
    /// see `early_stop` (default: `1e-4`)
    pub quiet_ratio: f64,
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
            quiet_ratio: 1e-4,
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
            return Err(ConfigError::OutOfRange {
                name: "dt".into(),
                value: dt,
                allowed: format!("at least horizon/{MAX_STEPS:e} = {} s", horizon / MAX_STEPS),
            });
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
    fn add_scaled(&self, h: f64, k: &Self) -> Self {
        Joint {
            plant: self.plant.add_scaled(h, &k.plant),
            law: self.law.add_scaled(h, &k.law),
            energy: self.energy + h * k.energy,
        }
    }

    #[inline(always)]
    fn rk4_update(&self, h: f64, k1: &Self, k2: &Self, k3: &Self, k4: &Self) -> Self {
        Joint {
            plant: self
                .plant
                .rk4_update(h, &k1.plant, &k2.plant, &k3.plant, &k4.plant),
            law: self.law.rk4_update(h, &k1.law, &k2.law, &k3.law, &k4.law),
            energy: self.energy + h / 6.0 * (k1.energy + 2.0 * (k2.energy + k3.energy) + k4.energy),
        }
    }

    #[inline(always)]
    fn is_finite(&self) -> bool {
        self.plant.is_finite() && self.law.is_finite() && self.energy.is_finite()
    }
}

/// The closed loop's right-hand side.
struct ClosedLoop<'a, P, C> {
    plant: &'a P,
    law: &'a C,
    sensing: Sensing,
}

impl<P: Plant, C: Controller> ClosedLoop<'_, P, C> {
    /// `(dx/dt, u, sat(u))` at cycle time `tau`.
    #[inline(always)]
    fn rhs(
        &self,
        tau: f64,
        x: &Joint<P::State, C::State>,
    ) -> (Joint<P::State, C::State>, f64, f64) {
        let y = measure(self.sensing, self.plant.body(&x.plant));
        let (command, law_rate) = self.law.evaluate(tau, &x.law, &y);
        let applied = unit_saturation(command);
        let derivative = Joint {
            plant: self.plant.derivative(&x.plant, applied),
            law: law_rate,
            energy: applied * applied,
        };
        (derivative, command, applied)
    }
}

/// Simulate one run of `law` on `plant` from `(q10, q20)`.
pub fn simulate<P: Plant, C: Controller, O: Observer>(
    plant: &P,
    law: &C,
    config: &SimConfig,
    initial: [f64; 2],
    observer: &mut O,
) -> RunResult {
    let sensing = law.sensing();
    let closed_loop = ClosedLoop {
        plant,
        law,
        sensing,
    };
    let plant0 = plant.initial_state(initial[0], initial[1]);
    let y0 = measure(sensing, plant.body(&plant0));
    let mut x = Joint {
        plant: plant0,
        law: law.initial_state(&y0),
        energy: 0.0,
    };

    let dt = config.dt;
    let horizon = config.horizon;
    let grid_points = (horizon / dt - 1e-9).ceil() as u64;
    // Two instants closer than this are the same instant (rounding of n·dt against k·t_f).
    let same_instant = dt * 1e-6;
    let period = law.restart_period();
    let mut restarts: u64 = 0;
    let mut cycle_start = 0.0;
    let mut next_restart = period.unwrap_or(f64::INFINITY);

    let divergence2 = config.divergence_norm * config.divergence_norm;
    let mut settling = SettlingTracker::new(config.settle_radius, plant.body(&x.plant));
    let mut chatter = ChatterCounter::new(config.chatter_from);
    let mut peak_applied: f64 = 0.0;
    let mut peak_command: f64 = 0.0;
    let mut steps: u64 = 0;
    let mut diverged_at = None;
    let quiet = config.quiet_ratio * config.settle_radius;

    let mut n: u64 = 0;
    let mut t = 0.0;
    while n < grid_points {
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

        let (k1, command, applied) = closed_loop.rhs(tau, &x);
        if O::ACTIVE {
            observer.record(&Sample {
                t,
                body: plant.body(&x.plant),
                plant: x.plant.as_slice(),
                controller: x.law.as_slice(),
                command,
                applied,
            });
        }
        chatter.sample(t, applied);
        peak_applied = peak_applied.max(applied.abs());
        peak_command = peak_command.max(command.abs());

        let (k2, _, _) = closed_loop.rhs(tau + 0.5 * h, &x.add_scaled(0.5 * h, &k1));
        let (k3, _, _) = closed_loop.rhs(tau + 0.5 * h, &x.add_scaled(0.5 * h, &k2));
        let (k4, _, _) = closed_loop.rhs(tau + h, &x.add_scaled(h, &k3));
        let next = x.rk4_update(h, &k1, &k2, &k3, &k4);
        steps += 1;

        let body_next = plant.body(&next.plant);
        let plant_norm2: f64 = next.plant.as_slice().iter().map(|v| v * v).sum();
        if !next.is_finite() || !command.is_finite() || plant_norm2 > divergence2 {
            diverged_at = Some(t_next);
            x = next;
            t = t_next;
            break;
        }
        settling.step(
            t,
            plant.body(&x.plant),
            x.energy,
            t_next,
            body_next,
            next.energy,
        );
        x = next;
        t = t_next;
        if lands_on_grid {
            n += 1;
            if config.early_stop
                && settling.entry().is_some()
                && body_next[0].abs() <= quiet
                && body_next[1].abs() <= quiet
                && law.is_quiescent(&x.law, quiet)
            {
                break;
            }
        }
        if restarts_after {
            if let Some(period) = period {
                let y = measure(sensing, body_next);
                x.law = law.restart(&y);
                restarts += 1;
                cycle_start = next_restart;
                next_restart = (restarts + 1) as f64 * period;
            }
        }
    }

    if O::ACTIVE && diverged_at.is_none() {
        let (_, command, applied) = closed_loop.rhs(t - cycle_start, &x);
        observer.record(&Sample {
            t,
            body: plant.body(&x.plant),
            plant: x.plant.as_slice(),
            controller: x.law.as_slice(),
            command,
            applied,
        });
    }

    let (outcome, energy) = match (diverged_at, settling.entry()) {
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
        q10: initial[0],
        q20: initial[1],
        outcome,
        energy,
        peak_applied,
        peak_command,
        chattering: chatter.rate(t),
        steps,
        end_time: t,
        final_body: plant.body(&x.plant),
    }
}
