//! The tests of SPEC §3: the off-nominal stabilization tests of the paper's section
//! "Off-Nominal Stabilization" (rows `mass` through `dead-zone`) and the disturbance-rejection
//! and command-following tests (rows `disturbance-step` through `command-sine`, Fig. 9): each
//! turns a grid value into a [`Condition`].

use super::{initial_conditions, Condition, Study};
use crate::actuator::{ActuatorChain, Backlash, DeadZone, RateLimit};
use crate::control::AnyController;
use crate::error::ConfigError;
use crate::params::format_number;
use crate::plant::{DoubleIntegrator, FlexibleAppendage, PlantModel, MAX_RATE_STEP};
use crate::sim::{Signal, SimConfig};
use std::fmt;
use std::str::FromStr;

/// A stabilization test (SPEC §3).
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

/// The frequency of the sinusoidal disturbance and reference (SPEC §3), Hz.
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

    /// Whether the test sweeps a grid (the relay and the command tests have a single
    /// condition).
    pub const fn has_grid(self) -> bool {
        !matches!(
            self,
            TestId::Relay | TestId::CommandStep | TestId::CommandSine
        )
    }

    /// Whether the test follows a reference from rest at the origin (one run per controller)
    /// rather than stabilising the 20 initial conditions.
    pub const fn follows_a_command(self) -> bool {
        matches!(self, TestId::CommandStep | TestId::CommandSine)
    }

    /// The id used by the CLI and JSON.
    pub const fn as_str(self) -> &'static str {
        match self {
            TestId::Mass => "mass",
            TestId::PoleImag => "pole-imag",
            TestId::PoleReal => "pole-real",
            TestId::Delay => "delay",
            TestId::Appendage => "appendage",
            TestId::Noise => "noise",
            TestId::RateLimit => "rate-limit",
            TestId::Backlash => "backlash",
            TestId::Relay => "relay",
            TestId::DeadZone => "dead-zone",
            TestId::DisturbanceStep => "disturbance-step",
            TestId::DisturbanceSine => "disturbance-sine",
            TestId::CommandStep => "command-step",
            TestId::CommandSine => "command-sine",
        }
    }

    /// The swept parameter's name (`None` for the relay, which has no grid).
    pub const fn parameter(self) -> Option<&'static str> {
        Some(match self {
            TestId::Mass => "m",
            TestId::PoleImag => "omega_n",
            TestId::PoleReal => "a",
            TestId::Delay => "tau",
            TestId::Appendage => "k",
            TestId::Noise => "sigma",
            TestId::RateLimit => "R",
            TestId::Backlash => "b",
            TestId::Relay | TestId::CommandStep | TestId::CommandSine => return None,
            TestId::DeadZone => "d",
            TestId::DisturbanceStep => "d",
            TestId::DisturbanceSine => "amplitude",
        })
    }

    /// What the swept parameter is, with its unit, for axes and tables.
    pub const fn parameter_label(self) -> &'static str {
        match self {
            TestId::Mass => "true mass m",
            TestId::PoleImag => "ωn (rad/s), plant 1/(s² + ωn²)",
            TestId::PoleReal => "a (1/s), plant 1/(s + a)²",
            TestId::Delay => "measurement delay τ (s)",
            TestId::Appendage => "appendage stiffness k",
            TestId::Noise => "noise standard deviation σ",
            TestId::RateLimit => "rate limit R (1/s)",
            TestId::Backlash => "backlash width b",
            TestId::Relay => "relay",
            TestId::DeadZone => "dead-zone half-width d",
            TestId::DisturbanceStep => "step disturbance d",
            TestId::DisturbanceSine => "sinusoidal disturbance amplitude",
            TestId::CommandStep => "unit step command",
            TestId::CommandSine => "sinusoidal command",
        }
    }

    /// The paper's figure for this test, if it has one.
    pub const fn paper_figure(self) -> Option<&'static str> {
        match self {
            TestId::Mass => Some("Fig. 4"),
            TestId::PoleImag => Some("Fig. 5"),
            TestId::PoleReal => Some("Fig. 6"),
            TestId::Delay => Some("Fig. 7"),
            TestId::Appendage => Some("Fig. 8"),
            _ => None,
        }
    }

    /// The default grid (SPEC §3).
    pub fn default_grid(self) -> Vec<f64> {
        let steps = |start: f64, step: f64, count: usize| -> Vec<f64> {
            // Built from integers so the values print as written (1.5, not 1.4999999).
            (0..count)
                .map(|i| ((start + step * i as f64) * 1e6).round() / 1e6)
                .collect()
        };
        match self {
            TestId::Mass => vec![0.05, 0.25, 0.5, 1.0, 1.5, 2.0],
            TestId::PoleImag => steps(1.0, 0.5, 11),
            TestId::PoleReal => steps(-0.2, 0.05, 9),
            TestId::Delay => steps(0.1, 0.1, 8),
            TestId::Appendage => vec![0.4, 1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0],
            TestId::Noise => vec![0.001, 0.003, 0.01],
            TestId::RateLimit => vec![100.0, 20.0, 10.0, 5.0, 2.0, 1.0, 0.5],
            TestId::Backlash => vec![0.02, 0.05, 0.1, 0.2],
            TestId::Relay | TestId::CommandStep | TestId::CommandSine => Vec::new(),
            TestId::DeadZone => vec![0.02, 0.05, 0.1, 0.2],
            TestId::DisturbanceStep => vec![0.25, 0.5, 0.75],
            TestId::DisturbanceSine => vec![0.25, 0.5],
        }
    }

    /// The appendage masses `m0` of the appendage test's two families (SPEC §3).
    pub const DEFAULT_APPENDAGE_MASSES: [f64; 2] = [0.2, 0.5];

    /// The condition for grid value `value` (`None` for the relay); `m0` for the appendage.
    pub fn condition(
        self,
        value: Option<f64>,
        m0: Option<f64>,
        seed: u64,
    ) -> Result<Condition, ConfigError> {
        self.condition_with(value, m0, seed, &SignalOptions::default())
    }

    /// [`TestId::condition`] with the signals' frequency and amplitude of `signals`.
    pub fn condition_with(
        self,
        value: Option<f64>,
        m0: Option<f64>,
        seed: u64,
        signals: &SignalOptions,
    ) -> Result<Condition, ConfigError> {
        let v = || -> Result<f64, ConfigError> {
            value.ok_or_else(|| ConfigError::Malformed {
                what: "grid",
                text: self.as_str().to_string(),
                reason: "this test needs a value".into(),
            })
        };
        let mut condition = Condition {
            value,
            ..Condition::nominal()
        };
        condition.env.seed = seed;
        match self {
            TestId::Mass => {
                condition.plant = PlantModel::Rigid(DoubleIntegrator::with_mass(v()?)?);
            }
            TestId::PoleImag => {
                condition.plant = PlantModel::Rigid(DoubleIntegrator::imaginary_poles(v()?)?);
            }
            TestId::PoleReal => {
                condition.plant = PlantModel::Rigid(DoubleIntegrator::real_poles(v()?)?);
            }
            TestId::Delay => {
                condition.env.delay = v()?;
                condition.env.validate_values()?;
            }
            TestId::Appendage => {
                let m0 = m0.unwrap_or(Self::DEFAULT_APPENDAGE_MASSES[0]);
                condition.plant = PlantModel::Appendage(FlexibleAppendage::new(m0, v()?)?);
                condition.family = Some(("m0", m0));
            }
            TestId::Noise => {
                condition.env.noise_sigma = v()?;
                condition.env.validate_values()?;
            }
            TestId::RateLimit => {
                condition.env.actuator = ActuatorChain {
                    rate_limit: Some(RateLimit::new(v()?)?),
                    ..ActuatorChain::NONE
                };
            }
            TestId::Backlash => {
                condition.env.actuator = ActuatorChain {
                    backlash: Some(Backlash::new(v()?)?),
                    ..ActuatorChain::NONE
                };
            }
            TestId::Relay => {
                condition.value = None;
                condition.env.actuator = ActuatorChain {
                    relay: true,
                    ..ActuatorChain::NONE
                };
            }
            TestId::DeadZone => {
                condition.env.actuator = ActuatorChain {
                    dead_zone: Some(DeadZone::new(v()?)?),
                    ..ActuatorChain::NONE
                };
            }
            TestId::DisturbanceStep => condition.env.disturbance = Signal::step(v()?)?,
            TestId::DisturbanceSine => {
                condition.env.disturbance = Signal::sine(v()?, signals.frequency)?;
            }
            TestId::CommandStep => {
                condition.value = None;
                condition.env.reference = Signal::step(signals.amplitude)?;
            }
            TestId::CommandSine => {
                condition.value = None;
                condition.env.reference = Signal::sine(signals.amplitude, signals.frequency)?;
            }
        }
        Ok(condition)
    }

    /// The study of this test for `controllers`: `values` replaces the default grid, `m0` the
    /// appendage masses; every condition is validated against `config` before anything runs.
    pub fn study(
        self,
        controllers: Vec<AnyController>,
        config: SimConfig,
        values: Option<&[f64]>,
        m0: Option<&[f64]>,
        seed: u64,
    ) -> Result<Study, ConfigError> {
        self.study_with(
            controllers,
            config,
            values,
            m0,
            seed,
            &SignalOptions::default(),
        )
    }

    /// [`TestId::study`] with the signals of `signals` (the disturbance and command tests).
    pub fn study_with(
        self,
        controllers: Vec<AnyController>,
        config: SimConfig,
        values: Option<&[f64]>,
        m0: Option<&[f64]>,
        seed: u64,
        signals: &SignalOptions,
    ) -> Result<Study, ConfigError> {
        let grid: Vec<f64> = values.map_or_else(|| self.default_grid(), <[f64]>::to_vec);
        let listed = |values: Option<&[f64]>| {
            values
                .unwrap_or_default()
                .iter()
                .map(|&v| format_number(v))
                .collect::<Vec<_>>()
                .join(",")
        };
        if values.is_some() && grid.is_empty() {
            return Err(ConfigError::Malformed {
                what: "values",
                text: String::new(),
                reason: format!("the grid of '{}' is empty", self.as_str()),
            });
        }
        if !self.has_grid() && values.is_some() {
            return Err(ConfigError::Malformed {
                what: "values",
                text: listed(values),
                reason: format!("the {} test has no grid", self.as_str()),
            });
        }
        if m0.is_some() && self != TestId::Appendage {
            return Err(ConfigError::Malformed {
                what: "m0",
                text: listed(m0),
                reason: format!(
                    "only the appendage test takes --m0, not '{}'",
                    self.as_str()
                ),
            });
        }
        let masses: Vec<f64> =
            m0.map_or_else(|| Self::DEFAULT_APPENDAGE_MASSES.to_vec(), <[f64]>::to_vec);
        if masses.is_empty() {
            return Err(ConfigError::Malformed {
                what: "m0",
                text: String::new(),
                reason: "no appendage mass given".into(),
            });
        }
        let mut conditions = Vec::new();
        match self {
            TestId::Relay | TestId::CommandStep | TestId::CommandSine => {
                conditions.push(self.condition_with(None, None, seed, signals)?);
            }
            TestId::Appendage => {
                for &mass in &masses {
                    for &k in &grid {
                        conditions.push(self.condition(Some(k), Some(mass), seed)?);
                    }
                }
            }
            _ => {
                for &v in &grid {
                    conditions.push(self.condition_with(Some(v), None, seed, signals)?);
                }
            }
        }
        for c in &conditions {
            c.env.validate(&config)?;
            self.check_resolved(c, &config)?;
        }
        Ok(Study {
            test: self.as_str().to_string(),
            parameter: self.parameter().map(str::to_string),
            conditions,
            controllers,
            config,
            initial: if self.follows_a_command() {
                vec![[0.0, 0.0]]
            } else {
                initial_conditions().to_vec()
            },
        })
    }
}

