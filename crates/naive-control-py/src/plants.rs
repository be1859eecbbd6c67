//! Plants of one's own from Python (conventions §1.10): linear ones from matrices or a transfer
//! function, checked by the library as a study file's `[plant]` is, and plants written in
//! Python ([`crate::python_plant`]); and the `plant=` and `initial=` of the studies as the
//! library's [`Problem`].

use crate::convert::bad_input;
use crate::python_law::FailureSlot;
use crate::python_plant::{PlantFailure, PythonDynamics};
use crate::record::{RawNode, Record};
use naive_control::base::InitialPoint;
use naive_control::error::{ConfigError, Field, Setting};
use naive_control::params::format_number;
use naive_control::plant::{
    plant_name_problem, CodedPlant, LinearPlantMatrices, PlantModel, PlantSet,
};
use naive_control::request::Problem;
use pyo3::exceptions::{PyAttributeError, PyValueError};
use pyo3::prelude::*;
use std::sync::Arc;

/// What a plant is made of.
pub(crate) enum PlantKind {
    /// `x' = A x + (B/m) f`, `y = C x`
    Matrices(LinearPlantMatrices),
    /// `x' = derivative(x, f/m)` written in Python, `y = C x`
    Python {
        plant: CodedPlant,
        c: Vec<Vec<f64>>,
        recorded: bool,
        failures: Arc<FailureSlot<PlantFailure>>,
    },
}

/// A plant of one's own, checked; immutable. Made by `plant_matrices`,
/// `plant_transfer_function` or `python_plant`.
#[pyclass(frozen, module = "naive_control._native")]
pub struct Plant {
    pub(crate) name: String,
    pub(crate) kind: PlantKind,
}

impl Plant {
    /// The plant as the library runs it.
    pub(crate) fn model(&self) -> PlantModel {
        match &self.kind {
            PlantKind::Matrices(matrices) => PlantModel::Linear(matrices.build()),
            PlantKind::Python { plant, .. } => PlantModel::Coded(plant.clone()),
        }
    }

    /// The failure slot of a plant written in Python.
    pub(crate) fn failures(&self) -> Option<&FailureSlot<PlantFailure>> {
        match &self.kind {
            PlantKind::Matrices(_) => None,
            PlantKind::Python { failures, .. } => Some(failures),
        }
    }

    /// The matrices of a linear plant; an `AttributeError` naming `what` for one written in
    /// Python.
    fn matrices(&self, what: &str) -> PyResult<&LinearPlantMatrices> {
        match &self.kind {
            PlantKind::Matrices(matrices) => Ok(matrices),
            PlantKind::Python { .. } => Err(PyAttributeError::new_err(format!(
                "the plant '{}' is written in Python: it has no matrix {what}",
                self.name
            ))),
        }
    }
}

#[pymethods]
impl Plant {
    /// The plant's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The number of states `n`.
    #[getter]
    fn order(&self) -> usize {
        self.model().initial_dimension()
    }

    /// The number of outputs `p` (the rows of `C`).
    #[getter]
    fn outputs(&self) -> usize {
        self.model().output_count()
    }

    /// The states settling is judged on (from 0).
    #[getter]
    fn settle(&self) -> Vec<usize> {
        match &self.kind {
            PlantKind::Matrices(matrices) => matrices.settle().to_vec(),
            PlantKind::Python { plant, .. } => {
                plant.settle().map(<[usize]>::to_vec).unwrap_or_default()
            }
        }
    }

    /// `A`, row by row.
    #[getter]
    #[allow(non_snake_case)]
    fn A(&self) -> PyResult<Vec<Vec<f64>>> {
        Ok(self.matrices("A")?.a().to_vec())
    }

    /// `B`, a column of `n` rows.
    #[getter]
    #[allow(non_snake_case)]
    fn B(&self) -> PyResult<Vec<Vec<f64>>> {
        Ok(self.matrices("B")?.b().iter().map(|&v| vec![v]).collect())
    }

    /// `C`, row by row.
    #[getter]
    #[allow(non_snake_case)]
    fn C(&self) -> Vec<Vec<f64>> {
        match &self.kind {
            PlantKind::Matrices(matrices) => matrices.c().to_vec(),
            PlantKind::Python { c, .. } => c.clone(),
        }
    }

    /// The fastest mode's `|λ|`, rad/s, the step must resolve (`|λ|·dt ≤ 0.5`): `A`'s largest,
    /// or for a plant written in Python the one given, else the largest of the Jacobian of its
    /// rates at the origin.
    #[getter]
    fn fastest_mode(&self) -> f64 {
        self.model().fastest_rate()
    }

    /// Whether the plant is written in Python and runs from a record of its `derivative`.
    #[getter]
    fn recorded(&self) -> bool {
        matches!(self.kind, PlantKind::Python { recorded: true, .. })
    }

    fn __repr__(&self) -> String {
        let n = self.order();
        let settle = self.settle();
        let settle = if settle.len() == n {
            String::new()
        } else {
            format!(", settle={settle:?}")
        };
        let written = match self.kind {
            PlantKind::Matrices(_) => "",
            PlantKind::Python {
                recorded: false, ..
            } => ", python",
            PlantKind::Python { recorded: true, .. } => ", python, recorded",
        };
        format!(
            "Plant({:?}, order={n}, outputs={}{settle}{written})",
            self.name,
            self.outputs()
        )
    }
}

