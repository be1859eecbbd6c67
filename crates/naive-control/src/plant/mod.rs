//! Plants: the physics the controller acts on.
//!
//! A plant turns the force at its input (the saturated command plus any disturbance) into the
//! derivative of its state, gives the outputs `y = C x` that sensors measure, and names the
//! states settling is judged on (the controlled body's position and velocity `(q1, q2)` on
//! the paper's plants).

mod appendage;
mod coded;
mod double_integrator;
mod linear;
mod transfer_function;

pub use appendage::FlexibleAppendage;
pub use coded::{CodedDynamics, CodedPlant, CodedState};
pub use double_integrator::DoubleIntegrator;
pub use linear::{LinearPlant, LinearPlantMatrices, LinearSystem, MAX_PLANT_STATES};

use crate::base::{Lanes, StateVector};
use crate::error::{ConfigError, Matrix};

/// A plant of the closed loop.
///
/// A plant states its state at a start, its derivative under a force, its outputs and the
/// states settling is judged on; every law runs on it, and so does every test that changes the sensor, the actuator or
/// the signals (the tests that change the plant ask [`Plant::perturbed`]).
///
/// ```
/// use naive_control::control::{ControllerId, Pd};
/// use naive_control::experiment::{Runner, Study};
/// use naive_control::plant::{initial_components, Plant};
/// use naive_control::sim::SimConfig;
///
/// /// `q1' = q2`, `q2' = f − c·q2`: the double integrator with viscous damping `c`.
/// #[derive(Debug, Clone, Copy)]
/// struct Damped {
///     c: f64,
/// }
///
/// impl Plant for Damped {
///     type State = [f64; 2];
///     type Output = [f64; 2];
///     type Settled = [f64; 2];
///     fn initial_state(&self, x0: &[f64]) -> [f64; 2] {
///         initial_components(x0)
///     }
///     fn derivative(&self, x: &[f64; 2], force: f64) -> [f64; 2] {
///         [x[1], force - self.c * x[1]]
///     }
///     fn outputs(&self, x: &[f64; 2]) -> [f64; 2] {
///         *x
///     }
///     fn settled(&self, x: &[f64; 2]) -> [f64; 2] {
///         *x
///     }
///     fn is_odd(&self) -> bool {
///         true
///     }
/// }
///
/// // The PD law's step loops compiled for this plant alone.
/// let pd = ControllerId::Pd.build_nominal_as::<Pd, Damped>()?;
/// let study = Study::nominal_on(Damped { c: 0.5 }, vec![pd], SimConfig::new(1e-2, 60.0)?);
/// let result = Runner::new(&study).run();
/// assert_eq!(result.controllers[0].points[0].settled, 20);
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
pub trait Plant: Clone + Send + Sync {
    /// The plant's state.
    type State: StateVector;
    /// The plant's outputs `y = C x`, what a sensor measures (conventions §1.1): position and
    /// velocity `[q1, q2]` on the paper's plants. At least one output, at most
    /// [`MAX_OUTPUTS`](crate::base::MAX_OUTPUTS).
    type Output: StateVector;
    /// The states settling is judged on (conventions §1.4): the body's `[q1, q2]` on the
    /// paper's plants. Under a reference, the first is compared with the reference and the
    /// second with its rate.
    type Settled: StateVector;
    /// The state at the start of a run from the initial point `x0`, of
    /// [`Plant::initial_dimension`] components (a study checks its length): the whole state
    /// on a plant of one's own, `(q1, q2)` of the body on the paper's plants (the appendage at
    /// rest relative to the hub, conventions §3.5).
    fn initial_state(&self, x0: &[f64]) -> Self::State;

    /// How many components an initial point of this plant has: its state's unless told
    /// (2 on the paper's plants, the order `n` on a linear plant).
    fn initial_dimension(&self) -> usize {
        Self::State::DIM
    }
    /// `dx/dt` under input force `force` (already saturated, disturbance included).
    fn derivative(&self, x: &Self::State, force: f64) -> Self::State;
    /// The outputs `y = C x` in state `x`. Linear in the state: a delay line takes the
    /// outputs of the state's rate as the outputs' rates.
    fn outputs(&self, x: &Self::State) -> Self::Output;
    /// The states settling is judged on, in state `x`: the Euclidean norm of these (less the
    /// reference and its rate, when one drives the loop) against the settling radius.
    fn settled(&self, x: &Self::State) -> Self::Settled;

