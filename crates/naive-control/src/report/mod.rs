//! Reports: Table 1, phase portraits and the `reproduce` command's output folder.
//!
//! `reproduce` is a list of [`Section`]s, each running its study and writing its files; the
//! folder's `index.md` lists what each section wrote. Later studies (Table 2, Table 3, tuning)
//! add sections without touching the ones that exist.
//!
//! The report is built in a staging folder beside the output folder and swapped in whole at the
//! end ([`staged`]), so the output folder always holds one complete report, old or new, even if
//! the run is killed or fails half-way. `index.md` is written last and names every file.

mod font;
pub mod output;
pub mod paper;
pub mod phase;
pub mod response_plot;
pub mod staged;
pub mod sweep_plot;
pub mod table1;
pub mod table2;
pub mod table3;
pub mod trajectory_plot;
pub mod tuning;

use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, OutputError};
use crate::experiment::suite::TestId;
use crate::experiment::{run_steps, run_study_with_progress, Study, Work, INITIAL_COUNT};
use crate::sim::SimConfig;
use phase::{draw_phase_figure, record_portraits, PhasePortrait};
use std::path::{Path, PathBuf};
use table1::Table1;

/// Settings of a `reproduce` run.
#[derive(Debug, Clone)]
pub struct ReproduceOptions {
    /// output folder (default: `report/`); [`reproduce`] replaces it whole, a section writes
    /// into it directly
    pub out_dir: PathBuf,
    /// run settings of every study
    pub config: SimConfig,
    /// objective evaluations per controller in the tuning section
    /// (default [`crate::tuning::DEFAULT_BUDGET`]; fewer give a quicker, rougher tuning report)
    pub tune_budget: usize,
}

impl ReproduceOptions {
    /// The defaults into `out_dir`: default run settings and tuning budget.
    pub fn new(out_dir: impl Into<PathBuf>) -> Self {
        ReproduceOptions {
            out_dir: out_dir.into(),
            config: SimConfig::default(),
            tune_budget: crate::tuning::DEFAULT_BUDGET,
        }
    }
}

/// What a section wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionSummary {
    /// the section's title
    pub title: String,
    /// the files written, relative to the output folder, each with a one-line description
    pub files: Vec<(String, String)>,
    /// a one-paragraph summary of the findings
    pub summary: String,
    /// what to show on the console (e.g. the regenerated table), if anything
    pub display: Option<String>,
}

