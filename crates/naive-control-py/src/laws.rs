//! Laws from Python: a built-in law by its id and parameters, or a user's linear law as
//! state-space matrices or a transfer function.

use crate::convert::bad_input;
use crate::python_law::{self, FailureSlot, MAX_PYTHON_STATES};
use crate::record::{RawNode, Record};
use naive_control::control::{ControllerId, Sensing, StateSpaceMatrices};
use naive_control::engine::{check_law_name, AnyController, LawDefinition};
use naive_control::error::{ConfigError, Field};
use naive_control::experiment::suite::TestId;
use naive_control::params::SearchRange;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::sync::Arc;

/// A law built at its parameters, ready for the studies. Made by `controller`,
/// `state_space` or `transfer_function`; immutable.
#[pyclass(frozen, module = "naive_control._native")]
pub struct Controller {
    pub(crate) law: AnyController,
    /// the states a trajectory shows: all of a built-in law's, a law of one's own's order
    pub(crate) shown_states: Option<usize>,
    /// where a law written in Python keeps its first exception
    pub(crate) failures: Option<Arc<FailureSlot>>,
}

#[pymethods]
impl Controller {
    /// The law's name: the id in results (a built-in id, or the name given).
    #[getter]
    fn name(&self) -> &'static str {
        self.law.name()
    }

    /// The parameters the law was built with, by name.
    #[getter]
    fn params(&self) -> BTreeMap<&'static str, f64> {
        self.law.params().iter().collect()
    }

    /// The gain of the ad hoc integrator of Fig. 9 around the law, if it has one.
    #[getter]
    fn integrator(&self) -> Option<f64> {
        self.law.integrator()
    }

    /// The same law at other parameters (`params`, by name; the rest as they are), with the
    /// same integrator.
    fn with_params(&self, params: BTreeMap<String, f64>) -> PyResult<Controller> {
        let mut values = self.law.params().clone();
        for (name, value) in &params {
            values.set(name, *value).map_err(bad_input)?;
        }
        let mut law = self.law.definition().build(&values).map_err(bad_input)?;
        if let Some(gain) = self.law.integrator() {
            law = law.with_integrator(gain).map_err(bad_input)?;
        }
        Ok(Controller {
            law,
            shown_states: self.shown_states,
            failures: self.failures.clone(),
        })
    }

    /// The law with the ad hoc integrator of Fig. 9 of gain `gain` around it, in place of any
    /// it has.
    fn with_integrator(&self, gain: f64) -> PyResult<Controller> {
        Ok(Controller {
            law: self.law.clone().with_integrator(gain).map_err(bad_input)?,
            shown_states: None,
            failures: self.failures.clone(),
        })
    }

    /// A linear law of one's own as its matrices `(A, B, C, D)` (nested lists, `C` and `D`
    /// of one row), as python-control's `ss` takes them; `ValueError` for a built-in law.
    #[allow(clippy::type_complexity)]
    fn matrices(&self) -> PyResult<(Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>)> {
        if let Some(id) = self.law.builtin() {
            return Err(PyValueError::new_err(format!(
                "{id} is a built-in law, not one given by matrices"
            )));
        }
        let matrices = StateSpaceMatrices::from_params(self.law.params()).map_err(bad_input)?;
        Ok((
            matrices.a().to_vec(),
            matrices.b().to_vec(),
            vec![matrices.c().to_vec()],
            vec![matrices.d().to_vec()],
        ))
    }

    fn __repr__(&self) -> String {
        let params: Vec<String> = self
            .law
            .params()
            .iter()
            .map(|(name, value)| format!("{name}={value}"))
            .collect();
        let integrator = self
            .law
            .integrator()
            .map_or(String::new(), |k| format!(", integrator={k}"));
        format!(
            "Controller({:?}, {}{integrator})",
            self.law.name(),
            params.join(", ")
        )
    }
}

/// Wrap `law`, with the ad hoc integrator of gain `integrator` if given.
fn wrap(law: AnyController, integrator: Option<f64>) -> PyResult<Controller> {
    let law = match integrator {
        Some(gain) => law.with_integrator(gain).map_err(bad_input)?,
        None => law,
    };
    Ok(Controller {
        law,
        shown_states: None,
        failures: None,
    })
}

