//! The tuner on the real objective: deterministic for a seed at any thread count, never worse
//! than its starting point, and its reported NAST is the nominal study's.

use naive_control::control::ControllerId;
use naive_control::experiment::suite::TestId;
use naive_control::tuning::{tune, Objective, TuneRequest};

fn request(id: ControllerId, budget: usize, seed: u64) -> TuneRequest {
    TuneRequest {
        budget,
        seed,
        ..TuneRequest::new(id)
    }
}

#[test]
fn same_seed_gives_the_same_tuning_at_any_thread_count() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| tune(&request(ControllerId::Pd, 40, 5), &|| {}).unwrap())
    };
    let one = run(1);
    let three = run(3);
    assert_eq!(one, three);
    assert_eq!(one.evaluations, 40);
}

/// The baseline is the engine's own run of the nominal gains (the paper's tuning), not the
/// paper's Table 1 (`tests/paper_table1.rs` compares with that).
#[test]
fn the_search_value_is_the_reported_nast_and_beats_the_homogeneous_baseline() {
    let result = tune(&request(ControllerId::Homogeneous, 100, 1), &|| {}).unwrap();
    let (baseline, tuned) = (result.baseline_nast.unwrap(), result.nast.unwrap());
    assert!(tuned < baseline, "tuned {tuned} vs baseline {baseline}");
    // the search's cutoff gives runs up but never changes a settled run's AST
    assert_eq!(result.search_value, tuned);
    assert!(result.evaluations <= 100);
    assert_eq!(result.free, ["k1", "k2", "alpha"]);
}

#[test]
fn robust_tuning_never_loses_to_its_starting_point_on_its_objective() {
    let r = TuneRequest {
        objective: Objective::Robust,
        ..request(ControllerId::Pd, 30, 2)
    };
    let result = tune(&r, &|| {}).unwrap();
    let (before, after) = (
        result.baseline.robust_nast.unwrap(),
        result.tuned.robust_nast.unwrap(),
    );
    assert!(after <= before, "robust {after} vs {before}");
    assert_eq!(result.search_value, after);
    assert_eq!(result.tuned.robust_runs, 100);
}

/// The smallest budget is `8 + 2(d + 1)` evaluations (conventions §7.4): 14 for PD's two free
/// gains. One fewer is refused, naming the setting, the value and the bound; 14 is taken.
#[test]
fn a_budget_too_small_for_the_space_is_refused() {
    use naive_control::error::ConfigError;
    let free = 2;
    let smallest = 8 + 2 * (free + 1);
    for budget in [5, smallest - 1] {
        let refused = tune(&request(ControllerId::Pd, budget, 0), &|| {}).unwrap_err();
        assert_eq!(
            refused,
            ConfigError::OutOfRange {
                name: naive_control::error::Setting::Budget.into(),
                value: budget as f64,
                allowed: format!("at least {smallest} evaluations for {free} free parameters"),
            }
        );
    }
    assert!(naive_control::tuning::work(&request(ControllerId::Pd, smallest, 0)).is_ok());
}

/// The ad hoc integrator's gain of the discontinuous sliding mode (the cheapest of the five
/// laws to tune) does what the objective asks: every nominal run settles, and the worst
/// steady-state error over the disturbance steps is smaller than with the uniform gain the
/// search starts from. The figures reported for it are those of the studies themselves, as
/// `naive-control nominal --integrator K` and `naive-control sweep disturbance-step
/// --integrator K` run them.
#[test]
fn a_tuned_ad_hoc_gain_keeps_the_nominal_runs_and_lowers_the_worst_error() {
    use naive_control::experiment::{Runner, Study};
    use naive_control::report::table3::AD_HOC_GAIN;
    use naive_control::sim::SimConfig;
    use naive_control::tuning::integrator::{tune_gain, GainRequest, DEFAULT_GAIN_BUDGET};
    let id = ControllerId::DiscontinuousSlidingMode;
    let config = SimConfig::default();
    let request = GainRequest {
        law: id.build_nominal().unwrap(),
        start: AD_HOC_GAIN,
        budget: DEFAULT_GAIN_BUDGET,
        seed: 0,
        config,
    };
    let result = tune_gain(&request, &|| {}).unwrap();
    assert!(result.feasible);
    assert_eq!(result.tuned.gain, result.gain);
    assert_eq!(result.tuned.nominal_settled, 20);
    assert_eq!((result.tuned.runs, result.tuned.diverged), (60, 0));
    let (tuned, start) = (
        result.tuned.worst_error.unwrap(),
        result.baseline.worst_error.unwrap(),
    );
    assert!(
        tuned < start,
        "worst error {tuned} against {start} at k_I = {AD_HOC_GAIN}"
    );
    assert!(result.evaluations <= DEFAULT_GAIN_BUDGET);

    let with_gain = id
        .build_nominal()
        .unwrap()
        .with_integrator(result.gain)
        .unwrap();
    let nominal = Runner::new(&Study::nominal(vec![with_gain.clone()], config)).run();
    let point = &nominal.controllers[0].points[0];
    assert_eq!((point.settled, point.nast), (20, result.tuned.nominal_nast));
    let steps = TestId::DisturbanceStep
        .study(vec![with_gain])
        .config(config)
        .build()
        .unwrap();
    let swept = Runner::new(&steps).run();
    let points = &swept.controllers[0].points;
    assert_eq!(points.iter().map(|p| p.runs.len()).sum::<usize>(), 60);
    assert_eq!(points.iter().map(|p| p.diverged).sum::<usize>(), 0);
    let worst = points
        .iter()
        .map(|p| p.max_steady_state_error.unwrap())
        .fold(0.0, f64::max);
    assert_eq!(worst, tuned);
}

/// `homogeneous-3` as tuned for NAST alone chatters; tuned from the same start with a bound on
/// the chattering rate, the search keeps within it and still settles faster than the start.
#[test]
fn a_chattering_bound_is_kept_by_the_tuning() {
    use naive_control::experiment::{Runner, Study};
    use naive_control::sim::SimConfig;
    let id = ControllerId::Homogeneous3;
    let nominal = Study::nominal(vec![id.build_nominal().unwrap()], SimConfig::default());
    let unbounded = Runner::new(&nominal).run().controllers[0].points[0].max_chattering;
    let bound = 10.0;
    assert!(
        unbounded > bound,
        "the NAST-only tuning chatters at {unbounded}/s"
    );
    let mut base = id.nominal_params();
    for (name, value) in [("k1", 0.2), ("k2", 1.0), ("k3", 1.5), ("alpha", 0.8)] {
        base.set(name, value).unwrap();
    }
    let result = tune(
        &TuneRequest {
            base,
            max_chattering: Some(bound),
            ..request(id, 30, 0)
        },
        &|| {},
    )
    .unwrap();
    assert!(
        result.tuned.chattering <= bound,
        "{}",
        result.tuned.chattering
    );
    assert_eq!(result.tuned.settled, 20);
    assert!(result.nast.unwrap() <= result.baseline_nast.unwrap());
    assert_eq!(result.max_chattering, Some(bound));
}
