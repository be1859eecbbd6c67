//! The condition of one test at one grid value: the row's change made to a plant and the
//! nominal environment, set up by [`TestId::condition`] and built by
//! [`TestCondition::build`].

use super::test_rows::value_of;
use super::{Change, Condition, SignalOptions, TestId};
use crate::base::format_number;
use crate::error::{ConfigError, Field};
use crate::plant::{PlantModel, PlantSet, MAX_RATE_STEP};
use crate::sim::SimConfig;

impl TestId {
    /// The condition of this test at grid value `value` (`None` for the tests without a
    /// grid), to set up and [build](TestCondition::build): on the paper's nominal plant unless
    /// [`TestCondition::on`] gives a plant of any set, with the first appendage mass, seed 0
    /// and the default signals unless set, and checked against run settings only if asked.
    ///
    /// ```
    /// use naive_control::experiment::suite::TestId;
    /// use naive_control::sim::SimConfig;
    ///
    /// let delayed = TestId::Delay.condition(Some(0.2)).build()?;
    /// assert_eq!(delayed.env.delay, 0.2);
    /// let config = SimConfig::new(0.1, 100.0)?;
    /// assert!(TestId::Delay.condition(Some(0.05)).checked_against(&config).build().is_err());
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn condition(self, value: Option<f64>) -> TestCondition {
        TestCondition {
            test: self,
            value,
            m0: None,
            seed: 0,
            signals: SignalOptions::default(),
            plant: PlantModel::default(),
            config: None,
        }
    }
}

/// The condition of one test being set up (see [`TestId::condition`]): each method sets one
/// choice, [`TestCondition::build`] makes the condition.
#[derive(Debug, Clone)]
#[must_use = "a test condition is only set up: build it"]
pub struct TestCondition<S: PlantSet = PlantModel> {
    test: TestId,
    value: Option<f64>,
    m0: Option<f64>,
    seed: u64,
    signals: SignalOptions,
    plant: S,
    config: Option<SimConfig>,
}

impl<S: PlantSet> TestCondition<S> {
    /// The plant the test changes, of any plant set (default: the paper's nominal plant).
    pub fn on<P: PlantSet>(self, plant: P) -> TestCondition<P> {
        TestCondition {
            test: self.test,
            value: self.value,
            m0: self.m0,
            seed: self.seed,
            signals: self.signals,
            plant,
            config: self.config,
        }
    }

    /// The appendage's mass `m0` (the appendage test; `None`: the first of
    /// [`TestId::DEFAULT_APPENDAGE_MASSES`]).
    pub fn m0(self, m0: Option<f64>) -> Self {
        TestCondition { m0, ..self }
    }

    /// The base seed of the noise streams (default: 0).
    pub fn seed(self, seed: u64) -> Self {
        TestCondition { seed, ..self }
    }

    /// The frequency and amplitude of the disturbance and command tests' signals.
    pub fn signals(self, signals: &SignalOptions) -> Self {
        TestCondition {
            signals: *signals,
            ..self
        }
    }

    /// Check the condition against `config` as a study checks each of its conditions: the
    /// environment's values, and a plant whose fastest mode the step resolves.
    pub fn checked_against(self, config: &SimConfig) -> Self {
        TestCondition {
            config: Some(*config),
            ..self
        }
    }

    /// The condition: the test's change of the plant (by the set's
    /// [`PlantSet::perturbed`]; a change the set does not have is refused) or of the
    /// environment, checked against the run settings if asked.
    pub fn build(self) -> Result<Condition<S>, ConfigError> {
        let TestCondition {
            test,
            value,
            m0,
            seed,
            signals,
            plant: base,
            config,
        } = self;
        let signals = &signals;
        let spec = test.spec();
        let mut condition = Condition {
            value: if test.has_grid() { value } else { None },
            ..Condition::on(base.clone())
        };
        condition.env.seed = seed;
        match spec.change {
            Change::Plant(perturbation) => {
                let m0 = m0.unwrap_or(TestId::DEFAULT_APPENDAGE_MASSES[0]);
                let change = perturbation(value_of(spec.name, value)?, m0);
                condition.plant =
                    base.perturbed(&change)?
                        .ok_or_else(|| ConfigError::Malformed {
                            what: Field::named("test"),
                            text: spec.name.to_string(),
                            reason: format!(
                                "the plant cannot take {}: a change of the paper's plant \
                                 (conventions §1.10)",
                                change.describe()
                            ),
                        })?;
                if let Some(family) = spec.families {
                    condition.family = Some((family, m0));
                }
            }
            Change::Environment(edit) => edit(&mut condition.env, value, signals)?,
        }
        if let Some(config) = &config {
            condition.env.validate(config)?;
            check_resolved(test, &condition, config)?;
        }
        Ok(condition)
    }
}

/// Refuse a condition whose plant moves faster than the step resolves (see
/// [`MAX_RATE_STEP`]): its numbers would be the integrator's, not the plant's.
fn check_resolved<S: PlantSet>(
    test: TestId,
    condition: &Condition<S>,
    config: &SimConfig,
) -> Result<(), ConfigError> {
    let rate = condition.plant.fastest_rate();
    if rate * config.dt <= MAX_RATE_STEP {
        return Ok(());
    }
    let name = match condition.family {
        Some((family, value)) => format!(
            "{} {} (with {family} = {})",
            test.as_str(),
            test.parameter().unwrap_or("value"),
            format_number(value)
        ),
        None => format!("{} {}", test.as_str(), test.parameter().unwrap_or("value")),
    };
    Err(ConfigError::OutOfRange {
        name: Field::named(name),
        value: condition.value.unwrap_or(f64::NAN),
        allowed: format!(
            "a plant whose fastest mode the step resolves, |λ|·dt ≤ {MAX_RATE_STEP}: here \
                 |λ| = {} rad/s, at most {} for dt = {} s",
            format_number(rate),
            format_number(MAX_RATE_STEP / config.dt),
            format_number(config.dt)
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{ConditionSpec, Knob};

    /// A condition that sets a test's key to a value of its grid is the test's condition at
    /// that value: the row's key names what the row's change does.
    #[test]
    fn each_tests_key_sets_what_its_grid_value_changes() {
        let config = SimConfig::default();
        let mut checked = 0;
        for &test in TestId::ALL.iter().chain(TestId::RESPONSE) {
            let Some(key) = test.key().filter(|_| test.has_grid()) else {
                continue;
            };
            for &value in test.spec().grid {
                let by_test = test.condition(Some(value)).build().unwrap();
                let mut spec = ConditionSpec::default();
                spec.set(key, value);
                if test.spec().families.is_some() {
                    spec.set(Knob::AppendageMass, TestId::DEFAULT_APPENDAGE_MASSES[0]);
                }
                if key == Knob::ConverterBits {
                    spec.set(Knob::AdcRange, crate::scenario::QUANTIZATION_ADC_RANGE);
                }
                let by_key = spec.condition(&config).unwrap();
                assert_eq!(by_key.plant, by_test.plant, "{test} = {value}");
                assert_eq!(by_key.env, by_test.env, "{test} = {value}");
                checked += 1;
            }
        }
        assert!(checked > 60, "{checked} values checked");
    }
}
