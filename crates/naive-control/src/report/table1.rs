//! Table 1 regenerated: the controllers' properties (data of each law) and our measured NAST
//! and maximum energy next to the published values, with the differences marked and, where
//! the cause is known, explained.
//!
//! **Agreement rule.** A measured value agrees with the paper's when both are undefined ("—")
//! or both are defined and differ by at most [`AGREEMENT_TOLERANCE`] relative. **Convergence**
//! (conventions §1.8): the study is rerun at `dt/2`; a NAST is converged when the two differ by less
//! than 0.5 % or 0.02 s.

use super::measured::Measured;
use super::paper::table1_row;
use super::table::{Cell, Column, Table};
use crate::control::{ControllerId, Properties, SettlingBehaviour};
use crate::experiment::Provenance;
use crate::experiment::{PointResult, RunOutcome};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Relative difference within which a measured value agrees with the published one.
pub const AGREEMENT_TOLERANCE: f64 = 0.02;

/// Relative NAST change at `dt/2` within which a result is converged (conventions §1.8)...
pub const CONVERGENCE_RELATIVE: f64 = 0.005;
/// ...or this absolute change, in seconds, whichever is larger.
pub const CONVERGENCE_ABSOLUTE: f64 = 0.02;

/// One controller's row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1Row {
    /// controller id
    pub id: ControllerId,
    /// the property columns
    pub properties: Properties,
    /// the parameters of the run
    pub params: BTreeMap<std::borrow::Cow<'static, str>, f64>,
    /// our NAST, s
    pub nast: Option<f64>,
    /// the paper's NAST, s
    pub paper_nast: Option<f64>,
    /// `(ours − paper)/paper`
    pub nast_difference: Option<f64>,
    /// whether the NAST agrees with the paper's
    pub nast_agrees: bool,
    /// our maximum energy
    pub max_energy: Option<f64>,
    /// the paper's maximum energy
    pub paper_max_energy: Option<f64>,
    /// `(ours − paper)/paper`
    pub energy_difference: Option<f64>,
    /// whether the energy agrees with the paper's
    pub energy_agrees: bool,
    /// runs that settled
    pub settled: usize,
    /// runs that diverged
    pub diverged: usize,
    /// runs in all
    pub runs: usize,
    /// largest chattering rate, sign changes per second
    pub max_chattering: f64,
    /// runs flagged as chattering
    pub chattering_runs: usize,
    /// our NAST at half the step
    pub nast_half_step: Option<f64>,
    /// whether the NAST is converged (`None` without a half-step run)
    pub converged: Option<bool>,
    /// what explains the differences, and what the runs show
    pub notes: Vec<String>,
}

/// Table 1: ours next to the paper's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table1 {
    /// integration step, s
    pub dt: f64,
    /// horizon, s
    pub horizon: f64,
    /// the relative agreement tolerance
    pub tolerance: f64,
    /// the rows, in the order of the study
    pub rows: Vec<Table1Row>,
    /// values (NAST and energy) that agree with the paper's
    pub agreements: usize,
    /// values compared
    pub compared: usize,
    /// what made it: the library's version
    #[serde(flatten)]
    pub provenance: Provenance,
}

fn relative(ours: Option<f64>, paper: Option<f64>) -> Option<f64> {
    match (ours, paper) {
        (Some(a), Some(b)) if b != 0.0 => Some((a - b) / b),
        _ => None,
    }
}

fn agrees(ours: Option<f64>, paper: Option<f64>) -> bool {
    match (ours, paper) {
        (None, None) => true,
        (Some(_), Some(_)) => relative(ours, paper).is_some_and(|d| d.abs() <= AGREEMENT_TOLERANCE),
        _ => false,
    }
}

/// Whether two NASTs agree within the convergence tolerance (conventions §1.8).
pub fn is_converged(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => {
            (a - b).abs() < (CONVERGENCE_RELATIVE * a.abs()).max(CONVERGENCE_ABSOLUTE)
        }
        (None, None) => true,
        _ => false,
    }
}

/// The resolved convention behind a controller's implementation, where the paper is silent or
/// misprinted (conventions, Appendix B) — the first place to look when a number differs.
pub fn convention(id: ControllerId) -> Option<&'static str> {
    id.convention()
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_string(), |v| format!("{v:.digits$}"))
}

fn fmt_percent(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| format!("{:+.1} %", 100.0 * v))
}

