//! The off-nominal conditions of the stabilization suite: restarts under delay, convergence of
//! the delayed loop, seeded noise, the actuator chain inside the loop.

use naive_control::actuator::{ActuatorChain, RateLimit};
use naive_control::control::{ControllerId, TrapDoor};
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{Condition, Runner};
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
    Runner::condition(&condition, &law(ControllerId::TrapDoor), &config)
        .record([3.0, -1.0], &mut recorder);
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
                .study(vec![law(id)])
                .config(SimConfig::new(dt, 200.0).unwrap())
                .values(&[0.3])
                .build()
                .unwrap();
            Runner::new(&study).run().controllers[0].points[0]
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
            .study(vec![law(ControllerId::Pd)])
            .config(config)
            .values(&[0.01])
            .seed(seed)
            .build()
            .unwrap()
    };
    let a = Runner::new(&study(7)).run();
    let b = Runner::new(&study(7)).serial().run();
    let c = Runner::new(&study(8)).run();
    assert_eq!(a, b);
    assert_ne!(
        a.controllers[0].points[0].runs,
        c.controllers[0].points[0].runs
    );
}

/// A rate limit that binds inside the loop. Nominal PD from `(q10, 0)` starts with the command
/// `u0 = −k1·q10`, which then rises faster than `R = 0.25`/s, so the applied input is the ramp
/// `u0 + R·t` until the command comes down to meet it. Under that ramp the body moves in closed
/// form (`q2 = u0·t + R·t²/2`, `q1 = q10 + u0·t²/2 + R·t³/6`), and the command
/// `−k1·q1 − k2·q2` meets the ramp at the positive root of
/// `(k1·R/6)·t² + ((k1·u0 + k2·R)/2)·t + (k2·u0 + R) = 0`. At every step after that the applied
/// input either lands on the command or moves by exactly `R·h` towards it (conventions §3.7).
#[test]
fn a_binding_rate_limit_ramps_the_applied_input_at_its_slope_until_it_meets_the_command() {
    let rate = 0.25;
    let dt = 1e-3;
    let horizon = 10.0;
    // every step recorded, the run not stopped once at rest
    let config = SimConfig {
        early_stop: false,
        ..SimConfig::new(dt, horizon).unwrap()
    };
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
    let pd = law(ControllerId::Pd);
    let (k1, k2) = (pd.params().get("k1"), pd.params().get("k2"));
    let q10 = 0.3;
    let mut recorder = TrajectoryRecorder::new(1, 20_000);
    Runner::condition(&condition, &pd, &config).record([q10, 0.0], &mut recorder);
    let tr = recorder.finish();
    assert_eq!(tr.len(), 10_001, "a sample at every step of the horizon");

    let u0 = -k1 * q10;
    let (a, b, c) = (k1 * rate / 6.0, (k1 * u0 + k2 * rate) / 2.0, k2 * u0 + rate);
    let meets = (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    // The input is held over each step, so the body's trajectory, and with it the meeting,
    // depart from the continuous ramp's by O(dt).
    let margin = 20.0 * dt;
    assert!(meets > 1.0 && meets + margin < horizon, "meets at {meets}");

    assert_eq!(tr.applied[0], u0, "the limiter starts at the first command");
    let mut ramp_steps = 0;
    for (i, (&t, (&applied, &command))) in
        tr.t.iter()
            .zip(tr.applied.iter().zip(&tr.command))
            .enumerate()
    {
        assert!(applied.abs() < 1.0, "the saturation stays out of the way");
        if t >= meets - margin {
            break;
        }
        let ramp = u0 + rate * t;
        assert!(
            (applied - ramp).abs() < 1e-11,
            "t = {t}: applied {applied}, ramp {ramp}"
        );
        if i > 0 {
            let before = tr.applied[i - 1];
            assert!(
                command > before + rate * dt,
                "t = {t}: the command {command} is within reach of {before}"
            );
        }
        ramp_steps += 1;
    }
    assert!(ramp_steps as f64 >= (meets - margin) / dt - 1.0);

    let met = (1..tr.len())
        .find(|&i| (tr.applied[i] - tr.command[i]).abs() < 1e-12)
        .expect("the applied input meets the command");
    assert!(
        (tr.t[met] - meets).abs() < margin,
        "met at {} instead of {meets}",
        tr.t[met]
    );

    // Every sample but the last is a step's start, after the limiter's update; the last is the
    // horizon's end, where no step begins, so it shows the last step's output.
    let last = tr.len() - 1;
    assert_eq!(tr.applied[last], tr.applied[last - 1]);
    let mut at_the_limit = 0;
    for i in 1..last {
        let (before, applied, command) = (tr.applied[i - 1], tr.applied[i], tr.command[i]);
        let slew = rate * (tr.t[i] - tr.t[i - 1]);
        let rounding = 1e-14;
        if (command - before).abs() <= slew {
            assert!(
                (applied - command).abs() < rounding,
                "t = {}: {applied} vs the command {command}",
                tr.t[i]
            );
        } else {
            let expected = before + slew * (command - before).signum();
            assert!(
                (applied - expected).abs() < rounding,
                "t = {}: {applied} vs {expected} at the limit",
                tr.t[i]
            );
            at_the_limit += 1;
        }
    }
    assert!(
        at_the_limit >= ramp_steps - 1,
        "{at_the_limit} steps at the limit"
    );
}

/// The appendage test reports its two families and a stiff appendage behaves like a rigid
/// body of mass m + m0 (the controllers see a heavier plant).
#[test]
fn appendage_families_and_the_stiff_limit() {
    let config = SimConfig::new(1e-3, 200.0).unwrap();
    let study = TestId::Appendage
        .study(vec![law(ControllerId::Pd)])
        .config(config)
        .values(&[400.0])
        .m0(&[0.2, 0.5])
        .build()
        .unwrap();
    let result = Runner::new(&study).run();
    let points = &result.controllers[0].points;
    assert_eq!(points.len(), 2);
    let mass = TestId::Mass
        .study(vec![law(ControllerId::Pd)])
        .config(config)
        .values(&[1.2])
        .build()
        .unwrap();
    let rigid = Runner::new(&mass).run().controllers[0].points[0]
        .nast
        .unwrap();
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
                .study(ids.iter().map(|&id| law(id)).collect())
                .config(config)
                .values(values)
                .build()
                .unwrap();
            Runner::new(&study).run()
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
