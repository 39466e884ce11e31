//! 4. Journal bearings.

use crate::numerics::brent;
use std::f64::consts::PI;

//
// Conventions (all journal functions): journal radius R, radial clearance c,
// journal angular speed omega (surface speed U = omega R), bearing
// stationary; gap h = c (1 + eps cos(theta)) with theta measured from the
// position of MAXIMUM gap in the direction of rotation (so the film converges
// on 0 < theta < pi, minimum gap at theta = pi, and the journal centre is
// displaced from the bearing centre towards theta = pi). Long bearing:
// d/dtheta(h^3 dp/dtheta) = 6 mu U R dh/dtheta.
//
// Forces: e1 = unit vector towards theta = 0 (away from the minimum gap),
// e2 = towards theta = pi/2. Film force on the journal per unit length
// F = -R int p (cos, sin) dtheta. Reported components:
//   w_r = F.e1 = -R int p cos(theta) dtheta  (along the line of centres,
//         positive = pushes the journal back towards the bearing centre),
//   w_t = -F.e2 = +R int p sin(theta) dtheta (perpendicular to it).
// The applied load balances -F; its magnitude is W = sqrt(w_r^2 + w_t^2) and
// the attitude angle phi = atan2(w_t, w_r) is the angle between the load line
// and the line of centres (the minimum gap lies phi past the load line in the
// direction of rotation). Sommerfeld number S = (mu N/P)(R/c)^2 with
// N = omega/(2 pi) rev/s and P = W/(L D), D = 2R.

/// Cavitation boundary condition of the infinitely long journal bearing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LongBearingBc {
    /// Full Sommerfeld: p periodic, negative pressures kept (2 pi film).
    FullSommerfeld,
    /// Half Sommerfeld (Gumbel): full-Sommerfeld p with the negative half (pi..2 pi) set to zero.
    HalfSommerfeld,
    /// Reynolds / Swift-Stieber: p = 0 at theta = 0, p = dp/dtheta = 0 at the rupture angle.
    Reynolds,
}

/// Journal-bearing performance at one eccentricity ratio.
#[derive(Clone, Copy, Debug)]
pub struct JournalSolution {
    pub eps: f64,
    /// Load component along the line of centres (see conventions above); N/m
    /// for the long bearing, N for the short bearing.
    pub w_r: f64,
    /// Load component perpendicular to the line of centres; N/m or N.
    pub w_t: f64,
    /// Load magnitude; N/m or N.
    pub load: f64,
    /// Attitude angle phi = atan2(w_t, w_r), rad.
    pub attitude_angle: f64,
    /// Sommerfeld number (mu N/P)(R/c)^2.
    pub sommerfeld: f64,
    /// End of the pressurised arc (2 pi full Sommerfeld, pi half Sommerfeld and
    /// Ocvirk, the rupture angle for the Reynolds condition), rad.
    pub theta_end: f64,
    /// Peak pressure, Pa (gauge).
    pub p_max: f64,
    /// Angle of the peak pressure, rad.
    pub theta_pmax: f64,
}

/// Sommerfeld substitution angle psi(theta), continuous and increasing, with
/// `1 + eps cos theta = (1 - eps^2)/(1 - eps cos psi)`,
/// `tan(psi/2) = sqrt((1 - eps)/(1 + eps)) tan(theta/2)`, psi = theta at
/// multiples of pi.
pub fn sommerfeld_psi(theta: f64, eps: f64) -> f64 {
    let turns = (theta / (2.0 * PI)).floor();
    let r = theta - 2.0 * PI * turns;
    let half = 0.5 * r;
    2.0 * PI * turns + 2.0 * ((1.0 - eps).sqrt() * half.sin()).atan2((1.0 + eps).sqrt() * half.cos())
}

