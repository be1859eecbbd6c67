//! Margins, Monte Carlo and the worst case from Python, as `naive-control margins`,
//! `montecarlo` and `worst-case` run them, checked and admitted first, off the GIL and
//! interruptible.

use crate::command_line;
use crate::convert::{bad_input, to_python};
use crate::interrupt::run_interruptible;
use crate::laws::Controller;
use crate::plants::{problem, Plant};
use crate::studies::{clear_failures, interrupted, limits, raise_python_failure, run_settings};
use naive_control::engine::AnyController;
use naive_control::error::{ConfigError, Field, Setting};
use naive_control::experiment::{Work, DEFAULT_MAX_STEPS};
use naive_control::request::key_margins::KeyMarginsRequest;
use naive_control::request::margins::{MarginsRequest, MarginsSource};
use naive_control::request::montecarlo::MonteCarloRequest;
use naive_control::request::uncertain::UncertainFrom;
use naive_control::request::worst_case::{AtItem, WorstCaseRequest};
use naive_control::request::{Controllers, RunSettings, SettingsFrom};
use naive_control::robustness::worst_case::DEFAULT_BUDGET as WORST_CASE_BUDGET;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Each controller's margin on each one-parameter test (`tests`: ids of `test_ids()` that have
/// a grid; default all of them): how far the parameter may go before some initial condition
/// stops settling, bisected to the relative tolerance `tol`.
#[pyfunction]
#[pyo3(signature = (controllers, *, tests = None, m0 = None, tol = 0.01, seed = 0, dt = 1e-3,
    horizon = 200.0, max_steps = DEFAULT_MAX_STEPS, max_memory = 8.0, plant = None,
    initial = None, keys = None))]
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
    plant: Option<Bound<'_, Plant>>,
    initial: Option<Vec<Vec<f64>>>,
    keys: Option<Vec<String>>,
) -> PyResult<Py<PyAny>> {
    let laws: Vec<AnyController> = controllers.iter().map(|c| c.get().law.clone()).collect();
    let source = MarginsSource::Arguments {
        controllers: Controllers::Given(laws),
        run: run_settings(dt, horizon, false),
        problem: problem(plant.as_ref(), initial).map_err(bad_input)?,
    };
    if let Some(keys) = keys {
        return key_margins(
            py,
            (&controllers, plant.as_ref()),
            source,
            keys,
            [tests.is_some(), m0.is_some(), seed != 0],
            tol,
            max_steps,
            max_memory,
        );
    }
    let request = MarginsRequest {
        source,
        tests: tests.map(|ids| ids.join(",")),
        m0,
        tol,
        // Python's seed is 0 unless given, and 0 is every test's stream without noise too.
        seed: Some(seed).filter(|&s| s != 0),
    };
    let prepared = request.prepare().map_err(bad_input)?;
    admit(Ok(prepared.work), max_steps, max_memory, prepared.from)?;
    clear_failures(&controllers, plant.as_ref());
    let result = run_interruptible(py, |stop| prepared.run_until(&|| {}, &|| stop.requested()));
    raise_python_failure(py, &controllers, plant.as_ref(), "the margins")?;
    to_python(py, &result?.map_err(interrupted)?)
}

/// The margins over condition keys `keys` (`margins(keys=...)`, as `naive-control margins
/// --key`): down and up from each key's nominal value; `tests`, `m0` and `seed` (`given`) go
/// with the tests' margins only.
#[allow(clippy::too_many_arguments)]
fn key_margins(
    py: Python<'_>,
    (controllers, plant): (&[Bound<'_, Controller>], Option<&Bound<'_, Plant>>),
    source: MarginsSource,
    keys: Vec<String>,
    given: [bool; 3],
    tol: f64,
    max_steps: f64,
    max_memory: f64,
) -> PyResult<Py<PyAny>> {
    let settings = [Setting::Tests, Setting::M0, Setting::Seed];
    if let Some((setting, _)) = settings.iter().zip(given).find(|(_, g)| *g) {
        return Err(bad_input(ConfigError::Malformed {
            what: Setting::Key.into(),
            text: keys.join(","),
            reason: format!(
                "a margin search over condition keys takes no {}: it moves each key itself",
                setting.key()
            ),
        }));
    }
    let request = KeyMarginsRequest { source, keys, tol };
    let prepared = request.prepare().map_err(bad_input)?;
    admit(Ok(prepared.work), max_steps, max_memory, prepared.from)?;
    clear_failures(controllers, plant);
    let result = run_interruptible(py, |stop| prepared.run_until(&|| {}, &|| stop.requested()));
    raise_python_failure(py, controllers, plant, "the margins")?;
    to_python(py, &result?.map_err(interrupted)?)
}

/// Refuse `work` (or the error of bounding it) beyond `max_steps` RK4 steps and `max_memory`
/// GiB, before anything runs; a study file's settings are blamed as the command line blames
/// them.
fn admit(
    work: Result<Work, ConfigError>,
    max_steps: f64,
    max_memory: f64,
    from: SettingsFrom,
) -> PyResult<()> {
    let limits = limits(max_steps, max_memory);
    limits
        .work_limits()
        .and_then(|_| limits.admit(&work?, from))
        .map(|_| ())
        .map_err(bad_input)
}

/// A Monte Carlo's or a worst case's box and controllers, as the library's request takes them
/// (a study file with an `[uncertain]` table, with `set` overrides of its controllers, or
/// `uncertain` keys and `controllers` on the paper's circle, as the command line takes `FILE`
/// or `--controllers … --uncertain …`).
struct UncertainSource<'py> {
    from: UncertainFrom,
    /// the Controllers given, whose Python laws' exceptions are raised
    given: Vec<Bound<'py, Controller>>,
    /// the plant given, whose exceptions are raised if it is written in Python
    plant: Option<Bound<'py, Plant>>,
}

