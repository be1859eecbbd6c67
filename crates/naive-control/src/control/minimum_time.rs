//! The minimum-time (bang–bang) controller, (8).
//!
//! $$u = -u_{max}\,\mathrm{sign}\!\left(q_2 + \mathrm{sign}(q_1)\sqrt{2|q_1|u_{max}/m}\right)$$
//! and `u = −u_max sign(q1)` on the switching curve itself.
//!
//! The paper replaces the sign functions by a hyperbolic tangent of high slope to reduce
//! chattering; here both sign functions become `tanh(22·x)`, the slope chosen to reproduce the
//! paper's Table 1 row (conventions §2.6). `slope = 0` selects the pure sign law of (8). Needs
//! the mass; measures `q1, q2`; zeroth order; `u_max = 1` nominally (the law never exceeds
//! `u_max`).

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{sign, Controller, Measurement, Properties, SettlingBehaviour, MASS_MODEL};
use crate::base::transcendental::tanh;
use crate::base::Real;
use crate::error::ConfigError;
use crate::params::{Interval, ParamSpec, Params};

/// Tuning parameters of `min-time`.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::real("umax", 1.0, Interval::POSITIVE, "control amplitude u_max"),
    ParamSpec::real(
        "slope",
        22.0,
        Interval::NON_NEGATIVE,
        "slope of tanh replacing sign (0 = the pure sign law of (8))",
    )
    .tuned_log(2.0, 200.0),
    MASS_MODEL,
];

/// Table 1 row.
pub const PROPERTIES: Properties = Properties {
    name: "Minimum Time",
    equations: "(8)",
    kind: LawKind::new(Linearity::Nlti, Continuity::Discontinuous),
    measurements: Measurements::FullState,
    order: 0,
    mass_required: true,
    settling: SettlingBehaviour::Finite,
    settling_time_choosable: Some(false),
    umax_choosable: true,
};

/// Minimum-time law (8), optionally smoothed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinimumTime {
    /// control amplitude `u_max`
    pub umax: f64,
    /// tanh slope; `0` for the pure sign law
    pub slope: f64,
    /// controller's mass model `m`
    pub mass: f64,
    /// `2 u_max / m`, precomputed
    curve_gain: f64,
}

impl MinimumTime {
    /// Build from validated parameters.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        Ok(MinimumTime {
            umax: p.get("umax"),
            slope: p.get("slope"),
            mass: p.get("m"),
            curve_gain: 2.0 * p.get("umax") / p.get("m"),
        })
    }

    /// The switching function: `tanh(slope·x)`, or `sign(x)` for `slope = 0`.
    #[inline(always)]
    fn switch<V: Real>(&self, x: V) -> V {
        if self.slope > 0.0 {
            tanh(V::splat(self.slope) * x)
        } else {
            sign(x)
        }
    }

    /// (8) for one measurement or for lanes of them, in straight-line code.
    #[inline(always)]
    pub(crate) fn command<V: Real>(&self, _xc: [V; 0], q1: V, q2: V) -> (V, [V; 0]) {
        let curve = self.switch(q1) * (q1.abs() * V::splat(self.curve_gain)).sqrt();
        let s = q2 + curve;
        let minus_umax = V::splat(-self.umax);
        let switched = minus_umax * self.switch(s);
        let u = if self.slope == 0.0 {
            // On the switching curve itself the pure sign law pushes along it.
            V::select(s.eq(V::splat(0.0)), minus_umax * sign(q1), switched)
        } else {
            switched
        };
        (u, [])
    }
}

impl Controller for MinimumTime {
    type State = [f64; 0];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    law_on_lanes!(MinimumTime, 0);
}
