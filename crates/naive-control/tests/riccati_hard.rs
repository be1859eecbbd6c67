//! The Riccati solver against scipy on hard equations: a 6-state random system with
//! ‖X‖ ≈ 1.8e6, a 5-state system in units six decades apart, and 36 seeded random systems
//! of sizes 2..8 (plain, with large solutions, badly scaled).
//!
//! `tests/data/care-references.json` is made by `scripts/care-references.py`: for each
//! equation the data as exact doubles, the stabilizing solution from Newton–Kleinman
//! iteration in mpmath at 50 digits (started from scipy's solution, rounded to doubles), and
//! the relative Frobenius error of scipy 1.17's `solve_continuous_are` from that reference.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use naive_control::control::riccati::{care_residual, solve_care};
use nalgebra::DMatrix;
use serde::Deserialize;

#[derive(Deserialize)]
struct Case {
    name: String,
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    b: Vec<Vec<f64>>,
    #[serde(rename = "Q")]
    q: Vec<Vec<f64>>,
    #[serde(rename = "R")]
    r: Vec<Vec<f64>>,
    #[serde(rename = "X")]
    x: Vec<Vec<f64>>,
    scipy_error: f64,
}

#[derive(Deserialize)]
struct References {
    cases: Vec<Case>,
}

fn matrix(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// The solver's relative Frobenius error from the reference on every case, in order.
fn errors() -> Vec<(String, f64, f64)> {
    let refs: References =
        serde_json::from_str(include_str!("data/care-references.json")).expect("reference data");
    refs.cases
        .iter()
        .map(|c| {
            let (a, b, q, r, x) = (
                matrix(&c.a),
                matrix(&c.b),
                matrix(&c.q),
                matrix(&c.r),
                matrix(&c.x),
            );
            let p = solve_care(&a, &b, &q, &r).unwrap_or_else(|e| panic!("{}: {e}", c.name));
            assert!(care_residual(&a, &b, &q, &r, &p) < 1e-9, "{}", c.name);
            let error = (&p - &x).norm() / x.norm();
            (c.name.clone(), error, c.scipy_error)
        })
        .collect()
}

/// Runs `errors` on its own thread and fails if it takes longer than `limit`.
fn errors_within(limit: Duration) -> Vec<(String, f64, f64)> {
    let (send, receive) = mpsc::channel();
    let start = Instant::now();
    let worker = std::thread::spawn(move || send.send(errors()));
    match receive.recv_timeout(limit) {
        Ok(errors) => {
            println!("38 solves in {:.1} ms", start.elapsed().as_secs_f64() * 1e3);
            errors
        }
        Err(_) => match worker.join() {
            Err(panic) => std::panic::resume_unwind(panic),
            Ok(_) => panic!("the solves took longer than {limit:?}"),
        },
    }
}

#[test]
fn never_ten_times_less_accurate_than_scipy() {
    let errors = errors_within(Duration::from_secs(20));
    assert_eq!(errors.len(), 38);
    let mut failures = Vec::new();
    for (name, error, scipy) in &errors {
        println!("{name}: error {error:.1e}, scipy {scipy:.1e}");
        if *error > 10.0 * scipy {
            failures.push(format!("{name}: {error:.1e} against scipy's {scipy:.1e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_two_hard_cases_are_solved_as_accurately_as_scipy() {
    // The random 6-state system with ‖X‖ ≈ 1.8e6, then the badly scaled 5-state one.
    let errors = errors_within(Duration::from_secs(20));
    for (name, error, scipy) in &errors[..2] {
        println!("{name}: error {error:.1e}, scipy {scipy:.1e}");
        assert!(
            error <= scipy,
            "{name}: {error:.1e} against scipy's {scipy:.1e}"
        );
    }
}

#[test]
fn every_reference_is_reached_to_rounding_level() {
    // The reference is the exact solution rounded to doubles, so an error of a few ε is
    // all that rounding explains.
    for (name, error, _) in errors_within(Duration::from_secs(20)) {
        assert!(error < 16.0 * f64::EPSILON, "{name}: error {error:.1e}");
    }
}
