//! Homogenised film coefficients of a periodic transverse waviness.
//!
//! # The wave
//!
//! Machining grooves run across the sliding direction x and repeat in x with a
//! wavelength far below the grid spacing, so the solver cannot resolve them;
//! it sees their exact homogenised coefficients instead. Inside one
//! wavelength, with `xi` in `[0, 1)` the position as a fraction of it, the
//! local gap is
//!
//! ```text
//! h(xi) = max(h + w(xi), cut_gap)
//! w(xi) = A (2 xi - 1)          sawtooth: ramp from -A to +A, then a drop
//! w(xi) = A sin(2 pi xi)        sinusoid
//! ```
//!
//! `h` is the nominal gap to the wave's mean line (`<w> = 0`), `A` the
//! amplitude. The waviness sits on the **stationary** surface (the skirt in the
//! piston frame); the lower surface slides at `U` in +x. The film inside the
//! wavelength is any inner [`FilmModel`] evaluated at the local gap (smooth
//! surfaces, or Patir-Cheng roughness riding on the waviness), with local
//! conductance `g = conductance_x`, Couette height `hc`, shear coefficients
//! `S_m`, `S_s` and pressure-shear height `Hp`. `<.>` is the mean over `xi`.
//!
//! # Homogenisation (x-flow through the grooves)
//!
//! Over a wavelength the film is quasi-steady and one-dimensional in x, so
//! the flux is the same at every `xi`:
//!
//! ```text
//! q = - g p'/(12 mu) + (U/2) hc          =>   p'(xi) = 12 mu (U hc/2 - q) / g
//! ```
//!
//! The mean gradient the solver sees is `G = <p'>`; solving for `q`,
//!
//! ```text
//! q = - G/(12 mu <1/g>) + (U/2) <hc/g>/<1/g>
//! conductance_x  = 1/<1/g>            couette_height = C_e = <hc/g>/<1/g>
//! p'(xi) = 6 mu U (hc - C_e)/g + G (1/g)/<1/g>
//! ```
//!
//! Along the grooves (y) the gradient is the same at every `xi` and the
//! conductances add in parallel: `conductance_y = <g_y>`. The stored oil is
//! `volume_height = <hv>` and, because the cut-off local gap stops moving,
//! `volume_rate_per_gap = d<hv>/dh = <dhv/dh [h + w > cut_gap]>`.
//!
//! # Shear
//!
//! The local tractions are `tau_m = -mu U S_m - (Hp/2) p'` and
//! `tau_s = +mu U S_s - (Hp/2) p'`. Averaging them with the `p'(xi)` above:
//!
//! ```text
//! <tau_m> = - mu U ( <S_m> + 3 X ) - (Hp_e/2) G
//! <tau_s> = + mu U ( <S_s> - 3 X ) - (Hp_e/2) G
//! X       = <Hp (hc - C_e)/g> = <Hp hc/g> - C_e <Hp/g>
//! Hp_e    = <Hp/g>/<1/g>
//! ```
//!
//! so `shear_moving = <S_m> + 3X`, `shear_stationary = <S_s> - 3X`,
//! `shear_pressure_height = Hp_e`. For a smooth inner film (`g = h^3`,
//! `hc = Hp = h`, `S = 1/h`):
//!
//! ```text
//! conductance_x = 1/<h^-3>                 couette_height = <h^-2>/<h^-3>
//! shear_moving  = 4<h^-1> - 3<h^-2>^2/<h^-3>
//! shear_stationary = 3<h^-2>^2/<h^-3> - 2<h^-1>
//! shear_pressure_height = <h^-2>/<h^-3>
//! ```
//!
//! `shear_stationary` may be negative for deep grooves (recirculation in the
//! grooves drags the stationary surface forwards); that is physics, not a bug.
//! It is only the *wall* shear: the grooves' flanks take pressure too.
//!
//! # Flanks
//!
//! The pressure on the groove flanks pushes the stationary surface along x
//! with `-<p dw/dxi>` per unit area (the sawtooth's vertical drop included).
//! With `p = P + G x + p~` (`p~` periodic) and `w = u - <u>` the local gap's
//! departure from its mean, integration by parts over a wavelength gives
//! `<w p'>`, which with `p'(xi)` above is
//!
//! ```text
//! tau_flank = mu U flank_couette + G flank_pressure_height
//! flank_couette         = 6 ( <w hc/g> - C_e <w/g> )
//! flank_pressure_height = <w/g> / <1/g>
//! ```
//!
//! (the cut included: its gap is `cut_gap`). For a smooth inner film this
//! is `6 X` and `C_e - <u>`, and the wall shears and the flank then satisfy
//! the axial momentum balance of the wavelength, `<tau_m> + <tau_s> +
//! tau_flank = -<u> G`, as the module docs of [`crate::film_model`] require.
//!
//! # Dissipation
//!
//! With the inner film's dissipation `Phi(u) = mu U^2 d_c + U p' d_x + p'^2
//! d_p / mu` at every point of the wave and `p' = mu U a + G b`, `a = 6 (hc
//! - C_e)/g`, `b = (1/g)/<1/g>`, the mean over the lubricated part is
//!
//! ```text
//! dissipation_couette = <d_c> + <d_x a> + <d_p a^2>
//! dissipation_cross   = <d_x b> + 2 <d_p a b>
//! dissipation_x       = <d_p b^2>           dissipation_y = <d_y>
//! ```
//!
//! For a smooth inner film the cross term vanishes (`<(u - C_e)/u^3> = 0`
//! defines `C_e`), `dissipation_x = conductance_x / 12` and
//! `dissipation_couette = <u^-1> + 3 <(u - C_e)^2 / u^3>`.
//!
//! # Contact (the cut)
//!
//! Where the wave's crests would close the gap below `cut_gap`, the local gap
//! is held at `cut_gap`: that part of the wavelength is contact, its load
//! belongs to the contact crate ([`WavyFilmModel::contact_fraction`] tells how much
//! of the wavelength it is). It still enters the flow averages at `cut_gap`
//! (a positive floor, so `conductance_x >= g(cut_gap) > 0` and the solver's
//! system stays regular, while a touching ridge nearly seals the groove, as it
//! should), but it is left out of the shear averages (its `S`, `Hp` count as
//! 0): the traction there is boundary friction, and the film value
//! `mu U / cut_gap` of a smooth inner model would be a numerical artefact
//! many times the real film shear. Without contact the formulas above hold
//! unchanged.
//!
//! The default cut gap is [`DEFAULT_CUT_GAP`] = 1 nm, the same floor as
//! [`Smooth::default`](crate::film_model::Smooth): a molecular film thickness,
//! far below any gap the film solver should resolve, but positive.
//!
//! # Assumptions
//!
//! The wave is on the stationary surface, so the gap pattern is steady in the
//! frame where the averages are taken and the one-dimensional flux balance is
//! exact (a wave on the moving surface would make it unsteady). The film is
//! full across the wavelength: cavitation inside a groove is not resolved,
//! the solver's film fraction multiplies the homogenised Couette height (and
//! the Couette shear, flank and dissipation) as it would a smooth one. Where
//! the macro pressure stands well above the groove's own pressure swing
//! (about `6 mu U lambda |hc - C_e| / g` over a wavelength) no groove can
//! cavitate. Where it does not, the grooves' diverging flanks cavitate and
//! this full-film homogenisation overstates their drag and transport (a
//! groove-resolved JFO strip at 20 um, 10 um sawtooth, 10 m/s, flooded and
//! at ambient pressure feels half the liner force); homogenising with
//! cavitating cells is not done yet.
//!
//! # Quadrature
//!
//! The averages are integrals over one wavelength, evaluated by composite
//! 10-point Gauss-Legendre quadrature, split at the cut point and graded
//! towards the singularity that limits the accuracy: the power laws (`h^-3`,
//! ...) of the inner film blow up where the local gap reaches their pole
//! (zero for a smooth film). Each panel is [`PANEL_REACH`] = 1 times as wide
//! as its start's distance from that point, so the rule always sees it at
//! least one panel width outside (a Bernstein ellipse parameter of at least
//! `3 + sqrt 8`) however close the crests come, and the number of panels
//! grows only with the logarithm of the gap range.
//!
//! * Sawtooth: `xi` is uniform in the local gap `u = h + w`, so panels run in
//!   `u` with ends in ratio 2 (for a pole at 0), from `max(h - A, cut_gap)`
//!   to `h + A`.
//! * Sinusoid: the variable is the phase `phi = 2 pi xi + pi/2` over the half
//!   period `[0, pi]` from trough to crest (the other half is its mirror
//!   image), with `u = (h - A) + 2 A sin^2(phi/2)` (free of cancellation near
//!   the trough). A pole at gap `p` is reached where `cos(phi) = (h - p)/A`:
//!   at `phi = +-i acosh((h-p)/A)` when the trough stays above it, at a real
//!   phase below the panel otherwise; panel widths are measured from there.
//!
//! What the inner model looks like is told by [`QuadratureHints`]: its pole,
//! the gap scale below which it is smooth, its kinks (panels end exactly
//! there) and an onset with a one-sided weak singularity (panels are graded
//! away from it). [`QuadratureHints::power_law`] (the default) fits a smooth
//! film; [`QuadratureHints::patir_cheng`] (set by [`WavyFilmModel::rough`]) knows
//! the clamps, breakpoints and the pole of `1/phi_x` of the roughness model.
//!
//! The order was chosen by the convergence test in this module (orders 4 to
//! 12 against the closed forms over trough clearances `1e-6 A` to `1e3 A`):
//! order 8 misses the 1e-10 target (worst 6e-10), order 10 reaches 8e-12.
//! A call costs 10 inner evaluations for a mild sawtooth (20 for a mild
//! sinusoid) up to about 110 when crests touch at the 1 nm default cut, so
//! 0.1 to 2 us over a smooth film and 1 to 8 us over Patir-Cheng roughness
//! (about 60-90 ns per roughness evaluation).

