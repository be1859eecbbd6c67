//! Controllers: the thirteen control laws of the study, one file per family.
//!
//! Every law implements [`Controller`]: it owns its continuous states, maps the measurement to
//! a command `u` (before any actuator block and before the plant's unit saturation) and gives
//! its states' derivatives. The time-varying laws (minimum energy, trap door) also say when they
//! restart. [`ControllerId`] names the laws; [`AnyController`] holds a built, validated law and
//! dispatches to the generic simulation once per run, so the step loop is monomorphised for each
//! law (static dispatch in the hot path).

mod adaptive;
mod homogeneous;
mod integral;
mod integrator;
mod linear;
mod lqg;
mod lqg_integral;
mod minimum_energy;
mod minimum_time;
pub mod riccati;
mod saturation;
mod sliding_mode;
mod trap_door;
mod universal;

pub use adaptive::DirectAdaptive;
pub use homogeneous::Homogeneous;
pub use integral::{DirectAdaptiveIntegral, Pid, TripleHomogeneous, TripleSaturation};
pub use integrator::{AdHocIntegrator, Augmented};
pub use linear::Pd;
pub use lqg::Lqg;
pub use lqg_integral::LqgIntegral;
pub use minimum_energy::{MinimumEnergyClosedLoop, MinimumEnergyOpenLoop};
pub use minimum_time::MinimumTime;
pub use saturation::NestedSaturation;
pub use sliding_mode::{ContinuousSlidingMode, DiscontinuousSlidingMode};
pub use trap_door::TrapDoor;
pub use universal::Universal;

pub(crate) use crate::base::all_within;
pub use crate::base::{sat, sign, signed_power, Measurement, Sensing, StateVector};
use crate::error::ConfigError;
use crate::params::{ParamSpec, Params};
use serde::Serialize;
use std::fmt;
use std::str::FromStr;

/// A control law with its own states.
pub trait Controller: Clone + Send + Sync {
    /// The controller's continuous states (`[f64; 0]` for static laws).
    type State: StateVector;

    /// What the law measures (default: the full state).
    fn sensing(&self) -> Sensing {
        Sensing::FullState
    }

    /// The controller's states at `t = 0` given the first measurement (default: zero).
    fn initial_state(&self, _y: &Measurement) -> Self::State {
        Self::State::zero()
    }

    /// The command `u` and `dxc/dt` at cycle time `tau` (time since the last restart, or since
    /// `t = 0` for laws that never restart). The states are driven by this command, never by the
    /// actuator's output.
    fn evaluate(&self, tau: f64, xc: &Self::State, y: &Measurement) -> (f64, Self::State);

    /// The period of the restarts, for the laws with a chosen settling time.
    fn restart_period(&self) -> Option<f64> {
        None
    }

    /// The states at a restart, from the states `xc` just before it and the measurement at
    /// that instant (default: the initial states for `y`).
    fn restart(&self, _xc: &Self::State, y: &Measurement) -> Self::State {
        self.initial_state(y)
    }

    /// Whether the law, with its states `xc`, is at rest near the origin: with the body within
    /// `bound` of the origin it will keep it there. Used by the early-stop rule of
    /// [`crate::sim::SimConfig::early_stop`]; laws whose states can hold energy or whose gain
    /// can turn destabilising say so here.
    fn is_quiescent(&self, _xc: &Self::State, _bound: f64) -> bool {
        true
    }

    /// Whether the law is odd, exactly: negating the measurement and the law's states negates
    /// the command and the states' rates, bit for bit, and `initial_state` and `restart`
    /// commute with negation (default: `false`). Round-to-nearest is symmetric, so a law built
    /// from sums, products, saturations, `sign`, and functions of `|x|` times `sign(x)` is odd.
    /// An odd law on an odd plant (see [`crate::plant::Plant::is_odd`]) makes the run from
    /// `−x0` the mirror image of the run from `x0`, which studies then need not simulate
    /// (tested for every law and condition).
    fn is_odd(&self) -> bool {
        false
    }
}

/// Theoretical settling behaviour (Table 1, "TSB").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SettlingBehaviour {
    /// reaches the origin in finite time under nominal conditions
    Finite,
    /// approaches the origin asymptotically
    Infinite,
}

