//! The derivative-free search behind the tuner: a particle swarm over the whole unit box, then
//! a Nelder–Mead polish from the best point found (both from `argmin`).
//!
//! The objective (a worst-case settling time) is a maximum of piecewise-smooth functions with
//! jumps where a run stops settling, so gradients are useless; a swarm finds the right basin
//! and the simplex walks down its kinks. The search is deterministic for a seed: the swarm's
//! random numbers come from a seeded `ChaCha8` stream, its particles are evaluated in parallel
//! but their costs come back in order, the polish evaluates one point at a time, and the best
//! point is chosen by value with ties broken by position, never by which thread finished first.

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The cost given to points the search may not evaluate (budget spent) or that are not
/// numbers: worse than any real value.
pub const UNUSABLE: f64 = 1e9;

/// Settings of one search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchSettings {
    /// the largest number of objective evaluations
    pub budget: usize,
    /// seed of the swarm's random numbers
    pub seed: u64,
    /// share of the budget spent by the swarm; the polish gets the rest (default: `0.6`)
    pub global_share: f64,
}

impl SearchSettings {
    /// `budget` evaluations, seed `seed`, the default split.
    pub fn new(budget: usize, seed: u64) -> Self {
        SearchSettings {
            budget,
            seed,
            global_share: 0.6,
        }
    }
}

/// What a search found.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchOutcome {
    /// the best point, in the unit box
    pub best: Vec<f64>,
    /// its objective value
    pub value: f64,
    /// how many times the objective was evaluated
    pub evaluations: usize,
}

/// The smallest number of evaluations a search needs: a swarm of four for one generation plus
/// its first step, and a simplex.
pub fn minimum_budget(dimension: usize) -> usize {
    8 + 2 * (dimension + 1)
}

/// The objective as argmin sees it: counts evaluations, keeps the best point, and refuses to
/// evaluate past the budget.
struct Tracked<'a> {
    objective: &'a (dyn Fn(&[f64]) -> f64 + Sync),
    on_evaluation: &'a (dyn Fn() + Sync),
    budget: usize,
    /// whether the budget is enforced point by point (the polish, which is sequential)
    enforce: bool,
    evaluations: AtomicUsize,
    best: Mutex<Option<(f64, Vec<f64>)>>,
}

impl Tracked<'_> {
    fn evaluate(&self, z: &[f64]) -> f64 {
        let z: Vec<f64> = z.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        if self.enforce && self.evaluations.load(Ordering::SeqCst) >= self.budget {
            return UNUSABLE;
        }
        self.evaluations.fetch_add(1, Ordering::SeqCst);
        let value = (self.objective)(&z);
        let value = if value.is_nan() { UNUSABLE } else { value };
        (self.on_evaluation)();
        let mut best = self.best.lock().unwrap_or_else(|e| e.into_inner());
        let better = match best.as_ref() {
            None => true,
            Some((v, b)) => value < *v || (value == *v && z.as_slice() < b.as_slice()),
        };
        if better {
            *best = Some((value, z));
        }
        value
    }
}

/// argmin takes its problem by value; this lends it the tracker.
struct Lent<'a, 'b>(&'a Tracked<'b>);

impl CostFunction for Lent<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, ArgminError> {
        Ok(self.0.evaluate(z))
    }
}

/// Minimise `objective` over the unit box `[0, 1]^dimension`, starting the polish from the
/// better of the swarm's best and `start` (evaluated first, if given). `on_evaluation` is
/// called after every evaluation (progress).
pub fn minimise(
    objective: &(dyn Fn(&[f64]) -> f64 + Sync),
    dimension: usize,
    start: Option<&[f64]>,
    settings: &SearchSettings,
    on_evaluation: &(dyn Fn() + Sync),
) -> SearchOutcome {
    let starts: Vec<Vec<f64>> = start.map(<[f64]>::to_vec).into_iter().collect();
    minimise_from(objective, dimension, &starts, settings, on_evaluation)
}

