//! The engine: what a study holds of a law and a plant, so that any law — built in or the
//! user's own — runs on any plant set through the same monomorphised step loop.
//!
//! A law is any [`Controller`](crate::control::Controller); a plant set is any
//! [`PlantSet`](crate::plant::PlantSet) (every [`Plant`](crate::plant::Plant) is one). A study
//! holds its laws as [`AnyController`]s: the law behind a small object-safe trait,
//! [`StudyLaw`], implemented once for every law by a blanket impl whose methods call the
//! generic driver. Dispatch happens once per batch of runs (the law through the trait object,
//! the plant through [`PlantSet::visit`](crate::plant::PlantSet::visit)); inside the step loop
//! everything is static. A [`LawDefinition`] is a law's name, parameter table and constructor:
//! what the tuner needs to rebuild it at other parameters, and what the registry rows of the
//! built-in laws become.
//!
//! ```
//! use naive_control::control::{Controller, ControllerId, Measurement};
//! use naive_control::engine::LawDefinition;
//! use naive_control::experiment::{Runner, Study};
//! use naive_control::params::{Interval, ParamSpec, Params};
//! use naive_control::sim::SimConfig;
//!
//! /// `u = −k·(q1 + 2·q2)`: a proportional-derivative law with one gain.
//! #[derive(Debug, Clone)]
//! struct OneGain {
//!     k: f64,
//! }
//!
//! impl Controller for OneGain {
//!     type State = [f64; 0];
//!     fn evaluate(&self, _tau: f64, _xc: &[f64; 0], y: &Measurement) -> (f64, [f64; 0]) {
//!         (-self.k * (y.q1() + 2.0 * y.q2()), [])
//!     }
//! }
//!
//! const PARAMS: &[ParamSpec] =
//!     &[ParamSpec::real("k", 0.5, Interval::POSITIVE, "the gain").tuned(0.1, 5.0)];
//!
//! let one_gain = LawDefinition::new("one-gain", PARAMS, |p: &Params| {
//!     Ok(OneGain { k: p.get("k") })
//! })?;
//! let laws = vec![one_gain.build_nominal()?, ControllerId::Pd.build_nominal()?];
//! let study = Runner::new(&Study::nominal(laws, SimConfig::new(1e-2, 60.0)?)).run();
//! assert_eq!(study.controllers[0].id, "one-gain");
//! assert_eq!(study.controllers[0].points[0].settled, 20);
//! # Ok::<(), naive_control::error::ConfigError>(())
//! ```

mod builtin;
mod controller;
mod law;
mod recording;
mod registry;

pub use controller::{
    check_distinct_names, check_law_name, law_name_problem, AnyController, LawDefinition,
};
#[cfg(test)]
pub(crate) use law::PADDED_FROM;
pub use law::{StudyLaw, LANES};
pub use recording::{PhasePathRecorder, Recording};
pub use registry::{LawId, Registry, MAX_REGISTERED};
