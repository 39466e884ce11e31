//! The variable-order BDF integrator (MODEL.md Sec. 9) against closed forms,
//! literature values and independent explicit integrators written here.
//!
//! Run with `--nocapture` to see the measured errors and work counters.

use std::convert::Infallible;
use std::fmt;

use pfric_dynamics::bdf::{AbsTol, Bdf, BdfError, BdfOptions, BdfStats, Formula, OdeSystem};

/// A system from a closure, counting its evaluations independently of the
/// solver's own counters.
struct Sys<F> {
    n: usize,
    f: F,
    calls: usize,
}

fn sys<F: FnMut(f64, &[f64], &mut [f64])>(n: usize, f: F) -> Sys<F> {
    Sys { n, f, calls: 0 }
}

impl<F: FnMut(f64, &[f64], &mut [f64])> OdeSystem for Sys<F> {
    type Error = Infallible;
    fn dim(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Infallible> {
        self.calls += 1;
        (self.f)(t, y, dydt);
        Ok(())
    }
}

fn opts(rtol: f64, atol: f64) -> BdfOptions {
    BdfOptions { rtol, atol: AbsTol::Scalar(atol), ..BdfOptions::default() }
}

fn report(name: &str, s: &BdfStats) {
    eprintln!(
        "{name}: steps {} rejected {} rhs {} (jac {}) jac {} lu {} newton {} newton-fail {}",
        s.steps,
        s.rejected_steps,
        s.rhs_evals,
        s.rhs_evals_jacobian,
        s.jacobian_evals,
        s.lu_factorizations,
        s.newton_iterations,
        s.newton_failures
    );
}

// ---------------------------------------------------------------- references

/// A right-hand side f(t, y, dydt) for the reference integrators.
type Rhs<'a> = &'a dyn Fn(f64, &[f64], &mut [f64]);

/// Classic fixed-step RK4 from t0 to t1 in `steps` steps.
fn rk4(f: Rhs, t0: f64, t1: f64, y: &mut [f64], steps: usize) {
    let n = y.len();
    let h = (t1 - t0) / steps as f64;
    let (mut k1, mut k2, mut k3, mut k4, mut yt) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for s in 0..steps {
        let t = t0 + s as f64 * h;
        f(t, y, &mut k1);
        for i in 0..n {
            yt[i] = y[i] + 0.5 * h * k1[i];
        }
        f(t + 0.5 * h, &yt, &mut k2);
        for i in 0..n {
            yt[i] = y[i] + 0.5 * h * k2[i];
        }
        f(t + 0.5 * h, &yt, &mut k3);
        for i in 0..n {
            yt[i] = y[i] + h * k3[i];
        }
        f(t + h, &yt, &mut k4);
        for i in 0..n {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

/// Dormand-Prince 5(4) with local extrapolation and a standard step control
/// (Hairer, Norsett & Wanner I, Sec. II.4-5), integrating from t0 to t1 and
/// hitting t1 exactly. An independent, explicit reference.
fn dopri5(f: Rhs, t0: f64, t1: f64, y: &mut [f64], rtol: f64, atol: f64) {
    const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
    const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
        [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
        [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
    ];
    // Fifth-order weights are A[6]; E = b5 - b4.
    const E: [f64; 7] =
        [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];
    let n = y.len();
    let mut k = vec![vec![0.0; n]; 7];
    let mut yt = vec![0.0; n];
    let mut t = t0;
    let mut h = 1e-6;
    f(t, y, &mut k[0]);
    while t < t1 {
        if t + h > t1 {
            h = t1 - t;
        }
        for s in 1..7 {
            for i in 0..n {
                let mut acc = y[i];
                for j in 0..s {
                    acc += h * A[s][j] * k[j][i];
                }
                yt[i] = acc;
            }
            let (head, tail) = k.split_at_mut(s);
            let _ = head;
            f(t + C[s] * h, &yt, &mut tail[0]);
        }
        // yt now holds the 5th-order solution (stage 7 is evaluated at it: FSAL).
        let mut err2 = 0.0;
        for i in 0..n {
            let mut e = 0.0;
            for s in 0..7 {
                e += h * E[s] * k[s][i];
            }
            let sc = atol + rtol * y[i].abs().max(yt[i].abs());
            err2 += (e / sc) * (e / sc);
        }
        let err = (err2 / n as f64).sqrt();
        if err <= 1.0 {
            t = if t + h >= t1 { t1 } else { t + h };
            y.copy_from_slice(&yt);
            let k6 = k[6].clone();
            k[0].copy_from_slice(&k6);
        }
        let fac = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
        h *= fac;
    }
}

// ------------------------------------------------------------------- 1. stiff linear

/// Prothero-Robinson: y' = lambda (y - sin t) + cos t, y = sin t, lambda = -1e6.
/// An explicit method would need h < 2.8e-6, i.e. > 3.5e6 steps on [0, 10].
#[test]
fn prothero_robinson_error_scales_with_rtol_and_steps_stay_few() {
    let lambda = -1e6;
    let mut last_err = f64::INFINITY;
    for &rtol in &[1e-4, 1e-6, 1e-8] {
        let mut s = sys(1, move |t, y: &[f64], d: &mut [f64]| d[0] = lambda * (y[0] - t.sin()) + t.cos());
        let mut bdf = Bdf::new(1, opts(rtol, rtol)).unwrap();
        bdf.init(0.0, &[0.0]).unwrap();
        let mut y = [0.0];
        let mut err: f64 = 0.0;
        for i in 1..=100 {
            let t = 0.1 * i as f64;
            bdf.step_to(&mut s, t, &mut y).unwrap();
            err = err.max((y[0] - t.sin()).abs());
        }
        let st = bdf.stats();
        report(&format!("prothero-robinson rtol {rtol:e}: max err {err:.3e}"), &st);
        // Global error is a modest multiple of the local tolerance (errors
        // are damped by lambda, so they do not accumulate): 10 rtol.
        assert!(err < 10.0 * rtol, "rtol {rtol}: error {err}");
        assert!(err < last_err, "error must decrease with rtol");
        last_err = err;
        // Stiffness handled: the steps follow sin t, not 1/|lambda|.
        let limit = if rtol >= 1e-6 { 500 } else { 2000 };
        assert!(st.steps < limit, "rtol {rtol}: {} steps", st.steps);
        assert_eq!(st.rhs_evals, s.calls, "solver counts every evaluation");
    }
}

/// y' = A y, A symmetric with eigenvalues -1 and -1e4 (fully coupled), against
/// y = P exp(Lambda t) P^T y0.
#[test]
fn coupled_linear_system_eigenvalues_minus_one_and_minus_ten_thousand() {
    let (l1, l2) = (-1.0f64, -1e4f64);
    let (a, b) = (0.5 * (l1 + l2), 0.5 * (l1 - l2));
    let exact = |t: f64| {
        // P = [[1, 1], [1, -1]]/sqrt 2; y0 = (1, 0): P^T y0 = (1, 1)/sqrt 2.
        let (e1, e2) = ((l1 * t).exp(), (l2 * t).exp());
        [0.5 * (e1 + e2), 0.5 * (e1 - e2)]
    };
    let mut last_err = f64::INFINITY;
    for &rtol in &[1e-4, 1e-6, 1e-8] {
        let mut s = sys(2, move |_t, y: &[f64], d: &mut [f64]| {
            d[0] = a * y[0] + b * y[1];
            d[1] = b * y[0] + a * y[1];
        });
        let mut bdf = Bdf::new(2, opts(rtol, 1e-3 * rtol)).unwrap();
        bdf.init(0.0, &[1.0, 0.0]).unwrap();
        let mut y = [0.0; 2];
        let mut err: f64 = 0.0;
        for &t in &[1e-4, 1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 5.0] {
            bdf.step_to(&mut s, t, &mut y).unwrap();
            let ye = exact(t);
            for i in 0..2 {
                // Relative to the solution's size (atol is 1e-3 rtol).
                err = err.max((y[i] - ye[i]).abs() / ye[0].abs().max(1e-3));
            }
        }
        report(&format!("linear 2x2 rtol {rtol:e}: max rel err {err:.3e}"), &bdf.stats());
        // Global error relative to the decaying solution: the local errors
        // of ~300 steps add up, so 100 rtol (measured 4.5, 12, 39 rtol).
        assert!(err < 100.0 * rtol, "rtol {rtol}: error {err}");
        assert!(err < last_err, "error must decrease with rtol");
        last_err = err;
        assert!(bdf.stats().steps < 1000);
    }
}

// ------------------------------------------------------------------- 2. Robertson

fn robertson(_t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
    d[2] = 3e7 * y[1] * y[1];
    d[1] = -d[0] - d[2];
}

/// Robertson's kinetics at t = 40. Reference values (Hairer & Wanner II,
/// Sec. IV.10; also SUNDIALS' cvRoberts_dns output): y1 = 0.7158270687,
/// y2 = 9.185534764e-6, y3 = 0.2841637457. They are re-checked here with RK4
/// at h = 5e-5 (|h lambda| < 0.2, error ~1e-12), then the BDF must match the
/// references to 1e-6 relative in every component.
#[test]
fn robertson_at_forty() {
    let lit = [0.7158270687, 9.185534764e-6, 0.2841637457];
    let mut y_rk = [1.0, 0.0, 0.0];
    rk4(&robertson, 0.0, 40.0, &mut y_rk, 800_000);
    for i in 0..3 {
        let rel = (y_rk[i] - lit[i]).abs() / lit[i];
        eprintln!("robertson RK4 vs literature y{}: {:.15e} rel {rel:.2e}", i + 1, y_rk[i]);
        assert!(rel < 1e-8, "literature value y{} not confirmed: {rel}", i + 1);
    }
    let mut s = sys(3, robertson);
    let options =
        BdfOptions { rtol: 1e-8, atol: AbsTol::PerComponent(vec![1e-14, 1e-20, 1e-14]), ..BdfOptions::default() };
    let mut bdf = Bdf::new(3, options).unwrap();
    bdf.init(0.0, &[1.0, 0.0, 0.0]).unwrap();
    let mut y = [0.0; 3];
    bdf.step_to(&mut s, 40.0, &mut y).unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        worst = worst.max((y[i] - y_rk[i]).abs() / y_rk[i]);
    }
    report(&format!("robertson rtol 1e-8: max rel err {worst:.3e}"), &bdf.stats());
    assert!(worst < 1e-6, "relative error {worst}");
    let st = bdf.stats();
    assert!(st.jacobian_evals * 5 < st.steps, "Jacobian reuse: {st:?}");
}

// ------------------------------------------------------------------- 3. Van der Pol

const MU: f64 = 1000.0;

fn van_der_pol(_t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = y[1];
    d[1] = MU * (1.0 - y[0] * y[0]) * y[1] - y[0];
}

/// Van der Pol y'' - mu (1 - y^2) y' + y = 0, mu = 1000 (stiff: eigenvalue
/// ~ -3000 on the slow branch, period ~ 1614), y(0) = (2, 0), against
/// Dormand-Prince 5(4) at rtol = atol = 1e-11 (explicit, so ~1e6
/// stability-limited steps). The times avoid the fast jump near t ~ 807
/// where a tiny phase shift makes a large difference; t = 1000 and 1300 lie
/// after it, so the jump's timing is checked too. BDF at rtol = 1e-8:
/// tolerance 1e-5 on y1 (|y1| ~ 1-2) and 1e-4 relative on y2; the measured
/// errors are ~2e-6 and ~3e-6, the sensitivity of the slow branch to the
/// state after the jump amplifying the local errors.
#[test]
fn van_der_pol_stiff_against_dormand_prince() {
    let times = [1.0, 100.0, 400.0, 700.0, 1000.0, 1300.0];
    let mut y_ref = [2.0, 0.0];
    let mut refs = Vec::new();
    let mut t0 = 0.0;
    for &t in &times {
        dopri5(&van_der_pol, t0, t, &mut y_ref, 1e-11, 1e-11);
        refs.push(y_ref);
        t0 = t;
    }
    let mut s = sys(2, van_der_pol);
    let mut bdf = Bdf::new(2, opts(1e-8, 1e-8)).unwrap();
    bdf.init(0.0, &[2.0, 0.0]).unwrap();
    let mut y = [0.0; 2];
    let mut max_order = 0;
    for (t, yr) in times.iter().zip(&refs) {
        bdf.step_to_with(&mut s, *t, &mut y, |st| max_order = max_order.max(st.order)).unwrap();
        let e1 = (y[0] - yr[0]).abs();
        let e2 = (y[1] - yr[1]).abs() / yr[1].abs().max(1e-3);
        eprintln!(
            "vdp t {t}: y = ({:.10}, {:.6e}) ref ({:.10}, {:.6e}) err y1 {e1:.2e} rel y2 {e2:.2e}",
            y[0], y[1], yr[0], yr[1]
        );
        assert!(e1 < 1e-5, "t {t}: y1 error {e1}");
        assert!(e2 < 1e-4, "t {t}: y2 relative error {e2}");
    }
    assert!(refs[3][0] > 1.0 && refs[4][0] < -1.0, "the jump lies between 700 and 1000");
    let st = bdf.stats();
    report("van der pol mu 1000 rtol 1e-8", &st);
    assert!(max_order >= 3, "max order {max_order}");
    assert!(st.jacobian_evals * 5 < st.steps, "Jacobian reuse: {st:?}");
}

// ------------------------------------------------------------------- 4. spring-damper

/// m x'' + c x' + k x = F cos(W t), the piston with a linear film: closed form
/// (complex amplitude for the forced part, two exponentials or a damped
/// cosine for the free part).
struct SpringDamper {
    m: f64,
    c: f64,
    k: f64,
    force: f64,
    omega: f64,
}

impl SpringDamper {
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = (self.force * (self.omega * t).cos() - self.c * y[1] - self.k * y[0]) / self.m;
    }

    /// Exact (x, v) from x(0) = x0, v(0) = 0.
    fn exact(&self, x0: f64, t: f64) -> [f64; 2] {
        let (m, c, k, w) = (self.m, self.c, self.k, self.omega);
        // Forced response: X = F / (k - m w^2 + i c w) = a + i b.
        let re = k - m * w * w;
        let im = c * w;
        let den = re * re + im * im;
        let (a, b) = (self.force * re / den, -self.force * im / den);
        let xp = a * (w * t).cos() - b * (w * t).sin();
        let vp = -a * w * (w * t).sin() - b * w * (w * t).cos();
        // Free response with x_h(0) = x0 - a, v_h(0) = 0 - (-b w) = b w.
        let (xh0, vh0) = (x0 - a, b * w);
        let disc = c * c - 4.0 * m * k;
        let (xh, vh) = if disc > 0.0 {
            let sq = disc.sqrt();
            let l1 = (-c + sq) / (2.0 * m);
            let l2 = (-c - sq) / (2.0 * m);
            let bb = (vh0 - l1 * xh0) / (l2 - l1);
            let aa = xh0 - bb;
            (aa * (l1 * t).exp() + bb * (l2 * t).exp(), aa * l1 * (l1 * t).exp() + bb * l2 * (l2 * t).exp())
        } else {
            let sigma = c / (2.0 * m);
            let wd = (-disc).sqrt() / (2.0 * m);
            let (p, q) = (xh0, (vh0 + sigma * xh0) / wd);
            let e = (-sigma * t).exp();
            let (cs, sn) = ((wd * t).cos(), (wd * t).sin());
            (e * (p * cs + q * sn), e * (-sigma * (p * cs + q * sn) + wd * (-p * sn + q * cs)))
        };
        [xp + xh, vp + vh]
    }
}

/// Overdamped and stiff (film-like: c^2 >> 4 m k, eigenvalues ~ -1 and
/// ~ -1e4) with a periodic load, and lightly damped (zeta = 0.05). The
/// tolerance, 100 rtol relative to the amplitude, allows for the global
/// accumulation over ~10 load periods or 10 undamped oscillations, whose
/// phase errors are not damped (measured ~3 and ~50 rtol).
#[test]
fn damped_spring_mass_against_closed_form() {
    let cases = [
        ("overdamped stiff", SpringDamper { m: 1e-4, c: 1.0, k: 1.0, force: 1.0, omega: 6.0 }),
        (
            "underdamped",
            SpringDamper {
                m: 1.0,
                c: 2.0 * 0.05 * std::f64::consts::TAU,
                k: std::f64::consts::TAU.powi(2),
                force: 0.0,
                omega: 1.0,
            },
        ),
    ];
    for (name, sd) in &cases {
        let rtol = 1e-7;
        let x0 = 0.5;
        let mut s = sys(2, |t, y: &[f64], d: &mut [f64]| sd.rhs(t, y, d));
        let atol = AbsTol::PerComponent(vec![1e-10, 1e-8]);
        let mut bdf = Bdf::new(2, BdfOptions { rtol, atol, ..BdfOptions::default() }).unwrap();
        bdf.init(0.0, &[x0, 0.0]).unwrap();
        let mut y = [0.0; 2];
        let mut err: f64 = 0.0;
        for i in 1..=50 {
            let t = 0.2 * i as f64;
            bdf.step_to(&mut s, t, &mut y).unwrap();
            let ye = sd.exact(x0, t);
            err = err.max((y[0] - ye[0]).abs() / x0);
        }
        report(&format!("spring-damper {name}: max rel err {err:.3e}"), &bdf.stats());
        assert!(err < 100.0 * rtol, "{name}: error {err}");
    }
}

// ------------------------------------------------------------------- 5. behaviour

/// Order selection climbs above 2 on a smooth problem and the Jacobian is
/// formed far less often than steps are taken; with an analytic Jacobian no
/// evaluations go to differences.
#[test]
fn order_rises_and_jacobian_is_reused() {
    struct Oscillator {
        analytic: bool,
    }
    impl OdeSystem for Oscillator {
        type Error = Infallible;
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), Infallible> {
            d[0] = y[1];
            d[1] = -y[0];
            Ok(())
        }
        fn jacobian(&mut self, _t: f64, _y: &[f64], _f: &[f64], jac: &mut [f64]) -> Result<bool, Infallible> {
            if self.analytic {
                jac.copy_from_slice(&[0.0, -1.0, 1.0, 0.0]);
            }
            Ok(self.analytic)
        }
    }
    for analytic in [false, true] {
        let mut osc = Oscillator { analytic };
        let mut bdf = Bdf::new(2, opts(1e-9, 1e-12)).unwrap();
        bdf.init(0.0, &[1.0, 0.0]).unwrap();
        let mut y = [0.0; 2];
        let mut orders = [0usize; 6];
        bdf.step_to_with(&mut osc, 20.0, &mut y, |s| orders[s.order] += 1).unwrap();
        let st = bdf.stats();
        report(&format!("oscillator analytic={analytic} orders {orders:?}"), &st);
        assert!(orders[3] + orders[4] + orders[5] > st.steps / 2, "orders {orders:?}");
        assert!(st.jacobian_evals * 10 < st.steps, "{st:?}");
        assert!(st.rhs_evals < 3 * st.steps, "about one evaluation per step: {st:?}");
        if analytic {
            assert_eq!(st.rhs_evals_jacobian, 0);
        } else {
            assert_eq!(st.rhs_evals_jacobian, 2 * st.jacobian_evals);
        }
        assert!((y[0] - 20f64.cos()).abs() < 1e-6);
    }
}

#[derive(Debug)]
struct FilmFailed {
    t: f64,
}

impl fmt::Display for FilmFailed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "film solve failed at t = {}", self.t)
    }
}

