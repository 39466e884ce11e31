//! The integration tests of pfric: one test binary (`integration`, registered
//! in crates/cli/Cargo.toml), a module per area, so the shared support in
//! `common/` and the production crates are compiled and linked once.
//!
//! Where a new test goes: in the module of its area, below; a new area (a new
//! command, say) gets a file `tests/<area>.rs` and a `mod <area>;` line here.
//! Shared helpers go in `common/` (the binary, the shipped case and sweep
//! grids in `common/sweep_grid.rs`, film files in `common/film_cases.rs`,
//! and the reference solutions in the `pfric-references` crate,
//! crates/references), fixtures in `fixtures/`.
//!
//! Run one area with its module path as the filter:
//! `cargo test --release -p pfric-cli --test integration -- film_cli::`.
//! Tests that need what a plain run lacks are `#[ignore]`d with the reason:
//! the Slurm area (`.ci/run` starts a Slurm and runs
//! `--test integration -- --ignored slurm_cli::`) and the slow thesis trends
//! (`-- --ignored thesis_trends::`).

mod common;

// `pfric film`: the command, the film solver against references and balances.
mod film_cli;
mod film_conservation;
mod film_reference_table;
mod film_validation;
mod groove_cavitation;

// `pfric oil`.
mod oil_cli;

// `pfric cycle`: the command and its output files.
mod cycle_cli;
mod outputs_cli;

// Bad input of every reader, and what a run must never do with it.
mod hostile_values;

// `pfric sweep`: local, sharded, on a cluster without and with Slurm.
mod cluster_cli;
mod slurm_cli;
mod sweep_cli;

// `pfric calibrate`.
mod calibrate_cli;

// `pfric report` and the thesis's trends.
mod thesis_report;
mod thesis_trends;