/// Sommerfeld integrals J_n(theta) = int_0^theta dt / (1 + eps cos t)^n, n = 1, 2, 3.
///
/// With the Sommerfeld substitution, `int dtheta/(1 + eps cos)^n =
/// (1 - eps^2)^(1/2 - n) int (1 - eps cos psi)^(n-1) dpsi`, so
/// `J1 = psi/sqrt(1-eps^2)`, `J2 = (psi - eps sin psi)/(1-eps^2)^(3/2)`,
/// `J3 = (psi - 2 eps sin psi + eps^2 (psi/2 + sin 2psi/4))/(1-eps^2)^(5/2)`.
pub fn sommerfeld_integrals(theta: f64, eps: f64) -> (f64, f64, f64) {
    let psi = sommerfeld_psi(theta, eps);
    let s = 1.0 - eps * eps;
    let (sp, s2p) = (psi.sin(), (2.0 * psi).sin());
    let j1 = psi / s.sqrt();
    let j2 = (psi - eps * sp) / s.powf(1.5);
    let j3 = (psi - 2.0 * eps * sp + eps * eps * (0.5 * psi + 0.25 * s2p)) / s.powf(2.5);
    (j1, j2, j3)
}

/// Rupture angle of the Swift-Stieber (Reynolds) long-bearing solution.
///
/// With `p(0) = 0` and `dp/dtheta = (6 mu U R/c^2)(1/H^2 - H_c/H^3)`,
/// `H_c = 1 + eps cos theta_c` (zero gradient at rupture), the condition
/// `p(theta_c) = 0` reads `J2(theta_c) - H(theta_c) J3(theta_c) = 0`. The
/// left side is positive at pi, negative at 2 pi and strictly decreasing
/// (derivative `-H'(theta_c) J3`), so Brent finds the unique root in (pi, 2 pi).
pub fn swift_stieber_rupture_angle(eps: f64) -> f64 {
    let g = |t: f64| {
        let (_, j2, j3) = sommerfeld_integrals(t, eps);
        j2 - (1.0 + eps * t.cos()) * j3
    };
    brent(g, PI, 2.0 * PI, 1e-15).expect("Swift-Stieber root")
}

pub(crate) fn sommerfeld_from_load_per_length(w_per_length: f64, mu: f64, omega: f64, r: f64, c: f64) -> f64 {
    let n = omega / (2.0 * PI);
    let p = w_per_length / (2.0 * r);
    mu * n / p * (r / c).powi(2)
}

/// Pressure of the infinitely long journal bearing, Pa (gauge), theta in [0, 2 pi].
///
/// - Full Sommerfeld: `p = (6 mu U R/c^2) eps sin(theta)(2 + eps cos theta) / ((2 + eps^2)(1 + eps cos theta)^2)`
///   (periodicity fixes the peak film `H_m = 2(1 - eps^2)/(2 + eps^2)`).
/// - Half Sommerfeld: the same, set to zero where negative.
/// - Reynolds: `p = (6 mu U R/c^2)[J2(theta) - H_c J3(theta)]` on `[0, theta_c]`, zero beyond.
pub fn long_journal_pressure(bc: LongBearingBc, theta: f64, eps: f64, mu: f64, omega: f64, r: f64, c: f64) -> f64 {
    let kk = 6.0 * mu * omega * r * r / (c * c);
    let t = theta.rem_euclid(2.0 * PI);
    match bc {
        LongBearingBc::FullSommerfeld | LongBearingBc::HalfSommerfeld => {
            let hh = 1.0 + eps * t.cos();
            let p = kk * eps * t.sin() * (2.0 + eps * t.cos()) / ((2.0 + eps * eps) * hh * hh);
            if bc == LongBearingBc::HalfSommerfeld && p < 0.0 {
                0.0
            } else {
                p
            }
        }
        LongBearingBc::Reynolds => {
            let tc = swift_stieber_rupture_angle(eps);
            if t >= tc {
                0.0
            } else {
                let (_, j2, j3) = sommerfeld_integrals(t, eps);
                kk * (j2 - (1.0 + eps * tc.cos()) * j3)
            }
        }
    }
}

