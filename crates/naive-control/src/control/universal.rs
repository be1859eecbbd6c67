//! The universal stabilizing controller (Ilchmann [20]), (28)-(29).
//!
//! $$\dot k = (c_1 q_1 + c_2 q_2)^2, \qquad u = -(\log k)\cos\!\left(\sqrt{\log k}\right)(c_1 q_1 + c_2 q_2)$$
//! with `c1, c2 > 0` and `k(0) ≥ 1`. A Nussbaum-type gain: it stabilises the unsaturated plant
//! whatever the sign of the mass. The paper could not make it settle under the unit saturation
//! from the circle of radius 5 and dropped it; we simulate it and report what happens. Needs no
//! mass; measures `q1, q2`; first order (the gain `k`). Nominal tuning `c1 = c2 = 1`, `k(0) = 1`.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{Controller, Measurement, Properties, SettlingBehaviour};
use crate::error::ConfigError;
use crate::params::{Bound, Interval, ParamSpec, Params};

/// Tuning parameters of `universal`.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::real("c1", 1.0, Interval::POSITIVE, "position weight c1").tuned_log(0.05, 10.0),
    ParamSpec::real("c2", 1.0, Interval::POSITIVE, "velocity weight c2").tuned_log(0.05, 10.0),
    ParamSpec::real(
        "k0",
        1.0,
        Interval {
            lo: Bound::Closed(1.0),
            hi: Bound::Unbounded,
        },
        "initial gain k(0) ≥ 1",
    )
    .tuned_log(1.0, 100.0),
];

/// Table 1 row.
pub const PROPERTIES: Properties = Properties {
    name: "Universal Stabilizing",
    equations: "(28)-(29)",
    kind: LawKind::new(Linearity::Nlti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 1,
    mass_required: false,
    settling: SettlingBehaviour::Infinite,
    settling_time_choosable: None,
    umax_choosable: false,
};

/// Universal stabilizing law (28)-(29).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Universal {
    /// `c1`
    pub c1: f64,
    /// `c2`
    pub c2: f64,
    /// `k(0)`
    pub k0: f64,
}

impl Universal {
    /// Build from validated parameters.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        Ok(Universal {
            c1: p.get("c1"),
            c2: p.get("c2"),
            k0: p.get("k0"),
        })
    }
}

impl Controller for Universal {
    /// The adaptive gain `k`.
    type State = [f64; 1];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    fn initial_state(&self, _y: &Measurement) -> [f64; 1] {
        [self.k0]
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, xc: &[f64; 1], y: &Measurement) -> (f64, [f64; 1]) {
        let s = self.c1 * y.q1 + self.c2 * y.q2;
        // k never falls below k(0) ≥ 1 (k' ≥ 0), so log k ≥ 0; the max guards RK4's stage
        // values against rounding below 1.
        let log_k = xc[0].ln().max(0.0);
        (-log_k * log_k.sqrt().cos() * s, [s * s])
    }

    /// With the gain frozen the law is a PD of gain `log k · cos(√log k)`: it holds the body at
    /// the origin only while that gain is positive.
    fn is_quiescent(&self, xc: &[f64; 1], _bound: f64) -> bool {
        let log_k = xc[0].ln().max(0.0);
        log_k * log_k.sqrt().cos() > 0.0
    }
}
