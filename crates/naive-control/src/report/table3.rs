//! Table 3 (disturbance rejection and command following) from a written rule, next to the
//! paper's letters, and Figs. 11–14 (unit step responses).
//!
//! **The rule** (chosen from what a control engineer would call good, not fitted to the
//! letters). A run's steady-state error `e` is the peak `|q1 − r|` over the last 20 % of the
//! horizon; a run is *bounded* when it did not diverge and `e ≤ 5·A` (`A` the disturbance's
//! height or amplitude: five times the offset a unit spring would leave).
//! - Reject Step / Reject Sine (every run of the 3 steps or 2 sinusoids × 20 initial
//!   conditions): **E** every run cancels it (`e ≤ 0.01`, the settling radius); **G** every
//!   run bounded and the mean `e/A ≤ 1` (no worse than a unit-stiffness spring); **F** every
//!   run bounded; **P** at least half bounded; **VP** fewer (the loop goes unstable).
//! - Follow Step (the unit step from rest): **E** settles (`|q1 − r| ≤ 0.01` from then on) with
//!   at most 5 % overshoot and a 2 % settling time of at most 5 s; **G** settles with at most
//!   20 % overshoot within 15 s; **F** settles; **P** bounded (`e ≤ 0.5`); **VP** otherwise.
//! - Integrator Added compares the controller with its integral version (SPEC §4; for a law
//!   without one, the ad hoc integrator of Fig. 9 with gain [`AD_HOC_GAIN`]) on the step
//!   disturbances, by what integral action is for — cancelling them: "not required" if the
//!   controller already cancels every step (E); "improves" if the integral version cancels more
//!   runs, keeps every run bounded and still settles every nominal run; "improves but
//!   robustness degrades" if it cancels more runs but some run winds up (unbounded) or a
//!   nominal run no longer settles; "goes unstable" if it cancels no more runs and some wind
//!   up; otherwise "no improvement".

use super::output;
use super::response_plot::{draw_responses, ResponseLine};
use super::{ReproduceOptions, Section, SectionSummary};
use crate::control::ControllerId;
use crate::engine::AnyController;
use crate::error::{ConfigError, OutputError};
use crate::experiment::suite::TestId;
use crate::experiment::{
    run_condition_observed, run_study_with_progress, PointResult, Study, StudyResult, Work,
    INITIAL_COUNT,
};
use crate::rating::Grade;
use crate::sim::{SimConfig, TrajectoryRecorder};
use serde::Serialize;

/// The ad hoc integrator's gain for the laws without an integral version (Fig. 9). One small
/// gain for all: the paper says only that it must be "carefully chosen".
pub const AD_HOC_GAIN: f64 = 0.05;

/// The paper's Table 3: Reject Step, Reject Sine, Follow Step, Integrator Added.
pub const PAPER_TABLE3: &[(ControllerId, [&str; 3], &str)] = &[
    (ControllerId::Pd, ["G", "F", "F"], "Improves"),
    (ControllerId::LqgFullState, ["F", "F", "F"], "Improves"),
    (ControllerId::LqgOutput, ["P", "P", "P"], "Improves"),
    (ControllerId::MinimumTime, ["E", "E", "E"], "Not required"),
    (
        ControllerId::MinimumEnergyClosedLoop,
        ["F", "P", "G"],
        "Improves but robustness degrades",
    ),
    (ControllerId::Saturation, ["VP", "P", "F"], "Improves"),
    (ControllerId::TrapDoor, ["P", "VP", "VP"], "Goes unstable"),
    (
        ControllerId::DiscontinuousSlidingMode,
        ["VP", "F", "F"],
        "Improves but robustness degrades",
    ),
    (
        ControllerId::ContinuousSlidingMode,
        ["P", "F", "G"],
        "Improves but robustness degrades",
    ),
    (ControllerId::Homogeneous, ["F", "F", "F"], "Improves"),
    (ControllerId::DirectAdaptive, ["E", "E", "VP"], "Improves"),
];

