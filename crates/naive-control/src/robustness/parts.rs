//! What makes the parts of a sharded run one whole (conventions §8.3), checked by `merge`
//! before it writes anything: each part's digests of its header and of its own lines, the
//! coverage of the index range by the parts, and the consistency of every Monte Carlo sample
//! (a parsed line) and every study point (a typed [`PointResult`]) with the header it comes
//! under.
//!
//! **Digests.** SHA-256 (the `sha2` crate): a part travels between machines and through
//! people's hands, and the digest must catch an edit made on purpose as well as a cut or a
//! flipped bit, which a fast non-cryptographic hash does not promise. The digests are of JSON
//! in its canonical text ([`canonical`]): a Monte Carlo line as it reads, so a line
//! reformatted without changing its JSON (spaces, escapes) keeps them, while one whose keys
//! were reordered or whose numbers were rewritten (`1.0` as `1`) does not match and is refused
//! as altered; a study part as its typed result writes itself (`merge::study`).
//!
//! A digest is no signature: whoever edits a part can write its digests again. So `merge` also
//! checks what it can of each line against the header (a sample's values inside their box and
//! its noise seed, `settled` agreeing with `nast` and `failure`; a point's counts and maxima
//! agreeing with its runs).

use super::montecarlo::sample_seed;
use crate::experiment::{PointResult, RunOutcome};
use crate::params::format_number;
use serde_json::Value;
use sha2::{Digest, Sha256};

/// The canonical text of a JSON value: serde_json's compact writing, the keys in their order,
/// every number as it reads back exactly. The parts are digested, and merged, in it.
pub fn canonical(value: &Value) -> String {
    // A `Value`'s keys are strings, so writing it cannot fail.
    serde_json::to_string(value).unwrap_or_default()
}

/// SHA-256 of lines of text, each followed by a line end, as lowercase hexadecimal.
#[derive(Clone, Default)]
pub struct LinesDigest(Sha256);

impl LinesDigest {
    /// A digest of no lines yet.
    pub fn new() -> Self {
        LinesDigest(Sha256::new())
    }

    /// Add one line (without its line end).
    pub fn line(&mut self, text: &str) {
        self.0.update(text.as_bytes());
        self.0.update(b"\n");
    }

    /// The digest of the lines added, in 64 hexadecimal digits.
    pub fn hex(self) -> String {
        self.0
            .finalize()
            .iter()
            .map(|byte| format!("{byte:02x}"))
            .collect()
    }
}

/// The digest of one line of text.
pub fn digest_of_line(text: &str) -> String {
    let mut digest = LinesDigest::new();
    digest.line(text);
    digest.hex()
}

/// Where one part says it belongs: shard `index` of `count`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShardClaim {
    /// the part's name (its path, as given)
    pub name: String,
    /// the shard it says it is
    pub index: u64,
    /// the number of shards it says the run was split into
    pub count: u64,
}

/// Check that `claims` are shards `0 … count − 1` of one split, each once, of `total` items
/// called `items` (`samples`, `points`). Returns the claims' positions in order of shard.
/// A missing shard is named with the items it holds; a shard given twice names both parts.
pub fn check_coverage(
    claims: &[ShardClaim],
    total: u64,
    items: &str,
) -> Result<Vec<usize>, String> {
    let first = claims.first().ok_or("no part given")?;
    let count = first.count;
    if count == 0 {
        return Err(format!(
            "'{}' says the run was split into 0 shards",
            first.name
        ));
    }
    // A part's count comes from its file: shards are kept by index, not in a list of `count`.
    let mut at = std::collections::BTreeMap::<u64, usize>::new();
    for (k, claim) in claims.iter().enumerate() {
        if claim.count != count {
            return Err(format!(
                "'{}' is shard {} of {}, but '{}' is shard {} of {count}: parts of different \
                 splits",
                claim.name, claim.index, claim.count, first.name, first.index
            ));
        }
        if claim.index >= count {
            return Err(format!(
                "'{}' says it is shard {} of {count}, and the shards are numbered 0 to {}",
                claim.name,
                claim.index,
                count - 1
            ));
        }
        if let Some(&other) = at.get(&claim.index) {
            return Err(format!(
                "'{}' and '{}' are both shard {} of {count}: give each shard's part once",
                claims[other].name, claim.name, claim.index
            ));
        }
        at.insert(claim.index, k);
    }
    let absent = count - at.len() as u64;
    if absent > 0 {
        let missing: Vec<String> = (0..count)
            .filter(|i| !at.contains_key(i))
            .take(5)
            .map(|i| {
                let range = super::montecarlo::shard_range(total, i, count);
                format!(
                    "shard {i} ({items} {})",
                    if range.is_empty() {
                        "none".to_string()
                    } else {
                        format!("{} to {}", range.start, range.end - 1)
                    }
                )
            })
            .collect();
        return Err(format!(
            "{absent} of the {count} shards {} missing: {}{}",
            if absent == 1 { "is" } else { "are" },
            missing.join(", "),
            if absent > 5 { ", …" } else { "" }
        ));
    }
    Ok(at.into_values().collect())
}

