//! The figures of a study of one's own (a study file's `[output] figures = true`), chosen by
//! the sweep's shape:
//!
//! - no sweep: the phase portraits of every controller under the file's condition, from its
//!   initial conditions (`phase-portraits.svg`);
//! - one swept key: NAST against it, one line per controller (`nast.svg`);
//! - two swept keys: a heat map of NAST per controller over the grid (`nast-heat-map.svg`);
//!
//! and, beside it, the settle map (`settle-map.svg`, see [`super::settle_map`]) when the
//! initial conditions are not one circle about the origin (a grid, a box, a list of points at
//! several distances) or when the file asks for it. Portraits and map are drawn in the plane
//! of the two plant states `[output] plane` chooses (by default the first two: the body's
//! `(q1, q2)` on the paper's plants).
//!
//! Each file is written whole (a temporary file renamed over its path) into a folder that is
//! created if missing; other files in the folder are left alone.

use super::chart::XScale;
use super::heat_map::{draw_nast_heat_map, Axis};
use super::output::create_folder;
use super::phase::{draw_phase_figure, record_portraits_under, PhaseAxes, PhasePortrait};
use super::plane::{Plane, StateNames};
use super::settle_map::{draw_settle_map, settle_panels, shown_points};
use super::sweep_plot::draw_sweep;
use crate::base::InitialPoint;
use crate::error::{ConfigError, OutputError, Role};
use crate::experiment::{Study, StudyResult, Work};
use std::path::Path;

/// The files the figures may be written to, whichever the sweep's shape.
pub const FIGURE_FILES: [&str; 4] = [
    "phase-portraits.svg",
    "nast.svg",
    "nast-heat-map.svg",
    "settle-map.svg",
];

/// The most swept keys a figure draws: a line plot for one, a heat map for two.
pub const MAX_SWEPT_KEYS: usize = 2;

/// A phase-portrait figure draws at most this many of a file's initial conditions (evenly
/// spaced through its list): more paths than this hide one another.
pub const MAX_PORTRAIT_PATHS: usize = 40;

/// One figure written: its file name in the folder and what it shows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Figure {
    /// the file name
    pub file: String,
    /// what it shows
    pub what: String,
}

/// The initial conditions a phase-portrait figure draws: all of them, or
/// [`MAX_PORTRAIT_PATHS`] evenly spaced.
fn portrait_starts(initial: &[InitialPoint]) -> Vec<InitialPoint> {
    if initial.len() <= MAX_PORTRAIT_PATHS {
        return initial.to_vec();
    }
    (0..MAX_PORTRAIT_PATHS)
        .map(|k| initial[k * initial.len() / MAX_PORTRAIT_PATHS])
        .collect()
}

/// Whether the initial conditions all lie at one distance from the origin (a circle, as the
/// paper's): a settle map of them says no more than the portraits' captions.
fn on_one_circle(initial: &[InitialPoint]) -> bool {
    let radii: Vec<f64> = initial
        .iter()
        .map(|p| p.as_slice().iter().map(|v| v * v).sum::<f64>().sqrt())
        .collect();
    match radii.first() {
        None => true,
        Some(&first) => radii
            .iter()
            .all(|r| (r - first).abs() <= 1e-9 * first.max(1.0)),
    }
}

/// A study whose figures are drawn: the study, its name in titles and messages, what it
/// holds fixed, the keys it sweeps with their values, and the plane the states are drawn
/// in.
#[derive(Debug, Clone, Copy)]
pub struct StudyFigures<'a> {
    /// the study's name as given (a study file's path)
    pub file: &'a str,
    /// the study: one condition per sweep point
    pub study: &'a Study,
    /// the condition it holds fixed, in words, leaving out the swept keys (`None`: nothing)
    pub fixed: Option<&'a str>,
    /// the swept keys, the first varying slowest
    pub swept: &'a [&'static str],
    /// each swept key's values
    pub swept_values: &'a [Vec<f64>],
    /// the two plant states the portraits and the settle map are drawn in
    pub plane: Plane,
    /// whether to draw the settle map: `None` when the initial conditions are not one circle
    /// about the origin
    pub settle_map: Option<bool>,
}

