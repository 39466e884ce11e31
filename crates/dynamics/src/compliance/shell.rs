//! The built-in structural model of a skirt side.
//!
//! A shallow cylindrical shell segment of radius `R` and wall `t` is taken as a
//! Kirchhoff plate of bending stiffness `D = E t^3 / (12 (1 - nu^2))` on the
//! Winkler foundation of its hoop membrane stiffness `k = E t / R^2`,
//!
//! ```text
//! D nabla^4 w + k w = p,
//! ```
//!
//! with the edge supports of [`SkirtEdges`]. It is solved by conforming
//! Bogner-Fox-Schmit elements (bicubic Hermite, four unknowns per node) on the
//! film grid itself, or by Hermite beam elements on a one-row grid
//! (cylindrical bending), with a banded Cholesky factorisation; a unit force
//! at each node gives one column of `G`.

use super::{check_len, invalid, positive, ComplianceError, ComplianceMatrix, SkirtGrid};
use crate::quadrature::GAUSS_LEGENDRE_4;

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
    for &(gu, wu) in &GAUSS_LEGENDRE_4 {
        let hu = hermite(0.5 * (1.0 + gu), dz);
        for &(gv, wv) in &GAUSS_LEGENDRE_4 {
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
    for &(gu, wu) in &GAUSS_LEGENDRE_4 {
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