impl std::error::Error for FilmFailed {}

/// The failing evaluation's error comes back as BdfError::Rhs carrying the
/// t of that evaluation and the system's error as its source.
#[test]
fn rhs_error_propagates_with_its_time() {
    struct Failing {
        fail_after: f64,
        failed_at: Option<f64>,
    }
    impl OdeSystem for Failing {
        type Error = FilmFailed;
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), FilmFailed> {
            if t > self.fail_after {
                self.failed_at = Some(t);
                return Err(FilmFailed { t });
            }
            d[0] = -y[0];
            Ok(())
        }
    }
    let mut s = Failing { fail_after: 0.5, failed_at: None };
    let mut bdf = Bdf::new(1, opts(1e-6, 1e-9)).unwrap();
    bdf.init(0.0, &[1.0]).unwrap();
    let mut y = [0.0];
    let err = bdf.step_to(&mut s, 1.0, &mut y).unwrap_err();
    match &err {
        BdfError::Rhs { t, source } => {
            assert_eq!(Some(*t), s.failed_at);
            assert!(*t > 0.5);
            assert_eq!(source.t, *t);
        }
        other => panic!("expected Rhs, got {other:?}"),
    }
    assert!(std::error::Error::source(&err).is_some());
    eprintln!("rhs error: {err}");
    // The solver stays at its last accepted step, before the failure.
    assert!(bdf.t() <= 0.5 + 1e-12);
    assert!((bdf.y()[0] - (-bdf.t()).exp()).abs() < 1e-5);
}

