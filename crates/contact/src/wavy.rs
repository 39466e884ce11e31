//! Elastic contact of the skirt's machined waviness with the liner.
//!
//! # Geometry and the input
//!
//! The skirt carries circumferential grooves: a periodic profile w(x) in the
//! axial direction of amplitude A (crest height above the profile's mean line,
//! i.e. half the peak-to-valley height) and wavelength lambda_w, with a crest
//! at x = 0. The input of every function here is the **mean-plane separation
//! d**: the gap from the liner to the mean line of the wavy surface, which is
//! the film's averaged gap h_T. Crests touch when d falls to A (smooth
//! surfaces) and d may fall below A: the crests flatten elastically.
//!
//! Two profiles ([`WaveShape`]): `Sinusoid` w = A cos(k x) and `Sawtooth`, the
//! symmetric triangular wave w = A (1 - 2|k x|/pi) on |k x| <= pi (straight
//! flanks of slope 4A/lambda_w, sharp crests and valleys: the thesis's
//! Fig. 4.34 pattern), k = 2 pi / lambda_w. (A ramp-and-drop sawtooth has the
//! same uniform height distribution, hence the same homogenised film
//! coefficients, but its vertical flank is outside small-slope contact
//! theory: for contact the symmetric form is the one that has a solution.) Both are plane-strain problems
//! (the grooves run round the skirt, far longer than lambda_w), solved with
//! the small-slope half-space theory with composite modulus E*.
//!
//! # Smooth surfaces: exact solutions
//!
//! With the contact over |k x| <= 2 psi per period, the tangent half-angle map
//! T = tan(k x / 2) turns the periodic singular integral equation into the
//! standard finite-interval one (Westergaard, "Bearing pressures and cracks", J. Appl. Mech. 6 (1939)
//! A49-A53; the general method is in
//! Block and Keer, "Periodic contact problems in plane elasticity", J. Mech.
//! Mater. Struct. 3 (2008) 1207-1237):
//!
//! * **Sinusoid** (Westergaard; Johnson, *Contact Mechanics*, 1985, Sec. 13.2):
//!   complete contact at p* = pi E* A / lambda_w; below it
//!   p_mean / p* = sin^2 psi (psi = pi a / lambda_w, a the contact half-width).
//! * **Sawtooth** (derived here by the same map; its small-load limit is the
//!   blunt 2-D wedge, Johnson ch. 5): p(T) = (2 A k E* / pi^2) arccosh(b/|T|),
//!   b = tan psi, whose mean is p_mean = p_s artanh(sin psi),
//!   p_s = 4 A E* / (pi lambda_w). Complete contact needs infinite pressure
//!   (the sharp valley), so the mean gap only tends to zero.
//!
//! The mean gap g_mean (average over a wavelength of the deformed gap) follows
//! from a profile-independent identity: an increment of load at fixed contact
//! width is the periodic flat-punch pressure of that width, whose mean-gap
//! compliance is d g_mean / d p_mean = (4 / (E* k)) ln sin psi. Integrating
//! from g_mean = A at zero load:
//!
//! * sinusoid: g_mean / A = 1 - P + P ln P, P = p_mean / p* (the classical result;
//!   zero at P = 1);
//! * sawtooth: g_mean / A = 1 + (4/pi^2) [Li_2(1-s) + Li_2(-s) + ln s ln(1+s) - pi^2/6],
//!   s = sin psi = tanh(p_mean / p_s) (tends to 0 as p_mean -> inf).
//!
//! The tests check both against the full-contact closed form, the 2-D Hertz
//! and wedge limits, and an independent boundary-element solution.
//!
//! # Roughness riding on the crests
//!
//! With a rough surface (Greenwood-Tripp, [`crate::greenwood_tripp`]) the
//! asperities on the crests carry the load on the local gap between the liner
//! and the *deformed* crests, and the crests deform under that asperity load.
//! Two models ([`RoughWaveModel`]):
//!
//! * **Coupled** (default, numerically exact within Greenwood-Tripp and
//!   half-space elasticity): g(theta) = d - w(theta) + u(theta; p),
//!   p = p_GT(g), mean(g) = d, solved on a periodic boundary-element grid by
//!   Newton-CG with FFT-applied influence ([`crate::periodic`]). Validated
//!   against an independent dense solver (test
//!   `rough_models_against_dense_coupled_solution`) and its limits (smooth
//!   crests, plain Greenwood-Tripp for tiny waves).
//! * **Series** (closed forms only): rigid crests with asperities carry
//!   p_r(d_r) = (1/pi) int_0^pi p_GT(d_r - w(theta)) d theta at separation
//!   d_r; the elastic crests under that load lose A - g_mean(p) of separation
//!   (the smooth solution above); the approaches add:
//!   d = d_r(p) - A + g_mean(p), dp/dd = p_r' / (1 + g_mean' p_r').
//!   Exact in both limits (sigma -> 0; A -> 0), smooth and monotone, but it
//!   charges the crests with the flattening of the concentrated Westergaard
//!   pressure while the asperities spread the load and flatten them less: it
//!   is too compliant. Measured against the coupled model (A = 5 um,
//!   lambda_w = 200 um, sigma = 0.4 um): within 2 % while only the crests'
//!   asperities touch (d >= A), within 7 % at p ~ 1e-3 p* (a few MPa), 17-36 %
//!   low at p ~ 1e-2 .. 5e-2 p* (tens to hundreds of MPa).
//!
//! Both are zero for d >= A + LAMBDA_CUTOFF sigma and finite, smooth and
//! monotone for every d, including d <= 0 (deep asperity contact carries the
//! excess). Either law is tabulated once per [`WavyContact`] (nodes spaced
//! sigma/4 near first contact, geometric deeper; cubic Hermite in ln p with
//! the exact node derivatives), and solved directly outside the table.

