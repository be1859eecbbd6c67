//! Wall time of the margins (conventions §8.1) of the eleven controllers of Table 2 over every
//! one-parameter stabilization test, against the budget of 60 s on two cores: one timed pass
//! per controller (a pass takes seconds, so criterion's ten samples would take many minutes),
//! then the total. Prints the conditions each controller's searches simulated.
//!
//! `cargo bench -p naive-control --bench robustness`

use naive_control::control::ControllerId;
use naive_control::experiment::initial_conditions;
use naive_control::experiment::suite::TestId;
use naive_control::plant::PlantModel;
use naive_control::robustness::{margin_sides, MarginSetting, MarginsResult, Tolerance};
use naive_control::sim::SimConfig;
use std::time::Instant;

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing: run only when
    // benchmarking.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let config = SimConfig::default();
    let base = PlantModel::default();
    let initial = initial_conditions();
    let setting = MarginSetting {
        base: &base,
        config: &config,
        initial: &initial,
        seed: 0,
        tolerance: Tolerance::default(),
    };
    let sides = margin_sides(&TestId::DEFAULT_APPENDAGE_MASSES, config.horizon);
    println!("{:<16} {:>8} {:>8}", "controller", "wall (s)", "probes");
    let mut total = 0.0;
    for &id in ControllerId::suite() {
        let law = vec![id.build_nominal().expect("nominal tunings are valid")];
        let start = Instant::now();
        let result = MarginsResult::find(&law, &sides, &setting, &|| {});
        let seconds = start.elapsed().as_secs_f64();
        total += seconds;
        let probes: usize = result.controllers[0].margins.iter().map(|m| m.probes).sum();
        println!("{:<16} {seconds:>8.2} {probes:>8}", id.as_str());
    }
    println!(
        "{:<16} {total:>8.2}          (budget 60 s on 2 cores; {} sides each)",
        "all",
        sides.len()
    );
}
