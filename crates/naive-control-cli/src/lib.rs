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

#[cfg(test)]
mod tests {
    use super::*;
    use naive_control::error::OutputError;

    #[test]
    fn a_cause_already_in_the_message_is_not_repeated() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such folder");
        let error = anyhow::Error::new(OutputError::Io {
            path: "report/x.svg".into(),
            source: io,
        });
        assert_eq!(
            one_line(&error),
            "cannot write report/x.svg: no such folder"
        );
        assert_eq!(exit_status(&error), 1);
        let wrapped = anyhow::Error::new(ConfigError::Malformed {
            what: "--values",
            text: "1,,2".into(),
            reason: "item 2 of 3 is empty".into(),
        })
        .context("cannot start");
        assert_eq!(
            one_line(&wrapped),
            "cannot start: malformed --values '1,,2': item 2 of 3 is empty"
        );
        assert_eq!(exit_status(&wrapped), 2);
    }
}
