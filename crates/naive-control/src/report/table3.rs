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
//!   disturbances, by what integral action is for — cancelling them. It is judged twice, by one
//!   rule on two sets of runs:
//!   - **from the circle** (the column compared with the paper): the 3 steps × 20 initial
//!     conditions, and the integral version's nominal study. "Not required" if the controller
//!     already cancels every step (E); "improves" if the integral version cancels more runs,
//!     keeps every run bounded and still settles every nominal run; "improves but robustness
//!     degrades" if it cancels more runs but some run winds up (unbounded) or a nominal run no
//!     longer settles; "goes unstable" if it cancels no more runs and some wind up; otherwise
//!     "no improvement".
//!   - **from rest**: the 3 steps applied to the body at rest at the origin, where a
//!     disturbance-rejection test on a real machine starts. The same words on those 3 runs
//!     each; the nominal condition is left out (no run starts on the circle).
//!
//!   An integral version can cancel every step from rest and still wind up from far away:
//!   the two verdicts differ exactly when the circle's large initial errors are what breaks it.
//!
//! The thresholds above are the defaults of [`ResponseRule`]; the runs, and Figs. 11–14 (unit
//! step responses), are made by [`ResponseSection`].

use super::paper::table3_row;
use super::table::{Cell, Column, Mark, Table};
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
const MIN_TIME_GAIN: f64 = 0.0010424580039838042;

/// `min-energy-cl`'s tuned gain (see [`TUNED_AD_HOC_GAINS`]).
const MIN_ENERGY_CL_GAIN: f64 = 0.00012486949955485235;

/// `trap-door`'s tuned gain (see [`TUNED_AD_HOC_GAINS`]).
const TRAP_DOOR_GAIN: f64 = 5.9938569135958327e-05;

/// `dsmc`'s tuned gain (see [`TUNED_AD_HOC_GAINS`]).
const DSMC_GAIN: f64 = 0.0007633664827928665;

/// `csmc`'s tuned gain (see [`TUNED_AD_HOC_GAINS`]).
const CSMC_GAIN: f64 = 0.0001050645902651197;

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
        Some(run) => rule.step_grade(run.ast, run.step_info, run.steady_state_error),
        None => Grade::VP,
    }
}

/// Integrator Added, by the rule: the controller's Reject Step against its integral
/// version's, and, from the circle, how many of the integral version's nominal runs settle
/// (`nominal`: settled and made; `None` from rest, where the rule leaves it out).
pub fn integrator_added(
    base: &Rejection,
    integral: &Rejection,
    nominal: Option<(usize, usize)>,
) -> IntegratorEffect {
    let cancels_more = integral.cancelled > base.cancelled;
    let winds_up = integral.bounded < integral.runs;
    let nominal_kept = nominal.is_none_or(|(settled, runs)| settled == runs);
    if base.grade == Grade::E {
        IntegratorEffect::NotRequired
    } else if cancels_more && !winds_up && nominal_kept {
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

/// The integral version of a suite law shown beside its own in Table 3, not counted in the
/// agreement: `saturation-3-aw`, the anti-windup reading of (31) next to the literal
/// `saturation-3` (conventions §4.9).
pub const INTEGRAL_VARIANTS: [(ControllerId, ControllerId); 1] = [(
    ControllerId::Saturation,
    ControllerId::Saturation3AntiWindup,
)];

/// The documented variant of `id`'s integral version, if it has one ([`INTEGRAL_VARIANTS`]).
pub fn integral_variant(id: ControllerId) -> Option<ControllerId> {
    INTEGRAL_VARIANTS
        .iter()
        .find(|(law, _)| *law == id)
        .map(|&(_, variant)| variant)
}

/// What an integral version's runs measured for Table 3.
#[derive(Debug, Clone, Copy)]
pub struct IntegralRuns<'a> {
    /// its disturbance-step sweep from the circle
    pub reject_step: &'a [PointResult],
    /// it on the nominal plant
    pub nominal: &'a PointResult,
    /// its disturbance steps from rest at the origin
    pub reject_step_from_rest: &'a [PointResult],
}

/// What one suite controller's runs measured for Table 3, and its integral versions'.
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
    /// the disturbance steps from rest at the origin
    pub reject_step_from_rest: &'a [PointResult],
    /// the integral version's runs
    pub integral: IntegralRuns<'a>,
    /// the documented variant's runs, if it has one
    pub variant: Option<IntegralRuns<'a>>,
}

