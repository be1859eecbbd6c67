//! The response figures of the disturbance and command section: Figs. 11–14 (unit step
//! responses) and two disturbance responses, each controller's line beside its integral
//! version's, dashed. Planned before anything runs, so their runs are counted with the rest.

use super::chart::{thinned, Chart, Series};
use super::response_plot::{draw_responses, ResponseLine};
use super::section::Cost;
use super::table3::label;
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, OutputError};
use crate::experiment::suite::TestId;
use crate::experiment::{single_run, Condition, Runner, Work};
use crate::sim::{SimConfig, TrajectoryRecorder};
use serde::Serialize;
use std::path::Path;

/// Figs. 11–14: the paper's grouping of the step responses.
pub const STEP_FIGURES: [(&str, &str, &[ControllerId]); 4] = [
    (
        "fig11-step-responses.svg",
        "Fig. 11 — unit step responses (PD, LQG full state, LQG output feedback)",
        &[
            ControllerId::Pd,
            ControllerId::LqgFullState,
            ControllerId::LqgOutput,
        ],
    ),
    (
        "fig12-step-responses.svg",
        "Fig. 12 — unit step responses (minimum time, minimum energy, saturation)",
        &[
            ControllerId::MinimumTime,
            ControllerId::MinimumEnergyClosedLoop,
            ControllerId::Saturation,
        ],
    ),
    (
        "fig13-step-responses.svg",
        "Fig. 13 — unit step responses (continuous sliding mode, homogeneous)",
        &[
            ControllerId::ContinuousSlidingMode,
            ControllerId::Homogeneous,
        ],
    ),
    (
        "fig14-step-responses.svg",
        "Fig. 14 — unit step responses (trap door, discontinuous sliding mode)",
        &[
            ControllerId::TrapDoor,
            ControllerId::DiscontinuousSlidingMode,
        ],
    ),
];

/// The disturbance responses: file, test, disturbance size and title.
pub const DISTURBANCE_FIGURES: [(&str, TestId, f64, &str); 2] = [
    (
        "disturbance-step-response.svg",
        TestId::DisturbanceStep,
        0.5,
        "Response to a step disturbance d = 0.5 from rest",
    ),
    (
        "disturbance-sine-response.svg",
        TestId::DisturbanceSine,
        0.5,
        "Response to a 0.1 Hz sinusoidal disturbance of amplitude 0.5 from rest",
    ),
];

/// The controllers the disturbance responses show.
pub const DISTURBANCE_PICKS: [ControllerId; 4] = [
    ControllerId::Pd,
    ControllerId::MinimumTime,
    ControllerId::Saturation,
    ControllerId::Homogeneous,
];

/// How long the response figures show, s.
pub const FIGURE_SPAN: f64 = 40.0;

/// One line of a response figure, before it runs.
#[derive(Debug, Clone)]
struct PlannedLine {
    label: String,
    controller: AnyController,
    condition: Condition,
    colour: usize,
    dashed: bool,
}

/// A response figure, before its runs.
#[derive(Debug, Clone)]
struct PlannedFigure {
    file: &'static str,
    title: String,
    /// whether the figure shows the unit reference
    reference: bool,
    lines: Vec<PlannedLine>,
}

/// The response figures' runs: one from rest per line, over [`FIGURE_SPAN`].
#[derive(Debug, Clone)]
pub struct FigureRuns {
    config: SimConfig,
    figures: Vec<PlannedFigure>,
}

impl FigureRuns {
    fn lines(&self) -> impl Iterator<Item = &PlannedLine> {
        self.figures.iter().flat_map(|f| &f.lines)
    }
}

impl Cost for FigureRuns {
    fn run_count(&self) -> usize {
        self.lines().count()
    }

    fn work(&self) -> Result<Work, ConfigError> {
        self.lines().try_fold(Work::default(), |sum, line| {
            Ok(sum.then(single_run(&line.controller, &self.config)?))
        })
    }
}

/// A response figure as drawn.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseFigure {
    /// file name
    pub file: &'static str,
    /// title
    pub title: String,
    /// the reference, if the figure shows it
    pub reference: Option<Vec<(f64, f64)>>,
    /// the lines
    pub lines: Vec<ResponseLine>,
}

/// The response figures of `base` and `integral` (the suite's controllers and their integral
/// versions), each controller's line beside its integral version's, dashed.
pub fn plan_figures(
    base: &[AnyController],
    integral: &[AnyController],
    config: &SimConfig,
) -> Result<FigureRuns, ConfigError> {
    let pair = |id: ControllerId| {
        base.iter()
            .zip(integral)
            .find(|(b, _)| b.builtin() == Some(id))
            .map(|(b, i)| [(b, false), (i, true)])
    };
    let lines = |ids: &[ControllerId], condition: &Condition| -> Vec<PlannedLine> {
        ids.iter()
            .enumerate()
            .filter_map(|(colour, &id)| Some((colour, pair(id)?)))
            .flat_map(|(colour, pair)| {
                pair.map(|(controller, dashed)| PlannedLine {
                    label: label(controller),
                    controller: controller.clone(),
                    condition: condition.clone(),
                    colour,
                    dashed,
                })
            })
            .collect()
    };
    let mut figures = Vec::new();
    let step = TestId::CommandStep.condition(None).build()?;
    for (file, title, ids) in STEP_FIGURES {
        figures.push(PlannedFigure {
            file,
            title: format!("{title}; integral versions dashed"),
            reference: true,
            lines: lines(ids, &step),
        });
    }
    for (file, test, value, title) in DISTURBANCE_FIGURES {
        figures.push(PlannedFigure {
            file,
            title: format!("{title}; integral versions dashed"),
            reference: false,
            lines: lines(&DISTURBANCE_PICKS, &test.condition(Some(value)).build()?),
        });
    }
    Ok(FigureRuns {
        config: SimConfig {
            horizon: FIGURE_SPAN.min(config.horizon),
            ..*config
        },
        figures,
    })
}

