//! Assembly of the discrete mass balance and its scaling.
//!
//! For a given gap the mass balance of every control volume is linear in the
//! pressure and the film fraction (module docs of `solver`),
//!
//! ```text
//! R = A p + B theta + r0,
//! ```
//!
//! with `A` symmetric. `assemble` evaluates the film model at every node, forms
//! the face coefficients `G_ab` and `C_ab` (harmonic and conductance-weighted
//! means, [`face_coefficients`]) and adds each face to the columns of its two
//! nodes in the five slots (diagonal, E, W, N, S) of the fixed pattern, so the
//! symbolic factorisation of the first solve serves all later ones.
//!
//! The unknowns are scaled, `q = p / P`, and each row by `s_k = 1 / (A_kk P)`,
//! so that the Newton iteration sees rows of order one whatever the film's
//! pressure level: [`System`] holds `R~ = s .* (A (P q) + B theta + r0)`.
//! `set_scales` picks `P` for a cold start, `set_row_scales` keeps a given one
//! (a warm start keeps the converged solution's scale).

use super::{Cavitation, Edge, FilmProblem, FilmSolver, NodeField, Storage, DIAG, EAST, NONE, NORTH, SOUTH, WEST};

/// How many epsilon of a row's largest term its residual may keep from
/// round-off (the row scales keep that below the tolerance).
const ROUND_OFF_MARGIN: f64 = 64.0;

impl FilmSolver {
    pub(super) fn edge_of(&self, node: usize) -> Edge {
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
    pub(super) fn assemble(&mut self, pb: &FilmProblem<'_>) {
        self.assemble_reusing(pb, None);
    }

    /// As [`Self::assemble`], where the gap differs only at the canonical
    /// nodes marked in `changed` from the gap at which the film model gave
    /// `base_film` (per node, as `node_film`): the model is evaluated at
    /// those nodes only. It is a pure function of the gap, so the assembly is
    /// the full one's to the bit; the gap sensitivity's coloured differences
    /// change a few nodes per assembly, and the model's lookups were the
    /// largest share of a cycle's time.
    pub(super) fn assemble_changed(&mut self, pb: &FilmProblem<'_>, base_film: &[crate::LocalFilm], changed: &[bool]) {
        self.assemble_reusing(pb, Some((base_film, changed)));
    }

    /// The node values (duplicates take the canonical node's values), the
    /// film model evaluated where `reuse` does not give it, then the rest of
    /// the assembly.
    fn assemble_reusing(&mut self, pb: &FilmProblem<'_>, reuse: Option<(&[crate::LocalFilm], &[bool])>) {
        let g = self.grid;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                let (ci, cj) = g.canonical(i, j);
                let c = g.index(ci, cj);
                self.gap[k] = pb.gap[c];
                self.mu[k] = pb.viscosity.at(c);
                self.node_film[k] = match reuse {
                    Some((base, changed)) if !changed[c] => base[k],
                    _ => pb.model.local(pb.gap[c]),
                };
            }
        }
        self.assemble_from_nodes(pb);
    }

    /// The assembly from the node values `gap`, `mu` and `node_film`.
    fn assemble_from_nodes(&mut self, pb: &FilmProblem<'_>) {
        let g = self.grid;
        let g = &g;
        let (nx, ny) = (g.nx, g.ny);
        let (dx, dy) = (g.dx(), g.dy());
        let cav = self.options.cavitation;
        let jfo = cav == Cavitation::Jfo;
        let upstream = if pb.speed >= 0.0 { Edge::XStart } else { Edge::XEnd };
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
    pub(super) fn active(&self, k: usize) -> usize {
        let u = self.unknown_of_node[k];
        if u != NONE && !self.sys.fixed[u] {
            u
        } else {
            NONE
        }
    }

    pub(super) fn set_scales(&mut self, pb: &FilmProblem<'_>) {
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
    pub(super) fn set_row_scales(&mut self, p_scale: f64) {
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
}

/// The assembled, row-scaled operator of one solve:
/// `R~ = s .* (A (P q) + B theta + r0)` with `q = p / P`.
pub(super) struct System {
    pub(super) col_ptr: Vec<usize>,
    pub(super) row_idx: Vec<usize>,
    /// Pressure coefficients, Pa -> m^3/s.
    pub(super) a: Vec<f64>,
    /// Film-fraction coefficients (Couette and storage), m^3/s.
    pub(super) b: Vec<f64>,
    /// Constant part (edges, supply, storage of legacy models), m^3/s.
    pub(super) r0: Vec<f64>,
    /// Row scaling `1 / (A_kk P)`.
    pub(super) scale: Vec<f64>,
    /// Unknowns held at the boundary pressure (legacy unwetted nodes).
    pub(super) fixed: Vec<bool>,
    /// Pressure scale P, Pa.
    pub(super) p_scale: f64,
    /// Whether `theta` is an unknown.
    pub(super) jfo: bool,
}

impl System {
    pub(super) fn n(&self) -> usize {
        self.r0.len()
    }

    /// Scaled mass residual at `(q, th)`.
    pub(super) fn residual(&self, q: &[f64], th: &[f64], out: &mut [f64]) {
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
