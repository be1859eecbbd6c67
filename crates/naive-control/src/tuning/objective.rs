//! What the tuner minimises: the worst settling time over the 20 initial conditions, on the
//! nominal plant (the paper's objective) or over a set of off-nominal conditions as well.
//!
//! A run that does not settle makes the worst case undefined; the search still needs a number,
//! so such a candidate scores `cutoff + 10 s` per run that did not settle: worse than every
//! candidate whose runs all settle, and less bad the fewer runs fail, which points the swarm
//! towards the settling region. Runs are given up once they are still outside the circle at the
//! cutoff ([`SimConfig::give_up_after`]): their AST would be later than the cutoff, so the
//! candidate is already worse than twice the paper's tuning and how much worse does not matter.

use crate::engine::AnyController;
use crate::error::{ConfigError, Setting};
use crate::experiment::suite::SignalOptions;
use crate::experiment::suite::TestId;
use crate::experiment::{initial_conditions, Condition, Runner};
use crate::plant::{PlantModel, PlantSet};
use crate::sim::{RunResult, SimConfig};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt;
use std::str::FromStr;

/// Which worst case the tuner minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// the paper's: worst AST over the 20 initial conditions on the nominal plant (NAST)
    Nominal,
    /// worst AST over the nominal plant and the conditions of [`robust_conditions`]
    Robust,
}

impl Objective {
    /// The name used by `--objective` and the JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Objective::Nominal => "nominal",
            Objective::Robust => "robust",
        }
    }

    /// The conditions on the paper's plants whose runs the objective takes the worst of.
    pub fn conditions(self) -> Vec<LabelledCondition> {
        match self {
            Objective::Nominal => vec![LabelledCondition {
                label: "nominal",
                condition: Condition::nominal(),
            }],
            Objective::Robust => robust_conditions(),
        }
    }

    /// The conditions on the plant set `S`, from its plant `base`; the robust objective needs
    /// a plant that takes the mass and appendage changes.
    pub fn conditions_on<S: PlantSet>(
        self,
        base: &S,
    ) -> Result<Vec<LabelledCondition<S>>, ConfigError> {
        match self {
            Objective::Nominal => Ok(vec![LabelledCondition {
                label: "nominal",
                condition: Condition::on(base.clone()),
            }]),
            Objective::Robust => robust_conditions_on(base),
        }
    }
}

impl fmt::Display for Objective {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Objective {
    type Err = ConfigError;
    fn from_str(s: &str) -> Result<Self, ConfigError> {
        match s {
            "nominal" => Ok(Objective::Nominal),
            "robust" => Ok(Objective::Robust),
            _ => Err(ConfigError::Malformed {
                what: Setting::Objective.into(),
                text: s.to_string(),
                reason: "expected nominal or robust".into(),
            }),
        }
    }
}

/// A condition of an objective with a short label for reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelledCondition<S = PlantModel> {
    /// e.g. `mass m = 0.5`
    pub label: &'static str,
    /// the plant and environment
    pub condition: Condition<S>,
}

/// The robust objective's conditions: the nominal plant, the true mass halved and doubled
/// (test `mass`), a 0.1 s measurement delay (test `delay`) and the lighter flexible appendage on
/// a spring k = 4 (test `appendage`, m0 = 0.2) — one mild case of each kind of model error
/// that a tuning for speed is most likely to be fragile against.
pub fn robust_conditions() -> Vec<LabelledCondition> {
    robust_conditions_on(&PlantModel::default())
        .unwrap_or_else(|_| unreachable!("the paper's plants take every change"))
}

