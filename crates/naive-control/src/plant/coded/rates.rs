//! A plant given as its rates alone (a class written in Python): `x' = g(x, f / m)`, with the
//! linear outputs `y = C x` and the settled states it names, checked when it is made.

use super::{CodedPlant, CodedState, Dynamics};
use crate::base::MAX_PLANT_STATES;
use crate::control::fastest_mode;
use crate::error::{ConfigError, Field};
use crate::plant::Perturbation;
use std::any::Any;
use std::sync::Arc;

/// The rates of a plant given as code: `x' = g(x, f)` for the plant's `n` states, for several
/// runs side by side (lanes). The states and rates are laid out state by state: component `k`
/// of lane `l` at `[k * lanes + l]`, `n * lanes` entries.
///
/// ```
/// use naive_control::plant::CodedDynamics;
///
/// /// A pendulum hanging down, `θ'' = −sin θ + f`.
/// #[derive(Debug)]
/// struct Pendulum;
///
/// impl CodedDynamics for Pendulum {
///     fn derivatives(&self, lanes: usize, x: &[f64], f: &[f64], running: &[bool], rates: &mut [f64]) {
///         for l in (0..lanes).filter(|&l| running[l]) {
///             rates[l] = x[lanes + l];
///             rates[lanes + l] = -x[l].sin() + f[l];
///         }
///     }
/// }
/// ```
pub trait CodedDynamics: Send + Sync + std::fmt::Debug {
    /// For each lane `l < lanes` that is `running[l]`, the rates at the state `x` of lane `l`
    /// under the force `f[l]` (the saturated command plus any disturbance, divided by the true
    /// mass) into `rates`. The other lanes' rates are not read. Rates that cannot be computed
    /// are NaN: the run then diverges.
    fn derivatives(&self, lanes: usize, x: &[f64], f: &[f64], running: &[bool], rates: &mut [f64]);
}

/// What a coded plant is, besides its rates: checked when it is made.
#[derive(Debug, Clone, PartialEq)]
struct Shape {
    order: usize,
    outputs: usize,
    c: Vec<CodedState>,
    settle: Vec<usize>,
    odd: bool,
    fastest: f64,
}

/// The rates `dynamics` computes, at the true mass `mass`, with the outputs and settled states
/// of `shape`.
#[derive(Debug, Clone)]
pub(super) struct Rates {
    dynamics: Arc<dyn CodedDynamics>,
    shape: Arc<Shape>,
    mass: f64,
}

/// Half the width of the central differences of the rates at the origin.
const JACOBIAN_STEP: f64 = 1e-6;

/// Why a plant given as code refuses a reference.
const REFERENCE_PROBLEM: &str = "a reference needs a plant whose first output is its first \
                                 settled state q and whose second settled state is q'; a \
                                 plant given as code does not show its structure";

impl Rates {
    /// See [`CodedPlant::new`].
    pub(super) fn new(
        dynamics: Arc<dyn CodedDynamics>,
        order: usize,
        c: Vec<Vec<f64>>,
        settle: Vec<usize>,
        odd: bool,
        fastest: Option<f64>,
    ) -> Result<Self, ConfigError> {
        if !(1..=MAX_PLANT_STATES).contains(&order) {
            return Err(ConfigError::Malformed {
                what: Field::named("plant"),
                text: format!("{order} states"),
                reason: format!("a plant has 1 to {MAX_PLANT_STATES} states"),
            });
        }
        // The outputs and settled states are checked as a linear plant's (zero A and B, whose
        // only checks are their shapes, which these have).
        let checked = crate::plant::LinearPlantMatrices::new(
            vec![vec![0.0; order]; order],
            vec![vec![0.0]; order],
            c,
            settle,
        )?;
        let mut rows = vec![[0.0; MAX_PLANT_STATES]; checked.outputs()];
        for (row, given) in rows.iter_mut().zip(checked.c()) {
            row[..order].copy_from_slice(given);
        }
        let fastest = match fastest {
            Some(rate) if rate.is_finite() && rate >= 0.0 => rate,
            Some(rate) => {
                return Err(ConfigError::OutOfRange {
                    name: Field::named("fastest_mode"),
                    value: rate,
                    allowed: "[0, inf): the magnitude of the plant's fastest mode, rad/s".into(),
                })
            }
            None => origin_rate(dynamics.as_ref(), order)?,
        };
        Ok(Rates {
            dynamics,
            shape: Arc::new(Shape {
                order,
                outputs: rows.len(),
                c: rows,
                settle: checked.settle().to_vec(),
                odd,
                fastest,
            }),
            mass: 1.0,
        })
    }
}

impl Dynamics for Rates {
    fn order(&self) -> usize {
        self.shape.order
    }

    fn initial_dimension(&self) -> usize {
        self.shape.order
    }

    fn initial_state(&self, x0: &[f64], x: &mut CodedState) {
        for (value, &start) in x.iter_mut().zip(x0).take(self.shape.order) {
            *value = start;
        }
    }

