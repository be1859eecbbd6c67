//! An output folder replaced whole: built in a staging folder beside it, then swapped in.
//!
//! [`StagedDir::begin`] locks the folder `DIR`, cleans up after killed runs, and makes an empty
//! staging folder `.DIR.naive-control-staging-XXXXXX` in the same parent (so renames between
//! them stay on one filesystem and are atomic); everything is written there. [`StagedDir::commit`]
//! swaps it in: on Linux one `renameat2(RENAME_EXCHANGE)` exchanges the two folders, and the old
//! one, now under the staging name, is deleted. What a reader of `DIR` sees if the process is
//! killed (`kill -9`) at any moment:
//!
//! - before the exchange (while the work runs): the complete old report, untouched (or no `DIR`,
//!   if there was none); a partial staging folder lies beside it;
//! - after the exchange: the complete new report; the old one may lie, partly deleted, under the
//!   staging name;
//! - with no `DIR` to begin with, the staging folder is renamed to `DIR` in one step: no `DIR`,
//!   or the complete new one.
//!
//! Where the exchange is unavailable (another system, or a filesystem without it), the swap is
//! two renames: `DIR` to `.DIR.naive-control-old-XXXXXX`, then the staging folder to `DIR`.
//! Between them `DIR` is momentarily absent while the complete old report sits under the backup
//! name; the next run that writes `DIR` puts it back before anything else.
//!
//! Leftovers are recognised by name (ours carry [`TEMP_TAG`] and the
//! folder's name) and removed only while holding the folder's lock, an advisory `flock` on
//! `.DIR.naive-control-lock` held for the whole run: a leftover found under the lock cannot
//! belong to a live run. So a second run writing the same folder refuses at once
//! ([`OutputError::Busy`]) instead of racing the first. The lock file is deleted when the run
//! ends; a killed run leaves it behind, empty, and the next run reuses and deletes it.
//! (On systems without `flock` there is no lock.)
//!
//! Durability past a kill is what rename gives; against a power cut the files are flushed
//! before the swap and the folders flushed after it, as far as the filesystem allows.

use super::output::{
    is_random_part, is_temporary_file_name, normalized, parent_of, RANDOM_LEN, TEMP_TAG,
};
use crate::error::OutputError;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

fn io_error(path: &Path) -> impl Fn(io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// `dir` without a trailing separator, its parent folder and its name.
fn split(dir: &Path) -> Result<(PathBuf, PathBuf, String), OutputError> {
    let (Some(name), Some(normal)) = (dir.file_name(), normalized(dir)) else {
        return Err(io_error(dir)(io::Error::other(
            "name the folder itself, not . or .. or a root",
        )));
    };
    Ok((
        normal,
        parent_of(dir).to_path_buf(),
        name.to_string_lossy().into_owned(),
    ))
}

fn staging_prefix(name: &str) -> String {
    format!(".{name}{TEMP_TAG}staging-")
}

fn backup_prefix(name: &str) -> String {
    format!(".{name}{TEMP_TAG}old-")
}

fn lock_name(name: &str) -> String {
    format!(".{name}{TEMP_TAG}lock")
}

/// Whether `path` is a folder itself (not a link to one).
fn is_real_dir(path: &Path) -> bool {
    fs::symlink_metadata(path).is_ok_and(|m| m.is_dir())
}

/// Whether anything (a link included) is at `path`.
fn is_present(path: &Path) -> io::Result<bool> {
    match fs::symlink_metadata(path) {
        Ok(_) => Ok(true),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(e),
    }
}

/// Remove whatever is at `path`: a folder with its contents, or a file or link (never what a
/// link points to).
fn remove_tree(path: &Path) -> io::Result<()> {
    let result = match fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => fs::remove_dir_all(path),
        Ok(_) => fs::remove_file(path),
        Err(e) => Err(e),
    };
    match result {
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        other => other,
    }
}

/// Flush a folder's entries to disk, where the filesystem supports it (best effort: a kill does
/// not need it, only a power cut).
fn sync_dir(dir: &Path) {
    #[cfg(unix)]
    if let Ok(file) = fs::File::open(dir) {
        let _ = file.sync_all();
    }
    #[cfg(not(unix))]
    let _ = dir;
}

