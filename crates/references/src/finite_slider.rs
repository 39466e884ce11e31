//! 2. Finite-width plane inclined slider (side leakage), Fourier series.

use crate::inclined_slider::InclinedSlider;
use crate::numerics::solve_tridiagonal;
use std::f64::consts::PI;

/// Result of [`finite_slider_load`].
#[derive(Clone, Copy, Debug)]
pub struct FiniteSliderLoad {
    /// Total load W, N.
    pub load: f64,
    /// Load coefficient W h0^2 / (mu U L^2 B) (same normalisation as
    /// [`InclinedSlider::load_coefficient_of`], which is its B -> inf limit).
    pub load_coefficient: f64,
    /// Ratio to the infinitely wide value, W / (B W_inf') (side-leakage factor).
    pub side_leakage_factor: f64,
    /// Highest (odd) Fourier mode summed explicitly.
    pub n_max: usize,
    /// Relative size of the analytic tail added for the modes above n_max.
    pub tail_relative: f64,
    /// Relative uncertainty of that tail (one-term vs two-term tail model).
    pub truncation_uncertainty: f64,
    /// Relative discretisation uncertainty of the mode solutions (sum of the
    /// per-mode Richardson corrections' last-level changes).
    pub discretisation_uncertainty: f64,
}

/// Integral over X in [0, 1] of the solution of the mode ODE
/// `(H^3 phi')' - lam^2 H^3 phi = 6 H'`, `phi(0) = phi(1) = 0`,
/// `H = K - (K-1) X`, on a cosine-clustered grid of `n` intervals.
///
/// Discretisation: with `X = (1 - cos(pi xi))/2`, the equation is written in
/// conservative form in the uniform variable `xi`,
/// `d/dxi( (H^3/X_xi) dphi/dxi ) - lam^2 H^3 X_xi phi = 6 H' X_xi`,
/// and discretised with the symmetric three-point scheme (face coefficients
/// evaluated exactly at the half nodes); the integral `int phi X_xi dxi` by
/// the trapezoidal rule. Both errors expand in even powers of `1/n` (the map
/// makes `phi(X(xi))` even about both ends), which the Richardson
/// extrapolation in [`slider_mode_integral`] relies on.
pub fn slider_mode_integral_grid(k: f64, lam: f64, n: usize) -> f64 {
    let dxi = 1.0 / n as f64;
    let hh = |xx: f64| k - (k - 1.0) * xx;
    let xmap = |xi: f64| 0.5 * (1.0 - (PI * xi).cos());
    let xd = |xi: f64| 0.5 * PI * (PI * xi).sin();
    let m = n - 1;
    let mut sub = vec![0.0; m];
    let mut diag = vec![0.0; m];
    let mut sup = vec![0.0; m];
    let mut rhs = vec![0.0; m];
    let dh = -(k - 1.0);
    let lam2 = lam * lam;
    let inv = 1.0 / (dxi * dxi);
    for j in 0..m {
        let i = (j + 1) as f64;
        let xl = (i - 0.5) * dxi;
        let xr = (i + 0.5) * dxi;
        let al = hh(xmap(xl)).powi(3) / xd(xl);
        let ar = hh(xmap(xr)).powi(3) / xd(xr);
        let xdi = xd(i * dxi);
        let hi = hh(xmap(i * dxi));
        sub[j] = al * inv;
        sup[j] = ar * inv;
        diag[j] = -(al + ar) * inv - lam2 * hi * hi * hi * xdi;
        rhs[j] = 6.0 * dh * xdi;
    }
    let phi = solve_tridiagonal(&sub, &diag, &sup, &rhs).expect("mode system is diagonally dominant");
    let mut s = 0.0;
    for j in 0..m {
        s += phi[j] * xd((j + 1) as f64 * dxi);
    }
    s * dxi
}

/// Richardson-extrapolated mode integral: returns (value, error estimate).
///
/// Grids of `n0, 2 n0, 4 n0, 8 n0` intervals, `n0 = max(32, 6 sqrt(lam))` so
/// that the boundary layers of width `1/lam` at the two ends hold a fixed
/// number of nodes for every mode; three Richardson levels (eliminating the
/// `n^-2`, `n^-4`, `n^-6` error terms). The error estimate is the change made
/// by the last level, i.e. the error of the fourth-order value, so it bounds
/// the (sixth-order) returned value conservatively.
pub fn slider_mode_integral(k: f64, lam: f64) -> (f64, f64) {
    let n0 = (6.0 * lam.sqrt()).ceil().max(32.0) as usize;
    let i: Vec<f64> = (0..4).map(|l| slider_mode_integral_grid(k, lam, n0 << l)).collect();
    let r1: Vec<f64> = (0..3).map(|l| (4.0 * i[l + 1] - i[l]) / 3.0).collect();
    let r2: Vec<f64> = (0..2).map(|l| (16.0 * r1[l + 1] - r1[l]) / 15.0).collect();
    let r3 = (64.0 * r2[1] - r2[0]) / 63.0;
    (r3, (r3 - r2[1]).abs())
}

