//! The controller as it is deployed: sampled at `t_k = φ + k·Ts` (with seeded jitter), its
//! command computed `δ` late and held until the next one applies (conventions §3.11).
//!
//! [`Sampling`] is the condition; [`Schedule`] the instants of one batch of runs, which share
//! them (the jitter is drawn from the condition's seed alone, so every run of a condition, on
//! any thread, sees the same instants). The clock lands on every instant the schedule gives,
//! as it lands on the laws' restarts; the stepper takes the sample and applies the commands
//! there ([`Due`]).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// How far a sample instant may be moved by jitter, as a share of the period: less than half,
/// so the samples keep their order and a command computed `δ ≤ Ts` late always applies before
/// the one after the next sample is computed.
pub const JITTER_BOUND: f64 = 0.49;

/// The stream of a jitter seed's generator (a run's measurement noise uses the stream of its
/// index, so the jitter never shares a stream with a run's noise of the same seed).
const JITTER_STREAM: u64 = u64::MAX;

/// Sampled-data execution of the controller (conventions §3.11).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// the sample period `Ts`, s (at least the step `dt`)
    pub period: f64,
    /// the first sample's instant `φ`, in `[0, Ts)` s (default 0); the hold outputs 0 before
    pub phase: f64,
    /// the computation delay `δ` in `[0, Ts]` s: the command computed from the sample at
    /// `t_k` applies from `t_k + δ` (default 0)
    pub computation_delay: f64,
    /// random displacement of the sample instants, if any
    pub jitter: Option<Jitter>,
}

/// Jitter of the sample instants: sample `k ≥ 1` is taken at `φ + k·Ts + e_k`, `e_k` drawn
/// from `N(0, σ²)` and clamped to `±`[`JITTER_BOUND`]`·Ts`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jitter {
    /// the standard deviation `σ`, s
    pub sigma: f64,
    /// the seed of the displacements
    pub seed: u64,
}

impl Sampling {
    /// Sampling every `period` seconds from `t = 0`, the command applied at once.
    pub fn every(period: f64) -> Sampling {
        Sampling {
            period,
            phase: 0.0,
            computation_delay: 0.0,
            jitter: None,
        }
    }
}

/// What falls due at an instant of the schedule, in the order the stepper does it: the sample
/// is taken (and its command queued), then `applies` queued commands apply, the last of them
/// held from now on.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Due {
    pub(super) sample: bool,
    pub(super) applies: u8,
}

/// The most commands computed and not yet applied: see [`JITTER_BOUND`].
pub(super) const QUEUE: usize = 2;

/// The sample and application instants of one batch, handed out in order.
pub(super) struct Schedule {
    sampling: Sampling,
    /// the index of the next sample, and its instant
    next: u64,
    next_sample: f64,
    /// when the queued commands apply, oldest first (`pending` of them)
    applies: [f64; QUEUE],
    pending: usize,
    jitter: Option<(ChaCha8Rng, Normal<f64>)>,
}

impl Schedule {
    /// The schedule of `sampling` from `t = 0` (the condition has checked its values).
    pub(super) fn new(sampling: &Sampling) -> Self {
        let jitter = sampling.jitter.and_then(|j| {
            let normal = Normal::new(0.0, j.sigma).ok()?;
            let mut rng = ChaCha8Rng::seed_from_u64(j.seed);
            rng.set_stream(JITTER_STREAM);
            Some((rng, normal))
        });
        Schedule {
            sampling: *sampling,
            next: 0,
            next_sample: sampling.phase,
            applies: [f64::INFINITY; QUEUE],
            pending: 0,
            jitter,
        }
    }

    /// The next instant the schedule has: the next sample's or a queued command's.
    #[inline(always)]
    pub(super) fn next_instant(&self) -> f64 {
        let apply = if self.pending > 0 {
            self.applies[0]
        } else {
            f64::INFINITY
        };
        self.next_sample.min(apply)
    }

    /// Take what falls due at `t` (instants within `same_instant` of it are `t`'s), and move on.
    #[inline(always)]
    pub(super) fn take(&mut self, t: f64, same_instant: f64) -> Due {
        let mut due = Due::default();
        if self.next_sample <= t + same_instant {
            due.sample = true;
            if self.pending < QUEUE {
                self.applies[self.pending] = self.next_sample + self.sampling.computation_delay;
                self.pending += 1;
            }
            self.next += 1;
            self.next_sample = self.instant(self.next);
        }
        while self.pending > 0 && self.applies[0] <= t + same_instant {
            self.applies.rotate_left(1);
            self.applies[QUEUE - 1] = f64::INFINITY;
            self.pending -= 1;
            due.applies += 1;
        }
        due
    }

