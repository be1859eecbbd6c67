//! Writing output files whole or not at all, never through a link planted at their path, and the
//! checks that an output path can be written, made before any work starts.
//!
//! The policy for every output path (the same for `--out` folders and `--svg` files):
//!
//! - nothing creates folders on the way to a path: the folder an output *file* goes into must
//!   exist, and so must the parent of an output *folder* (the folder itself may be created);
//! - an output file is written to a temporary file in its own folder (an unpredictable name,
//!   created exclusively, so a link planted there is never followed), flushed to disk, then
//!   renamed over the path: a reader sees the old file or the new one, and a symbolic link at the
//!   path is replaced, not written through;
//! - an output folder given as a symbolic link is refused rather than followed, so a link planted
//!   in a shared folder cannot send the files elsewhere;
//! - an existing output path must be a regular file or a symbolic link: a device, a FIFO or a
//!   socket there is refused, never replaced (renaming over `/dev/null` would destroy it);
//! - a regular file replaced keeps its permissions (a private file stays private);
//! - two outputs of one command may not land on one file, nor an output on one of its inputs.
//!
//! Every temporary name of ours carries [`TEMP_TAG`], so the leftovers of a killed run can be
//! told from anyone else's files (see [`super::staged`] for who removes them and when).

use crate::error::{ConfigError, Field, OutputError, Words};
use std::io::Write;
use std::path::Path;

/// The part of every temporary name this crate makes (files and staging folders).
pub const TEMP_TAG: &str = ".naive-control-";

/// How many random characters a temporary name carries.
pub(crate) const RANDOM_LEN: usize = 6;

/// The folder `path` is in (`.` for a bare file name).
pub(crate) fn parent_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// `path` without a trailing separator or `.`: its parent joined with its last name (so no
/// lookup resolves a link at that name by way of a trailing slash). `None` for `.`, `..` or a
/// root.
pub(crate) fn normalized(path: &Path) -> Option<std::path::PathBuf> {
    path.file_name().map(|name| parent_of(path).join(name))
}

/// Whether `path` is written with a trailing separator (and so names a folder).
fn ends_with_separator(path: &Path) -> bool {
    path.as_os_str()
        .as_encoded_bytes()
        .last()
        .is_some_and(|&b| std::path::is_separator(b as char))
}

/// Whether `name` is a temporary file name made by [`write_atomic`]:
/// `.{target}.naive-control-XXXXXX.tmp`.
pub(crate) fn is_temporary_file_name(name: &str) -> bool {
    let Some(stem) = name
        .strip_prefix('.')
        .and_then(|rest| rest.strip_suffix(".tmp"))
    else {
        return false;
    };
    match stem.rfind(TEMP_TAG) {
        Some(at) if at > 0 => is_random_part(&stem[at + TEMP_TAG.len()..]),
        _ => false,
    }
}

/// Whether `text` is the random part of one of our temporary names.
pub(crate) fn is_random_part(text: &str) -> bool {
    text.len() == RANDOM_LEN && text.bytes().all(|b| b.is_ascii_alphanumeric())
}

/// Write `bytes` to `path` atomically: a reader never sees a half-written file, and a symbolic
/// link at `path` is replaced by the file rather than written through. The folder `path` is in
/// must exist.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomic_with(path, &mut |out| out.write_all(bytes))
}

