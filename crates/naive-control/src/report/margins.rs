//! "Table 2 in numbers" (`margins.md`, conventions §8.1): each controller's margin on each
//! one-parameter stabilization test, with the NAST 90 % of the way to it.

use super::section::{Cost, SectionSteps};
use super::table::{Cell, Column, Table};
use super::{output, ReproduceOptions, SectionSummary};
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, OutputError};
use crate::experiment::suite::TestId;
use crate::experiment::{initial_conditions, Work};
use crate::params::format_number;
use crate::plant::PlantModel;
use crate::robustness::margins::{
    margin_sides, margins_work, Bound, Direction, Margin, MarginSetting, MarginSide, MarginsResult,
    Tolerance,
};
use crate::sim::SimConfig;
use std::path::Path;

/// A number to three significant digits, shortest form.
fn short(x: f64) -> String {
    if !x.is_finite() {
        return "∞".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    let text = format!("{x:.digits$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    format_number(text.parse().unwrap_or(x))
}

/// A side's column heading: its label, and the appendage's mass.
pub fn side_heading(margin: &Margin) -> String {
    match margin.side.m0 {
        Some(m0) => format!("{} (m0 = {})", margin.side.label, format_number(m0)),
        None => margin.side.label.to_string(),
    }
}

/// The margin alone: `0.42`, `≥ 1000` when every probe settled, `—` when the start fails;
/// `†` marks a region found not to be one interval.
pub fn margin_text(margin: &Margin) -> String {
    margin_text_towards(margin, margin.side.direction)
}

/// [`margin_text`] of a margin on any side (a condition key's), searched towards `direction`.
pub fn margin_text_towards<D>(margin: &Margin<D>, direction: Direction) -> String {
    let towards = match direction {
        Direction::Up => "≥",
        Direction::Down => "≤",
    };
    let value = margin.margin.map(short).unwrap_or_default();
    let text = match margin.bound {
        Bound::Found => value,
        Bound::BeyondSearch => format!("{towards} {value}"),
        Bound::Refused => format!("{towards} {value} (step)"),
        Bound::FailsAtStart => "—".into(),
    };
    if margin.interval {
        text
    } else {
        format!("{text} †")
    }
}

/// A cell: the margin and, where it is bounded, the NAST at 90 % of it.
pub fn margin_cell(margin: &Margin) -> String {
    let text = margin_text(margin);
    match margin.at_90 {
        Some(point) => match point.nast {
            Some(nast) => format!("{text} ({} s)", short(nast)),
            None => format!("{text} (—)"),
        },
        None => text,
    }
}

/// The pieces of a region that is not one interval, in words.
fn pieces_text(margin: &Margin) -> String {
    margin
        .pieces
        .iter()
        .map(|[a, b]| format!("[{}, {}]", short(*a), short(*b)))
        .collect::<Vec<_>>()
        .join(" ∪ ")
}

/// The deployed controller's margins in words: for `Ts*` and `bits*`, the range over the
/// controllers whose search found the margin, with the laws at either end; `None` when the
/// searches hold neither.
pub fn deployed_paragraph(result: &MarginsResult) -> Option<String> {
    let mut parts = Vec::new();
    for (test, what, unit) in [
        (
            TestId::SamplePeriod,
            "the longest sample period at which every initial condition still settles",
            " s",
        ),
        (
            TestId::Quantization,
            "the fewest bits of both converters (the measurement over ±10, the command over ±1) \
             at which every initial condition still settles",
            "",
        ),
    ] {
        let found: Vec<(&str, f64)> = result
            .controllers
            .iter()
            .filter_map(|c| {
                let margin = c.margins.iter().find(|m| m.side.test == test)?;
                let value = margin.margin.filter(|_| margin.bound == Bound::Found)?;
                Some((&*c.id, value))
            })
            .collect();
        let others = |bound: Bound| {
            result
                .controllers
                .iter()
                .filter_map(|c| c.margins.iter().find(|m| m.side.test == test))
                .filter(|m| m.bound == bound)
                .count()
        };
        let Some(label) = test.margins().first().map(|rule| rule.label) else {
            continue;
        };
        let lowest = found.iter().map(|f| f.1).fold(f64::INFINITY, f64::min);
        let highest = found.iter().map(|f| f.1).fold(f64::NEG_INFINITY, f64::max);
        let at = |value: f64| {
            found
                .iter()
                .filter(|f| f.1 == value)
                .map(|f| format!("`{}`", f.0))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut clauses = Vec::new();
        if lowest == highest {
            clauses.push(format!("is {}{unit} for {}", short(lowest), at(lowest)));
        } else if !found.is_empty() {
            clauses.push(format!(
                "runs from {}{unit} ({}) to {}{unit} ({})",
                short(lowest),
                at(lowest),
                short(highest),
                at(highest)
            ));
        }
        for (bound, what) in [
            (Bound::BeyondSearch, "settle as far as the search looked"),
            (Bound::FailsAtStart, "do not settle where the search starts"),
            (Bound::Refused, "reached a value the step cannot simulate"),
        ] {
            let count = others(bound);
            if count > 0 {
                clauses.push(format!("{count} {what}"));
            }
        }
        if clauses.is_empty() {
            continue;
        }
        parts.push(format!("{label}, {what}, {}", clauses.join("; ")));
    }
    (!parts.is_empty()).then(|| {
        format!(
            "The controller as deployed (conventions §3.12, not in the paper): {}.",
            parts.join("; and ")
        )
    })
}

impl MarginsResult {
    /// The headings of the margin columns (from the first controller's sides).
    fn headings(&self) -> Vec<String> {
        self.controllers
            .first()
            .map(|c| c.margins.iter().map(side_heading).collect())
            .unwrap_or_default()
    }

    /// The notes under the table: pieces of regions that are not intervals, and searches
    /// that stopped early.
    fn notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        for c in &self.controllers {
            for m in &c.margins {
                if !m.interval {
                    notes.push(format!(
                        "{} {}: not one interval; settles on {}",
                        c.id,
                        side_heading(m),
                        pieces_text(m)
                    ));
                }
                if let Some(note) = &m.note {
                    notes.push(format!("{} {}: {note}", c.id, side_heading(m)));
                }
            }
        }
        notes
    }

    /// The table as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut md = String::from("# Margins: Table 2 in numbers\n\n");
        md.push_str(&format!(
            "For each controller and each one-parameter stabilization test, the boundary of the \
             region where all {} initial conditions settle, found by bracketing from the nominal \
             value and bisecting to {} % of the value or {} (conventions §8.1). In brackets: the \
             NAST 90 % of the way from the nominal to the margin (for m_lo and m_hi in log m, \
             for R* and k* in 1/R and 1/k, for Ts* from the step dt, for bits* at bits* \
             itself, the nearest whole number). ≥ / ≤: every probe settled up to the farthest value \
             searched; —: the start itself does not settle; †: the region is not one interval \
             (its pieces are listed below). dt = {} s, horizon {} s, noise seed {} (run i draws \
             stream i).\n\n",
            self.initial_conditions,
            format_number(self.tolerance.relative * 100.0),
            format_number(self.tolerance.absolute),
            format_number(self.settings.dt),
            format_number(self.settings.horizon),
            self.seed,
        ));
        md.push_str(&self.table().to_markdown());
        if let Some(paragraph) = deployed_paragraph(self) {
            md.push_str(&format!("\n{paragraph}\n"));
        }
        let notes = self.notes();
        if !notes.is_empty() {
            md.push_str("\n## Notes\n\n");
            for note in notes {
                md.push_str(&format!("- {note}\n"));
            }
        }
        md
    }

    /// The table, on the report page and in [`MarginsResult::to_markdown`]: each cell sorts by
    /// its margin, and its details give the first failure, the initial condition that failed
    /// and the probes made.
    pub fn table(&self) -> Table {
        let mut columns = vec![Column::left("controller")];
        columns.extend(self.headings().into_iter().map(Column::left));
        let rows = self
            .controllers
            .iter()
            .map(|c| {
                let mut cells = vec![Cell::code(&*c.id)];
                for m in &c.margins {
                    let mut details = Vec::new();
                    if let (Some(f), Some(witness)) = (m.first_failure, m.witness) {
                        let [q1, q2] = witness.first_two();
                        details.push(format!(
                            "first failure at {} = {}, from (q1, q2) = ({}, {})",
                            m.parameter,
                            short(f),
                            format_number(q1),
                            format_number(q2)
                        ));
                    }
                    if !m.interval {
                        details.push(format!("settles on {}", pieces_text(m)));
                    }
                    details.push(format!("{} conditions simulated", m.probes));
                    if let Some(note) = &m.note {
                        details.push(note.clone());
                    }
                    cells.push(Cell::number(margin_cell(m), m.margin).with_details(details));
                }
                cells
            })
            .collect();
        Table::new(
            "margins",
            "Margins — Table 2 in numbers: the boundary of the region where every initial \
             condition settles, and (in brackets) the NAST 90 % of the way to it",
            columns,
            rows,
        )
    }
}

/// The report's margins section: the eleven controllers of Table 2 on every margin.
pub struct MarginsSection;

/// What the margins section searches.
pub struct MarginsPlan {
    controllers: Vec<AnyController>,
    sides: Vec<MarginSide>,
    config: SimConfig,
    tolerance: Tolerance,
}

/// Each search counts as one run of the progress bar: how many runs a search makes is known
/// only once it has made them.
impl Cost for MarginsPlan {
    fn run_count(&self) -> usize {
        self.controllers.len() * self.sides.len()
    }

    fn work(&self) -> Result<Work, ConfigError> {
        margins_work(
            &self.controllers,
            &self.sides,
            &PlantModel::default(),
            &self.config,
            &initial_conditions(),
        )
    }
}

impl SectionSteps for MarginsSection {
    type Plan = MarginsPlan;
    type Data = MarginsResult;

    const TITLE: &'static str = "Margins: Table 2 in numbers";

    fn plan(&self, options: &ReproduceOptions) -> Result<MarginsPlan, ConfigError> {
        let controllers = ControllerId::suite()
            .iter()
            .map(|id| id.build_nominal())
            .collect::<Result<_, _>>()?;
        Ok(MarginsPlan {
            controllers,
            sides: margin_sides(&TestId::DEFAULT_APPENDAGE_MASSES, &options.config),
            config: options.config,
            tolerance: options.margin_tolerance,
        })
    }

    fn parts<'p>(&self, plan: &'p MarginsPlan) -> Vec<&'p dyn Cost> {
        vec![plan]
    }

    fn run(
        &self,
        plan: &MarginsPlan,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<MarginsResult, ConfigError> {
        let base = PlantModel::default();
        let initial = initial_conditions();
        let setting = MarginSetting {
            base: &base,
            config: &plan.config,
            initial: &initial,
            seed: 0,
            tolerance: plan.tolerance,
        };
        Ok(MarginsResult::find(
            &plan.controllers,
            &plan.sides,
            &setting,
            on_run,
        ))
    }

    fn render(&self, data: &MarginsResult, dir: &Path) -> Result<SectionSummary, OutputError> {
        let markdown = data.to_markdown();
        output::write_atomic(&dir.join("margins.md"), markdown.as_bytes())?;
        output::write_json(&dir.join("margins.json"), data)?;
        let searches =
            data.controllers.len() * data.controllers.first().map_or(0, |c| c.margins.len());
        let bounded = data
            .controllers
            .iter()
            .flat_map(|c| &c.margins)
            .filter(|m| m.bound == Bound::Found)
            .count();
        let split = data
            .controllers
            .iter()
            .flat_map(|c| &c.margins)
            .filter(|m| !m.interval)
            .count();
        Ok(SectionSummary {
            title: Self::TITLE.to_string(),
            files: vec![
                (
                    "margins.md".to_string(),
                    "each controller's margin on each one-parameter test, with the NAST at 90 % of it".to_string(),
                ),
                (
                    "margins.json".to_string(),
                    "the same as data, with every search's bracket, pieces and probes (docs/conventions.md §8.1)".to_string(),
                ),
            ],
            summary: format!(
                "Of {searches} margins searched, {bounded} are bounded within the range searched, and {split} settling regions are not one interval.{}",
                deployed_paragraph(data).map(|p| format!(" {p}")).unwrap_or_default()
            ),
            display: None,
            tables: vec![data.table()],
            charts: Vec::new(),
            seconds: 0.0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn numbers_are_shown_to_three_digits() {
        assert_eq!(short(0.123456), "0.123");
        assert_eq!(short(12.3456), "12.3");
        assert_eq!(short(1234.6), "1235");
        assert_eq!(short(1.0), "1");
        assert_eq!(short(f64::INFINITY), "∞");
        assert_eq!(short(-0.05), "-0.05");
    }
}
