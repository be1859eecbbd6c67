//! Renderings of the library's results: terminal tables (comfy-table), CSV (csv, one serde row
//! struct per line) and JSON (serde).

use anyhow::Result;
use comfy_table::{CellAlignment, Table, TableComponent};
use naive_control::control::{ControllerId, Properties, SettlingBehaviour};
use naive_control::engine::{AnyController, LawDefinition, Registry};
use naive_control::experiment::{StudyKind, StudyResult};
use naive_control::params::{format_number, ParamSpec};
use naive_control::report::paper::table1_row;
use naive_control::sim::{Row, RunResult, SimConfig, Trajectory};
use naive_control::tuning::TuneResult;
use serde::{Serialize, Serializer};
use std::collections::BTreeMap;
use std::fmt::Write;

/// A table with a rule under its header and no other lines; `right` lists the columns whose
/// cells (numbers) are aligned right.
fn table(header: &[&str], right: &[usize]) -> Table {
    let mut table = Table::new();
    table
        .load_preset(comfy_table::presets::NOTHING)
        .set_style(TableComponent::HeaderLines, '─')
        .set_style(TableComponent::MiddleHeaderIntersections, '─')
        .set_header(header.to_vec());
    for &k in right {
        if let Some(column) = table.column_mut(k) {
            column.set_cell_alignment(CellAlignment::Right);
        }
    }
    table
}

/// A table's lines, each without the blanks that pad its last cell, and a final newline.
fn lines(table: &Table) -> String {
    let mut out = String::new();
    for line in table.lines() {
        let _ = writeln!(out, "{}", line.trim_end());
    }
    out
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_string(), |v| format!("{v:.digits$}"))
}

/// The laws `list` shows: the built-in ones in registry order, then the installed laws of
/// one's own in the order they were registered.
fn listed_laws() -> Vec<LawDefinition> {
    ControllerId::ALL
        .iter()
        .map(|id| id.definition())
        .chain(Registry::installed().laws().iter().cloned())
        .collect()
}