    /// How many of the state's components the plant uses: those of [`Plant::State`] unless
    /// told (a plant sized for more may use fewer). The others start at zero, no rate or
    /// output reads them, and the stepper leaves them out of its updates, so they stay zero.
    fn state_width(&self) -> usize {
        Self::State::DIM
    }

    /// How many outputs the plant has: those of [`Plant::Output`] unless told (a plant sized
    /// for more may use fewer; a law reading more than this is refused).
    fn output_count(&self) -> usize {
        Self::Output::DIM
    }

    /// Why the plant cannot follow a reference, or `None` when it can (default): the
    /// reference is subtracted from the first output and judged against the first two
    /// settled states as a position and its rate.
    fn reference_problem(&self) -> Option<String> {
        None
    }

    /// [`Plant::derivative`] for `L` states side by side under the forces `force`; each lane
    /// must get exactly what `derivative` gives it alone. The default takes the lanes one at a
    /// time; a plant written on lanes gives the stepper vector instructions.
    #[inline(always)]
    fn derivative_lanes<const L: usize>(
        &self,
        x: &<Self::State as StateVector>::Wide<L>,
        force: Lanes<L>,
    ) -> <Self::State as StateVector>::Wide<L> {
        let mut out = Self::State::wide_zero::<L>();
        for l in 0..L {
            let rate = self.derivative(&Self::State::lane(x, l), force.0[l]);
            Self::State::set_lane(&mut out, l, &rate);
        }
        out
    }

    /// [`Plant::derivative_lanes`] written into `out`, as the stepper's stages take it, where
    /// only the lanes `running` are read (the runs still going; the others' rates may be
    /// anything). The default copies every lane's returned rates in; a plant whose lanes are
    /// large writes them in place, so that no state is built elsewhere and copied at every
    /// stage, and a plant whose rates cost a call of foreign code computes the running lanes
    /// alone.
    #[inline(always)]
    fn derivative_lanes_into<const L: usize>(
        &self,
        x: &<Self::State as StateVector>::Wide<L>,
        force: Lanes<L>,
        _running: &[bool; L],
        out: &mut <Self::State as StateVector>::Wide<L>,
    ) {
        *out = self.derivative_lanes(x, force);
    }

    /// [`Plant::outputs`] for `L` states side by side, one lane of values per output.
    #[inline(always)]
    fn outputs_lanes<const L: usize>(
        &self,
        x: &<Self::State as StateVector>::Wide<L>,
    ) -> <Self::Output as StateVector>::Wide<L> {
        let mut out = Self::Output::wide_zero::<L>();
        for l in 0..L {
            let y = self.outputs(&Self::State::lane(x, l));
            Self::Output::set_lane(&mut out, l, &y);
        }
        out
    }

    /// [`Plant::settled`] for `L` states side by side, one lane of values per settled state.
    #[inline(always)]
    fn settled_lanes<const L: usize>(
        &self,
        x: &<Self::State as StateVector>::Wide<L>,
    ) -> <Self::Settled as StateVector>::Wide<L> {
        let mut out = Self::Settled::wide_zero::<L>();
        for l in 0..L {
            let settled = self.settled(&Self::State::lane(x, l));
            Self::Settled::set_lane(&mut out, l, &settled);
        }
        out
    }

    /// The largest acceleration any input `|f| ≤ 1` can give the body, if the body is a pure
    /// double integrator (`q1'' = f/m`); `None` when other forces act on it (pole
    /// perturbations, an appendage). Used by the reachability stop of the driver.
    fn control_authority(&self) -> Option<f64> {
        None
    }

    /// Whether a loop at rest near the origin (every state within the quiescence bound, the
    /// law and actuator quiet) stays there, so that the at-rest stop (conventions §1.6) is
    /// exact on it (default: `true`; a linear plant of one's own says `false`, since a law's
    /// quiescence speaks of the double integrator).
    fn holds_rest(&self) -> bool {
        true
    }

