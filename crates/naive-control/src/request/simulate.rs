//! `simulate`: one law's run (a built-in id or a registered law) from one initial condition,
//! its rows and pictures.

use super::{overrides, RunSettings, Setting};
use crate::engine::{AnyController, LawId};
use crate::error::{ConfigError, Field};
use crate::experiment::{initial_state_problem, recorded_rows, recorded_run, single_run, Work};
use crate::params::format_number;
use crate::plant::PlantModel;
use crate::report::output::{check_distinct_outputs, check_output_file};
use crate::sim::SimConfig;
use std::path::{Path, PathBuf};

/// The most rows a run writes as CSV (about 4 GB).
pub const MAX_CSV_ROWS: f64 = 2e7;
/// The most rows a run holds for JSON.
pub const MAX_JSON_ROWS: f64 = 2e6;
/// The most points a plot of a run keeps: a longer run is thinned further for the figure.
pub const MAX_PLOT_POINTS: u64 = 100_000;
/// What drawing one figure holds besides its rows: the figure's text, built whole before it is
/// written, and the drawing's paths, per row plotted (measured at about 110 bytes for an SVG of
/// 100 000 rows), and its fonts and page (about 1 MiB).
const DRAWING_BYTES_PER_ROW: f64 = 160.0;
const DRAWING_BYTES: f64 = 2.0 * 1024.0 * 1024.0;

/// How a run's rows are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowFormat {
    /// CSV, each row written as the run records it
    Csv,
    /// one JSON document, every row held until the end
    Json,
}

/// One run of a law by its name (a built-in id, or an installed law of one's own).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateRequest {
    /// the law's name
    pub controller: String,
    /// the initial state `(q1(0), q2(0))`
    pub start: [f64; 2],
    /// `ID.PARAM=VALUE` overrides, which win over the config file's
    pub set: Vec<String>,
    /// a TOML file of overrides
    pub config: Option<PathBuf>,
    /// the integration settings
    pub run: RunSettings,
    /// every how many steps a row is kept
    pub every: u64,
    /// how the rows are written
    pub format: RowFormat,
    /// the SVG file of the time histories, if any
    pub svg: Option<PathBuf>,
    /// the web page of the run, if any
    pub html: Option<PathBuf>,
}

/// A run checked and bounded, ready to simulate.
#[derive(Debug, Clone)]
pub struct PreparedSimulation {
    /// the law: a built-in id or an installed law of one's own
    pub id: LawId,
    /// the law at its parameters
    pub law: AnyController,
    /// the simulation settings
    pub config: SimConfig,
    /// the most rows the run keeps
    pub rows: f64,
    /// every how many kept rows a figure keeps one
    pub plot_stride: u64,
    /// the run's work, its rows and its drawings included
    pub work: Work,
}

/// Refuse a run's initial state `(q1(0), q2(0))` beyond what `config`'s step can integrate,
/// blamed on the component that puts it there: a NaN, else the larger one.
pub fn check_start(start: [f64; 2], config: &SimConfig) -> Result<(), ConfigError> {
    let Some(problem) = initial_state_problem(&start, config) else {
        return Ok(());
    };
    let [q10, q20] = start;
    let (setting, value) = if q10.is_nan() || q10.abs() >= q20.abs() {
        (Setting::Q1, q10)
    } else {
        (Setting::Q2, q20)
    };
    Err(ConfigError::OutOfRange {
        name: setting.into(),
        value,
        allowed: problem,
    })
}

impl SimulateRequest {
    /// Whether the run draws a figure (an SVG file or a web page).
    pub fn draws(&self) -> bool {
        self.svg.is_some() || self.html.is_some()
    }

    /// The checked run and its work; nothing runs.
    pub fn prepare(&self) -> Result<PreparedSimulation, ConfigError> {
        let overrides = overrides(self.config.as_deref(), &self.set)?;
        let config = self.run.sim_config()?;
        check_start(self.start, &config)?;
        let id: LawId = self.controller.parse()?;
        let law = crate::setup::build_controllers(std::slice::from_ref(&id), &overrides)?.remove(0);
        let steps = single_run(&law, &config)?.steps;
        let every = self.every;
        let rows = steps / every as f64;
        let max_rows = match self.format {
            RowFormat::Csv => MAX_CSV_ROWS,
            RowFormat::Json => MAX_JSON_ROWS,
        };
        if rows > max_rows {
            return Err(ConfigError::OutOfRange {
                name: Field::from(Setting::Every),
                value: every as f64,
                allowed: format!(
                    "at least {} for up to {} steps (at most {} output rows{})",
                    format_number((steps / max_rows).ceil()),
                    format_number(steps),
                    format_number(max_rows),
                    match self.format {
                        RowFormat::Json => "; CSV streams up to ten times more",
                        RowFormat::Csv => "",
                    }
                ),
            });
        }
        let outputs: Vec<(Field, &Path)> = [
            (Field::from(Setting::Svg), &self.svg),
            (Field::from(Setting::Html), &self.html),
        ]
        .into_iter()
        .filter_map(|(what, path)| Some((what, path.as_deref()?)))
        .collect();
        for (what, path) in &outputs {
            check_output_file(what, path)?;
        }
        check_distinct_outputs(&outputs)?;
        let plot_stride = (rows as u64) / MAX_PLOT_POINTS + 1;
        // JSON holds every kept row until it is written; the figures hold one row in a stride
        // (and the latest other one); CSV rows go out as they are kept.
        let held = match self.format {
            RowFormat::Json => recorded_rows(steps, every),
            RowFormat::Csv => 0.0,
        } + if self.draws() {
            recorded_rows(steps, every * plot_stride) + 1.0
        } else {
            0.0
        };
        let figures = f64::from(u8::from(self.svg.is_some()) + u8::from(self.html.is_some()));
        let drawing = figures
            * (recorded_rows(steps, every * plot_stride) * DRAWING_BYTES_PER_ROW + DRAWING_BYTES);
        let mut work = recorded_run(&PlantModel::default(), &law, &config, held)?;
        work.peak_bytes += drawing;
        Ok(PreparedSimulation {
            id,
            law,
            config,
            rows,
            plot_stride,
            work,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_start_beyond_the_bound_is_blamed_on_its_nan_or_larger_component() {
        let config = SimConfig::default();
        let blamed = |start| match check_start(start, &config) {
            Err(ConfigError::OutOfRange { name, value, .. }) => {
                (name.to_string(), value.to_string())
            }
            other => panic!("{start:?}: {other:?}"),
        };
        assert_eq!(
            blamed([1e20, 0.0]),
            ("q1".to_string(), "100000000000000000000".into())
        );
        assert_eq!(
            blamed([3.0, -3e20]),
            ("q2".to_string(), "-300000000000000000000".into())
        );
        assert_eq!(blamed([f64::NAN, 0.0]), ("q1".to_string(), "NaN".into()));
        assert_eq!(blamed([0.0, f64::NAN]), ("q2".to_string(), "NaN".into()));
        assert_eq!(check_start([5.0, -1.0], &config), Ok(()));
    }
}
