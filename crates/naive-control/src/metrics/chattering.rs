//! Chattering (conventions §1.7): the number of sign changes of the applied input per second
//! after the first second.
//!
//! **Definition.** The applied input is sampled at every integration point (the first RK4
//! stage). A sign change is counted when the input, having been at least [`CHATTER_DEADBAND`]
//! on one side of zero, next reaches at least that far on the other side; samples inside the
//! band are skipped, so the round-off-level sign flips of a law resting at the origin
//! (amplitudes of 1e-12 and below) are not chattering. The rate is the count divided by the time
//! from 1 s to the end of the run. A smooth law decaying to the origin changes sign a few times per
//! oscillation period (well under 1 /s for the laws here); a discontinuous law on a sliding
//! surface changes sign at nearly every step. A run is flagged as chattering above
//! [`CHATTER_FLAG_PER_SECOND`].

/// The rate (sign changes per second) above which a run is flagged as chattering.
///
/// Ten per second is an order of magnitude above the fastest smooth oscillation of the nominal
/// closed loops (a period of a few seconds) and far below the hundreds per second of a law
/// switching at the integration step.
pub const CHATTER_FLAG_PER_SECOND: f64 = 10.0;

/// Half-width of the band around zero inside which the applied input's sign is ignored:
/// 0.1 % of the unit saturation level.
pub const CHATTER_DEADBAND: f64 = 1e-3;

/// Counts sign changes of a sampled signal after a start time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChatterCounter {
    from: f64,
    last_sign: f64,
    changes: u64,
}

impl ChatterCounter {
    /// Count from time `from` (s).
    pub fn new(from: f64) -> Self {
        ChatterCounter {
            from,
            last_sign: 0.0,
            changes: 0,
        }
    }

    /// Feed the sample `u` at time `t`.
    #[inline(always)]
    pub fn sample(&mut self, t: f64, u: f64) {
        if t < self.from || u.abs() < CHATTER_DEADBAND {
            return;
        }
        let s = if u > 0.0 { 1.0 } else { -1.0 };
        if self.last_sign != 0.0 && s != self.last_sign {
            self.changes += 1;
        }
        self.last_sign = s;
    }

    /// Sign changes per second over `[from, t_end]` (0 for a run no longer than `from`).
    pub fn rate(&self, t_end: f64) -> f64 {
        if t_end > self.from {
            self.changes as f64 / (t_end - self.from)
        } else {
            0.0
        }
    }
}

/// [`ChatterCounter`]s of `L` lanes side by side, fed the lanes' samples at one instant at a
/// time, each lane only while it is active: lane `l` counts exactly what a [`ChatterCounter`]
/// fed the same samples counts.
#[derive(Debug, Clone, Copy)]
pub struct ChatterLanes<const L: usize> {
    from: f64,
    last_sign: [f64; L],
    changes: [u64; L],
}

impl<const L: usize> ChatterLanes<L> {
    /// Count from time `from` (s) in every lane.
    pub fn new(from: f64) -> Self {
        ChatterLanes {
            from,
            last_sign: [0.0; L],
            changes: [0; L],
        }
    }

    /// Feed the samples `u` at time `t` to the lanes where `active` is set.
    #[inline(always)]
    pub fn sample(&mut self, t: f64, u: &[f64; L], active: &[bool; L]) {
        if t < self.from {
            return;
        }
        for l in 0..L {
            // Not `|u| ≥ band`: the single counter skips `|u| < band`, so NaN is counted.
            let in_band = u[l].abs() < CHATTER_DEADBAND;
            let counted = active[l] && !in_band;
            let s = if u[l] > 0.0 { 1.0 } else { -1.0 };
            let last = self.last_sign[l];
            self.changes[l] += u64::from(counted && last != 0.0 && s != last);
            self.last_sign[l] = if counted { s } else { last };
        }
    }

    /// Lane `l`'s counter.
    pub fn lane(&self, l: usize) -> ChatterCounter {
        ChatterCounter {
            from: self.from,
            last_sign: self.last_sign[l],
            changes: self.changes[l],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_changes_after_the_start_and_skips_zeros() {
        let mut c = ChatterCounter::new(1.0);
        c.sample(0.5, 1.0);
        c.sample(0.9, -1.0); // before the start: ignored
        c.sample(1.0, 1.0);
        c.sample(1.5, 0.0);
        c.sample(1.7, -1e-9); // inside the dead band: ignored
        c.sample(2.0, -1.0);
        c.sample(2.5, -0.5);
        c.sample(3.0, 0.5);
        assert_eq!(c.rate(3.0), 1.0);
        assert_eq!(ChatterCounter::new(1.0).rate(0.5), 0.0);
    }

    #[test]
    fn lanes_count_as_single_counters_while_active() {
        let samples = [
            (0.5, [1.0, -1.0, 1.0]),
            (1.0, [1.0, f64::NAN, -1.0]),
            (1.5, [-1.0, 1.0, 1e-9]),
            (2.0, [1.0, -0.5, 1.0]),
            (2.5, [-1.0, 0.5, -1.0]),
        ];
        let mut lanes = ChatterLanes::<3>::new(1.0);
        let mut single = [ChatterCounter::new(1.0); 3];
        for (t, u) in samples {
            // the last lane stops after t = 2
            let active = [true, true, t <= 2.0];
            lanes.sample(t, &u, &active);
            for l in 0..3 {
                if active[l] {
                    single[l].sample(t, u[l]);
                }
            }
        }
        for (l, counter) in single.iter().enumerate() {
            assert_eq!(lanes.lane(l), *counter, "lane {l}");
        }
        assert_eq!(lanes.lane(0).rate(2.5), 3.0 / 1.5);
    }
}
