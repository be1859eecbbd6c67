//! A run's initial point: the whole initial state of a plant, of 1 to [`MAX_PLANT_STATES`]
//! components (conventions §1.3).

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The most states a plant's initial point (and a linear plant) may have.
pub const MAX_PLANT_STATES: usize = 16;

/// The initial point of a run: 1 to [`MAX_PLANT_STATES`] numbers, the plant's whole initial
/// state (`(q1, q2)` on the paper's plants). A plain value, copied into every run of a batch;
/// it serialises as a JSON array of its numbers. The numbers are not checked here: a study
/// refuses a point that is not finite, beyond the divergence bound or of another length than
/// its plant's ([`crate::experiment::check_initial_conditions`]).
///
/// ```
/// use naive_control::base::InitialPoint;
/// let x0 = InitialPoint::new(&[1.0, -2.0, 0.5])?;
/// assert_eq!((x0.len(), x0.as_slice()), (3, &[1.0, -2.0, 0.5][..]));
/// assert_eq!(x0.negated().as_slice(), &[-1.0, 2.0, -0.5]);
/// assert_eq!(InitialPoint::from([5.0, 0.0]).as_slice(), &[5.0, 0.0]);
/// assert!(InitialPoint::new(&[]).is_err());
/// assert!(InitialPoint::new(&[0.0; 17]).is_err());
/// # Ok::<(), naive_control::base::PointLengthError>(())
/// ```
#[derive(Clone, Copy, PartialEq)]
pub struct InitialPoint {
    /// the components, zero beyond `len`
    values: [f64; MAX_PLANT_STATES],
    len: usize,
}

impl InitialPoint {
    /// The point of components `values` (1 to [`MAX_PLANT_STATES`] of them, any numbers).
    pub fn new(values: &[f64]) -> Result<Self, PointLengthError> {
        if values.is_empty() || values.len() > MAX_PLANT_STATES {
            return Err(PointLengthError {
                text: format!("{values:?}"),
                len: values.len(),
            });
        }
        let mut point = InitialPoint {
            values: [0.0; MAX_PLANT_STATES],
            len: values.len(),
        };
        point.values[..values.len()].copy_from_slice(values);
        Ok(point)
    }

    /// The components, in order.
    #[inline(always)]
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }

    /// The number of components (at least 1).
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the point has no component: never, since [`InitialPoint::new`] refuses one.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The first two components, `(q10, q20)` on the paper's plants (zero where the point has
    /// fewer), as a run's result reports them.
    #[inline(always)]
    pub fn first_two(&self) -> [f64; 2] {
        [self.values[0], self.values[1]]
    }

    /// Every component negated: the mirror point of an odd loop (conventions §1.3).
    #[inline(always)]
    pub fn negated(&self) -> Self {
        let mut point = *self;
        for v in &mut point.values[..self.len] {
            *v = -*v;
        }
        point
    }
}

/// A point of no component or of more than [`MAX_PLANT_STATES`]; a [`crate::error::ConfigError`]
/// names it as the initial point it was to be.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("it has {len} components, and a point has 1 to {MAX_PLANT_STATES}")]
pub struct PointLengthError {
    /// the numbers as given
    pub text: String,
    /// how many there were
    pub len: usize,
}

impl From<[f64; 2]> for InitialPoint {
    fn from([q1, q2]: [f64; 2]) -> Self {
        let mut values = [0.0; MAX_PLANT_STATES];
        values[0] = q1;
        values[1] = q2;
        InitialPoint { values, len: 2 }
    }
}

impl std::fmt::Debug for InitialPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.as_slice()).finish()
    }
}

impl Serialize for InitialPoint {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.as_slice().serialize(serializer)
    }
}

/// Read back from the array of its numbers (`null` as NaN, as a result's other numbers); an
/// array of no numbers or of more than [`MAX_PLANT_STATES`] is refused.
impl<'de> Deserialize<'de> for InitialPoint {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let values: Vec<Option<f64>> = Vec::deserialize(deserializer)?;
        let values: Vec<f64> = values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect();
        InitialPoint::new(&values).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_serialises_as_its_numbers_and_negates_only_its_components() {
        let point = InitialPoint::new(&[1.5, -0.0, 3.0]).unwrap();
        let json = serde_json::to_string(&point).unwrap();
        assert_eq!(json, "[1.5,-0.0,3.0]");
        assert_eq!(serde_json::from_str::<InitialPoint>(&json).unwrap(), point);
        assert!(serde_json::from_str::<InitialPoint>("[]").is_err());
        let negated = point.negated();
        assert_eq!(negated.as_slice(), &[-1.5, 0.0, -3.0]);
        assert_eq!(negated.negated(), point);
        assert_eq!(InitialPoint::new(&[2.0]).unwrap().first_two(), [2.0, 0.0]);
        let error = InitialPoint::new(&[0.0; 17]).unwrap_err().to_string();
        assert!(error.contains("17 components"), "{error}");
    }
}
