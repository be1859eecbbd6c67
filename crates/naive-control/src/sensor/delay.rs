//! Measurement delay `e^{−τs}` (conventions §3.4, test `delay`): a history of the plant's outputs
//! with cubic Hermite interpolation between integration points.
//!
//! The driver pushes `(t, y, ẏ)` at every integration point (the outputs' rates come free from
//! the first RK4 stage, `ẏ = C ẋ`), and every RK4 stage reads `y(t − τ)`. Hermite interpolation with the
//! stored derivatives is third-order accurate, so the delayed loop keeps RK4's convergence as
//! `dt` shrinks (linear interpolation would cap it at second order). Before `t = τ` the
//! controller sees 0. The buffer is sized once per run; the step loop never allocates. It
//! holds only what a read can still ask for: the last delay window, and nothing recorded after
//! `horizon − τ`, which no read before the horizon reaches (see [`DelayLine::capacity_for`]).
//!
//! The runs of a batch share their instants, so [`DelayLanes`] keeps one history for all of
//! them: one time axis, and each point's values for every lane side by side. A read finds its
//! interval and the Hermite weights once and applies them to every lane with the same
//! operations a single run's line ([`DelayLine`], one lane) does.

use crate::base::{Lanes, Real, StateVector};
use std::collections::VecDeque;

struct Point<Y: StateVector, const L: usize> {
    t: f64,
    value: Y::Wide<L>,
    rate: Y::Wide<L>,
}

impl<Y: StateVector, const L: usize> Clone for Point<Y, L> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<Y: StateVector, const L: usize> Copy for Point<Y, L> {}

/// The recent history of a signal `Y` (the plant's outputs) of `L` runs that share their
/// instants, for delayed reads.
#[derive(Clone)]
pub struct DelayLanes<Y: StateVector, const L: usize> {
    delay: f64,
    /// the latest time whose point a read before the horizon can need
    last_needed: f64,
    points: VecDeque<Point<Y, L>>,
}

impl<Y: StateVector, const L: usize> std::fmt::Debug for DelayLanes<Y, L> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DelayLanes")
            .field("delay", &self.delay)
            .field("points", &self.points.len())
            .finish()
    }
}

/// The recent history of one run's signal `Y` (two components unless told), for delayed reads.
#[derive(Debug, Clone)]
pub struct DelayLine<Y: StateVector = [f64; 2]>(DelayLanes<Y, 1>);

/// The bytes one stored point of a two-output signal takes for one run (a batch's lanes share
/// the point's time, so each of them takes less).
pub const POINT_BYTES: usize = std::mem::size_of::<Point<[f64; 2], 1>>();

/// The bytes one stored point of a signal of `outputs` components takes for one run: its time,
/// and a value and a rate per component.
pub const fn point_bytes(outputs: usize) -> usize {
    std::mem::size_of::<f64>() * (1 + 2 * outputs)
}

impl<Y: StateVector, const L: usize> DelayLanes<Y, L> {
    /// A delay `τ > 0` for runs with step `dt` to `horizon`, of a law restarting every
    /// `restart_period` (each restart splits a step, adding a point).
    pub fn new(delay: f64, dt: f64, horizon: f64, restart_period: Option<f64>) -> Self {
        DelayLanes {
            delay,
            last_needed: horizon - delay + dt,
            points: VecDeque::with_capacity(capacity(delay, dt, horizon, restart_period)),
        }
    }

    /// The delay `τ`, s.
    pub fn delay(&self) -> f64 {
        self.delay
    }

    /// Record the lanes' signal and rate at time `t` (times must increase).
    #[inline]
    pub fn push(&mut self, t: f64, value: Y::Wide<L>, rate: Y::Wide<L>) {
        // Keep one point at or before the oldest time still to be read (t − τ minus a step).
        while self.points.len() >= 2 && self.points[1].t <= t - self.delay - 1e-12 {
            self.points.pop_front();
        }
        // A point after `horizon − τ + dt` is never read; one at or just past it is, as the
        // right end of the last interpolation interval.
        if t <= self.last_needed || self.points.back().is_none_or(|p| p.t < self.last_needed) {
            self.points.push_back(Point { t, value, rate });
        }
    }

