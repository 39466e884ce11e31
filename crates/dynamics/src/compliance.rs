//! Skirt compliance: the elastic part of the film gap, `dh = C p_total`
//! (MODEL.md Section 8; thesis Ch. 3.5 Eq. 3.18 and Ch. 5 Eq. 5.14-5.21).
//!
//! # Grid and sign conventions
//!
//! Each skirt side (thrust, anti-thrust) carries its own Reynolds film grid of
//! `nx x ny` nodes ([`SkirtGrid`]):
//!
//! * `z` axial, from the skirt top (`z = 0`, the ring-belt end) down to the
//!   skirt bottom `z = L_s`, `z_i = i L_s / (nx - 1)`;
//! * `s = R theta` the circumferential arc across the side, **centred on the
//!   thrust line**: `s_j = -b/2 + j b / (ny - 1)` (`s = 0` when `ny == 1`, an
//!   infinitely wide film in cylindrical bending). The Reynolds crate's
//!   `y in [0, b]` is `s + b/2`;
//! * node `(i, j)` has the flat index `j * nx + i` (as the Reynolds grid);
//! * nodal area `A_i`: the trapezoidal weight `w_x(i) w_y(j)` (half cells on the
//!   edges), the same weights the film integrates its forces with, so
//!   `sum_i p_i A_i` is the side force.
//!
//! `dh` positive opens the gap: positive pressure pushes the skirt towards the
//! piston axis (inward), and the inward deflection is `dh`.
//!
//! # What C is
//!
//! [`ComplianceMatrix`] is defined per node **pressure** (m/Pa):
//!
//! ```text
//! dh_i = sum_j C_ij p_j,        C = G diag(A),
//! ```
//!
//! where `G` (m/N) is the **force-based** compliance: `G_ij` is the deflection at
//! node `i` under a unit radial force at node `j`. The film's pressure acts on
//! the structure as the lumped nodal forces `F_j = p_j A_j` (thesis Eq. 3.18's
//! `p_i` on the node's area). Maxwell-Betti reciprocity says `G = G^T`; `C`
//! itself is symmetric only on a uniform-area grid, so every symmetry check
//! here is made on `G`.
//!
//! # Sources of C
//!
//! * a condensed FE model: [`ComplianceMatrix::from_fe`] interpolates a force-
//!   based FE compliance (m/N on FE nodes) onto the film grid with the
//!   energy-conjugate pair `u_grid = W u_fe`, `F_fe = W^T F_grid`, hence
//!   `G_grid = W G_fe W^T` ([`InterpolationWeights`]);
//! * the built-in structural model of the skirt side, [`SkirtShell`] /
//!   [`PlateOnFoundation`] (a shallow cylindrical shell segment as a Kirchhoff
//!   plate on the Winkler foundation of its hoop membrane stiffness, solved by
//!   conforming Bogner-Fox-Schmit finite elements on the film grid);
//! * the local "support stiffness" simplification
//!   [`ComplianceMatrix::local_support`]: `dh_i = p_i / k_s`.
//!
//! [`ReducedCompliance`] is the modal (truncated eigen-) form with its error.

use thiserror::Error;

/// Errors of the compliance models.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ComplianceError {
    /// A parameter is out of range.
    #[error("invalid {what}: {why}")]
    Invalid {
        /// The parameter.
        what: &'static str,
        /// Why it is rejected.
        why: String,
    },
    /// Two sizes that must agree do not.
    #[error("size mismatch in {what}: expected {expected}, got {got}")]
    Size {
        /// The quantity.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// The structure can move as a rigid body (stiffness matrix singular).
    #[error(
        "the skirt model is not held against rigid-body motion (stiffness matrix singular at equation {equation}); \
         support an edge or keep the hoop foundation"
    )]
    Unsupported {
        /// The equation whose pivot vanished.
        equation: usize,
    },
    /// A film node lies too far outside the FE nodes to be interpolated.
    #[error(
        "film node {node} at z = {z_m:.6} m, s = {s_m:.6} m lies {distance_m:.3e} m outside the FE nodes \
         (at most {allowed_m:.3e} m allowed)"
    )]
    OutsideFeNodes {
        /// Film node index.
        node: usize,
        /// Its axial coordinate, m.
        z_m: f64,
        /// Its arc coordinate, m.
        s_m: f64,
        /// How far outside, m.
        distance_m: f64,
        /// The allowed distance, m.
        allowed_m: f64,
    },
    /// The FE nodes cannot carry a planar interpolation.
    #[error("degenerate FE nodes: {0}")]
    DegenerateFeNodes(String),
    /// The symmetric eigen-decomposition failed.
    #[error("the eigen-decomposition of the compliance did not converge")]
    EigenNoConvergence,
}

fn invalid(what: &'static str, why: impl Into<String>) -> ComplianceError {
    ComplianceError::Invalid { what, why: why.into() }
}

fn positive(what: &'static str, v: f64) -> Result<f64, ComplianceError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(what, format!("{v}; must be positive and finite")))
    }
}

fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), ComplianceError> {
    if expected == got {
        Ok(())
    } else {
        Err(ComplianceError::Size { what, expected, got })
    }
}

// ---------------------------------------------------------------------------
// Grid
// ---------------------------------------------------------------------------

/// The film grid of one skirt side, as the structure sees it (see the module
/// doc for the coordinates and the flat index).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkirtGrid {
    /// Nodes along the skirt axis z, at least 2.
    pub nx: usize,
    /// Nodes across the side (arc s), 1 (infinitely wide) or at least 2.
    pub ny: usize,
    /// Skirt length L_s, m.
    pub skirt_length_m: f64,
    /// Arc width b = R * (arc angle) of the side, m (the strip width if `ny == 1`).
    pub arc_width_m: f64,
}

/// Most nodes a skirt side's compliance grid may have: the compliance is a
/// dense matrix, `n^2` doubles (20,000 nodes: 3.2 GB per side).
pub const MAX_DENSE_NODES: usize = 20_000;

impl SkirtGrid {
    /// A validated grid.
    pub fn new(nx: usize, ny: usize, skirt_length_m: f64, arc_width_m: f64) -> Result<Self, ComplianceError> {
        if nx < 2 {
            return Err(invalid("grid.nx", format!("{nx} nodes; need at least 2")));
        }
        if ny == 0 {
            return Err(invalid("grid.ny", "0 nodes; need 1 (infinitely wide) or at least 2"));
        }
        if nx.checked_mul(ny).is_none_or(|n| n > MAX_DENSE_NODES) {
            return Err(invalid(
                "grid",
                format!("more than {MAX_DENSE_NODES} nodes: a dense compliance would not fit"),
            ));
        }
        positive("grid.skirt_length_m", skirt_length_m)?;
        positive("grid.arc_width_m", arc_width_m)?;
        Ok(Self { nx, ny, skirt_length_m, arc_width_m })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Always false for a valid grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Axial spacing, m.
    pub fn dz(&self) -> f64 {
        self.skirt_length_m / (self.nx - 1) as f64
    }

    /// Arc spacing, m (the width when `ny == 1`).
    pub fn ds(&self) -> f64 {
        if self.ny == 1 {
            self.arc_width_m
        } else {
            self.arc_width_m / (self.ny - 1) as f64
        }
    }

    /// Axial coordinate of column i (0 at the skirt top), m.
    pub fn z(&self, i: usize) -> f64 {
        i as f64 * self.dz()
    }

    /// Arc coordinate of row j (0 on the thrust line), m.
    pub fn s(&self, j: usize) -> f64 {
        if self.ny == 1 {
            0.0
        } else {
            -0.5 * self.arc_width_m + j as f64 * self.ds()
        }
    }

    /// Flat index of node (i, j).
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }

