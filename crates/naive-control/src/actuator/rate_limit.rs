//! Actuator slew-rate limit (conventions §3.7, test `rate-limit`).
//!
//! `y ← y + clamp(u − y, −R·h, R·h)`, updated once per integration step from the command at
//! the step's start and held over the step; `y` starts at the first command `u(0)`.

use crate::error::{ConfigError, Field};

/// A rate limit of `R` per second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateLimit {
    rate: f64,
}

impl RateLimit {
    /// A limit of `rate > 0` (1/s).
    pub fn new(rate: f64) -> Result<Self, ConfigError> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Field::named("rate limit R"),
                value: rate,
                allowed: "(0, inf) per second".into(),
            });
        }
        Ok(RateLimit { rate })
    }

    /// The limit `R`, 1/s.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// The output after a step of length `h` towards the command `u` from output `y`.
    #[inline(always)]
    pub fn step(&self, y: f64, u: f64, h: f64) -> f64 {
        let max = self.rate * h;
        y + (u - y).clamp(-max, max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn refuses_non_positive_rates() {
        assert!(RateLimit::new(0.0).is_err());
        assert!(RateLimit::new(-1.0).is_err());
        assert!(RateLimit::new(f64::INFINITY).is_err());
    }

    /// Rounding of `y + (u − y)` and of `y ± R·h`: a few units in the last place at the scale
    /// of the values added.
    fn rounding(values: &[f64]) -> f64 {
        4.0 * f64::EPSILON * values.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    proptest! {
        /// A command within `R·h` of the output is met in one step.
        #[test]
        fn a_command_within_reach_is_met(rate in 0.01f64..100.0, h in 1e-4f64..1e-1, y in -5.0f64..5.0, reach in -1.0f64..=1.0) {
            let limit = RateLimit::new(rate).unwrap();
            let command = y + reach * rate * h;
            let next = limit.step(y, command, h);
            prop_assert!((next - command).abs() <= rounding(&[y, command]), "{next} vs {command}");
        }

        /// A command beyond `R·h` is approached by exactly `R·h`, towards it.
        #[test]
        fn a_command_beyond_reach_is_approached_at_the_limit(rate in 0.01f64..100.0, h in 1e-4f64..1e-1, y in -5.0f64..5.0, beyond in 1.001f64..1e3, up in any::<bool>()) {
            let limit = RateLimit::new(rate).unwrap();
            let direction = if up { 1.0 } else { -1.0 };
            let command = y + direction * beyond * rate * h;
            let next = limit.step(y, command, h);
            let expected = y + direction * rate * h;
            prop_assert!((next - expected).abs() <= rounding(&[y, command, expected]), "{next} vs {expected}");
        }

        /// Held at a constant command `steps − 1 + fraction` slews `R·h` away, the output is the
        /// ramp `y0 ± k·R·h` for `k < steps`, meets the command at step `steps` and stays there.
        #[test]
        fn a_constant_command_is_reached_by_a_ramp_of_slope_r(rate in 0.01f64..100.0, h in 1e-4f64..1e-1, y0 in -5.0f64..5.0, steps in 1usize..2000, fraction in 0.01f64..0.99, up in any::<bool>()) {
            let limit = RateLimit::new(rate).unwrap();
            let slew = rate * h;
            let direction = if up { 1.0 } else { -1.0 };
            let command = y0 + direction * ((steps - 1) as f64 + fraction) * slew;
            let mut y = y0;
            for k in 1..=steps + 3 {
                y = limit.step(y, command, h);
                let ramp = y0 + direction * k as f64 * slew;
                let expected = if k < steps { ramp } else { command };
                // each step adds its own rounding
                let tolerance = k as f64 * rounding(&[y0, command, ramp]);
                prop_assert!((y - expected).abs() <= tolerance, "step {k} of {steps}: {y} vs {expected}");
            }
        }
    }
}
