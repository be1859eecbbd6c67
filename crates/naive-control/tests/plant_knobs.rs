//! A plant's matrix entries as condition keys (`plant.a[2][2]`): a sweep, a Monte Carlo and a
//! worst case over one give what plain studies of the plant with the entry written in its
//! matrix give, bit for bit; a margin over an entry finds the loop's Routh–Hurwitz boundary;
//! keys the plant does not have are refused naming the key, the value and why.

use naive_control::base::InitialPoint;
use naive_control::control::ControllerId;
use naive_control::engine::AnyController;
use naive_control::error::{ConfigError, Setting};
use naive_control::experiment::{
    initial_conditions, initial_conditions_of, Runner, Study, StudyKind, StudyResult,
};
use naive_control::params::Bound;
use naive_control::plant::{LinearPlantMatrices, PlantModel};
use naive_control::request::key_margins::KeyMarginsRequest;
use naive_control::request::margins::MarginsSource;
use naive_control::request::set_items;
use naive_control::robustness::montecarlo::{MonteCarlo, MonteCarloSettings};
use naive_control::robustness::{
    find_key_margins_until, Bound as Search, MarginSetting, Tolerance, UncertainStudy,
    WorstCaseSearch, WorstCaseSettings,
};
use naive_control::scenario::{ConditionSpec, Knob, Uncertainty};
use naive_control::sim::SimConfig;
use naive_control::study_file::StudyFile;

/// The double integrator behind a first-order actuator lag `gain/(s − pole)` (`A[2][2]` the
/// pole, `B[2][0]` the gain), position and velocity measured and settled.
fn lagged(pole: f64, gain: f64) -> PlantModel {
    LinearPlantMatrices::new(
        vec![
            vec![0.0, 1.0, 0.0],
            vec![0.0, 0.0, 1.0],
            vec![0.0, 0.0, pole],
        ],
        vec![vec![0.0], vec![0.0], vec![gain]],
        vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]],
        vec![0, 1],
    )
    .unwrap()
    .build()
    .into()
}

fn key(text: &str) -> Knob {
    Knob::from_key(text).unwrap()
}

fn config() -> SimConfig {
    SimConfig::new(0.01, 60.0).unwrap()
}

fn pd() -> Vec<AnyController> {
    vec![ControllerId::Pd.build_nominal().unwrap()]
}

fn nominal(plant: PlantModel) -> StudyResult {
    Runner::new(&Study::nominal_on(plant, pd(), config())).run()
}

/// The runs of a point, as JSON text: equal text is equal bits (shortest round trip).
fn runs_text(result: &StudyResult, point: usize) -> String {
    serde_json::to_string(&result.controllers[0].points[point].runs).unwrap()
}

#[test]
fn a_sweep_over_an_entry_is_the_studies_with_it_written_bit_for_bit() {
    let lag = key("plant.a[2][2]");
    let base = lagged(-10.0, 10.0);
    let values = [-10.0, -5.0, -2.5];
    let conditions = values
        .iter()
        .map(|&value| {
            let mut spec = ConditionSpec::default();
            spec.set(lag, value);
            let mut condition = spec.condition_on(&base, &config()).unwrap();
            condition.value = Some(value);
            condition
        })
        .collect();
    let sweep = Study {
        test: StudyKind::File,
        parameter: Some(lag.key().to_string()),
        conditions,
        controllers: pd(),
        config: config(),
        initial: initial_conditions_of(3),
        mirror_pairs: true,
    };
    let swept = Runner::new(&sweep).run();
    // only the pole moves: the lag's gain stays 10
    for (k, &value) in values.iter().enumerate() {
        let alone = nominal(lagged(value, 10.0));
        assert_eq!(runs_text(&swept, k), runs_text(&alone, 0), "at {value}");
        assert_eq!(
            swept.controllers[0].points[k].nast,
            alone.controllers[0].points[0].nast
        );
    }
    // and the slower lags do change the runs
    assert_ne!(runs_text(&swept, 0), runs_text(&swept, 2));
}