/// A suite controller against one integral version, from the circle and from rest.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IntegralComparison {
    /// the integral version (or the law with the ad hoc integrator)
    pub integral: String,
    /// its Reject Step from the circle
    pub reject_step: Rejection,
    /// its nominal runs that settle, of 20
    pub nominal_settled: usize,
    /// Integrator Added from the circle, by the rule
    pub integrator_added: IntegratorEffect,
    /// its Reject Step from rest at the origin
    pub reject_step_from_rest: Rejection,
    /// Integrator Added from rest, by the rule
    pub integrator_added_from_rest: IntegratorEffect,
}

impl IntegralComparison {
    /// Rate `runs` (the integral version `integral`'s) against the law's own Reject Step from
    /// the circle and from rest.
    fn rate(
        integral: String,
        runs: &IntegralRuns<'_>,
        base: &Rejection,
        base_from_rest: &Rejection,
        rule: &ResponseRule,
    ) -> Self {
        let reject_step = rate_rejection(runs.reject_step, rule);
        let reject_step_from_rest = rate_rejection(runs.reject_step_from_rest, rule);
        let nominal = runs.nominal;
        IntegralComparison {
            integral,
            integrator_added: integrator_added(
                base,
                &reject_step,
                Some((nominal.settled, nominal.runs.len())),
            ),
            integrator_added_from_rest: integrator_added(
                base_from_rest,
                &reject_step_from_rest,
                None,
            ),
            reject_step,
            nominal_settled: nominal.settled,
            reject_step_from_rest,
        }
    }
}

/// One row of our Table 3.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table3Row {
    /// controller id
    pub id: ControllerId,
    /// Reject Step
    pub reject_step: Rejection,
    /// Reject Sine
    pub reject_sine: Rejection,
    /// Follow Step grade
    pub follow_step: Grade,
    /// the step response's figures
    pub step_info: Option<StepInfo>,
    /// Reject Step from rest at the origin
    pub reject_step_from_rest: Rejection,
    /// against its integral version (its Integrator Added from the circle is the cell compared
    /// with the paper)
    pub integral: IntegralComparison,
    /// against the documented variant of its integral version, if it has one (shown, not
    /// compared)
    pub variant: Option<IntegralComparison>,
    /// the paper's letters: Reject Step, Reject Sine, Follow Step
    #[serde(serialize_with = "text_form::each_or_missing")]
    pub paper: [Option<Grade>; 3],
    /// the paper's Integrator Added
    #[serde(serialize_with = "text_form::or_missing")]
    pub paper_integrator: Option<IntegratorEffect>,
}

