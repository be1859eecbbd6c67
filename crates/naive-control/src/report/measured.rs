//! A study's results together with the typed ids of the controllers that ran, so the tables
//! look controllers up by [`ControllerId`] rather than by the text in the results.

use crate::control::ControllerId;
use crate::experiment::suite::TestId;
use crate::experiment::{ControllerResult, Runner, Study, StudyResult};
use serde::Serialize;

/// A study's results, looked up by the controllers' built-in ids.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measured {
    /// the results (conventions §6.3)
    pub result: StudyResult,
}

impl Measured {
    /// Run `study`, calling `on_run` after each run.
    pub fn run(study: &Study, on_run: &(dyn Fn() + Sync)) -> Self {
        Measured {
            result: Runner::new(study).on_run(on_run).run(),
        }
    }

    /// Each built-in controller's results with its id, in the study's order (a law of the
    /// user's own, which the paper's tables leave out, is skipped).
    pub fn controllers(&self) -> impl Iterator<Item = (ControllerId, &ControllerResult)> {
        self.result
            .controllers
            .iter()
            .filter_map(|result| result.builtin.map(|id| (id, result)))
    }

    /// The results of the first controller `id`.
    pub fn controller(&self, id: ControllerId) -> Option<&ControllerResult> {
        self.controllers().find(|(c, _)| *c == id).map(|(_, r)| r)
    }
}

/// One test's results, as `sweep-<test>.json` holds them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    /// the test
    #[serde(serialize_with = "super::text_form::test_id")]
    pub test: TestId,
    /// its results (conventions §6.3)
    pub result: StudyResult,
}

impl Sweep {
    /// The file the sweep is written to.
    pub fn file_name(&self) -> String {
        format!("sweep-{}.json", self.test.as_str())
    }
}