#[test]
fn entries_the_plant_does_not_have_are_refused_naming_the_key_and_value() {
    let refused = |plant: &PlantModel, text: &str, value: f64| -> String {
        let mut spec = ConditionSpec::default();
        spec.set(key(text), value);
        let (knob, error) = spec.condition_on(plant, &config()).unwrap_err();
        assert_eq!(knob, key(text));
        error.to_string()
    };
    let paper = refused(&PlantModel::default(), "plant.a[1][1]", -0.5);
    assert!(
        paper.contains("plant.a[1][1] = -0.5") && paper.contains("only a linear plant"),
        "{paper}"
    );
    let outside = refused(&lagged(-10.0, 10.0), "plant.a[3][0]", 1.0);
    assert!(outside.contains("a is 3 × 3"), "{outside}");
    let outputs = refused(&lagged(-10.0, 10.0), "plant.c[2][0]", 1.0);
    assert!(outputs.contains("c is 2 × 3"), "{outputs}");
    let nan = refused(&lagged(-10.0, 10.0), "plant.b[2][0]", f64::NAN);
    assert!(
        nan.contains("b[2][0]") && nan.contains("not a finite"),
        "{nan}"
    );
    // a mode faster than the step resolves: |λ|·dt = 10 at dt = 0.01
    let fast = refused(&lagged(-10.0, 10.0), "plant.a[2][2]", -1000.0);
    assert!(
        fast.contains("plant.a[2][2]") && fast.contains("|λ| = 1000"),
        "{fast}"
    );
}

/// An uncertain key from its command-line item.
fn uncertain(item: &str) -> Vec<Uncertainty> {
    vec![Uncertainty::from_item(Setting::Uncertain.into(), item).unwrap()]
}

/// The NAST of the plain nominal study of PD on the lag whose pole is `pole` (gain 10),
/// `None` where some run does not settle.
fn study_nast(pole: f64) -> Option<f64> {
    let result = nominal(lagged(pole, 10.0));
    let point = &result.controllers[0].points[0];
    point
        .nast
        .filter(|_| point.settled == initial_conditions().len())
}

fn uncertain_study(item: &str) -> UncertainStudy {
    UncertainStudy {
        plant: lagged(-10.0, 10.0),
        base: ConditionSpec::default(),
        uncertain: uncertain(item),
        controllers: pd(),
        config: config(),
        initial: initial_conditions_of(3),
    }
}

#[test]
fn a_monte_carlo_over_an_entry_gives_each_samples_plain_study() {
    let samples = 4;
    let study = MonteCarlo::new(MonteCarloSettings {
        study: uncertain_study("plant.a[2][2]=uniform:-20:-2"),
        samples,
        seed: 5,
    })
    .unwrap();
    let mut seen = 0;
    study.run_range(0..samples, &mut |record| {
        let (name, pole) = record.values.0[0].clone();
        assert_eq!(name, "plant.a[2][2]");
        assert!((-20.0..=-2.0).contains(&pole), "{pole}");
        assert_eq!(record.controllers[0].nast, study_nast(pole), "at {pole}");
        seen += 1;
    });
    assert_eq!(seen, samples);
}

#[test]
fn a_worst_case_over_an_entry_is_its_plain_study() {
    let search = WorstCaseSearch::new(WorstCaseSettings {
        study: uncertain_study("plant.a[2][2]=uniform:-20:-2"),
        budget: 12,
        seed: 2,
    })
    .unwrap();
    let worst = search.search(0, &|| {});
    let (name, pole) = worst.point.0[0].clone();
    assert_eq!(name, "plant.a[2][2]");
    assert_eq!(worst.nast, study_nast(pole), "the worst point at {pole}");
    // a point where some run fails is worse than any NAST
    let badness = |nast: Option<f64>| nast.unwrap_or(f64::INFINITY);
    for end in [-20.0, -2.0] {
        assert!(
            badness(worst.nast) >= badness(study_nast(end)),
            "no better than the end {end}: {worst:?}"
        );
    }
    // an entry of a matrix the plant does not have is refused before anything runs
    let error = MonteCarlo::new(MonteCarloSettings {
        study: uncertain_study("plant.a[5][0]=uniform:-1:1"),
        samples: 2,
        seed: 0,
    })
    .err()
    .expect("a is 3 × 3")
    .to_string();
    assert!(error.contains("a is 3 × 3"), "{error}");
}