    /// The lanes' signal at `t − τ` (zero before the signal's first point).
    #[inline]
    pub fn delayed(&self, t: f64) -> Y::Wide<L> {
        let zero = Y::wide_zero::<L>();
        let s = t - self.delay;
        let Some(first) = self.points.front() else {
            return zero;
        };
        if s < first.t {
            return zero;
        }
        // The read time is close to the front: walk forward from it.
        let mut i = 0;
        while i + 1 < self.points.len() && self.points[i + 1].t < s {
            i += 1;
        }
        let a = &self.points[i];
        let Some(b) = self.points.get(i + 1) else {
            return a.value;
        };
        let h = b.t - a.t;
        if h <= 0.0 {
            return b.value;
        }
        let x = ((s - a.t) / h).clamp(0.0, 1.0);
        let (x2, x3) = (x * x, x * x * x);
        let h00 = Lanes::splat(2.0 * x3 - 3.0 * x2 + 1.0);
        let h10 = Lanes::splat((x3 - 2.0 * x2 + x) * h);
        let h01 = Lanes::splat(-2.0 * x3 + 3.0 * x2);
        let h11 = Lanes::splat((x3 - x2) * h);
        let mut out = Y::wide_zero::<L>();
        let (a_value, a_rate) = (Y::components(&a.value), Y::components(&a.rate));
        let (b_value, b_rate) = (Y::components(&b.value), Y::components(&b.rate));
        for (k, out) in Y::components_mut(&mut out).iter_mut().enumerate() {
            *out = h00 * a_value[k] + h10 * a_rate[k] + h01 * b_value[k] + h11 * b_rate[k];
        }
        out
    }

    /// Number of stored points (for tests of the no-growth property).
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether nothing is stored yet.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The buffer's capacity (fixed for the run).
    pub fn capacity(&self) -> usize {
        self.points.capacity()
    }
}

/// One value as one lane.
fn one_lane<Y: StateVector>(value: &Y) -> Y::Wide<1> {
    let mut out = Y::wide_zero::<1>();
    Y::set_lane(&mut out, 0, value);
    out
}

impl DelayLine {
    /// The points a run holds at most: one delay window of steps and restart instants (or,
    /// when the delay is more than half the horizon, those up to `horizon − τ`, after which
    /// nothing is recorded), and a small margin.
    pub fn capacity_for(delay: f64, dt: f64, horizon: f64, restart_period: Option<f64>) -> usize {
        capacity(delay, dt, horizon, restart_period)
    }
}

/// See [`DelayLine::capacity_for`].
fn capacity(delay: f64, dt: f64, horizon: f64, restart_period: Option<f64>) -> usize {
    let window = delay.min(horizon - delay).max(0.0);
    let restarts = restart_period.map_or(0.0, |p| (window / p).ceil() + 1.0);
    ((window / dt).ceil() + restarts) as usize + 8
}

impl<Y: StateVector> DelayLine<Y> {
    /// A delay `τ > 0` for a run with step `dt` to `horizon`, of a law restarting every
    /// `restart_period` (each restart splits a step, adding a point).
    pub fn new(delay: f64, dt: f64, horizon: f64, restart_period: Option<f64>) -> Self {
        DelayLine(DelayLanes::new(delay, dt, horizon, restart_period))
    }

    /// The delay `τ`, s.
    pub fn delay(&self) -> f64 {
        self.0.delay()
    }

    /// Record the signal and its rate at time `t` (times must increase).
    #[inline]
    pub fn push(&mut self, t: f64, value: Y, rate: Y) {
        self.0.push(t, one_lane(&value), one_lane(&rate));
    }

    /// The signal at `t − τ` (zero before the signal's first point).
    #[inline]
    pub fn delayed(&self, t: f64) -> Y {
        Y::lane(&self.0.delayed(t), 0)
    }

