//! The laws and plants a front end knows by name: the built-in laws, and the laws and plants
//! of one's own a program installs before it reads any input ([`Registry::install`]), so that
//! a crate with a law or a plant of its own gets every command, override and study file with
//! it by name.
//!
//! One registry per process, installed once: names are resolved deep inside study files,
//! `--set` overrides and requests that every front end builds, and the set of laws does not
//! change while a program runs. Threading a registry through each of those would give every
//! request a field that holds the same value everywhere. Until a program installs one, the
//! registry is empty: laws are the built-in ids alone, and no plant has a name.

use super::{AnyController, LawDefinition};
use crate::control::ControllerId;
use crate::error::{ConfigError, Field};
use crate::params::Params;
use crate::plant::{plant_name_problem, PlantModel};
use std::sync::OnceLock;

/// The laws of one's own a program knows by name, besides the built-in ones, and its plants
/// of one's own by name.
///
/// ```
/// use naive_control::control::{Controller, Measurement};
/// use naive_control::engine::{LawDefinition, Registry};
/// use naive_control::params::{Interval, ParamSpec, Params};
///
/// #[derive(Debug, Clone)]
/// struct OneGain(f64);
///
/// impl Controller for OneGain {
///     type State = [f64; 0];
///     fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
///         (-self.0 * (y.q1() + 2.0 * y.q2()), [])
///     }
/// }
///
/// const PARAMS: &[ParamSpec] = &[ParamSpec::real("k", 0.5, Interval::POSITIVE, "the gain")];
/// let one_gain = LawDefinition::new("one-gain", PARAMS, |p: &Params| Ok(OneGain(p.get("k"))))?;
/// let registry = Registry::new().with_law(one_gain.clone())?;
/// assert_eq!(registry.find_law("one-gain").map(|law| law.name()), Some("one-gain"));
/// // a second law of the same name is refused
/// assert!(registry.with_law(one_gain).is_err());
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct Registry {
    laws: Vec<LawDefinition>,
    plants: Vec<(String, PlantModel)>,
}

static INSTALLED: OnceLock<Registry> = OnceLock::new();

/// The most laws, and the most plants, of one's own a registry holds.
pub const MAX_REGISTERED: usize = 256;

impl Registry {
    /// No laws of one's own.
    pub fn new() -> Self {
        Registry::default()
    }

    /// The registry with `law` added. A name the registry already has is refused (a built-in
    /// id is refused when the law is defined, by [`LawDefinition::new`]).
    pub fn with_law(mut self, law: LawDefinition) -> Result<Self, ConfigError> {
        let refuse = |reason: String| ConfigError::Malformed {
            what: Field::named("law"),
            text: law.name().to_string(),
            reason,
        };
        if law.builtin().is_some() || law.name().parse::<ControllerId>().is_ok() {
            return Err(refuse(
                "it is a built-in law's name, which every program already knows".into(),
            ));
        }
        if self.find_law(law.name()).is_some() {
            return Err(refuse("a law of that name is already registered".into()));
        }
        if self.laws.len() >= MAX_REGISTERED {
            return Err(refuse(format!(
                "a registry holds at most {MAX_REGISTERED} laws of one's own"
            )));
        }
        self.laws.push(law);
        Ok(self)
    }

    /// The registry with `plant` added as `name` (1 to 64 letters, digits, `-` or `_`, as a
    /// study file's `[plant] name`). A name the registry already has is refused.
    pub fn with_plant(mut self, name: &str, plant: PlantModel) -> Result<Self, ConfigError> {
        let refuse = |reason: String| ConfigError::Malformed {
            what: Field::named("plant"),
            text: name.to_string(),
            reason,
        };
        if let Some(problem) = plant_name_problem(name) {
            return Err(refuse(problem));
        }
        if self.find_plant(name).is_some() {
            return Err(refuse("a plant of that name is already registered".into()));
        }
        if self.plants.len() >= MAX_REGISTERED {
            return Err(refuse(format!(
                "a registry holds at most {MAX_REGISTERED} plants"
            )));
        }
        self.plants.push((name.to_string(), plant));
        Ok(self)
    }