/// `q'' = a10·q + a11·q' + f` with position and velocity measured.
fn double_integrator() -> PlantModel {
    LinearPlantMatrices::new(
        vec![vec![0.0, 1.0], vec![0.0, 0.0]],
        vec![vec![0.0], vec![1.0]],
        vec![vec![1.0, 0.0], vec![0.0, 1.0]],
        vec![],
    )
    .unwrap()
    .build()
    .into()
}

/// Under PD `u = −k1·q − k2·q'` (k1 = 1, k2 = 1.25) on `q'' = a10·q + a11·q' + u`, from initial
/// conditions small enough that the command stays below the saturation (|u| ≤ 0.1), the loop
/// is linear, `s² + (k2 − a11)·s + (k1 − a10)`, stable exactly while `a11 < k2` and `a10 < k1`
/// (Routh–Hurwitz). Near the boundary the loop decays as slowly as it likes, so what settles
/// within the horizon stops a little short of it: from a radius 0.05 to the settling radius
/// 0.01 within 90 % of 200 s needs a decay rate above ln 5 / 180, which puts the settling
/// boundary 0.018 below `k2` in `a11` and 0.011 below `k1` in `a10`; the bisection's
/// tolerance (2 % here) adds up to 0.025 more. Below the nominal, a stiffer loop settles
/// everywhere the search reaches (to `a10 = −100`); a more damped one until the plant's own
/// mode `a11` is faster than the step resolves (`|a11|·dt > 0.5`), where the search stops.
#[test]
fn margins_over_entries_find_the_routh_hurwitz_boundary() {
    let config = SimConfig::new(0.01, 200.0).unwrap();
    let initial: Vec<InitialPoint> = [[0.05, 0.0], [0.0, 0.05], [-0.05, 0.0], [0.0, -0.05]]
        .into_iter()
        .map(InitialPoint::from)
        .collect();
    let plant = double_integrator();
    let setting = MarginSetting {
        base: &plant,
        config: &config,
        initial: &initial,
        seed: 0,
        tolerance: Tolerance::relative(0.02).unwrap(),
    };
    let keys = [(key("plant.a[1][1]"), 0.0), (key("plant.a[1][0]"), 0.0)];
    let found = find_key_margins_until(
        &pd(),
        &keys,
        &ConditionSpec::default(),
        &setting,
        &|| {},
        &|| false,
    )
    .unwrap();
    let down_ends = [(Search::Refused, -25.6), (Search::BeyondSearch, -100.0)];
    for (k, (boundary, horizon_gap)) in [(1.25, 0.018), (1.0, 0.011)].into_iter().enumerate() {
        let margins = &found.keys[k];
        assert_eq!(margins.nominal, 0.0);
        let pd = &margins.controllers[0];
        let upper = pd.upper.expect("the loop goes unstable above the boundary");
        let up = pd.up.as_ref().unwrap();
        let failure = up.first_failure.unwrap();
        assert!(
            upper < boundary && upper >= boundary - horizon_gap - 0.02 * boundary - 1e-3,
            "{}: margin {upper}, boundary {boundary}",
            margins.key
        );
        assert!(failure > upper && failure - upper <= 0.02 * upper + 1e-12);
        assert!(up.interval, "{:?}", up.pieces);
        // nothing fails below the nominal, down to the reach or the step's limit
        assert_eq!(pd.lower, None);
        let down = pd.down.as_ref().unwrap();
        let (bound, settled_at) = down_ends[k];
        assert_eq!(down.bound, bound, "{}: {:?}", margins.key, down.note);
        assert_eq!(down.margin, Some(settled_at), "{}", margins.key);
        assert_eq!(margins.reach[0], Some(-100.0));
    }
    let step = found.keys[0].controllers[0].down.as_ref().unwrap();
    let note = step.note.as_deref().unwrap_or_default();
    assert!(
        note.contains("plant.a[1][1]") && note.contains("fastest mode"),
        "{note}"
    );
    let json = serde_json::to_value(&found).unwrap();
    assert_eq!(json["keys"][0]["key"], "plant.a[1][1]");
    assert_eq!(
        json["keys"][0]["controllers"][0]["up"]["side"]["key"],
        "plant.a[1][1]"
    );
}