/// `list` as tables: the controllers' Table 1 properties and nominal parameters, then where
/// the tuner searches each parameter. A law of one's own without Table 1 properties shows
/// dashes for them.
pub fn controller_table() -> String {
    let mut properties = table(
        &[
            "id",
            "name",
            "eq.",
            "type",
            "meas.",
            "order",
            "mass",
            "TSB",
            "TST",
            "u_max",
            "parameters (nominal)",
        ],
        &[5],
    );
    let laws = listed_laws();
    for law in &laws {
        let params = law
            .param_specs()
            .iter()
            .map(|s| format!("{}={}", s.name, trim(s.nominal)))
            .collect::<Vec<_>>()
            .join(" ");
        let mut row = vec![law.name().to_string()];
        match law.properties() {
            Some(p) => row.extend([
                p.name.to_string(),
                p.equations.to_string(),
                p.kind.to_string(),
                p.measurements.to_string(),
                p.order.to_string(),
                yn(p.mass_required).to_string(),
                match p.settling {
                    SettlingBehaviour::Finite => "finite",
                    SettlingBehaviour::Infinite => "inf",
                }
                .to_string(),
                p.settling_time_choosable.map_or("—", yn).to_string(),
                yn(p.umax_choosable).to_string(),
            ]),
            None => row.extend(std::iter::repeat_n("—".to_string(), 9)),
        }
        row.push(params);
        properties.add_row(row);
    }
    let mut ranges = table(&["id", "search ranges"], &[]);
    for law in &laws {
        let text = law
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
        ranges.add_row(vec![law.name().to_string(), text]);
    }
    let mut out = lines(&properties);
    let program = crate::program();
    out.push_str(&format!("\nOverride any parameter with --set ID.PARAM=VALUE; `{program} list --format json` gives the allowed ranges.\n"));
    out.push_str(&format!(
        "\nWhere `{program} tune` searches (log: uniform in ln; other parameters stay fixed):\n"
    ));
    out.push_str(&lines(&ranges));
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

/// The `list` document. Its keys are written in alphabetical order: it is printed through
/// `serde_json::Value`, whose maps keep their keys sorted.
#[derive(Serialize)]
struct ControllerList {
    version: &'static str,
    controllers: Vec<ControllerEntry>,
}

/// One controller of `list`: `properties` is null for a law of one's own that gives none.
#[derive(Serialize)]
struct ControllerEntry {
    id: &'static str,
    properties: Option<Properties>,
    params: &'static [ParamSpec],
}

/// `list` as JSON.
pub fn controller_json() -> Result<String> {
    let document = ControllerList {
        version: naive_control::VERSION,
        controllers: listed_laws()
            .iter()
            .map(|law| ControllerEntry {
                id: law.name(),
                properties: law.properties(),
                params: law.param_specs(),
            })
            .collect(),
    };
    Ok(serde_json::to_string_pretty(&serde_json::to_value(&document)?)? + "\n")
}

/// A study as text: a table with one row per controller and grid point, its notes, and the
/// step-response figures of the runs that have them.
pub fn study_table(result: &StudyResult, papers_plant: bool) -> String {
    let driven = result
        .controllers
        .iter()
        .flat_map(|c| &c.points)
        .any(|p| p.max_steady_state_error.is_some());
    let nominal = result.test == StudyKind::Nominal;
    // the last column holds numbers, or a family's text
    let numbers: &[usize] = if nominal || driven {
        &[1, 2, 3, 4, 5, 6, 7]
    } else {
        &[1, 2, 3, 4, 5, 6]
    };
    let mut rows = table(
        &[
            "id",
            result.parameter.as_deref().unwrap_or("value"),
            "NAST (s)",
            "settled",
            "diverged",
            "max energy",
            "chatter /s",
            if nominal {
                "paper NAST"
            } else if driven {
                "max |e| end"
            } else {
                "family"
            },
        ],
        numbers,
    );
    let mut steps = table(
        &[
            "id",
            "RiseTime (s)",
            "Overshoot (%)",
            "PeakTime (s)",
            "SettlingTime (s)",
            "SteadyStateValue",
        ],
        &[1, 2, 3, 4, 5],
    );
    let mut changed = false;
    for c in &result.controllers {
        // The paper's NAST is for its own tuning: beside a changed law it would mislead.
        let id = c.builtin;
        let as_published = id.is_some_and(|id| {
            papers_plant
                && c.integrator.is_none()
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
            rows.add_row(vec![
                name.clone(),
                opt(p.value, 3),
                opt(p.nast, 2),
                format!("{}/{}", p.settled, p.runs.len()),
                p.diverged.to_string(),
                opt(p.max_energy, 2),
                format!(
                    "{:.1}{}",
                    p.max_chattering,
                    if p.chattering_runs > 0 { " !" } else { "" }
                ),
                if nominal {
                    if as_published {
                        opt(paper, 2)
                    } else if papers_plant {
                        "(changed)".to_string()
                    } else {
                        "—".to_string()
                    }
                } else if driven {
                    opt(p.max_steady_state_error, 4)
                } else {
                    family_text(p.family.as_ref(), " ")
                },
            ]);
            for info in p.runs.iter().filter_map(|r| r.step_info.as_ref()) {
                steps.add_row(vec![
                    name.clone(),
                    format!("{:.3}", info.rise_time),
                    format!("{:.1}", info.overshoot),
                    format!("{:.3}", info.peak_time),
                    format!("{:.3}", info.settling_time),
                    format!("{:.4}", info.steady_state_value),
                ]);
            }
        }
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} · dt {} s · horizon {} s · settling circle {}",
        match result.test {
            naive_control::experiment::StudyKind::File => "study file".to_string(),
            other => format!("test {other}"),
        },
        result.settings.dt,
        result.settings.horizon,
        result.settings.settle_radius
    );
    out.push_str(&lines(&rows));
    let _ = writeln!(
        out,
        "NAST: the largest settling time over the runs, — unless all settle. `!`: chattering above {} sign changes/s.",
        result.chattering_threshold
    );
    if changed && nominal && papers_plant {
        let _ = writeln!(
            out,
            "paper NAST: the paper's figure for its own tuning, not shown for a controller changed with --set or --integrator."
        );
    }
    if nominal && !papers_plant {
        let _ = writeln!(
            out,
            "paper NAST: the paper's figures are of its own plant, so none is shown on this one."
        );
    }
    if driven {
        let _ = writeln!(
            out,
            "max |e| end: the largest |q1 − r| over the last 20 % of the horizon (steady-state error)."
        );
    }
    if !steps.is_empty() {
        out.push('\n');
        out.push_str(&lines(&steps));
    }
    out
}

/// A point's family (`m0=0.2`), its entries joined by `separator`; empty when it has none.
fn family_text(
    family: Option<&BTreeMap<std::borrow::Cow<'static, str>, f64>>,
    separator: &str,
) -> String {
    family
        .map(|f| {
            f.iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(separator)
        })
        .unwrap_or_default()
}

/// A number in a CSV field in its shortest round-trip form (see [`format_number`]), or an
/// empty field when it is not finite (JSON writes `null` for the same values).
#[derive(Clone, Copy)]
struct Number(f64);

impl Serialize for Number {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        if self.0.is_finite() {
            serializer.serialize_str(&format_number(self.0))
        } else {
            serializer.serialize_str("")
        }
    }
}

