//! The ad hoc integrator's gain `k_I` (Fig. 9) tuned for one law, with the search the laws'
//! own tunings use ([`minimise`]), over `k_I` alone on a log scale in [`GAIN_RANGE`].
//!
//! **Objective**: the worst steady-state error `|q1 − r|` (its peak over the last 20 % of the
//! horizon) over the runs of the disturbance-step test (its three steps × the 20 initial
//! conditions: the runs Table 3's Reject Step grades), **subject to** the nominal study still
//! settling all 20 initial conditions. A gain that breaks the constraint scores
//! `INFEASIBLE + runs that do not settle` (above every gain that keeps it, and less bad the
//! fewer runs fail, which points the search back to the feasible gains); a feasible gain
//! under which some disturbance run diverges scores `DIVERGES + runs that diverge`. Whether
//! any gain the search tried keeps the constraint is part of the result
//! ([`GainTuning::feasible`]).
//!
//! The reported figures are not the search's numbers: the best gain and the starting gain are
//! simulated again in full, as `naive-control nominal --integrator K` and `naive-control sweep
//! disturbance-step --integrator K` run them.

use super::search::{minimise, SearchSettings};
use crate::base::json_number;
use crate::engine::AnyController;
use crate::error::{ConfigError, Setting};
use crate::experiment::suite::TestId;
use crate::experiment::{
    check_run, initial_conditions, Condition, Interrupted, Runner, Study, Work,
};
use crate::params::SearchRange;
use crate::sim::{Outcome, RunResult, SimConfig};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// Where `k_I` is searched: `[1e-5, 1]`, on a log scale. Below, the integral acts too slowly
/// to matter within the horizon; above, it winds up every law the study has.
pub const GAIN_RANGE: SearchRange = SearchRange {
    lo: 1e-5,
    hi: 1.0,
    log: true,
};

/// The default number of objective evaluations: a one-dimensional search.
pub const DEFAULT_GAIN_BUDGET: usize = 40;

/// The score base of a gain under which some nominal run does not settle.
const INFEASIBLE: f64 = 1e6;
/// The score base of a feasible gain under which some disturbance run diverges.
const DIVERGES: f64 = 1e5;

/// What to tune: `law` (its own integrator, if any, is replaced), from gain `start`.
#[derive(Debug, Clone)]
pub struct GainRequest {
    /// the law, built with its parameters
    pub law: AnyController,
    /// the starting gain (Table 3's uniform gain by default)
    pub start: f64,
    /// evaluations allowed
    pub budget: usize,
    /// seed of the search
    pub seed: u64,
    /// run settings (dt, horizon)
    pub config: SimConfig,
}

/// What one gain does, measured by full simulations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainFigures {
    /// the gain `k_I`
    #[serde(deserialize_with = "json_number::number")]
    pub gain: f64,
    /// nominal runs that settle, of 20
    pub nominal_settled: usize,
    /// NAST of the nominal study (null unless all 20 settle), s
    pub nominal_nast: Option<f64>,
    /// the worst steady-state error over the disturbance-step runs (null if one diverges)
    pub worst_error: Option<f64>,
    /// disturbance-step runs that diverge
    pub diverged: usize,
    /// disturbance-step runs made
    pub runs: usize,
}

/// The result of a gain tuning (the JSON of `naive-control tune --objective integrator`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainTuning {
    /// controller id or name
    pub id: String,
    /// what was minimised, in words
    pub objective: Cow<'static, str>,
    /// the search range of `k_I`
    #[serde(deserialize_with = "json_number::pair")]
    pub range: [f64; 2],
    /// the tuned gain
    #[serde(deserialize_with = "json_number::number")]
    pub gain: f64,
    /// whether the tuned gain keeps every nominal run settling (if not, no gain the search
    /// tried does)
    pub feasible: bool,
    /// the tuned gain's figures
    pub tuned: GainFigures,
    /// the starting gain's figures
    pub baseline: GainFigures,
    /// objective evaluations made
    pub evaluations: usize,
    /// the budget
    pub budget: usize,
    /// the search's seed
    pub seed: u64,
}

