//! Greenwood-Tripp asperity contact of two nominally flat rough surfaces.
//!
//! # Model
//!
//! For a Gaussian summit-height distribution of composite RMS roughness sigma
//! (sigma^2 = sigma_1^2 + sigma_2^2), summit density eta and summit radius beta,
//! Greenwood and Tripp (Proc. IMechE 185, 1970-71, 625-633) give the nominal
//! asperity pressure and real-contact-area fraction at mean-plane separation h
//! (lambda = h / sigma):
//!
//! ```text
//! p_c(h)   = K E* F_{5/2}(lambda),  K = (16 sqrt(2) pi / 15) (eta beta sigma)^2 sqrt(sigma / beta)
//! A_r / A  = pi^2 (eta beta sigma)^2 F_2(lambda)
//! F_n(lambda) = (2 pi)^(-1/2) int_lambda^inf (s - lambda)^n exp(-s^2 / 2) ds
//! ```
//!
//! with 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 (the thesis writes E' = 2 E* with
//! 8 sqrt(2) pi / 15, Eq. 2.2 and 3.1: the same product). The integral holds for
//! every real lambda, including lambda < 0 (mean planes interpenetrating, deep
//! contact), where F_n(lambda) ~ |lambda|^n.
//!
//! Useful identities (integration by parts): dF_n/dlambda = -n F_{n-1}, and
//! F_{n+1} = n F_{n-1} - lambda F_n. So dp_c/dh = -(5/2) K E* F_{3/2}(lambda) / sigma.
//!
//! # Evaluation
//!
//! The integrals are evaluated exactly, not by the (4 - lambda)^6.804 fit:
//!
//! * On [`LAMBDA_MIN`, [`LAMBDA_CUTOFF`]] from a table of g = ln F_n and its
//!   exact derivative g' = -n F_{n-1}/F_n at nodes spaced 1/64, each node
//!   value an adaptive Gauss-Legendre quadrature (relative tolerance 1e-14) of
//!   the integral after the substitution s - lambda = u^2, which removes the
//!   endpoint singularity (s - lambda)^n: F_n = (2/sqrt(2 pi)) int_0^inf
//!   u^(2n+1) exp(-(lambda + u^2)^2 / 2) du. Between nodes a cubic Hermite
//!   interpolant of g: error <= h^4/384 max|g''''| ~ 1e-10 relative (the test
//!   `table_error_bound` proves it against an independent double-exponential
//!   quadrature at 20 000 points).
//! * Below LAMBDA_MIN = -12 the exact expansion F_n = E[(|lambda| + s)^n] =
//!   sum_k C(n, 2k) (2k-1)!! |lambda|^(n-2k), whose remainder is of order
//!   exp(-lambda^2/2) < 1e-31 there (summed to round-off).
//!
//! # Cut-off
//!
//! Above lambda_c = [`LAMBDA_CUTOFF`] = 8 the asperity pressure is zero. To stay
//! continuous *and* have a continuous derivative there (the Newton Jacobians
//! need it), the tangent at lambda_c is subtracted:
//! F^_n(lambda) = F_n(lambda) - F_n(lambda_c) - F_n'(lambda_c)(lambda - lambda_c)
//! for lambda < lambda_c. Because F_n is convex and decreasing, F^_n is still
//! non-negative and decreasing. F_{5/2}(8) ~ 1e-17 and F_{5/2}'(8) ~ -1e-16, so
//! the change is below 2e-9 of F_{5/2} for lambda <= 4.5 and below 1e-15
//! absolute everywhere on lambda < lambda_c.

use std::sync::OnceLock;

use crate::error::{finite, positive, ContactError};
use crate::material::{effective_modulus, Material};
use crate::quadrature::{adaptive, GaussLegendre};

/// Separation ratio h/sigma above which asperity contact is zero.
pub const LAMBDA_CUTOFF: f64 = 8.0;
/// Lower end of the interpolation table; below it the exact series is used.
pub const LAMBDA_MIN: f64 = -12.0;
/// Table spacing in lambda (a power of two, so node positions are exact).
const STEP: f64 = 1.0 / 64.0;

const INV_SQRT_2PI: f64 = 0.398_942_280_401_432_7;

/// F_n(lambda) by adaptive quadrature, without cut-off: slow (microseconds),
/// exact to about 1e-14 relative. Valid for n >= -1/2 (the substituted
/// integrand u^(2n+1) exp(..) is then bounded).
pub fn gt_integral_quadrature(n: f64, lambda: f64) -> Result<f64, ContactError> {
    finite("lambda", lambda)?;
    if !(n >= -0.5) || !n.is_finite() {
        return Err(ContactError::InvalidParameter { name: "n", value: n, reason: "order must be >= -1/2" });
    }
    Ok(quadrature_value(n, lambda))
}

