//! `nominal` and `sweep`: the study of built-in controllers on the nominal plant or over a
//! test's grid.

use super::{ControllerSelection, Problem, RunSettings, Setting};
use crate::base::InitialPoint;
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, Field, Words};
use crate::experiment::suite::{Grid, SignalOptions, TestId, TestSetting};
use crate::experiment::Study;
use crate::params::format_number;
use crate::plant::PlantSet;
use crate::robustness::montecarlo::shard_range;

/// The tests that draw random numbers, with their verb, for a message: "the noise test draws".
pub(super) fn seeded_tests() -> String {
    let seeded = TestId::taking(TestSetting::Seed);
    let (tests, draw) = if seeded.len() == 1 {
        ("test", "draws")
    } else {
        ("tests", "draw")
    };
    format!("the {} {tests} {draw}", TestId::in_words(&seeded))
}

/// What a study is of.
#[derive(Debug, Clone, PartialEq)]
pub enum StudyJob {
    /// the nominal plant (Table 1)
    Nominal,
    /// a test over its grid
    Sweep(Sweep),
}

/// A test swept over its grid, with what shapes the grid and the test's signals.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// the test
    pub test: TestId,
    /// grid values replacing the test's default grid
    pub values: Option<Vec<f64>>,
    /// the appendage masses of the appendage test
    pub m0: Option<Vec<f64>>,
    /// the base seed of the noise test's streams (the default is 0)
    pub seed: Option<u64>,
    /// the frequency of the sine tests' signal, Hz
    pub frequency: Option<f64>,
    /// the amplitude of the command tests' reference
    pub amplitude: Option<f64>,
}

impl Sweep {
    /// A sweep of `test` over its default grid.
    pub fn of(test: TestId) -> Self {
        Sweep {
            test,
            values: None,
            m0: None,
            seed: None,
            frequency: None,
            amplitude: None,
        }
    }

    /// The test's signals; a frequency or an amplitude is refused where the test has no
    /// signal it would shape.
    pub fn signals(&self) -> Result<SignalOptions, ConfigError> {
        let test = self.test;
        let mut signals = SignalOptions::default();
        let unused = |setting: Setting, value: f64, of: TestSetting| {
            let takers = TestId::taking(of);
            let take = if takers.len() == 1 { "takes" } else { "take" };
            ConfigError::NotApplicable {
                what: setting.into(),
                text: format_number(value),
                reason: Words::new()
                    .text(format!("only {} {take} ", TestId::in_words(&takers)))
                    .field(setting)
                    .text(format!(", not '{test}'")),
            }
        };
        if let Some(frequency) = self.frequency {
            if !test.takes(TestSetting::Frequency) {
                return Err(unused(
                    Setting::Frequency,
                    frequency,
                    TestSetting::Frequency,
                ));
            }
            signals.frequency = frequency;
        }
        if let Some(amplitude) = self.amplitude {
            if !test.takes(TestSetting::Amplitude) {
                return Err(unused(
                    Setting::Amplitude,
                    amplitude,
                    TestSetting::Amplitude,
                ));
            }
            signals.amplitude = amplitude;
        }
        Ok(signals)
    }

    /// The noise streams' base seed; a seed is refused for any other test.
    pub fn seed(&self) -> Result<u64, ConfigError> {
        match self.seed {
            Some(seed) if !self.test.takes(TestSetting::Seed) => Err(ConfigError::Malformed {
                what: Field::from(Setting::Seed),
                text: seed.to_string(),
                reason: format!(
                    "only {} random numbers, not '{}'",
                    seeded_tests(),
                    self.test
                ),
            }),
            Some(seed) => Ok(seed),
            None => Ok(0),
        }
    }
}

/// A study of built-in controllers: nominal or swept.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRequest {
    /// what the study is of
    pub job: StudyJob,
    /// the controllers
    pub selection: ControllerSelection,
    /// the integration settings
    pub run: RunSettings,
    /// whether one run of each mirror pair is mirrored instead of simulated
    pub mirror_pairs: bool,
    /// the plant and the initial conditions (default: the paper's)
    pub problem: Problem,
}

