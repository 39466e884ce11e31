//! The film and the elastic foundation it rests on, solved as one system
//! (thesis Ch. 5's combined system carried to its end).
//!
//! A compliant surface deflects under the film's pressure and its own
//! contact pressure, so the gap is `h = h_0 + d` with the deformation `d`
//! an unknown beside the film's pressure and film fraction. With `q = p/P`
//! (scaled pressure), the scaled mass residual `R(q, theta; h)` of the film
//! (module docs of `solver`), the Fischer-Burmeister function `phi` of the
//! cavitation's complementarity (`newton`) and the foundation's residual
//! `G(q, d) = C (p - p_b + p_c(h_0 + d)) - d` (the caller's
//! [`ElasticFoundation`]), the system is
//!
//! ```text
//! R(q, theta; h_0 + d) = 0,   phi(q - q_c, 1 - theta) = 0,   G(q, d) = 0.
//! ```
//!
//! Its Newton step eliminates the film unknowns: with `J` the film's
//! Jacobian in `(q, theta)` (reduced to one unknown per node as `newton`
//! does) and `B = dR/dh` (sparse, by coloured differences as
//! [`FilmSolver::pressure_gap_jacobian`] forms it),
//!
//! ```text
//! dz = dz_0 + Y dd,   dz_0 = -J^-1 [R; phi],   Y = -J^-1 B,
//! (I - C (S + D)) dd = G + C dp_0,
//! ```
//!
//! where `dp_0` is `dz_0`'s pressure, `S = dp/dh` is `Y`'s and `D` the
//! contact law's slope. This is the Newton step of the whole system, not of
//! a film solved to convergence at each deformation, so the ruptured zone
//! moves with the deformation inside one iteration.
//!
//! Globalisation: the merit
//!
//! ```text
//! psi = |R|^2 / 2 + |phi|^2 / 2 + |G / (c P)|^2 / 2
//! ```
//!
//! weighs the film's scaled rows (of order one when the pressure is wrong by
//! its scale `P`) against the deformation's residual in units of `c P`,
//! the deflection that an error of `P` in the pressure makes (`c` the
//! foundation's [`ElasticFoundation::compliance_scale`]): so neither block's
//! tolerance, which may lie orders of magnitude apart, decides the path,
//! and a Newton step whose film is a little off (the film is strongly
//! nonlinear in the gap) is not cut to nothing for it. The merit is
//! continuously differentiable, because the squared Fischer-Burmeister
//! function is (Facchinei and Soares 1997), and the Newton direction of the
//! whole system is a descent direction of it (`grad psi . dx = -2 psi` for
//! any weighting). An Armijo line search on `psi` therefore lowers it at
//! every accepted step; a step that no length lowers ends the iteration
//! with [`CoupledError::NotConverged`] (`stalled`) instead of being taken anyway. The
//! nested iteration (a film converged for each deformation, then a Newton
//! step on `G` alone) sees only `G` of a film whose ruptured zone jumps
//! with the deformation, a merit with kinks, and can cycle.
//!
//! Polish: where nodes sit at `p = p_cav` with a full film at once (a
//! starved film in contact), the Fischer-Burmeister function's Newton
//! converges slowly there, not quadratically (robustness design 24: the
//! deformation met its tolerance, the film's rows stayed at 2e-7 after 100
//! iterations). Where the iteration ends unconverged, budget spent or line
//! search stalled, up to [`POLISH_ITERATIONS`] whole steps follow with the
//! min function's derivative instead (each node full or ruptured by its
//! iterate, the film's own active-set method of `newton`), which ends
//! exactly once no node changes side. The answer is judged by the same
//! residuals; unconverged, the first error stands.

use super::newton::{fb_derivatives, fischer_burmeister};
use super::problem::{Cavitation, FilmProblem, SolveStats};
use super::sensitivity::Workspace;
use super::{FilmSolver, FilmSummary, NONE, THETA_REGULARISATION};
use crate::FilmError;

/// The elastic foundation under a film: the caller's deformation law and
/// contact, for [`FilmSolver::solve_with_foundation`]. All vectors are per
/// grid node (the film's node order), in SI units.
pub trait ElasticFoundation {
    /// The caller's error type.
    type Error;

    /// Writes the foundation's residual `G = C (p - p_b + p_c(h)) - d` into
    /// `out`, m, for the film pressure `pressure` (Pa, absolute), the total
    /// gap `gap = h_0 + d` and the deformation `deformation`; keeps the
    /// contact law's slope at `gap` for the next [`Self::step`].
    fn residual(
        &mut self,
        pressure: &[f64],
        gap: &[f64],
        deformation: &[f64],
        out: &mut [f64],
    ) -> Result<(), Self::Error>;