fn rule() -> &'static GaussLegendre {
    static RULE: OnceLock<GaussLegendre> = OnceLock::new();
    RULE.get_or_init(|| GaussLegendre::new(20))
}

fn quadrature_value(n: f64, lambda: f64) -> f64 {
    let p = 2.0 * n + 1.0;
    let mut integrand = |u: f64| {
        let q = lambda + u * u;
        let up = if u > 0.0 {
            u.powf(p)
        } else if p == 0.0 {
            1.0
        } else {
            0.0
        };
        2.0 * up * (-0.5 * q * q).exp()
    };
    // Beyond u^2 = -lambda + sqrt(lambda^2 + 120) the exponent exceeds 60,
    // i.e. the integrand is below e^-60 of its peak scale: truncate there.
    let u_max = (-lambda + (lambda * lambda + 120.0).sqrt()).max(0.0).sqrt() + 0.5;
    let r = rule();
    let total = if lambda < 0.0 {
        // Split at the peak u = sqrt(-lambda) so both panels are unimodal.
        let peak = (-lambda).sqrt();
        adaptive(r, 0.0, peak, 1e-14, 0.0, &mut integrand) + adaptive(r, peak, u_max, 1e-14, 0.0, &mut integrand)
    } else {
        adaptive(r, 0.0, u_max, 1e-14, 0.0, &mut integrand)
    };
    total * INV_SQRT_2PI
}

/// Exact expansion for large negative lambda: F_n = sum_k C(n,2k)(2k-1)!! |l|^(n-2k).
fn deep_series(n: f64, lambda: f64) -> (f64, f64) {
    let a = -lambda;
    let inv_a2 = 1.0 / (a * a);
    // term_0 = a^n; term_{k+1} = term_k (n-2k)(n-2k-1) / ((2k+2) a^2).
    let mut term = a.powf(n);
    let mut sum = term;
    for k in 0..80 {
        let kf = k as f64;
        term *= (n - 2.0 * kf) * (n - 2.0 * kf - 1.0) / (2.0 * kf + 2.0) * inv_a2;
        sum += term;
        if term.abs() <= 1e-17 * sum.abs() {
            break;
        }
    }
    // Return (value, ln value).
    (sum, sum.ln())
}

/// One interpolation table for ln F_n.
#[derive(Debug)]
struct GtTable {
    n: f64,
    /// Per node: (ln F_n, d ln F_n / d lambda).
    nodes: Vec<[f64; 2]>,
    /// F_n(lambda_c) and F_n'(lambda_c) for the tangent cut.
    f_cut: f64,
    df_cut: f64,
}

impl GtTable {
    fn build(n: f64) -> Self {
        let count = ((LAMBDA_CUTOFF - LAMBDA_MIN) / STEP).round() as usize + 1;
        let mut nodes = Vec::with_capacity(count);
        for i in 0..count {
            let lambda = LAMBDA_MIN + i as f64 * STEP;
            let f = quadrature_value(n, lambda);
            let f_lower = quadrature_value(n - 1.0, lambda);
            nodes.push([f.ln(), -n * f_lower / f]);
        }
        let f_cut = quadrature_value(n, LAMBDA_CUTOFF);
        let df_cut = -n * quadrature_value(n - 1.0, LAMBDA_CUTOFF);
        Self { n, nodes, f_cut, df_cut }
    }

    /// Exact (uncut) F_n(lambda) for lambda <= LAMBDA_CUTOFF.
    #[inline]
    fn raw(&self, lambda: f64) -> f64 {
        let x = (lambda - LAMBDA_MIN) * (1.0 / STEP);
        if x < 0.0 {
            return deep_series(self.n, lambda).0;
        }
        let last = self.nodes.len() - 1;
        let i = (x as usize).min(last - 1);
        let t = x - i as f64;
        let [g0, d0] = self.nodes[i];
        let [g1, d1] = self.nodes[i + 1];
        // Cubic Hermite basis on the unit interval; derivatives scale by STEP.
        let t2 = t * t;
        let omt = 1.0 - t;
        let omt2 = omt * omt;
        let g = (1.0 + 2.0 * t) * omt2 * g0 + t * omt2 * STEP * d0 + t2 * (3.0 - 2.0 * t) * g1 - t2 * omt * STEP * d1;
        g.exp()
    }

