//! The run settings and work limits every request shares, and the admission of a job's work.

use crate::error::{ConfigError, Field, Setting};
use crate::experiment::{Work, WorkLimits, DEFAULT_MAX_STEPS};
use crate::sim::SimConfig;

/// The integration settings of a job given by its front end (a study file gives its own).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// the RK4 step, seconds
    pub dt: f64,
    /// the simulated time, seconds
    pub horizon: f64,
    /// whether every run goes on to the horizon instead of stopping once settled
    pub full_horizon: bool,
}

impl Default for RunSettings {
    fn default() -> Self {
        let config = SimConfig::default();
        RunSettings {
            dt: config.dt,
            horizon: config.horizon,
            full_horizon: !config.early_stop,
        }
    }
}

impl RunSettings {
    /// The checked simulation settings.
    pub fn sim_config(&self) -> Result<SimConfig, ConfigError> {
        let mut config = SimConfig::new(self.dt, self.horizon)?;
        config.early_stop = !self.full_horizon;
        Ok(config)
    }
}

/// How much work a job may start: RK4 steps and memory held at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// the most RK4 steps (every run counted to the horizon)
    pub max_steps: f64,
    /// the most memory the runs in flight may hold, GiB
    pub max_memory_gib: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_steps: DEFAULT_MAX_STEPS,
            max_memory_gib: 8.0,
        }
    }
}

/// Where a job's run settings came from, which a refusal of its work names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SettingsFrom {
    /// the front end's own settings (flags, keyword arguments)
    Arguments,
    /// a study file's `[simulation]` table
    StudyFile,
}

/// Work found within the limits: the estimate and the limits it was held against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Admitted {
    /// the work estimated
    pub work: Work,
    /// the limits it is within
    pub limits: WorkLimits,
}

impl Limits {
    /// The limits in the engine's units (bytes, not GiB); a memory limit must be positive.
    pub fn work_limits(&self) -> Result<WorkLimits, ConfigError> {
        let gib = self.max_memory_gib;
        if !(gib.is_finite() && gib > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Setting::MaxMemory.into(),
                value: gib,
                allowed: "(0, inf): GiB".into(),
            });
        }
        Ok(WorkLimits {
            max_steps: self.max_steps,
            max_bytes: gib * 1024.0 * 1024.0 * 1024.0,
        })
    }

    /// Refuse `work` beyond the limits; a refusal of work whose settings a study file gave
    /// names the file's keys for a larger step or a shorter horizon.
    pub fn admit(&self, work: &Work, from: SettingsFrom) -> Result<Admitted, ConfigError> {
        let limits = self.work_limits()?;
        limits.check(work).map_err(|error| match (error, from) {
            (
                ConfigError::TooMuchWork {
                    estimate,
                    limit,
                    name,
                    ..
                },
                SettingsFrom::StudyFile,
            ) => ConfigError::TooMuchWork {
                estimate,
                limit,
                name,
                step: Field::Key("simulation.dt".into()),
                horizon: Field::Key("simulation.horizon".into()),
            },
            (other, _) => other,
        })?;
        Ok(Admitted {
            work: *work,
            limits,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn too_much_work_is_blamed_where_the_settings_came_from() {
        let limits = Limits {
            max_steps: 10.0,
            max_memory_gib: 1.0,
        };
        let work = Work {
            steps: 1e6,
            peak_bytes: 0.0,
        };
        let blamed = |from| match limits.admit(&work, from) {
            Err(ConfigError::TooMuchWork { step, horizon, .. }) => (step, horizon),
            other => panic!("{other:?}"),
        };
        assert_eq!(
            blamed(SettingsFrom::Arguments),
            (Setting::Dt.into(), Setting::Horizon.into())
        );
        assert_eq!(
            blamed(SettingsFrom::StudyFile),
            (
                Field::Key("simulation.dt".into()),
                Field::Key("simulation.horizon".into())
            )
        );
        let small = Work {
            steps: 5.0,
            peak_bytes: 0.0,
        };
        let admitted = limits.admit(&small, SettingsFrom::Arguments).unwrap();
        assert_eq!(admitted.limits.max_bytes, 1024.0 * 1024.0 * 1024.0);
    }

    #[test]
    fn a_memory_limit_must_be_positive() {
        for gib in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let limits = Limits {
                max_memory_gib: gib,
                ..Limits::default()
            };
            assert!(
                matches!(limits.work_limits(), Err(ConfigError::OutOfRange { name, .. }) if name == Setting::MaxMemory.into()),
                "{gib}"
            );
        }
    }
}
