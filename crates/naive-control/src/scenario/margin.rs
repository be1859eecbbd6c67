//! What a stabilization test's margin is (conventions §8.1): the side searched, the search
//! coordinate and where the search looks. The search itself is the robustness module's.

use serde::{Deserialize, Serialize};

/// How a side's search coordinate `s ≥ 0` maps to the parameter (`s = 0` is the nominal).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Coordinate {
    /// the parameter is `±s` (nominal 0: delay, noise, backlash, dead zone, poles)
    Linear,
    /// the parameter is `exp(±s)` (nominal 1: the mass)
    Log,
    /// the parameter is `1/s` (nominal infinite: the rate limit, the appendage's stiffness)
    Inverse,
    /// the parameter is a whole number of bits `b`, `s = 2^−b` (nominal infinite: no
    /// converter), so that doubling `s` takes one bit away; a probe is the nearest whole
    /// number of bits
    Bits,
}

/// Which way a side moves the parameter from its nominal value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// towards smaller values
    Down,
    /// towards larger values
    Up,
}

/// A value a margin's search probes first or farthest, fixed or set by the runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reach {
    /// this value
    Fixed(f64),
    /// the step `dt` (the sample period: no shorter period can be simulated)
    Step,
    /// a quarter of the horizon, at most `at_most` (the delay: a longer delay than that leaves
    /// too little of the run to settle in)
    QuarterHorizon {
        /// the farthest value whatever the horizon
        at_most: f64,
    },
}

impl Reach {
    /// The value for runs of step `dt` and horizon `horizon`.
    ///
    /// ```
    /// use naive_control::scenario::Reach;
    /// assert_eq!(Reach::Step.at(1e-3, 200.0), 1e-3);
    /// assert_eq!(Reach::QuarterHorizon { at_most: 10.0 }.at(1e-3, 20.0), 5.0);
    /// ```
    pub fn at(self, dt: f64, horizon: f64) -> f64 {
        match self {
            Reach::Fixed(value) => value,
            Reach::Step => dt,
            Reach::QuarterHorizon { at_most } => (horizon / 4.0).min(at_most),
        }
    }
}

/// One side of a test's margin: its short name in tables, the way it moves the parameter, the
/// search coordinate, the first value probed and how far the search goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginRule {
    /// the margin's short name in tables (`m_lo`, `τ*`, …)
    pub label: &'static str,
    /// which way the parameter moves
    pub direction: Direction,
    /// how the search coordinate maps to the parameter
    pub coordinate: Coordinate,
    /// the first value probed
    pub first: Reach,
    /// the farthest value probed
    pub farthest: Reach,
}
