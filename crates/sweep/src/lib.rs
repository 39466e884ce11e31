//! # pfric-sweep: parameter sweeps over engine cases
//!
//! What a designer runs to decide which change buys the most: many cycles
//! over a grid of case parameters, fanned out across cores and condensed
//! into the sensitivity table of the thesis's Fig. 4.39.
//!
//! The crate knows no physics and no case keys. The caller supplies
//! a [`CaseKeys`] validator (base values, a check of each run's overrides)
//! and a [`Runner`] (one run's figures or its error message); the crate
//! does the rest:
//!
//! - [`Grid`]: grid files (docs/sweep.md) with one-at-a-time, full-factorial
//!   or explicit-point designs; list or `from`/`to`/`steps` axes (linear or
//!   log), percent-of-base axes; [`Grid::plan`] validates every run before
//!   any starts.
//! - [`Shard`]: deterministic slices of the runs (`--shard K/N`).
//! - [`run`]: the rayon fan-out, `sweep.csv` appended and flushed per
//!   finished run, `--resume`, progress through an [`Observer`].
//! - [`merge`]: joins shard folders, checking their grid hashes.
//! - [`shard_progress`]: a shard's runs done, failed and missing, from its store.
//! - [`sensitivity`]: the ranked one-at-a-time table (`sensitivity.csv`,
//!   `sensitivity.md`).

mod error;
mod exec;
mod files;
mod grid;
mod lock;
mod progress;
mod sensitivity;
mod store;

pub use error::{GridError, SweepError};
pub use exec::{merge, run, Figure, Figures, Observer, Options, Quiet, Report, Runner, Status};
pub use files::{temporary_of, write_atomic, write_file, OutputFile, FAIL_WRITES_ENV};
pub use grid::{flatten, value_text, Axis, CaseKeys, Design, Grid, Plan, RunSpec, Shard, Spacing, DEFAULT_MAX_RUNS};
pub use lock::{Lock, LOCK_FILE};
pub use progress::{shard_progress, ShardProgress};
pub use sensitivity::{sensitivity, AxisEffect, Measure, Point, Sensitivity, Step};
pub use store::{
    hash_bytes, hash_file, Completion, InputFile, Manifest, ManifestAxis, ManifestRun, Table, COMPLETE_FILE,
    STATUS_FAILED, STATUS_OK,
};
