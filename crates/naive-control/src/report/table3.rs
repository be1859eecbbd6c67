//! Table 3 (disturbance rejection and command following) from a written rule, next to the
//! paper's letters.
//!
//! **The rule** (chosen from what a control engineer would call good, not fitted to the
//! letters). A run's steady-state error `e` is the peak `|q1 − r|` over the last 20 % of the
//! horizon; a run is *bounded* when it did not diverge and `e ≤ 5·A` (`A` the disturbance's
//! height or amplitude: five times the offset a unit spring would leave).
//! - Reject Step / Reject Sine (every run of the 3 steps or 2 sinusoids × 20 initial
//!   conditions): **E** every run cancels it (`e ≤ 0.01`, the settling radius); **G** every
//!   run bounded and the mean `e/A ≤ 1` (no worse than a unit-stiffness spring); **F** every
//!   run bounded; **P** at least half bounded; **VP** fewer (the loop goes unstable).
//! - Follow Step (the unit step from rest): **E** settles (`|q1 − r| ≤ 0.01` from then on) with
//!   at most 5 % overshoot and a 2 % settling time of at most 5 s; **G** settles with at most
//!   20 % overshoot within 15 s; **F** settles; **P** bounded (`e ≤ 0.5`); **VP** otherwise.
//! - Integrator Added compares the controller with its integral version (conventions §4.5–4.7; for a law
//!   without one, the ad hoc integrator of Fig. 9 with the law's tuned gain, [`ad_hoc_gain`]) on the step
//!   disturbances, by what integral action is for — cancelling them: "not required" if the
//!   controller already cancels every step (E); "improves" if the integral version cancels more
//!   runs, keeps every run bounded and still settles every nominal run; "improves but
//!   robustness degrades" if it cancels more runs but some run winds up (unbounded) or a
//!   nominal run no longer settles; "goes unstable" if it cancels no more runs and some wind
//!   up; otherwise "no improvement".
//!
//! The thresholds above are the defaults of [`ResponseRule`]; the runs, and Figs. 11–14 (unit
//! step responses), are made by [`ResponseSection`].

use super::html::{Cell, HtmlTable};
use super::paper::table3_row;
use super::text_form;
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::ConfigError;
use crate::experiment::PointResult;
use crate::metrics::StepInfo;
use crate::rating::{Grade, IntegratorEffect, ResponseRule};
use serde::Serialize;
use std::fmt::Write;

pub use super::response::ResponseSection;

/// The ad hoc integrator's gain (Fig. 9) that Table 3 once gave every law without an integral
/// version, and where `naive-control tune --objective integrator` starts: the paper says only
/// that it must be "carefully chosen".
pub const AD_HOC_GAIN: f64 = 0.05;

/// The ad hoc integrator's gain of each suite law without an integral version of its own, as
/// `naive-control tune --controller ID --objective integrator` finds it (seed 0, budget 40,
/// from [`AD_HOC_GAIN`]; [`crate::tuning::integrator`]): the smallest worst steady-state error
/// over the disturbance steps with all 20 nominal runs still settling.
pub const TUNED_AD_HOC_GAINS: [(ControllerId, f64); 5] = [
    (ControllerId::MinimumTime, MIN_TIME_GAIN),
    (ControllerId::MinimumEnergyClosedLoop, MIN_ENERGY_CL_GAIN),
    (ControllerId::TrapDoor, TRAP_DOOR_GAIN),
    (ControllerId::DiscontinuousSlidingMode, DSMC_GAIN),
    (ControllerId::ContinuousSlidingMode, CSMC_GAIN),
];

/// `min-time`'s tuned gain (see [`TUNED_AD_HOC_GAINS`]).
const MIN_TIME_GAIN: f64 = 0.0010424580039838048;

/// `min-energy-cl`'s tuned gain (see [`TUNED_AD_HOC_GAINS`]).
const MIN_ENERGY_CL_GAIN: f64 = 0.0001248694995548525;

/// `trap-door`'s tuned gain (see [`TUNED_AD_HOC_GAINS`]).
const TRAP_DOOR_GAIN: f64 = 5.9938569135958327e-05;

/// `dsmc`'s tuned gain (see [`TUNED_AD_HOC_GAINS`]).
const DSMC_GAIN: f64 = 0.0007633664827928667;

/// `csmc`'s tuned gain (see [`TUNED_AD_HOC_GAINS`]).
const CSMC_GAIN: f64 = 0.00010506459026511974;

/// The ad hoc integrator's gain of `id` in Table 3: its tuned gain ([`TUNED_AD_HOC_GAINS`]), or
/// [`AD_HOC_GAIN`] for a law the tuning has not covered.
pub fn ad_hoc_gain(id: ControllerId) -> f64 {
    TUNED_AD_HOC_GAINS
        .iter()
        .find(|(law, _)| *law == id)
        .map_or(AD_HOC_GAIN, |&(_, gain)| gain)
}

