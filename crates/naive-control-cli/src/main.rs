//! `naive-control`: the command-line front end. It parses arguments, builds a validated study
//! through the library, runs it and prints or writes the results. Bad input exits 2 with one
//! message naming what is wrong; other failures exit 1.

use clap::Parser;
use naive_control_cli::{
    args, clap_prints_itself, commands, exit_status, one_line, refusal, ClosedPipe,
};
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let result = match args::Cli::try_parse() {
        Ok(cli) => commands::run(cli),
        Err(error) if clap_prints_itself(&error) => return print_clap(&error),
        Err(error) => Err(refusal(error)),
    };
    finish(result)
}

/// Print help or the version as clap does, but fail, as any other output, when the write does.
fn print_clap(error: &clap::Error) -> ExitCode {
    let printed = if error.use_stderr() {
        error.print().map_err(anyhow::Error::from)
    } else {
        naive_control_cli::check_stdout_open().and_then(|()| {
            error
                .print()
                .and_then(|()| std::io::stdout().flush())
                .map_err(naive_control_cli::stdout_error)
        })
    };
    match printed {
        Ok(()) => ExitCode::from(error.exit_code().clamp(0, 255) as u8),
        Err(e) => finish(Err(e)),
    }
}

fn finish(result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // A closed pipe ends quietly: its reader wanted no more.
            if error.downcast_ref::<ClosedPipe>().is_none() {
                eprintln!("error: {}", one_line(&error));
            }
            ExitCode::from(exit_status(&error))
        }
    }
}