    /// The deformation's Newton step: overwrites `residual` (`G` of the
    /// last [`Self::residual`]) with `dd` solving
    /// `(I - C (S + D)) dd = G + C dp_0`, `S = sensitivity` (`dp/dh`,
    /// column-major, Pa/m), `dp_0 = pressure_step` (Pa).
    fn step(&mut self, sensitivity: &[f64], pressure_step: &[f64], residual: &mut [f64]) -> Result<(), Self::Error>;

    /// The foundation's deflection under a uniform unit pressure, m/Pa (the
    /// largest row sum of `C`): the merit's scale of the deformation's
    /// residual.
    fn compliance_scale(&self) -> f64;

    /// Largest fraction (at most 1) of the deformation step `step` to try
    /// from the total gap `gap` (e.g. no node closed by more than half its
    /// gap, where the film model is linearised in the gap).
    fn step_limit(&self, gap: &[f64], step: &[f64]) -> f64 {
        let _ = (gap, step);
        1.0
    }
}

/// Tolerances and budget of [`FilmSolver::solve_with_foundation`].
#[derive(Clone, Copy, Debug)]
pub struct CoupledOptions {
    /// Largest residual of the foundation, `max |G|`, m.
    pub tolerance: f64,
    /// Newton iterations of the whole system.
    pub max_iterations: usize,
}

/// What [`FilmSolver::solve_with_foundation`] did.
#[derive(Clone, Copy, Debug)]
pub struct CoupledOutcome {
    /// The converged film at the final gap.
    pub summary: FilmSummary,
    /// Newton iterations of the whole system.
    pub iterations: usize,
    /// `max |G|` at the answer, m.
    pub residual: f64,
}

/// Why [`FilmSolver::solve_with_foundation`] failed.
#[derive(Debug, thiserror::Error)]
pub enum CoupledError<E: std::error::Error + 'static> {
    /// The film itself (its factorisation, or an invalid problem).
    #[error(transparent)]
    Film(#[from] FilmError),
    /// The caller's foundation.
    #[error(transparent)]
    Foundation(E),
    /// No step length lowers the merit (a stationary point of the merit
    /// that is no solution), or the iteration budget ran out.
    #[error(
        "the film and its deformation did not converge together after {iterations} Newton iterations \
         (deformation residual {deformation_residual:.3e} m, film residual {film_residual:.3e}{})",
        if *stalled { ", no step lowers the merit" } else { "" }
    )]
    NotConverged { iterations: usize, deformation_residual: f64, film_residual: f64, stalled: bool },
}

/// Armijo factor of the line search.
const ARMIJO: f64 = 1e-4;
/// Shortest step of the line search before the iteration is taken to stall.
const MIN_STEP: f64 = 1e-8;
/// Iterations of the active-set polish after the Fischer-Burmeister
/// iteration ends unconverged (its budget spent, or its line search
/// stalled): the min function's Newton ends exactly in a few iterations
/// once the ruptured zone is right, and otherwise the first error stands.
const POLISH_ITERATIONS: usize = 8;

/// Buffers of one call, per unknown (`n`) or per node (`m`).
struct Iterate {
    res: Vec<f64>,
    fb: Vec<f64>,
    g: Vec<f64>,
    pressure: Vec<f64>,
    gap: Vec<f64>,
    deformation: Vec<f64>,
    q: Vec<f64>,
    th: Vec<f64>,
}

impl Iterate {
    fn new(n: usize, m: usize) -> Self {
        Self {
            res: vec![0.0; n],
            fb: vec![0.0; n],
            g: vec![0.0; m],
            pressure: vec![0.0; m],
            gap: vec![0.0; m],
            deformation: vec![0.0; m],
            q: vec![0.0; n],
            th: vec![0.0; n],
        }
    }
}

