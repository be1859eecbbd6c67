//! Study files: one TOML file describes a whole experiment — run settings, initial
//! conditions, controllers (built-in ones, or linear ones given as matrices or a transfer
//! function), an off-nominal condition and an optional full-factorial sweep — and
//! `naive-control run FILE` runs it (conventions §6.6).
//!
//! ```toml
//! [simulation]
//! dt = 0.001
//! horizon = 200.0
//!
//! [initial_conditions]
//! circle = { radius = 5.0, count = 20 }
//!
//! [[controller]]
//! id = "pd"
//!
//! [[controller]]
//! name = "filtered-pd"
//! measure = "full-state"
//! state_space = { a = [[-5.0]], b = [[0.0, 5.0]], c = [[-1.2]], d = [[-1.0, 0.0]] }
//!
//! [condition]
//! delay = 0.1
//!
//! [sweep]
//! mass = [0.5, 1.0, 2.0]
//! ```
//!
//! Every key is checked before anything runs; an error names the key's full path and its
//! line ([`ConfigError::StudyFile`]). A condition is built with the same constructors as the
//! paper's tests, so a file that asks for one of them gives exactly the runs of that test.

mod initial;
pub mod node;
mod plant;
pub mod report;
mod uncertain;
mod walk;

pub use plant::DEFAULT_PLANT_NAME;
pub use report::{MarginItem, ReportTable};

use crate::report::plane::Plane;
use crate::report::study_figures::StudyFigures;
pub use crate::report::study_figures::{Figure, FIGURE_FILES, MAX_PORTRAIT_PATHS};

use crate::base::{json_number, InitialPoint};
use crate::control::{ControllerId, Sensing, StateSpaceMatrices};
use crate::engine::{AnyController, LawDefinition, LawId, Registry};
use crate::error::{ConfigError, Field as Blamed, LawPart, Matrix, OutputError, Setting, Words};
use crate::experiment::{initial_conditions, Study, StudyKind, StudyResult, Work};
use crate::params::{format_number, SearchRange};
use crate::plant::{PlantModel, PlantSet};
use crate::scenario::{ConditionSpec, Knob, Uncertainty};
use crate::setup::Override;
use crate::sim::SimConfig;
use crate::tuning::TuneRequest;
use serde::{Deserialize, Deserializer, Serialize};
use std::borrow::Cow;
use walk::{Field, Located, Walked};

/// The largest study file read, bytes.
pub const MAX_FILE_BYTES: usize = 1 << 20;
/// The most controllers of a study file.
pub const MAX_CONTROLLERS: usize = 64;
/// The most initial conditions of a study file.
pub const MAX_INITIAL_CONDITIONS: usize = 10_000;
/// The most points of a sweep (the product of its lists' lengths).
pub const MAX_SWEEP_POINTS: usize = 10_000;

/// How `run` prints a study file's results.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OutputFormat {
    /// the study JSON with the sweep's points and the file
    Json,
    /// one row per run
    Csv,
    /// a table per controller and point
    Table,
}

/// A parsed, validated study file, ready to run.
#[derive(Debug, Clone)]
pub struct StudyFile {
    /// the file's name as given (for messages and the echo)
    pub file: String,
    /// the file's text, echoed in the results
    pub text: String,
    /// the study: one condition per sweep point
    pub study: Study,
    /// the plant every condition starts from: the `[plant]`'s, or the paper's
    pub plant: PlantModel,
    /// what the results say of the `[plant]` (`None` for the paper's plant)
    pub plant_echo: Option<PlantEcho>,
    /// the condition the sweep starts from (the `[condition]` table)
    pub condition: ConditionSpec,
    /// the swept keys, in the file's order (the first varies slowest)
    pub swept: Vec<&'static str>,
    /// each swept key's values, in the file's order
    pub swept_values: Vec<Vec<f64>>,
    /// each condition's values of the swept keys
    pub points: Vec<SweepPoint>,
    /// the output format the file asks for
    pub format: Option<OutputFormat>,
    /// whether the file asks for figures (`[output] figures = true`)
    pub figures: bool,
    /// the two plant states the figures draw (`[output] plane`, default `[0, 1]`)
    pub plane: Plane,
    /// whether the figures include the settle map (`[output] settle_map`; `None`: when the
    /// initial conditions are not one circle about the origin)
    pub settle_map: Option<bool>,
    /// the `[uncertain]` keys and their distributions, for `montecarlo` (empty without one)
    pub uncertain: Vec<Uncertainty>,
    /// what `report` adds to the study (the `[report]` table; its defaults without one)
    pub report: ReportTable,
}

/// What a sweep point was: the values of the swept keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepEcho {
    /// the swept keys, the first varying slowest
    pub parameters: Vec<Cow<'static, str>>,
    /// each point's values, in the order of the results' points
    pub points: Vec<SweepPoint>,
}

/// The values of the swept keys at one point, in the file's order; a JSON object.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SweepPoint(pub Vec<(Cow<'static, str>, f64)>);

impl<'de> Deserialize<'de> for SweepPoint {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let pairs = json_number::number_pairs(deserializer)?;
        Ok(SweepPoint(
            pairs.into_iter().map(|(k, v)| (Cow::Owned(k), v)).collect(),
        ))
    }
}