/// Infinitely long journal bearing: loads per unit length, attitude angle,
/// Sommerfeld number and peak pressure at eccentricity ratio `eps`.
///
/// Closed forms (K = 6 mu U R/c^2, per unit length, conventions above):
/// - Full Sommerfeld: `w_r = 0`, `w_t = K R 2 pi eps/((2 + eps^2) sqrt(1 - eps^2))`,
///   so `S = (2 + eps^2) sqrt(1 - eps^2)/(12 pi^2 eps)`, phi = 90 deg.
/// - Half Sommerfeld: `w_r = K R 2 eps^2/((2 + eps^2)(1 - eps^2))`,
///   `w_t = K R pi eps/((2 + eps^2) sqrt(1 - eps^2))`,
///   `tan phi = pi sqrt(1 - eps^2)/(2 eps)`.
/// - Reynolds (Swift-Stieber): by parts (p = 0 at both ends of the film)
///   `w_r = R int p' sin = K R (1 - H_c/(1+eps))^2/(2 eps H_c)` (using
///   `int sin/H^2 = [1/H]/eps`, `int sin/H^3 = [1/H^2]/(2 eps)`), and
///   `w_t = R int p sin = -R int p' cos = K R (J1(theta_c) - H_c J2(theta_c))/eps`
///   (using `cos = (H - 1)/eps`, so `int cos/H^n = (J_{n-1} - J_n)/eps`, and
///   `J2 = H_c J3` at rupture).
/// Peak pressure: where `H = H_m` on the converging side
/// (`cos theta = -3 eps/(2 + eps^2)` for Sommerfeld, `theta = 2 pi - theta_c` for Reynolds).
pub fn long_journal(bc: LongBearingBc, eps: f64, mu: f64, omega: f64, r: f64, c: f64) -> JournalSolution {
    assert!(eps > 0.0 && eps < 1.0);
    let kk = 6.0 * mu * omega * r * r / (c * c);
    let s = 1.0 - eps * eps;
    let (w_r, w_t, theta_end, theta_pmax) = match bc {
        LongBearingBc::FullSommerfeld => {
            let wt = kk * r * 2.0 * PI * eps / ((2.0 + eps * eps) * s.sqrt());
            (0.0, wt, 2.0 * PI, (-3.0 * eps / (2.0 + eps * eps)).acos())
        }
        LongBearingBc::HalfSommerfeld => {
            let wr = kk * r * 2.0 * eps * eps / ((2.0 + eps * eps) * s);
            let wt = kk * r * PI * eps / ((2.0 + eps * eps) * s.sqrt());
            (wr, wt, PI, (-3.0 * eps / (2.0 + eps * eps)).acos())
        }
        LongBearingBc::Reynolds => {
            let tc = swift_stieber_rupture_angle(eps);
            let hc = 1.0 + eps * tc.cos();
            let (j1, j2, _) = sommerfeld_integrals(tc, eps);
            let wr = kk * r * (1.0 - hc / (1.0 + eps)).powi(2) / (2.0 * eps * hc);
            let wt = kk * r * (j1 - hc * j2) / eps;
            (wr, wt, tc, 2.0 * PI - tc)
        }
    };
    let load = w_r.hypot(w_t);
    JournalSolution {
        eps,
        w_r,
        w_t,
        load,
        attitude_angle: w_t.atan2(w_r),
        sommerfeld: sommerfeld_from_load_per_length(load, mu, omega, r, c),
        theta_end,
        p_max: long_journal_pressure(bc, theta_pmax, eps, mu, omega, r, c),
        theta_pmax,
    }
}

/// Short-bearing (Ocvirk) pressure, Pa: `z` is the axial coordinate from the
/// bearing mid-plane (`|z| <= L/2`), half-Sommerfeld (zero for pi < theta < 2 pi).
///
/// Derivation: neglecting the circumferential pressure flow,
/// `d/dz(h^3 dp/dz) = 6 mu U (1/R) dh/dtheta = -6 mu U c eps sin(theta)/R`, with
/// `p(+-L/2) = 0`: `p = 3 mu U eps sin(theta) (L^2/4 - z^2) / (R c^2 (1 + eps cos theta)^3)`.
pub fn ocvirk_pressure(theta: f64, z: f64, eps: f64, mu: f64, omega: f64, r: f64, c: f64, l: f64) -> f64 {
    let u = omega * r;
    let t = theta.rem_euclid(2.0 * PI);
    if t >= PI || z.abs() >= 0.5 * l {
        return 0.0;
    }
    let hh = 1.0 + eps * t.cos();
    3.0 * mu * u * eps * t.sin() * (0.25 * l * l - z * z) / (r * c * c * hh.powi(3))
}

