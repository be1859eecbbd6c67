//! What the benchmarks share: wall-time measurements taken outside criterion, for the figures
//! each group prints beside criterion's report.

#![allow(dead_code)] // each benchmark uses what it needs of these

use std::hint::black_box;
use std::time::{Duration, Instant};

/// The wall time of `f`, best of `passes` (after one untimed warm-up pass).
pub fn best_of<T>(passes: usize, mut f: impl FnMut() -> T) -> Duration {
    black_box(f());
    (0..passes)
        .map(|_| time(&mut f))
        .min()
        .expect("at least one pass")
}

/// The wall times of `a` and `b`, each the best of `passes` taken in turn (a pass of `a`, a
/// pass of `b`, …, after one untimed warm-up pass of each), so that a change of the machine's
/// load during the measurement weighs on both alike and their ratio stays fair.
pub fn best_of_pair<T, U>(
    passes: usize,
    mut a: impl FnMut() -> T,
    mut b: impl FnMut() -> U,
) -> (Duration, Duration) {
    black_box(a());
    black_box(b());
    let (mut best_a, mut best_b) = (Duration::MAX, Duration::MAX);
    for _ in 0..passes {
        best_a = best_a.min(time(&mut a));
        best_b = best_b.min(time(&mut b));
    }
    (best_a, best_b)
}

fn time<T>(f: &mut impl FnMut() -> T) -> Duration {
    let start = Instant::now();
    black_box(f());
    start.elapsed()
}