/// A part of the report.
pub trait Section: Sync {
    /// The section's title.
    fn title(&self) -> &'static str;
    /// How many simulation runs it makes with `options` (for progress).
    fn run_count(&self, options: &ReproduceOptions) -> usize;
    /// An upper bound on its cost (see [`crate::experiment::Work`]), checked before anything
    /// runs.
    fn work(&self, options: &ReproduceOptions) -> Result<Work, ConfigError>;
    /// Run its studies and write its files.
    fn write(
        &self,
        options: &ReproduceOptions,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<SectionSummary, OutputError>;
}

/// The sections of the report, in order.
pub fn sections() -> Vec<Box<dyn Section>> {
    vec![
        Box::new(NominalSection),
        Box::new(StabilizationSection),
        Box::new(table3::ResponseSection),
        Box::new(tuning::TuningSection),
    ]
}

/// An upper bound on the cost of the whole report (see [`crate::experiment::Work`]).
pub fn reproduce_work(options: &ReproduceOptions) -> Result<Work, ConfigError> {
    sections()
        .iter()
        .try_fold(Work::default(), |sum, s| Ok(sum.then(s.work(options)?)))
}

/// The first line of a report's `index.md`, by which a folder is recognised as a report.
pub const INDEX_HEADING: &str = "# naive-control report";

/// The files `tune --all` writes into an output folder.
const TUNING_FILES: [&str; 2] = ["tuning.md", "tuning.json"];

/// Whether `reproduce` may replace the folder `dir` whole: it is empty, or a report (its
/// `index.md` starts with [`INDEX_HEADING`]), or holds only what `tune --all` writes (and
/// temporaries of ours). Anything else may be someone's files, which replacing would delete.
fn replaceable(dir: &Path) -> std::io::Result<bool> {
    let index = std::fs::read_to_string(dir.join("index.md"));
    if index.is_ok_and(|text| text.lines().next() == Some(INDEX_HEADING)) {
        return Ok(true);
    }
    for entry in std::fs::read_dir(dir)? {
        let name = entry?.file_name();
        let name = name.to_string_lossy();
        if !TUNING_FILES.contains(&name.as_ref()) && !output::is_temporary_file_name(&name) {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Check, before any work, that [`reproduce`] can write the report folder `dir`: as
/// [`output::check_output_dir`], and its parent accepts new folders (the report is staged
/// there), and `dir`, if it exists, is empty or a previous report (it is replaced whole).
/// `what` names the flag in the message (e.g. `--out`).
pub fn check_report_dir(what: &'static str, dir: &Path) -> Result<(), ConfigError> {
    output::check_output_dir(what, dir)?;
    let refuse = |reason: String| ConfigError::OutputPath {
        what,
        path: dir.display().to_string(),
        reason,
    };
    output::check_writable(what, dir, output::parent_of(dir))?;
    if dir.is_dir() && !replaceable(dir).map_err(|e| refuse(e.to_string()))? {
        return Err(refuse(
            "holds files that are not a naive-control report, and the report replaces the \
             folder whole: give a new or empty folder, or a previous report"
                .into(),
        ));
    }
    Ok(())
}

/// Run every section and write the report, ending with `index.md`. Everything is written to a
/// staging folder beside `options.out_dir` and swapped in whole at the end (see [`staged`] for
/// what a reader sees at each moment); on an error the output folder is left as it was.
pub fn reproduce(
    options: &ReproduceOptions,
    on_run: &(dyn Fn() + Sync),
) -> Result<Vec<SectionSummary>, OutputError> {
    check_report_dir("output folder", &options.out_dir)?;
    crate::tuning::check_budget(ControllerId::table1(), options.tune_budget, "tune_budget")?;
    let stage = staged::StagedDir::begin(&options.out_dir)?;
    let staged_options = ReproduceOptions {
        out_dir: stage.path().to_path_buf(),
        ..options.clone()
    };
    let mut summaries = Vec::new();
    for section in sections() {
        summaries.push(section.write(&staged_options, on_run)?);
    }
    let mut index = format!("{INDEX_HEADING}\n\n");
    index.push_str(&format!(
        "Reproduction of Rao & Bernstein, \"Naive Control of the Double Integrator\" (IEEE Control Systems Magazine, 2001), by naive-control {}. \
         RK4 with dt = {} s, horizon {} s. Every number here comes from a simulation run by this command.\n\n",
        crate::VERSION, options.config.dt, options.config.horizon
    ));
    for s in &summaries {
        index.push_str(&format!("## {}\n\n{}\n\n", s.title, s.summary));
        for (file, what) in &s.files {
            index.push_str(&format!("- [`{file}`]({file}) — {what}\n"));
        }
        index.push('\n');
    }
    output::write_atomic(&stage.path().join("index.md"), index.as_bytes())?;
    stage.commit()?;
    Ok(summaries)
}

/// The grouping of the nominal phase portraits into the report's three figures.
pub const PHASE_FIGURES: [(&str, &[ControllerId]); 3] = [
    (
        "fig1-phase-portraits.svg",
        &[
            ControllerId::Pd,
            ControllerId::LqgFullState,
            ControllerId::LqgOutput,
            ControllerId::MinimumTime,
        ],
    ),
    (
        "fig2-phase-portraits.svg",
        &[
            ControllerId::MinimumEnergyOpenLoop,
            ControllerId::MinimumEnergyClosedLoop,
            ControllerId::Saturation,
            ControllerId::TrapDoor,
        ],
    ),
    (
        "fig3-phase-portraits.svg",
        &[
            ControllerId::DiscontinuousSlidingMode,
            ControllerId::ContinuousSlidingMode,
            ControllerId::Homogeneous,
            ControllerId::DirectAdaptive,
            ControllerId::Universal,
        ],
    ),
];

/// Table 1 and Figs. 1–3: the nominal study.
pub struct NominalSection;

fn nominal_controllers() -> Result<Vec<AnyController>, OutputError> {
    table1_controllers().map_err(|e| OutputError::Serialize {
        what: "the paper's controllers".into(),
        reason: e.to_string(),
    })
}

fn table1_controllers() -> Result<Vec<AnyController>, ConfigError> {
    ControllerId::table1()
        .iter()
        .map(|id| id.build_nominal())
        .collect()
}

/// The suite's controllers: those of [`ControllerId::suite()`] among the paper's thirteen.
fn suite_controllers() -> Result<Vec<AnyController>, ConfigError> {
    Ok(table1_controllers()?
        .into_iter()
        .filter(|c| {
            c.builtin()
                .is_some_and(|id| ControllerId::suite().contains(&id))
        })
        .collect())
}

impl Section for NominalSection {
    fn title(&self) -> &'static str {
        "Nominal performance: Table 1 and Figs. 1–3"
    }

    fn run_count(&self, _options: &ReproduceOptions) -> usize {
        // the study, the same at dt/2, and the portraits
        3 * ControllerId::table1().len() * crate::experiment::INITIAL_COUNT
    }

    fn work(&self, options: &ReproduceOptions) -> Result<Work, ConfigError> {
        let controllers = table1_controllers()?;
        let half_config = SimConfig {
            dt: options.config.dt / 2.0,
            ..options.config
        };
        let portraits: f64 = controllers
            .iter()
            .map(|c| INITIAL_COUNT as f64 * run_steps(c, &options.config))
            .sum();
        Ok(Study::nominal(controllers.clone(), options.config)
            .work()?
            .then(Study::nominal(controllers, half_config).work()?)
            .then(Work {
                steps: portraits,
                peak_bytes: 0.0,
            }))
    }

    fn write(
        &self,
        options: &ReproduceOptions,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<SectionSummary, OutputError> {
        let controllers = nominal_controllers()?;
        let study = Study::nominal(controllers.clone(), options.config);
        let result = run_study_with_progress(&study, on_run);
        let half_config = SimConfig {
            dt: options.config.dt / 2.0,
            ..options.config
        };
        let half =
            run_study_with_progress(&Study::nominal(controllers.clone(), half_config), on_run);
        let table = Table1::build(&result, Some(&half));
        let dir = &options.out_dir;
        let markdown = table.to_markdown();
        output::write_atomic(&dir.join("table1.md"), markdown.as_bytes())?;
        output::write_json(&dir.join("table1.json"), &table)?;
        output::write_json(&dir.join("nominal.json"), &result)?;

        let portraits = record_portraits(&controllers, &options.config);
        for _ in 0..portraits.len() * crate::experiment::INITIAL_COUNT {
            on_run();
        }
        let mut files = vec![
            (
                "table1.md".to_string(),
                "Table 1, ours next to the paper's, differences explained".to_string(),
            ),
            ("table1.json".to_string(), "the same as data".to_string()),
            (
                "nominal.json".to_string(),
                "the nominal study, every run (SPEC §5)".to_string(),
            ),
        ];
        for (k, (file, ids)) in PHASE_FIGURES.iter().enumerate() {
            let chosen: Vec<&PhasePortrait> = ids
                .iter()
                .filter_map(|id| portraits.iter().find(|p| p.id == id.as_str()))
                .collect();
            draw_phase_figure(
                &dir.join(file),
                &format!(
                    "Fig. {} — nominal phase portraits (20 initial conditions on |q| = 5)",
                    k + 1
                ),
                &chosen,
            )?;
            files.push((
                file.to_string(),
                format!(
                    "phase portraits of {}",
                    ids.iter()
                        .map(|i| i.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        let converged = table
            .rows
            .iter()
            .filter(|r| r.converged == Some(true))
            .count();
        let summary = format!(
            "{} of {} Table 1 values (NAST and maximum energy) agree with the paper within {:.0} %; {} of {} NASTs are converged (dt vs dt/2). See `table1.md` for each difference and its cause.",
            table.agreements,
            table.compared,
            100.0 * table.tolerance,
            converged,
            table.rows.len()
        );
        Ok(SectionSummary {
            title: self.title().to_string(),
            files,
            summary,
            display: Some(markdown),
        })
    }
}

/// The default output folder of `reproduce`.
pub fn default_out_dir() -> &'static Path {
    Path::new("report")
}

/// Table 2 and Figs. 4–8: the off-nominal stabilization suite.
pub struct StabilizationSection;

/// The file name and title of each test's degradation plot.
fn sweep_figure(test: TestId) -> (String, String) {
    let stem = match test.paper_figure() {
        Some(fig) => format!("{}-{}", fig.replace("Fig. ", "fig"), test.as_str()),
        None => test.as_str().to_string(),
    };
    let title = match test.paper_figure() {
        Some(fig) => format!("{fig} — NAST under {}", test.parameter_label()),
        None => format!("NAST under {}", test.parameter_label()),
    };
    (stem, title)
}

impl Section for StabilizationSection {
    fn title(&self) -> &'static str {
        "Off-nominal stabilization: Table 2 and Figs. 4–8"
    }

    fn run_count(&self, _options: &ReproduceOptions) -> usize {
        let per_point = ControllerId::suite().len() * crate::experiment::INITIAL_COUNT;
        let points: usize = TestId::ALL
            .iter()
            .map(|t| match t {
                TestId::Relay => 1,
                TestId::Appendage => {
                    t.default_grid().len() * TestId::DEFAULT_APPENDAGE_MASSES.len()
                }
                _ => t.default_grid().len(),
            })
            .sum();
        per_point * (points + 1)
    }

    fn work(&self, options: &ReproduceOptions) -> Result<Work, ConfigError> {
        let controllers = suite_controllers()?;
        TestId::ALL.iter().try_fold(
            Study::nominal(controllers.clone(), options.config).work()?,
            |sum, test| {
                let study = test.study(controllers.clone(), options.config, None, None, 0)?;
                Ok(sum.then(study.work()?))
            },
        )
    }

    fn write(
        &self,
        options: &ReproduceOptions,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<SectionSummary, OutputError> {
        let dir = &options.out_dir;
        let controllers = suite_controllers().map_err(|e| OutputError::Serialize {
            what: "the suite's controllers".into(),
            reason: e.to_string(),
        })?;
        let nominal =
            run_study_with_progress(&Study::nominal(controllers.clone(), options.config), on_run);
        let mut sweeps = std::collections::BTreeMap::new();
        let mut files = Vec::new();
        for &test in TestId::ALL {
            let study = test
                .study(controllers.clone(), options.config, None, None, 0)
                .map_err(|e| OutputError::Serialize {
                    what: test.to_string(),
                    reason: e.to_string(),
                })?;
            let result = run_study_with_progress(&study, on_run);
            let json = format!("sweep-{}.json", test.as_str());
            output::write_json(&dir.join(&json), &result)?;
            files.push((
                json,
                format!("the {} sweep, every run (SPEC §5)", test.as_str()),
            ));
            if test != TestId::Relay {
                let (stem, title) = sweep_figure(test);
                let log_x = test == TestId::RateLimit;
                if test == TestId::Appendage {
                    for m0 in TestId::DEFAULT_APPENDAGE_MASSES {
                        let file = format!("{stem}-m0-{m0}.svg");
                        sweep_plot::draw_sweep(
                            &dir.join(&file),
                            &format!("{title}, appendage mass m0 = {m0}"),
                            test.parameter_label(),
                            &result,
                            Some(("m0", m0)),
                            false,
                        )?;
                        files.push((file, format!("NAST against k for m0 = {m0}")));
                    }
                } else {
                    let file = format!("{stem}.svg");
                    sweep_plot::draw_sweep(
                        &dir.join(&file),
                        &title,
                        test.parameter_label(),
                        &result,
                        None,
                        log_x,
                    )?;
                    files.push((file, format!("NAST against {}", test.parameter_label())));
                }
            }
            sweeps.insert(test, result);
        }
        let table = table2::Table2::build(&nominal, &sweeps, crate::rating::RatingRule::default());
        let markdown = table.to_markdown();
        output::write_atomic(&dir.join("table2.md"), markdown.as_bytes())?;
        output::write_json(&dir.join("table2.json"), &table)?;
        files.insert(
            0,
            (
                "table2.json".to_string(),
                "the same as data, with every test's measurements".to_string(),
            ),
        );
        files.insert(
            0,
            (
                "table2.md".to_string(),
                "Table 2, our ratings next to the paper's, disagreements explained".to_string(),
            ),
        );
        let summary = format!(
            "{} of {} Table 2 cells agree with the paper's letters ({} within one grade), by the written rule in `table2.md`.",
            table.agreements, table.compared, table.within_one_grade
        );
        Ok(SectionSummary {
            title: self.title().to_string(),
            files,
            summary,
            display: Some(
                markdown
                    .lines()
                    .take_while(|l| !l.starts_with("## The rule"))
                    .collect::<Vec<_>>()
                    .join("\n")
                    + "\n",
            ),
        })
    }
}
