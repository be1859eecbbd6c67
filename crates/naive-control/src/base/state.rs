//! Fixed-size state vectors for the integrator.
//!
//! The closed loop's state is a plant state, a controller state and the running energy
//! integral, each a plain `[f64; N]`; the integrator only needs `x + h·k`, so this small trait
//! is all it asks of them. Arrays keep every step allocation-free and let the compiler unroll
//! the RK4 update for each concrete size.
//!
//! A batch of runs keeps its states side by side, component by component
//! ([`StateVector::Wide`]), so that the step loop advances every run with the same vector
//! instructions; each lane gets exactly the operations it would get alone.

use super::Lanes;

/// A state the RK4 integrator can advance.
pub trait StateVector: Copy + Send + Sync + std::fmt::Debug {
    /// The number of components.
    const DIM: usize;
    /// All components zero.
    fn zero() -> Self;
    /// `self + h · k`.
    fn add_scaled(&self, h: f64, k: &Self) -> Self;
    /// `self + sixth · (k1 + 2 k2 + 2 k3 + k4)`, the RK4 update with `sixth = h/6`.
    fn rk4_update(&self, sixth: f64, k1: &Self, k2: &Self, k3: &Self, k4: &Self) -> Self;
    /// Whether every component is finite.
    fn is_finite(&self) -> bool;
    /// The components.
    fn as_slice(&self) -> &[f64];
    /// The components, to write.
    fn as_mut_slice(&mut self) -> &mut [f64];
    /// The state with components `values` (`values.len() ≥ DIM`).
    fn from_slice(values: &[f64]) -> Self;

    /// `L` states side by side: one [`Lanes`] per component.
    type Wide<const L: usize>: Copy;
    /// `L` zero states.
    fn wide_zero<const L: usize>() -> Self::Wide<L>;
    /// The `DIM` components of `L` states, each as lanes.
    fn components<const L: usize>(wide: &Self::Wide<L>) -> &[Lanes<L>];
    /// The `DIM` components of `L` states, each as lanes, to write.
    fn components_mut<const L: usize>(wide: &mut Self::Wide<L>) -> &mut [Lanes<L>];

    /// Lane `l` of `wide`.
    fn lane<const L: usize>(wide: &Self::Wide<L>, l: usize) -> Self;

    /// Set lane `l` of `wide` to `value`.
    #[inline(always)]
    fn set_lane<const L: usize>(wide: &mut Self::Wide<L>, l: usize, value: &Self) {
        for (component, &v) in Self::components_mut(wide).iter_mut().zip(value.as_slice()) {
            component.0[l] = v;
        }
    }
}

impl<const N: usize> StateVector for [f64; N] {
    const DIM: usize = N;

    #[inline(always)]
    fn zero() -> Self {
        [0.0; N]
    }

    #[inline(always)]
    fn add_scaled(&self, h: f64, k: &Self) -> Self {
        let mut out = *self;
        for i in 0..N {
            out[i] += h * k[i];
        }
        out
    }

    #[inline(always)]
    fn rk4_update(&self, sixth: f64, k1: &Self, k2: &Self, k3: &Self, k4: &Self) -> Self {
        let mut out = *self;
        for i in 0..N {
            out[i] += sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        out
    }

    #[inline(always)]
    fn is_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }

    #[inline(always)]
    fn as_slice(&self) -> &[f64] {
        self
    }

    #[inline(always)]
    fn as_mut_slice(&mut self) -> &mut [f64] {
        self
    }

    fn from_slice(values: &[f64]) -> Self {
        std::array::from_fn(|i| values[i])
    }

    type Wide<const L: usize> = [Lanes<L>; N];

    #[inline(always)]
    fn wide_zero<const L: usize>() -> Self::Wide<L> {
        [Lanes([0.0; L]); N]
    }

    #[inline(always)]
    fn components<const L: usize>(wide: &Self::Wide<L>) -> &[Lanes<L>] {
        wide
    }

    #[inline(always)]
    fn components_mut<const L: usize>(wide: &mut Self::Wide<L>) -> &mut [Lanes<L>] {
        wide
    }

    #[inline(always)]
    fn lane<const L: usize>(wide: &Self::Wide<L>, l: usize) -> Self {
        let mut out = [0.0; N];
        for (value, component) in out.iter_mut().zip(wide) {
            *value = component.0[l];
        }
        out
    }
}
