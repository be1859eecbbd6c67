//! Studies, simulations and tunings from Python, checked before they run and bounded as the
//! command line bounds them, run off the GIL and interruptible ([`crate::interrupt`]).

use crate::convert::{bad_input, to_python};
use crate::interrupt::run_interruptible;
use crate::laws::Controller;
use crate::plants::{problem, shown_state, Plant};
use naive_control::base::InitialPoint;
use naive_control::engine::AnyController;
use naive_control::error::{ConfigError, Field, Setting};
use naive_control::experiment::suite::TestId;
use naive_control::experiment::{
    single_run, Condition, Interrupted, Runner, Study, WorkLimits, DEFAULT_MAX_STEPS,
};
use naive_control::params::format_number;
use naive_control::plant::PlantSet;
use naive_control::request::file::FileRequest;
use naive_control::request::simulate::check_start;
use naive_control::request::study::{StudyJob, StudyRequest, Sweep};
use naive_control::request::tune::{PreparedTune, TuneObjective, TuneSpec, TuneTarget};
use naive_control::request::{ControllerSelection, Limits, Problem, RunSettings, SettingsFrom};
use naive_control::sim::{SimConfig, TrajectoryRecorder};
use naive_control::tuning::integrator::tune_gain_until;
use naive_control::tuning::tune_until;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::time::Instant;

/// The most samples `simulate` returns (about 1 GB of arrays at the largest).
const MAX_SAMPLES: f64 = 2e7;

/// The run settings of a call.
pub(crate) fn run_settings(dt: f64, horizon: f64, full_horizon: bool) -> RunSettings {
    RunSettings {
        dt,
        horizon,
        full_horizon,
    }
}

/// The limits `max_steps` (RK4 steps) and `max_memory` (GiB) of a call's work, unchecked.
pub(crate) fn limits(max_steps: f64, max_memory: f64) -> Limits {
    Limits {
        max_steps,
        max_memory_gib: max_memory,
    }
}

/// The limits `max_steps` (RK4 steps) and `max_memory` (GiB) of a call's work, checked.
pub(crate) fn work_limits(max_steps: f64, max_memory: f64) -> Result<WorkLimits, ConfigError> {
    limits(max_steps, max_memory).work_limits()
}

/// The request of a study `job` of laws given by Python, with its run settings.
fn study_request(
    job: StudyJob,
    dt: f64,
    horizon: f64,
    full_horizon: bool,
    mirror_pairs: bool,
    problem: Problem,
) -> StudyRequest {
    StudyRequest {
        job,
        selection: ControllerSelection::default(),
        run: run_settings(dt, horizon, full_horizon),
        mirror_pairs,
        problem,
    }
}