use std::f64::consts::PI;

use crate::dilog::li2;
use crate::error::{finite, positive, ContactError};
use crate::greenwood_tripp::{GreenwoodTripp, LAMBDA_CUTOFF};
use crate::periodic::CoupledProblem;
use crate::quadrature::{adaptive, GaussLegendre};

/// Groove profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaveShape {
    /// w = A cos(2 pi x / lambda_w).
    Sinusoid,
    /// Symmetric triangular wave w = A (1 - 4|x|/lambda_w), |x| <= lambda_w/2.
    Sawtooth,
}

/// Groove profile, amplitude and wavelength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waviness {
    shape: WaveShape,
    amplitude: f64,
    wavelength: f64,
}

impl Waviness {
    /// amplitude A (m, crest above mean line) and wavelength (m), both > 0.
    /// The flank slope (2 pi A / lambda_w for the sinusoid, 4 A / lambda_w for
    /// the sawtooth) must not exceed 1: the half-space theory is a
    /// small-slope theory.
    pub fn new(shape: WaveShape, amplitude: f64, wavelength: f64) -> Result<Self, ContactError> {
        positive("amplitude", amplitude)?;
        positive("wavelength", wavelength)?;
        let w = Self { shape, amplitude, wavelength };
        if w.max_slope() > 1.0 {
            return Err(ContactError::InvalidParameter {
                name: "amplitude",
                value: amplitude,
                reason: "flank slope above 1: small-slope contact theory does not apply",
            });
        }
        Ok(w)
    }
    /// Profile shape.
    pub fn shape(&self) -> WaveShape {
        self.shape
    }
    /// Amplitude A (m).
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }
    /// Wavelength (m).
    pub fn wavelength(&self) -> f64 {
        self.wavelength
    }
    /// Largest flank slope |dw/dx|.
    pub fn max_slope(&self) -> f64 {
        match self.shape {
            WaveShape::Sinusoid => 2.0 * PI * self.amplitude / self.wavelength,
            WaveShape::Sawtooth => 4.0 * self.amplitude / self.wavelength,
        }
    }
    /// Profile height w above the mean line at axial position x (m); crest at x = 0.
    pub fn height(&self, x: f64) -> f64 {
        self.height_at_phase(2.0 * PI * x / self.wavelength)
    }
    /// Height at phase theta = k x (rad).
    fn height_at_phase(&self, theta: f64) -> f64 {
        match self.shape {
            WaveShape::Sinusoid => self.amplitude * theta.cos(),
            WaveShape::Sawtooth => {
                let t = theta.rem_euclid(2.0 * PI);
                let t = if t > PI { 2.0 * PI - t } else { t };
                self.amplitude * (1.0 - 2.0 * t / PI)
            }
        }
    }
}

