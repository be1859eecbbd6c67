//! Integral augmentation (the paper's "Integral Control", conventions §4): laws whose state
//! includes the integral of the measured position error `z = ∫ y1 dt` (`y1 = q1 − r`), so that
//! a constant disturbance can be cancelled (final value theorem: an integrator in the loop).
//!
//! - `pid` — PD (3) plus `−k_i z`: `u = −k1 y1 − k2 y2 − ki z`; stable unsaturated iff
//!   `k1 k2 > ki` (`s³ + k2 s² + k1 s + ki` Hurwitz), checked.
//! - `saturation-3` — the triple-integrator nested saturation (31) on `(z, q1, q2)`:
//!   `u = −sat_umax(k_z m z + sat_ε2(k_p m q1 + sat_ε1(k_v m q2)))` with `ε1 < ε2/2 < u_max/4`.
//!   As printed every gain is 1, and then the law's linearisation `s³ + s² + s + 1 =
//!   (s + 1)(s² + 1)` is only marginally stable; the gains `k_z, k_p, k_v` (with
//!   `k_p k_v > k_z`) make it Hurwitz. The printed nesting, which leaves the integral the full
//!   authority `u_max`, is kept.
//! - `saturation-3-aw` — (31) read with anti-windup by conditional integration: the integral is
//!   held (`ż = 0`) while the outer or the middle saturation is active (`|k_z m z + sat_ε2(·)| >
//!   u_max` or `|k_p m q1 + sat_ε1(k_v m q2)| > ε2`), and integrates the position error
//!   otherwise. The literal law winds its integral up from the circle and never settles; held
//!   only while the outer saturation is active, the integral still winds to where the outer
//!   saturation is just inactive. Held as here, the law far from the origin is
//!   `−sat_ε2(k_p m q1 + sat_ε1(k_v m q2))`, whose damping has authority `ε1 < u_max/4` only: it
//!   settles every initial condition of the circle, but slowly, and with gains of its own
//!   (conventions §4.9).
//! - `homogeneous-3` — the triple-integrator homogeneous law (30) on `(z, q1, q2)`:
//!   `u = −k1 sign(z)|z|^{α/(3−2α)} − k2 sign(q1)|q1|^{α/(2−α)} − k3 sign(q2)|q2|^α`, with
//!   `s³ + k3 s² + k2 s + k1` Hurwitz (`k2 k3 > k1`, checked) and `α ∈ (0, 1)`.
//! - `direct-adaptive-i` — (32)-(33): `u = −k1 q1 − k2 q2 − φ` with the gains adapted as in
//!   (25)-(27) and `φ̇ = λ3 (p q1 + q2)`: the printed right-hand side negated, the same
//!   Lyapunov-consistent sign as for (25)-(27) (conventions §2.13, §4.6; with the printed sign
//!   the "integral" pushes the body further out: `φ` must grow with a positive error for
//!   `u = −φ` to oppose it).
//!
//! The paper gives no tunings for these laws: the nominal values below come from the tuner on
//! the paper's nominal objective (the command is next to each table), starting from the values
//! said there (conventions §4.8).

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{
    sat, signed_power, Controller, Measurement, Properties, SettlingBehaviour, MASS_MODEL,
};
use crate::base::Real;
use crate::error::ConfigError;
use crate::params::{Bound, Interval, ParamSpec, Params};

/// Tuning parameters of `pid`. The nominal values are the tuner's, from `naive-control tune
/// --controller pid --seed 0 --set pid.k1=1 --set pid.k2=1.25 --set pid.ki=0.1`.
pub const PARAMS_PID: &[ParamSpec] = &[
    ParamSpec::real(
        "k1",
        5.045646241102375,
        Interval::POSITIVE,
        "position gain k1",
    )
    .tuned_log(0.05, 20.0),
    ParamSpec::real(
        "k2",
        13.05691285624215,
        Interval::POSITIVE,
        "velocity gain k2",
    )
    .tuned_log(0.05, 20.0),
    ParamSpec::real(
        "ki",
        0.5921551604905669,
        Interval::POSITIVE,
        "integral gain ki (k1 k2 > ki)",
    )
    .tuned_log(0.001, 5.0),
];

/// Table 1 row of `pid`.
pub const PROPERTIES_PID: Properties = Properties {
    name: "PID",
    equations: "(3) + integral",
    kind: LawKind::new(Linearity::Lti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 1,
    mass_required: false,
    settling: SettlingBehaviour::Infinite,
    settling_time_choosable: None,
    umax_choosable: false,
};

/// PD plus the integral of the position error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    /// position gain
    pub k1: f64,
    /// velocity gain
    pub k2: f64,
    /// integral gain
    pub ki: f64,
}

