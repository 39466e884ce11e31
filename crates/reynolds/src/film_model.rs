//! Local film coefficients: how a gap of nominal thickness `h` conducts,
//! transports, stores and shears oil.
//!
//! The finite-volume solver never sees roughness or waviness directly. At every
//! node and every cell face it asks a [`FilmModel`] for the [`LocalFilm`]
//! coefficients of the nominal gap there, and builds the averaged Reynolds
//! equation from them. The flux per unit width through a face normal to the
//! sliding direction x, with film fraction `theta` upwind, is
//!
//! ```text
//! q_x = - conductance_x / (12 mu) * dp/dx + (U / 2) * theta * couette_height
//! q_y = - conductance_y / (12 mu) * dp/dy
//! ```
//!
//! and the oil stored per unit area is `theta * volume_height`. For a smooth
//! gap every height is `h` and the conductances are `h^3`; Patir-Cheng
//! roughness multiplies them by its flow factors
//! (`conductance_x = phi_x h^3`, `couette_height = h_T + sigma phi_s`), and
//! periodic waviness replaces them by their homogenised values.
//!
//! The mean shear stresses on the two surfaces (lower surface moving at `U` in
//! +x, upper stationary), x-components of the traction the film exerts on each
//! surface, are
//!
//! ```text
//! tau_moving     = - mu U shear_moving     - (shear_pressure_height / 2) dp/dx
//! tau_stationary = + mu U shear_stationary - (shear_pressure_height / 2) dp/dx
//! ```
//!
//! For a smooth gap `shear_moving = shear_stationary = 1/h` and
//! `shear_pressure_height = h`, the Couette-Poiseuille result.
//!
//! # Momentum: the whole axial force on the stationary surface
//!
//! The wall shear is not the whole force the film exerts on a surface that
//! is not flat. The stationary surface (the skirt) has a slope: the nominal
//! gap varies with x (profile, tilt, elastic dent) and, inside a wavelength,
//! the flanks of the waviness grooves. Pressure acting on a slope `dh/dx`
//! pushes that surface along x with `-(p - p_b) dh/dx` per unit area (gauge
//! pressure: the ambient part integrates to the force on the film's ends,
//! which the ambient edges cancel). The averaged model carries the groove
//! flanks as one more traction,
//!
//! ```text
//! tau_flank = + mu U flank_couette + flank_pressure_height dp/dx
//! ```
//!
//! so the stationary surface's axial traction is `tau_stationary + tau_flank
//! - (p - p_b) d(volume_height)/dx`. The moving surface (the liner) is flat:
//! its wall shear is its whole traction. With massless oil and ambient
//! edges, the axial momentum of the film balances, `F_stationary =
//! -F_moving`: for a smooth film `tau_m + tau_s = -h dp/dx` and
//! `-(h dp/dx + (p - p_b) dh/dx) = -d(h (p - p_b))/dx` integrates to zero.
//! The solver computes both sides independently and reports both.
//!
//! # Energy: the viscous dissipation
//!
//! The dissipation per unit area, `mu int_0^h |du/dz|^2 dz` of the velocity
//! profile across the gap, is a quadratic form in the sliding speed and the
//! pressure gradient,
//!
//! ```text
//! Phi = mu U^2 dissipation_couette + U (dp/dx) dissipation_cross
//!     + (dp/dx)^2 / mu dissipation_x + (dp/dy)^2 / mu dissipation_y
//! ```
//!
//! For a smooth gap the Couette-Poiseuille profile `u = U (1 - z/h) + (dp/dx)
//! (z^2 - z h) / (2 mu)` gives `1/h`, `0`, `h^3/12`, `h^3/12` (proved by
//! quadrature of the profile in the tests). With the friction power of the
//! moving surface `-F_moving U` and the power of the squeeze `-int (p - p_b)
//! d(theta h_T)/dt`, the film's energy balances: their sum is the
//! dissipation (the solver reports all three).