/// [`robust_conditions`] on the plant set `S`, from its plant `base`.
pub fn robust_conditions_on<S: PlantSet>(
    base: &S,
) -> Result<Vec<LabelledCondition<S>>, ConfigError> {
    let signals = SignalOptions::default();
    let make = |label, test: TestId, value: f64, m0: Option<f64>| {
        Ok::<_, ConfigError>(LabelledCondition {
            label,
            condition: test
                .condition(Some(value))
                .m0(m0)
                .signals(&signals)
                .on(base.clone())
                .build()?,
        })
    };
    Ok(vec![
        LabelledCondition {
            label: "nominal",
            condition: Condition::on(base.clone()),
        },
        make("mass m = 0.5", TestId::Mass, 0.5, None)?,
        make("mass m = 2", TestId::Mass, 2.0, None)?,
        make("delay 0.1 s", TestId::Delay, 0.1, None)?,
        make(
            "appendage m0 = 0.2, k = 4",
            TestId::Appendage,
            4.0,
            Some(0.2),
        )?,
    ])
}

/// The worst case of one controller over some conditions × the 20 initial conditions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WorstCase {
    /// the largest AST (null unless every run settled)
    pub worst_ast: Option<f64>,
    /// the largest energy `∫ sat(u)² dt` up to the AST (null unless every run settled)
    pub max_energy: Option<f64>,
    /// runs that settled
    pub settled: usize,
    /// runs made
    pub runs: usize,
    /// the largest chattering rate over the runs (sign changes of the applied command per
    /// second, from the chattering window's start)
    pub max_chattering: f64,
}

impl WorstCase {
    /// The search's score of this worst case with runs given up at `cutoff` (see the module
    /// doc).
    pub fn score(&self, cutoff: f64) -> f64 {
        match self.worst_ast {
            Some(ast) => ast,
            None => cutoff + 10.0 * (self.runs - self.settled) as f64,
        }
    }

    /// [`WorstCase::score`] under a bound on the chattering rate: a worst case over the bound
    /// scores `cutoff + 10 s × runs + 10 s +` its excess in sign changes per second, worse than
    /// every worst case within it and less bad the less it chatters.
    pub fn score_within(&self, cutoff: f64, max_chattering: Option<f64>) -> f64 {
        match max_chattering {
            Some(bound) if self.max_chattering > bound => {
                cutoff + 10.0 * self.runs as f64 + 10.0 + (self.max_chattering - bound)
            }
            _ => self.score(cutoff),
        }
    }
}

/// Run `controller` from the 20 initial conditions under every condition, in parallel.
pub fn worst_case<S: PlantSet>(
    controller: &AnyController<S>,
    conditions: &[LabelledCondition<S>],
    config: &SimConfig,
) -> WorstCase {
    let initial = initial_conditions();
    let runs: Vec<RunResult> = conditions
        .par_iter()
        .flat_map_iter(|c| Runner::condition(&c.condition, controller, config).batch(&initial))
        .collect();
    let settled = runs.iter().filter(|r| r.ast().is_some()).count();
    let all = settled == runs.len();
    let max = |f: &dyn Fn(&RunResult) -> Option<f64>| {
        if all {
            runs.iter().filter_map(f).reduce(f64::max)
        } else {
            None
        }
    };
    WorstCase {
        worst_ast: max(&|r| r.ast()),
        max_energy: max(&|r| r.energy),
        settled,
        runs: runs.len(),
        max_chattering: runs.iter().map(|r| r.chattering).fold(0.0, f64::max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(worst_ast: Option<f64>, settled: usize, max_chattering: f64) -> WorstCase {
        WorstCase {
            worst_ast,
            max_energy: None,
            settled,
            runs: 20,
            max_chattering,
        }
    }

    #[test]
    fn a_candidate_over_the_chattering_bound_scores_worse_than_any_within_it() {
        let cutoff = 30.0;
        let bound = Some(10.0);
        let fast_but_chattering = case(Some(2.0), 20, 10.5).score_within(cutoff, bound);
        let nothing_settles = case(None, 0, 0.0).score_within(cutoff, bound);
        let slow = case(Some(29.0), 20, 10.0).score_within(cutoff, bound);
        assert!(slow < nothing_settles && nothing_settles < fast_but_chattering);
        // less chattering is less bad, and without a bound chattering does not count
        assert!(case(Some(2.0), 20, 40.0).score_within(cutoff, bound) > fast_but_chattering);
        assert_eq!(case(Some(2.0), 20, 40.0).score_within(cutoff, None), 2.0);
    }
}
