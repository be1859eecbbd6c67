//! What a Monte Carlo or a worst-case search runs: a study file's `[uncertain]` table and its
//! study, or uncertain keys given one by one for built-in controllers.

use super::{set_items, Controllers, Problem, RunSettings, Setting, SettingsFrom};
use crate::base::InitialPoint;
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, Field, Role};
use crate::plant::PlantModel;
use crate::scenario::{ConditionSpec, Uncertainty};
use crate::sim::SimConfig;
use crate::study_file::StudyFile;
use std::path::PathBuf;

/// Where the uncertain keys, the controllers and the settings come from.
#[derive(Debug, Clone)]
pub enum UncertainFrom {
    /// a study file with an `[uncertain]` table: its controllers, initial conditions,
    /// `[simulation]` and `[condition]`
    StudyFile {
        /// the file
        path: PathBuf,
        /// `NAME.PARAM=VALUE` overrides of its controllers
        set: Vec<String>,
    },
    /// uncertain keys given as `KEY=DISTRIBUTION` items, for controllers on the nominal plant
    /// from the paper's initial conditions
    Arguments {
        /// the `KEY=DISTRIBUTION` items
        uncertain: Vec<String>,
        /// the controllers (built-in ones by default: the eleven of the suite)
        controllers: Controllers,
        /// the integration settings
        run: RunSettings,
        /// the plant and the initial conditions (default: the paper's)
        problem: Problem,
    },
}

/// The uncertain keys and the study they change, checked.
#[derive(Debug, Clone)]
pub struct UncertainSource {
    /// the plant the condition is built on: a study file's `[plant]`, or the paper's
    pub plant: PlantModel,
    /// the condition the uncertain keys change
    pub base: ConditionSpec,
    /// the uncertain keys and their distributions
    pub uncertain: Vec<Uncertainty>,
    /// the controllers
    pub controllers: Vec<AnyController>,
    /// the simulation settings
    pub config: SimConfig,
    /// the initial conditions
    pub initial: Vec<InitialPoint>,
    /// where the run settings came from
    pub from: SettingsFrom,
}

impl UncertainSource {
    /// The `[uncertain]` box of a study file already read, with its study; a file without
    /// one is refused.
    pub fn of_file(file: StudyFile) -> Result<UncertainSource, ConfigError> {
        if file.uncertain.is_empty() {
            return Err(ConfigError::Malformed {
                what: Role::StudyFile.into(),
                text: file.file,
                reason: "it has no [uncertain] table of keys and their ranges".into(),
            });
        }
        Ok(UncertainSource {
            plant: file.plant,
            base: file.condition,
            uncertain: file.uncertain,
            controllers: file.study.controllers,
            config: file.study.config,
            initial: file.study.initial,
            from: SettingsFrom::StudyFile,
        })
    }
}

impl UncertainFrom {
    /// The source, read and checked; nothing runs.
    pub fn read(&self) -> Result<UncertainSource, ConfigError> {
        match self {
            UncertainFrom::StudyFile { path, set } => {
                UncertainSource::of_file(StudyFile::read(path, &set_items::<String>(set)?)?)
            }
            UncertainFrom::Arguments { uncertain, .. } if uncertain.is_empty() => {
                Err(ConfigError::Malformed {
                    what: Field::from(Setting::Uncertain),
                    text: String::new(),
                    reason: "give at least one KEY=DISTRIBUTION (e.g. mass=uniform:0.5:2) or a \
                             study file with an [uncertain] table"
                        .into(),
                })
            }
            UncertainFrom::Arguments {
                uncertain,
                controllers,
                run,
                problem,
            } => {
                let config = run.sim_config()?;
                let uncertain = uncertain
                    .iter()
                    .map(|u| Uncertainty::from_item(Setting::Uncertain.into(), u))
                    .collect::<Result<Vec<_>, _>>()?;
                let initial = problem.initial(&config)?;
                let controllers = controllers.controllers(ControllerId::suite())?;
                problem.check_plant(&controllers, &config)?;
                Ok(UncertainSource {
                    plant: problem.plant.clone(),
                    config,
                    uncertain,
                    controllers,
                    base: ConditionSpec::default(),
                    initial,
                    from: SettingsFrom::Arguments,
                })
            }
        }
    }
}