impl Table1 {
    /// Build from the nominal study and, optionally, the same study at half the step.
    pub fn build(study: &Measured, half_step: Option<&Measured>) -> Self {
        let mut rows: Vec<Table1Row> = study
            .controllers()
            .filter_map(|(id, c)| {
                let point = c.points.first()?;
                let paper = table1_row(id);
                let paper_nast = paper.and_then(|p| p.nast);
                let paper_energy = paper.and_then(|p| p.max_energy);
                let half = half_step
                    .and_then(|h| h.controller(id))
                    .and_then(|h| h.points.first())
                    .map(|p| p.nast);
                Some(Table1Row {
                    id,
                    properties: id.properties(),
                    params: c.params.clone(),
                    nast: point.nast,
                    paper_nast,
                    nast_difference: relative(point.nast, paper_nast),
                    nast_agrees: agrees(point.nast, paper_nast),
                    max_energy: point.max_energy,
                    paper_max_energy: paper_energy,
                    energy_difference: relative(point.max_energy, paper_energy),
                    energy_agrees: agrees(point.max_energy, paper_energy),
                    settled: point.settled,
                    diverged: point.diverged,
                    runs: point.runs.len(),
                    max_chattering: point.max_chattering,
                    chattering_runs: point.chattering_runs,
                    nast_half_step: half.flatten(),
                    converged: half.map(|h| is_converged(point.nast, h)),
                    notes: run_notes(point, half.flatten()),
                })
            })
            .collect();
        explain_lqg_swap(&mut rows);
        for row in &mut rows {
            explain_differences(row);
        }
        let agreements = rows
            .iter()
            .map(|r| r.nast_agrees as usize + r.energy_agrees as usize)
            .sum();
        Table1 {
            dt: study.result.settings.dt,
            horizon: study.result.settings.horizon,
            tolerance: AGREEMENT_TOLERANCE,
            compared: 2 * rows.len(),
            rows,
            agreements,
            provenance: Provenance::library(),
        }
    }