/// What a Monte Carlo header says each of its sample lines must be.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRules {
    /// the run's samples
    pub samples: u64,
    seed: u64,
    /// each uncertain key and its box `[lo, hi]`, in order
    keys: Vec<(String, f64, f64)>,
    /// the controllers' ids, in order
    pub ids: Vec<String>,
    horizon: f64,
}

impl SampleRules {
    /// The rules of the header line `{"montecarlo": {…}}`.
    pub fn from_header(header: &Value) -> Result<Self, String> {
        let h = header
            .get("montecarlo")
            .ok_or("line 1 is not a Monte Carlo header {\"montecarlo\": …}")?;
        let field = |key: &str| h.get(key).ok_or(format!("its header has no '{key}'"));
        let whole = |key: &str| {
            field(key)?
                .as_u64()
                .ok_or(format!("its header's '{key}' is not a whole number"))
        };
        let number = |v: &Value, what: &str| {
            v.as_f64()
                .filter(|x| x.is_finite())
                .ok_or(format!("its header's {what} is not a number"))
        };
        let keys = field("uncertain")?
            .as_array()
            .ok_or("its header's 'uncertain' is not a list")?
            .iter()
            .map(|u| {
                let key = u["key"]
                    .as_str()
                    .ok_or("its header has an uncertain key without a name")?;
                let lo = number(&u["distribution"]["lo"], &format!("{key}'s lower end"))?;
                let hi = number(&u["distribution"]["hi"], &format!("{key}'s upper end"))?;
                Ok((key.to_string(), lo, hi))
            })
            .collect::<Result<Vec<_>, String>>()?;
        let ids = field("controllers")?
            .as_array()
            .ok_or("its header's 'controllers' is not a list")?
            .iter()
            .map(|c| {
                c["id"]
                    .as_str()
                    .map(String::from)
                    .ok_or("its header has a controller without an id".to_string())
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(SampleRules {
            samples: whole("samples")?,
            seed: whole("seed")?,
            keys,
            ids,
            horizon: number(field("horizon")?, "'horizon'")?,
        })
    }

    /// Check the line of sample `expected`: its index, its values inside their boxes, its
    /// noise seed, and each controller's outcome (settled with a NAST within the horizon and
    /// no failure, or not settled with no NAST and the failing initial condition). Returns each
    /// controller's NAST (`None`: it did not settle), in order, for the summary.
    pub fn check(&self, expected: u64, line: &Value) -> Result<Vec<Option<f64>>, String> {
        let object = line.as_object().ok_or("not a JSON object")?;
        if let Some(extra) = object
            .keys()
            .find(|k| !["sample", "values", "seed", "controllers"].contains(&k.as_str()))
        {
            return Err(format!("a sample has no key '{extra}'"));
        }
        let sample = line["sample"].as_u64().ok_or("not a sample line")?;
        if sample != expected {
            return Err(format!(
                "sample {sample} where sample {expected} belongs (samples in order, each once)"
            ));
        }
        let values = line["values"]
            .as_object()
            .ok_or(format!("sample {sample} has no 'values'"))?;
        let names: Vec<&str> = values.keys().map(String::as_str).collect();
        let keys: Vec<&str> = self.keys.iter().map(|k| k.0.as_str()).collect();
        if names != keys {
            return Err(format!(
                "sample {sample}'s values are of {names:?}, not of the header's keys {keys:?}"
            ));
        }
        for ((key, lo, hi), value) in self.keys.iter().zip(values.values()) {
            match value.as_f64() {
                Some(v) if (*lo..=*hi).contains(&v) => {}
                _ => {
                    return Err(format!(
                        "sample {sample}'s {key} = {value} is outside its box [{}, {}]",
                        format_number(*lo),
                        format_number(*hi)
                    ))
                }
            }
        }
        let seed = sample_seed(self.seed, sample);
        if line["seed"].as_u64() != Some(seed) {
            return Err(format!(
                "sample {sample}'s noise seed {} is not the one the run's seed gives it, {seed}",
                line["seed"]
            ));
        }
        let outcomes = line["controllers"]
            .as_array()
            .ok_or(format!("sample {sample} has no 'controllers' list"))?;
        if outcomes.len() != self.ids.len() {
            return Err(format!(
                "sample {sample} has {} controllers, the header {}",
                outcomes.len(),
                self.ids.len()
            ));
        }
        outcomes
            .iter()
            .zip(&self.ids)
            .map(|(outcome, id)| self.check_outcome(sample, id, outcome))
            .collect()
    }

    fn check_outcome(&self, sample: u64, id: &str, outcome: &Value) -> Result<Option<f64>, String> {
        let at = format!("sample {sample}'s controller {id}");
        if outcome["id"].as_str() != Some(id) {
            return Err(format!(
                "sample {sample} names controller {} where the header has {id}",
                outcome["id"]
            ));
        }
        if let Some(extra) = outcome.as_object().and_then(|o| {
            o.keys()
                .find(|k| !["id", "settled", "nast", "failure"].contains(&k.as_str()))
        }) {
            return Err(format!("{at}: an outcome has no key '{extra}'"));
        }
        let settled = outcome["settled"]
            .as_bool()
            .ok_or(format!("{at}: 'settled' is not true or false"))?;
        let (nast, failure) = (&outcome["nast"], &outcome["failure"]);
        let initial_condition = failure.as_array().is_some_and(|pair| {
            pair.len() == 2 && pair.iter().all(|q| q.as_f64().is_some_and(f64::is_finite))
        });
        match (settled, nast.as_f64()) {
            (true, Some(t)) if (0.0..=self.horizon).contains(&t) && failure.is_null() => {
                Ok(Some(t))
            }
            (true, _) => Err(format!(
                "{at}: settled needs a NAST between 0 and the horizon {} s and no failure \
                 (nast {nast}, failure {failure})",
                format_number(self.horizon)
            )),
            (false, None) if nast.is_null() && initial_condition => Ok(None),
            (false, _) => Err(format!(
                "{at}: not settled needs no NAST and the initial condition that failed \
                 (nast {nast}, failure {failure})"
            )),
        }
    }
}

/// What a study's result (a sweep's or a study file's, conventions §6.3) says each of its
/// points must be: its grid value, and counts and maxima that agree with its runs.
#[derive(Debug, Clone, PartialEq)]
pub struct PointRules {
    values: Vec<Option<f64>>,
    threshold: f64,
}

/// A number as the JSON writes it (`null` for none and for a non-finite one), for messages.
fn json(value: Option<f64>) -> Value {
    value.map_or(Value::Null, Value::from)
}

impl PointRules {
    /// The rules of a study whose grid is `values` and whose chattering flag is raised above
    /// `threshold`.
    pub fn new(values: Vec<Option<f64>>, threshold: f64) -> Self {
        PointRules { values, threshold }
    }

    /// The number of grid values: each controller's points.
    pub fn points_per_controller(&self) -> usize {
        self.values.len()
    }

    /// Check the point of controller `id` at grid value `p`: its value, and `settled`,
    /// `diverged`, `nast`, `max_energy`, `max_chattering`, `chattering_runs` and
    /// `max_steady_state_error` computed again from its runs (conventions §1.5, §6.3).
    pub fn check(&self, id: &str, p: usize, point: &PointResult) -> Result<(), String> {
        let at = format!("controller {id}'s point {p}");
        let grid = self.values.get(p).copied().flatten();
        // Compared as the JSON writes them, so that a grid value and a point's agree exactly
        // when their text does.
        if self.values.len() <= p || json(grid) != json(point.value) {
            return Err(format!(
                "{at} has value {}, the grid {}",
                json(point.value),
                json(grid)
            ));
        }
        let mut settled = 0usize;
        let mut diverged = 0usize;
        let mut flagged = 0usize;
        let mut asts = Vec::new();
        let mut energies = Vec::new();
        let mut max_chattering: f64 = 0.0;
        let mut steady: Option<f64> = None;
        for (k, run) in point.runs.iter().enumerate() {
            let at = format!("{at}, run {k}");
            match (run.outcome, run.ast) {
                (RunOutcome::Settled, Some(ast)) => {
                    settled += 1;
                    asts.push(ast);
                }
                (RunOutcome::NotSettled | RunOutcome::Diverged, None) => {
                    diverged += usize::from(run.outcome == RunOutcome::Diverged);
                }
                _ => {
                    return Err(format!(
                        "{at}: outcome \"{}\" with ast {} (an AST is a settled run's alone)",
                        run.outcome,
                        json(run.ast)
                    ))
                }
            }
            if let Some(energy) = run.energy {
                energies.push(energy);
            }
            let chattering = run.chattering;
            if chattering.is_nan() {
                return Err(format!("{at}: 'chattering' is not a number"));
            }
            let flag = run.chattering_flag;
            if flag != (chattering > self.threshold) {
                return Err(format!(
                    "{at}: chattering_flag {flag} with chattering {} and threshold {}",
                    json(Some(chattering)),
                    format_number(self.threshold)
                ));
            }
            flagged += usize::from(flag);
            max_chattering = max_chattering.max(chattering);
            if let Some(e) = run.steady_state_error {
                steady = Some(steady.map_or(e, |s: f64| s.max(e)));
            }
        }
        let all_settled = !point.runs.is_empty() && settled == point.runs.len();
        let largest = |v: &[f64]| {
            all_settled
                .then(|| v.iter().copied().reduce(f64::max))
                .flatten()
        };
        let checks: [(&str, Value, Value); 7] = [
            ("settled", point.settled.into(), settled.into()),
            ("diverged", point.diverged.into(), diverged.into()),
            ("nast", json(point.nast), json(largest(&asts))),
            (
                "max_energy",
                json(point.max_energy),
                json(largest(&energies)),
            ),
            (
                "max_chattering",
                json(Some(point.max_chattering)),
                json(Some(max_chattering)),
            ),
            (
                "chattering_runs",
                point.chattering_runs.into(),
                flagged.into(),
            ),
            (
                "max_steady_state_error",
                json(point.max_steady_state_error),
                json(steady),
            ),
        ];
        for (key, have, want) in checks {
            if have != want {
                return Err(format!("{at} has {key} {have}, and its runs give {want}"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn claims(list: &[(u64, u64)]) -> Vec<ShardClaim> {
        list.iter()
            .map(|&(index, count)| ShardClaim {
                name: format!("part-{index}"),
                index,
                count,
            })
            .collect()
    }

    #[test]
    fn coverage_names_the_missing_and_the_repeated_shard() {
        assert_eq!(
            check_coverage(&claims(&[(2, 3), (0, 3), (1, 3)]), 40, "samples"),
            Ok(vec![1, 2, 0])
        );
        let missing = check_coverage(&claims(&[(0, 3), (1, 3)]), 40, "samples").unwrap_err();
        // shard 2 of 3 of 40 samples: ⌊2·40/3⌋ = 26 to ⌊3·40/3⌋ − 1 = 39
        assert_eq!(
            missing,
            "1 of the 3 shards is missing: shard 2 (samples 26 to 39)"
        );
        let twice = check_coverage(&claims(&[(0, 3), (0, 3), (1, 3)]), 40, "samples").unwrap_err();
        assert!(
            twice.contains("'part-0' and 'part-0' are both shard 0 of 3"),
            "{twice}"
        );
        let split = check_coverage(&claims(&[(0, 3), (1, 2)]), 40, "samples").unwrap_err();
        assert!(split.contains("different splits"), "{split}");
        let beyond = check_coverage(&claims(&[(0, 2), (5, 2)]), 40, "samples").unwrap_err();
        assert!(beyond.contains("shard 5 of 2"), "{beyond}");
        let many = check_coverage(&claims(&[(3, 10)]), 10, "points").unwrap_err();
        assert!(
            many.starts_with("9 of the 10 shards are missing: shard 0 (points 0 to 0), ")
                && many.ends_with(", …"),
            "{many}"
        );
        assert!(check_coverage(&[], 1, "samples").is_err());
        assert!(check_coverage(&claims(&[(0, 0)]), 1, "samples").is_err());
    }

    #[test]
    fn the_digest_is_sha256_of_the_lines() {
        // `printf 'abc\n' | sha256sum`
        assert_eq!(
            digest_of_line("abc"),
            "edeaaff3f1774ad2888673770c6d64097e391bc362d7d6fb34982ddf0efd18cb"
        );
        let mut two = LinesDigest::new();
        two.line("a");
        two.line("b");
        // `printf 'a\nb\n' | sha256sum`
        assert_eq!(
            two.hex(),
            "911169ddaaf146aff539f58c26c489af3b892dff0fe283c1c264c65ae5aa59a2"
        );
    }
}