/// Coefficients of the averaged film at one point, for a nominal gap `h`.
///
/// All lengths in metres. A model must return finite, non-negative
/// conductances and heights for every `h` (including `h <= 0`, where the
/// surfaces are in contact and the model applies its cut-off).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalFilm {
    /// Pressure-flow conductance along x (sliding direction), m^3
    /// (smooth: `h^3`; Patir-Cheng: `phi_x h^3`).
    pub conductance_x: f64,
    /// Pressure-flow conductance along y (across sliding), m^3.
    pub conductance_y: f64,
    /// Height whose product with `U/2` is the Couette flux of a full film, m
    /// (smooth: `h`; Patir-Cheng: `h_T + sigma phi_s`).
    pub couette_height: f64,
    /// Oil volume per unit area of a full film (the mean gap `h_T`), m.
    pub volume_height: f64,
    /// d(volume_height)/dh: converts a nominal squeeze rate dh/dt into the
    /// rate of change of stored oil (1 for a smooth gap).
    pub volume_rate_per_gap: f64,
    /// Couette shear coefficient on the moving surface, 1/m (smooth: `1/h`).
    pub shear_moving: f64,
    /// Couette shear coefficient on the stationary surface, 1/m (smooth: `1/h`).
    pub shear_stationary: f64,
    /// Height multiplying `-(1/2) dp/dx` in both surface shear stresses, m
    /// (smooth: `h`; Patir-Cheng: `phi_fp h`).
    pub shear_pressure_height: f64,
    /// Couette part of the pressure on groove flanks of the stationary
    /// surface, per `mu U`, 1/m (0 without waviness).
    pub flank_couette: f64,
    /// Pressure-gradient part of the pressure on groove flanks of the
    /// stationary surface, per `dp/dx`, m (0 without waviness).
    pub flank_pressure_height: f64,
    /// Viscous dissipation per `mu U^2`, 1/m (smooth: `1/h`).
    pub dissipation_couette: f64,
    /// Viscous dissipation per `U dp/dx`, m (smooth: 0).
    pub dissipation_cross: f64,
    /// Viscous dissipation per `(dp/dx)^2 / mu`, m^3 (smooth: `h^3/12`).
    pub dissipation_x: f64,
    /// Viscous dissipation per `(dp/dy)^2 / mu`, m^3 (smooth: `h^3/12`).
    pub dissipation_y: f64,
}

/// Number of coefficients of a [`LocalFilm`].
pub const LOCAL_FILM_FIELDS: usize = 14;

impl LocalFilm {
    /// The coefficients in declaration order (for tables and comparisons).
    pub fn to_array(&self) -> [f64; LOCAL_FILM_FIELDS] {
        [
            self.conductance_x,
            self.conductance_y,
            self.couette_height,
            self.volume_height,
            self.volume_rate_per_gap,
            self.shear_moving,
            self.shear_stationary,
            self.shear_pressure_height,
            self.flank_couette,
            self.flank_pressure_height,
            self.dissipation_couette,
            self.dissipation_cross,
            self.dissipation_x,
            self.dissipation_y,
        ]
    }

    /// The inverse of [`Self::to_array`].
    pub fn from_array(v: [f64; LOCAL_FILM_FIELDS]) -> Self {
        Self {
            conductance_x: v[0],
            conductance_y: v[1],
            couette_height: v[2],
            volume_height: v[3],
            volume_rate_per_gap: v[4],
            shear_moving: v[5],
            shear_stationary: v[6],
            shear_pressure_height: v[7],
            flank_couette: v[8],
            flank_pressure_height: v[9],
            dissipation_couette: v[10],
            dissipation_cross: v[11],
            dissipation_x: v[12],
            dissipation_y: v[13],
        }
    }

    /// The smooth-surface coefficients of a gap `h > 0`.
    #[inline]
    pub fn smooth(h: f64) -> Self {
        let h3 = h * h * h;
        Self {
            conductance_x: h3,
            conductance_y: h3,
            couette_height: h,
            volume_height: h,
            volume_rate_per_gap: 1.0,
            shear_moving: 1.0 / h,
            shear_stationary: 1.0 / h,
            shear_pressure_height: h,
            flank_couette: 0.0,
            flank_pressure_height: 0.0,
            dissipation_couette: 1.0 / h,
            dissipation_cross: 0.0,
            dissipation_x: h3 / 12.0,
            dissipation_y: h3 / 12.0,
        }
    }
}

/// A law mapping the nominal gap to local film coefficients.
///
/// Implementations must be cheap (they are called once per node and per face
/// for every solve, never inside the Newton loop) and thread-safe.
pub trait FilmModel: Send + Sync {
    /// Coefficients for nominal gap `h` (m).
    fn local(&self, h: f64) -> LocalFilm;
}

/// Perfectly smooth surfaces. Gaps are floored at `min_gap` (m) so that a
/// touching node still conducts a little and the linear system stays regular;
/// the floor is a numerical guard, contact load belongs to the contact crate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Smooth {
    /// Smallest gap the film is evaluated at, m.
    pub min_gap: f64,
}