impl Serialize for SweepPoint {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (key, value) in &self.0 {
            map.serialize_entry(key, value)?;
        }
        map.end()
    }
}

impl std::fmt::Display for SweepPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let text: Vec<String> = self
            .0
            .iter()
            .map(|(k, v)| format!("{k} = {}", crate::params::format_number(*v)))
            .collect();
        f.write_str(&text.join(", "))
    }
}

/// The plant of a study file's `[plant]` table, as its results name it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlantEcho {
    /// its name (`"plant"` unless the file names it)
    pub name: String,
    /// its number of states `n`
    pub states: usize,
    /// its number of outputs `p`
    pub outputs: usize,
}

/// The file that produced a result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileEcho {
    /// its name as given
    pub path: String,
    /// its whole text
    pub text: String,
}

/// A study file's results: the study JSON of the other commands, the sweep's points and the
/// file itself (so a result says what produced it). Made by [`StudyFile::result`], it borrows
/// the study's result; read back from its JSON, it owns one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyFileResult<'a> {
    /// the study's results
    #[serde(flatten)]
    pub result: Cow<'a, StudyResult>,
    /// the file's own plant, absent for the paper's
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<PlantEcho>,
    /// the sweep's keys and each point's values
    pub sweep: SweepEcho,
    /// the file
    pub study_file: FileEcho,
}

impl StudyFile {
    /// The study as its figures see it: the file's name, what it holds fixed and what it
    /// sweeps.
    fn figures_of<'a>(&'a self, fixed: Option<&'a str>) -> StudyFigures<'a> {
        StudyFigures {
            file: &self.file,
            study: &self.study,
            fixed,
            swept: &self.swept,
            swept_values: &self.swept_values,
            plane: self.plane,
            settle_map: self.settle_map,
        }
    }

    /// The simulations the figures add to the study's own (see [`StudyFigures::work`]).
    pub fn figure_work(&self) -> Result<Work, ConfigError> {
        self.figures_of(None).work()
    }

    /// Draw the figures of `result` (this file's results) into `dir`, created if missing (see
    /// [`StudyFigures::write`]).
    pub fn write_figures(
        &self,
        dir: &std::path::Path,
        result: &StudyResult,
    ) -> Result<Vec<Figure>, OutputError> {
        let fixed = self.condition.describe(&self.swept);
        self.figures_of(fixed.as_deref()).write(dir, result)
    }

    /// Read the study file at `path` (a regular file of at most [`MAX_FILE_BYTES`], see
    /// [`crate::input`]) and [`StudyFile::parse`] it, named by the path as given.
    pub fn read(
        path: &std::path::Path,
        overrides: &[Override<String>],
    ) -> Result<Self, ConfigError> {
        let text = crate::input::read_text(
            &crate::error::Role::StudyFile.into(),
            path,
            MAX_FILE_BYTES as u64,
        )?;
        Self::parse(&path.display().to_string(), &text, overrides)
    }

    /// Parse and check `text` (the file named `file`), applying `overrides` (`NAME.PARAM=VALUE`,
    /// `NAME` a controller of the file: a built-in id, or the name of a law given by matrices,
    /// whose parameters are its matrices' entries such as `d[0][1]`); nothing runs.
    ///
    /// An override the file refuses is blamed on [`Setting::Set`], which each front end words.
    pub fn parse(
        file: &str,
        text: &str,
        overrides: &[Override<String>],
    ) -> Result<Self, ConfigError> {
        // `--set plant.a[2][2]=-5` reads as an override of a controller `plant`: a condition
        // key sets the condition instead (it wins over a controller of that name)
        let (condition, items): (Vec<&Override<String>>, Vec<&Override<String>>) = overrides
            .iter()
            .partition(|o| Overrides::condition_key(o).is_some());
        let items: Vec<Override<String>> = items.into_iter().cloned().collect();
        let condition: Vec<(Knob, f64)> = condition
            .into_iter()
            .filter_map(|o| Overrides::condition_key(o).map(|knob| (knob, o.value)))
            .collect();
        let overrides = Overrides {
            items: &items,
            condition: &condition,
        };
        let located = |e: Located| {
            let (line, _) = node::line_and_column(text, e.span.start);
            ConfigError::StudyFile {
                file: file.to_string(),
                line,
                key: if e.key.is_empty() {
                    "(file)".to_string()
                } else {
                    e.key
                },
                reason: e.reason,
            }
        };
        if text.len() > MAX_FILE_BYTES {
            return Err(ConfigError::StudyFile {
                file: file.to_string(),
                line: 1,
                key: "(file)".to_string(),
                reason: format!(
                    "{} bytes is more than the limit of {MAX_FILE_BYTES}",
                    text.len()
                )
                .into(),
            });
        }
        let root = node::parse(text).map_err(|e| {
            let (line, _) = node::line_and_column(text, e.span.map_or(0, |s| s.start));
            ConfigError::StudyFile {
                file: file.to_string(),
                line,
                key: "(syntax)".to_string(),
                reason: e.message.into(),
            }
        })?;
        let parts = read(&Field::root(&root), overrides).map_err(located)?;
        Ok(StudyFile {
            file: file.to_string(),
            text: text.to_string(),
            study: parts.study,
            plant: parts.plant,
            plant_echo: parts.plant_echo,
            condition: parts.condition,
            swept: parts.swept,
            swept_values: parts.swept_values,
            points: parts.points,
            format: parts.format.format,
            figures: parts.format.figures,
            plane: parts.format.plane,
            settle_map: parts.format.settle_map,
            uncertain: parts.uncertain,
            report: parts.report,
        })
    }