use crate::film_model::{FilmModel, LocalFilm};
use crate::flow_factors::{PatirCheng, H_MIN, H_MIN_EXPONENTIAL, PHI_FS_BREAK, PHI_S_BREAK};
use std::f64::consts::{FRAC_PI_2, PI};

/// Errors of the waviness model.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum WavinessError {
    /// The wave amplitude must be finite and non-negative.
    #[error("waviness amplitude {amplitude} m must be finite and non-negative")]
    InvalidAmplitude {
        /// The rejected amplitude, m.
        amplitude: f64,
    },
    /// The cut-off gap must be positive and finite (it keeps the film regular).
    #[error("waviness cut-off gap {cut_gap} m must be positive and finite")]
    InvalidCutGap {
        /// The rejected cut-off gap, m.
        cut_gap: f64,
    },
    /// Quadrature hints out of range.
    #[error("invalid quadrature hints: {reason}")]
    InvalidHints {
        /// What is wrong.
        reason: &'static str,
    },
}

/// Default cut-off gap where wave crests touch, m (see the module docs).
pub const DEFAULT_CUT_GAP: f64 = 1e-9;

/// Width of a quadrature panel relative to its distance from the nearest
/// singularity of the local power laws (see the module docs).
pub const PANEL_REACH: f64 = 1.0;

/// Panel budget per average; only absurd gap ranges (1e-300 to 1e300) reach it.
const MAX_PANELS: usize = 4096;

/// Shape of one wavelength of the waviness.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WaveProfile {
    /// Linear ramp from `-A` to `+A` over the wavelength, then a drop.
    Sawtooth,
    /// `A sin(2 pi xi)`.
    Sinusoid,
}

/// The film model of a periodic transverse waviness of amplitude `amplitude`
/// on the stationary surface, with the film inside each wavelength given by
/// `inner` (the homogenised film over the grooves; their geometry for crest
/// contact is the contact crate's `Waviness`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WavyFilmModel<M: FilmModel> {
    profile: WaveProfile,
    amplitude: f64,
    inner: M,
    cut_gap: f64,
    hints: QuadratureHints,
}

/// Most kinks a [`QuadratureHints`] can carry.
pub const MAX_KINKS: usize = 8;

/// What the wave quadrature needs to know about the inner film model: where
/// its coefficients are singular and where they have kinks, as local gaps.
///
/// * `pole_gap`: the local gap at which the coefficients blow up (0 for the
///   power laws of a smooth film); panels are graded towards it.
/// * `smooth_scale`: no coefficient varies on a shorter gap scale than this
///   (0 for a smooth film; `0.5 sigma` for Patir-Cheng, frozen below the
///   clamp): a panel starting at `u` is graded as if the pole were at
///   `min(pole_gap, u - smooth_scale)`.
/// * `kinks`: local gaps where a coefficient is only continuous (clamps,
///   branch switches); panels end exactly there, so the Gauss rule only ever
///   integrates smooth pieces.
/// * `onset`: a kink above which a coefficient has a weak singularity at the
///   kink itself (Patir-Cheng's `phi_f` behaves like `(z-1)^3 ln(z-1)` above
///   `H = 3`, where its height density stops touching). Panels right of it
///   are graded towards it, starting [`ONSET_FIRST_PANEL`] of the way to the
///   pole, so the algebraic convergence there costs nothing visible.
///
/// The hints only place panels: wrong hints cost accuracy (about 1e-3 at an
/// unsplit Patir-Cheng clamp) or time, never the formulas themselves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadratureHints {
    pole_gap: f64,
    smooth_scale: f64,
    kinks: [f64; MAX_KINKS],
    kink_count: usize,
    onset: f64,
    /// Above this gap the pole is at `pole_above` instead of `pole_gap`.
    pole_switch: f64,
    pole_above: f64,
}

/// First panel right of an onset, as a fraction of the onset's distance from
/// the pole: the error of that panel scales like its width^4 (`(z-1)^3 ln`),
/// so a quarter keeps it near 1e-12.
pub const ONSET_FIRST_PANEL: f64 = 1.0 / 4.0;

impl Default for QuadratureHints {
    fn default() -> Self {
        Self::power_law()
    }
}

impl QuadratureHints {
    /// Hints from their parts; kinks (at most [`MAX_KINKS`], finite) are
    /// sorted; an onset, if any, must be above the pole and is added to the
    /// kinks.
    pub fn new(pole_gap: f64, smooth_scale: f64, kinks: &[f64], onset: Option<f64>) -> Result<Self, WavinessError> {
        if !(pole_gap.is_finite() && smooth_scale.is_finite() && smooth_scale >= 0.0) {
            return Err(WavinessError::InvalidHints { reason: "pole gap and smooth scale must be finite, scale >= 0" });
        }
        let extra = usize::from(onset.is_some());
        if kinks.len() + extra > MAX_KINKS || kinks.iter().any(|k| !k.is_finite()) {
            return Err(WavinessError::InvalidHints { reason: "at most MAX_KINKS finite kinks, onset included" });
        }
        if onset.is_some_and(|o| !(o.is_finite() && o > pole_gap)) {
            return Err(WavinessError::InvalidHints { reason: "the onset must be finite and above the pole gap" });
        }
        let mut sorted = [f64::INFINITY; MAX_KINKS];
        sorted[..kinks.len()].copy_from_slice(kinks);
        let mut count = kinks.len();
        if let Some(o) = onset {
            sorted[count] = o;
            count += 1;
        }
        sorted[..count].sort_by(f64::total_cmp);
        Ok(Self {
            pole_gap,
            smooth_scale,
            kinks: sorted,
            kink_count: count,
            onset: onset.unwrap_or(f64::INFINITY),
            pole_switch: f64::INFINITY,
            pole_above: pole_gap,
        })
    }

    /// A film whose coefficients are power laws of the local gap, singular at
    /// zero gap and smooth elsewhere: [`Smooth`](crate::film_model::Smooth)
    /// above its floor, and the default.
    pub const fn power_law() -> Self {
        Self {
            pole_gap: 0.0,
            smooth_scale: 0.0,
            kinks: [f64::INFINITY; MAX_KINKS],
            kink_count: 0,
            onset: f64::INFINITY,
            pole_switch: f64::INFINITY,
            pole_above: 0.0,
        }
    }

    /// A smooth film with its floor `min_gap` as a kink.
    pub fn smooth(model: &crate::film_model::Smooth) -> Self {
        let mut hints = Self::power_law();
        hints.kinks[0] = model.min_gap;
        hints.kink_count = 1;
        hints
    }

