//! `montecarlo`: samples of the box of uncertain keys, all of them, a shard or one.

use super::uncertain::{UncertainFrom, UncertainSource};
use super::{Setting, SettingsFrom};
use crate::error::{ConfigError, Field};
use crate::experiment::{Interrupted, Work};
use crate::robustness::montecarlo::{
    ControllerSummary, MonteCarlo, MonteCarloSettings, RerunCommand, SampleRecord, SummaryBuilder,
};
use crate::robustness::UncertainStudy;
use std::ops::Range;

/// A Monte Carlo job.
#[derive(Debug, Clone)]
pub struct MonteCarloRequest {
    /// the uncertain keys and the study they change
    pub source: UncertainFrom,
    /// how many samples the hypercube has
    pub samples: u64,
    /// the seed of the hypercube and of the samples' noise
    pub seed: u64,
    /// run only this shard `(index, count)` of the samples
    pub shard: Option<(u64, u64)>,
    /// run only this sample
    pub sample: Option<u64>,
}

/// A Monte Carlo checked, with the samples it runs and their work.
pub struct PreparedMonteCarlo {
    /// the study
    pub study: MonteCarlo,
    /// the samples run
    pub range: Range<u64>,
    /// their work
    pub work: Work,
    /// where the run settings came from
    pub from: SettingsFrom,
}

impl MonteCarloRequest {
    /// The checked study, the samples it runs and their work; nothing runs.
    pub fn prepare(&self) -> Result<PreparedMonteCarlo, ConfigError> {
        self.prepare_from(self.source.read()?)
    }

    /// [`MonteCarloRequest::prepare`] of a source already read (its own `source` unused).
    pub fn prepare_from(&self, source: UncertainSource) -> Result<PreparedMonteCarlo, ConfigError> {
        let study = MonteCarlo::new(MonteCarloSettings {
            study: UncertainStudy {
                plant: source.plant,
                base: source.base,
                uncertain: source.uncertain,
                controllers: source.controllers,
                config: source.config,
                initial: source.initial,
            },
            samples: self.samples,
            seed: self.seed,
        })?;
        let range = match (self.sample, self.shard) {
            (Some(k), _) if k >= self.samples => {
                return Err(ConfigError::OutOfRange {
                    name: Field::from(Setting::Sample),
                    value: k as f64,
                    allowed: format!("0 to {}: the samples are numbered from 0", self.samples - 1),
                })
            }
            (Some(k), _) => k..k + 1,
            (None, Some((index, count))) => study.shard(index, count),
            (None, None) => 0..self.samples,
        };
        let work = study.work(range.end - range.start)?;
        Ok(PreparedMonteCarlo {
            study,
            range,
            work,
            from: source.from,
        })
    }
}

impl PreparedMonteCarlo {
    /// Run the samples of the range, handing each record to `on_sample` in order of index, and
    /// summarise them; each worst sample's re-run command is worded by `rerun` from `command`,
    /// the command the study was run by. `stop` is asked before each sample: once it says yes,
    /// the run returns [`Interrupted`] (see [`MonteCarlo::run_range_until`]).
    pub fn run(
        &self,
        command: &str,
        rerun: RerunCommand,
        on_sample: &mut dyn FnMut(SampleRecord),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<Vec<ControllerSummary>, Interrupted> {
        let ids = self
            .study
            .controllers
            .iter()
            .map(|c| c.name().to_string())
            .collect();
        let mut summary = SummaryBuilder::new(ids);
        self.study.run_range_until(
            self.range.clone(),
            &mut |record| {
                summary.add_record(&record);
                on_sample(record);
            },
            stop,
        )?;
        Ok(summary.finish(command, rerun))
    }
}
