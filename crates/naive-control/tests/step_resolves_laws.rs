//! The step must resolve the laws' own dynamics as it resolves the plant's (conventions §1.9):
//! a law whose fastest mode is known is refused before anything runs, a tuner's candidate that
//! fails the check scores as unusable, and a law whose rate is not known is refused when its
//! first run diverges at once while its states move faster than the step resolves.

use naive_control::control::{
    fastest_mode, Controller, ControllerId, Measurement, Sensing, StateSpaceMatrices,
};
use naive_control::engine::LawDefinition;
use naive_control::experiment::{check_run, Study};
use naive_control::params::{ParamSpec, Params};
use naive_control::sim::SimConfig;
use naive_control::tuning::{tune, TuneRequest};
use nalgebra::DMatrix;

fn config(dt: f64) -> SimConfig {
    SimConfig {
        dt,
        ..SimConfig::default()
    }
}

/// `fastest_mode` against closed forms: a companion matrix `[[0, 1], [−ω², −2ζω]]` has
/// `|λ| = ω` for `ζ < 1`, and a triangular matrix its diagonal; scaling keeps entries near the
/// ends of the floating-point range exact.
#[test]
fn fastest_mode_matches_closed_forms() {
    for (omega, zeta) in [(1.0, 0.5), (1e75, 0.7), (1e-150, 0.1), (3.0, 0.999)] {
        let m = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -omega * omega, -2.0 * zeta * omega]);
        let rate = fastest_mode(&m).unwrap();
        assert!((rate - omega).abs() <= 1e-12 * omega, "ω = {omega}: {rate}");
    }
    let triangular =
        DMatrix::from_row_slice(3, 3, &[-2.0, 5.0, 1.0, 0.0, -1000.0, 7.0, 0.0, 0.0, 3.0]);
    assert!((fastest_mode(&triangular).unwrap() - 1000.0).abs() < 1e-9);
    assert_eq!(fastest_mode(&DMatrix::zeros(0, 0)), Some(0.0));
    assert_eq!(
        fastest_mode(&DMatrix::from_row_slice(1, 1, &[f64::NAN])),
        None
    );
}

/// A first-order state-space law with its pole at `−p`: `xc' = −p xc + p q2`, `u = −q1 − xc`
/// (a PD whose velocity is filtered).
fn filtered_pd(pole: f64) -> LawDefinition {
    let matrices = StateSpaceMatrices::new(
        Sensing::FullState,
        vec![vec![-pole]],
        vec![vec![0.0, pole]],
        vec![vec![-1.0]],
        vec![vec![-1.0, 0.0]],
    )
    .unwrap();
    LawDefinition::state_space("fast-filter", &matrices, &|_| None).unwrap()
}

#[test]
fn a_state_space_law_faster_than_the_step_is_refused_before_it_runs() {
    let law = filtered_pd(1000.0).build_nominal().unwrap();
    let error = check_run(&law, &config(0.01)).unwrap_err().to_string();
    for part in ["fast-filter fastest mode = 1000", "try dt ≤ 0.0005 s"] {
        assert!(error.contains(part), "no '{part}' in: {error}");
    }
    let study = Study::nominal(vec![law.clone()], config(0.01));
    assert_eq!(study.work().unwrap_err().to_string(), error);
    // exactly at the bound, 1000·dt = 0.5, the step resolves it
    assert!(check_run(&law, &config(5e-4)).is_ok());
    // the same law with its pole at −20 runs at dt = 0.01
    let slow = filtered_pd(20.0).build_nominal().unwrap();
    assert!(Study::nominal(vec![slow], config(0.01)).work().is_ok());
}

#[test]
fn an_lqg_observer_faster_than_the_step_is_refused() {
    let id = ControllerId::LqgOutput;
    let mut params = id.nominal_params();
    params.set("v", 1e-300).unwrap();
    let law = id.build(&params).unwrap();
    let error = check_run(&law, &config(1e-3)).unwrap_err().to_string();
    assert!(error.contains("lqg-of fastest mode"), "{error}");
    // Kalman gain of the double integrator with C = [1 0]: L = [√2 (w/v)^¼, √(w/v)], so the
    // observer's poles have |λ| = (w/v)^¼
    let observer = (15.0_f64 / 1e-300).powf(0.25);
    let rate = law.law().fastest_rate().unwrap();
    assert!(rate >= observer * (1.0 - 1e-9), "{rate} < {observer}");
    // every built-in law passes at its nominal parameters and the default step
    for &id in ControllerId::ALL {
        let law = id.build_nominal().unwrap();
        check_run(&law, &SimConfig::default()).unwrap_or_else(|e| panic!("{id}: {e}"));
    }
}

