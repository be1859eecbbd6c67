//! Serialising typed values of the report as the text the JSON files carry: a test by its id,
//! a missing paper entry as "—".

use crate::experiment::suite::TestId;
use serde::ser::SerializeTuple;
use serde::Serializer;
use std::fmt::Display;

/// What the report prints where the paper has no entry.
pub const MISSING: &str = "—";

/// A test as its id (`rate-limit`).
pub fn test_id<S: Serializer>(test: &TestId, serializer: S) -> Result<S::Ok, S::Error> {
    serializer.serialize_str(test.as_str())
}

/// A value as its text, or [`MISSING`].
pub fn or_missing<T: Display, S: Serializer>(
    value: &Option<T>,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    match value {
        Some(v) => serializer.collect_str(v),
        None => serializer.serialize_str(MISSING),
    }
}

/// Each value as its text, or [`MISSING`].
pub fn each_or_missing<T: Display, S: Serializer, const N: usize>(
    values: &[Option<T>; N],
    serializer: S,
) -> Result<S::Ok, S::Error> {
    let mut seq = serializer.serialize_tuple(N)?;
    for v in values {
        seq.serialize_element(&Shown(v))?;
    }
    seq.end()
}

/// An optional value shown by [`or_missing`].
struct Shown<'a, T>(&'a Option<T>);

impl<T: Display> serde::Serialize for Shown<'_, T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        or_missing(self.0, serializer)
    }
}

/// A value as its text in Markdown, or [`MISSING`].
pub fn shown<T: Display>(value: Option<T>) -> String {
    value.map_or_else(|| MISSING.to_string(), |v| v.to_string())
}
