//! The `naive-control` command line as a library: argument declarations ([`args`]), the
//! commands ([`commands`]) and how an error maps to an exit status ([`exit_status`]). The
//! binary is a thin `main` over these, and tests drive them in-process (the argument fuzzing
//! runs thousands of command lines with `--dry-run`, which validates and estimates but runs
//! nothing).

pub mod args;
pub mod commands;
mod render;

use naive_control::error::ConfigError;

/// The exit status of a failed command: 2 for bad input (nothing ran), 1 for anything else.
pub fn exit_status(error: &anyhow::Error) -> u8 {
    if error.downcast_ref::<ConfigError>().is_some() {
        2
    } else {
        1
    }
}

/// The error and its causes on one line, leaving out a cause whose text the message already
/// holds (an I/O error's OS text would otherwise print twice).
pub fn one_line(error: &anyhow::Error) -> String {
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
