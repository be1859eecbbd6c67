//! The `naive-control` command line as a library: argument declarations ([`args`]), the
//! commands ([`commands`]), how an error maps to an exit status ([`exit_status`]), and
//! [`CommandLine`], the whole program, for the `naive-control` binary and for a crate of one's
//! own that adds its laws: its `main` registers them and gets every command with them by name.
//! Tests drive the commands in-process (the argument fuzzing runs thousands of command lines
//! with `--dry-run`, which validates and estimates but runs nothing).
//!
//! ```no_run
//! use naive_control::control::{Controller, Measurement};
//! use naive_control::engine::LawDefinition;
//! use naive_control::params::{Interval, ParamSpec, Params};
//!
//! /// `u = −sat(k·(q1 + 2·q2))`
//! #[derive(Debug, Clone)]
//! struct OneGain(f64);
//!
//! impl Controller for OneGain {
//!     type State = [f64; 0];
//!     fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
//!         ((-self.0 * (y.q1() + 2.0 * y.q2())).clamp(-1.0, 1.0), [])
//!     }
//! }
//!
//! const PARAMS: &[ParamSpec] =
//!     &[ParamSpec::real("k", 0.5, Interval::POSITIVE, "the gain").tuned(0.1, 5.0)];
//!
//! fn main() -> std::process::ExitCode {
//!     naive_control_cli::CommandLine::named("my-study")
//!         .law(LawDefinition::new("one-gain", PARAMS, |p: &Params| Ok(OneGain(p.get("k")))))
//!         .run()
//! }
//! ```

pub mod args;
pub mod commands;
mod flags;
mod render;

use naive_control::engine::{LawDefinition, Registry};
use naive_control::error::ConfigError;
use naive_control::plant::{CodedPlant, Plant, PlantModel};
use std::ffi::OsString;
use std::io::Write;
use std::process::ExitCode;
use std::sync::{Mutex, OnceLock};

/// The program's name, as the commands it prints for re-running a result name it.
static PROGRAM: OnceLock<&'static str> = OnceLock::new();

/// The name of the program: `naive-control`, or the one a crate of one's own gave
/// [`CommandLine::named`]. Every command line the program prints for re-running a result
/// starts with it.
pub fn program() -> &'static str {
    PROGRAM.get().copied().unwrap_or(DEFAULT_PROGRAM)
}

/// The arguments the program was run with (after its name), each lossily made text: the
/// command lines it records and prints for re-running a result are made from these.
static ARGUMENTS: Mutex<Option<Vec<String>>> = Mutex::new(None);

/// The arguments of the command line being run, after the program's name: those given to
/// [`CommandLine::run_from`], else the process's (each made text, any bytes that are not
/// UTF-8 replaced, so that an argument of other bytes never stops the program).
pub fn arguments() -> Vec<String> {
    let given = ARGUMENTS
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    match &*given {
        Some(args) => args.clone(),
        None => text_of(std::env::args_os().skip(1)),
    }
}

/// Each of `args` as text, any bytes that are not UTF-8 replaced.
fn text_of<T: AsRef<std::ffi::OsStr>>(args: impl Iterator<Item = T>) -> Vec<String> {
    args.map(|a| a.as_ref().to_string_lossy().into_owned())
        .collect()
}

/// The name of the `naive-control` binary.
const DEFAULT_PROGRAM: &str = "naive-control";

/// A law to register: a [`LawDefinition`], or the result of making one (so that
/// `LawDefinition::new(..)` goes in as it is, its error reported when the program runs).
pub trait IntoLaw {
    /// The definition, or why it could not be made.
    fn into_law(self) -> Result<LawDefinition, ConfigError>;
}

impl IntoLaw for LawDefinition {
    fn into_law(self) -> Result<LawDefinition, ConfigError> {
        Ok(self)
    }
}

impl IntoLaw for Result<LawDefinition, ConfigError> {
    fn into_law(self) -> Result<LawDefinition, ConfigError> {
        self
    }
}

/// The whole command line, with the laws and plants of one's own it is given: `list`,
/// `nominal`, `sweep`, `run`, `report`, `tune`, `margins`, `montecarlo`, `worst-case` and
/// `simulate` take the laws by name, and so do study files (`[[controller]] id = "mine"`) and
/// `--set mine.k=2`; the plants go by `--plant NAME` and `[plant] id = "NAME"`. See the
/// crate's example (and `examples/own_cli.rs`).
pub struct CommandLine {
    name: Option<&'static str>,
    registry: Result<Registry, ConfigError>,
}

impl Default for CommandLine {
    fn default() -> Self {
        CommandLine::new()
    }
}

impl CommandLine {
    /// The `naive-control` program: the built-in laws alone, until [`CommandLine::law`] adds
    /// others.
    pub fn new() -> Self {
        CommandLine {
            name: None,
            registry: Ok(Registry::new()),
        }
    }