/// The source's inputs, as the Python functions take them.
struct SourceArgs<'py> {
    path: Option<PathBuf>,
    set: Vec<String>,
    uncertain: Vec<String>,
    controllers: Option<Vec<Bound<'py, Controller>>>,
    dt: Option<f64>,
    horizon: Option<f64>,
    plant: Option<Bound<'py, Plant>>,
    initial: Option<Vec<Vec<f64>>>,
}

impl<'py> SourceArgs<'py> {
    /// The source, checked: a file's or the keyword arguments', never both.
    fn read(self) -> Result<UncertainSource<'py>, ConfigError> {
        let Some(path) = self.path else {
            return self.read_arguments();
        };
        let conflict = [
            ("uncertain", !self.uncertain.is_empty()),
            ("controllers", self.controllers.is_some()),
            ("dt", self.dt.is_some()),
            ("horizon", self.horizon.is_some()),
            ("plant", self.plant.is_some()),
            ("initial", self.initial.is_some()),
        ];
        if let Some((name, _)) = conflict.iter().find(|(_, given)| *given) {
            return Err(ConfigError::Malformed {
                what: Field::named("study file"),
                text: path.display().to_string(),
                reason: format!(
                    "it gives the controllers, the box and the run settings: {name} is not \
                     taken with it"
                ),
            });
        }
        Ok(UncertainSource {
            from: UncertainFrom::StudyFile {
                path,
                set: self.set,
            },
            given: Vec::new(),
            plant: None,
        })
    }

    fn read_arguments(self) -> Result<UncertainSource<'py>, ConfigError> {
        if let Some(item) = self.set.first() {
            return Err(ConfigError::Malformed {
                what: Setting::Set.into(),
                text: item.clone(),
                reason: "it overrides a study file's controllers; build the controllers with \
                         their parameters instead"
                    .into(),
            });
        }
        if self.uncertain.is_empty() {
            return Err(ConfigError::Malformed {
                what: Setting::Uncertain.into(),
                text: String::new(),
                reason: "give at least one KEY=DISTRIBUTION (e.g. mass=\"uniform:0.5:2\") or a \
                         study file with an [uncertain] table"
                    .into(),
            });
        }
        let given = self.controllers.unwrap_or_default();
        let laws: Vec<AnyController> = given.iter().map(|c| c.get().law.clone()).collect();
        let defaults = RunSettings::default();
        Ok(UncertainSource {
            from: UncertainFrom::Arguments {
                uncertain: self.uncertain,
                controllers: Controllers::Given(laws),
                run: RunSettings {
                    dt: self.dt.unwrap_or(defaults.dt),
                    horizon: self.horizon.unwrap_or(defaults.horizon),
                    full_horizon: false,
                },
                problem: problem(self.plant.as_ref(), self.initial)?,
            },
            given,
            plant: self.plant,
        })
    }
}

/// The command that re-runs sample `sample` of the Monte Carlo run by `command`. The results
/// name the command line that gives the same run (see `montecarlo`), so the re-run is that
/// command line's, with its sample flag.
pub(crate) fn rerun_sample(command: &str, sample: u64) -> String {
    format!("{command} --sample {sample}")
}

/// `samples` samples (Latin hypercube, seed `seed`) of the box of a study file's `[uncertain]`
/// table at `path` (with `set` overrides), or of `uncertain` keys for `controllers`: a dict
/// with the command line's three parts, `montecarlo` (the header), `samples` (one record per
/// sample) and `summary`.
#[pyfunction]
#[pyo3(signature = (path, samples, *, seed = 0, set = Vec::new(), uncertain = Vec::new(),
    controllers = None, dt = None, horizon = None, max_steps = DEFAULT_MAX_STEPS,
    max_memory = 8.0, plant = None, initial = None))]
