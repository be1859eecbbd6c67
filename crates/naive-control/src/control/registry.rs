//! The registry of the built-in laws: one row per law, and nothing else to edit to add one.
//!
//! A row names the law's id, its type and constructor, its parameter table, its Table 1
//! properties, the convention the code follows where the paper is silent or misprinted, the
//! groups it belongs to and its integral version. From the rows the macro makes
//! [`ControllerId`], the static table [`ControllerId::info`] and [`ControllerId::construct`],
//! which hands the concrete law to a [`LawSink`] (the engine makes a study's controller of it;
//! the concrete type is known there, so the step loop is compiled for it).

use super::*;
use crate::error::ConfigError;
use crate::params::{ParamSpec, Params};
use serde::Serialize;
use std::fmt;
use std::str::FromStr;
use std::sync::LazyLock;

/// The groups a built-in law belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    /// the thirteen laws of the paper's Table 1
    Table1,
    /// the laws of the off-nominal suites: those that stabilise the nominal plant from every
    /// initial condition. The paper's rule — the universal stabilizing and open-loop
    /// minimum-energy controllers "could not stabilize the nominal plant for all the initial
    /// conditions considered and were therefore not tested further" — which our nominal study
    /// confirms (see `table1.md`). Any law can still be asked for by name.
    OffNominal,
    /// the integral-augmented laws of the paper's "Integral Control"
    Integral,
}

/// A built-in law's row of the registry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LawInfo {
    /// the stable id
    pub id: ControllerId,
    /// the tuning parameters with their nominal values and allowed ranges
    pub params: &'static [ParamSpec],
    /// the Table 1 property columns
    pub properties: Properties,
    /// how the code reads the paper where it is silent, ambiguous or misprinted
    pub convention: Option<&'static str>,
    /// the groups the law belongs to
    pub groups: &'static [Group],
    /// the law's integral version
    pub integral: Option<ControllerId>,
}

/// Receives a freshly built law of a concrete type (see [`ControllerId::construct`]).
pub trait LawSink {
    /// What the sink makes of the law.
    type Output;
    /// Take the law.
    fn accept<C: Controller + 'static>(self, law: C) -> Self::Output;
}

macro_rules! registry {
    ($( $variant:ident => $id:literal, $ty:ty, $build:path, $params:path, $props:path,
        groups: [$($group:ident),*], integral: $integral:expr, convention: $convention:expr; )*) => {
        /// The stable identifiers of the built-in laws.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
        pub enum ControllerId {
            $(
                #[doc = concat!("`", $id, "`")]
                #[serde(rename = $id)]
                $variant,
            )*
        }

        /// The rows, in the order of [`ControllerId::ALL`].
        static ROWS: &[LawInfo] = &[$(
            LawInfo {
                id: ControllerId::$variant,
                params: $params,
                properties: $props,
                convention: $convention,
                groups: &[$(Group::$group),*],
                integral: $integral,
            },
        )*];

        impl ControllerId {
            /// Every built-in law, in the order of Table 1 and then the integral laws.
            pub const ALL: &'static [ControllerId] = &[$(ControllerId::$variant),*];

            /// The id as used by the CLI, JSON and file names.
            pub const fn as_str(self) -> &'static str {
                match self { $(ControllerId::$variant => $id),* }
            }

            /// Build the law from `params` (checked against its table) and hand it to `sink`.
            pub fn construct<K: LawSink>(
                self,
                params: &Params,
                sink: K,
            ) -> Result<K::Output, ConfigError> {
                Ok(match self {
                    $(ControllerId::$variant => sink.accept::<$ty>($build(params)?),)*
                })
            }
        }
    };
}