impl Table3Row {
    /// Rate `measured` by `rule`; `integral` names the integral version, `variant` its
    /// documented variant (with `measured.variant`).
    pub fn rate(
        measured: &Measurements<'_>,
        integral: String,
        variant: Option<String>,
        rule: &ResponseRule,
    ) -> Self {
        let reject_step = rate_rejection(measured.reject_step, rule);
        let reject_step_from_rest = rate_rejection(measured.reject_step_from_rest, rule);
        let compare = |name: String, runs: &IntegralRuns<'_>| {
            IntegralComparison::rate(name, runs, &reject_step, &reject_step_from_rest, rule)
        };
        let paper = table3_row(measured.id);
        Table3Row {
            id: measured.id,
            integral: compare(integral, &measured.integral),
            variant: variant
                .zip(measured.variant.as_ref())
                .map(|(name, runs)| compare(name, runs)),
            reject_sine: rate_rejection(measured.reject_sine, rule),
            follow_step: rate_step(measured.follow_step, rule),
            step_info: measured.follow_step.runs.first().and_then(|r| r.step_info),
            reject_step,
            reject_step_from_rest,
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

    /// Whether each of the four cells (the three grades, Integrator Added from the circle)
    /// agrees with the paper.
    pub fn agreement(&self) -> [bool; 4] {
        let [a, b, c] = self.grades();
        [
            Some(a) == self.paper[0],
            Some(b) == self.paper[1],
            Some(c) == self.paper[2],
            Some(self.integral.integrator_added) == self.paper_integrator,
        ]
    }

    /// Whether Integrator Added from rest agrees with the paper's.
    pub fn agrees_from_rest(&self) -> bool {
        Some(self.integral.integrator_added_from_rest) == self.paper_integrator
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
    /// rows whose Integrator Added from rest agrees with the paper's (not among the cells)
    pub agreements_from_rest: usize,
}

impl Table3 {
    /// The table of `rows`, with its agreement counted.
    pub fn new(rows: Vec<Table3Row>) -> Self {
        let cells = rows.iter().flat_map(|r| r.agreement());
        let agreements = cells.clone().filter(|&same| same).count();
        let compared = cells.count();
        let agreements_from_rest = rows.iter().filter(|r| r.agrees_from_rest()).count();
        Table3 {
            rows,
            agreements,
            compared,
            agreements_from_rest,
        }
    }

    /// The table, on the report's web page and in [`Table3::to_markdown`]: a row's measured
    /// responses are one click away under its id.
    pub fn table(&self) -> Table {
        let mark = |same: bool| if same { "" } else { " ≠" };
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
                // The page marks a whole cell; Markdown marks the verdict, before the variant's.
                let [circle, rest] = verdicts(r, ["", ""]);
                let [circle_md, rest_md] = verdicts(r, [mark(same[3]), mark(r.agrees_from_rest())]);
                cells.push(
                    Cell::text(circle)
                        .differing(!same[3])
                        .in_markdown(circle_md),
                );
                cells.push(
                    Cell::text(rest)
                        .differing(!r.agrees_from_rest())
                        .in_markdown(rest_md),
                );
                cells.push(Cell::text(integral_versions(r)));
                cells
            })
            .collect();
        Table::new(
            "table3",
            format!(
                "Table 3 — disturbance rejection and command following: ours (the paper's in \
                 brackets); {} of {} cells agree (≠: they differ; \"why\" under an id gives the \
                 measured responses). Integrator Added from rest, not among the cells: {} of {} \
                 agree. {VARIANT_NOTE}",
                self.agreements,
                self.compared,
                self.agreements_from_rest,
                self.rows.len()
            ),
            [
                "controller",
                "Reject Step",
                "Reject Sine",
                "Follow Step",
                "Integrator Added (from the circle)",
                "Integrator Added (from rest)",
                "integral version",
            ]
            .into_iter()
            .map(Column::left)
            .collect(),
            rows,
        )
        .marked(Mark::Plain)
    }

    /// The table as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut md = format!(
            "# Table 3: disturbance rejection and command following\n\n\
             Ours by the rule in `crates/naive-control/src/report/table3.rs` (written before looking at the letters), \
             the paper's in brackets. Steps d ∈ {{0.25, 0.5, 0.75}} and sinusoids of amplitude {{0.25, 0.5}} at 0.1 Hz at the \
             plant input, 20 initial conditions each; the unit step command from rest at the origin. e: the steady-state \
             error, peak |q1 − r| over the last 20 % of the 200 s horizon. Integrator Added is judged from the circle \
             (the steps' 60 runs and the integral version's nominal study; the column compared with the paper) and from \
             rest (the 3 steps applied to the body at rest at the origin; no nominal condition). {VARIANT_NOTE}\n\n",
        );
        md.push_str(&self.table().to_markdown());
        let _ = write!(
            md,
            "\n**Agreement: {} of {} cells.** Integrator Added from rest (not among the cells): {} of {} agree.\n\n\
             ## What the measured responses show\n\n",
            self.agreements,
            self.compared,
            self.agreements_from_rest,
            self.rows.len()
        );
        for r in &self.rows {
            md.push_str(&measured_line(r));
        }
        md
    }
}

/// What the table says of a documented variant.
const VARIANT_NOTE: &str =
    "After \"·\": the same verdicts for a documented variant of the integral \
     version (saturation-3-aw, the anti-windup reading of (31); conventions §4.9), not compared.";

/// A row's two Integrator Added cells, from the circle and from rest: the verdict, the
/// paper's in brackets, `marks` (where it differs from the paper's), and the variant's after
/// a "·".
fn verdicts(r: &Table3Row, marks: [&str; 2]) -> [String; 2] {
    let paper = text_form::shown(r.paper_integrator);
    let variant = r.variant.as_ref();
    let cell = |own: IntegratorEffect, mark: &str, variant: Option<IntegratorEffect>| {
        let own = format!("{own} ({paper}){mark}");
        match variant {
            Some(v) => format!("{own} · {v}"),
            None => own,
        }
    };
    [
        cell(
            r.integral.integrator_added,
            marks[0],
            variant.map(|v| v.integrator_added),
        ),
        cell(
            r.integral.integrator_added_from_rest,
            marks[1],
            variant.map(|v| v.integrator_added_from_rest),
        ),
    ]
}