impl Pid {
    /// Build from validated parameters; refuses `k1 k2 ≤ ki` (unstable unsaturated loop).
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        let c = Pid {
            k1: p.get("k1"),
            k2: p.get("k2"),
            ki: p.get("ki"),
        };
        if c.k1 * c.k2 <= c.ki {
            return Err(p.relation_error(
                "ki",
                format!(
                    "ki < k1·k2 = {} (s³ + k2 s² + k1 s + ki Hurwitz)",
                    c.k1 * c.k2
                ),
            ));
        }
        Ok(c)
    }
}

impl Controller for Pid {
    /// The integral of the position error.
    type State = [f64; 1];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, xc: &[f64; 1], y: &Measurement) -> (f64, [f64; 1]) {
        (
            -self.k1 * y.q1() - self.k2 * y.q2() - self.ki * xc[0],
            [y.q1()],
        )
    }

    fn is_quiescent(&self, xc: &[f64; 1], bound: f64) -> bool {
        super::all_within(xc, bound)
    }
}

/// Tuning parameters of `saturation-3` (tuned by `naive-control tune --controller saturation-3
/// --seed 0`, starting from ε1 = 0.2, ε2 = 0.45, k_z = 0.2, k_p = 1, k_v = 1.5).
pub const PARAMS_SATURATION_3: &[ParamSpec] = &[
    ParamSpec::real(
        "eps1",
        0.2,
        Interval::POSITIVE,
        "innermost saturation level ε1 (ε1 < ε2/2)",
    )
    .tuned(0.01, 0.245),
    ParamSpec::real(
        "eps2",
        0.45,
        Interval::POSITIVE,
        "middle saturation level ε2 (ε2 < u_max/2)",
    )
    .tuned(0.05, 0.49),
    ParamSpec::real(
        "umax",
        1.0,
        Interval::POSITIVE,
        "outer saturation level u_max",
    ),
    ParamSpec::real("kz", 0.2, Interval::POSITIVE, "gain on the integral k_z").tuned_log(0.01, 5.0),
    ParamSpec::real("kp", 1.0, Interval::POSITIVE, "gain on the position k_p")
        .tuned_log(0.05, 10.0),
    ParamSpec::real(
        "kv",
        1.5,
        Interval::POSITIVE,
        "gain on the velocity k_v (k_p k_v > k_z)",
    )
    .tuned_log(0.05, 10.0),
    MASS_MODEL,
];

/// Tuning parameters of `saturation-3-aw`. The nominal values are the tuner's, from
/// `naive-control tune --controller saturation-3-aw --seed 0 --set saturation-3-aw.eps1=0.242
/// --set saturation-3-aw.eps2=0.49 --set saturation-3-aw.kz=0.0046 --set saturation-3-aw.kp=0.073
/// --set saturation-3-aw.kv=0.42` (a start found by a coarse search of the five levels and gains;
/// ε2 is on the upper end of its range). Its gains are searched lower than `saturation-3`'s:
/// the held integral's law settles only with small ones.
pub const PARAMS_SATURATION_3_AW: &[ParamSpec] = &[
    ParamSpec::real(
        "eps1",
        0.24494706753222587,
        Interval::POSITIVE,
        "innermost saturation level ε1 (ε1 < ε2/2)",
    )
    .tuned(0.01, 0.245),
    ParamSpec::real(
        "eps2",
        0.49,
        Interval::POSITIVE,
        "middle saturation level ε2 (ε2 < u_max/2)",
    )
    .tuned(0.05, 0.49),
    ParamSpec::real(
        "umax",
        1.0,
        Interval::POSITIVE,
        "outer saturation level u_max",
    ),
    ParamSpec::real(
        "kz",
        0.004644879850929235,
        Interval::POSITIVE,
        "gain on the integral k_z",
    )
    .tuned_log(0.0005, 1.0),
    ParamSpec::real(
        "kp",
        0.0720596931568361,
        Interval::POSITIVE,
        "gain on the position k_p",
    )
    .tuned_log(0.01, 5.0),
    ParamSpec::real(
        "kv",
        0.3836576403427899,
        Interval::POSITIVE,
        "gain on the velocity k_v (k_p k_v > k_z)",
    )
    .tuned_log(0.05, 10.0),
    MASS_MODEL,
];

