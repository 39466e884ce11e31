//! 6. Mass-conserving (JFO) cavitation.

use crate::journal::{sommerfeld_from_load_per_length, sommerfeld_integrals, swift_stieber_rupture_angle};
use crate::numerics::brent;
use std::f64::consts::PI;

/// Parameters of the 1-D pocketed pad (three constant-gap segments).
///
/// Absolute pressures. Lower surface slides at `u` in +x; upper (pad) surface
/// stationary. Segment gaps: `h_land_in` on `[0, x_a]`, `h_pocket` on
/// `[x_a, x_b]`, `h_land_out` on `[x_b, length]`.
#[derive(Clone, Copy, Debug)]
pub struct PocketedPadParams {
    pub length: f64,
    pub x_a: f64,
    pub x_b: f64,
    pub h_land_in: f64,
    pub h_pocket: f64,
    pub h_land_out: f64,
    pub u: f64,
    pub mu: f64,
    pub p_cav: f64,
    pub p_inlet: f64,
    pub p_outlet: f64,
}

impl PocketedPadParams {
    /// The benchmark of Almqvist et al. (J. Tribol. 136, 2014, 011706) as
    /// specified in VALIDATION.md: L = 20 mm, pocket 2-5 mm deep 10 um, lands
    /// 1 um, U = 1 m/s, mu = 0.01 Pa s, p_cav = 50 kPa, p(0) = p(L) = 100 kPa,
    /// film fraction 1 at the inlet.
    pub fn almqvist() -> Self {
        Self {
            length: 20e-3,
            x_a: 2e-3,
            x_b: 5e-3,
            h_land_in: 1e-6,
            h_pocket: 10e-6,
            h_land_out: 1e-6,
            u: 1.0,
            mu: 0.01,
            p_cav: 50e3,
            p_inlet: 100e3,
            p_outlet: 100e3,
        }
    }
    pub fn gap(&self, x: f64) -> f64 {
        if x < self.x_a {
            self.h_land_in
        } else if x < self.x_b {
            self.h_pocket
        } else {
            self.h_land_out
        }
    }
}

/// Which film regime the exact solution is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PadRegime {
    /// No cavitation: p >= p_cav everywhere.
    FullFilm,
    /// Rupture at the diverging step x_a, cavitated (constant film fraction)
    /// on [x_a, x_r], reformation at x_r inside the pocket, full film after.
    CavitatedPocket,
}

/// Exact incompressible JFO (Elrod-Adams) solution of the pocketed pad.
///
/// Derivation. In a full-film segment of constant gap, `d/dx(h^3 p') = 0`
/// (the Couette term `U/2 dh/dx` vanishes), so p is LINEAR with
/// `q = U h/2 - h^3 p'/(12 mu)` the same in every segment (steady 1-D flow,
/// flux continuity at the steps). In a cavitated zone `p = p_cav`, the flux is
/// the Couette flux of the partial film, `q = U h theta/2`, so theta is
/// constant on a constant-gap segment.
///
/// 1. Full film everywhere: `q = (U/2) sum(l_i/h_i^2)/sum(l_i/h_i^3)` (the
///    sum of the linear pressure drops vanishes when p_inlet = p_outlet; in
///    general `sum 12 mu l_i (U h_i/2 - q)/h_i^3 = p_out - p_in`). Accepted if
///    the pressures at the steps are >= p_cav. For the Almqvist data this
///    gives p(x_a) = -90 kPa (absolute) < p_cav: rejected.
/// 2. Rupture cannot occur inside a constant-gap segment (p falling towards
///    p_cav there needs `q > U h/2`, i.e. theta > 1 downstream), so it is at
///    the diverging step `x_a` with `p(x_a) = p_cav`. Inlet land:
///    `q = U h1/2 + h1^3 (p_in - p_cav)/(12 mu x_a)`; pocket film fraction
///    `theta_c = 2 q/(U h2)`; outlet land carries the same q, so
///    `p(x_b) = p_out + 12 mu (L - x_b)(q - U h3/2)/h3^3`; inside the pocket
///    the full film downstream of the reformation point rises with slope
///    `G2 = 12 mu (U h2/2 - q)/h2^3` (flux continuity across the reformation
///    front, `U h2/2 - h2^3 p'/(12 mu) = U h2 theta_c/2`), so
///    `x_r = x_b - (p(x_b) - p_cav)/G2`. Accepted if `x_a < x_r < x_b` and
///    `0 <= theta_c <= 1`.
///
/// Almqvist numbers: q = 5.00208e-7 m^2/s, theta_c = 0.1000417,
/// x_r = 4.2129 mm, p_max = 475 kPa (= 100 + 50 x 15/2 kPa, exact) at
/// x = 5 mm, rupture at x = 2 mm. [`Self::verify`] checks every condition.
#[derive(Clone, Copy, Debug)]
pub struct PocketedPadJfo {
    pub params: PocketedPadParams,
    pub regime: PadRegime,
    /// Volume flux per unit width (the same everywhere), m^2/s.
    pub flux: f64,
    /// Rupture position (x_a in the cavitated regime; NaN if full film), m.
    pub x_rupture: f64,
    /// Reformation position (NaN if full film), m.
    pub x_reformation: f64,
    /// Film fraction in the cavitated zone (1 if full film).
    pub theta_cav: f64,
    /// Pressure at the diverging step x_a, Pa (absolute).
    pub p_a: f64,
    /// Pressure at the converging step x_b, Pa (absolute).
    pub p_b: f64,
}

