//! The worst case over an uncertainty box (conventions §8.4): the combination of the uncertain
//! keys, each inside its range, under which a controller settles slowest or stops settling,
//! found by the tuner's search (particle swarm, then Nelder–Mead) turned around.
//!
//! **What is maximised.** A point's badness is its NAST over the initial conditions, or twice
//! the horizon when some initial condition does not settle (so any failure is worse than any
//! settling). Each point is a [`screen`], which stops at the first failure. A point inside the
//! box whose condition is refused (none of the keys has a hole in its range, so this does not
//! happen with the built-in keys) has badness 0, so it is never reported as the worst.
//!
//! **Coordinates.** The box is each distribution's range, whatever its shape; the search
//! moves in `[0, 1]` per key, linear in the value or, for a log-uniform key, in its logarithm
//! ([`crate::scenario::Distribution::across_range`]). When the budget allows, the box's
//! corners and centre are evaluated first (a saturated loop's worst case is often at a corner,
//! where the swarm rarely lands); they count in the budget.
//!
//! **Reproducible.** The worst point found is simulated again, every initial condition in
//! full, and that run's figures are reported, with the command (`--at KEY=VALUE`, values
//! printed so they read back to the same bits) that simulates exactly that point again. The
//! noise streams are the base condition's seed's, the same at every point.

use super::montecarlo::{ControllerEcho, KeyValues};
use super::UncertainStudy;
use crate::base::{json_number, InitialPoint};
use crate::engine::AnyController;
use crate::error::{ConfigError, Field, Setting};
use crate::experiment::{screen, Interrupted, Provenance, Runner, Work};
use crate::params::format_number;
use crate::plant::{PlantModel, PlantSet};
use crate::scenario::{ConditionSpec, Knob, Uncertainty};
use crate::sim::{Outcome, SimConfig};
use crate::tuning::search::minimum_budget;
use crate::tuning::{minimise_from, SearchSettings};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// The default number of points searched per controller (the tuner's default budget).
pub const DEFAULT_BUDGET: usize = crate::tuning::DEFAULT_BUDGET;

/// The most points one search may evaluate per controller.
pub const MAX_BUDGET: usize = 1_000_000;

/// What a worst-case search explores, on the plant set `S` (by default the paper's plants):
/// given to [`WorstCaseSearch::new`], which checks it.
#[derive(Debug, Clone)]
pub struct WorstCaseSettings<S: PlantSet = PlantModel> {
    /// the study the points change; its keys' ranges make the box
    pub study: UncertainStudy<S>,
    /// points evaluated per controller
    pub budget: usize,
    /// seed of the swarm
    pub seed: u64,
}

/// A worst-case search on the plant set `S` (by default the paper's plants): the condition it
/// starts from, the uncertain keys whose ranges make the box, the controllers, and the budget.
#[derive(Debug, Clone)]
pub struct WorstCaseSearch<S: PlantSet = PlantModel> {
    /// the plant every point's condition changes
    pub plant: S,
    /// the condition every point starts from (a study file's `[condition]`)
    pub base: ConditionSpec,
    /// the uncertain keys, in order; their ranges make the box
    pub uncertain: Vec<Uncertainty>,
    /// the controllers, each searched on its own
    pub controllers: Vec<AnyController<S>>,
    /// the run settings
    pub config: SimConfig,
    /// the initial conditions each point screens
    pub initial: Vec<InitialPoint>,
    /// points evaluated per controller
    pub budget: usize,
    /// seed of the swarm
    pub seed: u64,
}

