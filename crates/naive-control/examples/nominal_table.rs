//! Print the nominal study's NAST and maximum energy next to the paper's Table 1.
//!
//! `cargo run --release --example nominal_table [dt]` (set `PER_CONTROLLER=1` for each
//! controller's serial time as well)

use naive_control::control::ControllerId;
use naive_control::experiment::{Runner, Study};
use naive_control::report::paper::table1_row;
use naive_control::sim::SimConfig;

fn main() {
    let dt = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1e-3);
    let controllers = ControllerId::ALL
        .iter()
        .map(|id| id.build_nominal().expect("nominal tunings are valid"))
        .collect();
    let config = SimConfig::new(dt, 200.0).expect("valid settings");
    let start = std::time::Instant::now();
    let result = Runner::new(&Study::nominal(controllers, config)).run();
    let elapsed = start.elapsed();
    println!(
        "{:<16} {:>8} {:>8} {:>8} {:>8} {:>7} {:>8}",
        "id", "NAST", "paper", "energy", "paper", "settled", "chatter"
    );
    for c in &result.controllers {
        let p = &c.points[0];
        let paper = table1_row(c.id.parse().unwrap()).unwrap();
        let show = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.2}"));
        println!(
            "{:<16} {:>8} {:>8} {:>8} {:>8} {:>7} {:>8.2}",
            c.id,
            show(p.nast),
            show(paper.nast),
            show(p.max_energy),
            show(paper.max_energy),
            p.settled,
            p.max_chattering
        );
    }
    eprintln!("wall time {:.3} s", elapsed.as_secs_f64());
    if std::env::var_os("PER_CONTROLLER").is_some() {
        for id in ControllerId::ALL {
            let c = vec![id.build_nominal().unwrap()];
            let t0 = std::time::Instant::now();
            let _ = Runner::new(&Study::nominal(c, config)).serial().run();
            let s = t0.elapsed().as_secs_f64();
            eprintln!("{id:<16} {:.3} s serial, {:.1} ns/step", s, s / 4e6 * 1e9);
        }
    }
}