    /// Trapezoidal area of node (i, j), m^2.
    pub fn area(&self, i: usize, j: usize) -> f64 {
        let wx = if i == 0 || i == self.nx - 1 { 0.5 * self.dz() } else { self.dz() };
        let wy = if self.ny == 1 {
            self.arc_width_m
        } else if j == 0 || j == self.ny - 1 {
            0.5 * self.ds()
        } else {
            self.ds()
        };
        wx * wy
    }

    /// Node coordinates (z, s) in flat order, m.
    pub fn node_coordinates(&self) -> (Vec<f64>, Vec<f64>) {
        let mut z = Vec::with_capacity(self.len());
        let mut s = Vec::with_capacity(self.len());
        for j in 0..self.ny {
            for i in 0..self.nx {
                z.push(self.z(i));
                s.push(self.s(j));
            }
        }
        (z, s)
    }

    /// Nodal areas in flat order, m^2 (they sum to L_s b).
    pub fn nodal_areas(&self) -> Vec<f64> {
        let mut a = Vec::with_capacity(self.len());
        for j in 0..self.ny {
            for i in 0..self.nx {
                a.push(self.area(i, j));
            }
        }
        a
    }
}

// ---------------------------------------------------------------------------
// The compliance matrix
// ---------------------------------------------------------------------------

/// Dense compliance of one skirt side, per node pressure (m/Pa):
/// `dh_i = sum_j C_ij p_j` (module doc). Holds the nodes it belongs to: their
/// coordinates `z_i, s_i` (m) and areas `A_i` (m^2), and the force-based
/// `G = C diag(A)^-1` (m/N) behind it.
#[derive(Clone, Debug, PartialEq)]
pub struct ComplianceMatrix {
    z_m: Vec<f64>,
    s_m: Vec<f64>,
    area_m2: Vec<f64>,
    /// Row-major `C_ij`, m/Pa.
    c: Vec<f64>,
    grid: Option<SkirtGrid>,
}

impl ComplianceMatrix {
    fn check_nodes(z_m: &[f64], s_m: &[f64], area_m2: &[f64]) -> Result<usize, ComplianceError> {
        let n = z_m.len();
        if n == 0 {
            return Err(invalid("compliance nodes", "no nodes"));
        }
        check_len("node s coordinates", n, s_m.len())?;
        check_len("nodal areas", n, area_m2.len())?;
        if let Some(k) = z_m.iter().chain(s_m).position(|v| !v.is_finite()) {
            return Err(invalid("node coordinates", format!("entry {k} is not finite")));
        }
        if let Some(k) = area_m2.iter().position(|a| !(a.is_finite() && *a > 0.0)) {
            return Err(invalid("nodal areas", format!("area {k} = {}; must be positive", area_m2[k])));
        }
        Ok(n)
    }

    /// From a pressure-based row-major matrix `C_ij` (m/Pa) on the given nodes.
    pub fn from_pressure_based(
        z_m: Vec<f64>,
        s_m: Vec<f64>,
        area_m2: Vec<f64>,
        c_m_per_pa: Vec<f64>,
    ) -> Result<Self, ComplianceError> {
        let n = Self::check_nodes(&z_m, &s_m, &area_m2)?;
        check_len("compliance entries (n*n)", n * n, c_m_per_pa.len())?;
        if let Some(k) = c_m_per_pa.iter().position(|v| !v.is_finite()) {
            return Err(invalid("compliance", format!("entry ({}, {}) is not finite", k / n, k % n)));
        }
        Ok(Self { z_m, s_m, area_m2, c: c_m_per_pa, grid: None })
    }

    /// From a force-based row-major matrix `G_ij` (m/N): `C_ij = G_ij A_j`.
    pub fn from_force_based(
        z_m: Vec<f64>,
        s_m: Vec<f64>,
        area_m2: Vec<f64>,
        mut g_m_per_n: Vec<f64>,
    ) -> Result<Self, ComplianceError> {
        let n = Self::check_nodes(&z_m, &s_m, &area_m2)?;
        check_len("compliance entries (n*n)", n * n, g_m_per_n.len())?;
        for row in g_m_per_n.chunks_exact_mut(n) {
            for (c, a) in row.iter_mut().zip(&area_m2) {
                *c *= a;
            }
        }
        Self::from_pressure_based(z_m, s_m, area_m2, g_m_per_n)
    }

    /// From a force-based matrix on the nodes of `grid` (flat order).
    pub fn for_grid_from_force_based(grid: &SkirtGrid, g_m_per_n: Vec<f64>) -> Result<Self, ComplianceError> {
        let (z, s) = grid.node_coordinates();
        let mut m = Self::from_force_based(z, s, grid.nodal_areas(), g_m_per_n)?;
        m.grid = Some(*grid);
        Ok(m)
    }

    /// A rigid skirt: `C = 0`.
    pub fn rigid(grid: &SkirtGrid) -> Self {
        let (z, s) = grid.node_coordinates();
        let n = grid.len();
        Self { z_m: z, s_m: s, area_m2: grid.nodal_areas(), c: vec![0.0; n * n], grid: Some(*grid) }
    }

    /// The "support stiffness" simplification: each node on its own spring,
    /// `dh_i = p_i / k_s` (k_s in Pa/m, e.g. the hoop value `E t / R^2` of
    /// [`SkirtShell::hoop_foundation_modulus`]). No bending, no edges.
    pub fn local_support(grid: &SkirtGrid, k_support_pa_per_m: f64) -> Result<Self, ComplianceError> {
        positive("support stiffness k_s", k_support_pa_per_m)?;
        let mut m = Self::rigid(grid);
        let n = grid.len();
        for i in 0..n {
            m.c[i * n + i] = 1.0 / k_support_pa_per_m;
        }
        Ok(m)
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.z_m.len()
    }

    /// Always false (a matrix has nodes).
    pub fn is_empty(&self) -> bool {
        self.z_m.is_empty()
    }

    /// The film grid, when the matrix was made on one.
    pub fn grid(&self) -> Option<&SkirtGrid> {
        self.grid.as_ref()
    }

    /// Node axial coordinates, m.
    pub fn node_z(&self) -> &[f64] {
        &self.z_m
    }

    /// Node arc coordinates, m.
    pub fn node_s(&self) -> &[f64] {
        &self.s_m
    }

    /// Nodal areas, m^2.
    pub fn nodal_areas(&self) -> &[f64] {
        &self.area_m2
    }