#[test]
fn invalid_options_are_rejected() {
    let bad = [
        BdfOptions { rtol: 0.0, ..BdfOptions::default() },
        BdfOptions { rtol: f64::NAN, ..BdfOptions::default() },
        BdfOptions { rtol: 1e-17, ..BdfOptions::default() },
        BdfOptions { atol: AbsTol::Scalar(-1.0), ..BdfOptions::default() },
        BdfOptions { atol: AbsTol::Scalar(0.0), ..BdfOptions::default() },
        BdfOptions { atol: AbsTol::PerComponent(vec![1e-6]), ..BdfOptions::default() },
        BdfOptions { h_min: -1.0, ..BdfOptions::default() },
        BdfOptions { h_max: 0.0, ..BdfOptions::default() },
        BdfOptions { h_min: 1.0, h_max: 0.5, ..BdfOptions::default() },
        BdfOptions { h_init: Some(0.0), ..BdfOptions::default() },
        BdfOptions { max_order: 0, ..BdfOptions::default() },
        BdfOptions { max_order: 6, ..BdfOptions::default() },
        BdfOptions { max_steps: 0, ..BdfOptions::default() },
        BdfOptions { newton_tol: 0.0, ..BdfOptions::default() },
        BdfOptions { newton_tol: 1.0, ..BdfOptions::default() },
        BdfOptions { max_newton_failures: 0, ..BdfOptions::default() },
        BdfOptions { max_jacobian_age: Some(0), ..BdfOptions::default() },
    ];
    for o in bad {
        let r = Bdf::new(2, o.clone());
        assert!(matches!(r, Err(BdfError::InvalidOptions { .. })), "accepted {o:?}");
    }
    assert!(matches!(Bdf::new(0, BdfOptions::default()), Err(BdfError::InvalidOptions { .. })));
    // Misuse is typed too: stepping before init, wrong lengths, going back.
    let mut bdf = Bdf::new(1, BdfOptions::default()).unwrap();
    let mut s = sys(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -y[0]);
    let mut y = [0.0];
    assert!(matches!(bdf.step_to(&mut s, 1.0, &mut y), Err(BdfError::InvalidInput { .. })));
    assert!(matches!(bdf.init(0.0, &[1.0, 2.0]), Err(BdfError::InvalidInput { .. })));
    bdf.init(0.0, &[1.0]).unwrap();
    bdf.step_to(&mut s, 1.0, &mut y).unwrap();
    assert!(matches!(bdf.step_to(&mut s, -1.0, &mut y), Err(BdfError::InvalidInput { .. })));
    let mut s3 = sys(3, robertson);
    assert!(matches!(bdf.step_to(&mut s3, 2.0, &mut y), Err(BdfError::InvalidInput { .. })));
}

