//! The `[uncertain]` keys of a study file (and `montecarlo --uncertain`): a condition key and
//! the distribution its value is drawn from (conventions §8.2).

use super::walk::{Field, Walked};
use super::Knob;
use crate::error::ConfigError;
use crate::params::format_number;
use serde::Serialize;
use statrs::function::erf::{erfc, erfc_inv};
use std::fmt;

/// How an uncertain value is distributed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Distribution {
    /// uniform on `[lo, hi]`
    Uniform {
        /// lower end
        lo: f64,
        /// upper end
        hi: f64,
    },
    /// `exp(U)`, `U` uniform on `[ln lo, ln hi]` (`0 < lo`)
    LogUniform {
        /// lower end
        lo: f64,
        /// upper end
        hi: f64,
    },
    /// normal of `mean` and `sd`, truncated to `[lo, hi]`
    Normal {
        /// mean before truncation
        mean: f64,
        /// standard deviation before truncation
        sd: f64,
        /// lower end
        lo: f64,
        /// upper end
        hi: f64,
    },
}

/// The standard normal distribution function.
fn phi(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// Its inverse, for `p` in `(0, 1)`.
fn phi_inverse(p: f64) -> f64 {
    -std::f64::consts::SQRT_2 * erfc_inv(2.0 * p)
}

impl Distribution {
    /// Check the parameters: finite, `lo ≤ hi`, `0 < lo` for the log-uniform, `0 < sd` and a
    /// range the normal reaches (not more than 30 standard deviations from its mean).
    pub fn checked(self) -> Result<Self, String> {
        let (lo, hi) = self.range();
        let numbers = match self {
            Distribution::Normal { mean, sd, .. } => vec![lo, hi, mean, sd],
            _ => vec![lo, hi],
        };
        if numbers.iter().any(|v| !v.is_finite()) {
            return Err("its parameters must be finite numbers".into());
        }
        if lo > hi {
            return Err(format!(
                "its range [{}, {}] is empty",
                format_number(lo),
                format_number(hi)
            ));
        }
        match self {
            Distribution::LogUniform { lo, .. } if lo <= 0.0 => {
                Err("a log-uniform range must start above 0".into())
            }
            Distribution::Normal { mean, sd, lo, hi } => {
                if sd <= 0.0 {
                    return Err("a normal's standard deviation must be above 0".into());
                }
                let (a, b) = ((lo - mean) / sd, (hi - mean) / sd);
                if b < -30.0 || a > 30.0 {
                    return Err(
                        "its range lies more than 30 standard deviations from the mean".into(),
                    );
                }
                Ok(self)
            }
            _ => Ok(self),
        }
    }

    /// The range `[lo, hi]` the values lie in.
    pub fn range(&self) -> (f64, f64) {
        match *self {
            Distribution::Uniform { lo, hi }
            | Distribution::LogUniform { lo, hi }
            | Distribution::Normal { lo, hi, .. } => (lo, hi),
        }
    }

    /// The value at probability `u` in `[0, 1)` (the inverse distribution function), inside
    /// the range.
    pub fn quantile(&self, u: f64) -> f64 {
        let (lo, hi) = self.range();
        let x = match *self {
            Distribution::Uniform { lo, hi } => lo + u * (hi - lo),
            Distribution::LogUniform { lo, hi } => (lo.ln() + u * (hi.ln() - lo.ln())).exp(),
            Distribution::Normal { mean, sd, lo, hi } => {
                let (pa, pb) = (phi((lo - mean) / sd), phi((hi - mean) / sd));
                let p = (pa + u * (pb - pa)).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON);
                mean + sd * phi_inverse(p)
            }
        };
        x.clamp(lo, hi)
    }

    /// The value at `z` in `[0, 1]` across the range, whatever the distribution: linear in
    /// the value, or in its logarithm for the log-uniform (the worst-case search's
    /// coordinates, where every part of the range is as easy to reach).
    pub fn across_range(&self, z: f64) -> f64 {
        let (lo, hi) = self.range();
        let z = z.clamp(0.0, 1.0);
        let x = match *self {
            Distribution::LogUniform { lo, hi } => (lo.ln() + z * (hi.ln() - lo.ln())).exp(),
            _ => lo + z * (hi - lo),
        };
        x.clamp(lo, hi)
    }

    /// Parse `uniform:LO:HI`, `log-uniform:LO:HI` or `normal:MEAN:SD:LO:HI`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let parts: Vec<&str> = text.trim().split(':').collect();
        let numbers = |items: &[&str]| -> Result<Vec<f64>, String> {
            items
                .iter()
                .map(|s| {
                    s.trim()
                        .parse::<f64>()
                        .map_err(|_| format!("'{s}' is not a number"))
                })
                .collect()
        };
        let wrong = || {
            "a distribution is uniform:LO:HI, log-uniform:LO:HI or normal:MEAN:SD:LO:HI".to_string()
        };
        let distribution = match (parts.first().copied(), parts.len()) {
            (Some("uniform"), 3) => {
                let v = numbers(&parts[1..])?;
                Distribution::Uniform { lo: v[0], hi: v[1] }
            }
            (Some("log-uniform"), 3) => {
                let v = numbers(&parts[1..])?;
                Distribution::LogUniform { lo: v[0], hi: v[1] }
            }
            (Some("normal"), 5) => {
                let v = numbers(&parts[1..])?;
                Distribution::Normal {
                    mean: v[0],
                    sd: v[1],
                    lo: v[2],
                    hi: v[3],
                }
            }
            _ => return Err(wrong()),
        };
        distribution.checked()
    }
}