    /// The laws of one's own, in the order they were added.
    pub fn laws(&self) -> &[LawDefinition] {
        &self.laws
    }

    /// The law of one's own named `name`, if there is one.
    pub fn find_law(&self, name: &str) -> Option<&LawDefinition> {
        self.laws.iter().find(|law| law.name() == name)
    }

    /// The plants, by name, in the order they were added.
    pub fn plants(&self) -> &[(String, PlantModel)] {
        &self.plants
    }

    /// The plant named `name`, if there is one.
    pub fn find_plant(&self, name: &str) -> Option<&PlantModel> {
        self.plants
            .iter()
            .find(|(given, _)| given == name)
            .map(|(_, plant)| plant)
    }

    /// The plant named `name`, or why there is none: the error lists the registered names.
    pub fn plant(&self, name: &str) -> Result<&PlantModel, String> {
        self.find_plant(name.trim()).ok_or_else(|| {
            if self.plants.is_empty() {
                "unknown plant: this program has no plants of its own by name (a program \
                 registers them, see naive_control::engine::Registry)"
                    .to_string()
            } else {
                let known: Vec<&str> = self.plants.iter().map(|(n, _)| n.as_str()).collect();
                format!("unknown plant (known: {})", known.join(", "))
            }
        })
    }

    /// The names it holds: its laws', then its plants'.
    fn names(&self) -> Vec<&str> {
        self.laws
            .iter()
            .map(|law| law.name())
            .chain(self.plants.iter().map(|(name, _)| name.as_str()))
            .collect()
    }

    /// Make this the registry every name is resolved in, for the rest of the process; call it
    /// before anything resolves a name ([`Registry::installed`] installs an empty one). Once:
    /// a second install of other names is refused (names already resolved would mean other
    /// laws), and one of the same names keeps the registry installed first, whatever its laws
    /// and plants are (a program that runs its command line again registers the same ones).
    pub fn install(self) -> Result<(), ConfigError> {
        if INSTALLED
            .get()
            .is_some_and(|installed| installed.names() == self.names())
        {
            return Ok(());
        }
        INSTALLED
            .set(self)
            .map_err(|refused| ConfigError::Malformed {
                what: Field::named("law registry"),
                text: refused.names().join(", "),
                reason: "another registry is already installed: install one, once, before reading \
                     input"
                    .into(),
            })
    }

    /// The installed registry (empty when none was installed).
    pub fn installed() -> &'static Registry {
        INSTALLED.get_or_init(Registry::default)
    }
}

/// A law by its name, as a front end was given it: a built-in id, or the name of a law of the
/// installed [`Registry`].
#[derive(Debug, Clone)]
pub enum LawId {
    /// a built-in law
    Builtin(ControllerId),
    /// a law of one's own
    Own(LawDefinition),
}

impl LawId {
    /// The law's name.
    pub fn name(&self) -> &'static str {
        match self {
            LawId::Builtin(id) => id.as_str(),
            LawId::Own(law) => law.name(),
        }
    }

    /// The built-in law, if this is one.
    pub fn builtin(&self) -> Option<ControllerId> {
        match self {
            LawId::Builtin(id) => Some(*id),
            LawId::Own(_) => None,
        }
    }

    /// The law's definition.
    pub fn definition(&self) -> LawDefinition {
        match self {
            LawId::Builtin(id) => id.definition(),
            LawId::Own(law) => law.clone(),
        }
    }

    /// The law's nominal parameters.
    pub fn nominal_params(&self) -> Params {
        match self {
            LawId::Builtin(id) => id.nominal_params(),
            LawId::Own(law) => law.nominal_params(),
        }
    }

    /// Build the law at `params`.
    pub fn build(&self, params: &Params) -> Result<AnyController, ConfigError> {
        match self {
            LawId::Builtin(id) => id.build(params),
            LawId::Own(law) => law.build(params),
        }
    }

    /// Every name a law may be given by, comma separated: the built-in ids, then the
    /// installed laws of one's own.
    pub fn known() -> String {
        let mut known = ControllerId::known();
        for law in Registry::installed().laws() {
            known.push_str(", ");
            known.push_str(law.name());
        }
        known
    }
}