    /// The table as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(
            md,
            "# Table 1 — controller properties and nominal performance\n"
        );
        let _ = writeln!(
            md,
            "Regenerated by naive-control {} (RK4, dt = {} s, horizon = {} s, 20 initial conditions on the circle of radius 5, settling circle 0.01). \
             *Ours* comes from our simulation; *paper* is Rao & Bernstein (2001), Table 1. \
             A value is marked **≠** when it differs from the paper's by more than {:.0} %. \
             {} of {} values agree.\n",
            self.provenance.version,
            self.dt,
            self.horizon,
            100.0 * self.tolerance,
            self.agreements,
            self.compared
        );
        let _ = writeln!(
            md,
            "## Measured (NAST in s; energy ∫₀^AST sat(u)² dt, maximum over the runs)\n"
        );
        md.push_str(&self.measured_table().to_markdown());
        let _ = writeln!(md, "\n## Properties (data of each law)\n");
        md.push_str(&self.properties_table().to_markdown());
        let _ = writeln!(md, "\n## Differences, causes and observations\n");
        for r in &self.rows {
            if r.notes.is_empty() {
                continue;
            }
            let _ = writeln!(md, "- **{}** (`{}`):", r.properties.name, r.id);
            for note in &r.notes {
                let _ = writeln!(md, "  - {note}");
            }
        }
        let _ = writeln!(
            md,
            "\nConventions where the paper is silent or misprinted are those of docs/conventions.md; each is named above where it bears on a difference. \
             Chattering is the number of sign changes of the applied input per second after the first second (dead band ±1e-3), flagged above 10 /s."
        );
        md
    }

    /// The tables on the report's web page: the measured values next to the paper's (with each
    /// row's explanations on demand), then the properties; the same tables as
    /// [`Table1::to_markdown`]'s.
    pub fn tables(&self) -> Vec<Table> {
        vec![self.measured_table(), self.properties_table()]
    }

    /// The measured values next to the paper's, a row's explanations in its name's details.
    fn measured_table(&self) -> Table {
        let rows = self
            .rows
            .iter()
            .map(|r| {
                let chattering = format!("{:.2}", r.max_chattering);
                let flagged = if r.chattering_runs > 0 {
                    format!("{chattering} ({} runs flagged)", r.chattering_runs)
                } else {
                    chattering.clone()
                };
                let converged = match r.converged {
                    Some(true) => Cell::text("yes"),
                    Some(false) => Cell::text("no").differing(true).in_markdown("**no**"),
                    None => Cell::text(""),
                };
                vec![
                    Cell::text(r.properties.name).with_details(r.notes.clone()),
                    Cell::code(r.id.as_str()),
                    Cell::number(fmt_opt(r.nast, 2), r.nast).differing(!r.nast_agrees),
                    Cell::number(fmt_opt(r.paper_nast, 2), r.paper_nast),
                    Cell::number(fmt_percent(r.nast_difference), r.nast_difference),
                    Cell::number(fmt_opt(r.max_energy, 2), r.max_energy)
                        .differing(!r.energy_agrees),
                    Cell::number(fmt_opt(r.paper_max_energy, 2), r.paper_max_energy),
                    Cell::number(fmt_percent(r.energy_difference), r.energy_difference),
                    Cell::number(format!("{}/{}", r.settled, r.runs), Some(r.settled as f64)),
                    Cell::number(fmt_opt(r.nast_half_step, 2), r.nast_half_step),
                    converged,
                    Cell::number(chattering, Some(r.max_chattering)).in_markdown(flagged),
                ]
            })
            .collect();
        Table::new(
            "table1",
            format!(
                "Table 1 — nominal performance, ours next to the paper's: {} of {} values \
                 agree within {:.0} % (≠: they differ; \"why\" under a controller's name \
                 gives the causes)",
                self.agreements,
                self.compared,
                100.0 * self.tolerance
            ),
            vec![
                Column::left("Controller"),
                Column::left("id"),
                Column::right("NAST ours (s)").in_markdown("NAST ours"),
                Column::right("NAST paper"),
                Column::right("Δ"),
                Column::right("Max. energy ours"),
                Column::right("paper"),
                Column::right("Δ"),
                Column::right("settled"),
                Column::right("NAST at dt/2"),
                Column::center("converged"),
                Column::right("chattering (max /s)"),
            ],
            rows,
        )
    }

    /// The properties of each law.
    fn properties_table(&self) -> Table {
        let rows = self
            .rows
            .iter()
            .map(|r| {
                let p = &r.properties;
                vec![
                    Cell::text(p.name),
                    Cell::text(p.equations),
                    Cell::text(p.kind.to_string()),
                    Cell::text(p.measurements.to_string()),
                    Cell::number(p.order.to_string(), Some(p.order as f64)),
                    Cell::text(yes_no(p.mass_required)),
                    Cell::text(match p.settling {
                        SettlingBehaviour::Finite => "Finite",
                        SettlingBehaviour::Infinite => "∞",
                    }),
                    Cell::text(p.settling_time_choosable.map_or("—", yes_no)),
                    Cell::text(yes_no(p.umax_choosable)),
                    Cell::text(params_text(&r.params)),
                ]
            })
            .collect();
        Table::new(
            "table1-properties",
            "Table 1 (properties) — the data of each law",
            vec![
                Column::left("Controller"),
                Column::left("Eq."),
                Column::left("Type"),
                Column::left("Meas. Reqd."),
                Column::right("Order"),
                Column::center("Mass Reqd.?"),
                Column::left("TSB"),
                Column::center("TST Choose?"),
                Column::center("u_max Choose?"),
                Column::left("parameters"),
            ],
            rows,
        )
    }
}

fn yes_no(b: bool) -> &'static str {
    if b {
        "Y"
    } else {
        "N"
    }
}

