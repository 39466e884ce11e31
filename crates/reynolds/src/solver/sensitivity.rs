//! Linearisation of a converged film with respect to its gap.
//!
//! A compliant skirt deflects under its own film pressure, `dh = C p(h)`; a
//! Newton iteration on that coupling (thesis Ch. 5) needs the sensitivity
//! `S = dp/dh` of the converged film. The discrete mass balance is linear in
//! `p` and `theta` for a given gap (module docs of `solver`),
//!
//! ```text
//! R(p, theta; h) = A(h) p + B(h) theta + r0(h) = 0,
//! ```
//!
//! and on the converged active set each node is either full (`theta = 1`,
//! unknown `p`) or ruptured (`p = p_cav`, unknown `theta`). Differentiating
//! with the active set held,
//!
//! ```text
//! J dz = -(dR/dh) dh,       J(:, c) = A(:, c) (full c) or B(:, c) (ruptured c),
//! ```
//!
//! and `dp = dz` on full nodes, 0 on ruptured ones (with the Reynolds exit
//! condition the rows of ruptured nodes are `dp = 0` instead). `dR/dh` is
//! sparse: the gap at node `c` enters only the local film coefficients of
//! `c`, hence the faces around it and its storage term, i.e. the rows of `c`
//! and its four neighbours. It is formed by forward differences of the
//! residual at the converged `(p, theta)` with the gaps of several nodes
//! perturbed at once: nodes whose row sets do not overlap share one
//! assembly (a greedy distance-2 colouring, Curtis, Powell and Reid 1974;
//! five or six colours on a grid), so the whole of `dR/dh` costs a handful
//! of assemblies whatever the grid. The film model is then differentiated
//! exactly as the solver evaluates it (tabulated or not), with no
//! derivative code per model. `S` itself costs one factorisation and one
//! pair of triangular solves per node, done for all nodes as one block
//! (`Multifrontal::solve_block_in_place`).

use super::{Cavitation, FilmProblem, FilmSolver, NONE, THETA_REGULARISATION};
use crate::{FilmError, LocalFilm};

/// Relative gap perturbation of the forward differences: near the square
/// root of the machine epsilon, so truncation (relative `1e-7` for a film
/// whose coefficients vary like `h^3`) and cancellation (`1e-16 / 1e-7`)
/// errors are both far below the accuracy a Newton coupling needs.
const RELATIVE_STEP: f64 = 1e-7;
/// Smallest absolute gap perturbation, m (a gap of exactly zero, where the
/// crests of a wavy surface meet the liner).
const MIN_STEP: f64 = 1e-14;

/// Buffers of [`FilmSolver::pressure_gap_jacobian`], built on first use.
pub(super) struct Workspace {
    /// Unknowns (rows) whose residual depends on the gap of each canonical
    /// node; empty for duplicates and for nodes that touch no unknown.
    pub(super) footprint: Vec<Vec<usize>>,
    /// Canonical nodes grouped by colour: no two nodes of a colour share a row.
    colours: Vec<Vec<usize>>,
    /// `dR/dh`, per canonical node in the order of its footprint.
    pub(super) d_residual: Vec<Vec<f64>>,
    gap: Vec<f64>,
    base: Vec<f64>,
    perturbed: Vec<f64>,
    /// The canonical nodes whose gap enters some row: the columns of `S`
    /// that are solved for (the others are zero).
    pub(super) columns: Vec<usize>,
    /// The block of right-hand sides, one per entry of `columns`,
    /// interleaved by unknown.
    pub(super) block: Vec<f64>,
    /// Scratch of the block solve.
    pub(super) block_work: Vec<f64>,
    /// Per unknown: whether the node is full (unknown `dp`).
    full: Vec<bool>,
    /// The film model at the unperturbed gap, per node (`node_film`).
    base_film: Vec<LocalFilm>,
    /// Per canonical node: whether the current colour perturbs its gap.
    changed: Vec<bool>,
}

