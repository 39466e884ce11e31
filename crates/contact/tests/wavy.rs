#![allow(clippy::excessive_precision)] // Gauss nodes quoted to 19 digits
//! Wavy-surface contact against closed forms, classical limits and an
//! independent boundary-element solution.

mod common;

use pfric_contact::{
    dilogarithm, ContactError, ElasticWave, GreenwoodTripp, RoughWaveModel, Roughness, WaveShape, Waviness, WavyContact,
};
use std::f64::consts::PI;

const E_STAR: f64 = 50e9;

fn wave(shape: WaveShape, a: f64, l: f64) -> ElasticWave {
    ElasticWave::new(Waviness::new(shape, a, l).unwrap(), E_STAR).unwrap()
}

#[test]
fn dilogarithm_special_values() {
    // Lewin (1981): Li2(1) = pi^2/6, Li2(-1) = -pi^2/12, Li2(1/2) = pi^2/12 - ln^2 2 / 2.
    let l2 = 2f64.ln();
    assert!((dilogarithm(1.0) - PI * PI / 6.0).abs() < 1e-15);
    assert!((dilogarithm(-1.0) + PI * PI / 12.0).abs() < 1e-15);
    assert!((dilogarithm(0.5) - (PI * PI / 12.0 - 0.5 * l2 * l2)).abs() < 1e-15);
    // Li2(x) = -int_0^x ln(1-t)/t dt by a fine midpoint rule (tolerance 1e-9).
    for &x in &[-0.9, -0.3, 0.2, 0.7, 0.95] {
        let n = 200_000;
        let h = x / n as f64;
        let q: f64 = (0..n)
            .map(|i| {
                let t = (i as f64 + 0.5) * h;
                -(-t).ln_1p() / t
            })
            .sum::<f64>()
            * h;
        assert!((dilogarithm(x) - q).abs() < 1e-9, "x={x}");
    }
}

#[test]
fn sinusoid_complete_contact_at_p_star() {
    // Johnson (1985) Sec. 13.2: complete contact at p* = pi E* A / lambda.
    let (a, l) = (5e-6, 200e-6);
    let w = wave(WaveShape::Sinusoid, a, l);
    let p_star = PI * E_STAR * a / l;
    assert!((w.complete_contact_pressure() / p_star - 1.0).abs() < 1e-15);
    let g = w.mean_gap(p_star).unwrap();
    assert_eq!(g.mean_gap, 0.0);
    assert_eq!(g.contact_fraction, 1.0);
    // Just below p*: the gap closes smoothly, g/A ~ (1 - P)^2 / 2.
    let e = 1e-4;
    let g = w.mean_gap(p_star * (1.0 - e)).unwrap();
    assert!((g.mean_gap / a / (0.5 * e * e) - 1.0).abs() < 1e-3);
    // Partial contact: p/p* = sin^2(pi a/lambda) (Johnson Sec. 13.2; a the half-width).
    for &pp in &[0.01, 0.2, 0.5, 0.9] {
        let frac = w.contact_fraction(pp * p_star);
        let half_width = 0.5 * frac * l;
        assert!(((PI * half_width / l).sin().powi(2) - pp).abs() < 1e-12);
    }
    // Approaching zero gap from above, the load tends to p*.
    let s = w.load(1e-6 * a).unwrap();
    assert!((s.pressure / p_star - 1.0).abs() < 2e-3, "{}", s.pressure / p_star);
    assert!(matches!(w.load(0.0), Err(ContactError::BeyondCompleteContact { .. })));
}

#[test]
fn sinusoid_small_load_is_hertz() {
    // At small load each crest is a 2-D Hertz contact of a cylinder of radius
    // R = 1/(A k^2) carrying W = p lambda per unit length: a = sqrt(4 W R / (pi E*))
    // (Johnson ch. 4, two-dimensional Hertz contact). The relative difference is O(P): tolerance 1e-4 at P = 1e-6.
    let (a, l) = (5e-6, 200e-6);
    let w = wave(WaveShape::Sinusoid, a, l);
    let k = 2.0 * PI / l;
    let p = 1e-6 * w.complete_contact_pressure();
    let hertz = (4.0 * p * l / (a * k * k) / (PI * E_STAR)).sqrt();
    let ours = 0.5 * w.contact_fraction(p) * l;
    assert!((ours / hertz - 1.0).abs() < 1e-4, "{ours} vs {hertz}");
}

