//! What a part of the report is: a plan of the simulations it makes, a run step that makes them
//! and returns the section's data, and a render step that writes its files from that data. The
//! run count and the cost of a section are summed from the parts of its plan, the values that
//! run, so they cannot drift from what runs.

use super::{ReproduceOptions, SectionSummary};
use crate::engine::AnyController;
use crate::error::{ConfigError, OutputError};
use crate::experiment::{single_run, Study, Work};
use crate::sim::SimConfig;
use std::path::Path;

/// A part of the report, as `reproduce` drives it. Every [`SectionSteps`] is one.
pub trait Section: Sync {
    /// The section's title.
    fn title(&self) -> &'static str;
    /// How many simulation runs it makes with `options` (for progress; 0 if its plan is
    /// refused, which [`Section::work`] reports).
    fn run_count(&self, options: &ReproduceOptions) -> usize;
    /// An upper bound on its cost (see [`crate::experiment::Work`]), checked before anything
    /// runs.
    fn work(&self, options: &ReproduceOptions) -> Result<Work, ConfigError>;
    /// Run its studies and write its files into `options.out_dir`.
    fn write(
        &self,
        options: &ReproduceOptions,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<SectionSummary, OutputError>;
}

/// A section's steps: plan, run, render.
pub trait SectionSteps: Sync {
    /// The simulations it makes, built and checked before anything runs.
    type Plan;
    /// What its runs measured: everything its files are written from.
    type Data;

    /// The section's title.
    const TITLE: &'static str;

    /// Build the section's studies (and any runs beside them) for `options`.
    fn plan(&self, options: &ReproduceOptions) -> Result<Self::Plan, ConfigError>;
    /// The parts of `plan` that [`SectionSteps::run`] runs, each with its own count and cost.
    fn parts<'p>(&self, plan: &'p Self::Plan) -> Vec<&'p dyn Cost>;
    /// Make the runs of `plan`, calling `on_run` after each, and return what they measured.
    fn run(&self, plan: &Self::Plan, on_run: &(dyn Fn() + Sync))
        -> Result<Self::Data, ConfigError>;
    /// Write the section's files into `dir` from `data`.
    fn render(&self, data: &Self::Data, dir: &Path) -> Result<SectionSummary, OutputError>;
}

impl<T: SectionSteps> Section for T {
    fn title(&self) -> &'static str {
        T::TITLE
    }

    fn run_count(&self, options: &ReproduceOptions) -> usize {
        self.plan(options)
            .map_or(0, |plan| self.parts(&plan).as_slice().run_count())
    }

    fn work(&self, options: &ReproduceOptions) -> Result<Work, ConfigError> {
        let plan = self.plan(options)?;
        self.parts(&plan).as_slice().work()
    }

    fn write(
        &self,
        options: &ReproduceOptions,
        on_run: &(dyn Fn() + Sync),
    ) -> Result<SectionSummary, OutputError> {
        let plan = self.plan(options)?;
        let data = self.run(&plan, on_run)?;
        self.render(&data, &options.out_dir)
    }
}

/// Something that runs simulations: how many, and an upper bound on their cost.
pub trait Cost {
    /// The runs it makes (each reported to `on_run`).
    fn run_count(&self) -> usize;
    /// An upper bound on its cost.
    fn work(&self) -> Result<Work, ConfigError>;
}

impl Cost for Study {
    fn run_count(&self) -> usize {
        Study::run_count(self)
    }

    fn work(&self) -> Result<Work, ConfigError> {
        Study::work(self)
    }
}

/// Parts run one after the other.
impl Cost for [&dyn Cost] {
    fn run_count(&self) -> usize {
        self.iter().map(|part| part.run_count()).sum()
    }

    fn work(&self) -> Result<Work, ConfigError> {
        self.iter()
            .try_fold(Work::default(), |sum, part| Ok(sum.then(part.work()?)))
    }
}

/// Single runs outside any study (recorded for a figure): each controller `times` times.
#[derive(Debug, Clone)]
pub struct SingleRuns {
    /// the controllers, each run `times` times
    pub controllers: Vec<AnyController>,
    /// runs per controller
    pub times: usize,
    /// the run settings
    pub config: SimConfig,
}

impl Cost for SingleRuns {
    fn run_count(&self) -> usize {
        self.controllers.len() * self.times
    }

    fn work(&self) -> Result<Work, ConfigError> {
        self.controllers.iter().try_fold(Work::default(), |sum, c| {
            Ok(sum.then(single_run(c, &self.config)?.repeated(self.times as f64)))
        })
    }
}