/// What the search found for one controller, re-simulated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerWorst {
    /// controller id or name
    pub id: Cow<'static, str>,
    /// the worst point: the uncertain keys' values, in order
    pub point: KeyValues,
    /// the keys whose value sits on an end of its range (the worst may lie beyond the box)
    pub at_edge: Vec<Cow<'static, str>>,
    /// NAST at the point, re-simulated with every initial condition (null: some run does not
    /// settle)
    pub nast: Option<f64>,
    /// runs that settled at the point
    pub settled: usize,
    /// runs at the point
    pub runs: usize,
    /// runs that diverged at the point
    pub diverged: usize,
    /// the initial conditions that do not settle at the point, `[q1(0), q2(0)]` on the
    /// paper's plants (each whole point)
    pub failures: Vec<InitialPoint>,
    /// points evaluated (0: the point was given by `--at`)
    pub evaluations: usize,
    /// the front end's arguments that simulate exactly this point again (empty as the search
    /// returns it: each front end words the point, from [`ControllerWorst::point`])
    pub at_args: Vec<String>,
    /// the front end's command that simulates this point again, every controller of the
    /// search at it (empty as the search returns it)
    pub rerun: String,
}

/// A worst-case search's output: what was searched and how, and each controller's worst point.
/// (Its step and horizon are two fields of their own: it echoes no settling circle, so it has
/// no [`crate::experiment::ConfigEcho`].)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorstCaseResult {
    /// the library's version and the command line
    #[serde(flatten)]
    pub provenance: Provenance,
    /// points evaluated per controller
    pub budget: usize,
    /// seed of the swarm
    pub seed: u64,
    /// the uncertain keys (their ranges are the box)
    pub uncertain: Vec<Uncertainty>,
    /// the condition every point starts from, in words (null: the nominal)
    pub condition: Option<String>,
    /// base seed of the noise streams, the same at every point
    pub noise_seed: u64,
    /// integration step, s
    #[serde(deserialize_with = "json_number::number")]
    pub dt: f64,
    /// horizon, s
    #[serde(deserialize_with = "json_number::number")]
    pub horizon: f64,
    /// the initial conditions each point runs
    pub initial_conditions: usize,
    /// the controllers as run
    pub controller_params: Vec<ControllerEcho>,
    /// per controller, in order
    pub controllers: Vec<ControllerWorst>,
}

impl<S: PlantSet> WorstCaseSearch<S> {
    /// The search of `settings`, the initial conditions, the box, the budget and the
    /// controllers' names checked before anything runs, as [`UncertainStudy::check`] checks a
    /// Monte Carlo's.
    pub fn new(settings: WorstCaseSettings<S>) -> Result<Self, ConfigError> {
        let WorstCaseSettings {
            study,
            budget,
            seed,
        } = settings;
        study.check()?;
        let UncertainStudy {
            plant,
            base,
            uncertain,
            controllers,
            config,
            initial,
        } = study;
        let needed = minimum_budget(uncertain.len());
        if !(needed..=MAX_BUDGET).contains(&budget) {
            return Err(ConfigError::OutOfRange {
                name: Setting::Budget.into(),
                value: budget as f64,
                allowed: format!(
                    "{needed} to {MAX_BUDGET} points for {} uncertain key{}",
                    uncertain.len(),
                    if uncertain.len() == 1 { "" } else { "s" }
                ),
            });
        }
        Ok(WorstCaseSearch {
            plant,
            base,
            uncertain,
            controllers,
            config,
            initial,
            budget,
            seed,
        })
    }

    /// The keys' values at `z` in the search's unit box.
    fn values_at(&self, z: &[f64]) -> Vec<f64> {
        self.uncertain
            .iter()
            .zip(z)
            .map(|(u, &z)| u.distribution.across_range(z))
            .collect()
    }

    /// The condition with the keys at `values` (in the order of the keys).
    pub fn spec_at(&self, values: &[f64]) -> ConditionSpec {
        let mut spec = self.base.clone();
        for (u, &v) in self.uncertain.iter().zip(values) {
            spec.set(u.knob, v);
        }
        spec
    }

    /// The points evaluated before the swarm: the box's corners and its centre, when they
    /// take at most a quarter of the budget.
    pub fn first_points(&self) -> Vec<Vec<f64>> {
        let d = self.uncertain.len();
        let corners = 1usize.checked_shl(d as u32).unwrap_or(usize::MAX);
        if corners.saturating_add(1) > self.budget / 4 {
            return Vec::new();
        }
        (0..corners)
            .map(|mask| {
                (0..d)
                    .map(|i| if mask >> i & 1 == 1 { 1.0 } else { 0.0 })
                    .collect()
            })
            .chain(std::iter::once(vec![0.5; d]))
            .collect()
    }