#[test]
fn sawtooth_small_load_is_wedge() {
    // Small load: each crest is a blunt 2-D wedge of flank slope s = 4A/lambda
    // (Johnson ch. 5, blunt wedge: W = a E* s, i.e. a = W / (E* s)). Relative difference
    // O(q^2): tolerance 1e-4 at q = p/p_s = 1e-3.
    let (a, l) = (5e-6, 200e-6);
    let w = wave(WaveShape::Sawtooth, a, l);
    let p_s = 4.0 * a * E_STAR / (PI * l);
    let p = 1e-3 * p_s;
    let wedge = p * l / (E_STAR * 4.0 * a / l);
    let ours = 0.5 * w.contact_fraction(p) * l;
    assert!((ours / wedge - 1.0).abs() < 1e-4, "{ours} vs {wedge}");
    assert!(w.complete_contact_pressure().is_infinite());
}

#[test]
fn sawtooth_gap_branches_and_limits() {
    let (a, l) = (5e-6, 200e-6);
    let w = wave(WaveShape::Sawtooth, a, l);
    let p_s = 4.0 * a * E_STAR / (PI * l);
    // The dilogarithm branch (s <= 1/2) and the integral branch meet at s = 1/2.
    let q = 0.5f64.atanh();
    let below = w.mean_gap(p_s * q * (1.0 - 1e-12)).unwrap().mean_gap;
    let above = w.mean_gap(p_s * q * (1.0 + 1e-12)).unwrap().mean_gap;
    assert!((below - above).abs() < 1e-12 * a, "{below} vs {above}");
    // Large load: g/A -> (8/pi^2) exp(-2q) (from int_s^1 ln t/(1-t^2) dt ~ -(1-s)/2).
    let q = 12.0;
    let g = w.mean_gap(p_s * q).unwrap().mean_gap;
    assert!((g / (a * 8.0 / (PI * PI) * (-2.0 * q).exp()) - 1.0).abs() < 1e-6);
    // dg/dp against a central difference (tolerance 1e-6).
    for &q in &[0.05, 0.3, 1.0, 3.0] {
        let p = p_s * q;
        let dp = 1e-6 * p;
        let fd = (w.mean_gap(p + dp).unwrap().mean_gap - w.mean_gap(p - dp).unwrap().mean_gap) / (2.0 * dp);
        let d = w.mean_gap(p).unwrap().dgap_dpressure;
        assert!((d / fd - 1.0).abs() < 1e-6, "q={q}: {d} vs {fd}");
    }
}

