//! Table 2 regenerated: each controller's stabilization ratings from the measured sweeps, by
//! the written rule of [`crate::rating`], next to the paper's hand-given letters, with every
//! disagreement described by what the measured curve shows.

use super::measured::Measured;
use super::paper::{table2_row, TABLE2_COLUMNS};
use super::table::{Cell, Column, Table};
use super::text_form;
use crate::control::ControllerId;
use crate::experiment::suite::TestId;
use crate::experiment::Provenance;
use crate::experiment::{ControllerResult, PointResult};
use crate::params::format_number;
use crate::rating::{Grade, RatingRule, TestRating};
use crate::scenario::Table2Column;
use serde::Serialize;
use std::fmt::Write;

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
    /// the same without the rule's time term ([`RatingRule::without_time_term`])
    pub without_time_term: Agreement,
    /// the cells the time term changes: their grades without it
    pub time_term_changes: Vec<GradeChange>,
    /// how many cells change when each threshold moves by ±20 %
    pub sensitivity: Vec<ThresholdSensitivity>,
    /// what made it: the library's version
    #[serde(flatten)]
    pub provenance: Provenance,
}

/// How far a table's grades agree with the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Agreement {
    /// cells equal to the paper's
    pub agreements: usize,
    /// cells within one grade of the paper's
    pub within_one_grade: usize,
}

/// A cell whose grade another rule changes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GradeChange {
    /// controller name
    pub name: &'static str,
    /// column title
    pub column: &'static str,
    /// the grade by the other rule
    pub other: Grade,
    /// the grade by the table's rule
    pub ours: Grade,
    /// the paper's grade
    pub paper: Grade,
}

/// One threshold moved down and up.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThresholdSensitivity {
    /// the threshold's field in [`RatingRule`]
    pub threshold: &'static str,
    /// its value in the table's rule
    pub value: f64,
    /// moved down by 20 %
    pub lower: ThresholdShift,
    /// moved up by 20 %
    pub higher: ThresholdShift,
}

/// The table rated with one threshold moved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThresholdShift {
    /// the threshold's value
    pub value: f64,
    /// cells whose grade differs from the table's
    pub changed: usize,
    /// cells that then agree with the paper
    pub agreements: usize,
}

/// How much each threshold moves, down and up, in the sensitivity analysis.
pub const SENSITIVITY_STEP: f64 = 0.2;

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
            "mean slowdown {:.2}× (worst NAST {:.1} s at {}, {:.0} % of the horizon; nominal \
             {:.1} s)",
            rating.slowdown.unwrap_or(f64::NAN),
            worst.0,
            fmt_v(worst.1),
            100.0 * rating.worst_share.unwrap_or(f64::NAN),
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

