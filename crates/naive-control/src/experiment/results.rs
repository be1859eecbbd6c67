//! A study's results in the shape of conventions §6.3–§6.4, and the study-level metrics (§1.5).
//!
//! **NAST** is the maximum AST over the initial conditions, defined only when every run
//! settled; **max energy** likewise is the maximum of `∫₀^AST sat(u)² dt` over the runs, only
//! when all settled (Table 1).

use super::{ConfigEcho, Provenance, Study, StudyKind};
use crate::base::{json_number, InitialPoint};
use crate::control::ControllerId;
use crate::metrics::{StepInfo, CHATTER_FLAG_PER_SECOND};
use crate::plant::PlantSet;
use crate::sim::{Outcome, RunResult};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fmt;

/// How a run ended, without its times: the `outcome` of a [`RunRecord`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunOutcome {
    /// settled inside the circle early enough to count
    Settled,
    /// neither settled nor diverged by the end of the run
    NotSettled,
    /// left the divergence ball or became non-finite
    Diverged,
}

impl RunOutcome {
    /// `settled`, `not_settled` or `diverged`: the name in the JSON and CSV.
    pub fn name(self) -> &'static str {
        match self {
            RunOutcome::Settled => "settled",
            RunOutcome::NotSettled => "not_settled",
            RunOutcome::Diverged => "diverged",
        }
    }
}

impl From<&Outcome> for RunOutcome {
    fn from(outcome: &Outcome) -> Self {
        match outcome {
            Outcome::Settled { .. } => RunOutcome::Settled,
            Outcome::NotSettled { .. } => RunOutcome::NotSettled,
            Outcome::Diverged { .. } => RunOutcome::Diverged,
        }
    }
}

impl fmt::Display for RunOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One run as it appears in the JSON. Its numbers that may not be finite (a diverged run's
/// end) are written `null`, and read back as NaN ([`json_number`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// initial position
    #[serde(deserialize_with = "json_number::number")]
    pub q10: f64,
    /// initial velocity
    #[serde(deserialize_with = "json_number::number")]
    pub q20: f64,
    /// the whole initial point, on a plant other than the paper's (whose `q10`, `q20` are the
    /// whole point); `q10`, `q20` are its first two components
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x0: Option<InitialPoint>,
    /// achieved settling time, s (null unless settled)
    pub ast: Option<f64>,
    /// `settled`, `not_settled` or `diverged`
    pub outcome: RunOutcome,
    /// time of divergence, s (diverged runs only)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diverged_at: Option<f64>,
    /// the last inward crossing of a run that entered too late to count as settled
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub late_entry: Option<f64>,
    /// `∫₀^AST sat(u)² dt` (null unless settled)
    pub energy: Option<f64>,
    /// peak applied input `|sat(u)|`
    #[serde(deserialize_with = "json_number::number")]
    pub peak_u: f64,
    /// peak command `|u|` before saturation
    #[serde(deserialize_with = "json_number::number")]
    pub peak_command: f64,
    /// sign changes of the applied input per second after 1 s
    #[serde(deserialize_with = "json_number::number")]
    pub chattering: f64,
    /// whether `chattering` exceeds the flag threshold
    pub chattering_flag: bool,
    /// RK4 steps taken
    pub steps: u64,
    /// when the run ended (horizon, divergence or early stop), s
    #[serde(deserialize_with = "json_number::number")]
    pub end_time: f64,
    /// position when the run ended
    #[serde(deserialize_with = "json_number::number")]
    pub q1_end: f64,
    /// velocity when the run ended
    #[serde(deserialize_with = "json_number::number")]
    pub q2_end: f64,
    /// peak `|q1 − r|` over the last 20 % of the horizon (disturbance and command tests)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steady_state_error: Option<f64>,
    /// rise time, overshoot, peak time, settling time… of the response (command-step test)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_info: Option<StepInfo>,
}

impl From<&RunResult> for RunRecord {
    fn from(r: &RunResult) -> Self {
        RunRecord {
            q10: r.q10,
            q20: r.q20,
            x0: None,
            ast: r.ast(),
            outcome: RunOutcome::from(&r.outcome),
            diverged_at: match r.outcome {
                Outcome::Diverged { at } => Some(at),
                _ => None,
            },
            late_entry: match r.outcome {
                Outcome::NotSettled { late_entry } => late_entry,
                _ => None,
            },
            energy: r.energy,
            peak_u: r.peak_applied,
            peak_command: r.peak_command,
            chattering: r.chattering,
            chattering_flag: r.chattering > CHATTER_FLAG_PER_SECOND,
            steps: r.steps,
            end_time: r.end_time,
            q1_end: r.final_body[0],
            q2_end: r.final_body[1],
            steady_state_error: r.steady_state_error,
            step_info: None,
        }
    }
}

