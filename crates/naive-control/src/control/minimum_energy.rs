//! The minimum-energy controllers, open loop (9)-(10) and closed loop (11)-(12).
//!
//! Open loop, with `τ` the time since the cycle began and `(q10, q20)` the state measured then:
//! $$u(\tau) = m\left(\frac{12 q_{10}}{t_f^3} + \frac{6 q_{20}}{t_f^2}\right)\tau
//!            - m\left(\frac{6 q_{10}}{t_f^2} + \frac{4 q_{20}}{t_f}\right)$$
//! Closed loop:
//! $$u(\tau) = -\frac{6m}{(t_f-\tau)^2} q_1 - \frac{4m}{t_f-\tau} q_2$$
//! with the time-to-go `t_f − τ` floored at 0.01 s, where the law is singular (conventions §2.7).
//!
//! Both drive the *unsaturated* nominal plant to the origin exactly at `t_f`, then shut off
//! ((10), (12)). Under saturation they miss, so — as the paper does — they are restarted every
//! `t_f` with the state measured at that instant as the new initial condition; the shut-off
//! branch is therefore never reached. Nominal tuning `t_f = 4.17`. Both need the mass; both are
//! zeroth order (the open-loop law only holds the sample `(q10, q20)` it was started from).

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{Controller, Measurement, Properties, SettlingBehaviour, MASS_MODEL};
use crate::error::ConfigError;
use crate::params::{Interval, ParamSpec, Params};

/// Tuning parameters of `min-energy-ol` and `min-energy-cl`.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::real(
        "tf",
        4.17,
        Interval {
            lo: crate::params::Bound::Closed(0.05),
            hi: crate::params::Bound::Unbounded,
        },
        "theoretical settling time t_f (s), also the restart period",
    )
    .tuned(1.0, 20.0),
    MASS_MODEL,
];

/// The floor on the closed-loop law's time-to-go (s).
pub const TIME_TO_GO_FLOOR: f64 = 0.01;

/// Table 1 row of the open-loop law.
pub const PROPERTIES_OPEN_LOOP: Properties = Properties {
    name: "Minimum Energy Open Loop",
    equations: "(9)-(10)",
    kind: LawKind::new(Linearity::Nltv, Continuity::Discontinuous),
    measurements: Measurements::InitialState,
    order: 0,
    mass_required: true,
    settling: SettlingBehaviour::Finite,
    settling_time_choosable: Some(true),
    umax_choosable: false,
};

/// Table 1 row of the closed-loop law.
pub const PROPERTIES_CLOSED_LOOP: Properties = Properties {
    name: "Minimum Energy Closed Loop",
    equations: "(11)-(12)",
    kind: LawKind::new(Linearity::Nltv, Continuity::Discontinuous),
    measurements: Measurements::FullState,
    ..PROPERTIES_OPEN_LOOP
};

/// Open-loop minimum-energy law (9)-(10), restarted every `t_f`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinimumEnergyOpenLoop {
    /// theoretical settling time and restart period `t_f` (s)
    pub tf: f64,
    /// controller's mass model `m`
    pub mass: f64,
}

impl MinimumEnergyOpenLoop {
    /// Build from validated parameters.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        Ok(MinimumEnergyOpenLoop {
            tf: p.get("tf"),
            mass: p.get("m"),
        })
    }
}

impl Controller for MinimumEnergyOpenLoop {
    /// The held sample `(q10, q20)`; constant between restarts.
    type State = [f64; 2];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    fn initial_state(&self, y: &Measurement) -> [f64; 2] {
        [y.q1(), y.q2()]
    }

    #[inline(always)]
    fn evaluate(&self, tau: f64, xc: &[f64; 2], _y: &Measurement) -> (f64, [f64; 2]) {
        let [q10, q20] = *xc;
        let tf = self.tf;
        let u = if tau <= tf {
            self.mass * (12.0 * q10 / (tf * tf * tf) + 6.0 * q20 / (tf * tf)) * tau
                - self.mass * (6.0 * q10 / (tf * tf) + 4.0 * q20 / tf)
        } else {
            0.0
        };
        (u, [0.0, 0.0])
    }

    fn restart_period(&self) -> Option<f64> {
        Some(self.tf)
    }

    /// The held sample drives the whole cycle's input.
    fn is_quiescent(&self, xc: &[f64; 2], bound: f64) -> bool {
        super::all_within(xc, bound)
    }
}

/// Closed-loop minimum-energy law (11)-(12), restarted every `t_f`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinimumEnergyClosedLoop {
    /// theoretical settling time and restart period `t_f` (s)
    pub tf: f64,
    /// controller's mass model `m`
    pub mass: f64,
}

impl MinimumEnergyClosedLoop {
    /// Build from validated parameters.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        Ok(MinimumEnergyClosedLoop {
            tf: p.get("tf"),
            mass: p.get("m"),
        })
    }
}

impl Controller for MinimumEnergyClosedLoop {
    type State = [f64; 0];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    #[inline(always)]
    fn evaluate(&self, tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        if tau > self.tf {
            return (0.0, []);
        }
        let inverse_to_go = 1.0 / (self.tf - tau).max(TIME_TO_GO_FLOOR);
        let u = -self.mass * inverse_to_go * (6.0 * inverse_to_go * y.q1() + 4.0 * y.q2());
        (u, [])
    }

    fn restart_period(&self) -> Option<f64> {
        Some(self.tf)
    }
}