/// The property columns of Table 1, as data of each controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Properties {
    /// the paper's name of the controller
    pub name: &'static str,
    /// the paper's equation numbers for the law
    pub equations: &'static str,
    /// "Type": LTI/LTV/NLTI/NLTV and continuous/discontinuous control signal
    pub kind: &'static str,
    /// "Meas. Reqd."
    pub measurements: &'static str,
    /// "Order": number of controller states
    pub order: u8,
    /// "Mass Reqd.?"
    pub mass_required: bool,
    /// "TSB"
    pub settling: SettlingBehaviour,
    /// "TST Choose?" (`None` where the theoretical settling time is infinite)
    pub settling_time_choosable: Option<bool>,
    /// "u_max Choose?"
    pub umax_choosable: bool,
}

macro_rules! controllers {
    ($( $variant:ident => $id:literal, $params:path, $props:path, $ty:ty, $build:path; )*) => {
        /// The stable identifiers of the controllers (SPEC §2).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
        pub enum ControllerId {
            $(
                #[doc = concat!("`", $id, "`")]
                #[serde(rename = $id)]
                $variant,
            )*
        }

        impl ControllerId {
            /// Every controller, in the order of Table 1.
            pub const ALL: &'static [ControllerId] = &[$(ControllerId::$variant),*];

            /// The id as used by the CLI, JSON and file names.
            pub const fn as_str(self) -> &'static str {
                match self { $(ControllerId::$variant => $id),* }
            }

            /// The tuning parameters with their nominal values and allowed ranges.
            pub fn param_specs(self) -> &'static [ParamSpec] {
                match self { $(ControllerId::$variant => $params),* }
            }

            /// The Table 1 property columns.
            pub fn properties(self) -> Properties {
                match self { $(ControllerId::$variant => $props),* }
            }
        }

        /// A built law of any kind (the enum behind [`AnyController`]).
        #[derive(Debug, Clone)]
        pub enum Law {
            $(
                #[doc = concat!("`", $id, "`")]
                $variant($ty),
            )*
        }

        impl AnyController {
            /// Build and validate the controller `id` from its parameters.
            pub fn build(id: ControllerId, params: &Params) -> Result<Self, ConfigError> {
                let law = match id {
                    $(ControllerId::$variant => Law::$variant($build(params)?)),*
                };
                Ok(AnyController { params: params.clone(), law, integrator: None })
            }

            /// Which controller this is.
            pub fn id(&self) -> ControllerId {
                match self.law { $(Law::$variant(_) => ControllerId::$variant),* }
            }
        }

        impl AnyController {
            /// Call `visitor` with the concrete law: one `match` per run, then the visitor's
            /// generic code is monomorphised for that law (static dispatch in the hot path).
            pub fn visit<V: LawVisitor>(&self, visitor: V) -> V::Output {
                match (&self.law, self.integrator) {
                    $(
                        (Law::$variant(law), None) => visitor.visit(law),
                        (Law::$variant(law), Some(gain)) => {
                            visitor.visit(&AdHocIntegrator { law, gain })
                        }
                    )*
                }
            }
        }
    };
}

