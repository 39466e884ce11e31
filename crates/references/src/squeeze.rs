//! 5. Squeeze films.

use std::f64::consts::PI;

//
// Normal approach at speed V = -dh/dt (> 0 when the surfaces approach),
// parallel surfaces, gap h: Reynolds d/dx(h^3 dp/dx) = 12 mu dh/dt = -12 mu V.

/// Parallel-strip squeeze film (width B in x, infinitely long): pressure at
/// `x` in [-B/2, B/2], Pa: `p = 6 mu V (B^2/4 - x^2)/h^3`.
pub fn squeeze_strip_pressure(x: f64, mu: f64, width: f64, h: f64, v: f64) -> f64 {
    if x.abs() >= 0.5 * width {
        0.0
    } else {
        6.0 * mu * v * (0.25 * width * width - x * x) / h.powi(3)
    }
}

/// Parallel-strip squeeze film load per unit length, N/m: `W = mu B^3 V / h^3`
/// (`int (B^2/4 - x^2) dx = B^3/6`). Peak pressure `3 mu V B^2/(2 h^3)` at x = 0.
pub fn squeeze_strip_load(mu: f64, width: f64, h: f64, v: f64) -> f64 {
    mu * width.powi(3) * v / h.powi(3)
}

/// Time for a strip under constant load per length `w` to squeeze from `h1`
/// to `h2 < h1`: `t = mu B^3 (1/h2^2 - 1/h1^2)/(2 w)`, s.
pub fn squeeze_strip_time(mu: f64, width: f64, w: f64, h1: f64, h2: f64) -> f64 {
    mu * width.powi(3) * (1.0 / (h2 * h2) - 1.0 / (h1 * h1)) / (2.0 * w)
}

/// Circular-disk squeeze film (radius R): pressure at radius `r`, Pa:
/// `(1/r) d/dr(r h^3 dp/dr) = -12 mu V` gives `p = 3 mu V (R^2 - r^2)/h^3`.
pub fn squeeze_disk_pressure(r: f64, mu: f64, radius: f64, h: f64, v: f64) -> f64 {
    if r.abs() >= radius {
        0.0
    } else {
        3.0 * mu * v * (radius * radius - r * r) / h.powi(3)
    }
}

/// Circular-disk squeeze film load, N: `W = 3 pi mu R^4 V/(2 h^3)`
/// (`int 2 pi r (R^2 - r^2) dr = pi R^4/2`). Peak `3 mu V R^2/h^3` at the centre.
pub fn squeeze_disk_load(mu: f64, radius: f64, h: f64, v: f64) -> f64 {
    1.5 * PI * mu * radius.powi(4) * v / h.powi(3)
}

/// Time for a disk under constant load `w` to squeeze from `h1` to `h2`:
/// `t = 3 pi mu R^4 (1/h2^2 - 1/h1^2)/(4 w)`, s.
pub fn squeeze_disk_time(mu: f64, radius: f64, w: f64, h1: f64, h2: f64) -> f64 {
    0.75 * PI * mu * radius.powi(4) * (1.0 / (h2 * h2) - 1.0 / (h1 * h1)) / w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::integrate;

    #[allow(dead_code)]
    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }
    #[test]
    fn squeeze_films() {
        let (mu, b, h, v) = (0.05, 0.01, 5e-6, 1e-3);
        let w = integrate(|x| squeeze_strip_pressure(x, mu, b, h, v), -0.5 * b, 0.5 * b);
        assert!(rel(w, squeeze_strip_load(mu, b, h, v)) < 1e-13);
        let r0 = 0.02;
        let w = integrate(|r| 2.0 * PI * r * squeeze_disk_pressure(r, mu, r0, h, v), 0.0, r0);
        assert!(rel(w, squeeze_disk_load(mu, r0, h, v)) < 1e-13);
        // Reynolds residuals by finite differences.
        let d = 1e-5 * b;
        for &x in &[-0.3 * b, 0.0, 0.2 * b] {
            let p2 = (squeeze_strip_pressure(x + d, mu, b, h, v) - 2.0 * squeeze_strip_pressure(x, mu, b, h, v)
                + squeeze_strip_pressure(x - d, mu, b, h, v))
                / (d * d);
            assert!(rel(h.powi(3) * p2, -12.0 * mu * v) < 1e-4);
        }
        for &r in &[0.1 * r0, 0.5 * r0, 0.9 * r0] {
            let dr = 1e-5 * r0;
            let flux = |rr: f64| {
                rr * h.powi(3)
                    * (squeeze_disk_pressure(rr + 0.5 * dr, mu, r0, h, v)
                        - squeeze_disk_pressure(rr - 0.5 * dr, mu, r0, h, v))
                    / dr
            };
            let lhs = (flux(r + 0.5 * dr) - flux(r - 0.5 * dr)) / (dr * r);
            assert!(rel(lhs, -12.0 * mu * v) < 1e-4);
        }
        // Constant-load squeeze time: integrate dh/dt = -W h^3/(mu B^3) by quadrature of dt = -dh mu B^3/(W h^3).
        let wl = 1e4;
        let t = integrate(|hh| mu * b.powi(3) / (wl * hh.powi(3)), 2e-6, 1e-5);
        assert!(rel(t, squeeze_strip_time(mu, b, wl, 1e-5, 2e-6)) < 1e-12);
        let t = integrate(|hh| 1.5 * PI * mu * r0.powi(4) / (wl * hh.powi(3)), 2e-6, 1e-5);
        assert!(rel(t, squeeze_disk_time(mu, r0, wl, 1e-5, 2e-6)) < 1e-12);
    }
}