/// A number in a CSV field as Rust displays it: every digit, never an exponent.
#[derive(Clone, Copy)]
struct Displayed(f64);

impl Serialize for Displayed {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(&self.0)
    }
}

/// One run of a study as a CSV row; the field names are the header.
#[derive(Serialize)]
struct RunRow<'a> {
    test: &'a str,
    id: &'a str,
    value: Option<Number>,
    /// the point's family, its entries joined by `;`
    family: String,
    q10: Displayed,
    q20: Displayed,
    outcome: &'static str,
    ast: Option<Number>,
    energy: Option<Number>,
    peak_u: Number,
    peak_command: Number,
    chattering: Number,
    end_time: Number,
    steady_state_error: Option<Number>,
}

/// A study as CSV: a header, then one row per run.
pub fn study_csv(result: &StudyResult) -> Result<Vec<u8>> {
    let mut out = csv::Writer::from_writer(Vec::new());
    for c in &result.controllers {
        for p in &c.points {
            let family = family_text(p.family.as_ref(), ";");
            for r in &p.runs {
                out.serialize(RunRow {
                    test: result.test.as_str(),
                    id: &c.id,
                    value: p.value.map(Number),
                    family: family.clone(),
                    q10: Displayed(r.q10),
                    q20: Displayed(r.q20),
                    outcome: r.outcome.name(),
                    ast: r.ast.map(Number),
                    energy: r.energy.map(Number),
                    peak_u: Number(r.peak_u),
                    peak_command: Number(r.peak_command),
                    chattering: Number(r.chattering),
                    end_time: Number(r.end_time),
                    steady_state_error: r.steady_state_error.map(Number),
                })?;
            }
        }
    }
    Ok(out.into_inner().map_err(|e| e.into_error())?)
}

/// The controller states of one trajectory sample: as many CSV fields as the controller has
/// states.
struct States<'a>(&'a [f64]);

impl Serialize for States<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.0.iter().map(|&v| Number(v)))
    }
}

/// One trajectory sample as a CSV row.
#[derive(Serialize)]
struct SampleRow<'a> {
    t: Number,
    q1: Number,
    q2: Number,
    /// `xc1`, `xc2`, …
    controller: States<'a>,
    u: Number,
    u_applied: Number,
}

/// A trajectory written as CSV one sample at a time, into `W`: the header (`t,q1,q2,xc1,…,u,
/// u_applied`, its width set by the first sample) and then one row per sample.
pub struct TrajectoryCsv<W: std::io::Write> {
    out: csv::Writer<W>,
    header_written: bool,
}

impl<W: std::io::Write> TrajectoryCsv<W> {
    /// A writer into `out`, holding at most 64 KiB before it writes them on.
    pub fn new(out: W) -> Self {
        TrajectoryCsv {
            out: csv::WriterBuilder::new()
                .has_headers(false)
                .buffer_capacity(1 << 16)
                .from_writer(out),
            header_written: false,
        }
    }

