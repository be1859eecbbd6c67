//! The condition model: a value for some of the [`Knob`]s — every off-nominal change of the
//! paper's tests, composable — turned into the plant and environment of a run with the same
//! constructors the tests use (conventions §3), on the paper's plants or a plant set of one's
//! own.

use super::{Condition, Knob, SINE_FREQUENCY};
use crate::actuator::{ActuatorChain, Backlash, DeadZone, RateLimit};
use crate::base::{format_number, Quantizer, MAX_CONVERTER_BITS};
use crate::error::{ConfigError, Field, Quantity};
use crate::plant::{Perturbation, PlantModel, PlantSet, MAX_RATE_STEP};
use crate::sim::{Environment, Jitter, Sampling, Signal, SimConfig};

/// A condition: the value of every knob that is set, the relay, and the noise seed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConditionSpec {
    values: Vec<(Knob, f64)>,
    /// an on/off actuator (test `relay`)
    pub relay: bool,
    /// base seed of the noise streams
    pub seed: u64,
    /// seed of the sample instants' jitter
    pub jitter_seed: u64,
}

impl ConditionSpec {
    /// The value of `knob`, if set.
    pub fn get(&self, knob: Knob) -> Option<f64> {
        self.values
            .iter()
            .find(|(k, _)| *k == knob)
            .map(|(_, v)| *v)
    }

    /// Set `knob` to `value` (replacing an earlier value).
    pub fn set(&mut self, knob: Knob, value: f64) {
        match self.values.iter_mut().find(|(k, _)| *k == knob) {
            Some(entry) => entry.1 = value,
            None => self.values.push((knob, value)),
        }
    }

    /// The condition in words, leaving out the keys `except` (e.g. the swept ones):
    /// `delay = 0.1, relay`; `None` when nothing else is set.
    pub fn describe(&self, except: &[&str]) -> Option<String> {
        let mut parts: Vec<String> = self
            .values
            .iter()
            .filter(|(knob, _)| !except.contains(&knob.key()))
            .map(|(knob, v)| format!("{} = {}", knob.key(), format_number(*v)))
            .collect();
        if self.relay {
            parts.push("relay".into());
        }
        (!parts.is_empty()).then(|| parts.join(", "))
    }

    /// Whether `knob` is set.
    pub fn has(&self, knob: Knob) -> bool {
        self.get(knob).is_some()
    }