/// Mean pressure, its derivative and the contact fraction at one separation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WavyContactState {
    /// Mean contact pressure over a wavelength (Pa).
    pub pressure: f64,
    /// d pressure / d separation (Pa/m), <= 0.
    pub dpressure_dgap: f64,
    /// Fraction of the wavelength inside the crests' elastic contact, 2a/lambda_w,
    /// at the carried load (for rough crests: the footprint of the smooth
    /// elastic solution at that load; the asperities' real area is smaller,
    /// see [`GreenwoodTripp::real_area_fraction`]).
    pub contact_fraction: f64,
}

impl WavyContactState {
    const ZERO: Self = Self { pressure: 0.0, dpressure_dgap: 0.0, contact_fraction: 0.0 };
}

/// Mean gap of a smooth elastic wave under a given mean load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticWaveGap {
    /// Mean gap over a wavelength (m).
    pub mean_gap: f64,
    /// d mean_gap / d mean pressure (m/Pa), <= 0 (-inf at zero load).
    pub dgap_dpressure: f64,
    /// 2a / lambda_w.
    pub contact_fraction: f64,
}

/// The exact plane-strain contact of a smooth wavy surface with a flat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElasticWave {
    waviness: Waviness,
    e_star: f64,
    /// p* (sinusoid) or p_s (sawtooth), Pa.
    p_ref: f64,
}

impl ElasticWave {
    /// From the profile and the composite modulus E* (Pa).
    pub fn new(waviness: Waviness, e_star: f64) -> Result<Self, ContactError> {
        positive("e_star", e_star)?;
        let (a, l) = (waviness.amplitude, waviness.wavelength);
        let p_ref = match waviness.shape {
            WaveShape::Sinusoid => PI * e_star * a / l,
            WaveShape::Sawtooth => 4.0 * a * e_star / (PI * l),
        };
        Ok(Self { waviness, e_star, p_ref })
    }

    /// The profile.
    pub fn waviness(&self) -> &Waviness {
        &self.waviness
    }

    /// Mean pressure of complete contact: p* = pi E* A / lambda_w for the
    /// sinusoid, infinite for the sawtooth.
    pub fn complete_contact_pressure(&self) -> f64 {
        match self.waviness.shape {
            WaveShape::Sinusoid => self.p_ref,
            WaveShape::Sawtooth => f64::INFINITY,
        }
    }

    /// sin psi at mean pressure p (p >= 0).
    fn sin_psi(&self, p: f64) -> f64 {
        match self.waviness.shape {
            WaveShape::Sinusoid => (p / self.p_ref).min(1.0).sqrt(),
            WaveShape::Sawtooth => (p / self.p_ref).tanh(),
        }
    }

    /// Contact fraction 2a/lambda_w = 2 psi / pi at mean pressure p.
    pub fn contact_fraction(&self, p: f64) -> f64 {
        if !(p > 0.0) {
            return 0.0;
        }
        2.0 / PI * self.sin_psi(p).asin()
    }

    /// Mean gap and its pressure derivative at mean pressure p >= 0 (Pa).
    pub fn mean_gap(&self, p: f64) -> Result<ElasticWaveGap, ContactError> {
        crate::error::non_negative("mean_pressure", p)?;
        let a = self.waviness.amplitude;
        if p == 0.0 {
            return Ok(ElasticWaveGap { mean_gap: a, dgap_dpressure: f64::NEG_INFINITY, contact_fraction: 0.0 });
        }
        let k = 2.0 * PI / self.waviness.wavelength;
        let s = self.sin_psi(p);
        let compliance = 4.0 / (self.e_star * k);
        let gap = match self.waviness.shape {
            WaveShape::Sinusoid => {
                let big_p = p / self.p_ref;
                if big_p >= 1.0 {
                    return Ok(ElasticWaveGap { mean_gap: 0.0, dgap_dpressure: 0.0, contact_fraction: 1.0 });
                }
                a * sinusoid_gap_ratio(big_p)
            }
            WaveShape::Sawtooth => a * sawtooth_gap_ratio(p / self.p_ref),
        };
        Ok(ElasticWaveGap {
            mean_gap: gap,
            dgap_dpressure: compliance * s.ln(),
            contact_fraction: self.contact_fraction(p),
        })
    }