impl StudyFigures<'_> {
    /// The simulations the figures add to the study's own: the recorded runs of the phase
    /// portraits (a sweep's figures are drawn from its results).
    pub fn work(&self) -> Result<Work, ConfigError> {
        match (self.swept.len(), self.study.conditions.first()) {
            (0, Some(condition)) => Study {
                conditions: vec![condition.clone()],
                initial: portrait_starts(&self.study.initial),
                mirror_pairs: false,
                ..self.study.clone()
            }
            .work(),
            _ => Ok(Work::default()),
        }
    }

    /// Whether the settle map is drawn: as the file says, or when the initial conditions
    /// are not one circle about the origin.
    pub fn draws_settle_map(&self) -> bool {
        self.settle_map
            .unwrap_or_else(|| !on_one_circle(&self.study.initial))
    }

    /// How the states of the study's plant are called on the axes.
    fn state_names(&self) -> StateNames {
        self.study
            .conditions
            .first()
            .map_or(StateNames::Body, |c| StateNames::of(&c.plant))
    }

    /// Draw the figures of `result` (this study's results) into `dir`, created if missing.
    pub fn write(&self, dir: &Path, result: &StudyResult) -> Result<Vec<Figure>, OutputError> {
        // Under the folder's lock, so that the figures never land in a report being swapped.
        let _lock = super::staged::lock_folder(dir)?;
        create_folder(dir)?;
        self.draw(dir, result)
    }

    /// Draw the figures of `result` into the folder `dir`, which exists and is the caller's to
    /// write (a report's staging folder).
    pub fn draw(&self, dir: &Path, result: &StudyResult) -> Result<Vec<Figure>, OutputError> {
        let subject = match (self.fixed, self.swept.is_empty()) {
            (Some(fixed), _) => format!("{} ({fixed})", self.file),
            (None, true) => format!("{} (nominal)", self.file),
            (None, false) => self.file.to_string(),
        };
        let mut figures = self.write_shape_figure(dir, result, &subject)?;
        if self.draws_settle_map() {
            figures.push(self.write_settle_map(dir, result, &subject)?);
        }
        Ok(figures)
    }

    /// The settle map of `result` into `dir`.
    fn write_settle_map(
        &self,
        dir: &Path,
        result: &StudyResult,
        subject: &str,
    ) -> Result<Figure, OutputError> {
        let file = FIGURE_FILES[3];
        let path = dir.join(file);
        let points = result.controllers.first().map_or(0, |c| c.points.len());
        let shown = shown_points(points, result.controllers.len());
        let panels = settle_panels(
            &path,
            result,
            &self.study.initial,
            self.plane,
            &shown,
            |k| self.point_words(k),
        )?;
        let labels = self.plane.labels(self.state_names());
        let count = self.study.initial.len();
        let at_points = if self.swept.is_empty() {
            String::new()
        } else {
            format!(", at {} of {points} sweep points", shown.len())
        };
        draw_settle_map(
            &path,
            &format!("Settle map — {subject}, {count} initial conditions{at_points}"),
            &panels,
            &labels,
        )?;
        Ok(Figure {
            file: file.into(),
            what: format!(
                "the settle map: each of {count} initial conditions coloured by its AST per \
                 controller{at_points}"
            ),
        })
    }

    /// Sweep point `k` in words (`None` without a sweep): each swept key's value, the first
    /// key varying slowest.
    fn point_words(&self, k: usize) -> Option<String> {
        if self.swept.is_empty() {
            return None;
        }
        let mut rest = k;
        let mut values = vec![0.0; self.swept.len()];
        for (value, list) in values.iter_mut().zip(self.swept_values).rev() {
            let len = list.len().max(1);
            *value = list.get(rest % len).copied().unwrap_or(f64::NAN);
            rest /= len;
        }
        let words: Vec<String> = self
            .swept
            .iter()
            .zip(values)
            .map(|(key, v)| format!("{key} = {}", crate::params::format_number(v)))
            .collect();
        Some(words.join(", "))
    }

    /// The figure the sweep's shape chooses (see the module's documentation).
    fn write_shape_figure(
        &self,
        dir: &Path,
        result: &StudyResult,
        subject: &str,
    ) -> Result<Vec<Figure>, OutputError> {
        match self.swept {
            [] => {
                let starts = portrait_starts(&self.study.initial);
                let condition = self.study.conditions.first().ok_or_else(|| {
                    OutputError::Config(ConfigError::Malformed {
                        what: Role::StudyFile.into(),
                        text: self.file.to_string(),
                        reason: "has no condition to draw".into(),
                    })
                })?;
                let portraits = record_portraits_under(
                    condition,
                    &self.study.controllers,
                    &self.study.config,
                    &starts,
                    self.plane,
                );
                let chosen: Vec<&PhasePortrait> = portraits.iter().collect();
                let file = FIGURE_FILES[0];
                let shown = if starts.len() < self.study.initial.len() {
                    format!("{} of {}", starts.len(), self.study.initial.len())
                } else {
                    starts.len().to_string()
                };
                draw_phase_figure(
                    &dir.join(file),
                    &format!("Phase portraits — {subject}, {shown} initial conditions"),
                    &chosen,
                    &PhaseAxes::of(self.plane, self.state_names()),
                )?;
                Ok(vec![Figure {
                    file: file.into(),
                    what: format!(
                        "the phase portraits of every controller from {shown} initial conditions"
                    ),
                }])
            }
            [key] => {
                let file = FIGURE_FILES[1];
                draw_sweep(
                    &dir.join(file),
                    &format!("NAST against {key} — {subject}"),
                    key,
                    result,
                    None,
                    XScale::Linear,
                )?;
                Ok(vec![Figure {
                    file: file.into(),
                    what: format!("NAST against {key}, one line per controller"),
                }])
            }
            [x, y] => {
                let file = FIGURE_FILES[2];
                draw_nast_heat_map(
                    &dir.join(file),
                    &format!("NAST over {x} × {y} — {subject}"),
                    result,
                    Axis {
                        key: x,
                        values: &self.swept_values[0],
                    },
                    Axis {
                        key: y,
                        values: &self.swept_values[1],
                    },
                )?;
                Ok(vec![Figure {
                    file: file.into(),
                    what: format!("a heat map of NAST over {x} × {y} per controller"),
                }])
            }
            more => Err(OutputError::Config(ConfigError::Malformed {
                what: Role::StudyFile.into(),
                text: self.file.to_string(),
                reason: format!(
                    "figures show a sweep of up to two keys, and this one has {}",
                    more.len()
                ),
            })),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_list_of_starts_is_thinned_evenly() {
        let many: Vec<InitialPoint> = (0..400).map(|k| [k as f64, 0.0].into()).collect();
        let chosen = portrait_starts(&many);
        assert_eq!(chosen.len(), MAX_PORTRAIT_PATHS);
        assert_eq!(chosen[0].as_slice(), [0.0, 0.0]);
        assert_eq!(chosen[1].as_slice(), [10.0, 0.0]);
        assert_eq!(portrait_starts(&many[..5]).len(), 5);
    }

    #[test]
    fn only_starts_at_several_distances_are_off_one_circle() {
        assert!(on_one_circle(&crate::experiment::initial_conditions()));
        let points = |p: &[&[f64]]| -> Vec<InitialPoint> {
            p.iter().map(|x| InitialPoint::new(x).unwrap()).collect()
        };
        assert!(on_one_circle(&points(&[&[3.0, 4.0], &[-5.0, 0.0]])));
        assert!(on_one_circle(&points(&[
            &[0.0, 0.0, 5.0],
            &[3.0, 4.0, 0.0]
        ])));
        assert!(!on_one_circle(&points(&[&[3.0, 4.0], &[1.0, 0.0]])));
    }
}
