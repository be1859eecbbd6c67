//! Between the library's types and Python's: errors become Python exceptions with the command
//! line's message, results become Python dicts and lists with the JSON's fields.

use naive_control::error::ConfigError;
use naive_control::request::Setting;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use serde::Serialize;

/// Bad input: `ValueError` with the message the command line prints after `error: `, each
/// setting it names worded by its keyword.
pub fn bad_input(error: ConfigError) -> PyErr {
    PyValueError::new_err(error.naming(keywords).to_string())
}

/// `value` as Python objects (dicts, lists, floats, `None` for a non-finite number), with the
/// field names and values of the command line's JSON.
pub fn to_python<T: Serialize>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    // Through `serde_json::Value`, as the JSON is made: a non-finite number is `null` there.
    let json = serde_json::to_value(value)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot convert the results: {e}")))?;
    let object = pythonize::pythonize(py, &json)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot convert the results: {e}")))?;
    Ok(object.unbind())
}

/// The [`naive_control::request::Names`] of Python: each setting by its keyword argument (the
/// start of a run is the one tuple `q0`).
pub fn keywords(setting: Setting) -> &'static str {
    match setting {
        Setting::Q1 | Setting::Q2 => "q0",
        other => other.key(),
    }
}