    /// Number of stored points (for tests of the no-growth property).
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether nothing is stored yet.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The buffer's capacity (fixed for the run).
    pub fn capacity(&self) -> usize {
        self.0.capacity()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_zero_before_the_delay_and_interpolates_cubics_exactly() {
        let (tau, dt) = (0.25, 0.01);
        let mut line = DelayLine::<[f64; 2]>::new(tau, dt, 100.0, None);
        let f = |t: f64| [t * t * t - t, 2.0 - t * t];
        let df = |t: f64| [3.0 * t * t - 1.0, -2.0 * t];
        let capacity = line.capacity();
        for n in 0..400 {
            let t = n as f64 * dt;
            line.push(t, f(t), df(t));
            let read = t + 0.37 * dt;
            let v = line.delayed(read);
            if read - tau < 0.0 {
                assert_eq!(v, [0.0, 0.0]);
            } else if read - tau <= t {
                let exact = f(read - tau);
                assert!(
                    (v[0] - exact[0]).abs() < 1e-12 && (v[1] - exact[1]).abs() < 1e-12,
                    "{t}"
                );
            }
        }
        assert!(line.len() <= (tau / dt) as usize + 3);
        assert_eq!(line.capacity(), capacity, "the buffer must not grow");
    }

    /// A line stops recording after `horizon − τ`, and reads up to the horizon are the same as
    /// from a line that kept everything.
    #[test]
    fn a_long_delay_holds_only_what_reads_reach() {
        let (tau, dt, horizon) = (7.5, 0.01, 10.0);
        let mut short = DelayLine::<[f64; 2]>::new(tau, dt, horizon, None);
        let mut full = DelayLine::<[f64; 2]>::new(tau, dt, 1e9, None);
        assert!(short.capacity() < 260 + 16, "{}", short.capacity());
        let f = |t: f64| [t.sin(), t.cos()];
        let df = |t: f64| [t.cos(), -t.sin()];
        let capacity = short.capacity();
        for n in 0..=1000 {
            let t = n as f64 * dt;
            short.push(t, f(t), df(t));
            full.push(t, f(t), df(t));
            for read in [t, t + 0.5 * dt] {
                if read <= horizon {
                    assert_eq!(short.delayed(read), full.delayed(read), "{read}");
                }
            }
        }
        assert_eq!(short.capacity(), capacity, "the buffer must not grow");
        assert_eq!(
            DelayLine::capacity_for(horizon, dt, horizon, None),
            8,
            "a delay as long as the horizon reads nothing"
        );
    }

    /// Lanes pushed side by side read, lane by lane, the bits of one line per run.
    #[test]
    fn lanes_read_what_one_line_per_run_reads() {
        let (tau, dt) = (0.13, 0.01);
        let mut lanes = DelayLanes::<[f64; 2], 3>::new(tau, dt, 5.0, Some(0.7));
        let mut single: Vec<DelayLine> = (0..3)
            .map(|_| DelayLine::new(tau, dt, 5.0, Some(0.7)))
            .collect();
        let f = |l: usize, t: f64| [(t * (l as f64 + 1.0)).sin(), t.cos() - l as f64];
        let df = |l: usize, t: f64| [(l as f64 + 1.0) * (t * (l as f64 + 1.0)).cos(), -t.sin()];
        for n in 0..500 {
            // a restart instant inside every seventieth interval, as the driver's steps have
            let t = if n % 70 == 35 {
                (n as f64 - 0.4) * dt
            } else {
                n as f64 * dt
            };
            let value: [Lanes<3>; 2] =
                std::array::from_fn(|k| Lanes(std::array::from_fn(|l| f(l, t)[k])));
            let rate: [Lanes<3>; 2] =
                std::array::from_fn(|k| Lanes(std::array::from_fn(|l| df(l, t)[k])));
            lanes.push(t, value, rate);
            for (l, line) in single.iter_mut().enumerate() {
                line.push(t, f(l, t), df(l, t));
            }
            for read in [t, t + 0.5 * dt, t + dt] {
                let together = lanes.delayed(read);
                for (l, line) in single.iter().enumerate() {
                    let alone = line.delayed(read);
                    assert_eq!(
                        [together[0].0[l].to_bits(), together[1].0[l].to_bits()],
                        [alone[0].to_bits(), alone[1].to_bits()],
                        "lane {l} at {read}"
                    );
                }
            }
        }
    }
}