/// The corners of the LQG laws' search ranges: the output-feedback designs stay within the
/// default step everywhere; the full-state designs, whose observer measures the velocity too,
/// reach about `√(w/v)` = 1000 rad/s at `w = 1000`, `v = 0.001`, which the tuner's search
/// scores as unusable at the default step.
#[test]
fn the_tuners_search_ranges_against_the_default_step() {
    for id in [
        ControllerId::LqgFullState,
        ControllerId::LqgOutput,
        ControllerId::LqgFullStateIntegral,
        ControllerId::LqgOutputIntegral,
    ] {
        let full_state = matches!(
            id,
            ControllerId::LqgFullState | ControllerId::LqgFullStateIntegral
        );
        let specs: Vec<&ParamSpec> = id
            .param_specs()
            .iter()
            .filter(|s| s.search.is_some())
            .collect();
        let mut refused = 0;
        for corner in 0..(1_u32 << specs.len()) {
            let mut params = id.nominal_params();
            for (k, spec) in specs.iter().enumerate() {
                let range = spec.search.unwrap();
                let value = if corner >> k & 1 == 1 {
                    range.hi
                } else {
                    range.lo
                };
                params.set(spec.name, value).unwrap();
            }
            let Ok(law) = id.build(&params) else {
                continue;
            };
            let fast = params.get("w") / params.get("v") >= 1e6;
            match check_run(&law, &SimConfig::default()) {
                Ok(_) => assert!(!(full_state && fast), "{id} at {params:?}"),
                Err(e) => {
                    assert!(full_state && fast, "{id} at {params:?}: {e}");
                    let rate = law.law().fastest_rate().unwrap();
                    assert!(rate >= 1000.0 * (1.0 - 1e-9), "{id}: {rate}");
                    refused += 1;
                }
            }
        }
        if full_state {
            assert!(refused > 0, "{id}");
        }
    }
}

/// At a coarse step the tuner's range of `v` holds candidates the step cannot resolve: they
/// score as unusable and the tuning ends with a law the step resolves.
#[test]
fn a_candidate_the_step_cannot_resolve_scores_as_unusable() {
    let id = ControllerId::LqgOutput;
    let coarse = config(0.05);
    let mut fastest = id.nominal_params();
    fastest.set("v", 0.001).unwrap();
    assert!(check_run(&id.build(&fastest).unwrap(), &coarse).is_err());
    let request = TuneRequest {
        free: Some(vec!["v".into()]),
        budget: 12,
        config: coarse,
        ..TuneRequest::new(id)
    };
    let started = std::time::Instant::now();
    let result = tune(&request, &|| {}).unwrap();
    assert!(started.elapsed().as_secs() < 60, "{:?}", started.elapsed());
    let mut tuned = id.nominal_params();
    tuned.set("v", result.params.get("v").unwrap()).unwrap();
    assert!(check_run(&id.build(&tuned).unwrap(), &coarse).is_ok());
}

/// `xc' = −1000 xc + 1000 q2`, `u = −q1 − xc`, with no rate declared.
#[derive(Clone)]
struct UndeclaredFilter;

impl Controller for UndeclaredFilter {
    type State = [f64; 1];

    fn evaluate(&self, _tau: f64, xc: &[f64; 1], y: &Measurement) -> (f64, [f64; 1]) {
        (-y.q1() - xc[0], [-1000.0 * xc[0] + 1000.0 * y.q2()])
    }
}

fn undeclared(_: &Params) -> Result<UndeclaredFilter, naive_control::error::ConfigError> {
    Ok(UndeclaredFilter)
}

#[test]
fn a_law_of_unknown_rate_that_diverges_at_once_is_refused_naming_the_step() {
    let law = LawDefinition::new("undeclared", &[], undeclared)
        .unwrap()
        .build_nominal()
        .unwrap();
    // nothing is known in advance
    assert!(check_run(&law, &config(0.01)).is_ok());
    let error = Study::nominal(vec![law.clone()], config(0.01))
        .work()
        .unwrap_err()
        .to_string();
    for part in [
        "the step does not resolve this loop",
        "at its start, more than 50 for dt = 0.01 s",
        "try dt ≤ 0.000499 s",
    ] {
        assert!(error.contains(part), "no '{part}' in: {error}");
    }
    // at dt = 1e-3, |λ|·dt = 1 is inside RK4's stability region: the runs do not diverge at
    // once, and the study is the law's to report
    assert!(Study::nominal(vec![law], config(1e-3)).work().is_ok());
}
