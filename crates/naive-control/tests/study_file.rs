//! Study files: the example and the paper's tests read and run as documented, every
//! condition key is the library's own condition, state-space laws are exact, and bad files
//! are refused with the key and the line.

use naive_control::control::{ControllerId, Sensing, StateSpaceMatrices};
use naive_control::engine::{AnyController, LawDefinition};
use naive_control::error::ConfigError;
use naive_control::experiment::suite::{SignalOptions, TestId};
use naive_control::experiment::{Condition, Runner, Study, StudyResult};
use naive_control::plant::DoubleIntegrator;
use naive_control::sim::{SimConfig, TrajectoryRecorder};
use naive_control::study_file::StudyFile;
use nalgebra::{DMatrix, DVector};

const EXAMPLE: &str = include_str!("../../../studies/example.toml");

fn parse(text: &str) -> StudyFile {
    StudyFile::parse("test.toml", text, &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// Every run of every controller, as JSON text: the bytes the study JSON holds.
fn runs_of(result: &StudyResult) -> Vec<String> {
    result
        .controllers
        .iter()
        .flat_map(|c| &c.points)
        .map(|p| serde_json::to_string(&p.runs).unwrap())
        .collect()
}

#[test]
fn the_example_reads_as_written() {
    let file = parse(EXAMPLE);
    let names: Vec<&str> = file.study.controllers.iter().map(|c| c.name()).collect();
    assert_eq!(names, ["pd", "filtered-pd"]);
    assert_eq!(file.study.conditions.len(), 9);
    assert_eq!(file.swept, ["mass", "delay"]);
    assert_eq!(
        file.points[1].0,
        [("mass".into(), 0.5), ("delay".into(), 0.1)]
    );
    assert_eq!(file.study.initial.len(), 20);
    assert_eq!(file.study.config.dt, 0.001);
    let law = &file.study.controllers[1];
    assert_eq!(law.params().get("b[0][1]"), 5.0);
    assert_eq!(law.params().get("c[0][0]"), -1.2);
    let ran = Runner::new(&file.study).run();
    let result = file.result(&ran);
    let json = serde_json::to_value(&result).unwrap();
    assert_eq!(json["test"], "study");
    assert_eq!(json["sweep"]["points"][4]["mass"], 1.0);
    assert_eq!(json["sweep"]["points"][4]["delay"], 0.1);
    assert_eq!(json["study_file"]["text"], EXAMPLE);
    assert_eq!(
        json["controllers"][1]["points"].as_array().unwrap().len(),
        9
    );
}

/// The study of `test` on the off-nominal suite with the default settings, as `sweep` runs it.
fn sweep_of(test: TestId) -> StudyResult {
    let controllers = ControllerId::suite()
        .iter()
        .map(|id| id.build_nominal().unwrap())
        .collect();
    Runner::new(
        &test
            .study(controllers)
            .config(SimConfig::default())
            .build()
            .unwrap(),
    )
    .run()
}

#[test]
fn the_papers_test_files_give_the_tests_runs() {
    let files = [
        (
            TestId::Mass,
            include_str!("../../../studies/paper/mass.toml"),
        ),
        (
            TestId::DisturbanceStep,
            include_str!("../../../studies/paper/disturbance-step.toml"),
        ),
        (
            TestId::CommandStep,
            include_str!("../../../studies/paper/command-step.toml"),
        ),
    ];
    for (test, text) in files {
        let file = parse(text);
        let ours = Runner::new(&file.study).run();
        let theirs = sweep_of(test);
        assert_eq!(runs_of(&ours), runs_of(&theirs), "{test}");
        let values = |r: &StudyResult| {
            r.controllers[0]
                .points
                .iter()
                .map(|p| p.value)
                .collect::<Vec<_>>()
        };
        assert_eq!(values(&ours), values(&theirs), "{test}");
    }
}

/// Every paper test has its study file, and each reads.
#[test]
fn every_paper_test_has_a_file_that_reads() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../studies/paper");
    for &test in TestId::ALL.iter().chain(TestId::RESPONSE) {
        let path = dir.join(format!("{test}.toml"));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        let file = parse(&text);
        let expected = test
            .study(Vec::<AnyController>::new())
            .config(SimConfig::default())
            .build()
            .unwrap();
        assert_eq!(
            file.study.conditions.len(),
            expected.conditions.len(),
            "{test}"
        );
        assert_eq!(file.study.initial, expected.initial, "{test}");
        for (a, b) in file.study.conditions.iter().zip(&expected.conditions) {
            assert_eq!(format!("{:?}", a.plant), format!("{:?}", b.plant), "{test}");
            assert_eq!(a.env, b.env, "{test}");
            assert_eq!(a.value, b.value, "{test}");
            assert_eq!(a.family, b.family, "{test}");
        }
    }
}

fn quick() -> SimConfig {
    SimConfig::new(0.01, 60.0).unwrap()
}

fn quick_file(controllers: &str, condition: &str) -> String {
    format!("[simulation]\ndt = 0.01\nhorizon = 60.0\n\n{controllers}\n[condition]\n{condition}\n")
}

fn builtin(ids: &[ControllerId]) -> Vec<AnyController> {
    ids.iter().map(|id| id.build_nominal().unwrap()).collect()
}

/// A condition key, and the test, value, appendage mass and seed of the library's condition.
type KeyCase = (&'static str, TestId, Option<f64>, Option<f64>, u64);

#[test]
fn each_condition_key_is_the_library_condition() {
    let laws = [
        ControllerId::Pd,
        ControllerId::LqgOutput,
        ControllerId::TrapDoor,
    ];
    let controllers = "[[controller]]\nid = \"pd\"\n[[controller]]\nid = \"lqg-of\"\n[[controller]]\nid = \"trap-door\"\n";
    let sine = SignalOptions::default();
    let cases: Vec<KeyCase> = vec![
        ("mass = 1.5", TestId::Mass, Some(1.5), None, 0),
        ("pole_imag = 2.0", TestId::PoleImag, Some(2.0), None, 0),
        ("pole_real = -0.1", TestId::PoleReal, Some(-0.1), None, 0),
        ("delay = 0.1", TestId::Delay, Some(0.1), None, 0),
        (
            "appendage = { m0 = 0.5, k = 4.0 }",
            TestId::Appendage,
            Some(4.0),
            Some(0.5),
            0,
        ),
        (
            "noise = { sigma = 0.01, seed = 7 }",
            TestId::Noise,
            Some(0.01),
            None,
            7,
        ),
        ("rate_limit = 10.0", TestId::RateLimit, Some(10.0), None, 0),
        ("backlash = 0.05", TestId::Backlash, Some(0.05), None, 0),
        ("relay = true", TestId::Relay, None, None, 0),
        ("dead_zone = 0.02", TestId::DeadZone, Some(0.02), None, 0),
        (
            "disturbance = { step = 0.5 }",
            TestId::DisturbanceStep,
            Some(0.5),
            None,
            0,
        ),
        (
            "disturbance = { sine = 0.25, frequency = 0.1 }",
            TestId::DisturbanceSine,
            Some(0.25),
            None,
            0,
        ),
        (
            "reference = { step = 1.0 }",
            TestId::CommandStep,
            None,
            None,
            0,
        ),
        (
            "reference = { sine = 1.0 }",
            TestId::CommandSine,
            None,
            None,
            0,
        ),
    ];
    for (key, test, value, m0, seed) in cases {
        let file = parse(&quick_file(controllers, key));
        let condition: Condition = test
            .condition(value)
            .m0(m0)
            .seed(seed)
            .signals(&sine)
            .build()
            .unwrap();
        let theirs = Study {
            conditions: vec![condition],
            initial: file.study.initial.clone(),
            ..Study::nominal(builtin(&laws), quick())
        };
        assert_eq!(
            runs_of(&Runner::new(&file.study).run()),
            runs_of(&Runner::new(&theirs).run()),
            "{key}"
        );
    }
}

#[test]
fn conditions_compose() {
    let file = parse(&quick_file(
        "[[controller]]\nid = \"pd\"\n",
        "mass = 2.0\npole_real = 0.1\ndelay = 0.05\nrate_limit = 5.0\nbacklash = 0.02\ndisturbance = { step = 0.1 }\n",
    ));
    let c = &file.study.conditions[0];
    let body = DoubleIntegrator::real_poles(0.1)
        .unwrap()
        .and_mass(2.0)
        .unwrap();
    assert_eq!(
        format!("{:?}", c.plant),
        format!("{:?}", naive_control::plant::PlantModel::Rigid(body))
    );
    assert_eq!(c.env.delay, 0.05);
    assert!(c.env.actuator.rate_limit.is_some() && c.env.actuator.backlash.is_some());
    assert!(c.env.actuator.dead_zone.is_none() && !c.env.actuator.relay);
    assert_eq!(body.mass(), 2.0);
}

#[test]
fn a_state_space_pd_is_pd_bit_for_bit() {
    let text = "[simulation]\ndt = 0.01\nhorizon = 60.0\n\n\
        [[controller]]\nid = \"pd\"\n\n\
        [[controller]]\nname = \"pd-matrices\"\nmeasure = \"full-state\"\n\
        state_space = { d = [[-1.0, -1.25]] }\n\n\
        [sweep]\nmass = [0.5, 1.0, 2.0]\ndelay = [0.0, 0.2]\n";
    let file = parse(text);
    let result = Runner::new(&file.study).run();
    let [pd, matrices] = &result.controllers[..] else {
        panic!("two controllers")
    };
    assert_eq!(pd.points.len(), 6);
    assert_eq!(
        serde_json::to_string(&pd.points).unwrap(),
        serde_json::to_string(&matrices.points).unwrap()
    );
    // and under the actuator tests, where the command's every bit matters
    for condition in [
        "backlash = 0.05",
        "rate_limit = 2.0",
        "dead_zone = 0.05",
        "relay = true",
    ] {
        let text = format!(
            "[simulation]\ndt = 0.01\nhorizon = 60.0\n[[controller]]\nid = \"pd\"\n\
             [[controller]]\nname = \"pd-matrices\"\nmeasure = \"full-state\"\n\
             state_space = {{ d = [[-1.0, -1.25]] }}\n[condition]\n{condition}\n"
        );
        let result = Runner::new(&parse(&text).study).run();
        assert_eq!(
            serde_json::to_string(&result.controllers[0].points).unwrap(),
            serde_json::to_string(&result.controllers[1].points).unwrap(),
            "{condition}"
        );
    }
}

/// `x(t) = e^{Mt} x0` for the closed loop `M` of the double integrator and the law.
fn closed_form(m: &DMatrix<f64>, x0: &DVector<f64>, t: f64) -> DVector<f64> {
    (m * t).exp() * x0
}

#[test]
fn a_dynamic_state_space_law_follows_the_closed_form_when_unsaturated() {
    // velocity through a first-order filter: xc' = −5 xc + 5 q2, u = −q1 − 1.2 xc
    let filtered = StateSpaceMatrices::new(
        Sensing::FullState,
        vec![vec![-5.0]],
        vec![vec![0.0, 5.0]],
        vec![vec![-1.2]],
        vec![vec![-1.0, 0.0]],
    )
    .unwrap();
    // position-only lead: u = −(10 s + 1)/(s + 10)·q1, realised from the transfer function
    let lead = StateSpaceMatrices::from_transfer_function(&[-10.0, -1.0], &[1.0, 10.0]).unwrap();
    let filtered_loop =
        DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -1.0, 0.0, -1.2, 0.0, 5.0, -5.0]);
    // lead: xc' = −10 xc + q1, u = c xc + d q1 with d = −10, c = −1 − (−10)(10) = 99
    let lead_loop =
        DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -10.0, 0.0, 99.0, 1.0, 0.0, -10.0]);
    let config = SimConfig {
        early_stop: false,
        ..SimConfig::new(1e-3, 20.0).unwrap()
    };
    for (name, matrices, closed, q10) in [
        ("filtered", &filtered, filtered_loop, 0.2),
        ("lead", &lead, lead_loop, 0.02),
    ] {
        let law = LawDefinition::state_space(name, matrices, &|_| None).unwrap();
        let law = law.build_nominal().unwrap();
        let mut recorder = TrajectoryRecorder::new(100, 0);
        Runner::condition(&Condition::nominal(), &law, &config).record([q10, 0.0], &mut recorder);
        let trajectory = recorder.finish();
        assert!(
            trajectory.applied.iter().all(|u| u.abs() < 1.0),
            "{name} saturated"
        );
        let x0 = DVector::from_vec(vec![q10, 0.0, 0.0]);
        for (i, &t) in trajectory.t.iter().enumerate() {
            let exact = closed_form(&closed, &x0, t);
            let [q1, q2] = trajectory.body[i];
            let xc = trajectory.controller_state(i)[0];
            let scale = q10;
            for (got, want) in [(q1, exact[0]), (q2, exact[1]), (xc, exact[2])] {
                assert!(
                    (got - want).abs() <= 1e-9 * scale,
                    "{name} at t = {t}: {got} vs {want}"
                );
            }
        }
    }
}

