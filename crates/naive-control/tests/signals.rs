//! Disturbances, references and integral action (conventions §3.8–§3.10, §4): final values
//! that the loop's structure dictates, and the ad hoc integrator's neutrality at zero gain.

use naive_control::base::InitialPoint;
use naive_control::control::ControllerId;
use naive_control::engine::AnyController;
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{initial_conditions, Condition, Runner};
use naive_control::sim::{Environment, Signal, SimConfig};

fn disturbed(d: f64) -> Condition {
    TestId::DisturbanceStep.condition(Some(d)).build().unwrap()
}

fn runs(
    controller: &AnyController,
    condition: &Condition,
    config: &SimConfig,
) -> Vec<naive_control::sim::RunResult> {
    Runner::condition(condition, controller, config)
        .serial()
        .batch(&initial_conditions())
}

/// PD under a constant disturbance `d` comes to rest where the spring balances it:
/// `k1 q1 = d` (the loop is unsaturated there), so the steady-state error is `d/k1`.
#[test]
fn pd_under_a_constant_disturbance_rests_at_d_over_k1() {
    let config = SimConfig::new(1e-3, 120.0).unwrap();
    let mut params = ControllerId::Pd.nominal_params();
    params.set("k1", 2.0).unwrap();
    let pd = ControllerId::Pd.build(&params).unwrap();
    for d in [0.25, -0.5] {
        for run in runs(&pd, &disturbed(d), &config) {
            assert!((run.final_body[0] - d / 2.0).abs() < 1e-6, "{run:?}");
            assert!(run.final_body[1].abs() < 1e-6, "{run:?}");
            let sse = run.steady_state_error.unwrap();
            assert!((sse - (d / 2.0).abs()).abs() < 1e-6, "{sse}");
        }
    }
}

/// An integrator in the loop cancels a constant disturbance (final value theorem: a local,
/// linear statement, so from rest at the origin; from the far initial conditions the
/// saturated integrators can wind up, which the disturbance sweep reports).
#[test]
fn pid_and_integral_lqg_drive_the_steady_state_error_to_zero() {
    let config = SimConfig::default();
    let from_rest = |law: &AnyController, d: f64| {
        Runner::condition(&disturbed(d), law, &config)
            .serial()
            .batch(&[[0.0, 0.0].into()])
            .remove(0)
    };
    for (id, plain) in [
        (ControllerId::Pid, ControllerId::Pd),
        (
            ControllerId::LqgFullStateIntegral,
            ControllerId::LqgFullState,
        ),
        (ControllerId::LqgOutputIntegral, ControllerId::LqgOutput),
    ] {
        let law = id.build_nominal().unwrap();
        for d in [0.25, -0.5] {
            let run = from_rest(&law, d);
            let sse = run.steady_state_error.unwrap();
            assert!(sse < 1e-6, "{id}, d = {d}: {sse}");
            assert!(run.ast().is_some(), "{id}: {run:?}");
        }
        // without the integral the same loop keeps an offset
        let run = from_rest(&plain.build_nominal().unwrap(), 0.25);
        assert!(run.steady_state_error.unwrap() > 0.05, "{plain}: {run:?}");
    }
}

/// The plant's two integrators make every stable LTI loop follow a position step with no
/// steady-state error.
#[test]
fn every_lti_controller_follows_a_step_with_zero_steady_state_error() {
    let config = SimConfig::default();
    let step = TestId::CommandStep.condition(None).build().unwrap();
    for id in [
        ControllerId::Pd,
        ControllerId::LqgFullState,
        ControllerId::LqgOutput,
        ControllerId::Pid,
        ControllerId::LqgFullStateIntegral,
        ControllerId::LqgOutputIntegral,
    ] {
        let law = id.build_nominal().unwrap();
        let run = Runner::condition(&step, &law, &config)
            .serial()
            .batch(&[[0.0, 0.0].into()])
            .remove(0);
        let sse = run.steady_state_error.unwrap();
        assert!(sse < 1e-6, "{id}: {sse}");
        assert!((run.final_body[0] - 1.0).abs() < 1e-6, "{id}: {run:?}");
    }
}

/// `--integrator 0` changes nothing: every law, nominal and disturbed, bit for bit.
#[test]
fn the_ad_hoc_integrator_with_zero_gain_is_the_wrapped_law() {
    let config = SimConfig::new(2e-3, 60.0).unwrap();
    let initial: Vec<InitialPoint> = initial_conditions().iter().copied().step_by(3).collect();
    for &id in ControllerId::ALL {
        let law = id.build_nominal().unwrap();
        let wrapped = law.clone().with_integrator(0.0).unwrap();
        for condition in [Condition::nominal(), disturbed(0.25)] {
            let a = Runner::condition(&condition, &law, &config)
                .serial()
                .batch(&initial);
            let b = Runner::condition(&condition, &wrapped, &config)
                .serial()
                .batch(&initial);
            assert_eq!(a, b, "{id}");
        }
    }
    assert!(ControllerId::Pd
        .build_nominal()
        .unwrap()
        .with_integrator(-0.1)
        .is_err());
}

/// A positive ad hoc integrator gain gives PD integral action: the disturbance is cancelled.
#[test]
fn the_ad_hoc_integrator_cancels_a_step_disturbance_for_pd() {
    let config = SimConfig::default();
    let law = ControllerId::Pd
        .build_nominal()
        .unwrap()
        .with_integrator(0.1)
        .unwrap();
    let run = Runner::condition(&disturbed(0.25), &law, &config)
        .serial()
        .batch(&[[0.0, 0.0].into()])
        .remove(0);
    assert!(run.steady_state_error.unwrap() < 1e-6, "{run:?}");
}