/// A row's parameters as `k1 = 1, k2 = 1.25`.
fn params_text(params: &BTreeMap<std::borrow::Cow<'static, str>, f64>) -> String {
    params
        .iter()
        .map(|(k, v)| format!("{k} = {}", trim_number(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A parameter value printed without trailing noise (`0.42857142857142855` → `0.428571`).
fn trim_number(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// What the runs themselves show: unsettled and diverged runs, chattering.
fn run_notes(point: &PointResult, nast_half_step: Option<f64>) -> Vec<String> {
    let mut notes = Vec::new();
    let runs = point.runs.len();
    if point.settled < runs {
        let diverged: Vec<String> = point
            .runs
            .iter()
            .filter_map(|r| {
                r.diverged_at
                    .map(|t| format!("({:.2}, {:.2}) at t = {t:.1} s", r.q10, r.q20))
            })
            .collect();
        let unsettled: Vec<&crate::experiment::RunRecord> = point
            .runs
            .iter()
            .filter(|r| r.outcome == RunOutcome::NotSettled)
            .collect();
        let mut text = format!(
            "{} of {} runs settle, so NAST is undefined.",
            point.settled, runs
        );
        if !unsettled.is_empty() {
            let farthest = unsettled
                .iter()
                .map(|r| r.q1_end.hypot(r.q2_end))
                .fold(0.0, f64::max);
            let starts = if unsettled.len() == runs {
                "every initial condition".to_string()
            } else {
                unsettled
                    .iter()
                    .map(|r| format!("({:.2}, {:.2})", r.q10, r.q20))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let _ = write!(
                text,
                " Not settled at the horizon: {} run(s), from {starts}; the largest final |(q1, q2)| is {:.3}.",
                unsettled.len(),
                farthest
            );
        }
        if !diverged.is_empty() {
            let _ = write!(text, " Diverged: {}.", diverged.join(", "));
        }
        notes.push(text);
    }
    if point.chattering_runs > 0 {
        let convergence = match (point.nast, nast_half_step) {
            (Some(a), Some(b)) if is_converged(Some(a), Some(b)) => format!(
                "its NAST is nevertheless converged ({a:.2} s at dt, {b:.2} s at dt/2)"
            ),
            (Some(a), Some(b)) => format!(
                "its NAST depends on the step ({a:.2} s at dt, {b:.2} s at dt/2), which docs/conventions.md §1.8 allows for a chattering law"
            ),
            _ => "so its results may depend on the step".to_string(),
        };
        notes.push(format!(
            "The applied input chatters in {} of {} runs (up to {:.0} sign changes per second, switching at the integration step on the sliding surface); {convergence}.",
            point.chattering_runs, runs, point.max_chattering
        ));
    }
    notes
}

/// The paper's two LQG NAST entries look swapped: say so when the measurements show it.
fn explain_lqg_swap(rows: &mut [Table1Row]) {
    let find = |rows: &[Table1Row], id: ControllerId| rows.iter().position(|r| r.id == id);
    let (Some(f), Some(o)) = (
        find(rows, ControllerId::LqgFullState),
        find(rows, ControllerId::LqgOutput),
    ) else {
        return;
    };
    let (ours_f, ours_o) = (rows[f].nast, rows[o].nast);
    let (paper_f, paper_o) = (rows[f].paper_nast, rows[o].paper_nast);
    let crossed_f = relative(ours_f, paper_o);
    let crossed_o = relative(ours_o, paper_f);
    let swapped = !rows[f].nast_agrees
        && !rows[o].nast_agrees
        && crossed_f.is_some_and(|d| d.abs() <= AGREEMENT_TOLERANCE)
        && crossed_o.is_some_and(|d| d.abs() <= AGREEMENT_TOLERANCE);
    if !swapped {
        return;
    }
    let text = format!(
        "The paper's two LQG settling times look swapped: our full-state NAST {} is within {} of the paper's output-feedback entry {}, and our output-feedback NAST {} within {} of its full-state entry {}. \
         Full-state feedback measuring the velocity settling faster is also what one expects; the energy column is not swapped (both agree in place).",
        fmt_opt(ours_f, 2),
        fmt_percent(crossed_f),
        fmt_opt(paper_o, 2),
        fmt_opt(ours_o, 2),
        fmt_percent(crossed_o),
        fmt_opt(paper_f, 2)
    );
    rows[f].notes.insert(0, text.clone());
    rows[o].notes.insert(0, text);
}

/// For a difference with no explanation yet, name the convention that bears on it, and say
/// plainly when the cause is not established.
fn explain_differences(row: &mut Table1Row) {
    let explained = row.notes.iter().any(|n| n.contains("swapped"));
    let mut differing = Vec::new();
    if !row.nast_agrees && !explained {
        differing.push(format!(
            "NAST {} vs {} ({})",
            fmt_opt(row.nast, 2),
            fmt_opt(row.paper_nast, 2),
            fmt_percent(row.nast_difference)
        ));
    }
    if !row.energy_agrees {
        differing.push(format!(
            "max. energy {} vs {} ({})",
            fmt_opt(row.max_energy, 2),
            fmt_opt(row.paper_max_energy, 2),
            fmt_percent(row.energy_difference)
        ));
    }
    if differing.is_empty() {
        if row.nast.is_none() && row.paper_nast.is_none() {
            row.notes.push(
                "Agrees with the paper: it could not stabilise the nominal plant from every initial condition either."
                    .to_string(),
            );
        }
        return;
    }
    let convention = convention(row.id);
    let mut text = format!("Differs from the paper: {}.", differing.join("; "));
    match convention {
        Some(c) => {
            let _ = write!(
                text,
                " Cause not established; the convention that bears on it is ours, not the paper's: {c}."
            );
        }
        None => text.push_str(" Cause not established."),
    }
    row.notes.push(text);
}
