//! What a job given by arguments runs on: a plant and its initial conditions. By default the
//! paper's (the nominal double integrator and the circle of 20 points, conventions §1.3), which
//! is all the command line gives; Python's `plant=` and `initial=` give others (a linear plant
//! of one's own, conventions §1.10). A study file gives its own through its `[plant]` and
//! `[initial_conditions]` and does not use this.

use super::Setting;
use crate::base::InitialPoint;
use crate::engine::AnyController;
use crate::error::{ConfigError, Field};
use crate::experiment::suite::TestId;
use crate::experiment::{
    check_initial_conditions, check_reads, check_reference, initial_conditions,
    initial_conditions_of, Condition,
};
use crate::plant::{unresolved_mode, PlantModel, PlantSet};
use crate::sim::SimConfig;

/// The plant a job runs on and the initial conditions it runs from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Problem {
    /// the plant (default: the paper's nominal double integrator)
    pub plant: PlantModel,
    /// the plant's name in messages, for a plant of one's own
    pub name: Option<String>,
    /// the initial conditions, each a whole state of the plant (`None`: the paper's circle of
    /// 20 points in the plane of the first two states, the others zero)
    pub initial: Option<Vec<InitialPoint>>,
}

impl Problem {
    /// A plant of one's own named `name`, from the paper's circle.
    pub fn on(plant: PlantModel, name: impl Into<String>) -> Self {
        Problem {
            plant,
            name: Some(name.into()),
            initial: None,
        }
    }

    /// Whether this is the paper's problem: its plant and its circle (what the command line
    /// runs).
    pub fn is_the_papers(&self) -> bool {
        self.plant.is_the_papers() && self.initial.is_none()
    }

    /// The plant's name as messages give it.
    fn plant_text(&self) -> String {
        self.name.clone().unwrap_or_else(|| "plant".to_string())
    }

    /// A refusal of the plant given, for `reason`.
    fn refuse_plant(&self, reason: String) -> ConfigError {
        ConfigError::Malformed {
            what: Field::from(Setting::Plant),
            text: self.plant_text(),
            reason,
        }
    }

    /// The initial conditions, each checked against the plant (one component per state) and
    /// the divergence bound of `config`: the points given, or the paper's circle in the plane
    /// of the plant's first two states (refused for a plant of one state, whose plane there
    /// is not).
    pub fn initial(&self, config: &SimConfig) -> Result<Vec<InitialPoint>, ConfigError> {
        let dimension = self.plant.initial_dimension();
        let Some(points) = &self.initial else {
            return match dimension {
                2 => Ok(initial_conditions().to_vec()),
                d if d > 2 => Ok(initial_conditions_of(d)),
                _ => Err(ConfigError::Malformed {
                    what: Field::from(Setting::Initial),
                    text: String::new(),
                    reason: format!(
                        "the paper's circle of initial conditions lies in the plane of the \
                         first two states, and the plant '{}' has {dimension}: give the \
                         initial points",
                        self.plant_text()
                    ),
                }),
            };
        };
        if points.is_empty() {
            return Err(ConfigError::Malformed {
                what: Field::from(Setting::Initial),
                text: String::new(),
                reason: "no initial point given".into(),
            });
        }
        check_initial_conditions(points, dimension, config).map_err(|e| match e {
            ConfigError::Malformed { text, reason, .. } => ConfigError::Malformed {
                what: Field::from(Setting::Initial),
                text,
                reason,
            },
            other => other,
        })?;
        Ok(points.clone())
    }

    /// Refuse, by the plant, what no run on it can start with: a mode the step of `config`
    /// does not resolve (conventions §1.9) and a law of `controllers` reading more outputs
    /// than it has. The paper's plant passes.
    pub fn check_plant(
        &self,
        controllers: &[AnyController],
        config: &SimConfig,
    ) -> Result<(), ConfigError> {
        if self.plant.is_the_papers() {
            return Ok(());
        }
        if let Some(reason) = unresolved_mode(self.plant.fastest_rate(), config.dt) {
            return Err(self.refuse_plant(reason));
        }
        for controller in controllers {
            if let Err(e) = check_reads(controller, &self.plant) {
                let reason = match e {
                    ConfigError::Malformed { reason, .. } => reason,
                    other => other.to_string(),
                };
                return Err(self.refuse_plant(format!(
                    "the controller '{}' cannot run on it: {reason}",
                    controller.name()
                )));
            }
        }
        Ok(())
    }

