//! A plant of your own, under the paper's laws and tests.
//!
//! The plant is a double integrator with Coulomb friction, smoothed so that RK4 keeps its
//! order: `m·q2' = f − Fc·tanh(q2/vs)`. Every law and every test that changes the sensor, the
//! actuator or the signals (delay, noise, rate limit, backlash, relay, dead zone, disturbances,
//! commands) runs on it as it is; the mass test runs because the plant says how its mass
//! changes ([`Plant::perturbed`]). The step loop is compiled for this plant and each law.
//!
//! ```text
//! cargo run --release --example custom_plant
//! ```

use naive_control::control::{ControllerId, Homogeneous, Lqg, MinimumTime, NestedSaturation, Pd};
use naive_control::engine::AnyController;
use naive_control::error::{ConfigError, Field};
use naive_control::experiment::suite::{Grid, SignalOptions, TestId};
use naive_control::experiment::{Runner, Study};
use naive_control::plant::{initial_components, Perturbation, Plant};
use naive_control::sim::SimConfig;
use naive_control::tuning::{tune, TuneRequest};

/// `q1' = q2`, `q2' = (f − Fc·tanh(q2/vs))/m`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct CoulombFriction {
    mass: f64,
    /// the friction force at speed, `Fc < 1` so that the unit input can overcome it
    friction: f64,
    /// the speed over which the friction builds up
    smoothing: f64,
}

impl CoulombFriction {
    fn new(mass: f64, friction: f64, smoothing: f64) -> Result<Self, ConfigError> {
        for (name, value) in [
            ("mass", mass),
            ("friction", friction),
            ("smoothing", smoothing),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ConfigError::OutOfRange {
                    name: Field::named(name),
                    value,
                    allowed: "(0, inf)".into(),
                });
            }
        }
        Ok(CoulombFriction {
            mass,
            friction,
            smoothing,
        })
    }
}

impl Plant for CoulombFriction {
    type State = [f64; 2];
    type Output = [f64; 2];
    type Settled = [f64; 2];

    fn initial_state(&self, x0: &[f64]) -> [f64; 2] {
        initial_components(x0)
    }

    fn derivative(&self, x: &[f64; 2], force: f64) -> [f64; 2] {
        let friction = self.friction * (x[1] / self.smoothing).tanh();
        [x[1], (force - friction) / self.mass]
    }

    fn outputs(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }

    fn settled(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }

    /// The friction's slope at rest, `Fc/(m·vs)`: the fastest the plant moves on its own.
    fn fastest_rate(&self) -> f64 {
        self.friction / (self.mass * self.smoothing)
    }

    /// The mass test changes the true mass; the plant has no pole or appendage changes.
    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        Ok(match *change {
            Perturbation::Mass(m) => Some(CoulombFriction::new(m, self.friction, self.smoothing)?),
            _ => None,
        })
    }
}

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
