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
//!
//! # Where things are
//!
//! * this file: [`ComplianceMatrix`] (the dense `C`, its application and its
//!   checks) and [`ComplianceError`];
//! * `grid.rs`: [`SkirtGrid`], the film grid of one side as the structure sees it;
//! * `fe.rs`: [`ComplianceMatrix::from_fe`] and [`InterpolationWeights`], an
//!   external FE compliance carried onto the film grid;
//! * `shell.rs`: the built-in structural model ([`SkirtShell`],
//!   [`PlateOnFoundation`]) and its Bogner-Fox-Schmit elements;
//! * `modal.rs` (tests only): the modal form `ReducedCompliance`, kept as a
//!   check of `C`'s spectrum; no cycle uses it, so it is compiled only for the
//!   crate's tests.

mod fe;
mod grid;
#[cfg(test)]
mod modal;
mod shell;

pub use fe::{InterpolationMethod, InterpolationWeights};
pub use grid::{SkirtGrid, MAX_DENSE_NODES};
pub use shell::{EdgeSupport, PlateOnFoundation, SkirtEdges, SkirtShell};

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
}
