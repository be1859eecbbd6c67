//! The actuator between the controller's command and the plant.
//!
//! The plant's unit saturation `sat_1` of (1) is always on and comes after every other input
//! block.

/// `sat_1(u)`, the unit saturation of (1).
#[inline(always)]
pub fn unit_saturation(u: f64) -> f64 {
    // NaN passes through so a poisoned command is seen as a non-finite (diverged) run.
    if u > 1.0 {
        1.0
    } else if u < -1.0 {
        -1.0
    } else {
        u
    }
}
