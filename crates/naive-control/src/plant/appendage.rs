//! The double integrator with a flexible appendage (conventions §3.5, test `appendage`): unmodelled
//! dynamics that no controller of the study was designed for.
//!
//! Hub `m q1'' = f + k (xa − q1)`, appendage `m0 xa'' = −k (xa − q1)`, undamped. The appendage
//! starts at rest relative to the hub (`xa = q1`, `xa' = q2`); the hub is measured (a collocated
//! sensor) and settling is judged on the hub's `(q1, q2)`.

use super::Plant;
use crate::base::{Lanes, Real};
use crate::error::{ConfigError, Field};

/// Hub of mass `m` carrying an appendage of mass `m0` on a spring of stiffness `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexibleAppendage {
    mass: f64,
    appendage_mass: f64,
    stiffness: f64,
    /// `1/m` and `1/m0`: the step loop multiplies instead of dividing
    inverse_mass: f64,
    inverse_appendage_mass: f64,
}

impl FlexibleAppendage {
    /// An appendage of mass `m0 > 0` on a spring `k > 0`, on the nominal hub `m = 1`.
    pub fn new(appendage_mass: f64, stiffness: f64) -> Result<Self, ConfigError> {
        if !(appendage_mass.is_finite() && appendage_mass > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Field::named("appendage mass m0"),
                value: appendage_mass,
                allowed: "(0, inf)".into(),
            });
        }
        if !(stiffness.is_finite() && stiffness > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Field::named("appendage stiffness k"),
                value: stiffness,
                allowed: "(0, inf)".into(),
            });
        }
        Ok(FlexibleAppendage {
            mass: 1.0,
            appendage_mass,
            stiffness,
            inverse_mass: 1.0,
            inverse_appendage_mass: 1.0 / appendage_mass,
        })
    }

    /// The appendage's natural frequency relative to a clamped hub, `√(k/m0)` rad/s.
    pub fn appendage_frequency(&self) -> f64 {
        (self.stiffness / self.appendage_mass).sqrt()
    }
}

impl Plant for FlexibleAppendage {
    /// `(q1, q2, xa, xa')`
    type State = [f64; 4];
    /// the hub's `(q1, q2)`: a collocated sensor
    type Output = [f64; 2];
    /// the hub's `(q1, q2)`
    type Settled = [f64; 2];

    /// The frequency of the flexible mode with the hub free, `√(k·(1/m + 1/m0))` rad/s: the
    /// plant's fastest motion.
    fn fastest_rate(&self) -> f64 {
        (self.stiffness * (self.inverse_mass + self.inverse_appendage_mass)).sqrt()
    }

    /// Linear: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    fn is_the_papers(&self) -> bool {
        true
    }

    /// The hub at `(q1, q2)` and the appendage at rest relative to it.
    fn initial_state(&self, x0: &[f64]) -> [f64; 4] {
        let [q1, q2] = super::initial_components(x0);
        [q1, q2, q1, q2]
    }

    /// The hub's `(q1, q2)`: the appendage starts at rest relative to it.
    fn initial_dimension(&self) -> usize {
        2
    }

    #[inline(always)]
    fn derivative(&self, x: &[f64; 4], force: f64) -> [f64; 4] {
        let spring = self.stiffness * (x[2] - x[0]);
        [
            x[1],
            (force + spring) * self.inverse_mass,
            x[3],
            -spring * self.inverse_appendage_mass,
        ]
    }

    #[inline(always)]
    fn outputs(&self, x: &[f64; 4]) -> [f64; 2] {
        [x[0], x[1]]
    }

    #[inline(always)]
    fn settled(&self, x: &[f64; 4]) -> [f64; 2] {
        [x[0], x[1]]
    }

    #[inline(always)]
    fn derivative_lanes<const L: usize>(
        &self,
        x: &[Lanes<L>; 4],
        force: Lanes<L>,
    ) -> [Lanes<L>; 4] {
        let spring = Lanes::splat(self.stiffness) * (x[2] - x[0]);
        [
            x[1],
            (force + spring) * Lanes::splat(self.inverse_mass),
            x[3],
            -spring * Lanes::splat(self.inverse_appendage_mass),
        ]
    }

    #[inline(always)]
    fn outputs_lanes<const L: usize>(&self, x: &[Lanes<L>; 4]) -> [Lanes<L>; 2] {
        [x[0], x[1]]
    }

    #[inline(always)]
    fn settled_lanes<const L: usize>(&self, x: &[Lanes<L>; 4]) -> [Lanes<L>; 2] {
        [x[0], x[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_non_positive_masses_and_stiffness() {
        assert!(FlexibleAppendage::new(0.0, 1.0).is_err());
        assert!(FlexibleAppendage::new(0.2, -1.0).is_err());
        assert!(FlexibleAppendage::new(0.2, 4.0).is_ok());
    }

    #[test]
    fn momentum_is_conserved_without_input() {
        let p = FlexibleAppendage::new(0.5, 4.0).unwrap();
        let x = [1.0, 0.3, 0.2, -0.4];
        let dx = p.derivative(&x, 0.0);
        // d/dt (m q2 + m0 xa') = 0
        assert!((1.0 * dx[1] + 0.5 * dx[3]).abs() < 1e-15);
        assert_eq!(p.initial_state(&[2.0, 1.0]), [2.0, 1.0, 2.0, 1.0]);
    }
}
