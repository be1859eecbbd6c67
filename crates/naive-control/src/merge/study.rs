//! The parts of a sharded sweep or study file: each a study's JSON document holding the points
//! of its shard and a `"shard"` record of where they belong; merged, the document of the
//! unsharded run, each controller's points put back in order.

use super::{lenient, refuse, shard_order, MergeError, MAX_PART_BYTES};
use crate::error::{ConfigError, Role};
use crate::experiment::StudyResult;
use crate::input::InputFile;
use crate::robustness::montecarlo::shard_range;
use crate::robustness::parts;
use crate::study_file::StudyFileResult;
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

/// The digests a study part carries in its `"shard"`, of `doc`, the part's typed document (a
/// [`StudyResult`] or a [`StudyFileResult`]) as it is written: of the document without the
/// points (each controller's `points` taken out, no `"shard"`), and of each controller's
/// points, one canonical line per controller, in order. The writer of a part and the merge
/// both digest through here, so the two cannot disagree on what a digest covers.
pub fn study_part_digests<T: Serialize + ?Sized>(
    doc: &T,
) -> Result<(String, String), serde_json::Error> {
    let mut header = serde_json::to_value(doc)?;
    let mut lines = parts::LinesDigest::new();
    for list in take_points(&mut header) {
        lines.line(&parts::canonical(&list));
    }
    Ok((
        parts::digest_of_line(&parts::canonical(&header)),
        lines.hex(),
    ))
}

/// The text of a study part as `--shard` writes it: `doc`, the shard's typed document (a
/// [`StudyResult`] or a [`StudyFileResult`] holding the shard's points), with its `"shard"`
/// record last: shard `index` of `count`, `points` the points of the whole run.
pub fn study_part_text<T: Serialize + ?Sized>(
    doc: &T,
    index: u64,
    count: u64,
    points: u64,
) -> Result<String, serde_json::Error> {
    let (header_sha256, points_sha256) = study_part_digests(doc)?;
    let mut part = serde_json::to_value(doc)?;
    if let Some(object) = part.as_object_mut() {
        object.insert(
            "shard".into(),
            serde_json::to_value(StudyShard {
                index: Some(index),
                count: Some(count),
                points: Some(points),
                header_sha256: Some(header_sha256),
                points_sha256: Some(points_sha256),
            })?,
        );
    }
    Ok(serde_json::to_string_pretty(&part)? + "\n")
}