/// The largest steady-state error of a bounded run, relative to the signal's size.
const BOUNDED_RATIO: f64 = 5.0;
/// A cancelled disturbance leaves the body within the settling radius.
const CANCELLED: f64 = 0.01;

/// How the runs of a disturbance sweep fared.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rejection {
    /// runs made
    pub runs: usize,
    /// runs with `e ≤ 0.01`
    pub cancelled: usize,
    /// runs bounded (`e ≤ 5 A`, not diverged)
    pub bounded: usize,
    /// mean `e / A` over the bounded runs
    pub mean_ratio: Option<f64>,
    /// the grade
    pub grade: Grade,
}

/// Rate a disturbance sweep (its points' values are the signal sizes).
pub fn rate_rejection(points: &[PointResult]) -> Rejection {
    let (mut runs, mut cancelled, mut bounded, mut ratio_sum) = (0, 0, 0, 0.0);
    for p in points {
        let size = p.value.unwrap_or(1.0).abs().max(1e-12);
        for r in &p.runs {
            runs += 1;
            let Some(e) = r.steady_state_error.filter(|e| e.is_finite()) else {
                continue;
            };
            if e <= CANCELLED {
                cancelled += 1;
            }
            if e <= BOUNDED_RATIO * size {
                bounded += 1;
                ratio_sum += e / size;
            }
        }
    }
    let mean_ratio = (bounded > 0).then(|| ratio_sum / bounded as f64);
    let grade = if runs > 0 && cancelled == runs {
        Grade::E
    } else if bounded == runs && mean_ratio.is_some_and(|m| m <= 1.0) {
        Grade::G
    } else if bounded == runs {
        Grade::F
    } else if 2 * bounded >= runs {
        Grade::P
    } else {
        Grade::VP
    };
    Rejection {
        runs,
        cancelled,
        bounded,
        mean_ratio,
        grade,
    }
}

/// Rate the unit step response (the command-step study's single point).
pub fn rate_step(point: &PointResult) -> Grade {
    let Some(run) = point.runs.first() else {
        return Grade::VP;
    };
    let info = run.step_info;
    let settled = run.ast.is_some();
    let within = |overshoot: f64, time: f64| {
        info.is_some_and(|i| i.overshoot <= overshoot && i.settling_time <= time)
    };
    match run.steady_state_error {
        _ if settled && within(5.0, 5.0) => Grade::E,
        _ if settled && within(20.0, 15.0) => Grade::G,
        _ if settled => Grade::F,
        Some(e) if e.is_finite() && e <= 0.5 => Grade::P,
        _ => Grade::VP,
    }
}

/// One row of our Table 3.
#[derive(Debug, Clone, Serialize)]
pub struct Table3Row {
    /// controller id
    pub id: &'static str,
    /// its integral version (or `id` with the ad hoc integrator)
    pub integral: String,
    /// Reject Step
    pub reject_step: Rejection,
    /// Reject Sine
    pub reject_sine: Rejection,
    /// Follow Step grade
    pub follow_step: Grade,
    /// the step response's figures
    pub step_info: Option<crate::metrics::StepInfo>,
    /// Reject Step of the integral version
    pub integral_reject_step: Rejection,
    /// nominal runs of the integral version that settle, of 20
    pub integral_nominal_settled: usize,
    /// Integrator Added, by the rule
    pub integrator_added: &'static str,
    /// the paper's letters: Reject Step, Reject Sine, Follow Step
    pub paper: [&'static str; 3],
    /// the paper's Integrator Added
    pub paper_integrator: &'static str,
}

fn integrator_added(
    base: &Rejection,
    integral: &Rejection,
    nominal_settled: usize,
) -> &'static str {
    let cancels_more = integral.cancelled > base.cancelled;
    let winds_up = integral.bounded < integral.runs;
    if base.grade == Grade::E {
        "Not required"
    } else if cancels_more && !winds_up && nominal_settled == INITIAL_COUNT {
        "Improves"
    } else if cancels_more {
        "Improves but robustness degrades"
    } else if winds_up {
        "Goes unstable"
    } else {
        "No improvement"
    }
}