impl Workspace {
    pub(super) fn new(solver: &FilmSolver) -> Self {
        let g = solver.grid;
        let (nx, ny) = (g.nx, g.ny);
        let n_nodes = g.len();
        let canonical = |i: usize, j: usize| {
            let (a, b) = g.canonical(i, j);
            g.index(a, b)
        };
        let mut footprint: Vec<Vec<usize>> = vec![Vec::new(); n_nodes];
        for j in 0..ny {
            for i in 0..nx {
                let c = canonical(i, j);
                // The node itself (its storage and its faces' rows) and the
                // nodes across each of its faces.
                let mut around = vec![(i, j)];
                if i > 0 {
                    around.push((i - 1, j));
                }
                if i + 1 < nx {
                    around.push((i + 1, j));
                }
                if ny > 1 && j > 0 {
                    around.push((i, j - 1));
                }
                if ny > 1 && j + 1 < ny {
                    around.push((i, j + 1));
                }
                for (a, b) in around {
                    let u = solver.unknown_of_node[canonical(a, b)];
                    if u != NONE && !footprint[c].contains(&u) {
                        footprint[c].push(u);
                    }
                }
            }
        }
        // Greedy colouring: a node takes the first colour not held by any
        // node sharing one of its rows.
        let n = solver.node_of_unknown.len();
        let mut nodes_of_row: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (c, rows) in footprint.iter().enumerate() {
            for &u in rows {
                nodes_of_row[u].push(c);
            }
        }
        let mut colour_of = vec![usize::MAX; n_nodes];
        let mut colours: Vec<Vec<usize>> = Vec::new();
        let mut taken = Vec::new();
        for c in 0..n_nodes {
            if footprint[c].is_empty() {
                continue;
            }
            taken.clear();
            for &u in &footprint[c] {
                for &d in &nodes_of_row[u] {
                    if colour_of[d] != usize::MAX {
                        taken.push(colour_of[d]);
                    }
                }
            }
            let colour = (0..).find(|k| !taken.contains(k)).expect("a free colour exists");
            if colour == colours.len() {
                colours.push(Vec::new());
            }
            colours[colour].push(c);
            colour_of[c] = colour;
        }
        let d_residual = footprint.iter().map(|f| vec![0.0; f.len()]).collect();
        let columns = (0..n_nodes).filter(|&c| !footprint[c].is_empty()).collect();
        Self {
            footprint,
            colours,
            d_residual,
            gap: vec![0.0; n_nodes],
            base: vec![0.0; n],
            perturbed: vec![0.0; n],
            columns,
            block: Vec::new(),
            block_work: Vec::new(),
            full: vec![true; n],
            base_film: Vec::with_capacity(n_nodes),
            changed: vec![false; n_nodes],
        }
    }
}

impl FilmSolver {
    /// The sensitivity of the last solution's pressure to the gap,
    /// `out[i + j n] = dp_i / dh_j` in Pa/m (`n` = grid nodes, column-major;
    /// the columns of periodic duplicates and the rows of edge nodes are
    /// zero), with the ruptured zone held as converged (module docs of
    /// `solver::sensitivity`).
    ///
    /// `problem` must be the problem of the last successful [`Self::solve`]
    /// (same gap, viscosity, speed and storage); the solution is left
    /// untouched. Costs a few assemblies, one numeric factorisation
    /// (counted) and one solve per node; allocates only on the first call.
    /// The viscosity is held fixed (a shear-thinning oil's dependence on the
    /// gap through the shear rate is left out).
    pub fn pressure_gap_jacobian(&mut self, problem: &FilmProblem<'_>, out: &mut [f64]) -> Result<(), FilmError> {
        let n_nodes = self.grid.len();
        if out.len() != n_nodes * n_nodes {
            return Err(FilmError::invalid(
                "sensitivity",
                format!("output holds {} values for {n_nodes} x {n_nodes} nodes", out.len()),
            ));
        }
        if !self.has_state {
            return Err(FilmError::invalid("sensitivity", "no converged solution: solve the film first"));
        }
        self.validate(problem)?;
        let mut ws = match self.sensitivity.take() {
            Some(ws) => ws,
            None => Box::new(Workspace::new(self)),
        };
        let result = self.fill_jacobian(problem, &mut ws, out);
        self.sensitivity = Some(ws);
        // Leave the assembly as the solution's (the fluxes and shear
        // reported afterwards read it).
        self.assemble(problem);
        result
    }

