//! 3. Rigid cylinder on a plane, fully flooded, Reynolds exit condition.

use crate::numerics::brent;
use std::f64::consts::PI;

/// Rigid cylinder (radius R) on a plane, parabolic gap `h = h0 + x^2/(2R)`,
/// isoviscous, Reynolds exit condition (`p = dp/dx = 0` at the rupture point
/// `x_c`), `p = 0` at the inlet (far upstream, or at `x = -x_in`).
///
/// Speeds: the pressure depends only on the mean surface speed
/// `u_mean = (u_lower + u_upper)/2`, positive in `+x` (the entrainment
/// direction, so the inlet is at `x < 0`). VALIDATION.md's classical
/// `W/L = 4.896 mu u_mean R/h0` uses this mean speed: with only one surface
/// moving at `U`, `u_mean = U/2` and `W/L = 2.448 mu U R/h0`.
///
/// Derivation (Martin 1916; HSJ). `dp/dx = 12 mu u_mean (h - h_c)/h^3`,
/// `h_c = h(x_c)` (the Reynolds condition makes the peak-film thickness equal
/// the exit film). Substituting `x = a tan(g)`, `a = sqrt(2 R h0)`,
/// `h = h0 sec^2 g`, `dx = a sec^2 g dg`:
/// `dp/dg = C (cos^2 g - cos^4 g / cos^2 g_c)`, `C = 12 mu u_mean a / h0^2`,
/// so with `A(g) = g/2 + sin 2g/4` and `B(g) = 3g/8 + sin 2g/4 + sin 4g/32`
/// (antiderivatives of `cos^2`, `cos^4`):
///
/// `p(g) = C [ A(g) - A(g_in) - (B(g) - B(g_in)) / cos^2 g_c ]`,
///
/// `g_in = -pi/2` for the flooded case (`x_in -> inf`), `g_in = -atan(x_in/a)`
/// otherwise. The exit condition `p(g_c) = 0` is the transcendental equation
/// `F(g_c) = [A(g_c) - A(g_in)] cos^2 g_c - [B(g_c) - B(g_in)] = 0`, with
/// `F(0) > 0`, `F(pi/2) < 0` and `F' = -sin(2 g_c)[A(g_c) - A(g_in)] < 0`: a
/// unique root, found by Brent. Flooded: `g_c = 0.443554`,
/// `x_c/a = tan g_c = 0.47513` (the classical rounded 0.475).
///
/// Load by parts (`p = 0` at both ends, `x p -> 0` upstream):
/// `W/L = -int x p' dx = -(24 mu u_mean R/h0) I`,
/// `I = (sin^2 g_c - sin^2 g_in)/2 - (cos^4 g_in - cos^4 g_c)/(4 cos^2 g_c)`;
/// flooded: `I = -cos^2 g_c/4`, `W/L = 6 cos^2(g_c) mu u_mean R/h0 = 4.8950 mu u_mean R/h0`
/// (the classical 4.896 is the same result rounded from Martin's
/// three-figure root; the difference, 0.02 %, is below the precision of
/// those figures. A test re-derives x_c and W by quadrature in x alone).
/// Peak pressure where `h = h_c` on the inlet side, `g = -g_c`.
#[derive(Clone, Copy, Debug)]
pub struct CylinderPlane {
    pub mu: f64,
    /// Mean surface speed (u_lower + u_upper)/2, m/s.
    pub u_mean: f64,
    pub radius: f64,
    /// Minimum gap (at x = 0), m.
    pub h0: f64,
    /// Inlet angle g_in (-pi/2 when flooded from infinity).
    pub gamma_in: f64,
    /// Rupture angle g_c (x_c = a tan g_c).
    pub gamma_c: f64,
}

fn cyl_a(g: f64) -> f64 {
    0.5 * g + 0.25 * (2.0 * g).sin()
}
fn cyl_b(g: f64) -> f64 {
    0.375 * g + 0.25 * (2.0 * g).sin() + (4.0 * g).sin() / 32.0
}

