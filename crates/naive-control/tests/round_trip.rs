//! Every result a command writes as JSON reads back into its type, and written again gives the
//! same bytes: pretty (as the commands print a document) and compact (as a Monte Carlo writes
//! a line), for results made here by the library, with their `null`s (a NAST where a run did
//! not settle, an energy, a margin not found) and with numbers that are not finite (written
//! `null`, read back as NaN).

use naive_control::control::ControllerId;
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{Runner, Study, StudyResult};
use naive_control::sim::SimConfig;
use naive_control::study_file::{StudyFile, StudyFileResult};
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