    /// Write one sample (after the header, when it is the first).
    pub fn row(&mut self, row: &Row<'_>) -> csv::Result<()> {
        if !self.header_written {
            let states = (1..=row.controller.len()).map(|k| format!("xc{k}"));
            let header: Vec<String> = ["t", "q1", "q2"]
                .into_iter()
                .map(String::from)
                .chain(states)
                .chain(["u", "u_applied"].into_iter().map(String::from))
                .collect();
            self.out.write_record(&header)?;
            self.header_written = true;
        }
        self.out.serialize(SampleRow {
            t: Number(row.t),
            q1: Number(row.body[0]),
            q2: Number(row.body[1]),
            controller: States(row.controller),
            u: Number(row.command),
            u_applied: Number(row.applied),
        })
    }

    /// Write out what is held.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// One signal of a trajectory written as a JSON array straight from the recording, so that
/// the document is written without copying the columns out.
struct Column<'a> {
    trajectory: &'a Trajectory,
    value: fn(&Trajectory, usize, usize) -> f64,
    /// which controller state, for the controller's columns
    state: usize,
}

impl Serialize for Column<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.trajectory.len()))?;
        for i in 0..self.trajectory.len() {
            seq.serialize_element(&(self.value)(self.trajectory, i, self.state))?;
        }
        seq.end()
    }
}

/// The samples of a trajectory in the JSON: one array per signal.
#[derive(Serialize)]
struct Samples<'a> {
    controller_states: Vec<Column<'a>>,
    q1: Column<'a>,
    q2: Column<'a>,
    t: &'a [f64],
    u: &'a [f64],
    u_applied: &'a [f64],
}

/// A trajectory and its run's metrics in the JSON; the fields are in alphabetical order, the
/// order of the keys in the document.
#[derive(Serialize)]
struct TrajectoryDocument<'a> {
    ast: Option<f64>,
    chattering: f64,
    dt: f64,
    end_time: f64,
    energy: Option<f64>,
    horizon: f64,
    id: &'static str,
    outcome: &'static str,
    params: BTreeMap<&'static str, f64>,
    peak_command: f64,
    peak_u: f64,
    q10: f64,
    q20: f64,
    samples: Samples<'a>,
    version: &'static str,
}

/// Write a trajectory and its run's metrics as JSON to `out`, column by column from the
/// recording: nothing but the recording is held.
pub fn write_trajectory_json(
    out: &mut dyn std::io::Write,
    law: &AnyController,
    config: &SimConfig,
    run: &RunResult,
    trajectory: &Trajectory,
) -> std::io::Result<()> {
    let column = |value: fn(&Trajectory, usize, usize) -> f64, state: usize| Column {
        trajectory,
        value,
        state,
    };
    let document = TrajectoryDocument {
        ast: run.ast(),
        chattering: run.chattering,
        dt: config.dt,
        end_time: run.end_time,
        energy: run.energy,
        horizon: config.horizon,
        id: law.name(),
        outcome: run.outcome.name(),
        params: law.params().iter().collect(),
        peak_command: run.peak_command,
        peak_u: run.peak_applied,
        q10: run.q10,
        q20: run.q20,
        samples: Samples {
            controller_states: (0..trajectory.controller_dim)
                .map(|k| column(|t, i, k| t.controller_state(i)[k], k))
                .collect(),
            q1: column(|t, i, _| t.body[i][0], 0),
            q2: column(|t, i, _| t.body[i][1], 0),
            t: &trajectory.t,
            u: &trajectory.command,
            u_applied: &trajectory.applied,
        },
        version: naive_control::VERSION,
    };
    serde_json::to_writer_pretty(&mut *out, &document)?;
    out.write_all(b"\n")
}

