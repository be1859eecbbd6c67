//! The `[uncertain]` table of a study file: each condition key with the distribution its
//! value is drawn from (conventions §8.2), read into the scenario's [`Uncertainty`].

use super::walk::{Field, Walked};
use crate::scenario::{Distribution, Uncertainty};

/// The distributions of a table `[uncertain]`: `key = { uniform = [lo, hi] }`,
/// `{ log_uniform = [lo, hi] }` or `{ normal = [mean, sd], range = [lo, hi] }`, a key of a
/// condition written as in `[sweep]` (`appendage = { k = { uniform = [1, 10] } }` for
/// `appendage.k`). Each key comes with its value in the file, for a later check to blame.
pub(super) fn read<'n>(field: &Field<'n>) -> Walked<Vec<(Uncertainty, Field<'n>)>> {
    const KINDS: [&str; 3] = ["uniform", "log_uniform", "normal"];
    let is_leaf = |value: &Field<'_>| {
        value
            .open_table()
            .is_ok_and(|t| t.entries().iter().any(|(k, _)| KINDS.contains(k)))
    };
    let flat = super::condition_keys(field, &is_leaf, "to sample")?;
    if flat.is_empty() {
        return Err(field.error("an [uncertain] table needs at least one key = { distribution }"));
    }
    let mut found: Vec<(Uncertainty, Field<'n>)> = Vec::new();
    for (knob, value) in flat {
        let key = knob.key();
        let table = value.table(&["uniform", "log_uniform", "normal", "range"])?;
        let pair = |name: &str| -> Walked<Option<(f64, f64)>> {
            table
                .get(name)
                .map(|f| f.numbers_of(2).map(|v| (v[0], v[1])))
                .transpose()
        };
        let distribution = match (pair("uniform")?, pair("log_uniform")?, pair("normal")?) {
            (Some((lo, hi)), None, None) => Distribution::Uniform { lo, hi },
            (None, Some((lo, hi)), None) => Distribution::LogUniform { lo, hi },
            (None, None, Some((mean, sd))) => {
                let (lo, hi) = pair("range")?.ok_or_else(|| {
                    value.error("a normal needs range = [lo, hi] to be truncated to")
                })?;
                Distribution::Normal { mean, sd, lo, hi }
            }
            _ => {
                return Err(value.error(
                    "give one distribution: uniform = [lo, hi], log_uniform = [lo, hi] or \
                     normal = [mean, sd] with range = [lo, hi]",
                ))
            }
        };
        let distribution = distribution
            .checked()
            .map_err(|reason| value.error(reason))?;
        if found.iter().any(|(u, _)| u.knob == knob) {
            return Err(value.error(format!("'{key}' is uncertain twice")));
        }
        found.push((Uncertainty { knob, distribution }, value));
    }
    Ok(found)
}
