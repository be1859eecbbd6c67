//! `naive_control._native`: the library's laws, studies, simulations and tuner as a Python
//! extension module (PyO3, the stable ABI of Python 3.10 and later). The pure-Python package
//! `naive_control` (in `python/`) wraps it: results as Python objects with the fields of the
//! command line's JSON, trajectories as numpy arrays, `to_pandas()` when pandas is installed.
//!
//! Every function checks its input as the command line does and raises `ValueError` with the
//! command line's message; long work runs off the GIL on a thread of its own and answers Ctrl-C
//! ([`interrupt`]).

mod command_line;
mod convert;
mod interrupt;
mod laws;
mod merge;
mod plants;
mod python_law;
mod python_plant;
mod record;
mod robustness;
mod studies;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
mod _native {
    #[pymodule_export]
    use super::laws::{
        controller, controller_ids, python_controller, state_space, suite_ids, table1_ids,
        test_ids, transfer_function, Controller,
    };
    #[pymodule_export]
    use super::merge::merge;
    #[pymodule_export]
    use super::plants::{plant_matrices, plant_transfer_function, python_plant, Plant};
    #[pymodule_export]
    use super::robustness::{margins, montecarlo, worst_case};
    #[pymodule_export]
    use super::studies::{nominal, run_file, simulate, sweep, tune};

    /// The library's version, as the results' `version` field gives it.
    #[pymodule_export]
    const VERSION: &str = env!("CARGO_PKG_VERSION");
}