/// A tuning as text: the starting tuning (headed `start`: the paper's, or the study file's) and
/// the tuner's side by side, and the command `reproduce` that checks the tuned values.
pub fn tune_table(result: &TuneResult, start: &str, reproduce: &str) -> String {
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
    let mut rows = table(&["", start, "tuned"], &[1, 2]);
    let mut at_bounds = false;
    for name in &result.free {
        let value = |v: &naive_control::tuning::ParamValues| {
            v.get(name).map_or("—".to_string(), |x| format!("{x}"))
        };
        let mark = if result.at_bounds.contains(name) {
            at_bounds = true;
            " *"
        } else {
            ""
        };
        rows.add_row(vec![
            name.to_string(),
            value(&result.baseline_params),
            format!("{}{mark}", value(&result.params)),
        ]);
    }
    let cell = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3}"));
    let robust = |nast: Option<f64>, settled: usize, runs: usize| {
        format!("{} ({settled}/{runs})", cell(nast))
    };
    rows.add_row(vec![
        "NAST (s)".to_string(),
        cell(result.baseline.nast),
        cell(result.tuned.nast),
    ]);
    rows.add_row(vec![
        "settled".to_string(),
        format!("{}/20", result.baseline.settled),
        format!("{}/20", result.tuned.settled),
    ]);
    rows.add_row(vec![
        "energy".to_string(),
        cell(result.baseline.energy),
        cell(result.tuned.energy),
    ]);
    rows.add_row(vec![
        "chattering (1/s)".to_string(),
        format!("{:.3}", result.baseline.chattering),
        format!("{:.3}", result.tuned.chattering),
    ]);
    rows.add_row(vec![
        "robust (s)".to_string(),
        robust(
            result.baseline.robust_nast,
            result.baseline.robust_settled,
            result.baseline.robust_runs,
        ),
        robust(
            result.tuned.robust_nast,
            result.tuned.robust_settled,
            result.tuned.robust_runs,
        ),
    ]);
    out.push_str(&lines(&rows));
    if at_bounds {
        out.push_str("*: on the end of its search range\n");
    }
    if let Some(bound) = result.max_chattering {
        let _ = writeln!(
            out,
            "chattering bounded by {bound} sign changes/s during the search{}",
            if result.tuned.chattering <= bound {
                ""
            } else {
                ": the tuned controller is over it"
            }
        );
    }
    let _ = writeln!(out, "reproduce: {reproduce}");
    out
}

/// `tune --objective integrator` as a table: the starting and the tuned gain, and what each
/// does to the nominal study and the disturbance steps, then `reproduce`, the command that
/// simulates the tuned gain's disturbance steps again.
pub fn gain_table(
    result: &naive_control::tuning::integrator::GainTuning,
    reproduce: &str,
) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} — ad hoc integrator k_I in [{}, {}], {} evaluations (budget {}, seed {})",
        result.id, result.range[0], result.range[1], result.evaluations, result.budget, result.seed
    );
    let _ = writeln!(out, "objective: {}", result.objective);
    let mut rows = table(&["", "start", "tuned"], &[1, 2]);
    let (start, tuned) = (&result.baseline, &result.tuned);
    let cell = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.4}"));
    rows.add_row(vec![
        "k_I".to_string(),
        format!("{}", start.gain),
        format!("{}", tuned.gain),
    ]);
    rows.add_row(vec![
        "nominal settled".to_string(),
        format!("{}/20", start.nominal_settled),
        format!("{}/20", tuned.nominal_settled),
    ]);
    rows.add_row(vec![
        "nominal NAST (s)".to_string(),
        cell(start.nominal_nast),
        cell(tuned.nominal_nast),
    ]);
    rows.add_row(vec![
        "worst |q1 - r|".to_string(),
        cell(start.worst_error),
        cell(tuned.worst_error),
    ]);
    rows.add_row(vec![
        "diverged".to_string(),
        format!("{}/{}", start.diverged, start.runs),
        format!("{}/{}", tuned.diverged, tuned.runs),
    ]);
    out.push_str(&lines(&rows));
    if !result.feasible {
        out.push_str("no gain the search tried keeps every nominal run settling\n");
    }
    let _ = writeln!(out, "reproduce: {reproduce}");
    out
}

/// `margins` as a table: one row per controller, one column per margin (the NAST at 90 % of
/// each is in the JSON and the Markdown).
pub fn margins_table(result: &naive_control::robustness::MarginsResult) -> String {
    use naive_control::report::margins::{margin_text, side_heading};
    let Some(first) = result.controllers.first() else {
        return String::new();
    };
    let mut header = vec!["controller".to_string()];
    header.extend(first.margins.iter().map(side_heading));
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let right: Vec<usize> = (1..header.len()).collect();
    let mut out = table(&header, &right);
    for c in &result.controllers {
        let mut row = vec![c.id.to_string()];
        row.extend(c.margins.iter().map(margin_text));
        out.add_row(row);
    }
    let mut text = lines(&out);
    text.push_str(
        "≥ / ≤: settles up to the farthest value searched; —: the start does not settle; †: not \
         one interval (--format markdown lists the pieces and the NAST at 90 % of each margin)\n",
    );
    text
}

