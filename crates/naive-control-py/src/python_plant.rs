//! Plants written in Python: an object whose `derivative(x, f)` gives the rates of the plant's
//! states, run as the library's [`CodedPlant`] (its outputs `y = C x`, the `C` the package read
//! from the object's `outputs`).
//!
//! The rates take the GIL and call the object once per RK4 stage for all the runs side by side
//! (the running ones), as a Python law does. The first exception is kept with the state and the
//! force that raised it, every later call gives NaN (so every run diverges at once and the
//! study ends quickly), and the study's caller raises it. An interrupt gives NaN too.
//!
//! A plant with a [`Record`] is evaluated from it, without Python, once the record has given the
//! bits `derivative` gives at the points of [`check_points`].

use crate::interrupt::interrupt_requested;
use crate::python_law::{
    keep_thread_state, package_function, raising_lane, FailureSlot, LaneError,
};
use crate::record::Record;
use naive_control::base::MAX_PLANT_STATES;
use naive_control::plant::CodedDynamics;
use pyo3::exceptions::PyValueError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyList, PyTuple};
use std::sync::Arc;

/// The first exception a plant written in Python raised, and where.
pub struct PlantFailure {
    /// the exception
    pub error: PyErr,
    /// the state `derivative` was called at
    pub state: Vec<f64>,
    /// the force it was called with
    pub force: f64,
}

/// A Python object's `derivative` as a plant's rates.
pub struct PythonDynamics {
    object: Py<PyAny>,
    order: usize,
    failures: Arc<FailureSlot<PlantFailure>>,
    /// what `derivative` computes, recorded: evaluated instead of calling Python
    record: Option<Record>,
}

impl std::fmt::Debug for PythonDynamics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PythonDynamics")
            .field("order", &self.order)
            .field("recorded", &self.record.is_some())
            .finish()
    }
}

impl PythonDynamics {
    /// The rates of `object.derivative` for a plant of `order` states, from `record` if given
    /// (checked against `derivative` first), and the failure slot the plant's copies share.
    pub fn new(
        py: Python<'_>,
        name: &str,
        object: Py<PyAny>,
        order: usize,
        record: Option<Record>,
    ) -> PyResult<(Self, Arc<FailureSlot<PlantFailure>>)> {
        let failures = Arc::new(FailureSlot::default());
        let dynamics = PythonDynamics {
            object,
            order,
            failures: Arc::clone(&failures),
            record,
        };
        dynamics.check_record(py, name)?;
        Ok((dynamics, failures))
    }

    /// The `running` lanes' rates from one call into Python (the layout of
    /// [`CodedDynamics`]); an error says which lane raised it.
    fn call_lanes(
        &self,
        py: Python<'_>,
        lanes: usize,
        x: &[f64],
        f: &[f64],
        running: &[bool],
        rates: &mut [f64],
    ) -> Result<(), LaneError> {
        static HELPER: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
        let whole = |error: PyErr| (error, 0);
        let helper =
            package_function(py, &HELPER, intern!(py, "_derivative_lanes")).map_err(whole)?;
        let states = PyList::empty(py);
        let forces = PyList::empty(py);
        // the lanes passed, in order: the helper's answers and errors count among them (a list
        // beside the lists Python is given)
        let passed: Vec<usize> = (0..lanes).filter(|&l| running[l]).collect();
        let count = passed.len();
        for &l in &passed {
            let state = (0..self.order).map(|k| x[k * lanes + l]);
            states
                .append(PyTuple::new(py, state).map_err(whole)?)
                .map_err(whole)?;
            forces.append(f[l]).map_err(whole)?;
        }
        if count == 0 {
            return Ok(());
        }
        let derivative = self
            .object
            .bind(py)
            .getattr(intern!(py, "derivative"))
            .map_err(whole)?;
        let answers = helper
            .call1((derivative, states, forces))
            .map_err(|error| raising_lane(py, error, &passed))?;
        let answers = answers.cast_into::<PyList>().map_err(|e| whole(e.into()))?;
        for (k, answer) in answers.iter().enumerate().take(count) {
            let l = passed[k];
            self.answer(&answer, lanes, l, rates).map_err(|e| (e, l))?;
        }
        Ok(())
    }

