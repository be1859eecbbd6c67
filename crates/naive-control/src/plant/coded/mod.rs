//! A plant of one's own known only at run time: rates given as code (a class written in
//! Python, `x' = g(x, f / m)`, `y = C x`, conventions §1.10), or a [`Plant`] written in Rust
//! that a program knows by name (a command line with a plant registered).
//!
//! The plant is behind a pointer, called once per RK4 stage for every run side by side, and
//! once per step for the outputs and the settled states: dynamic dispatch, since the plant is
//! not known when the engine is compiled. The state is held in one size,
//! [`MAX_PLANT_STATES`]: each further size, or each further plant type, would compile every
//! law's step loops again, and the plant's own cost (a Python call, or lane-by-lane calls of a
//! Rust plant) outweighs the padding.

mod rates;
mod typed;

pub use rates::CodedDynamics;

use super::{Perturbation, Plant};
use crate::base::{Lanes, MAX_PLANT_STATES};
use crate::error::{ConfigError, Field};
use std::any::Any;
use std::sync::Arc;

/// The state of a coded plant: its `n` states first, the rest zero.
pub type CodedState = [f64; MAX_PLANT_STATES];

/// What the engine asks of a plant behind a pointer. States, rates, outputs and settled
/// states of several runs side by side (lanes) are laid out state by state: component `k` of
/// lane `l` at `[k * lanes + l]`, for the plant's `order` states, its outputs and its settled
/// states.
trait Dynamics: Send + Sync + std::fmt::Debug {
    /// How many states the plant uses (the rest of a [`CodedState`] stays zero).
    fn order(&self) -> usize;
    /// How many components an initial point has.
    fn initial_dimension(&self) -> usize;
    /// The state at the start of a run from `x0`, into `x` (zero beyond the order).
    fn initial_state(&self, x0: &[f64], x: &mut CodedState);
    /// The rates of the running lanes under the forces `force` (already divided by
    /// [`Dynamics::input_divisor`]); the other lanes' rates are not read.
    fn rates(&self, lanes: usize, x: &[f64], force: &[f64], running: &[bool], rates: &mut [f64]);
    /// What the force is divided by before the rates see it: the true mass of a plant that
    /// models the mass test so, else 1.
    fn input_divisor(&self) -> f64;
    /// The outputs of every lane.
    fn outputs(&self, lanes: usize, x: &[f64], y: &mut [f64]);
    /// How many outputs.
    fn output_count(&self) -> usize;
    /// The settled states of every lane.
    fn settled(&self, lanes: usize, x: &[f64], s: &mut [f64]);
    /// How many settled states.
    fn settled_count(&self) -> usize;
    /// The states settling is judged on, where they are a choice of the plant's states.
    fn settle(&self) -> Option<&[usize]>;
    /// See [`Plant::is_odd`].
    fn is_odd(&self) -> bool;
    /// See [`Plant::fastest_rate`].
    fn fastest_rate(&self) -> f64;
    /// See [`Plant::holds_rest`].
    fn holds_rest(&self) -> bool;
    /// See [`Plant::control_authority`].
    fn control_authority(&self) -> Option<f64>;
    /// See [`Plant::reference_problem`].
    fn reference_problem(&self) -> Option<String>;
    /// See [`Plant::is_the_papers`].
    fn is_the_papers(&self) -> bool;
    /// See [`Plant::perturbed`].
    fn perturbed(&self, change: &Perturbation) -> Result<Option<CodedPlant>, ConfigError>;
    /// Whether `other` is the same plant, when it is not the same pointer.
    fn same(&self, other: &dyn Dynamics) -> bool;
    /// For [`Dynamics::same`].
    fn as_any(&self) -> &dyn Any;
}

/// A plant of one's own known only at run time, behind a pointer: given as code
/// ([`CodedPlant::new`]: its rates, with linear outputs `y = C x`; the mass test divides its
/// input by the true mass, as `B / m` does on a linear plant), or a [`Plant`] written in Rust
/// ([`CodedPlant::of`]: every method the plant's own).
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
    dynamics: Arc<dyn Dynamics>,
}

