//! The `[report]` table: what `naive-control report FILE` adds to the file's study
//! (conventions §6.9). Every name is checked here, where its line is known: a margin is a
//! one-parameter test with a grid or a condition key, a tuning names a controller of the file.

use super::walk::{Field, Walked};
use crate::experiment::suite::TestId;
use crate::scenario::Knob;

/// What a margins list names: a test (its margins as `margins --tests` finds them) or a
/// condition key (as `margins --key`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarginItem {
    /// a one-parameter test with a grid
    Test(TestId),
    /// a condition key that is not the name of a test
    Key(Knob),
}

impl MarginItem {
    /// The name as the file gives it.
    pub fn name(self) -> &'static str {
        match self {
            MarginItem::Test(test) => test.as_str(),
            MarginItem::Key(knob) => knob.key(),
        }
    }
}

/// The Monte Carlo samples of a report by default.
pub const DEFAULT_REPORT_SAMPLES: u64 = 100;

/// The `[report]` table, read and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportTable {
    /// the margins to search (`None`: every test that applies to the plant)
    pub margins: Option<Vec<MarginItem>>,
    /// the controllers to tune, by name
    pub tune: Vec<String>,
    /// the Monte Carlo's samples, when the file has `[uncertain]`
    pub samples: u64,
    /// whether to search the `[uncertain]` box for the worst case
    pub worst_case: bool,
    /// the page's title (default: the file's name)
    pub title: Option<String>,
}

impl Default for ReportTable {
    fn default() -> Self {
        ReportTable {
            margins: None,
            tune: Vec::new(),
            samples: DEFAULT_REPORT_SAMPLES,
            worst_case: true,
            title: None,
        }
    }
}

/// Read `[report]`; `controllers` are the names of the file's controllers.
pub(super) fn read(field: &Field<'_>, controllers: &[&str]) -> Walked<ReportTable> {
    let table = field.table(&["margins", "tune", "samples", "worst_case", "title"])?;
    let margins = table
        .get("margins")
        .map(|list| {
            let mut items: Vec<MarginItem> = Vec::new();
            for entry in list.items()? {
                let name = entry.string()?.trim();
                let item = match (name.parse::<TestId>(), Knob::from_key(name)) {
                    (Ok(test), _) if test.has_grid() => MarginItem::Test(test),
                    (Ok(test), _) => {
                        return Err(entry.error(format!(
                            "the {} test has no parameter to search (margins are found on the \
                             tests with a grid and on condition keys)",
                            test.as_str()
                        )))
                    }
                    (Err(_), Some(knob)) => MarginItem::Key(knob),
                    (Err(_), None) => {
                        let tests: Vec<TestId> = TestId::ALL
                            .iter()
                            .copied()
                            .filter(|t| t.has_grid())
                            .collect();
                        return Err(entry.error(format!(
                            "'{name}' is neither a test with a grid ({}) nor a condition key \
                             ({})",
                            tests
                                .iter()
                                .map(|t| t.as_str())
                                .collect::<Vec<_>>()
                                .join(", "),
                            Knob::known_keys()
                        )));
                    }
                };
                if items.contains(&item) {
                    return Err(entry.error(format!("'{name}' is listed twice")));
                }
                items.push(item);
            }
            Ok(items)
        })
        .transpose()?;
    let tune = table
        .get("tune")
        .map(|list| {
            let mut names: Vec<String> = Vec::new();
            for entry in list.items()? {
                let name = entry.string()?;
                if !controllers.contains(&name) {
                    return Err(entry.error(format!(
                        "the file has no controller '{name}' (it has: {})",
                        controllers.join(", ")
                    )));
                }
                if names.iter().any(|n| n == name) {
                    return Err(entry.error(format!("'{name}' is listed twice")));
                }
                names.push(name.to_string());
            }
            Ok(names)
        })
        .transpose()?
        .unwrap_or_default();
    let samples = table
        .get("samples")
        .map(|f| {
            f.integer_in(1, crate::robustness::montecarlo::MAX_SAMPLES as i64)
                .map(|n| n as u64)
        })
        .transpose()?
        .unwrap_or(DEFAULT_REPORT_SAMPLES);
    let worst_case = table
        .get("worst_case")
        .map(|f| f.boolean())
        .transpose()?
        .unwrap_or(true);
    let title = table
        .get("title")
        .map(|f| {
            let text = f.string()?.trim();
            if text.is_empty() || text.chars().count() > 200 || text.chars().any(char::is_control) {
                return Err(f.error(
                    "a title is one line of 1 to 200 characters, without control characters",
                ));
            }
            Ok(text.to_string())
        })
        .transpose()?;
    Ok(ReportTable {
        margins,
        tune,
        samples,
        worst_case,
        title,
    })
}
