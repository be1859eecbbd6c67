//! A control law of your own, run through the same studies as the paper's laws.
//!
//! The law is the proximate time-optimal servomechanism (PTOS; Workman, 1987), which is not in
//! the paper (written out in `shared/ptos.rs`, which the example `own_cli` of the command line
//! shares).
//!
//! The example runs it next to PD through the nominal study, the mass sweep of Fig. 4 and the
//! tuner, and prints its NAST next to PD's:
//!
//! ```text
//! cargo run --release --example custom_controller
//! ```

#[path = "shared/ptos.rs"]
mod ptos;

use naive_control::control::ControllerId;
use naive_control::error::ConfigError;
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{Runner, Study};
use naive_control::sim::SimConfig;
use naive_control::tuning::{tune, TuneRequest};

fn print_nast(label: &str, nast: Option<f64>, settled: usize) {
    match nast {
        Some(nast) => println!("  {label:<28} NAST {nast:7.2} s"),
        None => println!("  {label:<28} {settled}/20 settle"),
    }
}

fn main() -> Result<(), ConfigError> {
    let ptos = ptos::definition()?;
    let config = SimConfig::default();

    println!("Nominal study (20 initial conditions on the circle of radius 5):");
    let laws = vec![ptos.build_nominal()?, ControllerId::Pd.build_nominal()?];
    let nominal = Runner::new(&Study::nominal(laws.clone(), config)).run();
    for c in &nominal.controllers {
        print_nast(&c.id, c.points[0].nast, c.points[0].settled);
    }

    println!("Mass sweep (Fig. 4): NAST against the true mass m");
    let sweep = Runner::new(&TestId::Mass.study(laws).config(config).build()?).run();
    for c in &sweep.controllers {
        for point in &c.points {
            let label = format!("{} at m = {}", c.id, point.value.unwrap_or(f64::NAN));
            print_nast(&label, point.nast, point.settled);
        }
    }

    println!("Tuned for the fastest nominal settling (same search and budget for both):");
    for law in [ptos, ControllerId::Pd.definition()] {
        let mut request = TuneRequest::for_law(law, Default::default());
        request.budget = 120;
        let result = tune(&request, &|| {})?;
        let params: Vec<String> = result
            .params
            .0
            .iter()
            .map(|(name, value)| format!("{name} = {value:.4}"))
            .collect();
        print_nast(&result.id, result.nast, result.tuned.settled);
        println!("  {:<28} at {}", "", params.join(", "));
    }
    Ok(())
}
