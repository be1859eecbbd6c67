//! The lowest layer: plain data and the paper's notation, shared by every module and
//! importing nothing from the crate but its error type, so every other dependency runs one way (model → law →
//! driver → experiment → consumers).
//!
//! - [`StateVector`]: the fixed-size states the integrator advances;
//! - [`InitialPoint`]: a run's whole initial state;
//! - [`Measurement`] and [`Sensing`]: what a sensor hands a controller (the plant's outputs)
//!   and what a law reads of them;
//! - [`sat`], [`sign`], [`signed_power`]: the paper's functions;
//! - [`format_number`]: how every message and table writes a number;
//! - [`json_number`]: a result's numbers read back from its JSON, `null` as NaN;
//! - [`Quantizer`]: the uniform quantisation of a converter (ADC, DAC).

mod initial_point;
pub mod json_number;
mod lanes;
mod quantizer;
mod state;
pub mod transcendental;

pub use initial_point::{InitialPoint, PointLengthError, MAX_PLANT_STATES};
pub use lanes::{Lanes, Real, Word, Words};
pub use quantizer::{Quantizer, MAX_BITS as MAX_CONVERTER_BITS};

pub use state::StateVector;

use serde::Serialize;

/// The most outputs a plant may have (and a law may read): `y = C x` has at most this many
/// rows.
pub const MAX_OUTPUTS: usize = 16;

/// Which of the plant's outputs `y = C x` a controller reads (conventions §1.1).
///
/// The paper's laws read position and velocity, the plant's first two outputs, or position
/// alone, its first; a law of one's own may read the first `n`. A law that needs more outputs
/// than a plant has is refused before any run ([`Sensing::problem`]).
///
/// ```
/// use naive_control::base::Sensing;
/// assert_eq!(Sensing::FullState.outputs(), 2);
/// assert_eq!(Sensing::Outputs(3).problem(3), None);
/// assert!(Sensing::FullState.problem(1).unwrap().contains("2 outputs"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sensing {
    /// outputs 1 and 2, read as position and velocity: `y = (q1, q2)` on the paper's plants
    FullState,
    /// output 1, read as position: `y = q1` (every other output handed over as NaN)
    Position,
    /// the first `n` outputs, each read as it is
    Outputs(usize),
}

impl Sensing {
    /// How many of the plant's outputs the law reads (the first ones).
    pub const fn outputs(self) -> usize {
        match self {
            Sensing::FullState => 2,
            Sensing::Position => 1,
            Sensing::Outputs(n) => n,
        }
    }

    /// What the law reads, for messages.
    pub fn describe(self) -> String {
        match self {
            Sensing::FullState => "position and velocity (outputs 1 and 2)".to_string(),
            Sensing::Position => "position (output 1)".to_string(),
            Sensing::Outputs(1) => "output 1".to_string(),
            Sensing::Outputs(n) => format!("outputs 1 to {n}"),
        }
    }

    /// Why a law reading this cannot run on a plant of `available` outputs, or `None` when
    /// it can.
    pub fn problem(self, available: usize) -> Option<String> {
        let needed = self.outputs();
        (needed > available).then(|| {
            let plural = |n: usize| if n == 1 { "" } else { "s" };
            format!(
                "the law reads {}, {needed} output{}, and the plant has {available} output{}",
                self.describe(),
                plural(needed),
                plural(available)
            )
        })
    }
}

/// A measurement `y` handed to a controller: the plant's outputs `y = C x` after the delay,
/// the noise and the reference (subtracted from the first output).
///
/// Output `k` is [`Measurement::output`]`(k)`; the paper's laws read the first two as
/// position and velocity ([`Measurement::q1`], [`Measurement::q2`]). An output the plant does
/// not have reads NaN, and for [`Sensing::Position`] the sensor sets every output after the
/// first to NaN, so a position-only law that read the velocity by mistake would poison its
/// run and be caught as a non-finite (diverged) result.
///
/// ```
/// use naive_control::base::Measurement;
/// let outputs = [0.5, -1.0, 2.0];
/// let y = Measurement::new(&outputs);
/// assert_eq!((y.q1(), y.q2(), y.output(2)), (0.5, -1.0, 2.0));
/// assert!(y.output(3).is_nan());
/// assert_eq!(y.outputs().len(), 3);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<'a> {
    outputs: &'a [f64],
}

impl<'a> Measurement<'a> {
    /// The measurement of the outputs `outputs`, in order.
    #[inline(always)]
    pub const fn new(outputs: &'a [f64]) -> Self {
        Measurement { outputs }
    }

    /// Every output, in order.
    #[inline(always)]
    pub const fn outputs(&self) -> &'a [f64] {
        self.outputs
    }

    /// Output `k` (from 0), NaN when the plant has no such output.
    #[inline(always)]
    pub fn output(&self, k: usize) -> f64 {
        self.outputs.get(k).copied().unwrap_or(f64::NAN)
    }

    /// The measured position: output 1.
    #[inline(always)]
    pub fn q1(&self) -> f64 {
        self.output(0)
    }

    /// The measured velocity: output 2 (NaN when not measured).
    #[inline(always)]
    pub fn q2(&self) -> f64 {
        self.output(1)
    }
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

/// The first two outputs of the measurements of `L` lanes, `(q1, q2)`, as two lanes of values
/// (NaN where a measurement has no such output).
#[inline(always)]
pub fn measurement_lanes<const L: usize>(y: &[Measurement<'_>; L]) -> (Lanes<L>, Lanes<L>) {
    let mut q1 = [0.0; L];
    let mut q2 = [0.0; L];
    for l in 0..L {
        q1[l] = y[l].q1();
        q2[l] = y[l].q2();
    }
    (Lanes(q1), Lanes(q2))
}

/// Output `k` of the outputs of `L` lanes held component by component (`y`), NaN in every
/// lane when there is no such output.
#[inline(always)]
pub fn output_lanes<const L: usize>(y: &[Lanes<L>], k: usize) -> Lanes<L> {
    y.get(k).copied().unwrap_or(Lanes([f64::NAN; L]))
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
