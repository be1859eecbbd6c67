//! The ad hoc integrator of Fig. 9 (the paper: "for the remaining controllers, an ad hoc
//! integrator was added"): any law `C`, with `−k_I ∫ y1 dt` added to its command, where `y1`
//! is the measured position error. The wrapper is itself a [`Controller`], so it runs in every
//! study; with `k_I = 0` its command is the wrapped law's, bit for bit.

use super::{Controller, Measurement, Sensing};
use crate::base::{Lanes, StateVector};
use crate::error::ConfigError;
use std::marker::PhantomData;

/// The most states the wrapper holds: the wrapped law's and the integral (the built-in laws
/// have at most three).
pub const CAPACITY: usize = 8;

/// The wrapped law's states followed by the integral, packed in one array.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Augmented<S> {
    packed: [f64; CAPACITY],
    law: PhantomData<S>,
}

impl<S: StateVector> Augmented<S> {
    /// Pack the law's states and the integral `z` (`S::DIM < CAPACITY`, which
    /// [`AdHocIntegrator::new`] checks).
    pub fn new(inner: &S, z: f64) -> Self {
        let mut packed = [0.0; CAPACITY];
        packed[..S::DIM].copy_from_slice(inner.as_slice());
        packed[S::DIM] = z;
        Augmented {
            packed,
            law: PhantomData,
        }
    }

    /// The wrapped law's states.
    pub fn inner(&self) -> S {
        S::from_slice(&self.packed[..S::DIM])
    }

    /// The integral of the position error.
    pub fn integral(&self) -> f64 {
        self.packed[S::DIM]
    }
}

impl<S: StateVector> StateVector for Augmented<S> {
    const DIM: usize = S::DIM + 1;

    #[inline(always)]
    fn zero() -> Self {
        Augmented {
            packed: [0.0; CAPACITY],
            law: PhantomData,
        }
    }

    #[inline(always)]
    fn add_scaled(&self, h: f64, k: &Self) -> Self {
        let mut out = *self;
        for i in 0..Self::DIM {
            out.packed[i] += h * k.packed[i];
        }
        out
    }

    #[inline(always)]
    fn rk4_update(&self, sixth: f64, k1: &Self, k2: &Self, k3: &Self, k4: &Self) -> Self {
        let mut out = *self;
        for i in 0..Self::DIM {
            out.packed[i] +=
                sixth * (k1.packed[i] + 2.0 * (k2.packed[i] + k3.packed[i]) + k4.packed[i]);
        }
        out
    }

    #[inline(always)]
    fn is_finite(&self) -> bool {
        self.packed[..Self::DIM].iter().all(|v| v.is_finite())
    }

    fn as_slice(&self) -> &[f64] {
        &self.packed[..Self::DIM]
    }

    fn from_slice(values: &[f64]) -> Self {
        let mut out = Self::zero();
        out.packed[..Self::DIM].copy_from_slice(&values[..Self::DIM]);
        out
    }

    type Wide<const L: usize> = [Lanes<L>; CAPACITY];

    #[inline(always)]
    fn wide_zero<const L: usize>() -> Self::Wide<L> {
        [Lanes([0.0; L]); CAPACITY]
    }

    #[inline(always)]
    fn components<const L: usize>(wide: &Self::Wide<L>) -> &[Lanes<L>] {
        &wide[..Self::DIM]
    }

    #[inline(always)]
    fn components_mut<const L: usize>(wide: &mut Self::Wide<L>) -> &mut [Lanes<L>] {
        &mut wide[..Self::DIM]
    }

    #[inline(always)]
    fn lane<const L: usize>(wide: &Self::Wide<L>, l: usize) -> Self {
        let mut out = Self::zero();
        for (value, component) in out.packed[..Self::DIM].iter_mut().zip(wide) {
            *value = component.0[l];
        }
        out
    }
}

/// A law with the ad hoc integrator: `u = u_C − k_I z`, `ż = y1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdHocIntegrator<C> {
    law: C,
    gain: f64,
}

impl<C: Controller> AdHocIntegrator<C> {
    /// Wrap `law` with the integrator of gain `gain` (finite, `≥ 0`); the law must have fewer
    /// than `CAPACITY` (8) states.
    pub fn new(law: C, gain: f64) -> Result<Self, ConfigError> {
        if !(gain.is_finite() && gain >= 0.0) {
            return Err(ConfigError::OutOfRange {
                name: "integrator".into(),
                value: gain,
                allowed: "[0, inf): the ad hoc integrator's gain k_I".into(),
            });
        }
        if C::State::DIM >= CAPACITY {
            return Err(ConfigError::OutOfRange {
                name: "integrator".into(),
                value: gain,
                allowed: format!(
                    "no ad hoc integrator around a law of {} states (at most {})",
                    C::State::DIM,
                    CAPACITY - 1
                ),
            });
        }
        Ok(AdHocIntegrator { law, gain })
    }

    /// The wrapped law.
    pub fn law(&self) -> &C {
        &self.law
    }

    /// The integrator gain `k_I`.
    pub fn gain(&self) -> f64 {
        self.gain
    }
}

impl<C: Controller> Controller for AdHocIntegrator<C> {
    type State = Augmented<C::State>;

    fn is_odd(&self) -> bool {
        self.law.is_odd()
    }

    fn sensing(&self) -> Sensing {
        self.law.sensing()
    }

    fn initial_state(&self, y: &Measurement) -> Self::State {
        Augmented::new(&self.law.initial_state(y), 0.0)
    }

    #[inline(always)]
    fn evaluate(&self, tau: f64, xc: &Self::State, y: &Measurement) -> (f64, Self::State) {
        let (u, rate) = self.law.evaluate(tau, &xc.inner(), y);
        let u = if self.gain == 0.0 {
            u
        } else {
            u - self.gain * xc.integral()
        };
        (u, Augmented::new(&rate, y.q1))
    }

    fn restart_period(&self) -> Option<f64> {
        self.law.restart_period()
    }

    /// The law restarts; the integrator, which is not the law's, keeps its value.
    fn restart(&self, xc: &Self::State, y: &Measurement) -> Self::State {
        Augmented::new(&self.law.restart(&xc.inner(), y), xc.integral())
    }

    fn is_quiescent(&self, xc: &Self::State, bound: f64) -> bool {
        self.law.is_quiescent(&xc.inner(), bound)
            && (self.gain == 0.0 || xc.integral().abs() <= bound)
    }
}
