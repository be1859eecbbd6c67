//! Named, range-checked controller parameters.
//!
//! Every controller declares its tuning parameters as a static table of [`ParamSpec`]s (name,
//! nominal value, allowed range, meaning). Overrides arrive by name (`--set pd.k1=1.2`, a
//! config file, the tuner) and are checked against the table before any simulation runs.

use crate::error::{ConfigError, Field};
use serde::ser::SerializeStruct;
use serde::{Serialize, Serializer};
use std::fmt;

/// One end of an allowed interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Bound {
    /// No limit on this side.
    Unbounded,
    /// The end value itself is allowed.
    Closed(f64),
    /// The end value itself is not allowed.
    Open(f64),
}

/// An allowed interval for a parameter value; serialized as its text, e.g. `"(0, inf)"`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// lower end
    pub lo: Bound,
    /// upper end
    pub hi: Bound,
}

impl Interval {
    /// `(−∞, ∞)`: any finite number
    pub const REAL: Interval = Interval {
        lo: Bound::Unbounded,
        hi: Bound::Unbounded,
    };
    /// `(0, ∞)`
    pub const POSITIVE: Interval = Interval {
        lo: Bound::Open(0.0),
        hi: Bound::Unbounded,
    };
    /// `[0, ∞)`
    pub const NON_NEGATIVE: Interval = Interval {
        lo: Bound::Closed(0.0),
        hi: Bound::Unbounded,
    };
    /// `(0, 1)`
    pub const UNIT_OPEN: Interval = Interval {
        lo: Bound::Open(0.0),
        hi: Bound::Open(1.0),
    };
    /// `[lo, hi]`
    pub const fn closed(lo: f64, hi: f64) -> Interval {
        Interval {
            lo: Bound::Closed(lo),
            hi: Bound::Closed(hi),
        }
    }

    /// The lower end, as `(value, closed)`, if there is one.
    pub fn lower_end(&self) -> Option<(f64, bool)> {
        Interval::end(self.lo)
    }

    /// The upper end, as `(value, closed)`, if there is one.
    pub fn upper_end(&self) -> Option<(f64, bool)> {
        Interval::end(self.hi)
    }

    fn end(bound: Bound) -> Option<(f64, bool)> {
        match bound {
            Bound::Unbounded => None,
            Bound::Closed(v) => Some((v, true)),
            Bound::Open(v) => Some((v, false)),
        }
    }

    /// Whether `x` lies in the interval (non-finite values never do).
    pub fn contains(&self, x: f64) -> bool {
        if !x.is_finite() {
            return false;
        }
        let lo_ok = match self.lo {
            Bound::Unbounded => true,
            Bound::Closed(v) => x >= v,
            Bound::Open(v) => x > v,
        };
        let hi_ok = match self.hi {
            Bound::Unbounded => true,
            Bound::Closed(v) => x <= v,
            Bound::Open(v) => x < v,
        };
        lo_ok && hi_ok
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.lo {
            Bound::Unbounded => write!(f, "(-inf")?,
            Bound::Closed(v) => write!(f, "[{}", format_number(v))?,
            Bound::Open(v) => write!(f, "({}", format_number(v))?,
        }
        match self.hi {
            Bound::Unbounded => write!(f, ", inf)"),
            Bound::Closed(v) => write!(f, ", {}]", format_number(v)),
            Bound::Open(v) => write!(f, ", {})", format_number(v)),
        }
    }
}

impl Serialize for Interval {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

/// The declaration of one tuning parameter. It serializes with `allowed` as
/// [`ParamSpec::allowed_text`], e.g. `"an integer in [1, inf)"`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// name used by `--set ID.NAME=VALUE`, configs and JSON
    pub name: &'static str,
    /// the paper's nominal value
    pub nominal: f64,
    /// values that keep the law valid
    pub allowed: Interval,
    /// whether only integers are allowed (e.g. the trap door's n, p)
    pub integer: bool,
    /// what the parameter means, with its symbol in the paper
    pub doc: &'static str,
    /// where the tuner searches it (`None`: fixed, as `m` and `u_max` are in the paper)
    pub search: Option<SearchRange>,
}