/// The laws of a Python list of `Controller`s.
fn laws(controllers: &[Bound<'_, Controller>]) -> Vec<AnyController> {
    controllers.iter().map(|c| c.get().law.clone()).collect()
}

/// The exception of an interrupted study: Python's own, had the work seen the signal first.
pub(crate) fn interrupted(_: Interrupted) -> PyErr {
    PyKeyboardInterrupt::new_err("naive-control: interrupted")
}

/// Admit `study` (of `controllers`) within the limits of `settings`, run it off the GIL and
/// return its results as the command line's JSON has them, with the seconds the engine took; the first exception a law written in
/// Python raised is raised instead.
fn run_study_py(
    py: Python<'_>,
    limits: &WorkLimits,
    study: &Study,
    (controllers, plant): (&[Bound<'_, Controller>], Option<&Bound<'_, Plant>>),
    what: &str,
) -> PyResult<(Py<PyAny>, f64)> {
    limits
        .check(&study.work().map_err(bad_input)?)
        .map_err(bad_input)?;
    clear_failures(controllers, plant);
    let result = run_interruptible(py, |stop| {
        let started = Instant::now();
        let result = Runner::new(study).stop(&|| stop.requested()).run();
        (result, started.elapsed().as_secs_f64())
    });
    raise_python_failure(py, controllers, plant, what)?;
    let (result, seconds) = result?;
    let data = to_python(py, &result.map_err(interrupted)?)?;
    Ok((data, seconds))
}

/// Forget what the laws written in Python among `controllers`, and the plant `plant` if it is
/// written in Python, raised before.
pub(crate) fn clear_failures(
    controllers: &[Bound<'_, Controller>],
    plant: Option<&Bound<'_, Plant>>,
) {
    for c in controllers {
        if let Some(slot) = &c.get().failures {
            slot.take();
        }
    }
    if let Some(slot) = plant.and_then(|p| p.get().failures()) {
        slot.take();
    }
}

/// The first exception the plant `plant` (written in Python) or a law written in Python among
/// `controllers` raised during `what`, raised, with a note naming the plant (the state and
/// force it was called at) or the controller (the time and the run).
pub(crate) fn raise_python_failure(
    py: Python<'_>,
    controllers: &[Bound<'_, Controller>],
    plant: Option<&Bound<'_, Plant>>,
    what: &str,
) -> PyResult<()> {
    if let Some(plant) = plant {
        let plant = plant.get();
        if let Some(failure) = plant.failures().and_then(|slot| slot.take()) {
            let note = format!(
                "naive-control: raised by the plant '{}' in derivative(x = {}, f = {}), during \
                 {what}; the study was stopped and returns nothing",
                plant.name,
                shown_state(&failure.state),
                format_number(failure.force),
            );
            return Err(with_note(py, failure.error, note));
        }
    }
    for c in controllers {
        let c = c.get();
        let Some(failure) = c.failures.as_ref().and_then(|slot| slot.take()) else {
            continue;
        };
        let [q1, q2] = failure.first_measurement.map(format_number);
        let note = format!(
            "naive-control: raised by the controller '{}' in evaluate(tau = {} s), in the run \
             whose first measurement was ({q1}, {q2}), during {what}; the study was stopped \
             and returns nothing",
            c.law.name(),
            format_number(failure.tau),
        );
        return Err(with_note(py, failure.error, note));
    }
    Ok(())
}

/// `error` with `note` added (`add_note`, Python 3.11 and later), or, where exceptions have no
/// notes, a `RuntimeError` saying `note` caused by `error`.
pub(crate) fn with_note(py: Python<'_>, error: PyErr, note: String) -> PyErr {
    let value = error.value(py);
    if value.hasattr("add_note").unwrap_or(false)
        && value.call_method1("add_note", (note.clone(),)).is_ok()
    {
        return error;
    }
    let wrapped = PyRuntimeError::new_err(note);
    wrapped.set_cause(py, Some(error));
    wrapped
}

/// The nominal study (the 20 initial conditions on the nominal plant, or `initial` on
/// `plant`) of `controllers`: its results and the seconds the engine took.
#[pyfunction]
#[pyo3(signature = (controllers, *, dt = 1e-3, horizon = 200.0, full_horizon = false,
    mirror_pairs = true, max_steps = DEFAULT_MAX_STEPS, max_memory = 8.0, plant = None,
    initial = None))]
#[allow(clippy::too_many_arguments)]
pub fn nominal(
    py: Python<'_>,
    controllers: Vec<Bound<'_, Controller>>,
    dt: f64,
    horizon: f64,
    full_horizon: bool,
    mirror_pairs: bool,
    max_steps: f64,
    max_memory: f64,
    plant: Option<Bound<'_, Plant>>,
    initial: Option<Vec<Vec<f64>>>,
) -> PyResult<(Py<PyAny>, f64)> {
    let problem = problem(plant.as_ref(), initial).map_err(bad_input)?;
    let request = study_request(
        StudyJob::Nominal,
        dt,
        horizon,
        full_horizon,
        mirror_pairs,
        problem,
    );
    let study = request.study_of(laws(&controllers)).map_err(bad_input)?;
    let limits = work_limits(max_steps, max_memory).map_err(bad_input)?;
    run_study_py(
        py,
        &limits,
        &study,
        (&controllers, plant.as_ref()),
        "the nominal study",
    )
}

/// The test `test` (an id of `test_ids()`) of `controllers` over its grid, or over `values`:
/// its results and the seconds the engine took.
#[pyfunction]
#[pyo3(signature = (test, controllers, *, values = None, m0 = None, seed = 0, dt = 1e-3,
    horizon = 200.0, full_horizon = false, mirror_pairs = true, max_steps = DEFAULT_MAX_STEPS,
    max_memory = 8.0, plant = None, initial = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    py: Python<'_>,
    test: &str,
    controllers: Vec<Bound<'_, Controller>>,
    values: Option<Vec<f64>>,
    m0: Option<Vec<f64>>,
    seed: u64,
    dt: f64,
    horizon: f64,
    full_horizon: bool,
    mirror_pairs: bool,
    max_steps: f64,
    max_memory: f64,
    plant: Option<Bound<'_, Plant>>,
    initial: Option<Vec<Vec<f64>>>,
) -> PyResult<(Py<PyAny>, f64)> {
    let test: TestId = test.parse().map_err(bad_input)?;
    let problem = problem(plant.as_ref(), initial).map_err(bad_input)?;
    let job = StudyJob::Sweep(Sweep {
        values,
        m0,
        // Python's seed is 0 unless given, and 0 is every test's stream without noise too.
        seed: Some(seed).filter(|&s| s != 0),
        ..Sweep::of(test)
    });
    let request = study_request(job, dt, horizon, full_horizon, mirror_pairs, problem);
    let study = request.study_of(laws(&controllers)).map_err(bad_input)?;
    let limits = work_limits(max_steps, max_memory).map_err(bad_input)?;
    run_study_py(
        py,
        &limits,
        &study,
        (&controllers, plant.as_ref()),
        &format!("the {test} sweep"),
    )
}