    /// `C_ij`, m/Pa.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.c[i * self.len() + j]
    }

    /// Force-based `G_ij = C_ij / A_j`, m/N.
    pub fn force_based(&self, i: usize, j: usize) -> f64 {
        self.get(i, j) / self.area_m2[j]
    }

    /// Row-major `C`, m/Pa.
    pub fn as_row_major(&self) -> &[f64] {
        &self.c
    }

    /// `dh = C p` into `dh` (no allocation). `p` in Pa, `dh` in m.
    pub fn apply(&self, p_pa: &[f64], dh_m: &mut [f64]) -> Result<(), ComplianceError> {
        let n = self.len();
        check_len("pressure field", n, p_pa.len())?;
        check_len("deflection buffer", n, dh_m.len())?;
        // faer's SIMD kernel: the coupling applies C once per iteration, and
        // a plain dot-product loop (kept in order by strict floating point)
        // was an eighth of a compliant cycle's time.
        let c = faer::MatRef::from_row_major_slice(&self.c, n, n);
        let p = faer::MatRef::from_column_major_slice(p_pa, n, 1);
        let dh = faer::MatMut::from_column_major_slice_mut(dh_m, n, 1);
        faer::linalg::matmul::matmul(dh, faer::Accum::Replace, c, p, 1.0, faer::Par::Seq);
        Ok(())
    }

    /// The diagonal `C_ii` (m/Pa): a node's own deflection per unit pressure on it.
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.len()).map(|i| self.get(i, i)).collect()
    }

    /// The largest reciprocity defect `|G_ij - G_ji|` relative to `max |G|`
    /// (0 for an exactly symmetric force-based matrix).
    pub fn reciprocity_defect(&self) -> f64 {
        let n = self.len();
        let mut gmax = 0.0f64;
        let mut dmax = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                let gij = self.force_based(i, j);
                gmax = gmax.max(gij.abs());
                if j > i {
                    dmax = dmax.max((gij - self.force_based(j, i)).abs());
                }
            }
        }
        if gmax > 0.0 {
            dmax / gmax
        } else {
            0.0
        }
    }

    /// Whether `G` is symmetric (Maxwell-Betti) to the relative tolerance.
    pub fn is_symmetric(&self, rel_tol: f64) -> bool {
        self.reciprocity_defect() <= rel_tol
    }

    /// The same compliance with `G` replaced by `(G + G^T) / 2` (FE output
    /// often carries round-off asymmetry).
    pub fn symmetrized(&self) -> Self {
        let n = self.len();
        let mut out = self.clone();
        for i in 0..n {
            for j in (i + 1)..n {
                let g = 0.5 * (self.force_based(i, j) + self.force_based(j, i));
                out.c[i * n + j] = g * self.area_m2[j];
                out.c[j * n + i] = g * self.area_m2[i];
            }
        }
        out
    }

    /// The symmetric energy form `S = A^1/2 G A^1/2` (symmetrised), row-major.
    /// `C = A^-1/2 S A^1/2` shares its eigenvalues.
    fn energy_form(&self) -> Vec<f64> {
        let n = self.len();
        let sq: Vec<f64> = self.area_m2.iter().map(|a| a.sqrt()).collect();
        let mut s = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                // S_ij = sqrt(A_i) C_ij / sqrt(A_j)
                let a = sq[i] * self.get(i, j) / sq[j];
                let b = sq[j] * self.get(j, i) / sq[i];
                s[i * n + j] = 0.5 * (a + b);
            }
        }
        s
    }

    /// The modal form of `C` keeping its `k` most compliant modes (see
    /// [`ReducedCompliance`]). `k` is clipped to `n`.
    pub fn reduced(&self, k: usize) -> Result<ReducedCompliance, ComplianceError> {
        Ok(self.modes()?.truncate(k))
    }

    /// The full modal decomposition (one mode per node that can move, most
    /// compliant first; held nodes have no mode); use
    /// [`ReducedCompliance::truncate`] to keep fewer without decomposing again.
    pub fn modes(&self) -> Result<ReducedCompliance, ComplianceError> {
        let n = self.len();
        let s = self.energy_form();
        // Nodes held fixed (ring belt, pin bosses) have zero rows: leave them
        // out of the decomposition (their modes are zero).
        let active: Vec<usize> = (0..n).filter(|&i| (0..n).any(|j| s[i * n + j] != 0.0)).collect();
        let na = active.len();
        let total_sq: f64 = s.iter().map(|v| v * v).sum();
        let sq: Vec<f64> = self.area_m2.iter().map(|a| a.sqrt()).collect();
        let mut eigenvalues = Vec::with_capacity(na);
        let mut shapes = Vec::with_capacity(n * na);
        let mut projectors = Vec::with_capacity(n * na);
        if na > 0 {
            // Decompose S / max|S|: faer's tridiagonal QR was seen to lose
            // accuracy (1e-4 reconstruction error) on unscaled entries ~1e-12.
            let scale = s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let m = faer::Mat::<f64>::from_fn(na, na, |i, j| s[active[i] * n + active[j]] / scale);
            let evd = m.self_adjoint_eigen(faer::Side::Lower).map_err(|_| ComplianceError::EigenNoConvergence)?;
            let u = evd.U();
            let lam = evd.S().column_vector();
            // faer sorts ascending; the most compliant modes are the last.
            for col in (0..na).rev() {
                eigenvalues.push(lam[col] * scale);
                let (mut phi, mut psi) = (vec![0.0; n], vec![0.0; n]);
                for (r, &node) in active.iter().enumerate() {
                    // deflection shape phi = A^-1/2 v (C phi = lambda phi, phi^T A phi = 1);
                    // projector A phi = A^1/2 v gives the modal load phi^T A p.
                    phi[node] = u[(r, col)] / sq[node];
                    psi[node] = u[(r, col)] * sq[node];
                }
                shapes.extend_from_slice(&phi);
                projectors.extend_from_slice(&psi);
            }
        }
        Ok(ReducedCompliance { n, eigenvalues, shapes, projectors, total_sq })
    }
}

// ---------------------------------------------------------------------------
// Modal (reduced) form
// ---------------------------------------------------------------------------

/// The modal form of a compliance matrix.
///
/// With `S = A^1/2 G A^1/2 = V Lambda V^T` (symmetric; `A` the nodal areas,
/// `G` the force-based compliance), the compliance modes `phi_m = A^-1/2 v_m`
/// are eigenvectors of `C` itself, `C phi_m = lambda_m phi_m` (m/Pa: a pressure
/// field shaped as `phi_m` deflects the skirt in the same shape, scaled by
/// `lambda_m`), orthonormal in `phi_m^T diag(A) phi_n = delta_mn`. Keeping the
/// `k` largest `lambda` (the softest modes):
///
/// ```text
/// dh ~ sum_{m<k} lambda_m phi_m (phi_m^T diag(A) p)
/// ```
///
/// costs `2 n k` operations instead of `n^2`. Its error is measured in the
/// energy (Frobenius) norm, `||S - S_k||_F / ||S||_F` ([`Self::frobenius_error`],
/// entry by entry; in exact arithmetic `sqrt(sum_{m>=k} lambda_m^2 / sum
/// lambda_m^2)`, [`Self::frobenius_error_estimate`]), and on a given pressure
/// field by [`Self::max_relative_error`].
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedCompliance {
    n: usize,
    eigenvalues: Vec<f64>,
    /// Mode-major deflection shapes phi_m (k x n).
    shapes: Vec<f64>,
    /// Mode-major projectors A phi_m (k x n).
    projectors: Vec<f64>,
    /// `||S||_F^2` of the full matrix, computed directly (for the truncation
    /// error; equal to the sum of all eigenvalues squared).
    total_sq: f64,
}

impl ReducedCompliance {
    /// Keeps the `k` most compliant modes (clipped to those held).
    pub fn truncate(mut self, k: usize) -> Self {
        let k = k.min(self.eigenvalues.len());
        self.eigenvalues.truncate(k);
        self.shapes.truncate(k * self.n);
        self.projectors.truncate(k * self.n);
        self
    }

    /// Modes kept.
    pub fn rank(&self) -> usize {
        self.eigenvalues.len()
    }

