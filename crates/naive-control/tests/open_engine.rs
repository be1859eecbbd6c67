//! Laws and plants defined outside the library run through the same studies, tests and tuner
//! as the built-in ones, mixed with them, with the same results.

use naive_control::base::StateVector;
use naive_control::control::{Controller, ControllerId, Measurement, MinimumTime, Pd};
use naive_control::engine::{AnyController, LawDefinition};
use naive_control::error::{ConfigError, Setting};
use naive_control::experiment::suite::{Grid, SignalOptions, TestId};
use naive_control::experiment::{initial_conditions, Runner, Study, StudyKind};
use naive_control::params::{Interval, ParamSpec, Params};
use naive_control::plant::{initial_components, Perturbation, Plant, PlantModel};
use naive_control::robustness::montecarlo::{MonteCarlo, MonteCarloSettings};
use naive_control::robustness::{
    margins_work, sides_of, UncertainStudy, WorstCaseSearch, WorstCaseSettings,
};
use naive_control::scenario::{ConditionSpec, Uncertainty};
use naive_control::sim::{SimConfig, TrajectoryRecorder};
use naive_control::tuning::{tune, Objective, TuneRequest};

/// `u = −k·(q1 + c·q2)`, saturated by the plant.
#[derive(Debug, Clone)]
struct OneGain {
    k: f64,
    c: f64,
}

impl Controller for OneGain {
    type State = [f64; 0];
    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        (-self.k * (y.q1() + self.c * y.q2()), [])
    }
}

const ONE_GAIN: &[ParamSpec] = &[
    ParamSpec::real("k", 0.5, Interval::POSITIVE, "the gain").tuned_log(0.05, 5.0),
    ParamSpec::real("c", 2.0, Interval::POSITIVE, "the velocity weight"),
];

fn one_gain() -> LawDefinition {
    LawDefinition::new("one-gain", ONE_GAIN, |p: &Params| {
        Ok(OneGain {
            k: p.get("k"),
            c: p.get("c"),
        })
    })
    .expect("a name of its own")
}

/// A law with eight states of its own (a chain of filters on the position) and a PD command.
#[derive(Debug, Clone)]
struct EightStates;

impl Controller for EightStates {
    type State = [f64; 8];
    fn evaluate(&self, _tau: f64, xc: &[f64; 8], y: &Measurement) -> (f64, [f64; 8]) {
        let mut rate = [0.0; 8];
        rate[0] = y.q1() - xc[0];
        for i in 1..8 {
            rate[i] = xc[i - 1] - xc[i];
        }
        (-(y.q1() + 2.0 * y.q2()), rate)
    }
}

/// `m·q2' = f − Fc·tanh(q2/vs)`: a double integrator with smoothed Coulomb friction.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Friction {
    mass: f64,
}

impl Plant for Friction {
    type State = [f64; 2];
    type Output = [f64; 2];
    type Settled = [f64; 2];
    fn initial_state(&self, x0: &[f64]) -> [f64; 2] {
        initial_components(x0)
    }
    fn derivative(&self, x: &[f64; 2], force: f64) -> [f64; 2] {
        [x[1], (force - 0.2 * (x[1] / 0.05).tanh()) / self.mass]
    }
    fn outputs(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }

    fn settled(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }
    fn fastest_rate(&self) -> f64 {
        0.2 / (0.05 * self.mass)
    }
    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        Ok(match *change {
            Perturbation::Mass(mass) if mass > 0.0 => Some(Friction { mass }),
            _ => None,
        })
    }
}

fn quick() -> SimConfig {
    SimConfig::new(1e-2, 60.0).unwrap()
}

#[test]
fn a_law_of_ones_own_runs_beside_the_built_in_ones_without_changing_them() {
    let mine = one_gain().build_nominal().unwrap();
    let pd = ControllerId::Pd.build_nominal().unwrap();
    let mixed = Runner::new(&Study::nominal(vec![mine.clone(), pd.clone()], quick())).run();
    let alone = Runner::new(&Study::nominal(vec![pd], quick())).run();
    assert_eq!(mixed.controllers[0].id, "one-gain");
    assert_eq!(mixed.controllers[0].points[0].settled, 20);
    assert_eq!(mixed.controllers[1], alone.controllers[0]);
    let serial = Runner::new(&Study::nominal(vec![mine], quick()))
        .serial()
        .run();
    assert_eq!(serial.controllers[0], mixed.controllers[0]);
    // The JSON names the law and its parameters like any other.
    let json = serde_json::to_value(&mixed).unwrap();
    assert_eq!(json["controllers"][0]["params"]["k"], 0.5);
}

