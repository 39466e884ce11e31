//! Patir-Cheng flow and shear-stress factors for Gaussian stochastic roughness.
//!
//! # The averaged film
//!
//! Patir and Cheng (ASME J. Lubr. Technol. 100, 1978, 12-17; 101, 1979,
//! 220-229) average the Reynolds equation over a rough gap whose local
//! thickness is `h + delta`, `h` the nominal gap between the mean planes and
//! `delta` the composite roughness, Gaussian with RMS `sigma`
//! (`sigma^2 = sigma_1^2 + sigma_2^2`). With `H = h / sigma` the mean flux per
//! unit width, lower surface 1 moving at `U`, upper surface 2 stationary, is
//!
//! ```text
//! q_x = - phi_x h^3/(12 mu) dp/dx + (U/2) h_T + (U/2) sigma (Vr1 - Vr2) Phi_s
//! q_y = - phi_y h^3/(12 mu) dp/dy
//! ```
//!
//! and the mean shear stresses (x-traction of the film on each surface) are
//!
//! ```text
//! tau_moving     = - mu U (phi_f - (Vr1 - Vr2) Phi_fs) / h - phi_fp (h/2) dp/dx
//! tau_stationary = + mu U (phi_f + (Vr1 - Vr2) Phi_fs) / h - phi_fp (h/2) dp/dx
//! ```
//!
//! `Vr_i = sigma_i^2 / sigma^2` are the variance ratios (`Vr1 + Vr2 = 1`);
//! `Phi_s` and `Phi_fs` are the tabulated factors for one rough surface.
//! In the [`LocalFilm`] language of [`crate::film_model`] this is
//!
//! ```text
//! conductance_x         = phi_x h^3          conductance_y    = phi_y h^3
//! couette_height        = h_T + sigma dVr Phi_s,          dVr = Vr1 - Vr2
//! volume_height         = h_T                volume_rate_per_gap = dh_T/dh
//! shear_moving          = (phi_f - dVr Phi_fs) / h
//! shear_stationary      = (phi_f + dVr Phi_fs) / h
//! shear_pressure_height = phi_fp h
//! flank_couette = flank_pressure_height = 0
//! dissipation_couette   = phi_f / h          dissipation_cross = 0
//! dissipation_x         = phi_x h^3 / 12     dissipation_y     = phi_y h^3 / 12
//! ```
//!
//! The dissipation: `phi_f = h <1/h_local>` makes `mu U^2 phi_f / h` the mean
//! Couette dissipation `mu U^2 <1/h_local>`, and the pressure flow dissipates
//! its flux times the gradient, `phi_x h^3 (dp/dx)^2 / (12 mu)` (exact for
//! transverse ridges, where `phi_x h^3 = 1/<h^-3>`). Patir and Cheng's shear
//! factors are mean *wall* shears: the pressure on the asperity flanks is in
//! no published factor, so the flank terms are 0 and the film's momentum and
//! energy balances hold to `O(Phi_fs, sigma Phi_s / h)`, which vanishes for
//! `h > 7 sigma` (where `Phi_fs = 0`) and is below a percent of the friction
//! above `h = 3 sigma`. Where both surfaces are rough the roughness of the
//! moving surface makes its wall shear short of its whole traction by the
//! same order.
//!
//! ## Signs of the roughness terms (why `+ dVr Phi_s` and `-/+ dVr Phi_fs`)
//!
//! The signs follow from the case Patir and Cheng's fits are built on, one
//! rough surface, and a one-dimensional check that needs no simulation. Let the
//! stationary surface carry transverse ridges (local gap `h(x)`, periodic), the
//! moving one be smooth. Flux continuity `q = -h^3 p'/(12 mu) + U h/2` gives
//! `p' = 12 mu (U h^-2 / 2 - q h^-3)`, and averaging over a period
//!
//! ```text
//! q          = (U/2) <h^-2>/<h^-3> - <p'> / (12 mu <h^-3>)
//! <tau_s>    = + mu U (3 <h^-2>^2/<h^-3> - 2 <h^-1>) - (<h^-2>/<h^-3>/2) <p'>
//! <tau_m>    = - mu U (4 <h^-1> - 3 <h^-2>^2/<h^-3>) - (<h^-2>/<h^-3>/2) <p'>
//! ```
//!
//! By Chebyshev's inequality `<h^-2>/<h^-3> <= <h>`: a rough *stationary*
//! surface carries less than `U h_T / 2`, so with `dVr = -1` the shear-flow term
//! must be negative, `+ sigma dVr Phi_s` with `Phi_s > 0`. By Cauchy-Schwarz
//! `<h^-2>^2 <= <h^-1><h^-3>`, so the stationary rough surface feels less
//! Couette shear than `<h^-1>` and the moving smooth one more:
//! `shear_stationary = (phi_f + dVr Phi_fs)/h`, `shear_moving = (phi_f - dVr Phi_fs)/h`
//! with `Phi_fs > 0`, `phi_f = h <1/h_local>`. A rough *moving* surface is the
//! mirror image (in the frame of that surface the roles swap and `U -> -U`),
//! which flips the sign of `dVr`; equal variances (`dVr = 0`) cancel both terms.
//! [`crate::waviness`] tests the same signs on a resolved deterministic profile.
//!
//! ## The fits (`VALIDATION.md`, "Flow factors")
//!
//! ```text
//! phi_x = 1 - C exp(-r H)                  gamma <= 1
//! phi_x = 1 + C H^-r                       gamma > 1,     phi_y(gamma) = phi_x(1/gamma)
//! Phi_s = A1 H^a1 exp(-a2 H + a3 H^2)      H <= 5
//!       = A2 exp(-H/4)                     H > 5
//! Phi_fs = A3 H^a4 exp(-a5 H + a6 H^2)     H <= 7         (tail for H > 7: see below)
//! phi_fp = 1 - D exp(-s H)
//! ```
//!
//! with the constants of Patir and Cheng's tables at
//! `gamma = 1/9, 1/6, 1/3, 1, 3, 6, 9` ([`TABULATED_GAMMAS`]). Between tabulated
//! Peklenik numbers every factor is interpolated **linearly in `ln gamma`**
//! between its values at the two neighbouring tabulated `gamma` (each evaluated
//! with its own clamp); `ln gamma` is the natural variable because the table is
//! geometric and symmetric under `gamma -> 1/gamma`. Outside `[1/9, 9]` there
//! are no data: [`FlowFactorError::GammaOutOfRange`].
//!
//! `phi_f = h <1/h_local>` does not depend on `gamma`. Patir and Cheng evaluate
//! it for their polynomial stand-in of the Gaussian, the density
//! `(35/96 sigma) (1 - delta^2/9 sigma^2)^3` on `|delta| < 3 sigma`, with the
//! local film cut off at `0.01 sigma` where asperities touch. With `z = H/3`:
//!
//! ```text
//! phi_f = (35/32) z [ (1-z^2)^3 ln(300 (z+1)) + P(z)/60 ]                   z <= 1
//! phi_f = (35/32) z [ (1-z^2)^3 ln((z+1)/(z-1)) + (z/15)(66 + z^2(30 z^2 - 80)) ]   z > 1
//! P(z)  = -55 + z(132 + z(345 + z(-160 + z(-405 + z(60 + 147 z)))))
//! ```
//!
//! The second line is exactly `(35/32) z Int_{-1}^{1} (1-u^2)^3/(z+u) du`. It
//! cancels catastrophically for large `z` (six digits lost at `z = 10`), so for
//! `z > 2` the same function is summed from its convergent series
//! `phi_f = sum_m 105 z^-2m / ((2m+1)(2m+3)(2m+5)(2m+7)) = 1 + 1/H^2 + ...`,
//! which continues smoothly past `z = 10` and tends to 1: there is no
//! breakpoint at `z = 10` at all. Both branches give `7/6` at `z = 1`.
//!
//! ## Mean gap
//!
//! `h_T` is the exact mean of the local gap `max(h + delta, 0)` over the
//! Gaussian (not the polynomial stand-in, whose tails vanish beyond 3 sigma):
//!
//! ```text
//! h_T / sigma = (H/2)(1 + erf(H/sqrt2)) + exp(-H^2/2)/sqrt(2 pi)
//! dh_T / dh   = (1 + erf(H/sqrt2)) / 2
//! ```
//!
//! positive for every `h` (it decays like `phi(H)/H^2` for `H -> -inf`),
//! `h_T -> h` for `H -> +inf` and `h_T = sigma/sqrt(2 pi)` at `H = 0`. For
//! `H < 0` it is evaluated in a form free of cancellation (see [`mean_gap`]).
//!
//! ## Clamps (the fits are data for `H >= 0.5` only)
//!
//! * Every factor is evaluated at `max(H, 0.5)` ([`H_MIN`]), as Patir and Cheng
//!   do: their simulations stop at `H = 0.5`.
//! * The exponential pressure-flow form (`gamma < 1`) is evaluated at
//!   `max(H, 1)` ([`H_MIN_EXPONENTIAL`]): at `H = 0.5` it is negative for
//!   `gamma = 1/9, 1/6` (a negative conductance). The same clamp is applied to
//!   `phi_fp` for `gamma <= 1`: its fit crosses zero at `H = 0.51` for
//!   `gamma = 1` and is negative at `H = 0.5` for all `gamma < 1`.
//! * `Phi_fs` is cut to zero at `H = 7` in the papers, a jump of 0.004 to
//!   0.023 (the fit does not vanish there). A jump in a coefficient is poison
//!   for anything that differentiates friction, so instead the value at `H = 7`
//!   decays as `exp(-(H - 7))` ([`PHI_FS_TAIL_RATE`]): continuous, tends to 0,
//!   and the shear it adds beyond `H = 7` (at most 0.023 sigma-widths) is below
//!   the scatter of the fit.
//! * In the film model the powers of `h` are taken at `h_c = max(h, 0.5 sigma)`:
//!   below the clamp the conductances, shear coefficients and
//!   `shear_pressure_height` are frozen at their clamp values, positive and
//!   finite for every `h` including `h <= 0`, so the linear system stays
//!   regular (contact load is the contact crate's business). `h_T` and
//!   `dh_T/dh` stay exact for every `h`. The Couette height below the clamp is
//!   `h_T(h) (couette_height / h_T)(h_c)`: the oil left in the valleys travels
//!   at the transport speed of the clamp point, so the Couette flux vanishes
//!   with the oil instead of keeping a frozen `sigma dVr Phi_s` that would turn
//!   it negative in deep contact.
//! * With these clamps both shear coefficients stay positive for every
//!   `gamma` and variance split, though barely in one corner: with only the
//!   stationary surface rough at `gamma = 1/9`, `phi_f - Phi_fs` falls to
//!   0.002 at `H = 0.74`.