/// The refusal of `text`: its key and line.
fn refusal(text: &str) -> (String, usize, String) {
    match StudyFile::parse("bad.toml", text, &[]) {
        Err(ConfigError::StudyFile {
            file,
            line,
            key,
            reason,
        }) => {
            assert_eq!(file, "bad.toml");
            (key, line, reason.to_string())
        }
        Err(other) => panic!("not a study-file error: {other}\n{text}"),
        Ok(_) => panic!("accepted:\n{text}"),
    }
}

#[test]
fn bad_files_name_the_key_and_the_line() {
    let pd = "[[controller]]\nid = \"pd\"\n";
    let ss = |body: &str| format!("[[controller]]\nname = \"mine\"\n{body}\n");
    let cases: Vec<(String, &str, usize)> = vec![
        ("[simulation\ndt = 1".to_string(), "(syntax)", 1),
        ("x = 1979-05-27\n".to_string(), "(syntax)", 1),
        (format!("{pd}[unknown]\na = 1\n"), "unknown", 3),
        ("[simulation]\ndt = 0.01\n".to_string(), "controller", 1),
        (format!("[simulation]\ndt = -0.01\n{pd}"), "simulation.dt", 2),
        (format!("[simulation]\ndt = \"fast\"\n{pd}"), "simulation.dt", 2),
        (format!("[simulation]\nhorizon = 0\n{pd}"), "simulation.horizon", 2),
        (format!("[simulation]\ndt = 1e-9\nhorizon = 1e6\n{pd}"), "simulation.horizon", 3),
        (format!("[simulation]\nsettle_radius = 9.0\n{pd}"), "simulation.settle_radius", 2),
        (format!("[simulation]\nearly_stop = 1\n{pd}"), "simulation.early_stop", 2),
        (format!("[simulation]\nstep = 0.1\n{pd}"), "simulation.step", 2),
        (format!("{pd}[initial_conditions]\ncircle = {{ radius = 5.0 }}\n"), "initial_conditions.circle.count", 4),
        (format!("{pd}[initial_conditions]\ncircle = {{ radius = 5.0, count = 0 }}\n"), "initial_conditions.circle.count", 4),
        (format!("{pd}[initial_conditions]\npoints = [[1.0]]\n"), "initial_conditions.points[0]", 4),
        (format!("{pd}[initial_conditions]\npoints = [[1.0, 2.0]]\ncircle = {{ radius = 1.0, count = 2 }}\n"), "initial_conditions", 3),
        (format!("{pd}[initial_conditions]\ngrid = {{ q1 = [-1, 1, 2.5], q2 = [0, 0, 1] }}\n"), "initial_conditions.grid.q1", 4),
        ("[[controller]]\nid = \"pid2\"\n".to_string(), "controller[0].id", 2),
        ("[[controller]]\nid = \"pd\"\nset = { k1 = -1.0 }\n".to_string(), "controller[0].set.k1", 3),
        ("[[controller]]\nid = \"pd\"\nset = { k9 = 1.0 }\n".to_string(), "controller[0].set.k9", 3),
        ("[[controller]]\nid = \"pd\"\ngain = 2\n".to_string(), "controller[0].gain", 3),
        (format!("{pd}{pd}"), "controller[1]", 3),
        ("[[controller]]\nset = { k1 = 1.0 }\n".to_string(), "controller[0]", 1),
        (ss("measure = \"full-state\"\nstate_space = { d = [[-1.0]] }"), "controller[0].state_space.d", 4),
        (ss("measure = \"position\"\nstate_space = { a = [[1.0, 0.0]], b = [[1.0]], c = [[1.0]], d = [[1.0]] }"), "controller[0].state_space.a", 4),
        (ss("measure = \"full-state\"\nstate_space = { a = [[-1.0]], b = [[1.0]], c = [[1.0]], d = [[1.0, 0.0]] }"), "controller[0].state_space.b", 4),
        (ss("measure = \"full-state\"\nstate_space = { a = [[-1.0]], b = [[1.0, 0.0]], c = [[1.0, 2.0]], d = [[1.0, 0.0]] }"), "controller[0].state_space.c", 4),
        (ss("measure = \"velocity\"\nstate_space = { d = [[1.0]] }"), "controller[0].measure", 3),
        (ss("state_space = { d = [[1.0, 1.0]] }"), "controller[0].measure", 1),
        (ss("measure = \"full-state\"\nstate_space = { d = [[1.0, 1.0]], e = [[1.0]] }"), "controller[0].state_space.e", 4),
        (ss("measure = \"full-state\"\nstate_space = { d = [1.0, 1.0] }"), "controller[0].state_space.d[0]", 4),
        (ss("tf = { num = [1.0, 0.0, 0.0], den = [1.0, 1.0] }"), "controller[0].tf.num", 3),
        (ss("tf = { num = [1.0], den = [0.0] }"), "controller[0].tf.den", 3),
        (ss("measure = \"full-state\"\ntf = { num = [1.0], den = [1.0, 1.0] }"), "controller[0].measure", 3),
        (ss("measure = \"full-state\"\nstate_space = { d = [[1.0, 1.0]] }\ntune = { \"d[0][2]\" = [0.0, 1.0] }"), "controller[0].tune.d[0][2]", 5),
        (ss("measure = \"full-state\"\nstate_space = { d = [[1.0, 1.0]] }\ntune = { \"d[0][1]\" = [2.0, 1.0] }"), "controller[0].tune.d[0][1]", 5),
        ("[[controller]]\nname = \"pd\"\nmeasure = \"full-state\"\nstate_space = { d = [[1.0, 1.0]] }\n".to_string(), "controller[0].name", 2),
        ("[[controller]]\nname = \"my law\"\nmeasure = \"full-state\"\nstate_space = { d = [[1.0, 1.0]] }\n".to_string(), "controller[0].name", 2),
        (format!("{pd}[condition]\nmass = -1.0\n"), "condition.mass", 4),
        (format!("{pd}[condition]\nmass = \"heavy\"\n"), "condition.mass", 4),
        (format!("{pd}[condition]\nfriction = 0.1\n"), "condition.friction", 4),
        (format!("{pd}[condition]\npole_imag = 1.0\npole_real = 0.1\n"), "condition.pole_real", 5),
        (format!("{pd}[condition]\nappendage = {{ m0 = 0.2 }}\n"), "condition.appendage.k", 4),
        (format!("{pd}[condition]\nappendage = {{ m0 = 0.2, k = 1.0 }}\nmass = 2.0\n"), "condition.mass", 5),
        (format!("{pd}[condition]\ndelay = 0.0001\n"), "condition.delay", 4),
        (format!("{pd}[condition]\nrate_limit = 0.0\n"), "condition.rate_limit", 4),
        (format!("{pd}[condition]\nrelay = \"yes\"\n"), "condition.relay", 4),
        (format!("{pd}[condition]\ndisturbance = {{ step = 0.5, sine = 0.5 }}\n"), "condition.disturbance.sine", 4),
        (format!("{pd}[condition]\ndisturbance = {{ frequency = 0.5 }}\n"), "condition.disturbance", 4),
        (format!("{pd}[condition]\nnoise = {{ sigma = 0.01, seed = -1 }}\n"), "condition.noise.seed", 4),
        (format!("{pd}[sweep]\nfriction = [0.1, 0.2]\n"), "sweep.friction", 4),
        (format!("{pd}[sweep]\nmass = []\n"), "sweep.mass", 4),
        (format!("{pd}[sweep]\nmass = [1.0, -1.0]\n"), "sweep.mass", 4),
        (format!("{pd}[sweep]\nmass = 1.0\n"), "sweep.mass", 4),
        (format!("{pd}[sweep]\nappendage.k = [1.0, 2.0]\n"), "sweep.appendage.k", 4),
        (format!("{pd}[sweep]\nmass = [{}]\ndelay = [{}]\n", vec!["1.0"; 200].join(","), vec!["0.1"; 100].join(",")), "sweep.delay", 5),
        (format!("{pd}[output]\nformat = \"xml\"\n"), "output.format", 4),
        (format!("{pd}[output]\nfigures = \"yes\"\n"), "output.figures", 4),
        (format!("{pd}[sweep]\nmass = [1.0]\ndelay = [0.1]\nbacklash = [0.1]\n[output]\nfigures = true\n"), "output.figures", 8),
    ];
    assert!(cases.len() >= 30);
    for (text, key, line) in &cases {
        let (got_key, got_line, reason) = refusal(text);
        assert!(
            got_key.starts_with(key),
            "key {got_key:?}, expected {key:?} ({reason})\n{text}"
        );
        assert_eq!(got_line, *line, "{got_key}: {reason}\n{text}");
        assert!(!reason.is_empty());
    }
}