    /// The tuning of the file's controller `name` under the paper's objective (the worst
    /// settling time from the 20 initial conditions of the paper on the nominal plant,
    /// conventions §5), from its parameters in the file, with the file's run settings. A law
    /// given by matrices is tuned over the entries its `tune` table names.
    pub fn tune_request(&self, name: &str) -> Result<TuneRequest, ConfigError> {
        let names = || {
            self.study
                .controllers
                .iter()
                .map(|c| c.name())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let controller = self
            .study
            .controllers
            .iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| ConfigError::Malformed {
                what: Setting::Controller.into(),
                text: name.to_string(),
                reason: format!(
                    "the study file {} has no such controller (it has: {})",
                    self.file,
                    names()
                ),
            })?;
        if controller.integrator().is_some() {
            return Err(ConfigError::Malformed {
                what: Setting::Controller.into(),
                text: name.to_string(),
                reason: "the tuner tunes a law without the ad hoc integrator: remove its \
                         integrator key to tune it"
                    .into(),
            });
        }
        // the tuner's runs start from the paper's (q1, q2), which the plant's initial points
        // must be
        if let Some(plant) = self
            .plant_echo
            .as_ref()
            .filter(|_| self.plant.initial_dimension() != 2)
        {
            return Err(ConfigError::Malformed {
                what: Setting::Controller.into(),
                text: name.to_string(),
                reason: format!(
                    "the tuner's objective starts from the paper's 20 initial conditions (q1, \
                     q2), and the file's plant '{}' has {} states: a plant of one's own is tuned \
                     on only when it has two",
                    plant.name, plant.states
                ),
            });
        }
        let params = controller.params().clone();
        if controller.builtin().is_none() && params.specs().iter().all(|s| s.search.is_none()) {
            let registered = Registry::installed().find_law(controller.name()).is_some();
            return Err(ConfigError::Malformed {
                what: Setting::Controller.into(),
                text: name.to_string(),
                reason: if registered {
                    "none of its parameters has a search range: the program's law gives its \
                     tunable parameters one (ParamSpec::tuned)"
                } else {
                    "no entry of its matrices is tunable: name the entries to tune and their \
                     ranges, e.g. tune = { \"d[0][1]\" = [0.1, 10.0] }"
                }
                .into(),
            });
        }
        Ok(TuneRequest {
            base: params,
            config: self.study.config,
            ..TuneRequest::for_law(controller.definition().clone(), self.plant.clone())
        })
    }

    /// Attach the sweep's points and the file to the study's results.
    pub fn result<'a>(&self, result: &'a StudyResult) -> StudyFileResult<'a> {
        StudyFileResult {
            result: Cow::Borrowed(result),
            plant: self.plant_echo.clone(),
            sweep: SweepEcho {
                parameters: self.swept.iter().map(|&key| Cow::Borrowed(key)).collect(),
                points: self.points.clone(),
            },
            study_file: FileEcho {
                path: self.file.clone(),
                text: self.text.clone(),
            },
        }
    }
}

struct Parts {
    study: Study,
    plant: PlantModel,
    plant_echo: Option<PlantEcho>,
    condition: ConditionSpec,
    swept: Vec<&'static str>,
    swept_values: Vec<Vec<f64>>,
    points: Vec<SweepPoint>,
    format: Output,
    uncertain: Vec<Uncertainty>,
    report: ReportTable,
}

/// The `[output]` table.
#[derive(Debug, Default)]
struct Output {
    format: Option<OutputFormat>,
    figures: bool,
    plane: Plane,
    settle_map: Option<bool>,
}

/// The most swept keys a figure shows: a line plot for one, a heat map for two.
pub const MAX_FIGURE_KEYS: usize = 2;

const TOP: &[&str] = &[
    "simulation",
    "plant",
    "initial_conditions",
    "controller",
    "condition",
    "sweep",
    "uncertain",
    "output",
    "report",
];

/// The overrides a file is read with: of its controllers' parameters, and of condition
/// keys (`plant.a[2][2]=-5`), which replace the `[condition]`'s values.
#[derive(Debug, Clone, Copy)]
struct Overrides<'a> {
    items: &'a [Override<String>],
    condition: &'a [(Knob, f64)],
}

impl Overrides<'_> {
    /// The condition key an override `NAME.PARAM=VALUE` names as a whole, if it names one.
    fn condition_key(item: &Override<String>) -> Option<Knob> {
        Knob::from_key(&format!("{}.{}", item.controller, item.param))
    }
}

/// The reason an override given with the file is refused: blamed on the setting that gave it.
fn refused_override(error: ConfigError) -> Words {
    Words::new().field(Setting::Set).text(format!(": {error}"))
}

