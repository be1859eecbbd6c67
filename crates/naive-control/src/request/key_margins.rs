//! `margins --key KEY`: each controller's margins over condition keys (a plant's matrix entry,
//! the delay, the mass, …), down and up from each key's nominal value, for built-in
//! controllers from the paper's nominal condition or for a study file's controllers from its
//! plant and `[condition]`.

use super::margins::MarginsSource;
use super::{set_items, Setting, SettingsFrom};
use crate::base::InitialPoint;
use crate::control::ControllerId;
use crate::engine::{check_distinct_names, AnyController};
use crate::error::{ConfigError, Field};
use crate::experiment::{Interrupted, Work};
use crate::plant::PlantModel;
use crate::robustness::margins::MAX_PROBES;
use crate::robustness::{
    find_key_margins_until, nominal_of, KeyMarginsResult, KeySide, MarginSetting, RunLimits,
    Tolerance,
};
use crate::scenario::{ConditionSpec, Direction, Knob};
use crate::sim::SimConfig;
use crate::study_file::StudyFile;

/// A margins job over condition keys.
#[derive(Debug, Clone)]
pub struct KeyMarginsRequest {
    /// the controllers and settings (a study file may have a `[condition]`, the searches'
    /// starting point, but no `[sweep]`)
    pub source: MarginsSource,
    /// the keys, in the order asked (each at most once)
    pub keys: Vec<String>,
    /// the bisection's relative tolerance
    pub tol: f64,
}

/// A margins job over condition keys checked, with its work.
#[derive(Debug, Clone)]
pub struct PreparedKeyMargins {
    /// the controllers
    pub controllers: Vec<AnyController>,
    /// each key with its nominal value
    pub keys: Vec<(Knob, f64)>,
    /// the plant the condition changes
    pub plant: PlantModel,
    /// the condition the searches start from
    pub condition: ConditionSpec,
    /// the simulation settings
    pub config: SimConfig,
    /// the initial conditions
    pub initial: Vec<InitialPoint>,
    /// the bisection's tolerance
    pub tolerance: Tolerance,
    /// the work of every search
    pub work: Work,
    /// where the run settings came from
    pub from: SettingsFrom,
}

/// The parts a key margin search takes from its source.
struct Source {
    controllers: Vec<AnyController>,
    plant: PlantModel,
    condition: ConditionSpec,
    config: SimConfig,
    initial: Vec<InitialPoint>,
    from: SettingsFrom,
}

impl Source {
    /// A study file's controllers, plant and settings, the searches starting from its
    /// `[condition]` (its sweep is not searched).
    fn of_file(file: StudyFile) -> Source {
        Source {
            plant: file.plant,
            condition: file.condition,
            controllers: file.study.controllers,
            config: file.study.config,
            initial: file.study.initial,
            from: SettingsFrom::StudyFile,
        }
    }
}

impl KeyMarginsRequest {
    fn source(&self) -> Result<Source, ConfigError> {
        match &self.source {
            MarginsSource::Arguments {
                controllers,
                run,
                problem,
            } => {
                let config = run.sim_config()?;
                let initial = problem.initial(&config)?;
                let controllers = controllers.controllers(ControllerId::suite())?;
                problem.check_plant(&controllers, &config)?;
                Ok(Source {
                    controllers,
                    plant: problem.plant.clone(),
                    condition: ConditionSpec::default(),
                    config,
                    initial,
                    from: SettingsFrom::Arguments,
                })
            }
            MarginsSource::StudyFile { path, set } => {
                let file = StudyFile::read(path, &set_items::<String>(set)?)?;
                if !file.swept.is_empty() {
                    return Err(ConfigError::Malformed {
                        what: Field::from(Setting::Study),
                        text: path.display().to_string(),
                        reason: format!(
                            "it sweeps {}: a margin search moves its key itself, so the file \
                             must have no [sweep]",
                            file.swept.join(", ")
                        ),
                    });
                }
                Ok(Source::of_file(file))
            }
        }
    }

    /// The keys asked for, each read and given its nominal value on `plant` under
    /// `condition`.
    fn keys(
        &self,
        plant: &PlantModel,
        condition: &ConditionSpec,
    ) -> Result<Vec<(Knob, f64)>, ConfigError> {
        if self.keys.is_empty() {
            return Err(ConfigError::Malformed {
                what: Setting::Key.into(),
                text: String::new(),
                reason: "no key given".into(),
            });
        }
        let mut keys: Vec<(Knob, f64)> = Vec::new();
        for text in &self.keys {
            let refuse = |reason: String| ConfigError::Malformed {
                what: Setting::Key.into(),
                text: text.clone(),
                reason,
            };
            let knob = Knob::from_key(text.trim()).ok_or_else(|| {
                refuse(format!("no condition key (keys: {})", Knob::known_keys()))
            })?;
            if keys.iter().any(|(k, _)| *k == knob) {
                return Err(refuse("it is listed twice".into()));
            }
            let nominal = nominal_of(knob, condition, plant).map_err(|e| refuse(e.to_string()))?;
            keys.push((knob, nominal));
        }
        Ok(keys)
    }

    /// The checked searches and their work; nothing runs.
    pub fn prepare(&self) -> Result<PreparedKeyMargins, ConfigError> {
        self.prepare_source(self.source()?)
    }

    /// [`KeyMarginsRequest::prepare`] for a study file already read (its own `source`
    /// unused): the searches start from the file's `[condition]`, and its sweep, if any, is
    /// not searched.
    pub fn prepare_for_file(&self, file: StudyFile) -> Result<PreparedKeyMargins, ConfigError> {
        self.prepare_source(Source::of_file(file))
    }

