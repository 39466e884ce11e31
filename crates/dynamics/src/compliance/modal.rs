//! The modal (truncated eigen-) form of a compliance matrix.
//!
//! Compiled for the crate's tests only: no cycle applies `C` in modal form
//! (the coupling applies the dense matrix), but the decomposition checks the
//! spectrum of the built-in shell (`C phi = lambda phi`) and measures how
//! many modes a reduced `C` would need (MODEL.md Section 8 allows a reduced
//! form if its error is stated).

use super::{check_len, ComplianceError, ComplianceMatrix};

impl ComplianceMatrix {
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

#[cfg(test)]
mod tests {
    use crate::compliance::{SkirtGrid, SkirtShell};

    fn uniform(n: usize, p: f64) -> Vec<f64> {
        vec![p; n]
    }

    /// The side grid of the compliance tests (tests/compliance.rs): 90 mm by
    /// 65 deg of a 76 mm radius.
    fn skirt_grid(nx: usize, ny: usize) -> SkirtGrid {
        let r: f64 = 0.076;
        SkirtGrid::new(nx, ny, 0.09, r * 65f64.to_radians()).unwrap()
    }

    #[test]
    fn reduced_form_error_is_measured_and_converges() {
        let g = skirt_grid(20, 12);
        let c = SkirtShell::aluminium(0.076, 0.005).compliance(&g).unwrap();
        let n = g.len();
        let full = c.modes().unwrap();
        let a = g.nodal_areas();
        // Direct Frobenius error of the energy form S = A^1/2 G A^1/2.
        let s_of = |col: &dyn Fn(usize, &mut [f64])| -> Vec<f64> {
            let mut s = vec![0.0; n * n];
            let mut e = vec![0.0; n];
            let mut out = vec![0.0; n];
            for j in 0..n {
                e.fill(0.0);
                e[j] = 1.0 / a[j].sqrt(); // p = A^-1/2 e_j
                col(j, &mut out);
                let _ = &e;
                for i in 0..n {
                    s[i * n + j] = a[i].sqrt() * out[i];
                }
            }
            s
        };
        let s_full = s_of(&|j, out| {
            let mut p = vec![0.0; n];
            p[j] = 1.0 / a[j].sqrt();
            c.apply(&p, out).unwrap();
        });
        let norm: f64 = s_full.iter().map(|v| v * v).sum::<f64>().sqrt();
        let p_uniform = uniform(n, 1e6);
        let mut last = f64::INFINITY;
        for k in [5, 10, 20, 40, 80] {
            let red = full.clone().truncate(k);
            let s_k = s_of(&|j, out| {
                let mut p = vec![0.0; n];
                p[j] = 1.0 / a[j].sqrt();
                red.apply(&p, out).unwrap();
            });
            let direct: f64 = s_full.iter().zip(&s_k).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt() / norm;
            let fro = red.frobenius_error(&c).unwrap();
            let est = red.frobenius_error_estimate();
            let dh_err = red.max_relative_error(&c, &p_uniform).unwrap();
            println!(
                "modal k = {k:3}: Frobenius {fro:.3e} (test's direct {direct:.3e}, eigenvalue estimate {est:.3e}), \
                 uniform 1 MPa max dh error {dh_err:.3e}"
            );
            assert!((direct - fro).abs() < 1e-9 * fro + 1e-12, "{direct} vs {fro}");
            assert!((est - fro).abs() < 0.01 * fro, "{est} vs {fro}");
            assert!(fro < last);
            last = fro;
            if k == 40 {
                assert!(dh_err < 0.02, "{dh_err}");
            }
        }
        // All modes: the full matrix back.
        let all = c.reduced(n).unwrap();
        let full_err = all.frobenius_error(&c).unwrap();
        println!(
            "all {n} modes: Frobenius error {full_err:.3e}, dh {:.3e}, rank {}",
            all.max_relative_error(&c, &p_uniform).unwrap(),
            all.rank()
        );
        assert!(full_err < 1e-10, "{full_err}");
        assert!(all.max_relative_error(&c, &p_uniform).unwrap() < 1e-10);
        // C phi = lambda phi.
        let mut cphi = vec![0.0; n];
        c.apply(full.mode(0), &mut cphi).unwrap();
        let l0 = full.eigenvalues()[0];
        let scale = full.mode(0).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (x, phi) in cphi.iter().zip(full.mode(0)) {
            assert!((x - l0 * phi).abs() < 1e-9 * l0 * scale);
        }
    }

    /// G is positive definite on the unconstrained nodes (moved from
    /// tests/compliance.rs `e_reciprocity_symmetry_positive_definite`): one
    /// positive eigenvalue per node that can move (the clamped top row and the
    /// supported side edges cannot), none negative beyond round-off.
    #[test]
    fn positive_definite_on_free_nodes() {
        let g = skirt_grid(13, 9);
        let c = SkirtShell::aluminium(0.076, 0.005).compliance(&g).unwrap();
        let free_nodes = (1..g.nx).count() * (g.ny - 2);
        let modes = c.modes().unwrap();
        let lam = modes.eigenvalues();
        let positive = lam.iter().filter(|&&l| l > 1e-9 * lam[0]).count();
        assert_eq!(positive, free_nodes);
        assert!(lam.iter().all(|&l| l > -1e-12 * lam[0]));
    }
}