/// The objective's words, as the JSON states them.
pub const GAIN_OBJECTIVE: &str = "worst steady-state error |q1 - r| over the disturbance-step \
     runs (3 steps x 20 initial conditions), subject to all 20 nominal runs settling";

/// The disturbance-step test's conditions.
fn disturbance_steps() -> Result<Vec<Condition>, ConfigError> {
    TestId::DisturbanceStep
        .default_grid()
        .into_iter()
        .map(|value| TestId::DisturbanceStep.condition(Some(value)).build())
        .collect()
}

/// Check `request` as [`tune_gain`] would and bound its cost: `budget` evaluations and the two
/// full measurements, each the nominal study and the disturbance steps.
pub fn gain_work(request: &GainRequest) -> Result<Work, ConfigError> {
    let minimum = super::search::minimum_budget(1);
    if request.budget < minimum {
        return Err(ConfigError::OutOfRange {
            name: Setting::Budget.into(),
            value: request.budget as f64,
            allowed: format!("at least {minimum} evaluations for the one gain"),
        });
    }
    if !(request.start.is_finite() && request.start > 0.0) {
        return Err(ConfigError::OutOfRange {
            name: Setting::Integrator.into(),
            value: request.start,
            allowed: "(0, inf): the starting gain k_I".into(),
        });
    }
    let controller = request.law.clone().with_integrator(request.start)?;
    let mut conditions = vec![Condition::nominal()];
    conditions.extend(disturbance_steps()?);
    for c in &conditions {
        c.env.validate(&request.config)?;
    }
    let study = Study {
        conditions,
        ..Study::nominal(vec![controller], request.config)
    };
    Ok(study.work()?.repeated(request.budget as f64 + 2.0))
}

/// The score of `figures` (see the module doc).
fn score(figures: &GainFigures) -> f64 {
    if figures.nominal_settled < 20 {
        return INFEASIBLE + (20 - figures.nominal_settled) as f64;
    }
    match figures.worst_error {
        Some(error) => error,
        None => DIVERGES + figures.diverged as f64,
    }
}

/// The figures of `law` with the ad hoc integrator of gain `gain`. `searching` (an evaluation
/// of the search, itself one of several in parallel) makes the runs on the calling thread and
/// skips the disturbance steps once a nominal run does not settle (the score needs no more).
fn figures_of(
    law: &AnyController,
    gain: f64,
    config: &SimConfig,
    steps: &[Condition],
    searching: bool,
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<GainFigures, ConfigError> {
    let controller = law.clone().with_integrator(gain)?;
    check_run(&controller, config)?;
    let initial = initial_conditions();
    // Stopped, a condition's runs are skipped: the figures are then meaningless, and the
    // caller, asking `stop` again, discards them.
    let run = |condition: &Condition| -> Vec<RunResult> {
        if stop() {
            Vec::new()
        } else if searching {
            Runner::condition(condition, &controller, config)
                .serial()
                .batch(&initial)
        } else {
            Runner::condition(condition, &controller, config).batch(&initial)
        }
    };
    let nominal = run(&Condition::nominal());
    let settled = nominal.iter().filter(|r| r.ast().is_some()).count();
    let nominal_nast = (settled == nominal.len()).then(|| {
        nominal
            .iter()
            .filter_map(RunResult::ast)
            .fold(0.0, f64::max)
    });
    let disturbed: Vec<RunResult> = if searching && settled < nominal.len() {
        Vec::new()
    } else if searching {
        steps.iter().flat_map(run).collect()
    } else {
        steps.par_iter().flat_map_iter(run).collect()
    };
    let diverged = disturbed
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Diverged { .. }))
        .count();
    let worst_error = (diverged == 0 && !disturbed.is_empty())
        .then(|| {
            disturbed
                .iter()
                .filter_map(|r| r.steady_state_error)
                .fold(0.0, f64::max)
        })
        .filter(|e| e.is_finite());
    Ok(GainFigures {
        gain,
        nominal_settled: settled,
        nominal_nast,
        worst_error,
        diverged,
        runs: disturbed.len(),
    })
}