/// A key's allowed values are what the condition's constructors accept at the lower end (a
/// delay between 0 and the step is the run's own check, not the key's).
#[test]
fn each_keys_allowed_values_are_those_the_condition_accepts() {
    let accepts = |knob: Knob, value: f64| -> Result<(), (Knob, ConfigError)> {
        let mut spec = ConditionSpec::default();
        spec.set(knob, value);
        // the keys that need another to make a condition get it at a harmless value
        let companion = match knob {
            Knob::AppendageStiffness => Some((Knob::AppendageMass, 0.2)),
            Knob::AppendageMass => Some((Knob::AppendageStiffness, 4.0)),
            Knob::DisturbanceFrequency => Some((Knob::DisturbanceSine, 0.1)),
            Knob::ReferenceFrequency => Some((Knob::ReferenceSine, 0.1)),
            Knob::SamplePhase | Knob::ComputationDelay | Knob::JitterSigma => {
                Some((Knob::SamplePeriod, 0.1))
            }
            Knob::AdcBits | Knob::ConverterBits => Some((Knob::AdcRange, 1.0)),
            Knob::AdcRange => Some((Knob::AdcBits, 8.0)),
            _ => None,
        };
        if let Some((other, v)) = companion {
            spec.set(other, v);
        }
        spec.condition(&config()).map(|_| ())
    };
    for &(knob, name) in Knob::ALL {
        let allowed = knob.allowed();
        match allowed.lo {
            Bound::Closed(end) => {
                assert!(accepts(knob, end).is_ok(), "{name} at {end}");
                assert!(accepts(knob, end - 0.5).is_err(), "{name} below {end}");
            }
            Bound::Open(end) => {
                assert!(accepts(knob, end).is_err(), "{name} at {end}");
                assert!(accepts(knob, end + 0.5).is_ok(), "{name} above {end}");
            }
            Bound::Unbounded => assert!(accepts(knob, -0.5).is_ok(), "{name} at -0.5"),
        }
        assert!(accepts(knob, f64::NAN).is_err(), "{name} NaN");
        if let Some(unset) = knob.unset_value() {
            assert!(allowed.contains(unset), "{name}");
        }
    }
}

/// A study file of PD on the lag `10/(s − pole)` behind the double integrator, with `rest`
/// after its `[plant]` (a `[sweep]`, a `[condition]`, …).
fn lag_file(pole: &str, rest: &str) -> String {
    format!(
        "[simulation]\ndt = 0.01\nhorizon = 60.0\n\n[[controller]]\nid = \"pd\"\n\n[plant]\n\
         state_space = {{ a = [[0, 1, 0], [0, 0, 1], [0, 0, {pole}]], b = [[0], [0], [10]], \
         c = [[1, 0, 0], [0, 1, 0]] }}\nsettle = [0, 1]\n\n{rest}"
    )
}

fn parse(text: &str, set: &[&str]) -> Result<StudyFile, ConfigError> {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    StudyFile::parse("lag.toml", text, &set_items::<String>(&set)?)
}

