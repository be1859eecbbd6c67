//! The `[condition]` of a study file and the keys a `[sweep]` may vary: every off-nominal
//! change of the paper's tests, composable, turned into the plant and environment of a run
//! with the same constructors the tests use (conventions §3).

use crate::actuator::{ActuatorChain, Backlash, DeadZone, RateLimit};
use crate::error::ConfigError;
use crate::experiment::suite::SINE_FREQUENCY;
use crate::experiment::Condition;
use crate::plant::{DoubleIntegrator, FlexibleAppendage, PlantModel, PlantSet, MAX_RATE_STEP};
use crate::sim::{Environment, Signal, SimConfig};

/// A numeric key of a condition: what a `[condition]` sets and a `[sweep]` may vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Knob {
    /// true mass `m` (test `mass`)
    Mass,
    /// `ωn` of the plant `1/(s² + ωn²)` (test `pole-imag`)
    PoleImag,
    /// `a` of the plant `1/(s + a)²` (test `pole-real`)
    PoleReal,
    /// the appendage's stiffness `k` (test `appendage`)
    AppendageStiffness,
    /// the appendage's mass `m0`
    AppendageMass,
    /// measurement delay `τ`, s (test `delay`)
    Delay,
    /// noise standard deviation `σ` (test `noise`)
    NoiseSigma,
    /// slew limit `R`, 1/s (test `rate-limit`)
    RateLimit,
    /// backlash width `b` (test `backlash`)
    Backlash,
    /// dead-zone half-width `d` (test `dead-zone`)
    DeadZone,
    /// constant input disturbance `d` (test `disturbance-step`)
    DisturbanceStep,
    /// amplitude of the sinusoidal disturbance (test `disturbance-sine`)
    DisturbanceSine,
    /// frequency of the sinusoidal disturbance, Hz
    DisturbanceFrequency,
    /// amplitude of the reference step (test `command-step`)
    ReferenceStep,
    /// amplitude of the sinusoidal reference (test `command-sine`)
    ReferenceSine,
    /// frequency of the sinusoidal reference, Hz
    ReferenceFrequency,
}

impl Knob {
    /// Every knob with its key in the file (`appendage.k` is key `k` of table `appendage`).
    pub const ALL: &'static [(Knob, &'static str)] = &[
        (Knob::Mass, "mass"),
        (Knob::PoleImag, "pole_imag"),
        (Knob::PoleReal, "pole_real"),
        (Knob::AppendageStiffness, "appendage.k"),
        (Knob::AppendageMass, "appendage.m0"),
        (Knob::Delay, "delay"),
        (Knob::NoiseSigma, "noise.sigma"),
        (Knob::RateLimit, "rate_limit"),
        (Knob::Backlash, "backlash"),
        (Knob::DeadZone, "dead_zone"),
        (Knob::DisturbanceStep, "disturbance.step"),
        (Knob::DisturbanceSine, "disturbance.sine"),
        (Knob::DisturbanceFrequency, "disturbance.frequency"),
        (Knob::ReferenceStep, "reference.step"),
        (Knob::ReferenceSine, "reference.sine"),
        (Knob::ReferenceFrequency, "reference.frequency"),
    ];

    /// The knob of key `key` (`appendage.k`, `delay`, …).
    pub fn from_key(key: &str) -> Option<Knob> {
        Knob::ALL
            .iter()
            .find(|(_, k)| *k == key)
            .map(|(knob, _)| *knob)
    }

    /// `KEY=REST` given as `what` (a flag or keyword; `example` shows the form): the key's
    /// knob and the rest, or the error naming `what`.
    ///
    /// ```
    /// use naive_control::study_file::Knob;
    /// let (knob, rest) = Knob::split_item("--at", "mass=1.5", "KEY=VALUE")?;
    /// assert_eq!((knob, rest), (Knob::Mass, "1.5"));
    /// assert!(Knob::split_item("--at", "mas=1", "KEY=VALUE").is_err());
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn split_item<'t>(
        what: &'static str,
        text: &'t str,
        example: &str,
    ) -> Result<(Knob, &'t str), ConfigError> {
        let malformed = |reason: String| ConfigError::Malformed {
            what,
            text: text.to_string(),
            reason,
        };
        let (key, rest) = text
            .split_once('=')
            .ok_or_else(|| malformed(format!("not {example}")))?;
        let knob = Knob::from_key(key.trim()).ok_or_else(|| {
            malformed(format!(
                "no condition key '{}' (keys: {})",
                key.trim(),
                Knob::known_keys()
            ))
        })?;
        Ok((knob, rest))
    }

    /// Every key, comma separated: what an unknown key's message lists.
    pub fn known_keys() -> String {
        Knob::ALL
            .iter()
            .map(|(_, key)| *key)
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The key in the file.
    pub fn key(self) -> &'static str {
        Knob::ALL
            .iter()
            .find(|(knob, _)| *knob == self)
            .map_or("", |(_, key)| key)
    }
}