/// Table 1 row of `saturation-3-aw`.
pub const PROPERTIES_SATURATION_3_AW: Properties = Properties {
    name: "Saturation, triple integrator, anti-windup",
    ..PROPERTIES_SATURATION_3
};

/// Table 1 row of `saturation-3`.
pub const PROPERTIES_SATURATION_3: Properties = Properties {
    name: "Saturation, triple integrator",
    equations: "(31)",
    kind: LawKind::new(Linearity::Nlti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 1,
    mass_required: true,
    settling: SettlingBehaviour::Infinite,
    settling_time_choosable: None,
    umax_choosable: true,
};

/// The nested saturation (31) on the plant augmented with the position error's integral.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TripleSaturation {
    /// innermost level `ε1`
    pub eps1: f64,
    /// middle level `ε2`
    pub eps2: f64,
    /// outer level `u_max`
    pub umax: f64,
    /// gains on the integral, position and velocity
    pub gains: [f64; 3],
    /// the controller's mass model
    pub mass: f64,
    /// whether the integral is held while the outer or middle saturation is active
    /// (`saturation-3-aw`)
    pub anti_windup: bool,
}

impl TripleSaturation {
    /// Build `saturation-3` from validated parameters; refuses `ε1 ≥ ε2/2`, `ε2 ≥ u_max/2` and
    /// `k_p k_v ≤ k_z`.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        Self::build(p, false)
    }

    /// Build `saturation-3-aw` (conditional integration), with the checks of
    /// [`TripleSaturation::from_params`].
    pub fn with_anti_windup(p: &Params) -> Result<Self, ConfigError> {
        Self::build(p, true)
    }

    fn build(p: &Params, anti_windup: bool) -> Result<Self, ConfigError> {
        let c = TripleSaturation {
            eps1: p.get("eps1"),
            eps2: p.get("eps2"),
            umax: p.get("umax"),
            gains: [p.get("kz"), p.get("kp"), p.get("kv")],
            mass: p.get("m"),
            anti_windup,
        };
        if c.eps1 >= c.eps2 / 2.0 {
            return Err(p.relation_error(
                "eps1",
                format!("eps1 < eps2/2 = {} (condition of (31))", c.eps2 / 2.0),
            ));
        }
        if c.eps2 >= c.umax / 2.0 {
            return Err(p.relation_error(
                "eps2",
                format!("eps2 < umax/2 = {} (condition of (31))", c.umax / 2.0),
            ));
        }
        if c.gains[1] * c.gains[2] <= c.gains[0] {
            return Err(p.relation_error(
                "kz",
                format!(
                    "kz < kp·kv = {} (a Hurwitz linearisation)",
                    c.gains[1] * c.gains[2]
                ),
            ));
        }
        Ok(c)
    }
}

impl Controller for TripleSaturation {
    /// The integral of the position error.
    type State = [f64; 1];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, xc: &[f64; 1], y: &Measurement) -> (f64, [f64; 1]) {
        let m = self.mass;
        let [kz, kp, kv] = self.gains;
        let inner = sat(kv * m * y.q2(), self.eps1);
        let middle_input = kp * m * y.q1() + inner;
        let outer_input = kz * m * xc[0] + sat(middle_input, self.eps2);
        let held =
            self.anti_windup && (middle_input.abs() > self.eps2 || outer_input.abs() > self.umax);
        let rate = if held { 0.0 } else { y.q1() };
        (-sat(outer_input, self.umax), [rate])
    }

    fn is_quiescent(&self, xc: &[f64; 1], bound: f64) -> bool {
        super::all_within(xc, bound)
    }
}

/// Tuning parameters of `homogeneous-3`. The nominal values are the tuner's, from
/// `naive-control tune --controller homogeneous-3 --seed 0 --set homogeneous-3.k1=0.2
/// --set homogeneous-3.k2=1 --set homogeneous-3.k3=1.5 --set homogeneous-3.alpha=0.8`
/// (k2 and k3 are on the upper ends of their search ranges).
pub const PARAMS_HOMOGENEOUS_3: &[ParamSpec] = &[
    ParamSpec::real(
        "k1",
        0.0143930122369615,
        Interval::POSITIVE,
        "gain on the integral k1 (k2 k3 > k1)",
    )
    .tuned_log(0.01, 5.0),
    ParamSpec::real("k2", 10.0, Interval::POSITIVE, "gain on the position k2")
        .tuned_log(0.05, 10.0),
    ParamSpec::real("k3", 10.0, Interval::POSITIVE, "gain on the velocity k3")
        .tuned_log(0.05, 10.0),
    ParamSpec::real(
        "alpha",
        0.29784529630140877,
        Interval::UNIT_OPEN,
        "homogeneity exponent α",
    )
    .tuned(0.05, 0.95),
];