    /// Whether this is one of the paper's plants (the double integrator and its variants, the
    /// appendage; default `false`), whose initial points are `(q1, q2)`: a run's record names
    /// the whole initial point on any other.
    fn is_the_papers(&self) -> bool {
        false
    }

    /// Whether the plant is odd, exactly: the state from `(−q1, −q2)` and the derivative at
    /// `−x` under `−force` are the negations (default: `false`; true of every linear plant).
    fn is_odd(&self) -> bool {
        false
    }

    /// The magnitude of the plant's fastest mode, rad/s, against which a study checks that the
    /// step resolves it (`|λ|·dt ≤` [`MAX_RATE_STEP`]) and that a delay line samples it
    /// (default: `0`, which skips both checks).
    fn fastest_rate(&self) -> f64 {
        0.0
    }

    /// The plant under an off-nominal change that a stabilization test asks for, or `None`
    /// when the plant has no such change (default: none). A parameter out of range is an
    /// error. A condition changing several things (the poles and the mass) applies them one
    /// after the other, each to the plant the previous gave.
    fn perturbed(&self, _change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        Ok(None)
    }
}

/// A change of the plant itself asked for by a stabilization test (the other tests change the
/// sensor, the actuator or the exogenous signals, which every plant takes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Perturbation {
    /// the true mass `m`
    Mass(f64),
    /// the poles moved to `±j·ωn`: `1/(s² + ωn²)`
    ImaginaryPoles(f64),
    /// a double real pole at `−a`: `1/(s + a)²`
    RealPoles(f64),
    /// a flexible appendage of mass `m0` on a spring of stiffness `k` at the body
    Appendage {
        /// the spring's stiffness `k`
        stiffness: f64,
        /// the appendage's mass `m0`
        mass: f64,
    },
    /// one entry of a linear plant's matrix `A`, `B` or `C` set to `value` (conventions
    /// §1.10), by row and column from 0 (each below [`MAX_PLANT_STATES`], so a byte holds it)
    Entry {
        /// the matrix
        matrix: Matrix,
        /// the entry's row
        row: u8,
        /// the entry's column
        column: u8,
        /// the entry's value
        value: f64,
    },
}

impl Perturbation {
    /// What the change is, for messages.
    pub fn describe(&self) -> &'static str {
        match self {
            Perturbation::Mass(_) => "a change of its true mass",
            Perturbation::ImaginaryPoles(_) => "poles moved onto the imaginary axis",
            Perturbation::RealPoles(_) => "a double real pole",
            Perturbation::Appendage { .. } => "a flexible appendage",
            Perturbation::Entry { .. } => {
                "matrices of its own to set an entry of (only a linear plant of one's own has)"
            }
        }
    }
}

/// Generic code to run on whichever concrete plant a [`PlantSet`] holds.
pub trait PlantVisitor {
    /// What the visit returns.
    type Output;
    /// Run on the concrete plant.
    fn visit<P: Plant + 'static>(self, plant: &P) -> Self::Output;
}

/// The plants a study's conditions choose from: one type per study, the step loop compiled
/// for each concrete plant it can hold. Every [`Plant`] is a set of one; [`PlantModel`] is the
/// set of the paper's plants (the rigid body with its mass and pole changes, and the body with
/// a flexible appendage) and of a linear plant of one's own.
pub trait PlantSet: Clone + Send + Sync + std::fmt::Debug + 'static {
    /// Call `visitor` with the concrete plant: one `match` per run at most, static dispatch
    /// inside the step loop.
    fn visit<V: PlantVisitor>(&self, visitor: V) -> V::Output;

    /// See [`Plant::fastest_rate`].
    fn fastest_rate(&self) -> f64;

    /// See [`Plant::is_odd`].
    fn is_odd(&self) -> bool;

    /// See [`Plant::output_count`].
    fn output_count(&self) -> usize;

    /// See [`Plant::initial_dimension`] (of the plant the set holds: a study's conditions,
    /// one plant changed by each, share it).
    fn initial_dimension(&self) -> usize;

    /// See [`Plant::is_the_papers`].
    fn is_the_papers(&self) -> bool;

    /// See [`Plant::reference_problem`].
    fn reference_problem(&self) -> Option<String>;

    /// See [`Plant::perturbed`].
    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError>;

    /// Entry `[row][column]` of the plant's matrix `matrix`, from 0, where the plant is a
    /// linear plant of one's own that has it (default: `None`): the nominal value a search
    /// over the entry starts from.
    fn matrix_entry(&self, _matrix: Matrix, _row: usize, _column: usize) -> Option<f64> {
        None
    }
}