impl From<ControllerId> for LawId {
    fn from(id: ControllerId) -> Self {
        LawId::Builtin(id)
    }
}

impl PartialEq for LawId {
    /// The same name: names are unique among the built-in and installed laws.
    fn eq(&self, other: &Self) -> bool {
        self.name() == other.name()
    }
}

impl PartialEq<ControllerId> for LawId {
    fn eq(&self, other: &ControllerId) -> bool {
        self.builtin() == Some(*other)
    }
}

impl std::fmt::Display for LawId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for LawId {
    type Err = ConfigError;

    /// A built-in id, else a law of the installed registry (the name trimmed, as a built-in
    /// id is); an unknown name's error lists both.
    fn from_str(s: &str) -> Result<Self, ConfigError> {
        if let Ok(id) = s.parse::<ControllerId>() {
            return Ok(LawId::Builtin(id));
        }
        match Registry::installed().find_law(s.trim()) {
            Some(law) => Ok(LawId::Own(law.clone())),
            None => Err(ConfigError::UnknownController {
                id: s.to_string(),
                known: LawId::known(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Controller, Measurement};
    use crate::params::{Interval, ParamSpec};

    #[derive(Debug, Clone)]
    struct Still;

    impl Controller for Still {
        type State = [f64; 0];
        fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
            (-(y.q1() + y.q2()).clamp(-1.0, 1.0), [])
        }
    }

    const PARAMS: &[ParamSpec] = &[ParamSpec::real("k", 1.0, Interval::POSITIVE, "a gain")];

    fn still(name: &'static str) -> LawDefinition {
        LawDefinition::new(name, PARAMS, |_| Ok(Still)).unwrap()
    }

    #[test]
    fn a_registry_refuses_repeats_and_keeps_its_order() {
        let laws = Registry::new()
            .with_law(still("b-law"))
            .unwrap()
            .with_law(still("a-law"))
            .unwrap();
        let names: Vec<&str> = laws.laws().iter().map(|l| l.name()).collect();
        assert_eq!(names, ["b-law", "a-law"]);
        let again = laws.clone().with_law(still("a-law")).unwrap_err();
        assert!(again.to_string().contains("already registered"), "{again}");
        let builtin = laws
            .clone()
            .with_law(ControllerId::Pd.definition())
            .unwrap_err();
        assert!(builtin.to_string().contains("built-in"), "{builtin}");
        let plants = laws.with_plant("rigid", PlantModel::default()).unwrap();
        assert!(plants.plant("rigid").is_ok());
        let twice = plants.clone().with_plant("rigid", PlantModel::default());
        assert!(twice
            .unwrap_err()
            .to_string()
            .contains("already registered"));
        assert!(plants
            .clone()
            .with_plant("no name", PlantModel::default())
            .is_err());
        assert_eq!(
            plants.plant("other").unwrap_err(),
            "unknown plant (known: rigid)"
        );
    }

    #[test]
    fn builtin_names_parse_without_a_registry() {
        let pd: LawId = " pd".parse().unwrap();
        assert_eq!(pd, ControllerId::Pd);
        assert_eq!(pd.definition().builtin(), Some(ControllerId::Pd));
        // nothing is installed in this crate's tests: an unknown name lists the built-in ids
        let unknown = "mine".parse::<LawId>().unwrap_err();
        assert_eq!(
            unknown.to_string(),
            format!(
                "unknown controller 'mine' (known: {})",
                ControllerId::known()
            )
        );
        let own = LawId::Own(still("own"));
        assert_eq!(own.name(), "own");
        assert_eq!(own.builtin(), None);
        assert_eq!(own.build(&own.nominal_params()).unwrap().name(), "own");
    }
}