fn read(root: &Field<'_>, overrides: Overrides<'_>) -> Walked<Parts> {
    let top = root.table(TOP)?;
    let config = match top.get("simulation") {
        Some(field) => simulation(&field)?,
        None => SimConfig::default(),
    };
    let plant = top
        .get("plant")
        .map(|field| plant::read(&field, &config))
        .transpose()?;
    let model = match &plant {
        Some(table) => table.model.clone(),
        None => PlantModel::default(),
    };
    let dimension = model.initial_dimension();
    let initial = match top.get("initial_conditions") {
        Some(field) => initial_points(&field, dimension, &config)?,
        None if dimension >= 2 => initial_conditions()
            .iter()
            .map(|point| paper_point(point, dimension).map_err(|e| root.error(e.to_string())))
            .collect::<Walked<Vec<_>>>()?,
        None => {
            let at = top.get("plant").unwrap_or_else(|| root.clone());
            return Err(at.error(format!(
                "the paper's circle of initial conditions lies in the plane of the first two \
                 states, and the plant has {dimension}: give [initial_conditions] points, a \
                 grid or a box"
            )));
        }
    };
    let outputs = plant.as_ref().map(|table| Outputs {
        plant: &table.name,
        count: table.outputs,
    });
    let controllers = controllers(&top.require("controller")?, overrides, outputs)?;
    let (mut base, condition_fields) = match top.get("condition") {
        Some(field) => condition(&field)?,
        None => (ConditionSpec::default(), Vec::new()),
    };
    let sweep = match top.get("sweep") {
        Some(field) => sweep(&field)?,
        None => Vec::new(),
    };
    for &(knob, value) in overrides.condition {
        if let Some((_, _, field)) = sweep.iter().find(|(k, _, _)| *k == knob) {
            return Err(field.error(Words::new().field(Setting::Set).text(format!(
                " {}={}: the [sweep] varies the key, so a value given with the file cannot fix it",
                knob.key(),
                format_number(value)
            ))));
        }
        base.set(knob, value);
    }
    let report = match top.get("report") {
        Some(field) => {
            let names: Vec<&str> = controllers.iter().map(|c| c.name()).collect();
            report::read(&field, &names)?
        }
        None => ReportTable::default(),
    };
    let format = match top.get("output") {
        Some(field) => output(&field, dimension)?,
        None => Output::default(),
    };
    let uncertain = match top.get("uncertain") {
        Some(field) if !sweep.is_empty() => {
            return Err(field.error(
                "a study samples its [uncertain] keys (montecarlo) or sweeps its [sweep] keys \
                 (run), not both",
            ))
        }
        Some(field) => {
            let keys = uncertain::read(&field)?;
            let uncertain: Vec<Uncertainty> = keys.iter().map(|(u, _)| *u).collect();
            // Checked here, where each key's line is known, rather than by the Monte Carlo.
            let problem = crate::robustness::montecarlo::uncertain_problem(
                &model, &base, &uncertain, &config,
            );
            if let Some((k, reason)) = problem {
                return Err(keys[k].1.error(reason));
            }
            uncertain
        }
        None => Vec::new(),
    };
    if format.figures && sweep.len() > MAX_FIGURE_KEYS {
        let figures = top
            .get("output")
            .and_then(|o| o.open_table().ok()?.get("figures"))
            .unwrap_or_else(|| root.clone());
        return Err(figures.error(format!(
            "figures show a sweep of up to {MAX_FIGURE_KEYS} keys (a line plot for one, a heat \
             map for two), and this one has {}",
            sweep.len()
        )));
    }
    let swept: Vec<&'static str> = sweep.iter().map(|(knob, _, _)| knob.key()).collect();
    let mut conditions = Vec::new();
    let mut points = Vec::new();
    for index in 0..sweep.iter().map(|(_, v, _)| v.len()).product::<usize>() {
        let mut spec = base.clone();
        let mut point = SweepPoint::default();
        let mut rest = index;
        let mut chosen = vec![0.0; sweep.len()];
        for (i, (_, values, _)) in sweep.iter().enumerate().rev() {
            chosen[i] = values[rest % values.len()];
            rest /= values.len();
        }
        for ((knob, _, _), &value) in sweep.iter().zip(&chosen) {
            spec.set(*knob, value);
            point.0.push((Cow::Borrowed(knob.key()), value));
        }
        // an error at a sweep point names the swept key, else the value given with the file,
        // else the condition's
        let blame = |knob: Knob, reason: String| -> Located {
            if let Some((_, _, field)) = sweep.iter().find(|(k, _, _)| *k == knob) {
                return field.error(format!("at {point}: {reason}"));
            }
            if let Some((_, value)) = overrides.condition.iter().find(|(k, _)| *k == knob) {
                return root.error(Words::new().field(Setting::Set).text(format!(
                    " {}={}: {reason}",
                    knob.key(),
                    format_number(*value)
                )));
            }
            match condition_fields.iter().find(|(k, _)| *k == knob) {
                Some((_, field)) => field.error(reason),
                None => root.error(reason),
            }
        };
        if let Err((knob, reason)) = spec.check_combination() {
            return Err(blame(knob, reason));
        }
        let mut condition = spec
            .condition_on(&model, &config)
            .map_err(|(knob, e)| blame(knob, e.to_string()))?;
        if let Err(e) = crate::experiment::check_reference(&condition) {
            let knob = [Knob::ReferenceSine, Knob::ReferenceFrequency]
                .into_iter()
                .find(|k| spec.has(*k))
                .unwrap_or(Knob::ReferenceStep);
            return Err(blame(knob, e.to_string()));
        }
        // A point's value is its first swept key's, the appendage's mass being a family;
        // its family is the next swept key, so a two-key sweep is told apart in every format.
        let value_at = sweep
            .iter()
            .position(|(knob, _, _)| *knob != Knob::AppendageMass)
            .or(if sweep.is_empty() { None } else { Some(0) });
        condition.value = value_at.map(|k| chosen[k]);
        // (The appendage's mass keeps the family the paper's test gives it, `m0`.)
        if let Some(k) = (0..sweep.len()).find(|&k| Some(k) != value_at) {
            if sweep[k].0 != Knob::AppendageMass {
                condition.family = Some((sweep[k].0.key(), chosen[k]));
            }
        }
        conditions.push(condition);
        points.push(point);
    }
    let parameter = (!swept.is_empty()).then(|| swept.join(" × "));
    let plant_echo = plant.as_ref().map(|table| PlantEcho {
        name: table.name.clone(),
        states: table.states,
        outputs: table.outputs,
    });
    Ok(Parts {
        plant: model,
        plant_echo,
        study: Study {
            test: StudyKind::File,
            parameter,
            conditions,
            controllers,
            config,
            initial,
            mirror_pairs: true,
        },
        condition: base,
        swept,
        swept_values: sweep.iter().map(|(_, values, _)| values.clone()).collect(),
        points,
        format,
        uncertain,
        report,
    })
}