    /// The load at mean-plane separation d (m): the inverse of [`Self::mean_gap`].
    /// Zero for d >= A; an error for d <= 0 (complete contact of a smooth
    /// surface; for the sinusoid the load there is anything >= p*).
    pub fn load(&self, d: f64) -> Result<WavyContactState, ContactError> {
        finite("separation", d)?;
        let a = self.waviness.amplitude;
        if d >= a {
            return Ok(WavyContactState::ZERO);
        }
        if d <= 0.0 {
            return Err(ContactError::BeyondCompleteContact { separation: d });
        }
        // Solve g_mean(p) = d, g_mean strictly decreasing, by Newton with a
        // bisection safeguard on a bracket [lo, hi].
        let mut lo = 0.0;
        let mut hi = match self.waviness.shape {
            WaveShape::Sinusoid => self.p_ref,
            WaveShape::Sawtooth => {
                // g/A ~ (8/pi^2) exp(-2 p/p_s) for large p: start above that.
                let mut q = (0.5 * (8.0 * a / (PI * PI * d)).ln()).max(0.0) + 2.0;
                while a * sawtooth_gap_ratio(q) > d {
                    q *= 2.0;
                }
                q * self.p_ref
            }
        };
        let mut p = 0.5 * (lo + hi);
        for _ in 0..200 {
            let g = self.mean_gap(p)?;
            let f = g.mean_gap - d;
            if f > 0.0 {
                lo = p;
            } else {
                hi = p;
            }
            let newton = p - f / g.dgap_dpressure;
            let next = if newton.is_finite() && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
            if (next - p).abs() <= 1e-15 * p.abs() || hi - lo <= 1e-15 * hi {
                p = next;
                break;
            }
            p = next;
        }
        let g = self.mean_gap(p)?;
        Ok(WavyContactState {
            pressure: p,
            dpressure_dgap: 1.0 / g.dgap_dpressure,
            contact_fraction: g.contact_fraction,
        })
    }
}

/// g_mean / A = 1 - P + P ln P, written in e = 1 - P near complete contact
/// (sum_{k>=2} e^k / (k (k-1))) to avoid the cancellation there.
fn sinusoid_gap_ratio(big_p: f64) -> f64 {
    let e = 1.0 - big_p;
    if e < 0.1 {
        let mut sum = 0.0;
        let mut power = e;
        for k in 2..60 {
            power *= e;
            let term = power / ((k * (k - 1)) as f64);
            sum += term;
            if term < 1e-18 * sum {
                break;
            }
        }
        sum
    } else {
        1.0 - big_p + big_p * big_p.ln()
    }
}

/// Sawtooth g_mean / A as a function of q = p_mean / p_s, s = tanh q.
///
/// For s <= 1/2 the dilogarithm form; above it the equivalent
/// g_mean / A = -(8/pi^2) int_s^1 ln t / (1 - t^2) dt, written with
/// t = 1 - e u, e = 1 - s = 2/(exp(2q) + 1), so nothing cancels as s -> 1.
fn sawtooth_gap_ratio(q: f64) -> f64 {
    if q <= 0.0 {
        return 1.0;
    }
    let s = q.tanh();
    if s <= 0.5 {
        let bracket = li2(1.0 - s) + li2(-s) + s.ln() * s.ln_1p() - PI * PI / 6.0;
        return 1.0 + 4.0 / (PI * PI) * bracket;
    }
    let x = (-2.0 * q).exp();
    let e = 2.0 * x / (1.0 + x);
    let rule = gl20();
    let mut f = |u: f64| (-e * u).ln_1p() / (u * (2.0 - e * u));
    -8.0 / (PI * PI) * rule.integrate(0.0, 1.0, &mut f)
}

fn gl20() -> &'static GaussLegendre {
    static RULE: std::sync::OnceLock<GaussLegendre> = std::sync::OnceLock::new();
    RULE.get_or_init(|| GaussLegendre::new(20))
}

/// Tabulated rough-wave law: nodes sorted by increasing separation.
#[derive(Debug, Clone)]
struct RoughTable {
    d: Vec<f64>,
    p: Vec<f64>,
    dp: Vec<f64>,
    /// Converged local gaps at the deepest node (coupled model), the start
    /// for solves below the table.
    bottom_gap: Vec<f64>,
    /// `int_{d_i}^{d_last} p` per node, Pa m: the interpolant's integral,
    /// for [`WavyContact::pressure_integral_continued`].
    integral: Vec<f64>,
}

impl RoughTable {
    /// The interval `[d_i, d_{i+1}]` that holds `d` (clamped to the table).
    fn interval(&self, d: f64) -> usize {
        let n = self.d.len();
        self.d.partition_point(|&x| x <= d).clamp(1, n - 1) - 1
    }

