//! The sliding-mode controllers: discontinuous (21) [14] and continuous (22)-(23) [7].
//!
//! Discontinuous, as printed (conventions §2.10):
//! $$u = -\lambda m q_2 - k\,\mathrm{sign}(m q_1 + \lambda m q_2)$$
//! with `k, λ > 0`; infinite settling behaviour; it chatters on the sliding surface. Nominal
//! tuning `λ = 0.8`, `k = 0.2`.
//!
//! Continuous (Bhat & Bernstein 1998):
//! $$u = -\mathrm{sat}_\varepsilon\!\left(\mathrm{sign}(m q_2)|m q_2|^\alpha\right)
//!       - \mathrm{sat}_\varepsilon\!\left(\mathrm{sign}(\phi)|\phi|^{\beta}\right),\quad
//!   \phi = m q_1 + \frac{1}{2-\alpha}\mathrm{sign}(m q_2)|m q_2|^{2-\alpha}$$
//! for `α ∈ (0, 1)`. The paper prints `β = 2 − α`; Bhat & Bernstein's finite-time law has
//! `β = α/(2 − α)`, which is used here (conventions §2.11); `printed = 1` selects the printed
//! exponent.
//! `|u| ≤ 2ε`; finite settling. Nominal tuning `ε = 0.5`, `α = 0.9`. Both need the mass and
//! measure `q1, q2`; zeroth order.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{
    sat, sign, signed_power, Controller, Measurement, Properties, SettlingBehaviour, MASS_MODEL,
};
use crate::base::transcendental::powf;
use crate::base::Real;
use crate::error::ConfigError;
use crate::params::{Interval, ParamSpec, Params};

/// Tuning parameters of `dsmc`.
pub const PARAMS_DISCONTINUOUS: &[ParamSpec] = &[
    ParamSpec::real("lambda", 0.8, Interval::POSITIVE, "sliding-surface slope λ")
        .tuned_log(0.05, 10.0),
    ParamSpec::real("k", 0.2, Interval::POSITIVE, "switching gain k").tuned_log(0.01, 2.0),
    MASS_MODEL,
];

/// Table 1 row of `dsmc`.
pub const PROPERTIES_DISCONTINUOUS: Properties = Properties {
    name: "Discontinuous Sliding Mode",
    equations: "(21)",
    kind: LawKind::new(Linearity::Nlti, Continuity::Discontinuous),
    measurements: Measurements::FullState,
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
    )
    .tuned(0.05, 1.0),
    ParamSpec::real("alpha", 0.9, Interval::UNIT_OPEN, "homogeneity exponent α").tuned(0.05, 0.95),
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
    kind: LawKind::new(Linearity::Nlti, Continuity::Continuous),
    measurements: Measurements::FullState,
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

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        let m = self.mass;
        let surface = m * y.q1() + self.lambda * m * y.q2();
        (-self.lambda * m * y.q2() - self.k * sign(surface), [])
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
    /// `ε^(1/β)`: where `|φ|^β` reaches `ε` and the surface term saturates
    phi_saturates_at: f64,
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
            phi_saturates_at: powf(p.get("eps"), 1.0 / phi_exponent),
            mass: p.get("m"),
        })
    }

    /// (22)-(23) for one measurement or for lanes of them, in straight-line code: the powers
    /// are computed whatever the values, then selected.
    #[inline(always)]
    pub(crate) fn command<V: Real>(&self, _xc: [V; 0], q1: V, q2: V) -> (V, [V; 0]) {
        let splat = V::splat;
        let (eps, zero) = (splat(self.eps), splat(0.0));
        let mv = splat(self.mass) * q2;
        let speed = mv.abs();
        // One power serves both velocity terms: |mv|^(2−α) = |mv| · (|mv| / |mv|^α).
        let power = powf(speed, splat(self.alpha));
        let at_rest = speed.eq(zero);
        let velocity_term = V::select(at_rest, zero, sign(mv) * power);
        let curve = V::select(at_rest, zero, sign(mv) * speed * (speed / power));
        let phi = splat(self.mass) * q1 + curve * splat(self.inverse_two_minus_alpha);
        // Beyond `phi_saturates_at` the outer saturation clips whatever the power gives.
        let surface_power = sat(signed_power(phi, splat(self.phi_exponent)), eps);
        let surface_term = V::select(
            phi.abs().ge(splat(self.phi_saturates_at)),
            eps * sign(phi),
            surface_power,
        );
        (-sat(velocity_term, eps) - surface_term, [])
    }
}

impl Controller for ContinuousSlidingMode {
    type State = [f64; 0];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    law_on_lanes!(ContinuousSlidingMode, 0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;

    /// (22)-(23) written out with three powers, as printed.
    fn continuous_law_as_written(c: &ContinuousSlidingMode, q1: f64, q2: f64) -> f64 {
        let mv = c.mass * q2;
        let phi = c.mass * q1 + signed_power(mv, 2.0 - c.alpha) / (2.0 - c.alpha);
        -sat(signed_power(mv, c.alpha), c.eps) - sat(signed_power(phi, c.phi_exponent), c.eps)
    }

    #[test]
    fn continuous_law_matches_its_equation_with_one_power_saved() {
        for printed in [0.0, 1.0] {
            let mut params = ControllerId::ContinuousSlidingMode.nominal_params();
            params.set("printed", printed).unwrap();
            params.set("m", 1.3).unwrap();
            let law = ContinuousSlidingMode::from_params(&params).unwrap();
            let mut worst: f64 = 0.0;
            for i in -60i32..=60 {
                for j in -60i32..=60 {
                    // dense near the origin and across both saturation thresholds
                    let q1 = 1e-3 * f64::from(i) * f64::from(i.abs());
                    let q2 = 1e-3 * f64::from(j) * f64::from(j.abs());
                    let outputs = [q1, q2];
                    let y = Measurement::new(&outputs);
                    let (u, _) = law.evaluate(0.0, &[], &y);
                    let expected = continuous_law_as_written(&law, q1, q2);
                    worst = worst.max((u - expected).abs());
                }
            }
            assert!(
                worst <= 1e-14,
                "printed = {printed}: worst difference {worst:e}"
            );
        }
    }
}
