//! Nominal tuning: the paper's objective — the worst settling time over the 20 initial
//! conditions under the unit saturation (NAST) — minimised over a law's tuning parameters,
//! with the same search and the same budget for every law (built in or the user's, on any plant
//! set), so that the comparison between laws does not depend on how patient a hand tuner was.
//!
//! - [`space`]: which parameters are free and where each is searched (the ranges are data of
//!   each controller's parameter table, next to its law);
//! - [`objective`]: nominal or robust worst case, and the score of a candidate that does not
//!   settle;
//! - [`integrator`]: the ad hoc integrator's gain of one law, for the disturbance steps;
//! - [`search`]: particle swarm, then Nelder–Mead (argmin), deterministic for a seed.
//!
//! The reported NAST is never the search's own number: the best point is simulated again by
//! exactly the study `naive-control nominal --set …` runs, and that result is reported.

pub mod integrator;
pub mod objective;
pub mod search;
pub mod space;

pub use objective::{
    robust_conditions, robust_conditions_on, worst_case, LabelledCondition, Objective, WorstCase,
};
pub use search::{minimise, minimise_from, SearchOutcome, SearchSettings};
pub use space::{FreeParameter, SearchSpace};

use crate::base::json_number;
use crate::control::ControllerId;
use crate::engine::{AnyController, LawDefinition};
use crate::error::{ConfigError, Setting};
use crate::experiment::{check_run, Interrupted, Runner, Study, Work};
use crate::params::Params;
use crate::plant::{PlantModel, PlantSet};
use crate::sim::SimConfig;
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::borrow::Cow;

/// The default number of objective evaluations per controller.
pub const DEFAULT_BUDGET: usize = 300;

/// What to tune and how.
#[derive(Debug, Clone)]
pub struct TuneRequest<S: PlantSet = PlantModel> {
    /// the law
    pub law: LawDefinition<S>,
    /// the nominal plant of the plant set, which the objective's conditions change
    pub plant: S,
    /// its starting parameters: the paper's tuning, with any `--set` overrides (fixed
    /// parameters keep these values)
    pub base: Params,
    /// the parameters to tune (`None`: every tunable one)
    pub free: Option<Vec<String>>,
    /// what to minimise
    pub objective: Objective,
    /// evaluations allowed
    pub budget: usize,
    /// seed of the search
    pub seed: u64,
    /// run settings (dt, horizon)
    pub config: SimConfig,
    /// the largest chattering rate a candidate's runs may have (sign changes of the applied
    /// command per second), if bounded
    pub max_chattering: Option<f64>,
}

impl TuneRequest {
    /// Tune every tunable parameter of the built-in law `id` from the paper's tuning on the
    /// paper's plant, nominal objective, default budget, seed 0, default run settings.
    pub fn new(id: ControllerId) -> Self {
        TuneRequest::for_law(id.definition(), PlantModel::default())
    }
}

impl<S: PlantSet> TuneRequest<S> {
    /// Tune every tunable parameter of `law` from its nominal parameters on `plant`, nominal
    /// objective, default budget, seed 0, default run settings.
    pub fn for_law(law: LawDefinition<S>, plant: S) -> Self {
        TuneRequest {
            base: law.nominal_params(),
            law,
            plant,
            free: None,
            objective: Objective::Nominal,
            budget: DEFAULT_BUDGET,
            seed: 0,
            config: SimConfig::default(),
            max_chattering: None,
        }
    }
}

/// Parameter values in declaration order, serialised as a JSON object.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamValues(pub Vec<(Cow<'static, str>, f64)>);

impl ParamValues {
    fn of(params: &Params) -> Self {
        ParamValues(
            params
                .iter()
                .map(|(name, value)| (Cow::Borrowed(name), value))
                .collect(),
        )
    }

    /// The value of `name`, if present.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.0.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
    }
}