/// [`write_atomic`] for output made a piece at a time: `write` streams it into the temporary,
/// which replaces `path` only once `write` has succeeded.
pub fn write_atomic_with(
    path: &Path,
    write: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let io_error = |source| OutputError::Io {
        path: path.display().to_string(),
        source,
    };
    let dir = parent_of(path);
    let file_name = path
        .file_name()
        .ok_or_else(|| io_error(std::io::Error::other("the path names no file")))?
        .to_string_lossy();
    let prefix = format!(".{file_name}{TEMP_TAG}");
    let mut builder = tempfile::Builder::new();
    builder
        .prefix(&prefix)
        .suffix(".tmp")
        .rand_bytes(RANDOM_LEN);
    // The temporary becomes the output file, so it gets an output file's permissions (the umask
    // applies) rather than tempfile's private 0600.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    // An error from here on drops the temporary, which deletes it.
    let mut file = builder.tempfile_in(dir).map_err(io_error)?;
    {
        let mut buffered = std::io::BufWriter::new(file.as_file_mut());
        write(&mut buffered).map_err(io_error)?;
        buffered.flush().map_err(io_error)?;
    }
    // Looked at once more just before the rename, since the path may have changed while the
    // output was made.
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_file() => {
            // Set on the open file, so the umask does not narrow the permissions kept.
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let mode = m.permissions().mode() & 0o777;
                file.as_file()
                    .set_permissions(std::fs::Permissions::from_mode(mode))
                    .map_err(io_error)?;
            }
        }
        Ok(m) if m.file_type().is_symlink() => {}
        Ok(m) => return Err(io_error(std::io::Error::other(not_replaceable(&m)))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(io_error(e)),
    }
    file.as_file().sync_all().map_err(io_error)?;
    // rename(2) replaces the directory entry at `path`, whatever it is (a file or a link).
    file.persist(path).map_err(|e| io_error(e.error))?;
    Ok(())
}

/// Serialise `value` as pretty JSON and write it atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), OutputError> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| OutputError::Serialize {
        what: path.display().to_string(),
        reason: e.to_string(),
    })?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

fn refuse(what: &Field, path: &Path, reason: impl Into<Words>) -> ConfigError {
    ConfigError::OutputPath {
        what: what.clone(),
        path: path.display().to_string(),
        reason: reason.into(),
    }
}

/// Check that files can be created in the existing folder `dir` (by making and dropping an
/// anonymous temporary there).
pub(crate) fn check_writable(what: &Field, path: &Path, dir: &Path) -> Result<(), ConfigError> {
    tempfile::tempfile_in(dir).map(drop).map_err(|e| {
        refuse(
            what,
            path,
            format!("cannot create files in {}: {e}", dir.display()),
        )
    })
}

/// Check that the folder `path` goes into exists and is a folder.
fn check_parent(what: &Field, path: &Path) -> Result<(), ConfigError> {
    let parent = parent_of(path);
    match std::fs::metadata(parent) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => Err(refuse(
            what,
            path,
            format!("{} is not a folder", parent.display()),
        )),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(refuse(
            what,
            path,
            format!(
                "the folder {} does not exist (it is not created: make it first)",
                parent.display()
            ),
        )),
        Err(e) => Err(refuse(
            what,
            path,
            format!("cannot use the folder {}: {e}", parent.display()),
        )),
    }
}

/// Create the output folder `dir` if it is missing (its parent must exist: nothing is created
/// on the way to it); an existing folder is used as it is.
pub fn create_folder(dir: &Path) -> Result<(), OutputError> {
    match std::fs::create_dir(dir) {
        Err(e) if e.kind() != std::io::ErrorKind::AlreadyExists => Err(OutputError::Io {
            path: dir.display().to_string(),
            source: e,
        }),
        _ => Ok(()),
    }
}

/// Why the existing entry `m` at an output path is not replaced (it is neither a regular file
/// nor a symbolic link).
fn not_replaceable(m: &std::fs::Metadata) -> String {
    format!(
        "is {}, not a regular file; an output replaces only a regular file or a symbolic link",
        crate::input::kind_of(m.file_type())
    )
}

