//! Mirror pairs: a run that a study mirrors instead of simulating must be, bit for bit, the
//! run that would have been simulated — for every law (and the ad hoc integrator), under every
//! stabilization condition that keeps the loop odd, and never where it does not.

use naive_control::control::ControllerId;
use naive_control::engine::AnyController;
use naive_control::experiment::mirror::{is_odd_loop, mirror_plan, Oddness};
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{initial_conditions, Condition, Runner};
use naive_control::sim::{RunResult, SimConfig};
use rayon::prelude::*;

fn every_law() -> Vec<AnyController> {
    let mut laws: Vec<AnyController> = ControllerId::ALL
        .iter()
        .map(|id| id.build_nominal().unwrap())
        .collect();
    for id in [ControllerId::MinimumTime, ControllerId::TrapDoor] {
        laws.push(id.build_nominal().unwrap().with_integrator(0.05).unwrap());
    }
    laws
}

/// Each run simulated on its own (no mirroring happens below a batch).
fn simulated_one_by_one(
    condition: &Condition,
    law: &AnyController,
    config: &SimConfig,
) -> Vec<RunResult> {
    initial_conditions()
        .iter()
        .enumerate()
        .map(|(i, &x0)| {
            Runner::condition(condition, law, config)
                .stream(i as u64)
                .run(x0)
        })
        .collect()
}

#[test]
fn mirrored_runs_are_the_runs_simulated() {
    // Oddness is a property of each operation, not of the horizon: a short one suffices, long
    // enough for restarts, chattering and the delayed and flexible loops' transients.
    let config = SimConfig::new(2e-3, 30.0).unwrap();
    let mut conditions = vec![Condition::nominal()];
    for &test in TestId::ALL {
        if test == TestId::Noise {
            continue;
        }
        let grid = test.default_grid();
        let value = grid.last().copied();
        conditions.push(test.condition(value).build().unwrap());
    }
    let laws = every_law();
    let cases: Vec<(usize, usize)> = (0..laws.len())
        .flat_map(|l| (0..conditions.len()).map(move |c| (l, c)))
        .collect();
    cases.par_iter().for_each(|&(l, c)| {
        let (law, condition) = (&laws[l], &conditions[c]);
        assert!(is_odd_loop(law, &condition.plant, &condition.env));
        let batch = Runner::condition(condition, law, &config)
            .serial()
            .batch(&initial_conditions());
        let one_by_one = simulated_one_by_one(condition, law, &config);
        assert_eq!(batch, one_by_one, "{} under {:?}", law.name(), condition);
    });
}

#[test]
fn noise_disturbances_and_references_are_never_mirrored() {
    let law = ControllerId::Pd.build_nominal().unwrap();
    for test in [
        TestId::Noise,
        TestId::DisturbanceStep,
        TestId::DisturbanceSine,
        TestId::CommandSine,
    ] {
        let value = test.default_grid().first().copied();
        let condition = test.condition(value).build().unwrap();
        assert!(
            !is_odd_loop(&law, &condition.plant, &condition.env),
            "{test}"
        );
        let config = SimConfig::new(1e-3, 20.0).unwrap();
        let batch = Runner::condition(&condition, &law, &config)
            .serial()
            .batch(&initial_conditions());
        assert_eq!(
            batch,
            simulated_one_by_one(&condition, &law, &config),
            "{test}"
        );
    }
    // The plan itself pairs the study's circle: the second half mirrors the first.
    let plan = mirror_plan(&initial_conditions(), Oddness::Odd);
    assert!(plan[..10].iter().all(Option::is_none));
    assert!((10..20).all(|k| plan[k] == Some(k - 10)));
}

/// A study simulates the first run of each mirror pair in lane groups across threads and fills
/// in the other: every record must be the run simulated on its own, in the study's order.
#[test]
fn a_study_puts_mirrored_runs_where_they_belong() {
    let config = SimConfig::new(1e-3, 60.0).unwrap();
    let laws: Vec<AnyController> = [ControllerId::Pd, ControllerId::Homogeneous]
        .iter()
        .map(|id| id.build_nominal().unwrap())
        .collect();
    let study = TestId::Mass
        .study(laws.clone())
        .config(config)
        .values(&[0.5, 2.0])
        .build()
        .unwrap();
    let result = Runner::new(&study).run();
    for (law, controller) in laws.iter().zip(&result.controllers) {
        for (condition, point) in study.conditions.iter().zip(&controller.points) {
            let one_by_one = simulated_one_by_one(condition, law, &config);
            assert_eq!(point.runs.len(), 20);
            for (record, run) in point.runs.iter().zip(&one_by_one) {
                assert_eq!((record.q10, record.q20), (run.q10, run.q20));
                assert_eq!(record.ast, run.ast(), "{}", law.name());
                assert_eq!(record.energy, run.energy);
                assert_eq!(record.steps, run.steps);
                assert_eq!(record.chattering, run.chattering);
            }
        }
    }
}
