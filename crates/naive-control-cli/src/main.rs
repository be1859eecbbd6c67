//! `naive-control`: the command-line front end. It parses arguments, builds a validated study
//! through the library, runs it and prints or writes the results. Bad input exits 2 with one
//! message naming what is wrong; other failures exit 1.

use clap::Parser;
use naive_control_cli::{args, clap_prints_itself, commands, exit_status, one_line};
use std::process::ExitCode;

fn main() -> ExitCode {
    let result = match args::Cli::try_parse() {
        Ok(cli) => commands::run(cli),
        Err(error) if clap_prints_itself(&error) => error.exit(),
        Err(error) => Err(error.into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {}", one_line(&error));
            ExitCode::from(exit_status(&error))
        }
    }
}
