//! The paper's published numbers, kept as reference data to compare against — never as
//! expected results: the paper has misprints (conventions, Appendix B), and our figures come from our runs.

use crate::control::ControllerId;
use crate::rating::Grade::{self, E, F, G, P, VP};
use crate::rating::IntegratorEffect::{
    self, GoesUnstable, Improves, ImprovesButRobustnessDegrades, NotRequired,
};

/// A row of the paper's Table 1 numeric columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTable1Row {
    /// controller
    pub id: ControllerId,
    /// published NAST, s (`None` where the paper prints "—")
    pub nast: Option<f64>,
    /// published maximum energy (`None` where the paper prints "—")
    pub max_energy: Option<f64>,
}

/// Table 1 as published (NAST and Max. Energy columns).
pub const TABLE1: &[PaperTable1Row] = &[
    row(ControllerId::Pd, Some(23.33), Some(14.73)),
    row(ControllerId::LqgFullState, Some(20.30), Some(11.08)),
    row(ControllerId::LqgOutput, Some(17.58), Some(10.31)),
    row(ControllerId::MinimumTime, Some(13.89), Some(13.12)),
    row(ControllerId::MinimumEnergyOpenLoop, None, None),
    row(
        ControllerId::MinimumEnergyClosedLoop,
        Some(24.85),
        Some(20.46),
    ),
    row(ControllerId::Saturation, Some(36.77), Some(5.03)),
    row(ControllerId::TrapDoor, Some(20.63), Some(14.29)),
    row(
        ControllerId::DiscontinuousSlidingMode,
        Some(62.60),
        Some(4.85),
    ),
    row(ControllerId::ContinuousSlidingMode, Some(36.77), Some(5.09)),
    row(ControllerId::Homogeneous, Some(25.45), Some(14.29)),
    row(ControllerId::DirectAdaptive, Some(48.50), Some(13.00)),
    row(ControllerId::Universal, None, None),
];

const fn row(id: ControllerId, nast: Option<f64>, max_energy: Option<f64>) -> PaperTable1Row {
    PaperTable1Row {
        id,
        nast,
        max_energy,
    }
}

/// The published Table 1 row of a controller.
pub fn table1_row(id: ControllerId) -> Option<&'static PaperTable1Row> {
    TABLE1.iter().find(|r| r.id == id)
}

/// The columns of Table 2 ("Performance summary for stabilization").
pub const TABLE2_COLUMNS: [&str; 5] = [
    "Mass Variation",
    "Pole Perturbation",
    "Measurement Delay",
    "Unmodeled Dynamics",
    "Input Nonlinear",
];

/// Table 2 as published: the paper's letters per controller, in the column order above.
pub const TABLE2: &[(ControllerId, [Grade; 5])] = &[
    (ControllerId::Pd, [G, G, G, G, F]),
    (ControllerId::LqgFullState, [G, G, E, G, F]),
    (ControllerId::LqgOutput, [P, VP, E, P, P]),
    (ControllerId::MinimumTime, [F, F, VP, G, VP]),
    (ControllerId::MinimumEnergyClosedLoop, [F, F, P, P, F]),
    (ControllerId::Saturation, [G, G, G, G, G]),
    (ControllerId::TrapDoor, [P, P, VP, VP, P]),
    (ControllerId::DiscontinuousSlidingMode, [F, G, VP, F, F]),
    (ControllerId::ContinuousSlidingMode, [G, G, F, F, G]),
    (ControllerId::Homogeneous, [G, G, G, F, G]),
    (ControllerId::DirectAdaptive, [P, VP, P, VP, F]),
];

/// The paper's Table 2 letters of a controller.
pub fn table2_row(id: ControllerId) -> Option<[Grade; 5]> {
    TABLE2.iter().find(|(c, _)| *c == id).map(|(_, l)| *l)
}

/// A row of the paper's Table 3 ("Performance summary for disturbance rejection and command
/// following").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTable3Row {
    /// controller
    pub id: ControllerId,
    /// the letters of Reject Step, Reject Sine and Follow Step
    pub letters: [Grade; 3],
    /// Integrator Added
    pub integrator: IntegratorEffect,
}

/// Table 3 as published.
pub const TABLE3: &[PaperTable3Row] = &[
    row3(ControllerId::Pd, [G, F, F], Improves),
    row3(ControllerId::LqgFullState, [F, F, F], Improves),
    row3(ControllerId::LqgOutput, [P, P, P], Improves),
    row3(ControllerId::MinimumTime, [E, E, E], NotRequired),
    row3(
        ControllerId::MinimumEnergyClosedLoop,
        [F, P, G],
        ImprovesButRobustnessDegrades,
    ),
    row3(ControllerId::Saturation, [VP, P, F], Improves),
    row3(ControllerId::TrapDoor, [P, VP, VP], GoesUnstable),
    row3(
        ControllerId::DiscontinuousSlidingMode,
        [VP, F, F],
        ImprovesButRobustnessDegrades,
    ),
    row3(
        ControllerId::ContinuousSlidingMode,
        [P, F, G],
        ImprovesButRobustnessDegrades,
    ),
    row3(ControllerId::Homogeneous, [F, F, F], Improves),
    row3(ControllerId::DirectAdaptive, [E, E, VP], Improves),
];

const fn row3(
    id: ControllerId,
    letters: [Grade; 3],
    integrator: IntegratorEffect,
) -> PaperTable3Row {
    PaperTable3Row {
        id,
        letters,
        integrator,
    }
}

/// The published Table 3 row of a controller.
pub fn table3_row(id: ControllerId) -> Option<&'static PaperTable3Row> {
    TABLE3.iter().find(|r| r.id == id)
}
