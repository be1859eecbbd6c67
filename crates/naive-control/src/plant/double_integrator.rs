//! The double integrator of (1)-(2), with the off-nominal parameters of the study.

use super::{Perturbation, Plant};
use crate::base::{Lanes, Real};
use crate::error::{ConfigError, Field};

/// `q1' = q2`, `q2' = f/m − a1·q2 − a0·q1` — (1)-(2) of the paper with `A` generalised so the
/// pole-perturbation tests fit: `a0 = ωn²`, `a1 = 0` gives `1/(s² + ωn²)`; `a0 = a²`, `a1 = 2a`
/// gives `1/(s + a)²`. The nominal plant is `m = 1`, `a0 = a1 = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoubleIntegrator {
    /// true mass `m` (default: `1`)
    mass: f64,
    /// `1/m`, so the step loop multiplies instead of dividing
    inverse_mass: f64,
    /// stiffness coefficient `a0` (default: `0`)
    a0: f64,
    /// damping coefficient `a1` (default: `0`)
    a1: f64,
    /// whether `a0` or `a1` is non-zero; the nominal plant skips their terms, which sit on the
    /// step's critical dependency chain
    perturbed: bool,
}

impl Default for DoubleIntegrator {
    fn default() -> Self {
        Self::nominal()
    }
}

impl DoubleIntegrator {
    /// The nominal plant `1/s²` with `m = 1`.
    pub const fn nominal() -> Self {
        DoubleIntegrator {
            mass: 1.0,
            inverse_mass: 1.0,
            a0: 0.0,
            a1: 0.0,
            perturbed: false,
        }
    }

    /// The plant with true mass `m > 0` (the mass test).
    pub fn with_mass(mass: f64) -> Result<Self, ConfigError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Field::named("mass"),
                value: mass,
                allowed: "(0, inf): the true mass must be positive".into(),
            });
        }
        Ok(DoubleIntegrator {
            mass,
            inverse_mass: 1.0 / mass,
            ..Self::nominal()
        })
    }

    /// The same plant with true mass `m > 0`: `m·q̈ = u − m·(a1·q̇ + a0·q)`, so the mass
    /// composes with a pole change (a study file's condition may set both).
    pub fn and_mass(self, mass: f64) -> Result<Self, ConfigError> {
        let with = Self::with_mass(mass)?;
        Ok(DoubleIntegrator {
            mass: with.mass,
            inverse_mass: with.inverse_mass,
            ..self
        })
    }

    /// `1/(s² + ωn²)`: the poles moved apart on the imaginary axis.
    pub fn imaginary_poles(omega_n: f64) -> Result<Self, ConfigError> {
        if !(omega_n.is_finite() && omega_n >= 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Field::named("omega_n"),
                value: omega_n,
                allowed: "[0, inf)".into(),
            });
        }
        Ok(DoubleIntegrator {
            a0: omega_n * omega_n,
            perturbed: omega_n != 0.0,
            ..Self::nominal()
        })
    }

    /// `1/(s + a)²`: both poles moved to `−a` on the real axis (`a < 0` is unstable).
    pub fn real_poles(a: f64) -> Result<Self, ConfigError> {
        if !a.is_finite() {
            return Err(ConfigError::OutOfRange {
                name: Field::named("a"),
                value: a,
                allowed: "a finite number".into(),
            });
        }
        Ok(DoubleIntegrator {
            a0: a * a,
            a1: 2.0 * a,
            perturbed: a != 0.0,
            ..Self::nominal()
        })
    }

    /// The true mass.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The magnitude of the fastest pole of `1/(s² + a1·s + a0)`, rad/s (infinite when a
    /// coefficient overflowed).
    fn pole_rate(&self) -> f64 {
        let half = 0.5 * self.a1;
        let discriminant = half * half - self.a0;
        let rate = if discriminant < 0.0 {
            self.a0.sqrt()
        } else {
            half.abs() + discriminant.sqrt()
        };
        if rate.is_nan() {
            f64::INFINITY
        } else {
            rate
        }
    }
}

