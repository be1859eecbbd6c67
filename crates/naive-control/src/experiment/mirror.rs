//! Mirror pairs of runs. An odd law ([`Controller::is_odd`](crate::control::Controller::is_odd)) on an odd plant
//! ([`Plant::is_odd`](crate::plant::Plant::is_odd)) with a sensor and actuator that keep the loop odd
//! ([`Environment::keeps_loops_odd`]) gives, from `−x0`, exactly the negation of the run from
//! `x0`: round-to-nearest is symmetric, so every operation of the step loop on negated values
//! gives the negated result, and the metrics (settling, energy, peaks, chattering) depend on
//! norms, squares and sign changes only. Such a run is not simulated but mirrored; the test
//! `mirrored_runs_are_the_runs_simulated` checks it bit for bit for every law and condition.

use crate::base::InitialPoint;
use crate::engine::AnyController;
use crate::plant::PlantSet;
use crate::sim::{Environment, RunResult};

/// Whether a loop's runs from negated initial conditions are known to mirror each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Oddness {
    /// an odd loop ([`is_odd_loop`]) whose mirror pairs are mirrored
    Odd,
    /// a loop not known to be odd, or one whose every run is simulated
    NotOdd,
}

/// For each initial condition, the earlier one it is the negation of (a mirror pair), for an
/// odd loop; `None` for the runs to simulate.
pub fn mirror_plan(initial: &[InitialPoint], oddness: Oddness) -> Vec<Option<usize>> {
    let mut plan: Vec<Option<usize>> = vec![None; initial.len()];
    if oddness == Oddness::NotOdd {
        return plan;
    }
    for i in 0..initial.len() {
        let negated = initial[i].negated();
        plan[i] = (0..i).find(|&j| plan[j].is_none() && initial[j] == negated);
    }
    plan
}

/// The run from `initial`, the mirror image of `run`.
pub fn mirrored(run: &RunResult, initial: InitialPoint) -> RunResult {
    // `+ 0.0` keeps a negated zero from printing as `-0.0`.
    RunResult {
        q10: initial.first_two()[0],
        q20: initial.first_two()[1],
        final_body: [-run.final_body[0] + 0.0, -run.final_body[1] + 0.0],
        ..*run
    }
}

/// Whether `controller` on `plant` under `env` is an odd loop.
pub fn is_odd_loop<S: PlantSet>(
    controller: &AnyController<S>,
    plant: &S,
    env: &Environment,
) -> bool {
    env.keeps_loops_odd() && plant.is_odd() && controller.law().is_odd()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_each_point_with_an_earlier_simulated_negation() {
        let initial = [
            [1.0, 0.0],
            [0.0, 2.0],
            [-1.0, 0.0],
            [-0.0, -2.0],
            [-1.0, -0.0],
            [3.0, 1.0],
        ]
        .map(InitialPoint::from);
        assert_eq!(
            mirror_plan(&initial, Oddness::Odd),
            vec![None, None, Some(0), Some(1), Some(0), None]
        );
        assert_eq!(mirror_plan(&initial, Oddness::NotOdd), vec![None; 6]);
    }
}
