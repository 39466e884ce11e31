//! An FE compliance carried onto the film grid.
//!
//! A condensed FE model gives the force-based compliance `G_fe` (m/N) on its
//! own nodes. With interpolation weights `W` (film grid from FE nodes:
//! bilinear on a structured FE grid, else an affine fit on a triangle of
//! nearby scattered nodes), the energy-conjugate pair
//!
//! ```text
//! u_grid = W u_fe,   F_fe = W^T F_grid   =>   G_grid = W G_fe W^T
//! ```
//!
//! keeps Maxwell-Betti reciprocity (`G_grid` symmetric when `G_fe` is) and
//! does the work of the film's forces right.

use super::{check_len, invalid, ComplianceError, ComplianceMatrix, SkirtGrid};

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
