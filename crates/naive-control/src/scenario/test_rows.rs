//! The tests (conventions §3), one row each: the off-nominal stabilization tests of the
//! paper's section "Off-Nominal Stabilization" (rows `mass` through `dead-zone`), the two of
//! the controller as deployed that the paper does not have (`sample-period` and
//! `quantization`, §3.12), and the disturbance-rejection and command-following tests (rows
//! `disturbance-step` through `command-sine`, Fig. 9).
//!
//! Every test is one row of [`TESTS`] (a [`TestSpec`]): its id, swept parameter and the
//! condition key it sets, default grid, figure, the margins the robustness search finds of it,
//! its column of Table 2, and what a grid value changes — the plant (a [`Perturbation`],
//! which the study's plant set applies) or the sensor, actuator and signals (an
//! [`Environment`] edit, which every plant takes). A new test is a new row and its physics.

use super::margin::{
    Coordinate::{Bits, Inverse, Linear, Log},
    Direction::{Down, Up},
    MarginRule, Reach,
};
use super::{ConditionSpec, Knob};
use crate::actuator::{ActuatorChain, Backlash, DeadZone, RateLimit};
use crate::error::{ConfigError, Field};
use crate::plant::Perturbation;
use crate::sim::{Environment, Sampling, Signal};
use std::fmt;
use std::str::FromStr;

/// A column of Table 2 ("Performance summary for stabilization"), in the paper's order: the
/// tests whose ratings it averages are those whose row names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Table2Column {
    /// "Mass Variation"
    MassVariation,
    /// "Pole Perturbation"
    PolePerturbation,
    /// "Measurement Delay"
    MeasurementDelay,
    /// "Unmodeled Dynamics"
    UnmodeledDynamics,
    /// "Input Nonlinear"
    InputNonlinear,
}

impl Table2Column {
    /// Every column, in the paper's order.
    pub const ALL: [Table2Column; 5] = [
        Table2Column::MassVariation,
        Table2Column::PolePerturbation,
        Table2Column::MeasurementDelay,
        Table2Column::UnmodeledDynamics,
        Table2Column::InputNonlinear,
    ];

    /// The stabilization tests rated in this column, in the paper's order.
    pub fn tests(self) -> impl Iterator<Item = TestId> {
        TestId::ALL
            .iter()
            .copied()
            .filter(move |t| t.table2_column() == Some(self))
    }
}

/// The frequency of the sinusoidal disturbance and reference (conventions §3.8, §3.9), Hz.
pub const SINE_FREQUENCY: f64 = 0.1;

/// Settings of the exogenous signals of the disturbance and command tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignalOptions {
    /// frequency of the sinusoids, Hz (default: [`SINE_FREQUENCY`])
    pub frequency: f64,
    /// amplitude of the command tests' reference (default: `1`)
    pub amplitude: f64,
}

impl Default for SignalOptions {
    fn default() -> Self {
        SignalOptions {
            frequency: SINE_FREQUENCY,
            amplitude: 1.0,
        }
    }
}

/// How a test's grid is spaced, and so the axis its values are drawn on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GridScale {
    /// evenly spaced values, on a linear axis
    Linear,
    /// values that span decades, on a logarithmic axis
    Logarithmic,
}

/// A setting of a test's conditions besides its grid value, which a request refuses for the
/// tests that would ignore it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TestSetting {
    /// the frequency of a sinusoidal disturbance or reference
    Frequency,
    /// the amplitude of the reference a command test follows
    Amplitude,
    /// the base seed of random streams
    Seed,
}

/// What a grid value of a test changes.
#[derive(Debug, Clone, Copy)]
pub enum Change {
    /// the plant, by the perturbation made from the value and the appendage mass `m0`
    Plant(fn(f64, f64) -> Perturbation),
    /// the sensor, the actuator or the signals, from the value (`None` for the tests without a
    /// grid) and the signals' settings
    Environment(fn(&mut Environment, Option<f64>, &SignalOptions) -> Result<(), ConfigError>),
}

