//! `margins`: each controller's margin on each one-parameter test, for built-in controllers
//! or a study file's.

use super::{set_items, Controllers, Problem, RunSettings, Setting, SettingsFrom};
use crate::base::InitialPoint;
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, Field};
use crate::experiment::suite::{TestId, TestSetting};
use crate::experiment::{Interrupted, Work};
use crate::params::format_number;
use crate::plant::PlantModel;
use crate::robustness::{
    margins_work, sides_of, MarginSetting, MarginSide, MarginsResult, Tolerance,
};
use crate::setup::list_items;
use crate::sim::SimConfig;
use crate::study_file::StudyFile;
use std::path::PathBuf;

/// The relative tolerance of a report's margins, a value out of range blamed on
/// [`Setting::MarginTol`].
pub fn margin_tolerance(relative: f64) -> Result<Tolerance, ConfigError> {
    Tolerance::relative(relative).map_err(|error| match error {
        ConfigError::OutOfRange { value, allowed, .. } => ConfigError::OutOfRange {
            name: Field::from(Setting::MarginTol),
            value,
            allowed,
        },
        other => other,
    })
}

/// Whose margins are searched.
#[derive(Debug, Clone)]
pub enum MarginsSource {
    /// controllers from the paper's initial conditions
    Arguments {
        /// the controllers (built-in ones by default: the eleven of the suite)
        controllers: Controllers,
        /// the integration settings
        run: RunSettings,
        /// the plant and the initial conditions (default: the paper's)
        problem: Problem,
    },
    /// a study file's controllers, initial conditions and run settings (a file without
    /// `[condition]` or `[sweep]`: margins start from the nominal plant)
    StudyFile {
        /// the file
        path: PathBuf,
        /// `NAME.PARAM=VALUE` overrides of its controllers
        set: Vec<String>,
    },
}

/// A margins job.
#[derive(Debug, Clone)]
pub struct MarginsRequest {
    /// the controllers and settings
    pub source: MarginsSource,
    /// the tests, comma separated (`None`: every test with a grid)
    pub tests: Option<String>,
    /// the appendage masses of the appendage test
    pub m0: Option<Vec<f64>>,
    /// the bisection's relative tolerance
    pub tol: f64,
    /// the noise test's base seed (the default is 0)
    pub seed: Option<u64>,
}

/// A margins job checked, with its work.
#[derive(Debug, Clone)]
pub struct PreparedMargins {
    /// the controllers
    pub controllers: Vec<AnyController>,
    /// the plant the tests change: a study file's `[plant]`, or the paper's
    pub plant: PlantModel,
    /// the sides searched, for every controller
    pub sides: Vec<MarginSide>,
    /// the simulation settings
    pub config: SimConfig,
    /// the initial conditions
    pub initial: Vec<InitialPoint>,
    /// the noise test's base seed
    pub seed: u64,
    /// the bisection's tolerance
    pub tolerance: Tolerance,
    /// the work of every search
    pub work: Work,
    /// where the run settings came from
    pub from: SettingsFrom,
}

impl MarginsRequest {
    /// The sides to search, every test and mass checked.
    fn sides(&self, config: &SimConfig) -> Result<Vec<MarginSide>, ConfigError> {
        let tests: Vec<TestId> = match &self.tests {
            Some(list) => list_items(Setting::Tests.into(), list)?
                .into_iter()
                .map(str::parse)
                .collect::<Result<_, _>>()?,
            None => TestId::ALL
                .iter()
                .copied()
                .filter(|t| t.has_grid())
                .collect(),
        };
        if let Some(m0) = self
            .m0
            .as_ref()
            .filter(|_| !tests.iter().any(|test| test.has_families()))
        {
            return Err(ConfigError::Malformed {
                what: Setting::M0.into(),
                text: m0
                    .iter()
                    .map(|&m| format_number(m))
                    .collect::<Vec<_>>()
                    .join(","),
                reason: format!(
                    "only the {} test has appendage masses",
                    TestId::in_words(&TestId::with_families())
                ),
            });
        }
        let seeded = |test: &TestId| test.takes(TestSetting::Seed);
        if let Some(seed) = self.seed.filter(|_| !tests.iter().any(seeded)) {
            return Err(ConfigError::Malformed {
                what: Field::from(Setting::Seed),
                text: seed.to_string(),
                reason: format!(
                    "only {} random numbers, and the tests searched do not include it",
                    super::study::seeded_tests()
                ),
            });
        }
        let m0 = self
            .m0
            .as_deref()
            .unwrap_or(&TestId::DEFAULT_APPENDAGE_MASSES);
        sides_of(&tests, m0, config)
    }

