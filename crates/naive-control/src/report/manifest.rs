//! The manifest of a folder the tool writes (`reproduce --out`, `tune --all --out`): the file
//! `manifest.sha256`, listing each file the tool wrote there with its SHA-256, in the format
//! `sha256sum -c` checks (its first line, a `#` comment, marks it as this tool's).
//!
//! It is how a folder is known to be ours: a file is replaced or deleted only if the manifest
//! lists it and its content is still what was written. Anything else (a file the manifest does
//! not list, a listed file that was edited, a folder, a folder without a manifest) may be
//! someone's work, and is refused by name instead. The tool's own temporaries and lock files
//! (named with [`TEMP_TAG`]) are not listed: their names tell them apart.

use super::output::{self, TEMP_TAG};
use crate::error::{ConfigError, Field, OutputError, Role};
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The manifest's file name.
pub const MANIFEST_FILE: &str = "manifest.sha256";

/// The manifest's first line.
const HEADING: &str = "# naive-control manifest: the files naive-control wrote in this folder, \
                       with their SHA-256 (check them with sha256sum -c manifest.sha256)";

/// The most bytes of a manifest read (one line per file: a report has about a hundred).
const MAX_MANIFEST_BYTES: u64 = 1 << 20;

/// The most bytes of a listed file hashed (a report's largest file is a few MB).
const MAX_LISTED_FILE_BYTES: u64 = 1 << 32;

/// The most names a refusal lists.
const NAMES_SHOWN: usize = 3;

/// The files of a folder the tool wrote, each with the SHA-256 digests (lower-case hex) its
/// content may have: one, except while `tune --all` replaces it, when the old and the new one
/// are both listed, so a kill at any moment leaves every file matching its manifest.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Manifest {
    files: BTreeMap<String, BTreeSet<String>>,
}

/// The SHA-256 of `bytes` in lower-case hex.
pub fn digest(bytes: &[u8]) -> String {
    format!("{:x}", Sha256::digest(bytes))
}

