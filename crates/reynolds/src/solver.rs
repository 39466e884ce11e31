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

use crate::film_model::{FilmModel, LocalFilm};
use crate::grid::Grid;
use crate::multifrontal::GridLayout;
use crate::sparse::{LuKernel, SparseLu};
use crate::FilmError;

mod sensitivity;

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
    fn at(&self, k: usize) -> f64 {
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
    fn coefficients(&self, k: usize, film: &LocalFilm, gap: f64) -> (f64, f64) {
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
    fn content_coefficient(&self, k: usize) -> f64 {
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

/// Volumetric flow leaving the film through each edge, m^3/s (negative =
/// entering), measured on the faces between the edge nodes and the first
/// interior nodes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EdgeFlows {
    /// Out through x = 0.
    pub x_start: f64,
    /// Out through x = L.
    pub x_end: f64,
    /// Out through y = 0.
    pub y_start: f64,
    /// Out through y = W.
    pub y_end: f64,
    /// Out through the pressure reference node of a film with no edges.
    pub reference_node: f64,
    /// Sum of the edge faces' flows into the film (the supply of a starved
    /// inlet included), m^3/s, >= 0.
    pub total_in: f64,
    /// Sum of the edge faces' flows out of the film, m^3/s, >= 0.
    pub total_out: f64,
}

impl EdgeFlows {
    /// Net flow out of the film, m^3/s.
    pub fn net_out(&self) -> f64 {
        self.x_start + self.x_end + self.y_start + self.y_end + self.reference_node
    }
}

/// Integral results of a solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FilmSummary {
    /// Load, integral of `p - p_boundary` over the film, N.
    pub load: f64,
    /// Centre of pressure x, m (NaN if the load is zero).
    pub centre_x: f64,
    /// Centre of pressure y, m.
    pub centre_y: f64,
    /// Largest pressure, Pa.
    pub p_max: f64,
    /// x of the largest pressure, m.
    pub x_p_max: f64,
    /// y of the largest pressure, m.
    pub y_p_max: f64,
    /// Force the film exerts on the (flat) moving surface along +x, its
    /// traction integrated, N (negative: it resists the sliding).
    pub friction_moving: f64,
    /// The whole axial force the film exerts on the stationary surface
    /// along +x, N: its wall shear, the pressure on its groove flanks and on
    /// its slope ([`FilmSolver::stationary_traction`]). By momentum balance
    /// `-friction_moving`, computed independently.
    pub friction_stationary: f64,
    /// The wall shear alone on the stationary surface along +x, N.
    pub wall_shear_stationary: f64,
    /// Power the moving surface puts into the film, `-friction_moving U`, W.
    pub friction_power: f64,
    /// Power the squeeze puts into the film, `-sum (p - p_b) d(theta h_T)/dt`
    /// over the control volumes, W.
    pub squeeze_power: f64,
    /// Viscous dissipation, the integral of [`FilmSolver::dissipation_density`], W.
    /// Energy balance: `friction_power + squeeze_power`.
    pub dissipation: f64,
    /// Flows out through the edges.
    pub flows: EdgeFlows,
    /// Rate of change of the oil stored in the film, m^3/s.
    pub storage_rate: f64,
    /// Oil held in the control volumes, `sum A theta h_T`, m^3.
    pub oil_volume: f64,
    /// What the control volumes can hold, `sum A h_T`, m^3.
    pub gap_volume: f64,
    /// Area carrying oil, m^2.
    pub wetted_area: f64,
    /// Wetted share of the film's area.
    pub wetted_fraction: f64,
    /// Share of the area that has cavitated (ruptured film).
    pub cavitated_fraction: f64,
    /// Smallest nominal gap, m.
    pub min_gap: f64,
    /// Work done.
    pub stats: SolveStats,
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

    fn validate(&self, pb: &FilmProblem<'_>) -> Result<(), FilmError> {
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

    fn edge_of(&self, node: usize) -> Edge {
        let (i, j) = (node % self.grid.nx, node / self.grid.nx);
        if self.reference_node == Some(node) {
            Edge::Reference
        } else if !self.grid.periodic_x && i == 0 {
            Edge::XStart
        } else if !self.grid.periodic_x && i == self.grid.nx - 1 {
            Edge::XEnd
        } else if j == 0 {
            Edge::YStart
        } else {
            Edge::YEnd
        }
    }

    /// Evaluates the film model at nodes and faces and assembles `A`, `B`, `r0`.
    fn assemble(&mut self, pb: &FilmProblem<'_>) {
        let g = self.grid;
        let g = &g;
        let (nx, ny) = (g.nx, g.ny);
        let (dx, dy) = (g.dx(), g.dy());
        let cav = self.options.cavitation;
        let jfo = cav == Cavitation::Jfo;
        let upstream = if pb.speed >= 0.0 { Edge::XStart } else { Edge::XEnd };
        // Node values (duplicates take the canonical node's values).
        for j in 0..ny {
            for i in 0..nx {
                let k = g.index(i, j);
                let (ci, cj) = g.canonical(i, j);
                let c = g.index(ci, cj);
                self.gap[k] = pb.gap[c];
                self.mu[k] = pb.viscosity.at(c);
                self.node_film[k] = pb.model.local(pb.gap[c]);
            }
        }
        // Legacy wetting mask and edge film fractions.
        for k in 0..g.len() {
            self.wetted_mask[k] = match (jfo, pb.supply) {
                (false, Some(h_oil)) => self.gap[k] <= h_oil,
                _ => true,
            };
            self.boundary_theta[k] = 1.0;
        }
        if let (true, Some(h_oil)) = (jfo, pb.supply) {
            for k in 0..g.len() {
                if self.unknown_of_node[k] == NONE && self.grid.on_edge(k % nx, k / nx) && self.edge_of(k) == upstream {
                    let hc = self.node_film[k].couette_height;
                    self.boundary_theta[k] = if hc > 0.0 { (2.0 * h_oil / hc).min(1.0) } else { 1.0 };
                }
            }
        }
        for (u, f) in self.sys.fixed.iter_mut().enumerate() {
            *f = !self.wetted_mask[self.node_of_unknown[u]];
        }
        self.sys.a.iter_mut().for_each(|v| *v = 0.0);
        self.sys.b.iter_mut().for_each(|v| *v = 0.0);
        self.sys.r0.iter_mut().for_each(|v| *v = 0.0);
        let len_x = dy; // face length of an x-face
        let half_u = 0.5 * pb.speed;
        // x-faces: a = (i, j) -> b = (i+1, j).
        let rows_y = if g.periodic_y { ny - 1 } else { ny };
        for j in 0..rows_y {
            for i in 0..nx - 1 {
                let ka = g.index(i, j);
                let (bi, bj) = g.canonical(i + 1, j);
                let kb = g.index(bi, bj);
                let (na, nb) = (&self.node_film[ka], &self.node_film[kb]);
                let (g, hc) = face_coefficients(
                    na.conductance_x / (12.0 * self.mu[ka]),
                    nb.conductance_x / (12.0 * self.mu[kb]),
                    na.couette_height,
                    nb.couette_height,
                );
                let gf = g * len_x / dx;
                let cf = half_u * hc * len_x;
                self.gx[ka] = gf;
                self.cx[ka] = cf;
                // Film fraction entering from an upstream edge node: the flux
                // U/2 theta hc equals the supplied U h_oil.
                let k_up = if pb.speed >= 0.0 { ka } else { kb };
                self.theta_in_x[ka] = match (jfo, pb.supply) {
                    (true, Some(h_oil)) if self.unknown_of_node[k_up] == NONE && hc > 0.0 => {
                        if self.edge_of(k_up) == upstream {
                            (2.0 * h_oil / hc).min(1.0)
                        } else {
                            1.0
                        }
                    }
                    _ => 1.0,
                };
                self.add_face(ka, kb, gf, cf, self.theta_in_x[ka], pb, EAST, WEST);
            }
        }
        // y-faces: a = (i, j) -> b = (i, j+1); pressure flow only.
        if ny > 1 {
            let cols_x = if g.periodic_x { nx - 1 } else { nx };
            for j in 0..ny - 1 {
                for i in 0..cols_x {
                    let ka = g.index(i, j);
                    let (bi, bj) = g.canonical(i, j + 1);
                    let kb = g.index(bi, bj);
                    let (na, nb) = (&self.node_film[ka], &self.node_film[kb]);
                    let (g, _) = face_coefficients(
                        na.conductance_y / (12.0 * self.mu[ka]),
                        nb.conductance_y / (12.0 * self.mu[kb]),
                        0.0,
                        0.0,
                    );
                    let gf = g * dx / dy;
                    self.gy[ka] = gf;
                    self.add_face(ka, kb, gf, 0.0, 1.0, pb, NORTH, SOUTH);
                }
            }
        }
        // Storage.
        for u in 0..self.node_of_unknown.len() {
            self.content_rate[u] = 0.0;
            if self.sys.fixed[u] {
                continue;
            }
            let k = self.node_of_unknown[u];
            let film = self.node_film[k];
            let d = self.slots[u][DIAG];
            // d(theta h_T)/dt = theta_coef theta + constant (Storage docs);
            // legacy models carry theta = 1.
            let (theta_coef, constant) = pb.storage.coefficients(k, &film, self.gap[k]);
            if jfo {
                self.sys.b[d] += self.area[u] * theta_coef;
                self.sys.r0[u] += self.area[u] * constant;
            } else {
                self.sys.r0[u] += self.area[u] * (theta_coef + constant);
            }
            self.content_rate[u] = self.area[u] * pb.storage.content_coefficient(k);
        }
        // Fixed (unwetted) unknowns: p = p_boundary.
        for u in 0..self.node_of_unknown.len() {
            if self.sys.fixed[u] {
                self.sys.a[self.slots[u][DIAG]] = 1.0;
                self.sys.r0[u] = -pb.boundary_pressure;
            }
        }
        // Legacy models carry theta = 1: fold B into r0.
        if !jfo {
            let n = self.node_of_unknown.len();
            for c in 0..n {
                for e in self.sys.col_ptr[c]..self.sys.col_ptr[c + 1] {
                    self.sys.r0[self.sys.row_idx[e]] += self.sys.b[e];
                }
            }
        }
    }

    /// Adds face a -> b (slot `fwd` of a's column holds row b, slot `back` of
    /// b's column holds row a) with pressure coefficient `gf`, Couette
    /// coefficient `cf` and the upwind edge film fraction `theta_edge`.
    #[allow(clippy::too_many_arguments)]
    fn add_face(
        &mut self,
        ka: usize,
        kb: usize,
        gf: f64,
        cf: f64,
        theta_edge: f64,
        pb: &FilmProblem<'_>,
        fwd: usize,
        back: usize,
    ) {
        let ua = self.active(ka);
        let ub = self.active(kb);
        if ua == NONE && ub == NONE {
            return;
        }
        let pb_val = pb.boundary_pressure;
        // Pressure part: Q = gf (p_a - p_b) out of a, into b.
        if ua != NONE {
            self.sys.a[self.slots[ua][DIAG]] += gf;
            if ub != NONE {
                self.sys.a[self.slots[ub][back]] -= gf; // row a, column b
            } else {
                self.sys.r0[ua] -= gf * pb_val;
            }
        }
        if ub != NONE {
            self.sys.a[self.slots[ub][DIAG]] += gf;
            if ua != NONE {
                self.sys.a[self.slots[ua][fwd]] -= gf; // row b, column a
            } else {
                self.sys.r0[ub] -= gf * pb_val;
            }
        }
        if cf == 0.0 {
            return;
        }
        // Couette part: Q = cf theta_up, out of a, into b.
        let up_is_a = pb.speed >= 0.0;
        let u_up = if up_is_a { ua } else { ub };
        if u_up != NONE {
            // Column u_up: +cf in row a, -cf in row b.
            if up_is_a {
                self.sys.b[self.slots[ua][DIAG]] += cf;
                if ub != NONE {
                    self.sys.b[self.slots[ua][fwd]] -= cf;
                }
            } else {
                if ua != NONE {
                    self.sys.b[self.slots[ub][back]] += cf;
                }
                self.sys.b[self.slots[ub][DIAG]] -= cf;
            }
        } else {
            let flux = cf * theta_edge;
            if ua != NONE {
                self.sys.r0[ua] += flux;
            }
            if ub != NONE {
                self.sys.r0[ub] -= flux;
            }
        }
    }

    /// The unknown of node k if it takes part in the system (not an edge,
    /// not fixed by the wetting mask).
    #[inline]
    fn active(&self, k: usize) -> usize {
        let u = self.unknown_of_node[k];
        if u != NONE && !self.sys.fixed[u] {
            u
        } else {
            NONE
        }
    }

    fn set_scales(&mut self, pb: &FilmProblem<'_>) {
        let g = &self.grid;
        let mut mu_max: f64 = 0.0;
        let mut h_min = f64::INFINITY;
        for k in 0..g.len() {
            mu_max = mu_max.max(self.mu[k]);
            h_min = h_min.min(self.node_film[k].volume_height.max(1e-12));
        }
        let span = if g.ny > 1 { g.length.min(g.width) } else { g.length };
        let squeeze_max = match pb.storage {
            // The content term of a transient step moves oil, not pressure:
            // the squeeze rate alone sets the pressure scale.
            Storage::Squeeze(rate) | Storage::Transient { rate, .. } => match rate {
                NodeField::Uniform(v) => v.abs(),
                NodeField::PerNode(v) => v.iter().fold(0.0f64, |m, x| m.max(x.abs())),
            },
        };
        let hydro = 6.0 * mu_max * pb.speed.abs() * g.length / (h_min * h_min);
        let squeeze = 12.0 * mu_max * squeeze_max * span * span / (h_min * h_min * h_min);
        let p_scale = (pb.boundary_pressure - pb.cavitation_pressure).abs().max(hydro).max(squeeze);
        self.set_row_scales(if p_scale.is_finite() && p_scale > 0.0 { p_scale } else { 1.0 });
    }

    /// Sets the pressure scale P and the row scaling: one over the row's
    /// gross flux coefficient `A_kk P + sum |B_k.|`, so a scaled residual is
    /// a fraction of the flux through the node's faces and its round-off
    /// floor is a few machine epsilons whatever the regime.
    fn set_row_scales(&mut self, p_scale: f64) {
        self.sys.p_scale = p_scale;
        let n = self.node_of_unknown.len();
        for u in 0..n {
            let d = self.sys.a[self.slots[u][DIAG]];
            self.sys.scale[u] = if self.sys.fixed[u] { 1.0 } else { d * p_scale };
        }
        if self.sys.jfo {
            // A short transient step's content term would dwarf the fluxes
            // the tolerance is a fraction of; it enters only as far as its
            // round-off does (the content terms cancel to a few epsilon of
            // their size), so round-off never decides convergence.
            let round_off = (ROUND_OFF_MARGIN * f64::EPSILON / self.options.tolerance).min(1.0);
            for c in 0..n {
                for e in self.sys.col_ptr[c]..self.sys.col_ptr[c + 1] {
                    let r = self.sys.row_idx[e];
                    if !self.sys.fixed[r] {
                        let content = if r == c { self.content_rate[c] } else { 0.0 };
                        self.sys.scale[r] += (self.sys.b[e] - content).abs() + round_off * content;
                    }
                }
            }
        }
        for u in 0..n {
            let d = self.sys.scale[u];
            self.sys.scale[u] = if self.sys.fixed[u] {
                1.0 / p_scale
            } else if d > 0.0 {
                1.0 / d
            } else {
                1.0 / p_scale
            };
        }
    }

    /// Solves one film problem.
    pub fn solve(&mut self, problem: &FilmProblem<'_>, start: Start) -> Result<FilmSummary, FilmError> {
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
                let mut summary = self.solve(problem, Start::Cold)?;
                summary.stats.numeric_factorizations += used.0;
                summary.stats.symbolic_factorizations += used.1;
                self.counters.numeric_factorizations += used.0;
                self.counters.symbolic_factorizations += used.1;
                self.counters.warm_start_failures += 1;
                return Ok(summary);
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
        Ok(self.summarise(problem, stats))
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

    fn expand_fields(&mut self, pb: &FilmProblem<'_>) {
        let g = &self.grid;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                let (ci, cj) = g.canonical(i, j);
                let c = g.index(ci, cj);
                let u = self.unknown_of_node[c];
                if u == NONE {
                    self.p_node[k] = pb.boundary_pressure;
                    self.th_node[k] = self.edge_fraction(ci, cj, c, pb);
                } else {
                    self.p_node[k] = self.q[u] * self.sys.p_scale;
                    self.th_node[k] = self.th[u];
                }
            }
        }
        self.mark_bridged(pb);
    }

    /// Film fraction reported at an edge node (`c` canonical, at `(i, j)`):
    /// the supplied one on the upstream edge, elsewhere that of the nearest
    /// interior node, whose oil is what leaves through the edge (an edge
    /// node's own film fraction is no unknown of the problem).
    fn edge_fraction(&self, i: usize, j: usize, c: usize, pb: &FilmProblem<'_>) -> f64 {
        let g = &self.grid;
        let upstream = if pb.speed >= 0.0 { Edge::XStart } else { Edge::XEnd };
        if !g.on_edge(i, j) || self.edge_of(c) == upstream || self.options.cavitation != Cavitation::Jfo {
            return self.boundary_theta[c];
        }
        let ii = if g.periodic_x { i } else { i.clamp(1, g.nx - 2) };
        let jj = if g.ny == 1 || g.periodic_y { j } else { j.clamp(1, g.ny - 2) };
        let (a, b) = g.canonical(ii, jj);
        match self.unknown_of_node[g.index(a, b)] {
            NONE => self.boundary_theta[c],
            u => self.th[u],
        }
    }

    /// Marks the starved inlet's liner-borne layer as not bridging the gap.
    ///
    /// Upstream of the first full-film node of a line along the sliding
    /// direction, a starved JFO film is the oil layer the sliding surface
    /// carries (`theta h / 2 = h_oil`, App. C): it rides on that surface and
    /// does not touch the other, so it transmits no shear and dissipates
    /// nothing. Downstream of a full film, a film fraction below one is a
    /// ruptured film, whose streamers span the gap and shear in proportion to
    /// `theta` (Elrod-Adams). A flooded film has no such layer.
    fn mark_bridged(&mut self, pb: &FilmProblem<'_>) {
        self.bridged.iter_mut().for_each(|b| *b = true);
        let g = self.grid;
        if self.options.cavitation != Cavitation::Jfo || pb.supply.is_none() || pb.speed == 0.0 || g.periodic_x {
            return;
        }
        for j in 0..g.ny {
            for step in 0..g.nx {
                let i = if pb.speed > 0.0 { step } else { g.nx - 1 - step };
                let k = g.index(i, j);
                if self.th_node[k] >= FULL_FILM {
                    break;
                }
                self.bridged[k] = false;
            }
        }
    }

    /// Pressure gradient along x at node (i, j), Pa/m (second order, one-sided
    /// at non-periodic ends).
    fn dpdx(&self, i: usize, j: usize) -> f64 {
        self.nodal_dx(i, j, |k| self.p_node[k])
    }

    /// Derivative along x of a nodal field at node (i, j) ([`line_derivative`]).
    fn nodal_dx(&self, i: usize, j: usize, f: impl Fn(usize) -> f64) -> f64 {
        let g = &self.grid;
        line_derivative(|ii| f(g.index(ii, j)), i, g.nx, g.periodic_x, g.dx())
    }

    /// Pressure gradient along y at node (i, j), Pa/m (0 on a one-row grid).
    fn dpdy(&self, i: usize, j: usize) -> f64 {
        let g = &self.grid;
        if g.ny == 1 {
            return 0.0;
        }
        line_derivative(|jj| self.p_node[g.index(i, jj)], j, g.ny, g.periodic_y, g.dy())
    }

    /// Shear stresses (moving, stationary) at node (i, j) of the last solve, Pa.
    pub fn shear_stress(&self, i: usize, j: usize) -> (f64, f64) {
        let k = self.grid.index(i, j);
        let jfo = self.options.cavitation == Cavitation::Jfo;
        if !jfo && !self.wetted_mask[k] {
            return (0.0, 0.0);
        }
        let f = self.node_film[k];
        let couette = self.mu[k] * self.speed * self.shearing_fraction(k);
        let poiseuille = 0.5 * f.shear_pressure_height * self.dpdx(i, j);
        (-couette * f.shear_moving - poiseuille, couette * f.shear_stationary - poiseuille)
    }

    /// The share of node k's gap that oil bridges: the film fraction of a
    /// JFO film (0 in a starved inlet's layer), 1 for the legacy models.
    #[inline]
    fn shearing_fraction(&self, k: usize) -> f64 {
        match self.options.cavitation {
            Cavitation::Jfo if self.bridged[k] => self.th_node[k],
            Cavitation::Jfo => 0.0,
            _ if self.wetted_mask[k] => 1.0,
            _ => 0.0,
        }
    }

    /// The whole axial traction on the stationary surface at node (i, j) of
    /// the last solve, Pa along +x: its wall shear, the pressure on the groove
    /// flanks and the gauge pressure on its slope, `-(p - p_b) dh_T/dx`
    /// (module docs of [`crate::film_model`]).
    pub fn stationary_traction(&self, i: usize, j: usize) -> f64 {
        let k = self.grid.index(i, j);
        let f = self.node_film[k];
        let wall = self.shear_stress(i, j).1;
        let flank = self.mu[k] * self.speed * self.shearing_fraction(k) * f.flank_couette
            + f.flank_pressure_height * self.dpdx(i, j);
        let slope = self.nodal_dx(i, j, |k| self.node_film[k].volume_height);
        wall + flank - (self.p_node[k] - self.p_boundary) * slope
    }

    /// Viscous dissipation per unit area at node (i, j) of the last solve,
    /// W/m^2: `mu int |du/dz|^2 dz` of the local velocity profile (the
    /// [`LocalFilm`] dissipation coefficients), over the bridged share of
    /// the gap for the Couette part.
    pub fn dissipation_density(&self, i: usize, j: usize) -> f64 {
        let k = self.grid.index(i, j);
        if self.options.cavitation != Cavitation::Jfo && !self.wetted_mask[k] {
            return 0.0;
        }
        let f = self.node_film[k];
        let (mu, u) = (self.mu[k], self.speed);
        let (gx, gy) = (self.dpdx(i, j), self.dpdy(i, j));
        mu * u * u * self.shearing_fraction(k) * f.dissipation_couette
            + u * gx * f.dissipation_cross
            + (gx * gx * f.dissipation_x + gy * gy * f.dissipation_y) / mu
    }

    /// Flux through the x-face between (i, j) and (i+1, j), m^3/s, along +x.
    pub fn flux_x(&self, i: usize, j: usize) -> f64 {
        let g = &self.grid;
        let ka = g.index(i, j);
        let (bi, bj) = g.canonical(i + 1, j);
        let kb = g.index(bi, bj);
        let up = if self.speed >= 0.0 { ka } else { kb };
        let (ca, cb) = (g.canonical(i, j), (bi, bj));
        let ka = g.index(ca.0, ca.1);
        let theta_up = if self.unknown_of_node[up] == NONE { self.theta_in_x[ka] } else { self.th_node[up] };
        self.gx[ka] * (self.p_node[ka] - self.p_node[g.index(cb.0, cb.1)]) + self.cx[ka] * theta_up
    }

    /// Flux through the y-face between (i, j) and (i, j+1), m^3/s, along +y.
    pub fn flux_y(&self, i: usize, j: usize) -> f64 {
        let g = &self.grid;
        let (ai, aj) = g.canonical(i, j);
        let ka = g.index(ai, aj);
        let (bi, bj) = g.canonical(i, j + 1);
        self.gy[ka] * (self.p_node[ka] - self.p_node[g.index(bi, bj)])
    }

    /// Rate of change of the oil stored in the control volume of node (i, j)
    /// of the last solve, m^3/s (0 for edge nodes).
    pub fn storage_rate(&self, i: usize, j: usize, pb: &FilmProblem<'_>) -> f64 {
        let (ci, cj) = self.grid.canonical(i, j);
        let k = self.grid.index(ci, cj);
        let u = self.unknown_of_node[k];
        if u == NONE || self.sys.fixed[u] {
            return 0.0;
        }
        let theta = if self.options.cavitation == Cavitation::Jfo { self.th[u] } else { 1.0 };
        let (theta_coef, constant) = pb.storage.coefficients(k, &self.node_film[k], self.gap[k]);
        self.area[u] * (theta_coef * theta + constant)
    }

    /// Integral of `(p - p_boundary) w(x, y)` over the film, for loads with a
    /// weight (a journal bearing's force components, a moment arm).
    pub fn integrate_pressure(&self, w: impl Fn(f64, f64) -> f64) -> f64 {
        let g = &self.grid;
        let mut sum = 0.0;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let a = g.area_weight(i, j);
                if a != 0.0 {
                    sum += a * (self.p_node[g.index(i, j)] - self.p_boundary) * w(g.x(i), g.y(j));
                }
            }
        }
        sum
    }

    /// Moment of the load about the line x = `x_axis` (parallel to y), N m,
    /// positive when the load lies at larger x.
    pub fn moment_about_x(&self, x_axis: f64) -> f64 {
        self.integrate_pressure(|x, _| x - x_axis)
    }

    fn summarise(&self, pb: &FilmProblem<'_>, stats: SolveStats) -> FilmSummary {
        let g = &self.grid;
        let jfo = self.options.cavitation == Cavitation::Jfo;
        let tol_p = 1e-9 * self.sys.p_scale;
        let mut s = FilmSummary { stats, p_max: f64::NEG_INFINITY, min_gap: f64::INFINITY, ..Default::default() };
        let (mut mx, mut my, mut area_total) = (0.0, 0.0, 0.0);
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                let (x, y) = (g.x(i), g.y(j));
                let p = self.p_node[k];
                s.min_gap = s.min_gap.min(self.gap[k]);
                if p > s.p_max {
                    s.p_max = p;
                    s.x_p_max = x;
                    s.y_p_max = y;
                }
                let a = g.area_weight(i, j);
                if a == 0.0 {
                    continue;
                }
                area_total += a;
                let dp = p - pb.boundary_pressure;
                s.load += a * dp;
                mx += a * dp * x;
                my += a * dp * y;
                let (tm, ts) = self.shear_stress(i, j);
                s.friction_moving += a * tm;
                s.wall_shear_stationary += a * ts;
                s.friction_stationary += a * self.stationary_traction(i, j);
                s.dissipation += a * self.dissipation_density(i, j);
                let theta = self.th_node[k];
                let wetted = if jfo { theta > 0.5 || dp > tol_p } else { self.wetted_mask[k] };
                if wetted {
                    s.wetted_area += a;
                }
                let cavitated = match self.options.cavitation {
                    Cavitation::Jfo => theta < 1.0 - 1e-6,
                    Cavitation::None => false,
                    _ => {
                        self.wetted_mask[k]
                            && self.unknown_of_node[g.index(g.canonical(i, j).0, g.canonical(i, j).1)] != NONE
                            && p <= pb.cavitation_pressure + tol_p
                    }
                };
                if cavitated {
                    s.cavitated_fraction += a;
                }
            }
        }
        s.centre_x = mx / s.load;
        s.centre_y = my / s.load;
        s.wetted_fraction = s.wetted_area / area_total;
        s.cavitated_fraction /= area_total;
        // Edge flows on the faces next to edge nodes, storage over the unknowns.
        let rows_y = if g.periodic_y { g.ny - 1 } else { g.ny };
        for j in 0..rows_y {
            for i in 0..g.nx - 1 {
                let ka = g.index(i, j);
                let (bi, bj) = g.canonical(i + 1, j);
                let kb = g.index(bi, bj);
                self.add_edge_flow(&mut s.flows, ka, kb, self.flux_x(i, j));
            }
        }
        if g.ny > 1 {
            let cols_x = if g.periodic_x { g.nx - 1 } else { g.nx };
            for j in 0..g.ny - 1 {
                for i in 0..cols_x {
                    let ka = g.index(i, j);
                    let (bi, bj) = g.canonical(i, j + 1);
                    self.add_edge_flow(&mut s.flows, ka, g.index(bi, bj), self.flux_y(i, j));
                }
            }
        }
        for j in 0..g.ny {
            for i in 0..g.nx {
                if g.canonical(i, j) == (i, j) {
                    let rate = self.storage_rate(i, j, pb);
                    s.storage_rate += rate;
                    let k = g.index(i, j);
                    s.squeeze_power -= (self.p_node[k] - pb.boundary_pressure) * rate;
                    let u = self.unknown_of_node[k];
                    if u != NONE && !self.sys.fixed[u] {
                        let theta = if jfo { self.th[u] } else { 1.0 };
                        s.oil_volume += self.area[u] * theta * self.node_film[k].volume_height;
                        s.gap_volume += self.area[u] * self.node_film[k].volume_height;
                    }
                }
            }
        }
        s.friction_power = -s.friction_moving * pb.speed;
        s
    }

    fn add_edge_flow(&self, flows: &mut EdgeFlows, ka: usize, kb: usize, q_ab: f64) {
        let (ua, ub) = (self.active(ka), self.active(kb));
        let (edge_node, out) = match (ua == NONE, ub == NONE) {
            (true, false) if self.unknown_of_node[ka] == NONE => (ka, -q_ab),
            (false, true) if self.unknown_of_node[kb] == NONE => (kb, q_ab),
            _ => return,
        };
        let edge = self.edge_of(edge_node);
        if edge != Edge::Reference {
            if out > 0.0 {
                flows.total_out += out;
            } else {
                flows.total_in -= out;
            }
        }
        match edge {
            Edge::XStart => flows.x_start += out,
            Edge::XEnd => flows.x_end += out,
            Edge::YStart => flows.y_start += out,
            Edge::YEnd => flows.y_end += out,
            Edge::Reference => flows.reference_node += out,
        }
    }
}

