//! The lowest layer: plain data and the paper's notation, shared by every module and
//! importing nothing from the crate, so every other dependency runs one way (model → law →
//! driver → experiment → consumers).
//!
//! - [`StateVector`]: the fixed-size states the integrator advances;
//! - [`Measurement`] and [`Sensing`]: what a sensor hands a controller;
//! - [`sat`], [`sign`], [`signed_power`]: the paper's functions.

mod state;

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

/// `sat_ε(u)` of the paper's notation: `u` clipped to `[−ε, ε]`.
#[inline(always)]
pub fn sat(eps: f64, u: f64) -> f64 {
    u.clamp(-eps, eps)
}

/// `sign(u)` of the paper's notation, with `sign(0) = 0` (unlike `f64::signum`).
#[inline(always)]
pub fn sign(u: f64) -> f64 {
    if u > 0.0 {
        1.0
    } else if u < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// `sign(x)·|x|^p`, the signed power used by the finite-time laws.
#[inline(always)]
pub fn signed_power(x: f64, p: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        sign(x) * x.abs().powf(p)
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
        assert_eq!(sat(0.5, 2.0), 0.5);
        assert!(all_within(&[0.1, -0.1], 0.1));
        assert!(!all_within(&[0.2], 0.1));
    }
}
