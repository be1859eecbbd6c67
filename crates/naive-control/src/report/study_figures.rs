//! The figures of a study of one's own (a study file's `[output] figures = true`), chosen by
//! the sweep's shape:
//!
//! - no sweep: the phase portraits of every controller under the file's condition, from its
//!   initial conditions (`phase-portraits.svg`);
//! - one swept key: NAST against it, one line per controller (`nast.svg`);
//! - two swept keys: a heat map of NAST per controller over the grid (`nast-heat-map.svg`).
//!
//! Each file is written whole (a temporary file renamed over its path) into a folder that is
//! created if missing; other files in the folder are left alone.

use super::chart::XScale;
use super::heat_map::{draw_nast_heat_map, Axis};
use super::output::create_folder;
use super::phase::{draw_phase_figure, record_portraits_under, PhasePortrait};
use super::sweep_plot::draw_sweep;
use crate::base::InitialPoint;
use crate::error::{ConfigError, OutputError, Role};
use crate::experiment::{Study, StudyResult, Work};
use std::path::Path;

/// The files the figures may be written to, whichever the sweep's shape.
pub const FIGURE_FILES: [&str; 3] = ["phase-portraits.svg", "nast.svg", "nast-heat-map.svg"];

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

/// A study whose figures are drawn: the study, its name in titles and messages, what it
/// holds fixed, and the keys it sweeps with their values.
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

    /// Draw the figures of `result` (this study's results) into `dir`, created if missing.
    pub fn write(&self, dir: &Path, result: &StudyResult) -> Result<Vec<Figure>, OutputError> {
        // Under the folder's lock, so that the figures never land in a report being swapped.
        let _lock = super::staged::lock_folder(dir)?;
        create_folder(dir)?;
        let subject = match (self.fixed, self.swept.is_empty()) {
            (Some(fixed), _) => format!("{} ({fixed})", self.file),
            (None, true) => format!("{} (nominal)", self.file),
            (None, false) => self.file.to_string(),
        };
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
}