/// The step of [`FilmSolver::solve_instant`] as a share of the film's
/// fastest time scale: the film fraction moves by about this share. Shorter
/// steps cost digits: the content term outweighs the fluxes by its inverse.
const INSTANT: f64 = 1e-3;

/// How many epsilon of a row's largest term its residual may keep from
/// round-off (the row scales keep that below the tolerance).
const ROUND_OFF_MARGIN: f64 = 64.0;

/// Film fraction from which a node counts as full film (the complementarity
/// solve meets `theta = 1` to its tolerance, not exactly).
const FULL_FILM: f64 = 1.0 - 1e-6;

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
struct Coarse {
    solver: FilmSolver,
    gap: Vec<f64>,
    viscosity: Vec<f64>,
    rate: Vec<f64>,
    fraction: Vec<f64>,
    volume: Vec<f64>,
    reference: Vec<f64>,
}

/// Derivative of the values `v(0..n)` of a line of nodes at node `i`, with
/// spacing `d`: central, second order; one-sided second order at the ends of
/// a non-periodic line (first order on a two-node line); a periodic line's
/// last node is its first.
fn line_derivative(v: impl Fn(usize) -> f64, i: usize, n: usize, periodic: bool, d: f64) -> f64 {
    if periodic {
        let m = n - 1;
        let ic = i % m;
        (v((ic + 1) % m) - v((ic + m - 1) % m)) / (2.0 * d)
    } else if n == 2 {
        (v(1) - v(0)) / d
    } else if i == 0 {
        (-3.0 * v(0) + 4.0 * v(1) - v(2)) / (2.0 * d)
    } else if i == n - 1 {
        (3.0 * v(i) - 4.0 * v(i - 1) + v(i - 2)) / (2.0 * d)
    } else {
        (v(i + 1) - v(i - 1)) / (2.0 * d)
    }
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
    fn start_from_coarse(&mut self, pb: &FilmProblem<'_>) -> Result<Option<(usize, f64)>, FilmError> {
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

/// The assembled, row-scaled operator of one solve:
/// `R~ = s .* (A (P q) + B theta + r0)` with `q = p / P`.
struct System {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Pressure coefficients, Pa -> m^3/s.
    a: Vec<f64>,
    /// Film-fraction coefficients (Couette and storage), m^3/s.
    b: Vec<f64>,
    /// Constant part (edges, supply, storage of legacy models), m^3/s.
    r0: Vec<f64>,
    /// Row scaling `1 / (A_kk P)`.
    scale: Vec<f64>,
    /// Unknowns held at the boundary pressure (legacy unwetted nodes).
    fixed: Vec<bool>,
    /// Pressure scale P, Pa.
    p_scale: f64,
    /// Whether `theta` is an unknown.
    jfo: bool,
}

impl System {
    fn n(&self) -> usize {
        self.r0.len()
    }

    /// Scaled mass residual at `(q, th)`.
    fn residual(&self, q: &[f64], th: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.r0);
        let p = self.p_scale;
        for c in 0..q.len() {
            let pc = p * q[c];
            if self.jfo {
                let tc = th[c];
                for e in self.col_ptr[c]..self.col_ptr[c + 1] {
                    out[self.row_idx[e]] += self.a[e] * pc + self.b[e] * tc;
                }
            } else {
                for e in self.col_ptr[c]..self.col_ptr[c + 1] {
                    out[self.row_idx[e]] += self.a[e] * pc;
                }
            }
        }
        for (o, s) in out.iter_mut().zip(&self.scale) {
            *o *= s;
        }
    }
}

/// Newton workspace, one entry per unknown.
struct Work {
    res: Vec<f64>,
    fb: Vec<f64>,
    res_t: Vec<f64>,
    fb_t: Vec<f64>,
    q_t: Vec<f64>,
    th_t: Vec<f64>,
    z: Vec<f64>,
    dth: Vec<f64>,
    ga: Vec<f64>,
    gb: Vec<f64>,
    eliminate_theta: Vec<bool>,
}

impl Work {
    fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Self {
            res: v(),
            fb: v(),
            res_t: v(),
            fb_t: v(),
            q_t: v(),
            th_t: v(),
            z: v(),
            dth: v(),
            ga: v(),
            gb: v(),
            eliminate_theta: vec![true; n],
        }
    }
}

