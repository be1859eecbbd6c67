//! Robustness beyond the paper's one-at-a-time grids (conventions §8): how far each
//! uncertainty may go before a controller stops settling every initial condition.
//!
//! - [`margins`]: the boundary of the settling region of each one-parameter stabilization
//!   test, by bracketing from the nominal and bisecting, with a grid check that the region is
//!   an interval;
//! - [`montecarlo`]: several uncertainties at once, sampled by Latin hypercube, with the
//!   probability that every initial condition settles and the NAST's quantiles;
//! - [`parts`]: what `merge` checks of a sharded run's parts (digests, coverage, each line);
//! - [`UncertainStudy`]: the study a Monte Carlo samples and a worst case searches;
//! - [`worst_case`]: the point of an uncertainty box where a controller settles slowest or
//!   fails, by the tuner's search turned around, simulated again.

pub mod margins;
pub mod montecarlo;
pub mod parts;
mod uncertain_study;
pub mod worst_case;

pub use margins::{
    find_margin, find_margins, margin_sides, margins_work, sides_of, Bound, ControllerMargins,
    Margin, MarginSetting, MarginSide, MarginsResult, Tolerance,
};
pub use uncertain_study::UncertainStudy;
pub use worst_case::{ControllerWorst, WorstCaseResult, WorstCaseSearch, WorstCaseSettings};
