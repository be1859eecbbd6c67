//! Every result a command writes as JSON reads back into its type, and written again gives the
//! same bytes: pretty (as the commands print a document) and compact (as a Monte Carlo writes
//! a line), for results made here by the library, with their `null`s (a NAST where a run did
//! not settle, an energy, a margin not found) and with numbers that are not finite (written
//! `null`, read back as NaN).

use naive_control::control::ControllerId;
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{initial_conditions, Runner, Study, StudyResult};
use naive_control::plant::PlantModel;
use naive_control::robustness::margins::{sides_of, MarginSetting, MarginsResult, Tolerance};
use naive_control::robustness::montecarlo::{MonteCarlo, MonteCarloSettings, SummaryBuilder};
use naive_control::robustness::worst_case::{WorstCaseSearch, WorstCaseSettings};
use naive_control::robustness::UncertainStudy;
use naive_control::scenario::{ConditionSpec, Distribution, Knob, Uncertainty};
use naive_control::sim::SimConfig;
use naive_control::study_file::{StudyFile, StudyFileResult};
use naive_control::tuning::integrator::{tune_gain, GainRequest};
use naive_control::tuning::{tune, TuneRequest, TuneResult};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// `value` written, read back and written again: the same bytes, pretty and compact. Returns
/// the pretty text.
fn round_trip<T: Serialize + DeserializeOwned>(value: &T) -> String {
    let pretty = serde_json::to_string_pretty(value).unwrap();
    let read: T = serde_json::from_str(&pretty).unwrap_or_else(|e| panic!("{e}\n{pretty}"));
    assert_eq!(serde_json::to_string_pretty(&read).unwrap(), pretty);
    let compact = serde_json::to_string(value).unwrap();
    let read: T = serde_json::from_str(&compact).unwrap();
    assert_eq!(serde_json::to_string(&read).unwrap(), compact);
    pretty
}

fn config() -> SimConfig {
    SimConfig::new(0.01, 30.0).unwrap()
}

fn laws(ids: &[ControllerId]) -> Vec<naive_control::engine::AnyController> {
    ids.iter().map(|id| id.build_nominal().unwrap()).collect()
}

/// A sweep of `test` over `values` (its own grid if none) with the paper's PD and the
/// homogeneous law.
fn sweep(test: TestId, values: &[f64]) -> StudyResult {
    let mut study = test
        .study(laws(&[ControllerId::Pd, ControllerId::Homogeneous]))
        .config(config());
    if !values.is_empty() {
        study = study.values(values);
    }
    let study = study.build().unwrap();
    Runner::new(&study).run()
}

/// Numbers that are not finite in a real result's fields that always hold a number: written
/// `null`, read back as NaN, written `null` again.
fn with_non_finite(mut result: StudyResult) -> StudyResult {
    let run = &mut result.controllers[0].points[0].runs[0];
    run.q1_end = f64::NAN;
    run.q2_end = f64::INFINITY;
    run.peak_command = f64::NEG_INFINITY;
    result.controllers[0].points[0].max_chattering = f64::NAN;
    result
}

#[test]
fn a_study_reads_back_as_it_was_written() {
    // a mass sweep wide enough that some points do not settle (NAST and energy null)
    let mass = sweep(TestId::Mass, &[0.05, 1.0, 20.0]);
    let text = round_trip(&mass);
    assert!(text.contains("\"nast\": null"), "{text}");
    let text = round_trip(&with_non_finite(mass));
    assert!(text.contains("\"q1_end\": null"), "{text}");
    // families (the appendage), steady-state errors and step figures (the responses)
    round_trip(&sweep(TestId::Appendage, &[1.0]));
    round_trip(&sweep(TestId::DisturbanceStep, &[0.2]));
    let step = round_trip(&sweep(TestId::CommandStep, &[]));
    assert!(step.contains("\"RiseTime\""), "{step}");
    // a law wrapped in the ad hoc integrator, and a study with noise (its seed)
    let integrated = Study::nominal(
        vec![ControllerId::Pd
            .build_nominal()
            .unwrap()
            .with_integrator(0.05)
            .unwrap()],
        config(),
    );
    let text = round_trip(&Runner::new(&integrated).run());
    assert!(text.contains("\"integrator\": 0.05"), "{text}");
    round_trip(&sweep(TestId::Noise, &[0.01]));
}

#[test]
fn a_read_back_study_knows_its_laws() {
    let mass = sweep(TestId::Mass, &[1.0]);
    let read: StudyResult = serde_json::from_str(&serde_json::to_string(&mass).unwrap()).unwrap();
    assert_eq!(read, mass);
    assert_eq!(
        read.controller("homogeneous").unwrap().builtin,
        Some(ControllerId::Homogeneous)
    );
}

