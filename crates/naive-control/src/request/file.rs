//! `run FILE`: a study file's study, with its figures.

use super::{set_items, Setting};
use crate::error::{ConfigError, Field, Role, Words};
use crate::experiment::Work;
use crate::report::output::{check_output_dir, check_output_files_in};
use crate::study_file::{StudyFile, FIGURE_FILES, MAX_FIGURE_KEYS};
use std::path::{Path, PathBuf};

/// A study file to run.
#[derive(Debug, Clone, PartialEq)]
pub struct FileRequest {
    /// the file
    pub path: PathBuf,
    /// `NAME.PARAM=VALUE` overrides of the file's controllers
    pub set: Vec<String>,
    /// the folder of the figures, else the file's default when it asks for figures
    pub figures: Option<PathBuf>,
    /// the shard to run, if any (then no figures are drawn: they need every point)
    pub shard: Option<(u64, u64)>,
    /// whether one run of each mirror pair is mirrored instead of simulated
    pub mirror_pairs: bool,
}

/// A study file read and checked, with the work of its study and its figures.
#[derive(Debug)]
pub struct PreparedFile {
    /// the file, its study set up as asked
    pub file: StudyFile,
    /// where its figures go, if it draws them
    pub figures: Option<PathBuf>,
    /// the work of the study and of its figures
    pub work: Work,
}

/// The figures folder of the study file at `path` by default: its name without `.toml`, then
/// `-figures`.
pub fn default_figure_dir(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or("study".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from(format!("{stem}-figures"))
}

impl FileRequest {
    /// Read and check the file, its figures' folder and their work; nothing runs.
    pub fn prepare(&self) -> Result<PreparedFile, ConfigError> {
        let overrides = set_items::<String>(&self.set)?;
        let mut file = StudyFile::read(&self.path, &overrides)?;
        if !file.uncertain.is_empty() {
            return Err(ConfigError::NotApplicable {
                what: Role::StudyFile.into(),
                text: self.path.display().to_string(),
                reason: Words::new()
                    .text("it has an [uncertain] table: sample it with ")
                    .field(Setting::MonteCarlo),
            });
        }
        file.study.mirror_pairs = self.mirror_pairs;
        let figures = self
            .figures
            .clone()
            .or_else(|| file.figures.then(|| default_figure_dir(&self.path)))
            .filter(|_| self.shard.is_none());
        let mut work = file.study.work()?;
        if let Some(dir) = &figures {
            let what = Field::from(Setting::Figures);
            check_output_dir(&what, dir)?;
            check_output_files_in(&what, dir, &FIGURE_FILES)?;
            if file.swept.len() > MAX_FIGURE_KEYS {
                return Err(ConfigError::Malformed {
                    what: Setting::Figures.into(),
                    text: dir.display().to_string(),
                    reason: format!(
                        "figures show a sweep of up to {MAX_FIGURE_KEYS} keys, and {} sweeps {}",
                        file.file,
                        file.swept.len()
                    ),
                });
            }
            work = work.then(file.figure_work()?);
        }
        Ok(PreparedFile {
            file,
            figures,
            work,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::request::keys;

    #[test]
    fn a_file_with_uncertain_keys_is_sent_to_the_monte_carlo_in_the_callers_words() {
        let request = FileRequest {
            path: Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../studies/uncertain-mass-delay.toml"),
            set: Vec::new(),
            figures: None,
            shard: None,
            mirror_pairs: true,
        };
        let refusal = |names| request.prepare().unwrap_err().naming(names).to_string();
        assert!(refusal(keys).ends_with("sample it with montecarlo(path, samples)"));
        let words = |setting| match setting {
            Setting::MonteCarlo => "the sampler",
            other => other.key(),
        };
        assert!(refusal(words).ends_with("sample it with the sampler"));
    }
}