/// y' = y^2, y(0) = 1 blows up at t = 1: the solver must stop with a typed
/// error near t = 1, not loop or panic.
#[test]
fn blow_up_ends_in_a_typed_error() {
    let mut s = sys(1, |_t, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0]);
    let mut bdf = Bdf::new(1, BdfOptions { h_min: 1e-12, ..opts(1e-6, 1e-9) }).unwrap();
    bdf.init(0.0, &[1.0]).unwrap();
    let mut y = [0.0];
    let err = bdf.step_to(&mut s, 2.0, &mut y).unwrap_err();
    eprintln!("blow-up: {err}");
    match err {
        BdfError::StepTooSmall { t, .. } | BdfError::NewtonFailed { t, .. } | BdfError::TooManySteps { t, .. } => {
            assert!(t > 0.99 && t < 1.0, "t = {t}")
        }
        other => panic!("unexpected {other:?}"),
    }
    let mut bdf = Bdf::new(1, BdfOptions { max_steps: 5, ..opts(1e-6, 1e-9) }).unwrap();
    bdf.init(0.0, &[1.0]).unwrap();
    assert!(matches!(bdf.step_to(&mut s, 0.999, &mut y), Err(BdfError::TooManySteps { max_steps: 5, .. })));
}

/// Steps end exactly on the stop time and never pass it; integration then
/// continues across it when the stop moves on (the next engine cycle).
#[test]
fn stop_time_is_never_passed() {
    let mut s = sys(1, |_t, y: &[f64], d: &mut [f64]| d[0] = -y[0]);
    let mut bdf = Bdf::new(1, opts(1e-6, 1e-9)).unwrap();
    bdf.init(0.0, &[1.0]).unwrap();
    let mut y = [0.0];
    for cycle in 1..=3 {
        let ts = 0.7 * cycle as f64;
        bdf.set_stop_time(Some(ts));
        let mut passed = false;
        bdf.step_to_with(&mut s, ts, &mut y, |st| passed |= st.t > ts).unwrap();
        assert!(!passed);
        assert_eq!(bdf.t(), ts);
        assert_eq!(bdf.last_step().unwrap().t, ts);
        assert!((y[0] - (-ts).exp()).abs() < 1e-5);
    }
    assert!(matches!(bdf.step_to(&mut s, 2.5, &mut y), Err(BdfError::InvalidInput { .. })));
}