#[test]
fn overrides_reach_built_in_laws_and_the_entries_of_matrix_laws() {
    let text = "[[controller]]\nid = \"pd\"\nset = { k1 = 2.0 }\n\
                [[controller]]\nname = \"mine\"\nmeasure = \"full-state\"\n\
                state_space = { d = [[-1.0, -1.25]] }\n";
    let set = |s: &str| s.parse().unwrap();
    let file = StudyFile::parse("t.toml", text, &[set("pd.k2=3"), set("mine.d[0][1]=-2")]).unwrap();
    assert_eq!(file.study.controllers[0].params().get("k1"), 2.0);
    assert_eq!(file.study.controllers[0].params().get("k2"), 3.0);
    assert_eq!(file.study.controllers[1].params().get("d[0][0]"), -1.0);
    assert_eq!(file.study.controllers[1].params().get("d[0][1]"), -2.0);
    for bad in [
        "lqg-of.r=3",
        "pd.k1=-3",
        "mine.d[0][2]=1",
        "yours.d[0][0]=1",
    ] {
        assert!(
            StudyFile::parse("t.toml", text, &[set(bad)]).is_err(),
            "{bad}"
        );
    }
}

/// A file of the PD and a static-gain law `mine` whose two gains are tunable.
const TUNABLE: &str = "[simulation]\ndt = 0.01\nhorizon = 60.0\n\
    [[controller]]\nid = \"pd\"\n\
    [[controller]]\nname = \"mine\"\nmeasure = \"full-state\"\n\
    state_space = { d = [[-1.0, -1.25]] }\n\
    tune = { \"d[0][0]\" = [-4.0, -0.1], \"d[0][1]\" = [-4.0, -0.1] }\n";