/// A condition: the value of every knob that is set, the relay, and the noise seed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConditionSpec {
    values: Vec<(Knob, f64)>,
    /// an on/off actuator (test `relay`)
    pub relay: bool,
    /// base seed of the noise streams
    pub seed: u64,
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
            .map(|(knob, v)| format!("{} = {}", knob.key(), crate::params::format_number(*v)))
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

    /// The plant of the condition: the rigid body with its mass and poles, or the hub with
    /// the appendage. The error names the knob at fault.
    pub fn plant(&self) -> Result<PlantModel, (Knob, ConfigError)> {
        if let (Some(k), Some(m0)) = (
            self.get(Knob::AppendageStiffness),
            self.get(Knob::AppendageMass),
        ) {
            return FlexibleAppendage::new(m0, k)
                .map(PlantModel::Appendage)
                .map_err(|e| (Knob::AppendageStiffness, e));
        }
        let body = match (self.get(Knob::PoleImag), self.get(Knob::PoleReal)) {
            (Some(w), _) => {
                DoubleIntegrator::imaginary_poles(w).map_err(|e| (Knob::PoleImag, e))?
            }
            (None, Some(a)) => DoubleIntegrator::real_poles(a).map_err(|e| (Knob::PoleReal, e))?,
            (None, None) => DoubleIntegrator::nominal(),
        };
        let body = match self.get(Knob::Mass) {
            Some(m) => body.and_mass(m).map_err(|e| (Knob::Mass, e))?,
            None => body,
        };
        Ok(PlantModel::Rigid(body))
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
        let blame = |e: &ConfigError| {
            let name = match e {
                ConfigError::OutOfRange { name, .. } => name.as_str(),
                _ => "",
            };
            if name.contains("delay") {
                Knob::Delay
            } else if name.contains("noise") || name.contains("sigma") {
                Knob::NoiseSigma
            } else if self.has(Knob::ReferenceFrequency) || self.has(Knob::ReferenceSine) {
                Knob::ReferenceFrequency
            } else {
                Knob::DisturbanceFrequency
            }
        };
        env.validate(config).map_err(|e| (blame(&e), e))?;
        Ok(env)
    }

    /// The condition: its plant and environment, with the plant's fastest mode resolved by
    /// the step (see [`MAX_RATE_STEP`]).
    pub fn condition(&self, config: &SimConfig) -> Result<Condition, (Knob, ConfigError)> {
        let plant = self.plant()?;
        let rate = plant.fastest_rate();
        if rate * config.dt > MAX_RATE_STEP {
            let knob = [Knob::AppendageStiffness, Knob::PoleImag, Knob::PoleReal]
                .into_iter()
                .find(|k| self.has(*k))
                .unwrap_or(Knob::Mass);
            return Err((
                knob,
                ConfigError::OutOfRange {
                    name: knob.key().to_string(),
                    value: self.get(knob).unwrap_or(f64::NAN),
                    allowed: format!(
                        "a plant whose fastest mode the step resolves, |λ|·dt ≤ {MAX_RATE_STEP}: \
                         here |λ| = {} rad/s, at most {} for dt = {} s",
                        crate::params::format_number(rate),
                        crate::params::format_number(MAX_RATE_STEP / config.dt),
                        crate::params::format_number(config.dt)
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
