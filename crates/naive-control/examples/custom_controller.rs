//! A control law of your own, run through the same studies as the paper's laws.
//!
//! The law is the proximate time-optimal servomechanism (PTOS; Workman, 1987), which is not in
//! the paper: bang–bang-like far from the target, linear near it. With position error
//! `e = −q1` and the unit saturation (`a = 1/m`, the largest acceleration),
//!
//! ```text
//! u = sat(k2 · (f(e) − q2)),   f(e) = (k1/k2)·e                       for |e| ≤ a/k1,
//!                              f(e) = sign(e)·(√(2·α·a·|e|) − a/k2)   otherwise,
//! ```
//!
//! with `k2 = √(2·k1/α)`, which makes `f` continuous. `k1 > 0` is the linear gain and
//! `α ∈ (0, 1]` the share of the full acceleration the braking curve assumes.
//!
//! The example runs it next to PD through the nominal study, the mass sweep of Fig. 4 and the
//! tuner, and prints its NAST next to PD's:
//!
//! ```text
//! cargo run --release --example custom_controller
//! ```

use naive_control::control::{Controller, ControllerId, Measurement};
use naive_control::engine::LawDefinition;
use naive_control::error::ConfigError;
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{Runner, Study};
use naive_control::params::{Interval, ParamSpec, Params};
use naive_control::sim::SimConfig;
use naive_control::tuning::{tune, TuneRequest};

/// The PTOS law, built from its two parameters.
#[derive(Debug, Clone)]
struct Ptos {
    k1: f64,
    k2: f64,
    alpha: f64,
    /// the largest acceleration, `1/m` of the law's mass model
    a: f64,
}

/// The parameter table: names, nominal values, allowed ranges and the ranges the tuner
/// searches, exactly as the built-in laws declare theirs.
const PARAMS: &[ParamSpec] = &[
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
    fn from_params(p: &Params) -> Result<Self, ConfigError> {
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

fn print_nast(label: &str, nast: Option<f64>, settled: usize) {
    match nast {
        Some(nast) => println!("  {label:<28} NAST {nast:7.2} s"),
        None => println!("  {label:<28} {settled}/20 settle"),
    }
}

fn main() -> Result<(), ConfigError> {
    let ptos = LawDefinition::new("ptos", PARAMS, Ptos::from_params)?;
    let config = SimConfig::default();

    println!("Nominal study (20 initial conditions on the circle of radius 5):");
    let laws = vec![ptos.build_nominal()?, ControllerId::Pd.build_nominal()?];
    let nominal = Runner::new(&Study::nominal(laws.clone(), config)).run();
    for c in &nominal.controllers {
        print_nast(&c.id, c.points[0].nast, c.points[0].settled);
    }

    println!("Mass sweep (Fig. 4): NAST against the true mass m");
    let sweep = Runner::new(&TestId::Mass.study(laws).config(config).build()?).run();
    for c in &sweep.controllers {
        for point in &c.points {
            let label = format!("{} at m = {}", c.id, point.value.unwrap_or(f64::NAN));
            print_nast(&label, point.nast, point.settled);
        }
    }

    println!("Tuned for the fastest nominal settling (same search and budget for both):");
    for law in [ptos, ControllerId::Pd.definition()] {
        let mut request = TuneRequest::for_law(law, Default::default());
        request.budget = 120;
        let result = tune(&request, &|| {})?;
        let params: Vec<String> = result
            .params
            .0
            .iter()
            .map(|(name, value)| format!("{name} = {value:.4}"))
            .collect();
        print_nast(&result.id, result.nast, result.tuned.settled);
        println!("  {:<28} at {}", "", params.join(", "));
    }
    Ok(())
}