registry! {
    Pd => "pd", Pd, Pd::from_params, linear::PARAMS, linear::PROPERTIES,
        groups: [Table1, OffNominal], integral: Some(ControllerId::Pid),
        convention: Some("the printed q̇2 in (3) is read as q2");
    LqgFullState => "lqg-fsf", Lqg, Lqg::full_state, lqg::PARAMS_FULL_STATE, lqg::PROPERTIES_FULL_STATE,
        groups: [Table1, OffNominal], integral: Some(ControllerId::LqgFullStateIntegral),
        convention: Some("process noise enters through B (covariance B·W·Bᵀ); compensator started at 0");
    LqgOutput => "lqg-of", Lqg, Lqg::output_feedback, lqg::PARAMS_OUTPUT, lqg::PROPERTIES_OUTPUT,
        groups: [Table1, OffNominal], integral: Some(ControllerId::LqgOutputIntegral),
        convention: Some("process noise enters through B (covariance B·W·Bᵀ); compensator started at 0");
    MinimumTime => "min-time", MinimumTime, MinimumTime::from_params, minimum_time::PARAMS, minimum_time::PROPERTIES,
        groups: [Table1, OffNominal], integral: None,
        convention: Some("both sign functions of (8) replaced by tanh(22·x)");
    MinimumEnergyOpenLoop => "min-energy-ol", MinimumEnergyOpenLoop, MinimumEnergyOpenLoop::from_params,
        minimum_energy::PARAMS, minimum_energy::PROPERTIES_OPEN_LOOP,
        groups: [Table1], integral: None,
        convention: Some("restarted every t_f from the state measured then");
    MinimumEnergyClosedLoop => "min-energy-cl", MinimumEnergyClosedLoop, MinimumEnergyClosedLoop::from_params,
        minimum_energy::PARAMS, minimum_energy::PROPERTIES_CLOSED_LOOP,
        groups: [Table1, OffNominal], integral: None,
        convention: Some("time-to-go floored at 0.01 s; restarted every t_f");
    Saturation => "saturation", NestedSaturation, NestedSaturation::from_params, saturation::PARAMS, saturation::PROPERTIES,
        groups: [Table1, OffNominal], integral: Some(ControllerId::Saturation3),
        convention: None;
    TrapDoor => "trap-door", TrapDoor, TrapDoor::from_params, trap_door::PARAMS, trap_door::PROPERTIES,
        groups: [Table1, OffNominal], integral: None,
        convention: Some("B_c = [0, k/m0]ᵀ instead of the printed k/m; x_c(0) = (q1(0), 0); restarted every t_f = (π/2)√7 with x_c = (q1, 0)");
    DiscontinuousSlidingMode => "dsmc", DiscontinuousSlidingMode, DiscontinuousSlidingMode::from_params,
        sliding_mode::PARAMS_DISCONTINUOUS, sliding_mode::PROPERTIES_DISCONTINUOUS,
        groups: [Table1, OffNominal], integral: None,
        convention: Some("surface s = m q1 + λ m q2 as printed");
    ContinuousSlidingMode => "csmc", ContinuousSlidingMode, ContinuousSlidingMode::from_params,
        sliding_mode::PARAMS_CONTINUOUS, sliding_mode::PROPERTIES_CONTINUOUS,
        groups: [Table1, OffNominal], integral: None,
        convention: Some("exponent on φ is α/(2−α) (Bhat & Bernstein 1998), not the printed 2−α");
    Homogeneous => "homogeneous", Homogeneous, Homogeneous::from_params, homogeneous::PARAMS, homogeneous::PROPERTIES,
        groups: [Table1, OffNominal], integral: Some(ControllerId::Homogeneous3),
        convention: None;
    DirectAdaptive => "direct-adaptive", DirectAdaptive, DirectAdaptive::from_params, adaptive::PARAMS, adaptive::PROPERTIES,
        groups: [Table1, OffNominal], integral: Some(ControllerId::DirectAdaptiveIntegral),
        convention: Some("adaptation law (25)-(26) with the printed right-hand sides negated (Lyapunov-consistent); gains start at 0");
    Universal => "universal", Universal, Universal::from_params, universal::PARAMS, universal::PROPERTIES,
        groups: [Table1], integral: None,
        convention: None;
    Pid => "pid", Pid, Pid::from_params, integral::PARAMS_PID, integral::PROPERTIES_PID,
        groups: [Integral], integral: None,
        convention: Some("PD (3) plus −ki·∫(q1 − r) dt; tuning from the tuner");
    LqgFullStateIntegral => "lqg-fsf-i", LqgIntegral, LqgIntegral::full_state,
        lqg_integral::PARAMS_FULL_STATE, lqg_integral::PROPERTIES_FULL_STATE,
        groups: [Integral], integral: None,
        convention: Some("LQR for the plant augmented with ∫(q1 − r) dt (Q = I₃); Kalman filter as in (4)-(7); tuning from the tuner");
    LqgOutputIntegral => "lqg-of-i", LqgIntegral, LqgIntegral::output_feedback,
        lqg_integral::PARAMS_OUTPUT, lqg_integral::PROPERTIES_OUTPUT,
        groups: [Integral], integral: None,
        convention: Some("LQR for the plant augmented with ∫(q1 − r) dt (Q = I₃); Kalman filter as in (4)-(7); tuning from the tuner");
    Saturation3 => "saturation-3", TripleSaturation, TripleSaturation::from_params,
        integral::PARAMS_SATURATION_3, integral::PROPERTIES_SATURATION_3,
        groups: [Integral], integral: None,
        convention: Some("(31) with gains k_z, k_p, k_v on its three levels: with the printed unit gains its linearisation is (s+1)(s²+1), only marginally stable; tuning from the tuner");
    Saturation3AntiWindup => "saturation-3-aw", TripleSaturation, TripleSaturation::with_anti_windup,
        integral::PARAMS_SATURATION_3_AW, integral::PROPERTIES_SATURATION_3_AW,
        groups: [Integral], integral: None,
        convention: Some("(31) as saturation-3, with the integral held (ż = 0) while the outer or middle saturation is active: an anti-windup reading (conditional integration); tuning from the tuner");
    Homogeneous3 => "homogeneous-3", TripleHomogeneous, TripleHomogeneous::from_params,
        integral::PARAMS_HOMOGENEOUS_3, integral::PROPERTIES_HOMOGENEOUS_3,
        groups: [Integral], integral: None,
        convention: Some("(30) on (∫(q1 − r) dt, q1, q2); tuning from the tuner");
    DirectAdaptiveIntegral => "direct-adaptive-i", DirectAdaptiveIntegral, DirectAdaptiveIntegral::from_params,
        integral::PARAMS_ADAPTIVE_I, integral::PROPERTIES_ADAPTIVE_I,
        groups: [Integral], integral: None,
        convention: Some("(32)-(33) with the printed sign of (33) negated, as for (25)-(27); tuning from the tuner");
}