/// The SHA-256 of the regular file at `path` (not following a link); `None` for anything else.
fn digest_of_file(path: &Path) -> Result<Option<String>, ConfigError> {
    if !std::fs::symlink_metadata(path).is_ok_and(|m| m.is_file()) {
        return Ok(None);
    }
    let what = Field::Role(Role::ReportFile);
    let mut file = crate::input::InputFile::open(&what, path, MAX_LISTED_FILE_BYTES)?;
    let mut hasher = Sha256::new();
    std::io::copy(&mut file, &mut hasher).map_err(|e| ConfigError::Unreadable {
        what,
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    Ok(Some(format!("{:x}", hasher.finalize())))
}

/// Whether `name` is one of the tool's own temporary or lock files, which no manifest lists.
fn is_ours_by_name(name: &str) -> bool {
    output::is_temporary_file_name(name)
        || name
            .strip_prefix('.')
            .and_then(|rest| rest.strip_suffix(&format!("{TEMP_TAG}lock")))
            .is_some_and(|target| !target.is_empty())
}

impl Manifest {
    /// Record `name` with the digest of `bytes`, replacing what was recorded for it.
    pub fn set(&mut self, name: &str, bytes: &[u8]) {
        self.files
            .insert(name.to_string(), BTreeSet::from([digest(bytes)]));
    }

    /// Accept `bytes` for `name` besides what is recorded for it already.
    pub fn allow(&mut self, name: &str, bytes: &[u8]) {
        self.files
            .entry(name.to_string())
            .or_default()
            .insert(digest(bytes));
    }

    /// The manifest of every file in the folder `dir` (written by this tool, which is why it is
    /// being listed): each regular file but the manifest and our temporaries. A subfolder or
    /// anything else there is an error: the tool writes none.
    pub fn of_folder(dir: &Path) -> Result<Manifest, OutputError> {
        let io_error = |source| OutputError::Io {
            path: dir.display().to_string(),
            source,
        };
        let mut manifest = Manifest::default();
        for entry in std::fs::read_dir(dir).map_err(io_error)? {
            let entry = entry.map_err(io_error)?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if name == MANIFEST_FILE || is_ours_by_name(&name) {
                continue;
            }
            let digest = digest_of_file(&entry.path())?.ok_or_else(|| {
                io_error(std::io::Error::other(format!(
                    "{name} is not a regular file, and the report writes only files"
                )))
            })?;
            manifest.files.insert(name, BTreeSet::from([digest]));
        }
        Ok(manifest)
    }

    /// The manifest's text: the heading, then one `DIGEST  NAME` line per digest, by name.
    pub fn text(&self) -> String {
        let mut text = format!("{HEADING}\n");
        for (name, digests) in &self.files {
            for digest in digests {
                text.push_str(&format!("{digest}  {name}\n"));
            }
        }
        text
    }

    /// Write the manifest into `dir` (whole, as every output file).
    pub fn write(&self, dir: &Path) -> Result<(), OutputError> {
        output::write_atomic(&dir.join(MANIFEST_FILE), self.text().as_bytes())
    }

    /// Parse a manifest's text; the reason it is not one of ours otherwise.
    fn parse(text: &str) -> Result<Manifest, String> {
        let mut lines = text.lines();
        if lines.next() != Some(HEADING) {
            return Err("its first line is not the heading naive-control writes".into());
        }
        let mut manifest = Manifest::default();
        for (n, line) in lines.enumerate() {
            let parsed = line.split_once("  ").filter(|(digest, name)| {
                digest.len() == 64
                    && digest
                        .bytes()
                        .all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'))
                    && !name.is_empty()
                    && !name.contains(['/', '\\'])
                    && name != &MANIFEST_FILE
            });
            let Some((digest, name)) = parsed else {
                return Err(format!("line {} is not DIGEST  NAME", n + 2));
            };
            manifest
                .files
                .entry(name.to_string())
                .or_default()
                .insert(digest.to_string());
        }
        Ok(manifest)
    }

    /// The manifest of the folder `dir`: `None` if it has none; refused (naming `what`, the
    /// folder and why) if the manifest is not a regular file or not one the tool wrote.
    pub fn read(what: &Field, dir: &Path) -> Result<Option<Manifest>, ConfigError> {
        let path = dir.join(MANIFEST_FILE);
        let refuse = |reason: String| ConfigError::OutputPath {
            what: what.clone(),
            path: dir.display().to_string(),
            reason: format!(
                "its {MANIFEST_FILE} is not one naive-control wrote ({reason}), so nothing shows \
                 which files are the tool's: move them away, or give a new or empty folder"
            )
            .into(),
        };
        match std::fs::symlink_metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(refuse(e.to_string())),
            Ok(m) if !m.is_file() => {
                return Err(refuse(format!(
                    "it is {}",
                    crate::input::kind_of(m.file_type())
                )))
            }
            Ok(_) => {}
        }
        let text = crate::input::read_text(&Role::Manifest.into(), &path, MAX_MANIFEST_BYTES)?;
        Manifest::parse(&text).map(Some).map_err(refuse)
    }
}

/// What a command replaces in an existing folder.
#[derive(Debug, Clone, Copy)]
pub enum Replacing<'a> {
    /// the whole folder (`reproduce`): every file in it
    Whole,
    /// these files of it (`tune --all`), the others left alone
    Files(&'a [&'a str]),
}

/// `names` for a message: the first few, then how many more.
fn some_names(names: &[String]) -> String {
    let mut shown = names
        .iter()
        .take(NAMES_SHOWN)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    if names.len() > NAMES_SHOWN {
        shown.push_str(&format!(" and {} more", names.len() - NAMES_SHOWN));
    }
    shown
}

