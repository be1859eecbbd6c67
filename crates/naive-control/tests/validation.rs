//! Input the library must refuse or treat by its written rules: initial conditions beyond the
//! divergence bound, a zero-size signal (the rules of every size), a study file's syntax error
//! (always with a reason) and the ad hoc integrator around a state-space law of any order.
//! Each test runs under a wall-clock bound, so that a hang fails it.

use naive_control::control::ControllerId;
use naive_control::error::ConfigError;
use naive_control::experiment::suite::{Grid, SignalOptions, TestId};
use naive_control::experiment::{initial_conditions, RunRecord, Runner, Study};
use naive_control::robustness::margins_work;
use naive_control::sim::SimConfig;
use naive_control::study_file::StudyFile;
use std::sync::mpsc;
use std::time::Duration;

/// `work()` on a thread of its own, failing the test if it takes longer than `limit`.
fn within<T: Send + 'static>(limit: Duration, work: impl FnOnce() -> T + Send + 'static) -> T {
    let (sender, receiver) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = sender.send(work());
    });
    match receiver.recv_timeout(limit) {
        Ok(value) => value,
        Err(mpsc::RecvTimeoutError::Timeout) => panic!("still running after {limit:?}"),
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("the work panicked"),
    }
}

/// The key, line and reason of a study file the reader refuses.
fn refusal(text: &str) -> (String, usize, String) {
    match StudyFile::parse("bad.toml", text, &[]) {
        Err(ConfigError::StudyFile {
            line, key, reason, ..
        }) => (key, line, reason.to_string()),
        Err(other) => panic!("not a study-file error: {other}\n{text}"),
        Ok(_) => panic!("accepted:\n{text}"),
    }
}

const PD: &str = "[[controller]]\nid = \"pd\"\n";

#[test]
fn initial_conditions_beyond_the_divergence_bound_are_refused_as_input() {
    within(Duration::from_secs(30), || {
        let bound = SimConfig::default().divergence_norm;
        for (initial, key, line) in [
            (
                "points = [[5.0, 0.0], [1e300, 0.0]]",
                "initial_conditions.points[1]",
                5,
            ),
            ("points = [[0.0, -1e20]]", "initial_conditions.points[0]", 5),
            (
                "circle = { radius = 2e6, count = 4 }",
                "initial_conditions.circle.radius",
                5,
            ),
            (
                "grid = { q1 = [-3e6, 3e6, 3], q2 = [0.0, 0.0, 1] }",
                "initial_conditions.grid",
                5,
            ),
        ] {
            let text = format!("{PD}\n[initial_conditions]\n{initial}\n");
            let (got_key, got_line, reason) = refusal(&text);
            assert_eq!((got_key.as_str(), got_line), (key, line), "{reason}");
            assert!(
                reason.contains("beyond the divergence bound 1e6"),
                "{reason}"
            );
        }
        // On the bound itself a run starts (divergence is beyond it).
        let text = format!("{PD}\n[initial_conditions]\npoints = [[{bound:?}, 0.0]]\n");
        assert!(StudyFile::parse("edge.toml", &text, &[]).is_ok());

        // The library's own study construction refuses them before any work.
        let pd = ControllerId::Pd.build_nominal().unwrap();
        let study = Study {
            initial: vec![[1e20, 0.0].into()],
            ..Study::nominal(vec![pd.clone()], SimConfig::default())
        };
        let error = study.work().unwrap_err().to_string();
        assert!(
            error.starts_with("malformed initial condition '(1e20, 0)': point 1 of 1: ")
                && error.contains("beyond the divergence bound 1e6"),
            "{error}"
        );
        let sides = naive_control::robustness::sides_of(
            &[TestId::Mass],
            &TestId::DEFAULT_APPENDAGE_MASSES,
            &SimConfig::default(),
        )
        .unwrap();
        let config = SimConfig::default();
        let far = [[0.0, 2.0 * bound].into()];
        let nominal = naive_control::plant::PlantModel::default();
        assert!(margins_work(std::slice::from_ref(&pd), &sides, &nominal, &config, &far).is_err());
        assert!(margins_work(&[pd], &sides, &nominal, &config, &initial_conditions()).is_ok());
    });
}

/// The runs of `test` for PD over `values` with `signals`, on a short horizon.
fn driven_runs(test: TestId, values: Option<&[f64]>, signals: SignalOptions) -> Vec<RunRecord> {
    let pd = ControllerId::Pd.build_nominal().unwrap();
    let config = SimConfig::new(0.01, 40.0).unwrap();
    let study = test
        .study(vec![pd])
        .config(config)
        .grid(Grid { values, m0: None })
        .signals(&signals)
        .build()
        .unwrap();
    Runner::new(&study).run().controllers[0]
        .points
        .iter()
        .flat_map(|p| p.runs.clone())
        .collect()
}