/// Independent reference: periodic plane-strain contact of a rigid flat and
/// a wavy elastic half-space, N piecewise-constant pressure panels per period,
/// displacement kernel u(theta) = -(2/(pi E* k)) int p(t) ln|2 sin((theta - t)/2)| dt
/// (from the Fourier series sum cos(m x)/m = -ln|2 sin(x/2)|), solved by an
/// active-set method for p >= 0, gap >= 0, p gap = 0 at prescribed mean pressure.
/// Returns (mean gap, contact fraction).
fn bem(w: &Waviness, p_mean: f64, n: usize) -> (f64, f64) {
    let k = 2.0 * PI / w.wavelength();
    let h = 2.0 * PI / n as f64;
    let theta: Vec<f64> = (0..n).map(|i| -PI + (i as f64 + 0.5) * h).collect();
    let height: Vec<f64> = theta.iter().map(|t| w.height(t / k)).collect();
    let kern = kernel(n, k);
    let c = |i: usize, j: usize| kern[(i + n - j) % n];
    // Active set, starting from the nodes near the crest.
    let mut active: Vec<bool> = height.iter().map(|&z| z > 0.9 * w.amplitude()).collect();
    let mut pressure = vec![0.0; n];
    let mut g0 = 0.0;
    for _ in 0..100 {
        let idx: Vec<usize> = (0..n).filter(|&i| active[i]).collect();
        let m = idx.len();
        // Unknowns: p on the active set and g0; rows: gap = 0 on the active set, load.
        let mut a = vec![0.0; (m + 1) * (m + 1)];
        let mut b = vec![0.0; m + 1];
        for (r, &i) in idx.iter().enumerate() {
            for (s, &j) in idx.iter().enumerate() {
                a[r * (m + 1) + s] = c(i, j);
            }
            a[r * (m + 1) + m] = 1.0;
            b[r] = height[i];
        }
        for s in 0..m {
            a[m * (m + 1) + s] = h / (2.0 * PI);
        }
        b[m] = p_mean;
        let x = solve(&mut a, &mut b, m + 1);
        pressure.iter_mut().for_each(|p| *p = 0.0);
        for (r, &i) in idx.iter().enumerate() {
            pressure[i] = x[r];
        }
        g0 = x[m];
        let gap: Vec<f64> =
            (0..n).map(|i| g0 - height[i] + (0..n).map(|j| c(i, j) * pressure[j]).sum::<f64>()).collect();
        let mut changed = false;
        for i in 0..n {
            if active[i] && pressure[i] < 0.0 {
                active[i] = false;
                changed = true;
            } else if !active[i] && gap[i] < -1e-12 * w.amplitude() {
                active[i] = true;
                changed = true;
            }
        }
        if !changed {
            let mean_gap = gap.iter().map(|g| g.max(0.0)).sum::<f64>() / n as f64;
            let frac = active.iter().filter(|&&x| x).count() as f64 / n as f64;
            return (mean_gap, frac);
        }
    }
    panic!("active set did not settle (g0 = {g0})");
}

/// Periodic displacement kernel of the wavy half-space: displacement at panel
/// i from unit pressure on panel j is kernel[(i - j) mod n] (see [`bem`]).
fn kernel(n: usize, k: f64) -> Vec<f64> {
    let h = 2.0 * PI / n as f64;
    // Panel integral of ln|2 sin(t/2)| over [d - h/2, d + h/2], d wrapped to
    // (-pi, pi]: ln|t| exactly plus the smooth rest by 8-point Gauss.
    let gx = [
        -0.960_289_856_497_536_3,
        -0.796_666_477_413_626_7,
        -0.525_532_409_916_329_0,
        -0.183_434_642_495_649_8,
        0.183_434_642_495_649_8,
        0.525_532_409_916_329_0,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    let gw = [
        0.101_228_536_290_376_3,
        0.222_381_034_453_374_5,
        0.313_706_645_877_887_3,
        0.362_683_783_378_362_0,
        0.362_683_783_378_362_0,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let anti = |t: f64| if t == 0.0 { 0.0 } else { t * t.abs().ln() - t };
    let panel = |d: f64| {
        let d = (d + PI).rem_euclid(2.0 * PI) - PI;
        let (lo, hi) = (d - 0.5 * h, d + 0.5 * h);
        let mut smooth = 0.0;
        for (x, wt) in gx.iter().zip(gw) {
            let t = d + 0.5 * h * x;
            let r = if t == 0.0 { 0.0 } else { (2.0 * (0.5 * t).sin() / t).abs().ln() };
            smooth += wt * r;
        }
        anti(hi) - anti(lo) + 0.5 * h * smooth
    };
    let kern: Vec<f64> = (0..n).map(|m| -2.0 / (PI * E_STAR * k) * panel(m as f64 * h)).collect();
    kern
}

/// Dense Gaussian elimination with partial pivoting.
fn solve(a: &mut [f64], b: &mut [f64], n: usize) -> Vec<f64> {
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs())).unwrap();
        if piv != col {
            for k in 0..n {
                a.swap(col * n + k, piv * n + k);
            }
            b.swap(col, piv);
        }
        let d = a[col * n + col];
        for r in col + 1..n {
            let f = a[r * n + col] / d;
            if f != 0.0 {
                for k in col..n {
                    a[r * n + k] -= f * a[col * n + k];
                }
                b[r] -= f * b[col];
            }
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r * n + k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r * n + r];
    }
    x
}

