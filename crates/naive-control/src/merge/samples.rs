//! The parts of a sharded Monte Carlo: JSON lines, a header `{"montecarlo": …}`, the samples
//! of the shard in order, and a last line `{"part": …}` of where they belong; merged, the
//! lines of the unsharded run, its summary computed again from every sample.

use super::{lenient, refuse, shard_order, MergeError};
use crate::error::ConfigError;
use crate::input::InputFile;
use crate::robustness::montecarlo::{shard_range, RerunCommand, SummaryBuilder};
use crate::robustness::parts;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// The record of a Monte Carlo part's last line, `{"part": …}`: which shard of how many it
/// is, the samples of the whole run, and the digests of its header line and of its sample
/// lines, each in its canonical text ([`parts::canonical`]).
///
/// ```
/// use naive_control::merge::samples::PartRecord;
///
/// let part = PartRecord::from_line(&serde_json::json!({
///     "part": {"index": 0, "count": 2, "samples": 40, "header_sha256": "ab"}
/// }));
/// assert_eq!((part.index, part.count, part.samples), (Some(0), Some(2), Some(40)));
/// assert_eq!(part.lines_sha256, None);
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PartRecord {
    /// the shard it is, from 0
    #[serde(default, deserialize_with = "lenient")]
    pub index: Option<u64>,
    /// the number of shards the run was split into
    #[serde(default, deserialize_with = "lenient")]
    pub count: Option<u64>,
    /// the samples of the whole run
    #[serde(default, deserialize_with = "lenient")]
    pub samples: Option<u64>,
    /// the digest of the header line
    #[serde(default, deserialize_with = "lenient")]
    pub header_sha256: Option<String>,
    /// the digest of the sample lines
    #[serde(default, deserialize_with = "lenient")]
    pub lines_sha256: Option<String>,
}

impl PartRecord {
    /// The record of the last line `line` (a field absent, or not of its type, is `None`).
    pub fn from_line(line: &Value) -> Self {
        line.get("part")
            .and_then(|part| PartRecord::deserialize(part).ok())
            .unwrap_or_default()
    }
}

/// What the merge reads of a header line besides its rules: the command it was run by.
#[derive(Debug, Default, Deserialize)]
struct HeaderOutline {
    #[serde(default, deserialize_with = "lenient")]
    command: Option<String>,
}

/// Whether `line` is a Monte Carlo header, `{"montecarlo": …}`.
pub fn is_header(line: &str) -> bool {
    serde_json::from_str::<Value>(line).is_ok_and(|line| line.get("montecarlo").is_some())
}

/// One part of a sharded Monte Carlo: its header line, its shard and its samples.
struct Part {
    path: PathBuf,
    /// the part, opened once, read through again to write the merge
    file: InputFile,
    /// the header line, in its canonical text
    header: String,
    /// the command the header names
    command: String,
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
fn read_part(path: &Path, mut file: InputFile) -> Result<Part, ConfigError> {
    let bad = |reason: String| refuse(path, reason);
    let mut lines = std::io::BufReader::new(&mut file).lines();
    let header = match lines.next() {
        Some(Ok(line)) => line,
        _ => return Err(bad("it is empty, or not text".into())),
    };
    let parsed: Value = serde_json::from_str(&header).map_err(|e| bad(format!("line 1: {e}")))?;
    let Some(montecarlo) = parsed.get("montecarlo") else {
        return Err(bad(
            "line 1 is not a Monte Carlo header: not the output of montecarlo --shard".into(),
        ));
    };
    let command = HeaderOutline::deserialize(montecarlo)
        .unwrap_or_default()
        .command
        .unwrap_or_default();
    let rules = parts::SampleRules::from_header(&parsed).map_err(bad)?;
    let header = parts::canonical(&parsed);
    let mut digest = parts::LinesDigest::new();
    let mut trailer: Option<PartRecord> = None;
    let mut first = None;
    let mut count = 0u64;
    for (n, line) in lines.enumerate() {
        let line = line.map_err(|e| bad(e.to_string()))?;
        let value: Value =
            serde_json::from_str(&line).map_err(|e| bad(format!("line {}: {e}", n + 2)))?;
        if trailer.is_some() {
            return Err(bad(format!(
                "line {}: lines after the part's last line",
                n + 2
            )));
        }
        if value.get("part").is_some() {
            trailer = Some(PartRecord::from_line(&value));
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
    let number = |field: Option<u64>, key: &str| {
        field.ok_or_else(|| bad(format!("its last line has no '{key}'")))
    };
    let recorded = |field: &Option<String>, key: &str| {
        field.clone().ok_or_else(|| {
            bad(format!(
                "its last line has no digest '{key}': not the output of this version's \
                 montecarlo --shard"
            ))
        })
    };
    if parts::digest_of_line(&header) != recorded(&trailer.header_sha256, "header_sha256")? {
        return Err(bad(
            "altered: its header line does not match the digest its last line records \
             (header_sha256)"
                .into(),
        ));
    }
    let lines_digest = digest.hex();
    if lines_digest != recorded(&trailer.lines_sha256, "lines_sha256")? {
        return Err(bad(
            "altered: its sample lines do not match the digest its last line records \
             (lines_sha256): a line edited, added or removed"
                .into(),
        ));
    }
    let samples = number(trailer.samples, "samples")?;
    if samples != rules.samples {
        return Err(bad(format!(
            "its last line says the run has {samples} samples, its header {}",
            rules.samples
        )));
    }
    Ok(Part {
        path: path.to_path_buf(),
        file,
        header,
        command,
        rules,
        index: number(trailer.index, "index")?,
        count: number(trailer.count, "count")?,
        samples,
        first,
        lines: count,
        lines_digest,
    })
}

/// The parts of a sharded Monte Carlo into `out`: the unsharded output, once every part's
/// digests and lines and the coverage of the samples by the parts have been checked.
pub(super) fn merge_samples(
    out: &Path,
    paths: &[PathBuf],
    files: Vec<InputFile>,
    rerun: RerunCommand,
) -> Result<(), MergeError> {
    let mut read = paths
        .iter()
        .zip(files)
        .map(|(p, file)| read_part(p, file))
        .collect::<Result<Vec<_>, _>>()?;
    for part in &read {
        if part.header != read[0].header {
            return Err(refuse(
                &part.path,
                format!(
                    "it is a part of another run than {}",
                    read[0].path.display()
                ),
            )
            .into());
        }
    }
    let order = shard_order(
        read.iter().map(|p| (p.path.as_path(), p.index, p.count)),
        read[0].samples,
        "samples",
    )?;
    for &k in &order {
        let part = &read[k];
        let expected = shard_range(part.samples, part.index, part.count);
        let start = part.first.unwrap_or(expected.start);
        let got = start..start + part.lines;
        if got != expected {
            return Err(refuse(
                &part.path,
                format!(
                    "it holds samples {got:?}, not shard {}'s {expected:?}",
                    part.index
                ),
            )
            .into());
        }
    }
    let first = &read[order[0]];
    let (header, command) = (first.header.clone(), first.command.clone());
    let mut summary = SummaryBuilder::new(first.rules.ids.clone());
    crate::report::output::write_atomic_with(out, &mut |w| {
        writeln!(w, "{header}")?;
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
                let value: Value = serde_json::from_str(&line).map_err(std::io::Error::other)?;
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
        let last =
            serde_json::json!({ "summary": std::mem::take(&mut summary).finish(&command, rerun) });
        writeln!(w, "{last}")
    })?;
    Ok(())
}