/// `sum_{m odd, m > n} m^(-s)` for s >= 2: 50 direct terms plus the
/// Euler-Maclaurin remainder for step 2,
/// `sum_{j>=0} f(M + 2j) = (1/2) int_M^inf f + f(M)/2 - (1/6) f'(M) + O(M^(-s-3))`.
fn odd_zeta_tail(n: usize, s: i32) -> f64 {
    let mut sum = 0.0;
    let mut m = n as f64 + 2.0;
    for _ in 0..50 {
        sum += m.powi(-s);
        m += 2.0;
    }
    let sf = s as f64;
    sum + 0.5 * m.powi(1 - s) / (sf - 1.0) + 0.5 * m.powi(-s) + sf * m.powi(-s - 1) / 6.0
}

/// Load of the finite-width plane inclined slider with side leakage.
///
/// Geometry: `0 <= x <= L` (sliding direction), `0 <= y <= B`, gap
/// `h = h0 (K - (K-1) x/L)`, lower surface moving at `U` in `+x`, `p = 0` on
/// all four edges.
///
/// Derivation. Reynolds `d/dx(h^3 p_x) + h^3 p_yy = 6 mu U h'` with the sine
/// series `1 = sum_{n odd} (4/(n pi)) sin(n pi y/B)` gives
/// `p = sum_{n odd} f_n(x) sin(n pi y/B)`,
/// `(h^3 f_n')' - (n pi/B)^2 h^3 f_n = 6 mu U h' 4/(n pi)`, `f_n(0) = f_n(L) = 0`.
/// In `X = x/L`, `H = h/h0`, `f_n = (mu U L/h0^2)(4/(n pi)) phi_n(X)` where
/// `phi_n` solves the mode ODE of [`slider_mode_integral_grid`] with
/// `lam = n pi L/B`; since `int_0^B sin(n pi y/B) dy = 2B/(n pi)`,
///
/// `W h0^2/(mu U L^2 B) = sum_{n odd} 8/(n^2 pi^2) int_0^1 phi_n dX`.
///
/// Each mode integral is computed to about 1e-12 relative (Richardson,
/// see [`slider_mode_integral`]). The terms decay like `n^-4` (the outer
/// solution `phi_n ~ -6H'/(lam^2 H^3)`); modes are summed until the one-term
/// tail `A sum_{m>n} m^-4` is below 1e-9 of the sum (at most n = 4001), and
/// the tail `A T4 + B T5`, fitted to the last two modes, is added.
/// Limits (both checked in the tests): `B/L -> inf` gives
/// [`InclinedSlider::load_coefficient_of`]; `B/L -> 0` gives the
/// narrow-slider result `W = mu U B^3 (1 - 1/K^2)/(4 h0^2)` (from
/// `h^3 p_yy = 6 mu U h'`).
pub fn finite_slider_load(k: f64, length: f64, width: f64, u: f64, mu: f64, h0: f64) -> FiniteSliderLoad {
    finite_slider_load_tol(k, length, width, u, mu, h0, 1e-9)
}

