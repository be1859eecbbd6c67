//! `naive-control`: the command-line front end. It parses arguments, builds a validated study
//! through the library, runs it and prints or writes the results. Bad input exits 2 with one
//! message naming what is wrong; other failures exit 1.

mod args;
mod commands;
mod render;

use clap::Parser;
use naive_control::error::ConfigError;
use std::process::ExitCode;

/// The error and its causes on one line, leaving out a cause whose text the message already
/// holds (an I/O error's OS text would otherwise print twice).
fn one_line(error: &anyhow::Error) -> String {
    let mut line = error.to_string();
    for cause in error.chain().skip(1) {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line.replace('\n', " ")
}

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {}", one_line(&error));
            if error.downcast_ref::<ConfigError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
