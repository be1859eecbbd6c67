//! [`LawDefinition`] (a law's name, parameter table and constructor) and [`AnyController`] (a
//! law built from it at some parameters, as a study holds it).

use super::StudyLaw;
use crate::control::{
    check_oddness, Controller, ControllerId, LawSink, Properties, StateSpaceMatrices,
};
use crate::error::{ConfigError, Field, Setting};
use crate::interned;
use crate::params::{ParamSpec, Params, SearchRange};
use crate::plant::{PlantModel, PlantSet};
use std::fmt;
use std::sync::Arc;

/// Builds the erased law from parameters.
type Make<S> = dyn Fn(&Params) -> Result<Arc<dyn StudyLaw<S>>, ConfigError> + Send + Sync;

struct Definition<S> {
    name: &'static str,
    params: &'static [ParamSpec],
    builtin: Option<ControllerId>,
    properties: Option<Properties>,
    make: Box<Make<S>>,
}

/// A law as the tuner and the studies know it: its name (the id in results, tables and
/// figures), its parameter table (nominal values, allowed ranges, search ranges) and its
/// constructor. Cheap to clone.
///
/// The built-in laws' definitions come from their registry rows
/// ([`ControllerId::definition`]); a law of one's own needs a name that no other law of the
/// study has, a `&'static` table of [`ParamSpec`]s and a function from [`Params`] to the law.
pub struct LawDefinition<S: PlantSet = PlantModel>(Arc<Definition<S>>);

impl<S: PlantSet> Clone for LawDefinition<S> {
    fn clone(&self) -> Self {
        LawDefinition(Arc::clone(&self.0))
    }
}

impl<S: PlantSet> fmt::Debug for LawDefinition<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LawDefinition")
            .field("name", &self.0.name)
            .field("params", &self.0.params.len())
            .finish()
    }
}

/// A [`LawSink`] erasing the law it receives for the plant set `S`.
pub(super) struct EraseSink<S> {
    plants: std::marker::PhantomData<fn() -> S>,
}

/// The sink erasing a built-in law for the plant set `S`.
pub(super) fn erase_sink<S>() -> EraseSink<S> {
    EraseSink {
        plants: std::marker::PhantomData,
    }
}

impl<S: PlantSet> LawSink for EraseSink<S> {
    type Output = Arc<dyn StudyLaw<S>>;

    fn accept<C: Controller + 'static>(self, law: C) -> Self::Output {
        Arc::new(law)
    }
}

/// What is wrong with `name` as the name of a law of one's own, if anything: it must be 1 to
/// 64 letters, digits, `-` or `_`, and not a built-in id (results name laws by it).
///
/// ```
/// use naive_control::engine::law_name_problem;
/// assert_eq!(law_name_problem("filtered-pd"), None);
/// assert!(law_name_problem("pd").unwrap().contains("built-in"));
/// assert!(law_name_problem("a b").is_some());
/// ```
pub fn law_name_problem(name: &str) -> Option<String> {
    let valid = !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if !valid {
        return Some(format!(
            "'{name}' is not a name: use 1 to 64 letters, digits, '-' or '_'"
        ));
    }
    name.parse::<ControllerId>()
        .is_ok()
        .then(|| format!("'{name}' is a built-in controller's id"))
}

/// Refuse `name` as the name of a law of one's own, with [`law_name_problem`]'s reason.
///
/// ```
/// use naive_control::engine::check_law_name;
/// assert!(check_law_name("filtered-pd").is_ok());
/// let error = check_law_name("pd").unwrap_err().to_string();
/// assert_eq!(error, "malformed name 'pd': 'pd' is a built-in controller's id");
/// ```
pub fn check_law_name(name: &str) -> Result<(), ConfigError> {
    match law_name_problem(name) {
        Some(reason) => Err(ConfigError::Malformed {
            what: Field::named("name"),
            text: name.to_string(),
            reason,
        }),
        None => Ok(()),
    }
}

