//! Reading the files a user names (study files, `--config` files, `merge` parts, manifests):
//! one way for all of them, because every one is untrusted.
//!
//! A path is opened once, and only a regular file is read: a folder, a FIFO, a device or a
//! socket is refused by its kind before anything is read (a FIFO would block, `/dev/zero` never
//! ends). The file is opened without blocking (a FIFO swapped in after the first look still
//! cannot stall the open) and checked again on the open handle. Whatever size the file reports
//! (a file in `/proc` reports 0, a growing file grows), at most `limit + 1` bytes are read, and
//! one byte beyond the limit refuses the file.

use crate::error::{ConfigError, Field};
use std::fs::{File, FileType};
use std::io::{self, Read, Seek};
use std::path::Path;

/// What kind of thing a file type names, as messages say it ("a FIFO (named pipe)").
pub fn kind_of(file_type: FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if file_type.is_char_device() {
            return "a character device";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    if file_type.is_dir() {
        "a folder"
    } else if file_type.is_symlink() {
        "a symbolic link"
    } else if file_type.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

/// A regular file opened for reading, which fails a read once more than its limit of bytes has
/// been read from it (so a consumer that streams it is bounded too).
#[derive(Debug)]
pub struct InputFile {
    file: File,
    limit: u64,
    read: u64,
    reported: u64,
}

/// The reason given for a file longer than `limit` bytes.
fn too_long(limit: u64) -> String {
    format!("it holds more than the limit of {limit} bytes")
}

impl InputFile {
    /// Open `path` for reading at most `limit` bytes: refused, naming `what` and the path, if it
    /// is not a regular file (a symbolic link to one is followed) or reports more than `limit`
    /// bytes.
    pub fn open(what: &Field, path: &Path, limit: u64) -> Result<InputFile, ConfigError> {
        let refuse = |reason: String| ConfigError::Unreadable {
            what: what.clone(),
            path: path.display().to_string(),
            reason,
        };
        let not_regular = |file_type: FileType| {
            refuse(format!("it is {}, not a regular file", kind_of(file_type)))
        };
        // A first look by path, so that a device is refused without being opened at all.
        let before = std::fs::metadata(path).map_err(|e| refuse(e.to_string()))?;
        if !before.is_file() {
            return Err(not_regular(before.file_type()));
        }
        let file = open_without_blocking(path).map_err(|e| refuse(e.to_string()))?;
        let opened = file.metadata().map_err(|e| refuse(e.to_string()))?;
        if !opened.is_file() {
            return Err(not_regular(opened.file_type()));
        }
        if opened.len() > limit {
            return Err(refuse(format!(
                "{} bytes is more than the limit of {limit}",
                opened.len()
            )));
        }
        Ok(InputFile {
            file,
            limit,
            read: 0,
            reported: opened.len(),
        })
    }

    /// The size the file reported when it was opened: a hint only (see the module
    /// documentation), by which a file known to be too long is refused without reading it.
    pub fn reported_len(&self) -> u64 {
        self.reported
    }

    /// Go back to the start of the file, to read it through again (the limit counts afresh).
    pub fn rewind(&mut self) -> io::Result<()> {
        self.file.rewind()?;
        self.read = 0;
        Ok(())
    }
}

#[cfg(unix)]
fn open_without_blocking(path: &Path) -> io::Result<File> {
    use rustix::fs::{open, Mode, OFlags};
    let fd = open(
        path,
        OFlags::RDONLY | OFlags::NONBLOCK | OFlags::NOCTTY | OFlags::CLOEXEC,
        Mode::empty(),
    )?;
    Ok(File::from(fd))
}

#[cfg(not(unix))]
fn open_without_blocking(path: &Path) -> io::Result<File> {
    File::open(path)
}

impl Read for InputFile {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if self.read > self.limit {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                too_long(self.limit),
            ));
        }
        // One byte more than the limit may be read: that byte is how a longer file shows.
        let room = (self.limit - self.read + 1).min(buf.len() as u64) as usize;
        let n = self.file.read(&mut buf[..room])?;
        self.read += n as u64;
        if self.read > self.limit {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                too_long(self.limit),
            ));
        }
        Ok(n)
    }
}

