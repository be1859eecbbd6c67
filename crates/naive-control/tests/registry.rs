//! A registry installed (this test binary is a process of its own, so the install is its
//! alone): a law and a plant of one's own go by name through `--controllers`, `--set` and a
//! study file, and runs on the registered plant are the runs on the plant's own type.

use naive_control::control::{Controller, ControllerId, Measurement, Pd};
use naive_control::engine::{LawDefinition, LawId, Registry};
use naive_control::error::ConfigError;
use naive_control::experiment::{Runner, Study};
use naive_control::params::{Interval, ParamSpec, Params};
use naive_control::plant::{initial_components, CodedPlant, Perturbation, Plant, PlantModel};
use naive_control::request::ControllerSelection;
use naive_control::setup::Override;
use naive_control::sim::SimConfig;
use naive_control::study_file::StudyFile;
use std::sync::Once;

/// `u = sat(−k·(q1 + 2·q2))`.
#[derive(Debug, Clone)]
struct OneGain(f64);

impl Controller for OneGain {
    type State = [f64; 0];
    fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
        ((-self.0 * (y.q1() + 2.0 * y.q2())).clamp(-1.0, 1.0), [])
    }
}

const PARAMS: &[ParamSpec] =
    &[ParamSpec::real("k", 0.5, Interval::POSITIVE, "the gain").tuned(0.1, 5.0)];

/// `q1' = q2`, `q2' = (f − c·q2)/m`.
#[derive(Debug, Clone, Copy)]
struct Damped {
    mass: f64,
}

impl Plant for Damped {
    type State = [f64; 2];
    type Output = [f64; 2];
    type Settled = [f64; 2];
    fn initial_state(&self, x0: &[f64]) -> [f64; 2] {
        initial_components(x0)
    }
    fn derivative(&self, x: &[f64; 2], force: f64) -> [f64; 2] {
        [x[1], (force - 0.3 * x[1]) / self.mass]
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
            Perturbation::Mass(mass) => Some(Damped { mass }),
            _ => None,
        })
    }
}

fn one_gain() -> LawDefinition {
    LawDefinition::new("one-gain", PARAMS, |p: &Params| Ok(OneGain(p.get("k")))).unwrap()
}

fn install() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        let plant = CodedPlant::of(Damped { mass: 1.0 }).unwrap();
        Registry::new()
            .with_law(one_gain())
            .unwrap()
            .with_plant("damped", PlantModel::Coded(plant))
            .unwrap()
            .install()
            .unwrap();
    });
}

#[test]
fn a_registered_law_goes_by_its_name() {
    install();
    let id: LawId = "one-gain".parse().unwrap();
    assert_eq!(id.name(), "one-gain");
    assert_eq!(id.builtin(), None);
    let selection = ControllerSelection {
        set: vec!["one-gain.k=2".into()],
        ..ControllerSelection::of_ids("one-gain,pd")
    };
    let laws = selection.controllers(&[]).unwrap();
    assert_eq!(laws[0].name(), "one-gain");
    assert_eq!(laws[0].params().get("k"), 2.0);
    assert_eq!(laws[1].builtin(), Some(ControllerId::Pd));
    let unknown = "nope".parse::<LawId>().unwrap_err().to_string();
    assert!(unknown.ends_with(", one-gain)"), "{unknown}");
    let stray = ControllerSelection {
        set: vec!["one-gain.k=2".into()],
        ..ControllerSelection::of_ids("pd")
    };
    assert!(stray
        .controllers(&[])
        .unwrap_err()
        .to_string()
        .contains("not among"));
}

#[test]
fn installing_again_takes_the_same_names_only() {
    install();
    let plant = CodedPlant::of(Damped { mass: 1.0 }).unwrap();
    let same = Registry::new()
        .with_law(one_gain())
        .unwrap()
        .with_plant("damped", PlantModel::Coded(plant))
        .unwrap();
    assert!(same.install().is_ok());
    let other = Registry::new().with_law(one_gain()).unwrap().install();
    assert!(other.unwrap_err().to_string().contains("already installed"));
}

#[test]
fn a_study_file_names_the_law_and_the_plant() {
    install();
    let text = "[simulation]\ndt = 0.01\nhorizon = 60.0\n\n[plant]\nid = \"damped\"\n\n\
                [[controller]]\nid = \"one-gain\"\nset = { k = 1.5 }\n\n\
                [[controller]]\nid = \"pd\"\n\n[sweep]\nmass = [0.5, 2.0]\n";
    let set: Vec<Override<String>> = vec!["one-gain.k=2".parse().unwrap()];
    let file = StudyFile::parse("own.toml", text, &set).unwrap();
    let echo = file.plant_echo.clone().unwrap();
    assert_eq!(
        (echo.name.as_str(), echo.states, echo.outputs),
        ("damped", 2, 2)
    );
    assert_eq!(file.study.controllers[0].params().get("k"), 2.0);
    // the file's runs are the runs on the plant's own type, law by law and mass by mass
    let config = SimConfig::new(0.01, 60.0).unwrap();
    let by_file = Runner::new(&file.study).run();
    for (c, law) in by_file.controllers.iter().enumerate() {
        for (point, mass) in law.points.iter().zip([0.5, 2.0]) {
            let typed = match c {
                0 => LawDefinition::<Damped>::new("one-gain", PARAMS, |p: &Params| {
                    Ok(OneGain(p.get("k")))
                })
                .unwrap()
                .build(&file.study.controllers[0].params().clone())
                .unwrap(),
                _ => ControllerId::Pd.build_nominal_as::<Pd, Damped>().unwrap(),
            };
            let own = Runner::new(&Study::nominal_on(Damped { mass }, vec![typed], config)).run();
            let own = &own.controllers[0].points[0];
            assert!(own.settled > 0);
            for (a, b) in point.runs.iter().zip(&own.runs) {
                assert_eq!(a.ast.map(f64::to_bits), b.ast.map(f64::to_bits));
                assert_eq!(a.outcome, b.outcome);
            }
        }
    }
    let unknown = StudyFile::parse(
        "own.toml",
        "[plant]\nid = \"nope\"\n\n[[controller]]\nid = \"pd\"\n",
        &[],
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        unknown,
        "own.toml:2: plant.id: 'nope': unknown plant (known: damped)"
    );
    let mixed = StudyFile::parse(
        "own.toml",
        "[plant]\nid = \"damped\"\nname = \"x\"\n\n[[controller]]\nid = \"pd\"\n",
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(mixed.contains("name"), "{mixed}");
}
