//! The cold start of the complementarity models from a coarser grid.
//!
//! On a strongly ruptured film the active-set iteration moves the rupture
//! boundary by about one node per iteration from the half-Sommerfeld start,
//! so a fine grid would need many iterations. The same film is solved first
//! on a grid of half the nodes each way (itself started from a coarser one,
//! recursively, down to [`COARSE_START_MIN_UNKNOWNS`]), and its solution,
//! interpolated bilinearly ([`sample`]), starts the fine iteration, which then
//! only corrects the boundary by a node or two.

use super::{FilmProblem, FilmSolver, NodeField, Start, Storage, NONE};
use crate::grid::Grid;
use crate::FilmError;

/// Unknowns above which a cold start first solves the film on a grid of
/// half the resolution and starts from its interpolated solution.
const COARSE_START_MIN_UNKNOWNS: usize = 60;

/// A coarser copy of a film (half the nodes each way) for cold starts: on a
/// strongly ruptured film the active-set iteration moves the rupture
/// boundary by about one node per iteration from the half-Sommerfeld start,
/// so a fine grid would need many; solved first on the coarse grid (itself
/// started from a coarser one), the fine iteration only corrects the
/// boundary by a node or two. A periodic direction stays periodic on the
/// coarse grid (its last node is its first, on both).
pub(super) struct Coarse {
    pub(super) solver: FilmSolver,
    pub(super) gap: Vec<f64>,
    pub(super) viscosity: Vec<f64>,
    pub(super) rate: Vec<f64>,
    pub(super) fraction: Vec<f64>,
    pub(super) volume: Vec<f64>,
    pub(super) reference: Vec<f64>,
}

/// Bilinear interpolation of a nodal field of `from` at (x, y).
fn sample(from: &Grid, field: &[f64], x: f64, y: f64) -> f64 {
    let fx = (x / from.dx()).clamp(0.0, (from.nx - 1) as f64);
    let i0 = (fx.floor() as usize).min(from.nx - 2);
    let tx = fx - i0 as f64;
    if from.ny == 1 {
        return field[i0] * (1.0 - tx) + field[i0 + 1] * tx;
    }
    let fy = (y / from.dy()).clamp(0.0, (from.ny - 1) as f64);
    let j0 = (fy.floor() as usize).min(from.ny - 2);
    let ty = fy - j0 as f64;
    let v = |i: usize, j: usize| field[from.index(i, j)];
    (v(i0, j0) * (1.0 - tx) + v(i0 + 1, j0) * tx) * (1.0 - ty)
        + (v(i0, j0 + 1) * (1.0 - tx) + v(i0 + 1, j0 + 1) * tx) * ty
}

impl FilmSolver {
    /// Solves the film on the next coarser grid and leaves its solution,
    /// interpolated, in `p_node` and `th_node`; returns the coarse
    /// factorisations and the coarse peak pressure, or `None` when this grid
    /// is too small or periodic (no coarse start) or the coarse solve failed.
    pub(super) fn start_from_coarse(&mut self, pb: &FilmProblem<'_>) -> Result<Option<(usize, f64)>, FilmError> {
        let g = self.grid;
        if self.node_of_unknown.len() < COARSE_START_MIN_UNKNOWNS {
            return Ok(None);
        }
        if self.coarse.is_none() {
            let nx = g.nx / 2 + 1;
            let ny = if g.ny == 1 { 1 } else { g.ny / 2 + 1 };
            let (min_x, min_y) = (if g.periodic_x { 4 } else { 3 }, if g.periodic_y { 4 } else { 3 });
            let ny = if ny == 1 { 1 } else { ny.max(min_y) };
            let Ok(cg) = Grid::with_periodicity(nx.max(min_x), ny, g.length, g.width, g.periodic_x, g.periodic_y)
            else {
                return Ok(None);
            };
            let solver = FilmSolver::new(cg, self.options)?;
            let n = cg.len();
            self.coarse = Some(Box::new(Coarse {
                solver,
                gap: vec![0.0; n],
                viscosity: vec![0.0; n],
                rate: vec![0.0; n],
                fraction: vec![0.0; n],
                volume: vec![0.0; n],
                reference: vec![0.0; n],
            }));
        }
        let c = self.coarse.as_mut().expect("built above");
        let cg = *c.solver.grid();
        let fine_field = |f: &NodeField<'_>, out: &mut Vec<f64>| match f {
            NodeField::Uniform(v) => out.iter_mut().for_each(|o| *o = *v),
            NodeField::PerNode(v) => {
                for j in 0..cg.ny {
                    for i in 0..cg.nx {
                        out[cg.index(i, j)] = sample(&g, v, cg.x(i), cg.y(j));
                    }
                }
            }
        };
        // The assembled copies: a periodic duplicate there holds its
        // canonical node's value, which sampling at x = L must see.
        fine_field(&NodeField::PerNode(&self.gap), &mut c.gap);
        fine_field(&NodeField::PerNode(&self.mu), &mut c.viscosity);
        let transient = match pb.storage {
            Storage::Squeeze(f) => {
                fine_field(&f, &mut c.rate);
                None
            }
            Storage::Transient { dt, rate, previous_fraction, previous_volume, reference_gap } => {
                fine_field(&rate, &mut c.rate);
                fine_field(&NodeField::PerNode(previous_fraction), &mut c.fraction);
                fine_field(&NodeField::PerNode(previous_volume), &mut c.volume);
                if let Some(r) = reference_gap {
                    fine_field(&NodeField::PerNode(r), &mut c.reference);
                }
                Some((dt, reference_gap.is_some()))
            }
        };
        let coarse_problem = FilmProblem {
            gap: &c.gap,
            viscosity: NodeField::PerNode(&c.viscosity),
            speed: pb.speed,
            storage: match transient {
                None => Storage::Squeeze(NodeField::PerNode(&c.rate)),
                Some((dt, reference)) => Storage::Transient {
                    dt,
                    rate: NodeField::PerNode(&c.rate),
                    previous_fraction: &c.fraction,
                    previous_volume: &c.volume,
                    reference_gap: reference.then_some(c.reference.as_slice()),
                },
            },
            boundary_pressure: pb.boundary_pressure,
            cavitation_pressure: pb.cavitation_pressure,
            supply: pb.supply,
            model: pb.model,
        };
        let summary = match c.solver.solve(&coarse_problem, Start::Cold) {
            Ok(s) => s,
            Err(FilmError::NotConverged { .. } | FilmError::Singular { .. }) => return Ok(None),
            Err(e) => return Err(e),
        };
        // The start takes the supplied film fraction on the coarse edges
        // (the reported one is the interior's, what leaves through them).
        let cs = &c.solver;
        let ct: Vec<f64> = (0..cg.len())
            .map(|k| if cs.unknown_of_node[k] == NONE { cs.boundary_theta[k] } else { cs.th_node[k] })
            .collect();
        let (cp, ct) = (cs.pressure(), ct.as_slice());
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                self.p_node[k] = sample(&cg, cp, g.x(i), g.y(j));
                self.th_node[k] = sample(&cg, ct, g.x(i), g.y(j));
            }
        }
        let fact = summary.stats.numeric_factorizations + summary.stats.coarse_factorizations;
        Ok(Some((fact, summary.p_max)))
    }
}
