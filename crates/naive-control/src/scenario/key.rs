//! The keys of a condition: what a study file's `[condition]` sets, a `[sweep]` varies, an
//! `[uncertain]` table or `--uncertain` draws and `--at` fixes, by one name each.

use crate::error::{ConfigError, Field};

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
    /// use naive_control::error::Setting;
    /// use naive_control::scenario::Knob;
    /// let (knob, rest) = Knob::split_item(Setting::At.into(), "mass=1.5", "KEY=VALUE")?;
    /// assert_eq!((knob, rest), (Knob::Mass, "1.5"));
    /// assert!(Knob::split_item(Setting::At.into(), "mas=1", "KEY=VALUE").is_err());
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn split_item<'t>(
        what: Field,
        text: &'t str,
        example: &str,
    ) -> Result<(Knob, &'t str), ConfigError> {
        let malformed = |reason: String| ConfigError::Malformed {
            what: what.clone(),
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