/// Short journal bearing (Ocvirk, half-Sommerfeld) of length L: total loads (N).
///
/// Integrating [`ocvirk_pressure`] (`int (L^2/4 - z^2) dz = L^3/6`,
/// `int_0^pi sin cos/H^3 = -2 eps/(1-eps^2)^2`, `int_0^pi sin^2/H^3 = pi/(2 (1-eps^2)^(3/2))`):
/// `w_r = mu U L^3 eps^2/(c^2 (1 - eps^2)^2)`, `w_t = pi mu U L^3 eps/(4 c^2 (1 - eps^2)^(3/2))`,
/// `W = mu U L^3 eps sqrt(16 eps^2 + pi^2 (1 - eps^2)) / (4 c^2 (1 - eps^2)^2)`,
/// `tan phi = pi sqrt(1 - eps^2)/(4 eps)`,
/// `S (L/D)^2 = (1 - eps^2)^2 / (pi eps sqrt(16 eps^2 + pi^2 (1 - eps^2)))`.
/// Peak at z = 0 where `cos theta = (1 - sqrt(1 + 24 eps^2))/(4 eps)`.
pub fn short_journal_ocvirk(eps: f64, mu: f64, omega: f64, r: f64, c: f64, l: f64) -> JournalSolution {
    assert!(eps > 0.0 && eps < 1.0);
    let u = omega * r;
    let s = 1.0 - eps * eps;
    let w_r = mu * u * l.powi(3) * eps * eps / (c * c * s * s);
    let w_t = PI * mu * u * l.powi(3) * eps / (4.0 * c * c * s.powf(1.5));
    let load = w_r.hypot(w_t);
    let theta_pmax = ((1.0 - (1.0 + 24.0 * eps * eps).sqrt()) / (4.0 * eps)).acos();
    JournalSolution {
        eps,
        w_r,
        w_t,
        load,
        attitude_angle: w_t.atan2(w_r),
        sommerfeld: sommerfeld_from_load_per_length(load / l, mu, omega, r, c),
        theta_end: PI,
        p_max: ocvirk_pressure(theta_pmax, 0.0, eps, mu, omega, r, c, l),
        theta_pmax,
    }
}

/// Sommerfeld number S = (mu N / P)(R/c)^2 from dimensional data:
/// `n_rev_per_s` journal speed (rev/s), `load` (N), bearing length `l` and
/// journal radius `r` (P = load/(2 r l)), radial clearance `c`.
pub fn sommerfeld_number(mu: f64, n_rev_per_s: f64, load: f64, l: f64, r: f64, c: f64) -> f64 {
    mu * n_rev_per_s / (load / (2.0 * r * l)) * (r / c).powi(2)
}

/// Eccentricity ratio at which `s_of_eps(eps) = s_target` (S decreases
/// monotonically with eps for all models here), by Brent on (1e-9, 1 - 1e-9).
pub fn eccentricity_for_sommerfeld<F: Fn(f64) -> f64>(s_of_eps: F, s_target: f64) -> Result<f64, String> {
    brent(|e| s_of_eps(e).ln() - s_target.ln(), 1e-9, 1.0 - 1e-9, 1e-14)
}

/// One row of the Raimondi-Boyd (1958) full (360 deg) journal-bearing chart
/// data (Swift-Stieber condition, isoviscous).
#[derive(Clone, Copy, Debug)]
pub struct RaimondiBoydRow {
    /// Minimum film thickness variable h0/c = 1 - eps.
    pub h0_over_c: f64,
    /// Sommerfeld number S = (mu N/P)(R/c)^2, N in rev/s.
    pub sommerfeld: f64,
    /// Coefficient-of-friction variable (R/c) f.
    pub friction_variable: f64,
}

impl RaimondiBoydRow {
    pub fn eps(&self) -> f64 {
        1.0 - self.h0_over_c
    }
}

const fn rb(h0_over_c: f64, sommerfeld: f64, friction_variable: f64) -> RaimondiBoydRow {
    RaimondiBoydRow { h0_over_c, sommerfeld, friction_variable }
}

