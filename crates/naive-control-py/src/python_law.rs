//! Controllers written in Python: an object with `evaluate(tau, xc, y) -> (u, dxc)` and a
//! state count, run through the same studies as the built-in laws.
//!
//! The law is a [`Controller`] whose `evaluate` takes the GIL and calls the object (once per
//! RK4 stage for all the runs side by side, so the GIL is taken once per stage, not once per
//! run). Its states are the object's, plus two hidden ones that hold the run's first
//! measurement, with zero rate: an exception can then name its run. The first exception is
//! kept, every later evaluation returns NaN (so every run of the study diverges at once and it
//! ends quickly), and the study's caller raises it ([`FailureSlot::take`]). An interrupt
//! ([`crate::interrupt::interrupt_requested`]) also returns NaN, so Ctrl-C needs no batch of
//! runs to finish.
//!
//! A law with a [`Record`] is evaluated from it, without Python, once the record has given the
//! bits `evaluate` gives at the points of [`check_points`].

use crate::convert::bad_input;
use crate::interrupt::interrupt_requested;
use crate::record::Record;
use naive_control::base::{Lanes, StateVector};
use naive_control::control::{through_lanes, Controller, Measurement, Sensing};
use naive_control::engine::LawDefinition;
use pyo3::exceptions::PyValueError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyList, PyTuple};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

/// The most states a Python law may have.
pub const MAX_PYTHON_STATES: usize = 6;

/// The hidden states: the run's first measurement `(q1, q2)`.
const HIDDEN: usize = 2;

/// An exception, and the lane (of the runs side by side) whose call raised it.
pub(crate) type LaneError = (PyErr, usize);

/// The first exception a Python law raised, and where.
pub struct Failure {
    /// the exception
    pub error: PyErr,
    /// the cycle time of the evaluation that raised it, s
    pub tau: f64,
    /// the first measurement of its run
    pub first_measurement: [f64; 2],
}

/// The failure slot a law's (or a plant's, `F` its failure) copies share.
pub struct FailureSlot<F = Failure> {
    failed: AtomicBool,
    failure: Mutex<Option<F>>,
}

impl<F> Default for FailureSlot<F> {
    fn default() -> Self {
        FailureSlot {
            failed: AtomicBool::new(false),
            failure: Mutex::new(None),
        }
    }
}

impl<F> FailureSlot<F> {
    /// Keep `failure` unless one is kept already.
    pub(crate) fn record(&self, failure: F) {
        let mut slot = self.failure.lock().unwrap_or_else(PoisonError::into_inner);
        if slot.is_none() {
            *slot = Some(failure);
        }
        self.failed.store(true, Ordering::Relaxed);
    }

    pub(crate) fn has_failed(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }

    /// The failure, if any, leaving the slot empty for the next study.
    pub fn take(&self) -> Option<F> {
        self.failed.store(false, Ordering::Relaxed);
        self.failure
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
    }
}

/// A Python object as a law with `N − 2` states of its own (`N` one of the sizes the engine
/// is compiled for).
#[derive(Clone)]
pub struct PythonLaw<const N: usize> {
    object: Arc<Py<PyAny>>,
    states: usize,
    sensing: Sensing,
    /// declared by the object: `evaluate(τ, −xc, −y) = −evaluate(τ, xc, y)` exactly
    odd: bool,
    failures: Arc<FailureSlot>,
    /// what `evaluate` computes, recorded: evaluated instead of calling Python
    record: Option<Arc<Record>>,
}