impl fmt::Display for Distribution {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = |v: f64| format_number(v);
        match *self {
            Distribution::Uniform { lo, hi } => write!(f, "uniform [{}, {}]", n(lo), n(hi)),
            Distribution::LogUniform { lo, hi } => {
                write!(f, "log-uniform [{}, {}]", n(lo), n(hi))
            }
            Distribution::Normal { mean, sd, lo, hi } => write!(
                f,
                "normal ({}, {}) on [{}, {}]",
                n(mean),
                n(sd),
                n(lo),
                n(hi)
            ),
        }
    }
}

/// One uncertain key of the condition and its distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uncertainty {
    /// the key
    pub knob: Knob,
    /// how its value is distributed
    pub distribution: Distribution,
}

impl Uncertainty {
    /// An uncertain key from `KEY=DISTRIBUTION` given as `what` (a flag or keyword), as
    /// `--uncertain` takes it: `mass=uniform:0.5:2`, `delay=normal:0.1:0.05:0.01:0.3`.
    pub fn from_item(what: &'static str, text: &str) -> Result<Uncertainty, ConfigError> {
        let (knob, distribution) =
            Knob::split_item(what, text, "KEY=DISTRIBUTION (e.g. mass=uniform:0.5:2)")?;
        let distribution =
            Distribution::parse(distribution).map_err(|reason| ConfigError::Malformed {
                what,
                text: text.to_string(),
                reason,
            })?;
        Ok(Uncertainty { knob, distribution })
    }
}

impl Serialize for Uncertainty {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut out = s.serialize_struct("Uncertainty", 2)?;
        out.serialize_field("key", self.knob.key())?;
        out.serialize_field("distribution", &self.distribution)?;
        out.end()
    }
}

/// The distributions of a table `[uncertain]`: `key = { uniform = [lo, hi] }`,
/// `{ log_uniform = [lo, hi] }` or `{ normal = [mean, sd], range = [lo, hi] }`, a key of a
/// condition written as in `[sweep]` (`appendage = { k = { uniform = [1, 10] } }` for
/// `appendage.k`).
pub(super) fn read(field: &Field<'_>) -> Walked<Vec<Uncertainty>> {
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
    let mut found: Vec<Uncertainty> = Vec::new();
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
        if found.iter().any(|u| u.knob == knob) {
            return Err(value.error(format!("'{key}' is uncertain twice")));
        }
        found.push(Uncertainty { knob, distribution });
    }
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distributions_stay_in_range_and_parse() {
        let normal = Distribution::parse("normal:1:0.2:0.5:1.2").unwrap();
        assert_eq!(normal.quantile(0.0), 0.5);
        assert!(
            // the median of N(1, 0.2²) on [0.5, 1.2]: 1 + 0.2 Φ⁻¹((Φ(−2.5) + Φ(1)) / 2)
            (normal.quantile(0.5) - 0.961_552).abs() < 1e-6,
            "{}",
            normal.quantile(0.5)
        );
        let full = Distribution::Normal {
            mean: 0.0,
            sd: 1.0,
            lo: -40.0,
            hi: 40.0,
        };
        assert!((full.quantile(0.975) - 1.959_964).abs() < 1e-5);
        let log = Distribution::parse("log-uniform:0.01:1").unwrap();
        assert!((log.quantile(0.5) - 0.1).abs() < 1e-12);
        assert_eq!(
            Distribution::parse("uniform:0.5:2").unwrap().quantile(0.5),
            1.25
        );
        for bad in [
            "uniform:2:1",
            "log-uniform:0:1",
            "normal:0:0:1:2",
            "normal:0:1:50:60",
            "uniform:1",
            "beta:1:2",
            "uniform:a:2",
            "uniform:nan:2",
        ] {
            assert!(Distribution::parse(bad).is_err(), "{bad}");
        }
    }
}
