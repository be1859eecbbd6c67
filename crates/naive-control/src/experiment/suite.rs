//! The studies of the tests (conventions §3): a test's row ([`TestId`], in the scenario's
//! table) over its grid, for a list of controllers.

use super::{initial_conditions, Study, StudyKind};
use crate::engine::{check_distinct_names, AnyController};
use crate::error::{ConfigError, Field, Setting};
use crate::params::format_number;
use crate::plant::{PlantModel, PlantSet};
pub use crate::scenario::{
    Change, GridScale, SignalOptions, TestCondition, TestId, TestSetting, TestSpec, SINE_FREQUENCY,
    TESTS,
};
use crate::sim::SimConfig;

impl TestId {
    /// The study of this test for `controllers`, to set up and [build](TestStudy::build): on
    /// the paper's plants unless [`TestStudy::on`] gives a plant of another set, over the
    /// default grid, seed 0, the default signals and run settings unless set.
    ///
    /// ```
    /// use naive_control::control::ControllerId;
    /// use naive_control::experiment::suite::TestId;
    /// use naive_control::sim::SimConfig;
    ///
    /// let pd = vec![ControllerId::Pd.build_nominal()?];
    /// let study = TestId::Mass
    ///     .study(pd.clone())
    ///     .config(SimConfig::new(0.01, 60.0)?)
    ///     .values(&[0.5, 2.0])
    ///     .build()?;
    /// assert_eq!(study.conditions.len(), 2);
    /// assert!(TestId::Relay.study(pd).values(&[1.0]).build().is_err()); // the relay has no grid
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn study<'a, S: PlantSet>(self, controllers: Vec<AnyController<S>>) -> TestStudy<'a, S> {
        TestStudy {
            test: self,
            controllers,
            plant: None,
            config: SimConfig::default(),
            grid: Grid::default(),
            seed: 0,
            signals: SignalOptions::default(),
        }
    }
}

/// A study of one test being set up (see [`TestId::study`]): each method sets one choice,
/// [`TestStudy::build`] checks them all and builds the study.
#[derive(Clone)]
#[must_use = "a test study is only set up: build it"]
pub struct TestStudy<'a, S: PlantSet = PlantModel> {
    test: TestId,
    controllers: Vec<AnyController<S>>,
    plant: Option<S>,
    config: SimConfig,
    grid: Grid<'a>,
    seed: u64,
    signals: SignalOptions,
}

impl<'a, S: PlantSet> TestStudy<'a, S> {
    /// The plant the test changes (default: the paper's nominal plant, which a study on
    /// another plant set must replace).
    pub fn on(self, plant: S) -> Self {
        TestStudy {
            plant: Some(plant),
            ..self
        }
    }

    /// The run settings every condition is checked against (default: [`SimConfig::default`]).
    pub fn config(self, config: SimConfig) -> Self {
        TestStudy { config, ..self }
    }

    /// The swept values, in place of the test's default grid.
    pub fn values(self, values: &'a [f64]) -> Self {
        let grid = Grid {
            values: Some(values),
            ..self.grid
        };
        self.grid(grid)
    }

    /// The appendage masses `m0`, in place of [`TestId::DEFAULT_APPENDAGE_MASSES`].
    pub fn m0(self, m0: &'a [f64]) -> Self {
        let grid = Grid {
            m0: Some(m0),
            ..self.grid
        };
        self.grid(grid)
    }

    /// The values and masses of `grid`, each `None` leaving the test's default.
    pub fn grid(self, grid: Grid<'a>) -> Self {
        TestStudy { grid, ..self }
    }

    /// The base seed of the noise streams (default: 0).
    pub fn seed(self, seed: u64) -> Self {
        TestStudy { seed, ..self }
    }

    /// The frequency and amplitude of the disturbance and command tests' signals.
    pub fn signals(self, signals: &SignalOptions) -> Self {
        TestStudy {
            signals: *signals,
            ..self
        }
    }