    fn prepare_source(&self, source: Source) -> Result<PreparedKeyMargins, ConfigError> {
        let keys = self.keys(&source.plant, &source.condition)?;
        let tolerance = Tolerance::relative(self.tol)?;
        // the searches start from the condition itself: it must be one that runs
        source
            .condition
            .check_combination()
            .map_err(|(knob, reason)| ConfigError::Malformed {
                what: Field::named(knob.key()),
                text: "the condition".into(),
                reason,
            })?;
        let start = source
            .condition
            .condition_on(&source.plant, &source.config)
            .map_err(|(_, e)| e)?;
        crate::experiment::check_plant_runs(
            &start.plant,
            &source.controllers,
            &source.initial,
            &source.config,
        )?;
        crate::experiment::check_reference(&start)?;
        check_distinct_names(&source.controllers)?;
        for controller in &source.controllers {
            crate::experiment::check_sampling(controller, &start.env, &source.config)?;
            if controller.law().discrete_period().is_some()
                && keys.iter().any(|&(key, _)| key == Knob::SamplePeriod)
            {
                return Err(ConfigError::Malformed {
                    what: Field::named("--key"),
                    text: Knob::SamplePeriod.key().into(),
                    reason: format!(
                        "'{}' is a discrete-time law, run at its own period: its sample \
                         period cannot be searched",
                        controller.name()
                    ),
                });
            }
        }
        let limits = RunLimits::of(&source.config, &source.condition);
        let sides = keys.iter().flat_map(|&(key, nominal)| {
            [Direction::Down, Direction::Up].map(|d| KeySide::of(key, nominal, d, &limits))
        });
        let mut longest_delay = source.condition.get(Knob::Delay).unwrap_or(0.0);
        let mut searches = 0usize;
        for side in sides.flatten() {
            searches += 1;
            if side.key == Knob::Delay {
                longest_delay = longest_delay.max(side.farthest);
            }
        }
        let mut steps = 0.0;
        for controller in &source.controllers {
            let per_run = crate::experiment::check_run(controller, &source.config)?;
            steps += per_run * (source.initial.len() * searches * MAX_PROBES) as f64;
        }
        let work = Work {
            steps,
            peak_bytes: crate::experiment::delay_lines_in_flight(
                longest_delay,
                crate::experiment::delayed_width(&source.plant),
                &source.config,
            ),
        };
        Ok(PreparedKeyMargins {
            controllers: source.controllers,
            keys,
            plant: source.plant,
            condition: source.condition,
            config: source.config,
            initial: source.initial,
            tolerance,
            work,
            from: source.from,
        })
    }
}

impl PreparedKeyMargins {
    /// The number of searches: one per controller, key and direction with room to move.
    pub fn searches(&self) -> usize {
        let limits = RunLimits::of(&self.config, &self.condition);
        let sides = self
            .keys
            .iter()
            .flat_map(|&(key, nominal)| {
                [Direction::Down, Direction::Up].map(|d| KeySide::of(key, nominal, d, &limits))
            })
            .flatten()
            .count();
        self.controllers.len() * sides
    }

    /// Find every margin, calling `on_search` as each search ends.
    pub fn run(&self, on_search: &(dyn Fn() + Sync)) -> KeyMarginsResult {
        match self.run_until(on_search, &|| false) {
            Ok(result) => result,
            Err(Interrupted) => unreachable!("a stop that never says yes cannot interrupt"),
        }
    }

    /// [`PreparedKeyMargins::run`], asking `stop` before each probe: once it says yes, the
    /// searches end and nothing is returned.
    pub fn run_until(
        &self,
        on_search: &(dyn Fn() + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<KeyMarginsResult, Interrupted> {
        let setting = MarginSetting {
            base: &self.plant,
            config: &self.config,
            initial: &self.initial,
            seed: self.condition.seed,
            tolerance: self.tolerance,
        };
        find_key_margins_until(
            &self.controllers,
            &self.keys,
            &self.condition,
            &setting,
            on_search,
            stop,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::request::{ControllerSelection, Controllers, Problem, RunSettings};

    fn request(keys: &[&str]) -> KeyMarginsRequest {
        KeyMarginsRequest {
            source: MarginsSource::Arguments {
                controllers: Controllers::Selected(ControllerSelection::of_ids("pd")),
                run: RunSettings::default(),
                problem: Problem::default(),
            },
            keys: keys.iter().map(|k| k.to_string()).collect(),
            tol: 0.05,
        }
    }

    #[test]
    fn keys_are_read_with_their_nominal_values_and_refused_with_the_reason() {
        let prepared = request(&["delay", "mass"]).prepare().unwrap();
        assert_eq!(prepared.keys, [(Knob::Delay, 0.0), (Knob::Mass, 1.0)]);
        // the delay has no room below 0: three searches
        assert_eq!(prepared.searches(), 3);
        for (keys, says) in [
            (&[][..], "no key given"),
            (&["dealy"][..], "no condition key"),
            (&["delay", "delay"][..], "listed twice"),
            (&["rate_limit"][..], "no finite value"),
            (&["plant.a[1][1]"][..], "no entry a[1][1]"),
        ] {
            let error = request(keys).prepare().unwrap_err().to_string();
            assert!(error.contains(says), "{keys:?}: {error}");
        }
    }

    #[test]
    fn a_stop_that_says_yes_ends_the_searches_with_nothing() {
        let prepared = request(&["mass"]).prepare().unwrap();
        assert_eq!(prepared.run_until(&|| {}, &|| true), Err(Interrupted));
    }
}