use crate::film_model::{FilmModel, LocalFilm};

/// Errors of the flow-factor model.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum FlowFactorError {
    /// Patir and Cheng tabulate only `1/9 <= gamma <= 9`.
    #[error("Peklenik number gamma = {gamma} is outside the tabulated range [1/9, 9]")]
    GammaOutOfRange {
        /// The rejected Peklenik number.
        gamma: f64,
    },
    /// The composite RMS roughness must be positive and finite.
    #[error("composite RMS roughness sigma = {sigma} m must be positive and finite")]
    InvalidSigma {
        /// The rejected roughness, m.
        sigma: f64,
    },
    /// A surface's own RMS roughness must be finite and non-negative.
    #[error("surface RMS roughness {sigma} m must be finite and non-negative")]
    InvalidSurfaceSigma {
        /// The rejected roughness, m.
        sigma: f64,
    },
    /// The variance ratio of the moving surface lies in `[0, 1]`.
    #[error("variance ratio of the moving surface {vr_moving} must lie in [0, 1]")]
    InvalidVarianceRatio {
        /// The rejected variance ratio.
        vr_moving: f64,
    },
}

/// Peklenik numbers at which Patir and Cheng tabulate their fits.
pub const TABULATED_GAMMAS: [f64; 7] = [1.0 / 9.0, 1.0 / 6.0, 1.0 / 3.0, 1.0, 3.0, 6.0, 9.0];

/// Smallest `H = h/sigma` at which any factor is evaluated (end of the data).
pub const H_MIN: f64 = 0.5;

/// Smallest `H` for the exponential forms that go negative below it:
/// `phi_x` for `gamma < 1` and `phi_fp` for `gamma <= 1`.
pub const H_MIN_EXPONENTIAL: f64 = 1.0;

/// `H` at which `Phi_s` switches from the near-contact to the exponential form.
pub const PHI_S_BREAK: f64 = 5.0;

/// `H` beyond which the `Phi_fs` fit is replaced by its decaying tail.
pub const PHI_FS_BREAK: f64 = 7.0;

/// Decay rate (per unit `H`) of the `Phi_fs` tail beyond [`PHI_FS_BREAK`].
pub const PHI_FS_TAIL_RATE: f64 = 1.0;

/// Local gap (in `sigma`) below which Patir and Cheng's `phi_f` counts a
/// contact, not a film: the 300 in `ln(300 (z + 1))` is `3 / 0.01`.
pub const PHI_F_CONTACT_GAP: f64 = 0.01;

/// `z = H/3` above which `phi_f` is summed from its series.
const PHI_F_SERIES_Z: f64 = 2.0;

const LN_7: f64 = 1.945_910_149_055_313_3;
const FRAC_1_SQRT_PI: f64 = 0.564_189_583_547_756_3;
const FRAC_1_SQRT_2PI: f64 = 0.398_942_280_401_432_7;

/// One row of Patir and Cheng's tables (names as in `VALIDATION.md`).
#[derive(Clone, Copy, Debug)]
struct Row {
    gamma: f64,
    /// Pressure flow: `C`, `r`.
    c: f64,
    r: f64,
    /// Shear flow near contact: `A1 H^a1 exp(-a2 H + a3 H^2)`.
    big_a1: f64,
    a1: f64,
    a2: f64,
    a3: f64,
    /// Shear flow, `H > 5`: `A2 exp(-H/4)`.
    big_a2: f64,
    /// Shear stress: `A3 H^a4 exp(-a5 H + a6 H^2)`.
    big_a3: f64,
    a4: f64,
    a5: f64,
    a6: f64,
    /// Pressure part of the shear stress: `1 - D exp(-s H)`.
    d: f64,
    s: f64,
}

#[rustfmt::skip]
const ROWS: [Row; 7] = [
    Row { gamma: 1.0 / 9.0, c: 1.48,  r: 0.42, big_a1: 2.046, a1: 1.12, a2: 0.78, a3: 0.03, big_a2: 1.856, big_a3: 14.1, a4: 2.45, a5: 2.30, a6: 0.10, d: 1.51, s: 0.52 },
    Row { gamma: 1.0 / 6.0, c: 1.38,  r: 0.42, big_a1: 1.962, a1: 1.08, a2: 0.77, a3: 0.03, big_a2: 1.754, big_a3: 13.4, a4: 2.42, a5: 2.30, a6: 0.10, d: 1.51, s: 0.54 },
    Row { gamma: 1.0 / 3.0, c: 1.18,  r: 0.42, big_a1: 1.858, a1: 1.01, a2: 0.76, a3: 0.03, big_a2: 1.561, big_a3: 12.3, a4: 2.32, a5: 2.30, a6: 0.10, d: 1.47, s: 0.58 },
    Row { gamma: 1.0,       c: 0.90,  r: 0.56, big_a1: 1.899, a1: 0.98, a2: 0.92, a3: 0.05, big_a2: 1.126, big_a3: 11.1, a4: 2.31, a5: 2.38, a6: 0.11, d: 1.40, s: 0.66 },
    Row { gamma: 3.0,       c: 0.225, r: 1.5,  big_a1: 1.560, a1: 0.85, a2: 1.13, a3: 0.08, big_a2: 0.556, big_a3: 9.8,  a4: 2.25, a5: 2.80, a6: 0.18, d: 0.98, s: 0.79 },
    Row { gamma: 6.0,       c: 0.520, r: 1.5,  big_a1: 1.290, a1: 0.62, a2: 1.09, a3: 0.08, big_a2: 0.388, big_a3: 10.1, a4: 2.25, a5: 2.90, a6: 0.18, d: 0.97, s: 0.91 },
    Row { gamma: 9.0,       c: 0.870, r: 1.5,  big_a1: 1.011, a1: 0.54, a2: 1.07, a3: 0.08, big_a2: 0.295, big_a3: 8.7,  a4: 2.15, a5: 2.97, a6: 0.18, d: 0.73, s: 0.91 },
];

