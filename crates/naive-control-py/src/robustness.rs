//! Margins, Monte Carlo and the worst case from Python, as `naive-control margins`,
//! `montecarlo` and `worst-case` run them, checked and admitted first, off the GIL and
//! interruptible.

use crate::convert::{bad_input, to_python};
use crate::interrupt::run_interruptible;
use crate::laws::Controller;
use crate::studies::{clear_failures, interrupted, raise_python_failure};
use naive_control::engine::AnyController;
use naive_control::error::{ConfigError, Field, Setting};
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{initial_conditions, Work, DEFAULT_MAX_STEPS};
use naive_control::params::format_number;
use naive_control::plant::PlantModel;
use naive_control::request::montecarlo::MonteCarloRequest;
use naive_control::request::uncertain::UncertainFrom;
use naive_control::request::worst_case::{AtItem, WorstCaseRequest};
use naive_control::request::{keys, Controllers, Limits, RunSettings, SettingsFrom};
use naive_control::robustness::montecarlo::SummaryBuilder;
use naive_control::robustness::worst_case::DEFAULT_BUDGET as WORST_CASE_BUDGET;
use naive_control::robustness::{margins_work, sides_of, MarginSetting, MarginsResult, Tolerance};
use naive_control::scenario::Knob;
use naive_control::sim::SimConfig;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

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
            what: Setting::M0.into(),
            text: format!("{m0:?}"),
            reason: "only the appendage test has appendage masses".into(),
        }));
    }
    let m0 = m0.unwrap_or_else(|| TestId::DEFAULT_APPENDAGE_MASSES.to_vec());
    let sides = sides_of(&tests, &m0, config.horizon).map_err(bad_input)?;
    let tolerance = Tolerance::relative(tol).map_err(bad_input)?;
    let laws: Vec<_> = controllers.iter().map(|c| c.get().law.clone()).collect();
    let initial = initial_conditions();
    admit(
        margins_work(&laws, &sides, &config, &initial),
        max_steps,
        max_memory,
        SettingsFrom::Arguments,
    )?;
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

/// Refuse `work` (or the error of bounding it) beyond `max_steps` RK4 steps and `max_memory`
/// GiB, before anything runs; a study file's settings are blamed as the command line blames
/// them.
fn admit(
    work: Result<Work, ConfigError>,
    max_steps: f64,
    max_memory: f64,
    from: SettingsFrom,
) -> PyResult<()> {
    let limits = Limits {
        max_steps,
        max_memory_gib: max_memory,
    };
    limits
        .work_limits()
        .and_then(|_| limits.admit(&work?, from))
        .map(|_| ())
        .map_err(bad_input)
}

/// A Monte Carlo's or a worst case's box and controllers, as the library's request takes them
/// (a study file with an `[uncertain]` table, with `set` overrides of its controllers, or
/// `uncertain` keys and `controllers` on the paper's circle, as the command line takes `FILE`
/// or `--controllers … --uncertain …`), with the command line's words for it.
struct UncertainSource<'py> {
    from: UncertainFrom,
    /// the Controllers given, whose Python laws' exceptions are raised
    given: Vec<Bound<'py, Controller>>,
    /// the command line's words for the source (`FILE` or `--controllers … --uncertain …`)
    source_words: String,
    /// and for the overrides (`--set …`)
    set_words: String,
}

/// The source's inputs, as the Python functions take them.
struct SourceArgs<'py> {
    path: Option<PathBuf>,
    set: Vec<String>,
    uncertain: Vec<String>,
    controllers: Option<Vec<Bound<'py, Controller>>>,
    dt: Option<f64>,
    horizon: Option<f64>,
}

