//! The settings a request's messages name, and how a front end words them.

/// A setting that a request checks and names when it refuses a value. Each front end words
/// it its own way (the command line as a flag, `--seed`; Python as a keyword, `seed`), through
/// the [`Names`] it hands the request.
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
        }
    }
}

/// How a front end words a [`Setting`] in a message.
pub type Names = fn(Setting) -> &'static str;

/// The [`Names`] of the library itself: each setting by its [`Setting::key`].
pub fn keys(setting: Setting) -> &'static str {
    setting.key()
}
