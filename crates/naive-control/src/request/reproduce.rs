//! `reproduce`: the paper's report into a folder.

use super::{RunSettings, Setting};
use crate::control::ControllerId;
use crate::error::ConfigError;
use crate::experiment::Work;
use crate::report::{check_report_dir, reproduce_work, ReproduceOptions};
use crate::tuning::TunedCommand;
use std::path::PathBuf;

/// A report job.
#[derive(Debug, Clone)]
pub struct ReproduceRequest {
    /// the report's folder
    pub out: PathBuf,
    /// evaluations per controller of the tuning section
    pub tune_budget: usize,
    /// the relative tolerance of the margins section
    pub margin_tol: f64,
    /// the integration settings
    pub run: RunSettings,
    /// the command that made the report, as its front end writes it (the report names it)
    pub command: String,
    /// how the front end words the command that reproduces a tuned NAST (the tuning section
    /// names one per controller)
    pub tuned_command: TunedCommand,
}

impl ReproduceRequest {
    /// The checked options of the report and its work; nothing runs.
    pub fn prepare(&self) -> Result<(ReproduceOptions, Work), ConfigError> {
        let config = self.run.sim_config()?;
        crate::tuning::check_budget(
            ControllerId::table1(),
            self.tune_budget,
            Setting::TuneBudget,
        )?;
        let margin_tolerance = super::margins::margin_tolerance(self.margin_tol)?;
        check_report_dir(&Setting::Out.into(), &self.out)?;
        let options = ReproduceOptions {
            out_dir: self.out.clone(),
            config,
            tune_budget: self.tune_budget,
            margin_tolerance,
            command: self.command.clone(),
            tuned_command: self.tuned_command,
        };
        let work = reproduce_work(&options)?;
        Ok((options, work))
    }
}
