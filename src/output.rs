//! Atomic file output: write to a temporary file in the destination's directory, then rename.
//!
//! An output path that is a symbolic link is written *through*: the file it points to is
//! replaced (atomically, in its own directory) and the link stays a link. A link that points
//! nowhere is refused.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::Error;

/// The file a write to `path` replaces: `path` itself, or the target of the symbolic link
/// it is.
fn resolve(path: &Path) -> Result<PathBuf, Error> {
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => {
            std::fs::canonicalize(path).map_err(|e| Error::Write {
                path: path.to_path_buf(),
                message: format!("is a symbolic link to nowhere ({})", e.kind()),
            })
        }
        _ => Ok(path.to_path_buf()),
    }
}

/// The directory `path` will be written in, after checking that it exists and that `path` is
/// not itself a directory.
fn check_destination(path: &Path) -> Result<PathBuf, Error> {
    let fail = |message: String| Error::Write {
        path: path.to_path_buf(),
        message,
    };
    let target = resolve(path)?;
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if path.is_dir() {
        return Err(fail("is a directory".into()));
    }
    if !dir.is_dir() {
        return Err(fail(format!("directory {} does not exist", dir.display())));
    }
    Ok(dir)
}

/// Writes `bytes` to `path` atomically: a reader sees either the old file or the whole new
/// one, and a failure leaves no partial file behind.
///
/// # Errors
/// [`Error::Write`] when the directory does not exist or is not writable.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let mut file = StreamedFile::create(path)?;
    file.write_all(bytes).map_err(|e| write_error(path, &e))?;
    file.commit()
}

fn write_error(path: &Path, e: &std::io::Error) -> Error {
    Error::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// A file written as it is produced: the bytes go to a temporary file in the destination's
/// directory, which [`StreamedFile::commit`] renames over the destination. Dropped without a
/// commit (an error part way), the temporary file is removed and the destination is left as
/// it was, so a reader never sees a half-written file.
#[derive(Debug)]
pub struct StreamedFile {
    path: PathBuf,
    target: PathBuf,
    tmp: std::io::BufWriter<tempfile::NamedTempFile>,
}

impl StreamedFile {
    /// Opens the temporary file for `path` (a symbolic link is written through, as by
    /// [`write_atomic`]).
    ///
    /// # Errors
    /// [`Error::Write`] when the directory does not exist or is not writable.
    pub fn create(path: &Path) -> Result<Self, Error> {
        let (tmp, target) = temporary_for(path)?;
        Ok(Self {
            path: path.to_path_buf(),
            target,
            tmp: std::io::BufWriter::with_capacity(1 << 16, tmp),
        })
    }

    /// Flushes the file to disk and renames it over the destination.
    ///
    /// # Errors
    /// [`Error::Write`] when writing, syncing or renaming fails (the destination is then
    /// unchanged and the temporary file removed).
    pub fn commit(self) -> Result<(), Error> {
        let path = self.path;
        let tmp = self
            .tmp
            .into_inner()
            .map_err(|e| write_error(&path, e.error()))?;
        tmp.as_file()
            .sync_all()
            .map_err(|e| write_error(&path, &e))?;
        tmp.persist(&self.target)
            .map_err(|e| write_error(&path, &e.error))?;
        Ok(())
    }
}

impl Write for StreamedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.tmp.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.tmp.write_all(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.tmp.flush()
    }
}

/// A temporary file beside the file that a write to `path` replaces, with that file's
/// permissions (or those of an ordinary new file), and the path it is to be renamed to.
fn temporary_for(path: &Path) -> Result<(tempfile::NamedTempFile, PathBuf), Error> {
    let fail = |message: String| Error::Write {
        path: path.to_path_buf(),
        message,
    };
    let dir = check_destination(path)?;
    let target = resolve(path)?;
    let tmp = tempfile::Builder::new()
        .prefix(".grasp-")
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(|e| {
            fail(format!(
                "cannot create a file in {}: {}",
                dir.display(),
                e.kind()
            ))
        })?;
    // A temporary file is private (0600); give the result the permissions of the file it
    // replaces, or those of an ordinary new file.
    let permissions = match std::fs::metadata(&target) {
        Ok(meta) => meta.permissions(),
        Err(_) => default_permissions(tmp.as_file())?,
    };
    tmp.as_file()
        .set_permissions(permissions)
        .map_err(|e| fail(e.to_string()))?;
    Ok((tmp, target))
}