#[test]
fn elastic_wave_matches_boundary_elements() {
    // Tolerance: 0.5 % of A on the mean gap and 2 panels on the contact
    // fraction, the discretisation error of 1024 constant panels (checked by
    // the refinement below, which must shrink the error).
    let (a, l) = (5e-6, 200e-6);
    let n = 1024;
    for shape in [WaveShape::Sinusoid, WaveShape::Sawtooth] {
        let wv = Waviness::new(shape, a, l).unwrap();
        let w = ElasticWave::new(wv, E_STAR).unwrap();
        let scale = match shape {
            WaveShape::Sinusoid => w.complete_contact_pressure(),
            WaveShape::Sawtooth => 4.0 * a * E_STAR / (PI * l),
        };
        for &q in &[0.05, 0.3, 0.7, 1.5] {
            if shape == WaveShape::Sinusoid && q > 1.0 {
                continue;
            }
            let p = q * scale;
            let exact = w.mean_gap(p).unwrap();
            let (g, frac) = bem(&wv, p, n);
            assert!((g - exact.mean_gap).abs() < 5e-3 * a, "{shape:?} q={q}: bem {g} vs {}", exact.mean_gap);
            assert!(
                (frac - exact.contact_fraction).abs() < 2.5 / n as f64,
                "{shape:?} q={q}: {frac} vs {}",
                exact.contact_fraction
            );
        }
        // Refinement: at q = 0.3 the error halves (roughly) with N doubling.
        let p = 0.3 * scale;
        let exact = w.mean_gap(p).unwrap().mean_gap;
        let e1 = (bem(&wv, p, 256).0 - exact).abs();
        let e2 = (bem(&wv, p, 1024).0 - exact).abs();
        assert!(e2 < 0.6 * e1 + 1e-4 * a, "{shape:?}: no convergence {e1} -> {e2}");
    }
}

#[test]
fn load_inverts_mean_gap() {
    for shape in [WaveShape::Sinusoid, WaveShape::Sawtooth] {
        let w = wave(shape, 5e-6, 200e-6);
        for &r in &[0.999, 0.9, 0.5, 0.1, 0.001] {
            let d = r * 5e-6;
            let s = w.load(d).unwrap();
            let back = w.mean_gap(s.pressure).unwrap();
            assert!((back.mean_gap - d).abs() < 1e-12 * 5e-6, "{shape:?} r={r}");
            // dp/dd is the reciprocal of dg/dp.
            assert!((s.dpressure_dgap * back.dgap_dpressure - 1.0).abs() < 1e-12);
        }
        assert_eq!(w.load(6e-6).unwrap().pressure, 0.0);
    }
}

fn rough(shape: WaveShape, a: f64, l: f64, sigma: f64) -> (WavyContact, GreenwoodTripp) {
    rough_with(shape, a, l, sigma, RoughWaveModel::Coupled)
}

fn rough_with(shape: WaveShape, a: f64, l: f64, sigma: f64, model: RoughWaveModel) -> (WavyContact, GreenwoodTripp) {
    let gt = GreenwoodTripp::with_modulus(Roughness::new(sigma, 0.04, 0.001).unwrap(), E_STAR).unwrap();
    (WavyContact::rough_with(Waviness::new(shape, a, l).unwrap(), gt, model).unwrap(), gt)
}

