//! A Monte Carlo and a worst-case search on a plant of one's own: each sample and the worst
//! point give what the plain nominal study of the plant under that condition gives.

use naive_control::control::{ControllerId, Pd};
use naive_control::engine::AnyController;
use naive_control::error::{ConfigError, Setting};
use naive_control::experiment::{initial_conditions, Runner, Study};
use naive_control::plant::{initial_components, Perturbation, Plant};
use naive_control::robustness::montecarlo::{MonteCarlo, MonteCarloSettings};
use naive_control::robustness::{UncertainStudy, WorstCaseSearch, WorstCaseSettings};
use naive_control::scenario::{ConditionSpec, Uncertainty};
use naive_control::sim::SimConfig;

/// `m·q2' = f − c·q2`: a double integrator with viscous damping `c`, whose mass a condition
/// may change (and nothing else).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Damped {
    mass: f64,
    damping: f64,
}

const PLANT: Damped = Damped {
    mass: 1.0,
    damping: 0.4,
};

impl Plant for Damped {
    type State = [f64; 2];
    type Output = [f64; 2];
    type Settled = [f64; 2];
    fn initial_state(&self, x0: &[f64]) -> [f64; 2] {
        initial_components(x0)
    }
    fn derivative(&self, x: &[f64; 2], force: f64) -> [f64; 2] {
        [x[1], (force - self.damping * x[1]) / self.mass]
    }
    fn outputs(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }

    fn settled(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }
    fn is_odd(&self) -> bool {
        true
    }
    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        Ok(match *change {
            Perturbation::Mass(mass) if mass > 0.0 => Some(Damped { mass, ..*self }),
            _ => None,
        })
    }
}

fn config() -> SimConfig {
    SimConfig::new(0.01, 100.0).unwrap()
}

fn pd() -> Vec<AnyController<Damped>> {
    vec![ControllerId::Pd.build_nominal_as::<Pd, _>().unwrap()]
}

/// The NAST of the plain nominal study of PD on the plant of mass `mass` (`None`: some run
/// does not settle).
fn study_nast(mass: f64) -> Option<f64> {
    let plant = Damped { mass, ..PLANT };
    let result = Runner::new(&Study::nominal_on(plant, pd(), config())).run();
    let point = &result.controllers[0].points[0];
    point
        .nast
        .filter(|_| point.settled == initial_conditions().len())
}

fn mass_between(lo: f64, hi: f64) -> Vec<Uncertainty> {
    let item = format!("mass=uniform:{lo}:{hi}");
    vec![Uncertainty::from_item(Setting::Uncertain.into(), &item).unwrap()]
}

#[test]
fn a_monte_carlo_on_a_plant_of_ones_own_gives_each_samples_plain_study() {
    let samples = 5;
    let study = MonteCarlo::new(MonteCarloSettings {
        study: UncertainStudy {
            plant: PLANT,
            base: ConditionSpec::default(),
            uncertain: mass_between(0.5, 2.0),
            controllers: pd(),
            config: config(),
            initial: initial_conditions().to_vec(),
        },
        samples,
        seed: 3,
    })
    .unwrap();
    let mut seen = 0;
    study.run_range(0..samples, &mut |record| {
        let (key, mass) = record.values.0[0].clone();
        assert_eq!(key, "mass");
        assert!((0.5..=2.0).contains(&mass), "{mass}");
        let outcome = &record.controllers[0];
        let expected = study_nast(mass);
        assert_eq!(
            outcome.nast, expected,
            "sample {} at m = {mass}",
            record.sample
        );
        assert_eq!(outcome.settled, expected.is_some());
        seen += 1;
    });
    assert_eq!(seen, samples);
}

#[test]
fn a_worst_case_on_a_plant_of_ones_own_is_its_plain_study_and_no_better_than_the_ends() {
    let search = WorstCaseSearch::new(WorstCaseSettings {
        study: UncertainStudy {
            plant: PLANT,
            base: ConditionSpec::default(),
            uncertain: mass_between(0.5, 2.0),
            controllers: pd(),
            config: config(),
            initial: initial_conditions().to_vec(),
        },
        budget: 16,
        seed: 1,
    })
    .unwrap();
    let worst = search.search(0, &|| {});
    let (_, mass) = worst.point.0[0];
    let nast = worst
        .nast
        .expect("PD settles on this plant at every mass of the box");
    assert_eq!(
        Some(nast),
        study_nast(mass),
        "the worst point at m = {mass}"
    );
    // The ends of the range are evaluated before the swarm, so the worst is no better.
    for end in [0.5, 2.0] {
        let at_end = study_nast(end).expect("settles at the ends");
        assert!(
            nast >= at_end,
            "worst {nast} at m = {mass}, {at_end} at m = {end}"
        );
    }
}

#[test]
fn a_key_the_plant_does_not_have_is_refused_before_anything_runs() {
    let error = MonteCarlo::new(MonteCarloSettings {
        study: UncertainStudy {
            plant: PLANT,
            base: ConditionSpec::default(),
            uncertain: vec![Uncertainty::from_item(
                Setting::Uncertain.into(),
                "pole_imag=uniform:0:1",
            )
            .unwrap()],
            controllers: pd(),
            config: config(),
            initial: initial_conditions().to_vec(),
        },
        samples: 4,
        seed: 0,
    })
    .err()
    .expect("the plant has no pole change")
    .to_string();
    assert!(
        error.contains("pole_imag") && error.contains("the plant cannot take"),
        "{error}"
    );
}
