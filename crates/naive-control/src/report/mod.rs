//! Reports: the `reproduce` command's output folder, its tables and its figures.
//!
//! `reproduce` is a list of [`Section`]s, each a plan of its simulations, a run step that
//! returns its data and a render step that writes its files from that data ([`section`]); the
//! folder's `index.md` lists what each section wrote.
//!
//! The report is built in a staging folder beside the output folder and swapped in whole at the
//! end ([`staged`]), so the output folder always holds one complete report, old or new, even if
//! the run is killed or fails half-way. `index.md` names every file the sections wrote, and
//! `manifest.sha256` ([`manifest`]) lists them all with their digests: only a folder whose files
//! it lists, unchanged, is replaced.

pub mod chart;
mod font;
mod frame;
pub mod heat_map;
pub mod html;
pub mod manifest;
pub mod margins;
pub mod measured;
pub mod nominal;
pub mod output;
pub mod paper;
pub mod phase;
pub mod plane;
pub mod response;
pub mod response_figures;
pub mod response_plot;
pub mod section;
pub mod settle_map;
pub mod stabilization;
pub mod staged;
pub mod study_figures;
pub mod study_report;
pub mod sweep_plot;
pub mod table;
pub mod table1;
pub mod table2;
pub mod table3;
mod text_form;
pub mod trajectory_plot;
pub mod tuning;

pub use nominal::{NominalSection, PHASE_FIGURES};
pub use section::{Section, SectionSteps};
pub use stabilization::StabilizationSection;

use crate::control::ControllerId;
use crate::error::{ConfigError, Field, OutputError, Role, Setting};
use crate::experiment::Work;
use crate::sim::SimConfig;
use crate::tuning::TunedCommand;
use std::path::{Path, PathBuf};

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
    /// the bisection tolerance of the margins section (default
    /// [`Tolerance::default`](crate::robustness::margins::Tolerance); a larger one gives a
    /// quicker, rougher margins table)
    pub margin_tolerance: crate::robustness::margins::Tolerance,
    /// the command line that asked for the report, shown in its provenance
    pub command: String,
    /// how the front end words the command that reproduces a tuned NAST, in the tuning
    /// section's Markdown
    pub tuned_command: TunedCommand,
}

