//! Typed errors of the library. Variants carry the physics: the parameter, its value and the
//! range it must lie in, so the CLI can print one message that names what is wrong.

use std::borrow::Cow;
use std::fmt;

use thiserror::Error;

/// A setting of a job, which a request checks and an error blames. Each front end words it its
/// own way (the command line as a flag, `--seed`; Python as a keyword, `seed`) through
/// [`ConfigError::naming`], wherever the error names it: the field blamed or its reason.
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
    /// the samples of a Monte Carlo
    Samples,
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
    /// the one controller a run or a tuning takes
    Controller,
    /// one parameter override, `id.param=value`
    Override,
    /// the parameters a tuning searches
    Params,
    /// what a tuning minimises
    Objective,
    /// the most chattering a tuning accepts, in sign changes per second
    MaxChattering,
    /// the tests a margin search runs
    Tests,
    /// a condition key a margin search moves
    Key,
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
    /// the file a merge writes
    Merged,
    /// a tuning of every built-in law
    All,
    /// a linear plant of one's own a job given by arguments runs on
    Plant,
    /// the initial conditions a job given by arguments runs from
    Initial,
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
            Setting::Samples => "samples",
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
            Setting::Controller => "controller",
            Setting::Override => "override",
            Setting::Params => "params",
            Setting::Objective => "objective",
            Setting::MaxChattering => "max_chattering",
            Setting::Tests => "tests",
            Setting::Key => "keys",
            Setting::Tol => "tol",
            Setting::Dt => "dt",
            Setting::Horizon => "horizon",
            Setting::MaxSteps => "max_steps",
            Setting::MaxMemory => "max_memory",
            Setting::Merged => "out",
            Setting::All => "all",
            Setting::Plant => "plant",
            Setting::Initial => "initial",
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
    /// a file or folder that no setting names on its own
    Role(Role),
    /// a part of a law given by its matrices or its transfer function
    LawPart(LawPart),
    /// a part of a linear plant of one's own
    PlantPart(PlantPart),
    /// a quantity or a part that no setting names on its own, printed as is: a controller's
    /// parameter (`pd.k1`), a plant's constant (`omega_n`), a part of a parse
    /// (`state-space parameters`)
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

impl From<Role> for Field {
    fn from(role: Role) -> Field {
        Field::Role(role)
    }
}

impl From<LawPart> for Field {
    fn from(part: LawPart) -> Field {
        Field::LawPart(part)
    }
}

impl From<PlantPart> for Field {
    fn from(part: PlantPart) -> Field {
        Field::PlantPart(part)
    }
}

/// A file or folder a job reads or writes whose name no front end chooses: each is called the
/// same by all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// a study file, however it was given
    StudyFile,
    /// one of the parts a merge reads
    MergePart,
    /// a file of a report folder, read to list it in the folder's manifest
    ReportFile,
    /// the manifest of an output folder
    Manifest,
    /// an output folder, checked again once it is locked
    OutputFolder,
}

impl Role {
    /// The role in words, as messages name it.
    pub fn name(self) -> &'static str {
        match self {
            Role::StudyFile => "study file",
            Role::MergePart => "merge part",
            Role::ReportFile => "report file",
            Role::Manifest => "manifest",
            Role::OutputFolder => "output folder",
        }
    }
}

/// One of the matrices `xc' = A xc + B y, u = C xc + D y` of a state-space law; a linear
/// plant `x' = A x + B f, y = C x` has the first three.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Matrix {
    /// `A`, the law's own dynamics
    A,
    /// `B`, from the measurement to the law's states
    B,
    /// `C`, from the law's states to the command
    C,
    /// `D`, from the measurement straight to the command
    D,
}

impl Matrix {
    /// The matrix's key, as a study file and a parameter name write it (`a`, …, `d`).
    pub fn key(self) -> &'static str {
        match self {
            Matrix::A => "a",
            Matrix::B => "b",
            Matrix::C => "c",
            Matrix::D => "d",
        }
    }
}

/// A part of a law given by its matrices or its transfer function, which an error blames so
/// that a study file can point at the key that gave it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LawPart {
    /// a matrix whose shape is wrong
    Shape(Matrix),
    /// an entry of a matrix, by row and column (each at most a law's largest order, so a byte
    /// holds it and keeps errors small)
    Entry(Matrix, u8, u8),
    /// the numerator of a transfer function
    Numerator,
    /// the denominator of a transfer function
    Denominator,
    /// the coefficients of a transfer function, numerator and denominator alike
    TransferFunction,
}

impl LawPart {
    /// The matrix this part is of, if it is of one.
    pub fn matrix(self) -> Option<Matrix> {
        match self {
            LawPart::Shape(matrix) | LawPart::Entry(matrix, _, _) => Some(matrix),
            LawPart::Numerator | LawPart::Denominator | LawPart::TransferFunction => None,
        }
    }
}

