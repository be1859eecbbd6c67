//! How a sampled controller's own states advance from one sample to the next (conventions
//! §3.11): the law sees the sample `y_k` held over the period, so its states follow
//! `dxc/dt = f(xc, y_k)` for `Ts`. Linear states take that exactly, by the zero-order-hold
//! discretisation `xc ← Φ xc + Γ y_k` with `[Φ Γ; 0 I] = exp([A B; 0 0]·Ts)` (the matrix
//! exponential of `nalgebra`); any others take one RK4 step of length `Ts`, which is what a
//! digital implementation of a nonlinear law that integrates its states once a period does.
//! A discrete-time law's states take its own difference equation.

use crate::base::{Lanes, Real, StateVector};
use crate::control::{Controller, LinearDynamics};

/// The update of the law's states over one sample period.
#[derive(Debug, Clone)]
pub(super) enum LawUpdate {
    /// the law has no states
    Stateless,
    /// linear states: `xc ← Φ xc + Γ y`, `Φ` (`n × n`) and `Γ` (`n × m`) row by row
    Exact {
        phi: Vec<f64>,
        gamma: Vec<f64>,
        states: usize,
        inputs: usize,
    },
    /// one RK4 step of length `Ts` with the measurement held
    Rk4,
}

impl LawUpdate {
    /// The update of `law`'s states sampled every `period` seconds.
    pub(super) fn of<C: Controller>(law: &C, period: f64) -> Self {
        if C::State::DIM == 0 {
            return LawUpdate::Stateless;
        }
        // the exact update works on the stack, for as many states as a plant may have
        if C::State::DIM > crate::base::MAX_PLANT_STATES {
            return LawUpdate::Rk4;
        }
        if let Some(difference) = law.difference_equation() {
            return as_update(&difference).unwrap_or(LawUpdate::Rk4);
        }
        match law.linear_dynamics() {
            Some(dynamics) => exact(&dynamics, period).unwrap_or(LawUpdate::Rk4),
            None => LawUpdate::Rk4,
        }
    }
}

/// A discrete-time law's own `xc_{k+1} = A xc_k + B y_k` as the update; `None` when its
/// shapes do not fit.
fn as_update(difference: &LinearDynamics) -> Option<LawUpdate> {
    let (n, m) = (difference.a.nrows(), difference.b.ncols());
    if difference.a.ncols() != n || difference.b.nrows() != n {
        return None;
    }
    Some(LawUpdate::Exact {
        phi: (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| difference.a[(i, j)])
            .collect(),
        gamma: (0..n)
            .flat_map(|i| (0..m).map(move |k| (i, k)))
            .map(|(i, k)| difference.b[(i, k)])
            .collect(),
        states: n,
        inputs: m,
    })
}

/// The exact discretisation of `dynamics` over `period`; `None` when its shapes do not fit
/// or its exponential is not finite.
fn exact(dynamics: &LinearDynamics, period: f64) -> Option<LawUpdate> {
    let (n, m) = (dynamics.a.nrows(), dynamics.b.ncols());
    if dynamics.a.ncols() != n || dynamics.b.nrows() != n {
        return None;
    }
    let mut block = nalgebra::DMatrix::<f64>::zeros(n + m, n + m);
    block
        .view_mut((0, 0), (n, n))
        .copy_from(&(&dynamics.a * period));
    block
        .view_mut((0, n), (n, m))
        .copy_from(&(&dynamics.b * period));
    let e = block.exp();
    if !e.iter().all(|v| v.is_finite()) {
        return None;
    }
    let phi = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| e[(i, j)])
        .collect();
    let gamma = (0..n)
        .flat_map(|i| (0..m).map(move |k| (i, k)))
        .map(|(i, k)| e[(i, n + k)])
        .collect();
    Some(LawUpdate::Exact {
        phi,
        gamma,
        states: n,
        inputs: m,
    })
}

/// `xc ← Φ xc + Γ y` for `L` lanes, components `xc` and measured outputs `y`.
#[inline(always)]
pub(super) fn exact_update<const L: usize>(
    (phi, gamma, states, inputs): (&[f64], &[f64], usize, usize),
    xc: &mut [Lanes<L>],
    y: &[Lanes<L>],
) {
    let mut next = [Lanes([0.0; L]); crate::base::MAX_PLANT_STATES];
    let states = states.min(xc.len()).min(next.len());
    for (i, out) in next.iter_mut().enumerate().take(states) {
        let mut sum = Lanes([0.0; L]);
        for (j, x) in xc.iter().enumerate().take(states) {
            sum = sum + Lanes::splat(phi[i * states + j]) * *x;
        }
        for (k, v) in y.iter().enumerate().take(inputs) {
            sum = sum + Lanes::splat(gamma[i * inputs + k]) * *v;
        }
        *out = sum;
    }
    xc[..states].copy_from_slice(&next[..states]);
}
