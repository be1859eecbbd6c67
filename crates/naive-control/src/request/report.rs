//! `report FILE`: a study file's report into a folder (conventions §6.9), every part checked
//! and its work summed before anything runs, then run, written into a staging folder and
//! swapped in whole as `reproduce` is.

use super::key_margins::{KeyMarginsRequest, PreparedKeyMargins};
use super::margins::{MarginsSource, PreparedMargins};
use super::montecarlo::{MonteCarloRequest, PreparedMonteCarlo};
use super::uncertain::{UncertainFrom, UncertainSource};
use super::worst_case::{PreparedWorstCase, WorstCaseRequest};
use super::{set_items, Setting, SettingsFrom};
use crate::error::{ConfigError, Field, OutputError, Role};
use crate::experiment::suite::TestId;
use crate::experiment::{Runner, Study, Work};
use crate::report::study_report::{
    finish, render, MarginsRecord, MonteCarloRecord, StudyAbout, StudyReportData,
    StudyReportLabels, TuningRecord,
};
use crate::report::{check_report_dir, commit_report, staged, SectionSummary};
use crate::robustness::montecarlo::RerunCommand;
use crate::robustness::{margins_work, sides_of, ControllerWorst, MarginSide, Tolerance};
use crate::sim::SimConfig;
use crate::study_file::{MarginItem, StudyFile};
use crate::tuning::{TuneRequest, TuneResult};
use std::path::PathBuf;

/// How the front end words the commands a report names: each stands for one part of the
/// report run alone, so a reader can run it again.
#[derive(Debug, Clone, Copy)]
pub struct ReportWords {
    /// the command that finds the margins of `items` (tests, or condition keys when the
    /// second argument says so) of the file at `file` with the tolerance given
    pub margins: fn(file: &str, items: &[&str], keys: bool, tol: f64) -> String,
    /// the command that runs the file's Monte Carlo of `samples` samples
    pub montecarlo: fn(file: &str, samples: u64) -> String,
    /// the command that re-runs one sample of a Monte Carlo run by a command
    pub rerun: RerunCommand,
    /// the command that searches the file's worst case
    pub worst_case: fn(file: &str) -> String,
    /// the command that simulates a worst point again, and the point's own arguments
    pub worst_point: fn(file: &str, worst: &ControllerWorst) -> (String, Vec<String>),
    /// the command that runs the file's study with a tuning's values
    pub tuned_run: fn(file: &str, result: &TuneResult) -> String,
    /// the command that runs a tuning again
    pub tune_again: fn(file: &str, result: &TuneResult) -> String,
}

/// A report job.
#[derive(Debug, Clone)]
pub struct ReportRequest {
    /// the study file
    pub path: PathBuf,
    /// `NAME.PARAM=VALUE` overrides of its controllers and condition
    pub set: Vec<String>,
    /// the report's folder
    pub out: PathBuf,
    /// the relative tolerance of the margins
    pub margin_tol: f64,
    /// evaluations per tuned controller
    pub tune_budget: usize,
    /// the Monte Carlo's samples (`None`: the file's `[report] samples`)
    pub samples: Option<u64>,
    /// the command that made the report, as its front end writes it
    pub command: String,
    /// when the report was made, as its front end writes the time
    pub made_at: String,
    /// the commands the report names
    pub words: ReportWords,
}

/// A report checked, with every part it runs and their work.
pub struct PreparedReport {
    /// the study file
    pub file: StudyFile,
    /// the report's folder
    pub out: PathBuf,
    /// the nominal study: the file's condition without its sweep
    pub nominal: Study,
    /// the same study at half the step (conventions §1.8)
    pub nominal_half: Study,
    /// the file's sweep, if it has one
    pub sweep: Option<Study>,
    /// the tests' margins
    pub margins: Option<PreparedMargins>,
    /// the condition keys' margins
    pub key_margins: Option<PreparedKeyMargins>,
    /// the tests left out, with why
    pub left_out: Vec<(String, String)>,
    /// the Monte Carlo
    pub montecarlo: Option<PreparedMonteCarlo>,
    /// the worst case
    pub worst_case: Option<PreparedWorstCase>,
    /// the tunings
    pub tuning: Vec<TuneRequest>,
    /// the work of every part
    pub work: Work,
    request: ReportRequest,
}

