//! Small numerical helpers for the reference solutions (test support only).
//!
//! Everything here is test-support code: plain `f64`, `std` only, written for
//! clarity and robustness rather than speed. None of it is used by the
//! production crates, and none of it calls the production crates, so the
//! references built on it stay independent of the code they check.
//!
//! Contents
//! - [`brent`]: bracketing root finder (Brent-Dekker: bisection + secant +
//!   inverse quadratic interpolation), guaranteed to converge on a sign change.
//! - [`adaptive_simpson`]: recursive adaptive Simpson quadrature with the
//!   Richardson (1/15) correction.
//! - [`gauss_kronrod`]: globally adaptive 7-point Gauss / 15-point Kronrod
//!   quadrature (the QUADPACK QK15 pair), returning value and error estimate.
//! - [`golden_section_max`]: maximiser of a unimodal function on an interval.
//! - [`solve_tridiagonal`]: Gaussian elimination with partial pivoting for a
//!   tridiagonal system (the LAPACK `gtsv` algorithm).

/// Brent-Dekker root finder on a bracket `[a, b]` with `f(a) f(b) <= 0`.
///
/// Test support. Converges when the bracket is shorter than
/// `2 * (4 eps |x| + xtol)` or `f(x) == 0`. Returns `Err` if the bracket does
/// not contain a sign change or the iteration limit (200) is hit.
pub fn brent<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64, xtol: f64) -> Result<f64, String> {
    let (mut a, mut b) = (a, b);
    let mut fa = f(a);
    let mut fb = f(b);
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if !(fa.is_finite() && fb.is_finite()) || fa.signum() == fb.signum() {
        return Err(format!("brent: no sign change on [{a}, {b}] (f(a) = {fa}, f(b) = {fb})"));
    }
    let mut c = a;
    let mut fc = fa;
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 4.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // Attempt inverse quadratic interpolation (or secant).
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * xm * q - (tol1 * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        if d.abs() > tol1 {
            b += d;
        } else {
            b += tol1.copysign(xm);
        }
        fb = f(b);
    }
    Err("brent: iteration limit reached".to_string())
}

/// Adaptive Simpson quadrature of `f` over `[a, b]` to absolute tolerance `tol`.
///
/// Test support. Classic recursive scheme: a panel is accepted when the two
/// half-panel Simpson sums differ from the whole-panel sum by less than
/// `15 tol`; the accepted value includes the Richardson correction
/// `(S2 - S1)/15`. Recursion depth is capped at 50.
pub fn adaptive_simpson<F: Fn(f64) -> f64>(f: F, a: f64, b: f64, tol: f64) -> f64 {
    fn rec<F: Fn(f64) -> f64>(
        f: &F,
        a: f64,
        b: f64,
        fa: f64,
        fm: f64,
        fb: f64,
        whole: f64,
        tol: f64,
        depth: u32,
    ) -> f64 {
        let m = 0.5 * (a + b);
        let lm = 0.5 * (a + m);
        let rm = 0.5 * (m + b);
        let flm = f(lm);
        let frm = f(rm);
        let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
        let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
        let delta = left + right - whole;
        if depth == 0 || delta.abs() <= 15.0 * tol {
            left + right + delta / 15.0
        } else {
            rec(f, a, m, fa, flm, fm, left, 0.5 * tol, depth - 1)
                + rec(f, m, b, fm, frm, fb, right, 0.5 * tol, depth - 1)
        }
    }
    let fa = f(a);
    let fb = f(b);
    let m = 0.5 * (a + b);
    let fm = f(m);
    let whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
    rec(&f, a, b, fa, fm, fb, whole, tol, 50)
}

// QUADPACK QK15 abscissae (Kronrod points on [0, 1] of the symmetric rule)
// and weights. xgk[1], xgk[3], xgk[5], xgk[7] are the 7-point Gauss nodes.
const XGK: [f64; 8] = [
    0.991_455_371_120_812_639_206_854_697_526_329,
    0.949_107_912_342_758_524_526_189_684_047_851,
    0.864_864_423_359_769_072_789_712_788_640_926,
    0.741_531_185_599_394_439_863_864_773_280_788,
    0.586_087_235_467_691_130_294_144_845_693_013,
    0.405_845_151_377_397_166_906_606_412_076_961,
    0.207_784_955_007_898_467_600_689_403_773_245,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_224_963_732_008_058_970,
    0.063_092_092_629_978_553_290_700_663_189_204,
    0.104_790_010_322_250_183_839_876_322_541_518,
    0.140_653_259_715_525_918_745_189_590_510_238,
    0.169_004_726_639_267_902_826_583_426_598_550,
    0.190_350_578_064_785_409_913_256_402_421_014,
    0.204_432_940_075_298_892_414_161_999_234_649,
    0.209_482_141_084_727_828_012_999_174_891_714,
];
const WG: [f64; 4] = [
    0.129_484_966_168_869_693_270_611_432_679_082,
    0.279_705_391_489_276_667_901_467_771_423_780,
    0.381_830_050_505_118_944_950_369_775_488_975,
    0.417_959_183_673_469_387_755_102_040_816_327,
];

