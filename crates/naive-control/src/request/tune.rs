//! `tune`: one built-in law, every built-in law, a law of a study file, or the ad hoc
//! integrator's gain of one law.

use super::{RunSettings, Setting, SettingsFrom};
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::ConfigError;
use crate::experiment::Work;
use crate::plant::PlantModel;
use crate::setup::{build_controllers, list_items, Override};
use crate::study_file::StudyFile;
use crate::tuning::integrator::{gain_work, GainRequest, DEFAULT_GAIN_BUDGET};
use crate::tuning::{Objective, TuneRequest};
use std::path::PathBuf;

/// How every law of a tuning job is searched.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneSettings {
    /// the parameters to tune, comma separated (`None`: every tunable one)
    pub params: Option<String>,
    /// evaluations per law
    pub budget: usize,
    /// seed of the search
    pub seed: u64,
    /// what to minimise
    pub objective: Objective,
    /// the largest chattering rate a candidate may have, if bounded
    pub max_chattering: Option<f64>,
    /// the integration settings (a study file's law has the file's)
    pub run: RunSettings,
}

/// Which laws a tuning job tunes.
#[derive(Debug, Clone, PartialEq)]
pub enum TuneJob {
    /// one built-in law by its id, from its paper tuning with the overrides (of it alone)
    One {
        /// the law's id
        controller: String,
        /// overrides of its starting point
        overrides: Vec<Override>,
    },
    /// every built-in law, its report written into `out`
    All {
        /// overrides of the starting points
        overrides: Vec<Override>,
        /// the folder of `tuning.md` and `tuning.json`
        out: PathBuf,
    },
    /// a law of a study file, by its id or name, with the file's run settings
    File {
        /// the study file
        path: PathBuf,
        /// the law's id or name in the file
        name: String,
        /// overrides of the file's laws
        set: Vec<Override<String>>,
    },
}

/// The searches of a tuning job, checked, with their work.
#[derive(Debug)]
pub struct PreparedTuning {
    /// one search per law, in order
    pub requests: Vec<TuneRequest>,
    /// the study file of a [`TuneJob::File`]
    pub file: Option<StudyFile>,
    /// the work of every search
    pub work: Work,
    /// where the run settings came from
    pub from: SettingsFrom,
}

impl TuneSettings {
    fn free(&self) -> Result<Option<Vec<String>>, ConfigError> {
        Ok(self
            .params
            .as_deref()
            .map(|p| list_items(Setting::Params.into(), p))
            .transpose()?
            .map(|items| items.into_iter().map(str::to_string).collect()))
    }

    /// The search of `id`, its starting point the paper's tuning with `overrides` applied.
    pub fn request(
        &self,
        id: ControllerId,
        overrides: &[Override],
    ) -> Result<TuneRequest, ConfigError> {
        let mine: Vec<Override> = overrides
            .iter()
            .filter(|o| o.controller == id)
            .cloned()
            .collect();
        let law = build_controllers(&[id], &mine)?.remove(0);
        self.request_of(&law)
    }

    /// The search of `law`, a law a front end built itself (Python's `Controller`), its
    /// starting point the parameters it was built at.
    pub fn request_of(&self, law: &AnyController) -> Result<TuneRequest, ConfigError> {
        Ok(TuneRequest {
            law: law.definition().clone(),
            plant: PlantModel::default(),
            base: law.params().clone(),
            free: self.free()?,
            objective: self.objective,
            budget: self.budget,
            seed: self.seed,
            config: self.run.sim_config()?,
            max_chattering: self.max_chattering,
        })
    }
}

/// Refuse overrides of any law but `id`, the one being tuned.
pub fn only_overrides_of(id: ControllerId, overrides: &[Override]) -> Result<(), ConfigError> {
    match overrides.iter().find(|o| o.controller != id) {
        Some(stray) => Err(ConfigError::Malformed {
            what: Setting::Override.into(),
            text: format!("{}.{}={}", stray.controller, stray.param, stray.value),
            reason: format!("only {id} is being tuned"),
        }),
        None => Ok(()),
    }
}

/// The sum of the work of `requests`.
fn work_of(requests: &[TuneRequest]) -> Result<Work, ConfigError> {
    requests.iter().try_fold(Work::default(), |sum, r| {
        crate::tuning::work(r).map(|w| sum.then(w))
    })
}

impl TuneSettings {
    /// The checked search of `law` (see [`TuneSettings::request_of`]) and its work; nothing
    /// runs.
    pub fn prepare_of(&self, law: &AnyController) -> Result<PreparedTuning, ConfigError> {
        let requests = vec![self.request_of(law)?];
        Ok(PreparedTuning {
            work: work_of(&requests)?,
            requests,
            file: None,
            from: SettingsFrom::Arguments,
        })
    }
}