#[test]
fn a_zero_size_signal_follows_the_rules_of_every_size() {
    within(Duration::from_secs(60), || {
        let config = SimConfig::new(0.01, 40.0).unwrap();
        let steps = (config.horizon / config.dt).round() as u64;
        let pd = ControllerId::Pd.build_nominal().unwrap();
        let nominal = Runner::new(&Study::nominal(vec![pd], config))
            .run()
            .controllers[0]
            .points[0]
            .runs
            .clone();
        let runs = driven_runs(
            TestId::DisturbanceStep,
            Some(&[0.0, 0.5]),
            SignalOptions::default(),
        );
        assert_eq!(runs.len(), 2 * nominal.len());
        for run in &runs {
            // No early stop under a signal, of any size, and a steady-state error for each.
            assert_eq!(
                (run.end_time, run.steps),
                (config.horizon, steps),
                "{run:?}"
            );
            assert!(
                run.steady_state_error.is_some_and(f64::is_finite),
                "{run:?}"
            );
        }
        // d = 0 is the nominal loop: the same outcomes, settling times and energies, and a
        // settled run stays inside the circle, so its error at the end is within the radius.
        for (driven, alone) in runs.iter().zip(&nominal) {
            assert_eq!(
                (driven.ast, driven.energy, &driven.outcome),
                (alone.ast, alone.energy, &alone.outcome)
            );
            if driven.ast.is_some() {
                let error = driven.steady_state_error.unwrap();
                assert!(error <= config.settle_radius, "{error}");
            }
        }
        for test in [TestId::CommandStep, TestId::CommandSine] {
            let signals = SignalOptions {
                amplitude: 0.0,
                ..SignalOptions::default()
            };
            let runs = driven_runs(test, None, signals);
            assert_eq!(runs.len(), 1);
            let run = &runs[0];
            assert_eq!(
                (run.end_time, run.steps),
                (config.horizon, steps),
                "{run:?}"
            );
            // From rest at the origin with r = 0 nothing moves: the error is exactly 0.
            assert_eq!(run.steady_state_error, Some(0.0), "{test}");
        }
    });
}

#[test]
fn every_syntax_error_of_a_study_file_has_a_reason() {
    within(Duration::from_secs(10), || {
        // In a comment the parser names no reason of its own: the reader names the character.
        let in_comment = format!("{PD}# a note\0\n");
        for (text, line) in [
            (in_comment.clone(), 3),
            (format!("{PD}\0\n"), 3),
            (format!("{PD}id2 = \"a\0b\"\n"), 3),
            (format!("{PD}\n[simulation]\ndt = \u{1}\n"), 5),
            (format!("{PD}[[controller]\n"), 3),
        ] {
            let (key, got_line, reason) = refusal(&text);
            assert_eq!((key.as_str(), got_line), ("(syntax)", line), "{text:?}");
            assert!(!reason.trim().is_empty(), "{text:?}");
        }
        let (_, _, reason) = refusal(&in_comment);
        assert_eq!(
            reason,
            "the control character U+0000 is not allowed in TOML (inside a string, write it as \
             the escape \\u0000)"
        );
    });
}

#[test]
fn a_state_space_law_of_order_8_takes_the_ad_hoc_integrator() {
    within(Duration::from_secs(60), || {
        // PD's gains in D, and eight decoupled states that the input never reaches (b = 0)
        // and the command never reads (c = 0): the law is PD, with the largest state array.
        let n = 8;
        let rows = |row: &dyn Fn(usize) -> String| (0..n).map(row).collect::<Vec<_>>().join(", ");
        let a = rows(&|i| {
            let entries: Vec<&str> = (0..n)
                .map(|j| if i == j { "-1.0" } else { "0.0" })
                .collect();
            format!("[{}]", entries.join(", "))
        });
        let b = rows(&|_| "[0.0, 0.0]".to_string());
        let c = vec!["0.0"; n].join(", ");
        let text = format!(
            "[simulation]\ndt = 0.01\nhorizon = 40.0\n\n\
             [[controller]]\nid = \"pd\"\nintegrator = 0.05\n\n\
             [[controller]]\nname = \"pd-order-8\"\nmeasure = \"full-state\"\n\
             integrator = 0.05\n\
             state_space = {{ a = [{a}], b = [{b}], c = [[{c}]], d = [[-1.0, -1.25]] }}\n\n\
             [condition]\ndisturbance = {{ step = 0.5 }}\n"
        );
        let file = StudyFile::parse("order-8.toml", &text, &[]).unwrap_or_else(|e| panic!("{e}"));
        let result = Runner::new(&file.study).run();
        let [pd, order_8] = &result.controllers[..] else {
            panic!("two controllers")
        };
        assert_eq!(order_8.integrator, Some(0.05));
        assert!(pd.points[0]
            .runs
            .iter()
            .all(|r| r.steady_state_error.is_some()));
        assert_eq!(
            serde_json::to_string(&pd.points).unwrap(),
            serde_json::to_string(&order_8.points).unwrap()
        );
    });
}
