//! The parts of a sharded sweep or study file: each a study's JSON document holding the points
//! of its shard and a `"shard"` record of where they belong; merged, the document of the
//! unsharded run, each controller's points put back in order.

use super::{lenient, refuse, shard_order, MergeError, MAX_PART_BYTES};
use crate::error::{ConfigError, Role};
use crate::input::InputFile;
use crate::robustness::montecarlo::shard_range;
use crate::robustness::parts;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The record a study part carries under `"shard"`: which shard of how many it is, the points
/// of the whole run, and the digests of the part (see [`study_part_digests`]).
///
/// ```
/// use naive_control::merge::StudyShard;
///
/// let shard: StudyShard = serde_json::from_str(
///     r#"{"index": 1, "count": 2, "points": 8, "header_sha256": "ab", "points_sha256": 3}"#,
/// )
/// .unwrap();
/// assert_eq!((shard.index, shard.count, shard.points), (Some(1), Some(2), Some(8)));
/// // a field of the wrong type reads as missing, and is refused as such
/// assert_eq!(shard.points_sha256, None);
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StudyShard {
    /// the shard it is, from 0
    #[serde(default, deserialize_with = "lenient")]
    pub index: Option<u64>,
    /// the number of shards the run was split into
    #[serde(default, deserialize_with = "lenient")]
    pub count: Option<u64>,
    /// the points of the whole run (every controller's grid values)
    #[serde(default, deserialize_with = "lenient")]
    pub points: Option<u64>,
    /// the digest of the document without the points and without this record
    #[serde(default, deserialize_with = "lenient")]
    pub header_sha256: Option<String>,
    /// the digest of each controller's points, a canonical line per controller
    #[serde(default, deserialize_with = "lenient")]
    pub points_sha256: Option<String>,
}

/// The digests a study part carries in its `"shard"`: of its document without the points
/// (`header`: the document with each controller's `points` taken out and `"shard"` removed)
/// and of each controller's points, one canonical line per controller, in order.
pub fn study_part_digests(header: &Value, points: &[Value]) -> (String, String) {
    let mut lines = parts::LinesDigest::new();
    for list in points {
        lines.line(&parts::canonical(list));
    }
    (
        parts::digest_of_line(&parts::canonical(header)),
        lines.hex(),
    )
}

/// Each controller's points taken out of a study's document, in order (`null` left in their
/// place, or put last where a controller has none). A controller that is not a JSON object
/// has no points, and is no controller of [`controllers`].
pub fn take_points(doc: &mut Value) -> Vec<Value> {
    controllers(doc)
        .map(|controller| std::mem::take(controller.entry("points").or_insert(Value::Null)))
        .collect()
}

/// The controllers of a study's document, those that are JSON objects, in order.
fn controllers(doc: &mut Value) -> impl Iterator<Item = &mut serde_json::Map<String, Value>> {
    doc.get_mut("controllers")
        .and_then(Value::as_array_mut)
        .into_iter()
        .flatten()
        .filter_map(Value::as_object_mut)
}

/// What a part's document says of its controllers and grid, read into types.
#[derive(Debug, Deserialize)]
struct StudyOutline {
    #[serde(default, deserialize_with = "lenient")]
    values: Option<Vec<Value>>,
    #[serde(default, deserialize_with = "lenient")]
    chattering_threshold: Option<f64>,
}

/// A controller of a part's document: its name (a built-in id or a law's own name).
#[derive(Debug, Deserialize)]
struct ControllerOutline {
    #[serde(default, deserialize_with = "lenient")]
    id: Option<String>,
}

/// One part of a sharded study: its path, its shard, its document without the points and
/// each controller's points.
struct StudyPart<'a> {
    path: &'a Path,
    index: u64,
    count: u64,
    total: u64,
    doc: Value,
    points: Vec<Value>,
}

