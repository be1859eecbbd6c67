//! The built-in laws as [`LawDefinition`]s and [`AnyController`]s: the registry's rows given
//! a constructor for any plant set.

use super::controller::erase_sink;
use super::{AnyController, LawDefinition, StudyLaw};
use crate::control::{Controller, ControllerId, LawSink};
use crate::error::{ConfigError, Field};
use crate::params::Params;
use crate::plant::PlantSet;
use std::any::Any;
use std::marker::PhantomData;
use std::sync::Arc;

impl ControllerId {
    /// The law's definition for studies on the paper's plants. Not generic, so the law's step
    /// loops are compiled once, in this crate, whichever crate asks.
    pub fn definition(self) -> LawDefinition {
        self.definition_for()
    }

    /// The law's definition for studies on the plant set `S`. Whichever law `self` is, this
    /// compiles the step loops of every built-in law on `S` (the law is chosen at run time);
    /// [`ControllerId::definition_as`] compiles one law's.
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

    /// Build the law with its nominal tuning for studies on the plant set `S` (see
    /// [`ControllerId::definition_for`]).
    pub fn build_nominal_for<S: PlantSet>(self) -> Result<AnyController<S>, ConfigError> {
        self.definition_for::<S>().build_nominal()
    }

    /// The law's definition for studies on the plant set `S`, given the law's type `C` (see
    /// [`crate::control`]): the same law as [`ControllerId::definition_for`], with the step
    /// loops of `C` alone compiled on `S`, so a crate with a plant of its own that uses a few
    /// built-in laws compiles those. An error if `C` is not the type of `self`.
    ///
    /// ```
    /// use naive_control::control::{ControllerId, Lqg, Pd};
    /// use naive_control::plant::DoubleIntegrator;
    /// let pd = ControllerId::Pd.definition_as::<Pd, DoubleIntegrator>()?;
    /// assert_eq!(pd.name(), "pd");
    /// assert!(ControllerId::Pd.definition_as::<Lqg, DoubleIntegrator>().is_err());
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn definition_as<C: Controller + 'static, S: PlantSet>(
        self,
    ) -> Result<LawDefinition<S>, ConfigError> {
        if !self.construct(&self.nominal_params(), IsType::<C>(PhantomData))? {
            return Err(self.not_of_type::<C>());
        }
        Ok(LawDefinition::for_builtin(
            self,
            Box::new(move |p| {
                let law = self.construct(p, AsType::<C>(PhantomData))?;
                // The type was checked above, and a law's type does not depend on its
                // parameters.
                let law = law.ok_or_else(|| self.not_of_type::<C>())?;
                Ok(Arc::new(law) as Arc<dyn StudyLaw<S>>)
            }),
        ))
    }

    /// The error of [`ControllerId::definition_as`] given a type `C` that is not the law's.
    fn not_of_type<C>(self) -> ConfigError {
        ConfigError::Malformed {
            what: Field::named("law type"),
            text: std::any::type_name::<C>().to_string(),
            reason: format!("it is not the type of the built-in law '{self}'"),
        }
    }

    /// [`ControllerId::build_nominal_for`] through [`ControllerId::definition_as`].
    pub fn build_nominal_as<C: Controller + 'static, S: PlantSet>(
        self,
    ) -> Result<AnyController<S>, ConfigError> {
        self.definition_as::<C, S>()?.build_nominal()
    }
}

/// A [`LawSink`] telling whether the law it receives is a `C`.
struct IsType<C>(PhantomData<fn() -> C>);

impl<C: 'static> LawSink for IsType<C> {
    type Output = bool;

    fn accept<D: Controller + 'static>(self, _law: D) -> bool {
        std::any::TypeId::of::<D>() == std::any::TypeId::of::<C>()
    }
}

/// A [`LawSink`] giving back the law it receives if it is a `C`. Only `C`'s step loops are
/// compiled: the law is never erased as any other type.
struct AsType<C>(PhantomData<fn() -> C>);

impl<C: 'static> LawSink for AsType<C> {
    type Output = Option<C>;

    fn accept<D: Controller + 'static>(self, law: D) -> Option<C> {
        let mut law = Some(law);
        (&mut law as &mut dyn Any)
            .downcast_mut::<Option<C>>()
            .and_then(Option::take)
    }
}
