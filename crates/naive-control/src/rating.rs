//! Ratings: turning a test's measured degradation into the paper's letters E / G / F / P / VP.
//!
//! The paper rates by hand ("qualitative attributes such as the nature of control action and
//! transient response"). We rate by a written rule (conventions §5.2), from what a control
//! engineer choosing a controller would call good or poor; the paper's letters are no input to
//! it:
//!
//! - **Does it still settle?** `settled` is the fraction of all runs (every grid value × the 20
//!   initial conditions) that settle. A controller that fails from some initial conditions
//!   somewhere in a moderate range is not "good", whatever its speed elsewhere.
//! - **How much slower?** `slowdown` is the mean, over the grid values where every run settles,
//!   of NAST at that value ÷ nominal NAST. Up to a quarter slower is a graceful degradation; twice
//!   as slow is a real loss; three times is poor.
//! - **How long does it take?** `worst_share` is the worst NAST over the fully settled grid
//!   values ÷ the horizon. The slowdown alone flatters a controller that is slow to begin
//!   with: twice as slow as 5 s is still fast, 1.1 times as slow as 120 s is not. A settling
//!   that takes a quarter of the time the runs are allowed is prompt; half of it, slow; three
//!   quarters, barely within it.
//! - **Does it chatter?** When more than a quarter of the runs chatter (see
//!   [`crate::metrics::CHATTER_FLAG_PER_SECOND`]) the grade drops one step: an actuator that
//!   switches at the integration rate is a defect in most applications, even if the body settles.
//!
//! | grade | settled | slowdown | worst NAST ÷ horizon |
//! |---|---|---|---|
//! | E | 100 % | ≤ 1.25 | ≤ 0.25 |
//! | G | ≥ 90 % | ≤ 2 | ≤ 0.5 |
//! | F | ≥ 60 % | ≤ 3 | ≤ 0.75 |
//! | P | ≥ 30 % | any | any |
//! | VP | below | any | any |
//!
//! A grade needs its settled fraction, its slowdown and its time share; a controller that
//! settles everywhere but is four times slower is P. [`RatingRule::without_time_term`] is the
//! rule without the time share, so the report can say what the term changes. A table column that groups several tests (pole
//! perturbation: imaginary and real axis; input nonlinearity: rate limit, backlash, relay, dead
//! zone) takes the mean of the tests' grade points (E = 4 … VP = 0), rounded to the nearest
//! grade, halves down. The thresholds are fields of [`RatingRule`], so a user can apply their
//! own.
//!
//! Table 3 (disturbance rejection and command following) has its own rule, written out with its
//! reasons in `report/table3.rs`; its thresholds are the fields of [`ResponseRule`], and its
//! Integrator Added column uses the phrases of [`IntegratorEffect`].

use crate::experiment::ControllerResult;
use crate::metrics::StepInfo;
use serde::{Deserialize, Serialize, Serializer};
use std::fmt;

/// A grade of the paper's scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Grade {
    /// very poor
    VP,
    /// poor
    P,
    /// fair
    F,
    /// good
    G,
    /// excellent
    E,
}

impl Grade {
    /// Grade points, VP = 0 … E = 4.
    pub fn points(self) -> u8 {
        self as u8
    }

    /// The grade of `points` (clamped to 0..=4).
    pub fn from_points(points: u8) -> Grade {
        match points {
            0 => Grade::VP,
            1 => Grade::P,
            2 => Grade::F,
            3 => Grade::G,
            _ => Grade::E,
        }
    }

    /// One grade lower (VP stays VP).
    pub fn lower(self) -> Grade {
        Grade::from_points(self.points().saturating_sub(1))
    }

    /// Parse the paper's letters.
    pub fn parse(letters: &str) -> Option<Grade> {
        Some(match letters {
            "E" => Grade::E,
            "G" => Grade::G,
            "F" => Grade::F,
            "P" => Grade::P,
            "VP" => Grade::VP,
            _ => return None,
        })
    }

    /// The mean of several grades, rounded to the nearest grade, halves down.
    pub fn mean(grades: &[Grade]) -> Option<Grade> {
        if grades.is_empty() {
            return None;
        }
        let sum: u32 = grades.iter().map(|g| g.points() as u32).sum();
        let n = grades.len() as u32;
        // nearest, with exact halves rounded down: floor((2·sum + n − 1) / (2n))
        Some(Grade::from_points(((2 * sum + n - 1) / (2 * n)) as u8))
    }
}

impl fmt::Display for Grade {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Grade::E => "E",
            Grade::G => "G",
            Grade::F => "F",
            Grade::P => "P",
            Grade::VP => "VP",
        })
    }
}