/// Read the regular file at `path` whole, at most `limit` bytes (see the module documentation);
/// a refusal names `what` and the path.
pub fn read_bytes(what: &Field, path: &Path, limit: u64) -> Result<Vec<u8>, ConfigError> {
    let mut file = InputFile::open(what, path, limit)?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes)
        .map_err(|e| ConfigError::Unreadable {
            what: what.clone(),
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
    Ok(bytes)
}

/// [`read_bytes`] for a text file: refused unless it is UTF-8.
pub fn read_text(what: &Field, path: &Path, limit: u64) -> Result<String, ConfigError> {
    String::from_utf8(read_bytes(what, path, limit)?).map_err(|e| ConfigError::Unreadable {
        what: what.clone(),
        path: path.display().to_string(),
        reason: format!(
            "it is not UTF-8 text (byte {})",
            e.utf8_error().valid_up_to() + 1
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Role, Setting};

    const STUDY_FILE: Field = Field::Role(Role::StudyFile);
    const MERGE_PART: Field = Field::Role(Role::MergePart);

    fn reason(result: Result<impl std::fmt::Debug, ConfigError>) -> String {
        result.unwrap_err().to_string()
    }

    #[test]
    fn a_regular_file_is_read_up_to_its_limit_and_refused_beyond_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.toml");
        std::fs::write(&path, b"12345").unwrap();
        assert_eq!(read_bytes(&STUDY_FILE, &path, 5).unwrap(), b"12345");
        let refused = reason(read_bytes(&STUDY_FILE, &path, 4));
        assert!(
            refused.contains("5 bytes is more than the limit of 4"),
            "{refused}"
        );
        assert!(refused.starts_with("cannot read study file ") && refused.contains("a.toml"));
    }

    #[test]
    fn a_file_reporting_a_wrong_size_is_still_capped() {
        // /proc files report 0 bytes and hold more.
        let path = Path::new("/proc/self/status");
        if !path.exists() {
            eprintln!("skipped: no /proc/self/status here");
            return;
        }
        assert_eq!(std::fs::metadata(path).unwrap().len(), 0);
        let refused = reason(read_bytes(&Setting::ConfigFile.into(), path, 8));
        assert!(
            refused.contains("more than the limit of 8 bytes"),
            "{refused}"
        );
    }

    #[test]
    fn a_folder_is_refused_by_its_kind() {
        let dir = tempfile::tempdir().unwrap();
        let refused = reason(read_bytes(&MERGE_PART, dir.path(), 10));
        assert!(
            refused.contains("it is a folder, not a regular file"),
            "{refused}"
        );
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_fifos_are_refused_without_reading_or_blocking() {
        let started = std::time::Instant::now();
        let refused = reason(read_bytes(&STUDY_FILE, Path::new("/dev/zero"), 1 << 20));
        assert!(
            refused.contains("it is a character device, not a regular file"),
            "{refused}"
        );
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        rustix::fs::mkfifoat(
            rustix::fs::CWD,
            &fifo,
            rustix::fs::Mode::from_raw_mode(0o600),
        )
        .unwrap();
        let refused = reason(read_bytes(&STUDY_FILE, &fifo, 1 << 20));
        assert!(
            refused.contains("it is a FIFO (named pipe), not a regular file"),
            "{refused}"
        );
        assert!(started.elapsed() < std::time::Duration::from_secs(5));
    }

    #[test]
    fn text_must_be_utf8_and_a_stream_is_capped_too() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        std::fs::write(&path, b"ab\xffcd").unwrap();
        assert!(reason(read_text(&STUDY_FILE, &path, 100)).contains("not UTF-8 text (byte 3)"));
        let mut file = InputFile::open(&MERGE_PART, &path, 100).unwrap();
        let mut all = Vec::new();
        file.read_to_end(&mut all).unwrap();
        assert_eq!(all, b"ab\xffcd");
        file.rewind().unwrap();
        let mut again = Vec::new();
        file.read_to_end(&mut again).unwrap();
        assert_eq!(again, all);
    }
}
