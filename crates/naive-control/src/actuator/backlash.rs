//! Actuator backlash (conventions §3.7, test `backlash`): the play operator of total width `b`.
//!
//! The output `y` stays put while `|u − y| ≤ b/2`; otherwise it is dragged to `u ∓ b/2`.
//! Updated once per integration step from the command at the step's start, held over the step,
//! starting at `y = u(0)`.

use crate::error::{ConfigError, Field};

/// Backlash of total width `b` (the gap is `±b/2` around the output).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backlash {
    half_width: f64,
}

impl Backlash {
    /// Backlash of total width `width ≥ 0`.
    pub fn new(width: f64) -> Result<Self, ConfigError> {
        if !(width.is_finite() && width >= 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Field::named("backlash width b"),
                value: width,
                allowed: "[0, inf)".into(),
            });
        }
        Ok(Backlash {
            half_width: width / 2.0,
        })
    }

    /// The total width `b`.
    pub fn width(&self) -> f64 {
        2.0 * self.half_width
    }

    /// The output after the input moves to `u` from output `y`.
    #[inline(always)]
    pub fn step(&self, y: f64, u: f64) -> f64 {
        if u - y > self.half_width {
            u - self.half_width
        } else if u - y < -self.half_width {
            u + self.half_width
        } else {
            y
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn refuses_negative_widths() {
        assert!(Backlash::new(-0.1).is_err());
        assert!(Backlash::new(f64::NAN).is_err());
        assert_eq!(Backlash::new(0.2).unwrap().width(), 0.2);
    }

    #[test]
    fn follows_with_the_gap_and_stays_inside_it() {
        let b = Backlash::new(0.2).unwrap();
        let y = b.step(0.0, 0.05);
        assert_eq!(y, 0.0); // inside the gap
        let y = b.step(y, 0.5);
        assert!((y - 0.4).abs() < 1e-15); // dragged, trailing by b/2
        let y2 = b.step(y, 0.35);
        assert_eq!(y2, y); // reversal inside the gap: stays
    }

    proptest! {
        #[test]
        fn never_moves_more_than_its_input(width in 0.0f64..1.0, u in prop::collection::vec(-3.0f64..3.0, 2..200)) {
            let b = Backlash::new(width).unwrap();
            let mut y = u[0];
            let mut previous = u[0];
            for &command in &u[1..] {
                let next = b.step(y, command);
                prop_assert!((next - y).abs() <= (command - previous).abs() + 1e-12);
                prop_assert!((command - next).abs() <= width / 2.0 + 1e-12);
                if (command - y).abs() <= width / 2.0 {
                    prop_assert_eq!(next, y);
                }
                y = next;
                previous = command;
            }
        }
    }
}