    /// Patir-Cheng roughness.
    ///
    /// * Frozen below `0.5 sigma` (smooth scale `0.5 sigma`); above it power
    ///   laws with the pole at zero gap, except that for `gamma < 1`, above
    ///   `1 sigma`, the pole of `1/phi_x` (what the series conductance
    ///   integrates) sits where the exponential `phi_x` would vanish,
    ///   `H = ln(C)/r` (0.93 for `gamma = 1/9`), see
    ///   [`PatirCheng::pressure_flow_zero_ratio`].
    /// * Kinks where a coefficient is only continuous: the clamp
    ///   (`0.5 sigma`); the `H >= 1` clamp of the exponential forms (always
    ///   live: `phi_x`, `phi_fp` use it for `gamma < 3`, `phi_y` for
    ///   `gamma > 1/3`); the `phi_f` branch point (`3 sigma`, also the
    ///   onset); and, when the surfaces' variances differ (the `Phi_s`,
    ///   `Phi_fs` terms are live), the breakpoints of `Phi_s` (`5 sigma`) and
    ///   `Phi_fs` (`7 sigma`).
    pub fn patir_cheng(model: &PatirCheng) -> Self {
        let s = model.sigma();
        let mut hints = Self::power_law();
        hints.smooth_scale = H_MIN * s;
        let mut add = |k: f64| {
            hints.kinks[hints.kink_count] = k;
            hints.kink_count += 1;
        };
        add(H_MIN * s);
        add(H_MIN_EXPONENTIAL * s);
        if let Some(h0) = model.pressure_flow_zero_ratio() {
            // 1/phi_x blows up where the exponential form would vanish.
            hints.pole_switch = H_MIN_EXPONENTIAL * s;
            hints.pole_above = h0.max(0.0) * s;
        }
        add(3.0 * s);
        hints.onset = 3.0 * s;
        if model.variance_ratio_difference() != 0.0 {
            add(PHI_S_BREAK * s);
            add(PHI_FS_BREAK * s);
        }
        hints
    }

    /// Where the pole of the coefficients is, as seen from a panel starting at `u`.
    #[inline]
    fn pole_seen_from(&self, u: f64) -> f64 {
        let pole = if u >= self.pole_switch { self.pole_above } else { self.pole_gap };
        pole.min(u - self.smooth_scale)
    }

    /// Widest panel (in local gap) allowed by the onset for a panel starting
    /// at `u`: graded away from the onset, infinite below it.
    #[inline]
    fn onset_width(&self, u: f64, reach: f64) -> f64 {
        if u < self.onset {
            f64::INFINITY
        } else {
            let first = ONSET_FIRST_PANEL * (self.onset - self.pole_seen_from(self.onset));
            (reach * (u - self.onset)).max(first)
        }
    }

    /// The onset gap (infinite if none).
    pub fn onset(&self) -> f64 {
        self.onset
    }

    /// The kinks, ascending.
    pub fn kinks(&self) -> &[f64] {
        &self.kinks[..self.kink_count]
    }

    /// The pole gap, m.
    pub fn pole_gap(&self) -> f64 {
        self.pole_gap
    }

    /// The smooth scale, m.
    pub fn smooth_scale(&self) -> f64 {
        self.smooth_scale
    }
}

/// 10-point Gauss-Legendre rule on `[-1, 1]` (nodes, weights).
#[rustfmt::skip]
const GAUSS_10: [(f64, f64); 10] = [
    (-0.973_906_528_517_171_7, 0.066_671_344_308_688_14),
    (-0.865_063_366_688_984_5, 0.149_451_349_150_580_6),
    (-0.679_409_568_299_024_4, 0.219_086_362_515_982_04),
    (-0.433_395_394_129_247_2, 0.269_266_719_309_996_36),
    (-0.148_874_338_981_631_2, 0.295_524_224_714_752_87),
    ( 0.148_874_338_981_631_2, 0.295_524_224_714_752_87),
    ( 0.433_395_394_129_247_2, 0.269_266_719_309_996_36),
    ( 0.679_409_568_299_024_4, 0.219_086_362_515_982_04),
    ( 0.865_063_366_688_984_5, 0.149_451_349_150_580_6),
    ( 0.973_906_528_517_171_7, 0.066_671_344_308_688_14),
];

/// Running wave averages (each already divided by the wavelength).
#[derive(Clone, Copy, Debug, Default)]
struct WaveSums {
    inv_g: f64,
    hc_over_g: f64,
    g_y: f64,
    hv: f64,
    dhv: f64,
    /// Shear terms, over the lubricated (uncut) part only.
    s_m: f64,
    s_s: f64,
    hp_over_g: f64,
    hp_hc_over_g: f64,
    /// Flank terms, over the whole wave (the cut included): the local gap
    /// `u` and its products with `hc/g` and `1/g`, and the mean departure
    /// of `u` from the nominal gap `centre` (0 without a cut; summed apart
    /// so that the flank height `<u/g>/<1/g> - <u>` keeps its digits).
    centre: f64,
    u_departure: f64,
    u: f64,
    u_hc_over_g: f64,
    u_over_g: f64,
    /// Dissipation terms, over the lubricated part.
    d_c: f64,
    d_x_hc_over_g: f64,
    d_x_over_g: f64,
    d_p_hc2_over_g2: f64,
    d_p_hc_over_g2: f64,
    d_p_over_g2: f64,
    d_y: f64,
}

impl WaveSums {
    /// A lubricated point of the wave at local gap `u`.
    #[inline]
    fn add_film(&mut self, weight: f64, u: f64, f: &LocalFilm) {
        let inv_g = 1.0 / f.conductance_x;
        let wg = weight * inv_g;
        let hc = f.couette_height;
        self.inv_g += wg;
        self.hc_over_g += wg * hc;
        self.g_y += weight * f.conductance_y;
        self.hv += weight * f.volume_height;
        self.dhv += weight * f.volume_rate_per_gap;
        self.s_m += weight * f.shear_moving;
        self.s_s += weight * f.shear_stationary;
        self.hp_over_g += wg * f.shear_pressure_height;
        self.hp_hc_over_g += wg * f.shear_pressure_height * hc;
        self.add_flank(weight, u, wg, hc);
        let wg2 = wg * inv_g * f.dissipation_x;
        self.d_c += weight * f.dissipation_couette;
        self.d_x_hc_over_g += wg * f.dissipation_cross * hc;
        self.d_x_over_g += wg * f.dissipation_cross;
        self.d_p_hc2_over_g2 += wg2 * hc * hc;
        self.d_p_hc_over_g2 += wg2 * hc;
        self.d_p_over_g2 += wg2;
        self.d_y += weight * f.dissipation_y;
    }

    #[inline]
    fn add_flank(&mut self, weight: f64, u: f64, wg: f64, hc: f64) {
        self.u += weight * u;
        self.u_departure += weight * (u - self.centre);
        self.u_hc_over_g += wg * u * hc;
        self.u_over_g += wg * u;
    }

    /// The contact part at the cut gap `u`: flow, no squeeze, no film shear
    /// and no film dissipation (the traction there is boundary friction).
    #[inline]
    fn add_cut(&mut self, weight: f64, u: f64, f: &LocalFilm) {
        let wg = weight / f.conductance_x;
        self.inv_g += wg;
        self.hc_over_g += wg * f.couette_height;
        self.g_y += weight * f.conductance_y;
        self.hv += weight * f.volume_height;
        self.add_flank(weight, u, wg, f.couette_height);
    }

    /// The homogenised coefficients (module docs, "Flanks" and
    /// "Dissipation" for the last six).
    #[inline]
    fn film(&self) -> LocalFilm {
        let conductance_x = 1.0 / self.inv_g;
        let couette = self.hc_over_g * conductance_x;
        let x = self.hp_hc_over_g - couette * self.hp_over_g;
        // With w = u - <u>: <w hc/g> - C_e <w/g> = <u hc/g> - C_e <u/g>,
        // since <hc/g> - C_e <1/g> = 0 defines C_e (and the mean, multiplied
        // by two large sums that cancel, would only add round-off).
        let ce = couette;
        let w_hc_over_g = self.u_hc_over_g - ce * self.u_over_g;
        LocalFilm {
            conductance_x,
            conductance_y: self.g_y,
            couette_height: couette,
            volume_height: self.hv,
            volume_rate_per_gap: self.dhv,
            shear_moving: self.s_m + 3.0 * x,
            shear_stationary: self.s_s - 3.0 * x,
            shear_pressure_height: self.hp_over_g * conductance_x,
            flank_couette: 6.0 * w_hc_over_g,
            flank_pressure_height: (self.u_over_g * conductance_x - self.centre) - self.u_departure,
            dissipation_couette: self.d_c
                + 6.0 * (self.d_x_hc_over_g - ce * self.d_x_over_g)
                + 36.0 * (self.d_p_hc2_over_g2 - 2.0 * ce * self.d_p_hc_over_g2 + ce * ce * self.d_p_over_g2),
            dissipation_cross: (self.d_x_over_g + 12.0 * (self.d_p_hc_over_g2 - ce * self.d_p_over_g2)) * conductance_x,
            dissipation_x: self.d_p_over_g2 * conductance_x * conductance_x,
            dissipation_y: self.d_y,
        }
    }
}