/// Check that the existing entry at `file` (if any) may be replaced by an output file: a regular
/// file or a symbolic link; `path` and `what` are for the message.
fn check_replaceable_entry(what: &Field, path: &Path, file: &Path) -> Result<(), ConfigError> {
    match std::fs::symlink_metadata(file) {
        Ok(m) if m.is_dir() => Err(refuse(what, path, "is a folder, not a file")),
        Ok(m) if m.is_file() || m.file_type().is_symlink() => Ok(()),
        Ok(m) => Err(refuse(what, path, not_replaceable(&m))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(refuse(what, path, e.to_string())),
    }
}

/// Check, before any work, that the output file `path` can be written: its folder exists and
/// accepts new files, and `path`, if it exists, is a regular file or a symbolic link (not a
/// folder, a device, a FIFO or a socket). `what` is what the message blames (e.g. the setting
/// `svg`, which the front end words).
pub fn check_output_file(what: &Field, path: &Path) -> Result<(), ConfigError> {
    let Some(file) = normalized(path).filter(|_| !ends_with_separator(path)) else {
        return Err(refuse(what, path, "names a folder, not a file"));
    };
    check_parent(what, path)?;
    check_replaceable_entry(what, path, &file)?;
    check_writable(what, path, parent_of(path))
}

/// Check, before any work, that the files `names` an output folder `dir` receives can be
/// written there: each, if it exists already, is a regular file or a symbolic link. A missing
/// `dir` passes (it is created empty). `what` is the setting the message blames, which gives
/// the file's path.
pub fn check_output_files_in(what: &Field, dir: &Path, names: &[&str]) -> Result<(), ConfigError> {
    if !std::fs::symlink_metadata(dir).is_ok_and(|m| m.is_dir()) {
        return Ok(());
    }
    for name in names {
        let file = dir.join(name);
        check_replaceable_entry(what, &file, &file)?;
    }
    Ok(())
}

/// Where an output file at `path` lands: its folder with every link and `..` resolved, joined
/// with its name (the name itself is not resolved: a link there is replaced, not followed).
/// `None` if the folder cannot be resolved.
fn landing(path: &Path) -> Option<std::path::PathBuf> {
    let name = normalized(path)?.file_name()?.to_owned();
    Some(std::fs::canonicalize(parent_of(path)).ok()?.join(name))
}

/// The device and inode of `metadata`, where the system has them.
#[cfg(unix)]
fn identity(metadata: &std::fs::Metadata) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    Some((metadata.dev(), metadata.ino()))
}

#[cfg(not(unix))]
fn identity(_metadata: &std::fs::Metadata) -> Option<(u64, u64)> {
    None
}

/// Whether the output paths `a` and `b` name one file: the same place once their folders are
/// resolved, or two names (hard links) of one existing file.
fn same_output(a: &Path, b: &Path) -> bool {
    if landing(a).is_some_and(|la| landing(b).is_some_and(|lb| la == lb)) {
        return true;
    }
    let entry = |p: &Path| {
        std::fs::symlink_metadata(p)
            .ok()
            .as_ref()
            .and_then(identity)
    };
    entry(a).is_some_and(|ia| entry(b) == Some(ia))
}

/// Check, before any work, that no two of a command's output files (each named by its flag)
/// are one file (see [`check_output_file`] for each alone): the later would replace the earlier.
pub fn check_distinct_outputs(outputs: &[(Field, &Path)]) -> Result<(), ConfigError> {
    for (k, (what, path)) in outputs.iter().enumerate() {
        if let Some((first, earlier)) = outputs[..k].iter().find(|(_, e)| same_output(e, path)) {
            return Err(refuse(
                what,
                path,
                Words::new()
                    .text("is the same file as ")
                    .field(first.clone())
                    .text(format!(
                        " {}; each output needs a path of its own",
                        earlier.display()
                    )),
            ));
        }
    }
    Ok(())
}

/// Check, before any work, that the output file `out` (named `what`) is none of the files
/// `inputs` the command reads: the same place, the file an input's link leads to, or another
/// name of it.
pub fn check_output_is_no_input(
    what: &Field,
    out: &Path,
    inputs: &[std::path::PathBuf],
) -> Result<(), ConfigError> {
    let out_entry = std::fs::symlink_metadata(out)
        .ok()
        .as_ref()
        .and_then(identity);
    for input in inputs {
        let same_place = same_output(out, input)
            || std::fs::canonicalize(input)
                .is_ok_and(|real| landing(out).is_some_and(|o| o == real));
        let same_file = out_entry.is_some()
            && std::fs::metadata(input).ok().as_ref().and_then(identity) == out_entry;
        if same_place || same_file {
            return Err(refuse(
                what,
                out,
                format!(
                    "is the input {}; the output needs a path of its own",
                    input.display()
                ),
            ));
        }
    }
    Ok(())
}

