//! Actuator slew-rate limit (conventions §3.7, test `rate-limit`).
//!
//! `y ← y + clamp(u − y, −R·h, R·h)`, updated once per integration step from the command at
//! the step's start and held over the step; `y` starts at the first command `u(0)`.

use crate::error::ConfigError;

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
                name: "rate limit R".into(),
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

    proptest! {
        #[test]
        fn never_moves_faster_than_the_limit(rate in 0.01f64..100.0, u in prop::collection::vec(-5.0f64..5.0, 1..200), h in 1e-4f64..1e-1) {
            let limit = RateLimit::new(rate).unwrap();
            let mut y = u[0];
            for &command in &u {
                let next = limit.step(y, command, h);
                // `next − y` is rounded at the scale of `y`, not of the step
                let rounding = 4.0 * f64::EPSILON * y.abs().max(next.abs());
                prop_assert!((next - y).abs() <= rate * h * (1.0 + 1e-12) + rounding);
                // it never overshoots the command
                prop_assert!((next - command).abs() <= (y - command).abs() + 1e-12);
                y = next;
            }
        }
    }
}