/// The thresholds of the rating rule (see the module docs for the reasons).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RatingRule {
    /// slowdown allowed for E (default: `1.25`)
    pub excellent_slowdown: f64,
    /// settled fraction needed for G (default: `0.9`)
    pub good_settled: f64,
    /// slowdown allowed for G (default: `2`)
    pub good_slowdown: f64,
    /// settled fraction needed for F (default: `0.6`)
    pub fair_settled: f64,
    /// slowdown allowed for F (default: `3`)
    pub fair_slowdown: f64,
    /// settled fraction needed for P (default: `0.3`)
    pub poor_settled: f64,
    /// share of chattering runs above which the grade drops one step (default: `0.25`)
    pub chattering_share: f64,
    /// worst NAST ÷ horizon allowed for E (default: `0.25`)
    pub excellent_time_share: f64,
    /// worst NAST ÷ horizon allowed for G (default: `0.5`)
    pub good_time_share: f64,
    /// worst NAST ÷ horizon allowed for F (default: `0.75`)
    pub fair_time_share: f64,
}

impl Default for RatingRule {
    fn default() -> Self {
        RatingRule {
            excellent_slowdown: 1.25,
            good_settled: 0.9,
            good_slowdown: 2.0,
            fair_settled: 0.6,
            fair_slowdown: 3.0,
            poor_settled: 0.3,
            chattering_share: 0.25,
            excellent_time_share: 0.25,
            good_time_share: 0.5,
            fair_time_share: 0.75,
        }
    }
}

/// What a test measured for one controller, and the grade it earns.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestRating {
    /// fraction of all runs over the grid that settled
    pub settled: f64,
    /// mean NAST ÷ nominal NAST over the fully settled grid values (`None` if there are none)
    pub slowdown: Option<f64>,
    /// worst NAST over the fully settled grid values ÷ the horizon (`None` if there are none)
    pub worst_share: Option<f64>,
    /// fraction of runs flagged as chattering
    pub chattering: f64,
    /// grid values where every run settled, of all grid values
    pub settled_points: usize,
    /// grid values
    pub points: usize,
    /// the grade
    pub grade: Grade,
}

/// The thresholds a sensitivity analysis moves, by name, with a way to move each.
type Threshold = (&'static str, fn(&mut RatingRule) -> &mut f64);

impl RatingRule {
    /// Every threshold with its field's name: what a sensitivity analysis moves.
    pub const THRESHOLDS: [Threshold; 10] = [
        ("excellent_slowdown", |r| &mut r.excellent_slowdown),
        ("good_settled", |r| &mut r.good_settled),
        ("good_slowdown", |r| &mut r.good_slowdown),
        ("fair_settled", |r| &mut r.fair_settled),
        ("fair_slowdown", |r| &mut r.fair_slowdown),
        ("poor_settled", |r| &mut r.poor_settled),
        ("chattering_share", |r| &mut r.chattering_share),
        ("excellent_time_share", |r| &mut r.excellent_time_share),
        ("good_time_share", |r| &mut r.good_time_share),
        ("fair_time_share", |r| &mut r.fair_time_share),
    ];

    /// The rule with no limit on the time share: slowdown and settled fraction only.
    pub fn without_time_term(self) -> Self {
        RatingRule {
            excellent_time_share: f64::INFINITY,
            good_time_share: f64::INFINITY,
            fair_time_share: f64::INFINITY,
            ..self
        }
    }

    /// Rate one controller's sweep against its nominal NAST, the runs having had `horizon`
    /// seconds to settle.
    pub fn rate(
        &self,
        sweep: &ControllerResult,
        nominal_nast: Option<f64>,
        horizon: f64,
    ) -> TestRating {
        let runs: usize = sweep.points.iter().map(|p| p.runs.len()).sum();
        let settled_runs: usize = sweep.points.iter().map(|p| p.settled).sum();
        let chattering_runs: usize = sweep.points.iter().map(|p| p.chattering_runs).sum();
        let ratios: Vec<f64> = sweep
            .points
            .iter()
            .filter_map(|p| Some(p.nast? / nominal_nast?))
            .collect();
        let settled = if runs == 0 {
            0.0
        } else {
            settled_runs as f64 / runs as f64
        };
        let chattering = if runs == 0 {
            0.0
        } else {
            chattering_runs as f64 / runs as f64
        };
        let slowdown =
            (!ratios.is_empty()).then(|| ratios.iter().sum::<f64>() / ratios.len() as f64);
        let worst_share = sweep
            .points
            .iter()
            .filter_map(|p| p.nast)
            .reduce(f64::max)
            .map(|worst| worst / horizon);
        let mut grade = self.grade(settled, slowdown, worst_share);
        if chattering > self.chattering_share {
            grade = grade.lower();
        }
        TestRating {
            settled,
            slowdown,
            worst_share,
            chattering,
            settled_points: ratios.len(),
            points: sweep.points.len(),
            grade,
        }
    }

    /// The grade of a settled fraction, a slowdown and a worst time share, before the
    /// chattering penalty.
    pub fn grade(&self, settled: f64, slowdown: Option<f64>, worst_share: Option<f64>) -> Grade {
        let slow = slowdown.unwrap_or(f64::INFINITY);
        let share = worst_share.unwrap_or(f64::INFINITY);
        if settled >= 1.0 && slow <= self.excellent_slowdown && share <= self.excellent_time_share {
            Grade::E
        } else if settled >= self.good_settled
            && slow <= self.good_slowdown
            && share <= self.good_time_share
        {
            Grade::G
        } else if settled >= self.fair_settled
            && slow <= self.fair_slowdown
            && share <= self.fair_time_share
        {
            Grade::F
        } else if settled >= self.poor_settled {
            Grade::P
        } else {
            Grade::VP
        }
    }
}

/// The thresholds of Table 3's rule (the rule and its reasons: `report/table3.rs`).
///
/// A run's steady-state error `e` is the peak `|q1 − r|` over the last 20 % of the horizon;
/// `A` is the disturbance's height or amplitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ResponseRule {
    /// `e` at or below which a run cancels the disturbance (default: `0.01`, the settling
    /// radius)
    pub cancelled_error: f64,
    /// `e / A` at or below which a run is bounded (default: `5`)
    pub bounded_ratio: f64,
    /// mean `e / A` of the bounded runs allowed for G (default: `1`)
    pub good_mean_ratio: f64,
    /// share of bounded runs needed for P (default: `0.5`)
    pub poor_bounded_share: f64,
    /// overshoot of the step response allowed for E, % (default: `5`)
    pub excellent_overshoot: f64,
    /// 2 % settling time of the step response allowed for E, s (default: `5`)
    pub excellent_settling_time: f64,
    /// overshoot allowed for G, % (default: `20`)
    pub good_overshoot: f64,
    /// 2 % settling time allowed for G, s (default: `15`)
    pub good_settling_time: f64,
    /// `e` of a step response that does not settle at or below which it is P (default: `0.5`)
    pub poor_step_error: f64,
}

