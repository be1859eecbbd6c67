//! Robustness beyond the paper's one-at-a-time grids (conventions §8): how far each
//! uncertainty may go before a controller stops settling every initial condition.
//!
//! - [`margins`]: the boundary of the settling region of each one-parameter stabilization
//!   test, by bracketing from the nominal and bisecting, with a grid check that the region is
//!   an interval.

pub mod margins;

pub use margins::{
    find_margin, find_margins, margin_sides, margins_work, sides_of, Bound, ControllerMargins,
    Margin, MarginSetting, MarginSide, MarginsResult, Tolerance,
};
