//! Robustness beyond the paper's one-at-a-time grids (conventions §8): how far each
//! uncertainty may go before a controller stops settling every initial condition.
//!
//! - [`margins`]: the boundary of the settling region of each one-parameter stabilization
//!   test, by bracketing from the nominal and bisecting, with a grid check that the region is
//!   an interval;
//! - [`key_margins`]: the same search over any numeric condition key (a plant's matrix
//!   entry, the delay, the mass, …), down and up from its nominal value;
//! - [`montecarlo`]: several uncertainties at once, sampled by Latin hypercube, with the
//!   probability that every initial condition settles and the NAST's quantiles;
//! - [`parts`]: what `merge` checks of a sharded run's parts (digests, coverage, each line);
//! - [`UncertainStudy`]: the study a Monte Carlo samples and a worst case searches;
//! - [`worst_case`]: the point of an uncertainty box where a controller settles slowest or
//!   fails, by the tuner's search turned around, simulated again.

pub mod key_margins;
pub mod margins;
pub mod montecarlo;
pub mod parts;
mod uncertain_study;
pub mod worst_case;

pub use key_margins::{
    find_key_margins_until, nominal_of, KeyMargins, KeyMarginsResult, KeySide, RunLimits,
};
pub use margins::{
    find_margin, find_margins, margin_sides, margins_work, sides_of, Bound, ControllerMargins,
    Margin, MarginSetting, MarginSide, MarginsResult, Tolerance,
};
pub use uncertain_study::UncertainStudy;
pub use worst_case::{ControllerWorst, WorstCaseResult, WorstCaseSearch, WorstCaseSettings};