/// The integral version of a suite controller: its own (SPEC §4) or the ad hoc integrator.
pub fn integral_version(id: ControllerId) -> Result<AnyController, ConfigError> {
    match id.integral_version() {
        Some(own) => own.build_nominal(),
        None => id.build_nominal()?.with_integrator(AD_HOC_GAIN),
    }
}

fn label(c: &AnyController) -> String {
    match c.integrator() {
        Some(k) => format!("{} + ad hoc integrator (k_I = {k})", c.name()),
        None => c.name().to_string(),
    }
}

/// The Markdown of Table 3.
pub fn table3_markdown(rows: &[Table3Row]) -> String {
    let mut md = String::from(
        "# Table 3: disturbance rejection and command following\n\n\
         Ours by the rule in `crates/naive-control/src/report/table3.rs` (written before looking at the letters), \
         the paper's in brackets. Steps d ∈ {0.25, 0.5, 0.75} and sinusoids of amplitude {0.25, 0.5} at 0.1 Hz at the \
         plant input, 20 initial conditions each; the unit step command from rest at the origin. e: the steady-state \
         error, peak |q1 − r| over the last 20 % of the 200 s horizon.\n\n\
         | controller | Reject Step | Reject Sine | Follow Step | Integrator Added | integral version |\n\
         |---|---|---|---|---|---|\n",
    );
    let mut agree = 0;
    let mut cells = 0;
    for r in rows {
        let ours = [r.reject_step.grade, r.reject_sine.grade, r.follow_step];
        let mut line = format!("| `{}` |", r.id);
        for (k, g) in ours.iter().enumerate() {
            let mark = if g.to_string() == r.paper[k] {
                agree += 1;
                ""
            } else {
                " ≠"
            };
            cells += 1;
            line.push_str(&format!(" {g} ({}){mark} |", r.paper[k]));
        }
        let same = r.integrator_added.eq_ignore_ascii_case(r.paper_integrator);
        if same {
            agree += 1;
        }
        cells += 1;
        line.push_str(&format!(
            " {} ({}){} | {} |\n",
            r.integrator_added,
            r.paper_integrator,
            if same { "" } else { " ≠" },
            r.integral
        ));
        md.push_str(&line);
    }
    md.push_str(&format!(
        "\n**Agreement: {agree} of {cells} cells.**\n\n## What the measured responses show\n\n"
    ));
    for r in rows {
        let ratio = |x: &Rejection| x.mean_ratio.map_or("—".to_string(), |m| format!("{m:.2}"));
        md.push_str(&format!(
            "- `{}`: steps — {}/{} runs cancelled, {}/{} bounded, mean e/d {}; sinusoids — {}/{} bounded, mean e/A {}; \
             step command — {}; with the integral version ({}): steps {}/{} cancelled, {}/{} bounded, nominal {}/20 settle.\n",
            r.id,
            r.reject_step.cancelled,
            r.reject_step.runs,
            r.reject_step.bounded,
            r.reject_step.runs,
            ratio(&r.reject_step),
            r.reject_sine.bounded,
            r.reject_sine.runs,
            ratio(&r.reject_sine),
            r.step_info.map_or("no response figures (diverged)".to_string(), |i| format!(
                "rise {:.2} s, overshoot {:.1} %, 2 % settling {:.2} s",
                i.rise_time, i.overshoot, i.settling_time
            )),
            r.integral,
            r.integral_reject_step.cancelled,
            r.integral_reject_step.runs,
            r.integral_reject_step.bounded,
            r.integral_reject_step.runs,
            r.integral_nominal_settled
        ));
    }
    md
}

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

/// How long the response figures show, s.
const FIGURE_SPAN: f64 = 40.0;