/// The built-in law `id` at its nominal parameters with `params` set (names as
/// `naive-control list` gives them), and the ad hoc integrator of gain `integrator` if given.
#[pyfunction]
#[pyo3(signature = (id, params = None, integrator = None))]
pub fn controller(
    id: &str,
    params: Option<BTreeMap<String, f64>>,
    integrator: Option<f64>,
) -> PyResult<Controller> {
    let id: ControllerId = id.parse().map_err(bad_input)?;
    let mut values = id.nominal_params();
    for (name, value) in params.unwrap_or_default() {
        values.set(&name, value).map_err(bad_input)?;
    }
    wrap(id.build(&values).map_err(bad_input)?, integrator)
}

/// What the law measures, from its Python name.
fn sensing(measure: &str) -> Result<Sensing, ConfigError> {
    match measure {
        "full-state" => Ok(Sensing::FullState),
        "position" => Ok(Sensing::Position),
        other => Err(ConfigError::Malformed {
            what: Field::named("measure"),
            text: other.to_string(),
            reason: "expected \"full-state\" (y = (q1, q2)) or \"position\" (y = q1)".into(),
        }),
    }
}

/// A user's linear law `xc' = A xc + B y`, `u = C xc + D y` (the law's own sign: a PD is
/// `D = [[-k1, -k2]]`), measuring `measure` ("full-state" or "position"), named `name`.
/// `tune`: the entries the tuner may vary (`"d[0][1]"`, …) and their ranges `(lo, hi)`.
/// With `dt`, the law is discrete-time, `xc_{k+1} = A xc_k + B y_k`, run every `dt` seconds.
#[pyfunction]
#[pyo3(signature = (name, measure, a, b, c, d, integrator = None, tune = Vec::new(), dt = None))]
#[allow(clippy::too_many_arguments)]
pub fn state_space(
    name: &str,
    measure: &str,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    d: Vec<Vec<f64>>,
    integrator: Option<f64>,
    tune: Vec<TunedEntry>,
    dt: Option<f64>,
) -> PyResult<Controller> {
    let matrices = StateSpaceMatrices::new(sensing(measure).map_err(bad_input)?, a, b, c, d)
        .map_err(bad_input)?;
    user_law(name, &discrete(matrices, dt)?, integrator, &tune)
}

/// An entry of a law's matrices the tuner may vary, and its range `(lo, hi)`.
pub type TunedEntry = (String, (f64, f64));

/// The tuner's ranges `tune` of entries of `matrices`, checked.
fn search_ranges(
    matrices: &StateSpaceMatrices,
    tune: &[TunedEntry],
) -> Result<Vec<(String, SearchRange)>, ConfigError> {
    tune.iter()
        .map(|(entry, (lo, hi))| {
            let range = matrices.search_range(entry, *lo, *hi).map_err(|reason| {
                ConfigError::Malformed {
                    what: Field::named("tune"),
                    text: entry.clone(),
                    reason,
                }
            })?;
            Ok((entry.clone(), range))
        })
        .collect()
}

/// A user's position-only linear law `u/q1 = num(s)/den(s)`, coefficients from the highest
/// power of `s` down, named `name` (of `z`, a discrete-time law run every `dt` seconds, with
/// `dt`).
#[pyfunction]
#[pyo3(signature = (name, num, den, integrator = None, tune = Vec::new(), dt = None))]
pub fn transfer_function(
    name: &str,
    num: Vec<f64>,
    den: Vec<f64>,
    integrator: Option<f64>,
    tune: Vec<TunedEntry>,
    dt: Option<f64>,
) -> PyResult<Controller> {
    let matrices = StateSpaceMatrices::from_transfer_function(&num, &den).map_err(bad_input)?;
    user_law(name, &discrete(matrices, dt)?, integrator, &tune)
}

/// `matrices` as a discrete-time law of period `dt`, if one is given.
fn discrete(matrices: StateSpaceMatrices, dt: Option<f64>) -> PyResult<StateSpaceMatrices> {
    match dt {
        Some(period) => matrices.discrete(period).map_err(bad_input),
        None => Ok(matrices),
    }
}