    /// The study: every condition validated against the run settings, and two controllers
    /// of one name refused ([`check_distinct_names`]), before anything runs.
    pub fn build(mut self) -> Result<Study<S>, ConfigError> {
        let base = match self.plant.take() {
            Some(plant) => plant,
            None => paper_plant()?,
        };
        let TestStudy {
            test,
            controllers,
            config,
            grid,
            seed,
            signals,
            ..
        } = self;
        let signals = &signals;
        check_distinct_names(&controllers)?;
        let Grid { values, m0 } = grid;
        let grid: Vec<f64> =
            values.map_or_else(|| test.default_grid_for(config.dt), <[f64]>::to_vec);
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
                what: Setting::Values.into(),
                text: String::new(),
                reason: format!("the grid of '{}' is empty", test.as_str()),
            });
        }
        if test.has_grid() && grid.is_empty() {
            return Err(ConfigError::OutOfRange {
                name: Setting::Dt.into(),
                value: config.dt,
                allowed: format!(
                    "at most {}, the longest of the {} test's default grid: a shorter step \
                     resolves its values (or give them with --values)",
                    format_number(test.spec().grid.iter().copied().fold(0.0, f64::max)),
                    test.as_str()
                ),
            });
        }
        if !test.has_grid() && values.is_some() {
            return Err(ConfigError::Malformed {
                what: Setting::Values.into(),
                text: listed(values),
                reason: format!("the {} test has no grid", test.as_str()),
            });
        }
        let is_appendage = test.spec().families.is_some();
        if m0.is_some() && !is_appendage {
            return Err(ConfigError::Malformed {
                what: Setting::M0.into(),
                text: listed(m0),
                reason: format!(
                    "only the appendage test has appendage masses, not '{}'",
                    test.as_str()
                ),
            });
        }
        let masses: Vec<f64> = m0.map_or_else(
            || TestId::DEFAULT_APPENDAGE_MASSES.to_vec(),
            <[f64]>::to_vec,
        );
        if masses.is_empty() {
            return Err(ConfigError::Malformed {
                what: Setting::M0.into(),
                text: String::new(),
                reason: "no appendage mass given".into(),
            });
        }
        let condition = |value: Option<f64>, m0: Option<f64>| {
            test.condition(value)
                .m0(m0)
                .seed(seed)
                .signals(signals)
                .on(base.clone())
                .checked_against(&config)
                .build()
        };
        let mut conditions = Vec::new();
        if !test.has_grid() {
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
            test: StudyKind::Test(test),
            parameter: test.parameter().map(str::to_string),
            conditions,
            controllers,
            config,
            initial: if test.follows_a_command() {
                vec![[0.0, 0.0].into()]
            } else {
                initial_conditions().to_vec()
            },
            mirror_pairs: true,
        })
    }
}

/// The paper's nominal plant as a plant of the set `S`, when `S` is the paper's set: what a
/// test changes unless given a plant of its own. A set of one's own has no plant to start
/// from, so the error asks for one (given with `on`).
fn paper_plant<S: PlantSet>() -> Result<S, ConfigError> {
    let paper: Box<dyn std::any::Any> = Box::new(PlantModel::default());
    paper
        .downcast::<S>()
        .map(|plant| *plant)
        .map_err(|_| ConfigError::Malformed {
            what: Field::named("plant"),
            text: std::any::type_name::<S>().to_string(),
            reason: "a study on a plant set of one's own starts from a plant of it: give it \
                     with `on`"
                .into(),
        })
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
    use crate::plant::DoubleIntegrator;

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
        let study = |t: TestId, v: &[f64]| t.study(pd.clone()).config(config).values(v).build();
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
            .study(pd.clone())
            .config(config)
            .m0(&[0.2])
            .build()
            .is_err());
        assert!("nope".parse::<TestId>().is_err());
        let appendage = TestId::Appendage.study(pd).config(config).build().unwrap();
        assert_eq!(appendage.conditions.len(), 18);
        // a plant set of one's own has no default plant: the study must be given one
        let on_own_set = TestId::Mass
            .study(Vec::<AnyController<DoubleIntegrator>>::new())
            .build()
            .unwrap_err()
            .to_string();
        assert!(
            on_own_set.contains("plant") && on_own_set.contains("`on`"),
            "{on_own_set}"
        );
        let given = TestId::Mass
            .study(Vec::<AnyController<DoubleIntegrator>>::new())
            .on(DoubleIntegrator::nominal())
            .values(&[2.0])
            .build()
            .unwrap();
        assert_eq!(
            given.conditions[0].plant,
            DoubleIntegrator::with_mass(2.0).unwrap()
        );
    }
}
