//! `merge OUT PARTS…`: the parts of a sharded sweep, study file or Monte Carlo put back
//! together by the library's merge, every part checked first.

use anyhow::Result;
use naive_control::merge::MergeError;

/// The merged output at `out`: a refusal exits 2, a failure to write 1.
pub(super) fn merge(out: &std::path::Path, paths: &[std::path::PathBuf]) -> Result<()> {
    naive_control::merge::merge(out, paths, super::robustness::rerun_sample).map_err(|error| {
        match error {
            MergeError::Refused(error) => error.into(),
            MergeError::Output(error) => error.into(),
            MergeError::Io(error) => error.into(),
        }
    })
}