/// Raimondi and Boyd (1958), full journal bearing, L/D = 1.
///
/// Provenance (copied facts, no code): the S and (R/c) f columns are the
/// values tabulated from Raimondi and Boyd, ASLE Trans. 1 (1958) 159-209, as
/// reproduced in the design tables of Shigley's *Mechanical Engineering
/// Design* and Hamrock's *Fundamentals of Fluid Film Lubrication*. They were
/// taken from two independent public transcriptions that agree: the
/// `journal_bearing` routine of PDSim (github.com/ibell/pdsim,
/// `PDSim/core/bearings.py`, which cites Raimondi and Boyd 1958 and Hamrock's
/// Example 11.1) and a MATLAB Answers design script ("design of journal
/// bearing", mathworks.com/matlabcentral/answers/707318), which lists the same
/// S values for h0/c = 0.1 ... 0.9 (it rounds (R/c) f = 3.22 to 3.2).
/// The attitude angles of the same table could NOT be found in any
/// retrievable source, so none are given here (no numbers from memory).
pub const RAIMONDI_BOYD_FULL_LD1: [RaimondiBoydRow; 7] = [
    rb(0.9, 1.33, 26.4),
    rb(0.8, 0.631, 12.8),
    rb(0.6, 0.264, 5.79),
    rb(0.4, 0.121, 3.22),
    rb(0.2, 0.0446, 1.70),
    rb(0.1, 0.0188, 1.05),
    rb(0.03, 0.00474, 0.514),
];

/// Raimondi and Boyd (1958), full journal bearing, L/D = 1/2.
///
/// Provenance: PDSim `PDSim/core/bearings.py` (single public transcription
/// found; consistent with the L/D = 1 and 1/4 rows and with the short-bearing
/// bound checked in the tests). Attitude angles: not found, not given.
pub const RAIMONDI_BOYD_FULL_LD05: [RaimondiBoydRow; 7] = [
    rb(0.9, 4.31, 85.6),
    rb(0.8, 2.03, 40.9),
    rb(0.6, 0.779, 17.0),
    rb(0.4, 0.319, 8.10),
    rb(0.2, 0.0923, 3.26),
    rb(0.1, 0.0313, 1.60),
    rb(0.03, 0.00609, 0.610),
];

