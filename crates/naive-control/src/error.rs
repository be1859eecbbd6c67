//! Typed errors of the library. Variants carry the physics: the parameter, its value and the
//! range it must lie in, so the CLI can print one message that names what is wrong.

use thiserror::Error;

/// A configuration that cannot be simulated: refused before anything runs.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// An identifier that names no controller.
    #[error("unknown controller '{id}' (known: {known})")]
    UnknownController {
        /// what was asked for
        id: String,
        /// the known ids, comma separated
        known: String,
    },
    /// A parameter name the controller does not have.
    #[error("controller '{controller}' has no parameter '{name}' (its parameters: {known})")]
    UnknownParameter {
        /// controller id
        controller: String,
        /// the unknown name
        name: String,
        /// the controller's parameter names
        known: String,
    },
    /// A value outside the range that keeps the law valid.
    #[error("{name} = {} is out of range: {allowed}", crate::base::format_number(*.value))]
    OutOfRange {
        /// qualified parameter name, e.g. `pd.k1`, or the setting's name, e.g. `dt`
        name: String,
        /// the offending value
        value: f64,
        /// the allowed range, in words
        allowed: String,
    },
    /// An override, a list or a number that does not parse.
    #[error("malformed {what} '{text}': {reason}")]
    Malformed {
        /// what was being parsed, e.g. `override` or `values`
        what: &'static str,
        /// the text given
        text: String,
        /// why it does not parse
        reason: String,
    },
    /// Work far beyond the machine: refused before it starts.
    #[error("this would take up to {estimate}, more than the limit of {limit}: raise it with {name}, or ask for less (a larger {step}, a shorter {horizon}, fewer controllers or values)")]
    TooMuchWork {
        /// the estimate, with its unit
        estimate: String,
        /// the limit, with its unit
        limit: String,
        /// the setting that raises the limit, e.g. `max_steps`
        name: &'static str,
        /// the setting of the integration step, `dt`
        step: &'static str,
        /// the setting of the simulated time, `horizon`
        horizon: &'static str,
    },
    /// A study file's key that is wrong: its full path, its line and why.
    #[error("{file}:{line}: {key}: {reason}")]
    StudyFile {
        /// the file's name as given
        file: String,
        /// the 1-based line of the key or value at fault
        line: usize,
        /// the key's full path, e.g. `controller[1].state_space.b`
        key: String,
        /// what is wrong
        reason: String,
    },
    /// A file that cannot be read.
    #[error("cannot read {what} '{path}': {reason}")]
    Unreadable {
        /// what was being read
        what: &'static str,
        /// the path given
        path: String,
        /// why
        reason: String,
    },
    /// A controller whose design step (e.g. a Riccati equation) has no valid solution.
    #[error("controller '{controller}' cannot be designed: {reason}")]
    Design {
        /// controller id
        controller: String,
        /// the reason
        reason: String,
    },
    /// Parts given to `merge` that are not the whole of one sharded run (a shard missing,
    /// given twice, or of another split).
    #[error("cannot merge: {reason}")]
    Unmergeable {
        /// what is missing or repeated, naming the shards and parts
        reason: String,
    },
    /// A law that says it is odd (so that studies mirror its runs) but is not at a point
    /// checked.
    #[error("controller '{controller}' claims to be odd, but is not: {point}")]
    NotOdd {
        /// the law's name
        controller: String,
        /// the point where it fails, and what differs there
        point: String,
    },
    /// An output path that cannot be written as asked (checked before any work).
    #[error("{what} {path}: {reason}")]
    OutputPath {
        /// the role of the path, e.g. `output folder`
        what: &'static str,
        /// the path given
        path: String,
        /// why it cannot be written
        reason: String,
    },
}

/// Parsing into a `String` cannot fail; this lets a parse generic over its target's error
/// (an override of a study file's controller, named by a `String`) return a `ConfigError`.
impl From<std::convert::Infallible> for ConfigError {
    fn from(never: std::convert::Infallible) -> Self {
        match never {}
    }
}

/// A failure while writing results (reports, plots).
#[derive(Debug, Error)]
pub enum OutputError {
    /// An I/O error on a named path.
    #[error("cannot write {path}: {source}")]
    Io {
        /// the path
        path: String,
        /// the cause
        source: std::io::Error,
    },
    /// A plot that could not be drawn.
    #[error("cannot draw {path}: {reason}")]
    Plot {
        /// the path
        path: String,
        /// the cause
        reason: String,
    },
    /// Serialisation failed.
    #[error("cannot serialise {what}: {reason}")]
    Serialize {
        /// what was serialised
        what: String,
        /// the cause
        reason: String,
    },
    /// Another process is writing the same output folder.
    #[error("another naive-control run is writing {path}; try again when it has finished")]
    Busy {
        /// the output folder
        path: String,
    },
    /// Settings refused before any work (e.g. an output path that cannot be written).
    #[error(transparent)]
    Config(#[from] ConfigError),
}
