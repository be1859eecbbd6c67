//! The report of a study file (`naive-control report FILE`, conventions §6.9): the page
//! `reproduce` writes for the paper, for the file's controllers, plant and conditions.
//!
//! Its sections, each left out where it does not apply:
//!
//! - **Nominal**: the study under the file's `[condition]` (without its sweep) from its initial
//!   conditions, at `dt` and at `dt/2` (conventions §1.8), with the phase portraits (and the
//!   settle map when the initial conditions are not one circle);
//! - **Sweep**: the file's `[sweep]`, with NAST against the key or a heat map over two;
//! - **Margins**: the tests' margins from the file's plant, and the condition keys' from its
//!   `[condition]`;
//! - **Monte Carlo** and **Worst case** over the `[uncertain]` box;
//! - **Tuning** of the controllers `[report] tune` names;
//! - **Provenance**: the file itself, the version, the command and the time.
//!
//! The runs are made by the request (`request::report`); this module writes the files from
//! their results, with the tables, figures and page of `reproduce` ([`super::table`],
//! [`super::study_figures`], [`super::html`]).

pub mod tables;

use super::chart::{Chart, XScale};
use super::output;
use super::plane::Plane;
use super::study_figures::StudyFigures;
use super::sweep_plot::sweep_lines;
use super::table::Table;
use super::{html, html_sections, SectionSummary, INDEX_HEADING, INDEX_HTML};
use crate::error::OutputError;
use crate::experiment::{Study, StudyResult};
use crate::robustness::montecarlo::ControllerSummary;
use crate::robustness::{Bound, KeyMarginsResult, MarginsResult, WorstCaseResult};
use crate::tuning::TuneResult;
use std::path::Path;

/// The Monte Carlo of a report: its JSON lines as `montecarlo` prints them, and its summary.
#[derive(Debug, Clone)]
pub struct MonteCarloRecord {
    /// the header line, each sample's line and the summary line
    pub lines: Vec<String>,
    /// each controller's summary
    pub summary: Vec<ControllerSummary>,
    /// the samples drawn
    pub samples: u64,
    /// the command that runs the same Monte Carlo alone
    pub command: String,
}

/// A tuning of a report: the result, the command that runs the file's study with the tuned
/// values, and the command that runs the tuning again.
#[derive(Debug, Clone)]
pub struct TuningRecord {
    /// the tuning
    pub result: TuneResult,
    /// the file's study with the tuned values
    pub run: String,
    /// the tuning again
    pub again: String,
}

/// The margins of a report: the tests' and the keys', and the margins left out with why.
#[derive(Debug, Clone, Default)]
pub struct MarginsRecord {
    /// the tests' margins, from the file's plant
    pub tests: Option<MarginsResult>,
    /// the condition keys' margins, from the file's condition
    pub keys: Option<KeyMarginsResult>,
    /// the tests that do not apply to the file (its plant or its laws), each with the reason
    pub left_out: Vec<(String, String)>,
    /// the command that finds the tests' margins alone, and the keys' (each `None` without)
    pub commands: [Option<String>; 2],
}

/// What the report says of its study file: its name and text, its condition and sweep in
/// words, its plant, the plane its figures are drawn in.
#[derive(Debug, Clone)]
pub struct StudyAbout {
    /// the file's name as given
    pub name: String,
    /// its text
    pub text: String,
    /// its condition in words (`None`: the nominal one)
    pub fixed: Option<String>,
    /// its condition in words, leaving out the swept keys
    pub fixed_in_sweep: Option<String>,
    /// the swept keys, the first varying slowest
    pub swept: Vec<&'static str>,
    /// each swept key's values
    pub swept_values: Vec<Vec<f64>>,
    /// each sweep point in words (`mass = 0.5, delay = 0.1`)
    pub points: Vec<String>,
    /// the study of the sweep, one condition per point
    pub sweep_study: Study,
    /// the two plant states the figures are drawn in
    pub plane: Plane,
    /// whether to draw the settle map (`None`: when the starts are not one circle)
    pub settle_map: Option<bool>,
    /// the plant of one's own: its name, states and outputs (`None`: the paper's)
    pub plant: Option<(String, usize, usize)>,
    /// the keys of the `[uncertain]` box
    pub uncertain: Vec<&'static str>,
}

