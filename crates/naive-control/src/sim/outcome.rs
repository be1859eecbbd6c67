//! How a run ended, and what it measured.

use serde::Serialize;

/// Why a run stopped (conventions §1.6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    /// `|(q1, q2)| ≤ r` held from `at` (the last inward crossing) to the horizon, and `at` is
    /// no later than the late fraction (90 %) of the horizon.
    Settled {
        /// the achieved settling time, s
        at: f64,
    },
    /// Outside the settling circle at the horizon, or inside only since after 90 % of it.
    NotSettled {
        /// the last inward crossing, if the run ended inside but too late to count
        late_entry: Option<f64>,
    },
    /// The state became non-finite or left the divergence ball; the run stopped there.
    Diverged {
        /// time of divergence, s
        at: f64,
    },
}

impl Outcome {
    /// The achieved settling time, if the run settled.
    pub fn ast(&self) -> Option<f64> {
        match *self {
            Outcome::Settled { at } => Some(at),
            _ => None,
        }
    }

    /// `settled`, `not_settled` or `diverged` (the JSON names).
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Settled { .. } => "settled",
            Outcome::NotSettled { .. } => "not_settled",
            Outcome::Diverged { .. } => "diverged",
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Outcome::Settled { at } => write!(f, "settled at t = {} s", instant(at)),
            Outcome::NotSettled { late_entry: None } => write!(f, "not settled"),
            Outcome::NotSettled {
                late_entry: Some(t),
            } => write!(f, "not settled (entered only at t = {} s)", instant(t)),
            Outcome::Diverged { at } => write!(f, "diverged at t = {} s", instant(at)),
        }
    }
}

/// An instant in words: to the millisecond, as a reader compares settling times, or in
/// exponent notation from 10⁶ s on, where a fixed decimal form would run to hundreds of digits.
fn instant(t: f64) -> String {
    if t.abs() < 1e6 {
        format!("{t:.3}")
    } else {
        crate::params::format_number(t)
    }
}

/// The measurements of one run from one initial condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunResult {
    /// initial position `q1(0)`
    pub q10: f64,
    /// initial velocity `q2(0)`
    pub q20: f64,
    /// how it ended
    pub outcome: Outcome,
    /// `∫₀^AST sat(u)² dt` (settled runs only)
    pub energy: Option<f64>,
    /// peak `|sat(u)|`, the applied input
    pub peak_applied: f64,
    /// peak `|u|`, the controller's command before saturation
    pub peak_command: f64,
    /// sign changes of the applied input per second after the first second
    pub chattering: f64,
    /// RK4 steps taken (restart instants split a step in two)
    pub steps: u64,
    /// when the run ended: the horizon, the divergence, or an early stop, s
    pub end_time: f64,
    /// the first two settled states when the run ended: the body's `(q1, q2)` on the paper's
    /// plants (zero where a plant has fewer)
    pub final_body: [f64; 2],
    /// peak `|q1 − r|` over the last 20 % of the horizon, for runs driven by a disturbance or
    /// a reference (`None` otherwise, and for diverged runs)
    pub steady_state_error: Option<f64>,
}

impl RunResult {
    /// The achieved settling time, if the run settled.
    pub fn ast(&self) -> Option<f64> {
        self.outcome.ast()
    }
}
