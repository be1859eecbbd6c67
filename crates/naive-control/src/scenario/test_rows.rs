//! The tests (conventions §3), one row each: the off-nominal stabilization tests of the
//! paper's section "Off-Nominal Stabilization" (rows `mass` through `dead-zone`) and the
//! disturbance-rejection and command-following tests (rows `disturbance-step` through
//! `command-sine`, Fig. 9).
//!
//! Every test is one row of [`TESTS`] (a [`TestSpec`]): its id, swept parameter and the
//! condition key it sets, default grid, figure, the margins the robustness search finds of it,
//! its column of Table 2, and what a grid value changes — the plant (a [`Perturbation`],
//! which the study's plant set applies) or the sensor, actuator and signals (an
//! [`Environment`] edit, which every plant takes). A new test is a new row and its physics.

use super::margin::{
    Coordinate::{Inverse, Linear, Log},
    Direction::{Down, Up},
    MarginRule, Reach,
};
use super::Knob;
use crate::actuator::{ActuatorChain, Backlash, DeadZone, RateLimit};
use crate::error::{ConfigError, Field};
use crate::plant::Perturbation;
use crate::sim::{Environment, Signal};
use std::fmt;
use std::str::FromStr;

/// A test: the stabilization tests, then the disturbance and command tests (conventions §3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum TestId {
    /// true mass `m` (Fig. 4)
    Mass,
    /// plant `1/(s² + ωn²)` (Fig. 5)
    PoleImag,
    /// plant `1/(s + a)²` (Fig. 6)
    PoleReal,
    /// measurement delay `τ` (Fig. 7)
    Delay,
    /// flexible appendage, stiffness `k`, mass `m0` (Fig. 8)
    Appendage,
    /// white measurement noise `σ`
    Noise,
    /// actuator slew limit `R`
    RateLimit,
    /// actuator backlash of width `b`
    Backlash,
    /// on/off actuator
    Relay,
    /// actuator dead zone of half-width `d`
    DeadZone,
    /// constant input disturbance `d` (Fig. 9)
    DisturbanceStep,
    /// sinusoidal input disturbance of amplitude `A`, 0.1 Hz
    DisturbanceSine,
    /// unit step of the position reference, from rest at the origin (Figs. 11–14)
    CommandStep,
    /// sinusoidal position reference, amplitude 1, 0.1 Hz, from rest at the origin
    CommandSine,
}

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
    /// whether the test follows a reference from rest at the origin (one run per law) rather
    /// than stabilising the 20 initial conditions
    pub follows_a_command: bool,
    /// the second, fixed parameter whose values group the conditions into families (the
    /// appendage's mass `m0`)
    pub families: Option<&'static str>,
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