    /// The interpolant's pressure and slope at `d` in interval `i`: cubic
    /// Hermite in ln p where both ends carry load (the law is near
    /// exponential in the separation), in p where one end is zero.
    fn interpolate(&self, i: usize, d: f64) -> (f64, f64) {
        let (d0, d1) = (self.d[i], self.d[i + 1]);
        let h = d1 - d0;
        let t = (d - d0) / h;
        let (p, dp) = if self.p[i] > 0.0 && self.p[i + 1] > 0.0 {
            let (g0, g1) = (self.p[i].ln(), self.p[i + 1].ln());
            let (s0, s1) = (self.dp[i] / self.p[i], self.dp[i + 1] / self.p[i + 1]);
            let (g, dg) = hermite(t, h, g0, s0, g1, s1);
            let p = g.exp();
            (p, dg * p)
        } else {
            hermite(t, h, self.p[i], self.dp[i], self.p[i + 1], self.dp[i + 1])
        };
        (p.max(0.0), dp)
    }

    /// `int_a^b p` of the interpolant within interval `i` (8-point
    /// Gauss-Legendre: the interpolant is smooth inside an interval, and
    /// the rule's error is below 1e-12 of the integral at the table's
    /// spacing).
    fn integrate(&self, i: usize, a: f64, b: f64) -> f64 {
        let rule = gl8();
        let mut f = |x: f64| self.interpolate(i, x).0;
        rule.integrate(a, b, &mut f)
    }

    /// Fills [`Self::integral`] from the top node down.
    fn with_integral(mut self) -> Self {
        let n = self.d.len();
        let mut integral = vec![0.0; n];
        for i in (0..n.saturating_sub(1)).rev() {
            integral[i] = integral[i + 1] + self.integrate(i, self.d[i], self.d[i + 1]);
        }
        self.integral = integral;
        self
    }
}

fn gl8() -> &'static GaussLegendre {
    static RULE: std::sync::OnceLock<GaussLegendre> = std::sync::OnceLock::new();
    RULE.get_or_init(|| GaussLegendre::new(8))
}

/// How the roughness on the crests is combined with the crests' elasticity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RoughWaveModel {
    /// The exact coupled problem, solved numerically ([`crate::periodic`]
    /// docs): Greenwood-Tripp on the deformed crests. The default.
    #[default]
    Coupled,
    /// Asperity layer and elastic crests as compliances in series (closed
    /// forms only; exact in both limits, too compliant in between: see the
    /// module docs for its measured error).
    Series,
}

/// Largest panel count of the coupled solve; finer crests use the series model.
const MAX_PANELS: usize = 2048;
/// Smallest sigma / A solved by the coupled model.
const MIN_COUPLED_RATIO: f64 = 1e-3;

/// Mean load carried by a wavy (optionally rough) skirt surface against the liner.
#[derive(Debug, Clone)]
pub struct WavyContact {
    wave: ElasticWave,
    asperities: Option<GreenwoodTripp>,
    model: RoughWaveModel,
    coupled: Option<CoupledProblem>,
    table: Option<RoughTable>,
}

impl WavyContact {
    /// Smooth crests (no roughness): the exact elastic solution alone.
    pub fn smooth(waviness: Waviness, e_star: f64) -> Result<Self, ContactError> {
        Ok(Self {
            wave: ElasticWave::new(waviness, e_star)?,
            asperities: None,
            model: RoughWaveModel::Series,
            coupled: None,
            table: None,
        })
    }

    /// Rough crests, exact coupled model (E* taken from the asperity law).
    /// Builds the table: one Newton solve per node (0.1-1 s in a release build).
    ///
    /// When the coupled solve would need more than 2048 panels per wavelength
    /// (16 across the crests' initial rough zone: sigma/A below about 4e-3 for
    /// the sawtooth's sharp crest) or would be ill-conditioned (sigma/A below
    /// 1e-3), the series model is used instead; [`Self::model`] tells which.
    /// Its error there, measured against the coupled model at sigma/A =
    /// 1e-3 .. 1e-2: within 0.3 % while only asperities touch, 4-30 % low once
    /// the crests carry load (it shrinks only slowly as sigma/A -> 0).
    pub fn rough(waviness: Waviness, asperities: GreenwoodTripp) -> Result<Self, ContactError> {
        Self::rough_with(waviness, asperities, RoughWaveModel::Coupled)
    }

