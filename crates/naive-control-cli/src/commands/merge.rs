//! `merge OUT PARTS…`: the parts of a sharded sweep, study file or Monte Carlo put back
//! together, every part checked first.

use anyhow::Result;
use naive_control::error::ConfigError;
use naive_control::input::InputFile;
use naive_control::robustness::montecarlo::{shard_range, SummaryBuilder};
use naive_control::robustness::parts;

/// One part of a sharded Monte Carlo: its header line, its shard and its samples.
struct Part {
    path: std::path::PathBuf,
    /// the part, opened once, read through again to write the merge
    file: InputFile,
    /// the header line, in its canonical text
    header: String,
    /// what the header says each sample line must be
    rules: parts::SampleRules,
    index: u64,
    count: u64,
    samples: u64,
    first: Option<u64>,
    lines: u64,
    /// the digest of its sample lines as read, in their canonical text
    lines_digest: String,
}

/// Read a part through once, checking its shape (a header, consecutive samples, a trailer),
/// each sample line against the header, and the digests its trailer carries.
fn read_part(path: &std::path::Path, mut file: InputFile) -> Result<Part> {
    use std::io::BufRead;
    let bad = |reason: String| ConfigError::Malformed {
        what: "merge part",
        text: path.display().to_string(),
        reason,
    };
    let mut lines = std::io::BufReader::new(&mut file).lines();
    let header = match lines.next() {
        Some(Ok(line)) => line,
        _ => return Err(bad("it is empty, or not text".into()).into()),
    };
    let parsed: serde_json::Value =
        serde_json::from_str(&header).map_err(|e| bad(format!("line 1: {e}")))?;
    if parsed.get("montecarlo").is_none() {
        return Err(bad(
            "line 1 is not a Monte Carlo header: not the output of montecarlo --shard".into(),
        )
        .into());
    }
    let rules = parts::SampleRules::from_header(&parsed).map_err(bad)?;
    let header = parts::canonical(&parsed);
    let mut digest = parts::LinesDigest::new();
    let mut trailer: Option<serde_json::Value> = None;
    let mut first = None;
    let mut count = 0u64;
    for (n, line) in lines.enumerate() {
        let line = line.map_err(|e| bad(e.to_string()))?;
        let value: serde_json::Value =
            serde_json::from_str(&line).map_err(|e| bad(format!("line {}: {e}", n + 2)))?;
        if trailer.is_some() {
            return Err(bad(format!("line {}: lines after the part's last line", n + 2)).into());
        }
        if value.get("part").is_some() {
            trailer = Some(value);
            continue;
        }
        let expected = *first.get_or_insert(value["sample"].as_u64().unwrap_or_default()) + count;
        rules
            .check(expected, &value)
            .map_err(|reason| bad(format!("line {}: {reason}", n + 2)))?;
        digest.line(&parts::canonical(&value));
        count += 1;
    }
    let trailer = trailer.ok_or_else(|| {
        bad("it has no last line {\"part\": …}: a shard cut short, or an unsharded run".into())
    })?;
    let number = |key: &str| {
        trailer["part"][key]
            .as_u64()
            .ok_or_else(|| bad(format!("its last line has no '{key}'")))
    };
    let recorded = |key: &str| {
        trailer["part"][key].as_str().ok_or_else(|| {
            bad(format!(
                "its last line has no digest '{key}': not the output of this version's \
                 montecarlo --shard"
            ))
        })
    };
    if parts::digest_of_line(&header) != recorded("header_sha256")? {
        return Err(bad(
            "altered: its header line does not match the digest its last line records \
             (header_sha256)"
                .into(),
        )
        .into());
    }
    let lines_digest = digest.hex();
    if lines_digest != recorded("lines_sha256")? {
        return Err(bad(
            "altered: its sample lines do not match the digest its last line records \
             (lines_sha256): a line edited, added or removed"
                .into(),
        )
        .into());
    }
    let samples = number("samples")?;
    if samples != rules.samples {
        return Err(bad(format!(
            "its last line says the run has {samples} samples, its header {}",
            rules.samples
        ))
        .into());
    }
    Ok(Part {
        path: path.to_path_buf(),
        file,
        header,
        rules,
        index: number("index")?,
        count: number("count")?,
        samples,
        first,
        lines: count,
        lines_digest,
    })
}

/// The digests a study part carries in its `"shard"`: of its document without the points
/// (`header`: the document with each controller's `points` taken out and `"shard"` removed)
/// and of each controller's points, one canonical line per controller, in order.
pub(super) fn study_part_digests(
    header: &serde_json::Value,
    points: &[serde_json::Value],
) -> (String, String) {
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
/// place).
pub(super) fn take_points(doc: &mut serde_json::Value) -> Vec<serde_json::Value> {
    doc["controllers"]
        .as_array_mut()
        .into_iter()
        .flatten()
        .map(|controller| std::mem::take(&mut controller["points"]))
        .collect()
}

/// One part of a sharded study: its path, its shard, its document without the points and
/// each controller's points.
struct StudyPart<'a> {
    path: &'a std::path::Path,
    index: u64,
    count: u64,
    total: u64,
    doc: serde_json::Value,
    points: Vec<serde_json::Value>,
}

