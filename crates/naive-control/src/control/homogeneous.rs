//! The homogeneous finite-time controller of Bhat & Bernstein [17], (24).
//!
//! $$u = -k_1\,\mathrm{sign}(q_1)|q_1|^{\frac{\alpha}{2-\alpha}} - k_2\,\mathrm{sign}(q_2)|q_2|^\alpha$$
//! with `k1, k2 > 0` and `α ∈ (0, 1)`. The mass does not appear in the law (robust to mass
//! variation, as long as the inertia is positive). Finite settling; zeroth order; measures
//! `q1, q2`. Nominal tuning `k1 = k2 = 0.7`, `α = 0.8`.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{signed_power, Controller, Measurement, Properties, SettlingBehaviour};
use crate::error::ConfigError;
use crate::params::{Interval, ParamSpec, Params};

/// Tuning parameters of `homogeneous`.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::real("k1", 0.7, Interval::POSITIVE, "position gain k1").tuned_log(0.05, 10.0),
    ParamSpec::real("k2", 0.7, Interval::POSITIVE, "velocity gain k2").tuned_log(0.05, 10.0),
    ParamSpec::real("alpha", 0.8, Interval::UNIT_OPEN, "homogeneity exponent α").tuned(0.05, 0.95),
];

/// Table 1 row.
pub const PROPERTIES: Properties = Properties {
    name: "Homogeneous",
    equations: "(24)",
    kind: LawKind::new(Linearity::Nlti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 0,
    mass_required: false,
    settling: SettlingBehaviour::Finite,
    settling_time_choosable: Some(false),
    umax_choosable: false,
};

/// Homogeneous law (24).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Homogeneous {
    /// position gain `k1`
    pub k1: f64,
    /// velocity gain `k2`
    pub k2: f64,
    /// exponent `α`
    pub alpha: f64,
    /// `α/(2−α)`, precomputed
    position_exponent: f64,
}

impl Homogeneous {
    /// Build from validated parameters.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        let alpha = p.get("alpha");
        Ok(Homogeneous {
            k1: p.get("k1"),
            k2: p.get("k2"),
            alpha,
            position_exponent: alpha / (2.0 - alpha),
        })
    }
}

impl Controller for Homogeneous {
    type State = [f64; 0];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        let u = -self.k1 * signed_power(y.q1, self.position_exponent)
            - self.k2 * signed_power(y.q2, self.alpha);
        (u, [])
    }
}