/// A test's row: everything a study, a table or a plot needs to know of it.
#[derive(Debug, Clone, Copy)]
pub struct TestSpec {
    /// the test
    pub id: TestId,
    /// the id used by the CLI and JSON
    pub name: &'static str,
    /// the swept parameter's name (`None` for the tests without a grid)
    pub parameter: Option<&'static str>,
    /// what the swept parameter is, with its unit, for axes and tables
    pub label: &'static str,
    /// the paper's figure of the test
    pub figure: Option<&'static str>,
    /// the default grid (empty for the tests without one)
    pub grid: &'static [f64],
    /// how the grid is spaced
    pub scale: GridScale,
    /// whether the test follows a reference from rest at the origin (one run per law) rather
    /// than stabilising the 20 initial conditions
    pub follows_a_command: bool,
    /// the second, fixed parameter whose values group the conditions into families (the
    /// appendage's mass `m0`)
    pub families: Option<&'static str>,
    /// the settings besides the grid value its conditions take
    pub settings: &'static [TestSetting],
    /// the condition key a grid value sets (for the command tests, the reference's
    /// amplitude; `None` for the relay, which is a switch, not a value)
    pub key: Option<Knob>,
    /// the margins of the test: how far its parameter may move from the nominal before some
    /// initial condition stops settling, one rule per side searched (conventions §8.1)
    pub margins: &'static [MarginRule],
    /// the column of Table 2 the test is rated in (`None`: not a column of Table 2)
    pub table2: Option<Table2Column>,
    /// what a grid value changes
    pub change: Change,
}

/// The range `R` of the quantization test's measurement converter, which reads `[−R, R]`:
/// twice the radius of the initial conditions (conventions §1.3), so that the states of a
/// settling run are read unclipped.
pub const QUANTIZATION_ADC_RANGE: f64 = 10.0;

fn with_actuator(env: &mut Environment, actuator: ActuatorChain) {
    env.actuator = actuator;
}

pub(super) fn value_of(test: &'static str, value: Option<f64>) -> Result<f64, ConfigError> {
    value.ok_or_else(|| ConfigError::Malformed {
        what: Field::named("grid"),
        text: test.to_string(),
        reason: "this test needs a value".into(),
    })
}

