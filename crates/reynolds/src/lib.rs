//! # pfric-reynolds: the averaged Reynolds equation
//!
//! Film solver for a lubricated gap between a sliding lower surface and a
//! stationary upper one, with Patir-Cheng flow factors, homogenised waviness
//! and four cavitation treatments. See [`solver`] for the discretisation.

pub mod error;
pub mod film_model;
pub mod flow_factors;
pub mod grid;
// The film solver's sparse kernels: public only so that benches/film.rs can time
// them apart from the solver; not part of the crate's interface.
#[doc(hidden)]
pub mod multifrontal;
pub mod solver;
#[doc(hidden)]
pub mod sparse;
pub mod waviness;

pub use error::FilmError;
pub use film_model::{FilmModel, LocalFilm, Smooth};
pub use grid::Grid;
pub use solver::{
    Cavitation, CoupledError, CoupledOptions, CoupledOutcome, EdgeFlows, ElasticFoundation, FilmProblem, FilmSolver, FilmSummary, NodeField, SolveStats, SolverCounters, SolverOptions,
    Start, Storage,
};
pub use sparse::LuKernel;