/// The advisory lock of an output folder: while it is held, no other run of this crate writes
/// the folder, and any staging folder, backup or temporary file of ours found there is a
/// leftover of a killed run. Released (and its file deleted) on drop.
#[derive(Debug)]
pub struct FolderLock {
    dir: PathBuf,
    parent: PathBuf,
    name: String,
    lock_path: PathBuf,
    /// the locked file; closing it releases the lock
    _file: fs::File,
}

impl FolderLock {
    /// The folder this lock guards.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Deleted while still locked: a run that opened this file meanwhile notices, once it
        // gets the lock, that the path names another file (or none), and starts again on a fresh one.
        let _ = fs::remove_file(&self.lock_path);
    }
}

#[cfg(unix)]
fn open_locked(path: &Path, busy: &Path) -> Result<fs::File, OutputError> {
    use rustix::fs::{flock, open, FlockOperation, Mode, OFlags};
    use std::os::unix::fs::MetadataExt;
    loop {
        // No following of a link planted at the lock's name; read access is enough for flock.
        let fd = open(
            path,
            OFlags::RDONLY | OFlags::CREATE | OFlags::NOFOLLOW | OFlags::CLOEXEC,
            Mode::from_raw_mode(0o644),
        )
        .map_err(|e| io_error(path)(e.into()))?;
        match flock(&fd, FlockOperation::NonBlockingLockExclusive) {
            Ok(()) => {}
            Err(e) if e == rustix::io::Errno::WOULDBLOCK => {
                return Err(OutputError::Busy {
                    path: busy.display().to_string(),
                })
            }
            Err(e) => return Err(io_error(path)(e.into())),
        }
        let file = fs::File::from(fd);
        let mine = file.metadata().map_err(io_error(path))?;
        match fs::symlink_metadata(path) {
            Ok(now) if now.dev() == mine.dev() && now.ino() == mine.ino() => return Ok(file),
            // The previous holder deleted it between our open and our lock: try again.
            Ok(_) => continue,
            Err(e) if e.kind() == io::ErrorKind::NotFound => continue,
            Err(e) => return Err(io_error(path)(e)),
        }
    }
}

#[cfg(not(unix))]
fn open_locked(path: &Path, _busy: &Path) -> Result<fs::File, OutputError> {
    fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(io_error(path))
}

/// Lock the output folder `dir` (which need not exist; its parent must) and clean up after
/// killed runs: put back a report a killed swap left under the backup name while `dir` is
/// missing, delete our other staging folders and backups of `dir`, and delete our temporary
/// files inside `dir`. Fails at once with [`OutputError::Busy`] if another run holds the lock.
///
/// An output *file* is locked the same way (its lock is named after it, in its folder): then
/// the temporaries [`super::output::write_atomic`] left beside it,
/// `.NAME.naive-control-XXXXXX.tmp`, are deleted.
pub fn lock_folder(dir: &Path) -> Result<FolderLock, OutputError> {
    let (dir, parent, name) = split(dir)?;
    let lock_path = parent.join(lock_name(&name));
    let file = open_locked(&lock_path, &dir)?;
    let lock = FolderLock {
        dir,
        parent,
        name,
        lock_path,
        _file: file,
    };
    recover(&lock).map_err(io_error(&lock.dir))?;
    Ok(lock)
}

/// The clean-up of [`lock_folder`], run under the lock.
fn recover(lock: &FolderLock) -> io::Result<()> {
    let staging = staging_prefix(&lock.name);
    let backup = backup_prefix(&lock.name);
    let temporary = format!(".{}{TEMP_TAG}", lock.name);
    let is_temporary = |file_name: &str| {
        file_name
            .strip_prefix(&temporary)
            .and_then(|rest| rest.strip_suffix(".tmp"))
            .is_some_and(is_random_part)
    };
    let mut backups = Vec::new();
    let mut leftovers = Vec::new();
    for entry in fs::read_dir(&lock.parent)? {
        let entry = entry?;
        let file_name = entry.file_name();
        let Some(file_name) = file_name.to_str() else {
            continue;
        };
        if file_name.strip_prefix(&backup).is_some_and(is_random_part) {
            backups.push(entry.path());
        } else if file_name.strip_prefix(&staging).is_some_and(is_random_part)
            || (is_temporary(file_name) && !entry.file_type()?.is_dir())
        {
            leftovers.push(entry.path());
        }
    }
    if !is_present(&lock.dir)? {
        if let Some(at) = backups.iter().position(|b| is_real_dir(b)) {
            fs::rename(backups.remove(at), &lock.dir)?;
            sync_dir(&lock.parent);
        }
    }
    for path in backups.iter().chain(&leftovers) {
        remove_tree(path)?;
    }
    if is_real_dir(&lock.dir) {
        for entry in fs::read_dir(&lock.dir)? {
            let entry = entry?;
            let ours = entry
                .file_name()
                .to_str()
                .is_some_and(is_temporary_file_name);
            if ours && !entry.file_type()?.is_dir() {
                remove_tree(&entry.path())?;
            }
        }
    }
    Ok(())
}

