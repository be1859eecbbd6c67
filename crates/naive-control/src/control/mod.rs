//! Controllers: the thirteen control laws of the study, one file per family.
//!
//! Every law implements [`Controller`]: it owns its continuous states, maps the measurement to
//! a command `u` (before any actuator block and before the plant's unit saturation) and gives
//! its states' derivatives. The time-varying laws (minimum energy, trap door) also say when they
//! restart. The built-in laws are the rows of the registry ([`registry`]): each names its
//! type, constructor, parameter table, Table 1 properties, convention and groups. A law of the
//! user's own is any type implementing [`Controller`]; `engine::AnyController` holds either
//! kind for a study.

/// One copy of a law's lane kernel, `command` on `Lanes<L>`, under the attributes given. Every
/// copy stays out of line: inlined, it would be compiled again into every monomorphised step
/// loop, which multiplies the release build's time.
macro_rules! lane_kernel {
    ($(#[$attribute:meta])* fn $name:ident for $law:ty, $n:literal) => {
        $(#[$attribute])*
        #[inline(never)]
        fn $name<const L: usize>(
            law: &$law,
            xc: [$crate::base::Lanes<L>; $n],
            q1: $crate::base::Lanes<L>,
            q2: $crate::base::Lanes<L>,
        ) -> ($crate::base::Lanes<L>, [$crate::base::Lanes<L>; $n]) {
            law.command(xc, q1, q2)
        }
    };
}

/// `evaluate` and `evaluate_lanes` of a law with `N` states written once on
/// [`Real`](crate::base::Real), as `fn command<V: Real>(&self, xc: [V; N], q1: V, q2: V) ->
/// (V, [V; N])`: every call, one run or a batch's lanes, goes through `command` on lanes, and
/// on an x86-64 CPU with AVX2 and FMA through a copy of it compiled for them. Both copies give
/// the same bits: every operation is one IEEE operation per lane, fused multiply-adds
/// included (an instruction in one copy, the C library's exact `fma` in the other).
macro_rules! law_on_lanes {
    ($law:ty, $n:literal) => {
        #[inline(always)]
        fn evaluate(&self, tau: f64, xc: &[f64; $n], y: &Measurement<'_>) -> (f64, [f64; $n]) {
            self.evaluate_lanes(tau, &[*xc], &[*y])[0]
        }

        #[inline(always)]
        fn evaluate_lanes<const L: usize>(
            &self,
            tau: f64,
            xc: &[[f64; $n]; L],
            y: &[Measurement<'_>; L],
        ) -> [(f64, [f64; $n]); L] {
            use $crate::base::{measurement_lanes, per_lane_output, state_lanes};
            let (q1, q2) = measurement_lanes(y);
            let (u, rates) = self.evaluate_wide::<[f64; 2], L>(tau, &state_lanes(xc), &[q1, q2]);
            per_lane_output(u, rates)
        }

        #[inline(always)]
        fn evaluate_wide<Y: $crate::base::StateVector, const L: usize>(
            &self,
            _tau: f64,
            xc: &[$crate::base::Lanes<L>; $n],
            y: &Y::Wide<L>,
        ) -> ($crate::base::Lanes<L>, [$crate::base::Lanes<L>; $n]) {
            let outputs = Y::components(y);
            let q1 = $crate::base::output_lanes(outputs, 0);
            let q2 = $crate::base::output_lanes(outputs, 1);
            lane_kernel!(fn baseline for $law, $n);
            lane_kernel!(
                #[cfg(target_arch = "x86_64")]
                #[target_feature(enable = "avx2,fma")]
                fn with_fma for $law, $n
            );
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU has both features the copy is compiled for.
                return unsafe { with_fma(self, *xc, q1, q2) };
            }
            baseline(self, *xc, q1, q2)
        }
    };
}

mod adaptive;
mod homogeneous;
mod integral;
mod linear;
mod lqg;
mod lqg_integral;
mod minimum_energy;
mod minimum_time;
mod oddness;
mod properties;
pub mod registry;
pub mod riccati;
mod saturation;
mod sliding_mode;
mod state_space;
mod trap_door;
mod universal;

pub use adaptive::DirectAdaptive;
pub use homogeneous::Homogeneous;
pub use integral::{DirectAdaptiveIntegral, Pid, TripleHomogeneous, TripleSaturation};
pub use linear::Pd;
pub use lqg::Lqg;
pub use lqg_integral::LqgIntegral;
pub use minimum_energy::{MinimumEnergyClosedLoop, MinimumEnergyOpenLoop};
pub use minimum_time::MinimumTime;
pub use oddness::{check_oddness, oddness_points, ODDNESS_POINTS};
pub use saturation::NestedSaturation;
pub use sliding_mode::{ContinuousSlidingMode, DiscontinuousSlidingMode};
pub use state_space::{StateSpace, StateSpaceMatrices, MAX_ORDER as MAX_STATE_SPACE_ORDER};
pub use trap_door::TrapDoor;
pub use universal::Universal;

pub use properties::{Continuity, LawKind, Linearity, Measurements, Properties, SettlingBehaviour};
pub use registry::{ControllerId, Group, LawInfo, LawSink};

pub(crate) use crate::base::all_within;
use crate::base::Lanes;
pub use crate::base::{sat, sign, signed_power, Measurement, Sensing, StateVector};
use crate::params::ParamSpec;

/// A law's evaluation `per_lane` on lanes held one by one, given the lanes held component by
/// component (`xc`, and the measured outputs `y`), as the stepper keeps them: the lanes
/// split out, evaluated, and the commands and rates put back side by side.
#[inline(always)]
pub fn through_lanes<S: StateVector, Y: StateVector, const L: usize>(
    xc: &S::Wide<L>,
    y: &Y::Wide<L>,
    per_lane: impl FnOnce(&[S; L], &[Measurement<'_>; L]) -> [(f64, S); L],
) -> (Lanes<L>, S::Wide<L>) {
    let mut states = [S::zero(); L];
    let mut outputs = [Y::zero(); L];
    for l in 0..L {
        states[l] = S::lane(xc, l);
        outputs[l] = Y::lane(y, l);
    }
    let mut measured = [Measurement::new(&[]); L];
    for (m, outputs) in measured.iter_mut().zip(&outputs) {
        *m = Measurement::new(outputs.as_slice());
    }
    let out = per_lane(&states, &measured);
    let mut command = Lanes([0.0; L]);
    let mut rates = S::wide_zero::<L>();
    for (l, (u, rate)) in out.iter().enumerate() {
        command.0[l] = *u;
        S::set_lane(&mut rates, l, rate);
    }
    (command, rates)
}

/// A control law with its own states.
///
/// A law states what it measures, its states at the start, and its command with the states'
/// rates; everything else has a default. Wrapped in a [`LawDefinition`](crate::engine::LawDefinition),
/// it runs in every study, on any plant.
///
/// ```
/// use naive_control::control::{Controller, Measurement};
/// use naive_control::engine::LawDefinition;
/// use naive_control::experiment::{Condition, Runner};
/// use naive_control::sim::SimConfig;
///
/// /// `u = −(q1 + 2·q2) − z/10`, `z' = q1`: a PD law with an integral state.
/// #[derive(Debug, Clone)]
/// struct PdIntegral;
///
/// impl Controller for PdIntegral {
///     type State = [f64; 1];
///     fn evaluate(&self, _tau: f64, z: &[f64; 1], y: &Measurement) -> (f64, [f64; 1]) {
///         (-(y.q1() + 2.0 * y.q2()) - 0.1 * z[0], [y.q1()])
///     }
/// }
///
/// let law = LawDefinition::fixed("pd-integral", PdIntegral)?.build_nominal()?;
/// let config = SimConfig::new(1e-2, 120.0)?;
/// let run = Runner::condition(&Condition::nominal(), &law, &config).run([5.0, 0.0]);
/// assert!(run.ast().is_some(), "settles from (5, 0)");
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
pub trait Controller: Clone + Send + Sync {
    /// The controller's continuous states (`[f64; 0]` for static laws).
    type State: StateVector;

    /// What the law measures (default: the full state).
    fn sensing(&self) -> Sensing {
        Sensing::FullState
    }

    /// The controller's states at `t = 0` given the first measurement (default: zero).
    fn initial_state(&self, _y: &Measurement<'_>) -> Self::State {
        Self::State::zero()
    }

    /// The command `u` and `dxc/dt` at cycle time `tau` (time since the last restart, or since
    /// `t = 0` for laws that never restart). The states are driven by this command, never by the
    /// actuator's output.
    fn evaluate(&self, tau: f64, xc: &Self::State, y: &Measurement<'_>) -> (f64, Self::State);

    /// [`Controller::evaluate`] for `L` runs side by side at the same cycle time: the stepper
    /// calls this once per RK4 stage for a batch, so that a law in straight-line code is
    /// evaluated for every lane by the same vector instructions. A stopped run's lane is
    /// evaluated too (on whatever it holds) and its result ignored. Each lane must get exactly
    /// what `evaluate` gives it alone.
    #[inline(always)]
    fn evaluate_lanes<const L: usize>(
        &self,
        tau: f64,
        xc: &[Self::State; L],
        y: &[Measurement<'_>; L],
    ) -> [(f64, Self::State); L] {
        // A plain loop, not `array::from_fn`, whose closure is not always inlined (and so not
        // vectorised, nor compiled for the caller's instruction set).
        let mut out = [(0.0, Self::State::zero()); L];
        for l in 0..L {
            out[l] = self.evaluate(tau, &xc[l], &y[l]);
        }
        out
    }

    /// [`Controller::evaluate_lanes`] with the lanes' states held component by component, as the
    /// stepper keeps them, and the measured outputs `y` the same way (one lane of values per
    /// output of the plant, `Y` the plant's output type): returns the commands and the states'
    /// rates, the same way round. The default goes through `evaluate_lanes`; a law written on
    /// lanes takes its states as they are.
    #[inline(always)]
    fn evaluate_wide<Y: StateVector, const L: usize>(
        &self,
        tau: f64,
        xc: &<Self::State as StateVector>::Wide<L>,
        y: &Y::Wide<L>,
    ) -> (Lanes<L>, <Self::State as StateVector>::Wide<L>) {
        // What `through_lanes` does, written out: through its closure the laws' evaluation is
        // not always inlined into the step loop, which makes their sweeps a quarter slower.
        let mut states = [Self::State::zero(); L];
        let mut outputs = [Y::zero(); L];
        for l in 0..L {
            states[l] = Self::State::lane(xc, l);
            outputs[l] = Y::lane(y, l);
        }
        let mut measured = [Measurement::new(&[]); L];
        for (m, outputs) in measured.iter_mut().zip(&outputs) {
            *m = Measurement::new(outputs.as_slice());
        }
        let out = self.evaluate_lanes(tau, &states, &measured);
        let mut command = Lanes([0.0; L]);
        let mut rates = Self::State::wide_zero::<L>();
        for (l, (u, rate)) in out.iter().enumerate() {
            command.0[l] = *u;
            Self::State::set_lane(&mut rates, l, rate);
        }
        (command, rates)
    }

    /// [`Controller::evaluate_wide`] told which lanes' runs are still going (`running`): a
    /// stopped run's results are ignored, so a law whose evaluation is costly (one that calls
    /// into another language) may skip its lane. The default evaluates every lane.
    #[inline(always)]
    fn evaluate_running<Y: StateVector, const L: usize>(
        &self,
        tau: f64,
        xc: &<Self::State as StateVector>::Wide<L>,
        y: &Y::Wide<L>,
        running: &[bool; L],
    ) -> (Lanes<L>, <Self::State as StateVector>::Wide<L>) {
        let _ = running;
        self.evaluate_wide::<Y, L>(tau, xc, y)
    }

    /// The period of the restarts, for the laws with a chosen settling time.
    fn restart_period(&self) -> Option<f64> {
        None
    }

    /// The states at a restart, from the states `xc` just before it and the measurement at
    /// that instant (default: the initial states for `y`).
    fn restart(&self, _xc: &Self::State, y: &Measurement<'_>) -> Self::State {
        self.initial_state(y)
    }

    /// Whether the law, with its states `xc`, is at rest near the origin: with the body within
    /// `bound` of the origin it will keep it there. Used by the early-stop rule of
    /// [`crate::sim::SimConfig::early_stop`]; laws whose states can hold energy or whose gain
    /// can turn destabilising say so here.
    fn is_quiescent(&self, _xc: &Self::State, _bound: f64) -> bool {
        true
    }

    /// Whether the law is odd, exactly: negating the measurement and the law's states negates
    /// the command and the states' rates, bit for bit, and `initial_state` and `restart`
    /// commute with negation (default: `false`). Round-to-nearest is symmetric, so a law built
    /// from sums, products, saturations, `sign`, and functions of `|x|` times `sign(x)` is odd.
    /// An odd law on an odd plant (see [`crate::plant::Plant::is_odd`]) makes the run from
    /// `−x0` the mirror image of the run from `x0`, which studies then need not simulate
    /// (tested for every law and condition).
    fn is_odd(&self) -> bool {
        false
    }

    /// The magnitude of the fastest mode of the law's own dynamics, rad/s: the largest
    /// `|λ|` of the matrices its states move by (default: `None`, not known in advance). A
    /// study refuses a step that does not resolve it, `|λ|·dt >`
    /// [`MAX_RATE_STEP`](crate::plant::MAX_RATE_STEP), as it refuses a plant's (conventions
    /// §1.9): RK4 beyond it reports the integrator's instability as the law's. A law with no
    /// states has none (`Some(0.0)` or `None` alike).
    fn fastest_rate(&self) -> Option<f64> {
        None
    }

    /// The law's states' dynamics when they are linear, `dxc/dt = A xc + B y`, `y` the
    /// first `B.ncols()` components of the measurement as the law reads it (default: `None`,
    /// not linear or not known to be). A sampled controller advances linear states by their
    /// exact zero-order-hold discretisation, any others by RK4 over the period (conventions
    /// §3.11). `A` is `State::DIM` square.
    fn linear_dynamics(&self) -> Option<LinearDynamics> {
        None
    }

    /// The sample period of a discrete-time law, s (default: `None`, a continuous-time law).
    /// A discrete-time law always runs sampled at its period (conventions §3.11); a
    /// condition's `sample_period` must then be the same.
    fn discrete_period(&self) -> Option<f64> {
        None
    }

    /// A discrete-time law's difference equation `xc_{k+1} = A xc_k + B y_k`, `A` and `B`
    /// as [`LinearDynamics`] holds them (default: `None`). Its command is `evaluate`'s, at
    /// the sample; its `evaluate` rates are not used.
    fn difference_equation(&self) -> Option<LinearDynamics> {
        None
    }
}

/// The linear dynamics `dxc/dt = A xc + B y` of a law's states (see
/// [`Controller::linear_dynamics`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearDynamics {
    /// `A`, one row and one column per state
    pub a: nalgebra::DMatrix<f64>,
    /// `B`, one row per state and one column per measured output it reads
    pub b: nalgebra::DMatrix<f64>,
}

/// The largest `|λ|` of the Jacobian of `law`'s state rates in its own states, rad/s, at its
/// initial state for a run whose plant's outputs start at `outputs` (`(q1, q2)` of the body
/// on the paper's plants; `0` for a law without states; `None` where it cannot be computed).
/// Central differences of relative size 1e-6: the rate at which the law's states move at the
/// start of a run, for a law whose [`Controller::fastest_rate`] is not known in advance.
pub fn starting_rate<C: Controller>(law: &C, outputs: &[f64]) -> Option<f64> {
    let n = C::State::DIM;
    if n == 0 {
        return Some(0.0);
    }
    // a position-only law's sensor hands over every output after the first as NaN
    let outputs: Vec<f64> = match law.sensing() {
        Sensing::Position => outputs
            .iter()
            .enumerate()
            .map(|(k, &v)| if k == 0 { v } else { f64::NAN })
            .collect(),
        Sensing::FullState | Sensing::Outputs(_) => outputs.to_vec(),
    };
    let y = Measurement::new(&outputs);
    let start = law.initial_state(&y);
    let mut jacobian = nalgebra::DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let h = 1e-6 * start.as_slice()[j].abs().max(1.0);
        let moved = |delta: f64| {
            let mut x = start.as_slice().to_vec();
            x[j] += delta;
            law.evaluate(0.0, &C::State::from_slice(&x), &y).1
        };
        let (up, down) = (moved(h), moved(-h));
        for i in 0..n {
            jacobian[(i, j)] = (up.as_slice()[i] - down.as_slice()[i]) / (2.0 * h);
        }
    }
    fastest_mode(&jacobian)
}

/// The largest `|λ|` over the eigenvalues of the square matrix `m`: the fastest mode of
/// `x' = m x`, rad/s (`0` for an empty matrix; infinite beyond the largest float). `None`
/// when an entry is not finite or the eigenvalue iteration does not converge in a bounded
/// number of sweeps, so that no input makes it run long. The matrix is scaled by a power of two first (exact), so that entries
/// near the ends of the floating-point range neither overflow nor underflow on the way.
pub fn fastest_mode(m: &nalgebra::DMatrix<f64>) -> Option<f64> {
    if m.is_empty() {
        return Some(0.0);
    }
    if m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let largest = m.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    if largest == 0.0 {
        return Some(0.0);
    }
    let scale = 2.0_f64.powi((largest.log2().ceil() as i32).clamp(-1022, 1023));
    let schur = nalgebra::linalg::Schur::try_new(m / scale, f64::EPSILON, 10_000)?;
    let radius = schur
        .complex_eigenvalues()
        .iter()
        .fold(0.0_f64, |a, e| a.max(e.re.hypot(e.im)));
    // beyond the largest float, the mode is faster than any step resolves: infinite
    let rate = radius * scale;
    (!rate.is_nan()).then_some(rate)
}

/// The mass-model parameter shared by the laws that need the mass (conventions §2.2).
pub(crate) const MASS_MODEL: ParamSpec = ParamSpec::real(
    "m",
    1.0,
    crate::params::Interval::POSITIVE,
    "the controller's model of the mass (the nominal m = 1, whatever the true mass)",
);