/// One grid point of one controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// the swept value (null for the nominal study)
    pub value: Option<f64>,
    /// the family this point belongs to, e.g. `{"m0": 0.2}` for the appendage test
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub family: Option<BTreeMap<Cow<'static, str>, f64>>,
    /// maximum AST over the runs (null unless every run settled)
    pub nast: Option<f64>,
    /// runs that settled
    pub settled: usize,
    /// runs that diverged
    pub diverged: usize,
    /// maximum energy over the runs (null unless every run settled)
    pub max_energy: Option<f64>,
    /// largest chattering rate over the runs
    #[serde(deserialize_with = "json_number::number")]
    pub max_chattering: f64,
    /// runs flagged as chattering
    pub chattering_runs: usize,
    /// largest steady-state error `|q1 − r|` over the runs that did not diverge (disturbance
    /// and command tests only)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steady_state_error: Option<f64>,
    /// the runs, in the order of the initial conditions
    pub runs: Vec<RunRecord>,
}

impl PointResult {
    /// The point of `runs`, from the initial points `whole` when the records name them
    /// (a plant other than the paper's), in the runs' order.
    fn gather(
        value: Option<f64>,
        family: Option<(&'static str, f64)>,
        runs: &[RunResult],
        whole: Option<&[InitialPoint]>,
    ) -> Self {
        let mut records: Vec<RunRecord> = runs.iter().map(RunRecord::from).collect();
        if let Some(points) = whole {
            for (record, &point) in records.iter_mut().zip(points) {
                record.x0 = Some(point);
            }
        }
        let settled = runs.iter().filter(|r| r.ast().is_some()).count();
        let all_settled = settled == runs.len() && !runs.is_empty();
        let max_of = |f: &dyn Fn(&RunResult) -> Option<f64>| -> Option<f64> {
            if !all_settled {
                return None;
            }
            runs.iter().filter_map(f).reduce(f64::max)
        };
        PointResult {
            value,
            family: family.map(|(name, v)| BTreeMap::from([(Cow::Borrowed(name), v)])),
            nast: max_of(&|r| r.ast()),
            settled,
            diverged: runs
                .iter()
                .filter(|r| matches!(r.outcome, Outcome::Diverged { .. }))
                .count(),
            max_energy: max_of(&|r| r.energy),
            max_chattering: runs.iter().map(|r| r.chattering).fold(0.0, f64::max),
            chattering_runs: records.iter().filter(|r| r.chattering_flag).count(),
            max_steady_state_error: runs
                .iter()
                .filter_map(|r| r.steady_state_error)
                .reduce(f64::max),
            runs: records,
        }
    }
}

/// One controller's results over the grid. Read back from JSON, `builtin` is the built-in
/// law its `id` names (a law of one's own never takes a built-in id).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "ControllerFields")]
pub struct ControllerResult {
    /// controller id
    pub id: Cow<'static, str>,
    /// the built-in law it is, `None` for a law of the user's own (not in the JSON: `id`
    /// names it there)
    #[serde(skip)]
    pub builtin: Option<ControllerId>,
    /// the parameters it ran with
    pub params: BTreeMap<Cow<'static, str>, f64>,
    /// the gain of the ad hoc integrator wrapped around it (Fig. 9), if any
    #[serde(skip_serializing_if = "Option::is_none")]
    pub integrator: Option<f64>,
    /// one point per grid value
    pub points: Vec<PointResult>,
}

/// What the JSON of a [`ControllerResult`] holds, read before its `builtin` is found from
/// its `id`.
#[derive(Deserialize)]
struct ControllerFields {
    id: String,
    #[serde(deserialize_with = "json_number::number_map")]
    params: BTreeMap<Cow<'static, str>, f64>,
    #[serde(default)]
    integrator: Option<f64>,
    points: Vec<PointResult>,
}

impl From<ControllerFields> for ControllerResult {
    fn from(fields: ControllerFields) -> Self {
        ControllerResult {
            builtin: fields.id.parse().ok(),
            id: Cow::Owned(fields.id),
            params: fields.params,
            integrator: fields.integrator,
            points: fields.points,
        }
    }
}

/// A study's results (conventions §6.3), read back from its JSON as it was written: written
/// again, the same bytes.
///
/// ```
/// use naive_control::control::ControllerId;
/// use naive_control::experiment::{suite::TestId, Runner, StudyResult};
///
/// let pd = vec![ControllerId::Pd.build_nominal().unwrap()];
/// let study = TestId::Mass.study(pd).values(&[0.5, 2.0]).build().unwrap();
/// let result = Runner::new(&study).run();
/// let text = serde_json::to_string_pretty(&result).unwrap();
/// let read: StudyResult = serde_json::from_str(&text).unwrap();
/// assert_eq!(read.controller("pd").unwrap().builtin, Some(ControllerId::Pd));
/// assert_eq!(serde_json::to_string_pretty(&read).unwrap(), text);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyResult {
    /// `nominal` or the test id
    pub test: StudyKind,
    /// the swept parameter (null for the nominal study)
    pub parameter: Option<String>,
    /// the grid values
    pub values: Vec<Option<f64>>,
    /// the step, horizon and settling circle of its runs
    #[serde(flatten)]
    pub settings: ConfigEcho,
    /// the chattering flag threshold, sign changes per second
    #[serde(deserialize_with = "json_number::number")]
    pub chattering_threshold: f64,
    /// base seed of the measurement-noise streams
    pub seed: u64,
    /// what made it: the library's version (a study records no command line)
    #[serde(flatten)]
    pub provenance: Provenance,
    /// per controller, in the order asked
    pub controllers: Vec<ControllerResult>,
}

