//! Sensors: what the controller sees of the plant, `y = C x` of (1), and how the world spoils
//! it: a measurement delay ([`DelayLine`]) and white noise ([`NoiseSource`]).
//!
//! Full-state feedback measures `y = (q1, q2)`, output feedback `y = q1`; an unmeasured
//! velocity is handed over as NaN (see [`Measurement`]).

mod delay;
mod noise;

pub use delay::{DelayLanes, DelayLine, POINT_BYTES};
pub use noise::NoiseSource;

use crate::base::{Measurement, Sensing};

/// The ideal measurement of the body's `(q1, q2)` for a law that senses `sensing`.
#[inline(always)]
pub fn measure(sensing: Sensing, body: [f64; 2]) -> Measurement {
    match sensing {
        Sensing::FullState => Measurement {
            q1: body[0],
            q2: body[1],
        },
        Sensing::Position => Measurement {
            q1: body[0],
            q2: f64::NAN,
        },
    }
}
