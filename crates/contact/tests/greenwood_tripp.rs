//! Greenwood-Tripp integrals and pressure against independent references.

mod common;

use pfric_contact::greenwood_tripp::{d_f_5_2, f_2, f_3_2, f_5_2, gt_integral_quadrature, LAMBDA_CUTOFF, LAMBDA_MIN};
use pfric_contact::{ContactError, GreenwoodTripp, Material, Roughness};
use std::f64::consts::PI;

/// Independent reference: F_n(l) = (2 pi)^-1/2 int_0^inf t^n exp(-(l + t)^2/2) dt
/// by double-exponential rules with a plain trapezoid in tau (Takahasi-Mori).
/// Unlike the production code (u^2 substitution and adaptive Gauss-Legendre)
/// it works on the original variable and handles the t^n endpoint
/// singularity by the DE map. For l >= 0: exp-sinh t = exp((pi/2) sinh tau).
/// For l < 0 the integrand peaks at t = -l: tanh-sinh on [0, -l] plus
/// exp-sinh t = -l + exp((pi/2) sinh tau) on [-l, inf).
fn reference(n: f64, l: f64, h: f64) -> f64 {
    let integrand = |t: f64| {
        let s = l + t;
        t.powf(n) * (-0.5 * s * s).exp()
    };
    let kmax = (6.0 / h) as i64;
    let c = (-l).max(0.0);
    let mut sum = 0.0;
    for k in -kmax..=kmax {
        let tau = k as f64 * h;
        // exp-sinh on [c, inf).
        let e = (0.5 * PI * tau.sinh()).exp();
        if e.is_finite() && e < 1e3 {
            sum += integrand(c + e) * e * 0.5 * PI * tau.cosh();
        }
        // tanh-sinh on [0, c].
        if c > 0.0 {
            let u = 0.5 * PI * tau.sinh();
            let x = 0.5 * c * (1.0 + u.tanh());
            let w = 0.5 * c * 0.5 * PI * tau.cosh() / u.cosh().powi(2);
            if x > 0.0 && x < c && w.is_finite() {
                sum += integrand(x) * w;
            }
        }
    }
    sum * h / (2.0 * PI).sqrt()
}

fn reference_converged(n: f64, l: f64) -> f64 {
    reference(n, l, 1.0 / 64.0)
}

/// C1 cut-off applied to a reference value, as documented in the module.
fn reference_cut(n: f64, l: f64) -> f64 {
    let (fc, dfc) = cut_constants(n);
    reference_converged(n, l) - fc - dfc * (l - LAMBDA_CUTOFF)
}

fn cut_constants(n: f64) -> (f64, f64) {
    use std::sync::OnceLock;
    static C: OnceLock<[(f64, f64); 3]> = OnceLock::new();
    let c = C.get_or_init(|| {
        [1.5, 2.0, 2.5]
            .map(|n| (reference_converged(n, LAMBDA_CUTOFF), -n * reference_converged(n - 1.0, LAMBDA_CUTOFF)))
    });
    c[((n - 1.5) * 2.0).round() as usize]
}

/// Gamma(3/4) and Gamma(1/4) (Abramowitz and Stegun Table 6.1 / OEIS A068465, A068466).
const GAMMA_1_4: f64 = 3.625_609_908_221_908;
const GAMMA_3_4: f64 = 1.225_416_702_465_177_6;

/// F_n(0) = Gamma((n+1)/2) 2^(n/2) / (2 sqrt(pi)): substitute s^2/2 = w in the
/// integral, giving 2^((n-1)/2) Gamma((n+1)/2) / sqrt(2 pi).
fn f_at_zero(gamma_half_np1: f64, n: f64) -> f64 {
    gamma_half_np1 * 2f64.powf(n / 2.0) / (2.0 * PI.sqrt())
}

