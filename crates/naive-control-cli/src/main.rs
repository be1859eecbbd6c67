//! `naive-control`: the command-line front end. It parses arguments, builds a validated study
//! through the library, runs it and prints or writes the results. Bad input exits 2 with one
//! message naming what is wrong; other failures exit 1.

mod args;
mod commands;
mod render;

use clap::Parser;
use naive_control::error::ConfigError;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            if error.downcast_ref::<ConfigError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
