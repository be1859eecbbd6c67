//! Invariants that hold for every controller, start and tuning: the plant's unit saturation,
//! the sign and size of the energy, determinism across threads, parameter validation.

use naive_control::control::ControllerId;
use naive_control::engine::AnyController;
use naive_control::error::ConfigError;
use naive_control::experiment::{Condition, Runner, Study};
use naive_control::plant::{DoubleIntegrator, PlantModel};
use naive_control::sim::{Outcome, SimConfig, TrajectoryRecorder};
use proptest::prelude::*;

/// The nominal tuning of `id` with each real parameter scaled by `factors[i]` and each integer
/// parameter set to `integers[i]`; a value its range refuses keeps its nominal value, and a
/// combination the law refuses as a whole (e.g. the nested saturation's `ε < u_max/2`) falls
/// back to the nominal tuning. Returns the controller and whether it was perturbed.
fn perturbed(
    id: ControllerId,
    factors: &[f64],
    integers: &[u8],
    pure_sign: bool,
) -> (AnyController, bool) {
    let mut params = id.nominal_params();
    for (i, spec) in id.param_specs().iter().enumerate() {
        let value = if spec.integer {
            f64::from(integers[i])
        } else {
            spec.nominal * factors[i]
        };
        if let Err(e) = params.set(spec.name, value) {
            assert!(
                matches!(e, ConfigError::OutOfRange { .. }),
                "{id}.{}: {e}",
                spec.name
            );
        }
    }
    if pure_sign && id == ControllerId::MinimumTime {
        params.set("slope", 0.0).unwrap();
    }
    match id.build(&params) {
        Ok(c) => (c, true),
        Err(e) => {
            assert!(
                matches!(
                    e,
                    ConfigError::OutOfRange { .. } | ConfigError::Design { .. }
                ),
                "{id}: {e}"
            );
            (id.build_nominal().unwrap(), false)
        }
    }
}

proptest! {
    // 24 cases keep the file at a few seconds in release; failures print their inputs (no
    // regression file is written next to the sources).
    #![proptest_config(ProptestConfig {
        cases: 24,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Whatever the law asks for, the plant only ever receives `sat₁(u)`: the recorded applied
    /// input is the clipped command and never leaves [−1, 1]; the body's velocity cannot
    /// change faster than a unit force allows (`|Δq2| ≤ h/m` over a step of the pure double
    /// integrator); the peak applied input is at most 1; a settled run's energy
    /// `∫₀^AST sat(u)² dt` lies in `[0, AST]`.
    #[test]
    fn applied_input_is_saturated_and_energy_is_bounded(
        q1 in -6.0..6.0_f64,
        q2 in -6.0..6.0_f64,
        factors in prop::collection::vec(0.7..1.4_f64, 7),
        integers in prop::collection::vec(0u8..=1, 7),
        pure_sign in any::<bool>(),
        mass in 0.25..2.0_f64,
    ) {
        let plant = DoubleIntegrator::with_mass(mass).unwrap();
        // A generous circle so that many short runs settle and report an energy.
        let config = SimConfig {
            settle_radius: 0.5,
            late_fraction: 1.0,
            ..SimConfig::new(1e-3, 20.0).unwrap()
        };
        let mut perturbed_count = 0;
        for &id in ControllerId::ALL {
            let (law, was_perturbed) = perturbed(id, &factors, &integers, pure_sign);
            perturbed_count += usize::from(was_perturbed);
            let mut recorder = TrajectoryRecorder::new(1, 20_002);
            let condition = Condition::on(PlantModel::Rigid(plant));
            let run = Runner::condition(&condition, &law, &config).record([q1, q2], &mut recorder);
            let tr = recorder.finish();

            let diverged = matches!(run.outcome, Outcome::Diverged { .. });
            // One sample per step, plus the final state unless the run diverged.
            let step_samples = run.steps as usize;
            prop_assert_eq!(tr.len(), step_samples + usize::from(!diverged), "{}", id);

            for i in 0..tr.len() {
                let (u, applied) = (tr.command[i], tr.applied[i]);
                if !u.is_finite() {
                    // A poisoned command ends the run as diverged at that very step.
                    prop_assert!(diverged && i + 1 == tr.len(), "{} t = {}: u = {}", id, tr.t[i], u);
                    continue;
                }
                prop_assert!((-1.0..=1.0).contains(&applied), "{} t = {}: applied {}", id, tr.t[i], applied);
                prop_assert_eq!(applied, u.clamp(-1.0, 1.0), "{} t = {}", id, tr.t[i]);
            }
            for i in 1..tr.len() {
                let h = tr.t[i] - tr.t[i - 1];
                let dv = (tr.body[i][1] - tr.body[i - 1][1]).abs();
                prop_assert!(
                    dv <= h / mass * (1.0 + 1e-9) + 1e-12,
                    "{} t = {}: |Δq2| = {} over h = {} with m = {}", id, tr.t[i], dv, h, mass
                );
            }

            let peak = tr.applied[..step_samples]
                .iter()
                .fold(0.0_f64, |m, a| m.max(a.abs()));
            prop_assert!(run.peak_applied <= 1.0, "{}: peak {}", id, run.peak_applied);
            prop_assert_eq!(run.peak_applied, peak, "{}", id);
            prop_assert!(run.peak_command >= run.peak_applied, "{}", id);

            match (run.outcome, run.energy) {
                (Outcome::Settled { at }, Some(energy)) => {
                    prop_assert!(energy >= 0.0, "{}: energy {}", id, energy);
                    prop_assert!(energy <= at * (1.0 + 1e-9), "{}: energy {} > AST {}", id, energy, at);
                }
                (Outcome::Settled { .. }, None) => prop_assert!(false, "{}: settled without an energy", id),
                (_, energy) => prop_assert_eq!(energy, None, "{}", id),
            }
        }
        // The perturbation reaches most controllers in every case.
        prop_assert!(perturbed_count >= 10, "only {} controllers perturbed", perturbed_count);
    }
}

