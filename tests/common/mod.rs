//! Shared test support for the pfric integration tests.
//!
//! The integration binary (`tests/tests.rs`) declares `mod common;`; an area's
//! module takes what it needs with `use crate::common::...`:
//! - [`film_cases`]: the film files of the VALIDATION.md cases, run through
//!   `pfric film --json` (film_validation, film_reference_table, ...);
//! - [`sweep_grid`]: the binary, the shipped case, its coarse rigid variant and
//!   small sweep grids (the sweep, cluster, Slurm and hostile-input areas).
//!
//! The reference solutions the film tests compare with are the
//! `pfric-references` crate (crates/references, a dev-dependency): one
//! module per reference problem, self-tested once, in that crate.
#![allow(dead_code)]

pub mod film_cases;
pub mod sweep_grid;
