//! The library names its settings (`values`, `m0`, `dt`, …); the user typed flags. This table
//! maps one to the other for the error messages.

use naive_control::error::{ConfigError, OutputError};
use naive_control::request::Setting;

/// The flag that sets `setting`, for the library's requests to name it by.
pub fn flag(setting: Setting) -> &'static str {
    match setting {
        Setting::Seed => "--seed",
        Setting::Frequency => "--frequency",
        Setting::Amplitude => "--amplitude",
        Setting::At => "--at",
        Setting::Budget => "--budget",
        Setting::Sample => "--sample",
        Setting::Study => "--study",
        Setting::Uncertain => "--uncertain",
        Setting::Figures => "--figures",
        Setting::Out => "--out",
        Setting::Svg => "--svg",
        Setting::Html => "--html",
        Setting::Q1 => "--q1",
        Setting::Q2 => "--q2",
        Setting::Every => "--every",
        Setting::ConfigFile => "--config file",
        Setting::Set => "--set",
        Setting::MarginTol => "--margin-tol",
        Setting::TuneBudget => "--tune-budget",
        Setting::MonteCarlo => "`naive-control montecarlo FILE --samples N`",
    }
}

/// A library setting and the flag that sets it. `amplitude` is not here: the library also names
/// a disturbance test's `--values` so.
const FLAGS: &[(&str, &str)] = &[
    ("values", "--values"),
    ("m0", "--m0"),
    ("frequency", "--frequency"),
    ("integrator", "--integrator"),
    ("controllers", "--controllers"),
    ("override", "--set item"),
    ("params", "--params"),
    ("tests", "--tests"),
    ("tol", "--tol"),
    ("budget", "--budget"),
    ("tune_budget", "--tune-budget"),
    ("dt", "--dt"),
    ("horizon", "--horizon"),
    ("max_steps", "--max-steps"),
    ("max_memory", "--max-memory"),
];

/// The flag of the library setting `name`, or `name` itself when no flag sets it (a controller
/// parameter such as `pd.k1`, a physical quantity such as `omega_n`).
pub fn flag_of(name: &str) -> Option<&'static str> {
    FLAGS
        .iter()
        .find(|(setting, _)| *setting == name)
        .map(|&(_, flag)| flag)
}

fn flag_or(name: &'static str) -> &'static str {
    flag_of(name).unwrap_or(name)
}

/// `error` with the settings it names replaced by their flags.
pub fn with_flags(error: &ConfigError) -> ConfigError {
    let mut error = error.clone();
    match &mut error {
        ConfigError::OutOfRange { name, .. } => {
            if let Some(flag) = flag_of(name) {
                *name = flag.to_string();
            }
        }
        ConfigError::Malformed { what, .. }
        | ConfigError::Unreadable { what, .. }
        | ConfigError::OutputPath { what, .. } => *what = flag_or(what),
        ConfigError::TooMuchWork {
            name,
            step,
            horizon,
            ..
        } => {
            *name = flag_or(name);
            *step = flag_or(step);
            *horizon = flag_or(horizon);
        }
        ConfigError::UnknownController { .. }
        | ConfigError::UnknownParameter { .. }
        | ConfigError::Design { .. }
        | ConfigError::NotOdd { .. }
        | ConfigError::StudyFile { .. }
        | ConfigError::Unmergeable { .. } => {}
    }
    error
}

/// The message of one error of a chain, naming flags where it is a configuration error.
pub fn message(error: &(dyn std::error::Error + 'static)) -> String {
    let config =
        error
            .downcast_ref::<ConfigError>()
            .or_else(|| match error.downcast_ref::<OutputError>() {
                Some(OutputError::Config(config)) => Some(config),
                _ => None,
            });
    match config {
        Some(config) => with_flags(config).to_string(),
        None => error.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_are_named_by_their_flags() {
        let error = ConfigError::TooMuchWork {
            estimate: "2e12 RK4 steps".into(),
            limit: "1e11 steps".into(),
            name: "max_steps",
            step: "dt",
            horizon: "horizon",
        };
        let text = with_flags(&error).to_string();
        assert!(
            text.contains("raise it with --max-steps")
                && text.contains("a larger --dt, a shorter --horizon"),
            "{text}"
        );
        let range = ConfigError::OutOfRange {
            name: "pd.k1".into(),
            value: -1.0,
            allowed: "(0, inf)".into(),
        };
        assert_eq!(with_flags(&range), range);
        let wrapped = OutputError::Config(ConfigError::Malformed {
            what: "m0",
            text: "x".into(),
            reason: "why".into(),
        });
        assert_eq!(message(&wrapped), "malformed --m0 'x': why");
        assert_eq!(flag_of("amplitude"), None);
    }
}
