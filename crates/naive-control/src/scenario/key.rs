//! The keys of a condition: what a study file's `[condition]` sets, a `[sweep]` varies, an
//! `[uncertain]` table or `--uncertain` draws and `--at` fixes, by one name each.

use crate::error::{ConfigError, Field, Matrix};
use crate::interned;
use crate::params::Interval;
use crate::plant::MAX_PLANT_STATES;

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
    /// the controller's sample period `Ts`, s (conventions §3.11)
    SamplePeriod,
    /// the first sample's instant `φ`, s
    SamplePhase,
    /// the computation delay `δ`: a sample's command applies `δ` after it, s
    ComputationDelay,
    /// the measurement converter's bits
    AdcBits,
    /// the measurement converter's range `R` (it reads `[−R, R]`)
    AdcRange,
    /// the command converter's bits (over `[−1, 1]`)
    DacBits,
    /// both converters' bits, `adc_bits = dac_bits` (test `quantization`)
    ConverterBits,
    /// the standard deviation of the sample instants' jitter, s
    JitterSigma,
    /// entry `[row][column]` of a linear plant's matrix (key `plant.a[2][2]`, indices from 0;
    /// `B`'s column is written too: `plant.b[2][0]`), conventions §1.10
    PlantEntry {
        /// the matrix
        matrix: Matrix,
        /// the entry's row, below [`MAX_PLANT_STATES`]
        row: u8,
        /// the entry's column, below [`MAX_PLANT_STATES`]
        column: u8,
    },
}

/// How the plant entry keys are written, for the list of keys a message gives.
const PLANT_ENTRY_KEYS: &str = "plant.a[i][j], plant.b[i][0], plant.c[k][j] (indices from 0)";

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
        (Knob::SamplePeriod, "sample_period"),
        (Knob::SamplePhase, "sample_phase"),
        (Knob::ComputationDelay, "computation_delay"),
        (Knob::AdcBits, "adc_bits"),
        (Knob::AdcRange, "adc_range"),
        (Knob::DacBits, "dac_bits"),
        (Knob::ConverterBits, "converter_bits"),
        (Knob::JitterSigma, "jitter.sigma"),
    ];

    /// The knob of key `key` (`appendage.k`, `delay`, `plant.a[2][2]`, …). A plant entry's
    /// indices are written in decimal without leading zeros, each below
    /// [`MAX_PLANT_STATES`]; whether the plant has that entry is its own check
    /// ([`crate::plant::LinearPlantMatrices::with_entry`]).
    ///
    /// ```
    /// use naive_control::error::Matrix;
    /// use naive_control::scenario::Knob;
    /// let lag = Knob::from_key("plant.a[2][2]");
    /// assert_eq!(lag, Some(Knob::PlantEntry { matrix: Matrix::A, row: 2, column: 2 }));
    /// assert_eq!(lag.unwrap().key(), "plant.a[2][2]");
    /// assert_eq!(Knob::from_key("plant.b[2]"), None); // B's column is written: plant.b[2][0]
    /// assert_eq!(Knob::from_key("plant.a[16][0]"), None);
    /// ```
    pub fn from_key(key: &str) -> Option<Knob> {
        Knob::ALL
            .iter()
            .find(|(_, k)| *k == key)
            .map(|(knob, _)| *knob)
            .or_else(|| Knob::plant_entry(key))
    }

    /// The plant entry of key `plant.M[ROW][COLUMN]`, if `key` is one.
    fn plant_entry(key: &str) -> Option<Knob> {
        let rest = key.strip_prefix("plant.")?;
        let matrix = match rest.get(..1)? {
            "a" => Matrix::A,
            "b" => Matrix::B,
            "c" => Matrix::C,
            _ => return None,
        };
        let (row, rest) = index(&rest[1..])?;
        let (column, rest) = index(rest)?;
        rest.is_empty().then_some(Knob::PlantEntry {
            matrix,
            row,
            column,
        })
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
            .chain([PLANT_ENTRY_KEYS])
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The key in the file. A plant entry's key is made once and kept (see
    /// [`interned::name`]): there are at most three matrices of 16 × 16 entries, so what is
    /// kept is bounded, and every key can be handed out as `'static` text as the others are.
    pub fn key(self) -> &'static str {
        match self {
            Knob::PlantEntry {
                matrix,
                row,
                column,
            } => interned::name(&format!("plant.{}[{row}][{column}]", matrix.key())),
            _ => Knob::ALL
                .iter()
                .find(|(knob, _)| *knob == self)
                .map_or("", |(_, key)| key),
        }
    }

    /// The values the key may take, as the constructors of the condition check them (a
    /// plant entry: any finite number, the plant then checked as a whole; a delay below the
    /// step, the sampling of a fast mode or a frequency beyond Nyquist are the run's checks).
    ///
    /// ```
    /// use naive_control::scenario::Knob;
    /// assert!(!Knob::Mass.allowed().contains(0.0));
    /// assert!(Knob::Delay.allowed().contains(0.0));
    /// assert!(Knob::from_key("plant.a[0][1]").unwrap().allowed().contains(-1e6));
    /// ```
    pub fn allowed(self) -> Interval {
        match self {
            Knob::Mass
            | Knob::AppendageStiffness
            | Knob::AppendageMass
            | Knob::RateLimit
            | Knob::DisturbanceFrequency
            | Knob::ReferenceFrequency
            | Knob::SamplePeriod
            | Knob::AdcRange => Interval::POSITIVE,
            Knob::AdcBits | Knob::DacBits | Knob::ConverterBits => {
                Interval::closed(1.0, crate::base::MAX_CONVERTER_BITS as f64)
            }
            Knob::PoleImag
            | Knob::Delay
            | Knob::NoiseSigma
            | Knob::Backlash
            | Knob::DeadZone
            | Knob::SamplePhase
            | Knob::ComputationDelay
            | Knob::JitterSigma => Interval::NON_NEGATIVE,
            Knob::PoleReal
            | Knob::DisturbanceStep
            | Knob::DisturbanceSine
            | Knob::ReferenceStep
            | Knob::ReferenceSine
            | Knob::PlantEntry { .. } => Interval::REAL,
        }
    }

    /// The value a condition that does not set the key has, where that is a number (mass 1,
    /// no delay, no noise, no disturbance, …); `None` where it is not one: an infinite rate
    /// limit or stiffness, an appendage's mass (no appendage), a sine's frequency (no sine),
    /// a plant entry (the plant's own), a sample period (continuous) or a converter's bits
    /// and range (none).
    pub fn unset_value(self) -> Option<f64> {
        match self {
            Knob::Mass => Some(1.0),
            Knob::PoleImag
            | Knob::PoleReal
            | Knob::Delay
            | Knob::NoiseSigma
            | Knob::Backlash
            | Knob::DeadZone
            | Knob::DisturbanceStep
            | Knob::DisturbanceSine
            | Knob::ReferenceStep
            | Knob::ReferenceSine
            | Knob::SamplePhase
            | Knob::ComputationDelay
            | Knob::JitterSigma => Some(0.0),
            Knob::SamplePeriod
            | Knob::AdcBits
            | Knob::AdcRange
            | Knob::DacBits
            | Knob::ConverterBits => None,
            Knob::AppendageStiffness
            | Knob::AppendageMass
            | Knob::RateLimit
            | Knob::DisturbanceFrequency
            | Knob::ReferenceFrequency
            | Knob::PlantEntry { .. } => None,
        }
    }

    /// Whether the key takes whole numbers only (a converter's bits).
    pub fn is_whole(self) -> bool {
        matches!(self, Knob::AdcBits | Knob::DacBits | Knob::ConverterBits)
    }

    /// Whether the knob sets an entry of a linear plant's matrices.
    pub fn is_plant_entry(self) -> bool {
        matches!(self, Knob::PlantEntry { .. })
    }
}