impl CylinderPlane {
    fn solve(mu: f64, u_lower: f64, u_upper: f64, radius: f64, h0: f64, gamma_in: f64) -> Self {
        let f = |gc: f64| {
            let c2 = gc.cos().powi(2);
            (cyl_a(gc) - cyl_a(gamma_in)) * c2 - (cyl_b(gc) - cyl_b(gamma_in))
        };
        let gamma_c = brent(f, 1e-12, 0.5 * PI - 1e-12, 1e-15).expect("cylinder rupture root");
        Self { mu, u_mean: 0.5 * (u_lower + u_upper), radius, h0, gamma_in, gamma_c }
    }
    /// Fully flooded (inlet at x -> -inf).
    pub fn flooded(mu: f64, u_lower: f64, u_upper: f64, radius: f64, h0: f64) -> Self {
        Self::solve(mu, u_lower, u_upper, radius, h0, -0.5 * PI)
    }
    /// Inlet at x = -x_in (x_in > 0) with p = 0 there.
    pub fn finite_inlet(mu: f64, u_lower: f64, u_upper: f64, radius: f64, h0: f64, x_in: f64) -> Self {
        assert!(x_in > 0.0);
        let a = (2.0 * radius * h0).sqrt();
        Self::solve(mu, u_lower, u_upper, radius, h0, -(x_in / a).atan())
    }
    /// Length scale a = sqrt(2 R h0), m.
    pub fn a(&self) -> f64 {
        (2.0 * self.radius * self.h0).sqrt()
    }
    pub fn gap(&self, x: f64) -> f64 {
        self.h0 + x * x / (2.0 * self.radius)
    }
    /// Rupture (exit) position x_c, m.
    pub fn x_rupture(&self) -> f64 {
        self.a() * self.gamma_c.tan()
    }
    /// Inlet position (-inf when flooded), m.
    pub fn x_inlet(&self) -> f64 {
        if self.gamma_in <= -0.5 * PI {
            f64::NEG_INFINITY
        } else {
            self.a() * self.gamma_in.tan()
        }
    }
    /// Film thickness at rupture h_c = h0 sec^2 g_c, m.
    pub fn h_rupture(&self) -> f64 {
        self.h0 / self.gamma_c.cos().powi(2)
    }
    /// Volume flux per unit length q = u_mean h_c, m^2/s.
    pub fn flow_rate(&self) -> f64 {
        self.u_mean * self.h_rupture()
    }
    fn c_scale(&self) -> f64 {
        12.0 * self.mu * self.u_mean * self.a() / (self.h0 * self.h0)
    }
    fn p_of_gamma(&self, g: f64) -> f64 {
        let c2 = self.gamma_c.cos().powi(2);
        self.c_scale() * ((cyl_a(g) - cyl_a(self.gamma_in)) - (cyl_b(g) - cyl_b(self.gamma_in)) / c2)
    }
    /// Pressure p(x), Pa (zero upstream of the inlet and downstream of x_c).
    pub fn pressure(&self, x: f64) -> f64 {
        let g = (x / self.a()).atan();
        if g <= self.gamma_in || g >= self.gamma_c {
            0.0
        } else {
            self.p_of_gamma(g)
        }
    }
    /// Pressure gradient dp/dx = 12 mu u_mean (h - h_c)/h^3 inside the film, Pa/m.
    pub fn dpdx(&self, x: f64) -> f64 {
        let g = (x / self.a()).atan();
        if g <= self.gamma_in || g >= self.gamma_c {
            return 0.0;
        }
        let h = self.gap(x);
        12.0 * self.mu * self.u_mean * (h - self.h_rupture()) / (h * h * h)
    }
    /// Load per unit length W/L, N/m.
    pub fn load_per_length(&self) -> f64 {
        let (gi, gc) = (self.gamma_in, self.gamma_c);
        let c2 = gc.cos().powi(2);
        let i = if gi <= -0.5 * PI {
            -0.25 * c2
        } else {
            0.5 * (gc.sin().powi(2) - gi.sin().powi(2)) - (gi.cos().powi(4) - gc.cos().powi(4)) / (4.0 * c2)
        };
        -24.0 * self.mu * self.u_mean * self.radius / self.h0 * i
    }
    /// Load coefficient W h0 / (L mu u_mean R) (4.896 when flooded).
    pub fn load_coefficient(&self) -> f64 {
        self.load_per_length() * self.h0 / (self.mu * self.u_mean * self.radius)
    }
    /// Peak pressure (at x = -a tan g_c, where h = h_c), Pa.
    pub fn p_max(&self) -> f64 {
        self.p_of_gamma(-self.gamma_c)
    }
    /// Position of the peak pressure, m.
    pub fn x_pmax(&self) -> f64 {
        -self.x_rupture()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::{gauss_kronrod, golden_section_max, integrate};

    #[allow(dead_code)]
    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }
    #[test]
    fn cylinder_classical_numbers() {
        let c = CylinderPlane::flooded(0.05, 2.0, 0.0, 0.01, 1e-6);
        assert!((c.gamma_c.tan() - 0.475).abs() < 1e-3, "x_c/a = {}", c.gamma_c.tan());
        // The classical (rounded) 4.896; the precise root gives 4.8950 (x_c/a = 0.47513).
        assert!((c.load_coefficient() - 4.896).abs() < 2e-3, "{}", c.load_coefficient());
        assert!((c.load_coefficient() - 4.89497).abs() < 1e-5, "{}", c.load_coefficient());
        assert!((c.gamma_c.tan() - 0.47513).abs() < 1e-5);
        // u_mean convention: one surface at U -> W/L = 2.448 mu U R/h0.
        assert!(rel(c.load_per_length(), c.load_coefficient() * 0.05 * 1.0 * 0.01 / 1e-6) < 1e-14);
        let wl = c.load_per_length() * 1e-6 / (0.05 * 2.0 * 0.01);
        assert!((wl - 2.448).abs() < 1e-3);
    }

