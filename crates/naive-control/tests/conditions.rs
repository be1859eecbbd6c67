//! The off-nominal conditions of the stabilization suite: restarts under delay, convergence of
//! the delayed loop, seeded noise, the actuator chain inside the loop.

use naive_control::actuator::{ActuatorChain, RateLimit};
use naive_control::control::{ControllerId, TrapDoor};
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{run_condition_observed, run_study, run_study_serial, Condition};
use naive_control::sim::{Environment, SimConfig, TrajectoryRecorder};

fn law(id: ControllerId) -> naive_control::engine::AnyController {
    id.build_nominal().unwrap()
}

/// Under a measurement delay the trap door restarts from the *delayed* measurement:
/// `xc = (q1(t_f − τ), 0)` at the restart instant.
#[test]
fn trap_door_restarts_from_the_delayed_measurement() {
    let tau = 0.2;
    let config = SimConfig::new(1e-3, 10.0).unwrap();
    let condition = Condition {
        env: Environment {
            delay: tau,
            ..Environment::NOMINAL
        },
        ..Condition::nominal()
    };
    let trap = TrapDoor::from_params(&ControllerId::TrapDoor.nominal_params()).unwrap();
    let mut recorder = TrajectoryRecorder::new(1, 10_000);
    run_condition_observed(
        &condition,
        &law(ControllerId::TrapDoor),
        &config,
        [3.0, -1.0],
        0,
        &mut recorder,
    );
    let tr = recorder.finish();
    let restart =
        tr.t.iter()
            .position(|&t| t == trap.tf)
            .expect("the integrator lands on the restart instant");
    let xc = tr.controller_state(restart);
    // q1 at t_f − τ, linearly interpolated between the recorded samples (error ~ dt²·|q̈|/8).
    let s = trap.tf - tau;
    let i = tr.t.iter().position(|&t| t > s).unwrap() - 1;
    let w = (s - tr.t[i]) / (tr.t[i + 1] - tr.t[i]);
    let q1_delayed = tr.body[i][0] * (1.0 - w) + tr.body[i + 1][0] * w;
    assert!(
        (xc[0] - q1_delayed).abs() < 1e-6,
        "{} vs {q1_delayed}",
        xc[0]
    );
    assert_eq!(xc[1], 0.0);
    // and not from the current position, which differs
    assert!((xc[0] - tr.body[restart][0]).abs() > 1e-3);
}

/// The delayed loop reads interpolated history at every RK4 stage, so it converges as dt
/// shrinks: halving dt moves NAST by less than the convergence tolerance (conventions §1.8).
#[test]
fn delayed_loops_converge_in_dt() {
    for id in [
        ControllerId::Pd,
        ControllerId::LqgFullState,
        ControllerId::Saturation,
    ] {
        let nast = |dt: f64| {
            let study = TestId::Delay
                .study(
                    vec![law(id)],
                    SimConfig::new(dt, 200.0).unwrap(),
                    Some(&[0.3]),
                    None,
                    0,
                )
                .unwrap();
            run_study(&study).controllers[0].points[0]
                .nast
                .expect("settles")
        };
        let (a, b) = (nast(1e-3), nast(5e-4));
        assert!((a - b).abs() < (0.005 * a).max(0.02), "{id}: {a} vs {b}");
    }
}

/// Noise streams are seeded per run: the same seed gives the same bits serially and in
/// parallel; another seed gives other results.
#[test]
fn noise_is_seeded_and_deterministic() {
    let config = SimConfig::new(1e-3, 60.0).unwrap();
    let study = |seed| {
        TestId::Noise
            .study(
                vec![law(ControllerId::Pd)],
                config,
                Some(&[0.01]),
                None,
                seed,
            )
            .unwrap()
    };
    let a = run_study(&study(7));
    let b = run_study_serial(&study(7));
    let c = run_study(&study(8));
    assert_eq!(a, b);
    assert_ne!(
        a.controllers[0].points[0].runs,
        c.controllers[0].points[0].runs
    );
}

/// A rate limit inside the loop: the applied input never moves faster than R.
#[test]
fn rate_limited_input_never_moves_faster_than_the_limit() {
    let rate = 2.0;
    let config = SimConfig::new(1e-3, 30.0).unwrap();
    let condition = Condition {
        env: Environment {
            actuator: ActuatorChain {
                rate_limit: Some(RateLimit::new(rate).unwrap()),
                ..ActuatorChain::NONE
            },
            ..Environment::NOMINAL
        },
        ..Condition::nominal()
    };
    let mut recorder = TrajectoryRecorder::new(1, 30_000);
    run_condition_observed(
        &condition,
        &law(ControllerId::Pd),
        &config,
        [0.3, 0.0],
        0,
        &mut recorder,
    );
    let tr = recorder.finish();
    for w in tr.applied.windows(2).zip(tr.t.windows(2)) {
        let (u, t) = w;
        assert!((u[1] - u[0]).abs() <= rate * (t[1] - t[0]) * (1.0 + 1e-9) + 1e-15);
    }
}

/// The appendage test reports its two families and a stiff appendage behaves like a rigid
/// body of mass m + m0 (the controllers see a heavier plant).
#[test]
fn appendage_families_and_the_stiff_limit() {
    let config = SimConfig::new(1e-3, 200.0).unwrap();
    let study = TestId::Appendage
        .study(
            vec![law(ControllerId::Pd)],
            config,
            Some(&[400.0]),
            Some(&[0.2, 0.5]),
            0,
        )
        .unwrap();
    let result = run_study(&study);
    let points = &result.controllers[0].points;
    assert_eq!(points.len(), 2);
    let mass = TestId::Mass
        .study(vec![law(ControllerId::Pd)], config, Some(&[1.2]), None, 0)
        .unwrap();
    let rigid = run_study(&mass).controllers[0].points[0].nast.unwrap();
    let stiff = points[0].nast.unwrap();
    assert_eq!(points[0].family.as_ref().unwrap()["m0"], 0.2);
    assert!(
        (stiff - rigid).abs() < 0.05 * rigid,
        "{stiff} vs rigid {rigid}"
    );
}

/// The stopping rules (at rest, late and outside, unreachable in time) give the same outcome
/// and energy as the full horizon beyond the nominal runs too: on the mass sweep, where the
/// reachability bound uses the true mass, and under a rate limit.
#[test]
fn stopping_rules_agree_with_the_full_horizon_off_nominal() {
    let ids = [
        ControllerId::Pd,
        ControllerId::MinimumTime,
        ControllerId::TrapDoor,
        ControllerId::DirectAdaptive,
    ];
    for (test, values) in [
        (TestId::Mass, &[0.05, 0.5, 2.0][..]),
        (TestId::RateLimit, &[20.0, 1.0][..]),
    ] {
        let run = |early_stop: bool| {
            let config = SimConfig {
                early_stop,
                ..SimConfig::default()
            };
            let study = test
                .study(
                    ids.iter().map(|&id| law(id)).collect(),
                    config,
                    Some(values),
                    None,
                    0,
                )
                .unwrap();
            run_study(&study)
        };
        let (stopped, full) = (run(true), run(false));
        for (a, b) in stopped.controllers.iter().zip(&full.controllers) {
            for (pa, pb) in a.points.iter().zip(&b.points) {
                for (ra, rb) in pa.runs.iter().zip(&pb.runs) {
                    assert_eq!(
                        (ra.outcome, ra.ast, ra.energy),
                        (rb.outcome, rb.ast, rb.energy),
                        "{test} {} at {:?} from ({}, {})",
                        a.id,
                        pa.value,
                        ra.q10,
                        ra.q20
                    );
                }
            }
        }
    }
}