/// NDF works as well (smaller step counts at the same tolerance).
#[test]
fn ndf_formula_is_accurate() {
    let sd = SpringDamper { m: 1e-4, c: 1.0, k: 1.0, force: 1.0, omega: 6.0 };
    let mut s = sys(2, |t, y: &[f64], d: &mut [f64]| sd.rhs(t, y, d));
    let o = BdfOptions { formula: Formula::Ndf, ..opts(1e-7, 1e-10) };
    let mut bdf = Bdf::new(2, o).unwrap();
    bdf.init(0.0, &[0.5, 0.0]).unwrap();
    let mut y = [0.0; 2];
    bdf.step_to(&mut s, 10.0, &mut y).unwrap();
    let err = (y[0] - sd.exact(0.5, 10.0)[0]).abs();
    report(&format!("ndf spring-damper err {err:.3e}"), &bdf.stats());
    assert!(err < 1e-5);
}

// ------------------------------------------------------------------- 6. dense output

/// Forced, lightly damped oscillator. (a) Inside every step the
/// interpolant is about as accurate as the step ends: the worst error at
/// three interior points per step is below 3x the worst error at the step
/// ends (both against the closed form). (b) 2000 irregular outputs are
/// within 100 rtol of the closed form (global accumulation over 5
/// oscillations, as for the step ends) and cost no extra steps over 10.
#[test]
fn dense_output_matches_closed_form() {
    let sd = SpringDamper {
        m: 1.0,
        c: 2.0 * 0.05 * std::f64::consts::TAU,
        k: std::f64::consts::TAU.powi(2),
        force: 0.3,
        omega: 2.0,
    };
    let rtol = 1e-7;
    let new_solver = || {
        let mut bdf =
            Bdf::new(2, BdfOptions { rtol, atol: AbsTol::PerComponent(vec![1e-10, 1e-9]), ..BdfOptions::default() })
                .unwrap();
        bdf.init(0.0, &[0.5, 0.0]).unwrap();
        bdf
    };
    let rel_err = |y: &[f64], t: f64| {
        let ye = sd.exact(0.5, t);
        ((y[0] - ye[0]).abs() / 0.5).max((y[1] - ye[1]).abs() / 3.0)
    };

    // (a) step ends against interior points.
    let mut s = sys(2, |t, y: &[f64], d: &mut [f64]| sd.rhs(t, y, d));
    let mut bdf = new_solver();
    let (mut end_err, mut mid_err) = (0.0f64, 0.0f64);
    let mut y = [0.0; 2];
    while bdf.t() < 5.0 {
        let info = bdf.step(&mut s).unwrap();
        end_err = end_err.max(rel_err(bdf.y(), info.t));
        for frac in [0.25, 0.5, 0.75] {
            let t = info.t - frac * info.h;
            bdf.interpolate(t, &mut y).unwrap();
            mid_err = mid_err.max(rel_err(&y, t));
        }
    }
    eprintln!("dense output: step-end err {end_err:.3e}, interior err {mid_err:.3e}");
    assert!(mid_err < 3.0 * end_err, "interior {mid_err} vs ends {end_err}");

    // (b) many irregular outputs.
    let mut steps = Vec::new();
    for &n_out in &[10usize, 2000] {
        let mut s = sys(2, |t, y: &[f64], d: &mut [f64]| sd.rhs(t, y, d));
        let mut bdf = new_solver();
        let mut err: f64 = 0.0;
        let mut t_prev = 0.0;
        for i in 1..=n_out {
            let u = i as f64 / n_out as f64;
            let wobble = 0.3 * (u * 37.0).sin() / n_out as f64;
            let t = if i == n_out { 5.0 } else { (5.0 * (u + wobble)).clamp(t_prev, 5.0) };
            t_prev = t;
            bdf.step_to(&mut s, t, &mut y).unwrap();
            err = err.max(rel_err(&y, t));
        }
        report(&format!("dense output {n_out} points: max rel err {err:.3e}"), &bdf.stats());
        assert!(err < 100.0 * rtol, "{n_out} outputs: error {err}");
        steps.push(bdf.stats().steps);
    }
    assert_eq!(steps[0], steps[1], "outputs are interpolated, not stepped to");
}