    /// Refuse, by the plant, a condition whose reference it cannot follow.
    pub fn check_condition(&self, condition: &Condition) -> Result<(), ConfigError> {
        check_reference(condition).map_err(|e| {
            let reason = match e {
                ConfigError::Malformed { reason, .. } => reason,
                other => other.to_string(),
            };
            self.refuse_plant(format!("it cannot follow a reference: {reason}"))
        })
    }

    /// The refusal of the test `test` whose conditions could not be built for `error`: by
    /// the plant, when it is a plant of one's own the test cannot change (a pole test or the
    /// appendage, which change the paper's plant), else `error` as it is.
    pub fn refuse_test(&self, test: TestId, error: ConfigError) -> ConfigError {
        match error {
            ConfigError::Malformed {
                what: Field::Named(what),
                reason,
                ..
            } if what == "test" && !self.plant.is_the_papers() => {
                self.refuse_plant(format!("the {test} test cannot run on it: {reason}"))
            }
            other => other,
        }
    }

    /// The plant's order, for a plant of one's own.
    pub fn order(&self) -> usize {
        self.plant.initial_dimension()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;
    use crate::plant::LinearPlantMatrices;
    use crate::request::keys;
    use crate::request::study::{StudyJob, StudyRequest, Sweep};
    use crate::request::{ControllerSelection, RunSettings};

    fn lagged(pole: f64) -> Problem {
        let matrices = LinearPlantMatrices::new(
            vec![
                vec![0.0, 1.0, 0.0],
                vec![0.0, 0.0, 1.0],
                vec![0.0, 0.0, pole],
            ],
            vec![vec![0.0], vec![0.0], vec![-pole]],
            vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]],
            vec![],
        )
        .unwrap();
        Problem::on(PlantModel::Linear(matrices.build()), "lagged")
    }

    fn request(job: StudyJob, problem: Problem) -> StudyRequest {
        StudyRequest {
            job,
            selection: ControllerSelection::of_ids("pd"),
            run: RunSettings::default(),
            mirror_pairs: true,
            problem,
        }
    }

    #[test]
    fn the_default_problem_is_the_papers_study() {
        let config = SimConfig::default();
        assert_eq!(
            Problem::default().initial(&config).unwrap(),
            initial_conditions().to_vec()
        );
        let study = request(StudyJob::Nominal, Problem::default())
            .study(ControllerId::table1())
            .unwrap();
        let paper = crate::experiment::Study::nominal(study.controllers.clone(), config);
        assert_eq!(study.initial, paper.initial);
        assert_eq!(study.conditions, paper.conditions);
        let sweep = request(
            StudyJob::Sweep(Sweep::of(crate::experiment::suite::TestId::CommandStep)),
            Problem::default(),
        )
        .study(ControllerId::suite())
        .unwrap();
        assert_eq!(sweep.initial, vec![InitialPoint::from([0.0, 0.0])]);
    }

    #[test]
    fn a_plant_of_ones_own_starts_from_the_circle_in_its_first_two_states() {
        let study = request(StudyJob::Nominal, lagged(-10.0))
            .study(ControllerId::table1())
            .unwrap();
        assert_eq!(study.initial, initial_conditions_of(3));
        assert_eq!(study.initial[0].as_slice(), [5.0, 0.0, 0.0]);
    }

    #[test]
    fn points_of_another_length_and_unresolved_modes_are_refused_by_their_keyword() {
        let problem = Problem {
            initial: Some(vec![InitialPoint::new(&[5.0, 0.0]).unwrap()]),
            ..lagged(-10.0)
        };
        let refused = request(StudyJob::Nominal, problem)
            .study(ControllerId::table1())
            .unwrap_err()
            .naming(keys)
            .to_string();
        assert!(
            refused.starts_with(
                "malformed initial '(5, 0)': point 1 of 1: it has 2 components, and an initial \
                 point of this plant has 3"
            ),
            "{refused}"
        );
        let refused = request(StudyJob::Nominal, lagged(-1000.0))
            .study(ControllerId::table1())
            .unwrap_err()
            .naming(keys)
            .to_string();
        assert!(
            refused.starts_with(
                "malformed plant 'lagged': the plant's fastest mode |λ| = 1000 rad/s is not \
                 resolved by the step dt = 0.001 s"
            ),
            "{refused}"
        );
        let poles = request(
            StudyJob::Sweep(Sweep::of(crate::experiment::suite::TestId::PoleReal)),
            lagged(-10.0),
        )
        .study(ControllerId::suite())
        .unwrap_err()
        .to_string();
        assert!(
            poles.starts_with("malformed plant 'lagged': the pole-real test cannot run on it"),
            "{poles}"
        );
    }
}