impl Default for ResponseRule {
    fn default() -> Self {
        ResponseRule {
            cancelled_error: 0.01,
            bounded_ratio: 5.0,
            good_mean_ratio: 1.0,
            poor_bounded_share: 0.5,
            excellent_overshoot: 5.0,
            excellent_settling_time: 5.0,
            good_overshoot: 20.0,
            good_settling_time: 15.0,
            poor_step_error: 0.5,
        }
    }
}

impl ResponseRule {
    /// Whether a steady-state error `e` cancels the disturbance.
    pub fn cancels(&self, e: f64) -> bool {
        e <= self.cancelled_error
    }

    /// Whether a steady-state error `e` under a signal of size `size` is bounded.
    pub fn bounded(&self, e: f64, size: f64) -> bool {
        e <= self.bounded_ratio * size
    }

    /// The grade of a disturbance sweep of `runs` runs, `cancelled` of them cancelling it and
    /// `bounded` bounded, with `mean_ratio` the mean `e / A` of the bounded runs.
    pub fn rejection_grade(
        &self,
        runs: usize,
        cancelled: usize,
        bounded: usize,
        mean_ratio: Option<f64>,
    ) -> Grade {
        if runs > 0 && cancelled == runs {
            Grade::E
        } else if bounded == runs && mean_ratio.is_some_and(|m| m <= self.good_mean_ratio) {
            Grade::G
        } else if bounded == runs {
            Grade::F
        } else if bounded as f64 >= self.poor_bounded_share * runs as f64 {
            Grade::P
        } else {
            Grade::VP
        }
    }

    /// The grade of the unit step response: its settling time (`None`: it never settled), its
    /// figures and its steady-state error.
    pub fn step_grade(
        &self,
        settled_at: Option<f64>,
        info: Option<StepInfo>,
        error: Option<f64>,
    ) -> Grade {
        let settled = settled_at.is_some();
        let within = |overshoot: f64, time: f64| {
            info.is_some_and(|i| i.overshoot <= overshoot && i.settling_time <= time)
        };
        if settled && within(self.excellent_overshoot, self.excellent_settling_time) {
            Grade::E
        } else if settled && within(self.good_overshoot, self.good_settling_time) {
            Grade::G
        } else if settled {
            Grade::F
        } else if error.is_some_and(|e| e.is_finite() && e <= self.poor_step_error) {
            Grade::P
        } else {
            Grade::VP
        }
    }
}

/// What adding integral action does (Table 3's Integrator Added column, in the paper's words).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntegratorEffect {
    /// the controller already cancels every step disturbance
    NotRequired,
    /// the integral version cancels more, and stays robust
    Improves,
    /// the integral version cancels more, at a cost in robustness
    ImprovesButRobustnessDegrades,
    /// the integral version cancels no more and winds up
    GoesUnstable,
    /// neither better nor unstable
    NoImprovement,
}