fn response(
    controller: &AnyController,
    test: TestId,
    value: Option<f64>,
    config: &SimConfig,
) -> Vec<(f64, f64)> {
    let config = SimConfig {
        horizon: FIGURE_SPAN.min(config.horizon),
        ..*config
    };
    let Ok(condition) = test.condition(value, None, 0) else {
        return Vec::new();
    };
    let mut recorder = TrajectoryRecorder::new(20, (config.horizon / config.dt) as usize / 20);
    run_condition_observed(
        &condition,
        controller,
        &config,
        [0.0, 0.0],
        0,
        &mut recorder,
    );
    let tr = recorder.finish();
    tr.t.iter().zip(&tr.body).map(|(&t, b)| (t, b[0])).collect()
}

/// Table 3 and Figs. 11–14 as a section of `reproduce`.
pub struct ResponseSection;

impl ResponseSection {
    /// The suite's controllers and their integral versions.
    fn controllers() -> Result<(Vec<AnyController>, Vec<AnyController>), ConfigError> {
        let base = ControllerId::suite()
            .iter()
            .map(|id| id.build_nominal())
            .collect::<Result<_, _>>()?;
        let integral = ControllerId::suite()
            .iter()
            .map(|&id| integral_version(id))
            .collect::<Result<_, _>>()?;
        Ok((base, integral))
    }

    fn studies(
        controllers: &[AnyController],
        config: &SimConfig,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<[StudyResult; 4], OutputError> {
        let run = |test: TestId| -> Result<StudyResult, OutputError> {
            let study = test
                .study(controllers.to_vec(), *config, None, None, 0)
                .map_err(|e| OutputError::Serialize {
                    what: test.to_string(),
                    reason: e.to_string(),
                })?;
            Ok(run_study_with_progress(&study, on_run))
        };
        Ok([
            run(TestId::DisturbanceStep)?,
            run(TestId::DisturbanceSine)?,
            run(TestId::CommandStep)?,
            run(TestId::CommandSine)?,
        ])
    }
}

impl Section for ResponseSection {
    fn title(&self) -> &'static str {
        "Disturbance rejection and command following: Table 3 and Figs. 11–14"
    }

    fn run_count(&self, _options: &ReproduceOptions) -> usize {
        let n = 2 * ControllerId::suite().len();
        n * (5 * INITIAL_COUNT + 2) + n / 2 * INITIAL_COUNT
    }