    /// The badness of `controller` at `values`: its NAST, or twice the horizon when some
    /// initial condition does not settle, or 0 when the condition is refused.
    fn badness(&self, controller: &AnyController<S>, values: &[f64]) -> f64 {
        let Ok(condition) = self.spec_at(values).condition_on(&self.plant, &self.config) else {
            return 0.0;
        };
        let found = screen(&condition, controller, &self.config, &self.initial, 0, None);
        found.nast.unwrap_or(2.0 * self.config.horizon)
    }

    /// Search the box for controller `index`'s worst point and simulate it again.
    /// `on_evaluation` is called after each point (progress).
    pub fn search(&self, index: usize, on_evaluation: &(dyn Fn() + Sync)) -> ControllerWorst {
        match self.search_until(index, on_evaluation, &|| false) {
            Ok(worst) => worst,
            Err(Interrupted) => unreachable!("a search that is never stopped is not interrupted"),
        }
    }

    /// [`WorstCaseSearch::search`], asking `stop` before each point: once it says yes, the
    /// remaining points return at once without simulating, the worst point is not simulated
    /// again, and the search returns [`Interrupted`].
    pub fn search_until(
        &self,
        index: usize,
        on_evaluation: &(dyn Fn() + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<ControllerWorst, Interrupted> {
        let controller = &self.controllers[index];
        let objective = |z: &[f64]| -> f64 {
            if stop() {
                return 0.0;
            }
            -self.badness(controller, &self.values_at(z))
        };
        let outcome = minimise_from(
            &objective,
            self.uncertain.len(),
            &self.first_points(),
            &SearchSettings::new(self.budget, self.seed),
            on_evaluation,
        );
        if stop() {
            return Err(Interrupted);
        }
        let mut worst = self.simulate_at(controller, &self.values_at(&outcome.best));
        worst.evaluations = outcome.evaluations;
        Ok(worst)
    }

    /// Search every controller (in parallel; each search is deterministic on its own).
    pub fn run(&self, on_evaluation: &(dyn Fn() + Sync)) -> Vec<ControllerWorst> {
        (0..self.controllers.len())
            .into_par_iter()
            .map(|i| self.search(i, on_evaluation))
            .collect()
    }

    /// [`WorstCaseSearch::run`], every search asking `stop` before each point
    /// ([`WorstCaseSearch::search_until`]).
    pub fn run_until(
        &self,
        on_evaluation: &(dyn Fn() + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<Vec<ControllerWorst>, Interrupted> {
        (0..self.controllers.len())
            .into_par_iter()
            .map(|i| self.search_until(i, on_evaluation, stop))
            .collect()
    }

    /// Every controller simulated at `values` (what `--at` runs).
    pub fn run_at(&self, values: &[f64]) -> Vec<ControllerWorst> {
        self.controllers
            .par_iter()
            .map(|c| self.simulate_at(c, values))
            .collect()
    }

    /// `controller` simulated at `values`, every initial condition in full.
    fn simulate_at(&self, controller: &AnyController<S>, values: &[f64]) -> ControllerWorst {
        let runs = match self.spec_at(values).condition_on(&self.plant, &self.config) {
            Ok(condition) => {
                Runner::condition(&condition, controller, &self.config).batch(&self.initial)
            }
            Err(_) => Vec::new(),
        };
        let settled = runs.iter().filter(|r| r.ast().is_some()).count();
        let all_settled = !runs.is_empty() && settled == runs.len();
        ControllerWorst {
            id: Cow::Borrowed(controller.name()),
            point: KeyValues(
                self.uncertain
                    .iter()
                    .zip(values)
                    .map(|(u, &v)| (Cow::Borrowed(u.knob.key()), v))
                    .collect(),
            ),
            at_edge: self
                .uncertain
                .iter()
                .zip(values)
                .filter(|(u, &v)| {
                    let (lo, hi) = u.distribution.range();
                    v == lo || v == hi
                })
                .map(|(u, _)| Cow::Borrowed(u.knob.key()))
                .collect(),
            nast: if all_settled {
                runs.iter().filter_map(|r| r.ast()).reduce(f64::max)
            } else {
                None
            },
            settled,
            runs: runs.len(),
            diverged: runs
                .iter()
                .filter(|r| matches!(r.outcome, Outcome::Diverged { .. }))
                .count(),
            failures: runs
                .iter()
                .zip(&self.initial)
                .filter(|(r, _)| r.ast().is_none())
                .map(|(_, &point)| point)
                .collect(),
            evaluations: 0,
            at_args: Vec::new(),
            rerun: String::new(),
        }
    }

    /// The values of a point's `KEY=VALUE` items (named `what` in a refusal), in the order of
    /// the keys: every uncertain key given once, inside its range.
    pub fn point_of(&self, what: Field, items: &[(Knob, f64)]) -> Result<Vec<f64>, ConfigError> {
        let bad = |text: String, reason: String| ConfigError::Malformed {
            what: what.clone(),
            text,
            reason,
        };
        for (k, (knob, value)) in items.iter().enumerate() {
            let text = format!("{}={}", knob.key(), format_number(*value));
            if items[..k].iter().any(|(other, _)| other == knob) {
                return Err(bad(text, "the key is given twice".into()));
            }
            let Some(u) = self.uncertain.iter().find(|u| u.knob == *knob) else {
                return Err(bad(
                    text,
                    format!(
                        "not an uncertain key of this search (they are: {})",
                        self.keys()
                    ),
                ));
            };
            let (lo, hi) = u.distribution.range();
            if !(lo..=hi).contains(value) {
                return Err(bad(
                    text,
                    format!(
                        "outside the key's range [{}, {}]",
                        format_number(lo),
                        format_number(hi)
                    ),
                ));
            }
        }
        self.uncertain
            .iter()
            .map(|u| {
                items
                    .iter()
                    .find(|(knob, _)| *knob == u.knob)
                    .map(|(_, v)| *v)
                    .ok_or_else(|| {
                        bad(
                            u.knob.key().to_string(),
                            format!("a point gives every uncertain key ({})", self.keys()),
                        )
                    })
            })
            .collect()
    }

    fn keys(&self) -> String {
        self.uncertain
            .iter()
            .map(|u| u.knob.key())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// An upper bound on the work of `points` points per controller (plus the re-simulation
    /// of each worst point): every initial condition run to the horizon.
    pub fn work(&self, points: usize) -> Result<Work, ConfigError> {
        let mut per_point = 0.0;
        for c in &self.controllers {
            per_point += crate::experiment::check_run(c, &self.config)? * self.initial.len() as f64;
        }
        let longest_delay = self
            .uncertain
            .iter()
            .filter(|u| u.knob == Knob::Delay)
            .map(|u| u.distribution.range().1)
            .chain(self.base.get(Knob::Delay))
            .fold(0.0, f64::max);
        Ok(Work {
            steps: per_point * (points as f64 + 1.0),
            peak_bytes: crate::experiment::delay_lines_in_flight(
                longest_delay,
                crate::experiment::delayed_width(&self.plant),
                &self.config,
            ),
        })
    }

    /// The output of `controllers`, found (or simulated) by `command`.
    pub fn result(&self, command: &str, controllers: Vec<ControllerWorst>) -> WorstCaseResult {
        WorstCaseResult {
            provenance: Provenance::of(command),
            budget: self.budget,
            seed: self.seed,
            uncertain: self.uncertain.clone(),
            condition: self.base.describe(&[]),
            noise_seed: self.base.seed,
            dt: self.config.dt,
            horizon: self.config.horizon,
            initial_conditions: self.initial.len(),
            controller_params: self.controllers.iter().map(ControllerEcho::of).collect(),
            controllers,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;
    use crate::experiment::initial_conditions;
    use crate::scenario::Distribution;

    fn search(keys: &[(Knob, Distribution)], budget: usize) -> WorstCaseSearch {
        WorstCaseSearch::new(WorstCaseSettings {
            study: UncertainStudy {
                plant: PlantModel::default(),
                base: ConditionSpec::default(),
                uncertain: keys
                    .iter()
                    .map(|&(knob, distribution)| Uncertainty { knob, distribution })
                    .collect(),
                controllers: vec![ControllerId::Pd.build_nominal().unwrap()],
                config: SimConfig::new(0.01, 100.0).unwrap(),
                initial: initial_conditions().to_vec(),
            },
            budget,
            seed: 1,
        })
        .unwrap()
    }

    /// PD slows down monotonically with the mass and the delay on this box, so the worst
    /// point is the corner of largest mass and delay, and a 15 × 15 grid finds nothing worse.
    #[test]
    fn the_worst_point_is_no_better_than_a_grid_and_reruns_to_the_same_bits() {
        let s = search(
            &[
                (Knob::Mass, Distribution::Uniform { lo: 0.8, hi: 1.3 }),
                (Knob::Delay, Distribution::Uniform { lo: 0.01, hi: 0.1 }),
            ],
            60,
        );
        let found = s.search(0, &|| {});
        assert!(found.evaluations <= 60, "{found:?}");
        let worst = found.nast.expect("settles everywhere on this box");
        let pd = &s.controllers[0];
        let mut grid_worst: f64 = 0.0;
        for i in 0..15 {
            for j in 0..15 {
                let z = [i as f64 / 14.0, j as f64 / 14.0];
                grid_worst = grid_worst.max(s.badness(pd, &s.values_at(&z)));
            }
        }
        assert!(worst >= grid_worst - 1e-9, "{worst} < grid {grid_worst}");
        let values: Vec<f64> = found.point.0.iter().map(|(_, v)| *v).collect();
        assert_eq!(
            s.run_at(&values)[0],
            ControllerWorst {
                evaluations: 0,
                ..found.clone()
            }
        );
        assert_eq!(s.search(0, &|| {}), found, "the same seed, the same search");
    }

    #[test]
    fn a_box_reaching_instability_reports_the_failure_and_its_runs() {
        let s = search(
            &[(Knob::Delay, Distribution::Uniform { lo: 0.01, hi: 2.0 })],
            30,
        );
        let found = s.search(0, &|| {});
        assert_eq!(found.nast, None);
        assert!(!found.failures.is_empty() && found.settled < found.runs);
        assert_eq!(found.failures.len(), found.runs - found.settled);
    }

    #[test]
    fn points_and_budgets_are_checked() {
        let s = search(
            &[(Knob::Mass, Distribution::LogUniform { lo: 0.5, hi: 2.0 })],
            30,
        );
        assert_eq!(s.first_points(), vec![vec![0.0], vec![1.0], vec![0.5]]);
        assert!(
            (s.values_at(&[0.5])[0] - 1.0).abs() < 1e-12,
            "log coordinates"
        );
        assert_eq!(
            s.point_of(Setting::At.into(), &[(Knob::Mass, 1.5)])
                .unwrap(),
            vec![1.5]
        );
        assert!(s
            .point_of(Setting::At.into(), &[(Knob::Mass, 3.0)])
            .is_err());
        assert!(s
            .point_of(Setting::At.into(), &[(Knob::Delay, 0.1)])
            .is_err());
        assert!(s.point_of(Setting::At.into(), &[]).is_err());
        assert!(s
            .point_of(Setting::At.into(), &[(Knob::Mass, 1.0), (Knob::Mass, 1.1)])
            .is_err());
        let too_small = WorstCaseSearch::new(WorstCaseSettings {
            study: UncertainStudy {
                plant: PlantModel::default(),
                base: s.base.clone(),
                uncertain: s.uncertain.clone(),
                controllers: s.controllers.clone(),
                config: s.config,
                initial: s.initial.clone(),
            },
            budget: 3,
            seed: 0,
        });
        assert!(matches!(too_small, Err(ConfigError::OutOfRange { .. })));
    }
}