/// The position against time of `line`'s run from rest.
fn record(line: &PlannedLine, config: &SimConfig) -> Vec<(f64, f64)> {
    let mut recorder = TrajectoryRecorder::new(20, (config.horizon / config.dt) as usize / 20);
    Runner::condition(&line.condition, &line.controller, config).record([0.0, 0.0], &mut recorder);
    let tr = recorder.finish();
    tr.t.iter().zip(&tr.body).map(|(&t, b)| (t, b[0])).collect()
}

/// Run the lines of the figures of `runs`, calling `on_run` after each.
pub fn figure_data(runs: &FigureRuns, on_run: &(dyn Fn() + Sync)) -> Vec<ResponseFigure> {
    runs.figures
        .iter()
        .map(|figure| ResponseFigure {
            file: figure.file,
            title: figure.title.clone(),
            reference: figure
                .reference
                .then(|| vec![(0.0, 1.0), (FIGURE_SPAN, 1.0)]),
            lines: figure
                .lines
                .iter()
                .map(|line| {
                    let points = record(line, &runs.config);
                    on_run();
                    ResponseLine {
                        label: line.label.clone(),
                        points,
                        colour: line.colour,
                        dashed: line.dashed,
                    }
                })
                .collect(),
        })
        .collect()
}

/// The colours of the figure files' lines, as the web page's charts write them.
const CHART_COLOURS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
];

/// The web page's chart of `figure`: the same lines (a law and its integral version in one
/// colour, the version dashed), the reference in black, values clipped to ±5 as in the file.
pub fn figure_chart(figure: &ResponseFigure) -> Chart {
    let clipped = |points: &[(f64, f64)]| -> Vec<(f64, f64)> {
        points
            .iter()
            .map(|&(t, y)| (t, y.clamp(-5.0, 5.0)))
            .collect()
    };
    let mut series: Vec<Series> = figure
        .lines
        .iter()
        .map(|line| Series {
            label: line.label.clone(),
            points: thinned(&clipped(&line.points)),
            notes: Vec::new(),
            dashed: line.dashed,
            colour: Some(CHART_COLOURS[line.colour % CHART_COLOURS.len()]),
        })
        .collect();
    if let Some(reference) = &figure.reference {
        series.push(Series {
            label: "reference r".into(),
            points: thinned(reference),
            notes: Vec::new(),
            dashed: false,
            colour: Some("#000000"),
        });
    }
    Chart {
        file: figure.file.to_string(),
        title: figure.title.clone(),
        x_label: "t (s)".into(),
        y_label: "q1 (clipped to ±5)".into(),
        log_x: false,
        markers: false,
        series,
    }
}

/// Draw `figure` into `dir`; returns its file with a description.
pub fn draw_figure(dir: &Path, figure: &ResponseFigure) -> Result<(String, String), OutputError> {
    draw_responses(
        &dir.join(figure.file),
        &figure.title,
        "q1",
        &figure.lines,
        figure.reference.as_deref(),
    )?;
    Ok((
        figure.file.to_string(),
        "position against time, integral versions dashed".to_string(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::table3::integral_version;

    #[test]
    fn every_figure_shows_each_controller_beside_its_integral_version() {
        let suite = ControllerId::suite();
        let base: Vec<AnyController> = suite.iter().map(|id| id.build_nominal().unwrap()).collect();
        let integral: Vec<AnyController> = suite
            .iter()
            .map(|&id| integral_version(id).unwrap())
            .collect();
        let runs = plan_figures(&base, &integral, &SimConfig::default()).expect("valid");
        let listed: Vec<&[ControllerId]> = STEP_FIGURES
            .iter()
            .map(|(_, _, ids)| *ids)
            .chain(DISTURBANCE_FIGURES.iter().map(|_| &DISTURBANCE_PICKS[..]))
            .collect();
        assert_eq!(runs.figures.len(), listed.len());
        for (figure, ids) in runs.figures.iter().zip(listed) {
            assert_eq!(figure.lines.len(), 2 * ids.len(), "{}", figure.file);
            for (pair, &id) in figure.lines.chunks(2).zip(ids) {
                assert_eq!(pair[0].controller.builtin(), Some(id));
                assert!(!pair[0].dashed && pair[1].dashed);
                assert_eq!(pair[0].colour, pair[1].colour);
            }
        }
        assert_eq!(runs.config.horizon, FIGURE_SPAN);
    }
}
