//! The state RK4 integrates: the plant's state, the controller's own states, the energy
//! `∫ sat(u)² dt` and the ad hoc integrator's state `z = ∫ y1 dt` (Fig. 9), advanced together
//! so the two quadratures are of the same order as the rest. A loop without the integrator
//! keeps `z` at zero and skips it: each operation that advances the state takes whether the
//! loop integrates (`integrating`, the same for every step of a batch). Likewise a plant sized
//! for more states than it uses ([`Plant::state_width`](crate::plant::Plant::state_width))
//! keeps the others at zero, and each operation takes the plant's width (`plant_width`) and
//! leaves them out.

use crate::base::{Lanes, Real, StateVector};

/// The joint state `(plant, controller, energy, integral)` of one run, as a lane is set up
/// and ends.
#[derive(Debug, Clone, Copy)]
pub(super) struct Joint<PS, CS> {
    pub(super) plant: PS,
    pub(super) law: CS,
    pub(super) energy: f64,
    /// the ad hoc integrator's state `z`
    pub(super) integral: f64,
}

/// The joint states of `L` lanes side by side, component by component (also the type of their
/// derivatives): what the stepper advances, so that every RK4 operation is one vector
/// operation across the lanes, and each lane gets the operations it would get alone.
pub(super) struct JointLanes<PS: StateVector, CS: StateVector, const L: usize> {
    pub(super) plant: PS::Wide<L>,
    pub(super) law: CS::Wide<L>,
    pub(super) energy: Lanes<L>,
    pub(super) integral: Lanes<L>,
}

impl<PS: StateVector, CS: StateVector, const L: usize> Clone for JointLanes<PS, CS, L> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<PS: StateVector, CS: StateVector, const L: usize> Copy for JointLanes<PS, CS, L> {}

impl<PS: StateVector, CS: StateVector, const L: usize> JointLanes<PS, CS, L> {
    /// All components zero.
    #[inline(always)]
    pub(super) fn zero() -> Self {
        JointLanes {
            plant: PS::wide_zero(),
            law: CS::wide_zero(),
            energy: Lanes([0.0; L]),
            integral: Lanes([0.0; L]),
        }
    }

    /// Lane `l`.
    #[inline(always)]
    pub(super) fn lane(&self, l: usize) -> Joint<PS, CS> {
        Joint {
            plant: PS::lane(&self.plant, l),
            law: CS::lane(&self.law, l),
            energy: self.energy.0[l],
            integral: self.integral.0[l],
        }
    }

    /// Set lane `l` to `x`.
    #[inline(always)]
    pub(super) fn set_lane(&mut self, l: usize, x: &Joint<PS, CS>) {
        PS::set_lane(&mut self.plant, l, &x.plant);
        CS::set_lane(&mut self.law, l, &x.law);
        self.energy.0[l] = x.energy;
        self.integral.0[l] = x.integral;
    }

    /// `out = self + h · k`, the state at which an RK4 stage after the first is evaluated.
    /// Written in place, as every operation here, so that the step loop copies no state.
    #[inline(always)]
    pub(super) fn add_scaled_into(
        &self,
        h: f64,
        k: &Self,
        out: &mut Self,
        plant_width: usize,
        integrating: bool,
    ) {
        let h = Lanes::splat(h);
        let combine = |out: &mut [Lanes<L>], x: &[Lanes<L>], k: &[Lanes<L>]| {
            for ((out, &x), &k) in out.iter_mut().zip(x).zip(k) {
                *out = x + h * k;
            }
        };
        combine(
            &mut PS::components_mut(&mut out.plant)[..plant_width],
            &PS::components(&self.plant)[..plant_width],
            &PS::components(&k.plant)[..plant_width],
        );
        combine(
            CS::components_mut(&mut out.law),
            CS::components(&self.law),
            CS::components(&k.law),
        );
        out.energy = self.energy + h * k.energy;
        if integrating {
            out.integral = self.integral + h * k.integral;
        }
    }

