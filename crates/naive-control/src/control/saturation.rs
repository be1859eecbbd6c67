//! The nested-saturation controller of Teel [6], in the slightly generalised form (13).
//!
//! $$u = -\mathrm{sat}_{u_{max}}\!\left[b m q_2 + \mathrm{sat}_\varepsilon\!\left(a m q_1 + \tfrac{a}{b} m q_2\right)\right]$$
//!
//! The zero solution is attractive for all `a, b > 0` when `ε < u_max/2` (an extension of the
//! proof in [6]); that relation is checked when the controller is built. Nominal tuning
//! `ε = 0.49`, `u_max = 1`, `a = b = 1`, `m = 1`, which is Teel's original law. Needs the mass;
//! measures `q1, q2`; zeroth order; `|u| ≤ u_max` by construction.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{sat, Controller, Measurement, Properties, SettlingBehaviour, MASS_MODEL};
use crate::error::ConfigError;
use crate::params::{Interval, ParamSpec, Params};

/// Tuning parameters of `saturation`.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::real(
        "eps",
        0.49,
        Interval::POSITIVE,
        "inner saturation level ε (must be < u_max/2)",
    )
    .tuned(0.01, 0.49),
    ParamSpec::real(
        "umax",
        1.0,
        Interval::POSITIVE,
        "outer saturation level u_max",
    ),
    ParamSpec::real("a", 1.0, Interval::POSITIVE, "inner gain a").tuned_log(0.05, 10.0),
    ParamSpec::real("b", 1.0, Interval::POSITIVE, "outer gain b").tuned_log(0.05, 10.0),
    MASS_MODEL,
];

/// Table 1 row.
pub const PROPERTIES: Properties = Properties {
    name: "Saturation",
    equations: "(13)",
    kind: LawKind::new(Linearity::Nlti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 0,
    mass_required: true,
    settling: SettlingBehaviour::Infinite,
    settling_time_choosable: None,
    umax_choosable: true,
};

/// Nested-saturation law (13).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NestedSaturation {
    /// inner level `ε < u_max/2`
    pub eps: f64,
    /// outer level `u_max`
    pub umax: f64,
    /// inner gain `a`
    pub a: f64,
    /// outer gain `b`
    pub b: f64,
    /// controller's mass model `m`
    pub mass: f64,
    /// `a/b`, precomputed
    a_over_b: f64,
}

impl NestedSaturation {
    /// Build from validated parameters; refuses `ε ≥ u_max/2`.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        let c = NestedSaturation {
            eps: p.get("eps"),
            umax: p.get("umax"),
            a: p.get("a"),
            b: p.get("b"),
            mass: p.get("m"),
            a_over_b: p.get("a") / p.get("b"),
        };
        if c.eps >= c.umax / 2.0 {
            return Err(p.relation_error(
                "eps",
                format!(
                    "eps < umax/2 = {} (stability condition of (13))",
                    c.umax / 2.0
                ),
            ));
        }
        Ok(c)
    }
}

impl Controller for NestedSaturation {
    type State = [f64; 0];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        let m = self.mass;
        let inner = sat(self.a * m * y.q1() + self.a_over_b * m * y.q2(), self.eps);
        (-sat(self.b * m * y.q2() + inner, self.umax), [])
    }
}