impl Default for Smooth {
    fn default() -> Self {
        Self { min_gap: 1e-9 }
    }
}

impl FilmModel for Smooth {
    #[inline]
    fn local(&self, h: f64) -> LocalFilm {
        LocalFilm::smooth(h.max(self.min_gap))
    }
}

/// A film model tabulated once against the gap and interpolated.
///
/// Why: the homogenised waviness with roughness riding on it costs 2-6 us a
/// call (a quadrature of Patir-Cheng factors over each groove), most of a
/// film solve on a skirt grid; its coefficients depend on the gap alone, so
/// a table built once per run serves every node of every solve.
///
/// The table is uniform in `u = asinh((h - centre) / h_ref)`: dense where
/// the coefficients change fastest (`centre` is where the crests touch,
/// `h_ref` a fraction of the roughness) and reaching `|h - centre| = h_max`
/// with a constant relative spacing; beyond it the end values are held.
/// Between two tabulated gaps a coefficient positive at both is interpolated
/// geometrically (conductances go as powers of the gap), otherwise linearly.
/// The error is measured against the model in the tests.
#[derive(Clone, Debug)]
pub struct Tabulated {
    centre: f64,
    h_ref: f64,
    u_min: f64,
    du: f64,
    /// One record per table interval: everything a lookup inside it reads,
    /// in one contiguous 240-byte block (a lookup touches four cache lines,
    /// not the seven of separate value and step arrays: the table is larger
    /// than a core's L2 cache, and the lookups were a quarter of a cycle's
    /// time).
    intervals: Vec<Interval>,
}

/// Interpolation data of one table interval `[a, b]`.
#[derive(Clone, Copy, Debug)]
struct Interval {
    /// The coefficients at the interval's start.
    start: [f64; LOCAL_FILM_FIELDS],
    /// Per coefficient: `ln(b / a)` (geometric interpolation), or `b - a`
    /// where one of them is not positive (linear interpolation, marked in
    /// `linear`).
    step: [f64; LOCAL_FILM_FIELDS],
    /// Whether each coefficient is interpolated linearly.
    linear: [bool; LOCAL_FILM_FIELDS],
}

/// `e^x`, by its Taylor polynomial of degree 6 for `|x| <= 1/16` (relative
/// error below `x^7 / 7! < 1e-12`) and by `exp` beyond. The geometric
/// interpolation of [`Tabulated`] needs `e^x` of the fraction of one
/// table interval's log-step, which on the shipped tables is a few percent;
/// one library `exp` call per coefficient and lookup were a tenth of a cycle's time.
#[inline]
fn exp_near_zero(x: f64) -> f64 {
    if x.abs() <= 0.0625 {
        1.0 + x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0 + x * (1.0 / 120.0 + x * (1.0 / 720.0))))))
    } else {
        x.exp()
    }
}

impl Tabulated {
    /// Tabulates `model` on `points` gaps spanning `centre +- h_max`.
    pub fn new(model: &dyn FilmModel, centre: f64, h_ref: f64, h_max: f64, points: usize) -> Self {
        assert!(h_ref > 0.0 && h_max > h_ref && points >= 16, "invalid table parameters");
        let u_max = (h_max / h_ref).asinh();
        let u_min = -u_max;
        let du = (u_max - u_min) / (points - 1) as f64;
        let values: Vec<[f64; LOCAL_FILM_FIELDS]> =
            (0..points).map(|k| model.local(centre + h_ref * (u_min + k as f64 * du).sinh()).to_array()).collect();
        let intervals = values
            .windows(2)
            .map(|w| {
                let (a, b) = (&w[0], &w[1]);
                let mut interval =
                    Interval { start: *a, step: [0.0; LOCAL_FILM_FIELDS], linear: [false; LOCAL_FILM_FIELDS] };
                for i in 0..LOCAL_FILM_FIELDS {
                    if a[i] > 0.0 && b[i] > 0.0 {
                        interval.step[i] = b[i].ln() - a[i].ln();
                    } else {
                        interval.step[i] = b[i] - a[i];
                        interval.linear[i] = true;
                    }
                }
                interval
            })
            .collect();
        Self { centre, h_ref, u_min, du, intervals }
    }

    /// Number of tabulated gaps.
    pub fn len(&self) -> usize {
        self.intervals.len() + 1
    }