/// Check, before any work, that the output folder `path` can be written into: its parent
/// exists, and `path` is either missing (it will be created) or a folder (not a file, not a
/// symbolic link) that accepts new files. `what` is what the message blames (e.g. the setting
/// `out`, or the role `output folder`).
pub fn check_output_dir(what: &Field, path: &Path) -> Result<(), ConfigError> {
    let Some(dir) = normalized(path) else {
        return Err(refuse(
            what,
            path,
            "name the folder itself (e.g. report), not . or .. or a root",
        ));
    };
    check_parent(what, path)?;
    match std::fs::symlink_metadata(&dir) {
        Ok(m) if m.is_dir() => check_writable(what, path, &dir),
        Ok(m) if m.file_type().is_symlink() => Err(refuse(
            what,
            path,
            "is a symbolic link; links are not followed, give the folder it points to",
        )),
        Ok(_) => Err(refuse(what, path, "is a file, not a folder")),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            check_writable(what, path, parent_of(path))
        }
        Err(e) => Err(refuse(what, path, e.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Role, Setting};

    const SVG: Field = Field::Setting(Setting::Svg);
    const HTML: Field = Field::Setting(Setting::Html);
    const MERGED: Field = Field::Setting(Setting::Merged);
    const FOLDER: Field = Field::Role(Role::OutputFolder);

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn writes_whole_files_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomic(&path, b"hello").unwrap();
        write_atomic(&path, b"world").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "world");
        assert_eq!(entries(dir.path()), ["a.txt"]);
    }

    #[cfg(unix)]
    #[test]
    fn output_files_get_the_usual_permissions_not_private_ones() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomic(&path, b"x").unwrap();
        let mode = std::fs::metadata(&path).unwrap().permissions().mode();
        // at least the owner can read and write; umask decides the rest, as for any new file
        assert_eq!(mode & 0o600, 0o600);
        let umask_allows_group_read = {
            let probe = dir.path().join("probe");
            std::fs::write(&probe, b"").unwrap();
            std::fs::metadata(&probe).unwrap().permissions().mode() & 0o040 != 0
        };
        assert_eq!(mode & 0o040 != 0, umask_allows_group_read);
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_at_the_target_is_never_replaced_and_a_private_file_stays_private() {
        use std::os::unix::fs::{FileTypeExt, PermissionsExt};
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        rustix::fs::mkfifoat(
            rustix::fs::CWD,
            &fifo,
            rustix::fs::Mode::from_raw_mode(0o600),
        )
        .unwrap();
        // the check before any work, and the write itself (the path may change in between)
        let refused = check_output_file(&SVG, &fifo).unwrap_err().to_string();
        assert!(
            refused.contains("is a FIFO (named pipe), not a regular file"),
            "{refused}"
        );
        let failed = write_atomic(&fifo, b"x").unwrap_err().to_string();
        assert!(failed.contains("is a FIFO (named pipe)"), "{failed}");
        assert!(std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo());
        assert_eq!(entries(dir.path()), ["fifo"]);
        let private = dir.path().join("private.txt");
        std::fs::write(&private, b"old").unwrap();
        std::fs::set_permissions(&private, std::fs::Permissions::from_mode(0o600)).unwrap();
        write_atomic(&private, b"new").unwrap();
        let mode = std::fs::metadata(&private).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o600);
        assert_eq!(std::fs::read(&private).unwrap(), b"new");
    }

    #[test]
    fn two_outputs_at_one_file_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.svg");
        let same = dir.path().join(".").join("a.svg");
        let b = dir.path().join("b.svg");
        assert!(check_distinct_outputs(&[(SVG, &a), (HTML, &b)]).is_ok());
        let refused = check_distinct_outputs(&[(SVG, &a), (HTML, &same)]).unwrap_err();
        let flags = |setting| match setting {
            Setting::Svg => "--svg",
            Setting::Html => "--html",
            _ => "?",
        };
        let worded = refused.naming(flags).to_string();
        assert!(worded.starts_with("--html ") && worded.contains("same file as --svg "));
        let keyed = refused.to_string();
        assert!(keyed.starts_with("html ") && keyed.contains("same file as svg "));
        std::fs::write(&a, b"x").unwrap();
        std::fs::hard_link(&a, &b).unwrap();
        assert!(check_distinct_outputs(&[(SVG, &a), (HTML, &b)]).is_err());
        assert!(check_output_is_no_input(&MERGED, &a, std::slice::from_ref(&b)).is_err());
        let c = dir.path().join("c.json");
        assert!(check_output_is_no_input(&MERGED, &c, &[a, b]).is_ok());
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_at_the_target_is_replaced_not_written_through() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim.txt");
        std::fs::write(&victim, b"precious").unwrap();
        let out = dir.path().join("out");
        std::fs::create_dir(&out).unwrap();
        let target = out.join("index.md");
        std::os::unix::fs::symlink(&victim, &target).unwrap();
        write_atomic(&target, b"report").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
        assert!(!std::fs::symlink_metadata(&target)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"report");
        assert_eq!(entries(&out), ["index.md"]);
    }

    #[test]
    fn a_missing_folder_is_not_created() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("a.txt");
        let err = write_atomic(&path, b"x").unwrap_err();
        assert!(err.to_string().contains(&path.display().to_string()));
        assert!(!dir.path().join("sub").exists());
    }

    #[test]
    fn reports_the_path_on_failure() {
        let err = write_atomic(Path::new("/proc/definitely/not/here.txt"), b"x").unwrap_err();
        assert!(err.to_string().contains("/proc/definitely/not/here.txt"));
    }

    #[test]
    fn temporary_names_are_recognised_and_nothing_else() {
        assert!(is_temporary_file_name(".index.md.naive-control-aB3dE9.tmp"));
        assert!(is_temporary_file_name(
            ".a.naive-control-b.naive-control-000000.tmp"
        ));
        for other in [
            "index.md",
            ".index.md.tmp",
            ".naive-control-aB3dE9.tmp",
            ".index.md.naive-control-aB3dE.tmp",
            ".index.md.naive-control-aB3dE9.tmpx",
            "index.md.naive-control-aB3dE9.tmp",
            ".index.md.naive-control-aB-dE9.tmp",
        ] {
            assert!(!is_temporary_file_name(other), "{other}");
        }
    }

    #[test]
    fn output_paths_are_checked_with_a_reason() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("file.txt");
        std::fs::write(&file, b"").unwrap();
        let missing = dir.path().join("missing");

        let message = |r: Result<(), ConfigError>| r.unwrap_err().to_string();
        assert!(check_output_dir(&FOLDER, &missing).is_ok());
        assert!(check_output_dir(&FOLDER, dir.path()).is_ok());
        assert!(message(check_output_dir(&FOLDER, &file)).contains("is a file, not a folder"));
        let deep = message(check_output_dir(&FOLDER, &missing.join("report")));
        assert!(
            deep.starts_with("output folder ") && deep.contains("does not exist"),
            "{deep}"
        );
        assert!(message(check_output_dir(&FOLDER, Path::new("."))).contains("name the folder"));
        assert!(message(check_output_dir(&FOLDER, &file.join("x"))).contains("not a folder"));

        assert!(check_output_file(&SVG, &file).is_ok());
        assert!(check_output_file(&SVG, &missing).is_ok());
        let svg = message(check_output_file(&SVG, &missing.join("x.svg")));
        assert!(
            svg.starts_with("svg ") && svg.contains("does not exist"),
            "{svg}"
        );
        assert!(message(check_output_file(&SVG, dir.path())).contains("is a folder"));
        assert!(message(check_output_file(&SVG, &file.join(""))).contains("names a folder"));
        assert!(!missing.exists());
    }

    #[cfg(unix)]
    #[test]
    fn an_output_folder_given_as_a_link_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real");
        std::fs::create_dir(&real).unwrap();
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        for given in [link.clone(), link.join(""), link.join(".")] {
            let err = check_output_dir(&FOLDER, &given).unwrap_err().to_string();
            assert!(err.contains("symbolic link"), "{given:?}: {err}");
        }
    }
}