/// `H` prepared once per evaluation: the raw ratio and the `H >= 0.5` clamp
/// with its logarithm (shared by every power-law form).
#[derive(Clone, Copy, Debug)]
struct Ratio {
    raw: f64,
    clamped: f64,
    ln_clamped: f64,
}

impl Ratio {
    #[inline]
    fn new(h_ratio: f64) -> Self {
        let clamped = h_ratio.max(H_MIN);
        Self { raw: h_ratio, clamped, ln_clamped: clamped.ln() }
    }
}

impl Row {
    #[inline]
    fn phi_x(&self, h: &Ratio) -> f64 {
        if self.gamma < 1.0 {
            1.0 - self.c * (-self.r * h.raw.max(H_MIN_EXPONENTIAL)).exp()
        } else if self.gamma == 1.0 {
            1.0 - self.c * (-self.r * h.clamped).exp()
        } else {
            1.0 + self.c * (-self.r * h.ln_clamped).exp()
        }
    }

    #[inline]
    fn phi_s(&self, h: &Ratio) -> f64 {
        let x = h.clamped;
        if x <= PHI_S_BREAK {
            self.big_a1 * (self.a1 * h.ln_clamped - self.a2 * x + self.a3 * x * x).exp()
        } else {
            self.big_a2 * (-0.25 * x).exp()
        }
    }

    #[inline]
    fn phi_fs(&self, h: &Ratio) -> f64 {
        let x = h.clamped;
        if x <= PHI_FS_BREAK {
            self.big_a3 * (self.a4 * h.ln_clamped - self.a5 * x + self.a6 * x * x).exp()
        } else {
            let at_break = self.a4 * LN_7 - self.a5 * PHI_FS_BREAK + self.a6 * PHI_FS_BREAK * PHI_FS_BREAK;
            self.big_a3 * (at_break - PHI_FS_TAIL_RATE * (x - PHI_FS_BREAK)).exp()
        }
    }

    #[inline]
    fn phi_fp(&self, h: &Ratio) -> f64 {
        let x = if self.gamma <= 1.0 { h.raw.max(H_MIN_EXPONENTIAL) } else { h.clamped };
        1.0 - self.d * (-self.s * x).exp()
    }
}

/// Where a Peklenik number sits in the table: rows `lo`, `hi` and the weight
/// of `hi` (linear in `ln gamma`); `w_hi == 0` for a tabulated `gamma`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct GammaBracket {
    lo: usize,
    hi: usize,
    w_hi: f64,
}

impl GammaBracket {
    fn new(gamma: f64) -> Result<Self, FlowFactorError> {
        // Tabulated values typed as 1.0/9.0 or 9.0 must hit their row exactly.
        const SNAP: f64 = 1e-12;
        if !(gamma.is_finite() && gamma > 0.0) {
            return Err(FlowFactorError::GammaOutOfRange { gamma });
        }
        let lg = gamma.ln();
        let ln_row = |i: usize| ROWS[i].gamma.ln();
        if lg < ln_row(0) - SNAP || lg > ln_row(ROWS.len() - 1) + SNAP {
            return Err(FlowFactorError::GammaOutOfRange { gamma });
        }
        for i in 0..ROWS.len() {
            if (lg - ln_row(i)).abs() <= SNAP {
                return Ok(Self { lo: i, hi: i, w_hi: 0.0 });
            }
        }
        let hi = (1..ROWS.len()).find(|&i| lg < ln_row(i)).unwrap_or(ROWS.len() - 1);
        let lo = hi - 1;
        let w_hi = (lg - ln_row(lo)) / (ln_row(hi) - ln_row(lo));
        Ok(Self { lo, hi, w_hi })
    }

    /// Interpolates one factor, skipping the second row when `gamma` is tabulated.
    #[inline]
    fn blend(&self, f: impl Fn(&Row) -> f64) -> f64 {
        let lo = f(&ROWS[self.lo]);
        if self.w_hi == 0.0 {
            lo
        } else {
            lo + self.w_hi * (f(&ROWS[self.hi]) - lo)
        }
    }
}

/// All Patir-Cheng factors at one `H`, clamped as documented in the module.
///
/// `phi_s` and `phi_fs` are the factors of *one* rough surface (`Phi_s`,
/// `Phi_fs` in the module docs); [`PatirCheng`] weights them by the
/// variance-ratio difference of the two surfaces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowFactors {
    /// Pressure flow factor along x (sliding direction).
    pub phi_x: f64,
    /// Pressure flow factor along y, `phi_x` at `1/gamma`.
    pub phi_y: f64,
    /// Shear flow factor of one rough moving surface, `Phi_s >= 0`.
    pub phi_s: f64,
    /// Couette shear-stress factor `h <1/h_local>`.
    pub phi_f: f64,
    /// Roughness correction to the Couette shear stress, `Phi_fs >= 0`.
    pub phi_fs: f64,
    /// Pressure-gradient shear-stress factor.
    pub phi_fp: f64,
}

#[inline]
fn evaluate(bx: &GammaBracket, by: &GammaBracket, h_ratio: f64) -> FlowFactors {
    let h = Ratio::new(h_ratio);
    let phi_x = bx.blend(|row| row.phi_x(&h));
    let phi_y = if by == bx { phi_x } else { by.blend(|row| row.phi_x(&h)) };
    FlowFactors {
        phi_x,
        phi_y,
        phi_s: bx.blend(|row| row.phi_s(&h)),
        phi_f: phi_f(h_ratio),
        phi_fs: bx.blend(|row| row.phi_fs(&h)),
        phi_fp: bx.blend(|row| row.phi_fp(&h)),
    }
}

/// Every factor at `H = h_ratio` and Peklenik number `gamma`.
pub fn flow_factors(h_ratio: f64, gamma: f64) -> Result<FlowFactors, FlowFactorError> {
    let bx = GammaBracket::new(gamma)?;
    let by = GammaBracket::new(1.0 / gamma)?;
    Ok(evaluate(&bx, &by, h_ratio))
}

/// Pressure flow factor along the sliding direction, `phi_x(H, gamma)`.
pub fn phi_x(h_ratio: f64, gamma: f64) -> Result<f64, FlowFactorError> {
    let h = Ratio::new(h_ratio);
    Ok(GammaBracket::new(gamma)?.blend(|row| row.phi_x(&h)))
}

/// Pressure flow factor across the sliding direction, `phi_x(H, 1/gamma)`.
pub fn phi_y(h_ratio: f64, gamma: f64) -> Result<f64, FlowFactorError> {
    if !(gamma.is_finite() && gamma > 0.0) {
        return Err(FlowFactorError::GammaOutOfRange { gamma });
    }
    phi_x(h_ratio, 1.0 / gamma).map_err(|_| FlowFactorError::GammaOutOfRange { gamma })
}

/// Shear flow factor of one rough moving surface, `Phi_s(H, gamma)`.
pub fn phi_s(h_ratio: f64, gamma: f64) -> Result<f64, FlowFactorError> {
    let h = Ratio::new(h_ratio);
    Ok(GammaBracket::new(gamma)?.blend(|row| row.phi_s(&h)))
}

/// Roughness correction to the Couette shear stress, `Phi_fs(H, gamma)`.
pub fn phi_fs(h_ratio: f64, gamma: f64) -> Result<f64, FlowFactorError> {
    let h = Ratio::new(h_ratio);
    Ok(GammaBracket::new(gamma)?.blend(|row| row.phi_fs(&h)))
}

/// Pressure-gradient shear-stress factor, `phi_fp(H, gamma)`.
pub fn phi_fp(h_ratio: f64, gamma: f64) -> Result<f64, FlowFactorError> {
    let h = Ratio::new(h_ratio);
    Ok(GammaBracket::new(gamma)?.blend(|row| row.phi_fp(&h)))
}

/// Couette shear-stress factor `phi_f(H) = h <1/h_local>` (independent of
/// `gamma`), evaluated at `max(H, 0.5)`; see the module docs for the branches.
pub fn phi_f(h_ratio: f64) -> f64 {
    let z = h_ratio.max(H_MIN) / 3.0;
    if z <= 1.0 {
        let w = 1.0 - z * z;
        let p = -55.0 + z * (132.0 + z * (345.0 + z * (-160.0 + z * (-405.0 + z * (60.0 + 147.0 * z)))));
        (35.0 / 32.0) * z * (w * w * w * (300.0 * (z + 1.0)).ln() + p / 60.0)
    } else if z <= PHI_F_SERIES_Z {
        let w = 1.0 - z * z;
        // ln((z+1)/(z-1)) = ln(1 + 2/(z-1)), accurate as z -> 1+.
        let log = (2.0 / (z - 1.0)).ln_1p();
        (35.0 / 32.0) * z * (w * w * w * log + (z / 15.0) * (66.0 + z * z * (30.0 * z * z - 80.0)))
    } else {
        phi_f_series(z)
    }
}