fn simulation(field: &Field<'_>) -> Walked<SimConfig> {
    let table = field.table(&["dt", "horizon", "settle_radius", "early_stop"])?;
    let defaults = SimConfig::default();
    let dt_field = table.get("dt");
    let dt = dt_field.as_ref().map_or(Ok(defaults.dt), Field::positive)?;
    let horizon_field = table.get("horizon");
    let horizon = horizon_field
        .as_ref()
        .map_or(Ok(defaults.horizon), Field::positive)?;
    let mut config = SimConfig::new(dt, horizon).map_err(|e| {
        let at = match &e {
            ConfigError::OutOfRange { name, .. } if *name == Blamed::Setting(Setting::Horizon) => {
                horizon_field.as_ref()
            }
            _ => dt_field.as_ref(),
        };
        at.unwrap_or(field).error(e.to_string())
    })?;
    if let Some(radius) = table.get("settle_radius") {
        let value = radius.positive()?;
        if value >= crate::experiment::INITIAL_RADIUS {
            return Err(radius.error(format!(
                "{} is out of range: the settling circle must be smaller than the circle of \
                 initial conditions (radius {})",
                crate::params::format_number(value),
                crate::experiment::INITIAL_RADIUS
            )));
        }
        config.settle_radius = value;
    }
    if let Some(early) = table.get("early_stop") {
        config.early_stop = early.boolean()?;
    }
    Ok(config)
}

/// The initial conditions of `[initial_conditions]` at `field` ([`initial::read`]), each of
/// `dimension` states and within the divergence bound, blamed on the key that gave it.
fn initial_points(
    field: &Field<'_>,
    dimension: usize,
    config: &SimConfig,
) -> Walked<Vec<InitialPoint>> {
    let points = initial::read(field, dimension)?;
    let mut initial = Vec::with_capacity(points.len());
    for (x0, at) in &points {
        let point = InitialPoint::new(x0).map_err(|e| at.error(e.to_string()))?;
        if let Some(problem) = crate::experiment::initial_state_problem(point.as_slice(), config) {
            return Err(at.error(problem));
        }
        initial.push(point);
    }
    Ok(initial)
}

/// The paper's initial point `(q1, q2)` as a whole initial state of `dimension ≥ 2` states:
/// the first two there, the others zero.
fn paper_point(point: &InitialPoint, dimension: usize) -> Result<InitialPoint, ConfigError> {
    let mut x0 = vec![0.0; dimension];
    x0[..2].copy_from_slice(&point.first_two());
    Ok(InitialPoint::new(&x0)?)
}

/// What the laws of a file with a `[plant]` may read: that plant's outputs.
#[derive(Debug, Clone, Copy)]
struct Outputs<'a> {
    /// the plant's name
    plant: &'a str,
    /// how many outputs it has
    count: usize,
}

impl Outputs<'_> {
    /// What a law given by matrices reads when its `measure` is omitted: every output, the
    /// first one or two read as the paper's laws read them (the way its parameter table is
    /// read back, [`StateSpaceMatrices::from_params`]).
    fn sensing(self) -> Sensing {
        match self.count {
            1 => Sensing::Position,
            2 => Sensing::FullState,
            m => Sensing::Outputs(m),
        }
    }

    /// Why `law` cannot run on the plant, if it cannot ([`Sensing::problem`]).
    fn problem(self, law: &AnyController) -> Option<String> {
        let sensing = law.law().sensing();
        sensing.problem(self.count).map(|reason| {
            format!(
                "the controller '{}' cannot run on the plant '{}': {reason}{}",
                law.name(),
                self.plant,
                match sensing {
                    Sensing::FullState if law.builtin().is_some() => {
                        " (a built-in full-state law reads outputs 1 and 2 as position and \
                         velocity: give the plant's c those two rows, or choose a position law \
                         such as lqg-of)"
                    }
                    _ => "",
                }
            )
        })
    }
}