/// Check that what `replacing` says may be replaced in the folder `dir` is the tool's own,
/// unchanged: every such file is listed in the folder's manifest, with its content's digest.
/// A missing or empty folder passes. Refused, blaming `what` (the setting), the folder and the
/// files at fault, otherwise: nothing of someone else's is deleted or replaced.
pub fn check_ours(what: &Field, dir: &Path, replacing: Replacing) -> Result<(), ConfigError> {
    let refuse = |reason: String| ConfigError::OutputPath {
        what: what.clone(),
        path: dir.display().to_string(),
        reason: reason.into(),
    };
    if !std::fs::symlink_metadata(dir).is_ok_and(|m| m.is_dir()) {
        return Ok(());
    }
    let mut present = Vec::new();
    match replacing {
        Replacing::Whole => {
            let entries = std::fs::read_dir(dir).map_err(|e| refuse(e.to_string()))?;
            for entry in entries {
                let name = entry.map_err(|e| refuse(e.to_string()))?.file_name();
                let name = name.to_string_lossy().into_owned();
                if name != MANIFEST_FILE && !is_ours_by_name(&name) {
                    present.push(name);
                }
            }
            present.sort();
        }
        Replacing::Files(names) => {
            for name in names {
                if std::fs::symlink_metadata(dir.join(name)).is_ok() {
                    present.push(name.to_string());
                }
            }
        }
    }
    if present.is_empty() {
        return Ok(());
    }
    let how = match replacing {
        Replacing::Whole => "the report replaces the folder whole",
        Replacing::Files(_) => "writing would replace them",
    };
    let Some(manifest) = Manifest::read(what, dir)? else {
        return Err(refuse(format!(
            "holds files but no {MANIFEST_FILE} (the list of the files naive-control wrote \
             there): {}; {how}: move those files away, or give a new or empty folder (a report \
             of an older version has no {MANIFEST_FILE}: delete it yourself if it is one)",
            some_names(&present)
        )));
    };
    let mut unlisted = Vec::new();
    let mut changed = Vec::new();
    for name in present {
        match manifest.files.get(&name) {
            None => unlisted.push(name),
            Some(digests) => match digest_of_file(&dir.join(&name))? {
                Some(digest) if digests.contains(&digest) => {}
                _ => changed.push(name),
            },
        }
    }
    if !unlisted.is_empty() {
        return Err(refuse(format!(
            "holds files naive-control did not write (its {MANIFEST_FILE} does not list them): \
             {}; {how}: move them away, or give another folder",
            some_names(&unlisted)
        )));
    }
    if !changed.is_empty() {
        return Err(refuse(format!(
            "holds files changed since naive-control wrote them (their content is not what its \
             {MANIFEST_FILE} lists): {}; {how}: move them away, or give another folder",
            some_names(&changed)
        )));
    }
    Ok(())
}