#[test]
fn a_matrix_law_is_tuned_over_its_named_entries_and_its_figures_hold() {
    let file = parse(TUNABLE);
    let mut request = file.tune_request("mine").unwrap();
    request.budget = 40;
    assert_eq!(request.config.dt, 0.01);
    let result = naive_control::tuning::tune(&request, &|| {}).unwrap();
    assert_eq!(result.free, ["d[0][0]", "d[0][1]"]);
    assert!(result.nast.unwrap() <= result.baseline_nast.unwrap());
    // The reported NAST is the nominal study of the tuned law, simulated again.
    let tuned = file.study.controllers[1]
        .definition()
        .build(&{
            let mut p = file.study.controllers[1].params().clone();
            for (name, value) in &result.params.0 {
                p.set(name, *value).unwrap();
            }
            p
        })
        .unwrap();
    let nominal = Runner::new(&Study::nominal(vec![tuned], request.config)).run();
    assert_eq!(nominal.controllers[0].points[0].nast, result.nast);
    // --set NAME.PARAM=VALUE of its set_args gives the file the tuned law.
    let overrides: Vec<_> = result.set_args.iter().map(|a| a.parse().unwrap()).collect();
    let again = StudyFile::parse("t.toml", TUNABLE, &overrides).unwrap();
    for (name, value) in &result.params.0 {
        assert_eq!(again.study.controllers[1].params().get(name), *value);
    }
}