/// Signals compose with the other conditions: a disturbance under a measurement delay still
/// leaves PD at `d/k1`.
#[test]
fn a_disturbance_under_a_delay_still_rests_at_d_over_k1() {
    let config = SimConfig::new(1e-3, 120.0).unwrap();
    let condition = Condition {
        env: Environment {
            delay: 0.2,
            disturbance: Signal::step(0.25).unwrap(),
            ..Environment::NOMINAL
        },
        ..Condition::nominal()
    };
    let pd = ControllerId::Pd.build_nominal().unwrap();
    for run in runs(&pd, &condition, &config) {
        assert!((run.final_body[0] - 0.25).abs() < 1e-6, "{run:?}");
    }
}

/// A driven loop with an ideal sensor and actuator has its own compiled path; the general
/// path (selected here by a dead zone of width 0, which changes no command) must give the same
/// results, for disturbances and references, steps and sines.
#[test]
fn the_driven_ideal_loop_matches_the_general_loop() {
    let config = SimConfig::new(1e-3, 40.0).unwrap();
    let mut laws: Vec<AnyController> = [
        ControllerId::Pd,
        ControllerId::ContinuousSlidingMode,
        ControllerId::Pid,
        ControllerId::Homogeneous3,
    ]
    .iter()
    .map(|id| id.build_nominal().unwrap())
    .collect();
    laws.push(
        ControllerId::MinimumTime
            .build_nominal()
            .unwrap()
            .with_integrator(0.05)
            .unwrap(),
    );
    let signals = [
        (Signal::step(0.5).unwrap(), Signal::Zero),
        (Signal::sine(0.25, 0.1).unwrap(), Signal::Zero),
        (Signal::Zero, Signal::step(1.0).unwrap()),
        (Signal::Zero, Signal::sine(1.0, 0.1).unwrap()),
    ];
    for law in &laws {
        for (disturbance, reference) in signals {
            let ideal = Condition {
                env: Environment {
                    disturbance,
                    reference,
                    ..Environment::NOMINAL
                },
                ..Condition::nominal()
            };
            let mut general = ideal.clone();
            general.env.actuator.dead_zone =
                Some(naive_control::actuator::DeadZone::new(0.0).unwrap());
            let starts = [[5.0, 0.0], [-1.0, 3.0], [0.0, 0.0]].map(InitialPoint::from);
            let a = Runner::condition(&ideal, law, &config)
                .serial()
                .batch(&starts);
            let b = Runner::condition(&general, law, &config)
                .serial()
                .batch(&starts);
            assert_eq!(a, b, "{} under {disturbance:?} / {reference:?}", law.name());
        }
    }
}

/// The command-step study's response figures come from the study's own runs (one pass); they
/// must be those of the recorded response, and the same in parallel and serial.
#[test]
fn step_figures_are_those_of_the_recorded_response() {
    use naive_control::experiment::Runner;
    use naive_control::metrics::step_info;
    use naive_control::sim::TrajectoryRecorder;
    let config = SimConfig::new(1e-3, 60.0).unwrap();
    let laws: Vec<AnyController> = [
        ControllerId::Pd,
        ControllerId::Saturation,
        ControllerId::Pid,
    ]
    .iter()
    .map(|id| id.build_nominal().unwrap())
    .collect();
    let study = TestId::CommandStep
        .study(laws.clone())
        .config(config)
        .build()
        .unwrap();
    let parallel = Runner::new(&study).run();
    assert_eq!(parallel, Runner::new(&study).serial().run());
    let condition = study.conditions[0].clone();
    for (law, result) in laws.iter().zip(&parallel.controllers) {
        let mut recorder = TrajectoryRecorder::new(1, 60_002);
        Runner::condition(&condition, law, &config).record([0.0, 0.0], &mut recorder);
        let trajectory = recorder.finish();
        let q1: Vec<f64> = trajectory.body.iter().map(|b| b[0]).collect();
        let expected = step_info(&trajectory.t, &q1);
        assert!(expected.is_some(), "{}", law.name());
        assert_eq!(
            result.points[0].runs[0].step_info,
            expected,
            "{}",
            law.name()
        );
    }
}

/// (31) read with anti-windup (`saturation-3-aw`, conventions §4.9): from the circle, where the
/// literal law winds its integral up and settles no run, it settles every run without
/// diverging, with a NAST converged in `dt` (§1.8); from rest it still cancels a step.
#[test]
fn the_anti_windup_reading_of_31_settles_the_circle_the_literal_law_winds_up_from() {
    let nominal = Condition::nominal();
    let variant = ControllerId::Saturation3AntiWindup.build_nominal().unwrap();
    let nast_at = |dt: f64| {
        let config = SimConfig::new(dt, 200.0).unwrap();
        let results = runs(&variant, &nominal, &config);
        for run in &results {
            assert!(run.ast().is_some(), "dt {dt}: {run:?}");
        }
        results.iter().filter_map(|r| r.ast()).fold(0.0, f64::max)
    };
    let (coarse, fine) = (nast_at(1e-3), nast_at(5e-4));
    assert!(
        (coarse - fine).abs() < (0.005 * fine).max(0.02),
        "NAST {coarse} at dt 1e-3, {fine} at 5e-4"
    );
    let config = SimConfig::new(1e-3, 200.0).unwrap();
    let literal = ControllerId::Saturation3.build_nominal().unwrap();
    for run in runs(&literal, &nominal, &config) {
        assert!(run.ast().is_none(), "the literal law settles: {run:?}");
    }
    let from_rest = Runner::condition(&disturbed(0.25), &variant, &config)
        .serial()
        .batch(&[[0.0, 0.0].into()]);
    let error = from_rest[0].steady_state_error.unwrap();
    assert!(error <= 0.01, "steady-state error {error}");
}
