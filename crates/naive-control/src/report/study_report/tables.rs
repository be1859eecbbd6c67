//! The tables of a study file's report, each built once from its results and rendered into the
//! section's Markdown and onto the page (see [`super::super::table`]).

use super::super::margins::margin_text_towards;
use super::super::table::{Cell, Column, Table};
use super::super::table1::is_converged;
use super::TuningRecord;
use crate::experiment::{ControllerResult, StudyResult};
use crate::params::format_number;
use crate::robustness::montecarlo::ControllerSummary;
use crate::robustness::{ControllerWorst, KeyMarginsResult, WorstCaseResult};
use crate::scenario::Direction;

/// Seconds to two decimals, `—` for none.
fn seconds(value: Option<f64>) -> String {
    value.map_or_else(|| "—".to_string(), |v| format!("{v:.2}"))
}

/// The nominal table: per controller, what settled, NAST at `dt` and at `dt/2` and whether
/// they agree (conventions §1.8), the largest energy and chattering rate over its runs.
/// `at_dt` and `at_half` are the nominal study at the file's step and at half of it.
pub fn nominal_table(at_dt: &StudyResult, at_half: &StudyResult) -> Table {
    let columns = vec![
        Column::left("controller"),
        Column::right("settled"),
        Column::right("diverged"),
        Column::right("NAST (s)"),
        Column::right("NAST at dt/2 (s)"),
        Column::left("converged"),
        Column::right("max energy"),
        Column::right("max chattering (1/s)"),
        Column::right("chattering runs"),
    ];
    let rows = at_dt
        .controllers
        .iter()
        .zip(&at_half.controllers)
        .filter_map(|(c, half)| {
            let point = c.points.first()?;
            let half_nast = half.points.first().and_then(|p| p.nast);
            let converged = is_converged(point.nast, half_nast);
            Some(vec![
                Cell::code(&*c.id),
                Cell::number(
                    format!("{}/{}", point.settled, point.runs.len()),
                    Some(point.settled as f64),
                ),
                Cell::number(point.diverged.to_string(), Some(point.diverged as f64)),
                Cell::number(seconds(point.nast), point.nast),
                Cell::number(seconds(half_nast), half_nast),
                Cell::text(if converged { "yes" } else { "no" }).differing(!converged),
                Cell::number(
                    point
                        .max_energy
                        .map_or_else(|| "—".to_string(), |e| format!("{e:.3}")),
                    point.max_energy,
                ),
                Cell::number(
                    format!("{:.2}", point.max_chattering),
                    Some(point.max_chattering),
                ),
                Cell::number(
                    point.chattering_runs.to_string(),
                    Some(point.chattering_runs as f64),
                ),
            ])
        })
        .collect();
    Table::new(
        "nominal",
        "Nominal: every controller from every initial condition, at dt and at dt/2",
        columns,
        rows,
    )
}

/// The sweep as a table: a row per sweep point, a column per controller, each cell its NAST
/// or how many runs settled. `points` names each point's values.
pub fn sweep_table(result: &StudyResult, points: &[String]) -> Table {
    let mut columns = vec![Column::left("point")];
    columns.extend(result.controllers.iter().map(|c| Column::right(&*c.id)));
    let cell = |c: &ControllerResult, k: usize| match c.points.get(k) {
        Some(p) => match p.nast {
            Some(nast) => Cell::number(format!("{nast:.2}"), Some(nast)),
            None => Cell::number(format!("— ({}/{})", p.settled, p.runs.len()), None),
        },
        None => Cell::text("—"),
    };
    let rows = points
        .iter()
        .enumerate()
        .map(|(k, words)| {
            let mut row = vec![Cell::text(words)];
            row.extend(result.controllers.iter().map(|c| cell(c, k)));
            row
        })
        .collect();
    Table::new(
        "sweep",
        "Sweep: NAST (s) at each point; — (settled/runs) where not every run settles",
        columns,
        rows,
    )
}

/// The margins over condition keys: per key and controller, the nominal value and the margin
/// below and above it (`n/a` where the key has no room that way).
pub fn key_margins_table(result: &KeyMarginsResult) -> Table {
    let text = |margin: &Option<crate::robustness::Margin<_>>, direction| {
        margin
            .as_ref()
            .map_or_else(|| "n/a".to_string(), |m| margin_text_towards(m, direction))
    };
    let value = |margin: &Option<crate::robustness::Margin<_>>| margin.as_ref()?.margin;
    let columns = vec![
        Column::left("key"),
        Column::right("nominal"),
        Column::left("controller"),
        Column::right("lower"),
        Column::right("upper"),
    ];
    let mut rows = Vec::new();
    for key in &result.keys {
        for c in &key.controllers {
            let notes = |m: &Option<crate::robustness::Margin<_>>| {
                m.iter()
                    .filter_map(|m| m.note.clone())
                    .chain(
                        m.iter()
                            .map(|m| format!("{} conditions simulated", m.probes)),
                    )
                    .collect::<Vec<_>>()
            };
            rows.push(vec![
                Cell::code(&*key.key),
                Cell::number(format_number(key.nominal), Some(key.nominal)),
                Cell::code(&*c.id),
                Cell::number(text(&c.down, Direction::Down), value(&c.down))
                    .with_details(notes(&c.down)),
                Cell::number(text(&c.up, Direction::Up), value(&c.up)).with_details(notes(&c.up)),
            ]);
        }
    }
    Table::new(
        "key-margins",
        "Margins over condition keys: how far each key may move from the file's condition \
         before some initial condition stops settling",
        columns,
        rows,
    )
}

