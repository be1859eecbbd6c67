//! Margins and Monte Carlo from Python, as `naive-control margins` and `naive-control
//! montecarlo FILE` run them, checked and admitted first, off the GIL and interruptible.

use crate::convert::{bad_input, to_python};
use crate::interrupt::run_interruptible;
use crate::laws::Controller;
use crate::studies::{
    clear_failures, interrupted, raise_python_failure, read_study_file, work_limits,
};
use naive_control::error::ConfigError;
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{initial_conditions, DEFAULT_MAX_STEPS};
use naive_control::plant::PlantModel;
use naive_control::robustness::montecarlo::{MonteCarlo, SummaryBuilder};
use naive_control::robustness::{margins_work, sides_of, MarginSetting, MarginsResult, Tolerance};
use naive_control::sim::SimConfig;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Each controller's margin on each one-parameter test (`tests`: ids of `test_ids()` that have
/// a grid; default all of them): how far the parameter may go before some initial condition
/// stops settling, bisected to the relative tolerance `tol`.
#[pyfunction]
#[pyo3(signature = (controllers, *, tests = None, m0 = None, tol = 0.01, seed = 0, dt = 1e-3,
    horizon = 200.0, max_steps = DEFAULT_MAX_STEPS, max_memory = 8.0))]
#[allow(clippy::too_many_arguments)]
pub fn margins(
    py: Python<'_>,
    controllers: Vec<Bound<'_, Controller>>,
    tests: Option<Vec<String>>,
    m0: Option<Vec<f64>>,
    tol: f64,
    seed: u64,
    dt: f64,
    horizon: f64,
    max_steps: f64,
    max_memory: f64,
) -> PyResult<Py<PyAny>> {
    let config = SimConfig::new(dt, horizon).map_err(bad_input)?;
    let tests: Vec<TestId> = match tests {
        Some(ids) => ids
            .iter()
            .map(|id| id.parse())
            .collect::<Result<_, _>>()
            .map_err(bad_input)?,
        None => TestId::ALL
            .iter()
            .copied()
            .filter(|t| t.has_grid())
            .collect(),
    };
    if m0.is_some() && !tests.contains(&TestId::Appendage) {
        return Err(bad_input(ConfigError::Malformed {
            what: "m0",
            text: format!("{m0:?}"),
            reason: "only the appendage test has appendage masses".into(),
        }));
    }
    let m0 = m0.unwrap_or_else(|| TestId::DEFAULT_APPENDAGE_MASSES.to_vec());
    let sides = sides_of(&tests, &m0, config.horizon).map_err(bad_input)?;
    let tolerance = Tolerance::relative(tol).map_err(bad_input)?;
    let laws: Vec<_> = controllers.iter().map(|c| c.get().law.clone()).collect();
    let initial = initial_conditions();
    let work = margins_work(&laws, &sides, &config, &initial).map_err(bad_input)?;
    work_limits(max_steps, max_memory)
        .map_err(bad_input)?
        .check(&work)
        .map_err(bad_input)?;
    let base = PlantModel::default();
    let setting = MarginSetting {
        base: &base,
        config: &config,
        initial: &initial,
        seed,
        tolerance,
    };
    clear_failures(&controllers);
    let result = run_interruptible(py, |stop| {
        MarginsResult::find_until(&laws, &sides, &setting, &|| {}, &|| stop.requested())
    });
    raise_python_failure(py, &controllers, "the margins")?;
    to_python(py, &result?.map_err(interrupted)?)
}

/// `samples` samples of the study file at `path`'s `[uncertain]` table (Latin hypercube, seed
/// `seed`), with `set` overrides: a dict with the command line's three parts, `montecarlo`
/// (the header), `samples` (one record per sample) and `summary`.
#[pyfunction]
#[pyo3(signature = (path, samples, *, seed = 0, set = Vec::new(), max_steps = DEFAULT_MAX_STEPS,
    max_memory = 8.0))]
pub fn montecarlo<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    samples: u64,
    seed: u64,
    set: Vec<String>,
    max_steps: f64,
    max_memory: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let file = read_study_file(&path, &set).map_err(bad_input)?;
    if file.uncertain.is_empty() {
        return Err(bad_input(ConfigError::Malformed {
            what: "study file",
            text: path.display().to_string(),
            reason: "it has no [uncertain] table to sample".into(),
        }));
    }
    let study = MonteCarlo::new(
        file.condition.clone(),
        file.uncertain.clone(),
        file.study.controllers.clone(),
        file.study.config,
        file.study.initial.clone(),
        samples,
        seed,
    )
    .map_err(bad_input)?;
    work_limits(max_steps, max_memory)
        .map_err(bad_input)?
        .check(&study.work(samples).map_err(bad_input)?)
        .map_err(bad_input)?;
    // The command the header and the summary give: the command line's for the same run.
    let mut command = format!(
        "naive-control montecarlo {} --samples {samples}",
        path.display()
    );
    if seed != 0 {
        command.push_str(&format!(" --seed {seed}"));
    }
    for item in &set {
        command.push_str(&format!(" --set {item}"));
    }
    let ids = study
        .controllers
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    let (records, summary) = run_interruptible(py, |stop| {
        let mut records = Vec::new();
        let mut summary = SummaryBuilder::new(ids);
        let done = study.run_range_until(
            0..samples,
            &mut |record| {
                summary.add_record(&record);
                records.push(record);
            },
            &|| stop.requested(),
        );
        done.map(|()| (records, summary.finish(&command)))
    })?
    .map_err(interrupted)?;
    let out = PyDict::new(py);
    out.set_item("montecarlo", to_python(py, &study.header(&command))?)?;
    out.set_item("samples", to_python(py, &records)?)?;
    out.set_item("summary", to_python(py, &summary)?)?;
    Ok(out)
}
