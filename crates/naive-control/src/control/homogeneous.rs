//! The homogeneous finite-time controller of Bhat & Bernstein [17], (24).
//!
//! $$u = -k_1\,\mathrm{sign}(q_1)|q_1|^{\frac{\alpha}{2-\alpha}} - k_2\,\mathrm{sign}(q_2)|q_2|^\alpha$$
//! with `k1, k2 > 0` and `α ∈ (0, 1)`. The mass does not appear in the law (robust to mass
//! variation, as long as the inertia is positive). Finite settling; zeroth order; measures
//! `q1, q2`. Nominal tuning `k1 = k2 = 0.7`, `α = 0.8`.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{signed_power, Controller, Measurement, Properties, SettlingBehaviour};
use crate::base::Real;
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

    /// (24) for one measurement or for lanes of them.
    #[inline(always)]
    pub(crate) fn command<V: Real>(&self, _xc: [V; 0], q1: V, q2: V) -> (V, [V; 0]) {
        let u = V::splat(-self.k1) * signed_power(q1, V::splat(self.position_exponent))
            - V::splat(self.k2) * signed_power(q2, V::splat(self.alpha));
        (u, [])
    }
}

impl Controller for Homogeneous {
    type State = [f64; 0];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    law_on_lanes!(Homogeneous, 0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::Lanes;
    use crate::control::{
        ContinuousSlidingMode, ControllerId, MinimumTime, TripleHomogeneous, Universal,
    };
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Four measurements spread over the laws' range, zeros and signs included.
    fn measurements(rng: &mut ChaCha8Rng) -> [[f64; 2]; 4] {
        let mut value = || match rng.random_range(0..8) {
            0 => 0.0,
            _ => {
                let magnitude = 10f64.powf(rng.random_range(-12.0..3.0));
                if rng.random_bool(0.5) {
                    magnitude
                } else {
                    -magnitude
                }
            }
        };
        std::array::from_fn(|_| [value(), value()])
    }

    /// The batch path (on this CPU possibly the copy compiled for AVX2 and FMA) gives the bits
    /// of the generic command compiled for the baseline, lane by lane, and one run alone gives
    /// the bits of its lane.
    #[test]
    fn lanes_give_the_baseline_bits() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let homogeneous = Homogeneous::from_params(&ControllerId::Homogeneous.nominal_params());
        let csmc = ContinuousSlidingMode::from_params(
            &ControllerId::ContinuousSlidingMode.nominal_params(),
        );
        let triple = TripleHomogeneous::from_params(&ControllerId::Homogeneous3.nominal_params());
        let (homogeneous, csmc, triple) = (homogeneous.unwrap(), csmc.unwrap(), triple.unwrap());
        let minimum_time =
            MinimumTime::from_params(&ControllerId::MinimumTime.nominal_params()).unwrap();
        let universal = Universal::from_params(&ControllerId::Universal.nominal_params()).unwrap();
        for _ in 0..20_000 {
            let outputs = measurements(&mut rng);
            let y = outputs.each_ref().map(|m| Measurement::new(m));
            let (q1, q2) = (Lanes(outputs.map(|m| m[0])), Lanes(outputs.map(|m| m[1])));
            let xc = [rng.random_range(-5.0..5.0); 4];
            // the universal law's gain, k ≥ 1 up to where cos(√ln k) has turned many times
            let gain: [f64; 4] = std::array::from_fn(|_| 10f64.powf(rng.random_range(0.0..300.0)));
            let batch = [
                homogeneous
                    .evaluate_lanes(0.0, &[[]; 4], &y)
                    .map(|(u, _)| u),
                csmc.evaluate_lanes(0.0, &[[]; 4], &y).map(|(u, _)| u),
                triple
                    .evaluate_lanes(0.0, &xc.map(|x| [x]), &y)
                    .map(|(u, _)| u),
                minimum_time
                    .evaluate_lanes(0.0, &[[]; 4], &y)
                    .map(|(u, _)| u),
                universal
                    .evaluate_lanes(0.0, &gain.map(|k| [k]), &y)
                    .map(|(u, _)| u),
            ];
            let baseline = [
                homogeneous.command([], q1, q2).0,
                csmc.command([], q1, q2).0,
                triple.command([Lanes(xc)], q1, q2).0,
                minimum_time.command([], q1, q2).0,
                universal.command([Lanes(gain)], q1, q2).0,
            ];
            for (law, (batch, baseline)) in batch.iter().zip(&baseline).enumerate() {
                for l in 0..4 {
                    assert_eq!(
                        batch[l].to_bits(),
                        baseline.0[l].to_bits(),
                        "law {law}, {:?}",
                        y[l]
                    );
                }
            }
            let alone = homogeneous.evaluate(0.0, &[], &y[0]).0;
            assert_eq!(alone.to_bits(), batch[0][0].to_bits(), "{:?}", y[0]);
        }
    }
}
