//! Plants: the physics the controller acts on.
//!
//! A plant turns the force at its input (the saturated command plus any disturbance) into the
//! derivative of its state, and names which part of its state is the controlled body's position
//! and velocity `(q1, q2)`: what sensors measure and what settling is judged on.

mod appendage;
mod double_integrator;

pub use appendage::FlexibleAppendage;
pub use double_integrator::DoubleIntegrator;

use crate::sim::StateVector;

/// A plant of the closed loop.
pub trait Plant: Clone + Send + Sync {
    /// The plant's state.
    type State: StateVector;
    /// The state at rest-relative start from body position `q1` and velocity `q2`.
    fn initial_state(&self, q1: f64, q2: f64) -> Self::State;
    /// `dx/dt` under input force `force` (already saturated, disturbance included).
    fn derivative(&self, x: &Self::State, force: f64) -> Self::State;
    /// The controlled body's `(q1, q2)`.
    fn body(&self, x: &Self::State) -> [f64; 2];
}

/// Any plant of the study, chosen per condition; the step loop is monomorphised for each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantModel {
    /// the rigid double integrator (nominal, mass, pole perturbations)
    Rigid(DoubleIntegrator),
    /// the hub with a flexible appendage
    Appendage(FlexibleAppendage),
}

impl Default for PlantModel {
    fn default() -> Self {
        PlantModel::Rigid(DoubleIntegrator::nominal())
    }
}