/// How the runs of a disturbance sweep fared.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rejection {
    /// runs made
    pub runs: usize,
    /// runs with `e ≤ 0.01`
    pub cancelled: usize,
    /// runs bounded (`e ≤ 5 A`, not diverged)
    pub bounded: usize,
    /// mean `e / A` over the bounded runs
    pub mean_ratio: Option<f64>,
    /// the grade
    pub grade: Grade,
}

/// Rate a disturbance sweep (its points' values are the signal sizes) by `rule`.
pub fn rate_rejection(points: &[PointResult], rule: &ResponseRule) -> Rejection {
    let (mut runs, mut cancelled, mut bounded, mut ratio_sum) = (0, 0, 0, 0.0);
    for p in points {
        let size = p.value.unwrap_or(1.0).abs().max(1e-12);
        for r in &p.runs {
            runs += 1;
            let Some(e) = r.steady_state_error.filter(|e| e.is_finite()) else {
                continue;
            };
            if rule.cancels(e) {
                cancelled += 1;
            }
            if rule.bounded(e, size) {
                bounded += 1;
                ratio_sum += e / size;
            }
        }
    }
    let mean_ratio = (bounded > 0).then(|| ratio_sum / bounded as f64);
    Rejection {
        runs,
        cancelled,
        bounded,
        mean_ratio,
        grade: rule.rejection_grade(runs, cancelled, bounded, mean_ratio),
    }
}

/// Rate the unit step response (the command-step study's single point) by `rule`.
pub fn rate_step(point: &PointResult, rule: &ResponseRule) -> Grade {
    match point.runs.first() {
        Some(run) => rule.step_grade(run.ast.is_some(), run.step_info, run.steady_state_error),
        None => Grade::VP,
    }
}

/// Integrator Added, by the rule: the controller's Reject Step against its integral
/// version's, and how many of the integral version's `nominal_runs` nominal runs settle.
pub fn integrator_added(
    base: &Rejection,
    integral: &Rejection,
    nominal_settled: usize,
    nominal_runs: usize,
) -> IntegratorEffect {
    let cancels_more = integral.cancelled > base.cancelled;
    let winds_up = integral.bounded < integral.runs;
    if base.grade == Grade::E {
        IntegratorEffect::NotRequired
    } else if cancels_more && !winds_up && nominal_settled == nominal_runs {
        IntegratorEffect::Improves
    } else if cancels_more {
        IntegratorEffect::ImprovesButRobustnessDegrades
    } else if winds_up {
        IntegratorEffect::GoesUnstable
    } else {
        IntegratorEffect::NoImprovement
    }
}

/// The integral version of a suite controller: its own (conventions §4) or the ad hoc integrator.
pub fn integral_version(id: ControllerId) -> Result<AnyController, ConfigError> {
    match id.integral_version() {
        Some(own) => own.build_nominal(),
        None => id.build_nominal()?.with_integrator(ad_hoc_gain(id)),
    }
}

/// A controller's name in the table and the figures: its id, with the ad hoc integrator's
/// gain, to four significant digits, if it has one.
pub fn label(c: &AnyController) -> String {
    match c.integrator() {
        Some(k) => {
            let shown: f64 = format!("{k:.3e}").parse().unwrap_or(k);
            let relation = if shown == k { "=" } else { "≈" };
            format!(
                "{} + ad hoc integrator (k_I {relation} {})",
                c.name(),
                crate::params::format_number(shown)
            )
        }
        None => c.name().to_string(),
    }
}

/// What one suite controller's runs measured for Table 3, and its integral version's.
#[derive(Debug, Clone, Copy)]
pub struct Measurements<'a> {
    /// the controller
    pub id: ControllerId,
    /// the disturbance-step sweep
    pub reject_step: &'a [PointResult],
    /// the disturbance-sine sweep
    pub reject_sine: &'a [PointResult],
    /// the command step
    pub follow_step: &'a PointResult,
    /// the integral version's disturbance-step sweep
    pub integral_reject_step: &'a [PointResult],
    /// the integral version on the nominal plant
    pub integral_nominal: &'a PointResult,
}

