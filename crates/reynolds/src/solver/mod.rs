//! The finite-volume film solver.
//!
//! # Discretisation
//!
//! Vertex-centred finite volumes on the [`Grid`]: every node that is not on a
//! non-periodic edge owns a control volume `dx x dy` and two unknowns, the
//! pressure `p` and the film fraction `theta` (the share of the gap filled
//! with oil; 1 in a full film). The volumetric flux through the face between
//! nodes `a` and `b = a + e_x` is
//!
//! ```text
//! Q_ab = G_ab (p_a - p_b) + C_ab theta_up,
//! G_ab = g_ab dy / dx,            g = conductance_x / (12 mu),
//! C_ab = (U / 2) hc_ab dy,        hc = couette_height,
//! ```
//!
//! with the face coefficients `g_ab` (harmonic mean) and `hc_ab`
//! (conductance-weighted mean) of the two nodes' films, which makes the flux
//! continuous through the two half cells (see `face_coefficients`), and
//! `theta_up` taken from the upwind node (the one the sliding surface
//! carries oil from). Across the sliding direction only the
//! pressure term exists. The mass balance of control volume `k` is
//!
//! ```text
//! R_k = sum_faces Q_out + A_k d(theta_k volume_height_k)/dt = 0,
//! ```
//!
//! so the discrete fluxes balance exactly (to round-off) over any union of
//! control volumes. In a full film (`theta = 1`) the Couette term is the
//! central, second-order difference of the face heights; upwinding touches
//! only the film fraction, which matters only where the film has ruptured.
//! `R` is linear in `p` and `theta`: `R = A p + B theta + r0`, with `A`
//! symmetric and both on the five-point stencil.
//!
//! # Cavitation
//!
//! * [`Cavitation::None`]: `theta = 1`, solve `R = 0`.
//! * [`Cavitation::HalfSommerfeld`]: the same, then clip `p < p_cav` to `p_cav`.
//! * [`Cavitation::Reynolds`]: `theta = 1` and the complementarity problem
//!   `p - p_cav >= 0, R >= 0, (p - p_cav) R = 0` (in a ruptured zone the
//!   pressure sits at `p_cav` and the film would need extra oil, `R > 0`).
//! * [`Cavitation::Jfo`]: Elrod-Adams / JFO, `R(p, theta) = 0` together with
//!   `p - p_cav >= 0, 1 - theta >= 0, (p - p_cav)(1 - theta) = 0`.
//!
//! Complementarity is written with the Fischer-Burmeister function
//! `phi(a, b) = a + b - sqrt(a^2 + b^2)` (zero exactly when `a, b >= 0` and
//! `ab = 0`) and solved by a semismooth Newton method with an Armijo line
//! search on `|R|^2 + |phi|^2`. For JFO each node has two unknowns, but the
//! complementarity row of a node involves only that node's `p` and `theta`:
//! the Newton step eliminates, node by node, whichever of `dp`, `dtheta` has
//! the smaller Fischer-Burmeister derivative (the Schur complement of
//! Woloszynski et al., Tribol. Lett. 2015), leaving one unknown per node on
//! the same five-point pattern. One symbolic factorisation therefore serves
//! every Newton iteration, every solve and every time step on the grid.
//!
//! # Oil supply
//!
//! With an oil layer `h_oil` carried by the sliding surface, JFO lets oil in
//! through the upstream edge at the flux `U h_oil` (film fraction
//! `min(1, 2 h_oil / h)` on that edge, thesis App. C). The legacy models
//! instead treat nodes whose gap exceeds `h_oil` as unwetted (pressure fixed
//! at the boundary value, no shear).
//!
//! # Where things are
//!
//! One file per phase of a solve, in the order a solve runs them:
//!
//! * `problem.rs`: what a solve is asked ([`FilmProblem`],
//!   [`Cavitation`], [`Storage`], [`SolverOptions`]) and the check of a problem against
//!   the solver's grid;
//! * `assemble.rs`: the film model at nodes and faces and the linear operator
//!   `R = A p + B theta + r0` on the five-point pattern, with its row scaling;
//! * `coarse.rs`: the cold start of the complementarity models from the same film
//!   solved on a grid of half the resolution;
//! * `newton.rs`: the linear solve of the legacy models and the semismooth Newton
//!   (active set, then Fischer-Burmeister) of the complementarity models;
//! * `fields.rs`: what a converged solve yields: nodal pressure and film fraction,
//!   shear, tractions, dissipation, fluxes, and the integrals of [`FilmSummary`];
//! * `sensitivity.rs`: the linearisation `dp/dh` of a converged film.
//!
//! This file holds the [`FilmSolver`] itself: its pattern and buffers, built once per
//! grid, and the driver [`FilmSolver::solve`] that runs the phases.

