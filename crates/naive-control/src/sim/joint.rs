//! The state RK4 integrates: the plant's state, the controller's own states and the energy
//! `∫ sat(u)² dt`, advanced together so the energy is a quadrature of the same order.

use crate::base::StateVector;

/// The joint state `(plant, controller, energy)`; also the type of its derivative.
#[derive(Debug, Clone, Copy)]
pub(super) struct Joint<PS, CS> {
    pub(super) plant: PS,
    pub(super) law: CS,
    pub(super) energy: f64,
}

impl<PS: StateVector, CS: StateVector> Joint<PS, CS> {
    /// All components zero.
    #[inline(always)]
    pub(super) fn zero() -> Self {
        Joint {
            plant: PS::zero(),
            law: CS::zero(),
            energy: 0.0,
        }
    }

    /// `self + h · k`, the state at which an RK4 stage after the first is evaluated.
    #[inline(always)]
    pub(super) fn add_scaled(&self, h: f64, k: &Self) -> Self {
        Joint {
            plant: self.plant.add_scaled(h, &k.plant),
            law: self.law.add_scaled(h, &k.law),
            energy: self.energy + h * k.energy,
        }
    }

    /// The RK4 update with `sixth = h/6` computed once per step.
    #[inline(always)]
    pub(super) fn rk4_update(
        &self,
        sixth: f64,
        k1: &Self,
        k2: &Self,
        k3: &Self,
        k4: &Self,
    ) -> Self {
        Joint {
            plant: self
                .plant
                .rk4_update(sixth, &k1.plant, &k2.plant, &k3.plant, &k4.plant),
            law: self
                .law
                .rk4_update(sixth, &k1.law, &k2.law, &k3.law, &k4.law),
            energy: self.energy + sixth * (k1.energy + 2.0 * (k2.energy + k3.energy) + k4.energy),
        }
    }

    /// Whether every component is finite.
    #[inline(always)]
    pub(super) fn is_finite(&self) -> bool {
        self.plant.is_finite() && self.law.is_finite() && self.energy.is_finite()
    }
}