    /// Rough crests with a chosen model.
    pub fn rough_with(
        waviness: Waviness,
        asperities: GreenwoodTripp,
        model: RoughWaveModel,
    ) -> Result<Self, ContactError> {
        let wave = ElasticWave::new(waviness, asperities.e_star())?;
        let mut me = Self { wave, asperities: Some(asperities), model, coupled: None, table: None };
        if model == RoughWaveModel::Coupled {
            match panel_count(&waviness, asperities.roughness().sigma()) {
                Some(n) => {
                    let profile = |t: f64| waviness.height_at_phase(t);
                    me.coupled = Some(CoupledProblem::new(profile, n, waviness.wavelength, asperities));
                }
                None => me.model = RoughWaveModel::Series,
            }
        }
        me.table = Some(me.build_table()?);
        Ok(me)
    }

    /// The deepest mean-plane separation [`Self::evaluate`] answers for rough
    /// crests (every rigid local gap below -32 sigma), or None for smooth ones.
    pub fn deepest_separation(&self) -> Option<f64> {
        self.table.as_ref().and_then(|t| t.d.first().copied())
    }

    /// The model in use (rough crests), or `Series` for smooth crests.
    pub fn model(&self) -> RoughWaveModel {
        self.model
    }

    /// The elastic wave.
    pub fn wave(&self) -> &ElasticWave {
        &self.wave
    }

    /// Separation at and above which nothing touches: A, or A + LAMBDA_CUTOFF sigma.
    pub fn first_contact_separation(&self) -> f64 {
        let a = self.wave.waviness.amplitude;
        match &self.asperities {
            None => a,
            Some(gt) => a + gt.cutoff_gap(),
        }
    }

    /// Mean contact pressure, derivative and contact fraction at mean-plane
    /// separation d (m). Smooth crests: errors for d <= 0 (see
    /// [`ElasticWave::load`]); rough crests: from the table down to
    /// [`Self::deepest_separation`], below it [`ContactError::BeyondTable`]
    /// ([`Self::evaluate_exact`] solves there, slowly).
    pub fn evaluate(&self, d: f64) -> Result<WavyContactState, ContactError> {
        finite("separation", d)?;
        let Some(table) = &self.table else {
            return self.wave.load(d);
        };
        let n = table.d.len();
        if d >= table.d[n - 1] {
            return Ok(WavyContactState::ZERO);
        }
        if d < table.d[0] {
            return Err(ContactError::BeyondTable { separation: d, deepest: table.d[0] });
        }
        let i = table.interval(d);
        let (p, dp) = table.interpolate(i, d);
        Ok(WavyContactState {
            pressure: p,
            dpressure_dgap: dp.min(0.0),
            contact_fraction: self.wave.contact_fraction(p),
        })
    }

    /// [`Self::evaluate`], continued below the table along its tangent at the
    /// deepest node (the pressure's value and slope there), together with the
    /// [`ContactError::BeyondTable`] a caller raises if the state is final.
    ///
    /// For iterations that pass through a too-deep gap on their way to a
    /// shallower answer (a compliant skirt first pressed at its rigid gap
    /// springs back): the tangent keeps the pressure monotone and C1, so
    /// Newton's method sees the right direction, and costs nothing.
    pub fn evaluate_continued(&self, d: f64) -> Result<(WavyContactState, Option<ContactError>), ContactError> {
        match self.evaluate(d) {
            Err(beyond @ ContactError::BeyondTable { .. }) => {
                let table = self.table.as_ref().expect("only a table ends");
                let (d0, p0, dp0) = (table.d[0], table.p[0], table.dp[0]);
                let p = p0 + dp0 * (d - d0);
                let state = WavyContactState {
                    pressure: p,
                    dpressure_dgap: dp0,
                    contact_fraction: self.wave.contact_fraction(p),
                };
                Ok((state, Some(beyond)))
            }
            other => other.map(|s| (s, None)),
        }
    }

    /// `int_d^inf p` (Pa m) of [`Self::evaluate_continued`]'s pressure: zero
    /// from the first contact up, the table's interpolant integrated exactly
    /// within it (its derivative is minus that pressure to 1e-12), the
    /// tangent below it. For the mean pressure of a film cell whose gap
    /// varies linearly across it. Rough crests only: smooth crests have no
    /// table and answer [`ContactError::InvalidParameter`].
    pub fn pressure_integral_continued(&self, d: f64) -> Result<f64, ContactError> {
        finite("separation", d)?;
        let Some(table) = self.table.as_ref().filter(|t| !t.d.is_empty()) else {
            return Err(ContactError::InvalidParameter {
                name: "asperities",
                value: 0.0,
                reason: "the pressure integral is tabulated for rough crests only",
            });
        };
        let n = table.d.len();
        if d >= table.d[n - 1] {
            return Ok(0.0);
        }
        if d < table.d[0] {
            let (d0, p0, dp0) = (table.d[0], table.p[0], table.dp[0]);
            let r = d0 - d;
            return Ok(table.integral[0] + p0 * r - 0.5 * dp0 * r * r);
        }
        let i = table.interval(d);
        Ok(table.integral[i + 1] + table.integrate(i, d, table.d[i + 1]))
    }