/// A folder being built beside its final place, swapped in whole by [`StagedDir::commit`].
/// Dropped without a commit (an error on the way), it deletes the staging folder and leaves the
/// final place as it was.
#[derive(Debug)]
pub struct StagedDir {
    lock: FolderLock,
    staging: Option<tempfile::TempDir>,
}

impl StagedDir {
    /// Lock `dir` (see [`lock_folder`]) and make an empty staging folder beside it. `dir` need
    /// not exist, but its parent must; if it exists it must be a folder (not a link to one).
    pub fn begin(dir: &Path) -> Result<StagedDir, OutputError> {
        let lock = lock_folder(dir)?;
        let staging = tempfile::Builder::new()
            .prefix(&staging_prefix(&lock.name))
            .rand_bytes(RANDOM_LEN)
            .tempdir_in(&lock.parent)
            .map_err(io_error(&lock.parent))?;
        Ok(StagedDir {
            lock,
            staging: Some(staging),
        })
    }

    /// The staging folder: write everything here.
    pub fn path(&self) -> &Path {
        self.staging.as_ref().map_or(self.lock.dir(), |s| s.path())
    }

    /// Swap the staging folder in as the final folder, and delete the old one.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let Some(staging) = self.staging.take() else {
            return Ok(());
        };
        let staging = staging.keep();
        let result = swap_in(&staging, &self.lock, true).map_err(io_error(&self.lock.dir));
        // After the exchange this is the old folder; after a failure, the unused new one.
        let _ = remove_tree(&staging);
        result
    }
}

/// Exchange the folders `a` and `b` in one step (`renameat2(RENAME_EXCHANGE)`); `Ok(false)` if
/// the kernel or the filesystem cannot.
#[cfg(any(target_os = "linux", target_os = "android"))]
fn exchange(a: &Path, b: &Path) -> io::Result<bool> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    use rustix::io::Errno;
    match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(true),
        Err(e) if e == Errno::INVAL || e == Errno::NOSYS || e == Errno::OPNOTSUPP => Ok(false),
        Err(e) => Err(e.into()),
    }
}

#[cfg(not(any(target_os = "linux", target_os = "android")))]
fn exchange(_a: &Path, _b: &Path) -> io::Result<bool> {
    Ok(false)
}

