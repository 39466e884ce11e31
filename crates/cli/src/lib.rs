//! The `pfric` tool as a library: the case-key registry, the case reading,
//! the runs and their output files, which the `pfric` binary (src/main.rs)
//! and the Python package (crates/python) share, so both read a case, name
//! a bad key and write summary.json the same way.

pub mod compliance_io;
pub mod cycle;
pub mod cycle_case;
pub mod cycle_output;
pub mod film;
pub mod input;
pub mod keys;
pub mod oil;
pub mod plot;
#[cfg(test)]
mod reader_props;
pub mod report;
pub mod slurm;
pub mod sweep;
pub mod sweep_plot;
pub mod vtk;