/// `sum_{m>=0} 105 z^-2m / ((2m+1)(2m+3)(2m+5)(2m+7))` for `z > 1`: the
/// expansion of `(35/32) z Int (1-u^2)^3/(z+u) du` in the even moments of
/// `(1-u^2)^3`. At `z >= 2` the terms fall by at least 4 per step.
fn phi_f_series(z: f64) -> f64 {
    let s = 1.0 / (z * z);
    let mut sum = 1.0;
    let mut power = 1.0;
    for m in 1..64 {
        let k = (2 * m) as f64;
        power *= s;
        let term = 105.0 * power / ((k + 1.0) * (k + 3.0) * (k + 5.0) * (k + 7.0));
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// Mean gap and its slope for Gaussian composite roughness:
/// `(h_T / sigma, dh_T / dh)` at `H = h_ratio`, for every real `H`.
///
/// For `H >= 0`: `h_T/sigma = phi(H) + H (1 - Q(H))`, `Q(H) = erfc(H/sqrt2)/2`,
/// `phi` the standard normal density; all terms positive. For `H = -t < 0`:
/// `h_T/sigma = phi(t) - t Q(t)`, a difference of nearly equal numbers for
/// large `t`; written as `exp(-t^2/2) [1/sqrt(2 pi) - t erfcx(t/sqrt2)/2]` and,
/// for `t/sqrt2 > 4`, with Cody's asymptotic form
/// `erfcx(x) = (1/sqrt(pi) - r(x))/x` the bracket is exactly `r/sqrt2`: no
/// cancellation at all. Relative accuracy is better than `1e-13` for
/// `H > -38`; below that `h_T` underflows to 0.
pub fn mean_gap(h_ratio: f64) -> (f64, f64) {
    if h_ratio >= 0.0 {
        let x = h_ratio * std::f64::consts::FRAC_1_SQRT_2;
        let e = exp_neg_sq(x);
        let q = 0.5 * erfc_pos_with(x, e);
        (e * FRAC_1_SQRT_2PI + h_ratio * (1.0 - q), 1.0 - q)
    } else {
        let t = -h_ratio;
        let x = t * std::f64::consts::FRAC_1_SQRT_2;
        let e = exp_neg_sq(x);
        if x <= CODY_SMALL {
            let q = 0.5 * (1.0 - erf_small(x));
            (e * FRAC_1_SQRT_2PI - t * q, q)
        } else if x <= CODY_MID {
            let cx = erfcx_mid(x);
            (e * (FRAC_1_SQRT_2PI - 0.5 * t * cx), 0.5 * e * cx)
        } else {
            let r = cody_large_r(x);
            (e * r * std::f64::consts::FRAC_1_SQRT_2, 0.5 * e * (FRAC_1_SQRT_PI - r) / x)
        }
    }
}

/// Gaussian mean gap `h_T` for nominal gap `h` and RMS roughness `sigma`, m.
pub fn mean_gap_height(h: f64, sigma: f64) -> f64 {
    sigma * mean_gap(h / sigma).0
}

// ---------------------------------------------------------------------------
// Error function.
//
// Rust's std has no erf. The libm crate would do, but the film model needs
// erfc with *relative* accuracy deep in the tail (the mean gap in contact)
// and the special asymptotic form used in `mean_gap`, so the three rational
// approximations of W. J. Cody, "Rational Chebyshev approximations for the
// error function", Math. Comp. 23 (1969) 631-638 (coefficients as in his
// CALERF, netlib specfun) are coded here directly:
//
//   |x| <= 0.46875 : erf(x)   = x R_44(x^2)
//   0.46875 < x <= 4: erfcx(x) = R_88(x)                (erfcx = exp(x^2) erfc)
//   x > 4           : erfcx(x) = (1/sqrt(pi) - s R_55(s)) / x,   s = 1/x^2
//
// The approximations are good to about 1e-18; in double precision the result
// is within a few ulps (the tests hold erf to 2e-16 absolute and erfc to 1e-14
// relative up to x = 26 against 40-digit values). exp(-x^2) is formed from the
// exact square x^2 = hi + lo (Dekker's split), so the tail keeps its relative
// accuracy where x^2 is large.
// ---------------------------------------------------------------------------

const CODY_SMALL: f64 = 0.46875;
const CODY_MID: f64 = 4.0;

/// `erf(x)` for `|x| <= 0.46875`.
// Cody's coefficients as published (18 digits); the compiler rounds them.
#[allow(clippy::excessive_precision)]
#[inline]
fn erf_small(x: f64) -> f64 {
    // Numerator and denominator in descending powers of y = x^2.
    const P: [f64; 5] = [
        1.857_777_061_846_031_53e-1,
        3.161_123_743_870_565_60,
        1.138_641_541_510_501_56e2,
        3.774_852_376_853_020_21e2,
        3.209_377_589_138_469_47e3,
    ];
    const Q: [f64; 5] = [
        1.0,
        2.360_129_095_234_412_09e1,
        2.440_246_379_344_441_73e2,
        1.282_616_526_077_372_28e3,
        2.844_236_833_439_170_62e3,
    ];
    let y = x * x;
    x * horner(&P, y) / horner(&Q, y)
}

/// `erfcx(x) = exp(x^2) erfc(x)` for `0.46875 < x <= 4`.
// Cody's coefficients as published (18 digits); the compiler rounds them.
#[allow(clippy::excessive_precision)]
#[inline]
fn erfcx_mid(x: f64) -> f64 {
    const P: [f64; 9] = [
        2.153_115_354_744_038_46e-8,
        5.641_884_969_886_700_89e-1,
        8.883_149_794_388_375_94,
        6.611_919_063_714_162_95e1,
        2.986_351_381_974_001_31e2,
        8.819_522_212_417_690_90e2,
        1.712_047_612_634_070_58e3,
        2.051_078_377_826_071_47e3,
        1.230_339_354_797_997_25e3,
    ];
    const Q: [f64; 9] = [
        1.0,
        1.574_492_611_070_983_47e1,
        1.176_939_508_913_124_99e2,
        5.371_811_018_620_098_58e2,
        1.621_389_574_566_690_19e3,
        3.290_799_235_733_459_63e3,
        4.362_619_090_143_247_16e3,
        3.439_367_674_143_721_64e3,
        1.230_339_354_803_749_42e3,
    ];
    horner(&P, x) / horner(&Q, x)
}

/// Cody's `r(x) = s R_55(s)`, `s = 1/x^2`, with `erfcx(x) = (1/sqrt(pi) - r)/x`, `x > 4`.
// Cody's coefficients as published (18 digits); the compiler rounds them.
#[allow(clippy::excessive_precision)]
#[inline]
fn cody_large_r(x: f64) -> f64 {
    const P: [f64; 6] = [
        1.631_538_713_730_209_78e-2,
        3.053_266_349_612_323_44e-1,
        3.603_448_999_498_044_39e-1,
        1.257_817_261_112_292_46e-1,
        1.608_378_514_874_227_66e-2,
        6.587_491_615_298_378_03e-4,
    ];
    const Q: [f64; 6] = [
        1.0,
        2.568_520_192_289_822_42,
        1.872_952_849_923_460_47,
        5.279_051_029_514_284_12e-1,
        6.051_834_131_244_131_91e-2,
        2.335_204_976_268_691_85e-3,
    ];
    let s = 1.0 / (x * x);
    s * horner(&P, s) / horner(&Q, s)
}

/// Polynomial with coefficients in descending powers.
#[inline]
fn horner<const N: usize>(c: &[f64; N], x: f64) -> f64 {
    let mut acc = c[0];
    for &ci in &c[1..] {
        acc = acc * x + ci;
    }
    acc
}

/// `exp(-x^2)` without the rounding error of `x*x`: `x^2 = hi + lo` exactly
/// (Dekker), `exp(-hi) (1 - lo)` with `|lo| <= ulp(hi)/2`.
#[inline]
fn exp_neg_sq(x: f64) -> f64 {
    let hi = x * x;
    if hi.is_nan() || hi >= 746.0 {
        return 0.0; // underflows anyway; also keeps the split below finite
    }
    const SPLIT: f64 = 134_217_729.0; // 2^27 + 1
    let t = SPLIT * x;
    let xh = t - (t - x);
    let xl = x - xh;
    let lo = ((xh * xh - hi) + 2.0 * xh * xl) + xl * xl;
    (-hi).exp() * (1.0 - lo)
}

/// `erfc(x)` for `x >= 0` given `e = exp(-x^2)`.
#[inline]
fn erfc_pos_with(x: f64, e: f64) -> f64 {
    if x <= CODY_SMALL {
        1.0 - erf_small(x)
    } else if x <= CODY_MID {
        e * erfcx_mid(x)
    } else {
        e * (FRAC_1_SQRT_PI - cody_large_r(x)) / x
    }
}

// The error functions as whole functions of x. The flow factors call the
// kernels above directly (with the exponential they already hold); these
// assemble the same kernels for the accuracy tests against reference values,
// so they are compiled for tests only.

/// The error function, `erf(x) = (2/sqrt(pi)) Int_0^x exp(-t^2) dt`.
#[cfg(test)]
fn erf(x: f64) -> f64 {
    let y = x.abs();
    if y <= CODY_SMALL {
        erf_small(x)
    } else {
        let v = 1.0 - erfc_pos_with(y, exp_neg_sq(y));
        if x < 0.0 {
            -v
        } else {
            v
        }
    }
}

/// The complementary error function `1 - erf(x)`, with relative accuracy in
/// the tail (it underflows to 0 beyond `x = 26.6`).
#[cfg(test)]
fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    let y = x.abs();
    let c = erfc_pos_with(y, exp_neg_sq(y));
    if x < 0.0 {
        2.0 - c
    } else {
        c
    }
}

/// The scaled complementary error function `exp(x^2) erfc(x)` for `x >= 0`
/// (for `x < 0` it is `exp(x^2) erfc(x)` too, computed directly; it
/// overflows below `x = -26.6`).
#[cfg(test)]
fn erfcx(x: f64) -> f64 {
    if x < 0.0 {
        return (x * x).exp() * erfc(x);
    }
    if x <= CODY_SMALL {
        (x * x).exp() * (1.0 - erf_small(x))
    } else if x <= CODY_MID {
        erfcx_mid(x)
    } else {
        (FRAC_1_SQRT_PI - cody_large_r(x)) / x
    }
}

// ---------------------------------------------------------------------------
// The film model.
// ---------------------------------------------------------------------------

/// Patir-Cheng averaged film for Gaussian composite roughness.
///
/// * `sigma`: composite RMS roughness `sqrt(sigma_moving^2 + sigma_stationary^2)`, m.
/// * `gamma`: Peklenik number (ratio of the x and y correlation lengths;
///   `gamma > 1` means ridges along x, `gamma < 1` transverse ridges),
///   `1/9 <= gamma <= 9`, the same for both surfaces.
/// * `vr_moving`: `sigma_moving^2 / sigma^2`, the share of the roughness
///   variance carried by the moving (lower) surface; the stationary surface
///   has `1 - vr_moving`. In the piston frame the liner moves and the skirt is
///   stationary.
///
/// See the module docs for the coefficients, the signs and the clamps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatirCheng {
    sigma: f64,
    gamma: f64,
    vr_moving: f64,
    bx: GammaBracket,
    by: GammaBracket,
    /// `couette_height / h_T` at the clamp `H = 0.5`, used below it.
    couette_per_mean_gap_below_clamp: f64,
}