/// The Monte Carlo's summary: per controller the probability of settling with its 95 % Wilson
/// interval, the NAST quantiles and the worst sample with the command that runs it again.
pub fn montecarlo_table(summary: &[ControllerSummary]) -> Table {
    let columns = vec![
        Column::left("controller"),
        Column::right("settled"),
        Column::right("P(settle)"),
        Column::right("95 % Wilson"),
        Column::right("NAST 50 % (s)"),
        Column::right("NAST 90 % (s)"),
        Column::right("NAST 99 % (s)"),
        Column::right("worst sample"),
        Column::right("its NAST (s)"),
    ];
    let quantile = |q: Option<f64>| {
        Cell::number(
            q.map_or_else(|| "∞".to_string(), |v| format!("{v:.2}")),
            Some(q.unwrap_or(f64::INFINITY)),
        )
    };
    let rows = summary
        .iter()
        .map(|c| {
            vec![
                Cell::code(&c.id),
                Cell::number(
                    format!("{}/{}", c.settled, c.samples),
                    Some(c.settled as f64),
                ),
                Cell::number(format!("{:.3}", c.probability), Some(c.probability)),
                Cell::number(
                    format!("[{:.3}, {:.3}]", c.wilson_95[0], c.wilson_95[1]),
                    Some(c.wilson_95[0]),
                ),
                quantile(c.nast_quantiles[0]),
                quantile(c.nast_quantiles[1]),
                quantile(c.nast_quantiles[2]),
                Cell::number(c.worst_sample.to_string(), Some(c.worst_sample as f64))
                    .with_details(vec![format!("run it again: {}", c.rerun)]),
                Cell::number(
                    c.worst_nast
                        .map_or_else(|| "fails".to_string(), |v| format!("{v:.2}")),
                    Some(c.worst_nast.unwrap_or(f64::INFINITY)),
                ),
            ]
        })
        .collect();
    Table::new(
        "montecarlo",
        "Monte Carlo: the probability that every initial condition settles, with its 95 % \
         Wilson interval, and the NAST quantiles over the samples (∞: beyond every settling \
         sample)",
        columns,
        rows,
    )
}

/// A worst point in words: each key's value, `(edge)` after a value at an end of its range.
pub fn worst_point_words(worst: &ControllerWorst) -> String {
    worst
        .point
        .0
        .iter()
        .map(|(key, value)| {
            let edge = if worst.at_edge.contains(key) {
                " (edge)"
            } else {
                ""
            };
            format!("{key} = {}{edge}", format_number(*value))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The worst case: per controller the worst point found in the box, its NAST (or `fails`),
/// and the command that simulates it again.
pub fn worst_case_table(result: &WorstCaseResult) -> Table {
    let columns = vec![
        Column::left("controller"),
        Column::right("worst NAST (s)"),
        Column::right("settled"),
        Column::left("point"),
        Column::right("evaluations"),
    ];
    let rows = result
        .controllers
        .iter()
        .map(|c| {
            let point = worst_point_words(c);
            let mut details = vec![format!("simulate it again: {}", c.rerun)];
            if !c.failures.is_empty() {
                details.push(format!(
                    "{} of {} initial conditions do not settle there",
                    c.failures.len(),
                    c.runs
                ));
            }
            vec![
                Cell::code(&*c.id),
                Cell::number(
                    c.nast
                        .map_or_else(|| "fails".to_string(), |n| format!("{n:.2}")),
                    Some(c.nast.unwrap_or(f64::INFINITY)),
                ),
                Cell::number(format!("{}/{}", c.settled, c.runs), Some(c.settled as f64)),
                Cell::text(point).with_details(details),
                Cell::number(c.evaluations.to_string(), Some(c.evaluations as f64)),
            ]
        })
        .collect();
    Table::new(
        "worst-case",
        "Worst case: the point of the [uncertain] box where each controller settles slowest or \
         fails ((edge): an end of its range, so the worst may lie beyond the box)",
        columns,
        rows,
    )
}

/// The tunings: per controller its parameters before and after, the NAST of each, and the
/// commands that run the tuned study and the tuning again.
pub fn tuning_table(tunings: &[TuningRecord]) -> Table {
    let columns = vec![
        Column::left("controller"),
        Column::right("NAST before (s)"),
        Column::right("NAST tuned (s)"),
        Column::left("tuned parameters"),
        Column::right("evaluations"),
    ];
    let rows = tunings
        .iter()
        .map(|TuningRecord { result, run, again }| {
            let params = result
                .params
                .0
                .iter()
                .filter(|(name, _)| result.free.contains(name))
                .map(|(name, value)| {
                    let mark = if result.at_bounds.contains(name) {
                        " ‡"
                    } else {
                        ""
                    };
                    format!("{name} = {}{mark}", format_number(*value))
                })
                .collect::<Vec<_>>()
                .join(", ");
            vec![
                Cell::code(&*result.id),
                Cell::number(seconds(result.baseline_nast), result.baseline_nast),
                Cell::number(seconds(result.nast), result.nast),
                Cell::text(params).with_details(vec![
                    format!("the file's study with the tuned values: {run}"),
                    format!("the tuning again: {again}"),
                ]),
                Cell::number(
                    result.evaluations.to_string(),
                    Some(result.evaluations as f64),
                ),
            ]
        })
        .collect();
    Table::new(
        "tuning",
        "Tuning: the paper's objective (the worst settling time from the paper's 20 initial \
         conditions on the file's plant, nominal) over each controller's tunable parameters (‡: \
         at an end of its search range)",
        columns,
        rows,
    )
}