impl PocketedPadJfo {
    pub fn solve(pp: PocketedPadParams) -> Result<Self, String> {
        let (l1, l2, l3) = (pp.x_a, pp.x_b - pp.x_a, pp.length - pp.x_b);
        let (h1, h2, h3) = (pp.h_land_in, pp.h_pocket, pp.h_land_out);
        let (u, mu) = (pp.u, pp.mu);
        // Regime 1: full film.
        let s2 = l1 / (h1 * h1) + l2 / (h2 * h2) + l3 / (h3 * h3);
        let s3 = l1 / h1.powi(3) + l2 / h2.powi(3) + l3 / h3.powi(3);
        // sum 12 mu l_i (U/(2 h_i^2) - q/h_i^3) = p_out - p_in
        let q_ff = (12.0 * mu * 0.5 * u * s2 - (pp.p_outlet - pp.p_inlet)) / (12.0 * mu * s3);
        let g = |h: f64, q: f64| 12.0 * mu * (0.5 * u * h - q) / h.powi(3);
        let pa_ff = pp.p_inlet + g(h1, q_ff) * l1;
        let pb_ff = pa_ff + g(h2, q_ff) * l2;
        if pa_ff >= pp.p_cav && pb_ff >= pp.p_cav && pp.p_inlet >= pp.p_cav && pp.p_outlet >= pp.p_cav {
            return Ok(Self {
                params: pp,
                regime: PadRegime::FullFilm,
                flux: q_ff,
                x_rupture: f64::NAN,
                x_reformation: f64::NAN,
                theta_cav: 1.0,
                p_a: pa_ff,
                p_b: pb_ff,
            });
        }
        // Regime 2: rupture at x_a, reformation inside the pocket.
        let q = 0.5 * u * h1 + h1.powi(3) * (pp.p_inlet - pp.p_cav) / (12.0 * mu * l1);
        let theta_c = 2.0 * q / (u * h2);
        let p_b = pp.p_outlet - g(h3, q) * l3;
        let g2 = g(h2, q);
        if !(theta_c > 0.0 && theta_c < 1.0 && g2 > 0.0 && p_b > pp.p_cav) {
            return Err(format!("pocketed pad: regime not covered (theta_c = {theta_c}, G2 = {g2}, p_b = {p_b})"));
        }
        let x_r = pp.x_b - (p_b - pp.p_cav) / g2;
        if !(x_r > pp.x_a && x_r < pp.x_b) {
            return Err(format!("pocketed pad: reformation point {x_r} outside the pocket"));
        }
        Ok(Self {
            params: pp,
            regime: PadRegime::CavitatedPocket,
            flux: q,
            x_rupture: pp.x_a,
            x_reformation: x_r,
            theta_cav: theta_c,
            p_a: pp.p_cav,
            p_b,
        })
    }

    /// The Almqvist et al. benchmark ([`PocketedPadParams::almqvist`]).
    pub fn almqvist() -> Self {
        Self::solve(PocketedPadParams::almqvist()).expect("Almqvist pad is in the cavitated-pocket regime")
    }

