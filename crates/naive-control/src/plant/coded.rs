//! A plant whose rates are code of one's own, known only at run time (a class written in
//! Python): `x' = g(x, f / m)`, `y = C x` (conventions §1.10).
//!
//! The rates come from a [`CodedDynamics`] behind a pointer, called once per RK4 stage for
//! every run side by side: dynamic dispatch, since the code is not known when the engine is
//! compiled. The outputs are linear, `y = C x`, computed here: the delay line interpolates the
//! outputs with their rates taken as `C x'`, which only a linear output map gives. The state
//! is held in one size, [`MAX_PLANT_STATES`]: each further size would compile every law's step
//! loops again, and the rates' own cost (a Python call, or a recorded program) outweighs the
//! padding.

use super::{Perturbation, Plant};
use crate::base::{Lanes, Real, MAX_PLANT_STATES};
use crate::control::fastest_mode;
use crate::error::{ConfigError, Field};
use std::sync::Arc;

/// The state of a coded plant: its `n` states first, the rest zero.
pub type CodedState = [f64; MAX_PLANT_STATES];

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

/// A plant of one's own given as code ([`CodedDynamics`]) with linear outputs `y = C x`; the
/// mass test divides its input by the true mass, as `B / m` does on a linear plant.
///
/// ```
/// use naive_control::control::{ControllerId, Pd};
/// use naive_control::experiment::{Runner, Study};
/// use naive_control::plant::{CodedDynamics, CodedPlant, PlantModel};
/// use naive_control::sim::SimConfig;
/// use std::sync::Arc;
///
/// /// The double integrator with a cubic spring, `q'' = −0.1 q³ + f`.
/// #[derive(Debug)]
/// struct Stiffening;
///
/// impl CodedDynamics for Stiffening {
///     fn derivatives(&self, lanes: usize, x: &[f64], f: &[f64], running: &[bool], rates: &mut [f64]) {
///         for l in (0..lanes).filter(|&l| running[l]) {
///             let (q, v) = (x[l], x[lanes + l]);
///             rates[l] = v;
///             rates[lanes + l] = -0.1 * q * q * q + f[l];
///         }
///     }
/// }
///
/// let c = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
/// let plant = CodedPlant::new(Arc::new(Stiffening), 2, c, vec![], true, None)?;
/// let pd = ControllerId::Pd.build_nominal()?;
/// let study = Study::nominal_on(PlantModel::Coded(plant), vec![pd], SimConfig::new(1e-2, 60.0)?);
/// let result = Runner::new(&study).run();
/// assert_eq!(result.controllers[0].points[0].settled, 20);
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
#[derive(Debug, Clone)]
pub struct CodedPlant {
    dynamics: Arc<dyn CodedDynamics>,
    shape: Arc<Shape>,
    mass: f64,
}

impl PartialEq for CodedPlant {
    /// The same code, shape and mass.
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.dynamics, &other.dynamics)
            && self.shape == other.shape
            && self.mass == other.mass
    }
}

/// Half the width of the central differences of the rates at the origin.
const JACOBIAN_STEP: f64 = 1e-6;

