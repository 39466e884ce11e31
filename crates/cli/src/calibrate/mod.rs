//! `pfric calibrate` (its arguments and orchestration in `crate::cmd::calibrate`):
//! fits case keys to measurements (docs/calibrate.md).
//!
//! - [`fit_file`]: FIT.toml's key registry, validated into a [`fit_file::Fit`];
//! - [`store`]: the runs, keyed by their inputs' hash, run through the sweep runner;
//! - [`objective`]: residuals of summary, trace and relation targets;
//! - [`optimise`]: argmin's Nelder-Mead or particle swarm over the runs;
//! - [`identify`]: the Gauss-Newton Hessian at the optimum, deviations, correlations,
//!   the parameters the targets do not pin;
//! - [`output`]: calibration.json, the calibrated case, the objective's history picture.

pub mod fit_file;
pub mod identify;
pub mod objective;
pub mod optimise;
pub mod output;
pub mod store;
