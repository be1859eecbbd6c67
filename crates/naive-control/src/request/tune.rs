//! `tune`: one built-in law, every built-in law, a law of a study file, or the ad hoc
//! integrator's gain of one law.

use super::{overrides, set_items, Problem, RunSettings, Setting, SettingsFrom};
use crate::control::ControllerId;
use crate::engine::{AnyController, LawId};
use crate::error::{ConfigError, Words};
use crate::experiment::Work;
use crate::params::format_number;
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
    /// the plant the objective's runs are on (default: the paper's)
    pub plant: PlantModel,
}

/// Which laws a tuning job tunes.
#[derive(Debug, Clone, PartialEq)]
pub enum TuneJob {
    /// one law by its name (a built-in id, or an installed law of one's own), from its
    /// nominal tuning with the overrides (of it alone)
    One {
        /// the law's name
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

    /// The search of `id`, its starting point its nominal tuning (a built-in law's is the
    /// paper's) with `overrides` applied.
    pub fn request(
        &self,
        id: impl Into<LawId>,
        overrides: &[Override],
    ) -> Result<TuneRequest, ConfigError> {
        let id: LawId = id.into();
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
            plant: self.plant.clone(),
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
pub fn only_overrides_of(id: &LawId, overrides: &[Override]) -> Result<(), ConfigError> {
    match overrides.iter().find(|o| o.controller != *id) {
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
                let id: LawId = controller.parse()?;
                only_overrides_of(&id, overrides)?;
                let requests = vec![settings.request(id, overrides)?];
                Ok(PreparedTuning {
                    work: work_of(&requests)?,
                    requests,
                    file: None,
                    from: SettingsFrom::Arguments,
                })
            }
            TuneJob::All { overrides, out } => {
                if let Some(own) = overrides.iter().find(|o| o.controller.builtin().is_none()) {
                    return Err(ConfigError::Malformed {
                        what: Setting::Override.into(),
                        text: format!("{}.{}={}", own.controller, own.param, own.value),
                        reason: format!(
                            "every law's tuning is of the built-in laws, and '{}' is not one",
                            own.controller
                        ),
                    });
                }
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

/// What a tuning minimises, as a front end names it: a law's own parameters by an
/// [`Objective`], or the ad hoc integrator's gain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TuneObjective {
    /// the law's own parameters, for this objective
    Law(Objective),
    /// the gain `k_I` of the ad hoc integrator around the law (Fig. 9)
    Integrator,
}

impl std::str::FromStr for TuneObjective {
    type Err = ConfigError;
    fn from_str(s: &str) -> Result<Self, ConfigError> {
        match s {
            "integrator" => Ok(TuneObjective::Integrator),
            _ => s.parse().map(TuneObjective::Law),
        }
    }
}

/// Which law a tuning tunes, as a front end was given it.
#[derive(Debug, Clone)]
pub enum TuneTarget {
    /// a law by its name: a built-in id, or with a study file the id or name of one of its
    /// laws (empty: none given)
    Named(String),
    /// every built-in law
    All,
    /// a law a front end built itself (Python's `Controller`), tuned from the parameters it
    /// was built at
    Given(AnyController),
}

/// A tuning as a front end was asked for it: the objective, the law, and every option that
/// shapes a search as given (`None`: not given). [`TuneSpec::prepare`] decides which options
/// go with which objective and law, refusing a combination that does not go together by
/// the setting it blames, then prepares the searches; so the command line and Python hold
/// one set of rules.
#[derive(Debug, Clone)]
pub struct TuneSpec {
    /// what is minimised
    pub objective: TuneObjective,
    /// which law
    pub target: TuneTarget,
    /// a study file whose law [`TuneTarget::Named`] names, with the file's run settings
    pub study: Option<PathBuf>,
    /// overrides `ID.PARAM=VALUE` of the built-in laws' starting points, or with a study file
    /// `NAME.PARAM=VALUE` of its laws
    pub set: Vec<String>,
    /// a TOML file of overrides of the built-in laws (`set` wins over it)
    pub config: Option<PathBuf>,
    /// the parameters to tune, comma separated (`None`: every tunable one)
    pub params: Option<String>,
    /// evaluations per law (`None`: the objective's default)
    pub budget: Option<usize>,
    /// seed of the search
    pub seed: u64,
    /// the largest chattering rate a candidate may have, if bounded
    pub max_chattering: Option<f64>,
    /// the starting gain of the integrator's tuning
    pub integrator: Option<f64>,
    /// the folder of the report of every law's tuning (`None`: the default report folder)
    pub out: Option<PathBuf>,
    /// the integration settings (a study file's law has the file's)
    pub run: RunSettings,
    /// the plant the objective's runs are on (default: the paper's; its initial conditions
    /// are always the paper's circle)
    pub problem: Problem,
}

/// The searches a [`TuneSpec`] stands for, checked, with their work.
#[derive(Debug)]
pub enum PreparedTune {
    /// searches of laws' own parameters (boxed: they hold a study file)
    Laws(Box<PreparedTuning>),
    /// the search of the ad hoc integrator's gain of one law
    Gain {
        /// the search
        request: GainRequest,
        /// its work
        work: Work,
    },
}

impl TuneSpec {
    /// A tuning of `target` by `objective` with no option given: the default budget, seed 0,
    /// the default run settings.
    pub fn new(objective: TuneObjective, target: TuneTarget) -> Self {
        TuneSpec {
            objective,
            target,
            study: None,
            set: Vec::new(),
            config: None,
            params: None,
            budget: None,
            seed: 0,
            max_chattering: None,
            integrator: None,
            out: None,
            run: RunSettings::default(),
            problem: Problem::default(),
        }
    }

    /// The checked searches and their work; nothing runs. A setting that does not go with the
    /// objective or the law is refused by the setting it is: the integrator's gain is
    /// searched for one law and takes neither every law, a study file, parameters, an output
    /// folder nor a chattering bound; a starting gain goes with the integrator's tuning only;
    /// an output folder with every law's tuning only; a study file with a law named in it.
    pub fn prepare(&self) -> Result<PreparedTune, ConfigError> {
        self.check_problem()?;
        match self.objective {
            TuneObjective::Integrator => self.prepare_gain(),
            TuneObjective::Law(objective) => self.prepare_laws(objective),
        }
    }

    /// Refuse a plant of one's own or initial conditions where the tuning cannot take them:
    /// the objective starts from the paper's circle in the plane of two states (as a study
    /// file's `[plant]` is refused by `tune --study` unless it has two), the integrator's
    /// tuning and a study file's law are tuned on their own plants.
    fn check_problem(&self) -> Result<(), ConfigError> {
        let problem = &self.problem;
        if let Some(points) = &problem.initial {
            return Err(ConfigError::Malformed {
                what: Setting::Initial.into(),
                text: format!("{} points", points.len()),
                reason: "the tuner's objective starts from the paper's 20 initial conditions \
                         (q1, q2), and takes no others"
                    .into(),
            });
        }
        if problem.is_the_papers() {
            return Ok(());
        }
        let name = problem.name.clone().unwrap_or_else(|| "plant".into());
        let refuse = |reason: String| ConfigError::Malformed {
            what: Setting::Plant.into(),
            text: name.clone(),
            reason,
        };
        if self.study.is_some() {
            return Err(refuse(
                "a study file's law is tuned on the file's own plant (its [plant] table)".into(),
            ));
        }
        if self.objective == TuneObjective::Integrator {
            return Err(refuse(
                "objective integrator tunes the gain on the paper's plant (its disturbance \
                 steps and nominal runs)"
                    .into(),
            ));
        }
        if matches!(self.target, TuneTarget::All) {
            return Err(refuse("every law's tuning is on the paper's plant".into()));
        }
        let states = problem.order();
        if states != 2 {
            return Err(refuse(format!(
                "the tuner's objective starts from the paper's 20 initial conditions (q1, q2), \
                 and the plant '{name}' has {states} states: a plant of one's own is tuned on \
                 only when it has two"
            )));
        }
        let law = match &self.target {
            TuneTarget::Given(law) => vec![law.clone()],
            _ => Vec::new(),
        };
        problem.check_plant(&law, &self.run.sim_config()?)
    }

    fn prepare_gain(&self) -> Result<PreparedTune, ConfigError> {
        let overrides = overrides(self.config.as_deref(), &self.set)?;
        let elsewhere = [
            (Setting::All, matches!(self.target, TuneTarget::All)),
            (Setting::Study, self.study.is_some()),
            (Setting::Params, self.params.is_some()),
            (Setting::Out, self.out.is_some()),
            (Setting::MaxChattering, self.max_chattering.is_some()),
        ];
        if let Some((setting, _)) = elsewhere.iter().find(|(_, given)| *given) {
            return Err(ConfigError::NotApplicable {
                what: Setting::Objective.into(),
                text: "integrator".into(),
                reason: Words::new()
                    .text("it tunes one controller's k_I, without ")
                    .field(*setting),
            });
        }
        let job = GainJob {
            controller: match &self.target {
                TuneTarget::Named(name) => name.clone(),
                _ => String::new(),
            },
            overrides,
            start: self.integrator,
            budget: self.budget,
            seed: self.seed,
            run: self.run,
        };
        let (request, work) = match &self.target {
            TuneTarget::Given(law) => {
                no_overrides_of_a_built_law(&job.overrides)?;
                job.prepare_of(law.clone())?
            }
            _ => job.prepare()?,
        };
        Ok(PreparedTune::Gain { request, work })
    }

    fn prepare_laws(&self, objective: Objective) -> Result<PreparedTune, ConfigError> {
        if let Some(k) = self.integrator {
            return Err(ConfigError::NotApplicable {
                what: Setting::Integrator.into(),
                text: format_number(k),
                reason: Words::new()
                    .text("only ")
                    .field(Setting::Objective)
                    .text(" integrator starts from a gain"),
            });
        }
        let settings = TuneSettings {
            params: self.params.clone(),
            budget: self.budget.unwrap_or(crate::tuning::DEFAULT_BUDGET),
            seed: self.seed,
            objective,
            max_chattering: self.max_chattering,
            run: self.run,
            plant: self.problem.plant.clone(),
        };
        if let Some(path) = &self.study {
            let name = match &self.target {
                TuneTarget::Named(name) => name.clone(),
                _ => {
                    return Err(ConfigError::Malformed {
                        what: Setting::Study.into(),
                        text: path.display().to_string(),
                        reason: "it tunes a law the file names; a law given built, or every \
                                 built-in law, is tuned without it"
                            .into(),
                    })
                }
            };
            let job = TuneJob::File {
                path: path.clone(),
                name,
                set: set_items::<String>(&self.set)?,
            };
            return job
                .prepare(&settings)
                .map(|prepared| PreparedTune::Laws(Box::new(prepared)));
        }
        let overrides = overrides(self.config.as_deref(), &self.set)?;
        let job = match &self.target {
            TuneTarget::Named(_) | TuneTarget::Given(_) if self.out.is_some() => {
                return Err(ConfigError::NotApplicable {
                    what: Setting::Out.into(),
                    text: self.out.clone().unwrap_or_default().display().to_string(),
                    reason: Words::new()
                        .text("only tune ")
                        .field(Setting::All)
                        .text(" writes files; one tuning prints to stdout"),
                })
            }
            TuneTarget::Named(controller) => TuneJob::One {
                controller: controller.clone(),
                overrides,
            },
            TuneTarget::All => TuneJob::All {
                overrides,
                out: self
                    .out
                    .clone()
                    .unwrap_or_else(|| crate::report::default_out_dir().to_path_buf()),
            },
            TuneTarget::Given(law) => {
                no_overrides_of_a_built_law(&overrides)?;
                if law.integrator().is_some() {
                    return Err(ConfigError::NotApplicable {
                        what: Setting::Controllers.into(),
                        text: law.name().to_string(),
                        reason: Words::new()
                            .text(
                                "the tuner tunes a law without the ad hoc integrator: give the \
                                 law without it (its gain is tuned by ",
                            )
                            .field(Setting::Objective)
                            .text(" integrator)"),
                    });
                }
                return settings
                    .prepare_of(law)
                    .map(|prepared| PreparedTune::Laws(Box::new(prepared)));
            }
        };
        job.prepare(&settings)
            .map(|prepared| PreparedTune::Laws(Box::new(prepared)))
    }
}

/// Refuse overrides of a law given built: it is tuned from the parameters it was built at.
fn no_overrides_of_a_built_law(overrides: &[Override]) -> Result<(), ConfigError> {
    match overrides.first() {
        Some(first) => Err(ConfigError::Malformed {
            what: Setting::Override.into(),
            text: format!("{}.{}={}", first.controller, first.param, first.value),
            reason: "a law given built is tuned from the parameters it was built at".into(),
        }),
        None => Ok(()),
    }
}

/// A tuning of the ad hoc integrator's gain of one law by its name.
#[derive(Debug, Clone, PartialEq)]
pub struct GainJob {
    /// the law's name (a built-in id, or an installed law of one's own)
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
        let id: LawId = self.controller.parse()?;
        only_overrides_of(&id, &self.overrides)?;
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
            plant: PlantModel::default(),
        }
    }

    #[test]
    fn a_law_given_built_is_searched_from_the_parameters_it_was_built_at() {
        let id = ControllerId::Pd;
        let set = vec![Override {
            controller: id.into(),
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

    fn refusal(spec: &TuneSpec) -> String {
        spec.prepare()
            .unwrap_err()
            .naming(crate::request::keys)
            .to_string()
    }

    #[test]
    fn options_that_do_not_go_with_the_objective_or_the_law_are_refused_by_name() {
        let gain = |target| TuneSpec::new(TuneObjective::Integrator, target);
        let law = |target| TuneSpec::new(TuneObjective::Law(Objective::Nominal), target);
        let pd = || TuneTarget::Named("pd".into());
        assert_eq!(
            refusal(&gain(TuneTarget::All)),
            "malformed objective 'integrator': it tunes one controller's k_I, without all"
        );
        for (spec, without) in [
            (
                TuneSpec {
                    study: Some("s.toml".into()),
                    ..gain(pd())
                },
                "study",
            ),
            (
                TuneSpec {
                    params: Some("k1".into()),
                    ..gain(pd())
                },
                "params",
            ),
            (
                TuneSpec {
                    out: Some("dir".into()),
                    ..gain(pd())
                },
                "out",
            ),
            (
                TuneSpec {
                    max_chattering: Some(1.0),
                    ..gain(pd())
                },
                "max_chattering",
            ),
        ] {
            assert!(
                refusal(&spec).ends_with(&format!("without {without}")),
                "{without}"
            );
        }
        let started = TuneSpec {
            integrator: Some(0.1),
            ..law(pd())
        };
        assert_eq!(
            refusal(&started),
            "malformed integrator '0.1': only objective integrator starts from a gain"
        );
        let written = TuneSpec {
            out: Some("dir".into()),
            ..law(pd())
        };
        assert!(refusal(&written).starts_with("malformed out 'dir': only tune all writes files"));
        let built = build_controllers(&[ControllerId::Pd], &[])
            .unwrap()
            .remove(0);
        let filed = TuneSpec {
            study: Some("s.toml".into()),
            ..law(TuneTarget::Given(built.clone()))
        };
        assert!(refusal(&filed).starts_with("malformed study 's.toml'"));
        let wrapped = law(TuneTarget::Given(built.with_integrator(0.05).unwrap()));
        assert!(refusal(&wrapped).contains("without the ad hoc integrator"));
    }

    #[test]
    fn a_spec_prepares_the_job_its_objective_and_law_stand_for() {
        let one = TuneSpec {
            budget: Some(20),
            params: Some("k1".into()),
            ..TuneSpec::new(
                TuneObjective::Law(Objective::Nominal),
                TuneTarget::Named("pd".into()),
            )
        };
        match one.prepare().unwrap() {
            PreparedTune::Laws(prepared) => {
                assert_eq!(prepared.requests.len(), 1);
                assert_eq!(prepared.requests[0].budget, 20);
            }
            PreparedTune::Gain { .. } => panic!("a law's own parameters are searched"),
        }
        let gain = TuneSpec::new(TuneObjective::Integrator, TuneTarget::Named("pd".into()));
        match gain.prepare().unwrap() {
            PreparedTune::Gain { request, .. } => assert_eq!(request.budget, DEFAULT_GAIN_BUDGET),
            PreparedTune::Laws(_) => panic!("the integrator's gain is searched"),
        }
        assert_eq!(
            "integrator".parse::<TuneObjective>().unwrap(),
            TuneObjective::Integrator
        );
        assert_eq!(
            "robust".parse::<TuneObjective>().unwrap(),
            TuneObjective::Law(Objective::Robust)
        );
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
