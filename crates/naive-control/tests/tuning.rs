//! The tuner on the real objective: deterministic for a seed at any thread count, never worse
//! than its starting point, and its reported NAST is the nominal study's.

use naive_control::control::ControllerId;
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

#[test]
fn the_search_value_is_the_reported_nast_and_beats_the_papers_homogeneous() {
    let result = tune(&request(ControllerId::Homogeneous, 100, 1), &|| {}).unwrap();
    let (paper, tuned) = (result.baseline_nast.unwrap(), result.nast.unwrap());
    assert!(tuned < paper, "tuned {tuned} vs paper {paper}");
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

#[test]
fn a_budget_too_small_for_the_space_is_refused() {
    assert!(tune(&request(ControllerId::Pd, 5, 0), &|| {}).is_err());
}

/// Table 3's ad hoc integrator gain of the discontinuous sliding mode (the cheapest of the five
/// laws to tune) is what its recorded command finds, bit for bit, and does what the objective
/// asks: every nominal run settles, and the worst steady-state error over the disturbance steps
/// is smaller than with the uniform gain the search starts from.
#[test]
fn a_tuned_ad_hoc_gain_is_what_its_command_finds() {
    use naive_control::report::table3::{ad_hoc_gain, AD_HOC_GAIN};
    use naive_control::sim::SimConfig;
    use naive_control::tuning::integrator::{tune_gain, GainRequest, DEFAULT_GAIN_BUDGET};
    let id = ControllerId::DiscontinuousSlidingMode;
    let request = GainRequest {
        law: id.build_nominal().unwrap(),
        start: AD_HOC_GAIN,
        budget: DEFAULT_GAIN_BUDGET,
        seed: 0,
        config: SimConfig::default(),
    };
    let result = tune_gain(&request, &|| {}).unwrap();
    assert_eq!(result.gain, ad_hoc_gain(id));
    assert!(result.feasible);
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
}

/// `homogeneous-3` as tuned for NAST alone chatters; tuned from the same start with a bound on
/// the chattering rate, the search keeps within it and still settles faster than the start.
#[test]
fn a_chattering_bound_is_kept_by_the_tuning() {
    use naive_control::experiment::{run_study, Study};
    use naive_control::sim::SimConfig;
    let id = ControllerId::Homogeneous3;
    let nominal = Study::nominal(vec![id.build_nominal().unwrap()], SimConfig::default());
    let unbounded = run_study(&nominal).controllers[0].points[0].max_chattering;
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
