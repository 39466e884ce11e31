//! The subcommands, one file each: their arguments (clap) and the
//! orchestration of a command (read and validate the input once, hand the
//! library objects over, write the outputs, say what was written);
//! `src/main.rs` only dispatches to them.

pub mod calibrate;
pub mod cycle;
pub mod film;
pub mod oil;
pub mod report;
pub(crate) mod slurm;
pub mod sweep;