#[test]
fn reference_quadrature_is_converged() {
    // Halving the DE step must not change the reference beyond round-off:
    // otherwise it could not serve as the yardstick below.
    for &l in &[-12.0, -3.0, 0.0, 2.0, 4.5, 8.0] {
        for &n in &[1.5, 2.0, 2.5] {
            let a = reference(n, l, 1.0 / 32.0);
            let b = reference(n, l, 1.0 / 64.0);
            assert!((a - b).abs() <= 1e-13 * b.abs(), "n={n} l={l}: {a} vs {b}");
        }
    }
}

#[test]
fn exact_values_at_zero() {
    // The Gamma closed form reproduces the classical values for n = 0, 1, 2
    // (Gamma(1/2) = sqrt(pi), Gamma(1) = 1, Gamma(3/2) = sqrt(pi)/2): verify it first.
    assert!((f_at_zero(PI.sqrt(), 0.0) - 0.5).abs() < 1e-15);
    assert!((f_at_zero(1.0, 1.0) - 1.0 / (2.0 * PI).sqrt()).abs() < 1e-15);
    assert!((f_at_zero(0.5 * PI.sqrt(), 2.0) - 0.5).abs() < 1e-15);

    // F_0 and F_1 are not tabulated: the production quadrature against them.
    // Tolerance 1e-13: the quadrature's relative tolerance is 1e-14.
    assert!((gt_integral_quadrature(0.0, 0.0).unwrap() - 0.5).abs() < 1e-13);
    assert!((gt_integral_quadrature(1.0, 0.0).unwrap() - 1.0 / (2.0 * PI).sqrt()).abs() < 1e-13);

    // Tabulated functions: tolerance 1e-12 relative, far above the table's
    // 1e-14 at a node (lambda = 0 is a node) and the cut's 1e-16 there.
    assert!((f_2(0.0) - 0.5).abs() < 1e-12);
    let f52 = f_at_zero(0.75 * GAMMA_3_4, 2.5); // Gamma(7/4) = (3/4) Gamma(3/4)
    assert!((f_5_2(0.0) / f52 - 1.0).abs() < 1e-12, "{} vs {}", f_5_2(0.0), f52);
    let f32 = f_at_zero(0.25 * GAMMA_1_4, 1.5); // Gamma(5/4) = (1/4) Gamma(1/4)
    assert!((f_3_2(0.0) / f32 - 1.0).abs() < 1e-12);
}

#[test]
fn table_error_bound() {
    // 20 000 points off the table nodes over the whole table domain. Bound:
    // cubic Hermite error h^4/384 max|(ln F)''''| with h = 1/64 is about 1e-10;
    // we require 5e-10 relative plus 1e-25 absolute (the cut makes F^ -> 0 at
    // lambda_c, where only an absolute bound is meaningful).
    let mut worst: f64 = 0.0;
    let count = 20_000;
    // (Reference cost: ~1500 exponentials a point.)
    for i in 0..count {
        let l = LAMBDA_MIN + (LAMBDA_CUTOFF - LAMBDA_MIN) * (i as f64 + 0.37) / count as f64;
        for (n, value) in [(2.5, f_5_2(l)), (1.5, f_3_2(l)), (2.0, f_2(l))] {
            let r = reference_cut(n, l);
            let err = (value - r).abs();
            assert!(err <= 5e-10 * r.abs() + 1e-25, "n={n} l={l}: {value} vs {r}");
            if r > 1e-12 {
                worst = worst.max(err / r);
            }
        }
    }
    assert!(worst < 5e-10, "worst relative error {worst}");
}

#[test]
fn quadrature_check_over_0_to_4_5_against_uncut_integral() {
    // The physically relevant range. Against the *uncut* reference: the
    // tolerance 3e-9 covers the table (1e-10) and the documented cut
    // correction (< 2e-9 of F_5/2 at 4.5).
    for i in 0..=900 {
        let l = 4.5 * i as f64 / 900.0;
        for (n, v) in [(2.5, f_5_2(l)), (2.0, f_2(l))] {
            let r = reference_converged(n, l);
            assert!((v / r - 1.0).abs() < 3e-9, "n={n} l={l}: {v} vs {r}");
        }
    }
}