use crate::film_model::LocalFilm;
use crate::grid::Grid;
use crate::multifrontal::GridLayout;
use crate::sparse::SparseLu;
use crate::FilmError;

mod assemble;
mod coarse;
mod coupled;
mod fields;
mod newton;
mod problem;
mod sensitivity;

use assemble::System;
use coarse::Coarse;
use newton::{newton, solve_linear, Limits, Work, THETA_REGULARISATION};

pub use coupled::{CoupledError, CoupledOptions, CoupledOutcome, ElasticFoundation};
pub use fields::{EdgeFlows, FilmSummary};
pub use problem::{Cavitation, FilmProblem, NodeField, SolveStats, SolverCounters, SolverOptions, Start, Storage};

const NONE: usize = usize::MAX;
/// Neighbour slots of a column: the diagonal, then E, W, N, S.
const DIAG: usize = 0;
const EAST: usize = 1;
const WEST: usize = 2;
const NORTH: usize = 3;
const SOUTH: usize = 4;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Edge {
    XStart,
    XEnd,
    YStart,
    YEnd,
    Reference,
}

/// The film solver for one grid: pattern, factorisation and workspace.
///
/// Create it once per grid and call [`FilmSolver::solve`] for every film
/// problem on that grid; the symbolic factorisation and all buffers are
/// reused, and the previous solution is kept for warm starts.
pub struct FilmSolver {
    grid: Grid,
    options: SolverOptions,
    /// The next coarser grid's solver, for cold starts (built on first use).
    coarse: Option<Box<Coarse>>,
    unknown_of_node: Vec<usize>,
    node_of_unknown: Vec<usize>,
    /// Position in column k of the rows (k, E, W, N, S); NONE if absent.
    slots: Vec<[usize; 5]>,
    reference_node: Option<usize>,
    lu: SparseLu,
    sys: System,
    work: Work,
    area: Vec<f64>,
    /// Per unknown, the storage's film-fraction coefficient that only
    /// carries oil in time (`A h_T0 / dt` of a transient step), m^3/s.
    content_rate: Vec<f64>,
    // per node (canonical values copied to duplicates)
    gap: Vec<f64>,
    mu: Vec<f64>,
    node_film: Vec<LocalFilm>,
    boundary_theta: Vec<f64>,
    wetted_mask: Vec<bool>,
    /// JFO: whether the oil at a node bridges the gap (false for the layer
    /// a starved inlet carries on the sliding surface ahead of the film).
    bridged: Vec<bool>,
    // per face, indexed by the face's west/south node
    gx: Vec<f64>,
    cx: Vec<f64>,
    theta_in_x: Vec<f64>,
    gy: Vec<f64>,
    // state (per unknown)
    q: Vec<f64>,
    th: Vec<f64>,
    has_state: bool,
    // outputs per node
    p_node: Vec<f64>,
    th_node: Vec<f64>,
    // problem scalars of the last solve
    speed: f64,
    p_boundary: f64,
    p_cav: f64,
    counters: SolverCounters,
    /// Buffers of the gap sensitivity (built on first use).
    sensitivity: Option<Box<sensitivity::Workspace>>,
}