/// Read the part at `path` whole, take out its shard record and its points, and check its
/// digests.
fn read_study_part(path: &Path, file: InputFile) -> Result<StudyPart<'_>, ConfigError> {
    let unreadable = |reason: String| ConfigError::Unreadable {
        what: Role::MergePart.into(),
        path: path.display().to_string(),
        reason,
    };
    let size = file.reported_len();
    if size > MAX_PART_BYTES {
        return Err(unreadable(format!(
            "{size} bytes is more than the limit of {MAX_PART_BYTES}"
        )));
    }
    let mut text = String::new();
    file.take(MAX_PART_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| unreadable(e.to_string()))?;
    if text.len() as u64 > MAX_PART_BYTES {
        return Err(unreadable(format!(
            "it holds more than the limit of {MAX_PART_BYTES} bytes of a study's part"
        )));
    }
    let mut doc: Value = serde_json::from_str(&text).map_err(|e| refuse(path, e.to_string()))?;
    let shard = doc
        .as_object_mut()
        .and_then(|o| o.remove("shard"))
        .ok_or_else(|| {
            refuse(
                path,
                "it has no \"shard\": not the output of --shard".into(),
            )
        })?;
    let shard = StudyShard::deserialize(shard).unwrap_or_default();
    let number = |field: Option<u64>, key: &str| {
        field.ok_or_else(|| refuse(path, format!("its shard has no '{key}'")))
    };
    let recorded = |field: Option<String>, key: &str| {
        field.ok_or_else(|| {
            refuse(
                path,
                format!(
                    "its shard has no digest '{key}': not the output of this version's --shard"
                ),
            )
        })
    };
    let index = number(shard.index, "index")?;
    let count = number(shard.count, "count")?;
    let total = number(shard.points, "points")?;
    let points = take_points(&mut doc);
    let (header_digest, points_digest) = study_part_digests(&doc, &points);
    if header_digest != recorded(shard.header_sha256, "header_sha256")? {
        return Err(refuse(
            path,
            "altered: its document (all but the points) does not match the digest its \
             shard records (header_sha256)"
                .into(),
        ));
    }
    if points_digest != recorded(shard.points_sha256, "points_sha256")? {
        return Err(refuse(
            path,
            "altered: its points do not match the digest its shard records \
             (points_sha256): a point edited, added or removed"
                .into(),
        ));
    }
    Ok(StudyPart {
        path,
        index,
        count,
        total,
        doc,
        points,
    })
}

/// The parts of a sharded sweep or study file into `out`: the JSON of the unsharded run,
/// each controller's points put back in order, once every part's digests, its points and the
/// coverage of the points by the parts have been checked.
pub(super) fn merge_studies(
    out: &Path,
    paths: &[PathBuf],
    files: Vec<InputFile>,
) -> Result<(), MergeError> {
    let read = paths
        .iter()
        .zip(files)
        .map(|(path, file)| read_study_part(path, file))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &read[0];
    for part in &read {
        if part.total != first.total || part.doc != first.doc {
            return Err(refuse(
                part.path,
                format!("it is a part of another run than {}", first.path.display()),
            )
            .into());
        }
    }
    let order = shard_order(
        read.iter().map(|p| (p.path, p.index, p.count)),
        first.total,
        "points",
    )?;
    let outline =
        StudyOutline::deserialize(&first.doc).map_err(|e| refuse(first.path, e.to_string()))?;
    let rules = parts::PointRules::new(
        outline
            .values
            .ok_or_else(|| refuse(first.path, "it has no 'values' list".into()))?,
        outline
            .chattering_threshold
            .ok_or_else(|| refuse(first.path, "it has no 'chattering_threshold'".into()))?,
    );
    let ids: Vec<String> = controllers(&mut first.doc.clone())
        .map(|c| {
            ControllerOutline::deserialize(Value::Object(c.clone()))
                .ok()
                .and_then(|c| c.id)
                .unwrap_or_default()
        })
        .collect();
    let per_controller = rules.points_per_controller() as u64;
    if per_controller * first.points.len() as u64 != first.total {
        return Err(refuse(
            first.path,
            format!(
                "its shard counts {} points, and its {} controllers × {per_controller} values \
                 make {}",
                first.total,
                first.points.len(),
                per_controller * first.points.len() as u64
            ),
        )
        .into());
    }
    for &k in &order {
        let part = &read[k];
        let range = shard_range(part.total, part.index, part.count);
        for (c, points) in part.points.iter().enumerate() {
            let id = ids.get(c).map_or("", String::as_str);
            let own = c as u64 * per_controller..(c as u64 + 1) * per_controller;
            let (start, end) = (range.start.max(own.start), range.end.min(own.end));
            let expected = end.saturating_sub(start);
            let list = points.as_array().map_or(&[][..], Vec::as_slice);
            if list.len() as u64 != expected {
                return Err(refuse(
                    part.path,
                    format!(
                        "it holds {} points of controller {id}, not shard {}'s {expected}",
                        list.len(),
                        part.index
                    ),
                )
                .into());
            }
            for (j, point) in list.iter().enumerate() {
                rules
                    .check(id, (start - own.start) as usize + j, point)
                    .map_err(|reason| refuse(part.path, reason))?;
            }
        }
    }
    let mut merged = first.doc.clone();
    for (c, controller) in controllers(&mut merged).enumerate() {
        let all: Vec<Value> = order
            .iter()
            .flat_map(|&k| read[k].points[c].as_array().cloned().unwrap_or_default())
            .collect();
        controller.insert("points".to_string(), Value::Array(all));
    }
    // A `Value`'s keys are strings, so writing it cannot fail.
    let text = serde_json::to_string_pretty(&merged).unwrap_or_default() + "\n";
    crate::report::output::write_atomic(out, text.as_bytes())?;
    Ok(())
}