    /// Nodes.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Modal compliances `lambda_m`, m/Pa, largest first.
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }

    /// Deflection shape `phi_m` of mode m (normalised `phi^T A phi = 1`, 1/m).
    pub fn mode(&self, m: usize) -> &[f64] {
        &self.shapes[m * self.n..(m + 1) * self.n]
    }

    /// `dh ~ C_k p` into `dh` (no allocation).
    pub fn apply(&self, p_pa: &[f64], dh_m: &mut [f64]) -> Result<(), ComplianceError> {
        check_len("pressure field", self.n, p_pa.len())?;
        check_len("deflection buffer", self.n, dh_m.len())?;
        dh_m.fill(0.0);
        for m in 0..self.rank() {
            let proj = &self.projectors[m * self.n..(m + 1) * self.n];
            let q: f64 = proj.iter().zip(p_pa).map(|(a, p)| a * p).sum::<f64>() * self.eigenvalues[m];
            for (d, phi) in dh_m.iter_mut().zip(self.mode(m)) {
                *d += q * phi;
            }
        }
        Ok(())
    }

    /// `||S||_F` of the full matrix.
    pub fn total_norm(&self) -> f64 {
        self.total_sq.sqrt()
    }

    /// Estimated relative Frobenius error of the energy form from the
    /// eigenvalues, `sqrt(1 - sum_kept lambda^2 / ||S||_F^2)` (cheap; loses
    /// digits to cancellation once the error is small).
    pub fn frobenius_error_estimate(&self) -> f64 {
        if self.total_sq <= 0.0 {
            return 0.0;
        }
        let kept: f64 = self.eigenvalues.iter().map(|l| l * l).sum();
        ((self.total_sq - kept).max(0.0) / self.total_sq).sqrt()
    }

    /// Measured relative Frobenius error of the energy form,
    /// `||S - S_k||_F / ||S||_F` with `S_k = sum_m lambda_m v_m v_m^T`,
    /// computed entry by entry against the full matrix (`O(n^2 k)`).
    pub fn frobenius_error(&self, full: &ComplianceMatrix) -> Result<f64, ComplianceError> {
        check_len("full compliance", self.n, full.len())?;
        let n = self.n;
        let s = full.energy_form();
        let norm_sq: f64 = s.iter().map(|v| v * v).sum();
        if norm_sq <= 0.0 {
            return Ok(0.0);
        }
        // v_m = A^1/2 phi_m = A^-1/2 psi_m; use v_i = sqrt(phi_i psi_i) with phi's sign.
        let v: Vec<f64> = (0..self.rank() * n)
            .map(|k| self.shapes[k].signum() * (self.shapes[k] * self.projectors[k]).max(0.0).sqrt())
            .collect();
        let mut err_sq = 0.0;
        let mut row = vec![0.0; n];
        for i in 0..n {
            row.copy_from_slice(&s[i * n..(i + 1) * n]);
            for m in 0..self.rank() {
                let vm = &v[m * n..(m + 1) * n];
                let f = self.eigenvalues[m] * vm[i];
                if f != 0.0 {
                    for (r, x) in row.iter_mut().zip(vm) {
                        *r -= f * x;
                    }
                }
            }
            err_sq += row.iter().map(|r| r * r).sum::<f64>();
        }
        Ok((err_sq / norm_sq).sqrt())
    }

    /// Measured error on one pressure field: `max_i |dh_k - dh|_i / max_i |dh|_i`
    /// with `dh = C p` from the full matrix.
    pub fn max_relative_error(&self, full: &ComplianceMatrix, p_pa: &[f64]) -> Result<f64, ComplianceError> {
        check_len("full compliance", self.n, full.len())?;
        let mut exact = vec![0.0; self.n];
        let mut approx = vec![0.0; self.n];
        full.apply(p_pa, &mut exact)?;
        self.apply(p_pa, &mut approx)?;
        let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = exact.iter().zip(&approx).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        Ok(if scale > 0.0 { err / scale } else { err })
    }
}

// ---------------------------------------------------------------------------
// FE compliance interpolated onto the film grid
// ---------------------------------------------------------------------------

/// How [`InterpolationWeights`] interpolated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InterpolationMethod {
    /// The FE nodes form a tensor-product (structured) grid in (z, s):
    /// bilinear on its cells (linear when the grid is a single line).
    Bilinear,
    /// Scattered FE nodes: affine (barycentric) fit on a triangle of nearby
    /// nodes.
    NearestTriangle,
}

/// Sparse interpolation `u(target_i) = sum_k W_ik u_fe_k`, at most 4 FE nodes
/// per target.
///
/// * Structured FE nodes (every combination of the distinct z and s values
///   present exactly once, within 1e-9 of the extent): bilinear on the cell
///   containing the target, extrapolated linearly from the edge cell just
///   outside the node grid.
/// * Otherwise: among the 10 nearest FE nodes, the smallest-perimeter
///   non-degenerate triangle that contains the target (barycentric
///   coordinates >= 0), else the non-degenerate triangle of the nearest nodes
///   (linear extrapolation). No Delaunay triangulation needed.
///
/// Both are exact for fields linear in (z, s) and reproduce the FE values
/// where a target coincides with an FE node. Inverse-distance weighting is
/// deliberately not used: it flattens gradients and is not exact for linear
/// fields.
#[derive(Clone, Debug, PartialEq)]
pub struct InterpolationWeights {
    n_fe: usize,
    method: InterpolationMethod,
    /// Per target: (FE node, weight) pairs.
    rows: Vec<Vec<(usize, f64)>>,
}

impl InterpolationWeights {
    /// Weights from FE nodes `(fe_z, fe_s)` to target points `(z, s)` (m).
    /// Targets farther than `max_outside_m` outside the FE nodes' bounding box
    /// are rejected.
    pub fn new(
        fe_z: &[f64],
        fe_s: &[f64],
        target_z: &[f64],
        target_s: &[f64],
        max_outside_m: f64,
    ) -> Result<Self, ComplianceError> {
        let m = fe_z.len();
        if m == 0 {
            return Err(ComplianceError::DegenerateFeNodes("no FE nodes".into()));
        }
        check_len("FE node s coordinates", m, fe_s.len())?;
        check_len("target s coordinates", target_z.len(), target_s.len())?;
        if !(max_outside_m.is_finite() && max_outside_m >= 0.0) {
            return Err(invalid("max_outside_m", format!("{max_outside_m}; must be >= 0")));
        }
        if fe_z.iter().chain(fe_s).any(|v| !v.is_finite()) {
            return Err(ComplianceError::DegenerateFeNodes("a coordinate is not finite".into()));
        }
        let (zmin, zmax) = min_max(fe_z);
        let (smin, smax) = min_max(fe_s);
        let extent = (zmax - zmin).max(smax - smin);
        if m > 1 && extent <= 0.0 {
            return Err(ComplianceError::DegenerateFeNodes("all FE nodes coincide".into()));
        }
        let tol = 1e-9 * extent.max(1e-12);
        for (i, (&z, &s)) in target_z.iter().zip(target_s).enumerate() {
            let dz = (zmin - z).max(z - zmax).max(0.0);
            let ds = (smin - s).max(s - smax).max(0.0);
            let d = dz.hypot(ds);
            if d > max_outside_m + tol {
                return Err(ComplianceError::OutsideFeNodes {
                    node: i,
                    z_m: z,
                    s_m: s,
                    distance_m: d,
                    allowed_m: max_outside_m,
                });
            }
        }
        if let Some(rows) = structured_rows(fe_z, fe_s, target_z, target_s, tol) {
            return Ok(Self { n_fe: m, method: InterpolationMethod::Bilinear, rows });
        }
        let rows = scattered_rows(fe_z, fe_s, target_z, target_s, tol)?;
        Ok(Self { n_fe: m, method: InterpolationMethod::NearestTriangle, rows })
    }

    /// The method used.
    pub fn method(&self) -> InterpolationMethod {
        self.method
    }

    /// Number of targets.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no targets.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The (FE node, weight) pairs of target i.
    pub fn row(&self, i: usize) -> &[(usize, f64)] {
        &self.rows[i]
    }

    /// Interpolates an FE nodal field: `out_i = sum_k W_ik u_k`.
    pub fn interpolate(&self, fe_values: &[f64], out: &mut [f64]) -> Result<(), ComplianceError> {
        check_len("FE nodal field", self.n_fe, fe_values.len())?;
        check_len("interpolated field", self.rows.len(), out.len())?;
        for (o, row) in out.iter_mut().zip(&self.rows) {
            *o = row.iter().map(|&(k, w)| w * fe_values[k]).sum();
        }
        Ok(())
    }

    /// The transpose: FE nodal forces from target forces, `F_k = sum_i W_ik f_i`.
    pub fn spread(&self, target_forces: &[f64], fe_forces: &mut [f64]) -> Result<(), ComplianceError> {
        check_len("target forces", self.rows.len(), target_forces.len())?;
        check_len("FE forces", self.n_fe, fe_forces.len())?;
        fe_forces.fill(0.0);
        for (f, row) in target_forces.iter().zip(&self.rows) {
            for &(k, w) in row {
                fe_forces[k] += w * f;
            }
        }
        Ok(())
    }