fn controllers(
    field: &Field<'_>,
    overrides: Overrides<'_>,
    outputs: Option<Outputs<'_>>,
) -> Walked<Vec<AnyController>> {
    let items = field.items()?;
    if items.is_empty() || items.len() > MAX_CONTROLLERS {
        return Err(field.error(format!(
            "expected 1 to {MAX_CONTROLLERS} [[controller]] tables, found {}",
            items.len()
        )));
    }
    let mut built: Vec<(AnyController, Field<'_>)> = Vec::new();
    for item in &items {
        let law = controller(item, overrides, outputs)?;
        if let Some(problem) = outputs.and_then(|o| o.problem(&law)) {
            return Err(item.error(problem));
        }
        if let Some((_, first)) = built.iter().find(|(c, _)| c.name() == law.name()) {
            return Err(item.error(format!(
                "a second controller named '{}' (the first is {}): give each a name of its own",
                law.name(),
                first.path()
            )));
        }
        built.push((law, item.clone()));
    }
    if let Some(stray) = overrides
        .items
        .iter()
        .find(|o| !built.iter().any(|(c, _)| c.name() == o.controller))
    {
        return Err(field.error(format!(
            "the override {}.{}={} names a controller the file does not have",
            stray.controller, stray.param, stray.value
        )));
    }
    Ok(built.into_iter().map(|(c, _)| c).collect())
}

const BUILTIN_KEYS: &[&str] = &["id", "set", "integrator"];
const LINEAR_KEYS: &[&str] = &["name", "measure", "state_space", "tf", "tune", "integrator"];

fn controller(
    item: &Field<'_>,
    overrides: Overrides<'_>,
    outputs: Option<Outputs<'_>>,
) -> Walked<AnyController> {
    let probe = item.open_table()?;
    let law = match (probe.get("id"), probe.get("name")) {
        (Some(id_field), None) => {
            let table = item.table(BUILTIN_KEYS)?;
            let id: LawId = id_field
                .string()?
                .parse()
                .map_err(|e: ConfigError| id_field.error(e.to_string()))?;
            let mut params = id.nominal_params();
            if let Some(set) = table.get("set") {
                for (name, value) in set.open_table()?.entries() {
                    params
                        .set(name, value.number()?)
                        .map_err(|e| value.error(e.to_string()))?;
                }
            }
            for o in overrides.items.iter().filter(|o| o.controller == id.name()) {
                params
                    .set(&o.param, o.value)
                    .map_err(|e| item.error(refused_override(e)))?;
            }
            id.build(&params).map_err(|e| item.error(e.to_string()))?
        }
        (None, Some(name_field)) => {
            let table = item.table(LINEAR_KEYS)?;
            linear(&table, &name_field, overrides, outputs)?
        }
        (Some(_), Some(name_field)) => {
            return Err(name_field.error(
                "a controller has an id (a built-in law) or a name (a law given by its \
                 matrices), not both",
            ))
        }
        (None, None) => {
            return Err(item.error(
                "missing key 'id' (a built-in law, e.g. id = \"pd\") or 'name' (a law given \
                 by state_space or tf)",
            ))
        }
    };
    match item.open_table()?.get("integrator") {
        Some(gain) => {
            let value = gain.non_negative()?;
            law.with_integrator(value)
                .map_err(|e| gain.error(e.to_string()))
        }
        None => Ok(law),
    }
}

/// A name of one's own ([`crate::engine::law_name_problem`]).
fn law_name(field: &Field<'_>) -> Walked<String> {
    let name = field.string()?;
    if let Some(problem) = crate::engine::law_name_problem(name) {
        return Err(field.error(match name.parse::<ControllerId>() {
            Ok(_) => format!("{problem}: write id = \"{name}\" to use it, or choose another name"),
            Err(_) => problem,
        }));
    }
    Ok(name.to_string())
}

fn linear(
    table: &walk::Table<'_>,
    name_field: &Field<'_>,
    overrides: Overrides<'_>,
    outputs: Option<Outputs<'_>>,
) -> Walked<AnyController> {
    let name = law_name(name_field)?;
    let measure = table
        .get("measure")
        .map(|m| {
            m.choice(&["full-state", "position"]).map(|i| {
                if i == 0 {
                    Sensing::FullState
                } else {
                    Sensing::Position
                }
            })
        })
        .transpose()?;
    let matrices = match (table.get("state_space"), table.get("tf")) {
        (Some(ss), None) => {
            // Without a [plant] the law says what it reads; with one, it reads the plant's
            // outputs unless it says otherwise.
            let sensing = match (measure, outputs) {
                (Some(sensing), _) => sensing,
                (None, Some(outputs)) => outputs.sensing(),
                (None, None) => {
                    return Err(table
                        .require("measure")
                        .err()
                        .unwrap_or_else(|| ss.error("missing key 'measure'")))
                }
            };
            let parts = ss.table(&["a", "b", "c", "d", "dt"])?;
            let matrix = |key: &str| -> Walked<Vec<Vec<f64>>> {
                parts.get(key).map_or(Ok(Vec::new()), |f| f.matrix())
            };
            let d_field = parts.require("d")?;
            let (a, b, c, d) = (matrix("a")?, matrix("b")?, matrix("c")?, d_field.matrix()?);
            let matrices = StateSpaceMatrices::new(sensing, a, b, c, d).map_err(|e| {
                let which = match &e {
                    ConfigError::Malformed {
                        what: Blamed::LawPart(part),
                        ..
                    }
                    | ConfigError::OutOfRange {
                        name: Blamed::LawPart(part),
                        ..
                    } => part.matrix(),
                    _ => None,
                }
                .unwrap_or(Matrix::D)
                .key();
                let at = parts.get(which).unwrap_or_else(|| ss.clone());
                Located {
                    key: format!("{}.{which}", ss.path()),
                    ..at.error(e.to_string())
                }
            })?;
            discrete(matrices, parts.get("dt"))?
        }
        (None, Some(tf)) => {
            if let (Some(Sensing::FullState), Some(m)) = (measure, table.get("measure")) {
                return Err(m.error(
                    "a transfer function is of a position-only design: measure = \"position\"",
                ));
            }
            let parts = tf.table(&["num", "den", "dt"])?;
            let num_field = parts.require("num")?;
            let den_field = parts.require("den")?;
            let (num, den) = (num_field.numbers()?, den_field.numbers()?);
            let matrices = StateSpaceMatrices::from_transfer_function(&num, &den).map_err(|e| {
                let at = match &e {
                    ConfigError::Malformed {
                        what: Blamed::LawPart(LawPart::Numerator),
                        ..
                    } => &num_field,
                    _ => &den_field,
                };
                at.error(e.to_string())
            })?;
            discrete(matrices, parts.get("dt"))?
        }
        (Some(_), Some(tf)) => {
            return Err(tf.error("give the law as state_space or as tf, not both"));
        }
        (None, None) => {
            return Err(table.field().error(
                "missing key 'state_space' (matrices a, b, c, d) or 'tf' (num, den) for a law \
                 given by name",
            ))
        }
    };
    let mut search: Vec<(String, SearchRange)> = Vec::new();
    if let Some(tune) = table.get("tune") {
        for (entry, range) in tune.open_table()?.entries() {
            let bounds = range.numbers_of(2)?;
            let searched = matrices
                .search_range(entry, bounds[0], bounds[1])
                .map_err(|reason| range.error(reason))?;
            search.push((entry.to_string(), searched));
        }
    }
    let definition = LawDefinition::state_space(&name, &matrices, &|entry| {
        search.iter().find(|(n, _)| n == entry).map(|(_, r)| *r)
    })
    .map_err(|e| name_field.error(e.to_string()))?;
    let mut params = definition.nominal_params();
    for o in overrides.items.iter().filter(|o| o.controller == name) {
        params
            .set(&o.param, o.value)
            .map_err(|e| name_field.error(refused_override(e)))?;
    }
    definition
        .build(&params)
        .map_err(|e| name_field.error(e.to_string()))
}

/// `matrices` as a discrete-time law if its table gives `dt` (conventions §3.11).
fn discrete<'n>(
    matrices: StateSpaceMatrices,
    period: Option<Field<'n>>,
) -> Walked<StateSpaceMatrices> {
    match period {
        None => Ok(matrices),
        Some(field) => matrices
            .discrete(field.number()?)
            .map_err(|e| field.error(e.to_string())),
    }
}