/// Refuse two of `controllers` with one name: results, tables, figures and overrides name
/// each controller by it, so a second one would be read as the first. A law and the same law
/// inside the ad hoc integrator are two (the results tell them apart by their `integrator`,
/// and Table 3 runs them side by side); the same law inside two integrators is not.
/// [`Study::work`](crate::experiment::Study::work), `TestStudy::build`, `MonteCarlo::new`,
/// `WorstCaseSearch::new` and `margins_work` check their controllers with it, so every front
/// end refuses them before anything runs.
///
/// ```
/// use naive_control::control::ControllerId;
/// use naive_control::engine::check_distinct_names;
/// let pd = ControllerId::Pd.build_nominal()?;
/// let lqg = ControllerId::LqgFullState.build_nominal()?;
/// let integral = pd.clone().with_integrator(0.1)?;
/// assert!(check_distinct_names(&[pd.clone(), lqg.clone(), integral.clone()]).is_ok());
/// let error = check_distinct_names(&[pd.clone(), lqg, pd]).unwrap_err().to_string();
/// assert!(error.contains("controllers 1 and 3 are both the built-in 'pd'"), "{error}");
/// let other_gain = integral.clone().with_integrator(0.2)?;
/// assert!(check_distinct_names(&[integral, other_gain]).is_err());
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
pub fn check_distinct_names<S: PlantSet>(
    controllers: &[AnyController<S>],
) -> Result<(), ConfigError> {
    for (second, law) in controllers.iter().enumerate() {
        let Some(first) = controllers[..second].iter().position(|c| {
            c.name() == law.name() && c.integrator().is_some() == law.integrator().is_some()
        }) else {
            continue;
        };
        let inside = match law.integrator() {
            Some(_) => " inside the ad hoc integrator",
            None => "",
        };
        let both = match law.builtin() {
            Some(_) => format!("both the built-in '{}'{inside}", law.name()),
            None => format!("both named '{}'{inside}", law.name()),
        };
        let advice = match law.builtin() {
            Some(_) => "run each setting of a built-in law in a study of its own",
            None => "give each law a name of its own",
        };
        return Err(ConfigError::Malformed {
            what: Setting::Controllers.into(),
            text: controllers
                .iter()
                .map(|c| c.name())
                .collect::<Vec<_>>()
                .join(","),
            reason: format!(
                "controllers {} and {} are {both}: results name each controller by its name, \
                 so {advice}",
                first + 1,
                second + 1
            ),
        });
    }
    Ok(())
}

impl LawDefinition {
    /// [`LawDefinition::state_space_on`] on the paper's plants ([`PlantModel`]). It is not
    /// generic, so the law's step loops are compiled once, here, whichever crate calls it.
    ///
    /// ```
    /// use naive_control::control::{Sensing, StateSpaceMatrices};
    /// use naive_control::engine::LawDefinition;
    /// let pd = StateSpaceMatrices::new(Sensing::FullState, vec![], vec![], vec![], vec![vec![-1.0, -1.25]])?;
    /// let law = LawDefinition::state_space("pd-matrices", &pd, &|_| None)?;
    /// assert_eq!(law.nominal_params().get("d[0][1]"), -1.25);
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn state_space(
        name: &str,
        matrices: &StateSpaceMatrices,
        search: &dyn Fn(&str) -> Option<SearchRange>,
    ) -> Result<Self, ConfigError> {
        Self::state_space_on(name, matrices, search)
    }
}

impl<S: PlantSet> LawDefinition<S> {
    /// The law named `name` with parameter table `params`, built by `build` (which may refuse
    /// parameters with a [`ConfigError`]; every value is already within its `ParamSpec`'s
    /// allowed interval when `build` sees it). A name [`law_name_problem`] finds wrong, a
    /// built-in id among them, is refused. A law that says it is odd is checked at every
    /// build ([`check_oddness`]; a few dozen evaluations), since its parameters may change
    /// what it computes.
    pub fn new<C: Controller + 'static>(
        name: &'static str,
        params: &'static [ParamSpec],
        build: fn(&Params) -> Result<C, ConfigError>,
    ) -> Result<Self, ConfigError> {
        check_law_name(name)?;
        Ok(LawDefinition(Arc::new(Definition {
            name,
            params,
            builtin: None,
            properties: None,
            make: Box::new(move |p| {
                let law = build(p)?;
                check_oddness(name, &law)?;
                Ok(Arc::new(law))
            }),
        })))
    }

    /// A law already built, without parameters, named `name` (interned, see
    /// [`crate::interned`]): every build is a copy of `law`. For a law the tuner cannot vary,
    /// such as one written in another language and called through a handle. A name
    /// [`law_name_problem`] finds wrong is refused. A law that says it is odd is checked
    /// once, here ([`check_oddness`]), and every build of a law that fails the check is
    /// refused with the point where it failed.
    pub fn fixed<C: Controller + 'static>(name: &str, law: C) -> Result<Self, ConfigError> {
        check_law_name(name)?;
        let name = interned::name(name);
        let oddness = check_oddness(name, &law);
        Ok(LawDefinition(Arc::new(Definition {
            name,
            params: &[],
            builtin: None,
            properties: None,
            make: Box::new(move |_| {
                oddness.clone()?;
                Ok(Arc::new(law.clone()))
            }),
        })))
    }

    /// The same law, with Table 1 properties to show in tables.
    pub fn with_properties(self, properties: Properties) -> Self {
        let mut definition = self.into_inner();
        definition.properties = Some(properties);
        LawDefinition(Arc::new(definition))
    }

    fn into_inner(self) -> Definition<S> {
        match Arc::try_unwrap(self.0) {
            Ok(definition) => definition,
            // Shared: a fresh definition with the same constructor.
            Err(shared) => {
                let shared = Arc::clone(&shared);
                Definition {
                    name: shared.name,
                    params: shared.params,
                    builtin: shared.builtin,
                    properties: shared.properties,
                    make: Box::new(move |p| (shared.make)(p)),
                }
            }
        }
    }

    /// The state-space law `matrices` (see [`StateSpaceMatrices`]) named `name`, on the plant
    /// set `S`: its parameters are the matrices' entries, `search` gives the tuner's range of
    /// an entry by its name (`a[0][1]`, `d[0][0]`, …; `None`: fixed). The name and table are
    /// interned ([`crate::interned`]); a name [`law_name_problem`] finds wrong is refused. On
    /// the paper's plants, [`LawDefinition::state_space`].
    pub fn state_space_on(
        name: &str,
        matrices: &StateSpaceMatrices,
        search: &dyn Fn(&str) -> Option<SearchRange>,
    ) -> Result<Self, ConfigError> {
        check_law_name(name)?;
        Ok(LawDefinition(Arc::new(Definition {
            name: interned::name(name),
            params: matrices.param_table(search),
            builtin: None,
            properties: Some(matrices.properties()),
            make: Box::new(|p| Ok(StateSpaceMatrices::from_params(p)?.build(erase_sink()))),
        })))
    }

    /// The definition of the built-in law `id` (see [`ControllerId::definition`]).
    pub(super) fn for_builtin(id: ControllerId, make: Box<Make<S>>) -> Self {
        LawDefinition(Arc::new(Definition {
            name: id.as_str(),
            params: id.param_specs(),
            builtin: Some(id),
            properties: Some(id.properties()),
            make,
        }))
    }

    /// The law's name.
    pub fn name(&self) -> &'static str {
        self.0.name
    }

    /// The parameter table.
    pub fn param_specs(&self) -> &'static [ParamSpec] {
        self.0.params
    }

    /// Which built-in law this is, if it is one.
    pub fn builtin(&self) -> Option<ControllerId> {
        self.0.builtin
    }

    /// The Table 1 properties, if known.
    pub fn properties(&self) -> Option<Properties> {
        self.0.properties
    }

    /// The nominal parameters.
    pub fn nominal_params(&self) -> Params {
        Params::nominal(self.0.name, self.0.params)
    }

    /// Build the law at `params` (whose table must be this law's).
    pub fn build(&self, params: &Params) -> Result<AnyController<S>, ConfigError> {
        if params.controller() != self.0.name {
            return Err(ConfigError::Malformed {
                what: Field::named("parameters"),
                text: params.controller().to_string(),
                reason: format!("they are not the parameters of '{}'", self.0.name),
            });
        }
        let law = (self.0.make)(params)?;
        Ok(AnyController {
            definition: self.clone(),
            params: params.clone(),
            law,
            integrator: None,
        })
    }

    /// Build the law at its nominal parameters.
    pub fn build_nominal(&self) -> Result<AnyController<S>, ConfigError> {
        self.build(&self.nominal_params())
    }
}