    fn rates(&self, lanes: usize, x: &[f64], force: &[f64], running: &[bool], rates: &mut [f64]) {
        self.dynamics.derivatives(lanes, x, force, running, rates);
    }

    /// The true mass: the code is given the force divided by it.
    fn input_divisor(&self) -> f64 {
        self.mass
    }

    /// `C x`, lane by lane, the terms summed in column order.
    fn outputs(&self, lanes: usize, x: &[f64], y: &mut [f64]) {
        let order = self.shape.order;
        for (i, row) in self.shape.c.iter().enumerate() {
            for l in 0..lanes {
                let mut sum = row[0] * x[l];
                for j in 1..order {
                    sum += row[j] * x[j * lanes + l];
                }
                y[i * lanes + l] = sum;
            }
        }
    }

    fn output_count(&self) -> usize {
        self.shape.outputs
    }

    fn settled(&self, lanes: usize, x: &[f64], s: &mut [f64]) {
        for (i, &state) in self.shape.settle.iter().enumerate() {
            s[i * lanes..(i + 1) * lanes].copy_from_slice(&x[state * lanes..(state + 1) * lanes]);
        }
    }

    fn settled_count(&self) -> usize {
        self.shape.settle.len()
    }

    fn settle(&self) -> Option<&[usize]> {
        Some(&self.shape.settle)
    }

    /// As the code's maker declared.
    fn is_odd(&self) -> bool {
        self.shape.odd
    }

    fn fastest_rate(&self) -> f64 {
        self.shape.fastest
    }

    /// Never: a law's quiescence certifies rest with the double integrator, not with this
    /// plant.
    fn holds_rest(&self) -> bool {
        false
    }

    fn control_authority(&self) -> Option<f64> {
        None
    }

    fn reference_problem(&self) -> Option<String> {
        Some(REFERENCE_PROBLEM.to_string())
    }

    fn is_the_papers(&self) -> bool {
        false
    }

    /// The mass test divides the input by the true mass; the other changes do not apply.
    fn perturbed(&self, change: &Perturbation) -> Result<Option<CodedPlant>, ConfigError> {
        match *change {
            Perturbation::Mass(mass) if mass.is_finite() && mass > 0.0 => {
                Ok(Some(CodedPlant::from_dynamics(Rates {
                    mass,
                    ..self.clone()
                })))
            }
            Perturbation::Mass(mass) => Err(ConfigError::OutOfRange {
                name: Field::named("mass"),
                value: mass,
                allowed: "(0, inf): the true mass must be positive".into(),
            }),
            _ => Ok(None),
        }
    }

    /// The same code, shape and mass.
    fn same(&self, other: &dyn Dynamics) -> bool {
        other.as_any().downcast_ref::<Rates>().is_some_and(|other| {
            Arc::ptr_eq(&self.dynamics, &other.dynamics)
                && self.shape == other.shape
                && self.mass == other.mass
        })
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// The largest `|λ|` of the Jacobian of `dynamics`' rates at the origin under no force.
fn origin_rate(dynamics: &dyn CodedDynamics, order: usize) -> Result<f64, ConfigError> {
    let not_finite = |at: &str, what: String| ConfigError::Malformed {
        what: Field::named("plant"),
        text: format!("derivative {at}"),
        reason: format!("{what} is not finite: the plant's rates must be numbers there"),
    };
    let origin = [0.0; MAX_PLANT_STATES];
    let mut at_origin = [0.0; MAX_PLANT_STATES];
    dynamics.derivatives(
        1,
        &origin[..order],
        &[0.0],
        &[true],
        &mut at_origin[..order],
    );
    if let Some(i) = at_origin[..order].iter().position(|v| !v.is_finite()) {
        return Err(not_finite(
            "at the origin",
            format!("the rate of state {i} at x = 0, f = 0"),
        ));
    }
    let mut jacobian = nalgebra::DMatrix::<f64>::zeros(order, order);
    for j in 0..order {
        // lane 0 moved up along state j, lane 1 down
        let mut moved = [[0.0; 2]; MAX_PLANT_STATES];
        moved[j] = [JACOBIAN_STEP, -JACOBIAN_STEP];
        let mut rates = [[0.0; 2]; MAX_PLANT_STATES];
        dynamics.derivatives(
            2,
            &moved.as_flattened()[..2 * order],
            &[0.0; 2],
            &[true; 2],
            &mut rates.as_flattened_mut()[..2 * order],
        );
        for i in 0..order {
            let slope = (rates[i][0] - rates[i][1]) / (2.0 * JACOBIAN_STEP);
            if !slope.is_finite() {
                return Err(not_finite(
                    "near the origin",
                    format!(
                        "the slope of state {i}'s rate along state {j} (moved by \
                         ±{JACOBIAN_STEP})"
                    ),
                ));
            }
            jacobian[(i, j)] = slope;
        }
    }
    Ok(fastest_mode(&jacobian).unwrap_or(f64::INFINITY))
}