impl IntegratorEffect {
    /// The paper's phrase.
    pub const fn as_str(self) -> &'static str {
        match self {
            IntegratorEffect::NotRequired => "Not required",
            IntegratorEffect::Improves => "Improves",
            IntegratorEffect::ImprovesButRobustnessDegrades => "Improves but robustness degrades",
            IntegratorEffect::GoesUnstable => "Goes unstable",
            IntegratorEffect::NoImprovement => "No improvement",
        }
    }
}

impl fmt::Display for IntegratorEffect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for IntegratorEffect {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grades_follow_the_table() {
        let r = RatingRule::default();
        let fast = Some(0.1);
        assert_eq!(r.grade(1.0, Some(1.1), fast), Grade::E);
        assert_eq!(r.grade(1.0, Some(1.5), fast), Grade::G);
        assert_eq!(r.grade(0.95, Some(1.1), fast), Grade::G);
        assert_eq!(r.grade(0.7, Some(2.5), fast), Grade::F);
        assert_eq!(r.grade(1.0, Some(4.0), fast), Grade::P);
        assert_eq!(r.grade(0.2, Some(1.0), fast), Grade::VP);
        assert_eq!(r.grade(0.5, None, None), Grade::P);
        // A graceful slowdown of a slow controller: the time share decides.
        assert_eq!(r.grade(1.0, Some(1.1), Some(0.3)), Grade::G);
        assert_eq!(r.grade(1.0, Some(1.1), Some(0.66)), Grade::F);
        assert_eq!(r.grade(1.0, Some(1.1), Some(0.8)), Grade::P);
        let before = r.without_time_term();
        assert_eq!(before.grade(1.0, Some(1.1), Some(0.66)), Grade::E);
    }

    #[test]
    fn every_threshold_is_moved_by_its_field_name_and_no_other() {
        let r = RatingRule::default();
        let fields = serde_json::to_value(r).unwrap();
        let fields = fields.as_object().unwrap();
        assert_eq!(fields.len(), RatingRule::THRESHOLDS.len());
        for (name, field) in RatingRule::THRESHOLDS {
            let mut moved = r;
            *field(&mut moved) *= 1.2;
            let moved = serde_json::to_value(moved).unwrap();
            for (key, value) in fields {
                let expected = value.as_f64().unwrap() * if key == name { 1.2 } else { 1.0 };
                assert_eq!(moved[key].as_f64().unwrap(), expected, "{name}: {key}");
            }
        }
    }

    #[test]
    fn means_round_to_nearest_with_halves_down() {
        assert_eq!(Grade::mean(&[Grade::E, Grade::G]), Some(Grade::G));
        assert_eq!(Grade::mean(&[Grade::E, Grade::E, Grade::G]), Some(Grade::E));
        assert_eq!(
            Grade::mean(&[Grade::F, Grade::VP, Grade::VP, Grade::E]),
            Some(Grade::P)
        );
        assert_eq!(Grade::mean(&[]), None);
        assert_eq!(Grade::VP.lower(), Grade::VP);
        assert_eq!(Grade::parse("VP"), Some(Grade::VP));
    }

    #[test]
    fn response_grades_follow_the_written_rule() {
        let r = ResponseRule::default();
        assert_eq!(r.rejection_grade(60, 60, 60, Some(0.0)), Grade::E);
        assert_eq!(r.rejection_grade(60, 10, 60, Some(1.0)), Grade::G);
        assert_eq!(r.rejection_grade(60, 10, 60, Some(1.5)), Grade::F);
        assert_eq!(r.rejection_grade(60, 0, 30, Some(0.5)), Grade::P);
        assert_eq!(r.rejection_grade(60, 0, 29, Some(0.5)), Grade::VP);
        assert_eq!(r.rejection_grade(0, 0, 0, None), Grade::F);
        assert!(r.cancels(0.01) && !r.cancels(0.011));
        assert!(r.bounded(2.5, 0.5) && !r.bounded(2.6, 0.5));
        assert_eq!(r.step_grade(None, None, Some(0.5)), Grade::P);
        assert_eq!(r.step_grade(None, None, Some(f64::INFINITY)), Grade::VP);
        assert_eq!(r.step_grade(Some(12.0), None, None), Grade::F);
    }

    #[test]
    fn integrator_effects_print_the_papers_phrases() {
        assert_eq!(
            IntegratorEffect::ImprovesButRobustnessDegrades.to_string(),
            "Improves but robustness degrades"
        );
        assert_eq!(
            serde_json::to_string(&IntegratorEffect::NotRequired).unwrap(),
            "\"Not required\""
        );
    }
}