impl<const N: usize> PythonLaw<N> {
    /// The `running` lanes' `(u, dxc)` from one call into Python (the others get zeros); an
    /// error says which lane raised it.
    fn call_lanes<const L: usize>(
        &self,
        py: Python<'_>,
        tau: f64,
        xc: &[[f64; N]; L],
        y: &[Measurement<'_>; L],
        running: &[bool; L],
    ) -> Result<[(f64, [f64; N]); L], LaneError> {
        let whole = |error: PyErr| (error, 0);
        let helper = lanes_helper(py).map_err(whole)?;
        let states = PyList::empty(py);
        let measured = PyList::empty(py);
        // the lanes passed, in order: the helper's answers and errors count among them
        let mut passed = [0; L];
        let mut count = 0;
        for l in (0..L).filter(|&l| running[l]) {
            passed[count] = l;
            count += 1;
            states
                .append(PyTuple::new(py, &xc[l][..self.states]).map_err(whole)?)
                .map_err(whole)?;
            let lane = match self.sensing {
                Sensing::Position => PyTuple::new(py, [y[l].q1()]),
                Sensing::FullState | Sensing::Outputs(_) => {
                    PyTuple::new(py, [y[l].q1(), y[l].q2()])
                }
            };
            measured.append(lane.map_err(whole)?).map_err(whole)?;
        }
        let mut out = [(0.0, [0.0; N]); L];
        if count == 0 {
            return Ok(out);
        }
        let evaluate = self
            .object
            .bind(py)
            .getattr(intern!(py, "evaluate"))
            .map_err(whole)?;
        let answers = helper
            .call1((evaluate, tau, states, measured))
            .map_err(|error| raising_lane(py, error, &passed[..count]))?;
        let answers = answers.cast_into::<PyList>().map_err(|e| whole(e.into()))?;
        for (k, answer) in answers.iter().enumerate().take(count) {
            let l = passed[k];
            out[l] = self.answer(&answer).map_err(|e| (e, l))?;
        }
        Ok(out)
    }

    /// `(u, dxc)` from what `evaluate` returned.
    fn answer(&self, answer: &Bound<'_, PyAny>) -> PyResult<(f64, [f64; N])> {
        let (u, rates): (f64, Bound<'_, PyAny>) = answer.extract().map_err(|_| {
            PyValueError::new_err(format!(
                "evaluate must return (u, dxc): a number and {} rates, not {}",
                self.states,
                answer
                    .repr()
                    .map_or_else(|_| "this".to_string(), |r| r.to_string())
            ))
        })?;
        let mut rate_of = [0.0; N];
        let mut count = 0;
        for rate in rates.try_iter()? {
            if count < self.states {
                rate_of[count] = rate?.extract::<f64>()?;
            }
            count += 1;
        }
        if count != self.states {
            return Err(PyValueError::new_err(format!(
                "evaluate returned {count} state rates; the controller has {} states",
                self.states
            )));
        }
        let mut rates = [0.0; N];
        rates[..self.states].copy_from_slice(&rate_of[..self.states]);
        Ok((u, rates))
    }
}

impl<const N: usize> Controller for PythonLaw<N> {
    /// The object's states, then the run's first measurement.
    type State = [f64; N];

    fn sensing(&self) -> Sensing {
        self.sensing
    }

    /// As the object declares: an odd law's mirror-image runs are not simulated (see the
    /// trait). The hidden states, the first measurement, are odd with it.
    fn is_odd(&self) -> bool {
        self.odd
    }

    /// None to resolve for a law without states of its own: the hidden states do not move.
    /// How fast an object's own states move is not known in advance (`None`), so the start of
    /// its first run is checked instead.
    fn fastest_rate(&self) -> Option<f64> {
        (self.states == 0).then_some(0.0)
    }

    /// Zero states of its own; the first measurement kept in the hidden ones (a position-only
    /// law's velocity, which it does not see, as 0).
    fn initial_state(&self, y: &Measurement) -> [f64; N] {
        let mut state = [0.0; N];
        state[N - 2] = y.q1();
        state[N - 1] = if y.q2().is_finite() { y.q2() } else { 0.0 };
        state
    }

    /// One run: the runs side by side, one of them.
    fn evaluate(&self, tau: f64, xc: &[f64; N], y: &Measurement) -> (f64, [f64; N]) {
        let [one] = self.evaluate_lanes(tau, &[*xc], &[*y]);
        one
    }

