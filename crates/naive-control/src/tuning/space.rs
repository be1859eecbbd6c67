//! The search space of one controller: which tuning parameters are free, and the map between
//! the unit box the search works in and the parameters' values.

use crate::error::{ConfigError, Setting};
use crate::params::{Params, SearchRange};

/// One free parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeParameter {
    /// its name (conventions §2.1)
    pub name: &'static str,
    /// where it is searched
    pub range: SearchRange,
    /// whether only integers are allowed (rounded to the nearest)
    pub integer: bool,
}

/// The free parameters of a controller around fixed base values.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSpace {
    base: Params,
    free: Vec<FreeParameter>,
}

impl SearchSpace {
    /// The space of the law of `base` around `base` (its nominal or overridden parameters): the parameters
    /// named in `names`, or every parameter with a search range when `names` is `None`. A name
    /// the controller lacks, or one that is fixed (the mass model `m`, `u_max`, switches such
    /// as csmc's `printed`), is refused.
    pub fn new(base: Params, names: Option<&[String]>) -> Result<Self, ConfigError> {
        let specs = base.specs();
        let id = base.controller();
        let tunable: Vec<&str> = specs
            .iter()
            .filter(|s| s.search.is_some())
            .map(|s| s.name)
            .collect();
        let free = match names {
            None => specs
                .iter()
                .filter_map(|s| {
                    s.search.map(|range| FreeParameter {
                        name: s.name,
                        range,
                        integer: s.integer,
                    })
                })
                .collect::<Vec<_>>(),
            Some(names) => {
                let mut free = Vec::new();
                for name in names {
                    let spec = specs.iter().find(|s| s.name == name).ok_or_else(|| {
                        ConfigError::UnknownParameter {
                            controller: id.to_string(),
                            name: name.clone(),
                            known: tunable.join(", "),
                        }
                    })?;
                    let range = spec.search.ok_or_else(|| ConfigError::Malformed {
                        what: Setting::Params.into(),
                        text: name.clone(),
                        reason: format!(
                            "{}.{} is fixed as in the paper, not tuned (tunable: {})",
                            id,
                            name,
                            tunable.join(", ")
                        ),
                    })?;
                    if free.iter().any(|f: &FreeParameter| f.name == spec.name) {
                        return Err(ConfigError::Malformed {
                            what: Setting::Params.into(),
                            text: name.clone(),
                            reason: "named twice".into(),
                        });
                    }
                    free.push(FreeParameter {
                        name: spec.name,
                        range,
                        integer: spec.integer,
                    });
                }
                free
            }
        };
        if free.is_empty() {
            return Err(ConfigError::Malformed {
                what: Setting::Params.into(),
                text: String::new(),
                reason: format!("{id} has no parameter to tune"),
            });
        }
        Ok(SearchSpace { base, free })
    }

    /// The law's name.
    pub fn name(&self) -> &'static str {
        self.base.controller()
    }

    /// The free parameters, in search order.
    pub fn free(&self) -> &[FreeParameter] {
        &self.free
    }

    /// The number of free parameters.
    pub fn dimension(&self) -> usize {
        self.free.len()
    }

    /// The base parameters (the fixed ones keep these values).
    pub fn base(&self) -> &Params {
        &self.base
    }

    /// The parameters at point `z` of the unit box (integers rounded). Values that break a
    /// single parameter's range cannot occur (the ranges lie inside); relations between
    /// parameters are checked when the controller is built.
    pub fn params_at(&self, z: &[f64]) -> Result<Params, ConfigError> {
        let mut params = self.base.clone();
        for (free, &zi) in self.free.iter().zip(z) {
            let value = free.range.value_at(zi);
            let value = if free.integer { value.round() } else { value };
            params.set(free.name, value)?;
        }
        Ok(params)
    }

    /// Where `params` lies in the unit box (clamped into the search ranges).
    pub fn position_of(&self, params: &Params) -> Vec<f64> {
        self.free
            .iter()
            .map(|f| f.range.position_of(params.get(f.name)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;

    #[test]
    fn every_search_range_lies_inside_its_allowed_range() {
        for &id in ControllerId::ALL {
            let specs = id.param_specs();
            assert!(
                specs.iter().any(|s| s.search.is_some()),
                "{id} has nothing to tune"
            );
            for spec in specs {
                if let Some(range) = spec.search {
                    assert!(range.lo < range.hi, "{id}.{}", spec.name);
                    assert!(!range.log || range.lo > 0.0, "{id}.{}", spec.name);
                    for z in [0.0, 0.25, 0.5, 0.75, 1.0] {
                        let v = range.value_at(z);
                        let v = if spec.integer { v.round() } else { v };
                        assert!(spec.allowed.contains(v), "{id}.{} = {v}", spec.name);
                    }
                }
            }
            assert!(
                specs.iter().all(|s| s.name != "m" || s.search.is_none()),
                "{id}: the mass model stays fixed"
            );
        }
    }

    #[test]
    fn positions_and_values_round_trip_and_integers_round() {
        let id = ControllerId::TrapDoor;
        let space = SearchSpace::new(id.nominal_params(), None).unwrap();
        assert_eq!(space.dimension(), 3);
        let params = space.params_at(&[0.6, 0.1, 0.5]).unwrap();
        assert_eq!(params.get("n"), 2.0);
        assert_eq!(params.get("p"), 0.0);
        let pd = SearchSpace::new(ControllerId::Pd.nominal_params(), None).unwrap();
        let z = pd.position_of(&ControllerId::Pd.nominal_params());
        let back = pd.params_at(&z).unwrap();
        assert!((back.get("k1") - 1.0).abs() < 1e-12 && (back.get("k2") - 1.25).abs() < 1e-12);
    }

    #[test]
    fn fixed_and_unknown_names_are_refused() {
        let id = ControllerId::Saturation;
        let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert!(SearchSpace::new(id.nominal_params(), Some(&names(&["umax"]))).is_err());
        assert!(SearchSpace::new(id.nominal_params(), Some(&names(&["zeta"]))).is_err());
        assert!(SearchSpace::new(id.nominal_params(), Some(&names(&["eps", "eps"]))).is_err());
        let ok = SearchSpace::new(id.nominal_params(), Some(&names(&["eps"]))).unwrap();
        assert_eq!(ok.dimension(), 1);
    }
}