controllers! {
    Pd => "pd", linear::PARAMS, linear::PROPERTIES, Pd, Pd::from_params;
    LqgFullState => "lqg-fsf", lqg::PARAMS_FULL_STATE, lqg::PROPERTIES_FULL_STATE, Lqg, Lqg::full_state;
    LqgOutput => "lqg-of", lqg::PARAMS_OUTPUT, lqg::PROPERTIES_OUTPUT, Lqg, Lqg::output_feedback;
    MinimumTime => "min-time", minimum_time::PARAMS, minimum_time::PROPERTIES, MinimumTime, MinimumTime::from_params;
    MinimumEnergyOpenLoop => "min-energy-ol", minimum_energy::PARAMS, minimum_energy::PROPERTIES_OPEN_LOOP, MinimumEnergyOpenLoop, MinimumEnergyOpenLoop::from_params;
    MinimumEnergyClosedLoop => "min-energy-cl", minimum_energy::PARAMS, minimum_energy::PROPERTIES_CLOSED_LOOP, MinimumEnergyClosedLoop, MinimumEnergyClosedLoop::from_params;
    Saturation => "saturation", saturation::PARAMS, saturation::PROPERTIES, NestedSaturation, NestedSaturation::from_params;
    TrapDoor => "trap-door", trap_door::PARAMS, trap_door::PROPERTIES, TrapDoor, TrapDoor::from_params;
    DiscontinuousSlidingMode => "dsmc", sliding_mode::PARAMS_DISCONTINUOUS, sliding_mode::PROPERTIES_DISCONTINUOUS, DiscontinuousSlidingMode, DiscontinuousSlidingMode::from_params;
    ContinuousSlidingMode => "csmc", sliding_mode::PARAMS_CONTINUOUS, sliding_mode::PROPERTIES_CONTINUOUS, ContinuousSlidingMode, ContinuousSlidingMode::from_params;
    Homogeneous => "homogeneous", homogeneous::PARAMS, homogeneous::PROPERTIES, Homogeneous, Homogeneous::from_params;
    DirectAdaptive => "direct-adaptive", adaptive::PARAMS, adaptive::PROPERTIES, DirectAdaptive, DirectAdaptive::from_params;
    Universal => "universal", universal::PARAMS, universal::PROPERTIES, Universal, Universal::from_params;
    Pid => "pid", integral::PARAMS_PID, integral::PROPERTIES_PID, Pid, Pid::from_params;
    LqgFullStateIntegral => "lqg-fsf-i", lqg_integral::PARAMS_FULL_STATE, lqg_integral::PROPERTIES_FULL_STATE, LqgIntegral, LqgIntegral::full_state;
    LqgOutputIntegral => "lqg-of-i", lqg_integral::PARAMS_OUTPUT, lqg_integral::PROPERTIES_OUTPUT, LqgIntegral, LqgIntegral::output_feedback;
    Saturation3 => "saturation-3", integral::PARAMS_SATURATION_3, integral::PROPERTIES_SATURATION_3, TripleSaturation, TripleSaturation::from_params;
    Homogeneous3 => "homogeneous-3", integral::PARAMS_HOMOGENEOUS_3, integral::PROPERTIES_HOMOGENEOUS_3, TripleHomogeneous, TripleHomogeneous::from_params;
    DirectAdaptiveIntegral => "direct-adaptive-i", integral::PARAMS_ADAPTIVE_I, integral::PROPERTIES_ADAPTIVE_I, DirectAdaptiveIntegral, DirectAdaptiveIntegral::from_params;
}

/// Generic code to run on whichever concrete law an [`AnyController`] holds.
pub trait LawVisitor {
    /// What the visit returns.
    type Output;
    /// Run on the concrete law.
    fn visit<C: Controller>(self, law: &C) -> Self::Output;
}

/// A built, validated controller: its law and the parameters it was built from.
#[derive(Debug, Clone)]
pub struct AnyController {
    params: Params,
    /// the law itself (match on it, or reach it generically with [`AnyController::visit`])
    pub law: Law,
    /// the gain of the ad hoc integrator of Fig. 9 wrapped around the law, if any
    integrator: Option<f64>,
}

impl AnyController {
    /// The parameters the controller was built from.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The same law with the ad hoc integrator of Fig. 9, gain `gain ≥ 0` (finite):
    /// `u = u_law − gain·∫(q1 − r) dt`.
    pub fn with_integrator(mut self, gain: f64) -> Result<Self, ConfigError> {
        if !(gain.is_finite() && gain >= 0.0) {
            return Err(ConfigError::OutOfRange {
                name: "integrator".into(),
                value: gain,
                allowed: "[0, inf): the ad hoc integrator's gain k_I".into(),
            });
        }
        self.integrator = Some(gain);
        Ok(self)
    }

    /// The ad hoc integrator's gain, if one is wrapped around the law.
    pub fn integrator(&self) -> Option<f64> {
        self.integrator
    }
}