impl TuneJob {
    /// The checked searches and their work; nothing runs.
    pub fn prepare(&self, settings: &TuneSettings) -> Result<PreparedTuning, ConfigError> {
        match self {
            TuneJob::One {
                controller,
                overrides,
            } => {
                let id: ControllerId = controller.parse()?;
                only_overrides_of(id, overrides)?;
                let requests = vec![settings.request(id, overrides)?];
                Ok(PreparedTuning {
                    work: work_of(&requests)?,
                    requests,
                    file: None,
                    from: SettingsFrom::Arguments,
                })
            }
            TuneJob::All { overrides, out } => {
                crate::report::tuning::check_tuning_dir(&Setting::Out.into(), out)?;
                let requests = ControllerId::ALL
                    .iter()
                    .map(|&id| settings.request(id, overrides))
                    .collect::<Result<Vec<_>, _>>()?;
                Ok(PreparedTuning {
                    work: work_of(&requests)?,
                    requests,
                    file: None,
                    from: SettingsFrom::Arguments,
                })
            }
            TuneJob::File { path, name, set } => {
                let file = StudyFile::read(path, set)?;
                let mut request = file.tune_request(name)?;
                request.free = settings.free()?;
                request.objective = settings.objective;
                request.max_chattering = settings.max_chattering;
                request.budget = settings.budget;
                request.seed = settings.seed;
                let requests = vec![request];
                Ok(PreparedTuning {
                    work: work_of(&requests)?,
                    requests,
                    file: Some(file),
                    from: SettingsFrom::StudyFile,
                })
            }
        }
    }
}

/// A tuning of the ad hoc integrator's gain of one built-in law.
#[derive(Debug, Clone, PartialEq)]
pub struct GainJob {
    /// the law's id
    pub controller: String,
    /// overrides of its parameters (of it alone)
    pub overrides: Vec<Override>,
    /// the starting gain (default: Table 3's uniform gain)
    pub start: Option<f64>,
    /// evaluations (default: [`DEFAULT_GAIN_BUDGET`])
    pub budget: Option<usize>,
    /// seed of the search
    pub seed: u64,
    /// the integration settings
    pub run: RunSettings,
}

impl GainJob {
    /// The checked search and its work; nothing runs.
    pub fn prepare(&self) -> Result<(GainRequest, Work), ConfigError> {
        let id: ControllerId = self.controller.parse()?;
        only_overrides_of(id, &self.overrides)?;
        let law = build_controllers(&[id], &self.overrides)?.remove(0);
        self.prepare_of(law)
    }

    /// The checked search of the gain of `law`, a law a front end built itself (Python's
    /// `Controller`), in place of the job's controller and overrides, and its work; nothing
    /// runs. The law is refused if it has an integrator already: the search wraps it in one.
    pub fn prepare_of(&self, law: AnyController) -> Result<(GainRequest, Work), ConfigError> {
        if law.integrator().is_some() {
            return Err(ConfigError::Malformed {
                what: Setting::Controller.into(),
                text: law.name().to_string(),
                reason: "it has an ad hoc integrator already: give the law without it".into(),
            });
        }
        let request = GainRequest {
            law,
            start: self.start.unwrap_or(crate::report::table3::AD_HOC_GAIN),
            budget: self.budget.unwrap_or(DEFAULT_GAIN_BUDGET),
            seed: self.seed,
            config: self.run.sim_config()?,
        };
        let work = gain_work(&request)?;
        Ok((request, work))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> TuneSettings {
        TuneSettings {
            params: Some("k1".into()),
            budget: 20,
            seed: 0,
            objective: Objective::Nominal,
            max_chattering: None,
            run: RunSettings::default(),
        }
    }

    #[test]
    fn a_law_given_built_is_searched_from_the_parameters_it_was_built_at() {
        let id = ControllerId::Pd;
        let set = vec![Override {
            controller: id,
            param: "k1".into(),
            value: 0.5,
        }];
        let law = build_controllers(&[id], &set).unwrap().remove(0);
        let given = settings().prepare_of(&law).unwrap();
        let by_id = settings().request(id, &set).unwrap();
        assert_eq!(given.requests.len(), 1);
        assert_eq!(given.requests[0].base, by_id.base);
        assert_eq!(given.requests[0].free, Some(vec!["k1".to_string()]));
        assert_eq!(given.from, SettingsFrom::Arguments);
        assert_eq!(given.work, crate::tuning::work(&by_id).unwrap());
    }

    #[test]
    fn the_gain_search_refuses_a_law_with_an_integrator_already() {
        let job = GainJob {
            controller: String::new(),
            overrides: Vec::new(),
            start: None,
            budget: None,
            seed: 0,
            run: RunSettings::default(),
        };
        let law = build_controllers(&[ControllerId::Pd], &[])
            .unwrap()
            .remove(0);
        let wrapped = law.clone().with_integrator(0.05).unwrap();
        let refused = job.prepare_of(wrapped).unwrap_err().to_string();
        assert!(
            refused.contains("has an ad hoc integrator already"),
            "{refused}"
        );
        let (request, _) = job.prepare_of(law).unwrap();
        assert_eq!(request.budget, DEFAULT_GAIN_BUDGET);
    }
}