impl<'de> Deserialize<'de> for ParamValues {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let pairs = json_number::number_pairs(deserializer)?;
        Ok(ParamValues(
            pairs.into_iter().map(|(k, v)| (Cow::Owned(k), v)).collect(),
        ))
    }
}

impl Serialize for ParamValues {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, value) in &self.0 {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}

/// The figures of one tuning, measured by full simulations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// NAST on the nominal plant (null unless all 20 runs settle), s
    pub nast: Option<f64>,
    /// runs of the nominal study that settled
    pub settled: usize,
    /// max energy over the nominal runs (null unless all settle)
    pub energy: Option<f64>,
    /// worst AST over the robust conditions (null unless every run settles), s
    pub robust_nast: Option<f64>,
    /// runs of the robust conditions that settled, of `robust_runs`
    pub robust_settled: usize,
    /// runs over the robust conditions
    pub robust_runs: usize,
    /// the largest chattering rate over the nominal runs (sign changes of the applied command
    /// per second)
    #[serde(deserialize_with = "json_number::number")]
    pub chattering: f64,
}

/// The result of a tuning (the JSON of `naive-control tune`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneResult {
    /// controller id
    pub id: Cow<'static, str>,
    /// what was minimised
    pub objective: Objective,
    /// every parameter of the tuned controller
    pub params: ParamValues,
    /// NAST of `params`, exactly what `naive-control nominal --set …` gives
    pub nast: Option<f64>,
    /// NAST of the paper's tuning
    pub baseline_nast: Option<f64>,
    /// the paper's tuning (with any `--set` overrides)
    pub baseline_params: ParamValues,
    /// objective evaluations made
    pub evaluations: usize,
    /// the parameters that were free
    pub free: Vec<Cow<'static, str>>,
    /// free parameters whose tuned value sits on an end of its search range (the optimum may
    /// lie beyond it: more aggressive than the range allows)
    pub at_bounds: Vec<Cow<'static, str>>,
    /// the figures of the tuned controller
    pub tuned: Figures,
    /// the figures of the paper's tuning
    pub baseline: Figures,
    /// the `--set` arguments that reproduce `params`
    pub set_args: Vec<String>,
    /// evaluation budget
    pub budget: usize,
    /// seed of the search
    pub seed: u64,
    /// the search's best score (equals the objective's worst AST when every run settled)
    #[serde(deserialize_with = "json_number::number")]
    pub search_value: f64,
    /// the bound on the chattering rate the search kept to, if any
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_chattering: Option<f64>,
}

/// How a front end words the command that reproduces a tuning's NAST, from the result's `id`
/// and `set_args`: the library knows the law and its values, the front end the words that run
/// them.
///
/// ```
/// use naive_control::tuning::{TuneResult, TunedCommand};
/// let command: TunedCommand = |result: &TuneResult| {
///     format!("nominal({}, {})", result.id, result.set_args.join(", "))
/// };
/// # let _ = command;
/// ```
pub type TunedCommand = fn(&TuneResult) -> String;

/// The full-simulation figures of `controller` on the paper's plants: the nominal study
/// exactly as `nominal` runs it, and the robust conditions.
pub fn measure(controller: &AnyController, config: &SimConfig) -> Figures {
    let robust = robust_conditions();
    measure_on(&PlantModel::default(), controller, &robust, config)
}

/// [`measure`] on the plant set `S` from its plant `plant`, with the robust conditions
/// `robust` (empty where the plant takes none).
fn measure_on<S: PlantSet>(
    plant: &S,
    controller: &AnyController<S>,
    robust: &[LabelledCondition<S>],
    config: &SimConfig,
) -> Figures {
    let nominal = Study::nominal_on(plant.clone(), vec![controller.clone()], *config);
    let study = Runner::new(&nominal).run();
    let point = &study.controllers[0].points[0];
    let robust = worst_case(controller, robust, config);
    Figures {
        nast: point.nast,
        settled: point.settled,
        energy: point.max_energy,
        robust_nast: robust.worst_ast,
        robust_settled: robust.settled,
        robust_runs: robust.runs,
        chattering: point.max_chattering,
    }
}