/// [`finite_slider_load`] with a chosen series-truncation tolerance: modes
/// are summed until the one-term tail estimate is below `tail_tol` of the sum
/// (the fitted tail is still added, so the actual error is far smaller).
pub fn finite_slider_load_tol(
    k: f64,
    length: f64,
    width: f64,
    u: f64,
    mu: f64,
    h0: f64,
    tail_tol: f64,
) -> FiniteSliderLoad {
    assert!(k > 1.0 && length > 0.0 && width > 0.0);
    let beta = width / length; // B/L
    let mut sum = 0.0;
    let mut disc = 0.0;
    let mut last: Vec<(f64, f64)> = Vec::new(); // (n, a_n)
    let mut n = 1usize;
    let n_cap = 4001usize;
    loop {
        let nf = n as f64;
        let lam = nf * PI / beta;
        let (ii, err) = slider_mode_integral(k, lam);
        let c = 8.0 / (nf * nf * PI * PI);
        let a = c * ii;
        sum += a;
        disc += c * err;
        last.push((nf, a));
        if last.len() > 2 {
            last.remove(0);
        }
        if n >= 41 {
            let a4 = a * nf.powi(4);
            let tail1 = a4 * odd_zeta_tail(n, 4);
            if tail1.abs() < tail_tol * sum.abs() || n >= n_cap {
                break;
            }
        }
        n += 2;
    }
    let (n1, a1) = last[0];
    let (n2, a2) = last[1];
    let bb = (a1 * n1.powi(4) - a2 * n2.powi(4)) / (1.0 / n1 - 1.0 / n2);
    let aa = a2 * n2.powi(4) - bb / n2;
    let tail2 = aa * odd_zeta_tail(n, 4) + bb * odd_zeta_tail(n, 5);
    let tail1 = a2 * n2.powi(4) * odd_zeta_tail(n, 4);
    let total = sum + tail2;
    let w_inf = InclinedSlider::load_coefficient_of(k);
    FiniteSliderLoad {
        load: total * mu * u * length * length * width / (h0 * h0),
        load_coefficient: total,
        side_leakage_factor: total / w_inf,
        n_max: n,
        tail_relative: (tail2 / total).abs(),
        truncation_uncertainty: ((tail2 - tail1) / total).abs(),
        discretisation_uncertainty: (disc / total).abs(),
    }
}

