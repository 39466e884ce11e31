//! What a film solve is asked, and the check that it fits the solver's grid.
//!
//! A [`FilmProblem`] gives, per node or once for the film, the nominal gap `h`,
//! the viscosity `mu`, the sliding speed `U` of the lower surface, the storage
//! term (quasi-steady squeeze `d h / dt` or one implicit step of
//! `d(theta h_T)/dt`), the edge and cavitation pressures and the oil supply;
//! the [`SolverOptions`] choose the cavitation treatment and the tolerance.
//! `validate` rejects a problem whose fields do not match the grid or are out
//! of range before anything is assembled, so the later phases can assume
//! finite, consistent input.

use super::FilmSolver;
use crate::film_model::{FilmModel, LocalFilm};
use crate::sparse::LuKernel;
use crate::FilmError;

/// How the film treats sub-cavitation pressures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Cavitation {
    /// No cavitation: pressures below `p_cav` are kept (Sommerfeld).
    None,
    /// Solve without cavitation, then clip pressures below `p_cav`.
    HalfSommerfeld,
    /// Reynolds (Swift-Stieber) condition as a complementarity problem.
    Reynolds,
    /// Mass-conserving Jakobsson-Floberg-Olsson / Elrod-Adams model.
    #[default]
    Jfo,
}

impl Cavitation {
    /// The name used in film files.
    pub fn name(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::HalfSommerfeld => "half-sommerfeld",
            Self::Reynolds => "reynolds",
            Self::Jfo => "jfo",
        }
    }
}

/// A value given either once for the whole film or per node.
#[derive(Clone, Copy, Debug)]
pub enum NodeField<'a> {
    /// The same value at every node.
    Uniform(f64),
    /// One value per node, in grid order (`ny` rows of `nx`).
    PerNode(&'a [f64]),
}

impl NodeField<'_> {
    #[inline]
    pub(super) fn at(&self, k: usize) -> f64 {
        match self {
            Self::Uniform(v) => *v,
            Self::PerNode(v) => v[k],
        }
    }

    fn check(&self, field: &'static str, n: usize, positive: bool) -> Result<(), FilmError> {
        let ok = |v: f64| v.is_finite() && (!positive || v > 0.0);
        match self {
            Self::Uniform(v) if !ok(*v) => Err(FilmError::invalid(
                field,
                format!("{v}; must be finite{}", if positive { " and positive" } else { "" }),
            )),
            Self::PerNode(v) if v.len() != n => {
                Err(FilmError::invalid(field, format!("{} values for {n} nodes", v.len())))
            }
            Self::PerNode(v) => match v.iter().position(|&x| !ok(x)) {
                Some(k) => Err(FilmError::invalid(
                    field,
                    format!("node {k} has {}; must be finite{}", v[k], if positive { " and positive" } else { "" }),
                )),
                None => Ok(()),
            },
            _ => Ok(()),
        }
    }
}

/// How the oil stored in the gap changes in time.
///
/// The storage of a control volume is `d(theta h_T)/dt` per unit area
/// (`h_T` the film model's `volume_height`). [`Storage::Transient`] keeps the
/// oil count exactly; the quasi-steady [`Storage::Squeeze`] does not where a
/// ruptured zone closes (see there).
#[derive(Clone, Copy, Debug)]
pub enum Storage<'a> {
    /// Quasi-steady squeeze with the nominal gap rate dh/dt in m/s
    /// (positive = surfaces separating): `theta (dh_T/dh) dh/dt` where the gap
    /// opens and `(dh_T/dh) dh/dt` where it closes. Right for a full film;
    /// where a ruptured zone closes it expels oil at the full-film rate,
    /// more than the zone holds (`theta dh/dt` there can admit no solution
    /// with a frozen film fraction), so a closing, partly filled film gains
    /// oil from nowhere: use [`Storage::Transient`], or
    /// [`FilmSolver::solve_instant`] for a single film.
    Squeeze(NodeField<'a>),
    /// One implicit step of the transient JFO film over `dt` (s) from the
    /// film fraction `theta_0` and mean gap `h_T0` of the previous step
    /// ([`FilmSolver::oil_state`] of the previous solve):
    ///
    /// ```text
    /// d(theta h_T)/dt = theta (dh_T/dh) hdot + h_T0 (theta - theta_0) / dt
    /// hdot            = rate + (h - reference_gap) / dt
    /// ```
    ///
    /// The first term is the squeeze at the instantaneous gap rate `rate`
    /// (plus, with a reference gap, the rate of the part of the gap the
    /// problem itself moves, e.g. an elastic deformation solved with the
    /// film); the second carries the oil content, so a closing, ruptured
    /// zone fills up instead of expelling oil it does not hold. Over a step
    /// with `h_T(t) - h_T0 = dt (dh_T/dh) hdot` the oil gained equals
    /// `theta h_T - theta_0 h_T0` exactly.
    Transient {
        /// Step, s (> 0).
        dt: f64,
        /// Gap rate at the end of the step, m/s.
        rate: NodeField<'a>,
        /// Film fraction per node at the start of the step.
        previous_fraction: &'a [f64],
        /// Mean gap `volume_height` per node at the start of the step, m.
        previous_volume: &'a [f64],
        /// Gap per node the problem's own gap change is measured from, m.
        reference_gap: Option<&'a [f64]>,
    },
}

