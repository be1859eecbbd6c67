//! Where the stabilization suite spends its RK4 steps: per test and controller, the steps of
//! settled runs (split into before and after the AST), of runs that never settled, and of
//! diverged runs, with the wall time of each test.
//!
//! `cargo run --release -p naive-control --example suite_profile [test ...] [controller ...]`

use naive_control::control::ControllerId;
use naive_control::experiment::suite::TestId;
use naive_control::experiment::Runner;
use naive_control::report::table3::integral_version;
use naive_control::sim::SimConfig;
use std::time::Instant;

fn main() {
    let wanted: Vec<String> = std::env::args().skip(1).collect();
    let mut controllers: Vec<_> = ControllerId::suite()
        .iter()
        .map(|id| id.build_nominal().expect("nominal tunings are valid"))
        .collect();
    // The response tests also run every law's integral version (Table 3's last column).
    let integral_versions: Vec<_> = ControllerId::suite()
        .iter()
        .map(|&id| integral_version(id).expect("integral versions build"))
        .collect();
    let config = SimConfig::default();
    let steps_per_second = 1.0 / config.dt;
    println!(
        "{:<11} {:<16} {:>6} {:>10} {:>10} {:>10} {:>10} {:>7}",
        "test", "controller", "wall", "settled<", "settled>", "unsettled", "diverged", "ns/step"
    );
    let every_test = TestId::ALL.iter().chain(TestId::RESPONSE);
    for &test in every_test.clone() {
        let test_named = wanted.iter().any(|w| w == test.as_str());
        let tests_named = every_test
            .clone()
            .any(|t| wanted.iter().any(|w| w == t.as_str()));
        if tests_named && !test_named {
            continue;
        }
        if TestId::RESPONSE.contains(&test) && controllers.len() == ControllerId::suite().len() {
            controllers.extend(integral_versions.iter().cloned());
        }
        let mut totals = [0u64; 4];
        let mut wall = 0.0;
        let controllers_named = controllers
            .iter()
            .any(|c| wanted.iter().any(|w| w == c.name()));
        for controller in controllers
            .iter()
            .filter(|c| !controllers_named || wanted.iter().any(|w| w == c.name()))
        {
            let study = test
                .study(vec![controller.clone()])
                .config(config)
                .build()
                .expect("default grids are valid");
            let start = Instant::now();
            let result = Runner::new(&study).run();
            let seconds = start.elapsed().as_secs_f64();
            wall += seconds;
            let c = &result.controllers[0];
            let mut sums = [0u64; 4];
            for run in c.points.iter().flat_map(|p| &p.runs) {
                match (run.outcome.name(), run.ast) {
                    ("settled", Some(ast)) => {
                        let before = ((ast * steps_per_second) as u64).min(run.steps);
                        sums[0] += before;
                        sums[1] += run.steps - before;
                    }
                    ("diverged", _) => sums[3] += run.steps,
                    _ => sums[2] += run.steps,
                }
            }
            for (t, s) in totals.iter_mut().zip(sums) {
                *t += s;
            }
            let all: u64 = sums.iter().sum();
            println!(
                "{:<11} {:<16} {:>6.2} {:>10} {:>10} {:>10} {:>10} {:>7.1}",
                test.as_str(),
                match c.integrator {
                    Some(gain) => format!("{}+I{gain}", c.id),
                    None => c.id.to_string(),
                },
                seconds,
                sums[0],
                sums[1],
                sums[2],
                sums[3],
                seconds * 2e9 / all as f64
            );
        }
        println!(
            "{:<11} {:<16} {:>6.2} {:>10} {:>10} {:>10} {:>10}",
            test.as_str(),
            "ALL",
            wall,
            totals[0],
            totals[1],
            totals[2],
            totals[3]
        );
    }
}