/// Every test: the stabilization tests in the paper's order, then the disturbance and command
/// tests. Indexed by `TestId as usize`.
pub static TESTS: [TestSpec; 14] = [
    TestSpec {
        id: TestId::Mass,
        name: "mass",
        parameter: Some("m"),
        label: "true mass m",
        figure: Some("Fig. 4"),
        grid: &[0.05, 0.25, 0.5, 1.0, 1.5, 2.0],
        follows_a_command: false,
        families: None,
        key: Some(Knob::Mass),
        margins: &[
            MarginRule {
                label: "m_lo",
                direction: Down,
                coordinate: Log,
                first: 0.8,
                farthest: Reach::Fixed(1e-3),
            },
            MarginRule {
                label: "m_hi",
                direction: Up,
                coordinate: Log,
                first: 1.25,
                farthest: Reach::Fixed(1e3),
            },
        ],
        table2: Some(Table2Column::MassVariation),
        change: Change::Plant(|m, _| Perturbation::Mass(m)),
    },
    TestSpec {
        id: TestId::PoleImag,
        name: "pole-imag",
        parameter: Some("omega_n"),
        label: "ωn (rad/s), plant 1/(s² + ωn²)",
        figure: Some("Fig. 5"),
        grid: &[1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0],
        follows_a_command: false,
        families: None,
        key: Some(Knob::PoleImag),
        margins: &[MarginRule {
            label: "ωn*",
            direction: Up,
            coordinate: Linear,
            first: 0.25,
            farthest: Reach::Fixed(50.0),
        }],
        table2: Some(Table2Column::PolePerturbation),
        change: Change::Plant(|w, _| Perturbation::ImaginaryPoles(w)),
    },
    TestSpec {
        id: TestId::PoleReal,
        name: "pole-real",
        parameter: Some("a"),
        label: "a (1/s), plant 1/(s + a)²",
        figure: Some("Fig. 6"),
        grid: &[-0.2, -0.15, -0.1, -0.05, 0.0, 0.05, 0.1, 0.15, 0.2],
        follows_a_command: false,
        families: None,
        key: Some(Knob::PoleReal),
        margins: &[
            MarginRule {
                label: "a_lo",
                direction: Down,
                coordinate: Linear,
                first: -0.05,
                farthest: Reach::Fixed(-10.0),
            },
            MarginRule {
                label: "a_hi",
                direction: Up,
                coordinate: Linear,
                first: 0.05,
                farthest: Reach::Fixed(10.0),
            },
        ],
        table2: Some(Table2Column::PolePerturbation),
        change: Change::Plant(|a, _| Perturbation::RealPoles(a)),
    },
    TestSpec {
        id: TestId::Delay,
        name: "delay",
        parameter: Some("tau"),
        label: "measurement delay τ (s)",
        figure: Some("Fig. 7"),
        grid: &[0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8],
        follows_a_command: false,
        families: None,
        key: Some(Knob::Delay),
        margins: &[MarginRule {
            label: "τ*",
            direction: Up,
            coordinate: Linear,
            first: 0.02,
            farthest: Reach::QuarterHorizon { at_most: 10.0 },
        }],
        table2: Some(Table2Column::MeasurementDelay),
        change: Change::Environment(|env, v, _| {
            env.delay = value_of("delay", v)?;
            env.validate_values()
        }),
    },
    TestSpec {
        id: TestId::Appendage,
        name: "appendage",
        parameter: Some("k"),
        label: "appendage stiffness k",
        figure: Some("Fig. 8"),
        grid: &[0.4, 1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0],
        follows_a_command: false,
        families: Some("m0"),
        key: Some(Knob::AppendageStiffness),
        margins: &[MarginRule {
            label: "k*",
            direction: Down,
            coordinate: Inverse,
            first: 100.0,
            farthest: Reach::Fixed(1e-3),
        }],
        table2: Some(Table2Column::UnmodeledDynamics),
        change: Change::Plant(|k, m0| Perturbation::Appendage {
            stiffness: k,
            mass: m0,
        }),
    },
    TestSpec {
        id: TestId::Noise,
        name: "noise",
        parameter: Some("sigma"),
        label: "noise standard deviation σ",
        figure: None,
        grid: &[0.001, 0.003, 0.01],
        follows_a_command: false,
        families: None,
        key: Some(Knob::NoiseSigma),
        margins: &[MarginRule {
            label: "σ*",
            direction: Up,
            coordinate: Linear,
            first: 1e-3,
            farthest: Reach::Fixed(10.0),
        }],
        table2: None,
        change: Change::Environment(|env, v, _| {
            env.noise_sigma = value_of("noise", v)?;
            env.validate_values()
        }),
    },
    TestSpec {
        id: TestId::RateLimit,
        name: "rate-limit",
        parameter: Some("R"),
        label: "rate limit R (1/s)",
        figure: None,
        grid: &[100.0, 20.0, 10.0, 5.0, 2.0, 1.0, 0.5],
        follows_a_command: false,
        families: None,
        key: Some(Knob::RateLimit),
        margins: &[MarginRule {
            label: "R*",
            direction: Down,
            coordinate: Inverse,
            first: 100.0,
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
    },
    TestSpec {
        id: TestId::Backlash,
        name: "backlash",
        parameter: Some("b"),
        label: "backlash width b",
        figure: None,
        grid: &[0.02, 0.05, 0.1, 0.2],
        follows_a_command: false,
        families: None,
        key: Some(Knob::Backlash),
        margins: &[MarginRule {
            label: "b*",
            direction: Up,
            coordinate: Linear,
            first: 0.01,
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
    },
    TestSpec {
        id: TestId::Relay,
        name: "relay",
        parameter: None,
        label: "relay",
        figure: None,
        grid: &[],
        follows_a_command: false,
        families: None,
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
    },
    TestSpec {
        id: TestId::DeadZone,
        name: "dead-zone",
        parameter: Some("d"),
        label: "dead-zone half-width d",
        figure: None,
        grid: &[0.02, 0.05, 0.1, 0.2],
        follows_a_command: false,
        families: None,
        key: Some(Knob::DeadZone),
        margins: &[MarginRule {
            label: "d*",
            direction: Up,
            coordinate: Linear,
            first: 0.01,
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
    },
    TestSpec {
        id: TestId::DisturbanceStep,
        name: "disturbance-step",
        parameter: Some("d"),
        label: "step disturbance d",
        figure: None,
        grid: &[0.25, 0.5, 0.75],
        follows_a_command: false,
        families: None,
        key: Some(Knob::DisturbanceStep),
        margins: &[],
        table2: None,
        change: Change::Environment(|env, v, _| {
            env.disturbance = Signal::step(value_of("disturbance-step", v)?)?;
            Ok(())
        }),
    },
    TestSpec {
        id: TestId::DisturbanceSine,
        name: "disturbance-sine",
        parameter: Some("amplitude"),
        label: "sinusoidal disturbance amplitude",
        figure: None,
        grid: &[0.25, 0.5],
        follows_a_command: false,
        families: None,
        key: Some(Knob::DisturbanceSine),
        margins: &[],
        table2: None,
        change: Change::Environment(|env, v, signals| {
            env.disturbance = Signal::sine(value_of("disturbance-sine", v)?, signals.frequency)?;
            Ok(())
        }),
    },
    TestSpec {
        id: TestId::CommandStep,
        name: "command-step",
        parameter: None,
        label: "unit step command",
        figure: None,
        grid: &[],
        follows_a_command: true,
        families: None,
        key: Some(Knob::ReferenceStep),
        margins: &[],
        table2: None,
        change: Change::Environment(|env, _, signals| {
            env.reference = Signal::step(signals.amplitude)?;
            Ok(())
        }),
    },
    TestSpec {
        id: TestId::CommandSine,
        name: "command-sine",
        parameter: None,
        label: "sinusoidal command",
        figure: None,
        grid: &[],
        follows_a_command: true,
        families: None,
        key: Some(Knob::ReferenceSine),
        margins: &[],
        table2: None,
        change: Change::Environment(|env, _, signals| {
            env.reference = Signal::sine(signals.amplitude, signals.frequency)?;
            Ok(())
        }),
    },
];

impl TestId {
    /// Every stabilization test, in the paper's order.
    pub const ALL: &'static [TestId] = &[
        TestId::Mass,
        TestId::PoleImag,
        TestId::PoleReal,
        TestId::Delay,
        TestId::Appendage,
        TestId::Noise,
        TestId::RateLimit,
        TestId::Backlash,
        TestId::Relay,
        TestId::DeadZone,
    ];

    /// The disturbance-rejection and command-following tests.
    pub const RESPONSE: &'static [TestId] = &[
        TestId::DisturbanceStep,
        TestId::DisturbanceSine,
        TestId::CommandStep,
        TestId::CommandSine,
    ];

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

    /// The id used by the CLI and JSON.
    pub fn as_str(self) -> &'static str {
        self.spec().name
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

    /// The default grid (conventions §3.1).
    pub fn default_grid(self) -> Vec<f64> {
        self.spec().grid.to_vec()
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
