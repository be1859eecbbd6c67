//! Typed errors of the library. Variants carry the physics: the parameter, its value and the
//! range it must lie in, so the CLI can print one message that names what is wrong.

use std::borrow::Cow;
use std::fmt;

use thiserror::Error;

/// A setting of a job, which a request checks and an error blames. Each front end words it its
/// own way (the command line as a flag, `--seed`; Python as a keyword, `seed`): in an error
/// through [`ConfigError::naming`], in a request's reasons through the names it hands the
/// request (`request::Names`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// the noise test's base seed, or a search's seed
    Seed,
    /// the frequency of a sinusoidal disturbance or reference
    Frequency,
    /// the amplitude of a command test's reference
    Amplitude,
    /// the point a worst case simulates instead of searching
    At,
    /// the evaluations of a search
    Budget,
    /// the one Monte Carlo sample to run
    Sample,
    /// a study file whose controllers and settings a job takes
    Study,
    /// an uncertain key and its distribution
    Uncertain,
    /// the folder of a study file's figures
    Figures,
    /// an output folder
    Out,
    /// the SVG file of a run's time histories
    Svg,
    /// the web page of a run
    Html,
    /// the initial position of a run
    Q1,
    /// the initial velocity of a run
    Q2,
    /// the stride of the steps a run's output keeps
    Every,
    /// a TOML file of parameter overrides
    ConfigFile,
    /// the parameter overrides of a study file's controllers
    Set,
    /// the tolerance of the report's margins
    MarginTol,
    /// the evaluations per controller of the report's tuning
    TuneBudget,
    /// the Monte Carlo of a study file's `[uncertain]` table: the job that runs such a file
    MonteCarlo,
    /// the values a sweep or a margin search runs
    Values,
    /// the appendage masses of a sweep of the flexible plant
    M0,
    /// the integrator a run or a tuning uses
    Integrator,
    /// the controllers a job runs
    Controllers,
    /// one parameter override, `id.param=value`
    Override,
    /// the parameters a tuning searches
    Params,
    /// the tests a margin search runs
    Tests,
    /// the tolerance of a margin search
    Tol,
    /// the integration step
    Dt,
    /// the simulated time
    Horizon,
    /// the limit on the integration steps of a job
    MaxSteps,
    /// the limit on the memory of a job, in GiB
    MaxMemory,
    /// what a tuning minimises
    Objective,
    /// a tuning of every built-in law
    All,
    /// the largest chattering rate a tuning's candidate may have
    MaxChattering,
}

impl Setting {
    /// The setting's name as the library and Python call it.
    pub fn key(self) -> &'static str {
        match self {
            Setting::Seed => "seed",
            Setting::Frequency => "frequency",
            Setting::Amplitude => "amplitude",
            Setting::At => "at",
            Setting::Budget => "budget",
            Setting::Sample => "sample",
            Setting::Study => "study",
            Setting::Uncertain => "uncertain",
            Setting::Figures => "figures",
            Setting::Out => "out",
            Setting::Svg => "svg",
            Setting::Html => "html",
            Setting::Q1 => "q1",
            Setting::Q2 => "q2",
            Setting::Every => "every",
            Setting::ConfigFile => "config",
            Setting::Set => "set",
            Setting::MarginTol => "margin_tol",
            Setting::TuneBudget => "tune_budget",
            Setting::MonteCarlo => "montecarlo(path, samples)",
            Setting::Values => "values",
            Setting::M0 => "m0",
            Setting::Integrator => "integrator",
            Setting::Controllers => "controllers",
            Setting::Override => "override",
            Setting::Params => "params",
            Setting::Tests => "tests",
            Setting::Tol => "tol",
            Setting::Dt => "dt",
            Setting::Horizon => "horizon",
            Setting::MaxSteps => "max_steps",
            Setting::MaxMemory => "max_memory",
            Setting::Objective => "objective",
            Setting::All => "all",
            Setting::MaxChattering => "max_chattering",
        }
    }
}

/// What an error blames: each front end words it its own way (the command line a setting as
/// its flag, Python as its keyword), so no message is mapped back from a string.
#[derive(Debug, Clone, PartialEq)]
pub enum Field {
    /// a setting of a job
    Setting(Setting),
    /// a study file's key, by its full path, e.g. `simulation.dt` (boxed, to keep errors small)
    Key(Box<str>),
    /// a quantity of a run's sensor, which a condition sets through its own key
    Quantity(Quantity),
    /// a quantity or a part that no setting names on its own, printed as is: a controller's
    /// parameter (`pd.k1`), a plant's constant (`omega_n`), a part of a parse
    /// (`state-space matrix`)
    Named(Cow<'static, str>),
}

impl Field {
    /// A field named as is.
    pub fn named(name: impl Into<Cow<'static, str>>) -> Field {
        Field::Named(name.into())
    }

