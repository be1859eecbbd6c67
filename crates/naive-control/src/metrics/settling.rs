//! Achieved settling time (conventions §1.4).
//!
//! **Definition.** The AST is the time after which `|s| ≤ r` (r = 0.01) holds until the
//! horizon, `s` the plant's settled states (`(q1, q2)` on the paper's plants): the last inward crossing of that circle. The crossing instant is located by linear
//! interpolation of the norm between the two integration points that bracket it; the energy
//! integral is interpolated at the same fraction, so `energy = ∫₀^AST sat(u)² dt` is consistent
//! with the AST. A run that starts inside has AST 0.

/// Tracks the last inward crossing of the settling circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SettlingTracker {
    radius: f64,
    inside: bool,
    entry: Option<(f64, f64)>,
}

impl SettlingTracker {
    /// Start at `t = 0` with settled states `settled` (energy 0).
    pub fn new(radius: f64, settled: &[f64]) -> Self {
        let inside = norm_squared(settled) <= radius * radius;
        SettlingTracker {
            radius,
            inside,
            entry: inside.then_some((0.0, 0.0)),
        }
    }

    /// Feed the step from `(t0, body0, e0)` to `(t1, body1, e1)`.
    #[inline(always)]
    pub fn step(&mut self, t0: f64, body0: &[f64], e0: f64, t1: f64, body1: &[f64], e1: f64) {
        let r2 = self.radius * self.radius;
        let inside = norm_squared(body1) <= r2;
        if inside && !self.inside {
            let r0 = norm_squared(body0).sqrt();
            let r1 = norm_squared(body1).sqrt();
            let frac = ((r0 - self.radius) / (r0 - r1)).clamp(0.0, 1.0);
            self.entry = Some((t0 + frac * (t1 - t0), e0 + frac * (e1 - e0)));
        } else if !inside {
            self.entry = None;
        }
        self.inside = inside;
    }

    /// Whether the last state fed was inside the circle (then [`SettlingTracker::entry`] is
    /// set).
    #[inline(always)]
    pub fn is_inside(&self) -> bool {
        self.inside
    }

    /// `(time, energy)` of the last inward crossing, if the state is inside now.
    pub fn entry(&self) -> Option<(f64, f64)> {
        self.entry
    }
}

/// `|x|²`, summed in the components' order.
#[inline(always)]
pub fn norm_squared(x: &[f64]) -> f64 {
    match x.split_first() {
        None => 0.0,
        Some((first, rest)) => rest.iter().fold(first * first, |sum, v| sum + v * v),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_the_last_inward_crossing() {
        let mut s = SettlingTracker::new(1.0, &[3.0, 0.0]);
        assert_eq!(s.entry(), None);
        s.step(0.0, &[3.0, 0.0], 0.0, 1.0, &[0.0, 0.5], 2.0);
        let (t, e) = s.entry().unwrap();
        assert!((t - 0.8).abs() < 1e-12 && (e - 1.6).abs() < 1e-12);
        s.step(1.0, &[0.0, 0.5], 2.0, 2.0, &[2.0, 0.0], 3.0);
        assert_eq!(s.entry(), None);
        s.step(2.0, &[2.0, 0.0], 3.0, 3.0, &[0.0, 0.0], 4.0);
        let (t, _) = s.entry().unwrap();
        assert!((t - 2.5).abs() < 1e-12);
    }

    #[test]
    fn starting_inside_settles_at_zero() {
        let s = SettlingTracker::new(0.01, &[0.0, 0.001]);
        assert_eq!(s.entry(), Some((0.0, 0.0)));
    }
}
