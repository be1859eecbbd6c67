//! The library's errors blame a [`Setting`] of a job; the user typed a flag. This names each
//! setting by its flag for the error messages.

use naive_control::error::{ConfigError, OutputError};
use naive_control::request::Setting;

/// The flag that sets `setting`, for the library's requests and errors to name it by.
pub fn flag(setting: Setting) -> &'static str {
    match setting {
        Setting::Seed => "--seed",
        Setting::Frequency => "--frequency",
        Setting::Amplitude => "--amplitude",
        Setting::At => "--at",
        Setting::Budget => "--budget",
        Setting::Sample => "--sample",
        Setting::Samples => "--samples",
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
        Setting::Values => "--values",
        Setting::M0 => "--m0",
        Setting::Integrator => "--integrator",
        Setting::Controllers => "--controllers",
        Setting::Controller => "--controller",
        Setting::Override => "--set item",
        Setting::Params => "--params",
        Setting::Objective => "--objective",
        Setting::MaxChattering => "--max-chattering",
        Setting::Tests => "--tests",
        Setting::Key => "--key",
        Setting::Tol => "--tol",
        Setting::Dt => "--dt",
        Setting::Horizon => "--horizon",
        Setting::MaxSteps => "--max-steps",
        Setting::MaxMemory => "--max-memory",
        Setting::Merged => "OUT",
        Setting::All => "--all",
        Setting::Plant => "--plant",
        // (the command line takes initial conditions from a study file only)
        Setting::Initial => "[initial_conditions]",
    }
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
        Some(config) => config.naming(flag).to_string(),
        None => error.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use naive_control::error::Field;

    #[test]
    fn settings_are_named_by_their_flags() {
        let error = ConfigError::TooMuchWork {
            estimate: "2e12 RK4 steps".into(),
            limit: "1e11 steps".into(),
            name: Setting::MaxSteps.into(),
            step: Setting::Dt.into(),
            horizon: Setting::Horizon.into(),
        };
        let text = error.naming(flag).to_string();
        assert!(
            text.contains("raise it with --max-steps")
                && text.contains("a larger --dt, a shorter --horizon"),
            "{text}"
        );
        let range = ConfigError::OutOfRange {
            name: Field::named("pd.k1"),
            value: -1.0,
            allowed: "(0, inf)".into(),
        };
        assert_eq!(range.naming(flag), range);
        let wrapped = OutputError::Config(ConfigError::Malformed {
            what: Setting::M0.into(),
            text: "x".into(),
            reason: "why".into(),
        });
        assert_eq!(message(&wrapped), "malformed --m0 'x': why");
        let amplitude = ConfigError::OutOfRange {
            name: Field::named("amplitude"),
            value: 0.0,
            allowed: "(0, inf)".into(),
        };
        assert_eq!(message(&amplitude), amplitude.to_string());
    }
}