/// `[INDEX]` at the start of `text`, and the rest: an index below [`MAX_PLANT_STATES`] in
/// decimal, without sign, spaces or leading zeros, so that a key has one spelling.
fn index(text: &str) -> Option<(u8, &str)> {
    let (digits, rest) = text.strip_prefix('[')?.split_once(']')?;
    let canonical = !digits.is_empty()
        && digits.bytes().all(|b| b.is_ascii_digit())
        && (digits == "0" || !digits.starts_with('0'));
    let value: usize = digits.parse().ok().filter(|_| canonical)?;
    (value < MAX_PLANT_STATES).then_some((u8::try_from(value).ok()?, rest))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plant_entry_keys_read_and_write_back() {
        for (key, matrix, row, column) in [
            ("plant.a[2][2]", Matrix::A, 2, 2),
            ("plant.a[0][15]", Matrix::A, 0, 15),
            ("plant.b[3][0]", Matrix::B, 3, 0),
            ("plant.c[1][10]", Matrix::C, 1, 10),
        ] {
            let knob = Knob::from_key(key).unwrap_or_else(|| panic!("{key}"));
            assert_eq!(
                knob,
                Knob::PlantEntry {
                    matrix,
                    row,
                    column
                }
            );
            assert_eq!(knob.key(), key);
            assert!(knob.is_plant_entry());
        }
        // every fixed key reads back as itself, and none is a plant entry
        for (knob, key) in Knob::ALL {
            assert_eq!(Knob::from_key(key), Some(*knob));
            assert_eq!(knob.key(), *key);
            assert!(!knob.is_plant_entry());
        }
    }

    #[test]
    fn malformed_plant_entry_keys_are_not_keys() {
        for key in [
            "plant.a[2]",
            "plant.b[2]",
            "plant.a[2][2][0]",
            "plant.d[0][0]",
            "plant.A[0][0]",
            "plant.a[16][0]",
            "plant.c[0][16]",
            "plant.a[-1][0]",
            "plant.a[+1][0]",
            "plant.a[01][0]",
            "plant.a[ 1][0]",
            "plant.a[][0]",
            "plant.a[1][0",
            "plant.a(1)(0)",
            "plant.a[1][0] ",
            "plant.a[99999999999999999999][0]",
            "a[0][0]",
            "plant.",
            "plant",
        ] {
            assert_eq!(Knob::from_key(key), None, "{key}");
        }
    }

    #[test]
    fn an_unknown_key_names_the_plant_entry_keys() {
        let error = Knob::split_item(Field::named("--set"), "plant.a[2]=1", "KEY=VALUE")
            .unwrap_err()
            .to_string();
        assert!(error.contains("plant.a[i][j], plant.b[i][0]"), "{error}");
        let (knob, rest) =
            Knob::split_item(Field::named("--at"), "plant.c[0][1]=0.5", "KEY=VALUE").unwrap();
        assert_eq!((knob.key(), rest), ("plant.c[0][1]", "0.5"));
    }
}