/// Table 1 row of `homogeneous-3`.
pub const PROPERTIES_HOMOGENEOUS_3: Properties = Properties {
    name: "Homogeneous, triple integrator",
    equations: "(30)",
    kind: LawKind::new(Linearity::Nlti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 1,
    mass_required: false,
    settling: SettlingBehaviour::Finite,
    settling_time_choosable: Some(false),
    umax_choosable: false,
};

/// The homogeneous law (30) on the plant augmented with the position error's integral.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TripleHomogeneous {
    /// gains on the integral, position and velocity
    pub gains: [f64; 3],
    /// the exponents `α/(3−2α)`, `α/(2−α)`, `α`
    pub exponents: [f64; 3],
}

impl TripleHomogeneous {
    /// Build from validated parameters; refuses `k2 k3 ≤ k1`.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        let alpha = p.get("alpha");
        let c = TripleHomogeneous {
            gains: [p.get("k1"), p.get("k2"), p.get("k3")],
            exponents: [alpha / (3.0 - 2.0 * alpha), alpha / (2.0 - alpha), alpha],
        };
        if c.gains[1] * c.gains[2] <= c.gains[0] {
            return Err(p.relation_error(
                "k1",
                format!(
                    "k1 < k2·k3 = {} (s³ + k3 s² + k2 s + k1 Hurwitz)",
                    c.gains[1] * c.gains[2]
                ),
            ));
        }
        Ok(c)
    }

    /// (24) with the integral state, for one run or for lanes of them.
    #[inline(always)]
    pub(crate) fn command<V: Real>(&self, xc: [V; 1], q1: V, q2: V) -> (V, [V; 1]) {
        let [k1, k2, k3] = self.gains.map(V::splat);
        let [e1, e2, e3] = self.exponents.map(V::splat);
        let u =
            -k1 * signed_power(xc[0], e1) - k2 * signed_power(q1, e2) - k3 * signed_power(q2, e3);
        (u, [q1])
    }
}

impl Controller for TripleHomogeneous {
    /// The integral of the position error.
    type State = [f64; 1];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    law_on_lanes!(TripleHomogeneous, 1);

    fn is_quiescent(&self, xc: &[f64; 1], bound: f64) -> bool {
        super::all_within(xc, bound)
    }
}

/// Tuning parameters of `direct-adaptive-i`. The nominal values are the tuner's, from
/// `naive-control tune --controller direct-adaptive-i --seed 0 --set direct-adaptive-i.lambda1=0.25
/// --set direct-adaptive-i.lambda2=1 --set direct-adaptive-i.lambda12=0 --set direct-adaptive-i.p=0.3
/// --set direct-adaptive-i.lambda3=0.1`.
pub const PARAMS_ADAPTIVE_I: &[ParamSpec] = &[
    ParamSpec::real(
        "lambda1",
        0.5101452399993776,
        Interval::POSITIVE,
        "adaptation weight λ1",
    )
    .tuned_log(0.01, 10.0),
    ParamSpec::real(
        "lambda2",
        9.160915431795233,
        Interval::POSITIVE,
        "adaptation weight λ2",
    )
    .tuned_log(0.01, 10.0),
    ParamSpec::real(
        "lambda12",
        0.579475038144527,
        Interval {
            lo: Bound::Unbounded,
            hi: Bound::Unbounded,
        },
        "cross weight λ12 (λ1 λ2 − λ12² > 0)",
    )
    .tuned(-1.0, 1.0),
    ParamSpec::real(
        "p",
        3.6114314601822435,
        Interval::POSITIVE,
        "error-signal weight p",
    )
    .tuned_log(0.01, 10.0),
    ParamSpec::real(
        "lambda3",
        0.0228284686875538,
        Interval::POSITIVE,
        "integral adaptation weight λ3",
    )
    .tuned_log(0.001, 10.0),
];

/// Table 1 row of `direct-adaptive-i`.
pub const PROPERTIES_ADAPTIVE_I: Properties = Properties {
    name: "Direct Adaptive, integral",
    equations: "(32)-(33)",
    kind: LawKind::new(Linearity::Nlti, Continuity::Continuous),
    measurements: Measurements::FullState,
    order: 3,
    mass_required: false,
    settling: SettlingBehaviour::Infinite,
    settling_time_choosable: None,
    umax_choosable: false,
};