impl Plant for DoubleIntegrator {
    type State = [f64; 2];
    /// `(q1, q2)`: position and velocity
    type Output = [f64; 2];
    /// `(q1, q2)`
    type Settled = [f64; 2];

    /// The fastest pole of `1/(s² + a1·s + a0)`.
    fn fastest_rate(&self) -> f64 {
        self.pole_rate()
    }

    /// The mass and the two pole changes, each of this body: a new mass keeps its poles and
    /// new poles keep its mass, so that a condition changing both applies one after the other
    /// (an appendage is a different plant: [`super::FlexibleAppendage`]).
    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        let with_poles_of = |poles: DoubleIntegrator| DoubleIntegrator {
            mass: self.mass,
            inverse_mass: self.inverse_mass,
            ..poles
        };
        Ok(match *change {
            Perturbation::Mass(m) => Some(self.and_mass(m)?),
            Perturbation::ImaginaryPoles(w) => {
                Some(with_poles_of(DoubleIntegrator::imaginary_poles(w)?))
            }
            Perturbation::RealPoles(a) => Some(with_poles_of(DoubleIntegrator::real_poles(a)?)),
            Perturbation::Appendage { .. } | Perturbation::Entry { .. } => None,
        })
    }

    /// Linear: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    fn is_the_papers(&self) -> bool {
        true
    }

    #[inline(always)]
    fn initial_state(&self, x0: &[f64]) -> [f64; 2] {
        super::initial_components(x0)
    }

    #[inline(always)]
    fn derivative(&self, x: &[f64; 2], force: f64) -> [f64; 2] {
        let acceleration = force * self.inverse_mass;
        if self.perturbed {
            [x[1], acceleration - self.a1 * x[1] - self.a0 * x[0]]
        } else {
            [x[1], acceleration]
        }
    }

    #[inline(always)]
    fn outputs(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }

    #[inline(always)]
    fn settled(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }

    #[inline(always)]
    fn derivative_lanes<const L: usize>(
        &self,
        x: &[Lanes<L>; 2],
        force: Lanes<L>,
    ) -> [Lanes<L>; 2] {
        let acceleration = force * Lanes::splat(self.inverse_mass);
        if self.perturbed {
            let damping = Lanes::splat(self.a1) * x[1];
            [x[1], acceleration - damping - Lanes::splat(self.a0) * x[0]]
        } else {
            [x[1], acceleration]
        }
    }

    #[inline(always)]
    fn outputs_lanes<const L: usize>(&self, x: &[Lanes<L>; 2]) -> [Lanes<L>; 2] {
        *x
    }

    #[inline(always)]
    fn settled_lanes<const L: usize>(&self, x: &[Lanes<L>; 2]) -> [Lanes<L>; 2] {
        *x
    }

    fn control_authority(&self) -> Option<f64> {
        (!self.perturbed).then_some(self.inverse_mass)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_non_positive_mass() {
        assert!(DoubleIntegrator::with_mass(0.0).is_err());
        assert!(DoubleIntegrator::with_mass(-1.0).is_err());
        assert!(DoubleIntegrator::with_mass(f64::NAN).is_err());
        assert_eq!(DoubleIntegrator::with_mass(2.0).unwrap().mass(), 2.0);
    }

    #[test]
    fn pole_perturbations_have_the_stated_characteristic_polynomial() {
        // x' = A x: characteristic polynomial s² + a1 s + a0.
        let p = DoubleIntegrator::real_poles(0.25).unwrap();
        assert_eq!(p.derivative(&[1.0, 0.0], 0.0), [0.0, -0.0625]);
        assert_eq!(p.derivative(&[0.0, 1.0], 0.0), [1.0, -0.5]);
        let p = DoubleIntegrator::imaginary_poles(3.0).unwrap();
        assert_eq!(p.derivative(&[1.0, 0.0], 0.0), [0.0, -9.0]);
        assert_eq!(
            DoubleIntegrator::nominal().derivative(&[3.0, 2.0], 0.5),
            [2.0, 0.5]
        );
    }
}