    /// `W G W^T` for a row-major FE matrix `G` (m x m), row-major (n x n).
    pub fn congruence(&self, fe_matrix: &[f64]) -> Result<Vec<f64>, ComplianceError> {
        let m = self.n_fe;
        check_len("FE compliance entries (m*m)", m * m, fe_matrix.len())?;
        let n = self.rows.len();
        // T = W G (n x m), then T W^T.
        let mut t = vec![0.0; n * m];
        for (i, row) in self.rows.iter().enumerate() {
            let ti = &mut t[i * m..(i + 1) * m];
            for &(k, w) in row {
                for (tv, g) in ti.iter_mut().zip(&fe_matrix[k * m..(k + 1) * m]) {
                    *tv += w * g;
                }
            }
        }
        let mut out = vec![0.0; n * n];
        for i in 0..n {
            let ti = &t[i * m..(i + 1) * m];
            for (j, row) in self.rows.iter().enumerate() {
                out[i * n + j] = row.iter().map(|&(k, w)| w * ti[k]).sum();
            }
        }
        Ok(out)
    }
}

fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
}

/// Distinct values of `v` (sorted, merged within `tol`).
fn distinct(v: &[f64], tol: f64) -> Vec<f64> {
    let mut s: Vec<f64> = v.to_vec();
    s.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::new();
    for x in s {
        if out.last().is_none_or(|&l| x - l > tol) {
            out.push(x);
        }
    }
    out
}

fn locate(axis: &[f64], x: f64, tol: f64) -> Option<usize> {
    let k = axis.partition_point(|&a| a < x - tol);
    [k, k.wrapping_sub(1)].into_iter().find(|&c| c < axis.len() && (axis[c] - x).abs() <= tol)
}

/// Linear weights on a sorted axis: (lower index, upper index, t) with
/// `value = (1-t) v_lo + t v_hi`; edge cells extrapolate.
fn axis_weights(axis: &[f64], x: f64, tol: f64) -> (usize, usize, f64) {
    if axis.len() == 1 {
        return (0, 0, 0.0);
    }
    if let Some(k) = locate(axis, x, tol) {
        // On a node: an exact 1 (keeps coincident nodes exact).
        return (k, k, 0.0);
    }
    let k = axis.partition_point(|&a| a <= x).clamp(1, axis.len() - 1);
    let (a, b) = (axis[k - 1], axis[k]);
    (k - 1, k, (x - a) / (b - a))
}

fn structured_rows(fe_z: &[f64], fe_s: &[f64], tz: &[f64], ts: &[f64], tol: f64) -> Option<Vec<Vec<(usize, f64)>>> {
    let zs = distinct(fe_z, tol);
    let ss = distinct(fe_s, tol);
    let m = fe_z.len();
    if zs.len() * ss.len() != m {
        return None;
    }
    let mut table = vec![usize::MAX; m];
    for k in 0..m {
        let iz = locate(&zs, fe_z[k], tol)?;
        let is = locate(&ss, fe_s[k], tol)?;
        let slot = &mut table[is * zs.len() + iz];
        if *slot != usize::MAX {
            return None;
        }
        *slot = k;
    }
    let mut rows = Vec::with_capacity(tz.len());
    for (&z, &s) in tz.iter().zip(ts) {
        let (z0, z1, tzv) = axis_weights(&zs, z, tol);
        let (s0, s1, tsv) = axis_weights(&ss, s, tol);
        let mut row: Vec<(usize, f64)> = Vec::with_capacity(4);
        let mut add = |iz: usize, is: usize, w: f64| {
            if w != 0.0 {
                let k = table[is * zs.len() + iz];
                if let Some(e) = row.iter_mut().find(|e| e.0 == k) {
                    e.1 += w;
                } else {
                    row.push((k, w));
                }
            }
        };
        add(z0, s0, (1.0 - tzv) * (1.0 - tsv));
        add(z1, s0, tzv * (1.0 - tsv));
        add(z0, s1, (1.0 - tzv) * tsv);
        add(z1, s1, tzv * tsv);
        rows.push(row);
    }
    Some(rows)
}

fn scattered_rows(
    fe_z: &[f64],
    fe_s: &[f64],
    tz: &[f64],
    ts: &[f64],
    tol: f64,
) -> Result<Vec<Vec<(usize, f64)>>, ComplianceError> {
    let m = fe_z.len();
    if m < 3 {
        return Err(ComplianceError::DegenerateFeNodes(format!(
            "{m} scattered FE nodes; a planar interpolation needs at least 3 not on a line \
             (or a structured line of nodes)"
        )));
    }
    const CANDIDATES: usize = 10;
    let mut order: Vec<usize> = (0..m).collect();
    let mut rows = Vec::with_capacity(tz.len());
    for (t, (&z, &s)) in tz.iter().zip(ts).enumerate() {
        let d2 = |k: usize| (fe_z[k] - z).powi(2) + (fe_s[k] - s).powi(2);
        order.sort_by(|&a, &b| d2(a).total_cmp(&d2(b)));
        if d2(order[0]).sqrt() <= tol {
            rows.push(vec![(order[0], 1.0)]);
            continue;
        }
        let c = &order[..CANDIDATES.min(m)];
        // (containing?, score, nodes, weights); prefer containing, then small score.
        let mut best: Option<(bool, f64, [usize; 3], [f64; 3])> = None;
        for a in 0..c.len() {
            for b in (a + 1)..c.len() {
                for e in (b + 1)..c.len() {
                    let (p, q, r) = (c[a], c[b], c[e]);
                    let (x1, y1) = (fe_z[p], fe_s[p]);
                    let (x2, y2) = (fe_z[q], fe_s[q]);
                    let (x3, y3) = (fe_z[r], fe_s[r]);
                    let det = (x2 - x1) * (y3 - y1) - (x3 - x1) * (y2 - y1);
                    let per = (x2 - x1).hypot(y2 - y1) + (x3 - x2).hypot(y3 - y2) + (x1 - x3).hypot(y1 - y3);
                    // Reject slivers: twice the area against the perimeter squared
                    // (an equilateral triangle gives 0.096).
                    if det.abs() <= 1e-3 * per * per {
                        continue;
                    }
                    // Cramer on P - P1 = l2 (P2 - P1) + l3 (P3 - P1).
                    let l2 = ((z - x1) * (y3 - y1) - (x3 - x1) * (s - y1)) / det;
                    let l3 = ((x2 - x1) * (s - y1) - (z - x1) * (y2 - y1)) / det;
                    let l1 = 1.0 - l2 - l3;
                    let inside = l1 >= -1e-12 && l2 >= -1e-12 && l3 >= -1e-12;
                    // Outside: judge by the distances to the target (nearest nodes).
                    let score = if inside { per } else { d2(p).sqrt() + d2(q).sqrt() + d2(r).sqrt() };
                    let better = match &best {
                        None => true,
                        Some((bi, bs, _, _)) => (inside && !bi) || (inside == *bi && score < *bs),
                    };
                    if better {
                        best = Some((inside, score, [p, q, r], [l1, l2, l3]));
                    }
                }
            }
        }
        let Some((_, _, nodes, w)) = best else {
            return Err(ComplianceError::DegenerateFeNodes(format!(
                "the FE nodes nearest film node {t} lie on a line"
            )));
        };
        rows.push(nodes.into_iter().zip(w).filter(|(_, w)| *w != 0.0).collect());
    }
    Ok(rows)
}