    /// The checked searches and their work; nothing runs.
    pub fn prepare(&self) -> Result<PreparedMargins, ConfigError> {
        let (controllers, plant, config, initial, from) = match &self.source {
            MarginsSource::Arguments {
                controllers,
                run,
                problem,
            } => {
                let config = run.sim_config()?;
                let initial = problem.initial(&config)?;
                let controllers = controllers.controllers(ControllerId::suite())?;
                problem.check_plant(&controllers, &config)?;
                (
                    controllers,
                    problem.plant.clone(),
                    config,
                    initial,
                    SettingsFrom::Arguments,
                )
            }
            MarginsSource::StudyFile { path, set } => {
                let file = StudyFile::read(path, &set_items::<String>(set)?)?;
                let refuse = |reason: String| ConfigError::Malformed {
                    what: Field::from(Setting::Study),
                    text: path.display().to_string(),
                    reason,
                };
                if let Some(condition) = file.condition.describe(&[]) {
                    return Err(refuse(format!(
                        "its [condition] sets {condition}: margins start from the nominal plant, \
                         so the file must have no [condition]"
                    )));
                }
                if !file.swept.is_empty() {
                    return Err(refuse(format!(
                        "it sweeps {}: margins search each test's parameter themselves, so the \
                         file must have no [sweep]",
                        file.swept.join(", ")
                    )));
                }
                let study = file.study;
                (
                    study.controllers,
                    file.plant,
                    study.config,
                    study.initial,
                    SettingsFrom::StudyFile,
                )
            }
        };
        let sides = self.sides(&config)?;
        let tolerance = Tolerance::relative(self.tol)?;
        let work = margins_work(&controllers, &sides, &plant, &config, &initial)?;
        Ok(PreparedMargins {
            controllers,
            plant,
            sides,
            config,
            initial,
            seed: self.seed.unwrap_or(0),
            tolerance,
            work,
            from,
        })
    }
}

impl PreparedMargins {
    /// The number of searches: one per controller and side.
    pub fn searches(&self) -> usize {
        self.controllers.len() * self.sides.len()
    }

    /// Find every margin, calling `on_search` as each search ends.
    pub fn run(&self, on_search: &(dyn Fn() + Sync)) -> MarginsResult {
        match self.run_until(on_search, &|| false) {
            Ok(result) => result,
            Err(Interrupted) => unreachable!("a stop that never says yes cannot interrupt"),
        }
    }

    /// [`PreparedMargins::run`], asking `stop` before each probe: once it says yes, the
    /// searches end and nothing is returned.
    pub fn run_until(
        &self,
        on_search: &(dyn Fn() + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<MarginsResult, Interrupted> {
        let setting = MarginSetting {
            base: &self.plant,
            config: &self.config,
            initial: &self.initial,
            seed: self.seed,
            tolerance: self.tolerance,
        };
        MarginsResult::find_until(&self.controllers, &self.sides, &setting, on_search, stop)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::request::ControllerSelection;

    #[test]
    fn a_stop_that_says_yes_ends_the_searches_with_nothing() {
        let request = MarginsRequest {
            source: MarginsSource::Arguments {
                controllers: Controllers::Selected(ControllerSelection::of_ids("pd")),
                run: RunSettings::default(),
                problem: Problem::default(),
            },
            tests: Some("mass".into()),
            m0: None,
            tol: 0.1,
            seed: None,
        };
        let prepared = request.prepare().unwrap();
        assert_eq!(prepared.searches(), prepared.sides.len());
        assert_eq!(prepared.run_until(&|| {}, &|| true), Err(Interrupted));
    }
}