/// The study file at `path` (TOML, as `naive-control run` reads it), with `set` overrides
/// (`NAME.PARAM=VALUE`, NAME a controller of the file).
#[pyfunction]
#[pyo3(signature = (path, *, set = Vec::new(), max_steps = DEFAULT_MAX_STEPS, max_memory = 8.0))]
pub fn run_file(
    py: Python<'_>,
    path: std::path::PathBuf,
    set: Vec<String>,
    max_steps: f64,
    max_memory: f64,
) -> PyResult<Py<PyAny>> {
    let request = FileRequest {
        path,
        set,
        figures: None,
        shard: None,
        mirror_pairs: true,
    };
    let prepared = request.prepare().map_err(bad_input)?;
    // Too much work is blamed on the file's settings, as the command line blames it.
    limits(max_steps, max_memory)
        .admit(&prepared.work, SettingsFrom::StudyFile)
        .map_err(bad_input)?;
    let file = &prepared.file;
    let study = &file.study;
    let result = run_interruptible(py, |stop| {
        Runner::new(study).stop(&|| stop.requested()).run()
    })?
    .map_err(interrupted)?;
    to_python(py, &file.result(&result))
}

/// One run of `controller` from `q0` on the nominal plant (`q0 = (q1, q2)`), or on `plant`
/// (`q0` its whole initial state), recorded every `every` steps: a dict of numpy arrays `t`,
/// `q1`, `q2` (the plant's first two states), `x` (its whole state, one row per sample), `u`
/// (the command), `u_applied` (after the unit saturation), `xc` (the controller's states, one
/// row per sample) and `run` (the run's figures, as a study's runs have them).
#[pyfunction]
#[pyo3(signature = (controller, q0 = vec![5.0, 0.0], *, dt = 1e-3, horizon = 200.0,
    full_horizon = false, every = 1, max_steps = DEFAULT_MAX_STEPS, plant = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    controller: Bound<'py, Controller>,
    q0: Vec<f64>,
    dt: f64,
    horizon: f64,
    full_horizon: bool,
    every: u64,
    max_steps: f64,
    plant: Option<Bound<'py, Plant>>,
) -> PyResult<Bound<'py, PyDict>> {
    let config = run_settings(dt, horizon, full_horizon)
        .sim_config()
        .map_err(bad_input)?;
    let limits = work_limits(max_steps, 8.0).map_err(bad_input)?;
    let law = controller.get().law.clone();
    if every == 0 {
        return Err(bad_input(ConfigError::OutOfRange {
            name: Setting::Every.into(),
            value: 0.0,
            allowed: "at least 1 (record every step)".into(),
        }));
    }
    let problem = problem(plant.as_ref(), None).map_err(bad_input)?;
    let start = start_of(&problem, &q0, &config).map_err(bad_input)?;
    problem
        .check_plant(std::slice::from_ref(&law), &config)
        .map_err(bad_input)?;
    let condition = Condition::on(problem.plant.clone());
    let work = single_run(&law, &config).map_err(bad_input)?;
    let samples = work.steps / every as f64;
    if samples > MAX_SAMPLES {
        return Err(bad_input(ConfigError::OutOfRange {
            name: Setting::Every.into(),
            value: every as f64,
            allowed: format!(
                "at least {} for up to {} steps (at most {MAX_SAMPLES:e} samples)",
                (work.steps / MAX_SAMPLES).ceil(),
                work.steps
            ),
        }));
    }
    limits.check(&work).map_err(bad_input)?;
    let shown_states = controller.get().shown_states;
    clear_failures(std::slice::from_ref(&controller), plant.as_ref());
    let (result, trajectory) = py.detach(|| {
        let mut recorder = TrajectoryRecorder::new(every, samples as usize + 2);
        let result = Runner::condition(&condition, &law, &config).record(start, &mut recorder);
        (result, recorder.finish())
    });
    raise_python_failure(
        py,
        std::slice::from_ref(&controller),
        plant.as_ref(),
        "simulate",
    )?;
    let out = PyDict::new(py);
    let column = |k: usize| trajectory.body.iter().map(|b| b[k]).collect::<Vec<f64>>();
    out.set_item("t", PyArray1::from_vec(py, trajectory.t.clone()))?;
    out.set_item("q1", PyArray1::from_vec(py, column(0)))?;
    out.set_item("q2", PyArray1::from_vec(py, column(1)))?;
    let order = start.as_slice().len().min(trajectory.plant_dim);
    let whole: Vec<f64> = (0..trajectory.len())
        .flat_map(|i| trajectory.plant_state(i)[..order].iter().copied())
        .collect();
    let whole = PyArray1::from_vec(py, whole).reshape([trajectory.len(), order])?;
    out.set_item("x", whole)?;
    out.set_item("u", PyArray1::from_vec(py, trajectory.command.clone()))?;
    out.set_item(
        "u_applied",
        PyArray1::from_vec(py, trajectory.applied.clone()),
    )?;
    let dim = trajectory.controller_dim;
    let shown = shown_states.map_or(dim, |n| n.min(dim));
    let kept: Vec<f64> = (0..trajectory.len())
        .flat_map(|i| trajectory.controller_state(i)[..shown].iter().copied())
        .collect();
    let states = PyArray1::from_vec(py, kept).reshape([trajectory.len(), shown])?;
    out.set_item("xc", states)?;
    let record = naive_control::experiment::RunRecord::from(&result);
    out.set_item("run", to_python(py, &record)?)?;
    Ok(out)
}

