//! The fields that say what made a result and how it was simulated, written by every result
//! that has them as one struct flattened into its JSON (`#[serde(flatten)]`), at the place the
//! fields have in that JSON (conventions §6.3, §8).

use crate::base::json_number;
use crate::sim::SimConfig;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// What made a result: the library's version and, where the result records one, the command
/// line that ran it. Every result that says what made it flattens this one struct at the place
/// of `version` in its JSON; a result without a command line (a study's, which `sweep`, the
/// report and a study file all write) leaves `command` out.
///
/// ```
/// use naive_control::experiment::Provenance;
///
/// let made = Provenance::of("naive-control worst-case --budget 30");
/// let text = serde_json::to_string(&made).unwrap();
/// assert_eq!(
///     text,
///     format!(r#"{{"version":"{}","command":"naive-control worst-case --budget 30"}}"#, naive_control::VERSION)
/// );
/// assert_eq!(serde_json::from_str::<Provenance>(&text).unwrap(), made);
/// assert_eq!(
///     serde_json::to_string(&Provenance::library()).unwrap(),
///     format!(r#"{{"version":"{}"}}"#, naive_control::VERSION)
/// );
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Provenance {
    /// library version (this library's when made here; owned when read back from JSON)
    pub version: Cow<'static, str>,
    /// the command line (without `--shard`), for the results that record one
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<String>,
}

impl Provenance {
    /// This version of the library, run by `command`.
    pub fn of(command: &str) -> Self {
        Provenance {
            version: Cow::Borrowed(crate::VERSION),
            command: Some(command.to_string()),
        }
    }

    /// This version of the library, for a result that records no command line.
    pub fn library() -> Self {
        Provenance {
            version: Cow::Borrowed(crate::VERSION),
            command: None,
        }
    }

    /// The command line recorded, empty where the result records none.
    pub fn command(&self) -> &str {
        self.command.as_deref().unwrap_or_default()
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConfigEcho {
    /// integration step, s
    #[serde(deserialize_with = "json_number::number")]
    pub dt: f64,
    /// horizon, s
    #[serde(deserialize_with = "json_number::number")]
    pub horizon: f64,
    /// settling-circle radius
    #[serde(deserialize_with = "json_number::number")]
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
