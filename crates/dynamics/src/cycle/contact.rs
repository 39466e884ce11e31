//! The contact pressure on a side's film grid: each node carries the mean of
//! the contact law over its control area, not the law at the node.
//!
//! Why: the contact law is steep in the gap and reaches only a few microns
//! (the waviness's amplitude, a few roughness heights), while where a
//! skirt touches, its gap can rise by more than that within one cell. The
//! thesis engine at 379 deg has 7.9 um at a side's edge row and 42 um one
//! row in, against a reach of 11.6 um. Sampled at the node, the edge row's
//! whole half cell carries the node's pressure, so the contact work fell
//! from 4.83 to 2.72 to 2.05 J on 20 x 10, 30 x 15 and 40 x 20 nodes
//! (docs/validation.md, "The film grid and the contact on the thesis
//! engine").
//!
//! # The quadrature
//!
//! The gap is bilinear between nodes. On the quarter of node `k`'s control
//! area towards its neighbours `(i + a, j + b)`, with `xi, eta` in
//! `[0, 1/2]` the fractions of the node spacing,
//!
//! ```text
//! h = (1 - xi)(1 - eta) h_00 + xi (1 - eta) h_10 + (1 - xi) eta h_01 + xi eta h_11.
//! ```
//!
//! Along `eta` at fixed `xi` the gap is linear, `h = alpha + beta eta`, and
//! the law's integral `I(h) = int_h^inf p_c` (the contact crate's, exact)
//! gives the mean over `eta in [0, 1/2]` exactly, however narrow the strip
//! in contact:
//!
//! ```text
//! m(alpha, beta) = 2 (I(alpha) - I(alpha + beta / 2)) / beta.
//! ```
//!
//! Four-point Gauss-Legendre in `xi` then gives the quarter's mean
//! `Q_eta`, and the same with the roles swapped `Q_xi`. The quarter's mean
//! blends the two by where the gap varies most,
//!
//! ```text
//! Q = w Q_xi + (1 - w) Q_eta,   w = s_xi / (s_xi + s_eta),
//! s_xi = (h_10 - h_00)^2 + (h_11 - h_01)^2,  s_eta = (h_01 - h_00)^2 + (h_11 - h_10)^2,
//! ```
//!
//! so the exact direction is the steep one, and `Q` stays a C1 function of
//! the nodal gaps (no switch for Newton's method to trip on). A node's
//! pressure is the mean of its quarters (equal areas on the uniform grid),
//! so `sum_k p_k A_k` is the integral of the law over the interpolated gap
//! with the trapezoidal weights `A_k` the resultants use.
//!
//! Each node's pressure depends on its eight neighbours' gaps as well as
//! its own: [`ContactJacobian`] keeps the 3 x 3 stencil of derivatives,
//! exact for the quadrature, for the Newton couplings. A quarter whose
//! four corners all lie beyond the law's reach is skipped (a bilinear
//! gap's least value is at a corner), so the quadrature costs only where
//! the skirt touches. The largest pressure anywhere is at the node of
//! least gap, so the peak and the too-deep check read the nodes.

use pfric_contact::{ContactError, GreenwoodTripp, WavyContact};

use crate::quadrature::GAUSS_LEGENDRE_4;
use crate::skirt::SideMesh;
use crate::DynamicsError;

/// Below this change of the gap along a line (m), the line's mean is its
/// midpoint value: `2 (I(a) - I(a + d)) / 2d` would lose digits to
/// cancellation, and the midpoint's error, `p'' d^2 / 24`, is below 1e-8 of
/// `p` for any law whose scale is above 10 nm.
const FLAT_LINE: f64 = 1e-12;