/// The law `matrices` named `name`, the tuner free to vary the entries of `tune`; a name of a
/// built-in law is refused, as in a study file.
fn user_law(
    name: &str,
    matrices: &StateSpaceMatrices,
    integrator: Option<f64>,
    tune: &[TunedEntry],
) -> PyResult<Controller> {
    let search = search_ranges(matrices, tune).map_err(bad_input)?;
    let definition = LawDefinition::state_space(name, matrices, &|entry| {
        search.iter().find(|(n, _)| n == entry).map(|(_, r)| *r)
    })
    .map_err(bad_input)?;
    let mut law = wrap(definition.build_nominal().map_err(bad_input)?, integrator)?;
    // with the integrator, the trajectory's states are the engine's, the integral last
    law.shown_states = integrator.is_none().then(|| matrices.order());
    Ok(law)
}

/// A law written in Python: `object.evaluate(tau, xc, y)` returns `(u, dxc)`, with `xc` and
/// `dxc` sequences of `states` numbers and `y` the measurement, `(q1, q2)` or `(q1,)` as
/// `measure` says; its states start at 0. Named `name`. `odd`: the object's word that
/// negating `xc` and `y` negates `u` and `dxc` exactly, so that mirror-image runs need not be
/// simulated. `record`, the nodes and outputs of a [`Record`] of `evaluate` (made by the
/// package's `python_controller(..., record=True)`), is checked against `evaluate` and then
/// evaluated in its place.
#[pyfunction]
#[pyo3(signature = (object, name, states, measure = "full-state", integrator = None,
    odd = false, record = None))]
#[allow(clippy::too_many_arguments)]
pub fn python_controller(
    py: Python<'_>,
    object: Bound<'_, PyAny>,
    name: &str,
    states: usize,
    measure: &str,
    integrator: Option<f64>,
    odd: bool,
    record: Option<(Vec<RawNode>, Vec<usize>)>,
) -> PyResult<Controller> {
    check_law_name(name).map_err(bad_input)?;
    if states > MAX_PYTHON_STATES {
        return Err(bad_input(ConfigError::OutOfRange {
            name: Field::named("states"),
            value: states as f64,
            allowed: format!("0 to {MAX_PYTHON_STATES}"),
        }));
    }
    if !object.hasattr("evaluate")? {
        return Err(PyValueError::new_err(format!(
            "a Python controller needs a method evaluate(tau, xc, y) -> (u, dxc); {} has none",
            object.repr()?
        )));
    }
    let sensing = sensing(measure).map_err(bad_input)?;
    let measured = match sensing {
        Sensing::FullState => 2,
        Sensing::Position => 1,
        Sensing::Outputs(n) => n,
    };
    let record = record
        .map(|(nodes, outputs)| Record::new(&nodes, &outputs, states, measured))
        .transpose()
        .map_err(|reason| {
            PyValueError::new_err(format!(
                "the controller '{name}' cannot be recorded: {reason}"
            ))
        })?;
    let (definition, failures) =
        python_law::definition(py, name, object.unbind(), states, sensing, odd, record)?;
    let mut law = wrap(definition.build_nominal().map_err(bad_input)?, integrator)?;
    law.shown_states = integrator.is_none().then_some(states);
    law.failures = Some(failures);
    Ok(law)
}

/// The built-in laws' ids, in the registry's order.
#[pyfunction]
pub fn controller_ids() -> Vec<&'static str> {
    ControllerId::ALL.iter().map(|id| id.as_str()).collect()
}

/// The laws of the paper's Table 1 (what `nominal` runs by default), in its order.
#[pyfunction]
pub fn table1_ids() -> Vec<&'static str> {
    ControllerId::table1()
        .iter()
        .map(|id| id.as_str())
        .collect()
}

/// The laws of the off-nominal suites (what `sweep` runs by default).
#[pyfunction]
pub fn suite_ids() -> Vec<&'static str> {
    ControllerId::suite().iter().map(|id| id.as_str()).collect()
}

/// The tests' ids (`sweep`'s first argument).
#[pyfunction]
pub fn test_ids() -> Vec<&'static str> {
    TestId::ALL.iter().map(|t| t.as_str()).collect()
}