impl TestId {
    /// Refuse a condition whose plant moves faster than the step resolves (see
    /// [`MAX_RATE_STEP`]): its numbers would be the integrator's, not the plant's.
    fn check_resolved(self, condition: &Condition, config: &SimConfig) -> Result<(), ConfigError> {
        let rate = condition.plant.fastest_rate();
        if rate * config.dt <= MAX_RATE_STEP {
            return Ok(());
        }
        let name = match condition.family {
            Some((family, value)) => format!(
                "{} {} (with {family} = {})",
                self.as_str(),
                self.parameter().unwrap_or("value"),
                format_number(value)
            ),
            None => format!("{} {}", self.as_str(), self.parameter().unwrap_or("value")),
        };
        Err(ConfigError::OutOfRange {
            name,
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
                what: "test id",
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
    use crate::control::ControllerId;

    #[test]
    fn default_grids_match_the_spec() {
        assert_eq!(TestId::PoleImag.default_grid().len(), 11);
        assert_eq!(TestId::PoleImag.default_grid()[1], 1.5);
        assert_eq!(TestId::PoleReal.default_grid()[0], -0.2);
        assert_eq!(TestId::PoleReal.default_grid()[4], 0.0);
        assert_eq!(TestId::Delay.default_grid()[7], 0.8);
        for t in TestId::ALL {
            assert_eq!(t.as_str().parse::<TestId>().unwrap(), *t);
        }
    }

    #[test]
    fn bad_grids_are_refused_before_anything_runs() {
        let pd = vec![ControllerId::Pd.build_nominal().unwrap()];
        let config = SimConfig::default();
        let study = |t: TestId, v: &[f64]| t.study(pd.clone(), config, Some(v), None, 0);
        assert!(study(TestId::Mass, &[0.0]).is_err());
        assert!(study(TestId::Delay, &[-0.1]).is_err());
        assert!(study(TestId::Delay, &[1e-4]).is_err()); // below dt
        assert!(study(TestId::Backlash, &[-0.02]).is_err());
        assert!(study(TestId::DeadZone, &[-0.02]).is_err());
        assert!(study(TestId::RateLimit, &[0.0]).is_err());
        assert!(study(TestId::Noise, &[-1.0]).is_err());
        assert!(study(TestId::Mass, &[]).is_err());
        assert!(study(TestId::Relay, &[1.0]).is_err());
        assert!(TestId::Mass
            .study(pd.clone(), config, None, Some(&[0.2]), 0)
            .is_err());
        assert!("nope".parse::<TestId>().is_err());
        let appendage = TestId::Appendage.study(pd, config, None, None, 0).unwrap();
        assert_eq!(appendage.conditions.len(), 18);
    }
}