#[test]
fn rough_crests_tend_to_the_smooth_solution() {
    // sigma = 1e-5 A: the asperity layer takes some tens of sigma of approach
    // at these loads (~0.2 GPa, lambda far below 0), so the load at a given
    // separation moves by ~1e-3 relative: tolerance 1 %. (At sigma = 1e-4 A
    // the shift is already 1.3 %: the limit is approached like sigma/A.)
    // (At sigma/A = 1e-5 the coupled model is out of its range: the series
    // model is in use, whose limit this is.)
    for shape in [WaveShape::Sinusoid, WaveShape::Sawtooth] {
        let (wc, _) = rough(shape, 5e-6, 200e-6, 5e-11);
        assert_eq!(wc.model(), RoughWaveModel::Series);
        for &r in &[0.8, 0.5, 0.2] {
            let d = r * 5e-6;
            let smooth = wc.wave().load(d).unwrap().pressure;
            let ours = wc.evaluate(d).unwrap().pressure;
            assert!((ours / smooth - 1.0).abs() < 0.01, "{shape:?} r={r}: {ours} vs {smooth}");
        }
    }
}

#[test]
fn tiny_waves_give_plain_greenwood_tripp() {
    // A = 1e-3 sigma: the local gap differs from d by at most A, so the load
    // differs from the flat Greenwood-Tripp value by about A/sigma |d ln p/d lambda| < 1 %.
    let sigma = 0.5e-6;
    let (wc, gt) = rough(WaveShape::Sawtooth, 1e-3 * sigma, 100e-6, sigma);
    for &lam in &[-2.0, 0.0, 1.0, 2.5] {
        let d = lam * sigma;
        let ours = wc.evaluate(d).unwrap().pressure;
        let flat = gt.pressure(d);
        assert!((ours / flat - 1.0).abs() < 0.01, "lambda={lam}: {ours} vs {flat}");
    }
}

#[test]
fn rough_table_matches_direct_solution_and_is_monotone() {
    // Tolerance 1e-4 relative: the cubic Hermite table in ln p with sigma/4
    // nodes against the direct (bisection + quadrature) solve of the same law.
    for (shape, model) in [
        (WaveShape::Sinusoid, RoughWaveModel::Coupled),
        (WaveShape::Sawtooth, RoughWaveModel::Coupled),
        (WaveShape::Sinusoid, RoughWaveModel::Series),
        (WaveShape::Sawtooth, RoughWaveModel::Series),
    ] {
        let (a, sigma) = (5e-6, 0.4e-6);
        let (wc, _) = rough_with(shape, a, 200e-6, sigma, model);
        let top = wc.first_contact_separation();
        assert!((top - (a + 8.0 * sigma)).abs() < 1e-18);
        let mut prev = f64::INFINITY;
        for i in 0..400 {
            let d = -0.5 * a + (top + 0.5 * a) * (i as f64 + 0.5) / 400.0;
            let t = wc.evaluate(d).unwrap();
            let e = wc.evaluate_exact(d).unwrap();
            assert!(
                (t.pressure - e.pressure).abs() <= 1e-4 * e.pressure + 1e-9,
                "{shape:?} d={d}: {} vs {}",
                t.pressure,
                e.pressure
            );
            assert!(t.pressure <= prev && t.dpressure_dgap <= 0.0);
            prev = t.pressure;
        }
        assert_eq!(wc.evaluate(top + 1e-9).unwrap().pressure, 0.0);
        // Far below the table: a typed error naming the table's end (the
        // exact solve there is the slow reference, still finite and larger).
        let deepest = wc.deepest_separation().unwrap();
        assert!(deepest < -0.5 * a, "{shape:?}: table ends at {deepest}");
        let below = deepest - a;
        match wc.evaluate(below) {
            Err(ContactError::BeyondTable { separation, deepest: end }) => {
                assert_eq!((separation, end), (below, deepest));
            }
            other => panic!("{shape:?}: {other:?}"),
        }
        assert!(wc.evaluate(deepest).is_ok());
        let deep = wc.evaluate_exact(below).unwrap();
        assert!(deep.pressure.is_finite() && deep.pressure > prev);
        // dp/dd against a central difference (tolerance 1e-3: Hermite derivative).
        for &d in &[0.3 * a, 0.9 * a, a + 2.0 * sigma] {
            let dd = 1e-3 * sigma;
            let fd = (wc.evaluate(d + dd).unwrap().pressure - wc.evaluate(d - dd).unwrap().pressure) / (2.0 * dd);
            let an = wc.evaluate(d).unwrap().dpressure_dgap;
            assert!((an / fd - 1.0).abs() < 1e-3, "{shape:?} d={d}: {an} vs {fd}");
        }
    }
}