/// The condition and, for each knob it sets, where (so a later error can point there).
fn condition<'n>(field: &Field<'n>) -> Walked<(ConditionSpec, Vec<(Knob, Field<'n>)>)> {
    // a plant's entries are keys too ("plant.a[2][2]" = -5), checked against the plant later
    let entries: Vec<&str> = field
        .open_table()?
        .entries()
        .iter()
        .map(|(key, _)| *key)
        .filter(|key| Knob::from_key(key).is_some_and(Knob::is_plant_entry))
        .collect();
    let table = field.table(
        &[
            &[
                "mass",
                "pole_imag",
                "pole_real",
                "appendage",
                "delay",
                "noise",
                "rate_limit",
                "backlash",
                "dead_zone",
                "relay",
                "disturbance",
                "reference",
                "sample_period",
                "sample_phase",
                "computation_delay",
                "adc_bits",
                "adc_range",
                "dac_bits",
                "converter_bits",
                "jitter",
            ][..],
            &entries,
        ]
        .concat(),
    )?;
    let mut spec = ConditionSpec::default();
    let mut fields = Vec::new();
    let mut set = |knob: Knob, value: &Field<'n>| -> Walked<()> {
        spec.set(knob, value.number()?);
        fields.push((knob, value.clone()));
        Ok(())
    };
    let mut relay = false;
    let mut seed = 0;
    let mut jitter_seed = 0;
    for (key, value) in table.entries() {
        match *key {
            "relay" => relay = value.boolean()?,
            "appendage" => {
                let parts = value.table(&["m0", "k"])?;
                set(Knob::AppendageMass, &parts.require("m0")?)?;
                set(Knob::AppendageStiffness, &parts.require("k")?)?;
            }
            "noise" => {
                let parts = value.table(&["sigma", "seed"])?;
                set(Knob::NoiseSigma, &parts.require("sigma")?)?;
                if let Some(given) = parts.get("seed") {
                    seed = given.integer_in(0, i64::MAX)? as u64;
                }
            }
            "jitter" => {
                let parts = value.table(&["sigma", "seed"])?;
                set(Knob::JitterSigma, &parts.require("sigma")?)?;
                if let Some(given) = parts.get("seed") {
                    jitter_seed = given.integer_in(0, i64::MAX)? as u64;
                }
            }
            "disturbance" | "reference" => {
                let parts = value.table(&["step", "sine", "frequency"])?;
                for (part, v) in parts.entries() {
                    let knob = Knob::from_key(&format!("{key}.{part}"))
                        .ok_or_else(|| v.error("unknown signal key"))?;
                    set(knob, v)?;
                }
                if parts.get("step").is_none() && parts.get("sine").is_none() {
                    return Err(value.error(format!(
                        "{key} needs step = amplitude or sine = amplitude (with frequency, Hz)"
                    )));
                }
            }
            scalar => {
                let knob = Knob::from_key(scalar).ok_or_else(|| value.error("unknown key"))?;
                set(knob, value)?;
            }
        }
    }
    spec.relay = relay;
    spec.seed = seed;
    spec.jitter_seed = jitter_seed;
    Ok((spec, fields))
}

