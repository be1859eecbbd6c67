//! The `naive-control` command line as a library: argument declarations ([`args`]), the
//! commands ([`commands`]) and how an error maps to an exit status ([`exit_status`]). The
//! binary is a thin `main` over these, and tests drive them in-process (the argument fuzzing
//! runs thousands of command lines with `--dry-run`, which validates and estimates but runs
//! nothing).

pub mod args;
pub mod commands;
mod flags;
mod render;

use naive_control::error::ConfigError;

/// Standard output's reader went away (a closed pipe, as `| head` closes it): the output was
/// cut short, which is not a success, but nothing is wrong to say either.
#[derive(Debug)]
pub struct ClosedPipe;

impl std::fmt::Display for ClosedPipe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("standard output was closed by its reader")
    }
}

impl std::error::Error for ClosedPipe {}

/// The exit status after a [`ClosedPipe`]: 141 (128 + SIGPIPE), what a shell reports for a
/// command that a closed pipe stopped.
pub const CLOSED_PIPE_STATUS: u8 = 141;

/// The error of a failed write to standard output: a [`ClosedPipe`] for a broken pipe, else the
/// I/O error with its context.
pub fn stdout_error(error: std::io::Error) -> anyhow::Error {
    if error.kind() == std::io::ErrorKind::BrokenPipe {
        ClosedPipe.into()
    } else {
        anyhow::Error::new(error).context("cannot write to standard output")
    }
}

/// Refuse to write to a standard output that was closed when the program started (`>&-`).
/// The Rust runtime puts `/dev/null`, opened read-write, in place of a closed standard output
/// before `main`, where writes succeed and vanish; a shell's `> /dev/null` opens it write-only.
/// So `/dev/null` opened read-write at standard output is taken for a closed one.
pub fn check_stdout_open() -> anyhow::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{fcntl_getfl, fstat, major, minor, FileType, OFlags};
        let stdout = std::io::stdout();
        let Ok(stat) = fstat(&stdout) else {
            return Ok(());
        };
        let is_dev_null = FileType::from_raw_mode(stat.st_mode) == FileType::CharacterDevice
            && (major(stat.st_rdev), minor(stat.st_rdev)) == (1, 3);
        let read_write =
            fcntl_getfl(&stdout).is_ok_and(|flags| flags & OFlags::RWMODE == OFlags::RDWR);
        if is_dev_null && read_write {
            return Err(anyhow::anyhow!(
                "cannot write to standard output: it was closed when naive-control started"
            ));
        }
    }
    Ok(())
}

/// Write `bytes` to standard output and flush it; see [`stdout_error`] and
/// [`check_stdout_open`] for how it fails.
pub fn write_stdout(bytes: &[u8]) -> anyhow::Result<()> {
    use std::io::Write;
    check_stdout_open()?;
    let mut out = std::io::stdout().lock();
    out.write_all(bytes)
        .and_then(|_| out.flush())
        .map_err(stdout_error)
}

/// The exit status of a failed command: 2 for bad input (nothing ran), [`CLOSED_PIPE_STATUS`]
/// after a closed pipe, 1 for anything else.
pub fn exit_status(error: &anyhow::Error) -> u8 {
    if error.downcast_ref::<ClosedPipe>().is_some() {
        return CLOSED_PIPE_STATUS;
    }
    if error.downcast_ref::<ConfigError>().is_some()
        || error.downcast_ref::<clap::Error>().is_some()
    {
        2
    } else {
        1
    }
}

/// A refused command line as an error: a value that a value parser refused with the library's
/// typed error (a wrong test id) is that error, with the library's message; any other refusal
/// is clap's.
pub fn refusal(error: clap::Error) -> anyhow::Error {
    use std::error::Error;
    if error.kind() == clap::error::ErrorKind::ValueValidation {
        if let Some(config) = error.source().and_then(|s| s.downcast_ref::<ConfigError>()) {
            return config.clone().into();
        }
    }
    error.into()
}

/// Whether clap prints this outcome of parsing itself: help and the version (exit 0), and the
/// help shown for a missing command (exit 2). Every other clap error is a refused command line,
/// for [`one_line`] and [`exit_status`].
pub fn clap_prints_itself(error: &clap::Error) -> bool {
    use clap::error::ErrorKind;
    matches!(
        error.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    )
}

/// The error and its causes on one line, leaving out a cause whose text the message already
/// holds (an I/O error's OS text would otherwise print twice). Settings the library names
/// (`values`, `dt`, …) appear as the flags that set them.
pub fn one_line(error: &anyhow::Error) -> String {
    if let Some(clap) = error.downcast_ref::<clap::Error>() {
        return clap_line(clap);
    }
    let mut chain = error.chain();
    let mut line = chain.next().map(flags::message).unwrap_or_default();
    for cause in chain {
        let text = flags::message(cause);
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line.replace('\n', " ")
}

/// A clap error on one line, without its `error:` prefix, usage and help hint: "invalid value
/// 'x' for '--q1 <Q1>': not a number". Its other lines follow the first, after a space where a
/// line ends in a colon, else after a semicolon.
fn clap_line(error: &clap::Error) -> String {
    let text = error.render().to_string();
    let mut line = String::new();
    for part in text.lines().map(str::trim) {
        if part.is_empty() || part.starts_with("Usage:") || part.starts_with("For more information")
        {
            continue;
        }
        let part = part.strip_prefix("error:").map_or(part, str::trim_start);
        if !line.is_empty() {
            line.push_str(if line.ends_with(':') { " " } else { "; " });
        }
        line.push_str(part);
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;
    use naive_control::error::{OutputError, Setting};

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
            what: Setting::Values.into(),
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

    #[test]
    fn clap_errors_are_one_line_and_exit_2() {
        use clap::Parser;
        for (line, expected) in [
            (
                &[
                    "naive-control",
                    "simulate",
                    "--controller",
                    "pd",
                    "--q1",
                    "x",
                    "--q2",
                    "0",
                ][..],
                "invalid value 'x' for '--q1 <Q1>': not a number",
            ),
            (
                &["naive-control", "tune"],
                "the following required arguments were not provided: --controller <CONTROLLER>",
            ),
            (
                &["naive-control", "nominal", "--format", "xml"],
                "invalid value 'xml' for '--format <FORMAT>'; [possible values: table, json, csv]",
            ),
        ] {
            let error = args::Cli::try_parse_from(line).unwrap_err();
            assert!(!clap_prints_itself(&error), "{line:?}");
            let error = anyhow::Error::new(error);
            assert_eq!(one_line(&error), expected);
            assert_eq!(exit_status(&error), 2);
        }
        let help = args::Cli::try_parse_from(["naive-control", "--help"]).unwrap_err();
        assert!(clap_prints_itself(&help));
    }

    #[test]
    fn a_wrong_test_id_is_refused_with_the_librarys_message() {
        use clap::Parser;
        let error = args::Cli::try_parse_from(["naive-control", "sweep", "nonesuch"]).unwrap_err();
        let error = refusal(error);
        assert!(
            one_line(&error)
                .starts_with("malformed test id 'nonesuch': unknown test (known: mass,"),
            "{}",
            one_line(&error)
        );
        assert_eq!(exit_status(&error), 2);
        let other = args::Cli::try_parse_from(["naive-control", "sweep"]).unwrap_err();
        assert!(refusal(other).downcast_ref::<clap::Error>().is_some());
    }
}
