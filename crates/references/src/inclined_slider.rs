//! 1. Infinitely wide fixed-incline slider.

/// Infinitely wide plane inclined slider (HSJ ch. 8, "fixed-incline slider").
///
/// Geometry: `0 <= x <= length`, gap `h(x) = h0 (K - (K-1) x/L)`: inlet gap
/// `K h0` at `x = 0`, outlet gap `h0` at `x = L`. Lower surface moves at `U`
/// in `+x` (into the converging gap), upper surface stationary, viscosity
/// `mu`, `p = 0` at both ends.
///
/// Derivation. Integrating Reynolds once: `dp/dx = 6 mu U (h - h_m)/h^3`
/// with `h_m = 2 q/U` the film thickness at the pressure peak. With
/// `H = h/h0`, `X = x/L`, `P = p h0^2/(mu U L)` and `dX = -dH/(K-1)`:
/// `P(H) = 6/(K-1) [ (1/H - 1/K) - H_m/2 (1/H^2 - 1/K^2) ]`; `P(1) = 0` gives
/// `H_m = 2K/(K+1)` and the factorised form
///
/// `P = 6 (K - H)(H - 1) / ((K^2 - 1) H^2)`.
///
/// - peak at `H = H_m`, i.e. `x_max/L = K/(K+1)`,
///   `p_max = (mu U L/h0^2) 3 (K-1) / (2 K (K+1))`;
/// - load `W = int p dx = (mu U L^2/h0^2) 6/(K-1)^2 [ln K - 2 (K-1)/(K+1)]`
///   (from `int_1^K (K-H)(H-1)/H^2 dH = (K+1) ln K - 2 (K-1)`);
/// - flux `q = U h_m/2 = U h0 K/(K+1)`;
/// - friction (x-force per unit width on each surface, sign = x direction):
///   with `int mu U/h dx = mu U L ln K/((K-1) h0)` and, by parts,
///   `int (h/2) dp/dx dx = -(h'/2) W = (K-1) h0 W/(2L)`:
///   `F_moving = -mu U L ln K/((K-1) h0) - (K-1) h0 W/(2L)` (< 0, resists the runner),
///   `F_stationary = +mu U L ln K/((K-1) h0) - (K-1) h0 W/(2L)` (> 0, drags the pad along).
///   Their sum equals `int p h' dx = -(K-1) h0 W/L`, balancing the x-component
///   of the pressure force on the inclined pad, `+(K-1) h0 W/L`
///   ([`Self::pressure_force_x_on_stationary`]).
///
/// Known numbers (HSJ ch. 8): the load coefficient `W h0^2/(mu U L^2)` is
/// maximal, 0.1602, at `K = 2.19` (the text's "K about 2.2").
#[derive(Clone, Copy, Debug)]
pub struct InclinedSlider {
    /// Inlet-to-outlet gap ratio K = h_inlet/h_outlet (> 1).
    pub k: f64,
    /// Pad length L in the sliding direction, m.
    pub length: f64,
    /// Speed of the lower (moving) surface in +x, m/s.
    pub u: f64,
    /// Dynamic viscosity, Pa s.
    pub mu: f64,
    /// Outlet (minimum) gap h0, m.
    pub h0: f64,
}

