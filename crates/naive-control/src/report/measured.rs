//! A study's results together with the typed ids of the controllers that ran, so the tables
//! look controllers up by [`ControllerId`] rather than by the text in the results.

use crate::control::ControllerId;
use crate::experiment::suite::TestId;
use crate::experiment::{run_study_with_progress, ControllerResult, Study, StudyResult};
use serde::Serialize;

/// A study's results and its controllers' ids, in the study's order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measured {
    /// the built-in id of each controller of the study, in its order (`None` for a law of
    /// the user's own, which the paper's tables leave out)
    pub ids: Vec<Option<ControllerId>>,
    /// the results (SPEC §5)
    pub result: StudyResult,
}

impl Measured {
    /// Run `study`, calling `on_run` after each run.
    pub fn run(study: &Study, on_run: &(dyn Fn() + Sync)) -> Self {
        Measured {
            ids: study.controllers.iter().map(|c| c.builtin()).collect(),
            result: run_study_with_progress(study, on_run),
        }
    }

    /// Each controller's results with its id, in the study's order.
    pub fn controllers(&self) -> impl Iterator<Item = (ControllerId, &ControllerResult)> {
        self.ids
            .iter()
            .zip(&self.result.controllers)
            .filter_map(|(id, result)| id.map(|id| (id, result)))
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
    /// its results (SPEC §5)
    pub result: StudyResult,
}

impl Sweep {
    /// The file the sweep is written to.
    pub fn file_name(&self) -> String {
        format!("sweep-{}.json", self.test.as_str())
    }
}
