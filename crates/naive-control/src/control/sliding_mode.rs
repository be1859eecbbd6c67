//! The sliding-mode controllers: discontinuous (21) [14] and continuous (22)-(23) [7].
//!
//! Discontinuous, as printed (SPEC §2):
//! $$u = -\lambda m q_2 - k\,\mathrm{sign}(m q_1 + \lambda m q_2)$$
//! with `k, λ > 0`; infinite settling behaviour; it chatters on the sliding surface. Nominal
//! tuning `λ = 0.8`, `k = 0.2`.
//!
//! Continuous (Bhat & Bernstein 1998):
//! $$u = -\mathrm{sat}_\varepsilon\!\left(\mathrm{sign}(m q_2)|m q_2|^\alpha\right)
//!       - \mathrm{sat}_\varepsilon\!\left(\mathrm{sign}(\phi)|\phi|^{\beta}\right),\quad
//!   \phi = m q_1 + \frac{1}{2-\alpha}\mathrm{sign}(m q_2)|m q_2|^{2-\alpha}$$
//! for `α ∈ (0, 1)`. The paper prints `β = 2 − α`; Bhat & Bernstein's finite-time law has
//! `β = α/(2 − α)`, which SPEC §2 adopts; `printed = 1` selects the printed exponent.
//! `|u| ≤ 2ε`; finite settling. Nominal tuning `ε = 0.5`, `α = 0.9`. Both need the mass and
//! measure `q1, q2`; zeroth order.

use super::{
    sat, sign, signed_power, Controller, Measurement, Properties, SettlingBehaviour, MASS_MODEL,
};
use crate::error::ConfigError;
use crate::params::{Interval, ParamSpec, Params};

/// Tuning parameters of `dsmc`.
pub const PARAMS_DISCONTINUOUS: &[ParamSpec] = &[
    ParamSpec::real("lambda", 0.8, Interval::POSITIVE, "sliding-surface slope λ"),
    ParamSpec::real("k", 0.2, Interval::POSITIVE, "switching gain k"),
    MASS_MODEL,
];

/// Table 1 row of `dsmc`.
pub const PROPERTIES_DISCONTINUOUS: Properties = Properties {
    name: "Discontinuous Sliding Mode",
    equations: "(21)",
    kind: "NLTI, Disc.",
    measurements: "q1, q2",
    order: 0,
    mass_required: true,
    settling: SettlingBehaviour::Infinite,
    settling_time_choosable: None,
    umax_choosable: false,
};

/// Tuning parameters of `csmc`.
pub const PARAMS_CONTINUOUS: &[ParamSpec] = &[
    ParamSpec::real(
        "eps",
        0.5,
        Interval::POSITIVE,
        "saturation level ε (|u| ≤ 2ε)",
    ),
    ParamSpec::real("alpha", 0.9, Interval::UNIT_OPEN, "homogeneity exponent α"),
    ParamSpec::integer(
        "printed",
        0.0,
        Interval::closed(0.0, 1.0),
        "1 = the printed exponent 2−α on φ instead of α/(2−α)",
    ),
    MASS_MODEL,
];

/// Table 1 row of `csmc`.
pub const PROPERTIES_CONTINUOUS: Properties = Properties {
    name: "Continuous Sliding Mode",
    equations: "(22)-(23)",
    kind: "NLTI, Cont.",
    measurements: "q1, q2",
    order: 0,
    mass_required: true,
    settling: SettlingBehaviour::Finite,
    settling_time_choosable: Some(false),
    umax_choosable: true,
};

/// Discontinuous sliding-mode law (21).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscontinuousSlidingMode {
    /// surface slope `λ`
    pub lambda: f64,
    /// switching gain `k`
    pub k: f64,
    /// controller's mass model `m`
    pub mass: f64,
}

impl DiscontinuousSlidingMode {
    /// Build from validated parameters.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        Ok(DiscontinuousSlidingMode {
            lambda: p.get("lambda"),
            k: p.get("k"),
            mass: p.get("m"),
        })
    }
}

impl Controller for DiscontinuousSlidingMode {
    type State = [f64; 0];

    #[inline(always)]
    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        let m = self.mass;
        let surface = m * y.q1 + self.lambda * m * y.q2;
        (-self.lambda * m * y.q2 - self.k * sign(surface), [])
    }
}

/// Continuous sliding-mode law (22)-(23).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousSlidingMode {
    /// saturation level `ε`
    pub eps: f64,
    /// exponent `α ∈ (0, 1)`
    pub alpha: f64,
    /// exponent on `φ`: `α/(2−α)` (default) or the printed `2−α`
    pub phi_exponent: f64,
    /// `1/(2−α)`, precomputed
    inverse_two_minus_alpha: f64,
    /// controller's mass model `m`
    pub mass: f64,
}

impl ContinuousSlidingMode {
    /// Build from validated parameters.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        let alpha = p.get("alpha");
        let phi_exponent = if p.get("printed") == 1.0 {
            2.0 - alpha
        } else {
            alpha / (2.0 - alpha)
        };
        Ok(ContinuousSlidingMode {
            eps: p.get("eps"),
            alpha,
            phi_exponent,
            inverse_two_minus_alpha: 1.0 / (2.0 - alpha),
            mass: p.get("m"),
        })
    }
}

impl Controller for ContinuousSlidingMode {
    type State = [f64; 0];

    #[inline(always)]
    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        let mv = self.mass * y.q2;
        let a = self.alpha;
        let phi = self.mass * y.q1 + signed_power(mv, 2.0 - a) * self.inverse_two_minus_alpha;
        let u = -sat(self.eps, signed_power(mv, a))
            - sat(self.eps, signed_power(phi, self.phi_exponent));
        (u, [])
    }
}
