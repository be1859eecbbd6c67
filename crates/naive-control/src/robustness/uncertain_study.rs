//! What a Monte Carlo samples and a worst case searches: the study whose condition the
//! uncertain keys change, checked the same way for both.

use super::montecarlo::check_uncertain;
use crate::base::InitialPoint;
use crate::engine::{check_distinct_names, AnyController};
use crate::error::ConfigError;
use crate::experiment::{check_plant_runs, check_reference};
use crate::plant::{PlantModel, PlantSet};
use crate::scenario::{ConditionSpec, Uncertainty};
use crate::sim::SimConfig;

/// The study of a box of uncertain keys on the plant set `S` (by default the paper's plants):
/// the plant and condition the keys change, the keys, the controllers, the run settings and
/// the initial conditions each point screens.
#[derive(Debug, Clone)]
pub struct UncertainStudy<S: PlantSet = PlantModel> {
    /// the plant every point's condition changes (for the paper's plants, the nominal)
    pub plant: S,
    /// the condition every point starts from (a study file's `[condition]`)
    pub base: ConditionSpec,
    /// the uncertain keys, in order; their ranges make the box
    pub uncertain: Vec<Uncertainty>,
    /// the controllers
    pub controllers: Vec<AnyController<S>>,
    /// the run settings
    pub config: SimConfig,
    /// the initial conditions each point screens
    pub initial: Vec<InitialPoint>,
}

impl<S: PlantSet> UncertainStudy<S> {
    /// Check the study before anything runs: the initial conditions, the plant's step and the
    /// outputs the laws read ([`check_plant_runs`]), the box ([`check_uncertain`]), a
    /// reference the plant cannot follow ([`check_reference`]) and the controllers' names
    /// distinct ([`check_distinct_names`]).
    pub fn check(&self) -> Result<(), ConfigError> {
        check_plant_runs(&self.plant, &self.controllers, &self.initial, &self.config)?;
        check_uncertain(&self.plant, &self.base, &self.uncertain, &self.config)?;
        if let Ok(condition) = self.base.condition_on(&self.plant, &self.config) {
            check_reference(&condition)?;
            for controller in &self.controllers {
                crate::experiment::check_sampling(controller, &condition.env, &self.config)?;
            }
        }
        self.check_discrete_laws_are_not_resampled()?;
        check_distinct_names(&self.controllers)
    }

    /// Refuse an uncertain sample period with a discrete-time law: every sample would have to
    /// run it at its own period (conventions §2.16).
    fn check_discrete_laws_are_not_resampled(&self) -> Result<(), ConfigError> {
        let drawn = self
            .uncertain
            .iter()
            .any(|u| u.knob == crate::scenario::Knob::SamplePeriod);
        match self
            .controllers
            .iter()
            .find(|c| c.law().discrete_period().is_some())
        {
            Some(law) if drawn => Err(ConfigError::Malformed {
                what: crate::error::Field::named("sample_period"),
                text: law.name().to_string(),
                reason: "a discrete-time law runs at its own period: sample_period cannot be \
                         uncertain with it"
                    .into(),
            }),
            _ => Ok(()),
        }
    }
}