#[test]
fn a_law_of_ones_own_goes_through_every_test() {
    let law = one_gain().build_nominal().unwrap();
    for &test in TestId::ALL.iter().chain(TestId::RESPONSE) {
        let study = test
            .study(vec![law.clone()])
            .config(quick())
            .build()
            .unwrap();
        let result = Runner::new(&study).run();
        assert_eq!(result.test, StudyKind::Test(test));
        assert_eq!(result.controllers[0].id, "one-gain");
        assert_eq!(result.controllers[0].points.len(), study.conditions.len());
    }
    let with_integrator = law.clone().with_integrator(0.05).unwrap();
    let study = TestId::DisturbanceStep
        .study(vec![with_integrator])
        .config(quick())
        .build()
        .unwrap();
    assert_eq!(
        Runner::new(&study).run().controllers[0].integrator,
        Some(0.05)
    );
}

#[test]
fn the_tuner_tunes_a_law_of_ones_own_and_reports_what_the_nominal_study_gives() {
    let mut request = TuneRequest::for_law(one_gain(), Default::default());
    request.budget = 14;
    request.config = quick();
    let result = tune(&request, &|| {}).unwrap();
    assert_eq!(result.id, "one-gain");
    assert_eq!(result.free, vec!["k"]);
    let mut params = one_gain().nominal_params();
    params.set("k", result.params.get("k").unwrap()).unwrap();
    let tuned = one_gain().build(&params).unwrap();
    let study = Runner::new(&Study::nominal(vec![tuned], quick())).run();
    assert_eq!(study.controllers[0].points[0].nast, result.nast);
    assert!(result.set_args.iter().all(|a| a.starts_with("one-gain.k=")));
}

#[test]
fn a_plant_of_ones_own_takes_the_built_in_laws_and_the_tests_it_supports() {
    let plant = Friction { mass: 1.0 };
    let laws: Vec<AnyController<Friction>> = vec![
        ControllerId::Pd.build_nominal_as::<Pd, _>().unwrap(),
        ControllerId::MinimumTime
            .build_nominal_as::<MinimumTime, _>()
            .unwrap(),
    ];
    let nominal = Runner::new(&Study::nominal_on(plant, laws.clone(), quick())).run();
    assert_eq!(nominal.controllers.len(), 2);
    // Friction slows PD down against the frictionless plant, from every start: near rest it
    // acts as a damping of Fc/vs = 4, which makes the loop overdamped with a slow pole near
    // −0.2, against the real part −0.625 of the frictionless loop's poles.
    let frictionless = Runner::new(&Study::nominal(
        vec![ControllerId::Pd.build_nominal().unwrap()],
        quick(),
    ))
    .run();
    let (with, without) = (
        &nominal.controllers[0].points[0],
        &frictionless.controllers[0].points[0],
    );
    assert_eq!((with.settled, without.settled), (20, 20));
    for (slowed, free) in with.runs.iter().zip(&without.runs) {
        let (slowed, free) = (slowed.ast.unwrap(), free.ast.unwrap());
        assert!(slowed > free, "AST {slowed} with friction, {free} without");
    }
    // The NASTs of a reference RK4 written apart from the library (Python, offline: the same
    // plant, PD k1 = 1, k2 = 1.25, dt = 0.01, the 20 starts of the circle, the last inward
    // crossing of the settling circle by linear interpolation of the norm).
    let reference = |ours: Option<f64>, theirs: f64| {
        let ours = ours.expect("every run settles");
        assert!(
            (ours - theirs).abs() < 1e-9 * theirs,
            "NAST {ours} vs {theirs}"
        );
    };
    reference(with.nast, 28.281633469260658);
    reference(without.nast, 23.212784850476194);
    let signals = SignalOptions::default();
    let grid = Grid {
        values: Some(&[0.5, 2.0]),
        m0: None,
    };
    let mass = TestId::Mass
        .study(laws.clone())
        .on(plant)
        .config(quick())
        .grid(grid)
        .signals(&signals)
        .build()
        .unwrap();
    assert_eq!(mass.conditions[1].plant, Friction { mass: 2.0 });
    let swept = Runner::new(&mass).run();
    // Each mass gives the nominal study of the plant of that mass, and the reference's NAST.
    for (point, (mass, nast)) in swept.controllers[0]
        .points
        .iter()
        .zip([(0.5, 22.08395136264451), (2.0, 44.60497083050559)])
    {
        let alone = Runner::new(&Study::nominal_on(
            Friction { mass },
            laws[..1].to_vec(),
            quick(),
        ))
        .run();
        let ast = |runs: &[naive_control::experiment::RunRecord]| -> Vec<Option<f64>> {
            runs.iter().map(|r| r.ast).collect()
        };
        assert_eq!(
            ast(&point.runs),
            ast(&alone.controllers[0].points[0].runs),
            "m = {mass}"
        );
        reference(point.nast, nast);
    }
    let delay = Grid {
        values: Some(&[0.2]),
        m0: None,
    };
    let delayed = TestId::Delay
        .study(laws.clone())
        .on(plant)
        .config(quick())
        .grid(delay)
        .signals(&signals)
        .build();
    assert_eq!(Runner::new(&delayed.unwrap()).run().controllers.len(), 2);
    // A change the plant does not have is refused, naming the test and what it lacks.
    let poles = TestId::PoleImag
        .study(laws)
        .on(plant)
        .config(quick())
        .signals(&signals)
        .build();
    let message = poles.unwrap_err().to_string();
    assert!(
        message.contains("pole-imag") && message.contains("imaginary"),
        "{message}"
    );
}