#[test]
fn deep_contact_series_matches_quadrature() {
    // lambda < LAMBDA_MIN uses the exact expansion; check against the DE
    // reference (tolerance 1e-12 relative: both are near round-off).
    for &l in &[-12.001, -13.0, -20.0, -50.0] {
        for (n, v) in [(2.5, f_5_2(l)), (1.5, f_3_2(l)), (2.0, f_2(l))] {
            let r = reference_cut(n, l);
            assert!((v / r - 1.0).abs() < 1e-12, "n={n} l={l}: {v} vs {r}");
        }
    }
    // F_2 is a polynomial plus an exponentially small part: F_2 -> 1 + l^2.
    assert!((f_2(-30.0) / (1.0 + 900.0) - 1.0).abs() < 1e-12);
}

#[test]
fn monotone_non_negative_and_zero_above_cutoff() {
    let mut prev = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut l = -40.0;
    while l < LAMBDA_CUTOFF + 1.0 {
        let v = (f_5_2(l), f_3_2(l), f_2(l));
        assert!(v.0 >= 0.0 && v.1 >= 0.0 && v.2 >= 0.0);
        assert!(v.0 <= prev.0 && v.1 <= prev.1 && v.2 <= prev.2, "not decreasing at {l}");
        if l >= LAMBDA_CUTOFF {
            assert_eq!(v, (0.0, 0.0, 0.0));
        }
        prev = v;
        l += 1.0 / 257.0;
    }
    // Continuity at the cut-off: the last values below it are tiny.
    assert!(f_5_2(LAMBDA_CUTOFF - 1e-6) < 1e-25);
}

#[test]
fn derivative_against_finite_difference_of_reference() {
    // Central difference of the independent reference, step 1e-4: truncation
    // error ~ 1e-8 F''' relative, so tolerance 1e-6 relative (+1e-20 abs).
    let dl = 1e-4;
    for i in 0..200 {
        let l = -10.0 + 17.5 * i as f64 / 199.0;
        let fd = (reference_cut(2.5, l + dl) - reference_cut(2.5, l - dl)) / (2.0 * dl);
        let d = d_f_5_2(l);
        assert!((d - fd).abs() <= 1e-6 * fd.abs() + 1e-20, "l={l}: {d} vs {fd}");
    }
}

#[test]
fn legacy_fit_is_several_times_too_low_above_2_5() {
    // MODEL.md Sec. 6: the common fit 4.4086e-5 (4 - l)^6.804 underestimates
    // F_5/2 several times above lambda = 2.5 (why the exact integral is used).
    let fit = |l: f64| 4.4086e-5 * (4.0 - l).powf(6.804);
    assert!(f_5_2(3.0) / fit(3.0) > 3.0);
    assert!(f_5_2(3.5) / fit(3.5) > 10.0);
    // ... while near lambda = 1 it is within 5 %, so the two are the same integral.
    assert!((f_5_2(1.0) / fit(1.0) - 1.0).abs() < 0.05);
}

fn pair() -> (Material, Material) {
    // Aluminium skirt, cast-iron liner.
    (Material::new(70e9, 0.33).unwrap(), Material::new(110e9, 0.28).unwrap())
}