/// Makes [`TestId`], its lists [`TestId::ALL`] and [`TestId::RESPONSE`], [`TestId::as_str`]
/// and [`TESTS`] from the rows, so that a test's id, name, doc and row are written once.
macro_rules! test_rows {
    (
        stabilization { $( $(#[$s_doc:meta])* $s_variant:ident => $s_name:literal {
            $($s_field:ident: $s_value:expr),* $(,)?
        } )* }
        response { $( $(#[$r_doc:meta])* $r_variant:ident => $r_name:literal {
            $($r_field:ident: $r_value:expr),* $(,)?
        } )* }
    ) => {
        /// A test: the stabilization tests, then the disturbance and command tests (conventions
        /// §3.1).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum TestId {
            $( $(#[$s_doc])* $s_variant, )*
            $( $(#[$r_doc])* $r_variant, )*
        }

        /// How many tests there are.
        const COUNT: usize = [$($s_name,)* $($r_name,)*].len();

        /// Every test: the stabilization tests in the paper's order (and the deployed
        /// controller's after them), then the disturbance and command tests. Indexed by
        /// `TestId as usize`.
        pub static TESTS: [TestSpec; COUNT] = [
            $( TestSpec { id: TestId::$s_variant, name: $s_name, $($s_field: $s_value),* }, )*
            $( TestSpec { id: TestId::$r_variant, name: $r_name, $($r_field: $r_value),* }, )*
        ];

        impl TestId {
            /// Every stabilization test: the paper's, in its order, then the deployed
            /// controller's.
            pub const ALL: &'static [TestId] = &[$(TestId::$s_variant),*];

            /// The disturbance-rejection and command-following tests.
            pub const RESPONSE: &'static [TestId] = &[$(TestId::$r_variant),*];

            /// The id used by the CLI and JSON.
            pub const fn as_str(self) -> &'static str {
                match self {
                    $(TestId::$s_variant => $s_name,)*
                    $(TestId::$r_variant => $r_name,)*
                }
            }
        }
    };
}

// The rows: each test's doc, id and name, then the rest of its `TestSpec`.
test_rows! {
    stabilization {
        /// true mass `m` (Fig. 4)
        Mass => "mass" {
            parameter: Some("m"),
            label: "true mass m",
            figure: Some("Fig. 4"),
            grid: &[0.05, 0.25, 0.5, 1.0, 1.5, 2.0],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: Some(Knob::Mass),
            margins: &[
                MarginRule {
                    label: "m_lo",
                    direction: Down,
                    coordinate: Log,
                    first: Reach::Fixed(0.8),
                    farthest: Reach::Fixed(1e-3),
                },
                MarginRule {
                    label: "m_hi",
                    direction: Up,
                    coordinate: Log,
                    first: Reach::Fixed(1.25),
                    farthest: Reach::Fixed(1e3),
                },
            ],
            table2: Some(Table2Column::MassVariation),
            change: Change::Plant(|m, _| Perturbation::Mass(m)),
        }
        /// plant `1/(s² + ωn²)` (Fig. 5)
        PoleImag => "pole-imag" {
            parameter: Some("omega_n"),
            label: "ωn (rad/s), plant 1/(s² + ωn²)",
            figure: Some("Fig. 5"),
            grid: &[1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: Some(Knob::PoleImag),
            margins: &[MarginRule {
                label: "ωn*",
                direction: Up,
                coordinate: Linear,
                first: Reach::Fixed(0.25),
                farthest: Reach::Fixed(50.0),
            }],
            table2: Some(Table2Column::PolePerturbation),
            change: Change::Plant(|w, _| Perturbation::ImaginaryPoles(w)),
        }
        /// plant `1/(s + a)²` (Fig. 6)
        PoleReal => "pole-real" {
            parameter: Some("a"),
            label: "a (1/s), plant 1/(s + a)²",
            figure: Some("Fig. 6"),
            grid: &[-0.2, -0.15, -0.1, -0.05, 0.0, 0.05, 0.1, 0.15, 0.2],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: Some(Knob::PoleReal),
            margins: &[
                MarginRule {
                    label: "a_lo",
                    direction: Down,
                    coordinate: Linear,
                    first: Reach::Fixed(-0.05),
                    farthest: Reach::Fixed(-10.0),
                },
                MarginRule {
                    label: "a_hi",
                    direction: Up,
                    coordinate: Linear,
                    first: Reach::Fixed(0.05),
                    farthest: Reach::Fixed(10.0),
                },
            ],
            table2: Some(Table2Column::PolePerturbation),
            change: Change::Plant(|a, _| Perturbation::RealPoles(a)),
        }
        /// measurement delay `τ` (Fig. 7)
        Delay => "delay" {
            parameter: Some("tau"),
            label: "measurement delay τ (s)",
            figure: Some("Fig. 7"),
            grid: &[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: Some(Knob::Delay),
            margins: &[MarginRule {
                label: "τ*",
                direction: Up,
                coordinate: Linear,
                first: Reach::Fixed(0.02),
                farthest: Reach::QuarterHorizon { at_most: 10.0 },
            }],
            table2: Some(Table2Column::MeasurementDelay),
            change: Change::Environment(|env, v, _| {
                env.delay = value_of("delay", v)?;
                env.validate_values()
            }),
        }
        /// flexible appendage, stiffness `k`, mass `m0` (Fig. 8)
        Appendage => "appendage" {
            parameter: Some("k"),
            label: "appendage stiffness k",
            figure: Some("Fig. 8"),
            grid: &[0.4, 1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: Some("m0"),
            settings: &[],
            key: Some(Knob::AppendageStiffness),
            margins: &[MarginRule {
                label: "k*",
                direction: Down,
                coordinate: Inverse,
                first: Reach::Fixed(100.0),
                farthest: Reach::Fixed(1e-3),
            }],
            table2: Some(Table2Column::UnmodeledDynamics),
            change: Change::Plant(|k, m0| Perturbation::Appendage {
                stiffness: k,
                mass: m0,
            }),
        }
        /// white measurement noise `σ`
        Noise => "noise" {
            parameter: Some("sigma"),
            label: "noise standard deviation σ",
            figure: None,
            grid: &[0.001, 0.003, 0.01],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[TestSetting::Seed],
            key: Some(Knob::NoiseSigma),
            margins: &[MarginRule {
                label: "σ*",
                direction: Up,
                coordinate: Linear,
                first: Reach::Fixed(1e-3),
                farthest: Reach::Fixed(10.0),
            }],
            table2: None,
            change: Change::Environment(|env, v, _| {
                env.noise_sigma = value_of("noise", v)?;
                env.validate_values()
            }),
        }
        /// actuator slew limit `R`
        RateLimit => "rate-limit" {
            parameter: Some("R"),
            label: "rate limit R (1/s)",
            figure: None,
            grid: &[100.0, 20.0, 10.0, 5.0, 2.0, 1.0, 0.5],
            scale: GridScale::Logarithmic,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: Some(Knob::RateLimit),
            margins: &[MarginRule {
                label: "R*",
                direction: Down,
                coordinate: Inverse,
                first: Reach::Fixed(100.0),
                farthest: Reach::Fixed(1e-3),
            }],
            table2: Some(Table2Column::InputNonlinear),
            change: Change::Environment(|env, v, _| {
                let rate_limit = Some(RateLimit::new(value_of("rate-limit", v)?)?);
                with_actuator(
                    env,
                    ActuatorChain {
                        rate_limit,
                        ..ActuatorChain::NONE
                    },
                );
                Ok(())
            }),
        }
        /// actuator backlash of width `b`
        Backlash => "backlash" {
            parameter: Some("b"),
            label: "backlash width b",
            figure: None,
            grid: &[0.02, 0.05, 0.1, 0.2],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: Some(Knob::Backlash),
            margins: &[MarginRule {
                label: "b*",
                direction: Up,
                coordinate: Linear,
                first: Reach::Fixed(0.01),
                farthest: Reach::Fixed(10.0),
            }],
            table2: Some(Table2Column::InputNonlinear),
            change: Change::Environment(|env, v, _| {
                let backlash = Some(Backlash::new(value_of("backlash", v)?)?);
                with_actuator(
                    env,
                    ActuatorChain {
                        backlash,
                        ..ActuatorChain::NONE
                    },
                );
                Ok(())
            }),
        }
        /// on/off actuator
        Relay => "relay" {
            parameter: None,
            label: "relay",
            figure: None,
            grid: &[],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: None,
            margins: &[],
            table2: Some(Table2Column::InputNonlinear),
            change: Change::Environment(|env, _, _| {
                with_actuator(
                    env,
                    ActuatorChain {
                        relay: true,
                        ..ActuatorChain::NONE
                    },
                );
                Ok(())
            }),
        }
        /// actuator dead zone of half-width `d`
        DeadZone => "dead-zone" {
            parameter: Some("d"),
            label: "dead-zone half-width d",
            figure: None,
            grid: &[0.02, 0.05, 0.1, 0.2],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: Some(Knob::DeadZone),
            margins: &[MarginRule {
                label: "d*",
                direction: Up,
                coordinate: Linear,
                first: Reach::Fixed(0.01),
                farthest: Reach::Fixed(1.0),
            }],
            table2: Some(Table2Column::InputNonlinear),
            change: Change::Environment(|env, v, _| {
                let dead_zone = Some(DeadZone::new(value_of("dead-zone", v)?)?);
                with_actuator(
                    env,
                    ActuatorChain {
                        dead_zone,
                        ..ActuatorChain::NONE
                    },
                );
                Ok(())
            }),
        }
        /// the controller sampled every `Ts`, its command held (conventions §3.12)
        SamplePeriod => "sample-period" {
            parameter: Some("Ts"),
            label: "sample period Ts (s)",
            figure: None,
            grid: &[0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0],
            scale: GridScale::Logarithmic,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: Some(Knob::SamplePeriod),
            margins: &[MarginRule {
                label: "Ts*",
                direction: Up,
                coordinate: Linear,
                first: Reach::Step,
                farthest: Reach::QuarterHorizon { at_most: 10.0 },
            }],
            table2: None,
            change: Change::Environment(|env, v, _| {
                env.sampling = Some(Sampling::every(value_of("sample-period", v)?));
                env.validate_values()
            }),
        }
        /// both converters of `b` bits: the measurement over `[−10, 10]`, the command over
        /// `[−1, 1]` (conventions §3.12)
        Quantization => "quantization" {
            parameter: Some("bits"),
            label: "converter bits b (ADC over ±10, DAC over ±1)",
            figure: None,
            grid: &[6.0, 8.0, 10.0, 12.0, 14.0, 16.0],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: Some(Knob::ConverterBits),
            margins: &[MarginRule {
                label: "bits*",
                direction: Down,
                coordinate: Bits,
                first: Reach::Fixed(16.0),
                farthest: Reach::Fixed(1.0),
            }],
            table2: None,
            change: Change::Environment(|env, v, _| {
                // by the key's own rule, so that the test and `converter_bits` are one thing
                let mut spec = ConditionSpec::default();
                spec.set(Knob::ConverterBits, value_of("quantization", v)?);
                spec.set(Knob::AdcRange, QUANTIZATION_ADC_RANGE);
                spec.implementation(env).map_err(|(_, e)| e)
            }),
        }
    }
    response {
        /// constant input disturbance `d` (Fig. 9)
        DisturbanceStep => "disturbance-step" {
            parameter: Some("d"),
            label: "step disturbance d",
            figure: None,
            grid: &[0.25, 0.5, 0.75],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[],
            key: Some(Knob::DisturbanceStep),
            margins: &[],
            table2: None,
            change: Change::Environment(|env, v, _| {
                env.disturbance = Signal::step(value_of("disturbance-step", v)?)?;
                Ok(())
            }),
        }
        /// sinusoidal input disturbance of amplitude `A`, 0.1 Hz
        DisturbanceSine => "disturbance-sine" {
            parameter: Some("amplitude"),
            label: "sinusoidal disturbance amplitude",
            figure: None,
            grid: &[0.25, 0.5],
            scale: GridScale::Linear,
            follows_a_command: false,
            families: None,
            settings: &[TestSetting::Frequency],
            key: Some(Knob::DisturbanceSine),
            margins: &[],
            table2: None,
            change: Change::Environment(|env, v, signals| {
                let amplitude = value_of("disturbance-sine", v)?;
                env.disturbance = Signal::sine(amplitude, signals.frequency)?;
                Ok(())
            }),
        }
        /// unit step of the position reference, from rest at the origin (Figs. 11–14)
        CommandStep => "command-step" {
            parameter: None,
            label: "unit step command",
            figure: None,
            grid: &[],
            scale: GridScale::Linear,
            follows_a_command: true,
            families: None,
            settings: &[TestSetting::Amplitude],
            key: Some(Knob::ReferenceStep),
            margins: &[],
            table2: None,
            change: Change::Environment(|env, _, signals| {
                env.reference = Signal::step(signals.amplitude)?;
                Ok(())
            }),
        }
        /// sinusoidal position reference, amplitude 1, 0.1 Hz, from rest at the origin
        CommandSine => "command-sine" {
            parameter: None,
            label: "sinusoidal command",
            figure: None,
            grid: &[],
            scale: GridScale::Linear,
            follows_a_command: true,
            families: None,
            settings: &[TestSetting::Frequency, TestSetting::Amplitude],
            key: Some(Knob::ReferenceSine),
            margins: &[],
            table2: None,
            change: Change::Environment(|env, _, signals| {
                env.reference = Signal::sine(signals.amplitude, signals.frequency)?;
                Ok(())
            }),
        }
    }
}

impl TestId {
    /// The test's row.
    pub fn spec(self) -> &'static TestSpec {
        &TESTS[self as usize]
    }

    /// Whether the test sweeps a grid (the relay and the command tests have a single
    /// condition).
    pub fn has_grid(self) -> bool {
        self.spec().parameter.is_some()
    }

    /// Whether the test follows a reference from rest at the origin (one run per controller)
    /// rather than stabilising the 20 initial conditions.
    pub fn follows_a_command(self) -> bool {
        self.spec().follows_a_command
    }

    /// The swept parameter's name (`None` for the tests without a grid).
    pub fn parameter(self) -> Option<&'static str> {
        self.spec().parameter
    }

    /// What the swept parameter is, with its unit, for axes and tables.
    pub fn parameter_label(self) -> &'static str {
        self.spec().label
    }

    /// The paper's figure for this test, if it has one.
    pub fn paper_figure(self) -> Option<&'static str> {
        self.spec().figure
    }

    /// The condition key a grid value of the test sets (see [`TestSpec::key`]).
    pub fn key(self) -> Option<Knob> {
        self.spec().key
    }

    /// The margins of the test, one rule per side (see [`TestSpec::margins`]).
    pub fn margins(self) -> &'static [MarginRule] {
        self.spec().margins
    }

    /// The column of Table 2 the test is rated in.
    pub fn table2_column(self) -> Option<Table2Column> {
        self.spec().table2
    }

    /// How the test's grid is spaced (see [`TestSpec::scale`]).
    pub fn scale(self) -> GridScale {
        self.spec().scale
    }

    /// Whether the test's conditions take `setting` (see [`TestSpec::settings`]).
    pub fn takes(self, setting: TestSetting) -> bool {
        self.spec().settings.contains(&setting)
    }

    /// Whether the test's conditions come in families of a second, fixed parameter (see
    /// [`TestSpec::families`]).
    pub fn has_families(self) -> bool {
        self.spec().families.is_some()
    }

    /// Every test whose conditions take `setting`, in the rows' order.
    pub fn taking(setting: TestSetting) -> Vec<TestId> {
        TESTS
            .iter()
            .map(|row| row.id)
            .filter(|test| test.takes(setting))
            .collect()
    }

    /// Every test whose conditions come in families, in the rows' order.
    pub fn with_families() -> Vec<TestId> {
        TESTS
            .iter()
            .map(|row| row.id)
            .filter(|test| test.has_families())
            .collect()
    }

    /// The ids of `tests` in words for a message: `a`, `a and b`, `a, b and c`.
    ///
    /// ```
    /// use naive_control::scenario::{TestId, TestSetting};
    /// let sines = TestId::taking(TestSetting::Frequency);
    /// assert_eq!(TestId::in_words(&sines), "disturbance-sine and command-sine");
    /// ```
    pub fn in_words(tests: &[TestId]) -> String {
        let ids: Vec<&str> = tests.iter().map(|test| test.as_str()).collect();
        match ids.split_last() {
            None => String::new(),
            Some((last, [])) => last.to_string(),
            Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
        }
    }

    /// The default grid (conventions §3.1).
    pub fn default_grid(self) -> Vec<f64> {
        self.spec().grid.to_vec()
    }

    /// The default grid for runs of step `dt`: the grid without the sample periods below the
    /// step, which no run can resolve (conventions §3.11); every value for the other tests.
    ///
    /// ```
    /// use naive_control::experiment::suite::TestId;
    /// assert_eq!(TestId::SamplePeriod.default_grid_for(0.01)[0], 0.01);
    /// assert_eq!(TestId::Delay.default_grid_for(0.5), TestId::Delay.default_grid());
    /// ```
    pub fn default_grid_for(self, dt: f64) -> Vec<f64> {
        let resolved = |&value: &f64| self.key() != Some(Knob::SamplePeriod) || value >= dt;
        self.spec().grid.iter().copied().filter(resolved).collect()
    }

    /// The appendage masses `m0` of the appendage test's two families (conventions §3.5).
    pub const DEFAULT_APPENDAGE_MASSES: [f64; 2] = [0.2, 0.5];
}