impl ControllerId {
    /// The controllers of the off-nominal suites: those that stabilise the nominal plant from
    /// every initial condition. The paper's rule — the universal stabilizing and open-loop
    /// minimum-energy controllers "could not stabilize the nominal plant for all the initial
    /// conditions considered and were therefore not tested further" — which our nominal study
    /// confirms (0/20 and 16/20 settle; see `table1.md`). Any of them can still be asked for
    /// by name.
    pub const SUITE: &'static [ControllerId] = &[
        ControllerId::Pd,
        ControllerId::LqgFullState,
        ControllerId::LqgOutput,
        ControllerId::MinimumTime,
        ControllerId::MinimumEnergyClosedLoop,
        ControllerId::Saturation,
        ControllerId::TrapDoor,
        ControllerId::DiscontinuousSlidingMode,
        ControllerId::ContinuousSlidingMode,
        ControllerId::Homogeneous,
        ControllerId::DirectAdaptive,
    ];

    /// The thirteen controllers of the paper's Table 1, in its order.
    pub const TABLE1: &'static [ControllerId] = &[
        ControllerId::Pd,
        ControllerId::LqgFullState,
        ControllerId::LqgOutput,
        ControllerId::MinimumTime,
        ControllerId::MinimumEnergyOpenLoop,
        ControllerId::MinimumEnergyClosedLoop,
        ControllerId::Saturation,
        ControllerId::TrapDoor,
        ControllerId::DiscontinuousSlidingMode,
        ControllerId::ContinuousSlidingMode,
        ControllerId::Homogeneous,
        ControllerId::DirectAdaptive,
        ControllerId::Universal,
    ];

    /// The integral-augmented controllers of SPEC §4 (the paper's "Integral Control").
    pub const INTEGRAL: &'static [ControllerId] = &[
        ControllerId::Pid,
        ControllerId::LqgFullStateIntegral,
        ControllerId::LqgOutputIntegral,
        ControllerId::Saturation3,
        ControllerId::Homogeneous3,
        ControllerId::DirectAdaptiveIntegral,
    ];

    /// The integral version of this controller, if it has one (SPEC §4).
    pub fn integral_version(self) -> Option<ControllerId> {
        Some(match self {
            ControllerId::Pd => ControllerId::Pid,
            ControllerId::LqgFullState => ControllerId::LqgFullStateIntegral,
            ControllerId::LqgOutput => ControllerId::LqgOutputIntegral,
            ControllerId::Saturation => ControllerId::Saturation3,
            ControllerId::Homogeneous => ControllerId::Homogeneous3,
            ControllerId::DirectAdaptive => ControllerId::DirectAdaptiveIntegral,
            _ => return None,
        })
    }

    /// The nominal (paper) parameters of this controller.
    pub fn nominal_params(self) -> Params {
        Params::nominal(self.as_str(), self.param_specs())
    }

    /// Build the controller with its nominal tuning.
    pub fn build_nominal(self) -> Result<AnyController, ConfigError> {
        AnyController::build(self, &self.nominal_params())
    }

    /// The known ids, comma separated (for messages).
    pub fn known() -> String {
        ControllerId::ALL
            .iter()
            .map(|c| c.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl fmt::Display for ControllerId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for ControllerId {
    type Err = ConfigError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ControllerId::ALL
            .iter()
            .copied()
            .find(|c| c.as_str() == s.trim())
            .ok_or_else(|| ConfigError::UnknownController {
                id: s.to_string(),
                known: ControllerId::known(),
            })
    }
}

/// The mass-model parameter shared by the laws that need the mass (SPEC §2).
pub(crate) const MASS_MODEL: ParamSpec = ParamSpec::real(
    "m",
    1.0,
    crate::params::Interval::POSITIVE,
    "the controller's model of the mass (the nominal m = 1, whatever the true mass)",
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip_and_every_controller_builds_nominally() {
        assert_eq!(ControllerId::ALL.len(), 19);
        assert_eq!(ControllerId::TABLE1.len(), 13);
        for &id in ControllerId::ALL {
            assert_eq!(id.as_str().parse::<ControllerId>().unwrap(), id);
            let c = id.build_nominal().unwrap();
            assert_eq!(c.id(), id);
            assert_eq!(id.nominal_params().specs().len(), id.param_specs().len());
        }
        assert!("nope".parse::<ControllerId>().is_err());
    }

    #[test]
    fn order_matches_state_dimension() {
        for &id in ControllerId::ALL {
            let c = id.build_nominal().unwrap();
            let dim = c.visit(StateDim);
            // The open-loop minimum-energy law holds its sample (q10, q20) as a constant state;
            // the paper counts it as zeroth order.
            let expected = match id {
                ControllerId::MinimumEnergyOpenLoop => 2,
                _ => id.properties().order as usize,
            };
            assert_eq!(dim, expected, "{id}");
        }
    }

    struct StateDim;
    impl LawVisitor for StateDim {
        type Output = usize;
        fn visit<C: Controller>(self, _: &C) -> usize {
            <C::State as StateVector>::DIM
        }
    }
}