    /// Refuse knobs that cannot go together, naming both (checked once the sweep's knobs are
    /// known, since a sweep may set what the condition does not).
    pub fn check_combination(&self) -> Result<(), (Knob, String)> {
        let exclusive = [
            (
                Knob::PoleImag,
                Knob::PoleReal,
                "both set the plant's poles: choose one",
            ),
            (
                Knob::DisturbanceStep,
                Knob::DisturbanceSine,
                "the disturbance is a step or a sine, not both",
            ),
            (
                Knob::ReferenceStep,
                Knob::ReferenceSine,
                "the reference is a step or a sine, not both",
            ),
        ];
        for (a, b, why) in exclusive {
            if self.has(a) && self.has(b) {
                return Err((b, format!("{} and {} {why}", a.key(), b.key())));
            }
        }
        let appendage = self.has(Knob::AppendageStiffness) || self.has(Knob::AppendageMass);
        if appendage {
            for rigid in [Knob::Mass, Knob::PoleImag, Knob::PoleReal] {
                if self.has(rigid) {
                    return Err((
                        rigid,
                        format!(
                            "{} changes the rigid body, which the appendage replaces by its \
                             hub of mass 1: they cannot be combined",
                            rigid.key()
                        ),
                    ));
                }
            }
            for (given, needed) in [
                (Knob::AppendageStiffness, Knob::AppendageMass),
                (Knob::AppendageMass, Knob::AppendageStiffness),
            ] {
                if self.has(given) && !self.has(needed) {
                    return Err((
                        given,
                        format!(
                            "an appendage needs both k and m0: {} is not set",
                            needed.key()
                        ),
                    ));
                }
            }
        }
        for knob in [Knob::SamplePhase, Knob::ComputationDelay, Knob::JitterSigma] {
            if self.has(knob) && !self.has(Knob::SamplePeriod) {
                return Err((
                    knob,
                    format!(
                        "{} is a sampled controller's: set sample_period too",
                        knob.key()
                    ),
                ));
            }
        }
        for each in [Knob::AdcBits, Knob::DacBits] {
            if self.has(Knob::ConverterBits) && self.has(each) {
                return Err((
                    Knob::ConverterBits,
                    format!(
                        "converter_bits sets adc_bits and dac_bits both: give it or {}, \
                         not both",
                        each.key()
                    ),
                ));
            }
        }
        let adc_bits = [Knob::AdcBits, Knob::ConverterBits]
            .into_iter()
            .find(|&knob| self.has(knob));
        if let Some(given) = adc_bits.filter(|_| !self.has(Knob::AdcRange)) {
            return Err((
                given,
                format!(
                    "{} needs adc_range: the range R the converter reads, [-R, R]",
                    given.key()
                ),
            ));
        }
        if self.has(Knob::AdcRange) && adc_bits.is_none() {
            return Err((
                Knob::AdcRange,
                "adc_range needs adc_bits (or converter_bits): the converter's bits".into(),
            ));
        }
        for (frequency, amplitude) in [
            (Knob::DisturbanceFrequency, Knob::DisturbanceSine),
            (Knob::ReferenceFrequency, Knob::ReferenceSine),
        ] {
            if self.has(frequency) && !self.has(amplitude) {
                return Err((
                    frequency,
                    format!(
                        "{} is the frequency of a sine: set {} too",
                        frequency.key(),
                        amplitude.key()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The changes of the plant the condition asks for, each with its key, in the order they
    /// apply: the entries of a linear plant's matrices, in the order they were set; then the
    /// appendage (which replaces the rigid body, so nothing else applies), or the poles and
    /// then the mass (which scales the input column the entries left).
    fn plant_changes(&self) -> Vec<(Knob, Perturbation)> {
        let entries = self.values.iter().filter_map(|&(knob, value)| match knob {
            Knob::PlantEntry {
                matrix,
                row,
                column,
            } => Some((
                knob,
                Perturbation::Entry {
                    matrix,
                    row,
                    column,
                    value,
                },
            )),
            _ => None,
        });
        let mut changes: Vec<(Knob, Perturbation)> = entries.collect();
        if let (Some(stiffness), Some(mass)) = (
            self.get(Knob::AppendageStiffness),
            self.get(Knob::AppendageMass),
        ) {
            changes.push((
                Knob::AppendageStiffness,
                Perturbation::Appendage { stiffness, mass },
            ));
            return changes;
        }
        let poles = match (self.get(Knob::PoleImag), self.get(Knob::PoleReal)) {
            (Some(w), _) => Some((Knob::PoleImag, Perturbation::ImaginaryPoles(w))),
            (None, Some(a)) => Some((Knob::PoleReal, Perturbation::RealPoles(a))),
            (None, None) => None,
        };
        let mass = self
            .get(Knob::Mass)
            .map(|m| (Knob::Mass, Perturbation::Mass(m)));
        changes.extend(poles.into_iter().chain(mass));
        changes
    }

    /// The plant of the condition on the paper's plants: the rigid body with its mass and
    /// poles, or the hub with the appendage. The error names the knob at fault.
    pub fn plant(&self) -> Result<PlantModel, (Knob, ConfigError)> {
        self.plant_on(&PlantModel::default())
    }

    /// The plant of the condition on the plant set `S`, from its plant `base`: each change of
    /// the plant the condition asks for applied in turn by the set's own
    /// [`PlantSet::perturbed`]. A change the set does not have is refused; the error names the
    /// knob at fault.
    pub fn plant_on<S: PlantSet>(&self, base: &S) -> Result<S, (Knob, ConfigError)> {
        let mut plant = base.clone();
        for (knob, change) in self.plant_changes() {
            plant = plant
                .perturbed(&change)
                .map_err(|e| (knob, e))?
                .ok_or_else(|| {
                    // an entry's value is named too: the key alone does not say what was asked
                    let (text, reason) = match change {
                        Perturbation::Entry { value, .. } => (
                            format!("{} = {}", knob.key(), format_number(value)),
                            "only a linear plant of one's own (a [plant]) has matrix entries \
                             to set"
                                .to_string(),
                        ),
                        _ => (
                            knob.key().to_string(),
                            format!(
                                "the plant cannot take {}: a change of the paper's plant \
                                 (conventions §1.10)",
                                change.describe()
                            ),
                        ),
                    };
                    (
                        knob,
                        ConfigError::Malformed {
                            what: Field::named("condition"),
                            text,
                            reason,
                        },
                    )
                })?;
        }
        Ok(plant)
    }

    /// The sensor, actuator and signals of the condition, checked against `config`.
    pub fn environment(&self, config: &SimConfig) -> Result<Environment, (Knob, ConfigError)> {
        let mut env = Environment {
            seed: self.seed,
            ..Environment::NOMINAL
        };
        env.delay = self.get(Knob::Delay).unwrap_or(0.0);
        env.noise_sigma = self.get(Knob::NoiseSigma).unwrap_or(0.0);
        let block = |knob: Knob| self.get(knob).map(|v| (knob, v));
        env.actuator = ActuatorChain {
            rate_limit: block(Knob::RateLimit)
                .map(|(k, v)| RateLimit::new(v).map_err(|e| (k, e)))
                .transpose()?,
            backlash: block(Knob::Backlash)
                .map(|(k, v)| Backlash::new(v).map_err(|e| (k, e)))
                .transpose()?,
            dead_zone: block(Knob::DeadZone)
                .map(|(k, v)| DeadZone::new(v).map_err(|e| (k, e)))
                .transpose()?,
            relay: self.relay,
        };
        let signal =
            |step: Knob, sine: Knob, frequency: Knob| -> Result<Signal, (Knob, ConfigError)> {
                if let Some(d) = self.get(step) {
                    return Signal::step(d).map_err(|e| (step, e));
                }
                match self.get(sine) {
                    Some(a) => {
                        let f = self.get(frequency).unwrap_or(SINE_FREQUENCY);
                        Signal::sine(a, f).map_err(|e| (frequency, e))
                    }
                    None => Ok(Signal::Zero),
                }
            };
        env.disturbance = signal(
            Knob::DisturbanceStep,
            Knob::DisturbanceSine,
            Knob::DisturbanceFrequency,
        )?;
        env.reference = signal(
            Knob::ReferenceStep,
            Knob::ReferenceSine,
            Knob::ReferenceFrequency,
        )?;
        self.implementation(&mut env)?;
        let blame = |e: &ConfigError| match e {
            ConfigError::OutOfRange {
                name: Field::Quantity(Quantity::Delay),
                ..
            } => Knob::Delay,
            ConfigError::OutOfRange {
                name: Field::Quantity(Quantity::NoiseSigma),
                ..
            } => Knob::NoiseSigma,
            ConfigError::OutOfRange {
                name: Field::Named(key),
                ..
            } if Knob::from_key(key).is_some() => Knob::from_key(key).unwrap_or(Knob::Delay),
            _ if self.has(Knob::ReferenceFrequency) || self.has(Knob::ReferenceSine) => {
                Knob::ReferenceFrequency
            }
            _ => Knob::DisturbanceFrequency,
        };
        env.validate(config).map_err(|e| (blame(&e), e))?;
        Ok(env)
    }

    /// The controller's implementation the condition asks for, into `env`: its sampling
    /// (period, phase, computation delay, jitter) and its converters, `converter_bits`
    /// standing for `adc_bits` and `dac_bits` both (conventions §3.11).
    pub(super) fn implementation(&self, env: &mut Environment) -> Result<(), (Knob, ConfigError)> {
        let bits = |knob: Knob| -> Result<Option<u32>, (Knob, ConfigError)> {
            let Some(value) = self.get(knob) else {
                return Ok(None);
            };
            let whole =
                value.fract() == 0.0 && (1.0..=f64::from(MAX_CONVERTER_BITS)).contains(&value);
            if !whole {
                return Err((
                    knob,
                    ConfigError::OutOfRange {
                        name: Field::named(knob.key()),
                        value,
                        allowed: format!("a whole number of bits, 1 to {MAX_CONVERTER_BITS}"),
                    },
                ));
            }
            Ok(Some(value as u32))
        };
        let converter = |bits: u32, range: f64, knob: Knob| {
            Quantizer::new(bits, range).ok_or_else(|| {
                (
                    knob,
                    ConfigError::OutOfRange {
                        name: Field::named(knob.key()),
                        value: range,
                        allowed:
                            "(0, 1e300], with a quantum 2R/2^bits above zero: the converter's \
                                  range R, of [-R, R]"
                                .into(),
                    },
                )
            })
        };
        let both = bits(Knob::ConverterBits)?;
        if let Some(adc_bits) = both.map_or_else(|| bits(Knob::AdcBits), |b| Ok(Some(b)))? {
            let range = self.get(Knob::AdcRange).unwrap_or(f64::NAN);
            env.adc = Some(converter(adc_bits, range, Knob::AdcRange)?);
        }
        let (dac_bits, dac_knob) = match both {
            Some(b) => (Some(b), Knob::ConverterBits),
            None => (bits(Knob::DacBits)?, Knob::DacBits),
        };
        if let Some(dac_bits) = dac_bits {
            env.dac = Some(converter(dac_bits, 1.0, dac_knob)?);
        }
        if let Some(period) = self.get(Knob::SamplePeriod) {
            env.sampling = Some(Sampling {
                period,
                phase: self.get(Knob::SamplePhase).unwrap_or(0.0),
                computation_delay: self.get(Knob::ComputationDelay).unwrap_or(0.0),
                jitter: self
                    .get(Knob::JitterSigma)
                    .filter(|&sigma| sigma != 0.0)
                    .map(|sigma| Jitter {
                        sigma,
                        seed: self.jitter_seed,
                    }),
            });
        }
        Ok(())
    }

    /// The condition on the paper's plants: its plant and environment, with the plant's
    /// fastest mode resolved by the step (see [`MAX_RATE_STEP`]).
    pub fn condition(&self, config: &SimConfig) -> Result<Condition, (Knob, ConfigError)> {
        self.condition_on(&PlantModel::default(), config)
    }

    /// The condition on the plant set `S`, from its plant `base` (see
    /// [`ConditionSpec::plant_on`]): its plant and environment, with the plant's fastest mode
    /// resolved by the step.
    pub fn condition_on<S: PlantSet>(
        &self,
        base: &S,
        config: &SimConfig,
    ) -> Result<Condition<S>, (Knob, ConfigError)> {
        let plant = self.plant_on(base)?;
        let rate = plant.fastest_rate();
        if rate * config.dt > MAX_RATE_STEP {
            // the last entry set is blamed first: it is the one a sweep or a search moves
            let entry = self
                .values
                .iter()
                .rev()
                .map(|(k, _)| *k)
                .find(|k| k.is_plant_entry());
            let knob = entry
                .into_iter()
                .chain([Knob::AppendageStiffness, Knob::PoleImag, Knob::PoleReal])
                .find(|k| self.has(*k))
                .unwrap_or(Knob::Mass);
            return Err((
                knob,
                ConfigError::OutOfRange {
                    name: Field::named(knob.key()),
                    value: self.get(knob).unwrap_or(f64::NAN),
                    allowed: format!(
                        "a plant whose fastest mode the step resolves, |λ|·dt ≤ {MAX_RATE_STEP}: \
                         here |λ| = {} rad/s, at most {} for dt = {} s",
                        format_number(rate),
                        format_number(MAX_RATE_STEP / config.dt),
                        format_number(config.dt)
                    ),
                },
            ));
        }
        let env = self.environment(config)?;
        let family = self.get(Knob::AppendageMass).map(|m0| ("m0", m0));
        Ok(Condition {
            value: None,
            family,
            plant,
            env,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(values: &[(Knob, f64)]) -> ConditionSpec {
        let mut spec = ConditionSpec::default();
        for &(knob, value) in values {
            spec.set(knob, value);
        }
        spec
    }

    #[test]
    fn the_implementation_keys_build_the_sampling_and_the_converters() {
        let config = SimConfig::new(1e-3, 50.0).unwrap();
        let mut given = spec(&[
            (Knob::SamplePeriod, 0.05),
            (Knob::SamplePhase, 0.01),
            (Knob::ComputationDelay, 0.02),
            (Knob::JitterSigma, 0.001),
            (Knob::AdcBits, 12.0),
            (Knob::AdcRange, 8.0),
            (Knob::DacBits, 10.0),
        ]);
        given.jitter_seed = 4;
        let env = given.environment(&config).unwrap();
        let sampling = env.sampling.unwrap();
        assert_eq!(
            (sampling.period, sampling.phase, sampling.computation_delay),
            (0.05, 0.01, 0.02)
        );
        let jitter = sampling.jitter.unwrap();
        assert_eq!((jitter.sigma, jitter.seed), (0.001, 4));
        assert_eq!(env.adc.unwrap().quantum(), 16.0 / 4096.0);
        assert_eq!(env.dac.unwrap().quantum(), 2.0 / 1024.0);
        assert!(!env.is_ideal() && !env.allows_early_stop() && env.keeps_loops_odd());
        assert!((env.rest_before_stop() - 0.07).abs() < 1e-15);
    }

    #[test]
    fn bad_implementation_keys_are_refused_at_their_key() {
        let config = SimConfig::new(1e-3, 50.0).unwrap();
        let refused = |values: &[(Knob, f64)]| {
            let given = spec(values);
            given
                .check_combination()
                .map(|()| given.environment(&config).map(|_| ()).unwrap_err().0)
                .unwrap_or_else(|(knob, _)| knob)
        };
        use Knob::*;
        assert_eq!(refused(&[(SamplePeriod, 1e-4)]), SamplePeriod);
        assert_eq!(refused(&[(SamplePeriod, 60.0)]), SamplePeriod);
        assert_eq!(
            refused(&[(SamplePeriod, 0.1), (SamplePhase, 0.1)]),
            SamplePhase
        );
        assert_eq!(
            refused(&[(SamplePeriod, 0.1), (ComputationDelay, 0.11)]),
            ComputationDelay
        );
        assert_eq!(refused(&[(ComputationDelay, 0.01)]), ComputationDelay);
        assert_eq!(refused(&[(JitterSigma, 0.01)]), JitterSigma);
        assert_eq!(refused(&[(AdcBits, 8.0)]), AdcBits);
        assert_eq!(refused(&[(AdcRange, 8.0)]), AdcRange);
        assert_eq!(refused(&[(AdcBits, 8.5), (AdcRange, 1.0)]), AdcBits);
        assert_eq!(refused(&[(DacBits, 0.0)]), DacBits);
        assert_eq!(refused(&[(DacBits, 53.0)]), DacBits);
        assert_eq!(refused(&[(ConverterBits, 8.0)]), ConverterBits);
        assert_eq!(
            refused(&[(ConverterBits, 8.0), (AdcRange, 1.0), (DacBits, 8.0)]),
            ConverterBits
        );
        assert_eq!(
            refused(&[(ConverterBits, 8.0), (AdcRange, 1.0), (AdcBits, 8.0)]),
            ConverterBits
        );
        assert_eq!(
            refused(&[(ConverterBits, 0.5), (AdcRange, 1.0)]),
            ConverterBits
        );
    }

    #[test]
    fn converter_bits_set_both_converters() {
        let config = SimConfig::new(1e-3, 50.0).unwrap();
        let both = spec(&[(Knob::ConverterBits, 10.0), (Knob::AdcRange, 10.0)]);
        both.check_combination().unwrap();
        let separate = spec(&[
            (Knob::AdcBits, 10.0),
            (Knob::AdcRange, 10.0),
            (Knob::DacBits, 10.0),
        ]);
        let env = both.environment(&config).unwrap();
        assert_eq!(env, separate.environment(&config).unwrap());
        assert_eq!(env.adc.unwrap().quantum(), 20.0 / 1024.0);
        assert_eq!(env.dac.unwrap().quantum(), 2.0 / 1024.0);
    }
}