#[derive(Clone, Copy)]
struct Limits {
    /// Scaled cavitation pressure.
    qc: f64,
    tol: f64,
    max_iterations: usize,
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `None` and `half-sommerfeld`: one linear solve with `theta = 1`.
fn solve_linear(
    sys: &System,
    lu: &mut SparseLu,
    w: &mut Work,
    q: &mut [f64],
    th: &mut [f64],
    clip: bool,
    lim: Limits,
) -> Result<usize, FilmError> {
    let n = sys.n();
    for c in 0..n {
        for e in sys.col_ptr[c]..sys.col_ptr[c + 1] {
            lu.values[e] = sys.scale[sys.row_idx[e]] * sys.p_scale * sys.a[e];
        }
    }
    lu.factorize()?;
    // theta = 1: the film-fraction terms join the constant part (for the
    // legacy models they are already folded into r0).
    w.z.copy_from_slice(&sys.r0);
    if sys.jfo {
        for c in 0..n {
            for e in sys.col_ptr[c]..sys.col_ptr[c + 1] {
                w.z[sys.row_idx[e]] += sys.b[e];
            }
        }
    }
    for u in 0..n {
        w.z[u] *= -sys.scale[u];
    }
    lu.solve_in_place(&mut w.z)?;
    q.copy_from_slice(&w.z);
    if clip {
        for (u, v) in q.iter_mut().enumerate() {
            if !sys.fixed[u] && *v < lim.qc {
                *v = lim.qc;
            }
        }
    }
    th.iter_mut().for_each(|t| *t = 1.0);
    Ok(1)
}

/// Armijo sufficient-decrease factor of the line search.
const ARMIJO: f64 = 1e-4;
/// Diagonal added to the film-fraction column of a ruptured node, in units
/// of the scaled matrix (whose rows are of order one).
const THETA_REGULARISATION: f64 = 1e-10;

/// Smallest line-search step before the step is taken anyway.
const MIN_STEP: f64 = 1e-10;
/// Shortest active-set step tried before the iteration is taken to cycle.
const MIN_STEP_ACTIVE_SET: f64 = 1.0 / 64.0;

/// Nonlinear complementarity function: `phi(a, b) = 0` iff `a, b >= 0, ab = 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ncp {
    /// `min(a, b)`: its Newton method is the primal-dual active-set method.
    Min,
    /// `a + b - sqrt(a^2 + b^2)`: smooth away from the origin, so a line
    /// search on its merit function converges globally.
    FischerBurmeister,
}

