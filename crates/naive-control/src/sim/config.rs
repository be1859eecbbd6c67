//! The settings of a run ([`SimConfig`]) and their validation: the step, the horizon, the
//! settling circle and the switches of the stopping rules.

use crate::error::{ConfigError, Setting};
use crate::params::format_number;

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
    /// ([`Controller::is_quiescent`]: its own states small, its gains stabilising), a rate
    /// limiter's held output is as small, and — under a measurement delay — all this has held
    /// for at least the delay (so the controller sees only the quiet past), the run stops:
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
    ///
    /// [`Controller::is_quiescent`]: crate::control::Controller::is_quiescent
    /// [`Environment::allows_early_stop`]: super::Environment::allows_early_stop
    /// [`Plant::control_authority`]: crate::plant::Plant::control_authority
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
                name: Setting::Dt.into(),
                value: dt,
                allowed: "(0, inf) seconds".into(),
            });
        }
        if !(horizon.is_finite() && horizon > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Setting::Horizon.into(),
                value: horizon,
                allowed: "(0, inf) seconds".into(),
            });
        }
        if dt > horizon {
            return Err(ConfigError::OutOfRange {
                name: Setting::Dt.into(),
                value: dt,
                allowed: format!("at most the horizon ({} s)", format_number(horizon)),
            });
        }
        if horizon / dt > MAX_STEPS {
            // Blame whichever of the two was moved off its default in the direction of more
            // steps: a long horizon, or else a short step.
            let err = if horizon > SimConfig::default().horizon {
                ConfigError::OutOfRange {
                    name: Setting::Horizon.into(),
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
                    name: Setting::Dt.into(),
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