impl<M: FilmModel> WavyFilmModel<M> {
    /// Waviness of `profile` and `amplitude` (m, `>= 0`) over `inner`, with the
    /// default cut-off gap [`DEFAULT_CUT_GAP`] and power-law quadrature hints
    /// (right for a smooth inner film). For a [`PatirCheng`] inner film use
    /// [`WavyFilmModel::rough`], or pass [`QuadratureHints::patir_cheng`] to
    /// [`WavyFilmModel::with_hints`] (for instance when the inner model is an enum
    /// wrapping one): without them the clamps of the roughness model fall
    /// inside panels and the averages are good to about 1e-3 instead of 1e-8.
    pub fn new(profile: WaveProfile, amplitude: f64, inner: M) -> Result<Self, WavinessError> {
        if !(amplitude.is_finite() && amplitude >= 0.0) {
            return Err(WavinessError::InvalidAmplitude { amplitude });
        }
        Ok(Self { profile, amplitude, inner, cut_gap: DEFAULT_CUT_GAP, hints: QuadratureHints::power_law() })
    }

    /// The same waviness with other quadrature hints.
    pub fn with_hints(mut self, hints: QuadratureHints) -> Self {
        self.hints = hints;
        self
    }

    /// Quadrature hints in use.
    pub fn hints(&self) -> &QuadratureHints {
        &self.hints
    }

    /// The same waviness with another cut-off gap (m, positive).
    pub fn with_cut_gap(mut self, cut_gap: f64) -> Result<Self, WavinessError> {
        if !(cut_gap.is_finite() && cut_gap > 0.0) {
            return Err(WavinessError::InvalidCutGap { cut_gap });
        }
        self.cut_gap = cut_gap;
        Ok(self)
    }

    /// Wave shape.
    pub fn profile(&self) -> WaveProfile {
        self.profile
    }

    /// Wave amplitude `A`, m.
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    /// Film model inside a wavelength.
    pub fn inner(&self) -> &M {
        &self.inner
    }

    /// Local gap below which the wave counts as touching, m.
    pub fn cut_gap(&self) -> f64 {
        self.cut_gap
    }

    /// The zero-mean wave `w(xi)` at `xi` wavelengths (any real; periodic).
    pub fn wave(&self, xi: f64) -> f64 {
        let f = xi - xi.floor();
        match self.profile {
            WaveProfile::Sawtooth => self.amplitude * (2.0 * f - 1.0),
            WaveProfile::Sinusoid => self.amplitude * (2.0 * PI * f).sin(),
        }
    }

    /// Fraction of the wavelength in contact (local gap `h + w < cut_gap`).
    pub fn contact_fraction(&self, h: f64) -> f64 {
        let a = self.amplitude;
        let c = self.cut_gap;
        if h - a >= c {
            0.0
        } else if h + a <= c {
            1.0
        } else {
            match self.profile {
                WaveProfile::Sawtooth => (c - (h - a)) / (2.0 * a),
                WaveProfile::Sinusoid => sinusoid_cut_phase(h, a, c) / PI,
            }
        }
    }

    fn sums(&self, h: f64, rule: &[(f64, f64)], reach: f64) -> WaveSums {
        let a = self.amplitude;
        let c = self.cut_gap;
        let mut sums = WaveSums { centre: h, ..WaveSums::default() };
        if !h.is_finite() {
            // Not a gap; hand it to the inner model rather than loop on it.
            sums.add_film(1.0, h, &self.inner.local(h));
            return sums;
        }
        if h + a <= c {
            // The whole wavelength touches: the cut film, no film shear.
            sums.add_cut(1.0, c, &self.inner.local(c));
            return sums;
        }
        if a == 0.0 {
            sums.add_film(1.0, h, &self.inner.local(h));
            return sums;
        }
        match self.profile {
            WaveProfile::Sawtooth => self.sawtooth_sums(h, rule, reach, &mut sums),
            WaveProfile::Sinusoid => self.sinusoid_sums(h, rule, reach, &mut sums),
        }
        sums
    }

    /// `<f> = (1/2A) [ (s - lo) f(c) + Int_s^hi f(u) du ]`, `s = max(lo, c)`.
    ///
    /// A panel starting at `u` reaches `reach` times its distance from the
    /// pole seen from `u` and stops at the next kink.
    fn sawtooth_sums(&self, h: f64, rule: &[(f64, f64)], reach: f64, sums: &mut WaveSums) {
        let a = self.amplitude;
        let c = self.cut_gap;
        let (lo, hi) = (h - a, h + a);
        let start = lo.max(c);
        // 1/(hi - lo), not 1/(2A): the rounded ends must carry weight 1 exactly.
        let inv_len = 1.0 / (hi - lo);
        if start > lo {
            sums.add_cut((start - lo) * inv_len, c, &self.inner.local(c));
        }
        let kinks = self.hints.kinks();
        let mut next = kinks.partition_point(|&k| k <= start);
        // Floor on the width: keeps the loop finite for hints that put the
        // pole inside the range.
        let min_width = 1e-9 * (hi - start);
        let mut u0 = start;
        for panel in 0..MAX_PANELS {
            let width = (reach * (u0 - self.hints.pole_seen_from(u0))).min(self.hints.onset_width(u0, reach));
            let mut u1 = (u0 + width.max(min_width)).min(hi);
            if next < kinks.len() && kinks[next] <= u1 {
                u1 = kinks[next].min(hi);
                next += 1;
            }
            if panel + 1 == MAX_PANELS {
                u1 = hi;
            }
            let half = 0.5 * (u1 - u0);
            let mid = 0.5 * (u0 + u1);
            for &(x, w) in rule {
                let u = mid + half * x;
                sums.add_film(w * half * inv_len, u, &self.inner.local(u));
            }
            if u1 >= hi {
                break;
            }
            u0 = u1;
        }
    }

    /// `<f> = (1/pi) [ phi_c f(c) + Int_{phi_c}^{pi} f(u(phi)) dphi ]`.
    ///
    /// With the pole at local gap `p`, the coefficients are singular where
    /// `h - A cos(phi) = p`: at `phi = +-i acosh((h-p)/A)` when `h - A > p`, at
    /// the real phase `acos((h-p)/A)` otherwise (inside the cut part, or below
    /// the panel for a pseudo-pole). A panel reaches `reach` times the
    /// distance of its start from that point and stops at the next kink.
    fn sinusoid_sums(&self, h: f64, rule: &[(f64, f64)], reach: f64, sums: &mut WaveSums) {
        let a = self.amplitude;
        let c = self.cut_gap;
        let trough = h - a;
        let hi = h + a;
        let gap_at = |phi: f64| {
            if phi <= FRAC_PI_2 {
                let s = (0.5 * phi).sin();
                trough + 2.0 * a * s * s
            } else {
                h - a * phi.cos()
            }
        };
        let phase_at = |u: f64| 2.0 * ((u - trough) / (2.0 * a)).clamp(0.0, 1.0).sqrt().asin();
        let distance_to_singularity = |phi: f64, pole: f64| {
            let eps = (trough - pole) / a;
            if eps >= 0.0 {
                let beta = (eps + (eps * (2.0 + eps)).sqrt()).ln_1p();
                phi.hypot(beta)
            } else {
                (phi - 2.0 * (0.5 * (-eps).min(2.0)).sqrt().asin()).abs()
            }
        };
        let (mut phi0, start) = if trough >= c { (0.0, trough) } else { (sinusoid_cut_phase(h, a, c), c) };
        if phi0 > 0.0 {
            sums.add_cut(phi0 / PI, c, &self.inner.local(c));
        }
        let kinks = self.hints.kinks();
        let mut next = kinks.partition_point(|&k| k <= start);
        let mut u0 = start;
        for panel in 0..MAX_PANELS {
            // The floor on the width keeps the loop finite if the start
            // rounds onto the singular point (cut_gap ~ 1e-16 A).
            let mut width = reach * distance_to_singularity(phi0, self.hints.pole_seen_from(u0));
            let onset_width = self.hints.onset_width(u0, reach);
            if u0 + onset_width < hi {
                // Gap width to phase width through the end of the gap panel
                // (never through phase_at(hi), which may round below pi).
                width = width.min(phase_at(u0 + onset_width) - phi0);
            }
            let width = width.max(1e-12);
            let mut phi1 = (phi0 + width).min(PI);
            // The gap at the panel end, exact when it is a kink (the onset
            // test above must not see 3 sigma rounded to just below it).
            let mut u1 = None;
            while next < kinks.len() && kinks[next] < hi {
                let phi_k = phase_at(kinks[next]);
                if phi_k <= phi0 {
                    next += 1; // rounded onto the start: already split there
                } else {
                    if phi_k <= phi1 {
                        phi1 = phi_k;
                        u1 = Some(kinks[next]);
                        next += 1;
                    }
                    break;
                }
            }
            if panel + 1 == MAX_PANELS {
                phi1 = PI;
            }
            let half = 0.5 * (phi1 - phi0);
            let mid = phi0 + half;
            let weight = half / PI;
            for &(x, w) in rule {
                let u = gap_at(mid + half * x);
                sums.add_film(w * weight, u, &self.inner.local(u));
            }
            if phi1 >= PI {
                break;
            }
            phi0 = phi1;
            u0 = u1.unwrap_or_else(|| gap_at(phi0));
        }
    }
}