    /// The rough law solved directly (no table): slow, exact for the model.
    pub fn evaluate_exact(&self, d: f64) -> Result<WavyContactState, ContactError> {
        finite("separation", d)?;
        match &self.asperities {
            None => self.wave.load(d),
            Some(_) => {
                if d >= self.first_contact_separation() {
                    Ok(WavyContactState::ZERO)
                } else {
                    self.rough_exact(d)
                }
            }
        }
    }

    /// Rigid-crest asperity load p_r(d_r) and dp_r/dd_r.
    fn rigid_asperity_load(&self, gt: &GreenwoodTripp, d_r: f64) -> (f64, f64) {
        let w = &self.wave.waviness;
        let a = w.amplitude;
        let cut = gt.cutoff_gap();
        // Phase beyond which the local gap exceeds the cut-off (no contact).
        let theta_c = match w.shape {
            WaveShape::Sinusoid => ((d_r - cut) / a).clamp(-1.0, 1.0).acos(),
            WaveShape::Sawtooth => (PI / (2.0 * a) * (cut - d_r + a)).clamp(0.0, PI),
        };
        if theta_c <= 0.0 {
            return (0.0, 0.0);
        }
        // Tolerance 1e-9: the integrand is the Greenwood-Tripp table, a C1
        // piecewise cubic in ln F accurate to ~1e-10, so asking for more would
        // only subdivide at its knots.
        let rule = gl20();
        let mut fp = |t: f64| gt.pressure(d_r - w.height_at_phase(t));
        let mut fd = |t: f64| gt.pressure_and_derivative(d_r - w.height_at_phase(t)).dpressure_dgap;
        let p = adaptive(rule, 0.0, theta_c, 1e-9, 0.0, &mut fp) / PI;
        let dp = adaptive(rule, 0.0, theta_c, 1e-9, 0.0, &mut fd) / PI;
        (p, dp)
    }

    /// (d, p, dp/dd) of the series law at rigid-crest separation d_r.
    fn series_point(&self, gt: &GreenwoodTripp, d_r: f64) -> Result<(f64, f64, f64), ContactError> {
        let (p, dp_r) = self.rigid_asperity_load(gt, d_r);
        if p <= 0.0 {
            return Ok((d_r, 0.0, 0.0));
        }
        let g = self.wave.mean_gap(p)?;
        let d = d_r - self.wave.waviness.amplitude + g.mean_gap;
        let dp = dp_r / (1.0 + g.dgap_dpressure * dp_r);
        Ok((d, p, dp))
    }

    /// Depths below first contact of the table nodes: sigma/4 steps over the
    /// first 12 sigma (where ln p bends on the roughness scale), then 6 %
    /// growth capped at A/16 (the crests' elastic scale), until every rigid
    /// local gap is below -32 sigma (a node of the film grid carrying a
    /// localised contact as its cell's mean goes deep: the thesis engine at
    /// 0.1 um waviness reached -16.5 sigma in a slap).
    fn depths(&self, sigma: f64) -> Vec<f64> {
        let a = self.wave.waviness.amplitude;
        let mut depths = vec![0.0];
        let mut u = 0.0;
        let bottom = 2.0 * a + (LAMBDA_CUTOFF + 32.0) * sigma;
        while u < bottom {
            let step = if u < 12.0 * sigma { 0.25 * sigma } else { (0.06 * u).min(a / 16.0).max(0.25 * sigma) };
            u += step;
            depths.push(u);
        }
        depths
    }