/// Narrow-slider (B << L) limit of the finite slider load, N:
/// `W = mu U B^3 (1 - 1/K^2) / (4 h0^2)` (independent of L).
pub fn narrow_slider_load(k: f64, width: f64, u: f64, mu: f64, h0: f64) -> f64 {
    mu * u * width.powi(3) * (1.0 - 1.0 / (k * k)) / (4.0 * h0 * h0)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::*;

    #[allow(dead_code)]
    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }
    /// RK4 shooting for the mode ODE (independent of the FD solver).
    fn mode_integral_shooting(k: f64, lam: f64, steps: usize) -> f64 {
        let hh = |x: f64| k - (k - 1.0) * x;
        let dh = -(k - 1.0);
        // y = (phi, H^3 phi', int phi), forcing flag f.
        let rhs = |x: f64, y: [f64; 3], f: f64| -> [f64; 3] {
            let h3 = hh(x).powi(3);
            [y[1] / h3, lam * lam * h3 * y[0] + f * 6.0 * dh, y[0]]
        };
        let integ = |y0: [f64; 3], f: f64| -> [f64; 3] {
            let dx = 1.0 / steps as f64;
            let mut y = y0;
            for i in 0..steps {
                let x = i as f64 * dx;
                let k1 = rhs(x, y, f);
                let y2: [f64; 3] = std::array::from_fn(|j| y[j] + 0.5 * dx * k1[j]);
                let k2 = rhs(x + 0.5 * dx, y2, f);
                let y3: [f64; 3] = std::array::from_fn(|j| y[j] + 0.5 * dx * k2[j]);
                let k3 = rhs(x + 0.5 * dx, y3, f);
                let y4: [f64; 3] = std::array::from_fn(|j| y[j] + dx * k3[j]);
                let k4 = rhs(x + dx, y4, f);
                y = std::array::from_fn(|j| y[j] + dx / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
            }
            y
        };
        let yp = integ([0.0, 0.0, 0.0], 1.0);
        let yh = integ([0.0, 1.0, 0.0], 0.0);
        let s = -yp[0] / yh[0];
        yp[2] + s * yh[2]
    }

    #[test]
    fn slider_mode_solver_matches_shooting_and_converges() {
        for &(k, lam) in &[(2.0, PI), (3.0, 0.5 * PI), (1.5, 4.0 * PI)] {
            let (fd, err) = slider_mode_integral(k, lam);
            let sh = mode_integral_shooting(k, lam, 4000);
            assert!(rel(fd, sh) < 5e-11, "K={k} lam={lam}: FD {fd} vs RK4 {sh}");
            assert!(err < 1e-10 * fd.abs(), "error estimate {err}");
            // Raw second-order convergence of the grid solution.
            let e1 = (slider_mode_integral_grid(k, lam, 64) - fd).abs();
            let e2 = (slider_mode_integral_grid(k, lam, 128) - fd).abs();
            let ratio = e1 / e2;
            assert!((ratio - 4.0).abs() < 0.1, "observed order ratio {ratio}");
        }
        // A high mode (thin boundary layers), still converged.
        let lam = 801.0 * PI;
        let (fd, err) = slider_mode_integral(2.0, lam);
        assert!(err < 1e-9 * fd.abs(), "high mode: {fd} +- {err}");
    }

    /// Independent 2-D check: conservative five-point FD of the full Reynolds
    /// equation on the rectangle, SOR, trapezoidal load; returns W h0^2/(mu U L^2 B).
    fn finite_slider_fd2d(k: f64, beta: f64, n: usize) -> f64 {
        let (nx, ny) = (n, n);
        let dx = 1.0 / nx as f64;
        let dy = beta / ny as f64;
        let hh = |x: f64| k - (k - 1.0) * x;
        let mut p = vec![0.0; (nx + 1) * (ny + 1)];
        let idx = |i: usize, j: usize| i * (ny + 1) + j;
        let omega = 2.0 / (1.0 + (PI / n as f64).sin());
        for _sweep in 0..20000 {
            let mut change: f64 = 0.0;
            for i in 1..nx {
                let x = i as f64 * dx;
                let ae = hh(x + 0.5 * dx).powi(3) / (dx * dx);
                let aw = hh(x - 0.5 * dx).powi(3) / (dx * dx);
                let an = hh(x).powi(3) / (dy * dy);
                let diag = ae + aw + 2.0 * an;
                let rhs = 6.0 * (-(k - 1.0));
                for j in 1..ny {
                    let s = ae * p[idx(i + 1, j)] + aw * p[idx(i - 1, j)] + an * (p[idx(i, j + 1)] + p[idx(i, j - 1)]);
                    let new = (s - rhs) / diag;
                    let d = new - p[idx(i, j)];
                    p[idx(i, j)] += omega * d;
                    change = change.max(d.abs());
                }
            }
            if change < 1e-15 {
                break;
            }
        }
        let mut w = 0.0;
        for i in 1..nx {
            for j in 1..ny {
                w += p[idx(i, j)];
            }
        }
        w * dx * dy / beta
    }

    #[test]
    fn finite_slider_series_checks() {
        // (a) against an independent 2-D finite-difference solution (Richardson 40/80).
        let k = 2.0;
        let ser = finite_slider_load(k, 0.02, 0.02, 2.0, 0.01, 5e-6);
        let w1 = finite_slider_fd2d(k, 1.0, 40);
        let w2 = finite_slider_fd2d(k, 1.0, 80);
        let wr = (4.0 * w2 - w1) / 3.0;
        // Observed (n = 40, 80, 160, 320): raw errors 2.5e-3, 6.3e-4, 1.6e-4, 4.0e-5
        // (second order); Richardson 1.8e-6, 1.3e-7, 9e-9.
        assert!(rel(wr, ser.load_coefficient) < 5e-6, "2-D FD {wr} (raw {w2}) vs series {}", ser.load_coefficient);
        assert!(
            rel(w2, ser.load_coefficient) < 1e-3 && rel(w1, ser.load_coefficient) > 3.5 * rel(w2, ser.load_coefficient)
        );
        assert!(ser.truncation_uncertainty < 1e-9 && ser.discretisation_uncertainty < 1e-9, "{ser:?}");
        assert!(ser.tail_relative < 1e-8, "{ser:?}");
        // Dimensional consistency.
        let w_dim = ser.load_coefficient * 0.01 * 2.0 * 0.02 * 0.02 * 0.02 / (5e-6 * 5e-6);
        assert!(rel(ser.load, w_dim) < 1e-14);
        // (b) wide limit: side-leakage correction ~ L/B.
        let fsl = |b: f64| finite_slider_load_tol(k, 1.0, b, 1.0, 1.0, 1.0, 1e-7);
        let wide = fsl(40.0);
        let winf = InclinedSlider::load_coefficient_of(k);
        assert!(wide.load_coefficient < winf && rel(wide.load_coefficient, winf) < 0.05, "{wide:?}");
        let wider = fsl(80.0);
        let r = (winf - wide.load_coefficient) / (winf - wider.load_coefficient);
        assert!((r - 2.0).abs() < 0.1, "side-leakage deficit should halve when B doubles: {r}");
        // (c) narrow limit.
        let narrow = fsl(0.1);
        let short = narrow_slider_load(k, 0.1, 1.0, 1.0, 1.0);
        assert!(narrow.load < short && rel(narrow.load, short) < 0.12, "{} vs {}", narrow.load, short);
        let narrower = fsl(0.05);
        let short2 = narrow_slider_load(k, 0.05, 1.0, 1.0, 1.0);
        assert!(rel(narrower.load, short2) < 0.55 * rel(narrow.load, short));
        // (d) monotone in B/L.
        let mut last = 0.0;
        for &b in &[0.25, 0.5, 1.0, 2.0, 4.0] {
            let w = fsl(b).load_coefficient;
            assert!(w > last);
            last = w;
        }
    }
}
