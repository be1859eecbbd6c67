//! `worst-case`: the point of the box of uncertain keys where each controller does worst,
//! searched for or given.

use super::uncertain::{UncertainFrom, UncertainSource};
use super::{Setting, SettingsFrom};
use crate::error::{ConfigError, Field, Words};
use crate::experiment::Work;
use crate::robustness::worst_case::DEFAULT_BUDGET;
use crate::robustness::UncertainStudy;
use crate::robustness::{ControllerWorst, WorstCaseSearch, WorstCaseSettings};
use crate::scenario::Knob;

/// A worst-case job.
#[derive(Debug, Clone)]
pub struct WorstCaseRequest {
    /// the box and the study it changes
    pub source: UncertainFrom,
    /// points evaluated per controller (default: [`DEFAULT_BUDGET`]); not with a point given
    pub budget: Option<usize>,
    /// the search's seed (default: 0); not with a point given
    pub seed: Option<u64>,
    /// the point to simulate instead of searching: a value for every uncertain key (none:
    /// search)
    pub at: Vec<AtItem>,
}

/// One key's value of the point a worst case simulates.
#[derive(Debug, Clone, PartialEq)]
pub enum AtItem {
    /// `KEY=VALUE` as text, parsed and checked by the request
    Text(String),
    /// the key and its value, parsed by the front end
    Value(Knob, f64),
}

/// A worst-case job checked, with its work.
#[derive(Debug, Clone)]
pub struct PreparedWorstCase {
    /// the search
    pub search: WorstCaseSearch,
    /// the point given, in the order of the uncertain keys (`None`: search)
    pub point: Option<Vec<f64>>,
    /// the work of the search or of the point
    pub work: Work,
    /// where the run settings came from
    pub from: SettingsFrom,
}

/// A finite number (surrounding blanks allowed), or why the text is not one.
fn finite(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| "not a number".to_string())?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err("not a finite number".into())
    }
}

/// A point's key and value from a `KEY=VALUE` item.
fn at_item(what: Field, text: &str) -> Result<(Knob, f64), ConfigError> {
    let (knob, value) = Knob::split_item(what.clone(), text, "KEY=VALUE (e.g. mass=1.5)")?;
    let value = finite(value).map_err(|reason| ConfigError::Malformed {
        what,
        text: text.to_string(),
        reason,
    })?;
    Ok((knob, value))
}

impl WorstCaseRequest {
    /// Refuse a search's settings with a point given: `at` searches nothing.
    fn check_at(&self) -> Result<(), ConfigError> {
        if !self.at.is_empty() {
            let searched = [
                (Setting::Budget, self.budget.map(|b| b.to_string())),
                (Setting::Seed, self.seed.map(|s| s.to_string())),
            ];
            if let Some((setting, Some(value))) = searched.into_iter().find(|(_, v)| v.is_some()) {
                return Err(ConfigError::NotApplicable {
                    what: setting.into(),
                    text: value,
                    reason: Words::new()
                        .field(Setting::At)
                        .text(
                            " simulates the point it is given and searches nothing, so it takes \
                             no ",
                        )
                        .field(setting),
                });
            }
        }
        Ok(())
    }

    /// The checked search (or point) and its work; nothing runs.
    pub fn prepare(&self) -> Result<PreparedWorstCase, ConfigError> {
        self.check_at()?;
        self.prepare_from(self.source.read()?)
    }

    /// [`WorstCaseRequest::prepare`] of a source already read (its own `source` unused).
    pub fn prepare_from(&self, source: UncertainSource) -> Result<PreparedWorstCase, ConfigError> {
        self.check_at()?;
        let search = WorstCaseSearch::new(WorstCaseSettings {
            study: UncertainStudy {
                plant: source.plant,
                base: source.base,
                uncertain: source.uncertain,
                controllers: source.controllers,
                config: source.config,
                initial: source.initial,
            },
            budget: self.budget.unwrap_or(DEFAULT_BUDGET),
            seed: self.seed.unwrap_or(0),
        })?;
        let point = if self.at.is_empty() {
            None
        } else {
            let items = self
                .at
                .iter()
                .map(|item| match item {
                    AtItem::Text(text) => at_item(Setting::At.into(), text),
                    AtItem::Value(knob, value) => Ok((*knob, *value)),
                })
                .collect::<Result<Vec<_>, _>>()?;
            Some(search.point_of(Setting::At.into(), &items)?)
        };
        let points = if point.is_some() { 0 } else { search.budget };
        let work = search.work(points)?;
        Ok(PreparedWorstCase {
            search,
            point,
            work,
            from: source.from,
        })
    }
}

impl PreparedWorstCase {
    /// The points evaluated in all: the budget for every controller, none for a point given.
    pub fn evaluations(&self) -> usize {
        match self.point {
            Some(_) => 0,
            None => self.search.budget * self.search.controllers.len(),
        }
    }

    /// Search (calling `on_evaluation` after each point) or simulate the point given.
    pub fn run(&self, on_evaluation: &(dyn Fn() + Sync)) -> Vec<ControllerWorst> {
        match &self.point {
            Some(values) => self.search.run_at(values),
            None => self.search.run(on_evaluation),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::request::{ControllerSelection, Controllers, Problem, RunSettings};

    fn request(at: Vec<AtItem>, budget: Option<usize>) -> WorstCaseRequest {
        WorstCaseRequest {
            source: UncertainFrom::Arguments {
                uncertain: vec!["mass=uniform:0.5:2".into()],
                controllers: Controllers::Selected(ControllerSelection::of_ids("pd")),
                run: RunSettings {
                    dt: 0.01,
                    ..RunSettings::default()
                },
                problem: Problem::default(),
            },
            budget,
            seed: None,
            at,
        }
    }

    #[test]
    fn a_point_given_takes_no_search_setting_and_is_checked() {
        let refused = request(vec![AtItem::Text("mass=1".into())], Some(3))
            .prepare()
            .unwrap_err();
        assert_eq!(
            refused.to_string(),
            "malformed budget '3': at simulates the point it is given and searches nothing, so \
             it takes no budget"
        );
        for item in [
            AtItem::Text("mass=x".into()),
            AtItem::Text("mass=3".into()),
            AtItem::Value(Knob::Delay, 0.1),
        ] {
            assert!(
                request(vec![item.clone()], None).prepare().is_err(),
                "{item:?}"
            );
        }
        let text = request(vec![AtItem::Text("mass=1.5".into())], None)
            .prepare()
            .unwrap();
        let value = request(vec![AtItem::Value(Knob::Mass, 1.5)], None)
            .prepare()
            .unwrap();
        assert_eq!(text.point, Some(vec![1.5]));
        assert_eq!(value.point, text.point);
        assert_eq!((text.evaluations(), text.work), (0, value.work));
        let search = request(Vec::new(), None).prepare().unwrap();
        assert_eq!(search.point, None);
        assert_eq!(search.evaluations(), DEFAULT_BUDGET);
    }
}