/// The box the tuner searches a parameter in: inside the parameter's allowed range, wide enough
/// to hold every sensible tuning, and searched on a log scale where the parameter is a gain or a
/// weight whose useful values span decades.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SearchRange {
    /// smallest value searched
    pub lo: f64,
    /// largest value searched
    pub hi: f64,
    /// whether the search is uniform in `ln(value)` rather than in the value
    pub log: bool,
}

impl SearchRange {
    /// The value at position `z ∈ [0, 1]` of the range (`z` is clamped).
    pub fn value_at(&self, z: f64) -> f64 {
        let z = z.clamp(0.0, 1.0);
        if z == 0.0 {
            return self.lo;
        }
        if z == 1.0 {
            return self.hi;
        }
        let value = if self.log {
            (self.lo.ln() + z * (self.hi.ln() - self.lo.ln())).exp()
        } else {
            self.lo + z * (self.hi - self.lo)
        };
        // `exp(ln(hi))` can land an ulp outside the range
        value.clamp(self.lo, self.hi)
    }

    /// Whether `value` sits on an end of the range (to a relative `1e-9`): a tuning found
    /// there may be limited by the range rather than by the law.
    pub fn at_bound(&self, value: f64) -> bool {
        let near = |end: f64| (value - end).abs() <= 1e-9 * end.abs().max(1e-12);
        near(self.lo) || near(self.hi)
    }

    /// The position in `[0, 1]` of `value` (clamped to the range).
    pub fn position_of(&self, value: f64) -> f64 {
        let v = value.clamp(self.lo, self.hi);
        let z = if self.log {
            (v.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        z.clamp(0.0, 1.0)
    }
}

impl ParamSpec {
    /// A real-valued parameter.
    pub const fn real(
        name: &'static str,
        nominal: f64,
        allowed: Interval,
        doc: &'static str,
    ) -> Self {
        ParamSpec {
            name,
            nominal,
            allowed,
            integer: false,
            doc,
            search: None,
        }
    }

    /// An integer-valued parameter.
    pub const fn integer(
        name: &'static str,
        nominal: f64,
        allowed: Interval,
        doc: &'static str,
    ) -> Self {
        ParamSpec {
            name,
            nominal,
            allowed,
            integer: true,
            doc,
            search: None,
        }
    }

    /// The same parameter, tuned over `[lo, hi]` uniformly.
    pub const fn tuned(mut self, lo: f64, hi: f64) -> Self {
        self.search = Some(SearchRange { lo, hi, log: false });
        self
    }

    /// The same parameter, tuned over `[lo, hi]` uniformly in `ln(value)` (`lo > 0`).
    pub const fn tuned_log(mut self, lo: f64, hi: f64) -> Self {
        self.search = Some(SearchRange { lo, hi, log: true });
        self
    }

    /// The range in words, for messages.
    pub fn allowed_text(&self) -> String {
        if self.integer {
            format!("an integer in {}", self.allowed)
        } else {
            format!("{}", self.allowed)
        }
    }
}

impl Serialize for ParamSpec {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut spec = serializer.serialize_struct("ParamSpec", 6)?;
        spec.serialize_field("name", self.name)?;
        spec.serialize_field("nominal", &self.nominal)?;
        spec.serialize_field("allowed", &self.allowed_text())?;
        spec.serialize_field("integer", &self.integer)?;
        spec.serialize_field("doc", self.doc)?;
        spec.serialize_field("search", &self.search)?;
        spec.end()
    }
}

/// Resolved parameter values of one controller: the nominal values with any overrides applied.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    controller: &'static str,
    specs: &'static [ParamSpec],
    values: Vec<f64>,
}

impl Params {
    /// The nominal values of a parameter table.
    pub fn nominal(controller: &'static str, specs: &'static [ParamSpec]) -> Self {
        Params {
            controller,
            specs,
            values: specs.iter().map(|s| s.nominal).collect(),
        }
    }

    /// Override one parameter by name, checking its range.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ConfigError> {
        let index = self
            .specs
            .iter()
            .position(|s| s.name == name)
            .ok_or_else(|| ConfigError::UnknownParameter {
                controller: self.controller.to_string(),
                name: name.to_string(),
                known: self
                    .specs
                    .iter()
                    .map(|s| s.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        let spec = &self.specs[index];
        if !spec.allowed.contains(value) || (spec.integer && value.fract() != 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Field::named(format!("{}.{}", self.controller, name)),
                value,
                allowed: spec.allowed_text(),
            });
        }
        self.values[index] = value;
        Ok(())
    }