/// One 15-point Kronrod panel on `[a, b]`: (Kronrod value, |Kronrod - Gauss|).
pub fn qk15<F: Fn(f64) -> f64>(f: &F, a: f64, b: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut rk = fc * WGK[7];
    let mut rg = fc * WG[3];
    for j in 0..7 {
        let dx = h * XGK[j];
        let s = f(c - dx) + f(c + dx);
        rk += WGK[j] * s;
        if j % 2 == 1 {
            rg += WG[j / 2] * s;
        }
    }
    (rk * h, ((rk - rg) * h).abs())
}

/// Globally adaptive Gauss-Kronrod (G7/K15) quadrature.
///
/// Test support. Repeatedly bisects the panel with the largest error estimate
/// until the summed estimate is below `max(abs_tol, rel_tol |I|)` or 2000
/// panels are in use. The per-panel error estimate is the plain |K15 - G7|
/// difference (conservative for smooth integrands). Returns (value, error
/// estimate).
pub fn gauss_kronrod<F: Fn(f64) -> f64>(f: F, a: f64, b: f64, abs_tol: f64, rel_tol: f64) -> (f64, f64) {
    let mut panels: Vec<(f64, f64, f64, f64)> = Vec::new(); // (a, b, value, err)
    let (v, e) = qk15(&f, a, b);
    panels.push((a, b, v, e));
    loop {
        let total: f64 = panels.iter().map(|p| p.2).sum();
        let err: f64 = panels.iter().map(|p| p.3).sum();
        if err <= abs_tol.max(rel_tol * total.abs()) || panels.len() >= 2000 {
            return (total, err);
        }
        // Bisect the worst panel.
        let (iw, _) =
            panels.iter().enumerate().fold((0usize, -1.0f64), |acc, (i, p)| if p.3 > acc.1 { (i, p.3) } else { acc });
        let (pa, pb, _, _) = panels.swap_remove(iw);
        let m = 0.5 * (pa + pb);
        let (v1, e1) = qk15(&f, pa, m);
        let (v2, e2) = qk15(&f, m, pb);
        panels.push((pa, m, v1, e1));
        panels.push((m, pb, v2, e2));
    }
}

/// Convenience: [`gauss_kronrod`] value only, relative tolerance 1e-13.
pub fn integrate<F: Fn(f64) -> f64>(f: F, a: f64, b: f64) -> f64 {
    gauss_kronrod(f, a, b, 1e-300, 1e-13).0
}

/// Golden-section search for the maximum of a unimodal `f` on `[a, b]`.
///
/// Test support. Returns (x_max, f(x_max)) with the bracket reduced below `xtol`.
pub fn golden_section_max<F: Fn(f64) -> f64>(f: F, a: f64, b: f64, xtol: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (a, b);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let mut f1 = f(x1);
    let mut f2 = f(x2);
    while (b - a).abs() > xtol {
        if f1 < f2 {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        } else {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        }
    }
    let x = 0.5 * (a + b);
    (x, f(x))
}