impl PatirCheng {
    /// A model with composite roughness `sigma` (m), Peklenik number `gamma`
    /// and moving-surface variance ratio `vr_moving` in `[0, 1]`.
    pub fn new(sigma: f64, gamma: f64, vr_moving: f64) -> Result<Self, FlowFactorError> {
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(FlowFactorError::InvalidSigma { sigma });
        }
        if !(0.0..=1.0).contains(&vr_moving) {
            return Err(FlowFactorError::InvalidVarianceRatio { vr_moving });
        }
        let bx = GammaBracket::new(gamma)?;
        let by = GammaBracket::new(1.0 / gamma).map_err(|_| FlowFactorError::GammaOutOfRange { gamma })?;
        let dvr = 2.0 * vr_moving - 1.0;
        let at_clamp = evaluate(&bx, &by, H_MIN);
        let mean_gap_at_clamp = mean_gap(H_MIN).0;
        Ok(Self {
            sigma,
            gamma,
            vr_moving,
            bx,
            by,
            couette_per_mean_gap_below_clamp: 1.0 + dvr * at_clamp.phi_s / mean_gap_at_clamp,
        })
    }

    /// A model from the two surfaces' own RMS roughnesses (m):
    /// `sigma = sqrt(s_m^2 + s_s^2)`, `vr_moving = s_m^2 / sigma^2`.
    pub fn from_surfaces(sigma_moving: f64, sigma_stationary: f64, gamma: f64) -> Result<Self, FlowFactorError> {
        for s in [sigma_moving, sigma_stationary] {
            if !(s.is_finite() && s >= 0.0) {
                return Err(FlowFactorError::InvalidSurfaceSigma { sigma: s });
            }
        }
        let sigma = sigma_moving.hypot(sigma_stationary);
        if sigma <= 0.0 {
            return Err(FlowFactorError::InvalidSigma { sigma });
        }
        let vr_moving = ((sigma_moving / sigma).powi(2)).clamp(0.0, 1.0);
        Self::new(sigma, gamma, vr_moving)
    }

    /// Composite RMS roughness, m.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// Peklenik number.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Variance ratio of the moving surface.
    pub fn vr_moving(&self) -> f64 {
        self.vr_moving
    }

    /// Variance ratio of the stationary surface, `1 - vr_moving`.
    pub fn vr_stationary(&self) -> f64 {
        1.0 - self.vr_moving
    }

    /// `Vr_moving - Vr_stationary`, the weight of `Phi_s` and `Phi_fs`.
    #[inline]
    pub fn variance_ratio_difference(&self) -> f64 {
        2.0 * self.vr_moving - 1.0
    }

    /// For `gamma < 1`, where the exponential pressure-flow form used above
    /// its clamp (`H >= 1`) would vanish if continued below it: the real `H`
    /// with `sum_rows w (1 - C exp(-r H)) = 0`. `1/phi_x` has its pole there,
    /// which is what a quadrature of `1/conductance_x` must keep clear of
    /// ([`crate::waviness`]). `None` when no row with `gamma < 1` takes part.
    pub fn pressure_flow_zero_ratio(&self) -> Option<f64> {
        let rows = [(&ROWS[self.bx.lo], 1.0 - self.bx.w_hi), (&ROWS[self.bx.hi], self.bx.w_hi)];
        if rows.iter().all(|(row, w)| *w == 0.0 || row.gamma >= 1.0) {
            return None;
        }
        // Only rows with gamma <= 1 can pair with a gamma < 1 row: all exponential.
        let f = |h: f64| rows.iter().map(|(row, w)| w * (1.0 - row.c * (-row.r * h).exp())).sum::<f64>();
        let (mut lo, mut hi) = (-20.0, H_MIN_EXPONENTIAL);
        if f(lo) > 0.0 || f(hi) <= 0.0 {
            return None;
        }
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// The factors at nominal gap `h` (m), clamped as documented.
    pub fn factors(&self, h: f64) -> FlowFactors {
        evaluate(&self.bx, &self.by, h / self.sigma)
    }
}

