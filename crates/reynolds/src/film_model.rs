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
}

impl LocalFilm {
    /// The coefficients in declaration order (for tables and comparisons).
    pub fn to_array(&self) -> [f64; 8] {
        [
            self.conductance_x,
            self.conductance_y,
            self.couette_height,
            self.volume_height,
            self.volume_rate_per_gap,
            self.shear_moving,
            self.shear_stationary,
            self.shear_pressure_height,
        ]
    }

    /// The inverse of [`Self::to_array`].
    pub fn from_array(v: [f64; 8]) -> Self {
        Self {
            conductance_x: v[0],
            conductance_y: v[1],
            couette_height: v[2],
            volume_height: v[3],
            volume_rate_per_gap: v[4],
            shear_moving: v[5],
            shear_stationary: v[6],
            shear_pressure_height: v[7],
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
    values: Vec<[f64; 8]>,
    /// Per interval, `ln(b / a)` of each coefficient (NaN where one of them
    /// is not positive: linear interpolation there).
    log_steps: Vec<[f64; 8]>,
}

/// `e^x`, by its Taylor polynomial of degree 6 for `|x| <= 1/16` (relative
/// error below `x^7 / 7! < 1e-12`) and by `exp` beyond. The geometric
/// interpolation of [`Tabulated`] needs `e^x` of the fraction of one
/// table interval's log-step, which on the shipped tables is a few percent;
/// eight library `exp` calls per lookup were a tenth of a cycle's time.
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
        let values: Vec<[f64; 8]> =
            (0..points).map(|k| model.local(centre + h_ref * (u_min + k as f64 * du).sinh()).to_array()).collect();
        let logs: Vec<[f64; 8]> = values.iter().map(|v| v.map(|x| if x > 0.0 { x.ln() } else { f64::NAN })).collect();
        let log_steps = logs
            .windows(2)
            .map(|w| {
                std::array::from_fn(|i| if w[0][i].is_nan() || w[1][i].is_nan() { f64::NAN } else { w[1][i] - w[0][i] })
            })
            .collect();
        Self { centre, h_ref, u_min, du, values, log_steps }
    }

    /// Number of tabulated gaps.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always false: a table has points.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

impl FilmModel for Tabulated {
    #[inline]
    fn local(&self, h: f64) -> LocalFilm {
        let s = (((h - self.centre) / self.h_ref).asinh() - self.u_min) / self.du;
        let last = self.values.len() - 1;
        let (k, t) = if !(s > 0.0) {
            (0, 0.0)
        } else if s >= last as f64 {
            (last - 1, 1.0)
        } else {
            let k = s as usize;
            (k, s - k as f64)
        };
        let (a, b) = (&self.values[k], &self.values[k + 1]);
        let d = &self.log_steps[k];
        let mut v = [0.0; 8];
        for i in 0..8 {
            v[i] = if d[i].is_nan() { a[i] + t * (b[i] - a[i]) } else { a[i] * exp_near_zero(t * d[i]) };
        }
        LocalFilm::from_array(v)
    }
}