/// A built-in law named with its type is the law the registry builds, and a wrong type is
/// refused.
#[test]
fn a_built_in_law_named_with_its_type_is_the_registry_s() {
    let typed = ControllerId::Pd
        .build_nominal_as::<Pd, naive_control::plant::PlantModel>()
        .unwrap();
    let registry = ControllerId::Pd.build_nominal().unwrap();
    assert_eq!(typed.builtin(), Some(ControllerId::Pd));
    assert_eq!(
        Runner::new(&Study::nominal(vec![typed], quick()))
            .run()
            .controllers,
        Runner::new(&Study::nominal(vec![registry], quick()))
            .run()
            .controllers
    );
    let error = ControllerId::MinimumTime
        .definition_as::<Pd, Friction>()
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("min-time") && error.contains("Pd"),
        "{error}"
    );
}

#[test]
fn the_tuner_runs_on_a_plant_of_ones_own() {
    let plant = Friction { mass: 1.0 };
    let mut request =
        TuneRequest::for_law(ControllerId::Pd.definition_as::<Pd, _>().unwrap(), plant);
    request.budget = 20;
    request.config = quick();
    let result = tune(&request, &|| {}).unwrap();
    assert_eq!(result.id, "pd");
    // The robust objective needs the appendage change, which this plant lacks.
    request.objective = Objective::Robust;
    assert!(tune(&request, &|| {}).is_err());
}

/// The ad hoc integrator is the loop's, so a law of any size takes it: a recorded run carries
/// the law's eight states and then the integral, and the integral cancels a step
/// disturbance that leaves the law alone at `d`.
#[test]
fn a_law_of_eight_states_takes_the_ad_hoc_integrator() {
    let eight =
        LawDefinition::<naive_control::plant::PlantModel>::new("eight", &[], |_| Ok(EightStates))
            .unwrap();
    let law = eight.build_nominal().unwrap();
    let with_integrator = law.clone().with_integrator(0.1).unwrap();
    let disturbed = TestId::DisturbanceStep
        .condition(Some(0.25))
        .build()
        .unwrap();
    let config = SimConfig::new(1e-2, 120.0).unwrap();
    let alone = Runner::condition(&disturbed, &law, &config)
        .serial()
        .batch(&[[0.0, 0.0].into()])
        .remove(0);
    assert!(
        (alone.steady_state_error.unwrap() - 0.25).abs() < 1e-6,
        "{alone:?}"
    );
    let mut recorder = TrajectoryRecorder::new(100, 0);
    let integrated =
        Runner::condition(&disturbed, &with_integrator, &config).record([0.0, 0.0], &mut recorder);
    assert!(
        integrated.steady_state_error.unwrap() < 1e-4,
        "{integrated:?}"
    );
    let trajectory = recorder.finish();
    assert_eq!(trajectory.controller_dim, 9);
    // At rest, the integral holds the disturbance against the gain: k_I·z = d.
    let last = trajectory.controller_state(trajectory.len() - 1);
    assert!((0.1 * last[8] - 0.25).abs() < 1e-4, "{last:?}");
}