#[test]
fn a_study_files_result_reads_back_as_it_was_written() {
    let file = StudyFile::parse(
        "small.toml",
        r#"
[simulation]
dt = 0.01
horizon = 30.0

[[controller]]
id = "pd"

[[controller]]
name = "filtered-pd"
measure = "full-state"
state_space = { a = [[-5.0]], b = [[0.0, 5.0]], c = [[-1.2]], d = [[-1.0, 0.0]] }

[sweep]
mass = [0.5, 8.0]
delay = [0.0, 0.3]
"#,
        &[],
    )
    .unwrap();
    let ran = Runner::new(&file.study).run();
    let result = file.result(&ran);
    let text = round_trip(&result);
    let read: StudyFileResult = serde_json::from_str(&text).unwrap();
    assert_eq!(read, result);
    assert_eq!(read.result.controllers[1].builtin, None);
    round_trip(&file.result(&with_non_finite(ran)));
}

#[test]
fn margins_read_back_as_they_were_written() {
    let controllers = laws(&[ControllerId::Pd, ControllerId::Homogeneous]);
    // the mass's two sides, and the rate limit's (its nominal is infinite: written null)
    let sides = sides_of(&[TestId::Mass, TestId::RateLimit], &[0.2], &config()).unwrap();
    let initial = initial_conditions().to_vec();
    let setting = MarginSetting {
        base: &PlantModel::default(),
        config: &config(),
        initial: &initial,
        seed: 0,
        tolerance: Tolerance::relative(0.2).unwrap(),
    };
    let result = MarginsResult::find(&controllers, &sides, &setting, &|| {});
    let text = round_trip(&result);
    assert!(text.contains("null"), "{text}");
    let read: MarginsResult = serde_json::from_str(&text).unwrap();
    assert_eq!(read.controllers[0].margins[0].side, sides[0]);
}

/// The uncertain mass and delay, as a Monte Carlo and a worst case take them.
fn uncertain() -> Vec<Uncertainty> {
    vec![
        Uncertainty {
            knob: Knob::Mass,
            distribution: Distribution::LogUniform { lo: 0.1, hi: 10.0 },
        },
        Uncertainty {
            knob: Knob::Delay,
            distribution: Distribution::Normal {
                mean: 0.1,
                sd: 0.05,
                lo: 0.02,
                hi: 0.3,
            },
        },
    ]
}

#[test]
fn a_monte_carlos_lines_read_back_as_they_were_written() {
    let study = MonteCarlo::new(MonteCarloSettings {
        study: UncertainStudy {
            plant: PlantModel::default(),
            base: ConditionSpec::default(),
            uncertain: uncertain(),
            controllers: laws(&[ControllerId::Pd, ControllerId::Homogeneous]),
            config: config(),
            initial: initial_conditions().to_vec(),
        },
        samples: 8,
        seed: 2,
    })
    .unwrap();
    round_trip(&study.header("naive-control montecarlo --samples 8"));
    let mut summary = SummaryBuilder::new(vec!["pd".into(), "homogeneous".into()]);
    let mut unsettled = 0;
    study.run_range(0..8, &mut |record| {
        summary.add_record(&record);
        unsettled += record.controllers.iter().filter(|c| !c.settled).count();
        round_trip(&record);
    });
    // some sample does not settle: its NAST null, a quantile null
    assert!(unsettled > 0);
    let mut finished = summary.finish("naive-control montecarlo", |c, k| {
        format!("{c} --sample {k}")
    });
    let text = round_trip(&finished);
    assert!(text.contains("null"), "{text}");
    // a summary of no samples, and numbers that are not finite
    round_trip(&SummaryBuilder::new(vec!["pd".into()]).finish("m", |c, _| c.into()));
    finished[0].probability = f64::NAN;
    finished[0].wilson_95 = [f64::NEG_INFINITY, f64::INFINITY];
    assert!(round_trip(&finished).contains("\"probability\": null"));
}

#[test]
fn a_worst_case_reads_back_as_it_was_written() {
    let search = WorstCaseSearch::new(WorstCaseSettings {
        study: UncertainStudy {
            plant: PlantModel::default(),
            base: ConditionSpec::default(),
            uncertain: uncertain(),
            controllers: laws(&[ControllerId::Pd]),
            config: config(),
            initial: initial_conditions().to_vec(),
        },
        budget: 16,
        seed: 1,
    })
    .unwrap();
    let found = search.run(&|| {});
    let text = round_trip(&search.result("naive-control worst-case --budget 16", found));
    assert!(text.contains("\"at_edge\""), "{text}");
    round_trip(&search.result("naive-control worst-case", search.run_at(&[8.0, 0.3])));
}

#[test]
fn a_tuning_reads_back_as_it_was_written() {
    let request = TuneRequest {
        free: Some(vec!["k1".into()]),
        budget: 12,
        config: config(),
        max_chattering: Some(5.0),
        ..TuneRequest::new(ControllerId::Pd)
    };
    let tuned = tune(&request, &|| {}).unwrap();
    let text = round_trip(&tuned);
    let read: TuneResult = serde_json::from_str(&text).unwrap();
    assert_eq!(read, tuned);
    let mut infinite = tuned;
    infinite.search_value = f64::INFINITY;
    assert!(round_trip(&infinite).contains("\"search_value\": null"));

    let gain = tune_gain(
        &GainRequest {
            law: ControllerId::Pd.build_nominal().unwrap(),
            start: 0.05,
            budget: 12,
            seed: 0,
            config: config(),
        },
        &|| {},
    )
    .unwrap();
    round_trip(&gain);
}
