//! The proportional–derivative controller, (3).
//!
//! $$u = -k_1 q_1 - k_2 q_2$$
//!
//! The paper prints `q̇2` in the derivative term; for the double integrator the derivative of
//! position is `q2`, which is what a PD law feeds back (conventions §2.4). Globally asymptotically
//! stable under the unit saturation for all `k1, k2 > 0` ([8], [10], [11]). Nominal tuning:
//! `k1 = 1`, `k2 = 1.25`. Needs no mass; measures `q1, q2`; zeroth order.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{Controller, Measurement, Properties, SettlingBehaviour};
use crate::error::ConfigError;
use crate::params::{Interval, ParamSpec, Params};

/// Tuning parameters of `pd`.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::real("k1", 1.0, Interval::POSITIVE, "position gain k1").tuned_log(0.05, 20.0),
    ParamSpec::real("k2", 1.25, Interval::POSITIVE, "velocity gain k2").tuned_log(0.05, 20.0),
];

/// Table 1 row.
pub const PROPERTIES: Properties = Properties {
    name: "PD",
    equations: "(3)",
    kind: LawKind::new(Linearity::Lti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 0,
    mass_required: false,
    settling: SettlingBehaviour::Infinite,
    settling_time_choosable: None,
    umax_choosable: false,
};

/// PD law (3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pd {
    /// position gain `k1 > 0`
    pub k1: f64,
    /// velocity gain `k2 > 0`
    pub k2: f64,
}

impl Pd {
    /// Build from validated parameters.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        Ok(Pd {
            k1: p.get("k1"),
            k2: p.get("k2"),
        })
    }
}

impl Controller for Pd {
    type State = [f64; 0];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        (-self.k1 * y.q1() - self.k2 * y.q2(), [])
    }
}