/// One row of our Table 3.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table3Row {
    /// controller id
    pub id: ControllerId,
    /// its integral version (or `id` with the ad hoc integrator)
    pub integral: String,
    /// Reject Step
    pub reject_step: Rejection,
    /// Reject Sine
    pub reject_sine: Rejection,
    /// Follow Step grade
    pub follow_step: Grade,
    /// the step response's figures
    pub step_info: Option<StepInfo>,
    /// Reject Step of the integral version
    pub integral_reject_step: Rejection,
    /// nominal runs of the integral version that settle, of 20
    pub integral_nominal_settled: usize,
    /// Integrator Added, by the rule
    pub integrator_added: IntegratorEffect,
    /// the paper's letters: Reject Step, Reject Sine, Follow Step
    #[serde(serialize_with = "text_form::each_or_missing")]
    pub paper: [Option<Grade>; 3],
    /// the paper's Integrator Added
    #[serde(serialize_with = "text_form::or_missing")]
    pub paper_integrator: Option<IntegratorEffect>,
}

impl Table3Row {
    /// Rate `measured` by `rule`; `integral` names the integral version.
    pub fn rate(measured: &Measurements<'_>, integral: String, rule: &ResponseRule) -> Self {
        let reject_step = rate_rejection(measured.reject_step, rule);
        let integral_reject_step = rate_rejection(measured.integral_reject_step, rule);
        let nominal = measured.integral_nominal;
        let paper = table3_row(measured.id);
        Table3Row {
            id: measured.id,
            integral,
            reject_step,
            reject_sine: rate_rejection(measured.reject_sine, rule),
            follow_step: rate_step(measured.follow_step, rule),
            step_info: measured.follow_step.runs.first().and_then(|r| r.step_info),
            integral_reject_step,
            integral_nominal_settled: nominal.settled,
            integrator_added: integrator_added(
                &reject_step,
                &integral_reject_step,
                nominal.settled,
                nominal.runs.len(),
            ),
            paper: paper.map_or([None; 3], |p| p.letters.map(Some)),
            paper_integrator: paper.map(|p| p.integrator),
        }
    }

    /// Our grades: Reject Step, Reject Sine, Follow Step.
    pub fn grades(&self) -> [Grade; 3] {
        [
            self.reject_step.grade,
            self.reject_sine.grade,
            self.follow_step,
        ]
    }

    /// Whether each of the four cells (the three grades, Integrator Added) agrees with the
    /// paper.
    pub fn agreement(&self) -> [bool; 4] {
        let [a, b, c] = self.grades();
        [
            Some(a) == self.paper[0],
            Some(b) == self.paper[1],
            Some(c) == self.paper[2],
            Some(self.integrator_added) == self.paper_integrator,
        ]
    }
}

/// Our Table 3.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table3 {
    /// the rows, in the order of the suite
    pub rows: Vec<Table3Row>,
    /// cells that agree with the paper
    pub agreements: usize,
    /// cells compared
    pub compared: usize,
}

impl Table3 {
    /// The table of `rows`, with its agreement counted.
    pub fn new(rows: Vec<Table3Row>) -> Self {
        let cells = rows.iter().flat_map(|r| r.agreement());
        let agreements = cells.clone().filter(|&same| same).count();
        let compared = cells.count();
        Table3 {
            rows,
            agreements,
            compared,
        }
    }

    /// The table on the report's web page, from the same rows as [`Table3::to_markdown`]: a
    /// row's measured responses are one click away under its id.
    pub fn to_html(&self) -> HtmlTable {
        let rows = self
            .rows
            .iter()
            .map(|r| {
                let same = r.agreement();
                let mut cells =
                    vec![Cell::code(r.id.as_str()).with_details(vec![measured_line(r)
                        .trim_start_matches("- ")
                        .trim()
                        .replace('`', "")])];
                for (k, g) in r.grades().iter().enumerate() {
                    cells.push(
                        Cell::number(
                            format!("{g} ({})", text_form::shown(r.paper[k])),
                            Some(f64::from(g.points())),
                        )
                        .differing(!same[k]),
                    );
                }
                cells.push(
                    Cell::text(format!(
                        "{} ({})",
                        r.integrator_added,
                        text_form::shown(r.paper_integrator)
                    ))
                    .differing(!same[3]),
                );
                cells.push(Cell::text(r.integral.clone()));
                cells
            })
            .collect();
        HtmlTable {
            id: "table3".into(),
            caption: format!(
                "Table 3 — disturbance rejection and command following: ours (the paper's in \
                 brackets); {} of {} cells agree (≠: they differ; \"why\" under an id gives the \
                 measured responses)",
                self.agreements, self.compared
            ),
            headers: [
                "controller",
                "Reject Step",
                "Reject Sine",
                "Follow Step",
                "Integrator Added",
                "integral version",
            ]
            .iter()
            .map(|h| h.to_string())
            .collect(),
            rows,
        }
    }

