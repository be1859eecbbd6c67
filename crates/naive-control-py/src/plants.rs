//! Linear plants of one's own from Python (conventions §1.10): matrices or a transfer function,
//! checked by the library as a study file's `[plant]` is, and the `plant=` and `initial=` of
//! the studies as the library's [`Problem`].

use crate::convert::bad_input;
use naive_control::base::InitialPoint;
use naive_control::error::{ConfigError, Field, Setting};
use naive_control::plant::{plant_name_problem, LinearPlantMatrices, PlantModel};
use naive_control::request::Problem;
use pyo3::prelude::*;

/// A linear plant of one's own, `x' = A x + (B/m) f`, `y = C x`, checked; immutable. Made by
/// `plant_matrices` or `plant_transfer_function`.
#[pyclass(frozen, module = "naive_control._native")]
pub struct Plant {
    pub(crate) name: String,
    pub(crate) matrices: LinearPlantMatrices,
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
        self.matrices.order()
    }

    /// The number of outputs `p` (the rows of `C`).
    #[getter]
    fn outputs(&self) -> usize {
        self.matrices.outputs()
    }

    /// The states settling is judged on (from 0).
    #[getter]
    fn settle(&self) -> Vec<usize> {
        self.matrices.settle().to_vec()
    }

    /// `A`, row by row.
    #[getter]
    #[allow(non_snake_case)]
    fn A(&self) -> Vec<Vec<f64>> {
        self.matrices.a().to_vec()
    }

    /// `B`, a column of `n` rows.
    #[getter]
    #[allow(non_snake_case)]
    fn B(&self) -> Vec<Vec<f64>> {
        self.matrices.b().iter().map(|&v| vec![v]).collect()
    }

    /// `C`, row by row.
    #[getter]
    #[allow(non_snake_case)]
    fn C(&self) -> Vec<Vec<f64>> {
        self.matrices.c().to_vec()
    }

    /// The largest `|λ|` of `A`, rad/s: the step must resolve it, `|λ|·dt ≤ 0.5`.
    #[getter]
    fn fastest_mode(&self) -> f64 {
        self.matrices.fastest_rate()
    }

    fn __repr__(&self) -> String {
        let n = self.matrices.order();
        let settle = if self.matrices.settle().len() == n {
            String::new()
        } else {
            format!(", settle={:?}", self.matrices.settle())
        };
        format!(
            "Plant({:?}, order={n}, outputs={}{settle})",
            self.name,
            self.matrices.outputs()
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
    Ok(Plant { name, matrices })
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
    Ok(Plant { name, matrices })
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
            Problem::on(
                PlantModel::Linear(plant.matrices.build()),
                plant.name.clone(),
            )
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
