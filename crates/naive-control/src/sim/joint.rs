//! The state RK4 integrates: the plant's state, the controller's own states and the energy
//! `∫ sat(u)² dt`, advanced together so the energy is a quadrature of the same order.

use crate::base::{Lanes, Real, StateVector};

/// The joint state `(plant, controller, energy)` of one run, as a lane is set up and ends.
#[derive(Debug, Clone, Copy)]
pub(super) struct Joint<PS, CS> {
    pub(super) plant: PS,
    pub(super) law: CS,
    pub(super) energy: f64,
}

/// The joint states of `L` lanes side by side, component by component (also the type of their
/// derivatives): what the stepper advances, so that every RK4 operation is one vector
/// operation across the lanes, and each lane gets the operations it would get alone.
pub(super) struct JointLanes<PS: StateVector, CS: StateVector, const L: usize> {
    pub(super) plant: PS::Wide<L>,
    pub(super) law: CS::Wide<L>,
    pub(super) energy: Lanes<L>,
}

impl<PS: StateVector, CS: StateVector, const L: usize> Clone for JointLanes<PS, CS, L> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<PS: StateVector, CS: StateVector, const L: usize> Copy for JointLanes<PS, CS, L> {}

/// `out[i] = f(out[i], k[i])` for every component `i` of two wide states.
#[inline(always)]
fn zip_components<S: StateVector, const L: usize>(
    out: &mut S::Wide<L>,
    k: &S::Wide<L>,
    f: impl Fn(Lanes<L>, Lanes<L>) -> Lanes<L>,
) {
    for (x, &k) in S::components_mut(out).iter_mut().zip(S::components(k)) {
        *x = f(*x, k);
    }
}

impl<PS: StateVector, CS: StateVector, const L: usize> JointLanes<PS, CS, L> {
    /// All components zero.
    #[inline(always)]
    pub(super) fn zero() -> Self {
        JointLanes {
            plant: PS::wide_zero(),
            law: CS::wide_zero(),
            energy: Lanes([0.0; L]),
        }
    }

    /// Lane `l`.
    #[inline(always)]
    pub(super) fn lane(&self, l: usize) -> Joint<PS, CS> {
        Joint {
            plant: PS::lane(&self.plant, l),
            law: CS::lane(&self.law, l),
            energy: self.energy.0[l],
        }
    }

    /// Set lane `l` to `x`.
    #[inline(always)]
    pub(super) fn set_lane(&mut self, l: usize, x: &Joint<PS, CS>) {
        PS::set_lane(&mut self.plant, l, &x.plant);
        CS::set_lane(&mut self.law, l, &x.law);
        self.energy.0[l] = x.energy;
    }

    /// `self + h · k`, the state at which an RK4 stage after the first is evaluated.
    #[inline(always)]
    pub(super) fn add_scaled(&self, h: f64, k: &Self) -> Self {
        let h = Lanes::splat(h);
        let mut out = *self;
        zip_components::<PS, L>(&mut out.plant, &k.plant, |x, k| x + h * k);
        zip_components::<CS, L>(&mut out.law, &k.law, |x, k| x + h * k);
        out.energy = self.energy + h * k.energy;
        out
    }

    /// The RK4 update `self + sixth · (k1 + 2 (k2 + k3) + k4)`, `sixth = h/6` computed once per
    /// step.
    #[inline(always)]
    pub(super) fn rk4_update(
        &self,
        sixth: f64,
        k1: &Self,
        k2: &Self,
        k3: &Self,
        k4: &Self,
    ) -> Self {
        let (sixth, two) = (Lanes::splat(sixth), Lanes::splat(2.0));
        let increment = |k1: Lanes<L>, k2: Lanes<L>, k3: Lanes<L>, k4: Lanes<L>| {
            sixth * (k1 + two * (k2 + k3) + k4)
        };
        let mut out = *self;
        let plant = (
            PS::components(&k1.plant),
            PS::components(&k2.plant),
            PS::components(&k3.plant),
            PS::components(&k4.plant),
        );
        for (i, x) in PS::components_mut(&mut out.plant).iter_mut().enumerate() {
            *x = *x + increment(plant.0[i], plant.1[i], plant.2[i], plant.3[i]);
        }
        let law = (
            CS::components(&k1.law),
            CS::components(&k2.law),
            CS::components(&k3.law),
            CS::components(&k4.law),
        );
        for (i, x) in CS::components_mut(&mut out.law).iter_mut().enumerate() {
            *x = *x + increment(law.0[i], law.1[i], law.2[i], law.3[i]);
        }
        out.energy = self.energy + increment(k1.energy, k2.energy, k3.energy, k4.energy);
        out
    }

    /// `other` in the lanes where `mask` is set, `self` elsewhere.
    #[inline(always)]
    pub(super) fn replaced_where(&self, mask: [bool; L], other: &Self) -> Self {
        let mut out = *self;
        zip_components::<PS, L>(&mut out.plant, &other.plant, |x, y| {
            Lanes::select(mask, y, x)
        });
        zip_components::<CS, L>(&mut out.law, &other.law, |x, y| Lanes::select(mask, y, x));
        out.energy = Lanes::select(mask, other.energy, self.energy);
        out
    }

    /// The lanes whose state has diverged: a component not finite, or the plant's state
    /// beyond `norm2`, the square of the divergence norm.
    #[inline(always)]
    pub(super) fn diverged(&self, norm2: f64) -> [bool; L] {
        let mut plant_norm2 = Lanes([0.0; L]);
        let mut finite = self.energy.is_finite_mask();
        for &x in PS::components(&self.plant) {
            plant_norm2 = plant_norm2 + x * x;
            finite = <Lanes<L>>::and(finite, x.is_finite_mask());
        }
        for &x in CS::components(&self.law) {
            finite = <Lanes<L>>::and(finite, x.is_finite_mask());
        }
        let beyond = plant_norm2.gt(Lanes::splat(norm2));
        let mut out = [false; L];
        for l in 0..L {
            out[l] = !finite[l] || beyond[l];
        }
        out
    }
}
