//! Text renderings of the library's results: aligned tables, CSV and JSON.

use anyhow::Result;
use naive_control::control::{ControllerId, SettlingBehaviour};
use naive_control::engine::AnyController;
use naive_control::experiment::StudyResult;
use naive_control::report::paper::table1_row;
use naive_control::sim::{Row, RunResult, SimConfig, Trajectory};
use naive_control::tuning::TuneResult;
use serde_json::json;
use std::fmt::Write;

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_string(), |v| format!("{v:.digits$}"))
}

/// `list` as aligned text.
pub fn controller_table() -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<16} {:<28} {:<10} {:<12} {:<9} {:>5} {:>5} {:<7} {:>4} {:>5}  parameters (nominal)",
        "id", "name", "eq.", "type", "meas.", "order", "mass", "TSB", "TST", "u_max"
    );
    for &id in ControllerId::ALL {
        let p = id.properties();
        let params = id
            .param_specs()
            .iter()
            .map(|s| format!("{}={}", s.name, trim(s.nominal)))
            .collect::<Vec<_>>()
            .join(" ");
        let _ = writeln!(
            out,
            "{:<16} {:<28} {:<10} {:<12} {:<9} {:>5} {:>5} {:<7} {:>4} {:>5}  {}",
            id.as_str(),
            p.name,
            p.equations,
            p.kind,
            p.measurements,
            p.order,
            yn(p.mass_required),
            match p.settling {
                SettlingBehaviour::Finite => "finite",
                SettlingBehaviour::Infinite => "inf",
            },
            p.settling_time_choosable.map_or("—", yn),
            yn(p.umax_choosable),
            params
        );
    }
    out.push_str("\nOverride any parameter with --set ID.PARAM=VALUE; `naive-control list --format json` gives the allowed ranges.\n");
    out.push_str("\nWhere `naive-control tune` searches (log: uniform in ln; other parameters stay fixed):\n");
    for &id in ControllerId::ALL {
        let ranges = id
            .param_specs()
            .iter()
            .filter_map(|s| {
                s.search.map(|r| {
                    format!(
                        "{} in [{}, {}]{}{}",
                        s.name,
                        trim(r.lo),
                        trim(r.hi),
                        if r.log { " log" } else { "" },
                        if s.integer { " integer" } else { "" }
                    )
                })
            })
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(out, "  {:<16} {}", id.as_str(), ranges);
    }
    out
}