/// Phase `phi` in `[0, pi]` (from the trough) at which `h - A cos(phi) = c`.
fn sinusoid_cut_phase(h: f64, a: f64, c: f64) -> f64 {
    2.0 * ((c - (h - a)) / (2.0 * a)).clamp(0.0, 1.0).sqrt().asin()
}

impl WavyFilmModel<PatirCheng> {
    /// Waviness over Patir-Cheng roughness, with its quadrature hints.
    pub fn rough(profile: WaveProfile, amplitude: f64, inner: PatirCheng) -> Result<Self, WavinessError> {
        let hints = QuadratureHints::patir_cheng(&inner);
        Ok(Self::new(profile, amplitude, inner)?.with_hints(hints))
    }
}

impl<M: FilmModel> FilmModel for WavyFilmModel<M> {
    fn local(&self, h: f64) -> LocalFilm {
        if self.amplitude == 0.0 && h >= self.cut_gap {
            return self.inner.local(h);
        }
        self.sums(h, &GAUSS_10, PANEL_REACH).film()
    }
}

/// Gauss-Legendre rule of order `n` on `[-1, 1]` by Newton iteration on the
/// Legendre recurrence (tests only: reference quadratures and the order study).
#[cfg(test)]
pub(crate) fn gauss_legendre_rule(n: usize) -> Vec<(f64, f64)> {
    let mut rule = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let k = k as f64;
                let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            if n == 1 {
                p0 = 1.0;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        rule.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    rule.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    rule
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::film_model::Smooth;

    const A: f64 = 1e-6;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    fn fields(f: &LocalFilm) -> [f64; crate::film_model::LOCAL_FILM_FIELDS] {
        f.to_array()
    }

    /// Largest relative difference over the fields; shear coefficients can
    /// pass through zero, so they are compared relative to `<h^-1>`-sized
    /// scale `scale_s`.
    fn max_rel(a: &LocalFilm, b: &LocalFilm, scale_s: f64) -> f64 {
        let (fa, fb) = (fields(a), fields(b));
        (0..fa.len())
            .map(|i| match i {
                // Shear and flank coefficients, 1/m.
                5 | 6 | 8 => (fa[i] - fb[i]).abs() / scale_s,
                // Flank height and the dissipation's cross term (both
                // lengths, zero in places) against the mean gap.
                9 | 11 => (fa[i] - fb[i]).abs() / fb[3],
                _ => rel(fa[i], fb[i]),
            })
            .fold(0.0, f64::max)
    }

    fn smooth_waviness(profile: WaveProfile, cut: f64) -> WavyFilmModel<Smooth> {
        WavyFilmModel::new(profile, A, Smooth { min_gap: 1e-30 }).unwrap().with_cut_gap(cut).unwrap()
    }

    /// Closed forms for a sinusoid without contact, a = h, b = A:
    /// <h^-1> = (a^2-b^2)^-1/2, <h^-2> = a (a^2-b^2)^-3/2,
    /// <h^-3> = (a^2 + b^2/2)(a^2-b^2)^-5/2, <h^3> = a^3 + 3ab^2/2.
    fn sinusoid_closed_form(h: f64) -> (LocalFilm, f64) {
        let (a, b) = (h, A);
        let d = (a - b) * (a + b);
        let i1 = d.powf(-0.5);
        let i2 = a * d.powf(-1.5);
        let i3 = (a * a + 0.5 * b * b) * d.powf(-2.5);
        (
            LocalFilm {
                conductance_x: 1.0 / i3,
                conductance_y: a * a * a + 1.5 * a * b * b,
                couette_height: i2 / i3,
                volume_height: a,
                volume_rate_per_gap: 1.0,
                shear_moving: 4.0 * i1 - 3.0 * i2 * i2 / i3,
                shear_stationary: 3.0 * i2 * i2 / i3 - 2.0 * i1,
                shear_pressure_height: i2 / i3,
                // <w p'>: 6 mu U X + (C_e - h) dp/dx, X = <h^-1> - C_e <h^-2>.
                flank_couette: 6.0 * (i1 - i2 * i2 / i3),
                flank_pressure_height: i2 / i3 - a,
                // <mu U^2/h + h^3 p'^2/(12 mu)> with the groove's p'(xi).
                dissipation_couette: 4.0 * i1 - 3.0 * i2 * i2 / i3,
                dissipation_cross: 0.0,
                dissipation_x: 1.0 / (12.0 * i3),
                dissipation_y: (a * a * a + 1.5 * a * b * b) / 12.0,
            },
            i1,
        )
    }

    /// Closed forms for a sawtooth, with or without contact: the local gap is
    /// uniform on [h - A, h + A], held at c below c.
    fn sawtooth_closed_form(h: f64, c: f64) -> (LocalFilm, f64) {
        let (lo, hi) = (h - A, h + A);
        let s = lo.max(c);
        let len = 2.0 * A;
        let fc = (s - lo) / len;
        let d = hi - s;
        let w1 = (d / s).ln_1p() / len;
        let w2 = d / (s * hi) / len;
        let w3 = 0.5 * d * (hi + s) / (s * s * hi * hi) / len;
        let i2 = fc / (c * c) + w2;
        let i3 = fc / (c * c * c) + w3;
        let g_y = fc * c * c * c + 0.25 * (hi.powi(4) - s.powi(4)) / len;
        let mean = fc * c + 0.5 * (hi * hi - s * s) / len;
        let ce = i2 / i3;
        let x = w1 - ce * w2;
        // Flanks over the whole wave (w = u - <u>, the cut at u = c):
        // <w/u^2> - C_e <w/u^3> = <1/u> - C_e <u^-2>.
        let i1_all = fc / c + w1;
        let w_over_g = i2 - mean * i3;
        (
            LocalFilm {
                conductance_x: 1.0 / i3,
                conductance_y: g_y,
                couette_height: ce,
                volume_height: mean,
                volume_rate_per_gap: 1.0 - fc,
                shear_moving: w1 + 3.0 * x,
                shear_stationary: w1 - 3.0 * x,
                shear_pressure_height: w2 / i3,
                flank_couette: 6.0 * (i1_all - ce * i2),
                flank_pressure_height: w_over_g / i3,
                // Over the lubricated part: <1/u> + 3 <(u - C_e)^2/u^3>.
                dissipation_couette: w1 + 3.0 * (w1 - 2.0 * ce * w2 + ce * ce * w3),
                dissipation_cross: (w2 - ce * w3) / i3,
                dissipation_x: w3 / (12.0 * i3 * i3),
                dissipation_y: 0.25 * (hi.powi(4) - s.powi(4)) / len / 12.0,
            },
            w1.max(1.0 / hi),
        )
    }

    /// The production rule (order 10, reach 1) against the closed forms to
    /// 1e-10 relative (the brief's bar), for trough clearances from 1e-6 A to
    /// 1e3 A (10 per decade) and, for the sawtooth, with contact over up to 99% of the wave.
    #[test]
    fn quadrature_matches_closed_forms() {
        let sine = smooth_waviness(WaveProfile::Sinusoid, 1e-18);
        let saw = smooth_waviness(WaveProfile::Sawtooth, 1e-18);
        for m in dense_clearances() {
            let h = A * (1.0 + m);
            let (expected, scale) = sinusoid_closed_form(h);
            let err = max_rel(&sine.local(h), &expected, scale);
            assert!(err < 1e-10, "sinusoid (h-A)/A = {m}: {err:e}\n{:?}\n{expected:?}", sine.local(h));
            let (expected, scale) = sawtooth_closed_form(h, 1e-18);
            let err = max_rel(&saw.local(h), &expected, scale);
            assert!(err < 1e-10, "sawtooth (h-A)/A = {m}: {err:e}");
        }
        for &c in &[1e-9, 1e-7, 0.3e-6] {
            let saw = smooth_waviness(WaveProfile::Sawtooth, c);
            for &r in &[-0.98, -0.5, 0.0, 0.5, 0.999] {
                let h = A * (1.0 + r);
                if h + A <= c {
                    continue;
                }
                let (expected, scale) = sawtooth_closed_form(h, c);
                let err = max_rel(&saw.local(h), &expected, scale);
                assert!(err < 1e-10, "sawtooth cut {c} (h-A)/A = {r}: {err:e}");
                assert!(rel(saw.contact_fraction(h), 1.0 - expected.volume_rate_per_gap) < 1e-12 || r > 0.0);
            }
        }
    }

    /// Clearances (h - A)/A log-spaced from 1e-6 to 1e3, 10 per decade.
    fn dense_clearances() -> impl Iterator<Item = f64> {
        (0..=90).map(|k| 10f64.powf(-6.0 + 0.1 * k as f64))
    }

    /// Order study that chose order 10: the worst relative error over the
    /// dense clearance sweep (both profiles, no contact) for orders 4..12 with
    /// the production panels. Order 10 must meet the 1e-10 bar with a margin
    /// of 5 (2e-11) and order 8 must miss it: 10 is then the smallest order
    /// that does. Printed for the record.
    #[test]
    fn quadrature_order_convergence() {
        let mut worst = Vec::new();
        let sine = smooth_waviness(WaveProfile::Sinusoid, 1e-18);
        let saw = smooth_waviness(WaveProfile::Sawtooth, 1e-18);
        for order in [4, 6, 8, 10, 12] {
            let rule = gauss_legendre_rule(order);
            let mut e: f64 = 0.0;
            for m in dense_clearances() {
                let h = A * (1.0 + m);
                let (x, s) = sinusoid_closed_form(h);
                e = e.max(max_rel(&sine.sums(h, &rule, PANEL_REACH).film(), &x, s));
                let (x, s) = sawtooth_closed_form(h, 1e-18);
                e = e.max(max_rel(&saw.sums(h, &rule, PANEL_REACH).film(), &x, s));
            }
            println!("Gauss-Legendre order {order:2}: worst relative error {e:.2e}");
            worst.push(e);
        }
        assert!(worst[3] < 2e-11, "order 10: {:e}", worst[3]);
        assert!(worst[2] > 1e-10, "order 8 already meets the bar: use it");
    }

    /// The stored 10-point rule is the Legendre one (Newton-computed here).
    #[test]
    fn gauss_10_table_is_gauss_legendre() {
        let r = gauss_legendre_rule(10);
        for (k, &(x, w)) in GAUSS_10.iter().enumerate() {
            assert!((x - r[k].0).abs() < 1e-15 && (w - r[k].1).abs() < 1e-15, "{k}");
        }
        assert!((GAUSS_10.iter().map(|p| p.1).sum::<f64>() - 2.0).abs() < 1e-15);
    }

    /// Sinusoid with contact against an independent reference: 20000 equal
    /// panels (order 10) in the phase from the cut to the crest, no grading.
    /// Its panels are 40x narrower than the steepest feature, so it is good to
    /// ~1e-13; tolerance 1e-10.
    #[test]
    fn sinusoid_with_contact_matches_fine_reference() {
        for &c in &[1e-9, 1e-7, 0.3e-6] {
            let wav = smooth_waviness(WaveProfile::Sinusoid, c);
            for &r in &[-0.9, -0.5, 0.0, 0.05] {
                let h = A * (1.0 + r);
                let phi_c = sinusoid_cut_phase(h, A, c);
                let mut sums = WaveSums { centre: h, ..WaveSums::default() };
                sums.add_cut(phi_c / PI, c, &wav.inner.local(c));
                let n = 20_000;
                let width = (PI - phi_c) / n as f64;
                for k in 0..n {
                    let mid = phi_c + (k as f64 + 0.5) * width;
                    for &(x, w) in &GAUSS_10 {
                        let u = h - A * (mid + 0.5 * width * x).cos();
                        sums.add_film(w * 0.5 * width / PI, u.max(c), &wav.inner.local(u.max(c)));
                    }
                }
                let reference = sums.film();
                let scale = reference.shear_moving.abs().max(1.0 / (h + A));
                let err = max_rel(&wav.local(h), &reference, scale);
                assert!(err < 1e-10, "cut {c} r {r}: {err:e}");
                assert!(rel(wav.contact_fraction(h), phi_c / PI) < 1e-15);
            }
        }
    }

    /// Roughness riding on the waviness: the hinted quadrature against an
    /// independent reference, 20000 equal panels of order 10 over the whole
    /// range (in the local gap for the sawtooth, in phase for the sinusoid)
    /// with no grading and no kink splitting. A kink inside one of its panels
    /// costs about (width/sigma)^2 / 20000 ~ 1e-12, but `Phi_s` jumps by up
    /// to 8e-4 of itself at `H = 5` (two fits joined at three decimals), and
    /// a panel straddling that jump is off by up to jump x width / range
    /// ~ 1e-9 of the Couette height: tolerance 1e-9. The cases include
    /// contact, `gamma < 1` (pole of `1/phi_x` near `H = 0.77`), interpolated
    /// `gamma` and one-sided roughness. Without hints (power-law default) the
    /// kinks sit inside coarse panels: that error is printed for the record
    /// and must stay below 2e-3 (the price of forgetting the hints).
    #[test]
    fn rough_inner_matches_fine_reference() {
        for &(g, vr) in &[(1.0, 0.5), (1.0 / 6.0, 0.0), (4.0, 1.0)] {
            let pc = PatirCheng::new(0.3e-6, g, vr).unwrap();
            for profile in [WaveProfile::Sawtooth, WaveProfile::Sinusoid] {
                let hinted = WavyFilmModel::rough(profile, A, pc).unwrap();
                let plain = WavyFilmModel::new(profile, A, pc).unwrap();
                let mut worst_plain: f64 = 0.0;
                for &r in &[-0.6, 0.0, 0.4, 1.2, 3.0] {
                    let h = A * (1.0 + r);
                    let c = hinted.cut_gap();
                    let mut sums = WaveSums { centre: h, ..WaveSums::default() };
                    let n = 20_000;
                    match profile {
                        WaveProfile::Sawtooth => {
                            let (lo, hi) = (h - A, h + A);
                            let start = lo.max(c);
                            if start > lo {
                                sums.add_cut((start - lo) / (hi - lo), c, &pc.local(c));
                            }
                            let width = (hi - start) / n as f64;
                            for k in 0..n {
                                let mid = start + (k as f64 + 0.5) * width;
                                for &(x, w) in &GAUSS_10 {
                                    sums.add_film(
                                        w * 0.5 * width / (hi - lo),
                                        mid + 0.5 * width * x,
                                        &pc.local(mid + 0.5 * width * x),
                                    );
                                }
                            }
                        }
                        WaveProfile::Sinusoid => {
                            let phi_c = if h - A >= c { 0.0 } else { sinusoid_cut_phase(h, A, c) };
                            if phi_c > 0.0 {
                                sums.add_cut(phi_c / PI, c, &pc.local(c));
                            }
                            let width = (PI - phi_c) / n as f64;
                            for k in 0..n {
                                let mid = phi_c + (k as f64 + 0.5) * width;
                                for &(x, w) in &GAUSS_10 {
                                    let u = h - A * (mid + 0.5 * width * x).cos();
                                    sums.add_film(w * 0.5 * width / PI, u.max(c), &pc.local(u.max(c)));
                                }
                            }
                        }
                    }
                    let reference = sums.film();
                    let scale = reference.shear_moving.abs().max(reference.shear_stationary.abs());
                    let err = max_rel(&hinted.local(h), &reference, scale);
                    assert!(err < 1e-9, "{profile:?} gamma {g} vr {vr} (h-A)/A {r}: {err:e}");
                    worst_plain = worst_plain.max(max_rel(&plain.local(h), &reference, scale));
                }
                println!(
                    "PatirCheng inner without hints, {profile:?} gamma {g}: worst relative error {worst_plain:.1e}"
                );
                assert!(worst_plain < 2e-3);
            }
        }
    }

    /// Amplitude -> 0 gives the inner model: exactly at A = 0, and within
    /// 1e-12 at A = 1e-8 h (the deviation is O(A^2/h^2) = 1e-16, so what is
    /// left is rounding in the averages).
    #[test]
    fn vanishing_amplitude_gives_inner_model() {
        let pc = PatirCheng::new(0.3e-6, 3.0, 0.2).unwrap();
        for &h in &[0.2e-6, 1e-6, 5e-6] {
            for profile in [WaveProfile::Sawtooth, WaveProfile::Sinusoid] {
                let s = Smooth::default();
                assert_eq!(WavyFilmModel::new(profile, 0.0, s).unwrap().local(h), s.local(h));
                assert_eq!(WavyFilmModel::new(profile, 0.0, pc).unwrap().local(h), pc.local(h));
                let tiny = WavyFilmModel::new(profile, 1e-8 * h, s).unwrap();
                assert!(
                    max_rel(&tiny.local(h), &s.local(h), 1.0 / h) < 1e-12,
                    "{profile:?} {h}: {:e}\n{:?}\n{:?}",
                    max_rel(&tiny.local(h), &s.local(h), 1.0 / h),
                    tiny.local(h),
                    s.local(h)
                );
                let tiny = WavyFilmModel::rough(profile, 1e-8 * h, pc).unwrap();
                let inner = pc.local(h);
                let scale = inner.shear_moving.abs().max(inner.shear_stationary.abs());
                assert!(max_rel(&tiny.local(h), &inner, scale) < 1e-12, "PC {profile:?} {h}");
            }
        }
    }

    /// Bounds: the series conductance is a harmonic mean, never above the
    /// arithmetic mean <g> (= conductance_y for an isotropic inner film) and
    /// never below the smallest local g; the Couette height lies between the
    /// smallest local gap and the mean gap (Chebyshev: <h^-2> <= <h><h^-3>).
    /// Strict inequalities up to 1e-14 relative rounding.
    #[test]
    fn effective_coefficients_respect_mean_bounds() {
        let pc = PatirCheng::new(0.3e-6, 1.0, 0.5).unwrap();
        for profile in [WaveProfile::Sawtooth, WaveProfile::Sinusoid] {
            let smooth = WavyFilmModel::new(profile, A, Smooth::default()).unwrap();
            let rough = WavyFilmModel::rough(profile, A, pc).unwrap();
            for i in 0..60 {
                let h = A * (-0.5 + 0.1 * i as f64);
                let f = smooth.local(h);
                let lowest = (h - A).max(smooth.cut_gap());
                assert!(f.conductance_x <= f.conductance_y * (1.0 + 1e-14), "{profile:?} {h}");
                assert!(f.conductance_x >= lowest.powi(3) * (1.0 - 1e-14));
                assert!(f.couette_height <= f.volume_height * (1.0 + 1e-14));
                assert!(f.couette_height >= lowest * (1.0 - 1e-14));
                let r = rough.local(h);
                assert!(r.conductance_x <= r.conductance_y * (1.0 + 1e-14));
                assert!(r.conductance_x >= pc.local(h - A).conductance_x * (1.0 - 1e-14));
                for v in fields(&r) {
                    assert!(v.is_finite());
                }
                assert!(r.conductance_x > 0.0 && r.couette_height > 0.0 && r.volume_height > 0.0);
            }
        }
    }

    /// Deterministic waviness on the stationary surface must push the
    /// coefficients the same way Patir-Cheng roughness on the stationary
    /// surface does (vr_moving = 0): less Couette flux than the mean gap and
    /// less Couette shear on the stationary surface than on the moving one.
    /// This ties the sign convention of flow_factors to an exact result.
    #[test]
    fn stationary_waviness_has_patir_cheng_signs() {
        let pc = PatirCheng::new(0.5e-6, 1.0 / 9.0, 0.0).unwrap();
        for profile in [WaveProfile::Sawtooth, WaveProfile::Sinusoid] {
            let wav = WavyFilmModel::new(profile, 0.5e-6, Smooth::default()).unwrap();
            for &h in &[0.8e-6, 1.5e-6, 3e-6] {
                let w = wav.local(h);
                let r = pc.local(h);
                assert!(w.couette_height < w.volume_height && r.couette_height < r.volume_height);
                assert!(w.shear_stationary < w.shear_moving && r.shear_stationary < r.shear_moving);
            }
        }
    }

    /// d(volume_height)/dh by central differences (step 1e-6 A, truncation
    /// ~1e-12) against volume_rate_per_gap, with and without contact; 1e-6
    /// relative covers the kink where the cut point passes a node.
    #[test]
    fn volume_rate_is_derivative_of_volume() {
        let pc = PatirCheng::new(0.3e-6, 1.0, 0.5).unwrap();
        for profile in [WaveProfile::Sawtooth, WaveProfile::Sinusoid] {
            let smooth = WavyFilmModel::new(profile, A, Smooth::default()).unwrap().with_cut_gap(0.1e-6).unwrap();
            let rough = WavyFilmModel::rough(profile, A, pc).unwrap().with_cut_gap(0.1e-6).unwrap();
            for i in 0..40 {
                let h = A * (-0.83 + 0.1 * i as f64);
                let d = 1e-6 * A;
                for (name, v, dv) in [
                    (
                        "smooth",
                        (smooth.local(h + d).volume_height - smooth.local(h - d).volume_height) / (2.0 * d),
                        smooth.local(h).volume_rate_per_gap,
                    ),
                    (
                        "rough",
                        (rough.local(h + d).volume_height - rough.local(h - d).volume_height) / (2.0 * d),
                        rough.local(h).volume_rate_per_gap,
                    ),
                ] {
                    assert!((v - dv).abs() < 1e-6 * dv.max(1e-3), "{name} {profile:?} h {h}: {v} {dv}");
                }
            }
        }
    }

    /// Brute force: resolve the grooves of a smooth film on a fine 1-D
    /// finite-volume grid over `waves` wavelengths, solve flux continuity
    /// (tridiagonal, Thomas algorithm) with p = 0 at x = 0 and p = G L at
    /// x = L, and return (flux, mean moving shear, mean stationary shear).
    ///
    /// Nodes sit at the sawtooth's drop and at the cut points, so each cell
    /// face samples one smooth piece of the wave (about `per_wave` cells per
    /// wavelength, uniform within each piece): the face sums are then
    /// midpoint rules of smooth functions, second order (spectral for the
    /// uncut sinusoid), and the wet/contact split is exact.
    fn resolved_film(
        wav: &WavyFilmModel<Smooth>,
        h0: f64,
        mu: f64,
        u: f64,
        g: f64,
        per_wave: usize,
        waves: usize,
    ) -> (f64, f64, f64) {
        let lambda = 1e-4;
        let c = wav.cut_gap();
        let a = wav.amplitude();
        // Breakpoints of one wavelength, as fractions of it.
        let mut breaks = vec![0.0, 1.0];
        let s = (c - h0) / a;
        if s > -1.0 && s < 1.0 {
            match wav.profile() {
                WaveProfile::Sawtooth => breaks.push((s + 1.0) / 2.0),
                WaveProfile::Sinusoid => {
                    breaks.push((PI - s.asin()) / (2.0 * PI));
                    breaks.push((2.0 * PI + s.asin()) / (2.0 * PI));
                }
            }
        }
        breaks.sort_by(f64::total_cmp);
        let mut nodes = vec![0.0];
        for k in 0..waves {
            for seg in breaks.windows(2) {
                let cells = ((seg[1] - seg[0]) * per_wave as f64).round().max(1.0) as usize;
                for j in 1..=cells {
                    nodes.push((k as f64 + seg[0] + (seg[1] - seg[0]) * j as f64 / cells as f64) * lambda);
                }
            }
        }
        let n = nodes.len() - 1;
        let faces: Vec<(LocalFilm, bool, f64)> = (0..n)
            .map(|f| {
                let x = 0.5 * (nodes[f] + nodes[f + 1]);
                let gap = h0 + wav.wave(x / lambda);
                (wav.inner().local(gap.max(c)), gap > c, nodes[f + 1] - nodes[f])
            })
            .collect();
        // Unknowns p_1..p_{n-1}, a_f = g_f/dx_f:
        //   (a_- + a_+) p_i - a_- p_{i-1} - a_+ p_{i+1} = 6 mu U (hc_- - hc_+).
        let length = nodes[n];
        let (p0, pn) = (0.0, g * length);
        let m = n - 1;
        let (mut diag, mut upper, mut lower, mut rhs) = (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        for i in 0..m {
            let (fm, fp) = (&faces[i], &faces[i + 1]);
            let (am, ap) = (fm.0.conductance_x / fm.2, fp.0.conductance_x / fp.2);
            diag[i] = am + ap;
            lower[i] = -am;
            upper[i] = -ap;
            rhs[i] = 6.0 * mu * u * (fm.0.couette_height - fp.0.couette_height);
        }
        rhs[0] -= lower[0] * p0;
        rhs[m - 1] -= upper[m - 1] * pn;
        for i in 1..m {
            let k = lower[i] / diag[i - 1];
            diag[i] -= k * upper[i - 1];
            rhs[i] -= k * rhs[i - 1];
        }
        let mut p = vec![0.0; n + 1];
        p[0] = p0;
        p[n] = pn;
        p[m] = rhs[m - 1] / diag[m - 1];
        for i in (0..m - 1).rev() {
            p[i + 1] = (rhs[i] - upper[i] * p[i + 2]) / diag[i];
        }
        let (mut q_sum, mut q_min, mut q_max) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
        let (mut tm, mut ts) = (0.0, 0.0);
        for (f, (film, wet, dx)) in faces.iter().enumerate() {
            let dp = (p[f + 1] - p[f]) / dx;
            let q = -film.conductance_x * dp / (12.0 * mu) + 0.5 * u * film.couette_height;
            q_sum += q * dx;
            q_min = q_min.min(q);
            q_max = q_max.max(q);
            if *wet {
                tm += (-mu * u * film.shear_moving - 0.5 * film.shear_pressure_height * dp) * dx;
                ts += (mu * u * film.shear_stationary - 0.5 * film.shear_pressure_height * dp) * dx;
            }
        }
        let q = q_sum / length;
        // Self-check of the solve (rounding in the Thomas sweep only).
        assert!((q_max - q_min).abs() <= 1e-6 * q.abs(), "flux not uniform: {q_min} {q_max}");
        (q, tm / length, ts / length)
    }

    fn homogenised(wav: &WavyFilmModel<Smooth>, h0: f64, mu: f64, u: f64, g: f64) -> (f64, f64, f64) {
        let f = wav.local(h0);
        (
            -f.conductance_x * g / (12.0 * mu) + 0.5 * u * f.couette_height,
            -mu * u * f.shear_moving - 0.5 * f.shear_pressure_height * g,
            mu * u * f.shear_stationary - 0.5 * f.shear_pressure_height * g,
        )
    }

    /// The homogenised flux and mean shear stresses against the resolved
    /// solve, for Couette, Poiseuille and mixed flow, with and without
    /// contact. The resolved answer is second order in the cell size (its face
    /// sums are midpoint rules of smooth pieces), so: the error must fall at
    /// least 3.5x when the cells are halved, and the Richardson extrapolation (4 r_2n - r_n)/3, which
    /// removes the second-order term, must agree with the homogenised value to
    /// 1e-7 and be at least 10x closer than r_2n. Errors are relative to the
    /// flux and to the larger of the two mean shears. The uncut sinusoid's
    /// periodic face sums converge spectrally: there both grids must already
    /// agree to 1e-8, the rounding level of a Thomas sweep over 8000 cells
    /// whose conductances span four decades.
    #[test]
    fn homogenisation_matches_groove_resolving_solve() {
        let mu = 0.01;
        let flows = [(1.0, 0.0), (0.0, 2e10), (2.0, -3e10)];
        for profile in [WaveProfile::Sawtooth, WaveProfile::Sinusoid] {
            for &(ratio, cut) in &[(1.5, 1e-9), (3.0, 1e-9), (1.1, 1e-9), (0.8, 0.3e-6), (0.3, 0.2e-6)] {
                let wav = WavyFilmModel::new(profile, A, Smooth::default()).unwrap().with_cut_gap(cut).unwrap();
                let h0 = ratio * A;
                for &(u, g) in &flows {
                    let exact = homogenised(&wav, h0, mu, u, g);
                    let shear_scale = exact.1.abs().max(exact.2.abs());
                    let err = |r: (f64, f64, f64)| {
                        let e = [
                            (r.0 - exact.0).abs() / exact.0.abs(),
                            (r.1 - exact.1).abs() / shear_scale,
                            (r.2 - exact.2).abs() / shear_scale,
                        ];
                        e.into_iter().fold(0.0, f64::max)
                    };
                    let coarse = resolved_film(&wav, h0, mu, u, g, 1000, 4);
                    let fine = resolved_film(&wav, h0, mu, u, g, 2000, 4);
                    let extrapolated = (
                        (4.0 * fine.0 - coarse.0) / 3.0,
                        (4.0 * fine.1 - coarse.1) / 3.0,
                        (4.0 * fine.2 - coarse.2) / 3.0,
                    );
                    let (ec, ef, ex) = (err(coarse), err(fine), err(extrapolated));
                    let label = format!("{profile:?} h/A {ratio} cut {cut} U {u} G {g}: {ec:.2e} {ef:.2e} {ex:.2e}");
                    let spectral = profile == WaveProfile::Sinusoid && wav.contact_fraction(h0) == 0.0;
                    if spectral {
                        assert!(ec < 1e-8 && ef < 1e-8, "{label}");
                    } else {
                        assert!(ef < ec / 3.5, "not second order: {label}");
                        assert!(ex < 1e-7 && ex < ef / 10.0, "extrapolation: {label}");
                    }
                }
            }
        }
    }

    #[test]
    fn invalid_inputs_are_rejected_and_extremes_are_finite() {
        let s = Smooth::default();
        assert!(matches!(
            WavyFilmModel::new(WaveProfile::Sawtooth, -1e-6, s),
            Err(WavinessError::InvalidAmplitude { .. })
        ));
        assert!(WavyFilmModel::new(WaveProfile::Sawtooth, f64::NAN, s).is_err());
        let w = WavyFilmModel::new(WaveProfile::Sinusoid, A, s).unwrap();
        assert!(matches!(w.with_cut_gap(0.0), Err(WavinessError::InvalidCutGap { .. })));
        assert!(w.with_cut_gap(f64::INFINITY).is_err());
        let pc = WavyFilmModel::rough(WaveProfile::Sinusoid, A, PatirCheng::new(0.2e-6, 1.0, 0.5).unwrap()).unwrap();
        for &h in &[-1.0, -1e-5, -A, 0.0, DEFAULT_CUT_GAP, 1e-3, 1.0] {
            for v in fields(&w.local(h)).into_iter().chain(fields(&pc.local(h))) {
                assert!(v.is_finite(), "h {h}");
            }
            assert!(w.local(h).conductance_x > 0.0 && pc.local(h).conductance_x > 0.0);
        }
        assert_eq!(w.contact_fraction(-1.0), 1.0);
        assert_eq!(w.contact_fraction(3.0 * A), 0.0);
        assert!((w.wave(0.25) - A).abs() < 1e-20 && (w.wave(1.25) - A).abs() < 1e-20);
        let saw = WavyFilmModel::new(WaveProfile::Sawtooth, A, s).unwrap();
        assert!((saw.wave(0.0) + A).abs() < 1e-20 && saw.wave(0.5).abs() < 1e-20);
    }

    /// Timing for the report only (not asserted).
    #[test]
    fn timing_of_local() {
        let n = 20_000;
        let pc = PatirCheng::new(0.3e-6, 1.0, 0.5).unwrap();
        for profile in [WaveProfile::Sawtooth, WaveProfile::Sinusoid] {
            let smooth = WavyFilmModel::new(profile, A, Smooth::default()).unwrap();
            let rough = WavyFilmModel::rough(profile, A, pc).unwrap();
            for &(lo, span, label) in
                &[(1.5, 3.0, "no contact, h/A in [1.5, 4.5]"), (0.2, 1.0, "contact, h/A in [0.2, 1.2]")]
            {
                let time = |m: &dyn FilmModel| {
                    let start = std::time::Instant::now();
                    let mut acc = 0.0;
                    for i in 0..n {
                        let h = A * (lo + span * (i % 997) as f64 / 997.0);
                        acc += std::hint::black_box(m.local(std::hint::black_box(h))).conductance_x;
                    }
                    (start.elapsed().as_nanos() as f64 / n as f64, acc)
                };
                let (ts, _) = time(&smooth);
                let (tr, _) = time(&rough);
                println!(
                    "Waviness {profile:?}, {label}: Smooth inner {ts:.0} ns/call, PatirCheng inner {tr:.0} ns/call"
                );
            }
        }
    }
}
