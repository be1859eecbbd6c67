//! Reading back the numbers of a result's JSON. serde_json writes a non-finite `f64` as `null`
//! (conventions §6.1), so a number field that a result always holds reads `null` as NaN: that
//! writes `null` again, and a result read back writes the bytes it was read from. (NaN, `inf`
//! and `-inf` all read back as NaN; the JSON never told them apart.)
//!
//! ```
//! use serde::{Deserialize, Serialize};
//!
//! #[derive(Serialize, Deserialize)]
//! struct Peak {
//!     #[serde(deserialize_with = "naive_control::base::json_number::number")]
//!     peak: f64,
//! }
//!
//! let written = serde_json::to_string(&Peak { peak: f64::INFINITY }).unwrap();
//! assert_eq!(written, r#"{"peak":null}"#);
//! let read: Peak = serde_json::from_str(&written).unwrap();
//! assert!(read.peak.is_nan());
//! assert_eq!(serde_json::to_string(&read).unwrap(), written);
//! ```

use serde::{Deserialize, Deserializer};
use std::collections::BTreeMap;

/// A number that is `null` when it was not finite.
struct Nullable(f64);

impl<'de> Deserialize<'de> for Nullable {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        Ok(Nullable(
            Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::NAN),
        ))
    }
}

/// An `f64` field: a number, or `null` read as NaN.
pub fn number<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    Ok(Nullable::deserialize(deserializer)?.0)
}

/// A list of `f64`: each a number, or `null` read as NaN.
pub fn numbers<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Nullable>::deserialize(deserializer)?
        .into_iter()
        .map(|n| n.0)
        .collect())
}

/// A pair of `f64` (a range, an initial condition): each a number, or `null` read as NaN.
pub fn pair<'de, D: Deserializer<'de>>(deserializer: D) -> Result<[f64; 2], D::Error> {
    let [a, b] = <[Nullable; 2]>::deserialize(deserializer)?;
    Ok([a.0, b.0])
}

/// A list of pairs of `f64` (ranges): each a number, or `null` read as NaN.
pub fn pairs<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<[f64; 2]>, D::Error> {
    Ok(Vec::<[Nullable; 2]>::deserialize(deserializer)?
        .into_iter()
        .map(|[a, b]| [a.0, b.0])
        .collect())
}

/// A map of names to `f64` (a law's parameters): each value a number, or `null` read as NaN.
pub fn number_map<'de, D, K>(deserializer: D) -> Result<BTreeMap<K, f64>, D::Error>
where
    D: Deserializer<'de>,
    K: Deserialize<'de> + Ord,
{
    Ok(BTreeMap::<K, Nullable>::deserialize(deserializer)?
        .into_iter()
        .map(|(k, n)| (k, n.0))
        .collect())
}

/// Pairs of a name and an `f64` written as one JSON object in their order (a sweep point's
/// keys, a sample's values): each value a number, or `null` read as NaN.
pub fn number_pairs<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<Vec<(String, f64)>, D::Error> {
    struct Pairs;
    impl<'de> serde::de::Visitor<'de> for Pairs {
        type Value = Vec<(String, f64)>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("an object of numbers")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> Result<Self::Value, A::Error> {
            let mut pairs = Vec::new();
            while let Some((key, value)) = map.next_entry::<String, Nullable>()? {
                pairs.push((key, value.0));
            }
            Ok(pairs)
        }
    }
    deserializer.deserialize_map(Pairs)
}
