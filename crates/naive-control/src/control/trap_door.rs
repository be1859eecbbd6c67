//! The trap-door controller of Bupp et al. [13], (14)-(19).
//!
//! $$\dot x_c = A_c x_c + B_c q_1, \qquad u = C_c(\tau) x_c + D_c(\tau) q_1$$
//! with `A_c = [[0, 1], [−k/m0, 0]]`, `B_c = [0, k/m0]ᵀ`, `C_c = [k 0]`, `D_c = −K − k` while the
//! cycle runs and `0` after it (17). The law emulates a virtual mass `m0` tied to the body by a
//! spring `k`, the body being tied to the origin by a spring `K`; with (18)
//! $$\frac{k}{K} = \frac{m_0}{m} = \frac{4(2(p-n)+1)^2}{(4n+1)(4p+3)}$$
//! all the energy sits in the virtual mass at (19)
//! $$t_f = \frac{\pi}{2}\sqrt{\frac{(4n+1)(4p+3)m}{K}}$$
//! when the body is exactly at rest at the origin, and the trap door (the shut-off) closes.
//!
//! `B_c = [0, k/m0]ᵀ` — the printed `k/m` gives no finite settling — and `x_c(0) = (q1(0), 0)`
//! (the virtual mass starts at rest beside the body); conventions §2.9. Under saturation the
//! body misses the origin, so the law restarts every `t_f` with `x_c = (q1, 0)`. The shut-off
//! branch applies only for `τ > t_f`, so the last RK4 stage of a cycle (at `τ = t_f` exactly)
//! still sees the active law, its left limit. Nominal tuning `n = p = 0`, `K = 3/7`, giving
//! `k = 4/7`, `m0 = 4/3`, `t_f = (π/2)√7 ≈ 4.156`. Needs the mass; measures `q1` only; second
//! order.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{Controller, Measurement, Properties, Sensing, SettlingBehaviour, MASS_MODEL};
use crate::error::ConfigError;
use crate::params::{Interval, ParamSpec, Params};
use std::f64::consts::FRAC_PI_2;

/// Tuning parameters of `trap-door`.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::integer("n", 0.0, Interval::closed(0.0, 20.0), "integer n of (18)").tuned(0.0, 4.0),
    ParamSpec::integer("p", 0.0, Interval::closed(0.0, 20.0), "integer p of (18)").tuned(0.0, 4.0),
    ParamSpec::real(
        "K",
        3.0 / 7.0,
        Interval::POSITIVE,
        "virtual spring to ground K",
    )
    .tuned_log(0.05, 5.0),
    MASS_MODEL,
];

/// Table 1 row.
pub const PROPERTIES: Properties = Properties {
    name: "Trap Door",
    equations: "(14)-(19)",
    kind: LawKind::new(Linearity::Ltv, Continuity::Continuous),
    measurements: Measurements::Position,
    order: 2,
    mass_required: true,
    settling: SettlingBehaviour::Finite,
    settling_time_choosable: Some(true),
    umax_choosable: false,
};

/// Trap-door law (14)-(19), restarted every `t_f`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrapDoor {
    /// virtual spring to ground `K`
    pub big_k: f64,
    /// virtual coupling spring `k` (from (18))
    pub k: f64,
    /// virtual mass `m0` (from (18))
    pub m0: f64,
    /// theoretical settling time and restart period `t_f` (19), s
    pub tf: f64,
    /// `k/m0`, precomputed
    coupling: f64,
}

impl TrapDoor {
    /// Build from validated parameters: `k`, `m0` and `t_f` follow from (18)-(19).
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        let (n, pp, big_k, m) = (p.get("n"), p.get("p"), p.get("K"), p.get("m"));
        let ratio = 4.0 * (2.0 * (pp - n) + 1.0).powi(2) / ((4.0 * n + 1.0) * (4.0 * pp + 3.0));
        let tf = FRAC_PI_2 * ((4.0 * n + 1.0) * (4.0 * pp + 3.0) * m / big_k).sqrt();
        Ok(TrapDoor {
            big_k,
            k: ratio * big_k,
            m0: ratio * m,
            tf,
            coupling: (ratio * big_k) / (ratio * m),
        })
    }
}

impl Controller for TrapDoor {
    /// The virtual mass's position and velocity.
    type State = [f64; 2];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    fn sensing(&self) -> Sensing {
        Sensing::Position
    }

    fn initial_state(&self, y: &Measurement) -> [f64; 2] {
        [y.q1(), 0.0]
    }

    #[inline(always)]
    fn evaluate(&self, tau: f64, xc: &[f64; 2], y: &Measurement) -> (f64, [f64; 2]) {
        let w = self.coupling;
        let dxc = [xc[1], -w * xc[0] + w * y.q1()];
        let u = if tau <= self.tf {
            self.k * xc[0] - (self.big_k + self.k) * y.q1()
        } else {
            0.0
        };
        (u, dxc)
    }

    fn restart_period(&self) -> Option<f64> {
        Some(self.tf)
    }

    /// The virtual mass can hold energy that the coupling spring hands back to the body.
    fn is_quiescent(&self, xc: &[f64; 2], bound: f64) -> bool {
        super::all_within(xc, bound)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;
    use nalgebra::{Matrix4, Vector4};

    #[test]
    fn nominal_tuning_matches_the_paper() {
        let c = TrapDoor::from_params(&ControllerId::TrapDoor.nominal_params()).unwrap();
        assert!((c.k - 4.0 / 7.0).abs() < 1e-15);
        assert!((c.m0 - 4.0 / 3.0).abs() < 1e-15);
        assert!((c.tf - FRAC_PI_2 * 7f64.sqrt()).abs() < 1e-12);
    }

    /// The closed loop of the unsaturated nominal plant and (14)-(17) is linear:
    /// `z = (q1, q2, xc1, xc2)`. Its transition matrix over `[0, t_f]` must send every start
    /// `(q10, q20, q10, 0)` to a body at rest at the origin.
    #[test]
    fn transition_matrix_sends_the_unsaturated_plant_to_the_origin_at_tf() {
        for (n, p) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (2.0, 1.0)] {
            let mut params = ControllerId::TrapDoor.nominal_params();
            params.set("n", n).unwrap();
            params.set("p", p).unwrap();
            let c = TrapDoor::from_params(&params).unwrap();
            let w = c.k / c.m0;
            let a = Matrix4::new(
                0.0,
                1.0,
                0.0,
                0.0, //
                -(c.big_k + c.k),
                0.0,
                c.k,
                0.0, //
                0.0,
                0.0,
                0.0,
                1.0, //
                w,
                0.0,
                -w,
                0.0,
            );
            let phi = (a * c.tf).exp();
            for (q10, q20) in [(5.0, 0.0), (0.0, 5.0), (-3.0, 4.0), (1.0, -2.0)] {
                let z = phi * Vector4::new(q10, q20, q10, 0.0);
                assert!(z[0].abs() < 1e-9 && z[1].abs() < 1e-9, "n={n} p={p}: {z}");
            }
        }
    }
}