#[test]
fn bad_waviness_rejected() {
    assert!(Waviness::new(WaveShape::Sinusoid, -1e-6, 1e-4).is_err());
    assert!(Waviness::new(WaveShape::Sinusoid, 1e-6, 0.0).is_err());
    // Flank slope 4A/lambda = 2 > 1: outside small-slope theory.
    assert!(Waviness::new(WaveShape::Sawtooth, 50e-6, 100e-6).is_err());
    let w = wave(WaveShape::Sinusoid, 5e-6, 200e-6);
    assert!(w.mean_gap(-1.0).is_err());
    assert!(w.load(f64::NAN).is_err());
}

/// The exact coupled rough-wave problem, solved numerically: Greenwood-Tripp
/// law p_i = p_GT(g_i) on the local gap g_i of the *deformed* crest,
/// g = d - w + (C p - mean(C p)) with the kernel of [`bem`], mean(g) = d.
/// Newton on g with a dense Jacobian I - C' diag(p_GT'), damped to steps of
/// at most 2 sigma. Returns the mean pressure.
fn coupled_rough(w: &Waviness, gt: &GreenwoodTripp, d: f64, n: usize) -> f64 {
    let k = 2.0 * PI / w.wavelength();
    let h = 2.0 * PI / n as f64;
    let height: Vec<f64> = (0..n).map(|i| w.height((-PI + (i as f64 + 0.5) * h) / k)).collect();
    let kern = kernel(n, k);
    let c = |i: usize, j: usize| kern[(i + n - j) % n];
    let sigma = gt.roughness().sigma();
    let mut g: Vec<f64> = height.iter().map(|z| d - z).collect();
    let residual = |g: &[f64]| -> (Vec<f64>, Vec<f64>) {
        let p: Vec<f64> = g.iter().map(|&x| gt.pressure(x)).collect();
        let u: Vec<f64> = (0..n).map(|i| (0..n).map(|j| c(i, j) * p[j]).sum::<f64>()).collect();
        let mu = u.iter().sum::<f64>() / n as f64;
        ((0..n).map(|i| g[i] - d + height[i] - (u[i] - mu)).collect(), p)
    };
    for _ in 0..200 {
        let (r, _) = residual(&g);
        let norm = r.iter().map(|x| x.abs()).fold(0.0, f64::max);
        if norm < 1e-6 * sigma {
            break;
        }
        let dp: Vec<f64> = g.iter().map(|&x| gt.pressure_and_derivative(x).dpressure_dgap).collect();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                // d(u_i - mean u)/d g_j = (C_ij - mean_k C_kj) p'_j; the column mean of a
                // circulant is the kernel mean.
                let cm = kern.iter().sum::<f64>() / n as f64;
                a[i * n + j] = if i == j { 1.0 } else { 0.0 } - (c(i, j) - cm) * dp[j];
            }
        }
        let mut b: Vec<f64> = r.iter().map(|x| -x).collect();
        let step = solve(&mut a, &mut b, n);
        let big = step.iter().map(|x| x.abs()).fold(0.0, f64::max);
        let damp = if big > 2.0 * sigma { 2.0 * sigma / big } else { 1.0 };
        for i in 0..n {
            g[i] += damp * step[i];
        }
    }
    let (r, p) = residual(&g);
    let norm = r.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(norm < 1e-5 * sigma, "coupled solve did not converge: {norm}");
    p.iter().sum::<f64>() / n as f64
}