impl ComplianceMatrix {
    /// Interpolates a condensed FE compliance onto the film grid.
    ///
    /// `fe_z, fe_s` are the FE nodes' axial and arc coordinates in the film's
    /// frame (m; z from the skirt top, s from the thrust line); `fe_g` is the
    /// row-major force-based FE compliance (m/N, radial displacement per
    /// radial nodal force; inward or outward positive alike, as long as force
    /// and displacement share the sign). With `W` from [`InterpolationWeights`]
    /// (grid nodes farther than `max_outside_m` outside the FE nodes rejected):
    ///
    /// ```text
    /// u_grid = W u_fe,   F_fe = W^T (diag(A) p),   G_grid = W G_fe W^T,   C = G_grid diag(A).
    /// ```
    ///
    /// The pair is energy-conjugate (`F_fe . u_fe = (A p) . u_grid`), so a
    /// symmetric `G_fe` gives a symmetric `G_grid`.
    pub fn from_fe(
        grid: &SkirtGrid,
        fe_z: &[f64],
        fe_s: &[f64],
        fe_g_m_per_n: &[f64],
        max_outside_m: f64,
    ) -> Result<(Self, InterpolationMethod), ComplianceError> {
        let (z, s) = grid.node_coordinates();
        let w = InterpolationWeights::new(fe_z, fe_s, &z, &s, max_outside_m)?;
        if let Some(k) = fe_g_m_per_n.iter().position(|v| !v.is_finite()) {
            let m = fe_z.len();
            return Err(invalid("FE compliance", format!("entry ({}, {}) is not finite", k / m, k % m)));
        }
        let g = w.congruence(fe_g_m_per_n)?;
        Ok((Self::for_grid_from_force_based(grid, g)?, w.method()))
    }
}

// ---------------------------------------------------------------------------
// Built-in structural model
// ---------------------------------------------------------------------------

/// Support of one edge of the skirt side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeSupport {
    /// `w = 0` and zero normal slope (built in: the ring belt).
    Clamped,
    /// `w = 0`, free rotation, zero moment (a hinge).
    SimplySupported,
    /// No constraint: zero moment and zero Kirchhoff shear (natural).
    Free,
    /// A symmetry plane: zero normal slope, zero shear, `w` free. Side edges
    /// of this kind with a load uniform across the side give cylindrical
    /// bending (the infinitely wide skirt).
    Symmetric,
}

/// Supports of the four edges of the skirt side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SkirtEdges {
    /// Skirt top `z = 0` (the ring belt).
    pub top: EdgeSupport,
    /// Skirt bottom `z = L_s`.
    pub bottom: EdgeSupport,
    /// Both side edges `s = +-b/2` (the pin bosses). Ignored when `ny == 1`.
    pub sides: EdgeSupport,
}

impl Default for SkirtEdges {
    /// The skirt: clamped to the ring belt, simply supported on the pin
    /// bosses, free at the bottom.
    fn default() -> Self {
        Self { top: EdgeSupport::Clamped, bottom: EdgeSupport::Free, sides: EdgeSupport::SimplySupported }
    }
}

/// Kirchhoff plate on a Winkler foundation, on the film grid:
///
/// ```text
/// D (w_zzzz + 2 w_zzss + w_ssss) + k w = p,      D = E t^3 / (12 (1 - nu^2)),
/// ```
///
/// `w` the inward deflection (= dh). Discretised by conforming
/// Bogner-Fox-Schmit rectangles (bicubic Hermite, nodal dofs `w, w_z, w_s,
/// w_zs`; exact 4x4 Gauss integration) whose corners are the film nodes, so
/// the bending energy `D/2 int (w_zz^2 + w_ss^2 + 2 nu w_zz w_ss + 2 (1-nu)
/// w_zs^2) + k/2 int w^2` gives a symmetric positive definite stiffness and
/// the free-edge conditions (zero moment, zero Kirchhoff shear, corner
/// forces) hold naturally, with no ghost nodes. The essential conditions:
///
/// | edge         | along z (top, bottom)  | along s (sides)       |
/// |--------------|------------------------|-----------------------|
/// | Clamped      | w = w_s = w_z = w_zs = 0 | w = w_z = w_s = w_zs = 0 |
/// | Simply supp. | w = w_s = 0            | w = w_z = 0           |
/// | Symmetric    | w_z = w_zs = 0         | w_s = w_zs = 0        |
/// | Free         | none                   | none                  |
///
/// Loads are the lumped nodal forces `p_i A_i` (module doc), so the
/// force-based compliance is exactly `K^-1` restricted to the `w` dofs and
/// symmetric. Lumping instead of the consistent load makes the scheme second
/// order in the grid spacing (the element itself is fourth order). With
/// `ny == 1` the same model is a strip in cylindrical bending (Hermite beam
/// elements, dofs `w, w_z`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateOnFoundation {
    /// Flexural rigidity D, N m.
    pub bending_stiffness_nm: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Foundation modulus k, Pa/m (0: none).
    pub foundation_pa_per_m: f64,
    /// Edge supports.
    pub edges: SkirtEdges,
}

impl PlateOnFoundation {
    /// A validated plate model.
    pub fn new(
        bending_stiffness_nm: f64,
        poisson_ratio: f64,
        foundation_pa_per_m: f64,
        edges: SkirtEdges,
    ) -> Result<Self, ComplianceError> {
        let p = Self { bending_stiffness_nm, poisson_ratio, foundation_pa_per_m, edges };
        p.validate()?;
        Ok(p)
    }

    fn validate(&self) -> Result<(), ComplianceError> {
        positive("bending stiffness D", self.bending_stiffness_nm)?;
        if !(self.poisson_ratio.is_finite() && self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(invalid("Poisson's ratio", format!("{}; must lie in (-1, 0.5)", self.poisson_ratio)));
        }
        if !(self.foundation_pa_per_m.is_finite() && self.foundation_pa_per_m >= 0.0) {
            return Err(invalid("foundation modulus k", format!("{}; must be >= 0", self.foundation_pa_per_m)));
        }
        Ok(())
    }

    /// Deflection `w` (m, flat order) under nodal pressures `p` (Pa): one
    /// factorisation and one solve, no dense matrix.
    pub fn deflection(&self, grid: &SkirtGrid, p_pa: &[f64]) -> Result<Vec<f64>, ComplianceError> {
        check_len("pressure field", grid.len(), p_pa.len())?;
        let areas = grid.nodal_areas();
        let forces: Vec<f64> = p_pa.iter().zip(&areas).map(|(p, a)| p * a).collect();
        self.deflection_under_forces(grid, &forces)
    }

    /// Deflection `w` (m) under radial nodal forces (N, inward positive).
    pub fn deflection_under_forces(&self, grid: &SkirtGrid, forces_n: &[f64]) -> Result<Vec<f64>, ComplianceError> {
        self.validate()?;
        check_len("nodal forces", grid.len(), forces_n.len())?;
        let fem = Fem::assemble(self, grid)?;
        let mut x = vec![0.0; fem.n_eq];
        for (node, f) in forces_n.iter().enumerate() {
            if let Some(e) = fem.eq[node * fem.dpn] {
                x[e] = *f;
            }
        }
        fem.chol.solve(&mut x, 0);
        Ok((0..grid.len()).map(|node| fem.eq[node * fem.dpn].map_or(0.0, |e| x[e])).collect())
    }

    /// The dense compliance on the grid: `G = (K^-1)_ww` column by column
    /// (one banded forward/back substitution per unconstrained node), made
    /// exactly symmetric by averaging with its transpose (the raw defect is
    /// round-off), then `C = G diag(A)`.
    pub fn compliance(&self, grid: &SkirtGrid) -> Result<ComplianceMatrix, ComplianceError> {
        self.validate()?;
        let fem = Fem::assemble(self, grid)?;
        let n = grid.len();
        let mut g = vec![0.0; n * n];
        let mut x = vec![0.0; fem.n_eq];
        for m in 0..n {
            let Some(em) = fem.eq[m * fem.dpn] else { continue };
            x.fill(0.0);
            x[em] = 1.0;
            fem.chol.solve(&mut x, em);
            for node in 0..n {
                if let Some(e) = fem.eq[node * fem.dpn] {
                    g[node * n + m] = x[e];
                }
            }
        }
        for i in 0..n {
            for j in (i + 1)..n {
                let v = 0.5 * (g[i * n + j] + g[j * n + i]);
                g[i * n + j] = v;
                g[j * n + i] = v;
            }
        }
        ComplianceMatrix::for_grid_from_force_based(grid, g)
    }
}

