//! The proximate time-optimal servomechanism (PTOS; Workman, 1987), a law that is not in the
//! paper: bang–bang-like far from the target, linear near it. With position error `e = −q1`
//! and the unit saturation (`a = 1/m`, the largest acceleration),
//!
//! ```text
//! u = sat(k2 · (f(e) − q2)),   f(e) = (k1/k2)·e                       for |e| ≤ a/k1,
//!                              f(e) = sign(e)·(√(2·α·a·|e|) − a/k2)   otherwise,
//! ```
//!
//! with `k2 = √(2·k1/α)`, which makes `f` continuous. `k1 > 0` is the linear gain and
//! `α ∈ (0, 1]` the share of the full acceleration the braking curve assumes.
//!
//! Shared by the examples `custom_controller` (the library's studies) and `own_cli` (a
//! command line of one's own).

use naive_control::control::{Controller, Measurement};
use naive_control::engine::LawDefinition;
use naive_control::error::ConfigError;
use naive_control::params::{Interval, ParamSpec, Params};

/// The law's definition, named `ptos`: its parameter table and constructor.
pub fn definition() -> Result<LawDefinition, ConfigError> {
    LawDefinition::new("ptos", PARAMS, Ptos::from_params)
}

/// The PTOS law, built from its two parameters.
#[derive(Debug, Clone)]
pub struct Ptos {
    k1: f64,
    k2: f64,
    alpha: f64,
    /// the largest acceleration, `1/m` of the law's mass model
    a: f64,
}

/// The parameter table: names, nominal values, allowed ranges and the ranges the tuner
/// searches, exactly as the built-in laws declare theirs.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::real("k1", 1.0, Interval::POSITIVE, "the linear region's gain")
        .tuned_log(0.05, 20.0),
    ParamSpec::real(
        "alpha",
        0.8,
        Interval::closed(0.05, 1.0),
        "the share of the full acceleration the braking curve assumes",
    )
    .tuned(0.2, 1.0),
    ParamSpec::real("m", 1.0, Interval::POSITIVE, "the law's model of the mass"),
];

impl Ptos {
    /// The law at the parameters `p` (of the table [`PARAMS`]).
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        let (k1, alpha) = (p.get("k1"), p.get("alpha"));
        Ok(Ptos {
            k1,
            k2: (2.0 * k1 / alpha).sqrt(),
            alpha,
            a: 1.0 / p.get("m"),
        })
    }
}

impl Controller for Ptos {
    /// A static law: no states of its own.
    type State = [f64; 0];

    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        let e = -y.q1();
        let f = if e.abs() <= self.a / self.k1 {
            self.k1 / self.k2 * e
        } else {
            e.signum() * ((2.0 * self.alpha * self.a * e.abs()).sqrt() - self.a / self.k2)
        };
        let u = (self.k2 * (f - y.q2())).clamp(-1.0, 1.0);
        (u, [])
    }
}
