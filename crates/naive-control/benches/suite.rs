//! Wall time of the stabilization suite (issue 3's budget) and of the disturbance and command
//! tests (issue 5's): every stabilization test on its
//! default grid, the suite's controllers, 20 initial conditions, default settings. One timed
//! pass per test (a pass takes seconds, so criterion's ten samples would take many minutes);
//! prints seconds per test, steps, ns per step and the total.
//!
//! `cargo bench -p naive-control --bench suite`

use naive_control::control::ControllerId;
use naive_control::experiment::run_study;
use naive_control::experiment::suite::TestId;
use naive_control::sim::SimConfig;
use std::time::Instant;

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing: run only when
    // benchmarking.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let controllers: Vec<_> = ControllerId::SUITE
        .iter()
        .map(|id| id.build_nominal().expect("nominal tunings are valid"))
        .collect();
    let config = SimConfig::default();
    let mut total = 0.0;
    let mut total_steps = 0u64;
    println!(
        "{:<12} {:>8} {:>12} {:>9}",
        "test", "wall (s)", "RK4 steps", "ns/step"
    );
    for &test in TestId::ALL {
        let study = test
            .study(controllers.clone(), config, None, None, 0)
            .expect("default grids are valid");
        let start = Instant::now();
        let result = run_study(&study);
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
            "{:<12} {:>8.2} {:>12} {:>9.1}",
            test.as_str(),
            seconds,
            steps,
            seconds / steps as f64 * 1e9 * rayon::current_num_threads() as f64
        );
    }
    println!(
        "{:<12} {:>8.2} {:>12}   (budget 20 s on 2 cores; ns/step is per core)",
        "all", total, total_steps
    );

    // Issue 5: the disturbance and command tests, every suite controller with and without its
    // integral version (its own, or the ad hoc integrator of Fig. 9).
    let mut with_integrals = controllers.clone();
    for &id in ControllerId::SUITE {
        with_integrals.push(
            naive_control::report::table3::integral_version(id).expect("integral versions build"),
        );
    }
    let mut total = 0.0;
    let mut total_steps = 0u64;
    for &test in TestId::RESPONSE {
        let study = test
            .study(with_integrals.clone(), config, None, None, 0)
            .expect("default grids are valid");
        let start = Instant::now();
        let result = run_study(&study);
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
    println!(
        "{:<16} {:>8.2} {:>12}   (budget 10 s on 2 cores)",
        "responses", total, total_steps
    );
}