/// Check, before any tuning, that `budget` evaluations are enough to tune every tunable
/// parameter of each of `ids` from its paper tuning (the check [`tune`] makes per controller).
/// `name` names the setting in the message (e.g. `tune-budget`).
pub fn check_budget(ids: &[ControllerId], budget: usize, name: Setting) -> Result<(), ConfigError> {
    for &id in ids {
        let space = SearchSpace::new(id.nominal_params(), None)?;
        let needed = search::minimum_budget(space.dimension());
        if budget < needed {
            return Err(ConfigError::OutOfRange {
                name: name.into(),
                value: budget as f64,
                allowed: format!(
                    "at least {needed} evaluations for the {} free parameters of {id}",
                    space.dimension()
                ),
            });
        }
    }
    Ok(())
}

/// The robust conditions on the request's plant, or none where the plant takes no mass or
/// appendage change (its figures then report no robust runs).
fn robust_of<S: PlantSet>(request: &TuneRequest<S>) -> Vec<LabelledCondition<S>> {
    robust_conditions_on(&request.plant).unwrap_or_default()
}

/// Check `request` as [`tune`] would and bound its cost: `budget` evaluations and the
/// starting point's own over the objective's conditions, and the two full measurements
/// ([`measure`]). Candidates are bounded by the same per-run limit as the start
/// ([`crate::experiment::check_run`]; a candidate beyond it scores as unusable), and their
/// restarts are counted at the starting point's rate.
pub fn work<S: PlantSet>(request: &TuneRequest<S>) -> Result<Work, ConfigError> {
    let space = SearchSpace::new(request.base.clone(), request.free.as_deref())?;
    if request.budget < search::minimum_budget(space.dimension()) {
        return Err(ConfigError::OutOfRange {
            name: Setting::Budget.into(),
            value: request.budget as f64,
            allowed: format!(
                "at least {} evaluations for {} free parameters",
                search::minimum_budget(space.dimension()),
                space.dimension()
            ),
        });
    }
    if let Some(bound) = request.max_chattering {
        if !(bound.is_finite() && bound >= 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Setting::MaxChattering.into(),
                value: bound,
                allowed: "[0, inf): sign changes of the command per second".into(),
            });
        }
    }
    let baseline = request.law.build(&request.base)?;
    let over = |conditions: Vec<LabelledCondition<S>>| -> Result<Work, ConfigError> {
        for c in &conditions {
            c.condition.env.validate(&request.config)?;
        }
        Study {
            conditions: conditions.into_iter().map(|c| c.condition).collect(),
            ..Study::nominal_on(
                request.plant.clone(),
                vec![baseline.clone()],
                request.config,
            )
        }
        .work()
    };
    let evaluation = over(request.objective.conditions_on(&request.plant)?)?;
    let measurement =
        over(Objective::Nominal.conditions_on(&request.plant)?)?.then(over(robust_of(request))?);
    Ok(evaluation
        .repeated(request.budget as f64 + 1.0)
        .then(measurement.repeated(2.0)))
}

/// Tune one law. `on_evaluation` is called after each objective evaluation (progress; at
/// most `request.budget` calls).
///
/// ```
/// use naive_control::control::ControllerId;
/// use naive_control::sim::SimConfig;
/// use naive_control::tuning::{tune, TuneRequest};
///
/// // The PD law's position gain alone, in the smallest budget a one-parameter search takes.
/// let request = TuneRequest {
///     free: Some(vec!["k1".into()]),
///     budget: 12,
///     config: SimConfig::new(1e-2, 60.0)?,
///     ..TuneRequest::new(ControllerId::Pd)
/// };
/// let result = tune(&request, &|| {})?;
/// assert_eq!(result.free, ["k1"]);
/// assert!(result.evaluations <= 12);
/// // The velocity gain keeps the paper's value.
/// assert_eq!(result.params.0[1], ("k2".into(), 1.25));
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
pub fn tune<S: PlantSet>(
    request: &TuneRequest<S>,
    on_evaluation: &(dyn Fn() + Sync),
) -> Result<TuneResult, ConfigError> {
    match tune_until(request, on_evaluation, &|| false)? {
        Ok(result) => Ok(result),
        Err(Interrupted) => unreachable!("a stop that never says yes cannot interrupt"),
    }
}