    /// F^_n(lambda) with the C1 tangent cut at LAMBDA_CUTOFF.
    #[inline]
    fn cut(&self, lambda: f64) -> f64 {
        if !(lambda < LAMBDA_CUTOFF) {
            return if lambda.is_nan() { f64::NAN } else { 0.0 };
        }
        let v = self.raw(lambda) - self.f_cut - self.df_cut * (lambda - LAMBDA_CUTOFF);
        // Round-off near lambda_c may give -1e-33; the exact value is >= 0.
        v.max(0.0)
    }
}

struct Tables {
    f52: GtTable,
    f32: GtTable,
    f2: GtTable,
    /// F_{7/2}, whose derivative is -(7/2) F_{5/2}: the pressure's integral
    /// over the separation ([`GreenwoodTripp::pressure_integral`]).
    f72: GtTable,
}

fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(|| Tables {
        f52: GtTable::build(2.5),
        f32: GtTable::build(1.5),
        f2: GtTable::build(2.0),
        f72: GtTable::build(3.5),
    })
}

/// Builds the tables now (about 30 ms, once per process) so the first solve
/// is not the one that pays for it. Calling it is optional.
pub fn prepare_tables() {
    let _ = tables();
}

/// F^_{5/2}(lambda): Greenwood-Tripp pressure integral with the C1 cut-off.
#[inline]
pub fn f_5_2(lambda: f64) -> f64 {
    tables().f52.cut(lambda)
}

/// F^_{3/2}(lambda) with the C1 cut-off (note: -(5/2) F_{3/2} is the exact
/// derivative of F_{5/2}; [`d_f_5_2`] is the derivative of the *cut* F^_{5/2}).
#[inline]
pub fn f_3_2(lambda: f64) -> f64 {
    tables().f32.cut(lambda)
}

/// F^_2(lambda): real-contact-area integral with the C1 cut-off.
#[inline]
pub fn f_2(lambda: f64) -> f64 {
    tables().f2.cut(lambda)
}

/// dF^_{5/2}/dlambda = -(5/2) (F_{3/2}(lambda) - F_{3/2}(lambda_c)), zero above lambda_c.
#[inline]
pub fn d_f_5_2(lambda: f64) -> f64 {
    let t = tables();
    if !(lambda < LAMBDA_CUTOFF) {
        return if lambda.is_nan() { f64::NAN } else { 0.0 };
    }
    // df_cut of F_{5/2} is -(5/2) F_{3/2}(lambda_c).
    (-2.5 * t.f32.raw(lambda) - t.f52.df_cut).min(0.0)
}

/// int_lambda^inf F^_{5/2}(s) ds: the integral of the cut pressure integral.
///
/// With dF_{7/2}/ds = -(7/2) F_{5/2} and the cut's tangent
/// F^_{5/2}(s) = F_{5/2}(s) - F_{5/2}(l_c) - F'_{5/2}(l_c)(s - l_c):
///
/// ```text
/// int_lambda^l_c F^_{5/2} = (F_{7/2}(lambda) - F_{7/2}(l_c)) / (7/2)
///                          - F_{5/2}(l_c)(l_c - lambda) + F'_{5/2}(l_c)(l_c - lambda)^2 / 2
/// ```
///
/// and zero above l_c = [`LAMBDA_CUTOFF`].
#[inline]
pub fn integral_f_5_2(lambda: f64) -> f64 {
    if !(lambda < LAMBDA_CUTOFF) {
        return if lambda.is_nan() { f64::NAN } else { 0.0 };
    }
    let t = tables();
    let r = LAMBDA_CUTOFF - lambda;
    let v = (t.f72.raw(lambda) - t.f72.f_cut) / 3.5 - t.f52.f_cut * r + 0.5 * t.f52.df_cut * r * r;
    v.max(0.0)
}

/// Composite surface roughness of the skirt/liner pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roughness {
    sigma: f64,
    eta_beta_sigma: f64,
    sigma_over_beta: f64,
}

impl Roughness {
    /// sigma: composite RMS roughness (m), > 0; eta beta sigma (-), > 0
    /// (typically about 0.04); sigma / beta (-), > 0 (typically about 0.001).
    pub fn new(sigma: f64, eta_beta_sigma: f64, sigma_over_beta: f64) -> Result<Self, ContactError> {
        positive("sigma", sigma)?;
        positive("eta_beta_sigma", eta_beta_sigma)?;
        positive("sigma_over_beta", sigma_over_beta)?;
        Ok(Self { sigma, eta_beta_sigma, sigma_over_beta })
    }

    /// Composite from the two surfaces' RMS roughness: sigma = sqrt(s1^2 + s2^2)
    /// (Eq. 3.3). Either may be zero (a smooth liner), not both.
    pub fn from_surfaces(
        sigma_1: f64,
        sigma_2: f64,
        eta_beta_sigma: f64,
        sigma_over_beta: f64,
    ) -> Result<Self, ContactError> {
        crate::error::non_negative("sigma_1", sigma_1)?;
        crate::error::non_negative("sigma_2", sigma_2)?;
        Self::new(sigma_1.hypot(sigma_2), eta_beta_sigma, sigma_over_beta)
    }