/// The built-in structural model of a skirt side: a thin cylindrical shell
/// segment (radius R, wall thickness t, Young's modulus E, Poisson's ratio
/// nu) spanning the film grid (axial length L_s, arc width b = R phi).
///
/// Shallow-shell reduction: for radial loads on a thin shell the hoop
/// membrane force `N_theta = E t w / R` resists the inward deflection with
/// the radial pressure `N_theta / R = (E t / R^2) w`, i.e. a Winkler
/// foundation of modulus `k = E t / R^2` under a Kirchhoff plate of rigidity
/// `D = E t^3 / (12 (1 - nu^2))` (Timoshenko & Woinowsky-Krieger, *Theory of
/// Plates and Shells*, 2nd ed., 1959, Ch. 15, the axisymmetric cylinder
/// `D w'''' + (E t / R^2) w = p`; Ventsel & Krauthammer, *Thin Plates and
/// Shells*, 2001, Sec. 17.3). Far from the edges a uniform pressure gives the
/// hoop-stress solution `w = p R^2 / (E t)`; a disturbance decays over
/// `1/beta`, `beta^4 = 3 (1 - nu^2) / (R t)^2`. The curvature's coupling of
/// in-plane and bending actions beyond this (Donnell's shallow-shell terms),
/// the ovality of the load and the skirt's taper are neglected; the hoop
/// membrane is assumed carried round by the pin bosses.
///
/// Edges (defaults of [`SkirtEdges`]): the top edge is built into the ring
/// belt (clamped), the bottom edge is free, the side edges rest on the pin
/// bosses, simply supported by default (the thin skirt-to-boss junction takes
/// the radial reaction but little moment; [`EdgeSupport::Clamped`] is the
/// stiff bound).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkirtShell {
    /// Skirt radius R, m.
    pub radius_m: f64,
    /// Wall thickness t, m.
    pub thickness_m: f64,
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio nu.
    pub poisson_ratio: f64,
    /// Edge supports.
    pub edges: SkirtEdges,
    /// Whether the hoop membrane foundation acts (false: a flat plate).
    pub hoop_foundation: bool,
}

impl SkirtShell {
    /// An aluminium skirt (E = 72 GPa, nu = 0.33) with the default edges.
    pub fn aluminium(radius_m: f64, thickness_m: f64) -> Self {
        Self {
            radius_m,
            thickness_m,
            youngs_modulus_pa: 72e9,
            poisson_ratio: 0.33,
            edges: SkirtEdges::default(),
            hoop_foundation: true,
        }
    }

    /// Flexural rigidity `D = E t^3 / (12 (1 - nu^2))`, N m.
    pub fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus_pa * self.thickness_m.powi(3) / (12.0 * (1.0 - self.poisson_ratio * self.poisson_ratio))
    }

    /// Hoop foundation modulus `k = E t / R^2`, Pa/m.
    pub fn hoop_foundation_modulus(&self) -> f64 {
        self.youngs_modulus_pa * self.thickness_m / (self.radius_m * self.radius_m)
    }

    /// Decay rate `beta = (k / 4D)^(1/4)`, 1/m.
    pub fn decay_rate(&self) -> f64 {
        (self.hoop_foundation_modulus() / (4.0 * self.bending_stiffness())).powf(0.25)
    }

    /// The equivalent plate on a foundation.
    pub fn plate(&self) -> Result<PlateOnFoundation, ComplianceError> {
        positive("skirt radius R", self.radius_m)?;
        positive("skirt thickness t", self.thickness_m)?;
        positive("Young's modulus E", self.youngs_modulus_pa)?;
        if self.thickness_m >= self.radius_m {
            return Err(invalid("skirt thickness t", "must be far below the radius for a thin shell"));
        }
        let k = if self.hoop_foundation { self.hoop_foundation_modulus() } else { 0.0 };
        PlateOnFoundation::new(self.bending_stiffness(), self.poisson_ratio, k, self.edges)
    }

    /// The compliance of the skirt side on the film grid.
    pub fn compliance(&self, grid: &SkirtGrid) -> Result<ComplianceMatrix, ComplianceError> {
        if grid.arc_width_m > std::f64::consts::PI * self.radius_m {
            return Err(invalid("grid.arc_width_m", "a skirt side spans at most half the circumference"));
        }
        self.plate()?.compliance(grid)
    }
}

// --- finite elements ---------------------------------------------------------

const GAUSS4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];

/// Cubic Hermite functions on an element of length h at u = x/h, in the order
/// [value at 0, slope at 0, value at h, slope at h]: (f, f', f'') in x.
fn hermite(u: f64, h: f64) -> [[f64; 3]; 4] {
    [
        [1.0 - 3.0 * u * u + 2.0 * u * u * u, (-6.0 * u + 6.0 * u * u) / h, (-6.0 + 12.0 * u) / (h * h)],
        [h * (u - 2.0 * u * u + u * u * u), 1.0 - 4.0 * u + 3.0 * u * u, (-4.0 + 6.0 * u) / h],
        [3.0 * u * u - 2.0 * u * u * u, (6.0 * u - 6.0 * u * u) / h, (6.0 - 12.0 * u) / (h * h)],
        [h * (-u * u + u * u * u), -2.0 * u + 3.0 * u * u, (-2.0 + 6.0 * u) / h],
    ]
}

/// Bogner-Fox-Schmit element stiffness (16 x 16, row-major). Local corner c =
/// ex + 2 ey, dof d in [w, w_z, w_s, w_zs], index 4 c + d.
fn bfs_element(dz: f64, ds: f64, d: f64, nu: f64, k: f64) -> Vec<f64> {
    let mut ke = vec![0.0; 256];
    for &(gu, wu) in &GAUSS4 {
        let hu = hermite(0.5 * (1.0 + gu), dz);
        for &(gv, wv) in &GAUSS4 {
            let hv = hermite(0.5 * (1.0 + gv), ds);
            let wt = 0.25 * wu * wv * dz * ds;
            let (mut n, mut nzz, mut nss, mut nzs) = ([0.0; 16], [0.0; 16], [0.0; 16], [0.0; 16]);
            for c in 0..4 {
                let (ex, ey) = (c % 2, c / 2);
                for dof in 0..4 {
                    // value or slope function in each direction
                    let fx = &hu[2 * ex + usize::from(dof == 1 || dof == 3)];
                    let fy = &hv[2 * ey + usize::from(dof == 2 || dof == 3)];
                    let a = 4 * c + dof;
                    n[a] = fx[0] * fy[0];
                    nzz[a] = fx[2] * fy[0];
                    nss[a] = fx[0] * fy[2];
                    nzs[a] = fx[1] * fy[1];
                }
            }
            for a in 0..16 {
                for b in 0..16 {
                    let bend = nzz[a] * nzz[b]
                        + nss[a] * nss[b]
                        + nu * (nzz[a] * nss[b] + nss[a] * nzz[b])
                        + 2.0 * (1.0 - nu) * nzs[a] * nzs[b];
                    ke[a * 16 + b] += wt * (d * bend + k * n[a] * n[b]);
                }
            }
        }
    }
    ke
}