/// [`tune`], asking `stop` before each objective evaluation: once it says yes, the remaining
/// evaluations return at once without simulating, and the tuning returns [`Interrupted`]
/// instead of a result (for an interrupt from a front end, as
/// [`crate::experiment::Runner::stop`]).
pub fn tune_until<S: PlantSet>(
    request: &TuneRequest<S>,
    on_evaluation: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Result<TuneResult, Interrupted>, ConfigError> {
    work(request)?;
    let space = SearchSpace::new(request.base.clone(), request.free.as_deref())?;
    let baseline = request.law.build(&request.base)?;
    let conditions = request.objective.conditions_on(&request.plant)?;
    let late_time = request.config.late_fraction * request.config.horizon;
    // Candidates slower than twice the starting tuning are of no interest: give their runs up.
    let baseline_case = worst_case(&baseline, &conditions, &request.config);
    let cutoff = baseline_case
        .worst_ast
        .map_or(late_time, |ast| (2.0 * ast).min(late_time));
    let search_config = SimConfig {
        give_up_after: cutoff,
        ..request.config
    };
    let unusable = cutoff + 10.0 * (baseline_case.runs as f64) + 100.0;
    let objective = |z: &[f64]| -> f64 {
        if stop() {
            return unusable;
        }
        let Ok(controller) = space
            .params_at(z)
            .and_then(|p| request.law.build(&p))
            .and_then(|c| check_run(&c, &search_config).map(|_| c))
        else {
            return unusable;
        };
        worst_case(&controller, &conditions, &search_config)
            .score_within(cutoff, request.max_chattering)
    };
    let start = space.position_of(&request.base);
    let outcome = minimise(
        &objective,
        space.dimension(),
        Some(&start),
        &SearchSettings::new(request.budget, request.seed),
        on_evaluation,
    );
    if stop() {
        return Ok(Err(Interrupted));
    }
    let best_params = space.params_at(&outcome.best)?;
    let tuned = request.law.build(&best_params)?;
    let robust = robust_of(request);
    let tuned_figures = measure_on(&request.plant, &tuned, &robust, &request.config);
    let baseline_figures = measure_on(&request.plant, &baseline, &robust, &request.config);
    let nominal = request.law.nominal_params();
    let name = request.law.name();
    let set_args = best_params
        .iter()
        .filter(|(param, value)| nominal.get(param) != *value)
        .map(|(param, value)| format!("{name}.{param}={value}"))
        .collect();
    Ok(Ok(TuneResult {
        id: Cow::Borrowed(name),
        objective: request.objective,
        params: ParamValues::of(&best_params),
        nast: tuned_figures.nast,
        baseline_nast: baseline_figures.nast,
        baseline_params: ParamValues::of(&request.base),
        evaluations: outcome.evaluations,
        free: space.free().iter().map(|f| Cow::Borrowed(f.name)).collect(),
        at_bounds: space
            .free()
            .iter()
            .filter(|f| !f.integer && f.range.at_bound(best_params.get(f.name)))
            .map(|f| Cow::Borrowed(f.name))
            .collect(),
        tuned: tuned_figures,
        baseline: baseline_figures,
        set_args,
        budget: request.budget,
        seed: request.seed,
        search_value: outcome.value,
        max_chattering: request.max_chattering,
    }))
}