#[allow(clippy::too_many_arguments)]
pub fn montecarlo<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    samples: u64,
    seed: u64,
    set: Vec<String>,
    uncertain: Vec<String>,
    controllers: Option<Vec<Bound<'py, Controller>>>,
    dt: Option<f64>,
    horizon: Option<f64>,
    max_steps: f64,
    max_memory: f64,
    plant: Option<Bound<'py, Plant>>,
    initial: Option<Vec<Vec<f64>>>,
) -> PyResult<Bound<'py, PyDict>> {
    let source = SourceArgs {
        path,
        set,
        uncertain,
        controllers,
        dt,
        horizon,
        plant,
        initial,
    }
    .read()
    .map_err(bad_input)?;
    let request = MonteCarloRequest {
        source: source.from,
        samples,
        seed,
        shard: None,
        sample: None,
    };
    let prepared = request.prepare().map_err(bad_input)?;
    admit(Ok(prepared.work), max_steps, max_memory, prepared.from)?;
    let study = &prepared.study;
    // The command the header and the summary give: the command line's for the same run.
    let command = command_line::montecarlo(&request);
    clear_failures(&source.given, source.plant.as_ref());
    let done = run_interruptible(py, |stop| {
        let mut records = Vec::new();
        prepared
            .run(
                &command,
                rerun_sample,
                &mut |record| records.push(record),
                &|| stop.requested(),
            )
            .map(|summary| (records, summary))
    });
    raise_python_failure(py, &source.given, source.plant.as_ref(), "the Monte Carlo")?;
    let (records, summary) = done?.map_err(interrupted)?;
    let out = PyDict::new(py);
    out.set_item("montecarlo", to_python(py, &study.header(&command))?)?;
    out.set_item("samples", to_python(py, &records)?)?;
    out.set_item("summary", to_python(py, &summary)?)?;
    Ok(out)
}

/// The worst case over the box of a study file's `[uncertain]` table at `path` (with `set`
/// overrides), or of `uncertain` keys for `controllers`: each controller's worst point found
/// in `budget` points (seed `seed`) and simulated again, or, with `at` (every key's value),
/// that point simulated; the command line's `worst-case` JSON.
#[pyfunction]
#[pyo3(signature = (path, *, budget = WORST_CASE_BUDGET, seed = 0, at = None, set = Vec::new(),
    uncertain = Vec::new(), controllers = None, dt = None, horizon = None,
    max_steps = DEFAULT_MAX_STEPS, max_memory = 8.0, plant = None, initial = None))]
#[allow(clippy::too_many_arguments)]
pub fn worst_case<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    budget: usize,
    seed: u64,
    at: Option<Vec<(String, f64)>>,
    set: Vec<String>,
    uncertain: Vec<String>,
    controllers: Option<Vec<Bound<'py, Controller>>>,
    dt: Option<f64>,
    horizon: Option<f64>,
    max_steps: f64,
    max_memory: f64,
    plant: Option<Bound<'py, Plant>>,
    initial: Option<Vec<Vec<f64>>>,
) -> PyResult<Py<PyAny>> {
    let source = SourceArgs {
        path,
        set,
        uncertain,
        controllers,
        dt,
        horizon,
        plant,
        initial,
    }
    .read()
    .map_err(bad_input)?;
    let request = WorstCaseRequest {
        source: source.from,
        // As the command line: a point given is simulated, not searched for, so it takes no
        // budget or seed of a search.
        budget: Some(budget).filter(|&b| b != WORST_CASE_BUDGET),
        seed: Some(seed).filter(|&s| s != 0),
        // Each value written to round-trip, so the request reads back the very number.
        at: at
            .unwrap_or_default()
            .iter()
            .map(|(key, value)| AtItem::Text(format!("{key}={value:?}")))
            .collect(),
    };
    let prepared = request.prepare().map_err(bad_input)?;
    admit(Ok(prepared.work), max_steps, max_memory, prepared.from)?;
    let (search, point) = (&prepared.search, &prepared.point);
    clear_failures(&source.given, source.plant.as_ref());
    let found = run_interruptible(py, |stop| match point {
        Some(values) => Ok(search.run_at(values)),
        None => search.run_until(&|| {}, &|| stop.requested()),
    });
    raise_python_failure(
        py,
        &source.given,
        source.plant.as_ref(),
        "the worst-case search",
    )?;
    let mut found = found?.map_err(interrupted)?;
    // Each worst point with the command line's words that simulate it again.
    for worst in &mut found {
        worst.at_args = command_line::at_args(worst);
        worst.rerun = command_line::worst_case_rerun(&request, worst);
    }
    // Simulating a point given: the command names it, as the command line's does.
    let simulated = found.first().filter(|_| point.is_some());
    let command = command_line::worst_case(&request, simulated);
    to_python(py, &search.result(&command, found))
}