/// A right-hand side that fails a few times at Newton iterates (as a film
/// solve can at a state the corrector overshot to) is survived: the step is
/// retried shorter and the integration finishes, matching exp(-t) to the
/// tolerance's order (100 rtol).
#[test]
fn transient_rhs_failures_shorten_the_step() {
    struct Flaky {
        failures_left: usize,
    }
    impl OdeSystem for Flaky {
        type Error = FilmFailed;
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), FilmFailed> {
            if t > 0.3 && self.failures_left > 0 {
                self.failures_left -= 1;
                return Err(FilmFailed { t });
            }
            d[0] = -y[0];
            Ok(())
        }
    }
    let mut s = Flaky { failures_left: 3 };
    let mut bdf = Bdf::new(1, opts(1e-6, 1e-10)).unwrap();
    bdf.init(0.0, &[1.0]).unwrap();
    let mut y = [0.0];
    bdf.step_to(&mut s, 2.0, &mut y).unwrap();
    assert_eq!(s.failures_left, 0, "the failures must have been met");
    assert!((y[0] - (-2.0f64).exp()).abs() < 1e-4 * (-2.0f64).exp(), "{}", y[0]);
    assert!(bdf.stats().newton_failures >= 3);
}

// ------------------------------------------------------------ system step limit

/// A system that accepts no step changing `y` by more than `max_change`
/// (as the piston's `dh/h` control does, Eq. 5.31).
struct Limited {
    calls: usize,
    max_change: f64,
}