/// The members of each group, in registry order, gathered once from the rows.
static MEMBERS: LazyLock<[Vec<ControllerId>; 3]> = LazyLock::new(|| {
    [Group::Table1, Group::OffNominal, Group::Integral].map(|group| {
        ROWS.iter()
            .filter(|row| row.groups.contains(&group))
            .map(|row| row.id)
            .collect()
    })
});

impl ControllerId {
    /// The law's row of the registry.
    pub fn info(self) -> &'static LawInfo {
        &ROWS[self as usize]
    }

    /// Every row of the registry, in the order of [`ControllerId::ALL`].
    pub fn rows() -> &'static [LawInfo] {
        ROWS
    }

    /// The members of `group`, in registry order.
    pub fn group(group: Group) -> &'static [ControllerId] {
        let index = match group {
            Group::Table1 => 0,
            Group::OffNominal => 1,
            Group::Integral => 2,
        };
        &MEMBERS[index]
    }

    /// The thirteen laws of the paper's Table 1, in its order.
    pub fn table1() -> &'static [ControllerId] {
        Self::group(Group::Table1)
    }

    /// The laws of the off-nominal suites (see [`Group::OffNominal`]).
    pub fn suite() -> &'static [ControllerId] {
        Self::group(Group::OffNominal)
    }

    /// The integral-augmented laws (the paper's "Integral Control").
    pub fn integral() -> &'static [ControllerId] {
        Self::group(Group::Integral)
    }

    /// The tuning parameters with their nominal values and allowed ranges.
    pub fn param_specs(self) -> &'static [ParamSpec] {
        self.info().params
    }

    /// The Table 1 property columns.
    pub fn properties(self) -> Properties {
        self.info().properties
    }

    /// The integral version of this law, if it has one.
    pub fn integral_version(self) -> Option<ControllerId> {
        self.info().integral
    }

    /// How the code reads the paper for this law, where the paper is silent or misprinted.
    pub fn convention(self) -> Option<&'static str> {
        self.info().convention
    }

    /// The nominal (paper) parameters of this law.
    pub fn nominal_params(self) -> Params {
        Params::nominal(self.as_str(), self.param_specs())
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::StateVector;

    #[test]
    fn rows_are_in_id_order_and_ids_round_trip() {
        for (k, row) in ROWS.iter().enumerate() {
            assert_eq!(row.id as usize, k);
            assert_eq!(row.id.as_str().parse::<ControllerId>().unwrap(), row.id);
        }
        assert!("nope".parse::<ControllerId>().is_err());
        assert_eq!(ControllerId::table1().len(), 13);
        // The integral versions are integral laws.
        for row in ROWS {
            if let Some(integral) = row.integral {
                assert!(
                    integral.info().groups.contains(&Group::Integral),
                    "{}",
                    row.id
                );
            }
        }
    }

    struct StateDim;
    impl LawSink for StateDim {
        type Output = usize;
        fn accept<C: Controller + 'static>(self, _: C) -> usize {
            <C::State as StateVector>::DIM
        }
    }

    #[test]
    fn every_law_builds_nominally_with_as_many_states_as_its_order() {
        for &id in ControllerId::ALL {
            let dim = id.construct(&id.nominal_params(), StateDim).unwrap();
            // The open-loop minimum-energy law holds its sample (q10, q20) as a constant state;
            // the paper counts it as zeroth order.
            let expected = match id {
                ControllerId::MinimumEnergyOpenLoop => 2,
                _ => id.properties().order as usize,
            };
            assert_eq!(dim, expected, "{id}");
        }
    }
}
