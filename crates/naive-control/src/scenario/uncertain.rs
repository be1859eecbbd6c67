//! Uncertain condition keys (conventions §8.2): a key and the distribution its value is drawn
//! from, what a Monte Carlo samples and a worst-case search explores.

use super::Knob;
use crate::base::format_number;
use crate::error::{ConfigError, Field};
use serde::{Deserialize, Serialize};
use statrs::function::erf::{erfc, erfc_inv};
use std::fmt;

/// How an uncertain value is distributed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

/// The value at probability `u` of the normal of `mean` and `sd` truncated to `[lo, hi]`, by
/// its inverse distribution function, in the form that keeps it exact where the range is:
///
/// - a range narrow on the scale of the distribution, where the density changes by less
///   than a factor e⁰·⁵ across it (the standardised width `w` with `w·(max |ends| + w) <
///   0.5`): the density along the range, `exp(−α t − β t²)` for `t ∈ [0, 1]`, integrated by
///   its series and inverted by Newton's method ([`narrow_quantile`]); no difference of
///   distribution functions that agree in most digits is taken, and in the limit of a range
///   that is a vanishing part of the distribution (`α, β → 0`) this is the uniform;
/// - a range starting more than [`UPPER_TAIL`] standard deviations above the mean: the upper
///   tail `Q(x) = Φ(−x)`, which keeps its digits where `Φ` would round to 1, inverted by
///   [`tail_inverse`];
/// - otherwise `Φ` itself, which keeps its digits below the mean, inverted by `erfc⁻¹`
///   (within about 1e-11 relative; [`tail_inverse`] below [`FAR_TAIL`]).
fn truncated_normal(mean: f64, sd: f64, lo: f64, hi: f64, u: f64) -> f64 {
    let (a, b) = ((lo - mean) / sd, (hi - mean) / sd);
    let width = b - a;
    if width * (a.abs().max(b.abs()) + width) < NARROW {
        let t = narrow_quantile(a * width, 0.5 * width * width, u);
        let x = lo + t * (hi - lo);
        // a range wider than the largest float: by its ends separately
        return if x.is_finite() {
            x
        } else {
            lo * (1.0 - t) + hi * t
        };
    }
    if a > UPPER_TAIL {
        let (qa, qb) = (phi(-a), phi(-b));
        let q = (qa - u * (qa - qb)).max(f64::MIN_POSITIVE);
        return mean - sd * tail_inverse(q);
    }
    let (pa, pb) = (phi(a), phi(b));
    let p = (pa + u * (pb - pa)).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON);
    let z = if p < FAR_TAIL {
        tail_inverse(p)
    } else {
        phi_inverse(p)
    };
    mean + sd * z
}

/// Below this probability, `Φ⁻¹` is refined by [`tail_inverse`]. Far below the probabilities
/// of the ranges one meets (6.4 standard deviations), so those keep their samples bit for bit.
const FAR_TAIL: f64 = 1e-10;

/// A range starting more than this many standard deviations above the mean is sampled in
/// the upper tail: beyond it, `1 − Φ(α)` has lost more digits than `erfc⁻¹` loses (about
/// 1e-11 relative), and below it the ranges one meets keep their samples bit for bit.
const UPPER_TAIL: f64 = 3.0;

