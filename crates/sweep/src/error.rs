//! Typed errors of the sweep crate.

use std::path::PathBuf;

/// A grid file that cannot be read, parsed or expanded, or whose runs do not
/// validate. Every message names the grid file.
#[derive(Debug, thiserror::Error)]
pub enum GridError {
    /// The file could not be read.
    #[error("cannot read grid file {file}: {source}")]
    Read {
        /// The grid file.
        file: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Not TOML, or not the grid-file layout (unknown or missing keys).
    #[error("{file}: {message} (grid files are described in docs/sweep.md)")]
    Syntax {
        /// The grid file.
        file: PathBuf,
        /// The TOML parser's message.
        message: String,
    },
    /// A well-formed file whose content is wrong: an empty axis, a key
    /// given twice, a range that cannot be spaced, too many runs.
    #[error("{file}: {message}")]
    Invalid {
        /// The grid file.
        file: PathBuf,
        /// What is wrong, naming the key.
        message: String,
    },
    /// Runs that the case validator rejects (unknown key, value out of range).
    #[error("{file}: {count} of {total} runs are invalid; {first}")]
    Runs {
        /// The grid file.
        file: PathBuf,
        /// How many runs failed validation.
        count: usize,
        /// How many runs the grid has.
        total: usize,
        /// The first few failures, one per line after the first.
        first: String,
    },
}

/// A sweep that cannot be run, resumed or merged.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file of the output folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// `sweep.csv` or `sweep.json` is not what this sweep would write.
    #[error("{path}: {message}")]
    Store {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Output folders that do not belong together (another grid file, another
    /// base case, shards of another split).
    #[error("{message}")]
    Mismatch {
        /// Which folders and what differs.
        message: String,
    },
    /// Another pfric holds the folder's `sweep.lock`.
    #[error("{path}: {message}")]
    Locked {
        /// The lock file.
        path: PathBuf,
        /// Who holds it and what to do.
        message: String,
    },
    /// A bad `--shard`, `--jobs` or other request.
    #[error("{0}")]
    Request(String),
    /// The worker pool could not be built.
    #[error("cannot start the worker pool: {0}")]
    Pool(String),
}

impl SweepError {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> SweepError {
        let path = path.into();
        move |source| SweepError::Io { path, source }
    }
}
