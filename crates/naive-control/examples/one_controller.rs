//! Time the nominal study of one controller on one thread.
//!
//! `cargo run --release --example one_controller -- pd` (set `FULL_HORIZON=1` to disable the
//! early stop)

use naive_control::control::ControllerId;
use naive_control::experiment::{Runner, Study};
use naive_control::sim::SimConfig;

fn main() {
    let id: ControllerId = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "pd".into())
        .parse()
        .expect("a controller id");
    let config = SimConfig {
        early_stop: std::env::var_os("FULL_HORIZON").is_none(),
        ..SimConfig::default()
    };
    let study = Study::nominal(vec![id.build_nominal().expect("nominal tuning")], config);
    let start = std::time::Instant::now();
    let result = Runner::new(&study).serial().run();
    let seconds = start.elapsed().as_secs_f64();
    let steps: u64 = result.controllers[0].points[0]
        .runs
        .iter()
        .map(|r| r.steps)
        .sum();
    println!(
        "{id}: {seconds:.3} s, {steps} steps, {:.1} ns/step, NAST {:?}",
        seconds / steps as f64 * 1e9,
        result.controllers[0].points[0].nast
    );
}
