//! One condition of a study: the plant and environment a run is simulated under.

use crate::plant::PlantModel;
use crate::sim::Environment;

/// One condition of a study: the plant, sensor and actuator for one grid value. The plant is
/// one of the plant set `S` (by default the paper's plants).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition<S = PlantModel> {
    /// the swept value, `None` for the nominal study
    pub value: Option<f64>,
    /// a second, fixed parameter that groups points into families (the appendage's `m0`)
    pub family: Option<(&'static str, f64)>,
    /// the plant under this condition
    pub plant: S,
    /// the sensor and actuator under this condition
    pub env: Environment,
}

impl Condition {
    /// The nominal plant and environment.
    pub fn nominal() -> Self {
        Condition::on(PlantModel::default())
    }
}

impl<S> Condition<S> {
    /// `plant` in the nominal environment (ideal sensor and actuator, no signals).
    pub fn on(plant: S) -> Self {
        Condition {
            value: None,
            family: None,
            plant,
            env: Environment::NOMINAL,
        }
    }
}