/// A row's integral versions: its own, and its documented variant after a "·".
fn integral_versions(r: &Table3Row) -> String {
    match &r.variant {
        Some(v) => format!("{} · {}", r.integral.integral, v.integral),
        None => r.integral.integral.clone(),
    }
}

/// What one integral version's runs measured, as a clause of [`measured_line`].
fn comparison_clause(c: &IntegralComparison) -> String {
    format!(
        "with {}: steps {}/{} cancelled, {}/{} bounded, nominal {}/20 settle; from rest {}/{} cancelled, {}/{} bounded",
        c.integral,
        c.reject_step.cancelled,
        c.reject_step.runs,
        c.reject_step.bounded,
        c.reject_step.runs,
        c.nominal_settled,
        c.reject_step_from_rest.cancelled,
        c.reject_step_from_rest.runs,
        c.reject_step_from_rest.bounded,
        c.reject_step_from_rest.runs,
    )
}

/// A row's measured responses, as a Markdown list item.
fn measured_line(r: &Table3Row) -> String {
    let ratio = |x: &Rejection| x.mean_ratio.map_or("—".to_string(), |m| format!("{m:.2}"));
    let mut clauses = vec![comparison_clause(&r.integral)];
    clauses.extend(r.variant.as_ref().map(comparison_clause));
    format!(
        "- `{}`: steps — {}/{} runs cancelled, {}/{} bounded, mean e/d {}, from rest {}/{} cancelled, {}/{} bounded; \
         sinusoids — {}/{} bounded, mean e/A {}; step command — {}; {}.\n",
        r.id,
        r.reject_step.cancelled,
        r.reject_step.runs,
        r.reject_step.bounded,
        r.reject_step.runs,
        ratio(&r.reject_step),
        r.reject_step_from_rest.cancelled,
        r.reject_step_from_rest.runs,
        r.reject_step_from_rest.bounded,
        r.reject_step_from_rest.runs,
        r.reject_sine.bounded,
        r.reject_sine.runs,
        ratio(&r.reject_sine),
        r.step_info.map_or("no response figures (diverged)".to_string(), |i| format!(
            "rise {:.2} s, overshoot {:.1} %, 2 % settling {:.2} s",
            i.rise_time, i.overshoot, i.settling_time
        )),
        clauses.join("; "),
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
        let judge = |integral: Rejection, settled: usize| {
            integrator_added(&base, &integral, Some((settled, 20)))
        };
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
            integrator_added(&cancels_all, &winding_up, Some((0, 20))),
            IntegratorEffect::NotRequired
        );
        assert_eq!(
            integrator_added(&base, &cancelling, None),
            IntegratorEffect::Improves,
            "from rest, no nominal condition"
        );
    }

    #[test]
    fn a_variant_is_shown_after_the_compared_verdict_and_not_counted() {
        let comparison = |name: &str, circle, rest| IntegralComparison {
            integral: name.into(),
            reject_step: rejection(60, 0, 0, Grade::VP),
            nominal_settled: 20,
            integrator_added: circle,
            reject_step_from_rest: rejection(3, 2, 2, Grade::P),
            integrator_added_from_rest: rest,
        };
        let row = Table3Row {
            id: ControllerId::Saturation,
            reject_step: rejection(60, 0, 30, Grade::P),
            reject_sine: rejection(40, 0, 40, Grade::G),
            follow_step: Grade::G,
            step_info: None,
            reject_step_from_rest: rejection(3, 0, 2, Grade::P),
            integral: comparison(
                "saturation-3",
                IntegratorEffect::GoesUnstable,
                IntegratorEffect::Improves,
            ),
            variant: Some(comparison(
                "saturation-3-aw",
                IntegratorEffect::Improves,
                IntegratorEffect::NoImprovement,
            )),
            paper: [None; 3],
            paper_integrator: Some(IntegratorEffect::Improves),
        };
        let table = Table3::new(vec![row]);
        assert_eq!((table.agreements, table.compared), (0, 4));
        assert_eq!(table.agreements_from_rest, 1);
        let md = table.to_markdown();
        assert!(
            md.contains(
                "| Goes unstable (Improves) ≠ · Improves | Improves (Improves) · No improvement \
                 | saturation-3 · saturation-3-aw |"
            ),
            "{md}"
        );
        assert!(md.contains("with saturation-3-aw: steps 0/60 cancelled, 0/60 bounded"));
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
