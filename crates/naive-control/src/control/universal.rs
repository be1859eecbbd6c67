//! The universal stabilizing controller (Ilchmann [20]), (28)-(29).
//!
//! $$\dot k = (c_1 q_1 + c_2 q_2)^2, \qquad u = -(\log k)\cos\!\left(\sqrt{\log k}\right)(c_1 q_1 + c_2 q_2)$$
//! with `c1, c2 > 0` and `k(0) ≥ 1`. A Nussbaum-type gain: it stabilises the unsaturated plant
//! whatever the sign of the mass. The paper could not make it settle under the unit saturation
//! from the circle of radius 5 and dropped it; we simulate it and report what happens. Needs no
//! mass; measures `q1, q2`; first order (the gain `k`). Nominal tuning `c1 = c2 = 1`, `k(0) = 1`.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{Controller, Measurement, Properties, SettlingBehaviour};
use crate::base::transcendental::{cos, ln};
use crate::base::Real;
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

    /// `log k`, floored at 0: k never falls below k(0) ≥ 1 (k' ≥ 0), and the floor guards
    /// RK4's stage values against rounding below 1 (and a NaN gain, which gives 0).
    #[inline(always)]
    fn log_gain<V: Real>(k: V) -> V {
        let log_k = ln(k);
        V::select(log_k.gt(V::splat(0.0)), log_k, V::splat(0.0))
    }

    /// (29) for one measurement or for lanes of them, in straight-line code.
    #[inline(always)]
    pub(crate) fn command<V: Real>(&self, xc: [V; 1], q1: V, q2: V) -> (V, [V; 1]) {
        let s = V::splat(self.c1) * q1 + V::splat(self.c2) * q2;
        let log_k = Self::log_gain(xc[0]);
        (-log_k * cos(log_k.sqrt()) * s, [s * s])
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

    law_on_lanes!(Universal, 1);

    /// With the gain frozen the law is a PD of gain `log k · cos(√log k)`: it holds the body at
    /// the origin only while that gain is positive.
    fn is_quiescent(&self, xc: &[f64; 1], _bound: f64) -> bool {
        let log_k = Self::log_gain(xc[0]);
        log_k * cos(log_k.sqrt()) > 0.0
    }
}