fn yn(b: bool) -> &'static str {
    if b {
        "Y"
    } else {
        "N"
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// `list` as JSON.
pub fn controller_json() -> Result<String> {
    let controllers: Vec<_> = ControllerId::ALL
        .iter()
        .map(|&id| {
            json!({
                "id": id.as_str(),
                "properties": id.properties(),
                "params": id.param_specs().iter().map(|s| json!({
                    "name": s.name,
                    "nominal": s.nominal,
                    "allowed": s.allowed_text(),
                    "integer": s.integer,
                    "doc": s.doc,
                    "search": s.search.map(|r| json!({"lo": r.lo, "hi": r.hi, "log": r.log})),
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    Ok(serde_json::to_string_pretty(&json!({
        "version": naive_control::VERSION,
        "controllers": controllers
    }))? + "\n")
}

/// A study as aligned text: one line per controller and grid point.
pub fn study_table(result: &StudyResult) -> String {
    let mut out = String::new();
    let driven = result
        .controllers
        .iter()
        .flat_map(|c| &c.points)
        .any(|p| p.max_steady_state_error.is_some());
    let _ = writeln!(
        out,
        "test {} · dt {} s · horizon {} s · settling circle {}",
        result.test, result.dt, result.horizon, result.settle_radius
    );
    let _ = writeln!(
        out,
        "{:<16} {:>8} {:>9} {:>8} {:>9} {:>10} {:>11} {:>11}",
        "id",
        result.parameter.as_deref().unwrap_or("value"),
        "NAST (s)",
        "settled",
        "diverged",
        "max energy",
        "chatter /s",
        if result.test == "nominal" {
            "paper NAST"
        } else if driven {
            "max |e| end"
        } else {
            "family"
        }
    );
    let mut changed = false;
    for c in &result.controllers {
        // The paper's NAST is for its own tuning: beside a changed law it would mislead.
        let id = c.id.parse::<ControllerId>().ok();
        let as_published = id.is_some_and(|id| {
            c.integrator.is_none()
                && id
                    .nominal_params()
                    .iter()
                    .all(|(name, value)| c.params.get(name) == Some(&value))
        });
        changed |= !as_published;
        let paper = id
            .filter(|_| as_published)
            .and_then(table1_row)
            .and_then(|r| r.nast);
        // a law wrapped in the ad hoc integrator shows its gain: `pd+I0.05`
        let name = match c.integrator {
            Some(gain) => format!("{}+I{gain}", c.id),
            None => c.id.to_string(),
        };
        for p in &c.points {
            let _ = writeln!(
                out,
                "{:<16} {:>8} {:>9} {:>5}/{:<2} {:>9} {:>10} {:>11} {:>11}",
                name,
                opt(p.value, 3),
                opt(p.nast, 2),
                p.settled,
                p.runs.len(),
                p.diverged,
                opt(p.max_energy, 2),
                format!(
                    "{:.1}{}",
                    p.max_chattering,
                    if p.chattering_runs > 0 { " !" } else { "" }
                ),
                if result.test == "nominal" {
                    if as_published {
                        opt(paper, 2)
                    } else {
                        "(changed)".to_string()
                    }
                } else if driven {
                    opt(p.max_steady_state_error, 4)
                } else {
                    p.family
                        .as_ref()
                        .map(|f| {
                            f.iter()
                                .map(|(k, v)| format!("{k}={v}"))
                                .collect::<Vec<_>>()
                                .join(" ")
                        })
                        .unwrap_or_default()
                }
            );
        }
    }
    let _ = writeln!(
        out,
        "NAST: the largest settling time over the runs, — unless all settle. `!`: chattering above {} sign changes/s.",
        result.chattering_threshold
    );
    if changed && result.test == "nominal" {
        let _ = writeln!(
            out,
            "paper NAST: the paper's figure for its own tuning, not shown for a controller changed with --set or --integrator."
        );
    }
    if driven {
        let _ = writeln!(
            out,
            "max |e| end: the largest |q1 − r| over the last 20 % of the horizon (steady-state error)."
        );
    }
    for c in &result.controllers {
        for r in c.points.iter().flat_map(|p| &p.runs) {
            if let Some(info) = &r.step_info {
                let _ = writeln!(
                    out,
                    "{:<16} RiseTime {:.3} s  Overshoot {:.1} %  PeakTime {:.3} s  SettlingTime {:.3} s  SteadyStateValue {:.4}",
                    c.id, info.rise_time, info.overshoot, info.peak_time, info.settling_time, info.steady_state_value
                );
            }
        }
    }
    out
}

/// A study as CSV: one row per run.
pub fn study_csv(result: &StudyResult) -> String {
    let mut out = String::from(
        "test,id,value,family,q10,q20,outcome,ast,energy,peak_u,peak_command,chattering,end_time,steady_state_error\n",
    );
    let cell = |v: Option<f64>| v.map_or(String::new(), csv_number);
    for c in &result.controllers {
        for p in &c.points {
            for r in &p.runs {
                let family = p
                    .family
                    .as_ref()
                    .map(|f| {
                        f.iter()
                            .map(|(k, v)| format!("{k}={v}"))
                            .collect::<Vec<_>>()
                            .join(";")
                    })
                    .unwrap_or_default();
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    result.test,
                    c.id,
                    cell(p.value),
                    family,
                    r.q10,
                    r.q20,
                    r.outcome,
                    cell(r.ast),
                    cell(r.energy),
                    csv_number(r.peak_u),
                    csv_number(r.peak_command),
                    csv_number(r.chattering),
                    csv_number(r.end_time),
                    cell(r.steady_state_error)
                );
            }
        }
    }
    out
}

/// The CSV header of a trajectory whose controller has `states` states.
pub fn trajectory_csv_header(states: usize) -> String {
    let mut out = String::from("t,q1,q2");
    for k in 0..states {
        let _ = write!(out, ",xc{}", k + 1);
    }
    out.push_str(",u,u_applied\n");
    out
}

/// Append one trajectory sample to `out` as a CSV line (non-finite values as empty fields).
pub fn trajectory_csv_row(out: &mut String, row: &Row<'_>) {
    let _ = write!(
        out,
        "{},{},{}",
        csv_number(row.t),
        csv_number(row.body[0]),
        csv_number(row.body[1])
    );
    for &v in row.controller {
        let _ = write!(out, ",{}", csv_number(v));
    }
    let _ = writeln!(
        out,
        ",{},{}",
        csv_number(row.command),
        csv_number(row.applied)
    );
}

/// A number in a CSV cell: as written, or an empty field when not finite (JSON writes `null`
/// for the same values).
fn csv_number(v: f64) -> String {
    if v.is_finite() {
        naive_control::params::format_number(v)
    } else {
        String::new()
    }
}

/// A trajectory and its run's metrics as JSON.
pub fn trajectory_json(
    law: &AnyController,
    config: &SimConfig,
    run: &RunResult,
    trajectory: &Trajectory,
) -> Result<String> {
    let states: Vec<Vec<f64>> = (0..trajectory.controller_dim)
        .map(|k| {
            (0..trajectory.len())
                .map(|i| trajectory.controller_state(i)[k])
                .collect()
        })
        .collect();
    let params: serde_json::Map<String, serde_json::Value> = law
        .params()
        .iter()
        .map(|(k, v)| (k.to_string(), json!(v)))
        .collect();
    let doc = json!({
        "id": law.name(),
        "params": params,
        "q10": run.q10,
        "q20": run.q20,
        "dt": config.dt,
        "horizon": config.horizon,
        "version": naive_control::VERSION,
        "outcome": run.outcome.name(),
        "ast": run.ast(),
        "energy": run.energy,
        "peak_u": run.peak_applied,
        "peak_command": run.peak_command,
        "chattering": run.chattering,
        "end_time": run.end_time,
        "samples": {
            "t": trajectory.t,
            "q1": trajectory.body.iter().map(|b| b[0]).collect::<Vec<_>>(),
            "q2": trajectory.body.iter().map(|b| b[1]).collect::<Vec<_>>(),
            "controller_states": states,
            "u": trajectory.command,
            "u_applied": trajectory.applied,
        }
    });
    Ok(serde_json::to_string_pretty(&doc)? + "\n")
}

/// A tuning as aligned text: the paper's tuning and the tuner's side by side, and the command
/// that reproduces the tuned NAST.
pub fn tune_table(result: &TuneResult) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} — {} objective, {} evaluations (budget {}, seed {}), free: {}",
        result.id,
        result.objective,
        result.evaluations,
        result.budget,
        result.seed,
        result.free.join(", ")
    );
    let _ = writeln!(out, "{:<16} {:>20} {:>20}", "", "paper", "tuned");
    for name in &result.free {
        let value = |v: &naive_control::tuning::ParamValues| {
            v.get(name).map_or("—".to_string(), |x| format!("{x}"))
        };
        let mark = if result.at_bounds.contains(name) {
            "  (on the end of its search range)"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "{:<16} {:>20} {:>20}{mark}",
            name,
            value(&result.baseline_params),
            value(&result.params)
        );
    }
    let cell = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3}"));
    let rows: [(&str, String, String); 4] = [
        (
            "NAST (s)",
            cell(result.baseline.nast),
            cell(result.tuned.nast),
        ),
        (
            "settled",
            format!("{}/20", result.baseline.settled),
            format!("{}/20", result.tuned.settled),
        ),
        (
            "energy",
            cell(result.baseline.energy),
            cell(result.tuned.energy),
        ),
        (
            "robust (s)",
            format!(
                "{} ({}/{})",
                cell(result.baseline.robust_nast),
                result.baseline.robust_settled,
                result.baseline.robust_runs
            ),
            format!(
                "{} ({}/{})",
                cell(result.tuned.robust_nast),
                result.tuned.robust_settled,
                result.tuned.robust_runs
            ),
        ),
    ];
    for (label, paper, tuned) in rows {
        let _ = writeln!(out, "{label:<16} {paper:>20} {tuned:>20}");
    }
    let _ = writeln!(out, "reproduce: {}", result.nominal_command());
    out
}