/// Permissions of an ordinary new file: `rw-r--r--` on Unix, the temporary's elsewhere.
fn default_permissions(file: &std::fs::File) -> Result<std::fs::Permissions, Error> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = file;
        Ok(std::fs::Permissions::from_mode(0o644))
    }
    #[cfg(not(unix))]
    {
        file.metadata()
            .map(|m| m.permissions())
            .map_err(|e| Error::Write {
                path: PathBuf::new(),
                message: e.to_string(),
            })
    }
}

/// Several outputs computed in full before any is written, then written one by one.
#[derive(Debug, Default)]
pub struct Outputs {
    files: Vec<(PathBuf, Vec<u8>)>,
}

impl Outputs {
    /// Queues a file.
    pub fn add(&mut self, path: &Path, bytes: Vec<u8>) {
        self.files.push((path.to_path_buf(), bytes));
    }

    /// Checks every queued destination (as [`Outputs::write_all`] does first), so that a
    /// caller streaming another output can refuse before it starts.
    ///
    /// # Errors
    /// The first [`Error::Write`].
    pub fn check_all(&self) -> Result<(), Error> {
        for (path, _) in &self.files {
            check_destination(path)?;
        }
        Ok(())
    }

    /// Writes every queued file atomically, in order, after checking every destination, so
    /// that one bad destination does not leave the others written.
    ///
    /// # Errors
    /// The first [`Error::Write`].
    pub fn write_all(self) -> Result<(), Error> {
        self.check_all()?;
        for (path, bytes) in &self.files {
            write_atomic(path, bytes)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_destination_stops_every_write() {
        let dir = std::env::temp_dir().join(format!("grasp-output-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("a.txt");
        let mut out = Outputs::default();
        out.add(&good, b"a".to_vec());
        out.add(&dir.join("missing/b.txt"), b"b".to_vec());
        assert!(matches!(out.write_all(), Err(Error::Write { .. })));
        assert!(!good.exists());
        write_atomic(&good, b"whole").unwrap();
        assert_eq!(std::fs::read(&good).unwrap(), b"whole");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .collect();
        assert_eq!(names.len(), 1, "no temporary file is left");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_streamed_file_replaces_the_destination_only_when_committed() {
        let dir = std::env::temp_dir().join(format!("grasp-output-stream-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("atlas.json");
        std::fs::write(&path, b"old").unwrap();
        // Abandoned part way (as when the JSON writer refuses a value): the old file stays
        // whole and no temporary file is left.
        let mut file = StreamedFile::create(&path).unwrap();
        file.write_all(b"{\n  \"half\": ").unwrap();
        drop(file);
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        // Written in many pieces and committed: the whole new text, nothing else beside it.
        let mut file = StreamedFile::create(&path).unwrap();
        for k in 0..10_000 {
            write!(file, "{k},").unwrap();
        }
        file.commit().unwrap();
        let text = String::from_utf8(std::fs::read(&path).unwrap()).unwrap();
        assert!(text.starts_with("0,1,2,") && text.ends_with("9998,9999,"));
        assert_eq!(text.split(',').count(), 10_001);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_is_written_through_and_stays_a_link() {
        let dir = std::env::temp_dir().join(format!("grasp-output-link-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("real.svg");
        std::fs::write(&target, b"old").unwrap();
        let link = dir.join("link.svg");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        let dangling = dir.join("dangling.svg");
        std::os::unix::fs::symlink(dir.join("nowhere/x.svg"), &dangling).unwrap();
        assert!(matches!(
            write_atomic(&dangling, b"x"),
            Err(Error::Write { .. })
        ));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