impl FilmSolver {
    /// A solver for `grid` with `options`.
    pub fn new(grid: Grid, options: SolverOptions) -> Result<Self, FilmError> {
        grid.validate()?;
        if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
            return Err(FilmError::invalid("solver.tolerance", format!("{}; must be positive", options.tolerance)));
        }
        if options.max_iterations == 0 {
            return Err(FilmError::invalid("solver.max_iterations", "0; must be at least 1"));
        }
        let n_nodes = grid.len();
        let (nx, ny) = (grid.nx, grid.ny);
        let reference_node = if grid.has_edges() { None } else { Some(0) };
        let mut unknown_of_node = vec![NONE; n_nodes];
        let mut node_of_unknown = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let k = grid.index(i, j);
                if grid.canonical(i, j) != (i, j) || grid.on_edge(i, j) || reference_node == Some(k) {
                    continue;
                }
                unknown_of_node[k] = node_of_unknown.len();
                node_of_unknown.push(k);
            }
        }
        let n = node_of_unknown.len();
        if n == 0 {
            return Err(FilmError::invalid("grid", "no interior nodes"));
        }
        // Neighbours (as unknowns) of every unknown, in slot order.
        let neighbour = |k: usize, di: isize, dj: isize| -> usize {
            let (i, j) = (k % nx, k / nx);
            let step = |v: usize, d: isize, len: usize, periodic: bool| -> Option<usize> {
                let w = v as isize + d;
                if periodic {
                    Some(w.rem_euclid(len as isize - 1) as usize)
                } else if w < 0 || w >= len as isize {
                    None
                } else {
                    Some(w as usize)
                }
            };
            if ny == 1 && dj != 0 {
                return NONE;
            }
            match (step(i, di, nx, grid.periodic_x), step(j, dj, ny, grid.periodic_y)) {
                (Some(a), Some(b)) => {
                    let (a, b) = grid.canonical(a, b);
                    unknown_of_node[grid.index(a, b)]
                }
                _ => NONE,
            }
        };
        let mut nbrs = vec![[NONE; 5]; n];
        for (u, nb) in nbrs.iter_mut().enumerate() {
            let k = node_of_unknown[u];
            *nb = [u, neighbour(k, 1, 0), neighbour(k, -1, 0), neighbour(k, 0, 1), neighbour(k, 0, -1)];
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(5 * n);
        col_ptr.push(0);
        for nb in &nbrs {
            let mut rows: Vec<usize> = nb.iter().copied().filter(|&r| r != NONE).collect();
            rows.sort_unstable();
            rows.dedup();
            row_idx.extend_from_slice(&rows);
            col_ptr.push(row_idx.len());
        }
        let coords: Vec<(usize, usize)> = node_of_unknown.iter().map(|&k| (k % nx, k / nx)).collect();
        let layout =
            GridLayout { period_x: grid.periodic_x.then_some(nx - 1), period_y: grid.periodic_y.then_some(ny - 1) };
        let lu = SparseLu::new(n, col_ptr, row_idx, options.kernel, Some((&coords, layout)));
        let slots = nbrs
            .iter()
            .enumerate()
            .map(|(c, nb)| {
                let mut s = [NONE; 5];
                for (slot, &r) in nb.iter().enumerate() {
                    if r != NONE {
                        s[slot] = lu.position(r, c).expect("neighbour is in the pattern");
                    }
                }
                s
            })
            .collect();
        let nnz = lu.row_idx().len();
        let n = node_of_unknown.len();
        let dx = grid.dx();
        let dy = grid.dy();
        Ok(Self {
            options,
            unknown_of_node,
            node_of_unknown,
            slots,
            reference_node,
            sys: System {
                col_ptr: lu.col_ptr().to_vec(),
                row_idx: lu.row_idx().to_vec(),
                a: vec![0.0; nnz],
                b: vec![0.0; nnz],
                r0: vec![0.0; n],
                scale: vec![0.0; n],
                fixed: vec![false; n],
                p_scale: 1.0,
                jfo: options.cavitation == Cavitation::Jfo,
            },
            work: Work::new(n),
            area: vec![dx * dy; n],
            content_rate: vec![0.0; n],
            gap: vec![0.0; n_nodes],
            mu: vec![0.0; n_nodes],
            node_film: vec![LocalFilm::smooth(1.0); n_nodes],
            boundary_theta: vec![1.0; n_nodes],
            wetted_mask: vec![true; n_nodes],
            bridged: vec![true; n_nodes],
            gx: vec![0.0; n_nodes],
            cx: vec![0.0; n_nodes],
            theta_in_x: vec![1.0; n_nodes],
            gy: vec![0.0; n_nodes],
            q: vec![0.0; n],
            th: vec![1.0; n],
            has_state: false,
            p_node: vec![0.0; n_nodes],
            th_node: vec![1.0; n_nodes],
            speed: 0.0,
            p_boundary: 0.0,
            p_cav: 0.0,
            counters: SolverCounters::default(),
            coarse: None,
            sensitivity: None,
            lu,
            grid,
        })
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The settings.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Changes the cavitation model (keeps the factorisation pattern).
    pub fn set_cavitation(&mut self, cavitation: Cavitation) {
        self.options.cavitation = cavitation;
        self.sys.jfo = cavitation == Cavitation::Jfo;
        self.has_state = false;
    }

    /// Number of unknowns per field (interior nodes).
    pub fn unknowns(&self) -> usize {
        self.node_of_unknown.len()
    }

    /// Cumulative work since creation.
    pub fn counters(&self) -> SolverCounters {
        self.counters
    }

    /// Pressure per node of the last solve, Pa.
    pub fn pressure(&self) -> &[f64] {
        &self.p_node
    }

    /// Film fraction per node of the last solve (1 = full film).
    pub fn film_fraction(&self) -> &[f64] {
        &self.th_node
    }

    /// Nominal gap per node of the last solve, m.
    pub fn gap(&self) -> &[f64] {
        &self.gap
    }

    /// The film model's coefficients per node at the gap of the last
    /// assembly ([`Self::gap`]): a caller that needs them at that gap reads
    /// them here instead of evaluating the model again.
    pub fn node_films(&self) -> &[LocalFilm] {
        &self.node_film
    }

    /// Film fraction and mean gap (`volume_height`) per node of the last
    /// solve: the `previous_fraction` and `previous_volume` of the next
    /// [`Storage::Transient`] step. Their product is the oil per unit area.
    pub fn oil_state(&self, fraction: &mut [f64], volume: &mut [f64]) {
        for (f, t) in fraction.iter_mut().zip(&self.th_node) {
            *f = t.clamp(0.0, 1.0);
        }
        for (v, f) in volume.iter_mut().zip(&self.node_film) {
            *v = f.volume_height;
        }
    }

    /// The oil in the film, m^3, if its nodes held the film fraction
    /// `fraction` over the last solve's mean gaps: the film's
    /// [`FilmSummary::oil_volume`] for another fraction (e.g. an initial
    /// film limited by the supply).
    pub fn oil_volume(&self, fraction: &[f64]) -> f64 {
        let g = self.grid;
        let mut oil = 0.0;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                let u = self.unknown_of_node[k];
                if g.canonical(i, j) == (i, j) && u != NONE && !self.sys.fixed[u] {
                    oil += self.area[u] * fraction[k] * self.node_film[k].volume_height;
                }
            }
        }
        oil
    }

    /// Drops the stored solution, so the next warm start is cold.
    pub fn forget_state(&mut self) {
        self.has_state = false;
    }

    /// Solves one film problem.
    pub fn solve(&mut self, problem: &FilmProblem<'_>, start: Start) -> Result<FilmSummary, FilmError> {
        let stats = self.solve_state(problem, start)?;
        Ok(self.summarise(problem, stats))
    }

    /// Solves one film problem as [`Self::solve`] does, without forming its
    /// [`FilmSummary`]: the pressure and film fraction are in
    /// [`Self::pressure`] and [`Self::film_fraction`], and
    /// [`Self::summary`] forms the summary later. An iteration that solves
    /// the film several times per answer (the elastic coupling) needs only
    /// the last solve's friction, dissipation and flows.
    pub fn solve_state(&mut self, problem: &FilmProblem<'_>, start: Start) -> Result<SolveStats, FilmError> {
        self.validate(problem)?;
        let before = (self.lu.numeric_count, self.lu.symbolic_count);
        let old_scale = self.sys.p_scale;
        self.speed = problem.speed;
        self.p_boundary = problem.boundary_pressure;
        self.p_cav = problem.cavitation_pressure;
        self.assemble(problem);
        let warm = start == Start::Warm && self.has_state;
        if warm {
            // Keep the converged solution's pressure scale: the iterate is
            // then exactly the previous solution.
            self.set_row_scales(old_scale);
        } else {
            self.set_scales(problem);
        }
        let qb = problem.boundary_pressure / self.sys.p_scale;
        let qc = problem.cavitation_pressure / self.sys.p_scale;
        if warm {
            for u in 0..self.q.len() {
                if self.sys.fixed[u] {
                    self.q[u] = qb;
                }
            }
        } else {
            let q0 = match self.options.cavitation {
                Cavitation::Reynolds | Cavitation::Jfo => qb.max(qc),
                _ => qb,
            };
            self.q.iter_mut().for_each(|v| *v = q0);
            self.th.iter_mut().for_each(|v| *v = 1.0);
        }
        let mut limits = Limits { qc, tol: self.options.tolerance, max_iterations: self.options.max_iterations };
        let complementarity = matches!(self.options.cavitation, Cavitation::Reynolds | Cavitation::Jfo);
        let mut start_iterations = 0;
        let mut coarse_factorizations = 0;
        let mut from_coarse = false;
        if complementarity && !warm {
            if let Some((fact, peak)) = self.start_from_coarse(problem)? {
                coarse_factorizations = fact;
                let new_scale = (peak - problem.cavitation_pressure)
                    .max((problem.boundary_pressure - problem.cavitation_pressure).abs());
                if new_scale.is_finite() && new_scale > 0.0 {
                    self.set_row_scales(new_scale);
                    limits.qc = problem.cavitation_pressure / new_scale;
                }
                let scale = self.sys.p_scale;
                for u in 0..self.q.len() {
                    let k = self.node_of_unknown[u];
                    self.q[u] = self.p_node[k].max(problem.cavitation_pressure) / scale;
                    self.th[u] = self.th_node[k].clamp(0.0, 1.0);
                    if self.sys.fixed[u] {
                        self.q[u] = problem.boundary_pressure / scale;
                    }
                }
                from_coarse = true;
            }
        }
        if complementarity && !warm && !from_coarse {
            // Cold start from the half-Sommerfeld solution: it finds the
            // pressure scale and most of the ruptured zone in one solve.
            solve_linear(&self.sys, &mut self.lu, &mut self.work, &mut self.q, &mut self.th, true, limits)?;
            start_iterations = 1;
            let peak = self.q.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v)) * self.sys.p_scale
                - problem.cavitation_pressure;
            let new_scale = peak.max((problem.boundary_pressure - problem.cavitation_pressure).abs());
            if new_scale.is_finite() && new_scale > 0.0 {
                let ratio = self.sys.p_scale / new_scale;
                self.q.iter_mut().for_each(|v| *v *= ratio);
                self.set_row_scales(new_scale);
                limits.qc = problem.cavitation_pressure / new_scale;
            }
            if self.options.cavitation == Cavitation::Jfo {
                // Clipped nodes start as ruptured (film fraction just below 1).
                for (q, th) in self.q.iter().zip(self.th.iter_mut()) {
                    *th = if *q <= limits.qc { 0.99 } else { 1.0 };
                }
            }
        }
        let outcome = match self.options.cavitation {
            Cavitation::None | Cavitation::HalfSommerfeld => {
                let clip = self.options.cavitation == Cavitation::HalfSommerfeld;
                solve_linear(&self.sys, &mut self.lu, &mut self.work, &mut self.q, &mut self.th, clip, limits)
            }
            Cavitation::Reynolds => {
                newton(&self.sys, &mut self.lu, &mut self.work, &mut self.q, &mut self.th, limits, false)
            }
            Cavitation::Jfo => newton(&self.sys, &mut self.lu, &mut self.work, &mut self.q, &mut self.th, limits, true),
        };
        let iterations = match outcome {
            Ok(it) => start_iterations + it,
            Err(FilmError::NotConverged { iterations: spent, .. } | FilmError::Singular { index: spent, .. })
                if warm =>
            {
                // A warm start far from the new solution (the ruptured zone
                // moved a lot) can leave the active-set iteration cycling;
                // the half-Sommerfeld start is the robust one. Keep the work
                // of the failed attempt in the counters.
                let _ = spent;
                let used = (self.lu.numeric_count - before.0, self.lu.symbolic_count - before.1);
                self.has_state = false;
                let mut stats = self.solve_state(problem, Start::Cold)?;
                stats.numeric_factorizations += used.0;
                stats.symbolic_factorizations += used.1;
                self.counters.numeric_factorizations += used.0;
                self.counters.symbolic_factorizations += used.1;
                self.counters.warm_start_failures += 1;
                return Ok(stats);
            }
            Err(e) => return Err(e),
        };
        self.has_state = true;
        self.expand_fields(problem);
        let stats = SolveStats {
            newton_iterations: iterations,
            numeric_factorizations: self.lu.numeric_count - before.0,
            symbolic_factorizations: self.lu.symbolic_count - before.1,
            coarse_factorizations,
        };
        self.counters.solves += 1;
        self.counters.newton_iterations += iterations;
        self.counters.numeric_factorizations += stats.numeric_factorizations;
        self.counters.symbolic_factorizations += stats.symbolic_factorizations;
        Ok(stats)
    }

    /// The [`FilmSummary`] of the last [`Self::solve_state`], which solved
    /// `problem` and reported `stats`. Gap sensitivities
    /// ([`Self::pressure_gap_jacobian`]) in between leave it as it was.
    pub fn summary(&self, problem: &FilmProblem<'_>, stats: SolveStats) -> FilmSummary {
        self.summarise(problem, stats)
    }

    /// Solves the film an instant after it stood steady at this gap, for a
    /// quasi-steady [`Storage::Squeeze`] under JFO.
    ///
    /// A film fraction is a state of the film, not a function of the gap:
    /// a quasi-steady squeeze admits both a full film that expels oil and an
    /// empty one that has none (a dry, closing film would otherwise carry
    /// load). This solves the steady film (no squeeze) first, which fixes
    /// how much oil the gap holds, and then one [`Storage::Transient`] step
    /// too short for the film fraction to move by more than a thousandth (a
    /// thousandth of the time the sliding takes across a cell or the squeeze
    /// takes to close the thinnest gap), which gives the squeeze's pressure
    /// on that oil. Other storage terms and models, and films that do not
    /// slide (whose steady state fixes no film fraction), are solved as
    /// [`FilmSolver::solve`] does. The counters of both solves are in the
    /// summary.
    pub fn solve_instant(&mut self, problem: &FilmProblem<'_>) -> Result<FilmSummary, FilmError> {
        let Storage::Squeeze(rate) = problem.storage else { return self.solve(problem, Start::Cold) };
        self.validate(problem)?;
        let n = self.grid.len();
        let rate_max = (0..n).fold(0.0f64, |m, k| m.max(rate.at(k).abs()));
        // Without sliding the steady film is at rest at the cavitation
        // pressure with any film fraction: nothing fixes its oil, and the
        // quasi-steady squeeze of a full film is the answer of record.
        if self.options.cavitation != Cavitation::Jfo || rate_max == 0.0 || problem.speed == 0.0 {
            return self.solve(problem, Start::Cold);
        }
        let steady = FilmProblem { storage: Storage::Squeeze(NodeField::Uniform(0.0)), ..*problem };
        let first = self.solve(&steady, Start::Cold)?;
        let (mut fraction, mut volume) = (vec![0.0; n], vec![0.0; n]);
        self.oil_state(&mut fraction, &mut volume);
        let h_min = volume.iter().fold(f64::INFINITY, |m, v| m.min(*v)).max(1e-12);
        let time = (h_min / rate_max).min(self.grid.dx() / problem.speed.abs());
        let transient = FilmProblem {
            storage: Storage::Transient {
                dt: INSTANT * time,
                rate,
                previous_fraction: &fraction,
                previous_volume: &volume,
                reference_gap: None,
            },
            ..*problem
        };
        let mut summary = self.solve(&transient, Start::Cold)?;
        let (a, b) = (&mut summary.stats, first.stats);
        a.newton_iterations += b.newton_iterations;
        a.numeric_factorizations += b.numeric_factorizations;
        a.symbolic_factorizations += b.symbolic_factorizations;
        a.coarse_factorizations += b.coarse_factorizations;
        Ok(summary)
    }
}

/// The step of [`FilmSolver::solve_instant`] as a share of the film's
/// fastest time scale: the film fraction moves by about this share. Shorter
/// steps cost digits: the content term outweighs the fluxes by its inverse.
const INSTANT: f64 = 1e-3;