impl InclinedSlider {
    pub fn new(k: f64, length: f64, u: f64, mu: f64, h0: f64) -> Self {
        assert!(k > 1.0, "InclinedSlider: K must exceed 1");
        Self { k, length, u, mu, h0 }
    }
    /// Gap h(x), m.
    pub fn gap(&self, x: f64) -> f64 {
        self.h0 * (self.k - (self.k - 1.0) * x / self.length)
    }
    /// Pressure scale mu U L / h0^2, Pa.
    pub fn pressure_scale(&self) -> f64 {
        self.mu * self.u * self.length / (self.h0 * self.h0)
    }
    /// Pressure p(x), Pa (gauge; zero outside [0, L]).
    pub fn pressure(&self, x: f64) -> f64 {
        if !(0.0..=self.length).contains(&x) {
            return 0.0;
        }
        let k = self.k;
        let hh = self.gap(x) / self.h0;
        self.pressure_scale() * 6.0 * (k - hh) * (hh - 1.0) / ((k * k - 1.0) * hh * hh)
    }
    /// Film thickness at the pressure peak, h_m = 2 K h0/(K+1), m.
    pub fn h_at_pmax(&self) -> f64 {
        2.0 * self.k * self.h0 / (self.k + 1.0)
    }
    /// Pressure gradient dp/dx = 6 mu U (h - h_m)/h^3, Pa/m.
    pub fn dpdx(&self, x: f64) -> f64 {
        let h = self.gap(x);
        6.0 * self.mu * self.u * (h - self.h_at_pmax()) / (h * h * h)
    }
    /// Dimensionless load W h0^2/(mu U L^2) (per unit width) as a function of K.
    ///
    /// `6/(K-1)^2 [ln K - 2(K-1)/(K+1)]`; for K close to 1 the bracket is
    /// evaluated by the series `ln K - 2r = 2 sum_{j>=1} r^(2j+1)/(2j+1)`,
    /// `r = (K-1)/(K+1)`, which avoids the cancellation.
    pub fn load_coefficient_of(k: f64) -> f64 {
        let r = (k - 1.0) / (k + 1.0);
        let bracket = if r < 0.05 {
            let r2 = r * r;
            let mut term = r * r2;
            let mut s = 0.0;
            let mut j = 1.0;
            while term.abs() > 1e-18 * r * r2 {
                s += term / (2.0 * j + 1.0);
                term *= r2;
                j += 1.0;
            }
            2.0 * s
        } else {
            k.ln() - 2.0 * r
        };
        6.0 * bracket / ((k - 1.0) * (k - 1.0))
    }
    /// Load per unit width W, N/m.
    pub fn load(&self) -> f64 {
        Self::load_coefficient_of(self.k) * self.mu * self.u * self.length * self.length / (self.h0 * self.h0)
    }
    /// Peak pressure p_max, Pa.
    pub fn p_max(&self) -> f64 {
        let k = self.k;
        self.pressure_scale() * 3.0 * (k - 1.0) / (2.0 * k * (k + 1.0))
    }
    /// Position of the peak pressure, x_max = L K/(K+1), m.
    pub fn x_max(&self) -> f64 {
        self.length * self.k / (self.k + 1.0)
    }
    /// Volume flux per unit width, q = U h0 K/(K+1), m^2/s.
    pub fn flow_rate(&self) -> f64 {
        self.u * self.h0 * self.k / (self.k + 1.0)
    }
    /// Local traction on the moving (lower) surface, -mu U/h - (h/2) dp/dx, Pa.
    pub fn shear_moving(&self, x: f64) -> f64 {
        let h = self.gap(x);
        -self.mu * self.u / h - 0.5 * h * self.dpdx(x)
    }
    /// Local traction on the stationary (upper) surface, +mu U/h - (h/2) dp/dx, Pa.
    pub fn shear_stationary(&self, x: f64) -> f64 {
        let h = self.gap(x);
        self.mu * self.u / h - 0.5 * h * self.dpdx(x)
    }
    fn couette_integral(&self) -> f64 {
        // int_0^L mu U/h dx = mu U L ln K / ((K-1) h0); ln_1p keeps K -> 1 accurate.
        let km1 = self.k - 1.0;
        self.mu * self.u * self.length * km1.ln_1p() / (km1 * self.h0)
    }
    /// Friction force per unit width on the moving surface (x-component), N/m; negative.
    pub fn friction_moving(&self) -> f64 {
        -self.couette_integral() - (self.k - 1.0) * self.h0 * self.load() / (2.0 * self.length)
    }
    /// Friction force per unit width on the stationary surface (x-component), N/m; positive.
    pub fn friction_stationary(&self) -> f64 {
        self.couette_integral() - (self.k - 1.0) * self.h0 * self.load() / (2.0 * self.length)
    }
    /// x-component of the pressure force on the inclined stationary pad, -int p h' dx = (K-1) h0 W / L, N/m.
    pub fn pressure_force_x_on_stationary(&self) -> f64 {
        (self.k - 1.0) * self.h0 * self.load() / self.length
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::{golden_section_max, integrate};

    #[allow(dead_code)]
    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }
    #[test]
    fn inclined_slider_closed_forms_match_quadrature() {
        for &k in &[1.2, 2.0, 2.2, 4.0] {
            let s = InclinedSlider::new(k, 0.02, 3.0, 0.01, 5e-6);
            let w = integrate(|x| s.pressure(x), 0.0, s.length);
            assert!(rel(w, s.load()) < 1e-12, "K={k}: W quad {w} vs {}", s.load());
            // Peak: independent maximisation.
            let (xm, pm) = golden_section_max(|x| s.pressure(x), 0.0, s.length, 1e-12);
            assert!(rel(pm, s.p_max()) < 1e-12 && (xm - s.x_max()).abs() < 1e-7 * s.length);
            // Friction by quadrature of the local tractions.
            let fm = integrate(|x| s.shear_moving(x), 0.0, s.length);
            let fs = integrate(|x| s.shear_stationary(x), 0.0, s.length);
            assert!(rel(fm, s.friction_moving()) < 1e-11, "{fm} {}", s.friction_moving());
            assert!(rel(fs, s.friction_stationary()) < 1e-11, "{fs} {}", s.friction_stationary());
            assert!(fm < 0.0 && fs > 0.0);
            // x-force balance on the film: shear on both walls + pressure on the inclined wall.
            let px = integrate(|x| -s.pressure(x) * (-(s.k - 1.0) * s.h0 / s.length), 0.0, s.length);
            assert!(rel(px, s.pressure_force_x_on_stationary()) < 1e-12);
            assert!((fm + fs + px).abs() < 1e-12 * fm.abs());
            // Constant flux q = U h/2 - h^3 p'/(12 mu), p' by central differences of p(x).
            for i in 1..10 {
                let x = s.length * i as f64 / 10.0;
                let d = 1e-6 * s.length;
                let dp = (s.pressure(x + d) - s.pressure(x - d)) / (2.0 * d);
                let h = s.gap(x);
                let q = 0.5 * s.u * h - h.powi(3) * dp / (12.0 * s.mu);
                assert!(rel(q, s.flow_rate()) < 1e-6, "q {q} vs {}", s.flow_rate());
            }
        }
    }

