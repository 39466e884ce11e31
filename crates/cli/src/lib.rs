//! The `pfric` tool as a library: the case-key registry, the case reading,
//! the runs and their output files, which the `pfric` binary (src/main.rs)
//! and the Python package (crates/python) share, so both read a case, name
//! a bad key and write summary.json the same way.

// Public: what the binary (src/main.rs) and crates/python use.
pub mod calibrate;
pub mod case;
pub mod cmd;
pub mod output;
pub mod plot;

// The crate's own.
mod io;

/// Exit code of a command that finished but whose runs partly failed
/// (`pfric sweep` without `--allow-failed-runs`).
pub const EXIT_RUNS_FAILED: u8 = 1;
/// Exit code of an error: bad input or arguments, a failed cycle, a file
/// that cannot be read or written, a refused or locked folder.
pub const EXIT_ERROR: u8 = 2;

/// An outcome that is not an error but exits non-zero: its message goes to
/// stderr as it is, and the process exits with `code`.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Exit {
    /// The exit code.
    pub code: u8,
    /// What to say.
    pub message: String,
}