    /// `out = self + sixth · (k1 + 2 (k2 + k3) + k4)`, the RK4 update, `sixth = h/6` computed
    /// once per step.
    #[inline(always)]
    pub(super) fn rk4_update_into(
        &self,
        sixth: f64,
        k: [&Self; 4],
        out: &mut Self,
        plant_width: usize,
        integrating: bool,
    ) {
        let (sixth, two) = (Lanes::splat(sixth), Lanes::splat(2.0));
        let update = |x: Lanes<L>, k1: Lanes<L>, k2: Lanes<L>, k3: Lanes<L>, k4: Lanes<L>| {
            x + sixth * (k1 + two * (k2 + k3) + k4)
        };
        let [k1, k2, k3, k4] = k;
        let (x, k1p, k2p, k3p, k4p) = (
            PS::components(&self.plant),
            PS::components(&k1.plant),
            PS::components(&k2.plant),
            PS::components(&k3.plant),
            PS::components(&k4.plant),
        );
        let plant = &mut PS::components_mut(&mut out.plant)[..plant_width];
        for (i, out) in plant.iter_mut().enumerate() {
            *out = update(x[i], k1p[i], k2p[i], k3p[i], k4p[i]);
        }
        let (x, k1c, k2c, k3c, k4c) = (
            CS::components(&self.law),
            CS::components(&k1.law),
            CS::components(&k2.law),
            CS::components(&k3.law),
            CS::components(&k4.law),
        );
        for (i, out) in CS::components_mut(&mut out.law).iter_mut().enumerate() {
            *out = update(x[i], k1c[i], k2c[i], k3c[i], k4c[i]);
        }
        out.energy = update(self.energy, k1.energy, k2.energy, k3.energy, k4.energy);
        if integrating {
            out.integral = update(
                self.integral,
                k1.integral,
                k2.integral,
                k3.integral,
                k4.integral,
            );
        }
    }

    /// Take `other`'s values in the lanes where `mask` is set.
    #[inline(always)]
    pub(super) fn replace_where(
        &mut self,
        mask: [bool; L],
        other: &Self,
        plant_width: usize,
        integrating: bool,
    ) {
        let take = |x: &mut [Lanes<L>], y: &[Lanes<L>]| {
            for (x, &y) in x.iter_mut().zip(y) {
                *x = Lanes::select(mask, y, *x);
            }
        };
        take(
            &mut PS::components_mut(&mut self.plant)[..plant_width],
            &PS::components(&other.plant)[..plant_width],
        );
        take(
            CS::components_mut(&mut self.law),
            CS::components(&other.law),
        );
        self.energy = Lanes::select(mask, other.energy, self.energy);
        if integrating {
            self.integral = Lanes::select(mask, other.integral, self.integral);
        }
    }

    /// The lanes whose state has diverged: a component not finite, or the plant's state
    /// beyond `norm2`, the square of the divergence norm. One comparison per lane tests both:
    /// `|x_plant|² + Σ (x − x)` over every component is NaN exactly when some component is not
    /// finite (`∞ − ∞` and `NaN − NaN` are NaN, and `x − x` is zero otherwise), and NaN fails
    /// every comparison. The plant's states beyond `plant_width` are zero, and would add
    /// zero to the sum, which is never −0 (it starts at `e − e`, zero or NaN, and adds no
    /// negative terms).
    #[inline(always)]
    #[allow(clippy::eq_op, reason = "x − x is the finiteness test")]
    pub(super) fn diverged(&self, norm2: f64, plant_width: usize, integrating: bool) -> [bool; L] {
        let mut check = self.energy - self.energy;
        if integrating {
            check = check + (self.integral - self.integral);
        }
        for &x in &PS::components(&self.plant)[..plant_width] {
            check = check + x * x + (x - x);
        }
        for &x in CS::components(&self.law) {
            check = check + (x - x);
        }
        let within = check.le(Lanes::splat(norm2));
        let mut out = [false; L];
        for l in 0..L {
            out[l] = !within[l];
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One lane of a two-state plant and a one-state law set to `(plant, law, energy,
    /// integral)`.
    fn one_lane(
        plant: [f64; 2],
        law: f64,
        energy: f64,
        integral: f64,
    ) -> JointLanes<[f64; 2], [f64; 1], 1> {
        let mut x = JointLanes::zero();
        x.set_lane(
            0,
            &Joint {
                plant,
                law: [law],
                energy,
                integral,
            },
        );
        x
    }

    /// The single comparison gives what "some component is not finite, or the plant's norm
    /// is beyond the bound" gives, for every kind of value and bound.
    #[test]
    fn divergence_is_a_non_finite_component_or_a_norm_beyond_the_bound() {
        let values = [
            0.0,
            -0.0,
            1.0,
            -3.0,
            1e200,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for bound in [1e6, 1.0, f64::INFINITY] {
            for &a in &values {
                for &b in &values {
                    for (law, energy, integral) in
                        [(0.0, 0.0, 0.0), (b, 1.0, 0.0), (1.0, b, 0.0), (1.0, 0.0, b)]
                    {
                        let x = one_lane([a, 0.5], law, energy, integral);
                        let finite = [a, 0.5, law, energy, integral]
                            .iter()
                            .all(|v| v.is_finite());
                        let expected = !finite || a * a + 0.25 > bound * bound;
                        assert_eq!(
                            x.diverged(bound * bound, 2, true),
                            [expected],
                            "plant ({a}, 0.5), law {law}, energy {energy}, \
                             integral {integral}, bound {bound}"
                        );
                    }
                }
            }
        }
    }
}