/// Refuse a plant's name that is not one.
fn check_name(name: &str) -> Result<(), ConfigError> {
    match plant_name_problem(name) {
        None => Ok(()),
        Some(reason) => Err(ConfigError::Malformed {
            what: Field::named("plant name"),
            text: name.to_string(),
            reason,
        }),
    }
}

/// The plant `x' = A x + (B/m) f`, `y = C x` named `name`, checked as a study file's
/// `[plant] state_space` is; settling judged on the states `settle` (from 0; empty: all).
#[pyfunction]
pub fn plant_matrices(
    name: String,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    settle: Vec<usize>,
) -> PyResult<Plant> {
    check_name(&name).map_err(bad_input)?;
    let matrices = LinearPlantMatrices::new(a, b, c, settle).map_err(bad_input)?;
    Ok(Plant {
        name,
        kind: PlantKind::Matrices(matrices),
    })
}

/// The plant `y/f = num(s)/den(s)` named `name`, realised as a study file's `[plant] tf` is
/// (controllable canonical form, one output).
#[pyfunction]
pub fn plant_transfer_function(
    name: String,
    num: Vec<f64>,
    den: Vec<f64>,
    settle: Vec<usize>,
) -> PyResult<Plant> {
    check_name(&name).map_err(bad_input)?;
    let matrices =
        LinearPlantMatrices::from_transfer_function(&num, &den, settle).map_err(bad_input)?;
    Ok(Plant {
        name,
        kind: PlantKind::Matrices(matrices),
    })
}

/// The plant named `name` whose `order` states move by `object.derivative(x, f)`, with outputs
/// `y = c x` (`c` read by the package from `object.outputs`), settling judged on `settle`, odd
/// if `odd`, its fastest mode `fastest_mode` rad/s (else the Jacobian's at the origin), and
/// evaluated from `record` (nodes and the rates' nodes) if given, once checked against
/// `derivative`.
#[pyfunction]
#[pyo3(signature = (name, object, order, c, settle, odd, fastest_mode, record))]
#[allow(clippy::too_many_arguments)]
pub fn python_plant(
    py: Python<'_>,
    name: String,
    object: Py<PyAny>,
    order: usize,
    c: Vec<Vec<f64>>,
    settle: Vec<usize>,
    odd: bool,
    fastest_mode: Option<f64>,
    record: Option<(Vec<RawNode>, Vec<usize>)>,
) -> PyResult<Plant> {
    check_name(&name).map_err(bad_input)?;
    if !(1..=naive_control::base::MAX_PLANT_STATES).contains(&order) {
        return Err(bad_input(ConfigError::Malformed {
            what: Field::named("states"),
            text: order.to_string(),
            reason: format!(
                "a plant has 1 to {} states",
                naive_control::base::MAX_PLANT_STATES
            ),
        }));
    }
    let recorded = record.is_some();
    let record = record
        .map(|(nodes, outputs)| Record::of_rates(&nodes, &outputs, order))
        .transpose()
        .map_err(|reason| {
            PyValueError::new_err(format!("the plant '{name}' cannot be recorded: {reason}"))
        })?;
    let (dynamics, failures) = PythonDynamics::new(py, &name, object, order, record)?;
    let made = CodedPlant::new(
        Arc::new(dynamics),
        order,
        c.clone(),
        settle,
        odd,
        fastest_mode,
    );
    if let Some(failure) = failures.take() {
        return Err(crate::studies::with_note(
            py,
            failure.error,
            format!(
                "naive-control: raised by the plant '{name}' in derivative(x = {}, f = {}), \
                 while its fastest mode was found from the rates at the origin",
                shown_state(&failure.state),
                format_number(failure.force)
            ),
        ));
    }
    Ok(Plant {
        name,
        kind: PlantKind::Python {
            plant: made.map_err(bad_input)?,
            c,
            recorded,
            failures,
        },
    })
}

/// A state as a note shows it: `(x1, …, xn)`.
pub(crate) fn shown_state(state: &[f64]) -> String {
    let parts: Vec<String> = state.iter().map(|&v| format_number(v)).collect();
    format!("({})", parts.join(", "))
}

/// The library's problem of a call's `plant=` and `initial=` (each whole initial state a list
/// of the plant's order): the paper's where neither is given.
pub(crate) fn problem(
    plant: Option<&Bound<'_, Plant>>,
    initial: Option<Vec<Vec<f64>>>,
) -> Result<Problem, ConfigError> {
    let mut problem = match plant {
        Some(plant) => {
            let plant = plant.get();
            Problem::on(plant.model(), plant.name.clone())
        }
        None => Problem::default(),
    };
    if let Some(points) = initial {
        let points = points
            .iter()
            .enumerate()
            .map(|(k, x0)| {
                InitialPoint::new(x0).map_err(|e| ConfigError::Malformed {
                    what: Setting::Initial.into(),
                    text: format!("{x0:?}"),
                    reason: format!("point {} of {}: {}", k + 1, points.len(), e),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        problem.initial = Some(points);
    }
    Ok(problem)
}
