//! The property columns of Table 1 as typed data: what kind of law a controller is, what it
//! measures, its order and what it lets the designer choose. The JSON and the tables print
//! them in the paper's words ("LTI, Cont.", "q1, q2").

use serde::{Serialize, Serializer};
use std::fmt;

/// Theoretical settling behaviour (Table 1, "TSB").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SettlingBehaviour {
    /// reaches the origin in finite time under nominal conditions
    Finite,
    /// approaches the origin asymptotically
    Infinite,
}

/// How a law's map from measurement to command depends on the state and time (Table 1,
/// first half of "Type").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Linearity {
    /// linear time-invariant
    Lti,
    /// linear time-varying
    Ltv,
    /// nonlinear time-invariant
    Nlti,
    /// nonlinear time-varying
    Nltv,
}

/// Whether the command is a continuous function of the state (Table 1, second half of
/// "Type").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Continuity {
    /// continuous control signal
    Continuous,
    /// discontinuous control signal (switching or restarting laws)
    Discontinuous,
}

/// Table 1's "Type" column: linearity and continuity.
///
/// ```
/// use naive_control::control::{Continuity, LawKind, Linearity};
/// let kind = LawKind::new(Linearity::Nlti, Continuity::Discontinuous);
/// assert_eq!(kind.to_string(), "NLTI, Disc.");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LawKind {
    /// LTI, LTV, NLTI or NLTV
    pub linearity: Linearity,
    /// continuous or discontinuous control signal
    pub continuity: Continuity,
}

impl LawKind {
    /// A kind from its two halves.
    pub const fn new(linearity: Linearity, continuity: Continuity) -> Self {
        LawKind {
            linearity,
            continuity,
        }
    }
}

impl fmt::Display for LawKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let linearity = match self.linearity {
            Linearity::Lti => "LTI",
            Linearity::Ltv => "LTV",
            Linearity::Nlti => "NLTI",
            Linearity::Nltv => "NLTV",
        };
        let continuity = match self.continuity {
            Continuity::Continuous => "Cont.",
            Continuity::Discontinuous => "Disc.",
        };
        write!(f, "{linearity}, {continuity}")
    }
}

impl Serialize for LawKind {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

/// Table 1's "Meas. Reqd." column: what the law reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measurements {
    /// position and velocity, `q1, q2`
    FullState,
    /// position only, `q1`
    Position,
    /// only the initial state `q10, q20` (an open-loop law)
    InitialState,
    /// the plant's outputs `y` (a law of one's own reading more than position and velocity)
    Outputs,
}

impl Measurements {
    /// The paper's words: `q1, q2`, `q1` or `q10, q20`.
    pub fn as_str(self) -> &'static str {
        match self {
            Measurements::FullState => "q1, q2",
            Measurements::Position => "q1",
            Measurements::InitialState => "q10, q20",
            Measurements::Outputs => "y",
        }
    }
}

impl fmt::Display for Measurements {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for Measurements {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

/// The property columns of Table 1, as data of each controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Properties {
    /// the paper's name of the controller
    pub name: &'static str,
    /// the paper's equation numbers for the law
    pub equations: &'static str,
    /// "Type": LTI/LTV/NLTI/NLTV and continuous/discontinuous control signal
    pub kind: LawKind,
    /// "Meas. Reqd."
    pub measurements: Measurements,
    /// "Order": number of controller states
    pub order: u8,
    /// "Mass Reqd.?"
    pub mass_required: bool,
    /// "TSB"
    pub settling: SettlingBehaviour,
    /// "TST Choose?" (`None` where the theoretical settling time is infinite)
    pub settling_time_choosable: Option<bool>,
    /// "u_max Choose?"
    pub umax_choosable: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_and_measurements_print_in_the_papers_words() {
        let cases = [
            (Linearity::Lti, Continuity::Continuous, "LTI, Cont."),
            (Linearity::Ltv, Continuity::Continuous, "LTV, Cont."),
            (Linearity::Nlti, Continuity::Discontinuous, "NLTI, Disc."),
            (Linearity::Nltv, Continuity::Discontinuous, "NLTV, Disc."),
        ];
        for (linearity, continuity, words) in cases {
            let kind = LawKind::new(linearity, continuity);
            assert_eq!(kind.to_string(), words);
            assert_eq!(serde_json::to_value(kind).unwrap(), words);
        }
        assert_eq!(serde_json::to_value(Measurements::Position).unwrap(), "q1");
        assert_eq!(Measurements::InitialState.to_string(), "q10, q20");
    }
}