impl Ncp {
    #[inline]
    fn value(self, a: f64, b: f64) -> f64 {
        match self {
            Self::Min => a.min(b),
            Self::FischerBurmeister => fischer_burmeister(a, b),
        }
    }

    /// Partial derivatives (in `a`, in `b`).
    #[inline]
    fn derivatives(self, a: f64, b: f64) -> (f64, f64) {
        match self {
            Self::Min => {
                if a < b {
                    (1.0, 0.0)
                } else {
                    (0.0, 1.0)
                }
            }
            Self::FischerBurmeister => fb_derivatives(a, b),
        }
    }
}

/// Active-set iterations after which the iteration is taken to cycle and
/// hands over to the line-searched Fischer-Burmeister phase. Its merit is not
/// monotone (a wrong guess of the ruptured zone gives wild film fractions for
/// one iteration), so only the count is watched; a starved 60 x 30 inlet
/// needed 11.
const ACTIVE_SET_LIMIT: usize = 30;

/// Semismooth Newton for the two complementarity models.
///
/// * `jfo = false` (Reynolds condition): unknown `q = p / P`, complementarity
///   between `q - q_cav` and the scaled mass residual `R~(q)`.
/// * `jfo = true` (JFO): unknowns `q` and `theta`, `R~(q, theta) = 0` and
///   complementarity between `q - q_cav` and `1 - theta`.
///
/// The iteration starts with the `min` function, i.e. the primal-dual
/// active-set method: a full step solves the mass balance exactly with each
/// node either full (`theta = 1`) or ruptured (`p = p_cav`), and the method
/// ends, exactly, as soon as no node changes side; for the M-matrices of a
/// smooth film it converges in a few iterations from the half-Sommerfeld
/// start. Steps that raise the merit `|R|^2 + |min|^2` are shortened
/// (Armijo); when even a 1/64 step does not lower it, or after
/// [`ACTIVE_SET_LIMIT`] iterations, the active-set iteration is cycling
/// (seen with waviness, whose Couette height differs from its volume height,
/// so the matrix is no M-matrix), and it continues with the
/// Fischer-Burmeister function and an Armijo line search.
fn newton(
    sys: &System,
    lu: &mut SparseLu,
    w: &mut Work,
    q: &mut [f64],
    th: &mut [f64],
    lim: Limits,
    jfo: bool,
) -> Result<usize, FilmError> {
    let n = sys.n();
    let p = sys.p_scale;
    if !jfo {
        th.iter_mut().for_each(|t| *t = 1.0);
    }
    let evaluate = |ncp: Ncp, q: &[f64], th: &[f64], res: &mut [f64], g: &mut [f64]| -> f64 {
        sys.residual(q, th, res);
        let mut m = 0.0;
        for u in 0..n {
            g[u] = if jfo {
                m += res[u] * res[u];
                ncp.value(q[u] - lim.qc, 1.0 - th[u])
            } else if sys.fixed[u] {
                res[u]
            } else {
                ncp.value(q[u] - lim.qc, res[u])
            };
            m += g[u] * g[u];
        }
        0.5 * m
    };
    let mut ncp = Ncp::Min;
    let mut psi = evaluate(ncp, q, th, &mut w.res, &mut w.fb);
    for iter in 0..=lim.max_iterations {
        let comp = max_abs(&w.fb);
        let mass = if jfo {
            max_abs(&w.res)
        } else {
            // Only where the film is full must the residual vanish.
            (0..n).filter(|&u| q[u] > lim.qc).fold(0.0f64, |m, u| m.max(w.res[u].abs()))
        };
        if (!jfo || mass <= lim.tol) && comp <= lim.tol {
            return Ok(iter);
        }
        if iter == lim.max_iterations {
            return Err(FilmError::NotConverged {
                iterations: iter,
                mass_residual: mass,
                complementarity_residual: comp,
                tolerance: lim.tol,
            });
        }
        if jfo {
            for u in 0..n {
                let (ga, gb) = ncp.derivatives(q[u] - lim.qc, 1.0 - th[u]);
                w.ga[u] = ga;
                w.gb[u] = gb;
                w.eliminate_theta[u] = gb >= ga;
                w.z[u] = -w.res[u];
            }
            // Column c of the reduced matrix is alpha P A(:, c) + beta B(:, c),
            // row-scaled; the eliminated increment's known part goes to the rhs.
            for c in 0..n {
                let (ga, gb, g) = (w.ga[c], w.gb[c], w.fb[c]);
                let (alpha, beta, wa, wb) =
                    if w.eliminate_theta[c] { (1.0, ga / gb, 0.0, -g / gb) } else { (gb / ga, 1.0, g / ga, 0.0) };
                // A ruptured node that neither moves oil nor stores it (no
                // sliding, no squeeze) has an empty film-fraction column; a
                // tiny diagonal keeps the step defined (theta unchanged when
                // nothing acts on it, a jump to a full film when something
                // does) without changing any converged solution.
                let regularise = if w.eliminate_theta[c] { 0.0 } else { THETA_REGULARISATION };
                for e in sys.col_ptr[c]..sys.col_ptr[c + 1] {
                    let r = sys.row_idx[e];
                    let s = sys.scale[r];
                    let (a, b) = (p * sys.a[e], sys.b[e]);
                    lu.values[e] = s * (alpha * a + beta * b) + if r == c { regularise } else { 0.0 };
                    w.z[r] += s * (wa * a + wb * b);
                }
            }
        } else {
            // Rows: ga e_k + gw s_k P A(k, :).
            for u in 0..n {
                let (ga, gw) = if sys.fixed[u] { (0.0, 1.0) } else { ncp.derivatives(q[u] - lim.qc, w.res[u]) };
                w.ga[u] = ga;
                w.gb[u] = gw;
                w.z[u] = -w.fb[u];
            }
            for c in 0..n {
                for e in sys.col_ptr[c]..sys.col_ptr[c + 1] {
                    let r = sys.row_idx[e];
                    let diag = if r == c { w.ga[r] } else { 0.0 };
                    lu.values[e] = w.gb[r] * sys.scale[r] * p * sys.a[e] + diag;
                }
            }
        }
        lu.factorize()?;
        lu.solve_in_place(&mut w.z)?;
        if jfo {
            for u in 0..n {
                let (ga, gb, g) = (w.ga[u], w.gb[u], w.fb[u]);
                if w.eliminate_theta[u] {
                    w.dth[u] = (g + ga * w.z[u]) / gb;
                } else {
                    w.dth[u] = w.z[u];
                    w.z[u] = (gb * w.dth[u] - g) / ga;
                }
            }
        } else {
            w.dth.iter_mut().for_each(|d| *d = 0.0);
        }
        let mut t = 1.0;
        let mut stalled = false;
        loop {
            for u in 0..n {
                w.q_t[u] = q[u] + t * w.z[u];
                w.th_t[u] = th[u] + t * w.dth[u];
            }
            let psi_t = evaluate(ncp, &w.q_t, &w.th_t, &mut w.res_t, &mut w.fb_t);
            let decreased = psi_t <= (1.0 - ARMIJO * t) * psi;
            if ncp == Ncp::Min && !decreased && t < MIN_STEP_ACTIVE_SET {
                // The active-set step does not lower the merit even when
                // shortened: it is cycling between two guesses of the
                // ruptured zone. Hand over to Fischer-Burmeister.
                stalled = true;
                break;
            }
            let accept = decreased || (ncp == Ncp::FischerBurmeister && t < MIN_STEP);
            if accept {
                psi = psi_t;
                q.copy_from_slice(&w.q_t);
                th.copy_from_slice(&w.th_t);
                std::mem::swap(&mut w.res, &mut w.res_t);
                std::mem::swap(&mut w.fb, &mut w.fb_t);
                break;
            }
            t *= 0.5;
        }
        if ncp == Ncp::Min && (stalled || iter + 1 >= ACTIVE_SET_LIMIT) {
            // Project onto the feasible box before the globalised phase.
            for u in 0..n {
                q[u] = q[u].max(lim.qc);
                th[u] = th[u].clamp(0.0, 1.0);
            }
            ncp = Ncp::FischerBurmeister;
            psi = evaluate(ncp, q, th, &mut w.res, &mut w.fb);
        }
    }
    unreachable!("the loop returns at max_iterations")
}