impl PartialEq for CodedPlant {
    /// The same plant: the same pointer, or code of the same rates, shape and mass.
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.dynamics, &other.dynamics) || self.dynamics.same(&*other.dynamics)
    }
}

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
        rates::Rates::new(dynamics, order, c, settle, odd, fastest).map(CodedPlant::from_dynamics)
    }

    /// The Rust plant `plant` behind the pointer: its rates, outputs, settled states, changes
    /// and facts are its own methods', called lane by lane, so a run gives the bits the plant
    /// gives as its own type (see [`Plant::derivative_lanes`]). Its state, outputs and settled
    /// states must fit a [`CodedState`] (at most [`MAX_PLANT_STATES`] components each).
    ///
    /// ```
    /// use naive_control::control::ControllerId;
    /// use naive_control::experiment::{Runner, Study};
    /// use naive_control::plant::{CodedPlant, DoubleIntegrator, PlantModel};
    /// use naive_control::sim::SimConfig;
    ///
    /// let config = SimConfig::new(1e-2, 60.0)?;
    /// let pd = vec![ControllerId::Pd.build_nominal()?];
    /// let behind = PlantModel::Coded(CodedPlant::of(DoubleIntegrator::nominal())?);
    /// let by_pointer = Runner::new(&Study::nominal_on(behind, pd.clone(), config)).run();
    /// let by_type = Runner::new(&Study::nominal(pd, config)).run();
    /// assert_eq!(by_pointer.controllers[0].points[0].nast, by_type.controllers[0].points[0].nast);
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn of<P: Plant + std::fmt::Debug + 'static>(plant: P) -> Result<Self, ConfigError> {
        if let Some(problem) = typed::shape_problem(&plant) {
            return Err(ConfigError::Malformed {
                what: Field::named("plant"),
                text: std::any::type_name::<P>().to_string(),
                reason: problem,
            });
        }
        Ok(CodedPlant::from_dynamics(typed::Typed(plant)))
    }

    fn from_dynamics(dynamics: impl Dynamics + 'static) -> Self {
        CodedPlant {
            dynamics: Arc::new(dynamics),
        }
    }

    /// The plant's order `n`.
    pub fn order(&self) -> usize {
        self.dynamics.order()
    }

    /// The states settling is judged on (from 0), for a plant given as code
    /// ([`CodedPlant::new`]); `None` for a Rust plant, whose [`Plant::settled`] says.
    pub fn settle(&self) -> Option<&[usize]> {
        self.dynamics.settle()
    }

    /// The rates of the running lanes into `out`, the force divided by the input divisor; a
    /// lane not running stays where it is (rate zero), and so do the states beyond the order.
    #[inline(always)]
    fn rates_into<const L: usize>(
        &self,
        x: &[Lanes<L>; MAX_PLANT_STATES],
        force: Lanes<L>,
        running: &[bool; L],
        out: &mut [Lanes<L>; MAX_PLANT_STATES],
    ) {
        let order = self.dynamics.order();
        let states = flat(x, order);
        let mut f = force.0;
        let divisor = self.dynamics.input_divisor();
        for value in f.iter_mut() {
            *value /= divisor;
        }
        let mut rates = [[0.0; L]; MAX_PLANT_STATES];
        self.dynamics.rates(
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

/// The first `order` components of the lanes `x`, state by state.
#[inline(always)]
fn flat<const L: usize>(
    x: &[Lanes<L>; MAX_PLANT_STATES],
    order: usize,
) -> [[f64; L]; MAX_PLANT_STATES] {
    let mut states = [[0.0; L]; MAX_PLANT_STATES];
    for (state, lanes) in states.iter_mut().zip(x).take(order) {
        *state = lanes.0;
    }
    states
}

/// `values` laid out state by state, its first `count` components, the rest `fill`.
#[inline(always)]
fn lanes_of<const L: usize>(
    values: &[[f64; L]; MAX_PLANT_STATES],
    count: usize,
    fill: f64,
) -> [Lanes<L>; MAX_PLANT_STATES] {
    let mut out = [Lanes([fill; L]); MAX_PLANT_STATES];
    for (lanes, value) in out.iter_mut().zip(values).take(count) {
        lanes.0 = *value;
    }
    out
}

impl Plant for CodedPlant {
    type State = CodedState;
    type Output = CodedState;
    type Settled = CodedState;

    fn initial_state(&self, x0: &[f64]) -> CodedState {
        let mut x = [0.0; MAX_PLANT_STATES];
        self.dynamics.initial_state(x0, &mut x);
        x
    }

    fn initial_dimension(&self) -> usize {
        self.dynamics.initial_dimension()
    }

    /// The plant's order `n`: its rates and outputs read no state beyond it.
    fn state_width(&self) -> usize {
        self.dynamics.order()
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

    /// One call of the plant for the lanes, the running ones computed.
    fn derivative_lanes_into<const L: usize>(
        &self,
        x: &[Lanes<L>; MAX_PLANT_STATES],
        force: Lanes<L>,
        running: &[bool; L],
        out: &mut [Lanes<L>; MAX_PLANT_STATES],
    ) {
        self.rates_into(x, force, running, out);
    }

    /// The plant's outputs, and NaN for the outputs it does not have, as a linear plant's.
    fn outputs(&self, x: &CodedState) -> CodedState {
        self.outputs_lanes(&x.map(|v| Lanes([v]))).map(|y| y.0[0])
    }

    /// One call of the plant for the lanes.
    fn outputs_lanes<const L: usize>(
        &self,
        x: &[Lanes<L>; MAX_PLANT_STATES],
    ) -> [Lanes<L>; MAX_PLANT_STATES] {
        let order = self.dynamics.order();
        let count = self.dynamics.output_count();
        let states = flat(x, order);
        let mut y = [[0.0; L]; MAX_PLANT_STATES];
        self.dynamics.outputs(
            L,
            &states.as_flattened()[..order * L],
            &mut y.as_flattened_mut()[..count * L],
        );
        lanes_of(&y, count, f64::NAN)
    }

    fn output_count(&self) -> usize {
        self.dynamics.output_count()
    }

    /// The settled states, zero beyond the plant's.
    fn settled(&self, x: &CodedState) -> CodedState {
        self.settled_lanes(&x.map(|v| Lanes([v]))).map(|s| s.0[0])
    }

    /// One call of the plant for the lanes.
    fn settled_lanes<const L: usize>(
        &self,
        x: &[Lanes<L>; MAX_PLANT_STATES],
    ) -> [Lanes<L>; MAX_PLANT_STATES] {
        let order = self.dynamics.order();
        let count = self.dynamics.settled_count();
        let states = flat(x, order);
        let mut s = [[0.0; L]; MAX_PLANT_STATES];
        self.dynamics.settled(
            L,
            &states.as_flattened()[..order * L],
            &mut s.as_flattened_mut()[..count * L],
        );
        lanes_of(&s, count, 0.0)
    }

    fn reference_problem(&self) -> Option<String> {
        self.dynamics.reference_problem()
    }

    fn is_odd(&self) -> bool {
        self.dynamics.is_odd()
    }

    fn fastest_rate(&self) -> f64 {
        self.dynamics.fastest_rate()
    }

    fn holds_rest(&self) -> bool {
        self.dynamics.holds_rest()
    }

    fn control_authority(&self) -> Option<f64> {
        self.dynamics.control_authority()
    }

    fn is_the_papers(&self) -> bool {
        self.dynamics.is_the_papers()
    }

    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        self.dynamics.perturbed(change)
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

    /// `q1' = q2`, `q2' = (f − Fc·tanh(q2/vs))/m`: a Rust plant with its own mass test.
    #[derive(Debug, Clone, Copy)]
    struct Friction {
        mass: f64,
    }

    impl Plant for Friction {
        type State = [f64; 2];
        type Output = [f64; 2];
        type Settled = [f64; 2];
        fn initial_state(&self, x0: &[f64]) -> [f64; 2] {
            crate::plant::initial_components(x0)
        }
        fn derivative(&self, x: &[f64; 2], force: f64) -> [f64; 2] {
            [x[1], (force - 0.2 * (x[1] / 0.01).tanh()) / self.mass]
        }
        fn outputs(&self, x: &[f64; 2]) -> [f64; 2] {
            *x
        }
        fn settled(&self, x: &[f64; 2]) -> [f64; 2] {
            *x
        }
        fn is_odd(&self) -> bool {
            true
        }
        fn fastest_rate(&self) -> f64 {
            0.2 / (0.01 * self.mass)
        }
        fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
            Ok(match *change {
                Perturbation::Mass(mass) => Some(Friction { mass }),
                _ => None,
            })
        }
    }

    #[test]
    fn a_rust_plant_behind_the_pointer_gives_the_bits_of_its_own_type() {
        use crate::control::{ControllerId, Homogeneous, Pd};
        use crate::experiment::suite::{Grid, SignalOptions, TestId};
        use crate::experiment::Runner;
        use crate::plant::PlantModel;
        use crate::sim::SimConfig;
        let plant = Friction { mass: 1.0 };
        let config = SimConfig::new(1e-2, 40.0).unwrap();
        let typed = vec![
            ControllerId::Pd.build_nominal_as::<Pd, Friction>().unwrap(),
            ControllerId::Homogeneous
                .build_nominal_as::<Homogeneous, Friction>()
                .unwrap(),
        ];
        let erased = vec![
            ControllerId::Pd.build_nominal().unwrap(),
            ControllerId::Homogeneous.build_nominal().unwrap(),
        ];
        let behind = PlantModel::Coded(CodedPlant::of(plant).unwrap());
        let signals = SignalOptions::default();
        let mut settled = 0;
        for (test, values) in [(TestId::Mass, &[0.5, 2.0][..]), (TestId::Delay, &[0.2][..])] {
            let grid = Grid {
                values: Some(values),
                m0: None,
            };
            let of_type = test
                .study(typed.clone())
                .on(plant)
                .config(config)
                .grid(grid)
                .signals(&signals)
                .build()
                .unwrap();
            let of_pointer = test
                .study(erased.clone())
                .on(behind.clone())
                .config(config)
                .grid(grid)
                .signals(&signals)
                .build()
                .unwrap();
            let of_type = Runner::new(&of_type).run();
            let of_pointer = Runner::new(&of_pointer).run();
            settled += of_type
                .controllers
                .iter()
                .flat_map(|c| &c.points)
                .map(|p| p.settled)
                .sum::<usize>();
            assert_eq!(
                serde_json::to_string(&of_type.controllers).unwrap(),
                serde_json::to_string(&of_pointer.controllers).unwrap(),
                "{test}"
            );
        }
        // the comparison is of runs that settle, not only of failures
        assert!(settled > 20, "{settled}");
    }

    #[test]
    fn a_rust_plant_too_large_for_the_pointer_is_refused() {
        #[derive(Debug, Clone, Copy)]
        struct Wide;
        impl Plant for Wide {
            type State = [f64; 17];
            type Output = [f64; 1];
            type Settled = [f64; 1];
            fn initial_state(&self, x0: &[f64]) -> [f64; 17] {
                crate::plant::initial_components(x0)
            }
            fn derivative(&self, _x: &[f64; 17], _force: f64) -> [f64; 17] {
                [0.0; 17]
            }
            fn outputs(&self, x: &[f64; 17]) -> [f64; 1] {
                [x[0]]
            }
            fn settled(&self, x: &[f64; 17]) -> [f64; 1] {
                [x[0]]
            }
        }
        let error = CodedPlant::of(Wide).unwrap_err().to_string();
        assert!(error.contains("its state has 17 components"), "{error}");
        let plant = CodedPlant::of(Friction { mass: 2.0 }).unwrap();
        assert_eq!(plant.settle(), None);
        assert_eq!(plant.order(), 2);
        let heavy = plant.perturbed(&Perturbation::Mass(4.0)).unwrap().unwrap();
        let x = heavy.initial_state(&[0.0, 1.0]);
        let rate = heavy.derivative(&x, 1.0);
        assert_eq!(rate[1], (1.0 - 0.2 * 100f64.tanh()) / 4.0);
        assert!(plant
            .perturbed(&Perturbation::RealPoles(1.0))
            .unwrap()
            .is_none());
    }
}