/// The contact law of a side: the rough wavy surface's, the asperities'
/// alone, or none.
#[derive(Clone, Copy)]
pub(crate) enum ContactLaw<'a> {
    None,
    Asperities(&'a GreenwoodTripp),
    Wavy(&'a WavyContact),
}

impl<'a> ContactLaw<'a> {
    pub(crate) fn of(wavy: Option<&'a WavyContact>, asperities: Option<&'a GreenwoodTripp>) -> Self {
        match (wavy, asperities) {
            (Some(w), _) => ContactLaw::Wavy(w),
            (None, Some(a)) => ContactLaw::Asperities(a),
            (None, None) => ContactLaw::None,
        }
    }

    /// Gap at and above which the law carries nothing, m.
    fn reach(&self) -> f64 {
        match self {
            ContactLaw::None => f64::NEG_INFINITY,
            ContactLaw::Asperities(a) => a.cutoff_gap(),
            ContactLaw::Wavy(w) => w.first_contact_separation(),
        }
    }

    /// Pressure and slope at `h`, with the too-deep error of a wavy table
    /// continued below its end.
    fn pressure(&self, h: f64) -> Result<(f64, f64, Option<ContactError>), ContactError> {
        match self {
            ContactLaw::None => Ok((0.0, 0.0, None)),
            ContactLaw::Asperities(a) => {
                let s = a.pressure_and_derivative(h);
                Ok((s.pressure, s.dpressure_dgap, None))
            }
            ContactLaw::Wavy(w) => {
                let (s, beyond) = w.evaluate_continued(h)?;
                Ok((s.pressure, s.dpressure_dgap, beyond))
            }
        }
    }

    /// `int_h^inf p`, Pa m.
    fn integral(&self, h: f64) -> Result<f64, ContactError> {
        match self {
            ContactLaw::None => Ok(0.0),
            ContactLaw::Asperities(a) => Ok(a.pressure_integral(h)),
            ContactLaw::Wavy(w) => w.pressure_integral_continued(h),
        }
    }

    /// The mean of the law along a line whose gap runs linearly from
    /// `alpha` to `alpha + half_beta` (`half_beta = beta / 2`), with its
    /// derivatives in `alpha` and `beta`.
    fn line_mean(&self, alpha: f64, beta: f64) -> Result<[f64; 3], ContactError> {
        let end = alpha + 0.5 * beta;
        let reach = self.reach();
        if alpha >= reach && end >= reach {
            return Ok([0.0; 3]);
        }
        if (0.5 * beta).abs() < FLAT_LINE {
            let (p, dp, _) = self.pressure(alpha + 0.25 * beta)?;
            return Ok([p, dp, 0.25 * dp]);
        }
        let (p0, _, _) = self.pressure(alpha)?;
        let (p1, _, _) = self.pressure(end)?;
        let m = 2.0 * (self.integral(alpha)? - self.integral(end)?) / beta;
        Ok([m, 2.0 * (p1 - p0) / beta, (p1 - m) / beta])
    }
}

/// d(node pressure)/d(gap) over each node's 3 x 3 stencil of neighbours,
/// Pa/m: entry `(dj + 1) * 3 + (di + 1)` is the derivative in the gap of
/// node `(i + di, j + dj)`.
#[derive(Clone, Debug)]
pub(crate) struct ContactJacobian {
    nx: usize,
    stencil: Vec<[f64; 9]>,
}

impl ContactJacobian {
    pub(crate) fn new(nx: usize, n: usize) -> Self {
        Self { nx, stencil: vec![[0.0; 9]; n] }
    }

    /// A Jacobian with the given `(row, column, value)` entries, each
    /// within its row's stencil.
    #[cfg(test)]
    pub(crate) fn with_entries(nx: usize, n: usize, entries: &[(usize, usize, f64)]) -> Self {
        let mut me = Self::new(nx, n);
        for &(r, c, v) in entries {
            let di = (c % nx) as isize - (r % nx) as isize;
            let dj = (c / nx) as isize - (r / nx) as isize;
            assert!(di.abs() <= 1 && dj.abs() <= 1, "({r}, {c}) is outside the stencil");
            me.stencil[r][((dj + 1) * 3 + (di + 1)) as usize] = v;
        }
        me
    }

    /// d p_r / d h_c (zero outside `r`'s stencil).
    #[cfg(test)]
    pub(crate) fn entry(&self, r: usize, c: usize) -> f64 {
        let (ir, jr) = ((r % self.nx) as isize, (r / self.nx) as isize);
        let (ic, jc) = ((c % self.nx) as isize, (c / self.nx) as isize);
        let (di, dj) = (ic - ir, jc - jr);
        if di.abs() > 1 || dj.abs() > 1 {
            return 0.0;
        }
        self.stencil[r][((dj + 1) * 3 + (di + 1)) as usize]
    }

    /// The nonzero entries `(row, column, value)`.
    pub(crate) fn entries(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        let nx = self.nx as isize;
        let n = self.stencil.len() as isize;
        self.stencil.iter().enumerate().flat_map(move |(r, s)| {
            let (ir, jr) = (r as isize % nx, r as isize / nx);
            s.iter().enumerate().filter(|(_, v)| **v != 0.0).map(move |(slot, &v)| {
                let (di, dj) = (slot as isize % 3 - 1, slot as isize / 3 - 1);
                let c = (jr + dj) * nx + ir + di;
                debug_assert!(ir + di >= 0 && ir + di < nx && c >= 0 && c < n);
                (r, c as usize, v)
            })
        })
    }
}

/// Contact pressure per node (each node's mean over its control area) and
/// its [`ContactJacobian`] for the total gap `total`. Returns the largest
/// pressure anywhere and, for a wavy law, the too-deep error of the node of
/// least gap beyond its table (raised by the caller if this is the answer).
pub(crate) fn contact_pressure(
    law: ContactLaw<'_>,
    mesh: &SideMesh,
    ca_deg: f64,
    total: &[f64],
    contact: &mut [f64],
    jacobian: &mut ContactJacobian,
) -> Result<(f64, Option<(DynamicsError, f64)>), DynamicsError> {
    let (nx, ny) = (mesh.grid.nx, mesh.grid.ny);
    let error_at = |k: usize, source| DynamicsError::Contact {
        side: mesh.side.name(),
        ca_deg,
        depth_mm: mesh.z[k % nx] * 1e3,
        angle_deg: mesh.theta[k / nx].to_degrees(),
        gap_um: total[k] * 1e6,
        source,
    };
    let reach = law.reach();
    let mut peak = 0.0f64;
    let mut too_deep: Option<(DynamicsError, f64)> = None;
    for k in 0..total.len() {
        contact[k] = 0.0;
        jacobian.stencil[k] = [0.0; 9];
        if total[k] >= reach {
            continue;
        }
        let (p, _, beyond) = law.pressure(total[k]).map_err(|e| error_at(k, e))?;
        peak = peak.max(p);
        if let Some(e) = beyond {
            if too_deep.as_ref().is_none_or(|(_, deepest)| total[k] < *deepest) {
                too_deep = Some((error_at(k, e), total[k]));
            }
        }
    }
    if matches!(law, ContactLaw::None) {
        return Ok((peak, too_deep));
    }
    // The neighbours' offsets towards which a node has a quarter cell.
    let steps = |n: usize, i: usize| -> ([isize; 2], usize) {
        match (i > 0, i + 1 < n) {
            (true, true) => ([-1, 1], 2),
            (true, false) => ([-1, 0], 1),
            (false, true) => ([1, 0], 1),
            (false, false) => ([0, 0], 0),
        }
    };
    for j in 0..ny {
        for i in 0..nx {
            let k = j * nx + i;
            let (sx, nsx) = steps(nx, i);
            let (sy, nsy) = if ny > 1 { steps(ny, j) } else { ([0, 0], 0) };
            let (along_x, along_y) = (&sx[..nsx], &sy[..nsy]);
            // Nothing within reach in the node's 3 x 3 neighbourhood: no
            // quarter of its cell touches.
            let (i0, i1) = (i.saturating_sub(1), (i + 1).min(nx - 1));
            let (j0, j1) = (j.saturating_sub(1), (j + 1).min(ny - 1));
            if (j0..=j1).all(|jj| total[jj * nx + i0..=jj * nx + i1].iter().all(|&g| g >= reach)) {
                continue;
            }
            let mut sum = 0.0;
            let mut grad = [0.0; 9];
            let mut quarters = 0usize;
            let slot = |di: isize, dj: isize| ((dj + 1) * 3 + (di + 1)) as usize;
            for &a in along_x {
                let k10 = (k as isize + a) as usize;
                if along_y.is_empty() {
                    // A strip one node wide: a half cell along x, exact.
                    quarters += 1;
                    let (h00, h10) = (total[k], total[k10]);
                    if h00.min(h10) >= reach {
                        continue;
                    }
                    let [m, dm_da, dm_db] = law.line_mean(h00, h10 - h00).map_err(|e| error_at(k, e))?;
                    sum += m;
                    grad[slot(0, 0)] += dm_da - dm_db;
                    grad[slot(a, 0)] += dm_db;
                    continue;
                }
                for &b in along_y {
                    quarters += 1;
                    let k01 = (k as isize + b * nx as isize) as usize;
                    let k11 = (k01 as isize + a) as usize;
                    let h = [total[k], total[k10], total[k01], total[k11]];
                    if h.iter().all(|&g| g >= reach) {
                        continue;
                    }
                    let (q, dq) = quarter_mean(law, h).map_err(|e| error_at(k, e))?;
                    sum += q;
                    grad[slot(0, 0)] += dq[0];
                    grad[slot(a, 0)] += dq[1];
                    grad[slot(0, b)] += dq[2];
                    grad[slot(a, b)] += dq[3];
                }
            }
            // Every node has a quarter: the film grid has at least 3 nodes
            // along x (`Grid::validate`).
            let w = 1.0 / quarters as f64;
            contact[k] = w * sum;
            for (s, g) in jacobian.stencil[k].iter_mut().zip(grad) {
                *s = w * g;
            }
        }
    }
    Ok((peak, too_deep))
}

/// The mean of the law over one quarter cell with corner gaps
/// `[h_00, h_10, h_01, h_11]` (module docs), and its derivatives in them.
fn quarter_mean(law: ContactLaw<'_>, h: [f64; 4]) -> Result<(f64, [f64; 4]), ContactError> {
    let [h00, h10, h01, h11] = h;
    // Exact along eta, Gauss along xi: Q_eta; and with the roles swapped,
    // Q_xi (the same routine on the transposed corners).
    let (q_eta, d_eta) = exact_along_second(law, [h00, h10, h01, h11])?;
    let (q_xi, d_xi_t) = exact_along_second(law, [h00, h01, h10, h11])?;
    let d_xi = [d_xi_t[0], d_xi_t[2], d_xi_t[1], d_xi_t[3]];
    let s_xi = (h10 - h00).powi(2) + (h11 - h01).powi(2);
    let s_eta = (h01 - h00).powi(2) + (h11 - h10).powi(2);
    let s = s_xi + s_eta;
    if s == 0.0 {
        let q = 0.5 * (q_xi + q_eta);
        return Ok((q, std::array::from_fn(|c| 0.5 * (d_xi[c] + d_eta[c]))));
    }
    let w = s_xi / s;
    let ds_xi = [-2.0 * (h10 - h00), 2.0 * (h10 - h00), -2.0 * (h11 - h01), 2.0 * (h11 - h01)];
    let ds_eta = [-2.0 * (h01 - h00), -2.0 * (h11 - h10), 2.0 * (h01 - h00), 2.0 * (h11 - h10)];
    let q = w * q_xi + (1.0 - w) * q_eta;
    let dq = std::array::from_fn(|c| {
        let dw = (s_eta * ds_xi[c] - s_xi * ds_eta[c]) / (s * s);
        w * d_xi[c] + (1.0 - w) * d_eta[c] + (q_xi - q_eta) * dw
    });
    Ok((q, dq))
}

/// The quarter's mean exact along its second coordinate (`eta`: from
/// `h_00` towards `h_01`) and by Gauss-Legendre along the first, with its
/// derivatives in `[h_00, h_10, h_01, h_11]`.
fn exact_along_second(law: ContactLaw<'_>, h: [f64; 4]) -> Result<(f64, [f64; 4]), ContactError> {
    let [h00, h10, h01, h11] = h;
    let (mut q, mut dq) = (0.0, [0.0; 4]);
    for &(x, weight) in &GAUSS_LEGENDRE_4 {
        // The rule on [-1, 1] mapped to xi in [0, 1/2]; weights sum to 1.
        let xi = 0.25 * (1.0 + x);
        let wg = 0.5 * weight;
        let alpha = (1.0 - xi) * h00 + xi * h10;
        let beta = (1.0 - xi) * (h01 - h00) + xi * (h11 - h10);
        let [m, dm_da, dm_db] = law.line_mean(alpha, beta)?;
        q += wg * m;
        dq[0] += wg * (1.0 - xi) * (dm_da - dm_db);
        dq[1] += wg * xi * (dm_da - dm_db);
        dq[2] += wg * (1.0 - xi) * dm_db;
        dq[3] += wg * xi * dm_db;
    }
    Ok((q, dq))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skirt::{Profile, Side, SkirtGeometry};
    use pfric_contact::Roughness;

    /// A 90 mm x 60 deg side of a 152 mm bore (the shipped skirt's size).
    fn mesh(nz: usize, ntheta: usize) -> SideMesh {
        SkirtGeometry {
            radius: 0.076,
            length: 0.09,
            arc: 60f64.to_radians(),
            size_scale: 1.0,
            clearance: 0.0,
            profile: Profile::PowerLaw { drop: 0.0, exponent: 2.0, crown_fraction: 0.5 },
            ovality: 0.0,
        }
        .mesh(Side::Thrust, nz, ntheta)
        .unwrap()
    }

    /// sigma = 0.5 um: reach 4 um.
    fn asperities() -> GreenwoodTripp {
        GreenwoodTripp::with_modulus(Roughness::new(0.5e-6, 0.04, 0.001).unwrap(), 100e9).unwrap()
    }

    fn force(law: ContactLaw<'_>, m: &SideMesh, gap: &[f64]) -> (f64, Vec<f64>, ContactJacobian) {
        let n = gap.len();
        let (mut p, mut jac) = (vec![0.0; n], ContactJacobian::new(m.grid.nx, n));
        contact_pressure(law, m, 0.0, gap, &mut p, &mut jac).unwrap();
        let f = p.iter().zip(&m.area).map(|(p, a)| p * a).sum();
        (f, p, jac)
    }

    /// The integral of the law over a gap field, by the midpoint rule on an
    /// `n_z x n_s` sub-grid of the box `z0..z1 x s0..s1` outside which the
    /// gap is beyond the law's reach: a second method (the law's pressure
    /// at points, never its integral).
    fn reference_force(
        law: &GreenwoodTripp,
        gap: impl Fn(f64, f64) -> f64,
        [z0, z1, s0, s1]: [f64; 4],
        [nz, ns]: [usize; 2],
    ) -> f64 {
        let (dz, ds) = ((z1 - z0) / nz as f64, (s1 - s0) / ns as f64);
        let mut sum = 0.0;
        for j in 0..ns {
            for i in 0..nz {
                sum += law.pressure(gap(z0 + (i as f64 + 0.5) * dz, s0 + (j as f64 + 0.5) * ds));
            }
        }
        sum * dz * ds
    }

    /// A uniform gap: every node carries the law at that gap, and each
    /// stencil sums to the law's slope (a uniform shift of all gaps).
    #[test]
    fn uniform_gap_is_the_law_itself() {
        let gt = asperities();
        let m = mesh(20, 10);
        let h = 1.1e-6;
        let (_, p, jac) = force(ContactLaw::Asperities(&gt), &m, &vec![h; m.grid.len()]);
        let exact = gt.pressure_and_derivative(h);
        for (k, pk) in p.iter().enumerate() {
            assert!((pk / exact.pressure - 1.0).abs() < 1e-8, "node {k}: {pk} vs {}", exact.pressure);
            let row: f64 = jac.stencil[k].iter().sum();
            assert!((row / exact.dpressure_dgap - 1.0).abs() < 1e-6, "node {k}: {row} vs {}", exact.dpressure_dgap);
        }
    }

    /// The skirt's edge strip: the gap rises linearly across the arc from
    /// 0.6 um at one edge by 20 um a cell (the law reaches 4 um, a fifth of
    /// a cell). The bilinear gap is exact, so the force matches the
    /// sub-grid reference to its own 1e-6 error; sampling the law at the
    /// nodes misses it by more than a factor of two.
    #[test]
    fn a_contact_strip_narrower_than_a_cell_carries_its_force() {
        let gt = asperities();
        let m = mesh(20, 10);
        let slope = 20e-6 / m.grid.dy();
        let gap = |_z: f64, s: f64| 0.6e-6 + slope * s;
        let nodal: Vec<f64> = (0..m.grid.len()).map(|k| gap(0.0, m.grid.y(k / m.grid.nx))).collect();
        let (f, _, _) = force(ContactLaw::Asperities(&gt), &m, &nodal);
        // Sub-steps of 1 nm in the gap: the midpoint rule's error is below
        // 1e-6.
        let box_ = [0.0, m.grid.length, 0.0, (gt.cutoff_gap() - 0.6e-6) / slope];
        let reference = reference_force(&gt, gap, box_, [4, 3400]);
        assert!((f / reference - 1.0).abs() < 1e-5, "{f} vs {reference}");
        let sampled: f64 = nodal.iter().zip(&m.area).map(|(h, a)| gt.pressure(*h) * a).sum();
        assert!(sampled > 2.0 * reference, "{sampled} vs {reference}");
    }

    /// A skirt pressed on the liner near mid-length and at one edge: a gap
    /// quadratic along z (0.9 um from the crown to the next node on 20 x 10)
    /// and linear across the arc, so the law reaches a patch about 20 x 3 mm
    /// and its pressure sits on a tenth of that. The force converges at
    /// second order in the spacing to the sub-grid reference: the error is
    /// the bilinear gap's, h'' dz^2 / 8 = 0.22 um above the true gap midway
    /// on 20 x 10, against the law's scale of 0.25 um there, so that grid
    /// is 39 % low (11 % on 40 x 20, 2.8 % on 80 x 40). The node nearest
    /// the crown sampled over its whole cell makes 20 x 10 22 times too
    /// high.
    #[test]
    fn a_touching_patch_converges_at_second_order() {
        let gt = asperities();
        let gap = |z: f64, s: f64| -0.5e-6 + 4e-2 * (z - 0.047).powi(2) + 1.5e-3 * s;
        // Inside the box the gap changes by at most 0.01 um a sub-step.
        let reference = reference_force(&gt, gap, [0.0364, 0.0576, 0.0, 0.003], [2000, 500]);
        let mut errors = Vec::new();
        for (nz, ns) in [(20, 10), (40, 20), (80, 40)] {
            let m = mesh(nz, ns);
            let nodal: Vec<f64> =
                (0..m.grid.len()).map(|k| gap(m.grid.x(k % m.grid.nx), m.grid.y(k / m.grid.nx))).collect();
            let (f, _, _) = force(ContactLaw::Asperities(&gt), &m, &nodal);
            errors.push((f / reference - 1.0).abs());
            if nz == 20 {
                let sampled: f64 = nodal.iter().zip(&m.area).map(|(h, a)| gt.pressure(*h) * a).sum();
                assert!(sampled > 10.0 * reference, "{sampled} vs {reference}");
            }
        }
        assert!(errors[0] < 0.4, "{errors:?}");
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(order > 1.7, "{errors:?}: order {order}");
        }
    }

    /// The stencil is the derivative of the node pressures: central
    /// differences of every node's pressure in every node's gap, on a grid
    /// where each quarter has a different slope in both directions (so the
    /// blend's weight moves), and a 1-D strip.
    #[test]
    fn stencil_is_the_derivative_of_the_node_pressures() {
        let gt = asperities();
        for (nz, ns) in [(6, 5), (7, 1)] {
            let m = mesh(nz, ns);
            let n = m.grid.len();
            let gap: Vec<f64> = (0..n)
                .map(|k| {
                    let (i, j) = ((k % nz) as f64, (k / nz) as f64);
                    0.3e-6 + 0.9e-6 * ((1.3 * i + 0.7 * j).sin() + 1.0) + 0.2e-6 * i * j
                })
                .collect();
            let (_, _, jac) = force(ContactLaw::Asperities(&gt), &m, &gap);
            let dh = 1e-11;
            for c in 0..n {
                let (mut up, mut down) = (gap.clone(), gap.clone());
                up[c] += dh;
                down[c] -= dh;
                let (_, pu, _) = force(ContactLaw::Asperities(&gt), &m, &up);
                let (_, pd, _) = force(ContactLaw::Asperities(&gt), &m, &down);
                for r in 0..n {
                    let fd = (pu[r] - pd[r]) / (2.0 * dh);
                    let exact = jac.entry(r, c);
                    let scale = gt.pressure_and_derivative(0.3e-6).dpressure_dgap.abs();
                    assert!((fd - exact).abs() <= 1e-5 * scale, "{nz} x {ns}, d p_{r} / d h_{c}: {fd} vs {exact}");
                }
            }
        }
    }
}
