//! Output files: every file pfric writes is created here, so that a write
//! failure names its file and so that the tests can make writes fail.
//!
//! **Fault injection (for the tests).** With the environment variable
//! `PFRIC_FAIL_WRITES="NAME:BYTES"` set, writes to files called `NAME`
//! (the file name, not the path; temporary files count under the name of
//! the file they become) fail with "No space left on device" once this
//! process has written `BYTES` bytes to files of that name: a disk that
//! fills up at a chosen point, on any machine, without root or a tmpfs.
//! Without the variable nothing changes. It is read once per process.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

use crate::error::SweepError;

/// The environment variable of the fault injection.
pub const FAIL_WRITES_ENV: &str = "PFRIC_FAIL_WRITES";

struct Fault {
    name: String,
    limit: u64,
    written: AtomicU64,
}

fn fault() -> Option<&'static Fault> {
    static FAULT: OnceLock<Option<Fault>> = OnceLock::new();
    FAULT
        .get_or_init(|| {
            let spec = std::env::var(FAIL_WRITES_ENV).ok()?;
            let (name, bytes) = spec.rsplit_once(':')?;
            let limit = bytes.trim().parse().ok()?;
            Some(Fault { name: name.to_string(), limit, written: AtomicU64::new(0) })
        })
        .as_ref()
}

/// A file being written, failing as a full disk would under
/// [`FAIL_WRITES_ENV`].
pub struct OutputFile {
    file: std::fs::File,
    fault: Option<&'static Fault>,
}

impl OutputFile {
    fn new(file: std::fs::File, name: &Path) -> OutputFile {
        let name = name.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        OutputFile { file, fault: fault().filter(|f| f.name == name) }
    }

    /// Creates (or truncates) `path`; `as_name` is the file whose bytes these
    /// are (itself, or the file a temporary one will be renamed to).
    pub fn create(path: &Path, as_name: &Path) -> std::io::Result<OutputFile> {
        std::fs::File::create(path).map(|f| OutputFile::new(f, as_name))
    }

    /// Opens an existing `path` for appending.
    pub fn append(path: &Path) -> std::io::Result<OutputFile> {
        std::fs::OpenOptions::new().append(true).open(path).map(|f| OutputFile::new(f, path))
    }

    /// Flushes the file's data to the disk.
    pub fn sync(&self) -> std::io::Result<()> {
        self.file.sync_data()
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if let Some(f) = self.fault {
            let before = f.written.fetch_add(buf.len() as u64, Ordering::SeqCst);
            if before + buf.len() as u64 > f.limit {
                // Write what still fits, as a filling disk does, then fail.
                let room = f.limit.saturating_sub(before) as usize;
                if room > 0 {
                    self.file.write_all(&buf[..room])?;
                }
                f.written.store(f.limit, Ordering::SeqCst);
                return Err(std::io::Error::from_raw_os_error(28));
            }
        }
        self.file.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

/// The temporary file beside `path` that [`write_atomic`] renames into place.
pub fn temporary_of(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Writes `bytes` to `path` through a temporary file and a rename, so a kill
/// or a full disk leaves the old file or the new one, never half of either
/// (the temporary file is removed when the write fails).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    let tmp = temporary_of(path);
    let written = OutputFile::create(&tmp, path).and_then(|mut f| {
        f.write_all(bytes)?;
        f.flush()?;
        f.sync()
    });
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(SweepError::Io { path: path.to_path_buf(), source: e });
    }
    std::fs::rename(&tmp, path).map_err(SweepError::io(path))
}

/// Writes `bytes` to a new `path` (no rename: for files inside a folder
/// that is itself renamed into place when complete). The error names the file.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    OutputFile::create(path, path)
        .and_then(|mut f| {
            f.write_all(bytes)?;
            f.flush()
        })
        .map_err(SweepError::io(path))
}
