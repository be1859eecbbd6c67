//! # naive-control
//!
//! Naive control: take controllers tuned under ideal conditions and find out, by simulation,
//! how they behave when the world is not ideal. This crate reproduces Rao & Bernstein,
//! "Naive Control of the Double Integrator" (IEEE Control Systems Magazine, 2001); equation
//! numbers `(N)` in the docs refer to that paper.
//!
//! Every experiment is one closed loop, simulated many times:
//!
//! ```text
//!   Sensor ──► Controller ──► Actuator (sat₁) ──► Plant ──┐
//!     ▲                                                    │
//!     └──────────── measurement y = C x ◄──────────────────┘
//! ```
//!
//! - [`base`]: the small shared types (states, measurements, `sat`, `sign`), beneath all;
//! - [`plant`]: the double integrator (1)-(2) with its off-nominal parameters, the flexible
//!   appendage, and [`plant::PlantSet`] for plants of one's own;
//! - [`control`]: the laws, each citing its equation, and their registry (one row per law);
//! - [`sim`]: the RK4 driver and the typed [`sim::Outcome`] of a run;
//! - [`engine`]: what a study holds of a law ([`engine::AnyController`]), so that the user's
//!   own laws and plants run through the same monomorphised step loop as the built-in ones;
//! - [`metrics`]: settling time, energy, chattering;
//! - [`experiment`]: the initial conditions and the nominal study, run in parallel;
//! - [`tuning`]: the tuner, the same search and budget for every controller;
//! - [`robustness`]: margins of the settling region, beyond the paper's grids;
//! - [`report`]: Table 1, phase portraits, the `reproduce` report;
//! - [`merge`]: the parts of a sharded run back into the unsharded run's output.
//!
//! A law of one's own is any [`control::Controller`]; see [`engine`] for one defined and run
//! beside PD, and the examples `custom_controller` and `custom_plant`.
//!
//! ```
//! use naive_control::control::ControllerId;
//! use naive_control::experiment::{Runner, Study};
//! use naive_control::sim::SimConfig;
//!
//! let pd = ControllerId::Pd.build_nominal().unwrap();
//! let config = SimConfig::new(1e-2, 60.0).unwrap();
//! let study = Runner::new(&Study::nominal(vec![pd], config)).run();
//! let point = &study.controllers[0].points[0];
//! assert_eq!(point.settled, 20);
//! assert!(point.nast.unwrap() > 10.0);
//! ```

#![deny(missing_docs)]

pub mod actuator;
pub mod base;
pub mod control;
pub mod engine;
pub mod error;
pub mod experiment;
pub mod input;
pub mod interned;
pub mod merge;
pub mod metrics;
pub mod params;
pub mod plant;
pub mod rating;
pub mod report;
pub mod request;
pub mod robustness;
pub mod scenario;
pub mod sensor;
pub mod setup;
pub mod sim;
pub mod study_file;
pub mod tuning;

/// The serialization the results use, re-exported so that a crate of one's own reads the JSON
/// every command writes back into the library's types (`StudyResult`, `TuneResult`, …) with
/// the same versions:
///
/// ```
/// use naive_control::experiment::StudyResult;
/// use naive_control::serde_json;
/// # use naive_control::{control::ControllerId, experiment::{Runner, Study}, sim::SimConfig};
/// # let pd = ControllerId::Pd.build_nominal()?;
/// # let study = Runner::new(&Study::nominal(vec![pd], SimConfig::new(1e-2, 60.0)?)).run();
/// let text = serde_json::to_string(&study).expect("JSON");
/// let back: StudyResult = serde_json::from_str(&text).expect("a study's JSON");
/// assert_eq!(back.controllers[0].points[0].nast, study.controllers[0].points[0].nast);
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
pub use serde;
pub use serde_json;

/// The library's version, reported in every study's JSON.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
