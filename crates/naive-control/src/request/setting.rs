//! The settings a request's messages name, and how a front end words them.

pub use crate::error::Setting;

/// How a front end words a [`Setting`] in a message (see
/// [`ConfigError::naming`](crate::error::ConfigError::naming)).
pub type Names = fn(Setting) -> &'static str;

/// The [`Names`] of the library itself: each setting by its [`Setting::key`].
pub fn keys(setting: Setting) -> &'static str {
    setting.key()
}
