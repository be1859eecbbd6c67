//! The studies of the tests (conventions §3): a test's row ([`TestId`], in the scenario's
//! table) over its grid, for a list of controllers.

use super::{initial_conditions, Study, StudyKind};
use crate::engine::{check_distinct_names, AnyController};
use crate::error::ConfigError;
use crate::params::format_number;
use crate::plant::{PlantModel, PlantSet};
pub use crate::scenario::{Change, SignalOptions, TestId, TestSpec, SINE_FREQUENCY, TESTS};
use crate::sim::SimConfig;

impl TestId {
    /// The study of this test for `controllers`: `values` replaces the default grid, `m0` the
    /// appendage masses; every condition is validated against `config` before anything runs.
    pub fn study(
        self,
        controllers: Vec<AnyController>,
        config: SimConfig,
        values: Option<&[f64]>,
        m0: Option<&[f64]>,
        seed: u64,
    ) -> Result<Study, ConfigError> {
        self.study_with(
            controllers,
            config,
            values,
            m0,
            seed,
            &SignalOptions::default(),
        )
    }

    /// [`TestId::study`] with the signals of `signals` (the disturbance and command tests).
    pub fn study_with(
        self,
        controllers: Vec<AnyController>,
        config: SimConfig,
        values: Option<&[f64]>,
        m0: Option<&[f64]>,
        seed: u64,
        signals: &SignalOptions,
    ) -> Result<Study, ConfigError> {
        let grid = Grid { values, m0 };
        self.study_on(
            PlantModel::default(),
            controllers,
            config,
            grid,
            seed,
            signals,
        )
    }

    /// The study of this test on the plant set `S`, from its plant `base`: `grid` replaces the
    /// default grid and appendage masses; every condition is validated against `config`, and two
    /// controllers of one name refused ([`check_distinct_names`]), before anything runs.
    pub fn study_on<S: PlantSet>(
        self,
        base: S,
        controllers: Vec<AnyController<S>>,
        config: SimConfig,
        grid: Grid<'_>,
        seed: u64,
        signals: &SignalOptions,
    ) -> Result<Study<S>, ConfigError> {
        check_distinct_names(&controllers)?;
        let Grid { values, m0 } = grid;
        let grid: Vec<f64> = values.map_or_else(|| self.default_grid(), <[f64]>::to_vec);
        let listed = |values: Option<&[f64]>| {
            values
                .unwrap_or_default()
                .iter()
                .map(|&v| format_number(v))
                .collect::<Vec<_>>()
                .join(",")
        };
        if values.is_some() && grid.is_empty() {
            return Err(ConfigError::Malformed {
                what: "values",
                text: String::new(),
                reason: format!("the grid of '{}' is empty", self.as_str()),
            });
        }
        if !self.has_grid() && values.is_some() {
            return Err(ConfigError::Malformed {
                what: "values",
                text: listed(values),
                reason: format!("the {} test has no grid", self.as_str()),
            });
        }
        let is_appendage = self.spec().families.is_some();
        if m0.is_some() && !is_appendage {
            return Err(ConfigError::Malformed {
                what: "m0",
                text: listed(m0),
                reason: format!(
                    "only the appendage test has appendage masses, not '{}'",
                    self.as_str()
                ),
            });
        }
        let masses: Vec<f64> =
            m0.map_or_else(|| Self::DEFAULT_APPENDAGE_MASSES.to_vec(), <[f64]>::to_vec);
        if masses.is_empty() {
            return Err(ConfigError::Malformed {
                what: "m0",
                text: String::new(),
                reason: "no appendage mass given".into(),
            });
        }
        let condition = |value: Option<f64>, m0: Option<f64>| {
            self.checked_condition_on(&base, value, m0, seed, signals, &config)
        };
        let mut conditions = Vec::new();
        if !self.has_grid() {
            conditions.push(condition(None, None)?);
        } else if is_appendage {
            for &mass in &masses {
                for &k in &grid {
                    conditions.push(condition(Some(k), Some(mass))?);
                }
            }
        } else {
            for &v in &grid {
                conditions.push(condition(Some(v), None)?);
            }
        }
        Ok(Study {
            test: StudyKind::Test(self),
            parameter: self.parameter().map(str::to_string),
            conditions,
            controllers,
            config,
            initial: if self.follows_a_command() {
                vec![[0.0, 0.0]]
            } else {
                initial_conditions().to_vec()
            },
            mirror_pairs: true,
        })
    }
}

/// The grid of a study: values replacing the default grid, masses replacing the appendage's
/// default masses (`None`: the defaults).
#[derive(Debug, Clone, Copy, Default)]
pub struct Grid<'a> {
    /// the swept values
    pub values: Option<&'a [f64]>,
    /// the appendage masses `m0`
    pub m0: Option<&'a [f64]>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;

    #[test]
    fn default_grids_match_the_spec() {
        assert_eq!(TestId::PoleImag.default_grid().len(), 11);
        assert_eq!(TestId::PoleImag.default_grid()[1], 1.5);
        assert_eq!(TestId::PoleReal.default_grid()[0], -0.2);
        assert_eq!(TestId::PoleReal.default_grid()[4], 0.0);
        assert_eq!(TestId::Delay.default_grid()[7], 0.8);
        for t in TestId::ALL {
            assert_eq!(t.as_str().parse::<TestId>().unwrap(), *t);
        }
    }

    #[test]
    fn bad_grids_are_refused_before_anything_runs() {
        let pd = vec![ControllerId::Pd.build_nominal().unwrap()];
        let config = SimConfig::default();
        let study = |t: TestId, v: &[f64]| t.study(pd.clone(), config, Some(v), None, 0);
        assert!(study(TestId::Mass, &[0.0]).is_err());
        assert!(study(TestId::Delay, &[-0.1]).is_err());
        assert!(study(TestId::Delay, &[1e-4]).is_err()); // below dt
        assert!(study(TestId::Backlash, &[-0.02]).is_err());
        assert!(study(TestId::DeadZone, &[-0.02]).is_err());
        assert!(study(TestId::RateLimit, &[0.0]).is_err());
        assert!(study(TestId::Noise, &[-1.0]).is_err());
        assert!(study(TestId::Mass, &[]).is_err());
        assert!(study(TestId::Relay, &[1.0]).is_err());
        assert!(TestId::Mass
            .study(pd.clone(), config, None, Some(&[0.2]), 0)
            .is_err());
        assert!("nope".parse::<TestId>().is_err());
        let appendage = TestId::Appendage.study(pd, config, None, None, 0).unwrap();
        assert_eq!(appendage.conditions.len(), 18);
    }
}