impl CodedPlant {
    /// The plant of `order` states whose rates `dynamics` computes, with outputs `y = c x`
    /// (`c` p × n) and settling judged on the states `settle` (from 0; empty: every state),
    /// checked as a linear plant's `C` and settled states are. `odd` declares that
    /// `g(−x, −f) = −g(x, f)` exactly, so that a mirror pair's second run is the first's
    /// negation. `fastest` is the magnitude of the plant's fastest mode, rad/s, the step must
    /// resolve; when not given, the largest `|λ|` of the Jacobian of the rates at the origin
    /// (central differences of width 2e-6, no force). Rates at the origin that are not finite
    /// are refused.
    pub fn new(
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
        let checked = super::LinearPlantMatrices::new(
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
        Ok(CodedPlant {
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

    /// The plant's order `n`.
    pub fn order(&self) -> usize {
        self.shape.order
    }

    /// The states settling is judged on.
    pub fn settle(&self) -> &[usize] {
        &self.shape.settle
    }

    /// The rates of the running lanes into `out`, the force divided by the true mass; a lane
    /// not running stays where it is (rate zero), and so do the states beyond the order.
    #[inline(always)]
    fn rates_into<const L: usize>(
        &self,
        x: &[Lanes<L>; MAX_PLANT_STATES],
        force: Lanes<L>,
        running: &[bool; L],
        out: &mut [Lanes<L>; MAX_PLANT_STATES],
    ) {
        let order = self.shape.order;
        let mut states = [[0.0; L]; MAX_PLANT_STATES];
        for (state, lanes) in states.iter_mut().zip(x).take(order) {
            *state = lanes.0;
        }
        let mut f = force.0;
        for value in f.iter_mut() {
            *value /= self.mass;
        }
        let mut rates = [[0.0; L]; MAX_PLANT_STATES];
        self.dynamics.derivatives(
            L,
            &states.as_flattened()[..order * L],
            &f,
            running,
            &mut rates.as_flattened_mut()[..order * L],
        );
        for (k, lanes) in out.iter_mut().enumerate() {
            for l in 0..L {
                lanes.0[l] = if k < order && running[l] {
                    rates[k][l]
                } else {
                    0.0
                };
            }
        }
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

/// Why a coded plant refuses a reference.
const REFERENCE_PROBLEM: &str = "a reference needs a plant whose first output is its first \
                                 settled state q and whose second settled state is q'; a \
                                 plant given as code does not show its structure";

impl Plant for CodedPlant {
    type State = CodedState;
    type Output = CodedState;
    type Settled = CodedState;

    fn initial_state(&self, x0: &[f64]) -> CodedState {
        let mut x = [0.0; MAX_PLANT_STATES];
        for (value, &start) in x.iter_mut().zip(x0).take(self.shape.order) {
            *value = start;
        }
        x
    }

    fn initial_dimension(&self) -> usize {
        self.shape.order
    }

    /// The plant's order `n`: its rates and outputs read no state beyond it.
    fn state_width(&self) -> usize {
        self.shape.order
    }

    fn derivative(&self, x: &CodedState, force: f64) -> CodedState {
        let rates = self.derivative_lanes(&x.map(|v| Lanes([v])), Lanes([force]));
        rates.map(|rate| rate.0[0])
    }

    fn derivative_lanes<const L: usize>(
        &self,
        x: &[Lanes<L>; MAX_PLANT_STATES],
        force: Lanes<L>,
    ) -> [Lanes<L>; MAX_PLANT_STATES] {
        let mut out = [Lanes([0.0; L]); MAX_PLANT_STATES];
        self.rates_into(x, force, &[true; L], &mut out);
        out
    }

    /// One call of the code for the lanes, the running ones computed.
    fn derivative_lanes_into<const L: usize>(
        &self,
        x: &[Lanes<L>; MAX_PLANT_STATES],
        force: Lanes<L>,
        running: &[bool; L],
        out: &mut [Lanes<L>; MAX_PLANT_STATES],
    ) {
        self.rates_into(x, force, running, out);
    }

    /// `C x`, and NaN for the outputs the plant does not have, as a linear plant's.
    fn outputs(&self, x: &CodedState) -> CodedState {
        let mut y = [f64::NAN; MAX_PLANT_STATES];
        for (out, row) in y.iter_mut().zip(&self.shape.c) {
            let mut sum = row[0] * x[0];
            for j in 1..self.shape.order {
                sum += row[j] * x[j];
            }
            *out = sum;
        }
        y
    }

    /// [`Plant::outputs`] lane by lane, the same operations in the same order.
    fn outputs_lanes<const L: usize>(
        &self,
        x: &[Lanes<L>; MAX_PLANT_STATES],
    ) -> [Lanes<L>; MAX_PLANT_STATES] {
        let mut y = [Lanes([f64::NAN; L]); MAX_PLANT_STATES];
        for (out, row) in y.iter_mut().zip(&self.shape.c) {
            let mut sum = Lanes::splat(row[0]) * x[0];
            for j in 1..self.shape.order {
                sum = sum + Lanes::splat(row[j]) * x[j];
            }
            *out = sum;
        }
        y
    }

    fn output_count(&self) -> usize {
        self.shape.outputs
    }

    fn settled(&self, x: &CodedState) -> CodedState {
        let mut s = [0.0; MAX_PLANT_STATES];
        for (value, &state) in s.iter_mut().zip(&self.shape.settle) {
            *value = x[state];
        }
        s
    }

    fn reference_problem(&self) -> Option<String> {
        Some(REFERENCE_PROBLEM.to_string())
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

    /// The mass test divides the input by the true mass; the other changes do not apply.
    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        match *change {
            Perturbation::Mass(mass) if mass.is_finite() && mass > 0.0 => Ok(Some(CodedPlant {
                mass,
                ..self.clone()
            })),
            Perturbation::Mass(mass) => Err(ConfigError::OutOfRange {
                name: Field::named("mass"),
                value: mass,
                allowed: "(0, inf): the true mass must be positive".into(),
            }),
            _ => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `q1' = q2`, `q2' = f − k q1`, with a count of the lanes computed.
    #[derive(Debug)]
    struct Spring {
        k: f64,
    }

    impl CodedDynamics for Spring {
        fn derivatives(
            &self,
            lanes: usize,
            x: &[f64],
            f: &[f64],
            running: &[bool],
            rates: &mut [f64],
        ) {
            // the plant is given its two states only
            assert_eq!((x.len(), rates.len()), (2 * lanes, 2 * lanes));
            // what the plant must not read: a lane not running
            rates.fill(f64::NAN);
            for l in (0..lanes).filter(|&l| running[l]) {
                rates[l] = x[lanes + l];
                rates[lanes + l] = f[l] - self.k * x[l];
            }
        }
    }

    fn spring(k: f64) -> CodedPlant {
        let c = vec![vec![1.0, 0.0]];
        CodedPlant::new(Arc::new(Spring { k }), 2, c, vec![], true, None).unwrap()
    }

    #[test]
    fn the_fastest_mode_is_the_jacobians_at_the_origin() {
        // the spring's modes are ±j√k
        let rate = spring(4.0).fastest_rate();
        assert!((rate - 2.0).abs() < 1e-6, "{rate}");
        let given = CodedPlant::new(
            Arc::new(Spring { k: 4.0 }),
            2,
            vec![vec![1.0, 0.0]],
            vec![],
            false,
            Some(9.0),
        );
        assert_eq!(given.unwrap().fastest_rate(), 9.0);
        let negative = CodedPlant::new(
            Arc::new(Spring { k: 4.0 }),
            2,
            vec![vec![1.0, 0.0]],
            vec![],
            false,
            Some(-1.0),
        );
        assert!(negative.unwrap_err().to_string().contains("fastest_mode"));
    }

    #[test]
    fn outputs_and_settled_states_are_checked_as_a_linear_plants() {
        let wide = CodedPlant::new(
            Arc::new(Spring { k: 1.0 }),
            2,
            vec![vec![1.0, 0.0, 0.0]],
            vec![],
            false,
            None,
        );
        assert!(wide.unwrap_err().to_string().contains("p × 2"));
        let settle = CodedPlant::new(
            Arc::new(Spring { k: 1.0 }),
            2,
            vec![vec![1.0, 0.0]],
            vec![2],
            false,
            None,
        );
        assert!(settle
            .unwrap_err()
            .to_string()
            .contains("below the plant's 2 states"));
        let empty = CodedPlant::new(Arc::new(Spring { k: 1.0 }), 0, vec![], vec![], false, None);
        assert!(empty.unwrap_err().to_string().contains("1 to 16 states"));
    }

    #[test]
    fn rates_are_the_codes_with_the_padding_zero_and_the_mass_dividing_the_force() {
        let plant = spring(1.0);
        let x = plant.initial_state(&[3.0, -1.0]);
        let rate = plant.derivative(&x, 0.5);
        assert_eq!(&rate[..3], &[-1.0, 0.5 - 3.0, 0.0]);
        let heavy = plant.perturbed(&Perturbation::Mass(2.0)).unwrap().unwrap();
        assert_eq!(heavy.derivative(&x, 0.5)[1], 0.25 - 3.0);
        assert!(plant
            .perturbed(&Perturbation::RealPoles(1.0))
            .unwrap()
            .is_none());
        assert!(plant.perturbed(&Perturbation::Mass(0.0)).is_err());
        // y = C x, and NaN beyond the plant's one output
        let y = plant.outputs(&x);
        assert_eq!(y[0], 3.0);
        assert!(y[1].is_nan());
        assert!(plant.reference_problem().is_some());
    }

    #[test]
    fn lanes_give_the_bits_of_one_state() {
        let plant = spring(1.5);
        let starts = [[0.3, -2.0], [4.0, 1.0 / 3.0], [-1e-3, 7.0]];
        let mut x = [Lanes([0.0; 3]); MAX_PLANT_STATES];
        for (l, start) in starts.iter().enumerate() {
            x[0].0[l] = start[0];
            x[1].0[l] = start[1];
        }
        let force = Lanes([0.1, -0.7, 1.0]);
        let rates = plant.derivative_lanes(&x, force);
        let outputs = plant.outputs_lanes(&x);
        for (l, start) in starts.iter().enumerate() {
            let one = plant.initial_state(start);
            let rate = plant.derivative(&one, force.0[l]);
            let y = plant.outputs(&one);
            for k in 0..MAX_PLANT_STATES {
                assert_eq!(rates[k].0[l].to_bits(), rate[k].to_bits());
                assert_eq!(outputs[k].0[l].to_bits(), y[k].to_bits());
            }
        }
    }

    #[test]
    fn lanes_not_running_are_not_read() {
        let plant = spring(1.0);
        let mut x = [Lanes([0.0; 3]); MAX_PLANT_STATES];
        x[0] = Lanes([1.0, 2.0, 3.0]);
        let mut rates = [Lanes([f64::NAN; 3]); MAX_PLANT_STATES];
        plant.derivative_lanes_into(&x, Lanes([0.0; 3]), &[true, false, true], &mut rates);
        assert_eq!(rates[1].0[0], -1.0);
        assert_eq!(rates[1].0[2], -3.0);
        // the idle lane stays where it is (the code left NaN there), and so do the states
        // beyond the order
        assert!(rates.iter().all(|rate| rate.0[1] == 0.0));
        assert_eq!(rates[2].0, [0.0; 3]);
    }
}
