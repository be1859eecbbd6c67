//! The lowest layer: plain data and the paper's notation, shared by every module and
//! importing nothing from the crate, so every other dependency runs one way (model → law →
//! driver → experiment → consumers).
//!
//! - [`StateVector`]: the fixed-size states the integrator advances;
//! - [`Measurement`] and [`Sensing`]: what a sensor hands a controller;
//! - [`sat`], [`sign`], [`signed_power`]: the paper's functions;
//! - [`format_number`]: how every message and table writes a number;
//! - [`json_number`]: a result's numbers read back from its JSON, `null` as NaN.

pub mod json_number;
mod lanes;
mod state;
pub mod transcendental;

pub use lanes::{Lanes, Real, Word, Words};

pub use state::StateVector;

use serde::Serialize;

/// What a controller measures: `C = I` (full state) or `C = [1 0]` (position only), (1)-(2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sensing {
    /// `y = (q1, q2)`
    FullState,
    /// `y = q1`
    Position,
}

/// A measurement `y` handed to a controller.
///
/// For [`Sensing::Position`] the sensor sets `q2` to NaN, so a position-only law that read the
/// velocity by mistake would poison its run and be caught as a non-finite (diverged) result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// measured position
    pub q1: f64,
    /// measured velocity (NaN when not measured)
    pub q2: f64,
}

/// Whether every component of `x` is within `bound` of zero.
pub(crate) fn all_within(x: &[f64], bound: f64) -> bool {
    x.iter().all(|v| v.abs() <= bound)
}

/// `sat_ε(u)` of the paper's notation: `u` clipped to `[−ε, ε]` (NaN stays NaN), for one
/// value or for lanes. The value comes first and the limit second, as in numpy's `clip` and the
/// Python package's `sat(x, limit)`, and the comparisons are that function's, in its order
/// (`−ε` below it, else `ε` above it, else `u`), so a recorded Python law gets its bits even
/// for a negative limit.
///
/// ```
/// use naive_control::base::sat;
/// assert_eq!(sat(-2.0, 0.5), -0.5);
/// assert_eq!(sat(0.25, 0.5), 0.25);
/// assert_eq!(sat(0.0, -1.0), 1.0);
/// ```
#[inline(always)]
pub fn sat<V: Real>(u: V, eps: V) -> V {
    V::select(u.lt(-eps), -eps, V::select(u.gt(eps), eps, u))
}

/// `sign(u)` of the paper's notation, with `sign(0) = 0` (unlike `f64::signum`).
#[inline(always)]
pub fn sign<V: Real>(u: V) -> V {
    let zero = V::splat(0.0);
    let negative = V::select(u.lt(zero), V::splat(-1.0), zero);
    V::select(u.gt(zero), V::splat(1.0), negative)
}

/// `sign(x)·|x|^p` (`p > 0`), the signed power used by the finite-time laws.
#[inline(always)]
pub fn signed_power<V: Real>(x: V, p: V) -> V {
    let magnitude = transcendental::powf(x.abs(), p);
    V::select(x.eq(V::splat(0.0)), V::splat(0.0), magnitude.copysign(x))
}

/// The states of `L` lanes as `N` lanes of values, one per component.
#[inline(always)]
pub fn state_lanes<const N: usize, const L: usize>(xc: &[[f64; N]; L]) -> [Lanes<L>; N] {
    let mut out = [Lanes([0.0; L]); N];
    for (l, state) in xc.iter().enumerate() {
        for (lanes, &value) in out.iter_mut().zip(state) {
            lanes.0[l] = value;
        }
    }
    out
}

/// A law's `(command, state rates)` given as lanes, one pair per lane.
#[inline(always)]
pub fn per_lane_output<const N: usize, const L: usize>(
    command: Lanes<L>,
    rates: [Lanes<L>; N],
) -> [(f64, [f64; N]); L] {
    let mut out = [(0.0, [0.0; N]); L];
    for (l, (u, state)) in out.iter_mut().enumerate() {
        *u = command.0[l];
        for (value, lanes) in state.iter_mut().zip(&rates) {
            *value = lanes.0[l];
        }
    }
    out
}

/// The measurements of `L` lanes as two lanes of values, `(q1, q2)`.
#[inline(always)]
pub fn measurement_lanes<const L: usize>(y: &[Measurement; L]) -> (Lanes<L>, Lanes<L>) {
    let mut q1 = [0.0; L];
    let mut q2 = [0.0; L];
    for l in 0..L {
        q1[l] = y[l].q1;
        q2[l] = y[l].q2;
    }
    (Lanes(q1), Lanes(q2))
}

/// `value` in its shortest round-trip form, in exponent notation when very large or small
/// (`1e308`, not 309 digits; `2.5e-7`, not `0.00000025`).
///
/// ```
/// use naive_control::base::format_number;
/// assert_eq!(format_number(1e308), "1e308");
/// assert_eq!(format_number(0.001), "0.001");
/// assert_eq!(format_number(-2.5e-7), "-2.5e-7");
/// assert_eq!(format_number(200000.0), "200000");
/// ```
pub fn format_number(value: f64) -> String {
    let magnitude = value.abs();
    if value.is_finite() && magnitude != 0.0 && !(1e-4..1e6).contains(&magnitude) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_and_signed_power_follow_the_paper() {
        assert_eq!(sign(0.0), 0.0);
        assert_eq!(sign(-2.0), -1.0);
        assert_eq!(signed_power(-8.0, 1.0 / 3.0), -2.0);
        assert_eq!(signed_power(0.0, 0.5), 0.0);
        assert_eq!(sat(2.0, 0.5), 0.5);
        assert_eq!(sat(-2.0, 0.5), -0.5);
        assert_eq!(sat(-0.25, 0.5), -0.25);
        assert!(all_within(&[0.1, -0.1], 0.1));
        assert!(!all_within(&[0.2], 0.1));
    }
}
