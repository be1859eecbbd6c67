//! Memoryless input nonlinearities (conventions §3.7), applied at every RK4 stage: the dead zone
//! (test `dead-zone`) and the relay (test `relay`).

use crate::base::sign;
use crate::error::{ConfigError, Field};

/// Dead zone of half-width `d`: `0` inside `±d`, else `u − sign(u)·d` (continuous, as
/// Simulink's Dead Zone block).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadZone {
    half_width: f64,
}

impl DeadZone {
    /// A dead zone of half-width `d ≥ 0`.
    pub fn new(half_width: f64) -> Result<Self, ConfigError> {
        if !(half_width.is_finite() && half_width >= 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Field::named("dead-zone half-width d"),
                value: half_width,
                allowed: "[0, inf)".into(),
            });
        }
        Ok(DeadZone { half_width })
    }

    /// The half-width `d`.
    pub fn half_width(&self) -> f64 {
        self.half_width
    }

    /// The block's output.
    #[inline(always)]
    pub fn apply(&self, u: f64) -> f64 {
        if u.abs() <= self.half_width {
            0.0
        } else {
            u - sign(u) * self.half_width
        }
    }
}

/// The on/off actuator `u_max·sign(u)` with `u_max = 1` (`sign(0) = 0`, the paper's notation).
#[inline(always)]
pub fn relay(u: f64) -> f64 {
    sign(u)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn refuses_negative_widths() {
        assert!(DeadZone::new(-0.02).is_err());
    }

    proptest! {
        #[test]
        fn dead_zone_is_zero_inside_and_shifted_outside(d in 0.0f64..0.5, u in -3.0f64..3.0) {
            let z = DeadZone::new(d).unwrap();
            let y = z.apply(u);
            if u.abs() <= d {
                prop_assert_eq!(y, 0.0);
            } else {
                prop_assert!((y - (u - u.signum() * d)).abs() < 1e-15);
                prop_assert_eq!(y.signum(), u.signum());
            }
            // continuous and never larger than its input
            prop_assert!(y.abs() <= u.abs());
        }

        #[test]
        fn relay_outputs_full_amplitude_only(u in -3.0f64..3.0) {
            prop_assume!(u != 0.0);
            let y = relay(u);
            prop_assert!(y == 1.0 || y == -1.0);
            prop_assert_eq!(y, u.signum());
        }
    }
}