#[test]
fn rough_models_against_dense_coupled_solution() {
    // Reference: `coupled_rough`, the same physics solved by a different
    // method (dense Newton, LU) on two grids: 512 panels put the sawtooth
    // crest between panels (under-states it), 513 at a panel centre
    // (over-states it); refinement (to 1024/1025) shows the converged value
    // lies between them. The production coupled model must fall inside that
    // bracket widened by 0.5 % (for the sinusoid the two grids agree to 1e-5).
    //
    // The series model is measured against the same reference. Its bounds are
    // model errors, not numerical tolerances (A = 5 um, lambda_w = 200 um,
    // sigma = 0.4 um, E* = 50 GPa, p* = 3.9 GPa):
    //   d >= A (asperities on the crests only): within 2 %;
    //   d = 0.92 A (p ~ 1-3 MPa, p/p* ~ 1e-3):   within 7 %;
    //   d = 0.7 A, 0.4 A (p ~ 10-200 MPa):       series is 17-36 % low.
    for shape in [WaveShape::Sinusoid, WaveShape::Sawtooth] {
        let (a, l, sigma) = (5e-6, 200e-6, 0.4e-6);
        let (series, gt) = rough_with(shape, a, l, sigma, RoughWaveModel::Series);
        let (coupled, _) = rough(shape, a, l, sigma);
        assert_eq!(coupled.model(), RoughWaveModel::Coupled);
        let wv = *coupled.wave().waviness();
        for &(d, lo, hi) in &[
            (a + 4.0 * sigma, 0.98, 1.02),
            (a + 1.0 * sigma, 0.98, 1.02),
            (a - 1.0 * sigma, 0.93, 1.01),
            (0.7 * a, 0.75, 0.9),
            (0.4 * a, 0.6, 0.8),
        ] {
            let even = coupled_rough(&wv, &gt, d, 512);
            let odd = coupled_rough(&wv, &gt, d, 513);
            let (r_lo, r_hi) = (even.min(odd) * 0.995, even.max(odd) * 1.005);
            let ours = coupled.evaluate(d).unwrap().pressure;
            assert!(ours >= r_lo && ours <= r_hi, "{shape:?} d/A={:.2}: {ours:e} not in [{r_lo:e}, {r_hi:e}]", d / a);
            let ratio = series.evaluate(d).unwrap().pressure / even;
            assert!(ratio > lo && ratio < hi, "{shape:?} d/A={:.2}: series/coupled = {ratio:.4}", d / a);
        }
    }
}

#[test]
fn model_selection_and_series_error_for_thin_roughness() {
    // sigma/A = 1e-2: coupled for both shapes; the sawtooth's sharp crest at
    // sigma/A = 1e-3 would need more than 2048 panels: series.
    assert_eq!(rough(WaveShape::Sawtooth, 5e-6, 200e-6, 5e-8).0.model(), RoughWaveModel::Coupled);
    assert_eq!(rough(WaveShape::Sawtooth, 5e-6, 200e-6, 5e-9).0.model(), RoughWaveModel::Series);
    // Where both exist (sinusoid, sigma/A = 1e-3) the series model's measured
    // error, as documented: within 0.5 % at first contact, 4-10 % low deeper.
    let (a, sigma) = (5e-6, 5e-9);
    let (coupled, _) = rough(WaveShape::Sinusoid, a, 200e-6, sigma);
    assert_eq!(coupled.model(), RoughWaveModel::Coupled);
    let (series, _) = rough_with(WaveShape::Sinusoid, a, 200e-6, sigma, RoughWaveModel::Series);
    let ratio = |d: f64| series.evaluate(d).unwrap().pressure / coupled.evaluate(d).unwrap().pressure;
    assert!((ratio(a + 2.0 * sigma) - 1.0).abs() < 0.005);
    for d in [0.95 * a, 0.7 * a, 0.4 * a] {
        let r = ratio(d);
        assert!(r > 0.9 && r < 1.0, "d/A = {}: {r}", d / a);
    }
}

