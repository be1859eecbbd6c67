//! Wall time of the stabilization suite and of the disturbance and command tests, each against
//! its time budget: every test on its default grid, 20 initial conditions (one run from rest
//! for the command tests), default settings. One timed pass per test (a pass takes seconds, so
//! criterion's ten samples would take many minutes); prints seconds per test, steps, ns per
//! step and the total. The steps are every run's, those of mirrored runs (see
//! `experiment::mirror`) included, which are not simulated: for the tests whose loops are odd
//! the steps simulated are half of those shown.
//!
//! `cargo bench -p naive-control --bench suite [-- stabilization | responses]`

use naive_control::control::ControllerId;
use naive_control::engine::AnyController;
use naive_control::experiment::suite::TestId;
use naive_control::experiment::Runner;
use naive_control::sim::SimConfig;
use std::time::Instant;

/// Time each of `tests` for `controllers`; prints a line per test and the total.
fn time_tests(tests: &[TestId], controllers: &[AnyController], label: &str, budget: &str) {
    let config = SimConfig::default();
    let mut total = 0.0;
    let mut total_steps = 0u64;
    println!(
        "{:<16} {:>8} {:>12} {:>9}",
        "test", "wall (s)", "RK4 steps", "ns/step"
    );
    for &test in tests {
        let study = test
            .study(controllers.to_vec())
            .config(config)
            .build()
            .expect("default grids are valid");
        let start = Instant::now();
        let result = Runner::new(&study).run();
        let seconds = start.elapsed().as_secs_f64();
        let steps: u64 = result
            .controllers
            .iter()
            .flat_map(|c| &c.points)
            .flat_map(|p| &p.runs)
            .map(|r| r.steps)
            .sum();
        total += seconds;
        total_steps += steps;
        println!(
            "{:<16} {:>8.2} {:>12} {:>9.1}",
            test.as_str(),
            seconds,
            steps,
            seconds / steps as f64 * 1e9 * rayon::current_num_threads() as f64
        );
    }
    println!("{label:<16} {total:>8.2} {total_steps:>12}   ({budget}; ns/step is per core)");
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing: run only when
    // benchmarking.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    // `cargo bench --bench suite -- stabilization` (or `responses`) times one group only.
    let only = |group: &str| {
        let named: Vec<String> = std::env::args()
            .filter(|a| a == "stabilization" || a == "responses")
            .collect();
        named.is_empty() || named.iter().any(|a| a == group)
    };
    let controllers: Vec<_> = ControllerId::suite()
        .iter()
        .map(|id| id.build_nominal().expect("nominal tunings are valid"))
        .collect();
    if only("stabilization") {
        time_tests(TestId::ALL, &controllers, "all", "budget 20 s on 2 cores");
    }
    if !only("responses") {
        return;
    }

    // Every suite controller with and without its integral version (its own, or the ad hoc
    // integrator of Fig. 9), as Table 3 runs them.
    let mut with_integrals = controllers.clone();
    for &id in ControllerId::suite() {
        with_integrals.push(
            naive_control::report::table3::integral_version(id).expect("integral versions build"),
        );
    }
    time_tests(
        TestId::RESPONSE,
        &with_integrals,
        "responses",
        "budget 10 s on 2 cores",
    );
}
