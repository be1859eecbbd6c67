//! Table 2 regenerated: each controller's stabilization ratings from the measured sweeps, by
//! the written rule of [`crate::rating`], next to the paper's hand-given letters, with every
//! disagreement described by what the measured curve shows.

use super::html::{Cell, HtmlTable};
use super::measured::Measured;
use super::paper::{table2_row, TABLE2_COLUMNS};
use super::text_form;
use crate::control::ControllerId;
use crate::experiment::suite::TestId;
use crate::experiment::{ControllerResult, PointResult};
use crate::rating::{Grade, RatingRule, TestRating};
use serde::Serialize;
use std::fmt::Write;

/// The tests behind each column of Table 2.
pub const COLUMN_TESTS: [&[TestId]; 5] = [
    &[TestId::Mass],
    &[TestId::PoleImag, TestId::PoleReal],
    &[TestId::Delay],
    &[TestId::Appendage],
    &[
        TestId::RateLimit,
        TestId::Backlash,
        TestId::Relay,
        TestId::DeadZone,
    ],
];

/// One test's rating inside a cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestCell {
    /// test id
    #[serde(serialize_with = "text_form::test_id")]
    pub test: TestId,
    /// what was measured and the grade
    pub rating: TestRating,
    /// what the measured curve shows, in words
    pub curve: String,
}

/// One cell of Table 2.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table2Cell {
    /// column title
    pub column: &'static str,
    /// our grade
    pub ours: Grade,
    /// the paper's grade
    pub paper: Grade,
    /// whether they agree
    pub agrees: bool,
    /// the tests behind the cell
    pub tests: Vec<TestCell>,
}

/// One controller's row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table2Row {
    /// controller id
    pub id: ControllerId,
    /// controller name
    pub name: &'static str,
    /// nominal NAST the slowdowns are relative to
    pub nominal_nast: Option<f64>,
    /// the five cells
    pub cells: Vec<Table2Cell>,
}

/// Table 2: ours next to the paper's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table2 {
    /// the rule used
    pub rule: RatingRule,
    /// the rows
    pub rows: Vec<Table2Row>,
    /// cells that agree with the paper
    pub agreements: usize,
    /// cells compared
    pub compared: usize,
    /// cells within one grade of the paper's
    pub within_one_grade: usize,
    /// library version
    pub version: &'static str,
}

/// Describe a sweep curve: where the controller stops settling, how far it slows.
fn describe(
    test: TestId,
    sweep: &ControllerResult,
    nominal: Option<f64>,
    rating: &TestRating,
) -> String {
    let mut parts = Vec::new();
    let fmt_v = |p: &PointResult| -> String {
        let mut v = p.value.map_or_else(|| "—".to_string(), |v| format!("{v}"));
        if let Some(f) = &p.family {
            for (k, x) in f {
                let _ = write!(v, " ({k} = {x})");
            }
        }
        v
    };
    let failing: Vec<String> = sweep
        .points
        .iter()
        .filter(|p| p.nast.is_none())
        .map(|p| {
            format!(
                "{} ({}/20{})",
                fmt_v(p),
                p.settled,
                if p.diverged > 0 {
                    format!(", {} diverge", p.diverged)
                } else {
                    String::new()
                }
            )
        })
        .collect();
    if failing.is_empty() {
        parts.push(format!(
            "settles from every initial condition at every {}",
            test.parameter().unwrap_or("condition")
        ));
    } else {
        parts.push(format!(
            "does not settle from every initial condition at {}",
            failing.join(", ")
        ));
    }
    if let (Some(nominal), Some(worst)) = (
        nominal,
        sweep
            .points
            .iter()
            .filter_map(|p| p.nast.map(|n| (n, p)))
            .max_by(|a, b| a.0.total_cmp(&b.0)),
    ) {
        parts.push(format!(
            "mean slowdown {:.2}× (worst NAST {:.1} s at {}, nominal {:.1} s)",
            rating.slowdown.unwrap_or(f64::NAN),
            worst.0,
            fmt_v(worst.1),
            nominal
        ));
    }
    if rating.chattering > 0.0 {
        parts.push(format!(
            "{:.0} % of runs chatter",
            100.0 * rating.chattering
        ));
    }
    format!("{}: {}", test.as_str(), parts.join("; "))
}

impl Table2 {
    /// Rate every controller of `nominal` on the sweeps of `sweeps`, each with its test.
    pub fn build(nominal: &Measured, sweeps: &[(TestId, Measured)], rule: RatingRule) -> Self {
        let mut rows = Vec::new();
        for (id, controller) in nominal.controllers() {
            let Some(paper) = table2_row(id) else {
                continue;
            };
            let nominal_nast = controller.points.first().and_then(|p| p.nast);
            let mut cells = Vec::new();
            for ((title, tests), paper) in TABLE2_COLUMNS.iter().zip(COLUMN_TESTS).zip(paper) {
                let mut test_cells = Vec::new();
                for &test in tests {
                    let Some(sweep) = sweeps
                        .iter()
                        .find(|(t, _)| *t == test)
                        .and_then(|(_, s)| s.controller(id))
                    else {
                        continue;
                    };
                    let rating = rule.rate(sweep, nominal_nast);
                    test_cells.push(TestCell {
                        test,
                        curve: describe(test, sweep, nominal_nast, &rating),
                        rating,
                    });
                }
                let grades: Vec<Grade> = test_cells.iter().map(|c| c.rating.grade).collect();
                let Some(ours) = Grade::mean(&grades) else {
                    continue;
                };
                cells.push(Table2Cell {
                    column: title,
                    ours,
                    paper,
                    agrees: paper == ours,
                    tests: test_cells,
                });
            }
            rows.push(Table2Row {
                id,
                name: id.properties().name,
                nominal_nast,
                cells,
            });
        }
        let compared = rows.iter().map(|r| r.cells.len()).sum();
        let agreements = rows
            .iter()
            .map(|r| r.cells.iter().filter(|c| c.agrees).count())
            .sum();
        let within_one_grade = rows
            .iter()
            .flat_map(|r| &r.cells)
            .filter(|c| c.paper.points().abs_diff(c.ours.points()) <= 1)
            .count();
        Table2 {
            rule,
            rows,
            agreements,
            compared,
            within_one_grade,
            version: crate::VERSION,
        }
    }