/// A nominal study of a few laws of each kind (static, discontinuous, restarted, adaptive,
/// compensator) over a short horizon.
fn short_study() -> Study {
    let ids = [
        ControllerId::Pd,
        ControllerId::LqgOutput,
        ControllerId::MinimumTime,
        ControllerId::TrapDoor,
        ControllerId::MinimumEnergyClosedLoop,
        ControllerId::DiscontinuousSlidingMode,
        ControllerId::DirectAdaptive,
    ];
    let controllers = ids.iter().map(|id| id.build_nominal().unwrap()).collect();
    Study::nominal(controllers, SimConfig::new(1e-3, 40.0).unwrap())
}

#[test]
fn parallel_and_serial_studies_agree() {
    let study = short_study();
    let parallel = Runner::new(&study).run();
    let serial = Runner::new(&study).serial().run();
    assert_eq!(parallel, serial);
    // Something was measured: the comparison is not between two empty results.
    assert_eq!(parallel.controllers.len(), 7);
    let settled: usize = parallel
        .controllers
        .iter()
        .map(|c| c.points[0].settled)
        .sum();
    assert!(settled > 50, "{settled}");
}

#[test]
fn one_thread_and_two_threads_agree() {
    let study = short_study();
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| Runner::new(&study).run())
    };
    let one = on(1);
    let two = on(2);
    assert_eq!(one, two);
    // And both agree with a second pass on two threads (no hidden state between runs).
    assert_eq!(two, on(2));
}

/// The error for setting `name = value` on `id` and building it, if any.
fn refusal(id: ControllerId, settings: &[(&str, f64)]) -> Option<ConfigError> {
    let mut params = id.nominal_params();
    for &(name, value) in settings {
        if let Err(e) = params.set(name, value) {
            return Some(e);
        }
    }
    id.build(&params).err()
}

/// Asserts that the settings are refused as out of range, naming `qualified` with `value`.
fn assert_out_of_range(id: ControllerId, settings: &[(&str, f64)], qualified: &str, value: f64) {
    match refusal(id, settings) {
        Some(ConfigError::OutOfRange {
            name, value: got, ..
        }) => {
            assert_eq!(name.to_string(), qualified, "{settings:?}");
            assert_eq!(got, value, "{settings:?}");
        }
        other => panic!("{id} {settings:?}: expected OutOfRange for {qualified}, got {other:?}"),
    }
}

