//! Metrics computed while a run is integrated: settling (AST), energy, peak input, chattering;
//! and, from a recorded step response, python-control's `step_info` figures.
//!
//! They are fed one integration step at a time by the driver and keep O(1) state, so a run
//! needs no trajectory storage. Study-level metrics (NAST, maximum energy) are in
//! [`crate::experiment`].

mod chattering;
mod settling;
mod step_info;

pub use chattering::{ChatterCounter, ChatterLanes, CHATTER_DEADBAND, CHATTER_FLAG_PER_SECOND};
pub use settling::{norm_squared, SettlingTracker};
pub use step_info::{step_info, StepInfo};
