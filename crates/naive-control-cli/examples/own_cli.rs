//! The whole `naive-control` command line with a law and a plant of one's own: the PTOS law
//! of the example `custom_controller` as `ptos`, and the plant with Coulomb friction of the
//! example `custom_plant` as `coulomb`. Every command takes them by name:
//!
//! ```text
//! cargo run --release -p naive-control-cli --example own_cli -- list
//! cargo run --release -p naive-control-cli --example own_cli -- nominal --controllers ptos,pd
//! cargo run --release -p naive-control-cli --example own_cli -- sweep delay --controllers ptos --plant coulomb
//! cargo run --release -p naive-control-cli --example own_cli -- tune --controller ptos --plant coulomb
//! cargo run --release -p naive-control-cli --example own_cli -- report studies/own-cli.toml
//! ```
//!
//! (`studies/own-cli.toml` names both: `[[controller]] id = "ptos"`, `[plant] id = "coulomb"`.)

#[path = "../../naive-control/examples/shared/ptos.rs"]
mod ptos;

#[path = "../../naive-control/examples/shared/coulomb.rs"]
mod coulomb;

use std::process::ExitCode;

fn main() -> ExitCode {
    let coulomb = coulomb::CoulombFriction::new(1.0, 0.2, 0.01).expect("a valid plant");
    naive_control_cli::CommandLine::named("own_cli")
        .law(ptos::definition())
        .plant("coulomb", coulomb)
        .run()
}