    /// Composite RMS roughness sigma (m).
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
    /// eta beta sigma (-).
    pub fn eta_beta_sigma(&self) -> f64 {
        self.eta_beta_sigma
    }
    /// sigma / beta (-).
    pub fn sigma_over_beta(&self) -> f64 {
        self.sigma_over_beta
    }
}

/// Greenwood-Tripp asperity contact law p_c(h) for one surface pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GreenwoodTripp {
    roughness: Roughness,
    e_star: f64,
    /// K E* (Pa).
    k_e_star: f64,
    /// pi^2 (eta beta sigma)^2.
    area_factor: f64,
}

/// Asperity pressure and its derivative at one separation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AsperityPressure {
    /// Nominal asperity contact pressure p_c (Pa).
    pub pressure: f64,
    /// dp_c/dh (Pa/m), <= 0.
    pub dpressure_dgap: f64,
}

impl GreenwoodTripp {
    /// From the roughness and the two surfaces' elastic constants.
    pub fn new(roughness: Roughness, surface_1: &Material, surface_2: &Material) -> Result<Self, ContactError> {
        Self::with_modulus(roughness, effective_modulus(surface_1, surface_2)?)
    }

    /// From the roughness and the composite modulus E* (Pa).
    pub fn with_modulus(roughness: Roughness, e_star: f64) -> Result<Self, ContactError> {
        positive("e_star", e_star)?;
        let ebs = roughness.eta_beta_sigma;
        let k = 16.0 * std::f64::consts::SQRT_2 * std::f64::consts::PI / 15.0
            * ebs
            * ebs
            * roughness.sigma_over_beta.sqrt();
        let pi2 = std::f64::consts::PI * std::f64::consts::PI;
        Ok(Self { roughness, e_star, k_e_star: k * e_star, area_factor: pi2 * ebs * ebs })
    }

    /// The roughness.
    pub fn roughness(&self) -> &Roughness {
        &self.roughness
    }
    /// Composite modulus E* (Pa).
    pub fn e_star(&self) -> f64 {
        self.e_star
    }
    /// K = (16 sqrt 2 pi / 15)(eta beta sigma)^2 sqrt(sigma/beta) (-).
    pub fn k_factor(&self) -> f64 {
        self.k_e_star / self.e_star
    }
    /// Separation above which the asperity pressure is zero: LAMBDA_CUTOFF sigma (m).
    pub fn cutoff_gap(&self) -> f64 {
        LAMBDA_CUTOFF * self.roughness.sigma
    }

    /// Asperity pressure p_c (Pa) at mean-plane separation h (m); h may be
    /// negative (deep contact). Zero for h >= LAMBDA_CUTOFF sigma.
    #[inline]
    pub fn pressure(&self, h: f64) -> f64 {
        self.k_e_star * f_5_2(h / self.roughness.sigma)
    }

    /// p_c and dp_c/dh together (one table walk each).
    #[inline]
    pub fn pressure_and_derivative(&self, h: f64) -> AsperityPressure {
        let lambda = h / self.roughness.sigma;
        AsperityPressure {
            pressure: self.k_e_star * f_5_2(lambda),
            dpressure_dgap: self.k_e_star * d_f_5_2(lambda) / self.roughness.sigma,
        }
    }

    /// int_h^inf p_c(s) ds (Pa m): the pressure's integral over the
    /// separation from h up (zero from [`Self::cutoff_gap`]), whose
    /// derivative is -p_c(h). A film grid cell whose gap varies linearly
    /// from h_0 to h_1 carries the mean pressure
    /// (I(h_0) - I(h_1)) / (h_1 - h_0) exactly, however narrow its
    /// contact strip.
    #[inline]
    pub fn pressure_integral(&self, h: f64) -> f64 {
        self.k_e_star * self.roughness.sigma * integral_f_5_2(h / self.roughness.sigma)
    }

    /// Real-contact-area fraction A_r/A = pi^2 (eta beta sigma)^2 F_2(h/sigma),
    /// capped at 1. (The Greenwood-Tripp expression is the small-area
    /// asymptote; it passes 1 only in deep contact, lambda << -5, where the
    /// whole nominal area touches.)
    #[inline]
    pub fn real_area_fraction(&self, h: f64) -> f64 {
        (self.area_factor * f_2(h / self.roughness.sigma)).min(1.0)
    }
}
