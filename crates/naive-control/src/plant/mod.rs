//! Plants: the physics the controller acts on.
//!
//! A plant turns the force at its input (the saturated command plus any disturbance) into the
//! derivative of its state, and names which part of its state is the controlled body's position
//! and velocity `(q1, q2)`: what sensors measure and what settling is judged on.

mod appendage;
mod double_integrator;

pub use appendage::FlexibleAppendage;
pub use double_integrator::DoubleIntegrator;

use crate::base::StateVector;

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

    /// The largest acceleration any input `|f| ≤ 1` can give the body, if the body is a pure
    /// double integrator (`q1'' = f/m`); `None` when other forces act on it (pole
    /// perturbations, an appendage). Used by the reachability stop of the driver.
    fn control_authority(&self) -> Option<f64> {
        None
    }

    /// Whether the plant is odd, exactly: the state from `(−q1, −q2)` and the derivative at
    /// `−x` under `−force` are the negations (default: `false`; true of every linear plant).
    fn is_odd(&self) -> bool {
        false
    }
}

/// The least time in which a double integrator with acceleration bound `a` can bring
/// `(q1, q2)` to rest at the origin: the minimum-time (bang–bang) solution,
/// `q2/a + 2√(q1/a + q2²/(2a²))` above the switching curve `q1 = −q2|q2|/(2a)` and its mirror
/// below it.
pub fn minimum_time_to_origin(body: [f64; 2], a: f64) -> f64 {
    let [q1, q2] = body;
    let s = q1 + q2 * q2.abs() / (2.0 * a);
    let v2 = q2 * q2 / (2.0 * a * a);
    if s >= 0.0 {
        q2 / a + 2.0 * (q1 / a + v2).max(0.0).sqrt()
    } else {
        -q2 / a + 2.0 * (-q1 / a + v2).max(0.0).sqrt()
    }
}

/// Any plant of the study, chosen per condition; the step loop is monomorphised for each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantModel {
    /// the rigid double integrator (nominal, mass, pole perturbations)
    Rigid(DoubleIntegrator),
    /// the hub with a flexible appendage
    Appendage(FlexibleAppendage),
}

/// The largest `|λ|·dt` the step may take on the plant's fastest mode: RK4 is stable up to
/// about 2.8, and at 0.5 its error per step is below 3e-4 of the mode's motion (12 steps or
/// more per period of an oscillation).
pub const MAX_RATE_STEP: f64 = 0.5;

impl PlantModel {
    /// The magnitude of the plant's fastest mode, rad/s.
    pub fn fastest_rate(&self) -> f64 {
        match self {
            PlantModel::Rigid(p) => p.fastest_rate(),
            PlantModel::Appendage(p) => p.fastest_rate(),
        }
    }
}

impl Default for PlantModel {
    fn default() -> Self {
        PlantModel::Rigid(DoubleIntegrator::nominal())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_time_to_origin_follows_the_bang_bang_solution() {
        // From rest at q1 = 5: accelerate half way, brake half way: 2√(q1/a).
        assert!((minimum_time_to_origin([5.0, 0.0], 1.0) - 2.0 * 5f64.sqrt()).abs() < 1e-12);
        // Moving away at 5: stop (5 s, reaching 12.5), then come back: 5 + 2√12.5.
        let t = minimum_time_to_origin([0.0, 5.0], 1.0);
        assert!((t - (5.0 + 2.0 * 12.5f64.sqrt())).abs() < 1e-12);
        // Mirror symmetry, and on the switching curve only the braking arc remains.
        assert_eq!(
            minimum_time_to_origin([-5.0, 0.0], 1.0),
            minimum_time_to_origin([5.0, 0.0], 1.0)
        );
        assert!((minimum_time_to_origin([-2.0, 2.0], 1.0) - 2.0).abs() < 1e-12);
        // Half the authority (mass 2): √2 times longer from rest.
        let ratio =
            minimum_time_to_origin([5.0, 0.0], 0.5) / minimum_time_to_origin([5.0, 0.0], 1.0);
        assert!((ratio - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(minimum_time_to_origin([0.0, 0.0], 1.0), 0.0);
    }

    #[test]
    fn only_the_pure_double_integrator_claims_an_authority() {
        assert_eq!(DoubleIntegrator::nominal().control_authority(), Some(1.0));
        assert_eq!(
            DoubleIntegrator::with_mass(2.0)
                .unwrap()
                .control_authority(),
            Some(0.5)
        );
        assert_eq!(
            DoubleIntegrator::real_poles(0.1)
                .unwrap()
                .control_authority(),
            None
        );
        assert_eq!(
            FlexibleAppendage::new(0.2, 4.0)
                .unwrap()
                .control_authority(),
            None
        );
    }
}