impl StudyResult {
    /// Gather runs (in the study's order: controller, condition, initial condition).
    pub fn gather<S: PlantSet>(study: &Study<S>, runs: &[RunResult]) -> Self {
        let pairs: Vec<(usize, usize)> = (0..study.controllers.len())
            .flat_map(|c| (0..study.conditions.len()).map(move |p| (c, p)))
            .collect();
        StudyResult::gather_points(study, &pairs, runs)
    }

    /// Gather the runs of the points `pairs` (controller, condition; in the study's order, the
    /// runs of each point in the order of the initial conditions): every controller, each with
    /// only those of its points.
    pub fn gather_points<S: PlantSet>(
        study: &Study<S>,
        pairs: &[(usize, usize)],
        runs: &[RunResult],
    ) -> Self {
        let per_point = study.initial.len();
        let mut controllers: Vec<ControllerResult> = study
            .controllers
            .iter()
            .map(|controller| ControllerResult {
                id: Cow::Borrowed(controller.name()),
                builtin: controller.builtin(),
                params: controller_params(controller),
                integrator: controller.integrator(),
                points: Vec::new(),
            })
            .collect();
        for (k, &(c, p)) in pairs.iter().enumerate() {
            let condition = &study.conditions[p];
            let start = k * per_point;
            let whole = (!condition.plant.is_the_papers()).then_some(study.initial.as_slice());
            controllers[c].points.push(PointResult::gather(
                condition.value,
                condition.family,
                &runs[start..start + per_point],
                whole,
            ));
        }
        StudyResult {
            test: study.test,
            parameter: study.parameter.clone(),
            values: study.conditions.iter().map(|c| c.value).collect(),
            settings: ConfigEcho::of(&study.config),
            chattering_threshold: CHATTER_FLAG_PER_SECOND,
            seed: study.conditions.first().map_or(0, |c| c.env.seed),
            provenance: Provenance::library(),
            controllers,
        }
    }

    /// The result of one controller, by id.
    pub fn controller(&self, id: &str) -> Option<&ControllerResult> {
        self.controllers.iter().find(|c| c.id == id)
    }
}

fn controller_params<S: PlantSet>(
    controller: &crate::engine::AnyController<S>,
) -> BTreeMap<Cow<'static, str>, f64> {
    controller
        .params()
        .iter()
        .map(|(name, value)| (Cow::Borrowed(name), value))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcomes_serialize_as_their_names() {
        for (outcome, name) in [
            (Outcome::Settled { at: 1.0 }, "settled"),
            (Outcome::NotSettled { late_entry: None }, "not_settled"),
            (Outcome::Diverged { at: 2.0 }, "diverged"),
        ] {
            let kind = RunOutcome::from(&outcome);
            assert_eq!(kind.name(), outcome.name());
            assert_eq!(serde_json::to_string(&kind).unwrap(), format!("\"{name}\""));
            assert_eq!(kind.to_string(), name);
        }
    }
}