/// Pressure-flow coefficient and Couette height of the face between two
/// nodes with local coefficients `g = conductance / (12 mu)` and Couette
/// heights `hc`: each node's half of the dual cell carries its own film, and
/// the flux through the two halves in series is continuous, so
///
/// ```text
/// g_face  = 2 g_a g_b / (g_a + g_b)                  (harmonic mean)
/// hc_face = (hc_a g_b + hc_b g_a) / (g_a + g_b)      (conductance-weighted)
/// ```
///
/// (the homogenisation of Section 5 over two half cells). For a smooth gap
/// both differ from the thesis's face average (Eq. 3.12-3.14: average the gap,
/// then cube it) by O(dx^2), so the scheme stays second order; for a gap
/// that steps between two nodes (a pocket, a groove, a skirt edge) it is
/// exact where the thesis's average smears the step over a cell and
/// overestimates the conductance of the narrow side by up to (1 + H)^3 / 8.
#[inline]
fn face_coefficients(ga: f64, gb: f64, hca: f64, hcb: f64) -> (f64, f64) {
    let sum = ga + gb;
    if sum > 0.0 {
        (2.0 * ga * gb / sum, (hca * gb + hcb * ga) / sum)
    } else {
        (0.0, 0.5 * (hca + hcb))
    }
}

/// Fischer-Burmeister function: zero iff `a >= 0, b >= 0, a b = 0`.
#[inline]
pub(crate) fn fischer_burmeister(a: f64, b: f64) -> f64 {
    a + b - a.hypot(b)
}

/// Derivatives of [`fischer_burmeister`] in `a` and `b`; at the kink (0, 0)
/// the element of the generalised Jacobian along the diagonal direction.
#[inline]
fn fb_derivatives(a: f64, b: f64) -> (f64, f64) {
    let r = a.hypot(b);
    if r < 1e-300 {
        let v = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
        (v, v)
    } else {
        (1.0 - a / r, 1.0 - b / r)
    }
}
