//! A plant of your own, under the paper's laws and tests.
//!
//! The plant is a double integrator with Coulomb friction, smoothed so that RK4 keeps its
//! order: `m·q2' = f − Fc·tanh(q2/vs)` (written out in `shared/coulomb.rs`, which the example
//! `own_cli` of the command line shares). Every law and every test that changes the sensor, the
//! actuator or the signals (delay, noise, rate limit, backlash, relay, dead zone, disturbances,
//! commands) runs on it as it is; the mass test runs because the plant says how its mass
//! changes ([`Plant::perturbed`]). The step loop is compiled for this plant and each law.
//!
//! ```text
//! cargo run --release --example custom_plant
//! ```

#[path = "shared/coulomb.rs"]
mod coulomb;

use coulomb::CoulombFriction;
use naive_control::control::{ControllerId, Homogeneous, Lqg, MinimumTime, NestedSaturation, Pd};
use naive_control::engine::AnyController;
use naive_control::error::ConfigError;
use naive_control::experiment::suite::{Grid, SignalOptions, TestId};
use naive_control::experiment::{Runner, Study};
use naive_control::sim::SimConfig;
use naive_control::tuning::{tune, TuneRequest};

fn print_point(label: &str, nast: Option<f64>, settled: usize, runs: usize) {
    match nast {
        Some(nast) => println!("  {label:<32} NAST {nast:7.2} s"),
        None => println!("  {label:<32} {settled}/{runs} settle"),
    }
}

fn main() -> Result<(), ConfigError> {
    let plant = CoulombFriction::new(1.0, 0.2, 0.01)?;
    let config = SimConfig::default();
    // Each law named with its type, so that only these five laws' step loops are compiled
    // for the plant (`ControllerId::build_nominal_for` takes the law at run time and compiles
    // every built-in law's).
    let laws: Vec<AnyController<CoulombFriction>> = vec![
        ControllerId::Pd.build_nominal_as::<Pd, _>()?,
        ControllerId::LqgFullState.build_nominal_as::<Lqg, _>()?,
        ControllerId::MinimumTime.build_nominal_as::<MinimumTime, _>()?,
        ControllerId::Saturation.build_nominal_as::<NestedSaturation, _>()?,
        ControllerId::Homogeneous.build_nominal_as::<Homogeneous, _>()?,
    ];

    println!("Nominal study on the plant with Coulomb friction Fc = 0.2:");
    let nominal = Runner::new(&Study::nominal_on(plant, laws.clone(), config)).run();
    for c in &nominal.controllers {
        let point = &c.points[0];
        print_point(&c.id, point.nast, point.settled, point.runs.len());
    }

    let signals = SignalOptions::default();
    for (test, values) in [(TestId::Mass, &[0.5, 2.0][..]), (TestId::Delay, &[0.2][..])] {
        println!("{test} test on the same plant:");
        let grid = Grid {
            values: Some(values),
            m0: None,
        };
        let study = test
            .study(laws.clone())
            .on(plant)
            .config(config)
            .grid(grid)
            .signals(&signals)
            .build()?;
        for c in &Runner::new(&study).run().controllers {
            for point in &c.points {
                let label = format!(
                    "{} at {} = {}",
                    c.id,
                    study.parameter.as_deref().unwrap_or(""),
                    point.value.unwrap_or(f64::NAN)
                );
                print_point(&label, point.nast, point.settled, point.runs.len());
            }
        }
    }

    println!("PD tuned for this plant:");
    let mut request = TuneRequest::for_law(ControllerId::Pd.definition_as::<Pd, _>()?, plant);
    request.budget = 120;
    let result = tune(&request, &|| {})?;
    print_point(
        "pd, paper's tuning",
        result.baseline_nast,
        result.baseline.settled,
        20,
    );
    print_point("pd, tuned", result.nast, result.tuned.settled, 20);
    println!("  reproduce with: {}", result.set_args.join(" "));
    Ok(())
}