/// The order in which the parts (path, shard index, shard count) cover `total` items named
/// `what`, once [`parts::check_coverage`] has found each shard given exactly once.
fn shard_order<'a>(
    parts: impl Iterator<Item = (&'a std::path::Path, u64, u64)>,
    total: u64,
    what: &str,
) -> Result<Vec<usize>> {
    let claims: Vec<parts::ShardClaim> = parts
        .map(|(path, index, count)| parts::ShardClaim {
            name: path.display().to_string(),
            index,
            count,
        })
        .collect();
    Ok(parts::check_coverage(&claims, total, what)
        .map_err(|reason| ConfigError::Unmergeable { reason })?)
}

/// The most bytes of one study part `merge` reads (a study's JSON is held whole).
const MAX_PART_BYTES: u64 = 1 << 30;

/// The most bytes of one Monte Carlo part `merge` reads (read a line at a time).
const MAX_SAMPLE_PART_BYTES: u64 = 1 << 36;

/// `merge OUT PARTS…` for the parts of a sharded sweep or study file: the JSON of the
/// unsharded run, each controller's points put back in order, once every part's digests, its
/// points and the coverage of the points by the parts have been checked.
fn merge_studies(
    out: &std::path::Path,
    paths: &[std::path::PathBuf],
    files: Vec<InputFile>,
) -> Result<()> {
    use std::io::Read;
    let refuse = |path: &std::path::Path, reason: String| -> anyhow::Error {
        ConfigError::Malformed {
            what: "merge part",
            text: path.display().to_string(),
            reason,
        }
        .into()
    };
    let mut read = Vec::new();
    for (path, file) in paths.iter().zip(files) {
        let unreadable = |reason: String| ConfigError::Unreadable {
            what: "merge part",
            path: path.display().to_string(),
            reason,
        };
        let size = file.reported_len();
        if size > MAX_PART_BYTES {
            return Err(unreadable(format!(
                "{size} bytes is more than the limit of {MAX_PART_BYTES}"
            ))
            .into());
        }
        let mut text = String::new();
        file.take(MAX_PART_BYTES + 1)
            .read_to_string(&mut text)
            .map_err(|e| unreadable(e.to_string()))?;
        if text.len() as u64 > MAX_PART_BYTES {
            return Err(unreadable(format!(
                "it holds more than the limit of {MAX_PART_BYTES} bytes of a study's part"
            ))
            .into());
        }
        let mut doc: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| refuse(path, e.to_string()))?;
        let shard = doc
            .as_object_mut()
            .and_then(|o| o.remove("shard"))
            .ok_or_else(|| {
                refuse(
                    path,
                    "it has no \"shard\": not the output of --shard".into(),
                )
            })?;
        let number = |key: &str| {
            shard[key]
                .as_u64()
                .ok_or_else(|| refuse(path, format!("its shard has no '{key}'")))
        };
        let recorded = |key: &str| {
            shard[key].as_str().ok_or_else(|| {
                refuse(
                    path,
                    format!(
                        "its shard has no digest '{key}': not the output of this version's \
                         --shard"
                    ),
                )
            })
        };
        let (index, count, total) = (number("index")?, number("count")?, number("points")?);
        let points = take_points(&mut doc);
        let (header_digest, points_digest) = study_part_digests(&doc, &points);
        if header_digest != recorded("header_sha256")? {
            return Err(refuse(
                path,
                "altered: its document (all but the points) does not match the digest its \
                 shard records (header_sha256)"
                    .into(),
            ));
        }
        if points_digest != recorded("points_sha256")? {
            return Err(refuse(
                path,
                "altered: its points do not match the digest its shard records \
                 (points_sha256): a point edited, added or removed"
                    .into(),
            ));
        }
        read.push(StudyPart {
            path,
            index,
            count,
            total,
            doc,
            points,
        });
    }
    for part in &read {
        if part.total != read[0].total || part.doc != read[0].doc {
            return Err(refuse(
                part.path,
                format!(
                    "it is a part of another run than {}",
                    read[0].path.display()
                ),
            ));
        }
    }
    let order = shard_order(
        read.iter().map(|p| (p.path, p.index, p.count)),
        read[0].total,
        "points",
    )?;
    let rules =
        parts::PointRules::from_document(&read[0].doc).map_err(|r| refuse(read[0].path, r))?;
    let per_controller = rules.points_per_controller() as u64;
    if per_controller * read[0].points.len() as u64 != read[0].total {
        return Err(refuse(
            read[0].path,
            format!(
                "its shard counts {} points, and its {} controllers × {per_controller} values \
                 make {}",
                read[0].total,
                read[0].points.len(),
                per_controller * read[0].points.len() as u64
            ),
        ));
    }
    for &k in &order {
        let part = &read[k];
        let range = shard_range(part.total, part.index, part.count);
        for (c, points) in part.points.iter().enumerate() {
            let id = part.doc["controllers"][c]["id"]
                .as_str()
                .unwrap_or_default();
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
                ));
            }
            for (j, point) in list.iter().enumerate() {
                rules
                    .check(id, (start - own.start) as usize + j, point)
                    .map_err(|reason| refuse(part.path, reason))?;
            }
        }
    }
    let mut merged = read[0].doc.clone();
    if let Some(controllers) = merged["controllers"].as_array_mut() {
        for (c, controller) in controllers.iter_mut().enumerate() {
            let all: Vec<serde_json::Value> = order
                .iter()
                .flat_map(|&k| read[k].points[c].as_array().cloned().unwrap_or_default())
                .collect();
            controller["points"] = serde_json::Value::Array(all);
        }
    }
    let text = serde_json::to_string_pretty(&merged)? + "\n";
    naive_control::report::output::write_atomic(out, text.as_bytes())?;
    Ok(())
}