/// The condition keys of a table such as `[sweep]`, each with its field: a key is written
/// `key = …` or, for a dotted key, as a table (`appendage = { k = … }` for `appendage.k`);
/// `is_leaf` tells a value of a key from such a table. `purpose` ends the message for an
/// unknown key ("to sweep").
fn condition_keys<'n>(
    field: &Field<'n>,
    is_leaf: &dyn Fn(&Field<'n>) -> bool,
    purpose: &str,
) -> Walked<Vec<(Knob, Field<'n>)>> {
    let mut keys = Vec::new();
    let mut push = |key: String, value: Field<'n>| -> Walked<()> {
        let knob = Knob::from_key(&key).ok_or_else(|| {
            value.error(format!(
                "the condition has no parameter '{key}' {purpose} (it has: {})",
                Knob::known_keys()
            ))
        })?;
        keys.push((knob, value));
        Ok(())
    };
    for (key, value) in field.open_table()?.entries() {
        if is_leaf(value) {
            push(key.to_string(), value.clone())?;
        } else {
            for (inner, v) in value.open_table()?.entries() {
                push(format!("{key}.{inner}"), v.clone())?;
            }
        }
    }
    Ok(keys)
}

/// The swept keys and their values; a swept key replaces the condition's value of it.
fn sweep<'n>(field: &Field<'n>) -> Walked<Vec<(Knob, Vec<f64>, Field<'n>)>> {
    let mut lists = Vec::new();
    let is_leaf = |value: &Field<'n>| !matches!(value.node().value, node::Value::Table(_));
    let flat = condition_keys(field, &is_leaf, "to sweep")?;
    if flat.is_empty() {
        return Err(field.error("a [sweep] needs at least one key = [values]"));
    }
    let mut points = 1usize;
    for (knob, value) in flat {
        let values = value.numbers()?;
        if values.is_empty() {
            return Err(value.error("a swept key needs at least one value"));
        }
        points = points.saturating_mul(values.len());
        if points > MAX_SWEEP_POINTS {
            return Err(value.error(format!("the sweep has more than {MAX_SWEEP_POINTS} points")));
        }
        lists.push((knob, values, value));
    }
    Ok(lists)
}

/// The `[output]` table, its `plane` checked against initial states of `dimension`
/// components.
fn output(field: &Field<'_>, dimension: usize) -> Walked<Output> {
    let table = field.table(&["format", "figures", "plane", "settle_map"])?;
    let format = table
        .get("format")
        .map(|f| {
            f.choice(&["json", "csv", "table"]).map(|i| match i {
                0 => OutputFormat::Json,
                1 => OutputFormat::Csv,
                _ => OutputFormat::Table,
            })
        })
        .transpose()?;
    let figures = table
        .get("figures")
        .map(|f| f.boolean())
        .transpose()?
        .unwrap_or(false);
    let plane = table
        .get("plane")
        .map(|f| plane(&f, dimension))
        .transpose()?
        .unwrap_or_default();
    let settle_map = table.get("settle_map").map(|f| f.boolean()).transpose()?;
    Ok(Output {
        format,
        figures,
        plane,
        settle_map,
    })
}

/// `plane = [i, j]`: two different plant states, by index from 0, below `dimension`.
fn plane(field: &Field<'_>, dimension: usize) -> Walked<Plane> {
    let items = field.items()?;
    let [across, up] = items.as_slice() else {
        return Err(field.error(format!(
            "expected two state indices [i, j], found {}",
            items.len()
        )));
    };
    let index = |f: &Field<'_>| f.integer_in(0, i64::from(u32::MAX)).map(|i| i as usize);
    let indices = [index(across)?, index(up)?];
    Plane::new(indices, dimension).map_err(|reason| field.error(reason))
}