#[test]
fn tuning_a_file_law_is_refused_where_it_cannot_be_done() {
    let file = parse(TUNABLE);
    assert!(file.tune_request("pd").is_ok());
    let refused = |file: &StudyFile, name: &str, says: &str| match file.tune_request(name) {
        Err(e) => assert!(e.to_string().contains(says), "{e}"),
        Ok(_) => panic!("{name} was accepted"),
    };
    refused(&file, "nobody", "no such controller");
    let untunable = parse(&TUNABLE.replace("tune = ", "# tune = "));
    refused(&untunable, "mine", "no entry of its matrices is tunable");
    let integral = parse(&TUNABLE.replace("tune = ", "integrator = 0.1\n# tune = "));
    refused(&integral, "mine", "integrator");
}

/// The NAST labels a heat map writes: one per cell, one decimal.
fn cell_labels(result: &StudyResult, controller: usize) -> Vec<String> {
    result.controllers[controller]
        .points
        .iter()
        .map(|p| match p.nast {
            Some(nast) => format!("{nast:.1}"),
            None => format!("{}/{}", p.settled, p.runs.len()),
        })
        .collect()
}

/// The text of every `<text>` element of an SVG, trimmed.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|element| {
            let (_, rest) = element.split_once('>')?;
            let (content, _) = rest.split_once("</text>")?;
            Some(content.trim().to_string())
        })
        .collect()
}

