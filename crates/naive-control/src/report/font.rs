//! The bundled font (DejaVu Sans, see `assets/fonts/LICENSE-DejaVu.txt`), registered once so
//! plots measure and render text identically on every machine, with no system font lookup.

use crate::error::OutputError;
use plotters::style::FontStyle;
use std::sync::OnceLock;

const DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family name plots use.
pub const FAMILY: &str = "sans-serif";

/// Register the bundled font (idempotent).
pub fn ensure_registered() -> Result<(), OutputError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(OutputError::Plot {
            path: "(font)".into(),
            reason: "the bundled DejaVu Sans font could not be loaded".into(),
        })
    }
}