/// Put the complete folder `staging` at the lock's folder (see the module documentation for
/// what a reader sees meanwhile); by the exchange if `try_exchange` and the system has it, else
/// by the two renames.
fn swap_in(staging: &Path, lock: &FolderLock, try_exchange: bool) -> io::Result<()> {
    let dir = &lock.dir;
    sync_dir(staging);
    match fs::symlink_metadata(dir) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            fs::rename(staging, dir)?;
            sync_dir(&lock.parent);
            return Ok(());
        }
        Err(e) => return Err(e),
        Ok(m) if !m.is_dir() => return Err(io::Error::other("it is not a folder any more")),
        Ok(_) => {}
    }
    if try_exchange && exchange(staging, dir)? {
        sync_dir(&lock.parent);
        return Ok(());
    }
    let backup = tempfile::Builder::new()
        .prefix(&backup_prefix(&lock.name))
        .rand_bytes(RANDOM_LEN)
        .tempdir_in(&lock.parent)?
        .keep();
    // rename(2) may replace an empty folder; elsewhere the name has to be free.
    #[cfg(not(unix))]
    fs::remove_dir(&backup)?;
    if let Err(e) = fs::rename(dir, &backup) {
        let _ = fs::remove_dir(&backup);
        return Err(e);
    }
    if let Err(e) = fs::rename(staging, dir) {
        let _ = fs::rename(&backup, dir);
        return Err(e);
    }
    sync_dir(&lock.parent);
    let _ = remove_tree(&backup);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    fn fill(dir: &Path, tag: &str) {
        for file in ["a.txt", "b.txt"] {
            fs::write(dir.join(file), format!("{tag} {file}")).unwrap();
        }
    }

    fn holds(dir: &Path, tag: &str) -> bool {
        entries(dir) == ["a.txt", "b.txt"]
            && ["a.txt", "b.txt"]
                .iter()
                .all(|f| fs::read_to_string(dir.join(f)).unwrap() == format!("{tag} {f}"))
    }

    #[test]
    fn a_commit_replaces_the_folder_whole_and_leaves_nothing_beside_it() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("report");
        fs::create_dir(&dir).unwrap();
        fill(&dir, "old");
        fs::write(dir.join("c.txt"), "only in the old one").unwrap();
        let stage = StagedDir::begin(&dir).unwrap();
        fill(stage.path(), "new");
        assert!(fs::read_to_string(dir.join("c.txt")).is_ok());
        stage.commit().unwrap();
        assert!(holds(&dir, "new"));
        assert_eq!(entries(root.path()), ["report"]);
    }

    #[test]
    fn the_two_rename_swap_also_replaces_the_folder_whole() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("report");
        fs::create_dir(&dir).unwrap();
        fill(&dir, "old");
        let lock = lock_folder(&dir).unwrap();
        let staging = root.path().join(".report.naive-control-staging-hhhhhh");
        fs::create_dir(&staging).unwrap();
        fill(&staging, "new");
        swap_in(&staging, &lock, false).unwrap();
        drop(lock);
        assert!(holds(&dir, "new"));
        assert_eq!(entries(root.path()), ["report"]);
    }

    #[cfg(any(target_os = "linux", target_os = "android"))]
    #[test]
    fn the_exchange_swaps_both_folders_in_one_step() {
        let root = tempfile::tempdir().unwrap();
        let (a, b) = (root.path().join("a"), root.path().join("b"));
        fs::create_dir(&a).unwrap();
        fill(&a, "a");
        fs::create_dir(&b).unwrap();
        fill(&b, "b");
        // Filesystems without the exchange report it, and the commit falls back to the renames.
        if exchange(&a, &b).unwrap() {
            assert!(holds(&a, "b") && holds(&b, "a"));
        }
    }

    #[test]
    fn a_commit_creates_a_missing_folder() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("report");
        let stage = StagedDir::begin(&dir).unwrap();
        fill(stage.path(), "new");
        stage.commit().unwrap();
        assert!(holds(&dir, "new"));
        assert_eq!(entries(root.path()), ["report"]);
    }

    #[test]
    fn an_abandoned_stage_leaves_the_old_folder_as_it_was() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("report");
        fs::create_dir(&dir).unwrap();
        fill(&dir, "old");
        {
            let stage = StagedDir::begin(&dir).unwrap();
            fill(stage.path(), "new");
        }
        assert!(holds(&dir, "old"));
        assert_eq!(entries(root.path()), ["report"]);
    }

    #[test]
    fn a_second_writer_is_refused_while_the_first_holds_the_lock() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("report");
        let first = StagedDir::begin(&dir).unwrap();
        #[cfg(unix)]
        assert!(matches!(
            StagedDir::begin(&dir).unwrap_err(),
            OutputError::Busy { .. }
        ));
        drop(first);
        assert!(StagedDir::begin(&dir).is_ok());
        assert!(entries(root.path()).is_empty());
    }

    /// The states a kill can leave, built by hand; the next lock must recover from each.
    #[test]
    fn the_next_run_recovers_from_every_state_a_kill_leaves() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("report");
        let make = |name: &str, tag: &str| {
            let path = root.path().join(name);
            fs::create_dir(&path).unwrap();
            fill(&path, tag);
            path
        };

        // Killed while building: the old report, a partial staging folder and the lock file.
        fs::create_dir(&dir).unwrap();
        fill(&dir, "old");
        let partial = make(".report.naive-control-staging-aaaaaa", "half");
        fs::remove_file(partial.join("b.txt")).unwrap();
        fs::write(root.path().join(".report.naive-control-lock"), "").unwrap();
        fs::write(dir.join(".a.txt.naive-control-Zz0123.tmp"), "half").unwrap();
        drop(lock_folder(&dir).unwrap());
        assert!(holds(&dir, "old"));
        assert_eq!(entries(root.path()), ["report"]);

        // Killed after the exchange: the new report, the old one under the staging name.
        fs::remove_dir_all(&dir).unwrap();
        make("report", "new");
        make(".report.naive-control-staging-bbbbbb", "old");
        drop(lock_folder(&dir).unwrap());
        assert!(holds(&dir, "new"));
        assert_eq!(entries(root.path()), ["report"]);

        // Killed between the two renames of the fallback: no report, the old one in the backup.
        fs::remove_dir_all(&dir).unwrap();
        make(".report.naive-control-old-cccccc", "old");
        make(".report.naive-control-staging-dddddd", "new");
        drop(lock_folder(&dir).unwrap());
        assert!(holds(&dir, "old"));
        assert_eq!(entries(root.path()), ["report"]);

        // Killed while deleting the backup after the fallback's second rename.
        fs::remove_dir_all(&dir).unwrap();
        make("report", "new");
        let backup = make(".report.naive-control-old-eeeeee", "old");
        fs::remove_file(backup.join("a.txt")).unwrap();
        drop(lock_folder(&dir).unwrap());
        assert!(holds(&dir, "new"));
        assert_eq!(entries(root.path()), ["report"]);
    }

    #[test]
    fn recovery_touches_only_our_own_names() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("report");
        fs::create_dir(&dir).unwrap();
        let others = [
            ".report.naive-control-staging-toolong1",
            ".report.naive-control-old-short",
            ".other.naive-control-staging-aaaaaa",
            "report.naive-control-staging-aaaaaa",
        ];
        for name in others {
            fs::create_dir(root.path().join(name)).unwrap();
        }
        fs::write(dir.join("notes.tmp"), "mine").unwrap();
        drop(lock_folder(&dir).unwrap());
        let mut expected: Vec<String> = others.iter().map(|s| s.to_string()).collect();
        expected.push("report".into());
        expected.sort();
        assert_eq!(entries(root.path()), expected);
        assert_eq!(entries(&dir), ["notes.tmp"]);
    }

    #[cfg(unix)]
    #[test]
    fn planted_links_are_removed_never_followed() {
        let root = tempfile::tempdir().unwrap();
        let victim = root.path().join("victim");
        fs::create_dir(&victim).unwrap();
        fill(&victim, "victim");
        let dir = root.path().join("report");
        fs::create_dir(&dir).unwrap();
        fill(&dir, "old");
        // a link named like a leftover staging folder, and one named like a backup while the
        // report is missing: neither is followed, nor taken for the report
        let staging = root.path().join(".report.naive-control-staging-ffffff");
        std::os::unix::fs::symlink(&victim, &staging).unwrap();
        drop(lock_folder(&dir).unwrap());
        assert!(holds(&victim, "victim") && holds(&dir, "old"));
        fs::remove_dir_all(&dir).unwrap();
        let backup = root.path().join(".report.naive-control-old-gggggg");
        std::os::unix::fs::symlink(&victim, &backup).unwrap();
        drop(lock_folder(&dir).unwrap());
        assert!(holds(&victim, "victim"));
        assert_eq!(entries(root.path()), ["victim"]);
        // a link at the lock's name is refused, not followed
        let target = root.path().join("target");
        std::os::unix::fs::symlink(&target, root.path().join(".report.naive-control-lock"))
            .unwrap();
        assert!(lock_folder(&dir).is_err());
        assert!(!target.exists());
    }

    #[test]
    fn locking_an_output_file_removes_its_leftover_temporaries_only() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("all.jsonl");
        fs::write(&out, "merged").unwrap();
        let ours = ".all.jsonl.naive-control-aB3dE9.tmp";
        let others = [
            ".all.jsonl.naive-control-aB3dE.tmp",
            ".other.jsonl.naive-control-aB3dE9.tmp",
            "all.jsonl.naive-control-aB3dE9.tmp",
            "part-0.jsonl",
        ];
        for name in others.iter().chain([&ours]) {
            fs::write(root.path().join(name), "x").unwrap();
        }
        let lock = lock_folder(&out).unwrap();
        assert!(matches!(lock_folder(&out), Err(OutputError::Busy { .. })));
        drop(lock);
        let mut expected: Vec<String> = others.iter().map(|s| s.to_string()).collect();
        expected.push("all.jsonl".into());
        expected.sort();
        assert_eq!(entries(root.path()), expected);
        assert_eq!(fs::read_to_string(&out).unwrap(), "merged");
    }
}