#[test]
fn pressure_matches_thesis_form() {
    // Thesis Eq. 2.2/3.1: p = K' E' F_5/2 with K' = (8 sqrt2 pi/15)(eta beta sigma)^2
    // sqrt(sigma/beta), E' = 2 / ((1-nu1^2)/E1 + (1-nu2^2)/E2), written out here
    // independently of the crate's K and E*. Tolerance 1e-12 (round-off).
    let (al, fe) = pair();
    let r = Roughness::new(0.5e-6, 0.04, 0.001).unwrap();
    let gt = GreenwoodTripp::new(r, &al, &fe).unwrap();
    let e_prime = 2.0 / ((1.0 - 0.33f64.powi(2)) / 70e9 + (1.0 - 0.28f64.powi(2)) / 110e9);
    let k_prime = 8.0 * 2f64.sqrt() * PI / 15.0 * 0.04f64.powi(2) * 0.001f64.sqrt();
    for &h in &[-1e-6, 0.0, 0.3e-6, 1e-6, 2e-6] {
        let expect = k_prime * e_prime * reference_cut(2.5, h / 0.5e-6);
        let got = gt.pressure(h);
        assert!((got / expect - 1.0).abs() < 1e-9, "h={h}: {got} vs {expect}");
    }
    assert_eq!(gt.pressure(4.0e-6), 0.0);
    // Real area fraction pi^2 (eta beta sigma)^2 F_2(0) = pi^2 0.0016 / 2.
    assert!((gt.real_area_fraction(0.0) - PI * PI * 0.0016 * 0.5).abs() < 1e-14);
    // dp/dh against a central difference of the pressure (tolerance 1e-6).
    let (h, dh) = (0.4e-6, 1e-11);
    let fd = (gt.pressure(h + dh) - gt.pressure(h - dh)) / (2.0 * dh);
    let d = gt.pressure_and_derivative(h).dpressure_dgap;
    assert!((d / fd - 1.0).abs() < 1e-6, "{d} vs {fd}");
}

#[test]
fn bad_parameters_are_rejected() {
    assert!(matches!(Roughness::new(-1e-6, 0.04, 0.001), Err(ContactError::InvalidParameter { name: "sigma", .. })));
    assert!(matches!(Roughness::new(1e-6, 0.0, 0.001), Err(ContactError::InvalidParameter { .. })));
    assert!(matches!(Roughness::new(f64::NAN, 0.04, 0.001), Err(ContactError::NonFinite { .. })));
    assert!(Roughness::from_surfaces(-0.1e-6, 0.2e-6, 0.04, 0.001).is_err());
    assert!(Material::new(70e9, 0.6).is_err());
    assert!(Material::new(-1.0, 0.3).is_err());
    assert!(gt_integral_quadrature(-1.0, 0.0).is_err());
    let r = Roughness::new(1e-6, 0.04, 0.001).unwrap();
    assert!(GreenwoodTripp::with_modulus(r, 0.0).is_err());
    // The message names the parameter and the value.
    let msg = Roughness::new(-2.0, 0.04, 0.001).unwrap_err().to_string();
    assert!(msg.contains("sigma") && msg.contains("-2"), "{msg}");
}

/// The pressure's integral over the separation, against a composite
/// Simpson quadrature of the tabulated cut F^_{5/2} itself (a second method:
/// the production value is a closed form in F_{7/2}, never a sum of F_{5/2}).
/// Simpson with 4 000 panels of at most 0.005 has an error below 1e-12 of the
/// integral; the table's 1e-10 sets the 1e-9 tolerance.
#[test]
fn pressure_integral_against_quadrature_of_the_pressure() {
    use pfric_contact::greenwood_tripp::integral_f_5_2;
    for &l in &[-11.0, -4.0, -1.0, 0.0, 0.5, 2.0, 3.7, 6.0, 7.9] {
        let simpson = common::simpson(f_5_2, l, LAMBDA_CUTOFF, 4000);
        let v = integral_f_5_2(l);
        assert!((v - simpson).abs() <= 1e-9 * simpson + 1e-28, "l={l}: {v} vs {simpson}");
    }
    assert_eq!(integral_f_5_2(LAMBDA_CUTOFF), 0.0);
    assert_eq!(integral_f_5_2(9.0), 0.0);
    // In SI units: the derivative of the integral is minus the pressure.
    let gt = GreenwoodTripp::with_modulus(Roughness::new(0.5e-6, 0.04, 0.001).unwrap(), 100e9).unwrap();
    for &h in &[-1e-6, 0.0, 0.4e-6, 1.5e-6, 3.5e-6] {
        let dh = 1e-10;
        let d = (gt.pressure_integral(h + dh) - gt.pressure_integral(h - dh)) / (2.0 * dh);
        let p = gt.pressure(h);
        assert!((d + p).abs() <= 1e-6 * p + 1e-3, "h={h}: {d} vs -{p}");
    }
}
