//! Exogenous signals of a run (conventions §3.8–3.9, Fig. 9): an input disturbance `d(t)`, added to the
//! plant's input after the unit saturation, and a position reference `r(t)`, subtracted from
//! the measured position (unity feedback on the output). Both start at `t = 0`.

use crate::error::{ConfigError, Field, Setting};
use std::f64::consts::TAU;

/// A scalar signal of time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Signal {
    /// `0`
    #[default]
    Zero,
    /// `amplitude` for every `t ≥ 0` (a step at `t = 0`)
    Step {
        /// the step's height
        amplitude: f64,
    },
    /// `amplitude · sin(2π · frequency · t)`
    Sine {
        /// the sinusoid's amplitude
        amplitude: f64,
        /// frequency, Hz
        frequency: f64,
    },
}

impl Signal {
    /// A step of height `amplitude` (finite).
    pub fn step(amplitude: f64) -> Result<Self, ConfigError> {
        check_amplitude(amplitude)?;
        Ok(Signal::Step { amplitude })
    }

    /// A sinusoid of amplitude `amplitude` (finite) and frequency `frequency` Hz (finite, > 0).
    pub fn sine(amplitude: f64, frequency: f64) -> Result<Self, ConfigError> {
        check_amplitude(amplitude)?;
        if !(frequency.is_finite() && frequency > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Setting::Frequency.into(),
                value: frequency,
                allowed: "(0, inf) Hz".into(),
            });
        }
        Ok(Signal::Sine {
            amplitude,
            frequency,
        })
    }

    /// Whether there is no signal ([`Signal::Zero`]). A step or a sinusoid of amplitude 0 is
    /// a signal like any other: the runs it drives follow the rules of driven runs (no early
    /// stop, a steady-state error; conventions §1.6, §3.10), so that a sweep's figures mean
    /// the same at every value, zero included.
    pub fn is_absent(&self) -> bool {
        matches!(self, Signal::Zero)
    }

    /// The value at time `t ≥ 0`.
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        match *self {
            Signal::Zero => 0.0,
            Signal::Step { amplitude } => amplitude,
            Signal::Sine {
                amplitude,
                frequency,
            } => amplitude * (TAU * frequency * t).sin(),
        }
    }

    /// The rate `d/dt` at time `t > 0`.
    #[inline]
    pub fn rate(&self, t: f64) -> f64 {
        match *self {
            Signal::Zero | Signal::Step { .. } => 0.0,
            Signal::Sine {
                amplitude,
                frequency,
            } => amplitude * TAU * frequency * (TAU * frequency * t).cos(),
        }
    }
}

fn check_amplitude(amplitude: f64) -> Result<(), ConfigError> {
    if amplitude.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            name: Field::named("amplitude"),
            value: amplitude,
            allowed: "a finite number".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_rates_and_validation() {
        let s = Signal::sine(2.0, 0.25).unwrap();
        assert!((s.value(1.0) - 2.0).abs() < 1e-15);
        assert!(s.rate(1.0).abs() < 1e-14);
        assert!((s.rate(0.0) - 2.0 * TAU * 0.25).abs() < 1e-14);
        assert_eq!(Signal::step(0.5).unwrap().value(3.0), 0.5);
        assert!(Signal::sine(1.0, 0.0).is_err());
        assert!(Signal::sine(1.0, -1.0).is_err());
        assert!(Signal::sine(f64::NAN, 1.0).is_err());
        assert!(Signal::step(f64::INFINITY).is_err());
        assert!(Signal::Zero.is_absent());
        assert!(!Signal::step(0.0).unwrap().is_absent());
        assert!(!Signal::sine(0.0, 0.1).unwrap().is_absent());
    }
}