impl FilmSolver {
    /// Solves the film (JFO cavitation) together with the deformation of
    /// the surface under it (module docs): on entry `deformation` is the
    /// start, `rigid_gap` the gap without deformation; on exit
    /// `deformation` is the answer and the solver holds the film at
    /// `rigid_gap + deformation`, as after [`Self::solve`]. `problem`
    /// gives everything but the gap (its `gap` is not read). The start of
    /// the film is the solver's last iterate (the last solve's, or a cold
    /// solve at the start gap when there is none).
    pub fn solve_with_foundation<F>(
        &mut self,
        problem: &FilmProblem<'_>,
        rigid_gap: &[f64],
        deformation: &mut [f64],
        foundation: &mut F,
        options: CoupledOptions,
    ) -> Result<CoupledOutcome, CoupledError<F::Error>>
    where
        F: ElasticFoundation,
        F::Error: std::error::Error + 'static,
    {
        let m = self.grid.len();
        if self.options.cavitation != Cavitation::Jfo {
            return Err(FilmError::invalid(
                "coupling",
                "the film and its deformation are solved together only with JFO cavitation",
            )
            .into());
        }
        if rigid_gap.len() != m || deformation.len() != m {
            return Err(FilmError::invalid(
                "coupling",
                format!("{} rigid gaps and {} deformations for {m} nodes", rigid_gap.len(), deformation.len()),
            )
            .into());
        }
        let before = (self.lu.numeric_count, self.lu.symbolic_count);
        let mut x = Iterate::new(self.node_of_unknown.len(), m);
        x.deformation.copy_from_slice(deformation);
        for k in 0..m {
            x.gap[k] = rigid_gap[k] + deformation[k];
        }
        if !self.has_state {
            let start = FilmProblem { gap: &x.gap, ..*problem };
            self.solve(&start, super::Start::Cold)?;
        }
        self.validate(&FilmProblem { gap: &x.gap, ..*problem })?;
        self.speed = problem.speed;
        self.p_boundary = problem.boundary_pressure;
        self.p_cav = problem.cavitation_pressure;
        let mut ws = match self.sensitivity.take() {
            Some(ws) => ws,
            None => Box::new(Workspace::new(self)),
        };
        let result = self.coupled_newton(problem, rigid_gap, &mut x, &mut ws, foundation, options);
        self.sensitivity = Some(ws);
        let (iterations, residual) = match result {
            Ok(r) => r,
            Err(e) => {
                // The iterate is no solution: a warm start from it would
                // start the next solve off the film's own answer.
                self.has_state = false;
                return Err(e);
            }
        };
        deformation.copy_from_slice(&x.deformation);
        let last = FilmProblem { gap: &x.gap, ..*problem };
        self.assemble(&last);
        self.has_state = true;
        self.expand_fields(&last);
        let stats = SolveStats {
            newton_iterations: iterations,
            numeric_factorizations: self.lu.numeric_count - before.0,
            symbolic_factorizations: self.lu.symbolic_count - before.1,
            coarse_factorizations: 0,
        };
        self.counters.solves += 1;
        self.counters.newton_iterations += iterations;
        self.counters.numeric_factorizations += stats.numeric_factorizations;
        self.counters.symbolic_factorizations += stats.symbolic_factorizations;
        Ok(CoupledOutcome { summary: self.summarise(&last, stats), iterations, residual })
    }

    /// The merit `psi` at `x` (its q, theta, gap and deformation; `deflection`
    /// is the merit's `c P`, computed once per solve), filling
    /// its residuals and pressures; leaves the assembly at `x.gap`.
    fn coupled_merit<F: ElasticFoundation>(
        &mut self,
        problem: &FilmProblem<'_>,
        x: &mut Iterate,
        foundation: &mut F,
        deflection: f64,
    ) -> Result<f64, F::Error> {
        let qc = self.p_cav / self.sys.p_scale;
        self.assemble(&FilmProblem { gap: &x.gap, ..*problem });
        self.sys.residual(&x.q, &x.th, &mut x.res);
        let mut film = 0.0;
        for u in 0..x.q.len() {
            x.fb[u] = fischer_burmeister(x.q[u] - qc, 1.0 - x.th[u]);
            film += x.res[u] * x.res[u] + x.fb[u] * x.fb[u];
        }
        self.pressure_of(&x.q, &mut x.pressure);
        foundation.residual(&x.pressure, &x.gap, &x.deformation, &mut x.g)?;
        let elastic: f64 = x.g.iter().map(|g| g * g).sum();
        Ok(0.5 * (film + elastic / (deflection * deflection)))
    }