#[test]
fn bad_definitions_and_parameters_are_errors_not_panics() {
    let eight =
        LawDefinition::<naive_control::plant::PlantModel>::new("eight", &[], |_| Ok(EightStates))
            .unwrap();
    let law = eight.build_nominal().unwrap();
    assert_eq!(law.law().state_count(), <[f64; 8]>::DIM);
    let error = law.with_integrator(-0.1).unwrap_err().to_string();
    assert!(error.contains("integrator"), "{error}");
    // Parameters of another law are refused.
    let pd_params = ControllerId::Pd.nominal_params();
    assert!(one_gain().build(&pd_params).is_err());
    // A constructor's refusal comes back as its error.
    let picky = LawDefinition::<naive_control::plant::PlantModel>::new("picky", ONE_GAIN, |p| {
        if p.get("k") > 1.0 {
            return Err(p.relation_error("k", "at most 1".into()));
        }
        Ok(OneGain {
            k: p.get("k"),
            c: 1.0,
        })
    })
    .unwrap();
    let mut params = picky.nominal_params();
    params.set("k", 2.0).unwrap();
    assert!(picky.build(&params).is_err());
}

#[test]
fn a_law_needs_a_name_of_its_own_and_a_study_one_law_of_each_name() {
    let started = std::time::Instant::now();
    for (name, says) in [
        ("pd", "'pd' is a built-in controller's id"),
        ("lqg-of-i", "built-in"),
        ("a b", "is not a name"),
        ("", "is not a name"),
    ] {
        let new =
            LawDefinition::<naive_control::plant::PlantModel>::new(name, &[], |_| Ok(EightStates));
        let error = new.unwrap_err().to_string();
        assert!(error.contains(says), "{name:?}: {error}");
        let fixed = LawDefinition::<naive_control::plant::PlantModel>::fixed(name, EightStates);
        assert!(fixed.unwrap_err().to_string().contains(says), "{name:?}");
    }
    // Two laws of one name, or one built-in law twice, would share their results' id.
    let mine = one_gain().build_nominal().unwrap();
    let pd = ControllerId::Pd.build_nominal().unwrap();
    let mut stiffer = one_gain().nominal_params();
    stiffer.set("k", 2.0).unwrap();
    let also_mine = one_gain().build(&stiffer).unwrap();
    let twice = vec![mine.clone(), pd.clone(), also_mine];
    let mass =
        || vec![Uncertainty::from_item(Setting::Uncertain.into(), "mass=uniform:0.5:2").unwrap()];
    let refusals = [
        Study::nominal(twice.clone(), quick()).work().unwrap_err(),
        TestId::Mass
            .study(twice.clone())
            .config(quick())
            .values(&[1.0])
            .build()
            .unwrap_err(),
        margins_work(
            &twice,
            &sides_of(&[TestId::Mass], &TestId::DEFAULT_APPENDAGE_MASSES, &quick()).unwrap(),
            &PlantModel::default(),
            &quick(),
            &initial_conditions(),
        )
        .unwrap_err(),
        MonteCarlo::new(MonteCarloSettings {
            study: UncertainStudy {
                plant: PlantModel::default(),
                base: ConditionSpec::default(),
                uncertain: mass(),
                controllers: twice.clone(),
                config: quick(),
                initial: initial_conditions().to_vec(),
            },
            samples: 10,
            seed: 0,
        })
        .err()
        .unwrap(),
        WorstCaseSearch::new(WorstCaseSettings {
            study: UncertainStudy {
                plant: PlantModel::default(),
                base: ConditionSpec::default(),
                uncertain: mass(),
                controllers: twice.clone(),
                config: quick(),
                initial: initial_conditions().to_vec(),
            },
            budget: 40,
            seed: 0,
        })
        .err()
        .unwrap(),
    ];
    for error in refusals {
        let error = error.to_string();
        assert!(
            error.contains("controllers 1 and 3 are both named 'one-gain'"),
            "{error}"
        );
        assert!(error.contains("a name of its own"), "{error}");
    }
    let builtin_twice = vec![pd.clone(), mine, pd];
    let error = Study::nominal(builtin_twice, quick())
        .work()
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("controllers 1 and 3 are both the built-in 'pd'"),
        "{error}"
    );
    // A law and the same law inside the ad hoc integrator are told apart by the results; the
    // same law inside two integrators is not.
    let pd = ControllerId::Pd.build_nominal().unwrap();
    let integral = pd.clone().with_integrator(0.1).unwrap();
    let beside = vec![pd, integral.clone()];
    assert!(Study::nominal(beside, quick()).work().is_ok());
    let gains = vec![integral.clone(), integral.with_integrator(0.2).unwrap()];
    let error = Study::nominal(gains, quick())
        .work()
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("both the built-in 'pd' inside the ad hoc integrator"),
        "{error}"
    );
    // Refused before anything runs.
    assert!(started.elapsed() < std::time::Duration::from_secs(5));
}
