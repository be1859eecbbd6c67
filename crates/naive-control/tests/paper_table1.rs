//! Agreement with the paper's Table 1 (conventions §5.1): the cells of our nominal study that
//! agree with the published NAST and maximum energy, each checked against the paper's number,
//! so that a change moving a result away from the paper fails here.
//!
//! The other tests compare the engine with its own runs (a tuning against its starting point, a
//! study against the same study elsewhere); this one is the only comparison with the paper.

use naive_control::control::ControllerId::{self, *};
use naive_control::experiment::Study;
use naive_control::report::measured::Measured;
use naive_control::report::paper::table1_row;
use naive_control::report::table1::{Table1, AGREEMENT_TOLERANCE};
use naive_control::sim::SimConfig;

/// The controllers whose NAST agrees with the paper's at the default step and horizon.
const NAST_AGREES: [ControllerId; 9] = [
    Pd,
    MinimumTime,
    MinimumEnergyOpenLoop,
    MinimumEnergyClosedLoop,
    Saturation,
    DiscontinuousSlidingMode,
    ContinuousSlidingMode,
    Homogeneous,
    Universal,
];

/// The controllers whose maximum energy agrees with the paper's.
const ENERGY_AGREES: [ControllerId; 10] = [
    Pd,
    LqgFullState,
    LqgOutput,
    MinimumTime,
    MinimumEnergyOpenLoop,
    Saturation,
    DiscontinuousSlidingMode,
    ContinuousSlidingMode,
    Homogeneous,
    Universal,
];

/// The rule of §5.1, written out from the paper's value: both undefined, or both defined and
/// within 2 % of the paper's.
fn agrees_with_the_paper(ours: Option<f64>, paper: Option<f64>) -> bool {
    match (ours, paper) {
        (None, None) => true,
        (Some(ours), Some(paper)) => (ours - paper).abs() <= 0.02 * paper,
        _ => false,
    }
}

#[test]
fn the_table1_cells_that_agree_with_the_paper_keep_agreeing() {
    assert_eq!(AGREEMENT_TOLERANCE, 0.02);
    let controllers = ControllerId::table1()
        .iter()
        .map(|id| id.build_nominal().unwrap())
        .collect();
    let study = Measured::run(&Study::nominal(controllers, SimConfig::default()), &|| {});
    let table = Table1::build(&study, None);
    let row = |id: ControllerId| table.rows.iter().find(|r| r.id == id).unwrap();
    let paper = |id: ControllerId| table1_row(id).expect("a row of the paper's Table 1");
    for id in NAST_AGREES {
        let (ours, theirs) = (row(id).nast, paper(id).nast);
        assert!(
            agrees_with_the_paper(ours, theirs),
            "{id}: NAST {ours:?}, the paper's {theirs:?}"
        );
        assert!(
            row(id).nast_agrees,
            "{id}: Table 1 does not say the NAST agrees"
        );
    }
    for id in ENERGY_AGREES {
        let (ours, theirs) = (row(id).max_energy, paper(id).max_energy);
        assert!(
            agrees_with_the_paper(ours, theirs),
            "{id}: max. energy {ours:?}, the paper's {theirs:?}"
        );
        assert!(
            row(id).energy_agrees,
            "{id}: Table 1 does not say the energy agrees"
        );
    }
    assert!(table.agreements >= NAST_AGREES.len() + ENERGY_AGREES.len());
    // The two LQG NASTs agree with the paper's entries crossed (§5.1: the paper's two entries
    // may be swapped).
    for (ours, theirs) in [(LqgFullState, LqgOutput), (LqgOutput, LqgFullState)] {
        let (nast, published) = (row(ours).nast, paper(theirs).nast);
        assert!(
            agrees_with_the_paper(nast, published),
            "{ours}: NAST {nast:?}, the paper's {theirs} entry {published:?}"
        );
    }
}