/// The initial state of a run from `q0`: `(q1, q2)` on the paper's plant, checked as the
/// command line checks its start; the whole state of a plant of one's own, checked as a
/// study's initial points are.
fn start_of(
    problem: &Problem,
    q0: &[f64],
    config: &SimConfig,
) -> Result<InitialPoint, ConfigError> {
    if problem.plant.is_the_papers() {
        let &[q1, q2] = q0 else {
            return Err(ConfigError::Malformed {
                what: Setting::Q1.into(),
                text: format!("{q0:?}"),
                reason: format!(
                    "the paper's plant starts from (q1, q2), and {} numbers were given",
                    q0.len()
                ),
            });
        };
        check_start([q1, q2], config)?;
        return Ok([q1, q2].into());
    }
    let at_q0 = |e: ConfigError| match e {
        ConfigError::Malformed { text, reason, .. } => ConfigError::Malformed {
            what: Setting::Q1.into(),
            text,
            reason,
        },
        other => other,
    };
    let point = InitialPoint::new(q0).map_err(|e| at_q0(e.into()))?;
    let checked = Problem {
        initial: Some(vec![point]),
        ..problem.clone()
    };
    checked.initial(config).map_err(at_q0)?;
    Ok(point)
}

/// What Python's `tune` tunes: a Controller, or the name of a law of a study file.
#[derive(FromPyObject)]
pub enum TuneTargetArg<'py> {
    /// a law built in Python
    Built(Bound<'py, Controller>),
    /// a study file's law, by its id or name
    Named(String),
}