impl<P: Plant + std::fmt::Debug + 'static> PlantSet for P {
    fn visit<V: PlantVisitor>(&self, visitor: V) -> V::Output {
        visitor.visit(self)
    }

    fn fastest_rate(&self) -> f64 {
        Plant::fastest_rate(self)
    }

    fn is_odd(&self) -> bool {
        Plant::is_odd(self)
    }

    fn output_count(&self) -> usize {
        Plant::output_count(self)
    }

    fn initial_dimension(&self) -> usize {
        Plant::initial_dimension(self)
    }

    fn is_the_papers(&self) -> bool {
        Plant::is_the_papers(self)
    }

    fn reference_problem(&self) -> Option<String> {
        Plant::reference_problem(self)
    }

    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        Plant::perturbed(self, change)
    }
}

/// The first `N` components of the initial point `x0`, zero beyond its length: the state a
/// plant of `N` states starts from.
///
/// ```
/// use naive_control::plant::initial_components;
/// assert_eq!(initial_components::<3>(&[1.0, 2.0]), [1.0, 2.0, 0.0]);
/// assert_eq!(initial_components::<1>(&[1.0, 2.0]), [1.0]);
/// ```
#[inline(always)]
pub fn initial_components<const N: usize>(x0: &[f64]) -> [f64; N] {
    let mut x = [0.0; N];
    for (value, &start) in x.iter_mut().zip(x0) {
        *value = start;
    }
    x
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
///
/// The paper's plants, and a linear plant of one's own ([`LinearPlant`], conventions §1.10),
/// so that a study, a study file and every analysis run either without another type. On a
/// linear plant the mass test scales its input and the pole tests and the appendage are
/// refused: they change the paper's plant.
#[derive(Debug, Clone, PartialEq)]
pub enum PlantModel {
    /// the rigid double integrator (nominal, mass, pole perturbations)
    Rigid(DoubleIntegrator),
    /// the hub with a flexible appendage
    Appendage(FlexibleAppendage),
    /// a linear plant of one's own
    Linear(LinearPlant),
    /// a plant of one's own known at run time: code (a class written in Python) or a Rust
    /// [`Plant`] behind a pointer ([`CodedPlant`])
    Coded(CodedPlant),
}

/// The largest `|λ|·dt` the step may take on the plant's fastest mode: RK4 is stable up to
/// about 2.8, and at 0.5 its error per step is below 3e-4 of the mode's motion (12 steps or
/// more per period of an oscillation).
pub const MAX_RATE_STEP: f64 = 0.5;

/// Why `name` is not a plant's name, if it is not: a name is 1 to 64 letters, digits, `-` or
/// `_`, as a law's (a study file's `[plant] name`, Python's `plant(name=...)`).
pub fn plant_name_problem(name: &str) -> Option<String> {
    let valid = !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    (!valid).then(|| format!("'{name}' is not a name: use 1 to 64 letters, digits, '-' or '_'"))
}

/// Why a plant whose fastest mode is `rate` rad/s cannot run at the step `dt`, if it cannot:
/// `|λ|·dt >` [`MAX_RATE_STEP`] (conventions §1.9), in the words a study file's `[plant]` and
/// Python's `plant=` give.
pub fn unresolved_mode(rate: f64, dt: f64) -> Option<String> {
    if rate * dt <= MAX_RATE_STEP {
        return None;
    }
    Some(format!(
        "the plant's fastest mode |λ| = {} rad/s is not resolved by the step dt = {} s \
         (|λ|·dt ≤ {MAX_RATE_STEP}, conventions §1.9): try dt ≤ {} s",
        crate::params::format_number(rate),
        crate::params::format_number(dt),
        crate::params::format_number(MAX_RATE_STEP / rate)
    ))
}

impl PlantSet for PlantModel {
    fn visit<V: PlantVisitor>(&self, visitor: V) -> V::Output {
        match self {
            PlantModel::Rigid(p) => visitor.visit(p),
            PlantModel::Appendage(p) => visitor.visit(p),
            PlantModel::Linear(p) => p.visit(visitor),
            PlantModel::Coded(p) => visitor.visit(p),
        }
    }

    fn fastest_rate(&self) -> f64 {
        match self {
            PlantModel::Rigid(p) => Plant::fastest_rate(p),
            PlantModel::Appendage(p) => Plant::fastest_rate(p),
            PlantModel::Linear(p) => p.fastest_rate(),
            PlantModel::Coded(p) => Plant::fastest_rate(p),
        }
    }

    fn is_odd(&self) -> bool {
        match self {
            PlantModel::Rigid(p) => Plant::is_odd(p),
            PlantModel::Appendage(p) => Plant::is_odd(p),
            PlantModel::Linear(p) => p.is_odd(),
            PlantModel::Coded(p) => Plant::is_odd(p),
        }
    }

    fn output_count(&self) -> usize {
        match self {
            PlantModel::Rigid(p) => Plant::output_count(p),
            PlantModel::Appendage(p) => Plant::output_count(p),
            PlantModel::Linear(p) => p.output_count(),
            PlantModel::Coded(p) => Plant::output_count(p),
        }
    }

    fn initial_dimension(&self) -> usize {
        match self {
            PlantModel::Rigid(p) => Plant::initial_dimension(p),
            PlantModel::Appendage(p) => Plant::initial_dimension(p),
            PlantModel::Linear(p) => p.initial_dimension(),
            PlantModel::Coded(p) => Plant::initial_dimension(p),
        }
    }

    fn is_the_papers(&self) -> bool {
        !matches!(self, PlantModel::Linear(_) | PlantModel::Coded(_))
    }

    fn reference_problem(&self) -> Option<String> {
        match self {
            PlantModel::Rigid(_) | PlantModel::Appendage(_) => None,
            PlantModel::Linear(p) => p.reference_problem(),
            PlantModel::Coded(p) => Plant::reference_problem(p),
        }
    }

    /// Every change of the paper, applied to the rigid body (an appendage replaces the body by
    /// the hub of [`FlexibleAppendage`], whose hub mass is the nominal 1); a linear plant's
    /// own changes (the mass, an entry of its matrices) applied to it.
    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        match self {
            PlantModel::Linear(p) => return Ok(p.perturbed(change)?.map(PlantModel::Linear)),
            PlantModel::Coded(p) => return Ok(Plant::perturbed(p, change)?.map(PlantModel::Coded)),
            PlantModel::Rigid(_) | PlantModel::Appendage(_) => {}
        }
        Ok(Some(match *change {
            Perturbation::Appendage { stiffness, mass } => {
                PlantModel::Appendage(FlexibleAppendage::new(mass, stiffness)?)
            }
            _ => match self {
                PlantModel::Rigid(p) => match Plant::perturbed(p, change)? {
                    Some(p) => PlantModel::Rigid(p),
                    None => return Ok(None),
                },
                PlantModel::Appendage(_) | PlantModel::Linear(_) | PlantModel::Coded(_) => {
                    return Ok(None)
                }
            },
        }))
    }

    fn matrix_entry(&self, matrix: Matrix, row: usize, column: usize) -> Option<f64> {
        match self {
            PlantModel::Linear(p) => p.matrix_entry(matrix, row, column),
            PlantModel::Rigid(_) | PlantModel::Appendage(_) | PlantModel::Coded(_) => None,
        }
    }
}

impl From<LinearPlant> for PlantModel {
    fn from(plant: LinearPlant) -> Self {
        PlantModel::Linear(plant)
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