/// Tune the ad hoc integrator's gain of `request.law`. `on_evaluation` is called after each
/// objective evaluation (progress; at most `request.budget` calls).
///
/// ```no_run
/// use naive_control::control::ControllerId;
/// use naive_control::sim::SimConfig;
/// use naive_control::tuning::integrator::{tune_gain, GainRequest, DEFAULT_GAIN_BUDGET};
///
/// let request = GainRequest {
///     law: ControllerId::ContinuousSlidingMode.build_nominal()?,
///     start: 0.05,
///     budget: DEFAULT_GAIN_BUDGET,
///     seed: 0,
///     config: SimConfig::default(),
/// };
/// let tuned = tune_gain(&request, &|| {})?;
/// println!("k_I = {} (feasible: {})", tuned.gain, tuned.feasible);
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
pub fn tune_gain(
    request: &GainRequest,
    on_evaluation: &(dyn Fn() + Sync),
) -> Result<GainTuning, ConfigError> {
    match tune_gain_until(request, on_evaluation, &|| false)? {
        Ok(tuning) => Ok(tuning),
        Err(Interrupted) => unreachable!("a tuning that is never stopped is not interrupted"),
    }
}

/// [`tune_gain`], asking `stop` before each evaluation: once it says yes, the remaining
/// evaluations return at once without simulating, and the tuning returns [`Interrupted`]
/// instead of a result (as [`crate::tuning::tune_until`]).
pub fn tune_gain_until(
    request: &GainRequest,
    on_evaluation: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Result<GainTuning, Interrupted>, ConfigError> {
    gain_work(request)?;
    let steps = disturbance_steps()?;
    let config = request.config;
    let objective = |z: &[f64]| -> f64 {
        if stop() {
            return INFEASIBLE + 21.0;
        }
        match figures_of(
            &request.law,
            GAIN_RANGE.value_at(z[0]),
            &config,
            &steps,
            true,
            stop,
        ) {
            Ok(figures) => score(&figures),
            Err(_) => INFEASIBLE + 21.0,
        }
    };
    let start = [GAIN_RANGE.position_of(request.start)];
    let outcome = minimise(
        &objective,
        1,
        Some(&start),
        &SearchSettings::new(request.budget, request.seed),
        on_evaluation,
    );
    let gain = GAIN_RANGE.value_at(outcome.best[0]);
    let tuned = figures_of(&request.law, gain, &config, &steps, false, stop)?;
    let baseline = figures_of(&request.law, request.start, &config, &steps, false, stop)?;
    if stop() {
        return Ok(Err(Interrupted));
    }
    Ok(Ok(GainTuning {
        id: request.law.name().to_string(),
        objective: Cow::Borrowed(GAIN_OBJECTIVE),
        range: [GAIN_RANGE.lo, GAIN_RANGE.hi],
        gain,
        feasible: tuned.nominal_settled == 20,
        tuned,
        baseline,
        evaluations: outcome.evaluations,
        budget: request.budget,
        seed: request.seed,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infeasible_gains_score_above_diverging_ones_above_feasible_ones() {
        let figures = |settled, worst_error, diverged| GainFigures {
            gain: 0.1,
            nominal_settled: settled,
            nominal_nast: None,
            worst_error,
            diverged,
            runs: 60,
        };
        let feasible = score(&figures(20, Some(4000.0), 0));
        let diverging = score(&figures(20, None, 3));
        let infeasible = score(&figures(19, Some(0.001), 0));
        assert!(feasible < diverging && diverging < infeasible);
        assert!(score(&figures(12, None, 0)) > infeasible);
        assert!(score(&figures(20, None, 1)) < diverging);
    }

    #[test]
    fn a_bad_budget_or_start_is_refused_before_any_run() {
        let law = crate::control::ControllerId::Pd.build_nominal().unwrap();
        let request = |budget, start| GainRequest {
            law: law.clone(),
            start,
            budget,
            seed: 0,
            config: SimConfig::default(),
        };
        assert!(gain_work(&request(3, 0.05)).is_err());
        assert!(gain_work(&request(40, 0.0)).is_err());
        assert!(gain_work(&request(40, f64::NAN)).is_err());
        assert!(gain_work(&request(40, 0.05)).is_ok());
    }
}