    /// Lane `l`'s rates from what `derivative` returned: `order` numbers.
    fn answer(
        &self,
        answer: &Bound<'_, PyAny>,
        lanes: usize,
        l: usize,
        rates: &mut [f64],
    ) -> PyResult<()> {
        let wrong = |found: String| {
            PyValueError::new_err(format!(
                "derivative must return the plant's {} state rates, not {found}",
                self.order
            ))
        };
        let mut count = 0;
        let iterator = answer.try_iter().map_err(|_| {
            wrong(
                answer
                    .repr()
                    .map_or_else(|_| "this".to_string(), |r| r.to_string()),
            )
        })?;
        for value in iterator {
            if count < self.order {
                rates[count * lanes + l] = value?.extract::<f64>()?;
            }
            count += 1;
        }
        if count != self.order {
            return Err(wrong(format!("{count} numbers")));
        }
        Ok(())
    }

    /// Whether the record (if any) gives what `derivative` gives, bit for bit, at every
    /// [`check_points`] point; a `ValueError` names the first point where it does not.
    fn check_record(&self, py: Python<'_>, name: &str) -> PyResult<()> {
        let Some(record) = &self.record else {
            return Ok(());
        };
        for (x, f) in check_points(self.order) {
            let mut called = [0.0; MAX_PLANT_STATES];
            self.call_lanes(py, 1, &x, &[f], &[true], &mut called)
                .map_err(|(error, _)| {
                    let refused = PyValueError::new_err(format!(
                        "the plant '{name}' cannot be recorded: its derivative raised at x = \
                         {:?}, f = {f:?}",
                        &x[..self.order]
                    ));
                    refused.set_cause(py, Some(error));
                    refused
                })?;
            let mut recorded = [0.0; MAX_PLANT_STATES];
            record.evaluate_rates(1, &x, &[f], &mut recorded);
            let same = |a: &f64, b: &f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
            let order = self.order;
            if !called[..order]
                .iter()
                .zip(&recorded[..order])
                .all(|(a, b)| same(a, b))
            {
                return Err(PyValueError::new_err(format!(
                    "the plant '{name}' cannot be recorded: at x = {:?}, f = {f:?} its \
                     derivative gives {:?} and its record {:?}; derivative depends on more than \
                     its arguments, or computes outside the record (a numpy array, a math \
                     function): leave record off",
                    &x[..order],
                    &called[..order],
                    &recorded[..order],
                )));
            }
        }
        Ok(())
    }
}

impl CodedDynamics for PythonDynamics {
    /// From the record, or under one hold of the GIL in one call of Python's
    /// `naive_control._derivative_lanes`; NaN once the plant has raised or an interrupt came.
    fn derivatives(&self, lanes: usize, x: &[f64], f: &[f64], running: &[bool], rates: &mut [f64]) {
        let fail = |rates: &mut [f64]| rates.fill(f64::NAN);
        if let Some(record) = &self.record {
            if interrupt_requested() {
                return fail(rates);
            }
            return record.evaluate_rates(lanes, x, f, rates);
        }
        keep_thread_state();
        Python::attach(|py| {
            if self.failures.has_failed() || interrupt_requested() {
                return fail(rates);
            }
            if let Err((error, lane)) = self.call_lanes(py, lanes, x, f, running, rates) {
                self.failures.record(PlantFailure {
                    error,
                    state: (0..self.order).map(|k| x[k * lanes + lane]).collect(),
                    force: f[lane],
                });
                fail(rates);
            }
        })
    }
}

/// How many points a record is checked at.
const CHECKS: usize = 40;

/// The points a plant's record is checked at, `(x, f)`: the origin, then states of each
/// component within ±5 (the paper's circle's radius) and within ±1, forces within ±1.5.
pub fn check_points(order: usize) -> impl Iterator<Item = ([f64; MAX_PLANT_STATES], f64)> {
    (0..CHECKS).map(move |i| {
        let i_f = i as f64;
        let scale = if i == 0 {
            0.0
        } else if i < 20 {
            5.0
        } else {
            0.05 * (i_f - 19.0)
        };
        let mut x = [0.0; MAX_PLANT_STATES];
        for (k, value) in x.iter_mut().enumerate().take(order) {
            *value = scale * (0.7 * i_f + 1.3 * k as f64).sin();
        }
        (x, 1.5 * (0.9 * i_f).sin())
    })
}
