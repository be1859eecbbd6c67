//! `merge` from Python: the parts of a sharded run put back together by the library's merge,
//! as `naive-control merge` does, off the GIL.

use crate::convert::bad_input;
use naive_control::merge::MergeError;
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// Merge the parts at `parts` (the outputs of `--shard I/N`, in any order) into `out`, byte for
/// byte the unsharded run's output. A part that does not fit raises `ValueError` naming it and
/// why; a failure to read or write raises `OSError`. Nothing is written unless every part fits.
#[pyfunction]
pub fn merge(py: Python<'_>, out: PathBuf, parts: Vec<PathBuf>) -> PyResult<()> {
    py.detach(|| naive_control::merge::merge(&out, &parts, crate::robustness::rerun_sample))
        .map_err(|error| match error {
            MergeError::Refused(error) => bad_input(error),
            MergeError::Output(error) => PyOSError::new_err(error.to_string()),
            MergeError::Io(error) => PyOSError::new_err(error.to_string()),
        })
}