/// Every controller's row of `nominal`, rated by `rule` on the sweeps of `sweeps`.
fn rate_rows(
    nominal: &Measured,
    sweeps: &[(TestId, Measured)],
    rule: &RatingRule,
) -> Vec<Table2Row> {
    let mut rows = Vec::new();
    for (id, controller) in nominal.controllers() {
        let Some(paper) = table2_row(id) else {
            continue;
        };
        let nominal_nast = controller.points.first().and_then(|p| p.nast);
        let mut cells = Vec::new();
        for ((title, column), paper) in TABLE2_COLUMNS.iter().zip(Table2Column::ALL).zip(paper) {
            let mut test_cells = Vec::new();
            for test in column.tests() {
                let Some((sweep, horizon)) = sweeps
                    .iter()
                    .find(|(t, _)| *t == test)
                    .and_then(|(_, s)| Some((s.controller(id)?, s.result.settings.horizon)))
                else {
                    continue;
                };
                let rating = rule.rate(sweep, nominal_nast, horizon);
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
    rows
}

/// How far `rows` agree with the paper.
fn agreement(rows: &[Table2Row]) -> Agreement {
    let cells = || rows.iter().flat_map(|r| &r.cells);
    Agreement {
        agreements: cells().filter(|c| c.agrees).count(),
        within_one_grade: cells()
            .filter(|c| c.paper.points().abs_diff(c.ours.points()) <= 1)
            .count(),
    }
}

/// The cells of `rows` whose grade in `other` differs, with both grades.
fn changes(rows: &[Table2Row], other: &[Table2Row]) -> Vec<GradeChange> {
    rows.iter()
        .zip(other)
        .flat_map(|(row, other_row)| {
            row.cells
                .iter()
                .zip(&other_row.cells)
                .filter(|(a, b)| a.ours != b.ours)
                .map(|(a, b)| GradeChange {
                    name: row.name,
                    column: a.column,
                    other: b.ours,
                    ours: a.ours,
                    paper: a.paper,
                })
        })
        .collect()
}

impl Table2 {
    /// Rate every controller of `nominal` on the sweeps of `sweeps`, each with its test, and
    /// rate them again without the time term and with each threshold moved by ±20 %.
    pub fn build(nominal: &Measured, sweeps: &[(TestId, Measured)], rule: RatingRule) -> Self {
        let rows = rate_rows(nominal, sweeps, &rule);
        let compared = rows.iter().map(|r| r.cells.len()).sum();
        let ours = agreement(&rows);
        let before = rate_rows(nominal, sweeps, &rule.without_time_term());
        let shift = |field: fn(&mut RatingRule) -> &mut f64, factor: f64| -> ThresholdShift {
            let mut moved = rule;
            *field(&mut moved) *= factor;
            let moved_rows = rate_rows(nominal, sweeps, &moved);
            ThresholdShift {
                value: *field(&mut moved),
                changed: changes(&rows, &moved_rows).len(),
                agreements: agreement(&moved_rows).agreements,
            }
        };
        let sensitivity = RatingRule::THRESHOLDS
            .iter()
            .map(|&(name, field)| ThresholdSensitivity {
                threshold: name,
                value: *field(&mut rule.clone()),
                lower: shift(field, 1.0 - SENSITIVITY_STEP),
                higher: shift(field, 1.0 + SENSITIVITY_STEP),
            })
            .collect();
        Table2 {
            rule,
            time_term_changes: changes(&rows, &before),
            without_time_term: agreement(&before),
            rows,
            agreements: ours.agreements,
            compared,
            within_one_grade: ours.within_one_grade,
            sensitivity,
            provenance: Provenance::library(),
        }
    }

    /// The table, on the report's web page and in [`Table2::to_markdown`]: each disagreement
    /// carries what the measured curves show.
    pub fn table(&self) -> Table {
        let mut columns = vec![Column::left("Controller")];
        columns.extend(TABLE2_COLUMNS.iter().map(|c| Column::left(*c)));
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
        Table::new(
            "table2",
            format!(
                "Table 2 — stabilization: ours (the paper's in brackets); {} of {} cells agree, \
                 {} within one grade (≠: they differ; \"why\" gives what the measured curves show)",
                self.agreements, self.compared, self.within_one_grade
            ),
            columns,
            rows,
        )
    }

    /// The sensitivity analysis, on the report's web page and in [`Table2::to_markdown`]: each
    /// threshold moved ±20 %.
    pub fn sensitivity_table(&self) -> Table {
        let step = 100.0 * SENSITIVITY_STEP;
        let count = |n: usize| Cell::number(n.to_string(), Some(n as f64));
        Table::new(
            "table2-sensitivity",
            format!(
                "Table 2's rule — cells that change when one threshold moves by ±{step:.0} %, and \
                 cells that then agree with the paper ({} of {} now; {} without the time term)",
                self.agreements, self.compared, self.without_time_term.agreements
            ),
            vec![
                Column::left("threshold"),
                Column::right("value"),
                Column::right(format!("−{step:.0} %: changed")),
                Column::right("agree"),
                Column::right(format!("+{step:.0} %: changed")),
                Column::right("agree"),
            ],
            self.sensitivity
                .iter()
                .map(|t| {
                    vec![
                        Cell::code(t.threshold),
                        Cell::number(format_number(t.value), Some(t.value)),
                        count(t.lower.changed),
                        count(t.lower.agreements),
                        count(t.higher.changed),
                        count(t.higher.agreements),
                    ]
                })
                .collect(),
        )
    }

    /// Every test of every controller, as [`Table2::to_markdown`] ends.
    fn tests_table(&self) -> Table {
        let rows = self
            .rows
            .iter()
            .flat_map(|row| {
                row.cells.iter().flat_map(|cell| &cell.tests).map(|t| {
                    let rating = &t.rating;
                    vec![
                        Cell::text(row.name),
                        Cell::text(t.test.to_string()),
                        Cell::number(
                            format!("{:.0} %", 100.0 * rating.settled),
                            Some(rating.settled),
                        ),
                        Cell::number(
                            format!("{}/{}", rating.settled_points, rating.points),
                            Some(rating.settled_points as f64),
                        ),
                        Cell::number(
                            rating
                                .slowdown
                                .map_or("—".to_string(), |s| format!("{s:.2}×")),
                            rating.slowdown,
                        ),
                        Cell::number(
                            rating
                                .worst_share
                                .map_or("—".to_string(), |s| format!("{s:.2}")),
                            rating.worst_share,
                        ),
                        Cell::number(
                            format!("{:.0} %", 100.0 * rating.chattering),
                            Some(rating.chattering),
                        ),
                        Cell::text(rating.grade.to_string()),
                    ]
                })
            })
            .collect();
        Table::new(
            "table2-tests",
            "Table 2's tests — every test of every controller, rated",
            vec![
                Column::left("Controller"),
                Column::left("test"),
                Column::right("settled"),
                Column::right("fully settled values"),
                Column::right("slowdown"),
                Column::right("time share"),
                Column::right("chattering"),
                Column::center("grade"),
            ],
            rows,
        )
    }

    /// The table as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# Table 2 — performance summary for stabilization\n");
        let _ = writeln!(
            md,
            "Regenerated by naive-control {}. Each cell is **ours** (from the measured sweeps, by the written rule below) and, in brackets, the paper's hand-given letter; **≠** marks a disagreement. \
             {} of {} cells agree; {} are within one grade.\n",
            self.provenance.version, self.agreements, self.compared, self.within_one_grade
        );
        md.push_str(&self.table().to_markdown());
        let r = &self.rule;
        let _ = writeln!(
            md,
            "\n## The rule\n\n\
             For each test: *settled* = fraction of all runs over the grid (every grid value × 20 initial conditions) that settle; \
             *slowdown* = mean over the fully settled grid values of NAST ÷ nominal NAST; \
             *time share* = the worst NAST over the fully settled grid values ÷ the horizon. \
             E: every run settles, slowdown ≤ {} and time share ≤ {}; G: settled ≥ {:.0} %, slowdown ≤ {} and time share ≤ {}; F: settled ≥ {:.0} %, slowdown ≤ {} and time share ≤ {}; P: settled ≥ {:.0} %; VP: below. \
             One grade lower when more than {:.0} % of the runs chatter. A column of several tests takes the mean grade (E = 4 … VP = 0), rounded to the nearest, halves down. \
             The rule was written from what a control engineer would call good or poor, not fitted to the paper's letters (see `rating.rs`).\n",
            r.excellent_slowdown,
            r.excellent_time_share,
            100.0 * r.good_settled,
            r.good_slowdown,
            r.good_time_share,
            100.0 * r.fair_settled,
            r.fair_slowdown,
            r.fair_time_share,
            100.0 * r.poor_settled,
            100.0 * r.chattering_share
        );
        let before = &self.without_time_term;
        let _ = writeln!(
            md,
            "## What the time term changes\n\n\
             Without the time share (slowdown and settled fraction only), {} of {} cells agree with the paper and {} are within one grade; with it, {} and {}.\n",
            before.agreements, self.compared, before.within_one_grade, self.agreements, self.within_one_grade
        );
        if self.time_term_changes.is_empty() {
            let _ = writeln!(md, "It changes no cell.\n");
        } else {
            let _ = writeln!(md, "The cells it changes:\n");
            for c in &self.time_term_changes {
                let _ = writeln!(
                    md,
                    "- {}, {}: {} without it, {} with it (the paper's {}).",
                    c.name, c.column, c.other, c.ours, c.paper
                );
            }
            let _ = writeln!(md);
        }
        let _ = writeln!(
            md,
            "## How much each threshold matters\n\n\
             Each threshold moved by ±{:.0} % on its own, the others as above: the cells whose grade changes, and the cells that then agree with the paper ({} now).\n",
            100.0 * SENSITIVITY_STEP,
            self.agreements
        );
        md.push_str(&self.sensitivity_table().to_markdown());
        let _ = writeln!(md);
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
        md.push_str(&self.tests_table().to_markdown());
        md
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::Study;
    use crate::sim::SimConfig;

    /// Short sweeps of two controllers, one slow to begin with.
    fn measured() -> (Measured, Vec<(TestId, Measured)>) {
        let config = SimConfig::new(0.01, 80.0).unwrap();
        let controllers = vec![
            ControllerId::Pd.build_nominal().unwrap(),
            ControllerId::DirectAdaptive.build_nominal().unwrap(),
        ];
        let nominal = Measured::run(&Study::nominal(controllers.clone(), config), &|| {});
        let sweeps = [TestId::Mass, TestId::Delay]
            .into_iter()
            .map(|test| {
                let study = test
                    .study(controllers.clone())
                    .config(config)
                    .build()
                    .unwrap();
                (test, Measured::run(&study, &|| {}))
            })
            .collect();
        (nominal, sweeps)
    }

    fn grades(table: &Table2) -> Vec<Grade> {
        table
            .rows
            .iter()
            .flat_map(|r| r.cells.iter().map(|c| c.ours))
            .collect()
    }

    /// The "before" figures and the sensitivity counts are those of the table rated again by
    /// the other rule on its own.
    #[test]
    fn the_comparisons_are_the_tables_of_the_other_rules() {
        let (nominal, sweeps) = measured();
        let rule = RatingRule::default();
        let table = Table2::build(&nominal, &sweeps, rule);
        let before = Table2::build(&nominal, &sweeps, rule.without_time_term());
        assert_eq!(table.without_time_term.agreements, before.agreements);
        assert_eq!(
            table.without_time_term.within_one_grade,
            before.within_one_grade
        );
        let differing = grades(&table)
            .iter()
            .zip(grades(&before))
            .filter(|(a, b)| **a != *b)
            .count();
        assert_eq!(table.time_term_changes.len(), differing);
        assert_eq!(table.sensitivity.len(), RatingRule::THRESHOLDS.len());
        for (t, (name, field)) in table.sensitivity.iter().zip(RatingRule::THRESHOLDS) {
            assert_eq!(t.threshold, name);
            let mut lower = rule;
            *field(&mut lower) *= 1.0 - SENSITIVITY_STEP;
            let moved = Table2::build(&nominal, &sweeps, lower);
            let changed = grades(&table)
                .iter()
                .zip(grades(&moved))
                .filter(|(a, b)| **a != *b)
                .count();
            assert_eq!(
                (t.lower.changed, t.lower.agreements),
                (changed, moved.agreements),
                "{name}"
            );
        }
        // Every time share is the worst settled NAST of its sweep over the horizon.
        for row in &table.rows {
            for test in row.cells.iter().flat_map(|c| &c.tests) {
                if let Some(share) = test.rating.worst_share {
                    assert!(share > 0.0 && share <= 1.0, "{}: {share}", row.name);
                }
            }
        }
    }
}
