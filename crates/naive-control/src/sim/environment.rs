//! The experiment's non-ideal world around the loop: what the sensor adds (delay, noise), how
//! the controller is implemented (sampled, quantised, computed late) and what the actuator
//! does to the command (the input nonlinearities). The plant's own perturbations (mass, poles,
//! appendage) are the plant's.

use crate::actuator::ActuatorChain;
use crate::base::Quantizer;
use crate::error::{ConfigError, Quantity, Setting};
use crate::sim::{Sampling, Signal, SimConfig};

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
    /// sampled-data execution of the controller (default: continuous)
    pub sampling: Option<Sampling>,
    /// the quantisation of each measurement (default: none)
    pub adc: Option<Quantizer>,
    /// the quantisation of the command over `[−1, 1]` (default: none)
    pub dac: Option<Quantizer>,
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
        sampling: None,
        adc: None,
        dac: None,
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
        if let Some(sampling) = &self.sampling {
            validate_sampling(sampling, config)?;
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

    /// Whether the sensor, the controller's implementation and the actuator are ideal: no
    /// delay, no noise, continuous and unquantised, no input nonlinearity (a disturbance or a
    /// reference may still drive the loop).
    pub fn is_ideal(&self) -> bool {
        self.is_ideal_but_sampled() && self.sampling.is_none()
    }

    /// Whether the sensor and actuator are ideal (no delay, noise, converter or actuator
    /// block), the controller sampled or not.
    pub fn is_ideal_but_sampled(&self) -> bool {
        self.delay == 0.0
            && self.noise_sigma == 0.0
            && self.actuator.is_empty()
            && self.adc.is_none()
            && self.dac.is_none()
    }

    /// The instants a sampled controller adds to a run of `horizon` seconds, at most: its
    /// samples and, computed late, the instants its commands apply (each splits a step).
    pub fn scheduled_instants(&self, horizon: f64) -> f64 {
        self.sampling.map_or(0.0, |s| {
            let samples = (horizon / s.period).ceil() + 1.0;
            if s.computation_delay > 0.0 {
                2.0 * samples
            } else {
                samples
            }
        })
    }

    /// The shortest spacing, on average, of the instants that split steps for a law that
    /// restarts every `restart_period`: its restarts and the sampled controller's instants
    /// (what sizes a delay line's history).
    pub fn landing_period(&self, restart_period: Option<f64>) -> Option<f64> {
        let per_second = |period: Option<f64>| period.map_or(0.0, |p| 1.0 / p);
        let scheduled = self.sampling.map(|s| {
            if s.computation_delay > 0.0 {
                0.5 * s.period
            } else {
                s.period
            }
        });
        let rate = per_second(restart_period) + per_second(scheduled);
        (rate > 0.0).then(|| 1.0 / rate)
    }

    /// Whether the sensor and actuator keep an odd law on an odd plant an odd loop (see
    /// [`crate::control::Controller::is_odd`]): every input nonlinearity, the delay line, the
    /// sampling (its instants are every run's) and the converters are odd, but noise (each run has its own stream), a disturbance and a reference are not.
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
    /// backlash, a dead zone, a relay or a quantised measurement or command, which can hold a
    /// force or none at all near the origin and let the body creep out of the circle later
    /// (or keep it cycling); and not with a disturbance or a
    /// reference, whose steady-state error is measured over the last 20 % of the horizon.
    pub fn allows_early_stop(&self) -> bool {
        self.has_no_signals()
            && self.noise_sigma == 0.0
            && self.actuator.backlash.is_none()
            && self.actuator.dead_zone.is_none()
            && !self.actuator.relay
            && self.adc.is_none()
            && self.dac.is_none()
    }

    /// How long a run must have been at rest before it may stop early: the measurement
    /// delay, and a sampled controller's period and computation delay, the longest the
    /// controller's view and its command can lag the state.
    pub fn rest_before_stop(&self) -> f64 {
        self.delay
            + self
                .sampling
                .map_or(0.0, |s| s.period + s.computation_delay)
    }
}

/// Refuse a sampling the run cannot take: a period shorter than the step (the hold could not
/// be resolved; conventions §3.11) or longer than the horizon, a phase outside `[0, Ts)`, a
/// computation delay outside `[0, Ts]`, a jitter that is not a finite non-negative number.
fn validate_sampling(sampling: &Sampling, config: &SimConfig) -> Result<(), ConfigError> {
    let number = crate::params::format_number;
    let out = |key: &'static str, value: f64, allowed: String| ConfigError::OutOfRange {
        name: crate::error::Field::named(key),
        value,
        allowed,
    };
    let ts = sampling.period;
    if !(ts.is_finite() && ts >= config.dt && ts <= config.horizon) {
        return Err(out(
            "sample_period",
            ts,
            format!(
                "[dt, horizon] = [{}, {}] s: the step must resolve the hold, and the run must \
                 hold a period",
                number(config.dt),
                number(config.horizon)
            ),
        ));
    }
    if !(sampling.phase.is_finite() && sampling.phase >= 0.0 && sampling.phase < ts) {
        return Err(out(
            "sample_phase",
            sampling.phase,
            format!("[0, sample_period) = [0, {}) s", number(ts)),
        ));
    }
    let delta = sampling.computation_delay;
    if !(delta.is_finite() && delta >= 0.0 && delta <= ts) {
        return Err(out(
            "computation_delay",
            delta,
            format!("[0, sample_period] = [0, {}] s", number(ts)),
        ));
    }
    if let Some(jitter) = &sampling.jitter {
        if !(jitter.sigma.is_finite() && jitter.sigma >= 0.0) {
            return Err(out("jitter.sigma", jitter.sigma, "[0, inf) seconds".into()));
        }
    }
    Ok(())
}
