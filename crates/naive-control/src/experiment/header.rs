//! The fields that say what made a result and how it was simulated, written by every result
//! that has them as one struct flattened into its JSON (`#[serde(flatten)]`), at the place the
//! fields have in that JSON (conventions §6.3, §8).

use crate::sim::SimConfig;
use serde::Serialize;

/// What made a result: the library's version and the command line that ran it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Provenance {
    /// library version
    pub version: &'static str,
    /// the command line (without `--shard`)
    pub command: String,
}

impl Provenance {
    /// This version of the library, run by `command`.
    pub fn of(command: &str) -> Self {
        Provenance {
            version: crate::VERSION,
            command: command.to_string(),
        }
    }
}

/// How a result's runs were simulated, echoed from their `SimConfig`: the step, the horizon and
/// the settling circle.
///
/// ```
/// use naive_control::experiment::ConfigEcho;
/// use naive_control::sim::SimConfig;
///
/// let settings = ConfigEcho::of(&SimConfig::new(0.01, 30.0).unwrap());
/// assert_eq!(
///     serde_json::to_string(&settings).unwrap(),
///     r#"{"dt":0.01,"horizon":30.0,"settle_radius":0.01}"#
/// );
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConfigEcho {
    /// integration step, s
    pub dt: f64,
    /// horizon, s
    pub horizon: f64,
    /// settling-circle radius
    pub settle_radius: f64,
}

impl ConfigEcho {
    /// The settings of runs made with `config`.
    pub fn of(config: &SimConfig) -> Self {
        ConfigEcho {
            dt: config.dt,
            horizon: config.horizon,
            settle_radius: config.settle_radius,
        }
    }
}