    /// Pressure p(x), Pa (absolute). Piecewise linear.
    pub fn pressure(&self, x: f64) -> f64 {
        let pp = &self.params;
        if x <= pp.x_a {
            pp.p_inlet + (self.p_a - pp.p_inlet) * x / pp.x_a
        } else if x <= pp.x_b {
            match self.regime {
                PadRegime::FullFilm => self.p_a + (self.p_b - self.p_a) * (x - pp.x_a) / (pp.x_b - pp.x_a),
                PadRegime::CavitatedPocket => {
                    if x <= self.x_reformation {
                        pp.p_cav
                    } else {
                        pp.p_cav + (self.p_b - pp.p_cav) * (x - self.x_reformation) / (pp.x_b - self.x_reformation)
                    }
                }
            }
        } else {
            self.p_b + (pp.p_outlet - self.p_b) * (x - pp.x_b) / (pp.length - pp.x_b)
        }
    }

    /// Pressure gradient (one-sided from the right at kinks), Pa/m.
    pub fn dpdx(&self, x: f64) -> f64 {
        let pp = &self.params;
        if x < pp.x_a {
            (self.p_a - pp.p_inlet) / pp.x_a
        } else if x < pp.x_b {
            match self.regime {
                PadRegime::FullFilm => (self.p_b - self.p_a) / (pp.x_b - pp.x_a),
                PadRegime::CavitatedPocket => {
                    if x < self.x_reformation {
                        0.0
                    } else {
                        (self.p_b - pp.p_cav) / (pp.x_b - self.x_reformation)
                    }
                }
            }
        } else {
            (pp.p_outlet - self.p_b) / (pp.length - pp.x_b)
        }
    }

    /// Film fraction theta(x) (1 in full film).
    pub fn film_fraction(&self, x: f64) -> f64 {
        match self.regime {
            PadRegime::CavitatedPocket if x >= self.x_rupture && x < self.x_reformation => self.theta_cav,
            _ => 1.0,
        }
    }

    /// Peak pressure, Pa (absolute), and its position, m.
    pub fn p_max(&self) -> (f64, f64) {
        let pp = &self.params;
        let cands = [(pp.p_inlet, 0.0), (self.p_a, pp.x_a), (self.p_b, pp.x_b), (pp.p_outlet, pp.length)];
        cands.iter().copied().fold((f64::NEG_INFINITY, 0.0), |a, c| if c.0 > a.0 { c } else { a })
    }

    /// Load per unit width carried above the cavitation pressure,
    /// `int (p - p_cav) dx`, N/m (trapezoidal = exact for piecewise-linear p).
    pub fn load_above_pcav(&self) -> f64 {
        let pp = &self.params;
        let mut xs = vec![0.0, pp.x_a, pp.x_b, pp.length];
        if self.regime == PadRegime::CavitatedPocket {
            xs.push(self.x_reformation);
        }
        xs.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let mut w = 0.0;
        for s in xs.windows(2) {
            // Evaluate just inside each piece to avoid kink ambiguity.
            let (a, b) = (s[0], s[1]);
            let pa = self.pressure(a + 1e-12 * (b - a));
            let pb = self.pressure(b - 1e-12 * (b - a));
            w += 0.5 * (pa + pb - 2.0 * pp.p_cav) * (b - a);
        }
        w
    }

    /// Check every condition of the JFO problem at `n` sample points plus the
    /// step and front positions: boundary values, flux continuity
    /// (`U h/2 - h^3 p'/(12 mu)` in full film, `U h theta/2` in cavitation,
    /// both equal to `flux`), `p >= p_cav`, `0 <= theta <= 1`, complementarity
    /// `(p - p_cav)(1 - theta) = 0`, and `p' = 0` in the cavitated zone.
    pub fn verify(&self, n: usize) -> Result<(), String> {
        let pp = &self.params;
        let rel = 1e-12;
        let pscale = pp.p_inlet.abs().max(pp.p_outlet.abs()).max(self.p_b.abs());
        if (self.pressure(0.0) - pp.p_inlet).abs() > rel * pscale {
            return Err("inlet pressure".into());
        }
        if (self.pressure(pp.length) - pp.p_outlet).abs() > rel * pscale {
            return Err("outlet pressure".into());
        }
        if self.film_fraction(0.0) != 1.0 {
            return Err("inlet film fraction".into());
        }
        let mut xs: Vec<f64> = (0..=n).map(|i| pp.length * i as f64 / n as f64).collect();
        for x0 in [pp.x_a, pp.x_b, self.x_reformation] {
            if x0.is_finite() {
                xs.extend([x0 * (1.0 - 1e-9), x0, x0 * (1.0 + 1e-9)]);
            }
        }
        for &x in &xs {
            if x > pp.length {
                continue;
            }
            let p = self.pressure(x);
            let th = self.film_fraction(x);
            let h = pp.gap(x);
            if p < pp.p_cav * (1.0 - rel) {
                return Err(format!("p < p_cav at x = {x}: {p}"));
            }
            if !(0.0..=1.0).contains(&th) {
                return Err(format!("theta out of [0,1] at x = {x}: {th}"));
            }
            if ((p - pp.p_cav) * (1.0 - th)).abs() > rel * pscale {
                return Err(format!("complementarity violated at x = {x}"));
            }
            let q = if th < 1.0 {
                if self.dpdx(x) != 0.0 {
                    return Err(format!("pressure gradient in the cavitated zone at x = {x}"));
                }
                0.5 * pp.u * h * th
            } else {
                0.5 * pp.u * h - h.powi(3) * self.dpdx(x) / (12.0 * pp.mu)
            };
            if ((q - self.flux) / self.flux).abs() > 1e-10 {
                return Err(format!("flux {q} != {} at x = {x}", self.flux));
            }
        }
        // Pressure continuity at the steps and the front.
        for x0 in [pp.x_a, pp.x_b, self.x_reformation] {
            if x0.is_finite() {
                let dl = self.pressure(x0 * (1.0 - 1e-12));
                let dr = self.pressure(x0 * (1.0 + 1e-12));
                if (dl - dr).abs() > 1e-6 * pscale {
                    return Err(format!("pressure jump at x = {x0}"));
                }
            }
        }
        Ok(())
    }
}

