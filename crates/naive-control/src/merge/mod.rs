//! `merge OUT PARTS…`: the parts of a sharded run back into the output of the unsharded run,
//! byte for byte, once every part's digests, its contents and the coverage of the run by the
//! parts have been checked (conventions §8.3). A Monte Carlo's parts are JSON lines
//! ([`samples`]); anything else is taken for a study's JSON document, a sweep's or a study
//! file's ([`study`]).
//!
//! The records the shards add (a study part's `"shard"`, a Monte Carlo part's last line
//! `{"part": …}`, its header's `"montecarlo"`) are read into types. A study part is read into
//! the result it is ([`crate::experiment::StudyResult`] or
//! [`crate::study_file::StudyFileResult`]); its digests are of that typed result's canonical
//! text ([`crate::robustness::parts::canonical`] of what the result's serializer writes), its
//! points are checked as typed values, and the merge is written by the serializer of the
//! unsharded run. So what a digest protects is the result, not its spelling: a number written
//! otherwise that reads back to the same `f64` (`5` for `5.0`), or keys in another order, is
//! the same result and merges byte for byte as the part that was written, while a value that
//! changed, a key no study's result has, or a field of another type is refused. A Monte Carlo
//! part's sample lines are checked and digested as the JSON they were written in
//! ([`samples`]): a line's own text is what its digest covers, so a number written otherwise
//! there is an alteration.
//!
//! Every refusal is a [`ConfigError`] naming the part and the reason, found before `OUT` is
//! written; `OUT` is replaced only once the whole merge is written.

pub mod samples;
pub mod study;

pub use study::{study_part_digests, study_part_text, StudyShard};

use crate::error::{ConfigError, Field, OutputError, Role, Setting};
use crate::input::InputFile;
use crate::robustness::montecarlo::RerunCommand;
use crate::robustness::parts;
use serde::{Deserialize, Deserializer};
use std::io::{BufRead, Read};
use std::path::{Path, PathBuf};