/// The margins over condition keys as text (`markdown`: as a Markdown table): per key and
/// controller, the nominal value and the margin below and above it, each as the paper's
/// margins are written (`≥ x` / `≤ x` where nothing failed up to `x`, `—` where the nominal
/// itself does not settle, `n/a` where the key has no room that way).
pub fn key_margins_table(
    result: &naive_control::robustness::KeyMarginsResult,
    markdown: bool,
) -> String {
    use naive_control::report::margins::margin_text_towards;
    use naive_control::scenario::Direction;
    let text = |margin: &Option<naive_control::robustness::Margin<_>>, direction| {
        margin
            .as_ref()
            .map_or_else(|| "n/a".to_string(), |m| margin_text_towards(m, direction))
    };
    let header = ["key", "nominal", "controller", "lower", "upper"];
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    for key in &result.keys {
        for c in &key.controllers {
            rows.push(vec![
                key.key.to_string(),
                format_number(key.nominal),
                c.id.to_string(),
                text(&c.down, Direction::Down),
                text(&c.up, Direction::Up),
            ]);
            for margin in c.down.iter().chain(&c.up) {
                if let Some(note) = &margin.note {
                    notes.push(format!("{} {}: {note}", key.key, c.id));
                }
            }
        }
    }
    let mut out = if markdown {
        let mut out = format!(
            "| {} |\n|{}\n",
            header.join(" | "),
            "---|".repeat(header.len())
        );
        for row in &rows {
            let _ = writeln!(out, "| {} |", row.join(" | "));
        }
        out
    } else {
        let mut table = table(&header, &[1, 3, 4]);
        for row in rows {
            table.add_row(row);
        }
        lines(&table)
    };
    let reach: Vec<String> = result
        .keys
        .iter()
        .map(|key| {
            let end = |v: Option<f64>| v.map_or_else(|| "n/a".to_string(), format_number);
            format!(
                "{} from {} to {}",
                key.key,
                end(key.reach[0]),
                end(key.reach[1])
            )
        })
        .collect();
    let _ = writeln!(
        out,
        "searched: {} (≥ / ≤: settles up to there; —: the nominal does not settle; †: not one \
         interval)",
        reach.join("; ")
    );
    for note in notes {
        let _ = writeln!(out, "{note}");
    }
    out
}

/// The worst-case search as text: each controller's worst point, its NAST (or the runs that
/// fail there), and the command that simulates the point again.
pub fn worst_case_table(result: &naive_control::robustness::WorstCaseResult) -> String {
    let mut out = table(
        &[
            "controller",
            "worst NAST (s)",
            "settled",
            "point",
            "evaluations",
        ],
        &[1, 2, 4],
    );
    for c in &result.controllers {
        let point = naive_control::report::study_report::tables::worst_point_words(c);
        out.add_row(vec![
            c.id.to_string(),
            c.nast
                .map_or_else(|| "fails".to_string(), |n| format!("{n:.2}")),
            format!("{}/{}", c.settled, c.runs),
            point,
            c.evaluations.to_string(),
        ]);
    }
    let mut text = lines(&out);
    text.push_str(
        "(edge): the value is an end of its range, so the worst may lie beyond the box\n",
    );
    for c in &result.controllers {
        if c.failures.len() == c.runs && c.runs > 0 {
            text.push_str(&format!(
                "{} settles from no initial condition at its point\n",
                c.id
            ));
        } else if !c.failures.is_empty() {
            let starts: Vec<String> = c
                .failures
                .iter()
                .map(|point| {
                    let numbers: Vec<String> =
                        point.as_slice().iter().map(|v| format!("{v:.3}")).collect();
                    format!("({})", numbers.join(", "))
                })
                .collect();
            text.push_str(&format!(
                "{} does not settle at its point from {}\n",
                c.id,
                starts.join(", ")
            ));
        }
    }
    text.push_str("simulate a point again (every controller at it):\n");
    for c in &result.controllers {
        text.push_str(&format!("  {}\n", c.rerun));
    }
    text
}
