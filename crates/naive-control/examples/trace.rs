//! Print a decimated trajectory of one nominal run: `t q1 q2 controller-states u sat(u)`.
//!
//! `cargo run --release --example trace -- universal 5 0 [every]`

use naive_control::control::ControllerId;
use naive_control::experiment::{Condition, Runner};
use naive_control::sim::{SimConfig, TrajectoryRecorder};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let id: ControllerId = args
        .get(1)
        .map_or("pd", |s| s.as_str())
        .parse()
        .expect("an id");
    let q10: f64 = args.get(2).map_or(Ok(5.0), |s| s.parse()).expect("q10");
    let q20: f64 = args.get(3).map_or(Ok(0.0), |s| s.parse()).expect("q20");
    let every: u64 = args.get(4).map_or(Ok(5000), |s| s.parse()).expect("every");
    let law = id.build_nominal().expect("nominal tuning");
    let config = SimConfig::default();
    let mut recorder = TrajectoryRecorder::new(every, 200_000);
    let run =
        Runner::condition(&Condition::nominal(), &law, &config).record([q10, q20], &mut recorder);
    let tr = recorder.finish();
    for i in 0..tr.len() {
        println!(
            "{:8.3} {:12.5e} {:12.5e} {:?} {:10.4} {:8.4}",
            tr.t[i],
            tr.body[i][0],
            tr.body[i][1],
            tr.controller_state(i),
            tr.command[i],
            tr.applied[i]
        );
    }
    eprintln!("{}", run.outcome);
}