/// Each controller's points taken out of a study's document, in order (`null` left in their
/// place, or put last where a controller has none). A controller that is not a JSON object
/// has no points, and is no controller of [`controllers`].
fn take_points(doc: &mut Value) -> Vec<Value> {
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

/// The document of a study part, read into its type: a sweep's result, or a study file's
/// (the study's result with the sweep's points and the file). It is written as the one it
/// holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
enum StudyDocument {
    /// `sweep --shard`'s part
    Sweep(StudyResult),
    /// `run FILE --shard`'s part
    File(StudyFileResult<'static>),
}

impl StudyDocument {
    /// The document `doc` read into its type: a study file's when it holds the file.
    fn read(doc: &Value) -> Result<Self, serde_json::Error> {
        if doc.get("study_file").is_some() {
            StudyFileResult::deserialize(doc).map(StudyDocument::File)
        } else {
            StudyResult::deserialize(doc).map(StudyDocument::Sweep)
        }
    }

    fn result(&self) -> &StudyResult {
        match self {
            StudyDocument::Sweep(result) => result,
            StudyDocument::File(file) => &file.result,
        }
    }

    fn result_mut(&mut self) -> &mut StudyResult {
        match self {
            StudyDocument::Sweep(result) => result,
            StudyDocument::File(file) => file.result.to_mut(),
        }
    }

    /// The document as JSON: the unsharded run's serializer, so its canonical text is what
    /// that run writes.
    fn to_value(&self) -> Result<Value, serde_json::Error> {
        match self {
            StudyDocument::Sweep(result) => serde_json::to_value(result),
            StudyDocument::File(file) => serde_json::to_value(file),
        }
    }

    /// The document as the unsharded run prints it.
    fn to_text(&self) -> Result<String, serde_json::Error> {
        Ok(match self {
            StudyDocument::Sweep(result) => serde_json::to_string_pretty(result)?,
            StudyDocument::File(file) => serde_json::to_string_pretty(file)?,
        } + "\n")
    }
}

/// The first key of `read` (a path such as `controllers[0].points[1].colour`) that `typed`,
/// the same document read into its type and written again, does not hold: a key that no
/// study's result has.
fn unknown_key(read: &Value, typed: &Value, at: &str) -> Option<String> {
    match (read, typed) {
        (Value::Object(read), Value::Object(typed)) => read.iter().find_map(|(key, value)| {
            let path = if at.is_empty() {
                key.clone()
            } else {
                format!("{at}.{key}")
            };
            match typed.get(key) {
                None => Some(path),
                Some(known) => unknown_key(value, known, &path),
            }
        }),
        (Value::Array(read), Value::Array(typed)) => read
            .iter()
            .zip(typed)
            .enumerate()
            .find_map(|(k, (value, known))| unknown_key(value, known, &format!("{at}[{k}]"))),
        _ => None,
    }
}

/// One part of a sharded study: its path, its shard, its document read into its type (each
/// controller holding the shard's points) and the digest of its document without the points.
struct StudyPart<'a> {
    path: &'a Path,
    index: u64,
    count: u64,
    total: u64,
    doc: StudyDocument,
    header_digest: String,
}

/// Read the part at `path` whole, take out its shard record, read the rest into its type and
/// check its digests, which are of the typed document's canonical text.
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
    let mut read: Value = serde_json::from_str(&text).map_err(|e| refuse(path, e.to_string()))?;
    let shard = read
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
    let not_a_study = |e: serde_json::Error| refuse(path, format!("not a study's result: {e}"));
    let doc = StudyDocument::read(&read).map_err(not_a_study)?;
    let typed = doc.to_value().map_err(not_a_study)?;
    if let Some(key) = unknown_key(&read, &typed, "") {
        return Err(refuse(
            path,
            format!("altered: it holds '{key}', which no study's result has"),
        ));
    }
    let (header_digest, points_digest) = study_part_digests(&doc).map_err(not_a_study)?;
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
        header_digest,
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
    // Equal digests of the documents without their points: the same run (as text, so that a
    // NaN read back from `null` agrees with itself).
    for part in &read {
        if part.total != first.total || part.header_digest != first.header_digest {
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
    let head = first.doc.result();
    let rules = parts::PointRules::new(head.values.clone(), head.chattering_threshold);
    let per_controller = rules.points_per_controller() as u64;
    let controllers = head.controllers.len() as u64;
    if per_controller * controllers != first.total {
        return Err(refuse(
            first.path,
            format!(
                "its shard counts {} points, and its {controllers} controllers × \
                 {per_controller} values make {}",
                first.total,
                per_controller * controllers
            ),
        )
        .into());
    }
    for &k in &order {
        let part = &read[k];
        let range = shard_range(part.total, part.index, part.count);
        for (c, controller) in part.doc.result().controllers.iter().enumerate() {
            let id = &controller.id;
            let own = c as u64 * per_controller..(c as u64 + 1) * per_controller;
            let (start, end) = (range.start.max(own.start), range.end.min(own.end));
            let expected = end.saturating_sub(start);
            if controller.points.len() as u64 != expected {
                return Err(refuse(
                    part.path,
                    format!(
                        "it holds {} points of controller {id}, not shard {}'s {expected}",
                        controller.points.len(),
                        part.index
                    ),
                )
                .into());
            }
            for (j, point) in controller.points.iter().enumerate() {
                rules
                    .check(id, (start - own.start) as usize + j, point)
                    .map_err(|reason| refuse(part.path, reason))?;
            }
        }
    }
    let mut merged = first.doc.clone();
    for (c, controller) in merged.result_mut().controllers.iter_mut().enumerate() {
        controller.points = order
            .iter()
            .flat_map(|&k| read[k].doc.result().controllers[c].points.iter().cloned())
            .collect();
    }
    let text = merged
        .to_text()
        .map_err(|e| refuse(first.path, e.to_string()))?;
    crate::report::output::write_atomic(out, text.as_bytes())?;
    Ok(())
}
