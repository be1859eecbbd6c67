//! Sensors: what the controller sees of the plant, `y = C x` of (1), and how the world spoils
//! it: a measurement delay ([`DelayLine`]) and white noise ([`NoiseSource`]).
//!
//! A plant's outputs `y = C x` are what is measured ([`crate::plant::Plant::outputs`]: the
//! paper's plants give `y = (q1, q2)`); full-state feedback reads the first two, output
//! feedback the first, and an unread output is handed over as NaN (see
//! [`Measurement`](crate::base::Measurement)).

mod delay;
mod noise;

pub use delay::{point_bytes, DelayLanes, DelayLine, POINT_BYTES};
pub use noise::NoiseSource;

use crate::base::{Lanes, Sensing, StateVector};

/// What a law reading `sensing` is handed of the outputs `y`: every output after the first set
/// to NaN for a position-only law (so a velocity read by mistake poisons the run), the outputs
/// as they are otherwise.
#[inline(always)]
pub fn sensed<Y: StateVector>(sensing: Sensing, mut y: Y) -> Y {
    if sensing == Sensing::Position {
        for value in y.as_mut_slice().iter_mut().skip(1) {
            *value = f64::NAN;
        }
    }
    y
}

/// [`sensed`] for the outputs of `L` lanes held component by component.
#[inline(always)]
pub fn sensed_lanes<const L: usize>(sensing: Sensing, y: &mut [Lanes<L>]) {
    if sensing == Sensing::Position {
        for value in y.iter_mut().skip(1) {
            *value = Lanes([f64::NAN; L]);
        }
    }
}