/// Replace the files `files` (name and content) in the folder `dir`, which the caller holds
/// the lock of and has checked with [`check_ours`], and record them in its manifest (made if
/// missing; its other entries kept). The manifest first accepts both the old and the new
/// content, then the files are written, then it keeps only the new: a kill at any moment leaves
/// each file matching the manifest.
pub fn replace_files(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<(), OutputError> {
    let mut manifest = Manifest::read(&Role::OutputFolder.into(), dir)?.unwrap_or_default();
    for (name, bytes) in files {
        manifest.allow(name, bytes);
    }
    manifest.write(dir)?;
    for (name, bytes) in files {
        output::write_atomic(&dir.join(name), bytes)?;
    }
    for (name, bytes) in files {
        manifest.set(name, bytes);
    }
    manifest.write(dir)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Setting;

    const OUT: Field = Field::Setting(Setting::Out);

    fn refusal(dir: &Path, replacing: Replacing) -> String {
        check_ours(&OUT, dir, replacing).unwrap_err().to_string()
    }

    #[test]
    fn a_folder_is_ours_only_by_its_manifest() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("e1");
        assert!(check_ours(&OUT, &dir, Replacing::Whole).is_ok());
        std::fs::create_dir(&dir).unwrap();
        assert!(check_ours(&OUT, &dir, Replacing::Whole).is_ok());
        std::fs::write(dir.join("tuning.md"), "# my notes\n").unwrap();
        let message = refusal(&dir, Replacing::Whole);
        assert!(
            message.starts_with("out ")
                && message.contains("holds files but no manifest.sha256")
                && message.contains("there): tuning.md; the report replaces the folder whole"),
            "{message}"
        );
        let message = refusal(&dir, Replacing::Files(&["tuning.md", "tuning.json"]));
        assert!(
            message.contains("there): tuning.md; writing would replace them"),
            "{message}"
        );
        // a folder without the files replaced is left alone
        assert!(check_ours(&OUT, &dir, Replacing::Files(&["other.md"])).is_ok());
    }

    #[test]
    fn unlisted_and_changed_files_are_refused_by_name() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("report");
        std::fs::create_dir(&dir).unwrap();
        std::fs::write(dir.join("index.md"), "# report\n").unwrap();
        std::fs::write(dir.join("table1.md"), "| a |\n").unwrap();
        Manifest::of_folder(&dir).unwrap().write(&dir).unwrap();
        assert!(check_ours(&OUT, &dir, Replacing::Whole).is_ok());
        // our leftovers are told apart by name
        std::fs::write(dir.join(".index.md.naive-control-aB3dE9.tmp"), "x").unwrap();
        std::fs::write(dir.join(".x.svg.naive-control-lock"), "").unwrap();
        assert!(check_ours(&OUT, &dir, Replacing::Whole).is_ok());
        for name in ["notes.txt", ".gitignore"] {
            std::fs::write(dir.join(name), "mine").unwrap();
        }
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("sub/keep"), "mine").unwrap();
        let message = refusal(&dir, Replacing::Whole);
        assert!(
            message.contains("did not write (its manifest.sha256 does not list them): .gitignore, notes.txt, sub;"),
            "{message}"
        );
        for name in ["notes.txt", ".gitignore"] {
            std::fs::remove_file(dir.join(name)).unwrap();
        }
        std::fs::remove_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("table1.md"), "| edited |\n").unwrap();
        let message = refusal(&dir, Replacing::Whole);
        assert!(
            message.contains("changed since naive-control wrote them")
                && message.contains("lists): table1.md;"),
            "{message}"
        );
    }

    #[test]
    fn a_manifest_not_of_ours_is_refused() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("report");
        std::fs::create_dir(&dir).unwrap();
        std::fs::write(dir.join("a.txt"), "a").unwrap();
        // a checksum list of someone's own: the right format, without our heading
        let theirs = format!("{}  a.txt\n", digest(b"a"));
        std::fs::write(dir.join(MANIFEST_FILE), &theirs).unwrap();
        let message = refusal(&dir, Replacing::Whole);
        assert!(
            message.contains("its manifest.sha256 is not one naive-control wrote"),
            "{message}"
        );
        std::fs::write(dir.join(MANIFEST_FILE), format!("{HEADING}\n{theirs}x\n")).unwrap();
        let message = refusal(&dir, Replacing::Whole);
        assert!(message.contains("line 3 is not DIGEST  NAME"), "{message}");
    }

    #[test]
    fn replaced_files_are_recorded_and_other_entries_kept() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("report");
        std::fs::create_dir(&dir).unwrap();
        std::fs::write(dir.join("index.md"), "# report\n").unwrap();
        Manifest::of_folder(&dir).unwrap().write(&dir).unwrap();
        replace_files(&dir, &[("tuning.md", b"new".to_vec())]).unwrap();
        let manifest = Manifest::read(&OUT, &dir).unwrap().unwrap();
        let expected = format!(
            "{HEADING}\n{}  index.md\n{}  tuning.md\n",
            digest(b"# report\n"),
            digest(b"new")
        );
        assert_eq!(manifest.text(), expected);
        assert_eq!(
            std::fs::read_to_string(dir.join(MANIFEST_FILE)).unwrap(),
            expected
        );
        assert!(check_ours(&OUT, &dir, Replacing::Whole).is_ok());
        // while a file is being replaced, its old and new contents are both accepted
        let mut both = manifest.clone();
        both.allow("tuning.md", b"newer");
        assert_eq!(Manifest::parse(&both.text()).unwrap(), both);
        both.write(&dir).unwrap();
        assert!(check_ours(&OUT, &dir, Replacing::Whole).is_ok());
        std::fs::write(dir.join("tuning.md"), b"newer").unwrap();
        assert!(check_ours(&OUT, &dir, Replacing::Whole).is_ok());
    }
}