/// What a report's runs measured: everything its files are written from.
#[derive(Debug, Clone)]
pub struct StudyReportData {
    /// the study file
    pub file: StudyAbout,
    /// the nominal study (the file's condition, no sweep)
    pub nominal_study: Study,
    /// its results at the file's step
    pub nominal: StudyResult,
    /// its results at half the step
    pub nominal_half: StudyResult,
    /// the results of the file's sweep, if it has one, with its JSON as `run FILE` prints it
    pub sweep: Option<(StudyResult, String)>,
    /// the margins, if any were searched
    pub margins: Option<MarginsRecord>,
    /// the Monte Carlo, with an `[uncertain]` table
    pub montecarlo: Option<MonteCarloRecord>,
    /// the worst case over the `[uncertain]` box
    pub worst_case: Option<WorstCaseResult>,
    /// the tunings `[report] tune` asks for
    pub tuning: Vec<TuningRecord>,
}

/// How the report is labelled: its title, the command that made it and when.
#[derive(Debug, Clone)]
pub struct StudyReportLabels {
    /// the page's title
    pub title: String,
    /// the command that made it, as its front end writes it
    pub command: String,
    /// when it was made, as its front end writes the time
    pub made_at: String,
}

/// The study file's copy in the report folder.
pub const STUDY_COPY: &str = "study.toml";

/// A section's Markdown file: its title, its summary and its tables.
fn section_markdown(title: &str, summary: &str, tables: &[Table]) -> String {
    let mut md = format!("# {title}\n\n{summary}\n\n");
    for table in tables {
        md.push_str(&format!("{}\n\n", table.caption));
        md.push_str(&table.to_markdown());
        md.push('\n');
    }
    md
}

/// A section's summary with no console display, no chart and no time yet.
fn summary(
    title: &str,
    text: String,
    files: Vec<(String, String)>,
    tables: Vec<Table>,
) -> SectionSummary {
    SectionSummary {
        title: title.to_string(),
        files,
        summary: text,
        display: None,
        tables,
        charts: Vec::new(),
        seconds: 0.0,
    }
}

fn pair(file: &str, what: &str) -> (String, String) {
    (file.to_string(), what.to_string())
}

/// Write every section's files into `dir` (an existing folder the caller owns, a staging
/// folder) and return what each wrote, in the page's order.
pub fn render(data: &StudyReportData, dir: &Path) -> Result<Vec<SectionSummary>, OutputError> {
    let mut sections = vec![nominal(data, dir)?];
    if let Some((sweep, json)) = &data.sweep {
        sections.push(sweep_section(data, sweep, json, dir)?);
    }
    if let Some(margins) = &data.margins {
        sections.push(margins_section(margins, dir)?);
    }
    if let Some(mc) = &data.montecarlo {
        sections.push(montecarlo_section(data, mc, dir)?);
    }
    if let Some(worst) = &data.worst_case {
        sections.push(worst_case_section(worst, dir)?);
    }
    if !data.tuning.is_empty() {
        sections.push(tuning_section(&data.tuning, dir)?);
    }
    Ok(sections)
}

/// The condition of the nominal section in words.
fn condition_words(file: &StudyAbout) -> String {
    match &file.fixed {
        Some(condition) => format!("under the file's condition ({condition})"),
        None => "on the nominal plant".to_string(),
    }
}

