//! Wall time of the margins (conventions §8.1) of the eleven controllers of Table 2 over every
//! one-parameter stabilization test, against the budget of 60 s on two cores: one timed pass
//! per controller (a pass takes seconds, so criterion's ten samples would take many minutes),
//! their sum, then every controller at once, as the command runs them: the budgeted figure.
//! Prints the probes each controller's searches took.
//!
//! First, the Monte Carlo throughput for PD (budget: at least 50 samples/s on 2 cores): 2000
//! samples of the true mass (log-uniform on [0.5, 2]) and the delay (uniform on [0.01, 0.3]),
//! 20 initial conditions each, early stop on.
//!
//! `cargo bench -p naive-control --bench robustness`

use naive_control::control::ControllerId;
use naive_control::experiment::initial_conditions;
use naive_control::experiment::suite::TestId;
use naive_control::plant::PlantModel;
use naive_control::robustness::montecarlo::{
    Distribution, MonteCarlo, MonteCarloSettings, Uncertainty,
};
use naive_control::robustness::{
    margin_sides, MarginSetting, MarginsResult, Tolerance, UncertainStudy,
};
use naive_control::scenario::{ConditionSpec, Knob};
use naive_control::sim::SimConfig;
use std::time::Instant;

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` passes nothing: run only when
    // benchmarking.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    montecarlo_throughput();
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
    let sides = margin_sides(&TestId::DEFAULT_APPENDAGE_MASSES, &config);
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
        "{:<16} {total:>8.2}          (the passes above, one after the other)",
        "sum"
    );
    // The budget is for what a user runs: every controller's searches in one pool, as
    // `naive-control margins` does, so that no core waits for one controller's longest search.
    let laws: Vec<_> = ControllerId::suite()
        .iter()
        .map(|id| id.build_nominal().expect("nominal tunings are valid"))
        .collect();
    let start = Instant::now();
    let result = MarginsResult::find(&laws, &sides, &setting, &|| {});
    let seconds = start.elapsed().as_secs_f64();
    let probes: usize = result
        .controllers
        .iter()
        .flat_map(|c| c.margins.iter().map(|m| m.probes))
        .sum();
    println!(
        "{:<16} {seconds:>8.2} {probes:>8} (budget 60 s on 2 cores; {} sides each)",
        "all at once",
        sides.len()
    );
}

/// Samples per second of a mass × delay Monte Carlo of PD.
fn montecarlo_throughput() {
    let uncertain = vec![
        Uncertainty {
            knob: Knob::Mass,
            distribution: Distribution::LogUniform { lo: 0.5, hi: 2.0 },
        },
        Uncertainty {
            knob: Knob::Delay,
            distribution: Distribution::Uniform { lo: 0.01, hi: 0.3 },
        },
    ];
    let pd = vec![ControllerId::Pd.build_nominal().expect("nominal PD")];
    let samples = 2000;
    let study = MonteCarlo::new(MonteCarloSettings {
        study: UncertainStudy {
            plant: PlantModel::default(),
            base: ConditionSpec::default(),
            uncertain,
            controllers: pd,
            config: SimConfig::default(),
            initial: initial_conditions().to_vec(),
        },
        samples,
        seed: 0,
    })
    .expect("a valid study");
    let start = Instant::now();
    let mut settled = 0;
    study.run_range(0..samples, &mut |record| {
        settled += usize::from(record.controllers[0].settled);
    });
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "montecarlo pd: {samples} samples in {seconds:.2} s, {:.0} samples/s (budget ≥ 50), {settled} settled",
        samples as f64 / seconds
    );
}