    fn build_table(&self) -> Result<RoughTable, ContactError> {
        let Some(gt) = &self.asperities else {
            return Ok(RoughTable { d: vec![], p: vec![], dp: vec![], bottom_gap: vec![], integral: vec![] });
        };
        let top = self.first_contact_separation();
        let depths = self.depths(gt.roughness().sigma());
        let count = depths.len();
        let (mut d, mut p, mut dp) = (vec![0.0; count], vec![0.0; count], vec![0.0; count]);
        let mut bottom_gap = Vec::new();
        match &self.coupled {
            Some(problem) => {
                // Continuation from first contact downward: each solve starts
                // from the previous one, shifted by the change of separation.
                let mut g = problem.rigid_start(top);
                let mut prev = top;
                for (k, &u) in depths.iter().enumerate() {
                    let di = top - u;
                    g.iter_mut().for_each(|x| *x += di - prev);
                    let state = problem.solve(di, g)?;
                    let slot = count - 1 - k;
                    d[slot] = di;
                    p[slot] = state.mean_pressure;
                    dp[slot] = state.dpressure_dgap.min(0.0);
                    g = state.gap;
                    prev = di;
                }
                bottom_gap = g;
            }
            None => {
                for (k, &u) in depths.iter().enumerate() {
                    let (di, pi, dpi) = self.series_point(gt, top - u)?;
                    let slot = count - 1 - k;
                    d[slot] = di;
                    p[slot] = pi;
                    dp[slot] = dpi;
                }
            }
        }
        Ok(RoughTable { d, p, dp, bottom_gap, integral: Vec::new() }.with_integral())
    }

    fn rough_exact(&self, d: f64) -> Result<WavyContactState, ContactError> {
        let Some(gt) = &self.asperities else {
            return self.wave.load(d);
        };
        if let Some(problem) = &self.coupled {
            // Start from the nearest stored state: the table's deepest node
            // when below it, else a rigid start.
            let start = match &self.table {
                Some(t) if !t.bottom_gap.is_empty() && d < t.d[0] => {
                    t.bottom_gap.iter().map(|x| x + (d - t.d[0])).collect()
                }
                _ => problem.rigid_start(d),
            };
            let s = problem.solve(d, start)?;
            let p = s.mean_pressure;
            return Ok(WavyContactState {
                pressure: p,
                dpressure_dgap: s.dpressure_dgap.min(0.0),
                contact_fraction: self.wave.contact_fraction(p),
            });
        }
        // Series: d_r = d + A - g_mean lies in [d, d + A]; the series
        // separation is strictly increasing in d_r: bisect.
        let a = self.wave.waviness.amplitude;
        let (mut lo, mut hi) = (d, d + a);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            let (dm, _, _) = self.series_point(gt, mid)?;
            if dm < d {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (_, p, dp) = self.series_point(gt, 0.5 * (lo + hi))?;
        Ok(WavyContactState { pressure: p, dpressure_dgap: dp, contact_fraction: self.wave.contact_fraction(p) })
    }
}

/// Panels per wavelength for the coupled solve: 16 across the crests
/// initial rough contact zone (rigid local gap below 4 sigma: half-width
/// sqrt(8 sigma/A) rad for the sinusoid, 2 pi sigma/A for the sawtooth), a
/// power of two in [256, MAX_PANELS]; None when more would be needed.
fn panel_count(w: &Waviness, sigma: f64) -> Option<usize> {
    let ratio = sigma / w.amplitude;
    // Below sigma/A = 1e-3 the asperity layer is so much thinner than the
    // crest that the coupled Newton-CG system becomes ill-conditioned
    // (cond ~ K F_3/2 / (k sigma)), while the series model's error vanishes
    // there: use the series model.
    if ratio < MIN_COUPLED_RATIO {
        return None;
    }
    let half_width = match w.shape {
        WaveShape::Sinusoid => (8.0 * ratio).sqrt(),
        WaveShape::Sawtooth => 2.0 * PI * ratio,
    };
    let need = (16.0 * PI / half_width).ceil();
    if !(need <= MAX_PANELS as f64) {
        return None;
    }
    Some((need as usize).next_power_of_two().clamp(256, MAX_PANELS))
}

/// Cubic Hermite value and derivative on an interval of width h at t in [0, 1].
fn hermite(t: f64, h: f64, y0: f64, s0: f64, y1: f64, s1: f64) -> (f64, f64) {
    let t2 = t * t;
    let t3 = t2 * t;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + t;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    let y = h00 * y0 + h10 * h * s0 + h01 * y1 + h11 * h * s1;
    let dy = (6.0 * t2 - 6.0 * t) * (y0 - y1) / h + (3.0 * t2 - 4.0 * t + 1.0) * s0 + (3.0 * t2 - 2.0 * t) * s1;
    (y, dy)
}