/// Infinitely long journal bearing, starved, with mass-conserving (JFO)
/// cavitation and a reformation zone.
///
/// Set-up: conventions of section 4 (h = c(1 + eps cos theta), theta from the
/// maximum gap in the rotation direction, journal surface speed U = omega R,
/// bearing stationary). Oil arrives at the maximum gap theta = 0 (for
/// instance from an axial groove at cavitation/ambient pressure) as a partial
/// film with film fraction `theta_in` and `p = p_cav` there; steady state,
/// absolute pressures.
///
/// Derivation. With no side leakage the flux is the same at every angle:
/// `q = U c H_q/2`, `H_q = theta_in (1 + eps)` (Couette flux of the partial
/// film at theta = 0). Zones:
/// - cavitated inlet zone `[0, theta_r)`: `p = p_cav`, film fraction `H_q/H`
///   (rises as the film converges);
/// - full film `[theta_r, theta_c]`: `dp/dtheta = (6 mu U R/c^2)(1/H^2 - H_q/H^3)`
///   (flux q), `p(theta_r) = p_cav` (reformation: flux continuity across the
///   front is exactly this gradient law);
/// - rupture at `theta_c` in the divergent half with `p = dp/dtheta = 0`, i.e.
///   `H(theta_c) = H_q`: `theta_c = 2 pi - acos((H_q - 1)/eps)`;
/// - cavitated outlet zone `(theta_c, 2 pi]`: film fraction `H_q/H`, which
///   returns to `theta_in` at 2 pi (periodic).
/// The reformation angle solves `[J2 - H_q J3]_{theta_r}^{theta_c} = 0`
/// (Sommerfeld integrals, closed form), a unique root in `(0, 2 pi - theta_c)`
/// when `1 - eps < H_q < H(theta_c^SS)` (`theta_c^SS` the Swift-Stieber
/// rupture angle, the flooded limit `theta_r -> 0`); otherwise `Err`.
/// Loads by parts as in [`long_journal`] between theta_r and theta_c
/// (uniform p_cav on the whole circle exerts no net force).
#[derive(Clone, Copy, Debug)]
pub struct StarvedJournalJfo {
    pub eps: f64,
    /// Inlet film fraction at theta = 0.
    pub theta_in: f64,
    pub mu: f64,
    pub omega: f64,
    pub r: f64,
    pub c: f64,
    /// Cavitation (and inlet) pressure, Pa absolute.
    pub p_cav: f64,
    /// Dimensionless flux gap H_q = 2 q/(U c).
    pub h_q: f64,
    /// Reformation angle, rad.
    pub theta_reformation: f64,
    /// Rupture angle, rad.
    pub theta_rupture: f64,
}