    fn work(&self, options: &ReproduceOptions) -> Result<Work, ConfigError> {
        let (base, integral) = Self::controllers()?;
        let mut all = base;
        all.extend(integral.iter().cloned());
        TestId::RESPONSE.iter().try_fold(
            Study::nominal(integral, options.config).work()?,
            |sum, test| {
                let study = test.study(all.clone(), options.config, None, None, 0)?;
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
        let (base, integral) = Self::controllers().map_err(|e| OutputError::Serialize {
            what: "the suite's controllers".into(),
            reason: e.to_string(),
        })?;
        let mut all = base.clone();
        all.extend(integral.iter().cloned());
        let studies = Self::studies(&all, &options.config, on_run)?;
        let names = [
            "disturbance-step",
            "disturbance-sine",
            "command-step",
            "command-sine",
        ];
        let mut files = Vec::new();
        for (study, name) in studies.iter().zip(names) {
            let file = format!("sweep-{name}.json");
            output::write_json(&dir.join(&file), study)?;
            files.push((file, format!("the {name} test, every run (SPEC §5)")));
        }
        let nominal_integral =
            run_study_with_progress(&Study::nominal(integral.clone(), options.config), on_run);
        let n = base.len();
        let rows: Vec<Table3Row> = ControllerId::suite()
            .iter()
            .enumerate()
            .map(|(k, &id)| {
                let paper = PAPER_TABLE3.iter().find(|(p, _, _)| *p == id);
                let reject_step = rate_rejection(&studies[0].controllers[k].points);
                let integral_reject_step = rate_rejection(&studies[0].controllers[n + k].points);
                let integral_nominal_settled = nominal_integral.controllers[k].points[0].settled;
                let step_point = &studies[2].controllers[k].points[0];
                Table3Row {
                    id: id.as_str(),
                    integral: label(&integral[k]),
                    reject_step,
                    reject_sine: rate_rejection(&studies[1].controllers[k].points),
                    follow_step: rate_step(step_point),
                    step_info: step_point.runs.first().and_then(|r| r.step_info),
                    integral_reject_step,
                    integral_nominal_settled,
                    integrator_added: integrator_added(
                        &reject_step,
                        &integral_reject_step,
                        integral_nominal_settled,
                    ),
                    paper: paper.map_or(["—"; 3], |p| p.1),
                    paper_integrator: paper.map_or("—", |p| p.2),
                }
            })
            .collect();
        let markdown = table3_markdown(&rows);
        output::write_atomic(&dir.join("table3.md"), markdown.as_bytes())?;
        output::write_json(&dir.join("table3.json"), &rows)?;
        files.insert(
            0,
            (
                "table3.md".to_string(),
                "Table 3, ours next to the paper's, each row's measured responses".to_string(),
            ),
        );
        files.insert(
            1,
            ("table3.json".to_string(), "the same as data".to_string()),
        );

        let reference: Vec<(f64, f64)> = vec![(0.0, 1.0), (FIGURE_SPAN, 1.0)];
        for (file, title, ids) in STEP_FIGURES {
            let mut lines = Vec::new();
            for (colour, &id) in ids.iter().enumerate() {
                let k = ControllerId::suite()
                    .iter()
                    .position(|s| *s == id)
                    .unwrap_or(0);
                lines.push(ResponseLine {
                    label: id.to_string(),
                    points: response(&base[k], TestId::CommandStep, None, &options.config),
                    colour,
                    dashed: false,
                });
                lines.push(ResponseLine {
                    label: label(&integral[k]),
                    points: response(&integral[k], TestId::CommandStep, None, &options.config),
                    colour,
                    dashed: true,
                });
            }
            let title = format!("{title}; integral versions dashed");
            draw_responses(&dir.join(file), &title, "q1", &lines, Some(&reference))?;
            files.push((
                file.to_string(),
                "position against time, integral versions dashed".to_string(),
            ));
        }
        for (file, test, value, title) in [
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
        ] {
            let picks = [
                ControllerId::Pd,
                ControllerId::MinimumTime,
                ControllerId::Saturation,
                ControllerId::Homogeneous,
            ];
            let mut lines = Vec::new();
            for (colour, id) in picks.iter().enumerate() {
                let k = ControllerId::suite()
                    .iter()
                    .position(|s| s == id)
                    .unwrap_or(0);
                for (c, dashed) in [(&base[k], false), (&integral[k], true)] {
                    lines.push(ResponseLine {
                        label: label(c),
                        points: response(c, test, Some(value), &options.config),
                        colour,
                        dashed,
                    });
                }
            }
            let title = format!("{title}; integral versions dashed");
            draw_responses(&dir.join(file), &title, "q1", &lines, None)?;
            files.push((
                file.to_string(),
                "position against time, integral versions dashed".to_string(),
            ));
        }
        let agree = rows
            .iter()
            .map(|r| {
                [r.reject_step.grade, r.reject_sine.grade, r.follow_step]
                    .iter()
                    .zip(r.paper)
                    .filter(|(g, p)| g.to_string() == *p)
                    .count()
                    + usize::from(r.integrator_added.eq_ignore_ascii_case(r.paper_integrator))
            })
            .sum::<usize>();
        Ok(SectionSummary {
            title: self.title().to_string(),
            files,
            summary: format!(
                "Table 3 by a written rule: {agree} of {} cells agree with the paper's letters.",
                4 * rows.len()
            ),
            display: Some(markdown),
        })
    }
}