    /// The table as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut md = String::from(
            "# Table 3: disturbance rejection and command following\n\n\
             Ours by the rule in `crates/naive-control/src/report/table3.rs` (written before looking at the letters), \
             the paper's in brackets. Steps d ∈ {0.25, 0.5, 0.75} and sinusoids of amplitude {0.25, 0.5} at 0.1 Hz at the \
             plant input, 20 initial conditions each; the unit step command from rest at the origin. e: the steady-state \
             error, peak |q1 − r| over the last 20 % of the 200 s horizon.\n\n\
             | controller | Reject Step | Reject Sine | Follow Step | Integrator Added | integral version |\n\
             |---|---|---|---|---|---|\n",
        );
        let mark = |same: bool| if same { "" } else { " ≠" };
        for r in &self.rows {
            let same = r.agreement();
            let _ = write!(md, "| `{}` |", r.id);
            for (k, g) in r.grades().iter().enumerate() {
                let paper = text_form::shown(r.paper[k]);
                let _ = write!(md, " {g} ({paper}){} |", mark(same[k]));
            }
            let _ = writeln!(
                md,
                " {} ({}){} | {} |",
                r.integrator_added,
                text_form::shown(r.paper_integrator),
                mark(same[3]),
                r.integral
            );
        }
        let _ = write!(
            md,
            "\n**Agreement: {} of {} cells.**\n\n## What the measured responses show\n\n",
            self.agreements, self.compared
        );
        for r in &self.rows {
            md.push_str(&measured_line(r));
        }
        md
    }
}

/// A row's measured responses, as a Markdown list item.
fn measured_line(r: &Table3Row) -> String {
    let ratio = |x: &Rejection| x.mean_ratio.map_or("—".to_string(), |m| format!("{m:.2}"));
    format!(
        "- `{}`: steps — {}/{} runs cancelled, {}/{} bounded, mean e/d {}; sinusoids — {}/{} bounded, mean e/A {}; \
         step command — {}; with the integral version ({}): steps {}/{} cancelled, {}/{} bounded, nominal {}/20 settle.\n",
        r.id,
        r.reject_step.cancelled,
        r.reject_step.runs,
        r.reject_step.bounded,
        r.reject_step.runs,
        ratio(&r.reject_step),
        r.reject_sine.bounded,
        r.reject_sine.runs,
        ratio(&r.reject_sine),
        r.step_info.map_or("no response figures (diverged)".to_string(), |i| format!(
            "rise {:.2} s, overshoot {:.1} %, 2 % settling {:.2} s",
            i.rise_time, i.overshoot, i.settling_time
        )),
        r.integral,
        r.integral_reject_step.cancelled,
        r.integral_reject_step.runs,
        r.integral_reject_step.bounded,
        r.integral_reject_step.runs,
        r.integral_nominal_settled
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rejection(runs: usize, cancelled: usize, bounded: usize, grade: Grade) -> Rejection {
        Rejection {
            runs,
            cancelled,
            bounded,
            mean_ratio: None,
            grade,
        }
    }

    #[test]
    fn integral_action_is_judged_by_what_it_cancels() {
        let base = rejection(60, 10, 60, Grade::G);
        let judge =
            |integral: Rejection, settled: usize| integrator_added(&base, &integral, settled, 20);
        let cancelling = rejection(60, 20, 60, Grade::G);
        let winding_up = rejection(60, 20, 50, Grade::P);
        assert_eq!(judge(cancelling, 20), IntegratorEffect::Improves);
        assert_eq!(
            judge(cancelling, 19),
            IntegratorEffect::ImprovesButRobustnessDegrades
        );
        assert_eq!(
            judge(winding_up, 20),
            IntegratorEffect::ImprovesButRobustnessDegrades
        );
        assert_eq!(
            judge(rejection(60, 10, 50, Grade::P), 20),
            IntegratorEffect::GoesUnstable
        );
        assert_eq!(judge(base, 20), IntegratorEffect::NoImprovement);
        let cancels_all = rejection(60, 60, 60, Grade::E);
        assert_eq!(
            integrator_added(&cancels_all, &winding_up, 0, 20),
            IntegratorEffect::NotRequired
        );
    }

    #[test]
    fn a_missing_paper_entry_is_written_as_a_dash() {
        #[derive(Serialize)]
        struct Letters {
            #[serde(serialize_with = "text_form::each_or_missing")]
            paper: [Option<Grade>; 3],
            #[serde(serialize_with = "text_form::or_missing")]
            integrator: Option<IntegratorEffect>,
        }
        let letters = Letters {
            paper: [Some(Grade::G), None, Some(Grade::VP)],
            integrator: None,
        };
        assert_eq!(
            serde_json::to_string(&letters).unwrap(),
            r#"{"paper":["G","—","VP"],"integrator":"—"}"#
        );
    }
}