#[test]
fn out_of_range_parameters_are_refused_by_name() {
    use ControllerId::*;
    // Nested saturation: ε < u_max/2.
    assert_out_of_range(Saturation, &[("eps", 0.5)], "saturation.eps", 0.5);
    assert_out_of_range(Saturation, &[("eps", 0.7)], "saturation.eps", 0.7);
    assert_out_of_range(
        Saturation,
        &[("umax", 0.8), ("eps", 0.4)],
        "saturation.eps",
        0.4,
    );
    assert!(refusal(Saturation, &[("umax", 0.8), ("eps", 0.39)]).is_none());
    assert!(refusal(Saturation, &[("eps", 0.499)]).is_none());
    // Homogeneous: α ∈ (0, 1).
    for alpha in [0.0, 1.0, 1.5, -0.2] {
        assert_out_of_range(Homogeneous, &[("alpha", alpha)], "homogeneous.alpha", alpha);
    }
    assert!(refusal(Homogeneous, &[("alpha", 0.01)]).is_none());
    assert!(refusal(Homogeneous, &[("alpha", 0.99)]).is_none());
    // PD: positive gains.
    for k1 in [0.0, -1.0] {
        assert_out_of_range(Pd, &[("k1", k1)], "pd.k1", k1);
    }
    assert_out_of_range(Pd, &[("k2", 0.0)], "pd.k2", 0.0);
    // Non-finite values are never in range.
    assert!(matches!(
        refusal(Pd, &[("k1", f64::NAN)]),
        Some(ConfigError::OutOfRange { .. })
    ));
    assert_out_of_range(Pd, &[("k1", f64::INFINITY)], "pd.k1", f64::INFINITY);
    // Trap door: integers n, p.
    assert_out_of_range(TrapDoor, &[("n", 0.5)], "trap-door.n", 0.5);
    assert_out_of_range(TrapDoor, &[("p", 1.5)], "trap-door.p", 1.5);
    assert_out_of_range(TrapDoor, &[("n", -1.0)], "trap-door.n", -1.0);
    assert!(refusal(TrapDoor, &[("n", 1.0), ("p", 2.0)]).is_none());
    // Direct adaptive: [[λ1, λ12], [λ12, λ2]] positive definite, λ1 λ2 > λ12².
    // Nominal λ1 = 0.25, λ2 = 1: the boundary is |λ12| = 0.5.
    for l12 in [0.5, -0.5, 0.8] {
        assert_out_of_range(
            DirectAdaptive,
            &[("lambda12", l12)],
            "direct-adaptive.lambda12",
            l12,
        );
    }
    assert_out_of_range(
        DirectAdaptive,
        &[("lambda1", 0.04), ("lambda2", 4.0), ("lambda12", 0.4)],
        "direct-adaptive.lambda12",
        0.4,
    );
    assert!(refusal(DirectAdaptive, &[("lambda12", 0.49)]).is_none());
    assert!(refusal(DirectAdaptive, &[("lambda12", -0.49)]).is_none());
    // Minimum energy: t_f at least 0.05 s; universal: k(0) ≥ 1.
    assert_out_of_range(
        MinimumEnergyClosedLoop,
        &[("tf", 0.0)],
        "min-energy-cl.tf",
        0.0,
    );
    assert_out_of_range(Universal, &[("k0", 0.5)], "universal.k0", 0.5);
}

#[test]
fn unknown_parameter_names_are_refused() {
    for (id, name) in [
        (ControllerId::Pd, "k3"),
        (ControllerId::Pd, "K1"),
        (ControllerId::Saturation, "epsilon"),
        (ControllerId::TrapDoor, "k"),
        (ControllerId::Homogeneous, "m"),
        (ControllerId::Universal, ""),
    ] {
        let mut params = id.nominal_params();
        match params.set(name, 1.0) {
            Err(ConfigError::UnknownParameter {
                controller,
                name: got,
                known,
            }) => {
                assert_eq!(controller, id.as_str());
                assert_eq!(got, name);
                for spec in id.param_specs() {
                    assert!(known.contains(spec.name), "{known} lacks {}", spec.name);
                }
            }
            other => panic!("{id}.{name}: expected UnknownParameter, got {other:?}"),
        }
        // The refused override leaves the parameters untouched.
        assert_eq!(params, id.nominal_params());
    }
    // Every declared name is accepted at its nominal value.
    for &id in ControllerId::ALL {
        let mut params = id.nominal_params();
        for spec in id.param_specs() {
            params.set(spec.name, spec.nominal).unwrap();
        }
        id.build(&params).unwrap();
    }
}

/// A recorded run (a figure's) takes the general step loop, a study's run the loop compiled
/// for its environment: for every law, under the nominal environment, a driven one and a
/// non-ideal one, the two give the same result to the bit, with either recorder.
#[test]
fn recorded_runs_are_the_runs_of_a_study() {
    use naive_control::engine::PhasePathRecorder;
    use naive_control::experiment::suite::TestId;
    use naive_control::experiment::{Condition, Runner};
    let config = SimConfig::new(1e-3, 20.0).unwrap();
    let conditions = [
        (Condition::nominal(), [1.5, -0.5]),
        (
            TestId::Mass.condition(Some(1.6)).build().unwrap(),
            [-2.0, 1.0],
        ),
        (
            TestId::CommandStep.condition(None).build().unwrap(),
            [0.0, 0.0],
        ),
        (
            TestId::Delay.condition(Some(0.05)).build().unwrap(),
            [1.0, 1.0],
        ),
    ];
    for &id in ControllerId::ALL {
        let law = id.build_nominal().unwrap();
        for (condition, initial) in &conditions {
            let study_run = Runner::condition(condition, &law, &config)
                .stream(3)
                .run(*initial);
            let mut trajectory = TrajectoryRecorder::new(100, 1_000);
            let traced = Runner::condition(condition, &law, &config)
                .stream(3)
                .record(*initial, &mut trajectory);
            let mut path = PhasePathRecorder::new(0.05);
            let pathed = Runner::condition(condition, &law, &config)
                .stream(3)
                .record(*initial, &mut path);
            assert_eq!(traced, study_run, "{id} {:?}", condition.env);
            assert_eq!(pathed, study_run, "{id} {:?}", condition.env);
            assert!(!trajectory.finish().t.is_empty() && !path.finish().is_empty());
        }
    }
}