/// Why a merge did not write its output.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A part refused, or parts that do not make one run (nothing was written).
    #[error(transparent)]
    Refused(#[from] ConfigError),
    /// The output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A part could not be read again.
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// The most bytes of one study part `merge` reads (a study's JSON is held whole).
pub const MAX_PART_BYTES: u64 = 1 << 30;

/// The most bytes of one Monte Carlo part `merge` reads (read a line at a time).
pub const MAX_SAMPLE_PART_BYTES: u64 = 1 << 36;

/// Merge the parts at `paths` into `out`: the parts of a sharded Monte Carlo into its JSON
/// lines, or those of a sharded sweep or study file into its JSON document, each as the
/// unsharded run writes it. `out` is checked first (a file that is none of the parts), and
/// held locked against another merge into it until it is written. A Monte Carlo's summary
/// words the command that re-runs each controller's worst sample by `rerun`, from the command
/// the parts' header names.
pub fn merge(out: &Path, paths: &[PathBuf], rerun: RerunCommand) -> Result<(), MergeError> {
    if paths.is_empty() {
        return Err(ConfigError::Unmergeable {
            reason: "no part given".into(),
        }
        .into());
    }
    let merged = Field::from(Setting::Merged);
    crate::report::output::check_output_file(&merged, out)?;
    crate::report::output::check_output_is_no_input(&merged, out, paths)?;
    let mut files = paths
        .iter()
        .map(|p| InputFile::open(&Role::MergePart.into(), p, MAX_SAMPLE_PART_BYTES))
        .collect::<Result<Vec<_>, _>>()?;
    // Held from here to the end: any temporary of OUT found now is a killed run's, and removed.
    let _lock = crate::report::staged::lock_folder(out)?;
    let mut first_line = String::new();
    let _ = std::io::BufReader::new((&mut files[0]).take(1 << 16)).read_line(&mut first_line);
    files[0].rewind()?;
    // A Monte Carlo part is JSON lines, its first line the header; anything else is taken
    // for a study's JSON document (pretty or not) and checked as one.
    if samples::is_header(&first_line) {
        samples::merge_samples(out, paths, files, rerun)
    } else {
        study::merge_studies(out, paths, files)
    }
}

/// A refusal of the part at `path`.
fn refuse(path: &Path, reason: String) -> ConfigError {
    ConfigError::Malformed {
        what: Role::MergePart.into(),
        text: path.display().to_string(),
        reason,
    }
}

/// The order in which the parts (path, shard index, shard count) cover `total` items named
/// `what`, once [`parts::check_coverage`] has found each shard given exactly once.
fn shard_order<'a>(
    parts: impl Iterator<Item = (&'a Path, u64, u64)>,
    total: u64,
    what: &str,
) -> Result<Vec<usize>, ConfigError> {
    let claims: Vec<parts::ShardClaim> = parts
        .map(|(path, index, count)| parts::ShardClaim {
            name: path.display().to_string(),
            index,
            count,
        })
        .collect();
    parts::check_coverage(&claims, total, what)
        .map_err(|reason| ConfigError::Unmergeable { reason })
}

/// A field of a shard's record that is absent, or not of its type, read as missing: the
/// refusal then names the field the part lacks, whichever way it was spoiled.
fn lenient<'de, D, T>(deserializer: D) -> Result<Option<T>, D::Error>
where
    D: Deserializer<'de>,
    T: serde::de::DeserializeOwned,
{
    let value = serde_json::Value::deserialize(deserializer)?;
    Ok(serde_json::from_value(value).ok())
}

#[cfg(test)]
mod tests {
    use super::samples::PartRecord;
    use super::*;
    use crate::control::ControllerId;
    use crate::experiment::suite::TestId;
    use crate::experiment::{initial_conditions, Runner};
    use crate::plant::PlantModel;
    use crate::robustness::montecarlo::{
        shard_range, MonteCarlo, MonteCarloSettings, SummaryBuilder,
    };
    use crate::robustness::UncertainStudy;
    use crate::scenario::{ConditionSpec, Distribution, Knob, Uncertainty};
    use crate::sim::SimConfig;
    use serde_json::{json, Value};

    fn config() -> SimConfig {
        SimConfig::new(0.01, 30.0).unwrap()
    }

    /// The re-run of a sample as the command line words it.
    const RERUN: RerunCommand = |command, sample| format!("{command} --sample {sample}");

    /// A sweep's JSON as `sweep --shard INDEX/COUNT` prints it: the points of its shard and
    /// the record of where they belong.
    fn study_part(index: u64, count: u64) -> String {
        let pd = vec![ControllerId::Pd.build_nominal().unwrap()];
        let study = TestId::Mass
            .study(pd)
            .config(config())
            .values(&[0.5, 1.0, 2.0])
            .build()
            .unwrap();
        let total = study.controllers.len() * study.conditions.len();
        let range = shard_range(total as u64, index, count);
        let result = Runner::new(&study)
            .points(range.start as usize..range.end as usize)
            .run();
        study_part_text(&result, index, count, total as u64).unwrap()
    }

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    fn refusal(out: &Path, parts: &[PathBuf]) -> String {
        match merge(out, parts, RERUN) {
            Err(MergeError::Refused(error)) => error.to_string(),
            other => panic!("not refused: {other:?}"),
        }
    }

    #[test]
    fn study_parts_merge_into_the_unsharded_json() {
        let dir = tempfile::tempdir().unwrap();
        let pd = vec![ControllerId::Pd.build_nominal().unwrap()];
        let study = TestId::Mass
            .study(pd)
            .config(config())
            .values(&[0.5, 1.0, 2.0])
            .build()
            .unwrap();
        let whole = serde_json::to_string_pretty(&Runner::new(&study).run()).unwrap() + "\n";
        let parts = [
            write(dir.path(), "p1.json", &study_part(1, 2)),
            write(dir.path(), "p0.json", &study_part(0, 2)),
        ];
        let out = dir.path().join("merged.json");
        merge(&out, &parts, RERUN).unwrap();
        assert_eq!(std::fs::read_to_string(&out).unwrap(), whole);

        // The shard record read into its type: a field absent or of another type is named.
        let mut spoiled: Value = serde_json::from_str(&study_part(0, 2)).unwrap();
        spoiled["shard"]["count"] = json!("two");
        let spoiled = write(dir.path(), "spoiled.json", &spoiled.to_string());
        let reason = refusal(&dir.path().join("x.json"), &[spoiled, parts[0].clone()]);
        assert!(
            reason.contains("spoiled.json") && reason.contains("its shard has no 'count'"),
            "{reason}"
        );
        let mut unsharded: Value = serde_json::from_str(&study_part(0, 2)).unwrap();
        unsharded.as_object_mut().unwrap().remove("shard");
        let unsharded = write(dir.path(), "whole.json", &unsharded.to_string());
        let reason = refusal(&dir.path().join("x.json"), &[unsharded, parts[0].clone()]);
        assert!(reason.contains("it has no \"shard\""), "{reason}");
        // one shard alone does not cover the points, and no part is no run
        let reason = refusal(&dir.path().join("x.json"), &parts[..1]);
        assert!(reason.contains("1 of the 2 shards is missing"), "{reason}");
        assert_eq!(
            refusal(&dir.path().join("x.json"), &[]),
            "cannot merge: no part given"
        );
    }

    /// A Monte Carlo of two controllers over the mass, its JSON lines as `montecarlo` prints
    /// them: the whole run (`None`) or one shard.
    fn montecarlo_lines(shard: Option<(u64, u64)>) -> String {
        let controllers = vec![
            ControllerId::Pd.build_nominal().unwrap(),
            ControllerId::Homogeneous.build_nominal().unwrap(),
        ];
        let uncertain = vec![Uncertainty {
            knob: Knob::Mass,
            distribution: Distribution::Uniform { lo: 0.2, hi: 3.0 },
        }];
        let samples = 6;
        let study = MonteCarlo::new(MonteCarloSettings {
            study: UncertainStudy {
                plant: PlantModel::default(),
                base: ConditionSpec::default(),
                uncertain,
                controllers,
                config: config(),
                initial: initial_conditions().to_vec(),
            },
            samples,
            seed: 3,
        })
        .unwrap();
        let command = "naive-control montecarlo --samples 6";
        let header =
            serde_json::to_string(&json!({ "montecarlo": study.header(command) })).unwrap();
        let mut text = format!("{header}\n");
        let mut digest = parts::LinesDigest::new();
        let mut summary = SummaryBuilder::new(vec!["pd".into(), "homogeneous".into()]);
        let range = shard.map_or(0..samples, |(i, n)| shard_range(samples, i, n));
        study.run_range(range, &mut |record| {
            summary.add_record(&record);
            let line = serde_json::to_string(&record).unwrap();
            digest.line(&line);
            text.push_str(&line);
            text.push('\n');
        });
        let last = match shard {
            Some((index, count)) => json!({ "part": PartRecord {
                index: Some(index),
                count: Some(count),
                samples: Some(samples),
                header_sha256: Some(parts::digest_of_line(&header)),
                lines_sha256: Some(digest.hex()),
            }}),
            None => json!({ "summary": summary.finish(command, RERUN) }),
        };
        text + &last.to_string() + "\n"
    }

    #[test]
    fn montecarlo_parts_merge_into_the_unsharded_lines() {
        let dir = tempfile::tempdir().unwrap();
        let parts: Vec<PathBuf> = [2, 0, 1]
            .into_iter()
            .map(|i| {
                write(
                    dir.path(),
                    &format!("part-{i}.jsonl"),
                    &montecarlo_lines(Some((i, 3))),
                )
            })
            .collect();
        let out = dir.path().join("merged.jsonl");
        merge(&out, &parts, RERUN).unwrap();
        assert_eq!(
            std::fs::read_to_string(&out).unwrap(),
            montecarlo_lines(None)
        );

        // The last line read into its type: a digest that is not text is named as missing.
        let text = montecarlo_lines(Some((0, 3)));
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut last: Value = serde_json::from_str(lines.last().unwrap()).unwrap();
        last["part"]["lines_sha256"] = json!(7);
        *lines.last_mut().unwrap() = last.to_string();
        let spoiled = write(dir.path(), "spoiled.jsonl", &(lines.join("\n") + "\n"));
        let reason = refusal(
            &dir.path().join("x.jsonl"),
            &[spoiled, parts[0].clone(), parts[2].clone()],
        );
        assert!(
            reason.contains("spoiled.jsonl")
                && reason.contains("its last line has no digest 'lines_sha256'"),
            "{reason}"
        );
        // a part without its last line is a shard cut short
        let cut = write(
            dir.path(),
            "cut.jsonl",
            &(lines[..lines.len() - 1].join("\n") + "\n"),
        );
        let reason = refusal(&dir.path().join("x.jsonl"), &[cut]);
        assert!(reason.contains("a shard cut short"), "{reason}");
    }

    #[test]
    fn a_shard_record_reads_a_spoiled_field_as_missing() {
        let record = PartRecord::from_line(&json!({"part": {"index": -1, "count": 3.0}}));
        assert_eq!((record.index, record.count), (None, None));
        assert_eq!(
            PartRecord::from_line(&json!({"part": 5})),
            PartRecord::default()
        );
        let shard: StudyShard =
            serde_json::from_value(json!({"index": 2, "count": 4, "points": "8"})).unwrap();
        assert_eq!(
            (shard.index, shard.count, shard.points),
            (Some(2), Some(4), None)
        );
    }
}