    /// The value of a declared parameter.
    ///
    /// Names are compile-time constants of the controller that declared them, so a miss is a
    /// programming error caught by every test that builds the controller.
    pub fn get(&self, name: &str) -> f64 {
        match self.specs.iter().position(|s| s.name == name) {
            Some(i) => self.values[i],
            None => unreachable!("parameter '{name}' is not declared by {}", self.controller),
        }
    }

    /// `(name, value)` pairs in declaration order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.specs
            .iter()
            .zip(&self.values)
            .map(|(s, v)| (s.name, *v))
    }

    /// The declarations.
    pub fn specs(&self) -> &'static [ParamSpec] {
        self.specs
    }

    /// The controller id these parameters belong to.
    pub fn controller(&self) -> &'static str {
        self.controller
    }

    /// An error naming a parameter whose value breaks a relation between parameters.
    pub fn relation_error(&self, name: &str, allowed: String) -> ConfigError {
        ConfigError::OutOfRange {
            name: Field::named(format!("{}.{}", self.controller, name)),
            value: self.get(name),
            allowed,
        }
    }
}

/// Parse a number the way the CLI and configs accept it, naming it in the error.
pub fn parse_number(what: Field, text: &str) -> Result<f64, ConfigError> {
    let trimmed = text.trim();
    let value: f64 = trimmed.parse().map_err(|_| ConfigError::Malformed {
        what: what.clone(),
        text: text.to_string(),
        reason: "not a number".to_string(),
    })?;
    if !value.is_finite() {
        return Err(ConfigError::Malformed {
            what,
            text: text.to_string(),
            reason: "not a finite number".to_string(),
        });
    }
    Ok(value)
}

/// The parameters' ranges and messages write numbers the one way the base layer defines.
pub use crate::base::format_number;

#[cfg(test)]
mod tests {
    use super::*;

    const SPECS: &[ParamSpec] = &[
        ParamSpec::real("k1", 1.0, Interval::POSITIVE, "gain"),
        ParamSpec::integer("n", 0.0, Interval::NON_NEGATIVE, "index"),
    ];

    #[test]
    fn intervals_respect_open_and_closed_ends() {
        assert!(!Interval::POSITIVE.contains(0.0));
        assert!(Interval::NON_NEGATIVE.contains(0.0));
        assert!(!Interval::UNIT_OPEN.contains(1.0));
        assert!(Interval::closed(1.0, 2.0).contains(2.0));
        assert!(!Interval::POSITIVE.contains(f64::NAN));
        assert_eq!(Interval::UNIT_OPEN.to_string(), "(0, 1)");
    }

    #[test]
    fn set_checks_name_range_and_integrality() {
        let mut p = Params::nominal("pd", SPECS);
        assert_eq!(p.get("k1"), 1.0);
        p.set("k1", 2.5).unwrap();
        assert_eq!(p.get("k1"), 2.5);
        assert!(matches!(
            p.set("k1", -1.0),
            Err(ConfigError::OutOfRange { .. })
        ));
        assert!(matches!(
            p.set("n", 0.5),
            Err(ConfigError::OutOfRange { .. })
        ));
        assert!(matches!(
            p.set("k9", 1.0),
            Err(ConfigError::UnknownParameter { .. })
        ));
    }

    #[test]
    fn specs_serialize_with_the_range_in_words() {
        let json = serde_json::to_value(SPECS).unwrap();
        assert_eq!(json[0]["allowed"], "(0, inf)");
        assert_eq!(json[1]["allowed"], "an integer in [0, inf)");
        assert_eq!(json[1]["integer"], true);
        assert!(json[0]["search"].is_null());
        let tuned = serde_json::to_value(SPECS[0].tuned_log(0.1, 10.0)).unwrap();
        assert_eq!(
            tuned["search"],
            serde_json::json!({"lo": 0.1, "hi": 10.0, "log": true})
        );
        assert_eq!(serde_json::to_value(Interval::UNIT_OPEN).unwrap(), "(0, 1)");
    }

    #[test]
    fn numbers_must_be_finite() {
        assert_eq!(parse_number(Field::named("x"), " 1e-3 ").unwrap(), 1e-3);
        assert!(parse_number(Field::named("x"), "inf").is_err());
        assert!(parse_number(Field::named("x"), "1,2").is_err());
    }
}