    #[test]
    fn cylinder_rupture_by_independent_quadrature() {
        // Solve for h_c directly in x: p(x_c) = int_{-X}^{x_c} 12 mu u (h - h_c)/h^3 dx = 0 with
        // h(x_c) = h_c, the inlet truncated at X = 1e4 a (tail ~ X^-3), by Gauss-Kronrod + Brent;
        // then W = int p dx by nested quadrature. No use of the tan substitution.
        let (mu, um, rr, h0): (f64, f64, f64, f64) = (1.0, 1.0, 1.0, 1.0);
        let a = (2.0 * rr * h0).sqrt();
        let gap = |x: f64| h0 + x * x / (2.0 * rr);
        let dp = |x: f64, hc: f64| {
            let h = gap(x);
            12.0 * mu * um * (h - hc) / (h * h * h)
        };
        let big = 1e4 * a;
        let p_exit = |xc: f64| {
            let hc = gap(xc);
            gauss_kronrod(|x| dp(x, hc), -big, -a, 1e-300, 1e-14).0
                + gauss_kronrod(|x| dp(x, hc), -a, xc, 1e-300, 1e-14).0
        };
        let xc = brent(p_exit, 0.3 * a, 0.6 * a, 1e-14).unwrap();
        let c = CylinderPlane::flooded(mu, 2.0 * um, 0.0, rr, h0);
        assert!(rel(xc, c.x_rupture()) < 1e-9, "x_c {xc} vs {}", c.x_rupture());
        // Load by parts with quadrature only: W = -int x p' dx.
        let hc = gap(xc);
        let w = -(gauss_kronrod(|x| x * dp(x, hc), -big, -a, 1e-300, 1e-14).0
            + gauss_kronrod(|x| x * dp(x, hc), -a, xc, 1e-300, 1e-14).0);
        assert!(rel(w, c.load_per_length()) < 1e-6, "W {w} vs {}", c.load_per_length());
    }

    #[test]
    fn cylinder_pressure_satisfies_reynolds_and_integrates_to_load() {
        let (mu, ul, uu, rr, h0) = (0.02, 1.5, 0.5, 0.02, 2e-6);
        for c in [CylinderPlane::flooded(mu, ul, uu, rr, h0), CylinderPlane::finite_inlet(mu, ul, uu, rr, h0, 1e-3)] {
            let a = c.a();
            let xc = c.x_rupture();
            let xi = if c.x_inlet().is_finite() { c.x_inlet() } else { -4000.0 * a };
            // Load by quadrature (in gamma to handle the infinite inlet: dx = a sec^2 g dg).
            let gi = c.gamma_in;
            let w = integrate(|g| c.pressure(a * g.tan()) * a / g.cos().powi(2), gi, c.gamma_c);
            assert!(rel(w, c.load_per_length()) < 1e-10, "{w} vs {}", c.load_per_length());
            // Exit conditions.
            assert!(c.pressure(xc * (1.0 - 1e-9)).abs() < 1e-6 * c.p_max());
            let d = 1e-6 * a;
            let dp = (c.pressure(xc - d) - c.pressure(xc - 3.0 * d)) / (2.0 * d);
            assert!(dp.abs() * a < 1e-4 * c.p_max(), "p'(x_c) = {dp}");
            if c.x_inlet().is_finite() {
                assert!(c.pressure(xi * (1.0 - 1e-12)).abs() < 1e-9 * c.p_max());
            }
            // Reynolds: p' (finite differences of the closed-form p) equals the
            // flux law 12 mu u_mean (h - h_c)/h^3, i.e. q = u_mean h_c everywhere.
            let x0 = xi.max(-3.0 * a);
            for i in 1..20 {
                let x = x0 + (xc - x0) * i as f64 / 20.0;
                let d = 1e-6 * a;
                let dp = (c.pressure(x + d) - c.pressure(x - d)) / (2.0 * d);
                assert!((dp - c.dpdx(x)).abs() < 1e-7 * c.p_max() / a, "p' {dp} vs {}", c.dpdx(x));
                let h = c.gap(x);
                let q = c.u_mean * h - h.powi(3) * c.dpdx(x) / (12.0 * mu);
                assert!(rel(q, c.flow_rate()) < 1e-12, "q {q} vs {}", c.flow_rate());
            }
            // Peak position and value by independent maximisation.
            let (xm, pm) = golden_section_max(|x| c.pressure(x), -2.0 * a, 0.0, 1e-13);
            assert!(rel(pm, c.p_max()) < 1e-12 && (xm - c.x_pmax()).abs() < 1e-5 * a);
        }
        // Finite inlet converges to the flooded solution.
        let f = CylinderPlane::flooded(mu, ul, uu, rr, h0);
        let big = CylinderPlane::finite_inlet(mu, ul, uu, rr, h0, 1000.0 * f.a());
        assert!(rel(big.load_per_length(), f.load_per_length()) < 1e-5);
        let small = CylinderPlane::finite_inlet(mu, ul, uu, rr, h0, 2.0 * f.a());
        assert!(small.load_per_length() < f.load_per_length() && small.x_rupture() < f.x_rupture());
    }
}
