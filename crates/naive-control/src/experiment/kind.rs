//! Which experiment a study is: the nominal study, one of the tests of
//! [`TESTS`](super::suite::TESTS), or a study file's.

use super::suite::TestId;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// The experiment of a study; the `test` of its JSON (`nominal`, a test id (conventions §3.1)
/// or `study`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StudyKind {
    /// the ideal sensor and actuator on the nominal plant (Table 1, Figs. 1–3)
    Nominal,
    /// one of the off-nominal, disturbance or command tests
    Test(TestId),
    /// an experiment of a study file (`study`)
    File,
}

impl StudyKind {
    /// `nominal` or the test's id.
    pub fn as_str(self) -> &'static str {
        match self {
            StudyKind::Nominal => "nominal",
            StudyKind::Test(test) => test.as_str(),
            StudyKind::File => "study",
        }
    }

    /// The test, `None` for the nominal study.
    pub fn test(self) -> Option<TestId> {
        match self {
            StudyKind::Nominal | StudyKind::File => None,
            StudyKind::Test(test) => Some(test),
        }
    }
}

impl fmt::Display for StudyKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for StudyKind {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for StudyKind {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        match name.as_str() {
            "nominal" => Ok(StudyKind::Nominal),
            "study" => Ok(StudyKind::File),
            test => TestId::ALL
                .iter()
                .chain(TestId::RESPONSE)
                .find(|t| t.as_str() == test)
                .map(|&t| StudyKind::Test(t))
                .ok_or_else(|| serde::de::Error::custom(format!("'{test}' is no study's test"))),
        }
    }
}
