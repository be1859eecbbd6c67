//! Convergence in the step (conventions §1.8): halving `dt` changes each NAST by less than the
//! larger of 0.5 % and 0.02 s; a law whose discontinuous input chatters may be exempted with a
//! weaker bound, listed below.

use naive_control::control::{Continuity, ControllerId};
use naive_control::experiment::{PointResult, Runner, Study, StudyResult};
use naive_control::sim::SimConfig;
use std::sync::OnceLock;

/// Controllers exempt from the convergence tolerance because their discontinuous law chatters,
/// with the weaker bound they must still meet (relative change of NAST). The list is empty:
/// every controller, `dsmc`'s chattering sliding mode included, is held to the tolerance. The
/// test prints each NAST at both steps.
const CHATTERING: &[(ControllerId, f64)] = &[];

/// The convergence tolerance on a NAST change (conventions §1.8): max(0.5 % of NAST, 0.02 s).
fn spec_tolerance(nast: f64) -> f64 {
    (0.005 * nast).max(0.02)
}

fn nominal_study(dt: f64) -> StudyResult {
    let controllers = ControllerId::ALL
        .iter()
        .map(|id| id.build_nominal().unwrap())
        .collect();
    Runner::new(&Study::nominal(
        controllers,
        SimConfig::new(dt, 200.0).unwrap(),
    ))
    .run()
}

fn show(v: Option<f64>) -> String {
    v.map_or("—".to_string(), |v| format!("{v:.6}"))
}

/// The largest change of a run's AST between the two steps, over runs settled at both.
fn largest_run_change(coarse: &PointResult, fine: &PointResult) -> f64 {
    coarse
        .runs
        .iter()
        .zip(&fine.runs)
        .filter_map(|(a, b)| Some((a.ast? - b.ast?).abs()))
        .fold(0.0, f64::max)
}

/// The nominal study at dt = 1e-3 and at 5e-4, computed once for the tests of this file.
fn studies() -> &'static (StudyResult, StudyResult) {
    static STUDIES: OnceLock<(StudyResult, StudyResult)> = OnceLock::new();
    STUDIES.get_or_init(|| (nominal_study(1e-3), nominal_study(5e-4)))
}

#[test]
fn halving_the_step_leaves_every_nast_within_the_spec_tolerance() {
    let (coarse, fine) = studies();
    let mut failures = Vec::new();
    eprintln!(
        "{:<16} {:>12} {:>12} {:>10} {:>8} {:>8} {:>12}",
        "id", "NAST 1e-3", "NAST 5e-4", "|Δ| s", "settled", "settled", "max run |Δ|"
    );
    for &id in ControllerId::ALL {
        let a = &coarse.controller(id.as_str()).unwrap().points[0];
        let b = &fine.controller(id.as_str()).unwrap().points[0];
        let run_change = largest_run_change(a, b);
        eprintln!(
            "{:<16} {:>12} {:>12} {:>10} {:>8} {:>8} {:>12.2e}",
            id.as_str(),
            show(a.nast),
            show(b.nast),
            show(a.nast.zip(b.nast).map(|(x, y)| (x - y).abs())),
            a.settled,
            b.settled,
            run_change
        );
        if a.settled != b.settled || a.diverged != b.diverged {
            failures.push(format!(
                "{id}: settled {} vs {}, diverged {} vs {}",
                a.settled, b.settled, a.diverged, b.diverged
            ));
        }
        for (ra, rb) in a.runs.iter().zip(&b.runs) {
            if ra.outcome != rb.outcome {
                failures.push(format!(
                    "{id} ({:.3}, {:.3}): {} at dt = 1e-3, {} at dt = 5e-4",
                    ra.q10, ra.q20, ra.outcome, rb.outcome
                ));
            }
        }
        let exemption = CHATTERING.iter().find(|(c, _)| *c == id).map(|&(_, r)| r);
        match (a.nast, b.nast) {
            (Some(x), Some(y)) => {
                let change = (x - y).abs();
                let allowed = match exemption {
                    Some(relative) => relative * y,
                    None => spec_tolerance(y),
                };
                if change >= allowed {
                    failures.push(format!(
                        "{id}: NAST {x} at dt = 1e-3, {y} at dt = 5e-4, change {change} ≥ {allowed}"
                    ));
                }
            }
            // NAST undefined at both steps (not every run settled): the settled counts and the
            // outcomes run by run were compared above.
            (None, None) => {}
            (x, y) => failures.push(format!("{id}: NAST {x:?} vs {y:?}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Chattering is said in the output (conventions §1.7): the runs of a law that switches at
/// nearly every step are flagged at both steps, and among the paper's tunings only
/// discontinuous laws (Table 1 type "Disc.") are. (The tuner's integral laws are left out: the
/// tuned `homogeneous-3`, with gains on the ends of their ranges and α ≈ 0.3, is nearly
/// bang-bang and can chatter.)
#[test]
fn chattering_is_flagged_for_the_discontinuous_sliding_mode_only() {
    let (coarse, fine) = studies();
    for study in [coarse, fine] {
        for &id in ControllerId::table1() {
            let point = &study.controller(id.as_str()).unwrap().points[0];
            if point.chattering_runs > 0 {
                assert!(
                    id.properties().kind.continuity == Continuity::Discontinuous,
                    "{id} ({}) flagged as chattering at dt = {}",
                    id.properties().kind,
                    study.settings.dt
                );
            }
            for run in &point.runs {
                assert_eq!(
                    run.chattering_flag,
                    run.chattering > study.chattering_threshold
                );
            }
        }
        let dsmc = &study.controller("dsmc").unwrap().points[0];
        assert!(
            dsmc.chattering_runs > 0,
            "dsmc not flagged at dt = {}",
            study.settings.dt
        );
    }
}

/// Every run that settles at both steps must be converged on its own, to the convergence
/// tolerance of a NAST (conventions §1.8) — a stricter check than on the maximum, and the only
/// one for controllers whose NAST is undefined (`min-energy-ol`, which does not settle from
/// every initial condition).
///
/// It checks in particular the restarted laws' last RK4 stage of a cycle: that stage must see
/// the law at `τ = t_f` exactly, its left limit (conventions §1.2). A stage one ulp past `t_f`
/// would see the shut-off branch, and the restarted laws would converge only at first order.
#[test]
fn every_settled_run_is_converged_in_dt() {
    let (coarse, fine) = studies();
    let mut failures = Vec::new();
    for &id in ControllerId::ALL {
        let a = &coarse.controller(id.as_str()).unwrap().points[0];
        let b = &fine.controller(id.as_str()).unwrap().points[0];
        for (ra, rb) in a.runs.iter().zip(&b.runs) {
            if let (Some(x), Some(y)) = (ra.ast, rb.ast) {
                if (x - y).abs() >= spec_tolerance(y) {
                    failures.push(format!(
                        "{id} ({:.3}, {:.3}): AST {x} at dt = 1e-3, {y} at dt = 5e-4",
                        ra.q10, ra.q20
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