    /// The program named `name` (its help, version and every command it prints for re-running
    /// a result say this name; the binary should be called so).
    pub fn named(name: &'static str) -> Self {
        CommandLine {
            name: Some(name),
            ..CommandLine::new()
        }
    }

    /// The program with `law` as well, by its name. A law that could not be made, or whose
    /// name is taken, makes [`CommandLine::run`] fail (exit 2) before it reads its arguments.
    pub fn law(mut self, law: impl IntoLaw) -> Self {
        self.registry = self
            .registry
            .and_then(|laws| law.into_law().and_then(|law| laws.with_law(law)));
        self
    }

    /// Run the command of the process's arguments; the exit status as [`exit_status`] gives
    /// it, after the error on one line on stderr.
    pub fn run(self) -> ExitCode {
        self.run_from(std::env::args_os())
    }

    /// The program with `plant` as well, by `name`: `--plant NAME` on the commands given by
    /// flags (`nominal`, `sweep`, `margins`, `montecarlo`, `worst-case`, `tune`) and
    /// `[plant] id = "NAME"` in a study file run it. The plant goes behind a pointer
    /// ([`CodedPlant::of`]), so no law's step loops are compiled again for it; a plant too
    /// large for that, or a name that is taken or not a name, makes [`CommandLine::run`] fail
    /// (exit 2) before it reads its arguments.
    pub fn plant<P: Plant + std::fmt::Debug + 'static>(self, name: &str, plant: P) -> Self {
        self.register_plant(name, CodedPlant::of(plant).map(PlantModel::Coded))
    }

    /// [`CommandLine::plant`] for a plant the library models already (a linear plant of
    /// one's own, say).
    pub fn plant_model(self, name: &str, plant: PlantModel) -> Self {
        self.register_plant(name, Ok(plant))
    }

    fn register_plant(mut self, name: &str, plant: Result<PlantModel, ConfigError>) -> Self {
        self.registry = self
            .registry
            .and_then(|laws| plant.and_then(|plant| laws.with_plant(name, plant)));
        self
    }

    /// [`CommandLine::run`] with `args` as the arguments (the program's name first). The laws
    /// are installed for the rest of the process, so a process runs one command line.
    pub fn run_from<I, T>(self, args: I) -> ExitCode
    where
        I: IntoIterator<Item = T>,
        T: Into<OsString> + Clone,
    {
        if let Some(name) = self.name {
            if PROGRAM.set(name).is_err() && program() != name {
                return finish(Err(anyhow::anyhow!(
                    "the program is already named {}",
                    program()
                )));
            }
        }
        if let Err(error) = self.registry.and_then(Registry::install) {
            return finish(Err(error.into()));
        }
        let args: Vec<OsString> = args.into_iter().map(Into::into).collect();
        *ARGUMENTS
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner()) = Some(text_of(args.iter().skip(1)));
        match parse(self.name, args) {
            Ok(cli) => finish(commands::run(cli)),
            Err(error) if clap_prints_itself(&error) => print_clap(&error),
            Err(error) => finish(Err(refusal(error))),
        }
    }
}

/// The arguments parsed, the program called `name` in help and usage when it was given one.
fn parse<I, T>(name: Option<&'static str>, args: I) -> Result<args::Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    use clap::{CommandFactory, FromArgMatches};
    let mut command = args::Cli::command();
    if let Some(name) = name {
        command = command.name(name).bin_name(name);
    }
    if Registry::installed().plants().is_empty() {
        // `--plant` names a plant the program registered: without any, its help would only
        // mislead (the flag still parses, and says why it cannot be given)
        let takers: Vec<String> = command
            .get_subcommands()
            .filter(|sub| sub.get_arguments().any(|arg| arg.get_id() == "plant"))
            .map(|sub| sub.get_name().to_string())
            .collect();
        for sub in takers {
            command = command.mut_subcommand(sub, |sub| sub.mut_arg("plant", |arg| arg.hide(true)));
        }
    }
    let mut matches = command.try_get_matches_from(args)?;
    args::Cli::from_arg_matches_mut(&mut matches)
}

/// Print help or the version as clap does, but fail, as any other output, when the write does.
fn print_clap(error: &clap::Error) -> ExitCode {
    let printed = if error.use_stderr() {
        error.print().map_err(anyhow::Error::from)
    } else {
        check_stdout_open().and_then(|()| {
            error
                .print()
                .and_then(|()| std::io::stdout().flush())
                .map_err(stdout_error)
        })
    };
    match printed {
        Ok(()) => ExitCode::from(error.exit_code().clamp(0, 255) as u8),
        Err(e) => finish(Err(e)),
    }
}

/// The exit status of `result`, its error said on one line on stderr first.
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