impl Storage<'_> {
    /// Storage of node `k` per unit area as `theta_coef * theta + constant`,
    /// m/s, for the local film `film` at gap `gap`.
    #[inline]
    pub(super) fn coefficients(&self, k: usize, film: &LocalFilm, gap: f64) -> (f64, f64) {
        match *self {
            Storage::Squeeze(rate) => {
                let v = film.volume_rate_per_gap * rate.at(k);
                if v > 0.0 {
                    (v, 0.0)
                } else {
                    (0.0, v)
                }
            }
            Storage::Transient { dt, rate, previous_fraction, previous_volume, reference_gap } => {
                let hdot = rate.at(k) + reference_gap.map_or(0.0, |r| (gap - r[k]) / dt);
                let h0 = previous_volume[k] / dt;
                (film.volume_rate_per_gap * hdot + h0, -h0 * previous_fraction[k])
            }
        }
    }

    /// The part of `theta_coef` that only carries the film fraction in time
    /// (not a flux): left out of the row scales.
    #[inline]
    pub(super) fn content_coefficient(&self, k: usize) -> f64 {
        match *self {
            Storage::Squeeze(_) => 0.0,
            Storage::Transient { dt, previous_volume, .. } => previous_volume[k] / dt,
        }
    }
}

/// One film problem on the solver's grid. SI units throughout.
#[derive(Clone, Copy)]
pub struct FilmProblem<'a> {
    /// Nominal gap per node, m.
    pub gap: &'a [f64],
    /// Dynamic viscosity, Pa s.
    pub viscosity: NodeField<'a>,
    /// Velocity of the lower surface along +x, m/s (upper surface fixed).
    pub speed: f64,
    /// Squeeze or transient storage term.
    pub storage: Storage<'a>,
    /// Pressure on the non-periodic edges, Pa.
    pub boundary_pressure: f64,
    /// Cavitation pressure, Pa (at most the boundary pressure).
    pub cavitation_pressure: f64,
    /// Oil layer carried by the sliding surface, m; `None` = fully flooded.
    pub supply: Option<f64>,
    /// Roughness / waviness model of the gap.
    pub model: &'a dyn FilmModel,
}

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverOptions {
    /// Cavitation treatment.
    pub cavitation: Cavitation,
    /// Convergence tolerance on the scaled mass residual (fraction of a
    /// node's pressure-flow coefficient times the pressure scale) and on the
    /// Fischer-Burmeister residual.
    pub tolerance: f64,
    /// Newton iteration limit per solve.
    pub max_iterations: usize,
    /// Sparse LU kernel.
    pub kernel: LuKernel,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self { cavitation: Cavitation::Jfo, tolerance: 1e-10, max_iterations: 60, kernel: LuKernel::NestedDissection }
    }
}

/// Where the Newton iteration starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Start {
    /// From the boundary pressure and a full film.
    #[default]
    Cold,
    /// From the previous solution on this solver (cold if there is none).
    Warm,
}