/// `merge OUT PARTS…`: the parts of a sharded Monte Carlo back into the unsharded output, once
/// every part's digests and lines and the coverage of the samples by the parts have been
/// checked.
pub(super) fn merge(out: &std::path::Path, paths: &[std::path::PathBuf]) -> Result<()> {
    use std::io::BufRead;
    use std::io::Read;
    naive_control::report::output::check_output_file("OUT", out)?;
    naive_control::report::output::check_output_is_no_input("OUT", out, paths)?;
    let mut files = paths
        .iter()
        .map(|p| InputFile::open("merge part", p, MAX_SAMPLE_PART_BYTES))
        .collect::<Result<Vec<_>, _>>()?;
    // Held from here to the end: any temporary of OUT found now is a killed run's, and removed.
    let _lock = naive_control::report::staged::lock_folder(out)?;
    let mut first_line = String::new();
    let _ = std::io::BufReader::new((&mut files[0]).take(1 << 16)).read_line(&mut first_line);
    files[0].rewind()?;
    // A Monte Carlo part is JSON lines, its first line the header; anything else is taken
    // for a study's JSON document (pretty or not) and checked as one.
    let monte_carlo = serde_json::from_str::<serde_json::Value>(&first_line)
        .is_ok_and(|line| line.get("montecarlo").is_some());
    if !monte_carlo {
        return merge_studies(out, paths, files);
    }
    let mut read = paths
        .iter()
        .zip(files)
        .map(|(p, file)| read_part(p, file))
        .collect::<Result<Vec<_>>>()?;
    let refuse = |part: &Part, reason: String| -> anyhow::Error {
        ConfigError::Malformed {
            what: "merge part",
            text: part.path.display().to_string(),
            reason,
        }
        .into()
    };
    for part in &read {
        if part.header != read[0].header {
            return Err(refuse(
                part,
                format!(
                    "it is a part of another run than {}",
                    read[0].path.display()
                ),
            ));
        }
    }
    let order = shard_order(
        read.iter().map(|p| (p.path.as_path(), p.index, p.count)),
        read[0].samples,
        "samples",
    )?;
    let ordered: Vec<&Part> = order.iter().map(|&k| &read[k]).collect();
    for part in &ordered {
        let expected = shard_range(part.samples, part.index, part.count);
        let got =
            part.first.unwrap_or(expected.start)..part.first.unwrap_or(expected.start) + part.lines;
        if got != expected {
            return Err(refuse(
                part,
                format!(
                    "it holds samples {got:?}, not shard {}'s {expected:?}",
                    part.index
                ),
            ));
        }
    }
    let header: serde_json::Value = serde_json::from_str(&ordered[0].header)?;
    let command = header["montecarlo"]["command"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    let mut summary = SummaryBuilder::new(ordered[0].rules.ids.clone());
    naive_control::report::output::write_atomic_with(out, &mut |w| {
        writeln!(w, "{}", read[order[0]].header)?;
        for &k in &order {
            let part = &mut read[k];
            part.file.rewind()?;
            let mut digest = parts::LinesDigest::new();
            let start = part.first.unwrap_or_default();
            for (k, line) in std::io::BufReader::new(&mut part.file)
                .lines()
                .skip(1)
                .take(part.lines as usize)
                .enumerate()
            {
                let line = line?;
                let value: serde_json::Value =
                    serde_json::from_str(&line).map_err(std::io::Error::other)?;
                let sample = start + k as u64;
                let nasts = part
                    .rules
                    .check(sample, &value)
                    .map_err(std::io::Error::other)?;
                for (c, nast) in nasts.into_iter().enumerate() {
                    summary.add(sample, c, nast);
                }
                let text = parts::canonical(&value);
                digest.line(&text);
                writeln!(w, "{text}")?;
            }
            // The part was checked whole before this pass; one that changed since is not
            // merged.
            if digest.hex() != part.lines_digest {
                return Err(std::io::Error::other(format!(
                    "{} changed while it was merged",
                    part.path.display()
                )));
            }
        }
        let last = serde_json::json!({ "summary": std::mem::take(&mut summary).finish(&command) });
        writeln!(w, "{last}")
    })?;
    Ok(())
}