    /// Always false: a table has points.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// `asinh(x)` as `sign(x) ln(|x| + sqrt(x^2 + 1))`, accurate to round-off
/// in absolute terms (`~1e-16`), which is all a table position needs (its
/// relative accuracy near 0 is worse than the library's, whose `hypot` and
/// `log1p` cost a third of a lookup). `x^2` overflows only beyond `1e154`,
/// where the result is infinite and the lookup clamps to the table's end
/// as it does for any gap beyond it.
#[inline]
fn asinh_abs_accurate(x: f64) -> f64 {
    let a = x.abs();
    let r = (a + (a * a + 1.0).sqrt()).ln();
    if x < 0.0 {
        -r
    } else {
        r
    }
}

impl FilmModel for Tabulated {
    #[inline]
    fn local(&self, h: f64) -> LocalFilm {
        let s = (asinh_abs_accurate((h - self.centre) / self.h_ref) - self.u_min) / self.du;
        let last = self.intervals.len();
        let (k, t) = if !(s > 0.0) {
            (0, 0.0)
        } else if s >= last as f64 {
            (last - 1, 1.0)
        } else {
            let k = s as usize;
            (k, s - k as f64)
        };
        let c = &self.intervals[k];
        let mut v = [0.0; LOCAL_FILM_FIELDS];
        for i in 0..LOCAL_FILM_FIELDS {
            let x = t * c.step[i];
            v[i] = if c.linear[i] { c.start[i] + x } else { c.start[i] * exp_near_zero(x) };
        }
        LocalFilm::from_array(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table's `asinh` against the library's, to an absolute 1e-15 (a
    /// table position off by that is `1e-15 / du` of an interval, round-off
    /// on the shipped 8192-point table) over the gaps a table covers and
    /// beyond, both signs.
    #[test]
    fn table_asinh_is_the_librarys_in_absolute_terms() {
        for e in -12..=12 {
            for m in [1.0, 1.7, 3.3, 7.9] {
                let x = m * 10f64.powi(e);
                for x in [x, -x] {
                    let (ours, lib) = (asinh_abs_accurate(x), x.asinh());
                    assert!((ours - lib).abs() <= 1e-15 * lib.abs().max(1.0), "x {x:e}: {ours} vs {lib}");
                }
            }
        }
        assert_eq!(asinh_abs_accurate(0.0), 0.0);
        assert_eq!(asinh_abs_accurate(1e300), f64::INFINITY);
        assert!(asinh_abs_accurate(f64::NAN).is_nan());
    }

    /// The smooth film's dissipation coefficients against `mu int_0^h
    /// (du/dz)^2 dz` of the Couette-Poiseuille profile `u(z) = U (1 - z/h) +
    /// G (z^2 - z h) / (2 mu)`, integrated by a 3-point Gauss rule on 64
    /// panels (exact for the quadratic integrand up to round-off): per `mu
    /// U^2`, per `U G` and per `G^2 / mu`, to 1e-12.
    #[test]
    fn smooth_dissipation_is_the_velocity_profiles() {
        let gauss = [(-(0.6f64).sqrt(), 5.0 / 9.0), (0.0, 8.0 / 9.0), ((0.6f64).sqrt(), 5.0 / 9.0)];
        let mu = 0.02;
        for h in [1e-7, 3.3e-6, 2e-5, 1e-3] {
            let dissipation = |u: f64, g: f64| {
                let du = |z: f64| -u / h + g * (2.0 * z - h) / (2.0 * mu);
                let panels = 64;
                let w = h / panels as f64;
                let mut sum = 0.0;
                for p in 0..panels {
                    let mid = (p as f64 + 0.5) * w;
                    for (x, wt) in gauss {
                        let d = du(mid + 0.5 * w * x);
                        sum += 0.5 * w * wt * mu * d * d;
                    }
                }
                sum
            };
            let f = LocalFilm::smooth(h);
            let (u, g) = (3.0, 7e6);
            let couette = dissipation(u, 0.0) / (mu * u * u);
            let pressure = dissipation(0.0, g) * mu / (g * g);
            let cross = (dissipation(u, g) - dissipation(u, 0.0) - dissipation(0.0, g)) / (u * g);
            assert!((couette - f.dissipation_couette).abs() < 1e-12 * f.dissipation_couette, "h {h}");
            assert!((pressure - f.dissipation_x).abs() < 1e-12 * f.dissipation_x, "h {h}");
            assert!((f.dissipation_y - f.dissipation_x).abs() == 0.0);
            assert!((cross - f.dissipation_cross).abs() < 1e-9 * h, "h {h}: {cross}");
        }
    }
}