    /// Every lane, as [`PythonLaw::evaluate_where`] evaluates the running ones.
    fn evaluate_lanes<const L: usize>(
        &self,
        tau: f64,
        xc: &[[f64; N]; L],
        y: &[Measurement<'_>; L],
    ) -> [(f64, [f64; N]); L] {
        self.evaluate_where(tau, xc, y, &[true; L])
    }

    /// The running lanes only: the others' results are ignored, and each costs a call into
    /// Python.
    fn evaluate_running<Y: StateVector, const L: usize>(
        &self,
        tau: f64,
        xc: &[Lanes<L>; N],
        y: &Y::Wide<L>,
        running: &[bool; L],
    ) -> (Lanes<L>, [Lanes<L>; N]) {
        through_lanes::<[f64; N], Y, L>(xc, y, |states, y| {
            self.evaluate_where(tau, states, y, running)
        })
    }

    /// Its own states within `bound` (the hidden ones are constants).
    fn is_quiescent(&self, xc: &[f64; N], bound: f64) -> bool {
        xc[..self.states].iter().all(|x| x.abs() <= bound)
    }
}

impl<const N: usize> PythonLaw<N> {
    /// The `running` lanes (the others get zeros) from the record, or under one hold of the
    /// GIL in one call of Python's `naive_control._evaluate_lanes`: a thread with no Python
    /// frame of its own allocates and frees the interpreter's frame stack on every call into
    /// Python, once per stage this way rather than once per run.
    fn evaluate_where<const L: usize>(
        &self,
        tau: f64,
        xc: &[[f64; N]; L],
        y: &[Measurement<'_>; L],
        running: &[bool; L],
    ) -> [(f64, [f64; N]); L] {
        let failed = [(f64::NAN, [f64::NAN; N]); L];
        if let Some(record) = &self.record {
            if interrupt_requested() {
                return failed;
            }
            return record.evaluate_lanes(tau, xc, y);
        }
        keep_thread_state();
        Python::attach(|py| {
            if self.failures.has_failed() || interrupt_requested() {
                return failed;
            }
            match self.call_lanes(py, tau, xc, y, running) {
                Ok(out) => out,
                Err((error, lane)) => {
                    self.failures.record(Failure {
                        error,
                        tau,
                        first_measurement: [xc[lane][N - 2], xc[lane][N - 1]],
                    });
                    failed
                }
            }
        })
    }
}

/// `error`, raised by the package's helper for the lanes `passed` (in order), and the lane
/// whose call raised it: the one the helper tagged it with, else the first.
pub(crate) fn raising_lane(py: Python<'_>, error: PyErr, passed: &[usize]) -> LaneError {
    let index = error
        .value(py)
        .getattr(intern!(py, "_naive_control_lane"))
        .and_then(|lane| lane.extract::<usize>())
        .unwrap_or(0);
    let lane = passed[index.min(passed.len().saturating_sub(1))];
    (error, lane)
}

thread_local! {
    /// Whether this thread's Python thread state is kept (see [`keep_thread_state`]).
    static KEPT: Cell<bool> = const { Cell::new(false) };
}

/// Give a thread that Python did not start (a worker of the engine's pool) a Python thread
/// state that lives as long as the thread. Without it, each hold of the GIL creates a thread
/// state and destroys it on release, and with it the interpreter's frame stack, mapped and
/// unmapped for every call into Python, which costs more than the call itself.
pub(crate) fn keep_thread_state() {
    KEPT.with(|kept| {
        if kept.get() {
            return;
        }
        // SAFETY: the interpreter is running (a law exists only inside a Python call), and a
        // thread without a thread state holds no GIL: `PyGILState_Ensure` creates the state
        // and takes the GIL, `PyEval_SaveThread` releases the GIL and keeps the state, whose
        // count of holds stays at one, so later releases never destroy it.
        unsafe {
            if pyo3::ffi::PyGILState_GetThisThreadState().is_null() {
                let _ = pyo3::ffi::PyGILState_Ensure();
                pyo3::ffi::PyEval_SaveThread();
            }
        }
        kept.set(true);
    });
}

/// `naive_control._evaluate_lanes`, looked up once.
fn lanes_helper(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static HELPER: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    package_function(py, &HELPER, intern!(py, "_evaluate_lanes"))
}

/// The package's function `name`, looked up once into `cell`.
pub(crate) fn package_function<'py>(
    py: Python<'py>,
    cell: &'static PyOnceLock<Py<PyAny>>,
    name: &Bound<'py, pyo3::types::PyString>,
) -> PyResult<&'py Bound<'py, PyAny>> {
    cell.get_or_try_init(py, || {
        Ok(py
            .import(intern!(py, "naive_control"))?
            .getattr(name)?
            .unbind())
    })
    .map(|helper| helper.bind(py))
}

/// The law `object` named `name`, with `states` states, measuring `sensing`, odd if `odd`,
/// evaluated from `record` if one is given: its definition and the failure slot its copies
/// share. A record is first checked against `evaluate` ([`check_points`]).
pub fn definition(
    py: Python<'_>,
    name: &str,
    object: Py<PyAny>,
    states: usize,
    sensing: Sensing,
    odd: bool,
    record: Option<Record>,
) -> PyResult<(LawDefinition, Arc<FailureSlot>)> {
    fn checked<const N: usize>(
        py: Python<'_>,
        name: &str,
        law: PythonLaw<N>,
    ) -> PyResult<LawDefinition> {
        law.check_record(py, name)?;
        LawDefinition::fixed(name, law).map_err(bad_input)
    }
    let failures = Arc::new(FailureSlot::default());
    let object = Arc::new(object);
    let shared = Arc::clone(&failures);
    let record = record.map(Arc::new);
    let definition = match states + HIDDEN {
        0..=2 => checked(
            py,
            name,
            PythonLaw::<2> {
                object,
                states,
                sensing,
                odd,
                failures: shared,
                record,
            },
        ),
        3..=4 => checked(
            py,
            name,
            PythonLaw::<4> {
                object,
                states,
                sensing,
                odd,
                failures: shared,
                record,
            },
        ),
        _ => checked(
            py,
            name,
            PythonLaw::<{ MAX_PYTHON_STATES + HIDDEN }> {
                object,
                states,
                sensing,
                odd,
                failures: shared,
                record,
            },
        ),
    }?;
    Ok((definition, failures))
}

/// How many points a record is checked at.
const CHECKS: usize = 40;

/// The points a record is checked at, `(tau, xc, (q1, q2))`: cycle times from 0 to 20 s, states
/// 0 and then from −3 to 3, measurements from the paper's circle of radius 5 and within it.
pub fn check_points() -> impl Iterator<Item = (f64, [f64; MAX_PYTHON_STATES], [f64; 2])> {
    (0..CHECKS).map(|i| {
        let i_f = i as f64;
        let angle = std::f64::consts::TAU * i_f / 20.0;
        let radius = if i < 20 { 5.0 } else { 0.05 * i_f };
        let mut xc = [0.0; MAX_PYTHON_STATES];
        if i >= 10 {
            for (k, x) in xc.iter_mut().enumerate() {
                *x = 3.0 * (0.7 * i_f + 1.3 * k as f64).sin();
            }
        }
        let y = [radius * angle.cos(), radius * angle.sin()];
        (0.5 * i_f, xc, y)
    })
}

impl<const N: usize> PythonLaw<N> {
    /// Whether the record (if any) gives what `evaluate` gives, bit for bit, at every
    /// [`check_points`] point; a `ValueError` names the first point where it does not.
    fn check_record(&self, py: Python<'_>, name: &str) -> PyResult<()> {
        let Some(record) = &self.record else {
            return Ok(());
        };
        for (tau, states, outputs) in check_points() {
            let outputs = match self.sensing {
                Sensing::Position => [outputs[0], 0.0],
                Sensing::FullState | Sensing::Outputs(_) => outputs,
            };
            let y = Measurement::new(&outputs);
            let mut xc = [0.0; N];
            xc[..self.states].copy_from_slice(&states[..self.states]);
            let [(u, rates)] =
                self.call_lanes(py, tau, &[xc], &[y], &[true])
                    .map_err(|(error, _)| {
                        let refused = PyValueError::new_err(format!(
                            "the controller '{name}' cannot be recorded: its evaluate raised at \
                         tau = {tau}, xc = {:?}, y = {:?}",
                            &states[..self.states],
                            self.shown(&y)
                        ));
                        refused.set_cause(py, Some(error));
                        refused
                    })?;
            let (recorded_u, recorded_rates) = record.evaluate_at(tau, &states[..self.states], &y);
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
            let agrees = same(u, recorded_u)
                && recorded_rates
                    .iter()
                    .zip(&rates[..self.states])
                    .all(|(a, b)| same(*a, *b));
            if !agrees {
                return Err(PyValueError::new_err(format!(
                    "the controller '{name}' cannot be recorded: at tau = {tau}, xc = {:?}, \
                     y = {:?} its evaluate gives u = {u:?}, dxc = {:?} and its record u = \
                     {recorded_u:?}, dxc = {recorded_rates:?}; evaluate depends on more than its \
                     arguments, or computes outside the record (a numpy array, a math function): \
                     leave record off",
                    &states[..self.states],
                    self.shown(&y),
                    &rates[..self.states],
                )));
            }
        }
        Ok(())
    }

    /// The measurement as the law sees it.
    fn shown(&self, y: &Measurement) -> Vec<f64> {
        match self.sensing {
            Sensing::Position => vec![y.q1()],
            Sensing::FullState | Sensing::Outputs(_) => vec![y.q1(), y.q2()],
        }
    }
}