impl<'py> SourceArgs<'py> {
    /// The source, checked: a file's or the keyword arguments', never both.
    fn read(self) -> Result<UncertainSource<'py>, ConfigError> {
        let set_words: String = self.set.iter().map(|i| format!(" --set {i}")).collect();
        let Some(path) = self.path else {
            return self.read_arguments(set_words);
        };
        let conflict = [
            ("uncertain", !self.uncertain.is_empty()),
            ("controllers", self.controllers.is_some()),
            ("dt", self.dt.is_some()),
            ("horizon", self.horizon.is_some()),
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
            source_words: path.display().to_string(),
            from: UncertainFrom::StudyFile {
                path,
                set: self.set,
            },
            given: Vec::new(),
            set_words,
        })
    }

    fn read_arguments(self, set_words: String) -> Result<UncertainSource<'py>, ConfigError> {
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
        let mut source_words = format!(
            "--controllers {}",
            laws.iter().map(|l| l.name()).collect::<Vec<_>>().join(",")
        );
        for item in &self.uncertain {
            source_words.push_str(&format!(" --uncertain {item}"));
        }
        for (flag, value) in [("--dt", self.dt), ("--horizon", self.horizon)] {
            if let Some(value) = value {
                source_words.push_str(&format!(" {flag} {}", format_number(value)));
            }
        }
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
            },
            given,
            source_words,
            set_words,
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
    max_memory = 8.0))]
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
) -> PyResult<Bound<'py, PyDict>> {
    let source = SourceArgs {
        path,
        set,
        uncertain,
        controllers,
        dt,
        horizon,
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
    let prepared = request.prepare(keys).map_err(bad_input)?;
    admit(Ok(prepared.work), max_steps, max_memory, prepared.from)?;
    let study = &prepared.study;
    // The command the header and the summary give: the command line's for the same run.
    let mut command = format!(
        "naive-control montecarlo {} --samples {samples}",
        source.source_words
    );
    if seed != 0 {
        command.push_str(&format!(" --seed {seed}"));
    }
    command.push_str(&source.set_words);
    let ids = study
        .controllers
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    clear_failures(&source.given);
    let done = run_interruptible(py, |stop| {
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
        done.map(|()| (records, summary.finish(&command, rerun_sample)))
    });
    raise_python_failure(py, &source.given, "the Monte Carlo")?;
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
    max_steps = DEFAULT_MAX_STEPS, max_memory = 8.0))]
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
) -> PyResult<Py<PyAny>> {
    let source = SourceArgs {
        path,
        set,
        uncertain,
        controllers,
        dt,
        horizon,
    }
    .read()
    .map_err(bad_input)?;
    let request = WorstCaseRequest {
        source: source.from,
        // As the command line: a point given is simulated, not searched for, so it takes no
        // budget or seed of a search.
        budget: Some(budget).filter(|&b| b != WORST_CASE_BUDGET),
        seed: Some(seed).filter(|&s| s != 0),
        at: at
            .unwrap_or_default()
            .iter()
            .map(|(key, value)| at_item(key, *value))
            .collect::<Result<Vec<_>, _>>()
            .map_err(bad_input)?,
    };
    let prepared = request.prepare(keys).map_err(bad_input)?;
    admit(Ok(prepared.work), max_steps, max_memory, prepared.from)?;
    let (search, point) = (&prepared.search, &prepared.point);
    let rerun_base = format!(
        "naive-control worst-case {}{}",
        source.source_words, source.set_words
    );
    let mut command = format!("naive-control worst-case {}", source.source_words);
    if budget != WORST_CASE_BUDGET {
        command.push_str(&format!(" --budget {budget}"));
    }
    if seed != 0 {
        command.push_str(&format!(" --seed {seed}"));
    }
    command.push_str(&source.set_words);
    clear_failures(&source.given);
    let found = run_interruptible(py, |stop| match point {
        Some(values) => Ok(search.run_at(values)),
        None => search.run_until(&|| {}, &|| stop.requested()),
    });
    raise_python_failure(py, &source.given, "the worst-case search")?;
    let mut found = found?.map_err(interrupted)?;
    // Each worst point with the command line's words that simulate it again.
    for worst in &mut found {
        worst.at_args = worst
            .point
            .0
            .iter()
            .map(|(key, value)| format!("--at {key}={value:?}"))
            .collect();
        worst.rerun = format!("{rerun_base} {}", worst.at_args.join(" "));
    }
    // Simulating a point given: the command names it, as the command line's does.
    if let Some(worst) = found.first().filter(|_| point.is_some()) {
        command.push(' ');
        command.push_str(&worst.at_args.join(" "));
    }
    to_python(py, &search.result(&command, found))
}

/// A point's key and value from `at`.
fn at_item(key: &str, value: f64) -> Result<AtItem, ConfigError> {
    let knob = Knob::from_key(key.trim()).ok_or_else(|| ConfigError::Malformed {
        what: Setting::At.into(),
        text: key.to_string(),
        reason: format!("no condition key '{key}' (keys: {})", Knob::known_keys()),
    })?;
    if !value.is_finite() {
        return Err(ConfigError::OutOfRange {
            name: Field::named(format!("at {key}")),
            value,
            allowed: "finite numbers".into(),
        });
    }
    Ok(AtItem::Value(knob, value))
}