impl FilmModel for PatirCheng {
    #[inline]
    fn local(&self, h: f64) -> LocalFilm {
        let h_ratio = h / self.sigma;
        let f = evaluate(&self.bx, &self.by, h_ratio);
        let (mean_ratio, slope) = mean_gap(h_ratio);
        let dvr = self.variance_ratio_difference();
        // Powers of h at the clamp gap: frozen (positive) below 0.5 sigma.
        let hc = self.sigma * h_ratio.max(H_MIN);
        let hc3 = hc * hc * hc;
        let couette_ratio = if h_ratio >= H_MIN {
            mean_ratio + dvr * f.phi_s
        } else {
            mean_ratio * self.couette_per_mean_gap_below_clamp
        };
        LocalFilm {
            conductance_x: f.phi_x * hc3,
            conductance_y: f.phi_y * hc3,
            couette_height: self.sigma * couette_ratio,
            volume_height: self.sigma * mean_ratio,
            volume_rate_per_gap: slope,
            shear_moving: (f.phi_f - dvr * f.phi_fs) / hc,
            shear_stationary: (f.phi_f + dvr * f.phi_fs) / hc,
            shear_pressure_height: f.phi_fp * hc,
            flank_couette: 0.0,
            flank_pressure_height: 0.0,
            dissipation_couette: f.phi_f / hc,
            dissipation_cross: 0.0,
            dissipation_x: f.phi_x * hc3 / 12.0,
            dissipation_y: f.phi_y * hc3 / 12.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::waviness::gauss_legendre_rule;

    /// Composite Gauss-Legendre on `[a, b]` with `panels` equal panels.
    fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize, order: usize) -> f64 {
        let rule = gauss_legendre_rule(order);
        let w = (b - a) / panels as f64;
        let mut sum = 0.0;
        for k in 0..panels {
            let mid = a + (k as f64 + 0.5) * w;
            for &(x, wt) in &rule {
                sum += wt * f(mid + 0.5 * w * x);
            }
        }
        sum * 0.5 * w
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    /// 40-digit values from mpmath (independent arbitrary-precision code),
    /// kept at 20 digits.
    #[allow(clippy::excessive_precision)]
    const ERF_REFERENCE: [(f64, f64, f64); 14] = [
        (0.1, 0.112_462_916_018_284_892_2, 0.887_537_083_981_715_107_8),
        (0.3, 0.328_626_759_459_127_427_64, 0.671_373_240_540_872_572_36),
        (0.46875, 0.492_613_473_217_937_991_59, 0.507_386_526_782_062_008_41),
        (0.5, 0.520_499_877_813_046_537_68, 0.479_500_122_186_953_462_32),
        (0.75, 0.711_155_633_653_515_131_6, 0.288_844_366_346_484_868_4),
        (1.0, 0.842_700_792_949_714_869_34, 0.157_299_207_050_285_130_66),
        (1.5, 0.966_105_146_475_310_727_07, 0.033_894_853_524_689_272_933),
        (2.0, 0.995_322_265_018_952_734_16, 0.004_677_734_981_047_265_837_9),
        (3.0, 0.999_977_909_503_001_414_56, 2.209_049_699_858_544_137_3e-5),
        (3.999, 0.999_999_984_455_250_509, 1.554_474_949_099_500_563e-8),
        (4.0, 0.999_999_984_582_742_099_72, 1.541_725_790_028_001_885_2e-8),
        (4.5, 0.999_999_999_803_383_955_85, 1.966_160_441_542_887_476_3e-10),
        (5.0, 0.999_999_999_998_462_540_21, 1.537_459_794_428_034_850_2e-12),
        (6.0, 0.999_999_999_999_999_978_48, 2.151_973_671_249_891_311_7e-17),
    ];
    #[allow(clippy::excessive_precision)]
    const ERFC_TAIL_REFERENCE: [(f64, f64); 5] = [
        (8.0, 1.122_429_717_298_292_708e-29),
        (10.0, 2.088_487_583_762_544_757e-45),
        (15.0, 7.212_994_172_451_206_666_6e-100),
        (20.0, 5.395_865_611_607_900_928_9e-176),
        (26.0, 5.663_192_408_856_142_846_5e-296),
    ];

    /// erf to 2e-16 absolute (one ulp near 1) and erfc to 1e-14 relative
    /// against mpmath, on both sides of Cody's interval boundaries.
    #[test]
    fn erf_matches_reference_values() {
        for &(x, e, c) in &ERF_REFERENCE {
            assert!((erf(x) - e).abs() <= 2e-16, "erf({x}) = {} vs {e}", erf(x));
            assert!((erf(-x) + e).abs() <= 2e-16, "erf odd at {x}");
            assert!(rel(erfc(x), c) <= 1e-14, "erfc({x}) = {:e} vs {c:e}", erfc(x));
            assert!(rel(erfc(-x), 2.0 - c) <= 1e-15, "erfc(-{x})");
            assert!(rel(erfcx(x), c * (x * x).exp()) <= 1e-14, "erfcx({x})");
        }
        for &(x, c) in &ERFC_TAIL_REFERENCE {
            assert!(rel(erfc(x), c) <= 1e-14, "erfc({x}) = {:e} vs {c:e}", erfc(x));
        }
        assert_eq!(erf(0.0), 0.0);
        assert_eq!(erfc(40.0), 0.0);
        assert_eq!(erfc(-40.0), 2.0);
        assert_eq!(erf(1e300), 1.0);
    }

    /// Cross-check of erf against its all-positive series
    /// `erf(x) = (2/sqrt pi) x e^{-x^2} sum (2x^2)^n / (2n+1)!!` on a dense
    /// grid. Both are within about 3 ulp of the truth (the series sums
    /// without cancellation, but over up to 60 terms), so 1e-15 absolute.
    #[test]
    fn erf_matches_positive_series() {
        for i in 1..=300 {
            let x = i as f64 * 0.01;
            let mut term = 1.0;
            let mut sum = 1.0;
            let mut n = 0.0;
            while term > 1e-18 * sum {
                n += 1.0;
                term *= 2.0 * x * x / (2.0 * n + 1.0);
                sum += term;
            }
            let series = 2.0 * FRAC_1_SQRT_PI * x * (-x * x).exp() * sum;
            assert!((erf(x) - series).abs() <= 1e-15, "x = {x}: {} vs {series}", erf(x));
        }
    }

    /// The table of VALIDATION.md, transcribed a second time (as text) so a
    /// typo in `ROWS` cannot hide: every factor is recomputed from the
    /// published formulas with these constants and must match to 1e-14.
    const VALIDATION_TABLE: &str = "
        | 1/9 | 1.48 | 0.42 | 2.046 | 1.12 | 0.78 | 0.03 | 1.856 | 14.1 | 2.45 | 2.30 | 0.10 |
        | 1/6 | 1.38 | 0.42 | 1.962 | 1.08 | 0.77 | 0.03 | 1.754 | 13.4 | 2.42 | 2.30 | 0.10 |
        | 1/3 | 1.18 | 0.42 | 1.858 | 1.01 | 0.76 | 0.03 | 1.561 | 12.3 | 2.32 | 2.30 | 0.10 |
        | 1 | 0.90 | 0.56 | 1.899 | 0.98 | 0.92 | 0.05 | 1.126 | 11.1 | 2.31 | 2.38 | 0.11 |
        | 3 | 0.225 | 1.5 | 1.560 | 0.85 | 1.13 | 0.08 | 0.556 | 9.8 | 2.25 | 2.80 | 0.18 |
        | 6 | 0.520 | 1.5 | 1.290 | 0.62 | 1.09 | 0.08 | 0.388 | 10.1 | 2.25 | 2.90 | 0.18 |
        | 9 | 0.870 | 1.5 | 1.011 | 0.54 | 1.07 | 0.08 | 0.295 | 8.7 | 2.15 | 2.97 | 0.18 |";
    /// (D, s) of phi_fp from VALIDATION.md, same gamma order.
    const VALIDATION_FP: [(f64, f64); 7] =
        [(1.51, 0.52), (1.51, 0.54), (1.47, 0.58), (1.40, 0.66), (0.98, 0.79), (0.97, 0.91), (0.73, 0.91)];

    fn parse_table() -> Vec<[f64; 12]> {
        VALIDATION_TABLE
            .lines()
            .filter(|l| l.contains('|'))
            .map(|l| {
                let cells: Vec<f64> = l
                    .split('|')
                    .map(str::trim)
                    .filter(|c| !c.is_empty())
                    .map(|c| match c.split_once('/') {
                        Some((n, d)) => n.parse::<f64>().unwrap() / d.parse::<f64>().unwrap(),
                        None => c.parse().unwrap(),
                    })
                    .collect();
                cells.try_into().unwrap()
            })
            .collect()
    }

    #[test]
    fn table_values_reproduced_at_tabulated_gammas() {
        let table = parse_table();
        assert_eq!(table.len(), 7);
        for (k, row) in table.iter().enumerate() {
            let [g, c, r, a1c, a1, a2, a3, a2c, a3c, a4, a5, a6] = *row;
            let (d, s) = VALIDATION_FP[k];
            for &h in &[1.0, 1.3, 2.0, 3.0, 4.5, 5.0, 5.5, 6.0, 6.9, 8.0, 12.0] {
                let px = if g <= 1.0 { 1.0 - c * (-r * h).exp() } else { 1.0 + c * h.powf(-r) };
                let ps =
                    if h <= 5.0 { a1c * h.powf(a1) * (-a2 * h + a3 * h * h).exp() } else { a2c * (-0.25 * h).exp() };
                let pfp = 1.0 - d * (-s * h).exp();
                assert!(rel(phi_x(h, g).unwrap(), px) < 1e-14, "phi_x gamma {g} H {h}");
                assert!(rel(phi_s(h, g).unwrap(), ps) < 1e-14, "phi_s gamma {g} H {h}");
                assert!(rel(phi_fp(h, g).unwrap(), pfp) < 1e-14, "phi_fp gamma {g} H {h}");
                if h <= 7.0 {
                    let pfs = a3c * h.powf(a4) * (-a5 * h + a6 * h * h).exp();
                    assert!(rel(phi_fs(h, g).unwrap(), pfs) < 1e-14, "phi_fs gamma {g} H {h}");
                }
            }
        }
    }

    /// phi_y(gamma) = phi_x(1/gamma), at tabulated and interpolated gamma
    /// (exact: the same row arithmetic; tolerance only for ln/exp of 1/gamma).
    #[test]
    fn phi_y_is_phi_x_at_inverse_gamma() {
        for &g in &[1.0 / 9.0, 0.2, 1.0 / 3.0, 0.7, 1.0, 2.0, 3.0, 4.5, 9.0] {
            for &h in &[0.2, 0.5, 0.8, 1.5, 3.0, 10.0] {
                let ff = flow_factors(h, g).unwrap();
                assert!(rel(ff.phi_y, phi_x(h, 1.0 / g).unwrap()) < 1e-14);
                assert!(rel(phi_y(h, g).unwrap(), phi_x(h, 1.0 / g).unwrap()) < 1e-14);
                assert_eq!(ff.phi_x, phi_x(h, g).unwrap());
            }
        }
    }

    #[test]
    fn gamma_outside_table_is_rejected() {
        for &g in &[0.1, 10.0, 0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(phi_x(1.0, g), Err(FlowFactorError::GammaOutOfRange { .. })), "{g}");
            assert!(PatirCheng::new(1e-6, g, 0.5).is_err());
        }
        assert!(matches!(PatirCheng::new(0.0, 1.0, 0.5), Err(FlowFactorError::InvalidSigma { .. })));
        assert!(matches!(PatirCheng::new(1e-6, 1.0, 1.5), Err(FlowFactorError::InvalidVarianceRatio { .. })));
        assert!(PatirCheng::from_surfaces(0.0, 0.0, 1.0).is_err());
        assert!(PatirCheng::new(1e-6, 1.0 / 9.0, 0.5).is_ok());
        assert!(PatirCheng::new(1e-6, 9.0, 0.5).is_ok());
    }

    /// Linear interpolation in ln gamma: at the geometric mean of two rows the
    /// value is the arithmetic mean of the rows' values (to rounding), and the
    /// interpolant is continuous at tabulated gammas (1e-10 over a 1e-12
    /// relative step in gamma: the slope in ln gamma is O(1)).
    #[test]
    fn gamma_interpolation_is_linear_in_log_gamma_and_continuous() {
        for w in TABULATED_GAMMAS.windows(2) {
            let gm = (w[0] * w[1]).sqrt();
            for &h in &[0.7, 1.5, 4.0, 6.0, 9.0] {
                for f in [phi_x, phi_s, phi_fs, phi_fp] {
                    let mid = 0.5 * (f(h, w[0]).unwrap() + f(h, w[1]).unwrap());
                    assert!((f(h, gm).unwrap() - mid).abs() < 1e-13 * mid.abs().max(1.0));
                }
            }
        }
        for &g in &TABULATED_GAMMAS[1..6] {
            for &h in &[0.7, 2.0, 6.0] {
                for f in [phi_x, phi_s, phi_fs, phi_fp] {
                    let a = f(h, g * (1.0 - 1e-11)).unwrap();
                    let b = f(h, g * (1.0 + 1e-11)).unwrap();
                    assert!((a - b).abs() < 1e-10, "gamma {g} H {h}");
                }
            }
        }
    }

    /// Every factor tends to its smooth-surface value. The slowest is the
    /// power form 1 + C H^-r with r = 1.5 (|phi_x - 1| = 0.87e-6 at H = 1e4);
    /// phi_f - 1 ~ 1/H^2. Deviations must also shrink monotonically.
    #[test]
    fn factors_tend_to_smooth_values() {
        for &g in &[1.0 / 9.0, 0.25, 1.0, 2.0, 9.0] {
            let mut last = [f64::INFINITY; 6];
            for &h in &[10.0, 30.0, 100.0, 1e3, 1e4] {
                let f = flow_factors(h, g).unwrap();
                let dev = [
                    (f.phi_x - 1.0).abs(),
                    (f.phi_y - 1.0).abs(),
                    f.phi_s.abs(),
                    (f.phi_f - 1.0).abs(),
                    f.phi_fs.abs(),
                    (f.phi_fp - 1.0).abs(),
                ];
                for i in 0..6 {
                    assert!(dev[i] <= last[i], "factor {i} gamma {g} H {h}");
                }
                last = dev;
            }
            for d in last {
                assert!(d < 1e-6, "gamma {g}: {last:?}");
            }
        }
        assert!((phi_f(1e4) - 1.0 - 1e-8).abs() < 1e-15);
    }

    /// Continuity at the breakpoints.
    /// * Phi_s at H = 5: the two forms are independent fits; the table's A2
    ///   (three decimals, half-unit 0.0005/0.295 = 1.7e-3 relative) was chosen
    ///   to join them, so 2e-3 relative is the precision of the data and a
    ///   mistyped constant (0.284 for 0.295 at gamma = 9 would jump 4%) fails.
    /// * Phi_fs at H = 7 and the clamps: continuous by construction (1e-9
    ///   across a step of 1e-10 in H).
    /// * phi_f at z = 1: both closed forms give 7/6 (to rounding, 1e-14);
    ///   at the series switch z = 2 the closed form has lost ~2 digits to
    ///   cancellation, so 1e-13.
    #[test]
    fn continuity_at_breakpoints() {
        let eps = 1e-10;
        for &g in &TABULATED_GAMMAS {
            let below = phi_s(5.0, g).unwrap();
            let above = phi_s(5.0 + eps, g).unwrap();
            assert!(rel(above, below) < 2e-3, "Phi_s jump at H=5, gamma {g}: {below} {above}");
            let below = phi_fs(7.0, g).unwrap();
            let above = phi_fs(7.0 + eps, g).unwrap();
            assert!((above - below).abs() < 1e-9, "Phi_fs jump at H=7, gamma {g}");
            for f in [phi_x, phi_y, phi_s, phi_fs, phi_fp] {
                for &hb in &[H_MIN, H_MIN_EXPONENTIAL] {
                    assert!((f(hb - eps, g).unwrap() - f(hb + eps, g).unwrap()).abs() < 1e-9);
                }
            }
        }
        assert!((phi_f(3.0) - 7.0 / 6.0).abs() < 1e-14);
        assert!((phi_f(3.0 * (1.0 + 1e-12)) - 7.0 / 6.0).abs() < 1e-11);
        assert!((phi_f(3.0 * (1.0 - 1e-12)) - 7.0 / 6.0).abs() < 1e-11);
        // Series against the closed form where both are usable.
        for &z in &[2.0, 2.5, 3.0] {
            let w = 1.0f64 - z * z;
            let closed = (35.0 / 32.0)
                * z
                * (w * w * w * ((z + 1.0) / (z - 1.0)).ln() + (z / 15.0) * (66.0 + z * z * (30.0 * z * z - 80.0)));
            assert!(rel(phi_f_series(z), closed) < 1e-12, "z {z}: {} {closed}", phi_f_series(z));
        }
        assert!(rel(phi_f(3.0 * PHI_F_SERIES_Z * (1.0 + 1e-15)), phi_f(3.0 * PHI_F_SERIES_Z)) < 1e-13);
    }

    /// phi_f against its defining integrals, computed by quadrature.
    /// * z > 1: (35/32) z Int_{-1}^1 (1-u^2)^3/(z+u) du (smooth integrand).
    /// * z <= 1: P(z)/60 is Int_0^{1+z} [(1-(v-z)^2)^3 - (1-z^2)^3]/v dv (the
    ///   film part of Patir-Cheng's integral once the ln term is split off).
    ///   Tolerance 1e-13: 40 panels of 20-point Gauss on polynomials are exact.
    #[test]
    fn phi_f_matches_its_defining_integrals() {
        for &h in &[3.3, 4.0, 6.0, 9.0, 20.0, 30.0, 60.0] {
            let z: f64 = h / 3.0;
            let int = integrate(|u| (1.0 - u * u).powi(3) / (z + u), -1.0, 1.0, 40, 20);
            assert!(rel(phi_f(h), 35.0 / 32.0 * z * int) < 1e-13, "H {h}");
        }
        for &h in &[0.5, 0.9, 1.5, 2.2, 3.0] {
            let z: f64 = h / 3.0;
            let w = 1.0 - z * z;
            let poly = integrate(|v| ((1.0 - (v - z).powi(2)).powi(3) - w * w * w) / v, 0.0, 1.0 + z, 40, 20);
            let expected =
                35.0 / 32.0 * z * (w * w * w * (1.0 + z).ln() - w * w * w * (PHI_F_CONTACT_GAP / 3.0).ln() + poly);
            assert!(rel(phi_f(h), expected) < 1e-13, "H {h}: {} {expected}", phi_f(h));
        }
    }

    /// h_T against direct quadrature of Int max(H + d, 0) phi(d) dd; relative
    /// 1e-12 (quadrature converged to ~1e-15, cancellation-free evaluation).
    /// Limits: h_T = sigma/sqrt(2 pi) at H = 0 exactly, h_T -> h for large H.
    #[test]
    fn mean_gap_matches_gaussian_integral() {
        let density = |d: f64| FRAC_1_SQRT_2PI * (-0.5 * d * d).exp();
        for &h in &[-8.0f64, -6.0, -5.0, -3.0, -1.0, -0.3, 0.0, 0.3, 0.5, 1.0, 2.0, 3.0, 6.0] {
            let lo = -h;
            let hi = lo.max(0.0) + 40.0;
            let reference = integrate(|d| (h + d) * density(d), lo, hi, 400, 20);
            let slope_reference = integrate(density, lo, hi, 400, 20);
            let (ratio, slope) = mean_gap(h);
            assert!(rel(ratio, reference) < 1e-12, "H {h}: {ratio:e} vs {reference:e}");
            assert!(rel(slope, slope_reference) < 1e-12, "H {h}: {slope:e} vs {slope_reference:e}");
        }
        assert!((mean_gap(0.0).0 - FRAC_1_SQRT_2PI).abs() < 1e-16);
        assert!((mean_gap(0.0).1 - 0.5).abs() < 1e-16);
        for &h in &[8.0, 10.0, 40.0, 1e3] {
            assert!(rel(mean_gap(h).0, h) < 1e-15);
        }
        assert!(mean_gap(-30.0).0 > 0.0 && mean_gap(-30.0).0.is_finite());
        assert_eq!(mean_gap(-1e3).0, 0.0);
        assert!(rel(mean_gap_height(2e-6, 1e-6), 1e-6 * mean_gap(2.0).0) < 1e-15);
    }

    /// The film model: finite, positive conductances and heights for every h
    /// (including contact), smooth limit for large h, equal roughness cancels
    /// the shear-flow terms, and the sign convention of the roughness terms.
    #[test]
    fn patir_cheng_film_is_regular_and_has_the_right_limits() {
        let sigma = 0.4e-6;
        for &g in &[1.0 / 9.0, 0.5, 1.0, 3.0, 9.0] {
            for &vr in &[0.0, 0.3, 0.5, 1.0] {
                let m = PatirCheng::new(sigma, g, vr).unwrap();
                for i in -400..=400 {
                    let h = sigma * i as f64 * 0.05;
                    let f = m.local(h);
                    for v in [f.conductance_x, f.conductance_y, f.couette_height, f.shear_pressure_height] {
                        assert!(v.is_finite() && v > 0.0, "gamma {g} vr {vr} h {h}: {f:?}");
                    }
                    assert!(f.volume_height.is_finite() && f.volume_height > 0.0);
                    assert!((0.0..=1.0).contains(&f.volume_rate_per_gap));
                    assert!(f.shear_moving > 0.0 && f.shear_stationary > 0.0, "gamma {g} vr {vr} h {h}: {f:?}");
                }
                // Continuity of the Couette height across the clamp.
                let a = m.local(sigma * (H_MIN - 1e-10)).couette_height;
                let b = m.local(sigma * (H_MIN + 1e-10)).couette_height;
                assert!(rel(a, b) < 1e-9);
                // Smooth limit: slowest term C H^-1.5 = 3e-8 at H = 1e5.
                let h = 1e5 * sigma;
                let f = m.local(h);
                let s = LocalFilm::smooth(h);
                for (x, y) in [
                    (f.conductance_x, s.conductance_x),
                    (f.conductance_y, s.conductance_y),
                    (f.couette_height, s.couette_height),
                    (f.volume_height, s.volume_height),
                    (f.volume_rate_per_gap, s.volume_rate_per_gap),
                    (f.shear_moving, s.shear_moving),
                    (f.shear_stationary, s.shear_stationary),
                    (f.shear_pressure_height, s.shear_pressure_height),
                    (f.dissipation_couette, s.dissipation_couette),
                    (f.dissipation_x, s.dissipation_x),
                    (f.dissipation_y, s.dissipation_y),
                ] {
                    assert!(rel(x, y) < 1e-6, "gamma {g} vr {vr}: {x} {y}");
                }
            }
            let equal = PatirCheng::new(sigma, g, 0.5).unwrap();
            let moving_rough = PatirCheng::new(sigma, g, 1.0).unwrap();
            let stationary_rough = PatirCheng::new(sigma, g, 0.0).unwrap();
            for &hr in &[0.8, 2.0, 4.0] {
                let h = hr * sigma;
                let e = equal.local(h);
                assert!(rel(e.couette_height, e.volume_height) < 1e-15);
                assert!(rel(e.shear_moving, e.shear_stationary) < 1e-15);
                // A rough moving surface drags extra oil; a rough stationary
                // one holds it back and takes less Couette shear.
                assert!(moving_rough.local(h).couette_height > e.volume_height);
                let s = stationary_rough.local(h);
                assert!(s.couette_height < s.volume_height);
                assert!(s.shear_stationary < s.shear_moving);
            }
        }
        let m = PatirCheng::from_surfaces(0.3e-6, 0.4e-6, 1.0).unwrap();
        assert!(rel(m.sigma(), 0.5e-6) < 1e-15 && rel(m.vr_moving(), 0.36) < 1e-14);
        assert!(rel(m.vr_stationary(), 0.64) < 1e-14);
        let f = m.local(-1.0);
        assert!(f.conductance_x > 0.0 && f.volume_height == 0.0 && f.couette_height == 0.0);
    }

    /// volume_rate_per_gap is d(volume_height)/dh: central difference with
    /// step 1e-5 sigma, truncation ~1e-10, so 1e-8 relative.
    #[test]
    fn volume_rate_is_derivative_of_mean_gap() {
        let sigma = 1e-6;
        let m = PatirCheng::new(sigma, 3.0, 0.2).unwrap();
        for i in -30..=60 {
            let h = sigma * (i as f64 * 0.1 + 0.013);
            let d = 1e-5 * sigma;
            let fd = (m.local(h + d).volume_height - m.local(h - d).volume_height) / (2.0 * d);
            let slope = m.local(h).volume_rate_per_gap;
            assert!((fd - slope).abs() < 1e-8 * slope.max(1e-3), "h/sigma {}: {fd} {slope}", h / sigma);
        }
    }

    /// Timing for the report only (not asserted).
    #[test]
    fn timing_of_local() {
        let n = 200_000;
        for &g in &[1.0, 2.0] {
            let m = PatirCheng::new(0.5e-6, g, 0.3).unwrap();
            let start = std::time::Instant::now();
            let mut acc = 0.0;
            for i in 0..n {
                let h = 0.5e-6 * (0.1 + (i % 1000) as f64 * 0.006);
                acc += std::hint::black_box(m.local(std::hint::black_box(h))).conductance_x;
            }
            let ns = start.elapsed().as_nanos() as f64 / n as f64;
            println!("PatirCheng::local gamma {g}: {ns:.1} ns/call (checksum {acc:e})");
        }
    }
}