/// Hermite beam element of a strip of width b (4 x 4): dofs [w0, w_z0, w1, w_z1].
fn beam_element(dz: f64, b: f64, d: f64, k: f64) -> Vec<f64> {
    let mut ke = vec![0.0; 16];
    for &(gu, wu) in &GAUSS4 {
        let h = hermite(0.5 * (1.0 + gu), dz);
        let wt = 0.5 * wu * dz * b;
        for a in 0..4 {
            for c in 0..4 {
                ke[a * 4 + c] += wt * (d * h[a][2] * h[c][2] + k * h[a][0] * h[c][0]);
            }
        }
    }
    ke
}

/// Lower-band Cholesky factor of an SPD band matrix.
struct BandCholesky {
    n: usize,
    bw: usize,
    /// Row i, column j in [i - bw, i] at i (bw + 1) + j + bw - i.
    l: Vec<f64>,
}

impl BandCholesky {
    fn zeros(n: usize, bw: usize) -> Self {
        Self { n, bw, l: vec![0.0; n * (bw + 1)] }
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> usize {
        i * (self.bw + 1) + j + self.bw - i
    }

    /// Adds `v` at (i, j), lower triangle only (j <= i).
    fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if j > i { (j, i) } else { (i, j) };
        let a = self.at(i, j);
        self.l[a] += v;
    }

    fn factor(&mut self) -> Result<(), ComplianceError> {
        let (n, bw) = (self.n, self.bw);
        for i in 0..n {
            let lo_i = i.saturating_sub(bw);
            for j in lo_i..=i {
                let lo = lo_i.max(j.saturating_sub(bw));
                let ri = self.at(i, lo);
                let rj = self.at(j, lo);
                let len = j - lo;
                let dot: f64 = self.l[ri..ri + len].iter().zip(&self.l[rj..rj + len]).map(|(a, b)| a * b).sum();
                let aij = self.at(i, j);
                let sum = self.l[aij] - dot;
                if i == j {
                    // A vanishing pivot against the original diagonal: a mechanism.
                    let orig = self.l[aij];
                    if sum.is_nan() || sum <= 1e-11 * orig.abs() {
                        return Err(ComplianceError::Unsupported { equation: i });
                    }
                    self.l[aij] = sum.sqrt();
                } else {
                    self.l[aij] = sum / self.l[self.at(j, j)];
                }
            }
        }
        Ok(())
    }

    /// Solves `L L^T x = b` in place; `b` is zero before index `start`.
    fn solve(&self, x: &mut [f64], start: usize) {
        let bw = self.bw;
        for i in start..self.n {
            let lo = i.saturating_sub(bw).max(start);
            let r = self.at(i, lo);
            let dot: f64 = self.l[r..r + (i - lo)].iter().zip(&x[lo..i]).map(|(a, b)| a * b).sum();
            x[i] = (x[i] - dot) / self.l[self.at(i, i)];
        }
        for i in (0..self.n).rev() {
            let xi = x[i] / self.l[self.at(i, i)];
            x[i] = xi;
            let lo = i.saturating_sub(bw);
            let r = self.at(i, lo);
            for (xk, lik) in x[lo..i].iter_mut().zip(&self.l[r..r + (i - lo)]) {
                *xk -= lik * xi;
            }
        }
    }
}

/// Assembled and factorised plate model.
struct Fem {
    /// Dofs per node.
    dpn: usize,
    /// Equation of (node, dof), None if constrained.
    eq: Vec<Option<usize>>,
    n_eq: usize,
    chol: BandCholesky,
}

impl Fem {
    fn assemble(plate: &PlateOnFoundation, grid: &SkirtGrid) -> Result<Self, ComplianceError> {
        let (nx, ny) = (grid.nx, grid.ny);
        let n = grid.len();
        let strip = ny == 1;
        let dpn = if strip { 2 } else { 4 };
        // Constraints. 2D dofs [w, w_z, w_s, w_zs]; strip dofs [w, w_z].
        let mut fixed = vec![false; n * dpn];
        let edge_z = |e: EdgeSupport| -> &'static [usize] {
            // edges at constant z (top, bottom): tangent s, normal z
            match (e, strip) {
                (EdgeSupport::Clamped, false) => &[0, 1, 2, 3],
                (EdgeSupport::SimplySupported, false) => &[0, 2],
                (EdgeSupport::Symmetric, false) => &[1, 3],
                (EdgeSupport::Clamped, true) => &[0, 1],
                (EdgeSupport::SimplySupported, true) => &[0],
                (EdgeSupport::Symmetric, true) => &[1],
                (EdgeSupport::Free, _) => &[],
            }
        };
        let edge_s = |e: EdgeSupport| -> &'static [usize] {
            // edges at constant s (sides): tangent z, normal s
            match e {
                EdgeSupport::Clamped => &[0, 1, 2, 3],
                EdgeSupport::SimplySupported => &[0, 1],
                EdgeSupport::Symmetric => &[2, 3],
                EdgeSupport::Free => &[],
            }
        };
        for j in 0..ny {
            for &d in edge_z(plate.edges.top) {
                fixed[grid.index(0, j) * dpn + d] = true;
            }
            for &d in edge_z(plate.edges.bottom) {
                fixed[grid.index(nx - 1, j) * dpn + d] = true;
            }
        }
        if !strip {
            for i in 0..nx {
                for &d in edge_s(plate.edges.sides) {
                    fixed[grid.index(i, 0) * dpn + d] = true;
                    fixed[grid.index(i, ny - 1) * dpn + d] = true;
                }
            }
        }
        // Number the equations along the shorter direction first (narrow band).
        let node_order: Vec<usize> =
            if ny <= nx { (0..nx).flat_map(|i| (0..ny).map(move |j| j * nx + i)).collect() } else { (0..n).collect() };
        let mut eq = vec![None; n * dpn];
        let mut n_eq = 0;
        for &node in &node_order {
            for d in 0..dpn {
                if !fixed[node * dpn + d] {
                    eq[node * dpn + d] = Some(n_eq);
                    n_eq += 1;
                }
            }
        }
        if n_eq == 0 {
            return Err(invalid("skirt edges", "every degree of freedom is constrained"));
        }
        let elements: Vec<Vec<usize>> = if strip {
            (0..nx - 1).map(|i| vec![i, i + 1]).collect()
        } else {
            let mut v = Vec::with_capacity((nx - 1) * (ny - 1));
            for j in 0..ny - 1 {
                for i in 0..nx - 1 {
                    v.push(vec![
                        grid.index(i, j),
                        grid.index(i + 1, j),
                        grid.index(i, j + 1),
                        grid.index(i + 1, j + 1),
                    ]);
                }
            }
            v
        };
        let dofs_of = |el: &[usize]| -> Vec<Option<usize>> {
            el.iter().flat_map(|&node| (0..dpn).map(move |d| node * dpn + d)).map(|k| eq[k]).collect()
        };
        let mut bw = 0;
        for el in &elements {
            let e: Vec<usize> = dofs_of(el).into_iter().flatten().collect();
            if let (Some(lo), Some(hi)) = (e.iter().min(), e.iter().max()) {
                bw = bw.max(hi - lo);
            }
        }
        let (d, nu, k) = (plate.bending_stiffness_nm, plate.poisson_ratio, plate.foundation_pa_per_m);
        let ke = if strip {
            beam_element(grid.dz(), grid.arc_width_m, d, k)
        } else {
            bfs_element(grid.dz(), grid.ds(), d, nu, k)
        };
        let ne = dpn * elements[0].len();
        let mut chol = BandCholesky::zeros(n_eq, bw);
        for el in &elements {
            let dofs = dofs_of(el);
            for a in 0..ne {
                let Some(ea) = dofs[a] else { continue };
                for b in 0..ne {
                    // K[ea][eb] += ke[a][b]; the band holds the lower triangle only
                    match dofs[b] {
                        Some(eb) if eb <= ea => chol.add(ea, eb, ke[a * ne + b]),
                        _ => {}
                    }
                }
            }
        }
        chol.factor()?;
        Ok(Self { dpn, eq, n_eq, chol })
    }
}
