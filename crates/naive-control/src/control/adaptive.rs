//! The direct adaptive controller of Hong & Bernstein [18], [19], (25)-(27).
//!
//! $$u = -k_1 q_1 - k_2 q_2$$
//! $$\dot k_1 = \lambda_1 p q_1^2 + (\lambda_1 + p\lambda_{12}) q_1 q_2 + \lambda_{12} q_2^2$$
//! $$\dot k_2 = \lambda_{12} p q_1^2 + (\lambda_{12} + \lambda_2 p) q_1 q_2 + \lambda_2 q_2^2$$
//!
//! The adaptation law is the Lyapunov-consistent one, i.e. the printed right-hand sides of
//! (25)-(26) negated — with the printed sign every run diverges (conventions §2.13).
//! `[[λ1, λ12], [λ12, λ2]]` must be positive definite and `p > 0` (checked when built). The gains
//! start at 0. Needs no mass; measures `q1, q2`; second order (the two gains). Nominal tuning
//! `λ1 = 0.25`, `λ2 = 1`, `λ12 = 0`, `p = 0.3`.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{Controller, Measurement, Properties, SettlingBehaviour};
use crate::error::ConfigError;
use crate::params::{Bound, Interval, ParamSpec, Params};

/// Tuning parameters of `direct-adaptive`.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::real("lambda1", 0.25, Interval::POSITIVE, "adaptation weight λ1")
        .tuned_log(0.01, 10.0),
    ParamSpec::real("lambda2", 1.0, Interval::POSITIVE, "adaptation weight λ2")
        .tuned_log(0.01, 10.0),
    ParamSpec::real(
        "lambda12",
        0.0,
        Interval {
            lo: Bound::Unbounded,
            hi: Bound::Unbounded,
        },
        "cross weight λ12 (λ1 λ2 − λ12² > 0)",
    )
    .tuned(-1.0, 1.0),
    ParamSpec::real("p", 0.3, Interval::POSITIVE, "error-signal weight p").tuned_log(0.01, 10.0),
];

/// Table 1 row.
pub const PROPERTIES: Properties = Properties {
    name: "Direct Adaptive",
    equations: "(25)-(27)",
    kind: LawKind::new(Linearity::Nlti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 2,
    mass_required: false,
    settling: SettlingBehaviour::Infinite,
    settling_time_choosable: None,
    umax_choosable: false,
};

/// Direct adaptive law (25)-(27).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectAdaptive {
    /// `λ1`
    pub lambda1: f64,
    /// `λ2`
    pub lambda2: f64,
    /// `λ12`
    pub lambda12: f64,
    /// `p`
    pub p: f64,
}

impl DirectAdaptive {
    /// Build from validated parameters; refuses a weight matrix that is not positive definite.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        let c = DirectAdaptive {
            lambda1: p.get("lambda1"),
            lambda2: p.get("lambda2"),
            lambda12: p.get("lambda12"),
            p: p.get("p"),
        };
        if c.lambda1 * c.lambda2 - c.lambda12 * c.lambda12 <= 0.0 {
            return Err(p.relation_error(
                "lambda12",
                format!(
                    "|lambda12| < sqrt(lambda1·lambda2) = {} ([[λ1, λ12], [λ12, λ2]] positive definite)",
                    (c.lambda1 * c.lambda2).sqrt()
                ),
            ));
        }
        Ok(c)
    }
}

impl Controller for DirectAdaptive {
    /// The adaptive gains `(k1, k2)`.
    type State = [f64; 2];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, xc: &[f64; 2], y: &Measurement) -> (f64, [f64; 2]) {
        let (q1, q2) = (y.q1(), y.q2());
        let (l1, l2, l12, p) = (self.lambda1, self.lambda2, self.lambda12, self.p);
        let dk1 = l1 * p * q1 * q1 + (l1 + p * l12) * q1 * q2 + l12 * q2 * q2;
        let dk2 = l12 * p * q1 * q1 + (l12 + l2 * p) * q1 * q2 + l2 * q2 * q2;
        (-xc[0] * q1 - xc[1] * q2, [dk1, dk2])
    }

    /// With frozen gains the loop is `s² + k2 s + k1`: stable only for positive gains (the
    /// gains' further drift is of the order of `∫ q²`, negligible near the origin).
    fn is_quiescent(&self, xc: &[f64; 2], _bound: f64) -> bool {
        xc[0] > 0.0 && xc[1] > 0.0
    }
}