#[test]
fn a_files_sweep_and_set_over_an_entry_are_the_files_with_it_written() {
    let swept = parse(
        &lag_file("-10", "[sweep]\n\"plant.a[2][2]\" = [-10.0, -5.0]\n"),
        &[],
    )
    .unwrap();
    assert_eq!(swept.swept, ["plant.a[2][2]"]);
    assert_eq!(swept.points[1].0[0], ("plant.a[2][2]".into(), -5.0));
    let result = Runner::new(&swept.study).run();
    let set = parse(&lag_file("-10", ""), &["plant.a[2][2]=-5"]).unwrap();
    let in_condition = parse(
        &lag_file("-10", "[condition]\n\"plant.a[2][2]\" = -5\n"),
        &[],
    );
    for (k, pole) in ["-10", "-5"].into_iter().enumerate() {
        let written = Runner::new(&parse(&lag_file(pole, ""), &[]).unwrap().study).run();
        assert_eq!(runs_text(&result, k), runs_text(&written, 0), "at {pole}");
        if k == 1 {
            for other in [&set, in_condition.as_ref().unwrap()] {
                let run = Runner::new(&other.study).run();
                assert_eq!(runs_text(&run, 0), runs_text(&written, 0));
            }
        }
    }
    // refused with the file, the key and the reason, before anything runs
    for (text, set, says) in [
        (
            lag_file("-10", "[sweep]\n\"plant.a[3][0]\" = [1.0]\n"),
            &[][..],
            "a is 3 × 3",
        ),
        (
            lag_file("-10", "[sweep]\n\"plant.a[2]\" = [1.0]\n"),
            &[][..],
            "plant.a[i][j]",
        ),
        (
            lag_file("-10", "[sweep]\n\"plant.a[2][2]\" = [-1000.0]\n"),
            &[][..],
            "|λ| = 1000",
        ),
        (
            lag_file("-10", "[sweep]\n\"plant.a[2][2]\" = [-5.0]\n"),
            &["plant.a[2][2]=-2"][..],
            "the [sweep] varies",
        ),
        (lag_file("-10", ""), &["plant.c[2][0]=1"][..], "c is 2 × 3"),
    ] {
        let error = parse(&text, set).map(|_| ()).expect_err(says).to_string();
        assert!(
            error.contains("lag.toml") && error.contains(says),
            "{error}"
        );
    }
    let paper = "[[controller]]\nid = \"pd\"\n\n[sweep]\n\"plant.a[1][1]\" = [-1.0]\n";
    let error = parse(paper, &[])
        .map(|_| ())
        .expect_err("the paper's plant")
        .to_string();
    assert!(error.contains("only a linear plant"), "{error}");
}

#[test]
fn margins_from_a_file_start_at_its_plants_entry() {
    let path = std::env::temp_dir().join(format!("plant-knobs-{}.toml", std::process::id()));
    std::fs::write(
        &path,
        lag_file(
            "-10",
            "[initial_conditions]\npoints = [[1, 0, 0], [-1, 0, 0]]\n",
        ),
    )
    .unwrap();
    let request = KeyMarginsRequest {
        source: MarginsSource::StudyFile {
            path: path.clone(),
            set: vec![],
        },
        keys: vec!["plant.a[2][2]".into()],
        tol: 0.05,
    };
    let prepared = request.prepare();
    std::fs::remove_file(&path).unwrap();
    let prepared = prepared.unwrap();
    assert_eq!(prepared.keys, [(key("plant.a[2][2]"), -10.0)]);
    let found = prepared.run(&|| {});
    let margins = &found.keys[0];
    assert_eq!(
        (margins.key.as_ref(), margins.nominal),
        ("plant.a[2][2]", -10.0)
    );
    // A slower lag (the pole `p` towards 0) costs PD its phase: the loop's characteristic
    // polynomial is `s³ − p·s² + 12.5·K·s + 10·K` (K ≤ 1 the saturation's effective gain), stable
    // by Routh–Hurwitz only while `−p·12.5 > 10`, `p < −0.8`, whatever K; near it the loop
    // decays too slowly to settle, so the margin lies a little below.
    let pd = &margins.controllers[0];
    let upper = pd.upper.expect("the loop fails as the lag slows");
    assert!((-5.0..-0.8).contains(&upper), "{:?}", pd.up);
    // down, the lag's own mode outruns the step at |p|·dt > 0.5
    let down = pd.down.as_ref().unwrap();
    assert_eq!(down.bound, Search::Refused, "{:?}", down.note);
    assert!(down.margin.unwrap() >= -50.0);
}