    /// The instant of sample `k ≥ 1`, drawing its jitter.
    fn instant(&mut self, k: u64) -> f64 {
        let Sampling { period, phase, .. } = self.sampling;
        let nominal = phase + k as f64 * period;
        match self.jitter.as_mut() {
            Some((rng, normal)) => {
                let bound = JITTER_BOUND * period;
                nominal + normal.sample(rng).clamp(-bound, bound)
            }
            None => nominal,
        }
    }
}

/// The commands computed and not yet applied of `L` lanes, in the schedule's order.
pub(super) struct CommandQueue<const L: usize> {
    queued: [crate::base::Lanes<L>; QUEUE],
    len: usize,
}

impl<const L: usize> CommandQueue<L> {
    /// Empty.
    pub(super) fn new() -> Self {
        CommandQueue {
            queued: [crate::base::Lanes([0.0; L]); QUEUE],
            len: 0,
        }
    }

    /// Queue the lanes' commands (the schedule never queues more than [`QUEUE`]).
    #[inline(always)]
    pub(super) fn push(&mut self, commands: crate::base::Lanes<L>) {
        if self.len < QUEUE {
            self.queued[self.len] = commands;
            self.len += 1;
        }
    }

    /// The oldest queued commands, taken off the queue.
    #[inline(always)]
    pub(super) fn pop(&mut self) -> Option<crate::base::Lanes<L>> {
        if self.len == 0 {
            return None;
        }
        let first = self.queued[0];
        self.queued.rotate_left(1);
        self.len -= 1;
        Some(first)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn instants(sampling: &Sampling, until: f64) -> Vec<(f64, Due)> {
        let mut schedule = Schedule::new(sampling);
        let mut out = Vec::new();
        let mut t = 0.0;
        while t <= until {
            let due = schedule.take(t, 1e-12);
            if due != Due::default() {
                out.push((t, due));
            }
            t = schedule.next_instant();
        }
        out
    }

    #[test]
    fn samples_fall_on_the_period_and_apply_delta_later() {
        let s = Sampling {
            computation_delay: 0.03,
            ..Sampling::every(0.1)
        };
        let got = instants(&s, 0.25);
        let expect = [
            (0.0, true, 0),
            (0.03, false, 1),
            (0.1, true, 0),
            (0.13, false, 1),
            (0.2, true, 0),
            (0.23, false, 1),
        ];
        assert_eq!(got.len(), expect.len(), "{got:?}");
        for ((t, due), (te, sample, applies)) in got.iter().zip(expect) {
            assert!((t - te).abs() < 1e-15, "{t} {te}");
            assert_eq!((due.sample, due.applies), (sample, applies));
        }
    }

    #[test]
    fn a_delay_of_a_whole_period_applies_as_the_next_sample_is_taken() {
        let s = Sampling {
            computation_delay: 0.1,
            phase: 0.05,
            ..Sampling::every(0.1)
        };
        let got = instants(&s, 0.36);
        let flags: Vec<(bool, u8)> = got.iter().map(|(_, d)| (d.sample, d.applies)).collect();
        assert_eq!(flags, [(true, 0), (true, 1), (true, 1), (true, 1)]);
        assert!((got[0].0 - 0.05).abs() < 1e-15);
    }

    #[test]
    fn no_delay_applies_at_the_sample() {
        let got = instants(&Sampling::every(0.5), 1.2);
        let flags: Vec<(bool, u8)> = got.iter().map(|(_, d)| (d.sample, d.applies)).collect();
        assert_eq!(flags, [(true, 1); 3]);
    }

    #[test]
    fn jitter_is_seeded_bounded_and_ordered() {
        let jittered = |seed| Sampling {
            jitter: Some(Jitter { sigma: 0.05, seed }),
            computation_delay: 0.1,
            ..Sampling::every(0.1)
        };
        let a = instants(&jittered(7), 50.0);
        let b = instants(&jittered(7), 50.0);
        let c = instants(&jittered(8), 50.0);
        assert_eq!(a, b);
        assert_ne!(a, c);
        let samples: Vec<f64> = a
            .iter()
            .filter(|(_, d)| d.sample)
            .map(|(t, _)| *t)
            .collect();
        assert_eq!(samples[0], 0.0);
        for (k, pair) in samples.windows(2).enumerate() {
            assert!(pair[1] > pair[0]);
            let nominal = (k + 1) as f64 * 0.1;
            assert!((pair[1] - nominal).abs() <= JITTER_BOUND * 0.1 + 1e-12);
        }
        // every computed command applies, in order, one per sample
        let applied: u32 = a.iter().map(|(_, d)| u32::from(d.applies)).sum();
        assert!(applied as usize >= samples.len() - 2);
    }
}
