//! The plane a figure of a study draws its states in: two plant states chosen by index, the
//! first across and the second up (a study file's `[output] plane = [i, j]`), and the names
//! its axes carry.

use crate::plant::PlantModel;
use serde::Serialize;

/// Two distinct plant states, by index from 0: `across` on the horizontal axis, `up` on the
/// vertical one. The default, `[0, 1]`, is the body's `(q1, q2)` on the paper's plants.
///
/// ```
/// use naive_control::report::plane::Plane;
///
/// let plane = Plane::new([2, 0], 3).unwrap();
/// assert_eq!(plane.of(&[1.0, 2.0, 3.0]), (3.0, 1.0));
/// assert!(Plane::new([0, 3], 3).is_err());
/// assert_eq!(Plane::default().indices(), [0, 1]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Plane {
    across: usize,
    up: usize,
}

impl Default for Plane {
    fn default() -> Self {
        Plane { across: 0, up: 1 }
    }
}

impl Plane {
    /// The plane of states `[across, up]` of a plant whose initial states have `dimension`
    /// components; refused, with the reason, unless both are below `dimension` and differ.
    pub fn new([across, up]: [usize; 2], dimension: usize) -> Result<Self, String> {
        if let Some(&index) = [across, up].iter().find(|&&i| i >= dimension) {
            return Err(format!(
                "state index {index} is out of range: the plant's states are numbered 0 to {}",
                dimension.saturating_sub(1)
            ));
        }
        if across == up {
            return Err(format!(
                "a plane needs two different states, and both are {across}"
            ));
        }
        Ok(Plane { across, up })
    }

    /// The two state indices, across then up.
    pub fn indices(self) -> [usize; 2] {
        [self.across, self.up]
    }

    /// The point `state` projected on the plane (NaN for a component `state` lacks).
    pub fn of(self, state: &[f64]) -> (f64, f64) {
        let component = |i: usize| state.get(i).copied().unwrap_or(f64::NAN);
        (component(self.across), component(self.up))
    }

    /// The names of the two axes, across then up, as `names` calls the states.
    pub fn labels(self, names: StateNames) -> [String; 2] {
        [names.name(self.across), names.name(self.up)]
    }
}

/// How a plant's states are called on a figure's axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateNames {
    /// the paper's body: `q1 (position)` and `q2 (velocity)`, then `x2`, `x3`, …
    Body,
    /// a plant of one's own: `x0`, `x1`, …
    Indexed,
}

impl StateNames {
    /// The names of the states of `plant`.
    pub fn of(plant: &PlantModel) -> Self {
        match plant {
            PlantModel::Rigid(_) | PlantModel::Appendage(_) => StateNames::Body,
            PlantModel::Linear(_) | PlantModel::Coded(_) => StateNames::Indexed,
        }
    }

    /// The name of state `index`.
    pub fn name(self, index: usize) -> String {
        match (self, index) {
            (StateNames::Body, 0) => "q1 (position)".to_string(),
            (StateNames::Body, 1) => "q2 (velocity)".to_string(),
            (_, k) => format!("x{k}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_names_its_states_and_refuses_a_repeated_one() {
        let plane = Plane::new([1, 0], 2).unwrap();
        assert_eq!(
            plane.labels(StateNames::Body),
            ["q2 (velocity)".to_string(), "q1 (position)".to_string()]
        );
        assert_eq!(
            Plane::new([3, 1], 4).unwrap().labels(StateNames::Indexed),
            ["x3".to_string(), "x1".to_string()]
        );
        let repeated = Plane::new([1, 1], 4).unwrap_err();
        assert!(repeated.contains("both are 1"), "{repeated}");
        let beyond = Plane::new([0, 2], 2).unwrap_err();
        assert!(
            beyond.contains("index 2") && beyond.contains("0 to 1"),
            "{beyond}"
        );
        assert!(Plane::default().of(&[4.0]).1.is_nan());
    }
}