/// Work done by one solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolveStats {
    /// Newton iterations (each one linear solve).
    pub newton_iterations: usize,
    /// Numeric sparse LU factorisations.
    pub numeric_factorizations: usize,
    /// Symbolic factorisations (1 on the first solve of a grid, then 0).
    pub symbolic_factorizations: usize,
    /// Numeric factorisations on the coarser grids of a cold start (each a
    /// quarter of the size of the one above or less).
    pub coarse_factorizations: usize,
}

/// Cumulative work of a solver over its life.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolverCounters {
    /// Solves performed.
    pub solves: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Numeric factorisations.
    pub numeric_factorizations: usize,
    /// Symbolic factorisations.
    pub symbolic_factorizations: usize,
    /// Warm starts that failed and were redone from a cold start.
    pub warm_start_failures: usize,
}

impl FilmSolver {
    pub(super) fn validate(&self, pb: &FilmProblem<'_>) -> Result<(), FilmError> {
        let n = self.grid.len();
        if pb.gap.len() != n {
            return Err(FilmError::invalid("gap", format!("{} values for {n} nodes", pb.gap.len())));
        }
        if let Some(k) = pb.gap.iter().position(|h| !h.is_finite()) {
            return Err(FilmError::invalid("gap", format!("node {k} is {}", pb.gap[k])));
        }
        pb.viscosity.check("viscosity", n, true)?;
        if !pb.speed.is_finite() {
            return Err(FilmError::invalid("motion.speed", format!("{}", pb.speed)));
        }
        match pb.storage {
            Storage::Squeeze(f) => f.check("motion.squeeze", n, false)?,
            Storage::Transient { dt, rate, previous_fraction, previous_volume, reference_gap } => {
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(FilmError::invalid("storage.dt", format!("{dt}; must be positive")));
                }
                rate.check("storage.rate", n, false)?;
                NodeField::PerNode(previous_volume).check("storage.previous_volume", n, false)?;
                if let Some(r) = reference_gap {
                    NodeField::PerNode(r).check("storage.reference_gap", n, false)?;
                }
                NodeField::PerNode(previous_fraction).check("storage.previous_fraction", n, false)?;
                if let Some(k) = previous_fraction.iter().position(|t| !(0.0..=1.0).contains(t)) {
                    return Err(FilmError::invalid(
                        "storage.previous_fraction",
                        format!("node {k} has {}; must be in [0, 1]", previous_fraction[k]),
                    ));
                }
            }
        }
        if !pb.boundary_pressure.is_finite() || !pb.cavitation_pressure.is_finite() {
            return Err(FilmError::invalid("pressure", "boundary and cavitation pressures must be finite"));
        }
        if pb.cavitation_pressure > pb.boundary_pressure
            && matches!(self.options.cavitation, Cavitation::Reynolds | Cavitation::Jfo)
        {
            return Err(FilmError::invalid(
                "pressure.cavitation",
                format!(
                    "{} Pa is above the boundary pressure {} Pa; the edges would be cavitated",
                    pb.cavitation_pressure, pb.boundary_pressure
                ),
            ));
        }
        if let Some(h_oil) = pb.supply {
            if !(h_oil.is_finite() && h_oil >= 0.0) {
                return Err(FilmError::invalid("supply.oil_film", format!("{h_oil} m; must be >= 0")));
            }
            if self.grid.periodic_x && self.options.cavitation == Cavitation::Jfo {
                return Err(FilmError::invalid(
                    "supply.oil_film",
                    "a film periodic in x has no upstream edge to supply oil through",
                ));
            }
        }
        if self.options.cavitation == Cavitation::Jfo
            && self.grid.periodic_x
            && self.grid.has_edges()
            && pb.boundary_pressure <= pb.cavitation_pressure
        {
            // Oil could enter only through the side edges, and only by a
            // pressure below the edge pressure, which JFO forbids: the steady
            // film would hold any amount of oil (an empty film included).
            return Err(FilmError::invalid(
                "pressure.boundary",
                format!(
                    "{} Pa: a JFO film periodic in x takes oil only through its side edges, so the boundary \
                     pressure must exceed the cavitation pressure ({} Pa); raise it, or use the reynolds model",
                    pb.boundary_pressure, pb.cavitation_pressure
                ),
            ));
        }
        Ok(())
    }
}