/// `Φ⁻¹(p)` for `p ≤ 1/2`, with one Newton step on `Φ(z) = p` after `erfc⁻¹`: the inverse
/// loses digits far in the tail (about 1e-11 relative at 30 standard deviations), `erfc`
/// keeps them, and the step squares the relative error.
fn tail_inverse(p: f64) -> f64 {
    let z = phi_inverse(p);
    let density = (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let refined = z - (phi(z) - p) / density;
    if refined.is_finite() {
        refined
    } else {
        z
    }
}

/// Where a range counts as narrow (see [`truncated_normal`]).
const NARROW: f64 = 0.5;

/// The `t ∈ [0, 1]` at which `F(t) = u·F(1)`, `F(t) = ∫₀ᵗ exp(−α s − β s²) ds`, for
/// `|α| + β ≤ 0.75`: the truncated normal on a narrow range, in the range's own coordinate.
/// `F` is summed from the Taylor series of the integrand (terms fall faster than `1/k!`, and
/// their signs cancel at most a factor `e^1.5` of the sum), Newton's steps are kept inside a
/// bisection bracket, so that every `u` gets an answer within a few units in the last place.
fn narrow_quantile(alpha: f64, beta: f64, u: f64) -> f64 {
    if alpha == 0.0 && beta == 0.0 {
        return u;
    }
    let density = |t: f64| (-(alpha + beta * t) * t).exp();
    let integral = |t: f64| {
        // c_{k+1} = (−α c_k − 2β c_{k−1}) / (k + 1), the series of exp(−α s − β s²)
        let (mut previous, mut current) = (0.0, 1.0);
        let (mut power, mut sum) = (t, t);
        for k in 0..SERIES_TERMS {
            let next = (-alpha * current - 2.0 * beta * previous) / (k + 1) as f64;
            previous = current;
            current = next;
            power *= t;
            let term = current * power / (k + 2) as f64;
            sum += term;
            if term.abs() <= 1e-18 * sum.abs() {
                break;
            }
        }
        sum
    };
    let target = u * integral(1.0);
    let (mut low, mut high) = (0.0_f64, 1.0_f64);
    let mut t = u;
    for _ in 0..NEWTON_STEPS {
        let error = integral(t) - target;
        if error > 0.0 {
            high = t;
        } else {
            low = t;
        }
        let step = t - error / density(t);
        let next = if step > low && step < high {
            step
        } else {
            0.5 * (low + high)
        };
        if next == t {
            break;
        }
        t = next;
    }
    t.clamp(0.0, 1.0)
}

/// At most this many terms of the series (the terms fall below 1e-18 of the sum well before).
const SERIES_TERMS: usize = 60;

/// At most this many Newton or bisection steps (Newton converges in a handful).
const NEWTON_STEPS: usize = 100;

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
            Distribution::Normal { mean, sd, lo, hi } => truncated_normal(mean, sd, lo, hi, u),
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
    pub fn from_item(what: Field, text: &str) -> Result<Uncertainty, ConfigError> {
        let (knob, distribution) = Knob::split_item(
            what.clone(),
            text,
            "KEY=DISTRIBUTION (e.g. mass=uniform:0.5:2)",
        )?;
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

/// An uncertainty as its JSON names it: the key by name.
#[derive(Deserialize)]
struct UncertaintyFields {
    key: String,
    distribution: Distribution,
}

impl<'de> Deserialize<'de> for Uncertainty {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let fields = UncertaintyFields::deserialize(deserializer)?;
        let knob = Knob::from_key(&fields.key).ok_or_else(|| {
            serde::de::Error::custom(format!("'{}' is no condition key", fields.key))
        })?;
        Ok(Uncertainty {
            knob,
            distribution: fields.distribution,
        })
    }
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

    fn normal(mean: f64, sd: f64, lo: f64, hi: f64) -> Distribution {
        Distribution::Normal { mean, sd, lo, hi }.checked().unwrap()
    }

    /// Quantiles at u = 0.05, 0.5, 0.95 against the inverse distribution function computed
    /// offline in 700-digit arithmetic (mpmath 1.3: `m + s·√2·erfinv(2p − 1)`, `p = Φ(a) +
    /// u·(Φ(b) − Φ(a))`, from the same doubles) and rounded to the nearest double. scipy
    /// 1.17's `truncnorm.ppf` agrees within 2 units in the last place except where the range
    /// is a tiny part of the distribution (sd 1e16 and 1e300), where it answers the mean or
    /// overflows.
    #[test]
    fn truncated_normal_quantiles_match_a_high_precision_reference() {
        // the last number: the relative tolerance, a few units in the last place where the form
        // chosen keeps every digit, 1e-9 where it is `Φ⁻¹` by `erfc⁻¹` (see `truncated_normal`)
        let (exact, plain) = (8.0 * f64::EPSILON, 1e-9);
        // (mean, sd, lo, hi), the quantiles, the tolerance
        type Case = ((f64, f64, f64, f64), [f64; 3], f64);
        let cases: [Case; 9] = [
            (
                (1.0, 1e16, 0.5, 2.0),
                [0.575, 1.25, 1.9249999999999998],
                exact,
            ),
            (
                (0.0, 1.0, 30.0, 31.0),
                [30.00170783452132, 30.02307046782731, 30.099582245009422],
                exact,
            ),
            (
                (0.0, 1e-300, -1e-300, 2e-300),
                [
                    -8.431045589489478e-301,
                    1.7116391801782477e-301,
                    1.5245966827759778e-300,
                ],
                plain,
            ),
            (
                (0.0, 1.0, -30.001, -30.0),
                [-30.000949281033478, -30.00049625007836, -30.000049293866276],
                exact,
            ),
            (
                (0.0, 1.0, 30.0, 30.000001),
                [30.000000049999286, 30.00000049999625, 30.00000094999929],
                exact,
            ),
            (
                (1.0, 0.2, 0.5, 1.2),
                [0.6670201307997954, 0.961552050218405, 1.1680300972996238],
                plain,
            ),
            ((5.0, 1e300, 0.0, 1.0), [0.05, 0.5, 0.95], exact),
            (
                (0.0, 1.0, 2.0, 8.0),
                [2.021526899071726, 2.2776048388094483, 3.051763436037536],
                plain,
            ),
            (
                (0.0, 1.0, 0.1, 0.1000001),
                [
                    0.10000000499999998,
                    0.10000004999999987,
                    0.10000009499999997,
                ],
                exact,
            ),
        ];
        for ((mean, sd, lo, hi), expected, tolerance) in cases {
            let d = normal(mean, sd, lo, hi);
            for (u, want) in [0.05, 0.5, 0.95].into_iter().zip(expected) {
                let got = d.quantile(u);
                assert!(
                    (got - want).abs() <= tolerance * want.abs(),
                    "normal:{mean:e}:{sd:e}:{lo:e}:{hi:e} at u = {u}: {got:e} against {want:e}"
                );
            }
        }
    }

    /// For extreme parameters, each of N equal strata of probability holds the quantile of a
    /// point inside it and no other: the quantiles of the strata's edges increase strictly,
    /// every sample lies between the edges of its stratum and inside the range, and all
    /// samples are distinct.
    #[test]
    fn truncated_normal_keeps_latin_hypercube_strata_apart() {
        const N: usize = 200;
        let cases = [
            (1.0, 1e16, 0.5, 2.0),
            (1.0, 1e15, 0.5, 2.0),
            (1.0, 1e300, 0.5, 2.0),
            (0.0, 1e-300, -1e-300, 2e-300),
            (0.0, 1e-300, -3e-300, 1e-299),
            (0.0, 1.0, 30.0, 31.0),
            (0.0, 1.0, -31.0, -30.0),
            (0.0, 1.0, 30.0, 30.000001),
            (0.0, 1.0, -30.000001, -30.0),
            (0.0, 1.0, 29.0, 1e300),
            (0.0, 1.0, -1e300, 1e300),
            (1.0, 0.2, 0.999999, 1.000001),
            (0.0, 1.0, 0.0, 1e-12),
            (-1e300, 1e300, -1e300, 1e300),
        ];
        for (mean, sd, lo, hi) in cases {
            let d = normal(mean, sd, lo, hi);
            let edges: Vec<f64> = (0..=N).map(|k| d.quantile(k as f64 / N as f64)).collect();
            let samples: Vec<f64> = (0..N)
                .map(|k| d.quantile((k as f64 + 0.5) / N as f64))
                .collect();
            let name = format!("normal:{mean}:{sd}:{lo}:{hi}");
            assert!(edges[0] >= lo, "{name}");
            for k in 0..N {
                assert!(edges[k] < samples[k], "{name}: stratum {k}");
                // the last edge, u = 1, is the range's end (a stratum is half open)
                assert!(
                    samples[k] < edges[k + 1] || k + 1 == N,
                    "{name}: stratum {k}"
                );
                assert!((lo..=hi).contains(&samples[k]), "{name}: sample {k}");
            }
            assert!(samples.windows(2).all(|w| w[0] < w[1]), "{name}");
        }
    }

    /// Ordinary parameters give the samples the straightforward formula gives, bit for bit. A
    /// range starting more than 3 standard deviations above the mean moves its samples by up
    /// to about 1e-10 relative, towards the true quantile: the straightforward formula takes
    /// `Φ⁻¹` of a probability near 1, whose distance from 1 has lost digits, and `erfc⁻¹`
    /// loses about 1e-11 relative that the Newton step of the tail recovers.
    #[test]
    fn ordinary_truncated_normals_keep_their_samples() {
        let plain = |mean: f64, sd: f64, lo: f64, hi: f64, u: f64| {
            let (pa, pb) = (phi((lo - mean) / sd), phi((hi - mean) / sd));
            let p = (pa + u * (pb - pa)).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON);
            (mean + sd * phi_inverse(p)).clamp(lo, hi)
        };
        for (mean, sd, lo, hi, exact) in [
            (1.0, 0.2, 0.5, 1.2, true),
            (0.1, 0.05, 0.01, 0.3, true),
            (1.0, 0.3, 0.2, 0.9, true),
            (1.0, 0.2, 1.1, 2.0, true),
            (0.0, 1.0, 0.5, 3.0, true),
            (0.0, 1.0, 3.5, 6.0, false),
        ] {
            let d = normal(mean, sd, lo, hi);
            for k in 0..100 {
                let u = (k as f64 + 0.37) / 100.0;
                let (got, before) = (d.quantile(u), plain(mean, sd, lo, hi, u));
                if exact {
                    assert_eq!(got, before, "normal:{mean}:{sd}:{lo}:{hi} at {u}");
                } else {
                    assert!(
                        (got - before).abs() <= 1e-9 * before.abs(),
                        "normal:{mean}:{sd}:{lo}:{hi} at {u}: {got} against {before}"
                    );
                }
            }
        }
    }
}
