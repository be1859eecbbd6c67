//! Requests: every job a front end runs, as a typed value. A request validates all its input,
//! estimates its work and is admitted against the limits before anything runs, then runs; the
//! command line and the Python extension build requests from their arguments and render what
//! comes back. What a user typed for a setting (a flag, a keyword argument) is the front end's
//! word: a request's errors blame a [`Setting`], which the front end words by
//! [`ConfigError::naming`](crate::error::ConfigError::naming) with its [`Names`], so one check
//! serves every front end in its own words.
//!
//! ```
//! use naive_control::request::{ControllerSelection, Limits, Problem, RunSettings, SettingsFrom};
//! use naive_control::request::study::{StudyJob, StudyRequest};
//! use naive_control::control::ControllerId;
//!
//! let request = StudyRequest {
//!     job: StudyJob::Nominal,
//!     selection: ControllerSelection::of_ids("pd"),
//!     run: RunSettings::default(),
//!     mirror_pairs: true,
//!     problem: Problem::default(),
//! };
//! let study = request.study(ControllerId::table1()).unwrap();
//! let admitted = Limits::default().admit(&study.work().unwrap(), SettingsFrom::Arguments);
//! assert!(admitted.is_ok());
//! ```

mod limits;
mod selection;
mod setting;

pub mod file;
pub mod key_margins;
pub mod margins;
pub mod montecarlo;
pub mod problem;
pub mod report;
pub mod reproduce;
pub mod simulate;
pub mod study;
pub mod tune;
pub mod uncertain;
pub mod worst_case;

pub use limits::{Admitted, Limits, RunSettings, SettingsFrom};
pub use problem::Problem;
pub use selection::{overrides, set_items, ControllerSelection, Controllers};
pub use setting::{keys, Names, Setting};