/// [`minimise`] with several starting points, evaluated first (in parallel) and counted in
/// the budget: the polish starts from the best of them and the swarm's. The swarm's share is
/// of the whole budget, capped by what the starts leave.
pub fn minimise_from(
    objective: &(dyn Fn(&[f64]) -> f64 + Sync),
    dimension: usize,
    starts: &[Vec<f64>],
    settings: &SearchSettings,
    on_evaluation: &(dyn Fn() + Sync),
) -> SearchOutcome {
    use rayon::prelude::*;
    let mut tracked = Tracked {
        objective,
        on_evaluation,
        budget: settings.budget,
        enforce: false,
        evaluations: AtomicUsize::new(0),
        best: Mutex::new(None),
    };
    let starts = &starts[..starts.len().min(settings.budget)];
    starts.par_iter().for_each(|start| {
        tracked.evaluate(start);
    });

    // Global phase: `particles · (generations + 1)` evaluations, fixed in advance so that the
    // parallel swarm never races the budget.
    let global_budget = ((settings.budget as f64 * settings.global_share) as usize)
        .min(settings.budget.saturating_sub(starts.len()))
        .max(8);
    let particles = (8 + 4 * dimension).min(global_budget / 2).max(4);
    let generations = (global_budget / particles).saturating_sub(1).max(1);
    let swarm = ParticleSwarm::new((vec![0.0; dimension], vec![1.0; dimension]), particles)
        .with_rng_generator(ChaCha8Rng::seed_from_u64(settings.seed));
    let swarm_best = Executor::new(Lent(&tracked), swarm)
        .configure(|state| state.max_iters(generations as u64))
        .run()
        .ok()
        .and_then(|r| r.state().get_best_param().map(|p| p.position.clone()));

    // Local phase: a simplex around the best point so far, one evaluation at a time.
    tracked.enforce = true;
    let best_so_far = tracked
        .best
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .clone();
    let centre = best_so_far
        .map(|(_, z)| z)
        .or(swarm_best)
        .unwrap_or_else(|| vec![0.5; dimension]);
    let remaining = settings
        .budget
        .saturating_sub(tracked.evaluations.load(Ordering::SeqCst));
    if remaining > dimension + 1 {
        let simplex: Vec<Vec<f64>> = std::iter::once(centre.clone())
            .chain((0..dimension).map(|i| {
                let mut vertex = centre.clone();
                let step = 0.08;
                vertex[i] = if vertex[i] + step <= 1.0 {
                    vertex[i] + step
                } else {
                    vertex[i] - step
                };
                vertex
            }))
            .collect();
        if let Ok(polish) = NelderMead::new(simplex).with_sd_tolerance(1e-6) {
            // Errors here only mean the simplex stopped; the best point is tracked either way.
            let _ = Executor::new(Lent(&tracked), polish)
                .configure(|state| state.max_iters(remaining as u64))
                .run();
        }
    }

    let evaluations = tracked.evaluations.load(Ordering::SeqCst);
    let (value, best) = tracked
        .best
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .unwrap_or((UNUSABLE, centre));
    SearchOutcome {
        best,
        value,
        evaluations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A narrow curved valley (Rosenbrock's, moved into the unit box) with its minimum 0 at
    /// `(0.3, 0.7)`, plus a kink like a worst case's.
    fn valley(z: &[f64]) -> f64 {
        let (x, y) = (4.0 * (z[0] - 0.3), 4.0 * (z[1] - 0.7) + 1.0);
        let rosenbrock = (1.0 - (x + 1.0)).powi(2) + 100.0 * (y - (x + 1.0).powi(2)).powi(2);
        rosenbrock + (z[0] - 0.3).abs()
    }

    #[test]
    fn finds_the_known_minimum_of_a_curved_valley() {
        let outcome = minimise(&valley, 2, None, &SearchSettings::new(600, 3), &|| {});
        assert!(outcome.evaluations <= 600, "{}", outcome.evaluations);
        assert!(
            (outcome.best[0] - 0.3).abs() < 2e-3 && (outcome.best[1] - 0.7).abs() < 2e-3,
            "{outcome:?}"
        );
        assert!(outcome.value < 1e-4, "{outcome:?}");
    }

    #[test]
    fn same_seed_same_search_and_the_budget_holds() {
        let bowl = |z: &[f64]| z.iter().map(|v| (v - 0.25).powi(2)).sum::<f64>();
        let a = minimise(
            &bowl,
            3,
            Some(&[0.9, 0.9, 0.9]),
            &SearchSettings::new(120, 7),
            &|| {},
        );
        let b = minimise(
            &bowl,
            3,
            Some(&[0.9, 0.9, 0.9]),
            &SearchSettings::new(120, 7),
            &|| {},
        );
        assert_eq!(a, b);
        assert!(a.evaluations <= 120);
        let c = minimise(
            &bowl,
            3,
            Some(&[0.9, 0.9, 0.9]),
            &SearchSettings::new(120, 8),
            &|| {},
        );
        assert!(c.value < 1e-3 && a.value < 1e-3);
    }
}