impl StudyRequest {
    /// The study's name in its output and progress: `nominal` or the test's id.
    pub fn name(&self) -> &'static str {
        match &self.job {
            StudyJob::Nominal => "nominal",
            StudyJob::Sweep(sweep) => sweep.test.as_str(),
        }
    }

    /// The controllers a study runs when none are selected: every Table 1 law on the nominal
    /// plant, the eleven that stabilise it for a sweep.
    pub fn default_controllers(&self) -> &'static [ControllerId] {
        match self.job {
            StudyJob::Nominal => ControllerId::table1(),
            StudyJob::Sweep(_) => ControllerId::suite(),
        }
    }

    /// The checked study, nothing run; `default` is the controllers run when none are
    /// selected (see [`StudyRequest::default_controllers`]).
    pub fn study(&self, default: &[ControllerId]) -> Result<Study, ConfigError> {
        self.study_with(|| self.selection.controllers(default))
    }

    /// The checked study of `laws`, built by a front end itself, in place of the selection's
    /// (Python's `Controller` objects); nothing run.
    pub fn study_of(&self, laws: Vec<AnyController>) -> Result<Study, ConfigError> {
        self.study_with(|| Ok(laws))
    }

    /// The checked study, its controllers made by `controllers` once the settings are
    /// checked, so that a refusal names the first bad setting in the same order whoever
    /// chose the laws.
    fn study_with(
        &self,
        controllers: impl FnOnce() -> Result<Vec<AnyController>, ConfigError>,
    ) -> Result<Study, ConfigError> {
        let problem = &self.problem;
        let mut study = match &self.job {
            StudyJob::Nominal => {
                let config = self.run.sim_config()?;
                let initial = problem.initial(&config)?;
                let controllers = controllers()?;
                problem.check_plant(&controllers, &config)?;
                Study {
                    initial,
                    ..Study::nominal_on(problem.plant.clone(), controllers, config)
                }
            }
            StudyJob::Sweep(sweep) => {
                let signals = sweep.signals()?;
                let seed = sweep.seed()?;
                let config = self.run.sim_config()?;
                let follows = sweep.test.follows_a_command();
                if let (true, Some(points)) = (follows, &problem.initial) {
                    return Err(ConfigError::Malformed {
                        what: Setting::Initial.into(),
                        text: format!("{} points", points.len()),
                        reason: format!(
                            "the {} test follows a command from rest at the origin, so it takes \
                             no initial conditions",
                            sweep.test
                        ),
                    });
                }
                let initial = if follows {
                    Vec::new()
                } else {
                    problem.initial(&config)?
                };
                let controllers = controllers()?;
                problem.check_plant(&controllers, &config)?;
                let mut study = sweep
                    .test
                    .study(controllers)
                    .on(problem.plant.clone())
                    .config(config)
                    .grid(Grid {
                        values: sweep.values.as_deref(),
                        m0: sweep.m0.as_deref(),
                    })
                    .seed(seed)
                    .signals(&signals)
                    .build()
                    .map_err(|e| problem.refuse_test(sweep.test, e))?;
                if !follows {
                    study.initial = initial;
                } else if !problem.plant.is_the_papers() {
                    // from rest: the origin of the plant's whole state
                    study.initial = vec![InitialPoint::new(&vec![0.0; problem.order()])?];
                }
                study
            }
        };
        if !problem.plant.is_the_papers() {
            for condition in &study.conditions {
                problem.check_condition(condition)?;
            }
        }
        study.mirror_pairs = self.mirror_pairs;
        Ok(study)
    }
}

/// The points of `study`: one per controller and condition.
pub fn point_total(study: &Study) -> usize {
    study.controllers.len() * study.conditions.len()
}

/// The points (controller × condition, in order) of shard `index` of `count` of `study`.
pub fn shard_points(study: &Study, (index, count): (u64, u64)) -> std::ops::Range<usize> {
    let range = shard_range(point_total(study) as u64, index, count);
    range.start as usize..range.end as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::request::keys;

    fn flags(setting: Setting) -> &'static str {
        match setting {
            Setting::Seed => "--seed",
            Setting::Frequency => "--frequency",
            other => other.key(),
        }
    }

    #[test]
    fn a_refusal_names_the_setting_in_the_front_ends_words() {
        let sweep = Sweep {
            seed: Some(3),
            ..Sweep::of(TestId::Mass)
        };
        let message = |names| sweep.seed().unwrap_err().naming(names).to_string();
        assert_eq!(
            message(flags),
            "malformed --seed '3': only the noise test draws random numbers, not 'mass'"
        );
        assert!(message(keys).starts_with("malformed seed '3'"));
        let sine = Sweep {
            frequency: Some(2.0),
            ..Sweep::of(TestId::Noise)
        };
        assert_eq!(
            sine.signals().unwrap_err().naming(flags).to_string(),
            "malformed --frequency '2': only disturbance-sine and command-sine take \
             --frequency, not 'noise'"
        );
        assert_eq!(
            sine.signals().unwrap_err().to_string(),
            "malformed frequency '2': only disturbance-sine and command-sine take frequency, \
             not 'noise'"
        );
        let noise = Sweep {
            seed: Some(3),
            ..Sweep::of(TestId::Noise)
        };
        assert_eq!(noise.seed(), Ok(3));
    }

    #[test]
    fn laws_given_built_make_the_study_their_ids_make() {
        let request = StudyRequest {
            job: StudyJob::Sweep(Sweep {
                values: Some(vec![0.5, 2.0]),
                ..Sweep::of(TestId::Mass)
            }),
            selection: ControllerSelection::of_ids("pd,csmc"),
            run: RunSettings::default(),
            mirror_pairs: false,
            problem: Problem::default(),
        };
        let by_ids = request.study(request.default_controllers()).unwrap();
        let laws = request
            .selection
            .controllers(request.default_controllers())
            .unwrap();
        let given = request.study_of(laws).unwrap();
        let names = |s: &Study| s.controllers.iter().map(|c| c.name()).collect::<Vec<_>>();
        assert_eq!(names(&given), names(&by_ids));
        assert_eq!(given.conditions.len(), by_ids.conditions.len());
        assert_eq!(given.work().unwrap(), by_ids.work().unwrap());
        assert!(!given.mirror_pairs);
        let seeded = StudyRequest {
            job: StudyJob::Sweep(Sweep {
                seed: Some(3),
                ..Sweep::of(TestId::Mass)
            }),
            ..request
        };
        assert!(seeded.study_of(Vec::new()).is_err());
    }

    #[test]
    fn a_request_builds_the_study_it_names() {
        let request = StudyRequest {
            job: StudyJob::Sweep(Sweep {
                values: Some(vec![0.5, 2.0]),
                ..Sweep::of(TestId::Mass)
            }),
            selection: ControllerSelection::of_ids("pd,csmc"),
            run: RunSettings::default(),
            mirror_pairs: false,
            problem: Problem::default(),
        };
        let study = request.study(request.default_controllers()).unwrap();
        assert_eq!(request.name(), "mass");
        assert_eq!((study.controllers.len(), study.conditions.len()), (2, 2));
        assert!(!study.mirror_pairs);
        assert_eq!(point_total(&study), 4);
        assert_eq!(shard_points(&study, (1, 2)), 2..4);
    }
}