#[test]
fn continued_law_is_the_tangent_below_the_table() {
    // Below the table the continued law is the tangent at its deepest node:
    // equal value and slope there (to 1e-9 relative: the table's evaluation
    // at its own node goes through ln p and back), linear beyond, flagged.
    let (a, sigma) = (5e-6, 0.4e-6);
    let (wc, _) = rough_with(WaveShape::Sawtooth, a, 200e-6, sigma, RoughWaveModel::Coupled);
    let d0 = wc.deepest_separation().unwrap();
    let at = wc.evaluate(d0).unwrap();
    let (in_table, flag) = wc.evaluate_continued(d0).unwrap();
    assert!(flag.is_none());
    assert_eq!(in_table, at);
    for depth in [1e-3 * sigma, sigma, 10.0 * a] {
        let (s, flag) = wc.evaluate_continued(d0 - depth).unwrap();
        assert!(matches!(flag, Some(ContactError::BeyondTable { .. })), "{depth}: {flag:?}");
        let line = at.pressure - at.dpressure_dgap * depth;
        assert!((s.pressure - line).abs() <= 1e-9 * line, "{depth}: {} vs {line}", s.pressure);
        assert!((s.dpressure_dgap / at.dpressure_dgap - 1.0).abs() < 1e-9);
    }
    // Continuity from above: the last table interval ends on the tangent.
    let eps = 1e-6 * sigma;
    let above = wc.evaluate(d0 + eps).unwrap();
    let below = wc.evaluate_continued(d0 - eps).unwrap().0;
    let slope = (above.pressure - below.pressure) / (2.0 * eps);
    assert!((slope / at.dpressure_dgap - 1.0).abs() < 1e-4, "{slope} vs {}", at.dpressure_dgap);
}

/// The pressure's integral over the separation, against a composite Simpson
/// quadrature of the continued pressure (a second method: the production
/// value sums the interpolant interval by interval with Gauss-Legendre).
/// From below the table through its whole range to the first contact; the
/// Simpson panels (20 000 over at most 27 um) are far below the table's
/// spacing, so its error is near round-off against the 1e-6 tolerance,
/// which the interpolant's kinks at the nodes (C1 only) set, plus 1e-12 of
/// the deepest integral where the pressure is 1e-10 of its peak (the
/// Hermite interval in p, not ln p, at the first contact).
#[test]
fn pressure_integral_against_quadrature_of_the_continued_pressure() {
    let (a, sigma) = (5e-6, 0.4e-6);
    let (wc, _) = rough_with(WaveShape::Sawtooth, a, 200e-6, sigma, RoughWaveModel::Coupled);
    let top = wc.first_contact_separation();
    let d0 = wc.deepest_separation().unwrap();
    let p = |d: f64| wc.evaluate_continued(d).unwrap().0.pressure;
    let scale = wc.pressure_integral_continued(d0).unwrap();
    for d in [d0 - 2.0 * sigma, d0, 0.5 * (d0 + top), top - sigma, top - 0.1 * sigma] {
        let simpson = common::simpson(p, d, top, 20_000);
        let v = wc.pressure_integral_continued(d).unwrap();
        assert!((v - simpson).abs() <= 1e-6 * simpson + 1e-12 * scale, "d={d}: {v} vs {simpson}");
        // Its derivative is minus the pressure.
        let h = 1e-4 * sigma;
        let slope = (wc.pressure_integral_continued(d + h).unwrap() - wc.pressure_integral_continued(d - h).unwrap())
            / (2.0 * h);
        assert!((slope + p(d)).abs() <= 1e-6 * p(d) + 1e-12 * scale / sigma, "d={d}: {slope} vs -{}", p(d));
    }
    assert_eq!(wc.pressure_integral_continued(top).unwrap(), 0.0);
    let smooth = WavyContact::smooth(Waviness::new(WaveShape::Sawtooth, a, 200e-6).unwrap(), E_STAR).unwrap();
    assert!(matches!(smooth.pressure_integral_continued(0.5 * a), Err(ContactError::InvalidParameter { .. })));
}