impl fmt::Display for TestId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for TestId {
    type Err = ConfigError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        TestId::ALL
            .iter()
            .chain(TestId::RESPONSE)
            .copied()
            .find(|t| t.as_str() == s.trim())
            .ok_or_else(|| ConfigError::Malformed {
                what: Field::named("test id"),
                text: s.to_string(),
                reason: format!(
                    "unknown test (known: {})",
                    TestId::ALL
                        .iter()
                        .chain(TestId::RESPONSE)
                        .map(|t| t.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_in_id_order_and_ids_round_trip() {
        for (k, row) in TESTS.iter().enumerate() {
            assert_eq!(row.id as usize, k);
            assert_eq!(row.id.as_str(), row.name);
            assert_eq!(row.name.parse::<TestId>().unwrap(), row.id);
        }
        assert_eq!(TestId::ALL.len() + TestId::RESPONSE.len(), TESTS.len());
        assert!("nominal".parse::<TestId>().is_err());
    }

    #[test]
    fn a_rows_settings_agree_with_what_its_conditions_are() {
        for row in &TESTS {
            // the amplitude is the reference's, which only the command tests follow
            assert_eq!(
                row.id.takes(TestSetting::Amplitude),
                row.follows_a_command,
                "{}",
                row.name
            );
            // a grid has a parameter, and only a grid is spaced otherwise than evenly
            assert_eq!(
                row.parameter.is_some(),
                !row.grid.is_empty(),
                "{}",
                row.name
            );
            if row.grid.is_empty() {
                assert_eq!(row.scale, GridScale::Linear, "{}", row.name);
            }
        }
    }

    #[test]
    fn ids_in_words_join_the_last_two_by_and() {
        assert_eq!(TestId::in_words(&[]), "");
        assert_eq!(TestId::in_words(&[TestId::Noise]), "noise");
        let three = [TestId::Mass, TestId::Delay, TestId::Noise];
        assert_eq!(TestId::in_words(&three), "mass, delay and noise");
        assert_eq!(TestId::taking(TestSetting::Seed), [TestId::Noise]);
        assert_eq!(TestId::with_families(), [TestId::Appendage]);
    }

    #[test]
    fn the_conventions_list_every_test_and_no_other() {
        let conventions = include_str!("../../../../docs/conventions.md");
        let start = conventions
            .find("### 3.1 ")
            .expect("conventions §3.1 lists the tests");
        let section = &conventions[start..];
        let section = &section[..section[4..].find("\n### ").map_or(section.len(), |e| e + 4)];
        let listed: Vec<&str> = section
            .lines()
            .filter_map(|line| line.strip_prefix("| `"))
            .filter_map(|line| line.split('`').next())
            .filter(|id| *id != "nominal")
            .collect();
        let rows: Vec<&str> = TESTS.iter().map(|row| row.name).collect();
        assert_eq!(listed, rows, "conventions §3.1 against the rows");
    }
}