/// A built, validated law as a study holds it: its definition, the parameters it was built
/// from, and the law behind [`StudyLaw`] (one dynamic call per batch of runs, a monomorphised
/// step loop inside). Cheap to clone.
pub struct AnyController<S: PlantSet = PlantModel> {
    definition: LawDefinition<S>,
    params: Params,
    law: Arc<dyn StudyLaw<S>>,
    integrator: Option<f64>,
}

impl<S: PlantSet> Clone for AnyController<S> {
    fn clone(&self) -> Self {
        AnyController {
            definition: self.definition.clone(),
            params: self.params.clone(),
            law: Arc::clone(&self.law),
            integrator: self.integrator,
        }
    }
}

impl<S: PlantSet> fmt::Debug for AnyController<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("AnyController")
            .field("name", &self.name())
            .field("params", &self.params)
            .field("integrator", &self.integrator)
            .finish()
    }
}

impl<S: PlantSet> AnyController<S> {
    /// The law's name: its id in results, tables and figures.
    pub fn name(&self) -> &'static str {
        self.definition.name()
    }

    /// Which built-in law this is, if it is one.
    pub fn builtin(&self) -> Option<ControllerId> {
        self.definition.builtin()
    }

    /// The law's definition (to rebuild it at other parameters).
    pub fn definition(&self) -> &LawDefinition<S> {
        &self.definition
    }

    /// The parameters the law was built from.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The law, for the driver.
    pub fn law(&self) -> &dyn StudyLaw<S> {
        &*self.law
    }

    /// The same law with the ad hoc integrator of Fig. 9, gain `gain ≥ 0` (finite):
    /// `u = u_law − gain·z`, `ż = y1`, the measured position error `q1 − r`. The integrator
    /// is a state of the closed loop, not of the law (see [`crate::sim`]): the law restarts
    /// without it, and with `gain = 0` the command is the law's, bit for bit.
    pub fn with_integrator(mut self, gain: f64) -> Result<Self, ConfigError> {
        if !(gain.is_finite() && gain >= 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Setting::Integrator.into(),
                value: gain,
                allowed: "[0, inf): the ad hoc integrator's gain k_I".into(),
            });
        }
        self.integrator = Some(gain);
        Ok(self)
    }

    /// The ad hoc integrator's gain, if one is wrapped around the law.
    pub fn integrator(&self) -> Option<f64> {
        self.integrator
    }
}