/// Tune as `naive-control tune` does, the options checked together by the library's
/// [`TuneSpec`]: `target`'s own parameters on `objective` ("nominal" or "robust") over `params`
/// (default every tunable one), a Controller from its parameters or with `study` the law of
/// that name of the study file (with `set` overrides, `NAME.PARAM=VALUE`, and the file's run
/// settings); or with objective "integrator" the gain `k_I` of the ad hoc integrator (Fig. 9)
/// around the Controller (any law: a built-in one, a law of one's own, a law written in
/// Python), from `integrator`, for the smallest worst steady-state error over the disturbance
/// steps with all 20 nominal runs settling.
#[pyfunction]
#[pyo3(signature = (target, *, objective = "nominal", seed = 0, budget = None, params = None,
    max_chattering = None, integrator = None, study = None, set = Vec::new(), dt = 1e-3,
    horizon = 200.0, max_steps = DEFAULT_MAX_STEPS, plant = None))]
#[allow(clippy::too_many_arguments)]
pub fn tune(
    py: Python<'_>,
    target: TuneTargetArg<'_>,
    objective: &str,
    seed: u64,
    budget: Option<usize>,
    params: Option<Vec<String>>,
    max_chattering: Option<f64>,
    integrator: Option<f64>,
    study: Option<std::path::PathBuf>,
    set: Vec<String>,
    dt: f64,
    horizon: f64,
    max_steps: f64,
    plant: Option<Bound<'_, Plant>>,
) -> PyResult<Py<PyAny>> {
    let objective: TuneObjective = objective.parse().map_err(bad_input)?;
    let problem = problem(plant.as_ref(), None).map_err(bad_input)?;
    let given: Vec<Bound<'_, Controller>> = match &target {
        TuneTargetArg::Built(controller) => vec![controller.clone()],
        TuneTargetArg::Named(_) => Vec::new(),
    };
    let target = match target {
        TuneTargetArg::Built(controller) => {
            if objective != TuneObjective::Integrator {
                check_tunable(controller.get()).map_err(bad_input)?;
            }
            TuneTarget::Given(controller.get().law.clone())
        }
        TuneTargetArg::Named(name) => TuneTarget::Named(name),
    };
    let spec = TuneSpec {
        study,
        set,
        params: params.map(|names| names.join(",")),
        budget,
        seed,
        max_chattering,
        integrator,
        run: run_settings(dt, horizon, false),
        problem,
        ..TuneSpec::new(objective, target)
    };
    let prepared = spec.prepare().map_err(bad_input)?;
    match prepared {
        PreparedTune::Laws(prepared) => {
            limits(max_steps, 8.0)
                .admit(&prepared.work, prepared.from)
                .map_err(bad_input)?;
            let request = &prepared.requests[0];
            let result =
                run_interruptible(py, |stop| tune_until(request, &|| {}, &|| stop.requested()))?
                    .map_err(bad_input)?
                    .map_err(interrupted)?;
            to_python(py, &result)
        }
        PreparedTune::Gain { request, work } => {
            let limits = work_limits(max_steps, 8.0).map_err(bad_input)?;
            limits.check(&work).map_err(bad_input)?;
            clear_failures(&given, plant.as_ref());
            let result = run_interruptible(py, |stop| {
                tune_gain_until(&request, &|| {}, &|| stop.requested())
            });
            raise_python_failure(py, &given, plant.as_ref(), "the integrator's tuning")?;
            to_python(py, &result?.map_err(bad_input)?.map_err(interrupted)?)
        }
    }
}

/// Refuse a law of one's own with no parameter the tuner can set, saying how a Python law
/// gets one.
fn check_tunable(controller: &Controller) -> Result<(), ConfigError> {
    let law = &controller.law;
    let tunable = law
        .definition()
        .param_specs()
        .iter()
        .any(|p| p.search.is_some());
    if law.builtin().is_some() || law.integrator().is_some() || tunable {
        return Ok(());
    }
    let how = if controller.failures.is_some() {
        "a law written in Python has no parameters the tuner can set (its integrator's gain \
         is tuned by objective \"integrator\")"
    } else {
        "name the entries of its matrices to tune and their ranges, \
         state_space(..., tune={\"d[0][0]\": (lo, hi)})"
    };
    Err(ConfigError::Malformed {
        what: Field::named("controller"),
        text: law.name().to_string(),
        reason: format!("it has no parameter to tune: {how}"),
    })
}
