//! The experiment's non-ideal world around the loop: what the sensor adds (delay, noise) and
//! what the actuator does to the command (the input nonlinearities). The plant's own
//! perturbations (mass, poles, appendage) are the plant's.

use crate::actuator::ActuatorChain;
use crate::error::{ConfigError, Quantity, Setting};
use crate::sim::{Signal, SimConfig};

/// Sensor and actuator conditions of a run (conventions §3.4–3.7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Environment {
    /// measurement delay `τ` on `y`, s; before `t = τ` the controller sees 0 (default: `0`)
    pub delay: f64,
    /// standard deviation of the white Gaussian noise added to `y` (default: `0`)
    pub noise_sigma: f64,
    /// base seed of the noise streams; run `i` uses stream `i` (default: `0`)
    pub seed: u64,
    /// the input nonlinearities before the unit saturation (default: none)
    pub actuator: ActuatorChain,
    /// input disturbance `d(t)`, added to the plant's input after the saturation (default: 0)
    pub disturbance: Signal,
    /// position reference `r(t)`, subtracted from the measured position (default: 0)
    pub reference: Signal,
}

impl Default for Environment {
    fn default() -> Self {
        Self::NOMINAL
    }
}

impl Environment {
    /// Ideal sensor, ideal actuator (only the unit saturation).
    pub const NOMINAL: Environment = Environment {
        delay: 0.0,
        noise_sigma: 0.0,
        seed: 0,
        actuator: ActuatorChain::NONE,
        disturbance: Signal::Zero,
        reference: Signal::Zero,
    };

    /// Check the environment against the run settings: a delay is 0 or at least one step
    /// (RK4's stages read the history, which must already hold the delayed instant), and the
    /// noise level is finite and non-negative.
    pub fn validate(&self, config: &SimConfig) -> Result<(), ConfigError> {
        self.validate_values()?;
        if self.delay > config.horizon {
            return Err(ConfigError::OutOfRange {
                name: Quantity::Delay.into(),
                value: self.delay,
                allowed: format!(
                    "at most the horizon ({} s)",
                    crate::params::format_number(config.horizon)
                ),
            });
        }
        for signal in [&self.disturbance, &self.reference] {
            if let Signal::Sine { frequency, .. } = *signal {
                let nyquist = 0.5 / config.dt;
                if frequency > nyquist {
                    return Err(ConfigError::OutOfRange {
                        name: Setting::Frequency.into(),
                        value: frequency,
                        allowed: format!(
                            "(0, {}] Hz: at most the Nyquist frequency 1/(2·dt) of dt = {} s",
                            crate::params::format_number(nyquist),
                            crate::params::format_number(config.dt)
                        ),
                    });
                }
            }
        }
        if self.delay > 0.0 && self.delay < config.dt {
            return Err(ConfigError::OutOfRange {
                name: Quantity::Delay.into(),
                value: self.delay,
                allowed: format!(
                    "0, or at least the step dt = {} s",
                    crate::params::format_number(config.dt)
                ),
            });
        }
        Ok(())
    }

    /// The checks that need no run settings: the delay and the noise level are finite and
    /// non-negative.
    pub fn validate_values(&self) -> Result<(), ConfigError> {
        if !(self.delay.is_finite() && self.delay >= 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Quantity::Delay.into(),
                value: self.delay,
                allowed: "[0, inf) seconds".into(),
            });
        }
        if !(self.noise_sigma.is_finite() && self.noise_sigma >= 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Quantity::NoiseSigma.into(),
                value: self.noise_sigma,
                allowed: "[0, inf)".into(),
            });
        }
        Ok(())
    }

    /// Whether the sensor and the actuator are ideal: no delay, no noise, no input
    /// nonlinearity (a disturbance or a reference may still drive the loop).
    pub fn is_ideal(&self) -> bool {
        self.delay == 0.0 && self.noise_sigma == 0.0 && self.actuator.is_empty()
    }

    /// Whether the sensor and actuator keep an odd law on an odd plant an odd loop (see
    /// [`crate::control::Controller::is_odd`]): every input nonlinearity and the delay line are
    /// odd, but noise (each run has its own stream), a disturbance and a reference are not.
    pub fn keeps_loops_odd(&self) -> bool {
        self.noise_sigma == 0.0 && self.has_no_signals()
    }

    /// Whether neither a disturbance nor a reference drives the loop. One of amplitude 0 does
    /// (see [`Signal::is_absent`]).
    pub fn has_no_signals(&self) -> bool {
        self.disturbance.is_absent() && self.reference.is_absent()
    }

    /// Whether a settled run may stop early under these conditions (see
    /// [`SimConfig::early_stop`]): not with noise (the state never comes to rest), and not with
    /// backlash, a dead zone or a relay, which can hold a force or none at all near the origin
    /// and let the body creep out of the circle later; and not with a disturbance or a
    /// reference, whose steady-state error is measured over the last 20 % of the horizon.
    pub fn allows_early_stop(&self) -> bool {
        self.has_no_signals()
            && self.noise_sigma == 0.0
            && self.actuator.backlash.is_none()
            && self.actuator.dead_zone.is_none()
            && !self.actuator.relay
    }
}