impl ReproduceOptions {
    /// The defaults into `out_dir`: default run settings and tuning budget; `command` is the
    /// front end's command that asked for the report and `tuned_command` its words for the
    /// command that reproduces a tuned NAST.
    pub fn new(
        out_dir: impl Into<PathBuf>,
        command: impl Into<String>,
        tuned_command: TunedCommand,
    ) -> Self {
        ReproduceOptions {
            out_dir: out_dir.into(),
            config: SimConfig::default(),
            tune_budget: crate::tuning::DEFAULT_BUDGET,
            margin_tolerance: Default::default(),
            command: command.into(),
            tuned_command,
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
    /// its tables as the web page shows them
    pub tables: Vec<table::Table>,
    /// the web page's interactive charts, each standing for the figure file it names
    pub charts: Vec<chart::Chart>,
    /// the section's wall time in seconds, as [`reproduce`] measures it (0 before)
    pub seconds: f64,
}

/// The sections of the report, in order.
pub fn sections() -> Vec<Box<dyn Section>> {
    vec![
        Box::new(NominalSection),
        Box::new(StabilizationSection),
        Box::new(margins::MarginsSection),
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

/// Check, before any work, that [`reproduce`] can write the report folder `dir`: as
/// [`output::check_output_dir`], and its parent accepts new folders (the report is staged
/// there), and `dir`, if it exists, holds only files of a previous report or of `tune --all`,
/// unchanged (it is replaced whole; see [`manifest`]). `what` is what the message blames (e.g.
/// the setting `out`).
pub fn check_report_dir(what: &Field, dir: &Path) -> Result<(), ConfigError> {
    output::check_output_dir(what, dir)?;
    output::check_writable(what, dir, output::parent_of(dir))?;
    manifest::check_ours(what, dir, manifest::Replacing::Whole)
}

/// Run every section and write the report, ending with `index.md`. Everything is written to a
/// staging folder beside `options.out_dir` and swapped in whole at the end (see [`staged`] for
/// what a reader sees at each moment); on an error the output folder is left as it was.
pub fn reproduce(
    options: &ReproduceOptions,
    on_run: &(dyn Fn() + Sync),
) -> Result<Vec<SectionSummary>, OutputError> {
    check_report_dir(&Role::OutputFolder.into(), &options.out_dir)?;
    crate::tuning::check_budget(
        ControllerId::table1(),
        options.tune_budget,
        Setting::TuneBudget,
    )?;
    let started = std::time::Instant::now();
    let stage = staged::StagedDir::begin(&options.out_dir)?;
    let staged_options = ReproduceOptions {
        out_dir: stage.path().to_path_buf(),
        ..options.clone()
    };
    let mut summaries = Vec::new();
    for section in sections() {
        let section_started = std::time::Instant::now();
        let mut summary = section.write(&staged_options, on_run)?;
        summary.seconds = section_started.elapsed().as_secs_f64();
        summaries.push(summary);
    }
    let page = index_html(options, &summaries, started.elapsed().as_secs_f64());
    output::write_atomic(&stage.path().join(INDEX_HTML), page.as_bytes())?;
    let index = index_markdown(options, &summaries);
    output::write_atomic(&stage.path().join("index.md"), index.as_bytes())?;
    commit_report(stage, &options.out_dir)?;
    Ok(summaries)
}

/// Finish a report staged for the folder `out`: list the staged files in its manifest, check
/// `out` again under the lock, just before the old folder is swapped out and deleted (files
/// may have been added to it while the report ran), and swap the new one in.
pub fn commit_report(stage: staged::StagedDir, out: &Path) -> Result<(), OutputError> {
    manifest::Manifest::of_folder(stage.path())?.write(stage.path())?;
    manifest::check_ours(&Role::OutputFolder.into(), out, manifest::Replacing::Whole)?;
    stage.commit()
}

/// The report's web page (see [`html`]).
pub const INDEX_HTML: &str = "index.html";

/// An anchor for `title`: its letters and digits, lower case, words joined by `-`.
pub(crate) fn anchor(title: &str) -> String {
    title
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(str::to_ascii_lowercase)
        .collect::<Vec<_>>()
        .join("-")
}

/// The page's sections from the summaries the sections returned (the same data their
/// Markdown was written from): each section's summary, tables and figures, a figure shown as
/// its interactive chart where the section made one.
pub(crate) fn html_sections(summaries: &[SectionSummary]) -> Vec<html::HtmlSection> {
    summaries
        .iter()
        .map(|s| {
            let (figures, files): (Vec<_>, Vec<_>) =
                s.files.iter().partition(|(file, _)| file.ends_with(".svg"));
            html::HtmlSection {
                id: anchor(&s.title),
                title: s.title.clone(),
                summary: s.summary.clone(),
                tables: s.tables.clone(),
                figures: figures
                    .into_iter()
                    .map(|(file, what)| html::HtmlFigure {
                        file: file.clone(),
                        caption: what.clone(),
                        chart: s.charts.iter().find(|c| &c.file == file).cloned(),
                    })
                    .collect(),
                files: files.into_iter().cloned().collect(),
                verbatim: None,
            }
        })
        .collect()
}

/// The report's `index.html`: each section's summary, tables and figures (see
/// [`html_sections`]).
fn index_html(options: &ReproduceOptions, summaries: &[SectionSummary], seconds: f64) -> String {
    html::page(
        "Naive Control of the Double Integrator — reproduced",
        "Rao & Bernstein, \"Naive Control of the Double Integrator\" (IEEE Control Systems \
         Magazine, 2001), reproduced by simulation: every number on this page comes from a run \
         of this report. The same tables are in the Markdown and JSON files beside this page \
         (index.md lists them).",
        &html::Provenance {
            version: crate::VERSION,
            dt: options.config.dt,
            horizon: options.config.horizon,
            command: options.command.clone(),
            seconds,
            made_at: None,
        },
        &html_sections(summaries),
    )
}

/// The report's `index.md`: the run settings, then each section's summary and files.
fn index_markdown(options: &ReproduceOptions, summaries: &[SectionSummary]) -> String {
    let mut index = format!("{INDEX_HEADING}\n\n");
    index.push_str(&format!(
        "Reproduction of Rao & Bernstein, \"Naive Control of the Double Integrator\" (IEEE Control Systems Magazine, 2001), by naive-control {}. \
         RK4 with dt = {} s, horizon {} s. Every number here comes from a simulation run by this command.\n\n",
        crate::VERSION, options.config.dt, options.config.horizon
    ));
    index.push_str(&format!(
        "- [`{INDEX_HTML}`]({INDEX_HTML}) — this report as one web page: the tables and figures together\n\n"
    ));
    for s in summaries {
        index.push_str(&format!("## {}\n\n{}\n\n", s.title, s.summary));
        for (file, what) in &s.files {
            index.push_str(&format!("- [`{file}`]({file}) — {what}\n"));
        }
        index.push('\n');
    }
    index
}

/// The default output folder of `reproduce`.
pub fn default_out_dir() -> &'static Path {
    Path::new("report")
}

#[cfg(test)]
mod tests {
    use super::*;
    use section::Cost;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// The runs `section` counts for `options`, and the runs its run step reports.
    fn counted_and_made<S: SectionSteps>(
        section: &S,
        options: &ReproduceOptions,
    ) -> (usize, usize) {
        let plan = section.plan(options).expect("the plan is valid");
        let counted = section.parts(&plan).as_slice().run_count();
        let made = AtomicUsize::new(0);
        section
            .run(&plan, &|| {
                made.fetch_add(1, Ordering::Relaxed);
            })
            .expect("the runs succeed");
        assert_eq!(Section::run_count(section, options), counted);
        (counted, made.into_inner())
    }

    fn quick_options() -> ReproduceOptions {
        ReproduceOptions {
            config: SimConfig::new(0.01, 2.0).expect("valid settings"),
            tune_budget: 18,
            ..ReproduceOptions::new("unused", "reproduce", |r| r.id.to_string())
        }
    }

    #[test]
    fn each_section_makes_the_runs_it_counts() {
        let options = quick_options();
        let (counted, made) = counted_and_made(&NominalSection, &options);
        assert_eq!((counted, made), (3 * 13 * 20, 3 * 13 * 20));
        let (counted, made) = counted_and_made(&StabilizationSection, &options);
        assert_eq!(made, counted);
        let (counted, made) = counted_and_made(&margins::MarginsSection, &options);
        assert_eq!(made, counted);
        let (counted, made) = counted_and_made(&table3::ResponseSection, &options);
        assert_eq!(made, counted);
        // a tuning may stop short of its budget
        let (counted, made) = counted_and_made(&tuning::TuningSection, &options);
        assert!(made <= counted && made > 0, "{made} of {counted}");
    }

    #[test]
    fn the_report_work_sums_the_sections() {
        let options = quick_options();
        let total = reproduce_work(&options).expect("valid");
        let steps: f64 = sections()
            .iter()
            .map(|s| s.work(&options).expect("valid").steps)
            .sum();
        assert_eq!(total.steps, steps);
        assert!(steps > 0.0);
    }
}