/// The report folder of the study file at `path` by default: its name without `.toml`, then
/// `-report` (beside `run`'s `-figures`, in the current folder).
pub fn default_report_dir(path: &std::path::Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or("study".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from(format!("{stem}-report"))
}

/// What the report says of `file`.
fn about(file: &StudyFile) -> StudyAbout {
    StudyAbout {
        name: file.file.clone(),
        text: file.text.clone(),
        fixed: file.condition.describe(&[]),
        fixed_in_sweep: file.condition.describe(&file.swept),
        swept: file.swept.clone(),
        swept_values: file.swept_values.clone(),
        points: file
            .points
            .iter()
            .map(|point| {
                point
                    .0
                    .iter()
                    .map(|(key, v)| format!("{key} = {}", crate::params::format_number(*v)))
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .collect(),
        sweep_study: file.study.clone(),
        plane: file.plane,
        settle_map: file.settle_map,
        plant: file
            .plant_echo
            .as_ref()
            .map(|p| (p.name.clone(), p.states, p.outputs)),
        uncertain: file.uncertain.iter().map(|u| u.knob.key()).collect(),
    }
}

/// Why a test does not apply, without the words that name the test (the report names it).
fn reason_of(error: ConfigError) -> String {
    match error {
        ConfigError::Malformed { reason, .. } => reason,
        other => other.to_string(),
    }
}

/// Blame a reason on the file's `[report] margins` entry `name`.
fn margins_entry(file: &StudyFile, name: &str, reason: String) -> ConfigError {
    ConfigError::Malformed {
        what: Field::named("[report] margins"),
        text: name.to_string(),
        reason: format!("in {}: {reason}", file.file),
    }
}

impl ReportRequest {
    /// The report's tests and keys: those `[report] margins` names, each refused if it does
    /// not apply, or every test with a grid that applies to the file's plant and laws (the
    /// others left out with the reason).
    #[allow(clippy::type_complexity)]
    fn margin_parts(
        &self,
        file: &StudyFile,
        tolerance: Tolerance,
    ) -> Result<
        (
            Option<PreparedMargins>,
            Option<PreparedKeyMargins>,
            Vec<(String, String)>,
        ),
        ConfigError,
    > {
        let config = &file.study.config;
        let controllers = &file.study.controllers;
        let work_of = |sides: &[MarginSide]| {
            margins_work(controllers, sides, &file.plant, config, &file.study.initial)
        };
        let applies = |test: TestId| -> Result<Vec<MarginSide>, ConfigError> {
            let sides = sides_of(&[test], &TestId::DEFAULT_APPENDAGE_MASSES, config)?;
            work_of(&sides)?;
            Ok(sides)
        };
        let mut sides = Vec::new();
        let mut keys = Vec::new();
        let mut left_out = Vec::new();
        match &file.report.margins {
            Some(items) => {
                for item in items {
                    match *item {
                        MarginItem::Test(test) => {
                            let found = applies(test)
                                .map_err(|e| margins_entry(file, test.as_str(), e.to_string()))?;
                            sides.extend(found);
                        }
                        MarginItem::Key(knob) => keys.push(knob.key()),
                    }
                }
            }
            None => {
                for test in TestId::ALL.iter().copied().filter(|t| t.has_grid()) {
                    match applies(test) {
                        Ok(found) => {
                            sides.extend(found);
                        }
                        Err(e) => left_out.push((test.as_str().to_string(), reason_of(e))),
                    }
                }
            }
        }
        let margins = if sides.is_empty() {
            None
        } else {
            let work = work_of(&sides)?;
            Some(PreparedMargins {
                controllers: controllers.clone(),
                plant: file.plant.clone(),
                sides,
                config: *config,
                initial: file.study.initial.clone(),
                seed: 0,
                tolerance,
                work,
                from: SettingsFrom::StudyFile,
            })
        };
        let key_margins = if keys.is_empty() {
            None
        } else {
            let request = KeyMarginsRequest {
                source: MarginsSource::StudyFile {
                    path: self.path.clone(),
                    set: self.set.clone(),
                },
                keys: keys.iter().map(|k| k.to_string()).collect(),
                tol: self.margin_tol,
            };
            Some(
                request
                    .prepare_for_file(file.clone())
                    .map_err(|e| margins_entry(file, &keys.join(", "), e.to_string()))?,
            )
        };
        Ok((margins, key_margins, left_out))
    }

    /// The checked report and its work; nothing runs.
    pub fn prepare(&self) -> Result<PreparedReport, ConfigError> {
        let file = StudyFile::read(&self.path, &set_items::<String>(&self.set)?)?;
        check_report_dir(&Setting::Out.into(), &self.out)?;
        let tolerance = super::margins::margin_tolerance(self.margin_tol)?;
        let config = file.study.config;
        let nominal_condition = file
            .condition
            .condition_on(&file.plant, &config)
            .map_err(|(_, e)| e)?;
        let nominal = Study {
            parameter: None,
            conditions: vec![nominal_condition],
            ..file.study.clone()
        };
        let half = SimConfig {
            dt: config.dt / 2.0,
            ..config
        };
        let nominal_half = Study {
            config: half,
            ..nominal.clone()
        };
        let sweep = (!file.swept.is_empty()).then(|| file.study.clone());
        let (margins, key_margins, left_out) = self.margin_parts(&file, tolerance)?;
        let samples = self.samples.unwrap_or(file.report.samples);
        let (montecarlo, worst_case) = if file.uncertain.is_empty() {
            (None, None)
        } else {
            let source = || UncertainSource::of_file(file.clone());
            let unused = UncertainFrom::StudyFile {
                path: self.path.clone(),
                set: self.set.clone(),
            };
            let montecarlo = MonteCarloRequest {
                source: unused.clone(),
                samples,
                seed: 0,
                shard: None,
                sample: None,
            }
            .prepare_from(source()?)?;
            let worst = file
                .report
                .worst_case
                .then(|| {
                    WorstCaseRequest {
                        source: unused,
                        budget: None,
                        seed: None,
                        at: Vec::new(),
                    }
                    .prepare_from(source()?)
                })
                .transpose()?;
            (Some(montecarlo), worst)
        };
        let tuning = file
            .report
            .tune
            .iter()
            .map(|name| {
                Ok::<_, ConfigError>(TuneRequest {
                    budget: self.tune_budget,
                    ..file.tune_request(name)?
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut work = nominal.work()?.then(nominal_half.work()?);
        let figures = crate::report::study_figures::StudyFigures {
            file: &file.file,
            study: &nominal,
            fixed: None,
            swept: &[],
            swept_values: &[],
            plane: file.plane,
            settle_map: file.settle_map,
        };
        work = work.then(figures.work()?);
        if let Some(sweep) = &sweep {
            work = work.then(sweep.work()?);
        }
        for part in [
            margins.as_ref().map(|m| m.work),
            key_margins.as_ref().map(|m| m.work),
            montecarlo.as_ref().map(|m| m.work),
            worst_case.as_ref().map(|w| w.work),
        ]
        .into_iter()
        .flatten()
        {
            work = work.then(part);
        }
        for request in &tuning {
            // the tunings' budget is the report's --tune-budget, not a tuning's own
            let tuned = crate::tuning::work(request).map_err(|e| match e {
                ConfigError::OutOfRange {
                    name,
                    value,
                    allowed,
                } if name == Field::from(Setting::Budget) => ConfigError::OutOfRange {
                    name: Setting::TuneBudget.into(),
                    value,
                    allowed: format!("{allowed} of {}", request.law.name()),
                },
                other => other,
            })?;
            work = work.then(tuned);
        }
        Ok(PreparedReport {
            file,
            out: self.out.clone(),
            nominal,
            nominal_half,
            sweep,
            margins,
            key_margins,
            left_out,
            montecarlo,
            worst_case,
            tuning,
            work,
            request: self.clone(),
        })
    }
}

impl PreparedReport {
    /// The steps of its progress: every run of its studies, every margin search, Monte Carlo
    /// sample, worst-case point and tuning evaluation.
    pub fn steps(&self) -> usize {
        let mut steps = self.nominal.run_count() + self.nominal_half.run_count();
        steps += self.sweep.as_ref().map_or(0, Study::run_count);
        steps += self.margins.as_ref().map_or(0, PreparedMargins::searches);
        steps += self
            .key_margins
            .as_ref()
            .map_or(0, PreparedKeyMargins::searches);
        steps += self
            .montecarlo
            .as_ref()
            .map_or(0, |m| (m.range.end - m.range.start) as usize);
        steps += self
            .worst_case
            .as_ref()
            .map_or(0, PreparedWorstCase::evaluations);
        steps + self.tuning.iter().map(|t| t.budget).sum::<usize>()
    }

    /// Run every part, calling `on_step` after each step of [`PreparedReport::steps`], and
    /// write the report: into a staging folder beside the output folder, swapped in whole at
    /// the end (see [`staged`]); on an error the output folder is left as it was.
    pub fn write(&self, on_step: &(dyn Fn() + Sync)) -> Result<Vec<SectionSummary>, OutputError> {
        let started = std::time::Instant::now();
        let stage = staged::StagedDir::begin(&self.out)?;
        let data = self.run(on_step)?;
        let sections = render(&data, stage.path())?;
        let request = &self.request;
        let labels = StudyReportLabels {
            title: self.file.report.title.clone().unwrap_or_else(|| {
                let name = std::path::Path::new(&self.file.file)
                    .file_name()
                    .map_or(self.file.file.clone(), |n| n.to_string_lossy().into_owned());
                format!("Report of {name}")
            }),
            command: request.command.clone(),
            made_at: request.made_at.clone(),
        };
        let sections = finish(
            &data,
            &labels,
            sections,
            started.elapsed().as_secs_f64(),
            stage.path(),
        )?;
        commit_report(stage, &self.out)?;
        Ok(sections)
    }

    /// Make every run of the report.
    fn run(&self, on_step: &(dyn Fn() + Sync)) -> Result<StudyReportData, OutputError> {
        let words = self.request.words;
        let path = self.file.file.as_str();
        let nominal = Runner::new(&self.nominal).on_run(on_step).run();
        let nominal_half = Runner::new(&self.nominal_half).on_run(on_step).run();
        let sweep =
            match &self.sweep {
                Some(study) => {
                    let result = Runner::new(study).on_run(on_step).run();
                    // the JSON `run FILE` prints
                    let mut json = serde_json::to_string_pretty(&self.file.result(&result))
                        .map_err(|e| OutputError::Serialize {
                            what: "sweep.json".into(),
                            reason: e.to_string(),
                        })?;
                    json.push('\n');
                    Some((result, json))
                }
                None => None,
            };
        let tol = self.request.margin_tol;
        let margins = match (&self.margins, &self.key_margins) {
            (None, None) if self.left_out.is_empty() => None,
            (tests, keys) => {
                let test_names: Vec<&str> = tests.as_ref().map_or(Vec::new(), |m| {
                    let mut names: Vec<&str> = m.sides.iter().map(|s| s.test.as_str()).collect();
                    names.dedup();
                    names
                });
                let key_names: Vec<&str> = keys.as_ref().map_or(Vec::new(), |k| {
                    k.keys.iter().map(|(k, _)| k.key()).collect()
                });
                // `margins FILE` refuses a file with a [condition] or a [sweep] for the tests,
                // and one with a [sweep] for the keys: the report names no command there
                let standalone_tests =
                    self.file.condition.describe(&[]).is_none() && self.file.swept.is_empty();
                let standalone_keys = self.file.swept.is_empty();
                Some(MarginsRecord {
                    tests: tests.as_ref().map(|m| m.run(on_step)),
                    keys: keys.as_ref().map(|k| k.run(on_step)),
                    left_out: self.left_out.clone(),
                    commands: [
                        tests
                            .as_ref()
                            .filter(|_| standalone_tests)
                            .map(|_| (words.margins)(path, &test_names, false, tol)),
                        keys.as_ref()
                            .filter(|_| standalone_keys)
                            .map(|_| (words.margins)(path, &key_names, true, tol)),
                    ],
                })
            }
        };
        let montecarlo = match &self.montecarlo {
            Some(prepared) => {
                let samples = prepared.range.end - prepared.range.start;
                let command = (words.montecarlo)(path, samples);
                let header = serde_json::json!({ "montecarlo": prepared.study.header(&command) });
                let mut lines = vec![header.to_string()];
                let mut failed = None;
                let summary = prepared
                    .run(
                        &command,
                        words.rerun,
                        &mut |record| {
                            on_step();
                            match serde_json::to_string(&record) {
                                Ok(line) => lines.push(line),
                                Err(e) => failed = Some(e),
                            }
                        },
                        &|| false,
                    )
                    .map_err(|_| interrupted())?;
                if let Some(e) = failed {
                    return Err(OutputError::Config(ConfigError::Malformed {
                        what: Role::ReportFile.into(),
                        text: "montecarlo.jsonl".into(),
                        reason: e.to_string(),
                    }));
                }
                lines.push(serde_json::json!({ "summary": summary }).to_string());
                Some(MonteCarloRecord {
                    lines,
                    summary,
                    samples,
                    command,
                })
            }
            None => None,
        };
        let worst_case = self.worst_case.as_ref().map(|prepared| {
            let found = prepared.run(on_step);
            let mut result = prepared.search.result(&(words.worst_case)(path), found);
            for worst in &mut result.controllers {
                let (rerun, at_args) = (words.worst_point)(path, worst);
                worst.rerun = rerun;
                worst.at_args = at_args;
            }
            result
        });
        let tuning = self
            .tuning
            .iter()
            .map(|request| {
                let result = crate::tuning::tune(request, on_step)?;
                Ok(TuningRecord {
                    run: (words.tuned_run)(path, &result),
                    again: (words.tune_again)(path, &result),
                    result,
                })
            })
            .collect::<Result<Vec<_>, ConfigError>>()?;
        Ok(StudyReportData {
            file: about(&self.file),
            nominal_study: self.nominal.clone(),
            nominal,
            nominal_half,
            sweep,
            margins,
            montecarlo,
            worst_case,
            tuning,
        })
    }
}

/// What a Monte Carlo that no stop can interrupt would say if it were: never reached.
fn interrupted() -> OutputError {
    OutputError::Config(ConfigError::Malformed {
        what: Role::ReportFile.into(),
        text: "montecarlo.jsonl".into(),
        reason: "the Monte Carlo was interrupted".into(),
    })
}
