//! A double integrator with Coulomb friction, smoothed so that RK4 keeps its order:
//! `m·q2' = f − Fc·tanh(q2/vs)`. The mass test changes its true mass ([`Plant::perturbed`]).
//!
//! Shared by the examples `custom_plant` (the library's studies) and `own_cli` (a command line
//! of one's own).

use naive_control::error::{ConfigError, Field};
use naive_control::plant::{initial_components, Perturbation, Plant};

/// `q1' = q2`, `q2' = (f − Fc·tanh(q2/vs))/m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoulombFriction {
    mass: f64,
    /// the friction force at speed, `Fc < 1` so that the unit input can overcome it
    friction: f64,
    /// the speed over which the friction builds up
    smoothing: f64,
}

impl CoulombFriction {
    /// The plant of true mass `mass`, friction force `friction` and smoothing speed
    /// `smoothing`, each positive.
    pub fn new(mass: f64, friction: f64, smoothing: f64) -> Result<Self, ConfigError> {
        for (name, value) in [
            ("mass", mass),
            ("friction", friction),
            ("smoothing", smoothing),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ConfigError::OutOfRange {
                    name: Field::named(name),
                    value,
                    allowed: "(0, inf)".into(),
                });
            }
        }
        Ok(CoulombFriction {
            mass,
            friction,
            smoothing,
        })
    }
}

impl Plant for CoulombFriction {
    type State = [f64; 2];
    type Output = [f64; 2];
    type Settled = [f64; 2];

    fn initial_state(&self, x0: &[f64]) -> [f64; 2] {
        initial_components(x0)
    }

    fn derivative(&self, x: &[f64; 2], force: f64) -> [f64; 2] {
        let friction = self.friction * (x[1] / self.smoothing).tanh();
        [x[1], (force - friction) / self.mass]
    }

    fn outputs(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }

    fn settled(&self, x: &[f64; 2]) -> [f64; 2] {
        *x
    }

    /// The friction's slope at rest, `Fc/(m·vs)`: the fastest the plant moves on its own.
    fn fastest_rate(&self) -> f64 {
        self.friction / (self.mass * self.smoothing)
    }

    /// The mass test changes the true mass; the plant has no pole or appendage changes.
    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        Ok(match *change {
            Perturbation::Mass(m) => Some(CoulombFriction::new(m, self.friction, self.smoothing)?),
            _ => None,
        })
    }
}