    /// The table on the report's web page, from the same cells as [`Table2::to_markdown`]:
    /// each disagreement carries what the measured curves show.
    pub fn to_html(&self) -> HtmlTable {
        let mut headers = vec!["Controller".to_string()];
        headers.extend(TABLE2_COLUMNS.iter().map(|c| c.to_string()));
        let rows = self
            .rows
            .iter()
            .map(|row| {
                let mut cells = vec![Cell::text(row.name)];
                cells.extend(row.cells.iter().map(|cell| {
                    let details = cell
                        .tests
                        .iter()
                        .map(|t| {
                            format!(
                                "{} — settled {:.0} %, grade {}.",
                                t.curve,
                                100.0 * t.rating.settled,
                                t.rating.grade
                            )
                        })
                        .collect();
                    Cell::number(
                        format!("{} ({})", cell.ours, cell.paper),
                        Some(f64::from(cell.ours.points())),
                    )
                    .differing(!cell.agrees)
                    .with_details(if cell.agrees {
                        Vec::new()
                    } else {
                        details
                    })
                }));
                cells
            })
            .collect();
        HtmlTable {
            id: "table2".into(),
            caption: format!(
                "Table 2 — stabilization: ours (the paper's in brackets); {} of {} cells agree, \
                 {} within one grade (≠: they differ; \"why\" gives what the measured curves show)",
                self.agreements, self.compared, self.within_one_grade
            ),
            headers,
            rows,
        }
    }

    /// The table as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# Table 2 — performance summary for stabilization\n");
        let _ = writeln!(
            md,
            "Regenerated by naive-control {}. Each cell is **ours** (from the measured sweeps, by the written rule below) and, in brackets, the paper's hand-given letter; **≠** marks a disagreement. \
             {} of {} cells agree; {} are within one grade.\n",
            self.version, self.agreements, self.compared, self.within_one_grade
        );
        let _ = write!(md, "| Controller |");
        for c in TABLE2_COLUMNS {
            let _ = write!(md, " {c} |");
        }
        let _ = writeln!(md, "\n|---|---|---|---|---|---|");
        for row in &self.rows {
            let _ = write!(md, "| {} |", row.name);
            for cell in &row.cells {
                let _ = write!(
                    md,
                    " {} ({}){} |",
                    cell.ours,
                    cell.paper,
                    if cell.agrees { "" } else { " **≠**" }
                );
            }
            let _ = writeln!(md);
        }
        let r = &self.rule;
        let _ = writeln!(
            md,
            "\n## The rule\n\n\
             For each test: *settled* = fraction of all runs over the grid (every grid value × 20 initial conditions) that settle; \
             *slowdown* = mean over the fully settled grid values of NAST ÷ nominal NAST. \
             E: every run settles and slowdown ≤ {}; G: settled ≥ {:.0} % and slowdown ≤ {}; F: settled ≥ {:.0} % and slowdown ≤ {}; P: settled ≥ {:.0} %; VP: below. \
             One grade lower when more than {:.0} % of the runs chatter. A column of several tests takes the mean grade (E = 4 … VP = 0), rounded to the nearest, halves down. \
             The rule was written from what a control engineer would call good or poor, not fitted to the paper's letters (see `rating.rs`).\n",
            r.excellent_slowdown,
            100.0 * r.good_settled,
            r.good_slowdown,
            100.0 * r.fair_settled,
            r.fair_slowdown,
            100.0 * r.poor_settled,
            100.0 * r.chattering_share
        );
        let _ = writeln!(md, "## What the measured curves show where we disagree\n");
        for row in &self.rows {
            for cell in row.cells.iter().filter(|c| !c.agrees) {
                let _ = writeln!(
                    md,
                    "- **{}, {}**: ours {} vs the paper's {}.",
                    row.name, cell.column, cell.ours, cell.paper
                );
                for t in &cell.tests {
                    let _ = writeln!(
                        md,
                        "  - {} — settled {:.0} %, grade {}.",
                        t.curve,
                        100.0 * t.rating.settled,
                        t.rating.grade
                    );
                }
            }
        }
        let _ = writeln!(md, "\n## Every test, every controller\n");
        let _ = writeln!(md, "| Controller | test | settled | fully settled values | slowdown | chattering | grade |");
        let _ = writeln!(md, "|---|---|---:|---:|---:|---:|:-:|");
        for row in &self.rows {
            for cell in &row.cells {
                for t in &cell.tests {
                    let _ = writeln!(
                        md,
                        "| {} | {} | {:.0} % | {}/{} | {} | {:.0} % | {} |",
                        row.name,
                        t.test,
                        100.0 * t.rating.settled,
                        t.rating.settled_points,
                        t.rating.points,
                        t.rating
                            .slowdown
                            .map_or("—".to_string(), |s| format!("{s:.2}×")),
                        100.0 * t.rating.chattering,
                        t.rating.grade
                    );
                }
            }
        }
        md
    }
}