    #[test]
    fn inclined_slider_textbook_numbers() {
        // HSJ ch. 8: maximum load coefficient 0.1602 at K about 2.2.
        let (kopt, wmax) = golden_section_max(InclinedSlider::load_coefficient_of, 1.5, 3.0, 1e-10);
        assert!((kopt - 2.19).abs() < 0.01, "K_opt = {kopt}");
        assert!((wmax - 0.1602).abs() < 5e-5, "W_max = {wmax}");
        // K = 2: W = 6 (ln 2 - 2/3), p_max = mu U L/h0^2 / 4 at x = 2L/3.
        assert!((InclinedSlider::load_coefficient_of(2.0) - 6.0 * (2f64.ln() - 2.0 / 3.0)).abs() < 1e-15);
        let s = InclinedSlider::new(2.0, 1.0, 1.0, 1.0, 1.0);
        assert!((s.p_max() - 0.25).abs() < 1e-15 && (s.x_max() - 2.0 / 3.0).abs() < 1e-15);
        // Series branch near K = 1 joins the direct formula.
        let k: f64 = 1.0 + 2.0 * 0.05 / 0.95 * 1.0000001;
        let direct = 6.0 * (k.ln() - 2.0 * (k - 1.0) / (k + 1.0)) / ((k - 1.0) * (k - 1.0));
        let k2 = 1.0 + 2.0 * 0.05 / 0.95 * 0.9999999;
        assert!(rel(InclinedSlider::load_coefficient_of(k2), direct) < 1e-6);
        // K -> 1 limit: ln K - 2r = 2 r^3/3 + ..., r = (K-1)/2 + ..., so W h0^2/(mu U L^2) -> (K-1)/2.
        let wsmall = InclinedSlider::load_coefficient_of(1.0 + 1e-6);
        assert!(rel(wsmall, 0.5e-6) < 1e-5, "small-wedge limit: {wsmall}");
    }
}