/// Solve the tridiagonal system `sub[i] x[i-1] + diag[i] x[i] + sup[i] x[i+1] = rhs[i]`.
///
/// Test support. `sub[0]` and `sup[n-1]` are ignored. Gaussian elimination
/// with partial (row) pivoting, as in LAPACK `dgtsv`, so it also handles the
/// non-diagonally-dominant systems of the active-set cavitation solvers.
/// Returns `Err` on an exactly singular pivot.
pub fn solve_tridiagonal(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Result<Vec<f64>, String> {
    let n = diag.len();
    assert!(sub.len() == n && sup.len() == n && rhs.len() == n);
    if n == 0 {
        return Ok(Vec::new());
    }
    // Row i of the eliminated system: d[i] x[i] + du[i] x[i+1] + du2[i] x[i+2] = b[i].
    let mut dl: Vec<f64> = (0..n).map(|i| if i + 1 < n { sub[i + 1] } else { 0.0 }).collect();
    let mut d = diag.to_vec();
    let mut du: Vec<f64> = sup.to_vec();
    let mut du2 = vec![0.0; n];
    let mut b = rhs.to_vec();
    for i in 0..n.saturating_sub(1) {
        if d[i].abs() >= dl[i].abs() {
            if d[i] == 0.0 {
                return Err("solve_tridiagonal: singular matrix".into());
            }
            let fact = dl[i] / d[i];
            d[i + 1] -= fact * du[i];
            b[i + 1] -= fact * b[i];
            dl[i] = 0.0;
        } else {
            // Swap rows i and i+1.
            let fact = d[i] / dl[i];
            d[i] = dl[i];
            let temp = d[i + 1];
            d[i + 1] = du[i] - fact * temp;
            if i + 2 < n {
                du2[i] = du[i + 1];
                du[i + 1] = -fact * du2[i];
            }
            du[i] = temp;
            let tb = b[i];
            b[i] = b[i + 1];
            b[i + 1] = tb - fact * b[i + 1];
        }
    }
    if d[n - 1] == 0.0 {
        return Err("solve_tridiagonal: singular matrix".into());
    }
    let mut x = vec![0.0; n];
    x[n - 1] = b[n - 1] / d[n - 1];
    if n > 1 {
        x[n - 2] = (b[n - 2] - du[n - 2] * x[n - 1]) / d[n - 2];
    }
    for i in (0..n.saturating_sub(2)).rev() {
        x[i] = (b[i] - du[i] * x[i + 1] - du2[i] * x[i + 2]) / d[i];
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kronrod_rule_is_exact_to_degree_22_and_gauss_to_13() {
        for k in 0..=22u32 {
            let exact = if k % 2 == 1 { 0.0 } else { 2.0 / (k as f64 + 1.0) };
            let (vk, _) = qk15(&|x: f64| x.powi(k as i32), -1.0, 1.0);
            assert!((vk - exact).abs() < 1e-14, "K15 degree {k}: {vk} vs {exact}");
        }
        // Gauss part: the error estimate |K - G| vanishes up to degree 13.
        for k in 0..=13u32 {
            let (_, e) = qk15(&|x: f64| x.powi(k as i32), -1.0, 1.0);
            assert!(e < 1e-14, "G7 degree {k}: |K-G| = {e}");
        }
        let (_, e) = qk15(&|x: f64| x.powi(14), -1.0, 1.0);
        assert!(e > 1e-6, "G7 should not be exact for degree 14");
    }

    #[test]
    fn quadratures_agree_on_known_integrals() {
        let pi = std::f64::consts::PI;
        let v = integrate(|x: f64| x.sin(), 0.0, pi);
        assert!((v - 2.0).abs() < 1e-13);
        let v = adaptive_simpson(|x: f64| x.sin(), 0.0, pi, 1e-12);
        assert!((v - 2.0).abs() < 1e-11);
        // Peaked integrand: int_0^1 1/(1e-4 + x^2) = atan(100)/1e-2.
        let exact = (100.0f64).atan() * 100.0;
        let v = integrate(|x: f64| 1.0 / (1e-4 + x * x), 0.0, 1.0);
        assert!((v / exact - 1.0).abs() < 1e-12, "{v} {exact}");
        let v = adaptive_simpson(|x: f64| 1.0 / (1e-4 + x * x), 0.0, 1.0, 1e-10);
        assert!((v / exact - 1.0).abs() < 1e-10, "{v} {exact}");
    }

    #[test]
    fn brent_finds_roots() {
        let r = brent(|x: f64| x * x - 2.0, 0.0, 2.0, 1e-15).unwrap();
        assert!((r - 2f64.sqrt()).abs() < 1e-14);
        let r = brent(|x: f64| x.cos() - x, 0.0, 1.0, 1e-15).unwrap();
        assert!((r - 0.739_085_133_215_160_6).abs() < 1e-14);
        assert!(brent(|x: f64| x * x + 1.0, -1.0, 1.0, 1e-12).is_err());
    }

    #[test]
    fn golden_section_finds_maximum() {
        let (x, fx) = golden_section_max(|x: f64| -(x - 0.3).powi(2) + 1.0, 0.0, 1.0, 1e-10);
        assert!((x - 0.3).abs() < 1e-8 && (fx - 1.0).abs() < 1e-14);
    }

    #[test]
    fn tridiagonal_solver_with_pivoting() {
        // A matrix that needs pivoting (zero leading diagonal).
        let sub = [0.0, 1.0, 2.0, 1.0];
        let diag = [0.0, 3.0, 1.0, 4.0];
        let sup = [2.0, 1.0, 5.0, 0.0];
        let x_true = [1.0, -2.0, 0.5, 3.0];
        let rhs: Vec<f64> = (0..4)
            .map(|i| {
                let mut s = diag[i] * x_true[i];
                if i > 0 {
                    s += sub[i] * x_true[i - 1];
                }
                if i < 3 {
                    s += sup[i] * x_true[i + 1];
                }
                s
            })
            .collect();
        let x = solve_tridiagonal(&sub, &diag, &sup, &rhs).unwrap();
        for i in 0..4 {
            assert!((x[i] - x_true[i]).abs() < 1e-13, "{x:?}");
        }
    }
}