    /// This field as worded by `names` where it is a setting, else unchanged.
    pub fn worded(&self, names: fn(Setting) -> &'static str) -> Field {
        match self {
            Field::Setting(setting) => Field::Named(Cow::Borrowed(names(*setting))),
            other => other.clone(),
        }
    }
}

impl From<Setting> for Field {
    fn from(setting: Setting) -> Field {
        Field::Setting(setting)
    }
}

/// A quantity of a run's sensor that an error blames, so that a condition can tell which of its
/// keys set the value refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// the measurement delay τ
    Delay,
    /// the standard deviation σ of the measurement noise
    NoiseSigma,
}

impl Quantity {
    /// The quantity in words, as messages name it.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Delay => "delay tau",
            Quantity::NoiseSigma => "noise sigma",
        }
    }
}

impl From<Quantity> for Field {
    fn from(quantity: Quantity) -> Field {
        Field::Quantity(quantity)
    }
}

/// A setting by its library name, [`Setting::key`]; a quantity in words; a key or a name as is.
impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Field::Setting(setting) => f.write_str(setting.key()),
            Field::Key(key) => f.write_str(key),
            Field::Quantity(quantity) => f.write_str(quantity.name()),
            Field::Named(name) => f.write_str(name),
        }
    }
}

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
        /// what is out of range: a qualified parameter, e.g. `pd.k1`, or a setting, e.g. `dt`
        name: Field,
        /// the offending value
        value: f64,
        /// the allowed range, in words
        allowed: String,
    },
    /// An override, a list or a number that does not parse.
    #[error("malformed {what} '{text}': {reason}")]
    Malformed {
        /// what was being parsed, e.g. an override or the setting `values`
        what: Field,
        /// the text given
        text: String,
        /// why it does not parse
        reason: String,
    },
    /// Work far beyond the machine: refused before it starts.
    #[error("this would take up to {estimate}, more than the limit of {limit}: raise it with {name}, or ask for less (a larger {step}, a shorter {horizon}, fewer controllers or values)")]
    TooMuchWork {
        /// the estimate, with its unit (boxed, as `limit`, to keep errors small)
        estimate: Box<str>,
        /// the limit, with its unit
        limit: Box<str>,
        /// the setting that raises the limit, e.g. `max_steps`
        name: Field,
        /// the setting or key of the integration step, `dt`
        step: Field,
        /// the setting or key of the simulated time, `horizon`
        horizon: Field,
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

impl ConfigError {
    /// This error with each setting it blames worded by `names` (a flag, a keyword), for a
    /// front end to print; its other fields are unchanged.
    ///
    /// ```
    /// use naive_control::error::{ConfigError, Setting};
    /// let error = ConfigError::Malformed {
    ///     what: Setting::Values.into(),
    ///     text: "1,,2".into(),
    ///     reason: "item 2 of 3 is empty".into(),
    /// };
    /// assert_eq!(error.to_string(), "malformed values '1,,2': item 2 of 3 is empty");
    /// let flag = |setting| if setting == Setting::Values { "--values" } else { "?" };
    /// assert_eq!(
    ///     error.naming(flag).to_string(),
    ///     "malformed --values '1,,2': item 2 of 3 is empty"
    /// );
    /// ```
    pub fn naming(&self, names: fn(Setting) -> &'static str) -> ConfigError {
        let mut error = self.clone();
        match &mut error {
            ConfigError::OutOfRange { name, .. } => *name = name.worded(names),
            ConfigError::Malformed { what, .. } => *what = what.worded(names),
            ConfigError::TooMuchWork {
                name,
                step,
                horizon,
                ..
            } => {
                *name = name.worded(names);
                *step = step.worded(names);
                *horizon = horizon.worded(names);
            }
            ConfigError::UnknownController { .. }
            | ConfigError::UnknownParameter { .. }
            | ConfigError::StudyFile { .. }
            | ConfigError::Unreadable { .. }
            | ConfigError::Design { .. }
            | ConfigError::Unmergeable { .. }
            | ConfigError::NotOdd { .. }
            | ConfigError::OutputPath { .. } => {}
        }
        error
    }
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
