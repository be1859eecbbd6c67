//! Which controllers a job runs, with which parameters: the shared piece of every request that
//! selects laws by name (a built-in id, or a law the program registered).

use super::Setting;
use crate::control::ControllerId;
use crate::engine::{AnyController, LawId};
use crate::error::ConfigError;
use crate::setup::{
    build_controllers, check_no_repeats, overrides_from_toml, parse_controller_list_or, Override,
    MAX_CONFIG_BYTES,
};
use std::path::{Path, PathBuf};

/// The controllers of a job by their ids, their parameter overrides and the ad hoc integrator
/// they are wrapped in.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ControllerSelection {
    /// comma-separated names (`None`: the job's default list)
    pub ids: Option<String>,
    /// `ID.PARAM=VALUE` overrides, which win over the file's
    pub set: Vec<String>,
    /// a TOML file of overrides (conventions §6.2)
    pub config: Option<PathBuf>,
    /// the gain of the ad hoc integrator (Fig. 9) every controller is wrapped in
    pub integrator: Option<f64>,
}

impl ControllerSelection {
    /// The controllers `ids` (comma separated) at their paper tuning.
    pub fn of_ids(ids: &str) -> Self {
        ControllerSelection {
            ids: Some(ids.to_string()),
            ..ControllerSelection::default()
        }
    }

    /// The checked controllers: the ids (else `default`), the overrides applied, each wrapped
    /// in the integrator when one is asked for.
    pub fn controllers(&self, default: &[ControllerId]) -> Result<Vec<AnyController>, ConfigError> {
        let ids = parse_controller_list_or(self.ids.as_deref(), default)?;
        let overrides = overrides(self.config.as_deref(), &self.set)?;
        let controllers = build_controllers(&ids, &overrides)?;
        match self.integrator {
            None => Ok(controllers),
            Some(gain) => controllers
                .into_iter()
                .map(|c| c.with_integrator(gain))
                .collect(),
        }
    }
}

/// The controllers of a job: built-in ones selected by id, or laws a front end built itself
/// (Python's `Controller` objects).
#[derive(Debug, Clone)]
pub enum Controllers {
    /// controllers by name
    Selected(ControllerSelection),
    /// laws given built
    Given(Vec<AnyController>),
}

impl Controllers {
    /// The checked controllers (see [`ControllerSelection::controllers`]).
    pub fn controllers(&self, default: &[ControllerId]) -> Result<Vec<AnyController>, ConfigError> {
        match self {
            Controllers::Selected(selection) => selection.controllers(default),
            Controllers::Given(laws) => Ok(laws.clone()),
        }
    }
}

/// The overrides of a config file (if any) followed by the `set` items, which win.
pub fn overrides(config: Option<&Path>, set: &[String]) -> Result<Vec<Override>, ConfigError> {
    let mut all = match config {
        Some(path) => {
            let text =
                crate::input::read_text(&Setting::ConfigFile.into(), path, MAX_CONFIG_BYTES)?;
            overrides_from_toml(&text).map_err(|e| ConfigError::Malformed {
                what: Setting::ConfigFile.into(),
                text: path.display().to_string(),
                reason: match e {
                    ConfigError::Malformed { reason, .. } => reason,
                    other => other.to_string(),
                },
            })?
        }
        None => Vec::new(),
    };
    all.extend(set_items::<LawId>(set)?);
    Ok(all)
}

/// The `set` items, each parsed with its controller named as `C` (a built-in id or a study
/// file's name); a parameter set twice is refused.
pub fn set_items<C>(set: &[String]) -> Result<Vec<Override<C>>, ConfigError>
where
    C: std::str::FromStr + PartialEq + std::fmt::Display,
    ConfigError: From<C::Err>,
{
    let given: Vec<Override<C>> = set
        .iter()
        .map(|item| item.parse::<Override<C>>())
        .collect::<Result<_, _>>()?;
    check_no_repeats(&given)?;
    Ok(given)
}