    /// Pressure per node (Pa) of the scaled pressures `q` per unknown.
    fn pressure_of(&self, q: &[f64], out: &mut [f64]) {
        let g = &self.grid;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let (a, b) = g.canonical(i, j);
                let u = self.unknown_of_node[g.index(a, b)];
                out[g.index(i, j)] = if u == NONE { self.p_boundary } else { q[u] * self.sys.p_scale };
            }
        }
    }

    /// The Newton iteration of [`Self::solve_with_foundation`]: the
    /// iterations and the final `max |G|`.
    fn coupled_newton<F>(
        &mut self,
        problem: &FilmProblem<'_>,
        rigid_gap: &[f64],
        x: &mut Iterate,
        ws: &mut Workspace,
        foundation: &mut F,
        options: CoupledOptions,
    ) -> Result<(usize, f64), CoupledError<F::Error>>
    where
        F: ElasticFoundation,
        F::Error: std::error::Error + 'static,
    {
        let n = self.node_of_unknown.len();
        let m = self.grid.len();
        let tau_f = self.options.tolerance;
        let tau_d = options.tolerance;
        let p_scale = self.sys.p_scale;
        let qc = self.p_cav / p_scale;
        let qb = self.p_boundary / p_scale;
        // The merit's scale of the deformation residual, `c P` (module docs):
        // O(n^2) to form, so once per solve, not per merit evaluation.
        let deflection = foundation.compliance_scale() * p_scale;
        // Start from the solver's iterate, projected onto the feasible box
        // (as the film's own Fischer-Burmeister phase starts).
        self.assemble(&FilmProblem { gap: &x.gap, ..*problem });
        for u in 0..n {
            x.q[u] = if self.sys.fixed[u] { qb } else { self.q[u].max(qc) };
            x.th[u] = self.th[u].clamp(0.0, 1.0);
        }
        let mut psi = self.coupled_merit(problem, x, foundation, deflection).map_err(CoupledError::Foundation)?;
        let mut trial = Iterate::new(n, m);
        let (mut ga, mut gb, mut elim) = (vec![0.0; n], vec![0.0; n], vec![true; n]);
        let (mut dq, mut dth, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut sensitivity = vec![0.0; m * m];
        let mut dp0 = vec![0.0; m];
        let mut dd = vec![0.0; m];
        let mut phi = vec![0.0; n];
        // The active-set polish (module docs): where the Fischer-Burmeister
        // iteration ends unconverged, the error it would return, and the
        // polish iterations left.
        let mut polish: Option<(CoupledError<F::Error>, usize)> = None;
        let mut iteration = 0;
        loop {
            let film_residual = x.res.iter().chain(&x.fb).fold(0.0f64, |a, v| a.max(v.abs()));
            let deformation_residual = x.g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if film_residual <= tau_f && deformation_residual <= tau_d {
                self.q.copy_from_slice(&x.q);
                self.th.copy_from_slice(&x.th);
                return Ok((iteration, deformation_residual));
            }
            match &mut polish {
                Some((_, 0)) => return Err(polish.take().expect("matched").0),
                Some((_, left)) => *left -= 1,
                None if iteration == options.max_iterations => {
                    let e = CoupledError::NotConverged {
                        iterations: iteration,
                        deformation_residual,
                        film_residual,
                        stalled: false,
                    };
                    polish = Some((e, POLISH_ITERATIONS));
                }
                None => {}
            }
            iteration += 1;
            // dR/dh at the iterate (gap_derivative reads the solver's q, theta).
            self.q.copy_from_slice(&x.q);
            self.th.copy_from_slice(&x.th);
            let at = FilmProblem { gap: &x.gap, ..*problem };
            self.gap_derivative(&at, ws);
            // The film's reduced Jacobian, as `newton` forms it with the
            // Fischer-Burmeister function, and the film's own step dz_0.
            let sys = &self.sys;
            for u in 0..n {
                let (a, b) = (x.q[u] - qc, 1.0 - x.th[u]);
                // The polish takes the min function's derivative: each node
                // full (theta = 1) or ruptured (p = p_cav) by its iterate.
                let (da, db, value) = match polish {
                    None => {
                        let (da, db) = fb_derivatives(a, b);
                        (da, db, x.fb[u])
                    }
                    Some(_) if a <= b => (1.0, 0.0, a),
                    Some(_) => (0.0, 1.0, b),
                };
                ga[u] = da;
                gb[u] = db;
                phi[u] = value;
                elim[u] = db >= da;
                z[u] = -x.res[u];
            }
            for c in 0..n {
                let g = phi[c];
                let (alpha, beta, wa, wb) =
                    if elim[c] { (1.0, ga[c] / gb[c], 0.0, -g / gb[c]) } else { (gb[c] / ga[c], 1.0, g / ga[c], 0.0) };
                let regularise = if elim[c] { 0.0 } else { THETA_REGULARISATION };
                for e in sys.col_ptr[c]..sys.col_ptr[c + 1] {
                    let r = sys.row_idx[e];
                    let s = sys.scale[r];
                    let (a, b) = (p_scale * sys.a[e], sys.b[e]);
                    self.lu.values[e] = s * (alpha * a + beta * b) + if r == c { regularise } else { 0.0 };
                    z[r] += s * (wa * a + wb * b);
                }
            }
            self.lu.factorize()?;
            self.lu.solve_in_place(&mut z)?;
            for u in 0..n {
                let g = phi[u];
                if elim[u] {
                    dq[u] = z[u];
                    dth[u] = (g + ga[u] * z[u]) / gb[u];
                } else {
                    dth[u] = z[u];
                    dq[u] = (gb[u] * z[u] - g) / ga[u];
                }
            }
            self.pressure_of(&dq, &mut dp0);
            for k in 0..m {
                if self.unknown_at(k) == NONE {
                    dp0[k] = 0.0;
                }
            }
            // Y = -J^-1 B, one column per node whose gap enters a row, solved
            // as one block (`block[u * mc + column]`, as the sensitivity does),
            // and S = dp/dh from it.
            let mc = ws.columns.len();
            ws.block.clear();
            ws.block.resize(n * mc, 0.0);
            for (column, &j) in ws.columns.iter().enumerate() {
                for (slot, &u) in ws.footprint[j].iter().enumerate() {
                    ws.block[u * mc + column] = -ws.d_residual[j][slot];
                }
            }
            self.lu.solve_block_in_place(&mut ws.block, mc, &mut ws.block_work)?;
            sensitivity.iter_mut().for_each(|v| *v = 0.0);
            for k in 0..m {
                let u = self.unknown_at(k);
                if u == NONE || self.sys.fixed[u] {
                    continue;
                }
                // The pressure unknown's share of the eliminated variable.
                let to_q = if elim[u] { 1.0 } else { gb[u] / ga[u] };
                let row = &ws.block[u * mc..(u + 1) * mc];
                for (column, &j) in ws.columns.iter().enumerate() {
                    sensitivity[j * m + k] = p_scale * to_q * row[column];
                }
            }
            // The deformation's step, then the film's.
            dd.copy_from_slice(&x.g);
            foundation.step(&sensitivity, &dp0, &mut dd).map_err(CoupledError::Foundation)?;
            for u in 0..n {
                let row = &ws.block[u * mc..(u + 1) * mc];
                let yu: f64 = ws.columns.iter().zip(row).map(|(&j, &y)| dd[j] * y).sum();
                if elim[u] {
                    dq[u] += yu;
                    dth[u] += ga[u] / gb[u] * yu;
                } else {
                    dth[u] += yu;
                    dq[u] += gb[u] / ga[u] * yu;
                }
            }
            // Armijo on psi from the foundation's longest step.
            let mut t = foundation.step_limit(&x.gap, &dd).min(1.0);
            loop {
                for u in 0..n {
                    trial.q[u] = x.q[u] + t * dq[u];
                    trial.th[u] = x.th[u] + t * dth[u];
                }
                for k in 0..m {
                    trial.deformation[k] = x.deformation[k] + t * dd[k];
                    trial.gap[k] = rigid_gap[k] + trial.deformation[k];
                }
                let psi_t = self
                    .coupled_merit(problem, &mut trial, foundation, deflection)
                    .map_err(CoupledError::Foundation)?;
                // The polish takes its steps whole: the min function's
                // Newton is exact once no node changes side.
                if polish.is_some() || psi_t <= (1.0 - ARMIJO * t) * psi {
                    psi = psi_t;
                    std::mem::swap(x, &mut trial);
                    break;
                }
                t *= 0.5;
                if t < MIN_STEP {
                    let film_residual = x.res.iter().chain(&x.fb).fold(0.0f64, |a, v| a.max(v.abs()));
                    let e = CoupledError::NotConverged {
                        iterations: iteration,
                        deformation_residual,
                        film_residual,
                        stalled: true,
                    };
                    polish = Some((e, POLISH_ITERATIONS));
                    break;
                }
            }
        }
    }

    /// The unknown of node `k` (via its canonical node), or NONE.
    fn unknown_at(&self, k: usize) -> usize {
        let g = &self.grid;
        let (a, b) = g.canonical(k % g.nx, k / g.nx);
        self.unknown_of_node[g.index(a, b)]
    }
}