impl OdeSystem for Limited {
    type Error = Infallible;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _y: &[f64], dydt: &mut [f64]) -> Result<(), Infallible> {
        self.calls += 1;
        dydt[0] = t.cos();
        Ok(())
    }
    fn step_ratio(&mut self, y_old: &[f64], y_new: &[f64]) -> f64 {
        (y_new[0] - y_old[0]).abs() / self.max_change
    }
}

/// `y' = cos t`: without a limit the BDF takes long steps on this smooth
/// solution; with `|dy| <= 0.01` per step every accepted step obeys it, the
/// steps cover [0, 10] with at least the 1 / 0.01 steps the total variation
/// (about 6.5) requires, few tries are wasted (the next step is sized from
/// the last ratio), and the answer keeps its accuracy (`sin 10` within
/// 10 rtol).
#[test]
fn a_system_step_limit_bounds_every_step() {
    let run = |max_change: f64| {
        let mut s = Limited { calls: 0, max_change };
        let mut bdf = Bdf::new(1, opts(1e-6, 1e-8)).unwrap();
        bdf.init(0.0, &[0.0]).unwrap();
        let mut largest: f64 = 0.0;
        let mut y_prev = 0.0;
        bdf.set_stop_time(Some(10.0));
        while bdf.t() < 10.0 {
            bdf.step(&mut s).unwrap();
            largest = largest.max((bdf.y()[0] - y_prev).abs());
            y_prev = bdf.y()[0];
        }
        (bdf.stats(), largest, bdf.y()[0])
    };
    let (free, free_largest, _) = run(f64::INFINITY);
    let (limited, largest, y) = run(0.01);
    report("free", &free);
    report("dy <= 0.01", &limited);
    eprintln!("largest |dy|: free {free_largest:.3}, limited {largest:.4}; limited tries {}", limited.limited_steps);
    assert!(free_largest > 0.05, "the unlimited run takes long steps ({free_largest})");
    assert!(largest <= 0.01, "largest accepted change {largest}");
    let variation = 6.5;
    assert!(limited.steps as f64 >= variation / 0.01, "{} steps", limited.steps);
    assert!(
        limited.limited_steps * 10 < limited.steps,
        "{} of {} tries rejected",
        limited.limited_steps,
        limited.steps
    );
    assert!((y - 10f64.sin()).abs() < 1e-5, "y(10) = {y}");
    assert_eq!(free.limited_steps, 0);
}
