//! The built-in laws as [`LawDefinition`]s and [`AnyController`]s: the registry's rows given
//! a constructor for any plant set.

use super::controller::erase_sink;
use super::{AnyController, LawDefinition};
use crate::control::ControllerId;
use crate::error::ConfigError;
use crate::params::Params;
use crate::plant::PlantSet;

impl ControllerId {
    /// The law's definition for studies on the paper's plants. Not generic, so the law's step
    /// loops are compiled once, in this crate, whichever crate asks.
    pub fn definition(self) -> LawDefinition {
        self.definition_for()
    }

    /// The law's definition for studies on the plant set `S`.
    pub fn definition_for<S: PlantSet>(self) -> LawDefinition<S> {
        LawDefinition::for_builtin(self, Box::new(move |p| self.construct(p, erase_sink())))
    }

    /// Build the law from `params` for studies on the paper's plants.
    pub fn build(self, params: &Params) -> Result<AnyController, ConfigError> {
        self.definition().build(params)
    }

    /// Build the law with its nominal tuning, for studies on the paper's plants.
    pub fn build_nominal(self) -> Result<AnyController, ConfigError> {
        self.build(&self.nominal_params())
    }

    /// Build the law with its nominal tuning for studies on the plant set `S`.
    pub fn build_nominal_for<S: PlantSet>(self) -> Result<AnyController<S>, ConfigError> {
        self.definition_for::<S>().build_nominal()
    }
}