/// A matrix's shape as `state-space matrix` (the message names the matrix), an entry as its
/// parameter name (`b[0][1]`), a transfer function's parts in words.
impl fmt::Display for LawPart {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LawPart::Shape(_) => f.write_str("state-space matrix"),
            LawPart::Entry(matrix, row, column) => {
                write!(f, "{}[{row}][{column}]", matrix.key())
            }
            LawPart::Numerator => f.write_str("numerator"),
            LawPart::Denominator => f.write_str("denominator"),
            LawPart::TransferFunction => f.write_str("tf"),
        }
    }
}

/// A part of a linear plant of one's own (its matrices, its transfer function, its settled
/// states), which an error blames so that a study file can point at the key that gave it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantPart {
    /// `A`, `B` or `C`, whose shape is wrong
    Shape(Matrix),
    /// an entry of `A`, `B` or `C`, by row and column (each below the largest order, 16)
    Entry(Matrix, u8, u8),
    /// the numerator of the plant's transfer function
    Numerator,
    /// the denominator of the plant's transfer function
    Denominator,
    /// the states settling is judged on: the entry at this place of their list (the first
    /// refused, so at most 16: those before it are distinct states of at most 16)
    Settled(u8),
}

/// In words, as messages name it: `plant matrix`, `plant matrix entry`, …
impl fmt::Display for PlantPart {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PlantPart::Shape(_) => "plant matrix",
            PlantPart::Entry(..) => "plant matrix entry",
            PlantPart::Numerator => "plant numerator",
            PlantPart::Denominator => "plant denominator",
            PlantPart::Settled(_) => "settled state",
        })
    }
}

/// The words of a reason that names settings, each worded by a front end as it words the
/// field an error blames, so that the reason says the same for every front end but the names.
///
/// ```
/// use naive_control::error::{Setting, Words};
/// let reason = Words::new().text("only the noise test takes ").field(Setting::Seed);
/// assert_eq!(reason.to_string(), "only the noise test takes seed");
/// assert_eq!(reason.worded(|_| "--seed").to_string(), "only the noise test takes --seed");
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Words(Vec<Word>);

/// A piece of [`Words`].
#[derive(Debug, Clone, PartialEq)]
enum Word {
    Text(Cow<'static, str>),
    Field(Field),
}

impl Words {
    /// No words yet.
    pub fn new() -> Words {
        Words::default()
    }

    /// These words, then `text`.
    pub fn text(mut self, text: impl Into<Cow<'static, str>>) -> Words {
        self.0.push(Word::Text(text.into()));
        self
    }

    /// These words, then the name of `field`.
    pub fn field(mut self, field: impl Into<Field>) -> Words {
        self.0.push(Word::Field(field.into()));
        self
    }

    /// These words with each setting worded by `names`.
    pub fn worded(&self, names: fn(Setting) -> &'static str) -> Words {
        Words(
            self.0
                .iter()
                .map(|word| match word {
                    Word::Field(field) => Word::Field(field.worded(names)),
                    text => text.clone(),
                })
                .collect(),
        )
    }
}

impl From<String> for Words {
    fn from(text: String) -> Words {
        Words::new().text(text)
    }
}

impl From<&'static str> for Words {
    fn from(text: &'static str) -> Words {
        Words::new().text(text)
    }
}

impl fmt::Display for Words {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for word in &self.0 {
            match word {
                Word::Text(text) => f.write_str(text)?,
                Word::Field(field) => write!(f, "{field}")?,
            }
        }
        Ok(())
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
            Field::Role(role) => f.write_str(role.name()),
            Field::LawPart(part) => write!(f, "{part}"),
            Field::PlantPart(part) => write!(f, "{part}"),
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
    /// A setting or a file given where it does not apply, for a reason that names other
    /// settings (such as the job that takes it).
    #[error("malformed {what} '{text}': {reason}")]
    NotApplicable {
        /// what was given, e.g. the setting `frequency`
        what: Field,
        /// the text given
        text: String,
        /// why it does not apply here, and where it does
        reason: Words,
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
        /// what is wrong (which may name a setting, such as the overrides given with the file)
        reason: Words,
    },
    /// A file that cannot be read.
    #[error("cannot read {what} '{path}': {reason}")]
    Unreadable {
        /// what was being read: a setting (`config`) or a role (`study file`)
        what: Field,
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
        /// the setting that gave the path (`out`) or its role (`output folder`)
        what: Field,
        /// the path given
        path: String,
        /// why it cannot be written (which may name another setting, such as the output it
        /// would overwrite)
        reason: Words,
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
            ConfigError::Malformed { what, .. } | ConfigError::Unreadable { what, .. } => {
                *what = what.worded(names)
            }
            ConfigError::NotApplicable { what, reason, .. }
            | ConfigError::OutputPath { what, reason, .. } => {
                *what = what.worded(names);
                *reason = reason.worded(names);
            }
            ConfigError::StudyFile { reason, .. } => *reason = reason.worded(names),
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
            | ConfigError::Design { .. }
            | ConfigError::Unmergeable { .. }
            | ConfigError::NotOdd { .. } => {}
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

/// A point of the wrong length, as the initial point it was to be.
impl From<crate::base::PointLengthError> for ConfigError {
    fn from(e: crate::base::PointLengthError) -> Self {
        ConfigError::Malformed {
            what: Field::named("initial point"),
            reason: e.to_string(),
            text: e.text,
        }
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