/// Raimondi and Boyd (1958), full journal bearing, L/D = 1/4 (same single
/// source as [`RAIMONDI_BOYD_FULL_LD05`]).
pub const RAIMONDI_BOYD_FULL_LD025: [RaimondiBoydRow; 7] = [
    rb(0.9, 16.2, 322.0),
    rb(0.8, 7.57, 153.0),
    rb(0.6, 2.83, 61.1),
    rb(0.4, 1.07, 26.7),
    rb(0.2, 0.261, 8.8),
    rb(0.1, 0.0736, 3.5),
    rb(0.03, 0.0101, 0.922),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::{gauss_kronrod, golden_section_max, integrate};

    #[allow(dead_code)]
    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }
    #[test]
    fn sommerfeld_integrals_match_quadrature() {
        for &eps in &[0.1, 0.5, 0.9] {
            for &t in &[0.3, PI, 4.0, 2.0 * PI - 0.1, 2.0 * PI] {
                let (j1, j2, j3) = sommerfeld_integrals(t, eps);
                for (n, j) in [(1, j1), (2, j2), (3, j3)] {
                    let qd = integrate(|x| (1.0 + eps * x.cos()).powi(-n), 0.0, t);
                    assert!(rel(j, qd) < 1e-12, "eps={eps} t={t} n={n}: {j} vs {qd}");
                }
            }
        }
    }

    /// Film-force components from the pressure by quadrature (per unit length).
    fn loads_by_quadrature<F: Fn(f64) -> f64>(p: F, r: f64, t_end: f64) -> (f64, f64) {
        let wr = -r * integrate(|t| p(t) * t.cos(), 0.0, t_end);
        let wt = r * integrate(|t| p(t) * t.sin(), 0.0, t_end);
        (wr, wt)
    }

    #[test]
    fn long_journal_closed_forms_match_quadrature() {
        let (mu, om, r, c) = (0.03, 150.0, 0.025, 25e-6);
        for &eps in &[0.2, 0.5, 0.8, 0.95] {
            for bc in [LongBearingBc::FullSommerfeld, LongBearingBc::HalfSommerfeld, LongBearingBc::Reynolds] {
                let sol = long_journal(bc, eps, mu, om, r, c);
                let (wr, wt) =
                    loads_by_quadrature(|t| long_journal_pressure(bc, t, eps, mu, om, r, c), r, sol.theta_end);
                let scale = sol.load;
                assert!((wr - sol.w_r).abs() < 1e-10 * scale, "{bc:?} eps={eps}: w_r {wr} vs {}", sol.w_r);
                assert!((wt - sol.w_t).abs() < 1e-10 * scale, "{bc:?} eps={eps}: w_t {wt} vs {}", sol.w_t);
                // Peak pressure by independent maximisation.
                let (_, pm) = golden_section_max(|t| long_journal_pressure(bc, t, eps, mu, om, r, c), 0.0, PI, 1e-12);
                assert!(rel(pm, sol.p_max) < 1e-10, "{bc:?}: p_max {pm} vs {}", sol.p_max);
            }
            // Textbook closed forms for S and phi.
            let s = 1.0 - eps * eps;
            let full = long_journal(LongBearingBc::FullSommerfeld, eps, mu, om, r, c);
            let s_full = (2.0 + eps * eps) * s.sqrt() / (12.0 * PI * PI * eps);
            assert!(rel(full.sommerfeld, s_full) < 1e-13);
            assert!((full.attitude_angle - 0.5 * PI).abs() < 1e-15);
            let half = long_journal(LongBearingBc::HalfSommerfeld, eps, mu, om, r, c);
            let q = (PI * PI * s + 4.0 * eps * eps).sqrt();
            assert!(rel(half.sommerfeld, (2.0 + eps * eps) * s / (6.0 * PI * eps * q)) < 1e-13);
            assert!(rel(half.attitude_angle.tan(), PI * s.sqrt() / (2.0 * eps)) < 1e-12);
            // Full-Sommerfeld pressure equals the Sommerfeld-integral form with H_m.
            let hm = 2.0 * s / (2.0 + eps * eps);
            let kk = 6.0 * mu * om * r * r / (c * c);
            for &t in &[0.5, 2.0, 3.5, 5.5] {
                let (_, j2, j3) = sommerfeld_integrals(t, eps);
                let pj = kk * (j2 - hm * j3);
                assert!(
                    (pj - long_journal_pressure(LongBearingBc::FullSommerfeld, t, eps, mu, om, r, c)).abs()
                        < 1e-10 * kk
                );
            }
        }
    }

    #[test]
    fn swift_stieber_rupture_independent_check() {
        // Rupture angle by Brent on the quadrature (not the closed-form J's).
        for &eps in &[0.3, 0.6, 0.9] {
            let g = |tc: f64| {
                let hc = 1.0 + eps * tc.cos();
                gauss_kronrod(
                    |t| {
                        let h = 1.0 + eps * t.cos();
                        1.0 / (h * h) - hc / (h * h * h)
                    },
                    0.0,
                    tc,
                    1e-300,
                    1e-14,
                )
                .0
            };
            let tc_q = brent(g, PI, 2.0 * PI, 1e-13).unwrap();
            let tc = swift_stieber_rupture_angle(eps);
            assert!((tc - tc_q).abs() < 1e-10, "eps={eps}: {tc} vs {tc_q}");
            // The Reynolds film extends past the minimum gap, and the pressure
            // there is at least the half-Sommerfeld one would give: S_rey < S_half.
            let rey = long_journal(LongBearingBc::Reynolds, eps, 1.0, 1.0, 1.0, 1e-3);
            let half = long_journal(LongBearingBc::HalfSommerfeld, eps, 1.0, 1.0, 1.0, 1e-3);
            assert!(rey.theta_end > PI && rey.sommerfeld < half.sommerfeld && rey.attitude_angle < half.attitude_angle);
        }
    }

    #[test]
    fn ocvirk_closed_forms_match_quadrature() {
        let (mu, om, r, c, l) = (0.02, 200.0, 0.02, 20e-6, 0.01);
        for &eps in &[0.2, 0.5, 0.8] {
            let sol = short_journal_ocvirk(eps, mu, om, r, c, l);
            let pz = |t: f64| integrate(|z| ocvirk_pressure(t, z, eps, mu, om, r, c, l), -0.5 * l, 0.5 * l);
            let wr = -r * integrate(|t| pz(t) * t.cos(), 0.0, PI);
            let wt = r * integrate(|t| pz(t) * t.sin(), 0.0, PI);
            assert!(rel(wr, sol.w_r) < 1e-10 && rel(wt, sol.w_t) < 1e-10, "{wr} {wt} vs {sol:?}");
            let s = 1.0 - eps * eps;
            let sld2 = s * s / (PI * eps * (16.0 * eps * eps + PI * PI * s).sqrt());
            assert!(rel(sol.sommerfeld * (l / (2.0 * r)).powi(2), sld2) < 1e-13);
            assert!(rel(sol.attitude_angle.tan(), PI * s.sqrt() / (4.0 * eps)) < 1e-12);
            let (_, pm) = golden_section_max(|t| ocvirk_pressure(t, 0.0, eps, mu, om, r, c, l), 0.0, PI, 1e-12);
            assert!(rel(pm, sol.p_max) < 1e-10);
        }
        // eps = 0.5 in numbers: S (L/D)^2 = 0.106 05, phi = 53.68 deg.
        let sol = short_journal_ocvirk(0.5, 1.0, 1.0, 1.0, 1e-3, 2.0);
        assert!((sol.sommerfeld - 0.10605).abs() < 5e-5, "{}", sol.sommerfeld);
        assert!((sol.attitude_angle.to_degrees() - 53.68).abs() < 0.01);
    }

    #[test]
    fn sommerfeld_inversion_round_trip() {
        for &eps in &[0.1, 0.5, 0.9] {
            let s = long_journal(LongBearingBc::Reynolds, eps, 0.01, 100.0, 0.02, 2e-5).sommerfeld;
            let e = eccentricity_for_sommerfeld(
                |e| long_journal(LongBearingBc::Reynolds, e, 0.01, 100.0, 0.02, 2e-5).sommerfeld,
                s,
            )
            .unwrap();
            assert!((e - eps).abs() < 1e-10);
        }
        // Dimensional helper agrees with the struct's S.
        let (mu, om, r, c, l) = (0.01, 100.0, 0.02, 2e-5, 0.01);
        let sol = short_journal_ocvirk(0.6, mu, om, r, c, l);
        let s = sommerfeld_number(mu, om / (2.0 * PI), sol.load, l, r, c);
        assert!(rel(s, sol.sommerfeld) < 1e-14);
    }

    #[test]
    fn raimondi_boyd_tables_are_plausible() {
        // Finite bearings carry less load than either the long (Reynolds) or the
        // short (Ocvirk) theory at the same eps, so S_RB > max(S_long, S_short),
        // and S falls monotonically with eps. Short-bearing theory is close at L/D = 1/4.
        for (ld, table) in
            [(1.0, &RAIMONDI_BOYD_FULL_LD1), (0.5, &RAIMONDI_BOYD_FULL_LD05), (0.25, &RAIMONDI_BOYD_FULL_LD025)]
        {
            let mut last = f64::INFINITY;
            for row in table.iter() {
                let eps = row.eps();
                let s_long = long_journal(LongBearingBc::Reynolds, eps, 1.0, 1.0, 1.0, 1e-3).sommerfeld;
                let s_short = short_journal_ocvirk(eps, 1.0, 1.0, 1.0, 1e-3, 2.0 * ld).sommerfeld;
                assert!(
                    row.sommerfeld > s_long && row.sommerfeld > s_short,
                    "L/D={ld} eps={eps}: {} vs long {s_long}, short {s_short}",
                    row.sommerfeld
                );
                assert!(row.sommerfeld < last);
                last = row.sommerfeld;
                if ld == 0.25 {
                    assert!(
                        rel(s_short, row.sommerfeld) < 0.6,
                        "L/D=1/4 eps={eps}: Ocvirk {s_short} vs RB {}",
                        row.sommerfeld
                    );
                }
            }
        }
    }
}