#[test]
fn figures_follow_the_sweep_shape_and_show_the_results() {
    let dir = tempfile::tempdir().unwrap();
    let base = "[simulation]\ndt = 0.01\nhorizon = 60.0\n\
                [initial_conditions]\ncircle = { radius = 5.0, count = 6 }\n\
                [[controller]]\nid = \"pd\"\n[[controller]]\nid = \"homogeneous\"\n";
    // two keys: a heat map whose cells carry every point's NAST (or its settled count)
    let two = parse(&format!(
        "{base}[sweep]\nmass = [0.5, 1.0, 2.0]\ndelay = [0.0, 0.3]\n[output]\nfigures = true\n"
    ));
    assert!(two.figures);
    assert_eq!(two.swept_values, [vec![0.5, 1.0, 2.0], vec![0.0, 0.3]]);
    let result = Runner::new(&two.study).run();
    assert_eq!(
        result.controllers[0].points[1].family.as_ref().unwrap()["delay"],
        0.3
    );
    let out = dir.path().join("two");
    let written = two.write_figures(&out, &result).unwrap();
    assert_eq!(written[0].file, "nast-heat-map.svg");
    let texts = svg_texts(&std::fs::read_to_string(out.join("nast-heat-map.svg")).unwrap());
    for c in 0..2 {
        // the cells of a panel are written in the order of the points
        let labels = cell_labels(&result, c);
        let panel = texts
            .iter()
            .position(|t| *t == result.controllers[c].id)
            .unwrap();
        assert_eq!(texts[panel + 1..panel + 1 + labels.len()], labels[..]);
    }
    assert!(texts.iter().any(|t| t == "mass") && texts.iter().any(|t| t == "delay"));
    // one key: NAST against it
    let one = parse(&format!("{base}[sweep]\nbacklash = [0.0, 0.1]\n"));
    let written = one
        .write_figures(&out, &Runner::new(&one.study).run())
        .unwrap();
    assert_eq!(written[0].file, "nast.svg");
    assert!(out.join("nast.svg").is_file() && out.join("nast-heat-map.svg").is_file());
    // no sweep: the phase portraits under the file's condition
    let none = parse(&format!("{base}[condition]\ndelay = 0.05\n"));
    assert_eq!(none.figure_work().unwrap().steps, {
        let portraits = Study {
            mirror_pairs: false,
            ..none.study.clone()
        };
        portraits.work().unwrap().steps
    });
    let written = none
        .write_figures(&out, &Runner::new(&none.study).run())
        .unwrap();
    assert_eq!(written[0].file, "phase-portraits.svg");
    let svg = std::fs::read_to_string(out.join("phase-portraits.svg")).unwrap();
    assert!(svg.contains("delay = 0.05") && svg.contains("6 initial conditions"));
    // a missing parent is an error, not a panic
    assert!(none
        .write_figures(&dir.path().join("no/such"), &Runner::new(&none.study).run())
        .is_err());
}