impl StarvedJournalJfo {
    pub fn solve(eps: f64, theta_in: f64, mu: f64, omega: f64, r: f64, c: f64, p_cav: f64) -> Result<Self, String> {
        let h_q = theta_in * (1.0 + eps);
        if h_q <= 1.0 - eps {
            return Err("starved journal: film never fills the gap (fully cavitated, zero load)".into());
        }
        let tc_ss = swift_stieber_rupture_angle(eps);
        let h_ss = 1.0 + eps * tc_ss.cos();
        if h_q >= h_ss {
            return Err(format!(
                "starved journal: theta_in = {theta_in} is not starved (flooded above {}), use the Swift-Stieber solution",
                h_ss / (1.0 + eps)
            ));
        }
        let theta_c = 2.0 * PI - ((h_q - 1.0) / eps).acos();
        let (_, j2c, j3c) = sommerfeld_integrals(theta_c, eps);
        let f = |t: f64| {
            let (_, j2, j3) = sommerfeld_integrals(t, eps);
            (j2c - j2) - h_q * (j3c - j3)
        };
        let theta_r = brent(f, 0.0, 2.0 * PI - theta_c, 1e-15)?;
        Ok(Self { eps, theta_in, mu, omega, r, c, p_cav, h_q, theta_reformation: theta_r, theta_rupture: theta_c })
    }
    fn kk(&self) -> f64 {
        6.0 * self.mu * self.omega * self.r * self.r / (self.c * self.c)
    }
    fn hh(&self, t: f64) -> f64 {
        1.0 + self.eps * t.cos()
    }
    /// Pressure (absolute), Pa, theta in [0, 2 pi].
    pub fn pressure(&self, theta: f64) -> f64 {
        if theta <= self.theta_reformation || theta >= self.theta_rupture {
            return self.p_cav;
        }
        let (_, j2r, j3r) = sommerfeld_integrals(self.theta_reformation, self.eps);
        let (_, j2, j3) = sommerfeld_integrals(theta, self.eps);
        self.p_cav + self.kk() * ((j2 - j2r) - self.h_q * (j3 - j3r))
    }
    /// dp/dtheta, Pa/rad.
    pub fn dpdtheta(&self, theta: f64) -> f64 {
        if theta <= self.theta_reformation || theta >= self.theta_rupture {
            return 0.0;
        }
        let h = self.hh(theta);
        self.kk() * (1.0 / (h * h) - self.h_q / h.powi(3))
    }
    /// Film fraction (1 in the full film).
    pub fn film_fraction(&self, theta: f64) -> f64 {
        if theta < self.theta_reformation || theta > self.theta_rupture {
            self.h_q / self.hh(theta)
        } else {
            1.0
        }
    }
    /// Peak pressure (absolute), Pa, and its angle (where H = H_q, 2 pi - theta_c).
    pub fn p_max(&self) -> (f64, f64) {
        let t = 2.0 * PI - self.theta_rupture;
        (self.pressure(t), t)
    }
    /// Volume flux per unit length, q = U c H_q/2, m^2/s.
    pub fn flux(&self) -> f64 {
        0.5 * self.omega * self.r * self.c * self.h_q
    }
    /// Load components and attitude angle (per unit length; conventions of
    /// section 4): (w_r, w_t, load, attitude angle, Sommerfeld number).
    pub fn loads(&self) -> (f64, f64, f64, f64, f64) {
        let (e, hq) = (self.eps, self.h_q);
        let (tr, tc) = (self.theta_reformation, self.theta_rupture);
        let (hr, hc) = (self.hh(tr), self.hh(tc));
        let kr = self.kk() * self.r;
        let w_r = kr * ((1.0 / hc - 1.0 / hr) / e - hq * (1.0 / (hc * hc) - 1.0 / (hr * hr)) / (2.0 * e));
        let (j1c, j2c, j3c) = sommerfeld_integrals(tc, e);
        let (j1r, j2r, j3r) = sommerfeld_integrals(tr, e);
        let w_t = kr / e * (((j1c - j1r) - (j2c - j2r)) - hq * ((j2c - j2r) - (j3c - j3r)));
        let w = w_r.hypot(w_t);
        (w_r, w_t, w, w_t.atan2(w_r), sommerfeld_from_load_per_length(w, self.mu, self.omega, self.r, self.c))
    }
    /// Check flux continuity (finite-difference p' against the flux law),
    /// `p >= p_cav`, `0 <= theta <= 1`, complementarity and the rupture /
    /// reformation conditions at `n` sample angles.
    pub fn verify(&self, n: usize) -> Result<(), String> {
        let u = self.omega * self.r;
        let q0 = self.flux();
        let pscale = self.p_max().0 - self.p_cav;
        for i in 0..=n {
            let t = 2.0 * PI * i as f64 / n as f64;
            let p = self.pressure(t);
            let th = self.film_fraction(t);
            let h = self.c * self.hh(t);
            if p < self.p_cav - 1e-9 * pscale {
                return Err(format!("p < p_cav at {t}"));
            }
            if !(0.0..=1.0 + 1e-15).contains(&th) {
                return Err(format!("film fraction {th} at {t}"));
            }
            if ((p - self.p_cav) * (1.0 - th)).abs() > 1e-9 * pscale {
                return Err(format!("complementarity at {t}"));
            }
            let q = if th < 1.0 {
                0.5 * u * h * th
            } else {
                // Second-order difference of the closed-form pressure (one-sided
                // next to the film ends, where p has kinks), x = R theta.
                let d = 1e-5;
                let pf = |x: f64| self.pressure(x);
                let dp = if t - 2.0 * d < self.theta_reformation {
                    (-3.0 * pf(t) + 4.0 * pf(t + d) - pf(t + 2.0 * d)) / (2.0 * d)
                } else if t + 2.0 * d > self.theta_rupture {
                    (3.0 * pf(t) - 4.0 * pf(t - d) + pf(t - 2.0 * d)) / (2.0 * d)
                } else {
                    (pf(t + d) - pf(t - d)) / (2.0 * d)
                };
                0.5 * u * h - h.powi(3) * dp / (12.0 * self.mu * self.r)
            };
            if ((q - q0) / q0).abs() > 1e-6 {
                return Err(format!("flux {q} != {q0} at {t}"));
            }
        }
        if (self.film_fraction(0.0) - self.theta_in).abs() > 1e-14 {
            return Err("inlet film fraction".into());
        }
        if self.dpdtheta(self.theta_rupture * (1.0 - 1e-12)).abs() > 1e-6 * self.kk() {
            return Err("dp/dtheta != 0 at rupture".into());
        }
        if (self.pressure(self.theta_rupture * (1.0 - 1e-12)) - self.p_cav).abs() > 1e-8 * pscale {
            return Err("p != p_cav at rupture".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::{integrate, solve_tridiagonal};
    use crate::*;

    #[allow(dead_code)]
    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }
    /// Independent 1-D mass-conserving solver (Elrod-Adams finite volumes,
    /// upwind Couette flux, p-theta active set with a direct tridiagonal
    /// solve at each iteration). Nodes 0..=n; `dx[i]`, `h[i]` for the interval
    /// (i, i+1). Node 0: Dirichlet (p0, theta0); node n: Dirichlet p_n.
    /// Returns (p, theta, active-set iterations).
    fn jfo_fv(
        dx: &[f64],
        h: &[f64],
        u: f64,
        mu: f64,
        p_cav: f64,
        p0: f64,
        theta0: f64,
        pn: f64,
    ) -> (Vec<f64>, Vec<f64>, usize) {
        let n = dx.len();
        let k: Vec<f64> = (0..n).map(|i| h[i].powi(3) / (12.0 * mu * dx[i])).collect();
        let cc: Vec<f64> = (0..n).map(|i| 0.5 * u * h[i]).collect();
        let mut full = vec![true; n + 1];
        let mut p = vec![p_cav; n + 1];
        let mut th = vec![1.0; n + 1];
        p[0] = p0;
        th[0] = theta0;
        p[n] = pn;
        for it in 0..500 {
            let m = n - 1;
            let (mut sub, mut diag, mut sup, mut rhs) = (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
            for j in 1..n {
                let r = j - 1;
                let mut cst = 0.0;
                if full[j] {
                    diag[r] = k[j] + k[j - 1];
                    cst += cc[j];
                } else {
                    diag[r] = cc[j];
                    cst += (k[j] + k[j - 1]) * p_cav;
                }
                if j + 1 == n {
                    cst -= k[j] * pn;
                } else if full[j + 1] {
                    sup[r] = -k[j];
                } else {
                    cst -= k[j] * p_cav;
                }
                if j - 1 == 0 {
                    cst -= cc[0] * theta0 + k[0] * p0;
                } else if full[j - 1] {
                    sub[r] = -k[j - 1];
                    cst -= cc[j - 1];
                } else {
                    sub[r] = -cc[j - 1];
                    cst -= k[j - 1] * p_cav;
                }
                rhs[r] = -cst;
            }
            let x = solve_tridiagonal(&sub, &diag, &sup, &rhs).unwrap();
            let mut changed = false;
            for j in 1..n {
                if full[j] {
                    p[j] = x[j - 1];
                    th[j] = 1.0;
                    if p[j] < p_cav {
                        full[j] = false;
                        changed = true;
                    }
                } else {
                    th[j] = x[j - 1];
                    p[j] = p_cav;
                    if th[j] > 1.0 {
                        full[j] = true;
                        changed = true;
                    }
                }
            }
            if !changed {
                return (p, th, it + 1);
            }
        }
        panic!("active set did not settle");
    }

    #[test]
    fn almqvist_pad_exact_solution() {
        let s = PocketedPadJfo::almqvist();
        assert_eq!(s.regime, PadRegime::CavitatedPocket);
        s.verify(20000).unwrap();
        let (pm, xm) = s.p_max();
        assert!((pm - 475e3).abs() < 1e-7 && (xm - 5e-3).abs() < 1e-15, "p_max {pm} at {xm}");
        assert!((s.x_rupture - 2e-3).abs() < 1e-15);
        // x_r = 5 mm - 425 kPa / G2, G2 = 12 mu (U h2/2 - q)/h2^3, q = U h1/2 + h1^3 50 kPa/(12 mu 2 mm).
        let q = 0.5e-6 + 1e-18 * 50e3 / (12.0 * 0.01 * 2e-3);
        let g2 = 12.0 * 0.01 * (0.5e-5 - q) / 1e-15;
        assert!(rel(s.flux, q) < 1e-14);
        assert!(rel(s.x_reformation, 5e-3 - 425e3 / g2) < 1e-13);
        assert!((s.x_reformation - 4.2129e-3).abs() < 1e-7, "x_r = {}", s.x_reformation);
        assert!((s.theta_cav - 0.10004167).abs() < 1e-8, "theta = {}", s.theta_cav);
        // The full-film candidate really is infeasible (p(x_a) below p_cav).
        let pp = PocketedPadParams::almqvist();
        let no_cav = PocketedPadParams { p_cav: -1e9, ..pp };
        let ff = PocketedPadJfo::solve(no_cav).unwrap();
        assert_eq!(ff.regime, PadRegime::FullFilm);
        assert!(ff.p_a < pp.p_cav);
        ff.verify(2000).unwrap();
    }

    #[test]
    fn almqvist_pad_matches_independent_fv_solver() {
        let s = PocketedPadJfo::almqvist();
        let pp = s.params;
        let mut errs = Vec::new();
        for &n in &[400usize, 1600] {
            let dxv = pp.length / n as f64;
            let dx = vec![dxv; n];
            let h: Vec<f64> = (0..n).map(|i| pp.gap((i as f64 + 0.5) * dxv)).collect();
            let (p, th, _) = jfo_fv(&dx, &h, pp.u, pp.mu, pp.p_cav, pp.p_inlet, 1.0, pp.p_outlet);
            // Reformation: first full node after the cavitated run in the pocket.
            let first_cav = th.iter().position(|&t| t < 1.0).unwrap();
            let reform = (first_cav..=n).find(|&i| th[i] >= 1.0).unwrap();
            let x_rup = first_cav as f64 * dxv;
            let x_ref = reform as f64 * dxv;
            assert!((x_rup - s.x_rupture).abs() < 1e-12, "FV rupture at {x_rup}");
            assert!(
                x_ref >= s.x_reformation && x_ref - s.x_reformation <= dxv,
                "FV reformation {x_ref} vs {}",
                s.x_reformation
            );
            let pmax = p.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            assert!(rel(pmax, 475e3) < 1e-9, "FV p_max {pmax}");
            assert!((th[first_cav + 2] - s.theta_cav).abs() < 1e-9);
            let err = (0..=n).map(|i| (p[i] - s.pressure(i as f64 * dxv)).abs()).fold(0.0, f64::max);
            eprintln!("pad FV n={n}: rupture {x_rup:.6e}, reformation {x_ref:.6e} (exact {:.6e}), p_max {pmax:.3}, max |p error| {err:.3e} Pa", s.x_reformation);
            errs.push(err);
        }
        // Piecewise-linear exact pressure: the FV nodal pressures agree to round-off
        // (observed ~1e-5 Pa); only the front position carries an O(dx) error.
        assert!(errs.iter().all(|&e| e < 1e-3), "FV nodal pressure errors {errs:?} Pa");
    }

    #[test]
    fn starved_journal_jfo_solution() {
        let (mu, om, r, c, pc) = (0.02, 300.0, 0.02, 20e-6, 1e5);
        // Starved band: (1 - eps)/(1 + eps) < theta_in < H(theta_c^SS)/(1 + eps).
        for &(eps, th_in) in &[(0.6, 0.28), (0.6, 0.26), (0.8, 0.125), (0.4, 0.47)] {
            let s = StarvedJournalJfo::solve(eps, th_in, mu, om, r, c, pc).unwrap();
            s.verify(4000).unwrap();
            assert!(s.theta_reformation > 0.0 && s.theta_reformation < PI && s.theta_rupture > PI);
            // Loads by quadrature of the pressure.
            let (wr, wt, w, _, _) = s.loads();
            let qr = -r * integrate(|t| (s.pressure(t) - pc) * t.cos(), s.theta_reformation, s.theta_rupture);
            let qt = r * integrate(|t| (s.pressure(t) - pc) * t.sin(), s.theta_reformation, s.theta_rupture);
            assert!((qr - wr).abs() < 1e-10 * w && (qt - wt).abs() < 1e-10 * w, "{qr} {qt} vs {wr} {wt}");
        }
        // Flooded limit: theta_in -> threshold reproduces Swift-Stieber.
        let eps = 0.6;
        let tc = swift_stieber_rupture_angle(eps);
        let thr = (1.0 + eps * tc.cos()) / (1.0 + eps);
        let s = StarvedJournalJfo::solve(eps, thr * (1.0 - 1e-9), mu, om, r, c, pc).unwrap();
        let ss = long_journal(LongBearingBc::Reynolds, eps, mu, om, r, c);
        assert!(s.theta_reformation < 1e-3 && (s.theta_rupture - tc).abs() < 1e-8);
        assert!(rel(s.loads().2, ss.load) < 1e-4);
        assert!(StarvedJournalJfo::solve(eps, thr * 1.01, mu, om, r, c, pc).is_err());
    }

    #[test]
    fn journal_jfo_matches_independent_fv_solver() {
        let (mu, om, r, c, pc) = (0.02, 300.0, 0.02, 20e-6, 1e5);
        let eps = 0.6;
        let grid = |n: usize| -> (Vec<f64>, Vec<f64>) {
            let dt = 2.0 * PI / n as f64;
            (vec![r * dt; n], (0..n).map(|i| c * (1.0 + eps * ((i as f64 + 0.5) * dt).cos())).collect())
        };
        // (a) starved: reformation zone.
        let s = StarvedJournalJfo::solve(eps, 0.28, mu, om, r, c, pc).unwrap();
        let (pmax_exact, _) = s.p_max();
        let mut errs = Vec::new();
        for &n in &[720usize, 2880] {
            let (dx, h) = grid(n);
            let dt = 2.0 * PI / n as f64;
            let (p, th, _) = jfo_fv(&dx, &h, om * r, mu, pc, pc, 0.28, pc);
            let reform = th.iter().position(|&t| t >= 1.0).unwrap() as f64 * dt;
            let rupt = th[..n].iter().rposition(|&t| t >= 1.0).unwrap() as f64 * dt;
            assert!((reform - s.theta_reformation).abs() < 3.0 * dt, "reformation {reform} vs {}", s.theta_reformation);
            assert!((rupt - s.theta_rupture).abs() < 3.0 * dt, "rupture {rupt} vs {}", s.theta_rupture);
            let pmax = p.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            eprintln!("journal FV n={n}: reformation {reform:.5} (exact {:.5}), rupture {rupt:.5} (exact {:.5}), rel p_max error {:.3e}", s.theta_reformation, s.theta_rupture, ((pmax - pmax_exact) / (pmax_exact - pc)).abs());
            errs.push(((pmax - pmax_exact) / (pmax_exact - pc)).abs());
        }
        assert!(errs[1] < 0.02 && errs[1] < errs[0], "p_max errors {errs:?}");
        // (b) flooded inlet (theta = 1 at theta = 0): JFO reproduces Swift-Stieber.
        let ss = long_journal(LongBearingBc::Reynolds, eps, mu, om, r, c);
        let n = 2880;
        let (dx, h) = grid(n);
        let dt = 2.0 * PI / n as f64;
        let (p, th, _) = jfo_fv(&dx, &h, om * r, mu, pc, pc, 1.0, pc);
        let rupt = th[..n].iter().rposition(|&t| t >= 1.0).unwrap() as f64 * dt;
        assert!((rupt - ss.theta_end).abs() < 3.0 * dt, "rupture {rupt} vs {}", ss.theta_end);
        let pmax = p.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - pc;
        assert!(rel(pmax, ss.p_max) < 0.01, "{pmax} vs {}", ss.p_max);
    }
}
