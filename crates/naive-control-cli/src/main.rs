//! `naive-control`: the command-line front end. It parses arguments, builds a validated study
//! through the library, runs it and prints or writes the results. Bad input exits 2 with one
//! message naming what is wrong; other failures exit 1.

use clap::Parser;
use naive_control_cli::{args, commands, exit_status, one_line};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {}", one_line(&error));
            ExitCode::from(exit_status(&error))
        }
    }
}
