//! One vocabulary of conditions, below the experiments: what every study, sweep, margin,
//! Monte Carlo, worst case and study file names a condition by.
//!
//! - [`Knob`]: the keys of a condition (`mass`, `delay`, `appendage.k`, …);
//! - [`ConditionSpec`]: a value for some keys, turned into the plant and environment of a
//!   [`Condition`], on the paper's plants or a plant set of one's own;
//! - [`Uncertainty`] and [`Distribution`]: a key whose value is drawn or searched over;
//! - [`TestId`] and [`TESTS`]: the tests, one row each — the key a value sets, the default
//!   grid, the margins ([`MarginRule`]), the column of Table 2, the figure and what a value
//!   changes.

mod condition;
mod key;
mod margin;
mod spec;
mod test_condition;
mod test_rows;
mod uncertain;

pub use condition::Condition;
pub use key::Knob;
pub use margin::{Coordinate, Direction, MarginRule, Reach};
pub use spec::ConditionSpec;
pub use test_condition::TestCondition;
pub use test_rows::{
    Change, GridScale, SignalOptions, Table2Column, TestId, TestSetting, TestSpec,
    QUANTIZATION_ADC_RANGE, SINE_FREQUENCY, TESTS,
};
pub use uncertain::{Distribution, Uncertainty};