fn nominal(data: &StudyReportData, dir: &Path) -> Result<SectionSummary, OutputError> {
    const TITLE: &str = "Nominal";
    let file = &data.file;
    let figures = StudyFigures {
        file: &file.name,
        study: &data.nominal_study,
        fixed: file.fixed.as_deref(),
        swept: &[],
        swept_values: &[],
        plane: file.plane,
        settle_map: file.settle_map,
    }
    .draw(dir, &data.nominal)?;
    let table = tables::nominal_table(&data.nominal, &data.nominal_half);
    let runs = data.nominal_study.initial.len();
    let all: Vec<(&str, Option<f64>)> = data
        .nominal
        .controllers
        .iter()
        .filter_map(|c| Some((&*c.id, c.points.first()?.nast)))
        .collect();
    let settling: Vec<&(&str, Option<f64>)> = all.iter().filter(|(_, n)| n.is_some()).collect();
    let fastest = settling
        .iter()
        .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal));
    let unconverged: Vec<&str> = data
        .nominal
        .controllers
        .iter()
        .zip(&data.nominal_half.controllers)
        .filter(|(c, h)| {
            let at =
                |r: &crate::experiment::ControllerResult| r.points.first().and_then(|p| p.nast);
            !super::table1::is_converged(at(c), at(h))
        })
        .map(|(c, _)| &*c.id)
        .collect();
    let mut text = format!(
        "Every controller {} from {runs} initial conditions: {} of {} settle from every one",
        condition_words(file),
        settling.len(),
        all.len()
    );
    if let Some((id, Some(nast))) = fastest {
        text.push_str(&format!(
            "; the fastest worst case is `{id}`'s, NAST {nast:.2} s"
        ));
    }
    text.push_str(&match unconverged.as_slice() {
        [] => format!(
            ". Every NAST agrees with the run at dt/2 = {} s (conventions §1.8).",
            crate::params::format_number(data.nominal_half.settings.dt)
        ),
        ids => format!(
            ". Not converged at dt/2 (the NAST moves by more than 0.5 % or 0.02 s): {}.",
            ids.iter()
                .map(|id| format!("`{id}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    });
    output::write_atomic(
        &dir.join("nominal.md"),
        section_markdown(TITLE, &text, std::slice::from_ref(&table)).as_bytes(),
    )?;
    output::write_json(&dir.join("nominal.json"), &data.nominal)?;
    output::write_json(&dir.join("nominal-half-step.json"), &data.nominal_half)?;
    let mut files: Vec<(String, String)> = figures.into_iter().map(|f| (f.file, f.what)).collect();
    files.extend([
        pair("nominal.md", "the nominal table"),
        pair(
            "nominal.json",
            "the nominal study's results, every run (docs/conventions.md §6.3)",
        ),
        pair("nominal-half-step.json", "the same study at dt/2"),
    ]);
    Ok(summary(TITLE, text, files, vec![table]))
}

fn sweep_section(
    data: &StudyReportData,
    sweep: &StudyResult,
    json: &str,
    dir: &Path,
) -> Result<SectionSummary, OutputError> {
    const TITLE: &str = "Sweep";
    let file = &data.file;
    let fixed = file.fixed_in_sweep.as_deref();
    let figure_study = StudyFigures {
        file: &file.name,
        study: &file.sweep_study,
        fixed,
        swept: &file.swept,
        swept_values: &file.swept_values,
        plane: file.plane,
        // the nominal section draws the settle map
        settle_map: Some(false),
    };
    let figures = if file.swept.len() <= super::study_figures::MAX_SWEPT_KEYS {
        figure_study.draw(dir, sweep)?
    } else {
        Vec::new()
    };
    let points = &file.points;
    let table = tables::sweep_table(sweep, points);
    let counts: Vec<String> = sweep
        .controllers
        .iter()
        .map(|c| {
            let settled = c.points.iter().filter(|p| p.nast.is_some()).count();
            format!("`{}` {settled}", c.id)
        })
        .collect();
    let text = format!(
        "{} points over {}{}: at how many every initial condition settles — {} (of {}).",
        points.len(),
        file.swept.join(" × "),
        fixed.map(|f| format!(" (with {f})")).unwrap_or_default(),
        counts.join(", "),
        points.len()
    );
    output::write_atomic(
        &dir.join("sweep.md"),
        section_markdown(TITLE, &text, std::slice::from_ref(&table)).as_bytes(),
    )?;
    output::write_atomic(&dir.join("sweep.json"), json.as_bytes())?;
    let mut charts = Vec::new();
    if let [key] = file.swept.as_slice() {
        let lines = sweep_lines(sweep, None);
        if let Some(figure) = figures.first() {
            charts.push(Chart::of_sweep(
                &figure.file,
                &format!("NAST against {key}"),
                key,
                &lines,
                XScale::Linear,
            ));
        }
    }
    let mut files: Vec<(String, String)> = figures.into_iter().map(|f| (f.file, f.what)).collect();
    files.extend([
        pair("sweep.md", "the sweep's table"),
        pair(
            "sweep.json",
            "the sweep's results with the file, as naive-control run writes them",
        ),
    ]);
    Ok(SectionSummary {
        charts,
        ..summary(TITLE, text, files, vec![table])
    })
}

fn margins_section(margins: &MarginsRecord, dir: &Path) -> Result<SectionSummary, OutputError> {
    const TITLE: &str = "Margins";
    let mut tables = Vec::new();
    let mut files = Vec::new();
    let mut sentences = Vec::new();
    let command = |k: usize| {
        margins.commands[k]
            .as_deref()
            .map(|c| format!(" (`{c}`)"))
            .unwrap_or_default()
    };
    if let Some(tests) = &margins.tests {
        let all: Vec<_> = tests.controllers.iter().flat_map(|c| &c.margins).collect();
        let count = |bound: Bound| all.iter().filter(|m| m.bound == bound).count();
        let split = all.iter().filter(|m| !m.interval).count();
        sentences.push(format!(
            "Each test's margin from the file's plant, without its [condition]{}: of {} margins \
             searched, {} are bounded within the range searched, {} settle as far as the search \
             looked, {} fail where the search starts (some initial condition does not settle \
             there) and {split} settling regions are not one interval.",
            command(0),
            all.len(),
            count(Bound::Found),
            count(Bound::BeyondSearch) + count(Bound::Refused),
            count(Bound::FailsAtStart),
        ));
        if let Some(paragraph) = super::margins::deployed_paragraph(tests) {
            sentences.push(paragraph);
        }
        output::write_atomic(&dir.join("margins.md"), tests.to_markdown().as_bytes())?;
        output::write_json(&dir.join("margins.json"), tests)?;
        files.push(pair(
            "margins.md",
            "each controller's margin on each test, with the NAST at 90 % of it",
        ));
        files.push(pair(
            "margins.json",
            "the same as data, with every search's bracket, pieces and probes",
        ));
        tables.push(tests.table());
    }
    if let Some(keys) = &margins.keys {
        let table = tables::key_margins_table(keys);
        sentences.push(format!(
            "Each condition key's margins below and above its value in the file's condition{}.",
            command(1)
        ));
        output::write_atomic(
            &dir.join("key-margins.md"),
            section_markdown(
                "Margins over condition keys",
                "",
                std::slice::from_ref(&table),
            )
            .as_bytes(),
        )?;
        output::write_json(&dir.join("key-margins.json"), keys)?;
        files.push(pair("key-margins.md", "the condition keys' margins"));
        files.push(pair(
            "key-margins.json",
            "the same as data, with every search's bracket and probes",
        ));
        tables.push(table);
    }
    if !margins.left_out.is_empty() {
        sentences.push(format!(
            "Left out, as they do not apply: {}.",
            margins
                .left_out
                .iter()
                .map(|(test, why)| format!("{test} ({why})"))
                .collect::<Vec<_>>()
                .join("; ")
        ));
    }
    Ok(summary(TITLE, sentences.join(" "), files, tables))
}

fn montecarlo_section(
    data: &StudyReportData,
    mc: &MonteCarloRecord,
    dir: &Path,
) -> Result<SectionSummary, OutputError> {
    const TITLE: &str = "Monte Carlo";
    let table = tables::montecarlo_table(&mc.summary);
    let keys = &data.file.uncertain;
    let best = mc
        .summary
        .iter()
        .max_by(|a, b| {
            a.probability
                .partial_cmp(&b.probability)
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .map(|c| {
            format!(
                "; the most robust is `{}`, P(settle) = {:.3}",
                c.id, c.probability
            )
        })
        .unwrap_or_default();
    let text = format!(
        "{} samples of {} drawn together by Latin hypercube (conventions §8.2), every controller \
         from every initial condition at each{best} (`{}`).",
        mc.samples,
        keys.join(", "),
        mc.command
    );
    output::write_atomic(
        &dir.join("montecarlo.md"),
        section_markdown(TITLE, &text, std::slice::from_ref(&table)).as_bytes(),
    )?;
    let mut lines = mc.lines.join("\n");
    lines.push('\n');
    output::write_atomic(&dir.join("montecarlo.jsonl"), lines.as_bytes())?;
    Ok(summary(
        TITLE,
        text,
        vec![
            pair("montecarlo.md", "the Monte Carlo's summary"),
            pair(
                "montecarlo.jsonl",
                "its header, every sample and the summary, as naive-control montecarlo prints them",
            ),
        ],
        vec![table],
    ))
}

fn worst_case_section(worst: &WorstCaseResult, dir: &Path) -> Result<SectionSummary, OutputError> {
    const TITLE: &str = "Worst case";
    let table = tables::worst_case_table(worst);
    let failing = worst
        .controllers
        .iter()
        .filter(|c| c.nast.is_none())
        .map(|c| format!("`{}`", c.id))
        .collect::<Vec<_>>();
    let text = format!(
        "The box of the [uncertain] ranges searched for each controller's worst point, {} \
         points each, then that point simulated again in full (conventions §8.4); {}.",
        worst.budget,
        if failing.is_empty() {
            "every controller settles at its worst point".to_string()
        } else {
            format!(
                "some initial condition fails at the worst point of {}",
                failing.join(", ")
            )
        }
    );
    output::write_atomic(
        &dir.join("worst-case.md"),
        section_markdown(TITLE, &text, std::slice::from_ref(&table)).as_bytes(),
    )?;
    output::write_json(&dir.join("worst-case.json"), worst)?;
    Ok(summary(
        TITLE,
        text,
        vec![
            pair("worst-case.md", "each controller's worst point"),
            pair(
                "worst-case.json",
                "the same as data, as naive-control worst-case writes it",
            ),
        ],
        vec![table],
    ))
}

fn tuning_section(tuning: &[TuningRecord], dir: &Path) -> Result<SectionSummary, OutputError> {
    const TITLE: &str = "Tuning";
    let table = tables::tuning_table(tuning);
    let changes: Vec<String> = tuning
        .iter()
        .map(|t| {
            let nast = |n: Option<f64>| n.map_or_else(|| "—".to_string(), |v| format!("{v:.2} s"));
            format!(
                "`{}` from {} to {}",
                t.result.id,
                nast(t.result.baseline_nast),
                nast(t.result.nast)
            )
        })
        .collect();
    let text = format!(
        "The tuner's search (conventions §7) over each named controller's tunable parameters: \
         NAST {}.",
        changes.join(", ")
    );
    output::write_atomic(
        &dir.join("tuning.md"),
        section_markdown(TITLE, &text, std::slice::from_ref(&table)).as_bytes(),
    )?;
    let results: Vec<&TuneResult> = tuning.iter().map(|t| &t.result).collect();
    output::write_json(&dir.join("tuning.json"), &results)?;
    Ok(summary(
        TITLE,
        text,
        vec![
            pair("tuning.md", "the tunings"),
            pair(
                "tuning.json",
                "each tuning's result, as naive-control tune writes it",
            ),
        ],
        vec![table],
    ))
}

/// The provenance section: the study file itself, beside the page as [`STUDY_COPY`].
fn provenance(
    data: &StudyReportData,
    labels: &StudyReportLabels,
    dir: &Path,
) -> Result<SectionSummary, OutputError> {
    output::write_atomic(&dir.join(STUDY_COPY), data.file.text.as_bytes())?;
    Ok(summary(
        "Provenance",
        format!(
            "Made by naive-control {} at {} by `{}`, from the study file `{}` (below, and beside \
             this page as `{STUDY_COPY}`). Every number on this page comes from a run of this \
             command.",
            crate::VERSION,
            labels.made_at,
            labels.command,
            data.file.name
        ),
        vec![pair(STUDY_COPY, "the study file the report was made from")],
        Vec::new(),
    ))
}

/// Write the provenance section and the report's `index.html` and `index.md` into `dir`, after
/// [`render`] wrote `sections` there; `seconds` is how long the report took.
pub fn finish(
    data: &StudyReportData,
    labels: &StudyReportLabels,
    mut sections: Vec<SectionSummary>,
    seconds: f64,
    dir: &Path,
) -> Result<Vec<SectionSummary>, OutputError> {
    sections.push(provenance(data, labels, dir)?);
    let config = &data.nominal_study.config;
    let intro = format!(
        "The study file `{}` simulated: {} controllers, {}. Every number on this page comes \
         from a run of this report; the same tables are in the Markdown and JSON files beside \
         this page (index.md lists them).",
        data.file.name,
        data.nominal.controllers.len(),
        match &data.file.plant {
            Some((name, states, outputs)) =>
                format!("the plant `{name}` ({states} states, {outputs} outputs)"),
            None => "the paper's double integrator".to_string(),
        }
    );
    let mut page_sections = html_sections(&sections);
    if let Some(last) = page_sections.last_mut() {
        last.verbatim = Some(data.file.text.clone());
    }
    let page = html::page(
        &labels.title,
        &intro,
        &html::Provenance {
            version: crate::VERSION,
            dt: config.dt,
            horizon: config.horizon,
            command: labels.command.clone(),
            seconds,
            made_at: Some(labels.made_at.clone()),
        },
        &page_sections,
    );
    output::write_atomic(&dir.join(INDEX_HTML), page.as_bytes())?;
    let mut index = format!("{INDEX_HEADING}\n\n# {}\n\n{intro}\n\n", labels.title);
    index.push_str(&format!(
        "- [`{INDEX_HTML}`]({INDEX_HTML}) — this report as one web page: the tables and figures together\n\n"
    ));
    for s in &sections {
        index.push_str(&format!("## {}\n\n{}\n\n", s.title, s.summary));
        for (file, what) in &s.files {
            index.push_str(&format!("- [`{file}`]({file}) — {what}\n"));
        }
        index.push('\n');
    }
    output::write_atomic(&dir.join("index.md"), index.as_bytes())?;
    Ok(sections)
}