    /// `dR/dh` into `ws.d_residual` by coloured forward differences at the
    /// iterate `(q, theta)` of the solver, and `R` itself into `ws.base`.
    /// The row scaling is the solve's (assemble leaves it alone). Leaves the
    /// assembly at `pb`.
    pub(super) fn gap_derivative(&mut self, pb: &FilmProblem<'_>, ws: &mut Workspace) {
        self.assemble(pb);
        self.sys.residual(&self.q, &self.th, &mut ws.base);
        ws.base_film.clone_from(&self.node_film);
        for colour in 0..ws.colours.len() {
            ws.gap.copy_from_slice(pb.gap);
            for &c in &ws.colours[colour] {
                ws.gap[c] += (RELATIVE_STEP * pb.gap[c].abs()).max(MIN_STEP);
                ws.changed[c] = true;
            }
            let gap = std::mem::take(&mut ws.gap);
            let perturbed = FilmProblem { gap: &gap, ..*pb };
            self.assemble_changed(&perturbed, &ws.base_film, &ws.changed);
            self.sys.residual(&self.q, &self.th, &mut ws.perturbed);
            for &c in &ws.colours[colour] {
                let step = gap[c] - pb.gap[c];
                for (slot, &u) in ws.footprint[c].iter().enumerate() {
                    ws.d_residual[c][slot] = (ws.perturbed[u] - ws.base[u]) / step;
                }
                ws.changed[c] = false;
            }
            ws.gap = gap;
        }
        // Back to the unperturbed assembly (no node changed from base_film).
        self.assemble_changed(pb, &ws.base_film, &ws.changed);
    }

    fn fill_jacobian(&mut self, pb: &FilmProblem<'_>, ws: &mut Workspace, out: &mut [f64]) -> Result<(), FilmError> {
        let n_nodes = self.grid.len();
        let n = self.node_of_unknown.len();
        let p_scale = self.sys.p_scale;
        self.gap_derivative(pb, ws);
        // The Jacobian of the converged active set (as the last Newton step
        // of `newton` with the min function), scaled like the residual.
        let qc = self.p_cav / p_scale;
        let cav = self.options.cavitation;
        let sys = &self.sys;
        for u in 0..n {
            ws.full[u] = match cav {
                Cavitation::Jfo => self.q[u] - qc >= 1.0 - self.th[u],
                Cavitation::Reynolds => sys.fixed[u] || self.q[u] - qc >= ws.base[u],
                Cavitation::HalfSommerfeld => sys.fixed[u] || self.q[u] > qc,
                Cavitation::None => true,
            };
        }
        for c in 0..n {
            for e in sys.col_ptr[c]..sys.col_ptr[c + 1] {
                let r = sys.row_idx[e];
                let s = sys.scale[r];
                self.lu.values[e] = match cav {
                    Cavitation::Jfo if ws.full[c] => s * p_scale * sys.a[e],
                    Cavitation::Jfo => s * sys.b[e] + if r == c { THETA_REGULARISATION } else { 0.0 },
                    // Ruptured rows of the Reynolds condition read dp = 0.
                    Cavitation::Reynolds if !ws.full[r] => f64::from(r == c),
                    _ => s * p_scale * sys.a[e],
                };
            }
        }
        self.lu.factorize()?;
        self.counters.numeric_factorizations += 1;
        out.iter_mut().for_each(|v| *v = 0.0);
        // One right-hand side per node whose gap enters a row, solved as one
        // block (`rhs[u * m + column]`).
        let m = ws.columns.len();
        ws.block.clear();
        ws.block.resize(n * m, 0.0);
        for (column, &j) in ws.columns.iter().enumerate() {
            for (slot, &u) in ws.footprint[j].iter().enumerate() {
                let rupture_row = cav == Cavitation::Reynolds && !ws.full[u];
                ws.block[u * m + column] = if rupture_row { 0.0 } else { -ws.d_residual[j][slot] };
            }
        }
        self.lu.solve_block_in_place(&mut ws.block, m, &mut ws.block_work)?;
        for i in 0..n_nodes {
            let (a, b) = self.grid.canonical(i % self.grid.nx, i / self.grid.nx);
            let u = self.unknown_of_node[self.grid.index(a, b)];
            if u != NONE && ws.full[u] && !self.sys.fixed[u] {
                for (column, &j) in ws.columns.iter().enumerate() {
                    out[i + j * n_nodes] = p_scale * ws.block[u * m + column];
                }
            }
        }
        Ok(())
    }
}