/// The direct adaptive law with the integral term (32)-(33).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectAdaptiveIntegral {
    /// the adaptive law (25)-(27)
    pub adaptive: super::DirectAdaptive,
    /// `λ3`
    pub lambda3: f64,
}

impl DirectAdaptiveIntegral {
    /// Build from validated parameters (the weight matrix must be positive definite, as for
    /// (25)-(27)).
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        Ok(DirectAdaptiveIntegral {
            adaptive: super::DirectAdaptive::from_params(p)?,
            lambda3: p.get("lambda3"),
        })
    }
}

impl Controller for DirectAdaptiveIntegral {
    /// The adaptive gains `(k1, k2)` and the integral term `φ`.
    type State = [f64; 3];

    /// Linear in its inputs, or built from odd pieces: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    #[inline(always)]
    fn evaluate(&self, tau: f64, xc: &[f64; 3], y: &Measurement) -> (f64, [f64; 3]) {
        let (u, [dk1, dk2]) = self.adaptive.evaluate(tau, &[xc[0], xc[1]], y);
        let dphi = self.lambda3 * (self.adaptive.p * y.q1() + y.q2());
        (u - xc[2], [dk1, dk2, dphi])
    }

    fn is_quiescent(&self, xc: &[f64; 3], bound: f64) -> bool {
        xc[0] > 0.0 && xc[1] > 0.0 && xc[2].abs() <= bound
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;

    #[test]
    fn printed_unit_gains_of_31_are_refused_as_marginal_and_relations_are_checked() {
        let mut p = ControllerId::Saturation3.nominal_params();
        for (name, v) in [("kz", 1.0), ("kp", 1.0), ("kv", 1.0)] {
            p.set(name, v).unwrap();
        }
        assert!(TripleSaturation::from_params(&p).is_err());
        let mut p = ControllerId::Saturation3.nominal_params();
        p.set("eps1", 0.3).unwrap();
        assert!(TripleSaturation::from_params(&p).is_err());
        let mut p = ControllerId::Pid.nominal_params();
        p.set("ki", 1000.0).unwrap();
        assert!(Pid::from_params(&p).is_err());
        let mut p = ControllerId::Homogeneous3.nominal_params();
        p.set("k1", 100.0).unwrap();
        assert!(TripleHomogeneous::from_params(&p).is_err());
    }

    #[test]
    fn the_integral_state_integrates_the_position_error() {
        let y = Measurement::new(&[0.3, -0.2]);
        for id in [
            ControllerId::Pid,
            ControllerId::Saturation3,
            ControllerId::Homogeneous3,
        ] {
            let p = id.nominal_params();
            let rate = match id {
                ControllerId::Pid => Pid::from_params(&p).unwrap().evaluate(0.0, &[0.0], &y).1,
                ControllerId::Saturation3 => {
                    let law = TripleSaturation::from_params(&p).unwrap();
                    law.evaluate(0.0, &[0.0], &y).1
                }
                _ => {
                    let law = TripleHomogeneous::from_params(&p).unwrap();
                    law.evaluate(0.0, &[0.0], &y).1
                }
            };
            assert_eq!(rate, [0.3], "{id}");
        }
    }

    #[test]
    fn the_anti_windup_reading_holds_the_integral_only_while_a_saturation_is_active() {
        let p = ControllerId::Saturation3AntiWindup.nominal_params();
        let law = TripleSaturation::with_anti_windup(&p).unwrap();
        let literal = TripleSaturation {
            anti_windup: false,
            ..law
        };
        let near = Measurement::new(&[0.3, -0.2]);
        assert_eq!(
            law.evaluate(0.0, &[0.0], &near),
            literal.evaluate(0.0, &[0.0], &near)
        );
        // middle saturated: k_p m q1 > ε2
        let far_outputs = [2.0 * law.eps2 / (law.gains[1] * law.mass), 0.0];
        let far = Measurement::new(&far_outputs);
        assert_eq!(law.evaluate(0.0, &[0.0], &far).1, [0.0]);
        assert_eq!(literal.evaluate(0.0, &[0.0], &far).1, [far.q1()]);
        // outer saturated by the integral alone, the middle not
        let wound = [2.0 / (law.gains[0] * law.mass)];
        assert_eq!(law.evaluate(0.0, &wound, &near).1, [0.0]);
        assert_eq!(
            law.evaluate(0.0, &wound, &near).0,
            literal.evaluate(0.0, &wound, &near).0,
            "the command is the literal law's"
        );
    }
}
