//! The engine cycle: piston secondary motion with a lubricated, compliant,
//! mixed-lubrication skirt, integrated over 720-deg cycles until periodic
//! (MODEL.md Sections 2-3 and 6-10).
//!
//! # State and right-hand side
//!
//! The state is `y = (e_t, e_b, e'_t, e'_b, W_1..W_4)`: the eccentricities,
//! their rates and four friction works (hydrodynamic and contact, thrust and
//! anti-thrust), carried as quadrature states so the integrator's error
//! control covers them too. At a time `t` (crank angle `ca = omega t`):
//!
//! 1. slider-crank kinematics give the piston's axial velocity, the liner
//!    slides past the skirt at `U = -v` (along +z when the piston rises);
//! 2. the gas force comes from the cylinder pressure;
//! 3. the oil viscosity from the liner temperature at the skirt mid-point
//!    (or at each node), with Cross thinning at the node's shear rate `|U|/h`;
//! 4. on each skirt side the gap and its rate follow from `(e, e')`; the
//!    film (averaged Reynolds, JFO cavitation, starved inlet) gives the
//!    pressure and shear; Greenwood-Tripp and the wavy-crest contact give the
//!    contact pressure; the skirt's compliance adds `dh = C p_total`
//!    (Newton's method on the coupled system, or the legacy relaxed
//!    fixed-point iteration);
//! 5. the resultants load the equations of motion ([`crate::piston`]), which
//!    give `e''`; the friction powers `F_f U` drive the work states.
//!
//! # Conservation
//!
//! - Momentum: the film's friction on the skirt is minus its force on the
//!   liner (massless oil, ambient edges), so it is taken as the liner's
//!   traction, node by node, at the node's arm; the skirt's wall shear alone
//!   would miss the pressure on its slope and groove flanks.
//! - Mass: the film stores `d(theta h_T)/dt` ([`FilmStorage::Transient`]):
//!   the film fraction and mean gap of the integrator's last accepted step
//!   are where each film step starts, so a closing, ruptured film fills up
//!   instead of expelling oil it does not hold, and a dry skirt stays dry.
//!   The squeeze rate is the rigid motion's plus, with the elastic squeeze,
//!   the deformation's over the step (MODEL.md Section 4).
//! - Every accepted step adds its film's edge flows, storage, friction
//!   power, squeeze power and viscous dissipation to per-side sums
//!   ([`FilmBalance`] in the summary): the oil count closes against the oil
//!   content's change, the liner's friction work plus the squeeze work
//!   against the dissipation (a quadrature of the velocity profile).

use pfric_contact::{GreenwoodTripp, WavyContact};
use pfric_reynolds::film_model::Tabulated;
use pfric_reynolds::flow_factors::PatirCheng;
use pfric_reynolds::waviness::{WaveProfile, Waviness};
use pfric_reynolds::{
    Cavitation, FilmModel, FilmProblem, FilmSolver, FilmSummary, NodeField, Smooth, SolverOptions, Start, Storage,
};

use crate::bdf::{AbsTol, Bdf, BdfError, BdfOptions, OdeSystem};
use crate::compliance::ComplianceMatrix;
use crate::gas::CylinderPressure;
use crate::kinematics::SliderCrank;
use crate::liner::SkirtOilTemperature;
use crate::lubricant::Oil;
use crate::piston::{PistonInertia, PistonLoads};
use crate::skirt::{Side, SideMesh, SkirtGeometry};
use crate::DynamicsError;

/// Where the oil viscosity comes from.
#[derive(Clone, Debug)]
pub enum Viscosity {
    /// One value for the whole cycle (the legacy model), Pa s.
    Constant(f64),
    /// An oil at the liner temperature: at the skirt mid-point, or at each
    /// node when `per_node` (App. B).
    Oil {
        /// The oil.
        oil: Oil,
        /// The liner temperature seen by the skirt.
        temperature: SkirtOilTemperature,
        /// Evaluate at each node's own liner position.
        per_node: bool,
    },
}

/// Surface texture of the skirt as the film sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Texture {
    /// Composite RMS roughness, m (0: smooth).
    pub roughness: f64,
    /// Peklenik number of the roughness.
    pub gamma: f64,
    /// Machining waviness: profile, amplitude (m) and wavelength (m).
    pub waviness: Option<(WaveProfile, f64, f64)>,
}

/// Asperity and crest contact.
#[derive(Clone, Debug)]
pub struct ContactSettings {
    /// Greenwood-Tripp asperity law (composite roughness and E*).
    pub asperities: GreenwoodTripp,
    /// Boundary friction coefficient.
    pub boundary_friction: f64,
}

/// How the skirt's deformation is coupled to its film.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coupling {
    /// No deformation.
    Rigid,
    /// The legacy iteration: film, then `dh = C p`, relaxed, until the gap
    /// changes by less than `tolerance`; the relaxation factor starts at
    /// `relaxation` and adapts by Aitken's secant rule.
    FixedPoint {
        /// Initial relaxation factor in (0, 1].
        relaxation: f64,
        /// Largest change of the elastic gap accepted as converged, m.
        tolerance: f64,
        /// Iteration limit per evaluation.
        max_iterations: usize,
    },
    /// Ch. 5's combined system: Newton's method on `dh = C p_total(h0 + dh)`
    /// with the Jacobian `I - C (dp/dh + dp_c/dh)` of the film (from the
    /// converged film's own linearisation, [`FilmSolver::pressure_gap_jacobian`])
    /// and of the contact law; the Jacobian is reused across iterations and
    /// evaluations while the residual falls fast, and rebuilt when it does not.
    Newton {
        /// Largest change of the elastic gap accepted as converged, m.
        tolerance: f64,
        /// Iteration limit per evaluation.
        max_iterations: usize,
    },
}

/// The Newton coupling rebuilds its Jacobian when the residual falls by less
/// than this factor in one iteration (a fresh Jacobian gives quadratic
/// convergence; a kept one still gives a fast linear rate while the state
/// has moved little).
const NEWTON_SLOW: f64 = 0.25;
/// Shortest fraction of a Newton step the coupling's backtracking tries
/// before it takes the step anyway (with a fresh Jacobian).
const NEWTON_MIN_DAMPING: f64 = 1.0 / 64.0;
/// A Newton coupling whose backtracking stalls (no step lowers the
/// residual) is accepted if its residual is within this factor of the
/// tolerance, and counted in [`CycleCounters::coupling_stalls`].
const NEWTON_STALL_FACTOR: f64 = 10.0;
/// First Levenberg-Marquardt shift of a stalled Newton coupling (then x4 on
/// every further stall, /4 on every full step that lowers the residual).
const NEWTON_MIN_LEVENBERG: f64 = 0.25;
/// Largest shift: beyond it the step is nearly the fixed-point one, which
/// diverges where the skirt presses on the liner.
const NEWTON_MAX_LEVENBERG: f64 = 16.0;
/// Gap below which the Newton coupling's step limiter measures the closing
/// against this value instead, m (a gap at or below zero, where wavy crests
/// touch, may still close by this much).
const NEWTON_GAP_FLOOR: f64 = 0.1e-6;

/// The Newton coupling's Jacobian `J = I - C (S + D)` of one side, LU-factorised
/// (dense, partial pivoting): `S = dp/dh` of the film, `D = diag(dp_c/dh)` of
/// the contact law. `C` is positive (pressure opens the gap) and `S`, `D`
/// are negative (a wider gap carries less pressure), so `J` is `I` plus a
/// positive operator: well conditioned however stiff the contact, where the
/// fixed-point iteration's contraction factor `|C (S + D)|` exceeds one.
///
/// Where `C` is invertible on its free nodes ([`Stiffness::of`]) the system
/// is factorised in its stiffness form instead. With `F` the free nodes and
/// `X` the held ones (ring belt, pin bosses: zero rows and columns of `C`),
/// `M = S + D` and `K = C_FF^-1`, the step of `(J + mu I) d = (1 + mu) G` is
///
/// ```text
/// d_X = G_X,     ((1 + mu) K - M_FF) d_F = (1 + mu) K G_F + M_FX G_X,
/// ```
///
/// the same step without the `n^3` product `C M`, which is three quarters of
/// the work of a rebuild (2 n^3 of the product, 2/3 n^3 of the
/// factorisation). A `C` singular on its free nodes (an FE matrix
/// interpolated from fewer FE nodes than film nodes) keeps the compliance
/// form.
struct NewtonJacobian {
    /// `J` (compliance form, n x n) or `K - M_FF` (stiffness form).
    matrix: faer::Mat<f64>,
    lu: faer::linalg::solvers::PartialPivLu<f64>,
    /// The same with the Levenberg shift, factorised, for the last `mu > 0` asked for.
    shifted: Option<(f64, faer::linalg::solvers::PartialPivLu<f64>)>,
    /// The stiffness form's `K` and node sets, and `M_FX`.
    stiffness: Option<(std::sync::Arc<Stiffness>, faer::Mat<f64>)>,
    /// Free-node right-hand side of the stiffness form.
    scratch: Vec<f64>,
    n: usize,
    /// The transient film's step the film was linearised at (None: the
    /// quasi-steady start): the elastic squeeze makes `dp/dh` grow like
    /// `1/dt`, so a Jacobian serves only steps near its own.
    step: Option<f64>,
}

/// Steps within this ratio of a Newton coupling Jacobian's own keep it: the
/// chord iteration contracts while the Jacobian's `1/dt` part is within a
/// factor of the true one (its error factor is about `1 - dt_J/dt`).
const JACOBIAN_STEP_RATIO: std::ops::RangeInclusive<f64> = 0.5..=2.0;

/// The stiffness `K = C_FF^-1` of a side's compliance on its free nodes.
#[derive(Debug)]
struct Stiffness {
    /// Nodes whose row and column of `C` are not zero.
    free: Vec<usize>,
    /// Nodes held fixed: zero row and column of `C`.
    held: Vec<usize>,
    /// `C_FF^-1`, free x free.
    k: faer::Mat<f64>,
}

impl Stiffness {
    /// Largest entry of `C_FF K - I` accepted: beyond it `C_FF` is too near
    /// singular for its inverse to give the Newton step to the accuracy of
    /// the compliance form.
    const MAX_DEFECT: f64 = 1e-8;

    /// `K = C_FF^-1` by a dense LU of `C_FF`, or `None` when a node has a
    /// zero row but not a zero column (or the reverse), or `C_FF` is
    /// singular or too ill-conditioned (the defect of `C_FF K = I` is
    /// measured).
    fn of(compliance: &ComplianceMatrix) -> Option<Self> {
        use faer::linalg::matmul::matmul;
        use faer::linalg::solvers::Solve;
        use faer::{Accum, Mat, Par};
        let n = compliance.len();
        let c = |i: usize, j: usize| compliance.as_row_major()[i * n + j];
        let (mut free, mut held) = (Vec::new(), Vec::new());
        for i in 0..n {
            let row = (0..n).any(|j| c(i, j) != 0.0);
            let col = (0..n).any(|j| c(j, i) != 0.0);
            match (row, col) {
                (true, true) => free.push(i),
                (false, false) => held.push(i),
                _ => return None,
            }
        }
        let nf = free.len();
        let cff = Mat::<f64>::from_fn(nf, nf, |i, j| c(free[i], free[j]));
        let mut k = Mat::<f64>::identity(nf, nf);
        cff.partial_piv_lu().solve_in_place(k.as_mut());
        if !(0..nf).all(|j| k.col(j).iter().all(|v| v.is_finite())) {
            return None;
        }
        let mut defect = Mat::<f64>::identity(nf, nf);
        matmul(defect.as_mut(), Accum::Add, cff.as_ref(), k.as_ref(), -1.0, Par::Seq);
        let worst = (0..nf).flat_map(|j| defect.col(j).iter()).fold(0.0_f64, |m, v| m.max(v.abs()));
        (worst <= Self::MAX_DEFECT).then_some(Self { free, held, k })
    }
}

impl NewtonJacobian {
    fn new(
        compliance: &ComplianceMatrix,
        stiffness: Option<&std::sync::Arc<Stiffness>>,
        sensitivity: &[f64],
        contact_slope: &[f64],
    ) -> Self {
        use faer::linalg::matmul::matmul;
        use faer::{Accum, Mat, MatRef, Par};
        let n = compliance.len();
        let s = MatRef::from_column_major_slice(sensitivity, n, n);
        let m = |r: usize, c: usize| s[(r, c)] + if r == c { contact_slope[c] } else { 0.0 };
        let (j, stiffness) = match stiffness {
            Some(st) => {
                let (free, held) = (&st.free, &st.held);
                let j = Mat::<f64>::from_fn(free.len(), free.len(), |r, c| st.k[(r, c)] - m(free[r], free[c]));
                let m_fx = Mat::<f64>::from_fn(free.len(), held.len(), |r, c| m(free[r], held[c]));
                (j, Some((st.clone(), m_fx)))
            }
            None => {
                let c = MatRef::from_row_major_slice(compliance.as_row_major(), n, n);
                let mut mm = s.to_owned();
                for (k, d) in contact_slope.iter().enumerate() {
                    mm[(k, k)] += d;
                }
                let mut j = Mat::<f64>::identity(n, n);
                matmul(j.as_mut(), Accum::Add, c, mm.as_ref(), -1.0, Par::Seq);
                (j, None)
            }
        };
        let nf = j.nrows();
        Self { lu: j.partial_piv_lu(), matrix: j, shifted: None, stiffness, scratch: vec![0.0; nf], n, step: None }
    }

    /// Overwrites `rhs` with the step `(J + mu I)^-1 (1 + mu) rhs`: Newton's
    /// for `mu = 0`, tending to the plain fixed-point step `rhs` as `mu`
    /// grows (Levenberg-Marquardt's interpolation, for where Newton's steps
    /// stall). A new `mu` costs one dense factorisation.
    fn solve(&mut self, mu: f64, rhs: &mut [f64]) {
        use faer::linalg::solvers::Solve;
        if self.shifted.as_ref().is_none_or(|(m, _)| *m != mu) && mu != 0.0 {
            let mut a = self.matrix.clone();
            match &self.stiffness {
                // (1 + mu) K - M_FF.
                Some((st, _)) => a += faer::Scale(mu) * &st.k,
                None => {
                    for k in 0..self.n {
                        a[(k, k)] += mu;
                    }
                }
            }
            self.shifted = Some((mu, a.partial_piv_lu()));
        }
        let lu = match &self.shifted {
            Some((m, lu)) if mu != 0.0 && *m == mu => lu,
            _ => &self.lu,
        };
        match &self.stiffness {
            None => {
                lu.solve_in_place(faer::MatMut::from_column_major_slice_mut(rhs, self.n, 1));
                rhs.iter_mut().for_each(|v| *v *= 1.0 + mu);
            }
            Some((st, m_fx)) => {
                // b = (1 + mu) K G_F + M_FX G_X; d_X = G_X stays in rhs.
                let b = &mut self.scratch;
                let nf = b.len();
                b.iter_mut().for_each(|v| *v = 0.0);
                for (c, &fc) in st.free.iter().enumerate() {
                    let g = (1.0 + mu) * rhs[fc];
                    for (slot, k) in b.iter_mut().zip(st.k.col(c).iter()) {
                        *slot += k * g;
                    }
                }
                for (c, &xc) in st.held.iter().enumerate() {
                    let g = rhs[xc];
                    for (slot, m) in b.iter_mut().zip(m_fx.col(c).iter()) {
                        *slot += m * g;
                    }
                }
                lu.solve_in_place(faer::MatMut::from_column_major_slice_mut(b, nf, 1));
                for (r, &fr) in st.free.iter().enumerate() {
                    rhs[fr] = b[r];
                }
            }
        }
    }
}

/// Film grid and solver settings of each skirt side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmSettings {
    /// Nodes along the skirt (axial).
    pub axial_nodes: usize,
    /// Nodes across each side (circumferential).
    pub circumferential_nodes: usize,
    /// Cavitation model.
    pub cavitation: Cavitation,
    /// Oil layer on the liner, m (`None`: fully flooded).
    pub oil_film: Option<f64>,
    /// Ambient (crankcase) pressure at the film edges, gauge, Pa.
    pub boundary_pressure: f64,
    /// Cavitation pressure, gauge, Pa.
    pub cavitation_pressure: f64,
    /// How the film stores oil in time ([`FilmStorage`]).
    pub storage: FilmStorage,
}

/// How the skirt's film stores oil in time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FilmStorage {
    /// The legacy quasi-steady squeeze ([`Storage::Squeeze`]): `theta (dh_T/dh)
    /// dh/dt` where the gap opens, `(dh_T/dh) dh/dt` where it closes, the
    /// film fraction's own rate `h_T dtheta/dt` left out. A closing,
    /// ruptured zone expels oil at the full-film rate and so creates oil
    /// (about 0.4 % of the shipped case's supply; most of a thin or dry
    /// film's load), which the oil balance of each run measures. The
    /// right-hand side of the piston's equations is a function of the state
    /// alone, as the integrator's error control assumes, so it is several
    /// times cheaper.
    QuasiSteady,
    /// The transient JFO film, `d(theta h_T)/dt` with the film fraction
    /// carried from the integrator's last accepted step (one implicit step of
    /// the film per integrator step), and the elastic squeeze where asked
    /// for. Exact in its oil; its right-hand side depends on the step, so the
    /// integrator takes several times the steps.
    #[default]
    Transient,
}

/// Thermal growth of skirt and liner (MODEL.md Section 3, off in the
/// thesis baseline): the liner bore grows by `alpha_l R (T_liner - T_ref)`,
/// opening the gap, with the liner temperature at the node's own liner
/// position; the skirt grows by `alpha_p R (T_skirt(z) - T_ref)`, closing
/// it, with the skirt temperature linear from its top to its bottom.
#[derive(Clone, Debug)]
pub struct Thermal {
    /// Skirt expansion coefficient, 1/K.
    pub alpha_skirt: f64,
    /// Liner expansion coefficient, 1/K.
    pub alpha_liner: f64,
    /// Temperature of the cold (as-machined) geometry, deg C.
    pub reference_c: f64,
    /// Skirt temperature at its top, deg C.
    pub skirt_top_c: f64,
    /// Skirt temperature at its bottom, deg C.
    pub skirt_bottom_c: f64,
    /// The liner temperature along the skirt.
    pub liner: SkirtOilTemperature,
}

impl Thermal {
    /// Change of the radial gap at depth `z` on a skirt of length `length`
    /// and radius `radius`, with the liner at temperature `liner_c` there, m.
    pub fn gap_change(&self, radius: f64, z: f64, length: f64, liner_c: f64) -> f64 {
        let skirt_c = self.skirt_top_c + (self.skirt_bottom_c - self.skirt_top_c) * z / length;
        radius * (self.alpha_liner * (liner_c - self.reference_c) - self.alpha_skirt * (skirt_c - self.reference_c))
    }
}

/// Everything that defines an engine run.
#[derive(Clone, Debug)]
pub struct EngineCase {
    /// Slider crank.
    pub crank: SliderCrank,
    /// Crank speed, rad/s.
    pub omega: f64,
    /// Bore, m.
    pub bore: f64,
    /// Cylinder pressure over the cycle.
    pub pressure: CylinderPressure,
    /// Masses and geometry of piston and pin.
    pub inertia: PistonInertia,
    /// Skirt shape.
    pub skirt: SkirtGeometry,
    /// Film settings.
    pub film: FilmSettings,
    /// Skirt texture.
    pub texture: Texture,
    /// Oil viscosity.
    pub viscosity: Viscosity,
    /// Contact (None: no contact model; a touching skirt then fails).
    pub contact: Option<ContactSettings>,
    /// Compliance of the thrust and anti-thrust sides (None: rigid).
    pub compliance: [Option<ComplianceMatrix>; 2],
    /// Deformation coupling.
    pub coupling: Coupling,
    /// Whether the film feels the rate of the elastic deformation as well as
    /// the rigid motion's (MODEL.md Section 4). Only the Newton coupling can
    /// carry it: the squeeze film resists the deformation's rate with a time
    /// constant `tau = C Z` far above the integrator's step, and the relaxed
    /// fixed-point iteration on `dh = C p` has the gain `tau / dt > 1`.
    pub elastic_squeeze: bool,
    /// Thermal growth (None: cold geometry).
    pub thermal: Option<Thermal>,
}

/// Integration and output settings.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleOptions {
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// Absolute tolerance on the eccentricities, m (rates get this times omega).
    pub atol_eccentricity: f64,
    /// Absolute tolerance on the friction works, J.
    pub atol_work: f64,
    /// Largest number of cycles before giving up on periodicity.
    pub max_cycles: usize,
    /// Cycles are periodic when e_t and e_b repeat within this, m.
    pub periodic_tolerance: f64,
    /// Output step, degrees (divides 720).
    pub output_step_deg: f64,
    /// Crank angles of the last cycle at which the fields are kept.
    pub snapshots_deg: Vec<f64>,
    /// Largest integrator step, degrees.
    pub max_step_deg: f64,
    /// Largest relative change of the film thickness in one integrator step
    /// (the thesis's `dh/h` control, Eq. 5.31); a longer step is rejected
    /// and retried shorter. Infinite: no limit.
    pub max_dh_over_h: f64,
    /// Integrator steps allowed per degree of crank angle between two output
    /// rows before the run stops as [`CycleError::Stalled`]
    /// ([`MAX_STEPS_PER_DEGREE`]).
    pub max_steps_per_degree: usize,
}

impl Default for CycleOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-4,
            atol_eccentricity: 1e-8,
            atol_work: 1e-4,
            max_cycles: 8,
            periodic_tolerance: 0.5e-6,
            output_step_deg: 1.0,
            snapshots_deg: Vec::new(),
            max_step_deg: 2.0,
            max_dh_over_h: 0.1,
            max_steps_per_degree: MAX_STEPS_PER_DEGREE,
        }
    }
}

/// One side's figures at an output crank angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SideRow {
    /// Smallest gap (with deformation), m.
    pub min_gap: f64,
    /// Wetted area, m^2.
    pub wetted_area: f64,
    /// Lateral force of the film, N (+x).
    pub hydro_force: f64,
    /// Lateral force of the contact, N (+x).
    pub contact_force: f64,
    /// Axial friction of the film on the skirt, N (+z, down).
    pub hydro_friction: f64,
    /// Axial boundary friction on the skirt, N.
    pub contact_friction: f64,
    /// Friction power (film + contact), W.
    pub friction_power: f64,
    /// Viscosity at the skirt mid-point, Pa s.
    pub viscosity: f64,
    /// Cumulative hydrodynamic friction work over the cycle, J.
    pub work_hydro: f64,
    /// Cumulative contact friction work, J.
    pub work_contact: f64,
    /// Largest contact pressure, Pa.
    pub peak_contact_pressure: f64,
    /// Largest film pressure (gauge), Pa.
    pub peak_film_pressure: f64,
}

/// The state at an output crank angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CycleRow {
    /// Crank angle, degrees (0..=720).
    pub ca_deg: f64,
    /// Eccentricity at the skirt top, m.
    pub e_t: f64,
    /// Eccentricity at the skirt bottom, m.
    pub e_b: f64,
    /// Thrust and anti-thrust sides.
    pub sides: [SideRow; 2],
    /// Residual of the lateral force balance, N (round-off).
    pub balance_residual: f64,
    /// The thesis's `dh/h` (Eq. 5.31, Fig. 5.5): the largest relative change
    /// of the film thickness over one integrator step, of the steps that
    /// ended since the rows before this one were written (the step that
    /// spans this row, and any shorter ones before it).
    pub dh_over_h: f64,
}

/// Fields of one side at one crank angle.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Crank angle, degrees.
    pub ca_deg: f64,
    /// Side.
    pub side: Side,
    /// Nodes along z and across.
    pub nx: usize,
    /// Nodes across.
    pub ny: usize,
    /// z of each column, m.
    pub z: Vec<f64>,
    /// Arc position of each row, m (0 at the side's centre).
    pub s: Vec<f64>,
    /// Gap per node, m.
    pub gap: Vec<f64>,
    /// Film pressure per node, Pa.
    pub pressure: Vec<f64>,
    /// Film fraction per node.
    pub film_fraction: Vec<f64>,
    /// Contact pressure per node, Pa.
    pub contact_pressure: Vec<f64>,
    /// The film's axial shear stress on the skirt per node, Pa along +z
    /// (down): minus the liner's wall shear, whose integral over the side is
    /// the row's `hydro_friction` (the pressure terms of the momentum
    /// balance add no force, see [`SkirtOde`]'s friction).
    pub shear_stress: Vec<f64>,
}

/// Cycle figures (MODEL.md Section 10).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CycleSummary {
    /// Total skirt friction work over the cycle, J.
    pub friction_work: f64,
    /// Hydrodynamic part, J.
    pub friction_work_hydro: f64,
    /// Contact part, J.
    pub friction_work_contact: f64,
    /// Thrust side, J.
    pub friction_work_thrust: f64,
    /// Anti-thrust side, J.
    pub friction_work_antithrust: f64,
    /// Friction mean effective pressure, Pa (work / displaced volume).
    pub fmep: f64,
    /// Mean friction power, W.
    pub mean_friction_power: f64,
    /// Smallest gap over the cycle, m, and its crank angle, degrees.
    pub min_gap: f64,
    /// Crank angle of the smallest gap.
    pub min_gap_ca_deg: f64,
    /// Largest contact pressure, Pa.
    pub peak_contact_pressure: f64,
    /// Largest film pressure (gauge) at an output row, Pa.
    pub peak_film_pressure: f64,
    /// Crank angle of that row, degrees.
    pub peak_film_pressure_ca_deg: f64,
    /// Lateral kinetic energy lost over the cycle (sum of its decreases), J.
    pub slap_energy: f64,
    /// Largest relative change of the gap over one integrator step.
    pub max_dh_over_h: f64,
    /// Crank angle at the end of that step, degrees.
    pub max_dh_over_h_ca_deg: f64,
    /// Cycles run until periodic.
    pub cycles_to_periodic: usize,
    /// Whether the last two cycles repeated within the tolerance.
    pub periodic: bool,
    /// Change of e_t, e_b between the last two cycles, m.
    pub last_cycle_change: f64,
    /// Indicated mean effective pressure of the pressure trace, Pa.
    pub imep: f64,
    /// The film grid of each side the run used: axial, circumferential nodes.
    pub film_nodes: [usize; 2],
    /// Oil and energy balance of each side's film over the cycle (thrust,
    /// anti-thrust).
    pub balances: [FilmBalance; 2],
}

/// Work counters of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CycleCounters {
    /// Film solves (all sides, all cycles).
    pub reynolds_solves: usize,
    /// Numeric factorisations.
    pub factorizations: usize,
    /// Numeric factorisations on the coarser grids of cold starts.
    pub coarse_factorizations: usize,
    /// Film solves whose warm start failed and were redone cold.
    pub warm_start_failures: usize,
    /// Newton iterations of the film solver.
    pub film_newton_iterations: usize,
    /// Accepted integrator steps.
    pub bdf_steps: usize,
    /// Rejected integrator steps.
    pub bdf_rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: usize,
    /// Jacobian evaluations.
    pub jacobians: usize,
    /// Coupling iterations (fixed-point or Newton; each is one film solve
    /// per side).
    pub coupling_iterations: usize,
    /// Jacobians built by the Newton coupling (each one film linearisation,
    /// one sparse and one dense factorisation).
    pub coupling_jacobians: usize,
    /// Newton couplings accepted at a stall (within 10x the tolerance, where
    /// the discrete film's pressure jumps as nodes switch between full and
    /// ruptured and no deformation meets the tolerance).
    pub coupling_stalls: usize,
    /// Newton coupling steps that had to lean towards the fixed-point
    /// direction (a Levenberg-Marquardt shift), after a full backtracking
    /// found no lower residual along Newton's.
    pub coupling_levenberg: usize,
}

/// Everything a run produces (the default is an empty result, e.g. to list
/// the figures a summary holds).
#[derive(Clone, Debug, Default)]
pub struct CycleResult {
    /// Rows of the last cycle.
    pub rows: Vec<CycleRow>,
    /// Figures of the last cycle.
    pub summary: CycleSummary,
    /// Field snapshots of the last cycle.
    pub snapshots: Vec<Snapshot>,
    /// Counters over the whole run.
    pub counters: CycleCounters,
    /// Per cycle, the change of e_t, e_b against the previous cycle, m.
    pub cycle_changes: Vec<f64>,
}

/// Receives progress; the driver never prints.
pub trait CycleObserver {
    /// Called after each output row: cycle (1-based) and crank angle.
    fn progress(&mut self, cycle: usize, ca_deg: f64) {
        let _ = (cycle, ca_deg);
    }
    /// Called at the end of each cycle with its change against the previous.
    fn cycle_done(&mut self, cycle: usize, change: f64) {
        let _ = (cycle, change);
    }
    /// Asked after each output row, after `progress`: false stops the run
    /// there with [`CycleError::Cancelled`] (a caller that saw Ctrl-C; the
    /// driver itself never looks at signals).
    fn keep_going(&mut self) -> bool {
        true
    }
}

/// An observer that ignores everything.
pub struct Silent;
impl CycleObserver for Silent {}

/// Errors of a cycle run.
#[derive(Debug, thiserror::Error)]
pub enum CycleError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] DynamicsError),
    /// The observer asked to stop ([`CycleObserver::keep_going`]).
    #[error("cancelled in cycle {cycle} at crank angle {ca_deg:.0} deg")]
    Cancelled {
        /// Cycle, 1-based.
        cycle: usize,
        /// Crank angle of the last output row, degrees.
        ca_deg: f64,
    },
    /// The integrator failed (with the crank angle and cycle).
    #[error("cycle {cycle}, crank angle {ca_deg:.2} deg")]
    Integrator {
        /// Cycle, 1-based.
        cycle: usize,
        /// Crank angle, degrees.
        ca_deg: f64,
        /// The integrator's error.
        #[source]
        source: BdfError<DynamicsError>,
        /// The output rows of the failing cycle up to the failure, so that
        /// nothing computed is lost.
        partial_rows: Vec<CycleRow>,
    },
    /// The integrator took its whole budget of steps between two output rows:
    /// the run is not going on, whatever the round-off, so it stops with where
    /// and why instead of creeping (the budget is
    /// [`CycleOptions::max_steps_per_degree`]).
    #[error(
        "cycle {cycle}, crank angle {ca_deg:.3} deg: {steps} integrator steps without reaching the next output row \
         (last step {step_deg:.2e} deg, force-balance residual {residual:.2e}); the piston's motion is stiffer here \
         than the integrator can follow: a contact chattering without a film to damp it, or a film the grid does \
         not resolve; try a finer film grid (film.axial_nodes, film.circumferential_nodes), a looser solver.rtol, \
         or more oil (oil.film_um)"
    )]
    Stalled {
        /// Cycle, 1-based.
        cycle: usize,
        /// Crank angle, degrees.
        ca_deg: f64,
        /// Steps taken since the last output row.
        steps: usize,
        /// The last step size, degrees of crank angle.
        step_deg: f64,
        /// The force balance's residual at the last evaluation.
        residual: f64,
        /// The output rows of the failing cycle up to the stall.
        partial_rows: Vec<CycleRow>,
    },
    /// A friction work came out negative.
    #[error(
        "the {part} friction work is {work:.3e} J over the cycle: friction cannot give energy to the piston; \
         the film or its time steps are not resolved (try a finer film grid or a smaller solver.rtol)"
    )]
    NegativeWork {
        /// Which of the four works.
        part: &'static str,
        /// The work, J.
        work: f64,
    },
}

impl CycleError {
    /// What to try, for a failure whose own message does not say it: the
    /// integrator's and the coupling's failures hinge on step and grid
    /// choices; an interference (contact beyond its law) on the case.
    pub fn advice(&self) -> Option<&'static str> {
        match self {
            CycleError::Integrator { source: BdfError::Rhs { source: DynamicsError::Contact { .. }, .. }, .. } => None,
            CycleError::Integrator { .. } => {
                Some("try a smaller solver.max_step_deg, a looser solver.rtol or a finer film grid")
            }
            CycleError::Input(_)
            | CycleError::NegativeWork { .. }
            | CycleError::Stalled { .. }
            | CycleError::Cancelled { .. } => None,
        }
    }

    /// The cycle a failure happened in and the output rows it had computed.
    pub fn partial_rows(&self) -> Option<(usize, &[CycleRow])> {
        match self {
            CycleError::Integrator { cycle, partial_rows, .. } | CycleError::Stalled { cycle, partial_rows, .. } => {
                Some((*cycle, partial_rows))
            }
            CycleError::Input(_) | CycleError::NegativeWork { .. } | CycleError::Cancelled { .. } => None,
        }
    }
}

/// State of one skirt side during the run.
struct SideState {
    mesh: SideMesh,
    solver: FilmSolver,
    model: Box<dyn FilmModel>,
    wavy: Option<WavyContact>,
    compliance: Option<ComplianceMatrix>,
    gap: Vec<f64>,
    rate: Vec<f64>,
    elastic: Vec<f64>,
    elastic_new: Vec<f64>,
    residual_prev: Vec<f64>,
    thermal_gap: Vec<f64>,
    mu: Vec<f64>,
    contact: Vec<f64>,
    /// d(contact pressure)/d(gap) per node, Pa/m.
    contact_slope: Vec<f64>,
    total: Vec<f64>,
    shear: Vec<f64>,
    /// dp/dh of the film (n x n, column-major), for the Newton coupling.
    sensitivity: Vec<f64>,
    /// The Newton coupling's factorised Jacobian, kept across evaluations.
    newton: Option<NewtonJacobian>,
    /// `K = C^-1` for the Newton coupling's stiffness form (None: singular
    /// `C`, or no Newton coupling).
    stiffness: Option<std::sync::Arc<Stiffness>>,
    /// The Newton coupling's last step (from `residual_prev`), m.
    newton_step: Vec<f64>,
    /// Film fraction, mean gap and elastic deformation at the integrator's
    /// last accepted step: where the transient film's oil content and the
    /// elastic squeeze rate start from.
    accepted: FilmStart,
    /// The same at the accepted point before it (where the output rows
    /// inside the last step start from).
    before: FilmStart,
    /// The elastic deformation's rate over the last accepted step, m/s.
    elastic_rate: Vec<f64>,
    /// An output row's gap rate: the rigid motion's and the last step's
    /// elastic rate, m/s.
    row_rate: Vec<f64>,
    /// Time of the evaluation `elastic` belongs to, s.
    elastic_time: f64,
    /// The gap the elastic squeeze rate is measured from: the rigid gap now
    /// plus the accepted deformation, m.
    reference_gap: Vec<f64>,
    /// The film's figures of the last evaluation.
    film: FilmSummary,
    /// The balances of the cycle so far.
    balance: BalanceSums,
}

/// The film at an accepted point of the integrator, where a transient film
/// step starts from: film fraction, mean gap and elastic deformation.
struct FilmStart {
    fraction: Vec<f64>,
    volume: Vec<f64>,
    elastic: Vec<f64>,
}

impl FilmStart {
    fn new(n: usize) -> Self {
        Self { fraction: vec![1.0; n], volume: vec![0.0; n], elastic: vec![0.0; n] }
    }
}

/// Running sums of one side's balances over a cycle, from the film at each
/// accepted integrator step times the step (the transient film's own time
/// discretisation, so the oil count closes with it).
#[derive(Clone, Copy, Debug, Default)]
struct BalanceSums {
    oil_in: f64,
    oil_out: f64,
    oil_at_start: f64,
    oil_now: f64,
    gap_volume: f64,
    friction_work: f64,
    squeeze_work: f64,
    dissipation: f64,
}

impl BalanceSums {
    fn restart(&mut self) {
        *self =
            Self { oil_at_start: self.oil_now, oil_now: self.oil_now, gap_volume: self.gap_volume, ..Self::default() };
    }

    fn add(&mut self, film: &FilmSummary, dt: f64) {
        self.oil_in += film.flows.total_in * dt;
        self.oil_out += film.flows.total_out * dt;
        self.friction_work += film.friction_power * dt;
        self.squeeze_work += film.squeeze_power * dt;
        self.dissipation += film.dissipation * dt;
        self.oil_now = film.oil_volume;
        self.gap_volume = self.gap_volume.max(film.gap_volume);
    }

    fn balance(&self) -> FilmBalance {
        let stored = self.oil_now - self.oil_at_start;
        // Against the oil through the film, or (for a dry or nearly dry
        // film, whose flows are round-off) a thousandth of what its gap holds.
        let through = self.oil_in.max(self.oil_out).max(1e-3 * self.gap_volume);
        let input = self.friction_work + self.squeeze_work;
        FilmBalance {
            oil_in: self.oil_in,
            oil_out: self.oil_out,
            oil_stored: stored,
            mass_balance: if through > 0.0 { (self.oil_in - self.oil_out - stored) / through } else { 0.0 },
            friction_work: self.friction_work,
            squeeze_work: self.squeeze_work,
            dissipation: self.dissipation,
            energy_balance: if self.dissipation > 0.0 { (input - self.dissipation) / self.dissipation } else { 0.0 },
        }
    }
}

/// One side's oil and energy balance over the last cycle (MODEL.md
/// Section 4): independent computations of the same physics, which must
/// agree to the discretisation's accuracy.
///
/// * Mass: the oil that came in through the film's edges (the starved
///   inlet's supply included) less what went out, against the change of the
///   oil the film holds, counted node by node.
/// * Energy: the friction power of the liner's traction plus the power of
///   the squeeze (rigid and elastic), against the viscous dissipation by
///   quadrature of the velocity profile.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FilmBalance {
    /// Oil in through the edges over the cycle, m^3.
    pub oil_in: f64,
    /// Oil out through the edges, m^3.
    pub oil_out: f64,
    /// Change of the oil the film holds, m^3.
    pub oil_stored: f64,
    /// `(oil_in - oil_out - oil_stored) / max(oil_in, oil_out)` (at least a
    /// thousandth of the largest oil volume the gap held, for a dry film).
    pub mass_balance: f64,
    /// Friction work of the liner's traction, J.
    pub friction_work: f64,
    /// Work of the squeeze on the film, J.
    pub squeeze_work: f64,
    /// Viscous dissipation, J.
    pub dissipation: f64,
    /// `(friction_work + squeeze_work - dissipation) / dissipation`.
    pub energy_balance: f64,
}

/// The integrator's last accepted point and what the system gave there.
#[derive(Clone, Copy, Debug)]
struct Accepted {
    t: f64,
    /// The mechanical states (the works do not enter the right-hand side).
    y: [f64; 4],
    dydt: [f64; NSTATE],
    last: [SideEval; 2],
    residual: f64,
}

/// Figures of one evaluation of one side.
#[derive(Clone, Copy, Debug, Default)]
struct SideEval {
    fx_hydro: f64,
    fx_contact: f64,
    m_normal: f64,
    ff_hydro: f64,
    ff_contact: f64,
    m_friction: f64,
    min_gap: f64,
    wetted_area: f64,
    peak_contact: f64,
    /// Largest gauge film pressure, Pa.
    peak_film: f64,
    mu_mid: f64,
}

/// The ODE of the piston with its two films.
struct SkirtOde<'a> {
    case: &'a EngineCase,
    sides: [SideState; 2],
    counters: CycleCounters,
    last: [SideEval; 2],
    last_residual: f64,
    temps: Vec<f64>,
    /// Largest `dh/h` per integrator step (Eq. 5.31).
    max_dh_over_h: f64,
    /// The last accepted step (None before the first evaluation).
    accepted: Option<Accepted>,
    /// Time of the accepted point before it.
    before: Option<f64>,
    /// Whether the evaluation is an output row inside the last step.
    row: bool,
    /// Time of the latest evaluation, s.
    last_t: f64,
    /// Length of a cycle, s.
    t_cycle: f64,
}

/// Largest [`SkirtOde::oil_miss`] of an accepted step: the oil count of a
/// cycle then closes to about this share of the oil through the film.
const OIL_MISS_TOLERANCE: f64 = 1e-3;
/// Smallest oil scale of [`SkirtOde::oil_miss`] as a share of the oil the
/// film's gap can hold (where the sliding nearly stops and little oil goes
/// through).
const OIL_MISS_FLOOR: f64 = 1e-2;

/// A step shorter than this share of the cycle is the accepted point itself
/// (the integrator's start and a cycle's first output row evaluate there).
const SAME_POINT: f64 = 1e-12;

const NSTATE: usize = 8;

fn film_model(texture: &Texture) -> Result<Box<dyn FilmModel>, DynamicsError> {
    let rough = if texture.roughness > 0.0 {
        Some(
            PatirCheng::new(texture.roughness, texture.gamma, 0.5)
                .map_err(|e| DynamicsError::invalid("skirt.roughness", e.to_string()))?,
        )
    } else {
        None
    };
    let model: Box<dyn FilmModel> = match (texture.waviness, rough) {
        (None, None) => return Ok(Box::new(Smooth::default())),
        // Patir-Cheng alone is cheaper than the table's interpolation.
        (None, Some(r)) => return Ok(Box::new(r)),
        (Some((p, a, _)), None) => Box::new(
            Waviness::new(p, a, Smooth::default())
                .map_err(|e| DynamicsError::invalid("skirt.waviness", e.to_string()))?,
        ),
        (Some((p, a, _)), Some(r)) => {
            Box::new(Waviness::rough(p, a, r).map_err(|e| DynamicsError::invalid("skirt.waviness", e.to_string()))?)
        }
    };
    // Wavy films cost microseconds a call; tabulate them once (within 0.2 %
    // of the model, crates/reynolds/tests/tabulated.rs), densest where the
    // crests touch.
    let centre = texture.waviness.map_or(0.0, |(_, a, _)| a);
    Ok(Box::new(Tabulated::new(model.as_ref(), centre, TABLE_H_REF, TABLE_H_MAX, TABLE_POINTS)))
}

/// Finest spacing scale of the film-model table, m.
const TABLE_H_REF: f64 = 0.02e-6;
/// Half range of the film-model table around its centre, m.
const TABLE_H_MAX: f64 = 5e-3;
/// Points of the film-model table.
const TABLE_POINTS: usize = 8192;

impl<'a> SkirtOde<'a> {
    fn new(case: &'a EngineCase, max_dh_over_h: f64) -> Result<Self, DynamicsError> {
        case.inertia.validate()?;
        let compliant = case.compliance.iter().any(Option::is_some);
        if case.elastic_squeeze && compliant && case.film.storage != FilmStorage::Transient {
            return Err(DynamicsError::invalid(
                "compliance.elastic_squeeze",
                "true with film.storage = \"quasi-steady\": the elastic deformation's rate is measured over the \
                 transient film's steps; set film.storage = \"transient\" (with compliance.coupling = \"newton\"), \
                 or compliance.elastic_squeeze = false",
            ));
        }
        if case.elastic_squeeze && compliant && matches!(case.coupling, Coupling::FixedPoint { .. }) {
            return Err(DynamicsError::invalid(
                "compliance.elastic_squeeze",
                "true with compliance.coupling = \"fixed-point\": the relaxed iteration on dh = C p diverges once \
                 the film resists the deformation's rate (its gain is the squeeze time constant over the step); \
                 use compliance.coupling = \"newton\", or compliance.elastic_squeeze = false for the legacy, \
                 quasi-static deformation",
            ));
        }
        let wavy = match (&case.contact, case.texture.waviness) {
            (Some(c), Some((profile, amplitude, wavelength))) if amplitude > 0.0 => {
                let shape = match profile {
                    WaveProfile::Sawtooth => pfric_contact::WaveShape::Sawtooth,
                    WaveProfile::Sinusoid => pfric_contact::WaveShape::Sinusoid,
                };
                let w = pfric_contact::Waviness::new(shape, amplitude, wavelength)
                    .map_err(|e| DynamicsError::invalid("skirt.waviness", e.to_string()))?;
                Some(
                    WavyContact::rough(w, c.asperities.clone())
                        .map_err(|e| DynamicsError::invalid("contact", e.to_string()))?,
                )
            }
            _ => None,
        };
        let make = |side: Side, compliance: Option<ComplianceMatrix>| -> Result<SideState, DynamicsError> {
            let f = &case.film;
            let mesh = case.skirt.mesh(side, f.axial_nodes, f.circumferential_nodes)?;
            let n = mesh.grid.len();
            if let Some(c) = &compliance {
                if c.len() != n {
                    return Err(DynamicsError::invalid(
                        "compliance",
                        format!("{} side matrix has {} nodes, the film grid {n}", side.name(), c.len()),
                    ));
                }
            }
            let options =
                SolverOptions { cavitation: f.cavitation, tolerance: 1e-9, max_iterations: 100, ..Default::default() };
            let solver =
                FilmSolver::new(mesh.grid, options).map_err(|e| DynamicsError::invalid("film", e.to_string()))?;
            let newton = compliance.is_some() && matches!(case.coupling, Coupling::Newton { .. });
            let stiffness = compliance.as_ref().filter(|_| newton).and_then(Stiffness::of).map(std::sync::Arc::new);
            Ok(SideState {
                mesh,
                solver,
                model: film_model(&case.texture)?,
                wavy: wavy.clone(),
                compliance,
                gap: vec![0.0; n],
                rate: vec![0.0; n],
                elastic: vec![0.0; n],
                elastic_new: vec![0.0; n],
                residual_prev: vec![0.0; n],
                thermal_gap: vec![0.0; n],
                mu: vec![0.0; n],
                contact: vec![0.0; n],
                contact_slope: vec![0.0; n],
                total: vec![0.0; n],
                shear: vec![0.0; n],
                sensitivity: if newton { vec![0.0; n * n] } else { Vec::new() },
                newton: None,
                stiffness,
                newton_step: vec![0.0; n],
                accepted: FilmStart::new(n),
                before: FilmStart::new(n),
                elastic_rate: vec![0.0; n],
                row_rate: vec![0.0; n],
                elastic_time: f64::NAN,
                reference_gap: vec![0.0; n],
                film: FilmSummary::default(),
                balance: BalanceSums::default(),
            })
        };
        let sides =
            [make(Side::Thrust, case.compliance[0].clone())?, make(Side::AntiThrust, case.compliance[1].clone())?];
        let n = sides[0].mesh.grid.len();
        Ok(Self {
            case,
            sides,
            counters: CycleCounters::default(),
            last: [SideEval::default(); 2],
            last_residual: 0.0,
            temps: vec![0.0; n],
            max_dh_over_h,
            accepted: None,
            before: None,
            row: false,
            last_t: 0.0,
            t_cycle: 4.0 * std::f64::consts::PI / case.omega,
        })
    }

    /// Takes `(t, y)` as the integrator's accepted point: the film's oil
    /// content and the elastic deformation there become the start of the
    /// next step, and the step enters the balances. Before the first step
    /// the film is the steady one at `y` (quasi-steady squeeze).
    fn accept(&mut self, t: f64, y: &[f64]) -> Result<(), DynamicsError> {
        let mut dydt = [0.0; NSTATE];
        let dt = self.accepted.map(|a| t - a.t);
        if dt.is_some_and(|dt| dt <= SAME_POINT * self.t_cycle) {
            return Ok(());
        }
        self.evaluate(t, y, &mut dydt)?;
        for side in &mut self.sides {
            std::mem::swap(&mut side.before, &mut side.accepted);
            side.solver.oil_state(&mut side.accepted.fraction, &mut side.accepted.volume);
            side.accepted.elastic.copy_from_slice(&side.elastic);
            match dt {
                Some(dt) => {
                    side.balance.add(&side.film, dt);
                    for k in 0..side.elastic.len() {
                        side.elastic_rate[k] = (side.accepted.elastic[k] - side.before.elastic[k]) / dt;
                    }
                }
                None => {
                    // The film starts holding what the supply brings, never
                    // more: the steady solve at the start (at TDC the liner
                    // is at rest) leaves the whole gap full, which for a
                    // starved or dry skirt is oil created at t = 0.
                    if let Some(supply) = self.case.film.oil_film {
                        for (f, v) in side.accepted.fraction.iter_mut().zip(&side.accepted.volume) {
                            if *v > 0.0 {
                                *f = f.min(supply / v);
                            }
                        }
                    }
                    side.balance.oil_now = side.solver.oil_volume(&side.accepted.fraction);
                    side.balance.gap_volume = side.film.gap_volume;
                }
            }
        }
        self.before = self.accepted.map(|a| a.t);
        self.accepted =
            Some(Accepted { t, y: [y[0], y[1], y[2], y[3]], dydt, last: self.last, residual: self.last_residual });
        Ok(())
    }

    /// Evaluates an output row at `t` inside the last accepted step: the
    /// film steps from the accepted point before it, with the step's own
    /// elastic rate (known once the step is accepted, so the row's coupling
    /// does not carry the `1/dt` stiffness of a step a fraction as long).
    fn evaluate_row(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), DynamicsError> {
        self.row = self.before.is_some() && self.case.film.storage == FilmStorage::Transient;
        let result = self.evaluate(t, y, dydt);
        self.row = false;
        result
    }

    /// Starts a cycle's balances from the current oil content.
    fn restart_balances(&mut self) {
        for side in &mut self.sides {
            side.balance.restart();
        }
    }

    /// Loads and accelerations at `(t, y)`; fills `last` with the side figures.
    fn evaluate(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), DynamicsError> {
        let case = self.case;
        self.last_t = t;
        // The accepted point itself: its evaluation is known (the film's
        // content would otherwise have a zero step to change over).
        let row = self.row;
        let transient = case.film.storage == FilmStorage::Transient;
        let step = match (self.accepted, self.before) {
            _ if !transient => None,
            (Some(_), Some(t0)) if row => Some((t - t0).max(SAME_POINT * self.t_cycle)),
            (Some(a), _) if t - a.t <= SAME_POINT * self.t_cycle && y[..4] == a.y => {
                dydt.copy_from_slice(&a.dydt);
                self.last = a.last;
                self.last_residual = a.residual;
                return Ok(());
            }
            (Some(a), _) => Some((t - a.t).max(SAME_POINT * self.t_cycle)),
            (None, _) => None,
        };
        let theta = case.omega * t;
        let ca_deg = (theta.to_degrees()).rem_euclid(720.0);
        let kin = case.crank.state(theta, case.omega).map_err(|e| DynamicsError::invalid("engine", e.to_string()))?;
        let gas = case.pressure.gas_force_n(ca_deg).map_err(|e| DynamicsError::invalid("gas", e.to_string()))?;
        let speed = -kin.velocity_m_s;
        let e = [y[0], y[1]];
        let de = [y[2], y[3]];
        // Viscosity at the skirt mid-point (and per node).
        let (mu_mid, per_node) = match &case.viscosity {
            Viscosity::Constant(mu) => (*mu, None),
            Viscosity::Oil { oil, temperature, per_node } => {
                let t_mid = temperature
                    .mid_point(kin.position_m)
                    .map_err(|e| DynamicsError::invalid("liner", e.to_string()))?;
                let mu = oil.dynamic_viscosity(t_mid).map_err(|e| DynamicsError::invalid("oil", e.to_string()))?;
                (mu, Some((oil, temperature, *per_node, t_mid)))
            }
        };
        let mut evals = [SideEval::default(); 2];
        for (si, side) in self.sides.iter_mut().enumerate() {
            let mesh = &side.mesh;
            let extra = match &case.thermal {
                Some(th) => {
                    let nx = mesh.grid.nx;
                    th.liner
                        .at_nodes(kin.position_m, &mesh.z, &mut self.temps[..nx])
                        .map_err(|e| DynamicsError::invalid("thermal", e.to_string()))?;
                    for (k, g) in side.thermal_gap.iter_mut().enumerate() {
                        let i = k % nx;
                        *g = th.gap_change(mesh.radius, mesh.z[i], mesh.length, self.temps[i]);
                    }
                    Some(side.thermal_gap.as_slice())
                }
                None => None,
            };
            mesh.gap_and_rate(e, de, extra, &mut side.gap, &mut side.rate);
            // Viscosity per node.
            match per_node {
                None => side.mu.iter_mut().for_each(|m| *m = mu_mid),
                Some((oil, temperature, by_node, t_mid)) => {
                    let nx = mesh.grid.nx;
                    if by_node {
                        temperature
                            .at_nodes(kin.position_m, &mesh.z, &mut self.temps[..nx])
                            .map_err(|e| DynamicsError::invalid("liner", e.to_string()))?;
                    }
                    for k in 0..side.mu.len() {
                        let temp = if by_node { self.temps[k % nx] } else { t_mid };
                        let h = (side.gap[k] + side.elastic[k]).max(1e-9);
                        let rate = (speed / h).abs();
                        side.mu[k] = if oil.is_shear_thinning() {
                            oil.dynamic_viscosity_at_shear(temp, rate)
                        } else {
                            oil.dynamic_viscosity(temp)
                        }
                        .map_err(|e| DynamicsError::invalid("oil", e.to_string()))?;
                    }
                }
            }
            let iterations = match (&side.compliance, case.coupling) {
                (Some(_), Coupling::FixedPoint { max_iterations, .. } | Coupling::Newton { max_iterations, .. }) => {
                    max_iterations
                }
                _ => 1,
            };
            let coupled = side.compliance.is_some() && !matches!(case.coupling, Coupling::Rigid);
            let elastic_squeeze = coupled && case.elastic_squeeze;
            let mut converged = !coupled;
            let mut change = 0.0;
            let mut previous_change = f64::INFINITY;
            let mut damping = 1.0;
            let mut levenberg = 0.0;
            let mut omega = match case.coupling {
                Coupling::FixedPoint { relaxation, .. } => relaxation,
                _ => 1.0,
            };
            let from = if row { &side.before } else { &side.accepted };
            for k in 0..side.gap.len() {
                side.reference_gap[k] = side.gap[k] + from.elastic[k];
                side.row_rate[k] = side.rate[k] + if elastic_squeeze { side.elastic_rate[k] } else { 0.0 };
            }
            // The coupling starts from the last deformation at this time (the
            // integrator's Newton iterates and Jacobian columns share a
            // time), else from where the step starts, moved on at the last
            // step's elastic rate: with the elastic squeeze the deformation
            // moves at a finite, continuous rate.
            if coupled && step.is_some() && (t - side.elastic_time).abs() > SAME_POINT * self.t_cycle {
                let dt = step.unwrap_or(0.0);
                let rate = if elastic_squeeze { dt } else { 0.0 };
                for k in 0..side.gap.len() {
                    side.elastic[k] = from.elastic[k] + rate * side.elastic_rate[k];
                }
            }
            side.elastic_time = t;
            // The film's oil is carried from the last accepted step (a
            // transient JFO step, so a closing, ruptured film fills instead
            // of expelling oil it does not hold); the squeeze rate is the
            // rigid motion's plus the elastic deformation's over the step
            // (for an output row inside an accepted step, that step's).
            // Before the first step: the steady film at the start.
            let storage = match step {
                Some(dt) => Storage::Transient {
                    dt,
                    rate: NodeField::PerNode(if row { &side.row_rate } else { &side.rate }),
                    previous_fraction: &from.fraction,
                    previous_volume: &from.volume,
                    reference_gap: (elastic_squeeze && !row).then_some(side.reference_gap.as_slice()),
                },
                None => Storage::Squeeze(NodeField::PerNode(&side.rate)),
            };
            // A node deeper in the liner than the contact law reaches, in the
            // latest iterate: an error if that iterate is the answer.
            let mut too_deep: Option<(DynamicsError, f64)> = None;
            for iteration in 0..iterations {
                // Gap with the current deformation.
                for k in 0..side.gap.len() {
                    side.total[k] = side.gap[k] + side.elastic[k];
                }
                let problem = FilmProblem {
                    gap: &side.total,
                    viscosity: NodeField::PerNode(&side.mu),
                    speed,
                    storage,
                    boundary_pressure: case.film.boundary_pressure,
                    cavitation_pressure: case.film.cavitation_pressure,
                    supply: case.film.oil_film,
                    model: side.model.as_ref(),
                };
                let summary = side.solver.solve(&problem, Start::Warm).map_err(|source| DynamicsError::Film {
                    side: mesh.side.name(),
                    ca_deg,
                    source,
                })?;
                self.counters.reynolds_solves += 1;
                self.counters.factorizations += summary.stats.numeric_factorizations;
                self.counters.coarse_factorizations += summary.stats.coarse_factorizations;
                self.counters.film_newton_iterations += summary.stats.newton_iterations;
                side.film = summary;
                let ev = &mut evals[si];
                ev.wetted_area = summary.wetted_area;
                ev.mu_mid = mu_mid;
                // Contact pressure from the gap to the crests' mean line, and
                // its slope (for the Newton coupling).
                ev.peak_contact = 0.0;
                too_deep = None;
                for k in 0..side.gap.len() {
                    let h = side.total[k];
                    let (pc, dpc) = match (&side.wavy, &case.contact) {
                        (Some(w), _) => {
                            let contact_error = |source| DynamicsError::Contact {
                                side: mesh.side.name(),
                                ca_deg,
                                depth_mm: mesh.z[k % mesh.grid.nx] * 1e3,
                                angle_deg: mesh.theta[k / mesh.grid.nx].to_degrees(),
                                gap_um: h * 1e6,
                                source,
                            };
                            let (s, beyond) = w.evaluate_continued(h).map_err(contact_error)?;
                            // The deepest node's, raised if this iterate is the answer.
                            if let Some(e) = beyond {
                                if too_deep.as_ref().is_none_or(|(_, deepest)| h < *deepest) {
                                    too_deep = Some((contact_error(e), h));
                                }
                            }
                            (s.pressure, s.dpressure_dgap)
                        }
                        (None, Some(c)) => {
                            let a = c.asperities.pressure_and_derivative(h);
                            (a.pressure, a.dpressure_dgap)
                        }
                        (None, None) => (0.0, 0.0),
                    };
                    side.contact[k] = pc;
                    side.contact_slope[k] = dpc;
                    ev.peak_contact = ev.peak_contact.max(pc);
                }
                let Some(c) = &side.compliance else { break };
                if case.coupling == Coupling::Rigid {
                    break;
                }
                let p = side.solver.pressure();
                for k in 0..side.gap.len() {
                    side.shear[k] = p[k] - case.film.boundary_pressure + side.contact[k];
                }
                c.apply(&side.shear, &mut side.elastic_new)
                    .map_err(|e| DynamicsError::invalid("compliance", e.to_string()))?;
                // Residual of the coupling, G = C p_total(h) - dh.
                change = 0.0;
                for k in 0..side.gap.len() {
                    let r = side.elastic_new[k] - side.elastic[k];
                    change = f64::max(change, r.abs());
                    side.elastic_new[k] = r;
                }
                self.counters.coupling_iterations += 1;
                match case.coupling {
                    Coupling::Rigid => unreachable!("handled above"),
                    Coupling::FixedPoint { relaxation, tolerance, .. } => {
                        if change <= tolerance {
                            converged = true;
                            break;
                        }
                        // Aitken's dynamic relaxation (Irons and Tuck 1969):
                        // the relaxation factor follows the secant of the last
                        // two residuals, which keeps the iteration stable where
                        // the contact stiffness makes a fixed factor diverge.
                        let (mut num, mut den) = (0.0, 0.0);
                        for k in 0..side.gap.len() {
                            let dr = side.elastic_new[k] - side.residual_prev[k];
                            num += side.residual_prev[k] * dr;
                            den += dr * dr;
                        }
                        if iteration > 0 && den > 0.0 {
                            omega = (-omega * num / den).clamp(0.01 * relaxation, 1.0);
                        }
                        for k in 0..side.gap.len() {
                            let r = side.elastic_new[k];
                            side.elastic[k] += omega * r;
                            side.residual_prev[k] = r;
                        }
                    }
                    Coupling::Newton { tolerance, .. } => {
                        if change <= tolerance {
                            converged = true;
                            break;
                        }
                        // Backtracking on the residual (Armijo on its max
                        // norm): where a node of the film switches between
                        // full and ruptured, dp/dh jumps and full Newton
                        // steps can cycle between a few gaps; a step that
                        // does not lower the residual is halved, from the
                        // last iterate that did.
                        let decreased = change <= (1.0 - 1e-4 * damping) * previous_change;
                        if !decreased && damping > NEWTON_MIN_DAMPING {
                            damping *= 0.5;
                            for k in 0..side.gap.len() {
                                side.elastic[k] = side.residual_prev[k] + damping * side.newton_step[k];
                            }
                            continue;
                        }
                        if decreased && damping == 1.0 {
                            levenberg = if levenberg > 4.0 * NEWTON_MIN_LEVENBERG { 0.25 * levenberg } else { 0.0 };
                        }
                        if !decreased && change <= NEWTON_STALL_FACTOR * tolerance {
                            // Even a 1/64 step does not lower the residual:
                            // the film's discrete solution jumps here (a node
                            // or two switching between full and ruptured
                            // shifts the pressure by a finite amount, seen
                            // as a plateau of the residual just above the
                            // tolerance). No deformation meets the tolerance;
                            // this iterate is as close as the film allows.
                            self.counters.coupling_stalls += 1;
                            converged = true;
                            break;
                        }
                        if !decreased {
                            // Newton's direction leads nowhere from here:
                            // lean towards the fixed-point direction.
                            levenberg = (4.0 * levenberg).clamp(NEWTON_MIN_LEVENBERG, NEWTON_MAX_LEVENBERG);
                            self.counters.coupling_levenberg += 1;
                        }
                        // The Jacobian is kept across iterations and
                        // evaluations (a chord method) and rebuilt here, at
                        // the current gap, when it has none yet, when the
                        // residual falls by less than NEWTON_SLOW per step,
                        // or when a step had to be shortened.
                        let slow = change > NEWTON_SLOW * previous_change || damping < 1.0;
                        // Only an oil film's elastic squeeze depends on the
                        // step (a dry film's Jacobian is the contact's).
                        let squeezing = elastic_squeeze && side.film.oil_volume > 1e-3 * side.film.gap_volume;
                        let other_step = squeezing
                            && side.newton.as_ref().is_some_and(|j| match (j.step, step) {
                                (Some(a), Some(b)) => !JACOBIAN_STEP_RATIO.contains(&(b / a)),
                                (a, b) => a.is_some() != b.is_some(),
                            });
                        if side.newton.is_none() || slow || other_step {
                            side.solver
                                .pressure_gap_jacobian(&problem, &mut side.sensitivity)
                                .map_err(|source| DynamicsError::Film { side: mesh.side.name(), ca_deg, source })?;
                            self.counters.factorizations += 1;
                            self.counters.coupling_jacobians += 1;
                            let mut jacobian =
                                NewtonJacobian::new(c, side.stiffness.as_ref(), &side.sensitivity, &side.contact_slope);
                            jacobian.step = step;
                            side.newton = Some(jacobian);
                        }
                        let jac = side.newton.as_mut().expect("built above");
                        // Step: J d = G, with J = I - C (dp/dh + dp_c/dh).
                        jac.solve(levenberg, &mut side.elastic_new);
                        // A step may not close any node's gap by more than
                        // half of what it is (Eq. 5.31's dh/h applied to the
                        // coupling iterate: the film is linearised in h, and
                        // a gap driven through zero leaves the film model).
                        let mut t: f64 = 1.0;
                        for k in 0..side.gap.len() {
                            let h = side.total[k].max(NEWTON_GAP_FLOOR);
                            let d = side.elastic_new[k];
                            if d < 0.0 && -d > 0.5 * h {
                                t = t.min(0.5 * h / -d);
                            }
                        }
                        for k in 0..side.gap.len() {
                            side.residual_prev[k] = side.elastic[k];
                            side.newton_step[k] = t * side.elastic_new[k];
                            side.elastic[k] += side.newton_step[k];
                        }
                        damping = 1.0;
                        previous_change = change;
                    }
                }
            }
            if !converged {
                let (coupling, advice) = match case.coupling {
                    Coupling::FixedPoint { .. } => (
                        "fixed-point",
                        "the fixed-point iteration diverges once the skirt presses on the liner: use \
                         compliance.coupling = \"newton\" (or a smaller compliance.relaxation)",
                    ),
                    _ => (
                        "Newton",
                        "on a coarse film grid a few nodes can flip between full and ruptured film with \
                         every iterate; try a finer film grid (film.axial_nodes, film.circumferential_nodes) \
                         or a larger compliance.tolerance_um",
                    ),
                };
                return Err(DynamicsError::Coupling {
                    side: mesh.side.name(),
                    ca_deg,
                    iterations,
                    residual: change,
                    coupling,
                    advice,
                });
            }
            if let Some((e, _)) = too_deep {
                return Err(e);
            }
            // Resultants: film normal force, contact force, shear and friction.
            let ev = &mut evals[si];
            let p = side.solver.pressure();
            for k in 0..side.gap.len() {
                side.shear[k] = p[k] - case.film.boundary_pressure;
            }
            let (fx_h, m_h) = mesh.normal_resultant(&side.shear, case.inertia.pin_depth);
            let (fx_c, m_c) = mesh.normal_resultant(&side.contact, case.inertia.pin_depth);
            // Friction from the momentum balance: the film's axial force on
            // the skirt is minus its force on the liner (massless oil,
            // ambient edges), and the liner is flat, so its traction is its
            // whole force; the skirt's wall shear alone would miss the
            // pressure on the skirt's slope and groove flanks
            // (pfric_reynolds::film_model). Node by node the two differ by
            // -d(h (p - p_b))/dz, which adds no force and, at a node's
            // lateral arm, no moment.
            let nx = mesh.grid.nx;
            for k in 0..side.gap.len() {
                side.shear[k] = -side.solver.shear_stress(k % nx, k / nx).0;
            }
            let (ff_h, mf_h) = mesh.axial_resultant(&side.shear, case.inertia.pin_offset);
            let mu_b = case.contact.as_ref().map_or(0.0, |c| c.boundary_friction);
            let sign = if speed > 0.0 {
                1.0
            } else if speed < 0.0 {
                -1.0
            } else {
                0.0
            };
            for k in 0..side.gap.len() {
                side.shear[k] = sign * mu_b * side.contact[k];
            }
            let (ff_c, mf_c) = mesh.axial_resultant(&side.shear, case.inertia.pin_offset);
            ev.fx_hydro = fx_h;
            ev.fx_contact = fx_c;
            ev.m_normal = m_h + m_c;
            ev.ff_hydro = ff_h;
            ev.ff_contact = ff_c;
            ev.m_friction = mf_h + mf_c;
            ev.min_gap = side.total.iter().fold(f64::INFINITY, |m, h| m.min(*h));
            ev.peak_film = (side.film.p_max - case.film.boundary_pressure).max(0.0);
        }
        let loads = PistonLoads {
            gas_force: gas,
            axial_acceleration: kin.acceleration_m_s2,
            rod_slope: -kin.sin_rod_angle / kin.cos_rod_angle,
            skirt_force: evals.iter().map(|e| e.fx_hydro + e.fx_contact).sum(),
            skirt_moment: evals.iter().map(|e| e.m_normal).sum(),
            friction_force: evals.iter().map(|e| e.ff_hydro + e.ff_contact).sum(),
            friction_moment: evals.iter().map(|e| e.m_friction).sum(),
        };
        let resp = case.inertia.respond(&loads);
        self.last_residual = case.inertia.balance_residual(&loads, &resp).0;
        dydt[0] = de[0];
        dydt[1] = de[1];
        dydt[2] = resp.acceleration[0];
        dydt[3] = resp.acceleration[1];
        // Friction power: the skirt is dragged along +z at F_f while the liner
        // slides at U: the power lost is F_f U >= 0.
        dydt[4] = evals[0].ff_hydro * speed;
        dydt[5] = evals[0].ff_contact * speed;
        dydt[6] = evals[1].ff_hydro * speed;
        dydt[7] = evals[1].ff_contact * speed;
        self.last = evals;
        Ok(())
    }
}

impl SkirtOde<'_> {
    /// The oil the transient film's step leaves uncounted, relative to the
    /// oil through the film in the step (the larger of the film's edge
    /// flows, times `dt`), on the worse side.
    ///
    /// The step stores oil at its end's squeeze rate, `(dh_T/dh) dh/dt(t_new)
    /// dt`, where the mean gap changed by `h_T(t_new) - h_T0`; the two differ
    /// at second order in `dt` (most where the skirt's lateral velocity
    /// turns, at slap), and the difference over the film's oil is what the
    /// step adds to the cycle's oil count's imbalance. The elastic part of
    /// the squeeze is the step's own secant and misses nothing.
    fn oil_miss(&self, dt: f64) -> f64 {
        let mut worst = 0.0f64;
        for side in &self.sides {
            let g = side.mesh.grid;
            let theta = side.solver.film_fraction();
            let (mut miss, mut capacity) = (0.0, 0.0);
            for j in 0..g.ny {
                for i in 0..g.nx {
                    if g.on_edge(i, j) || g.canonical(i, j) != (i, j) {
                        continue;
                    }
                    let k = g.index(i, j);
                    let f = side.model.local(side.total[k]);
                    let stored = f.volume_rate_per_gap * (side.rate[k] * dt + side.total[k] - side.reference_gap[k]);
                    miss += theta[k] * (stored - (f.volume_height - side.accepted.volume[k]));
                    capacity += f.volume_height;
                }
            }
            // The floor is a share of what the gap can hold, not of the oil
            // in it: a dry film's round-off must not set the step.
            let through = dt * side.film.flows.total_in.max(side.film.flows.total_out);
            let scale = through.max(OIL_MISS_FLOOR * capacity * g.dx() * g.dy());
            if scale > 0.0 {
                worst = worst.max((miss * g.dx() * g.dy()).abs() / scale);
            }
        }
        worst
    }

    /// Largest relative change of the film thickness over a step from
    /// `y_old` to `y_new` (the thesis's `dh/h`, Eq. 5.31): the change of the
    /// rigid gap at each node against the film thickness (the mean oil-filled
    /// height of the film model; the gap itself for a smooth film) of the
    /// latest evaluation.
    fn dh_over_h(&self, y_old: &[f64], y_new: &[f64]) -> f64 {
        let (dt, db) = (y_new[0] - y_old[0], y_new[1] - y_old[1]);
        let mut worst = 0.0f64;
        for side in &self.sides {
            let m = &side.mesh;
            for (k, h) in side.total.iter().enumerate() {
                let w = m.z[k % m.grid.nx] / m.length;
                let dh = (dt + (db - dt) * w) * m.cos_theta[k];
                let film = side.model.local(*h).volume_height.max(1e-9);
                worst = worst.max(dh.abs() / film);
            }
        }
        worst
    }
}

impl OdeSystem for SkirtOde<'_> {
    type Error = DynamicsError;

    /// The `dh/h` step control of Eq. 5.31 against `max_dh_over_h`, and the
    /// transient film's oil count against [`OIL_MISS_TOLERANCE`].
    fn step_ratio(&mut self, y_old: &[f64], y_new: &[f64]) -> f64 {
        let miss = match self.accepted {
            Some(a) if self.last_t > a.t && self.case.film.storage == FilmStorage::Transient => {
                self.oil_miss(self.last_t - a.t)
            }
            _ => 0.0,
        };
        (self.dh_over_h(y_old, y_new) / self.max_dh_over_h).max(miss / OIL_MISS_TOLERANCE)
    }

    fn dim(&self) -> usize {
        NSTATE
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), DynamicsError> {
        self.counters.rhs_evaluations += 1;
        self.evaluate(t, y, dydt)
    }

    /// Forward differences in the four mechanical states only: nothing
    /// depends on the work states, so their columns are zero (saving four
    /// film-pair evaluations per Jacobian).
    fn jacobian(&mut self, t: f64, y: &[f64], f_y: &[f64], jac: &mut [f64]) -> Result<bool, DynamicsError> {
        self.counters.jacobians += 1;
        jac.iter_mut().for_each(|v| *v = 0.0);
        let mut yp = [0.0; NSTATE];
        let mut fp = [0.0; NSTATE];
        yp.copy_from_slice(y);
        let scales = [1e-7, 1e-7, 1e-7 * self.case.omega, 1e-7 * self.case.omega];
        for j in 0..4 {
            let dy = (1e-7 * y[j].abs()).max(scales[j]);
            yp[j] = y[j] + dy;
            self.evaluate(t, &yp, &mut fp)?;
            self.counters.rhs_evaluations += 1;
            for i in 0..NSTATE {
                jac[i + j * NSTATE] = (fp[i] - f_y[i]) / dy;
            }
            yp[j] = y[j];
        }
        Ok(true)
    }
}

fn side_rows(ode: &SkirtOde<'_>, y: &[f64], speed: f64) -> [SideRow; 2] {
    let mut rows = [SideRow::default(); 2];
    for (si, row) in rows.iter_mut().enumerate() {
        let ev = ode.last[si];
        *row = SideRow {
            min_gap: ev.min_gap,
            wetted_area: ev.wetted_area,
            hydro_force: ev.fx_hydro,
            contact_force: ev.fx_contact,
            hydro_friction: ev.ff_hydro,
            contact_friction: ev.ff_contact,
            friction_power: (ev.ff_hydro + ev.ff_contact) * speed,
            viscosity: ev.mu_mid,
            work_hydro: y[4 + 2 * si],
            work_contact: y[5 + 2 * si],
            peak_contact_pressure: ev.peak_contact,
            peak_film_pressure: ev.peak_film,
        };
    }
    rows
}

/// Lateral kinetic energy of piston and pin at rates `de`.
fn lateral_energy(inertia: &PistonInertia, de: [f64; 2]) -> f64 {
    let l = inertia.skirt_length;
    let v_cg = de[0] + (de[1] - de[0]) * inertia.cg_depth / l;
    let v_pin = de[0] + (de[1] - de[0]) * inertia.pin_depth / l;
    let w = (de[1] - de[0]) / l;
    0.5 * (inertia.piston_mass * v_cg * v_cg + inertia.pin_mass * v_pin * v_pin + inertia.inertia * w * w)
}

/// Integrator steps allowed per degree of crank angle between output rows
/// before the run stops as [`CycleError::Stalled`], by default. The shipped case takes
/// about 7 per degree over a cycle; 2000 is far beyond any run that is
/// going on, and on the default grid (a few ms a step) it stops a stalled run
/// within seconds. A count, not a time, so the outcome never depends on the
/// machine's load.
pub const MAX_STEPS_PER_DEGREE: usize = 2000;

/// Runs cycles from a centred piston until periodic and reports the last.
pub fn run(
    case: &EngineCase,
    options: &CycleOptions,
    observer: &mut dyn CycleObserver,
) -> Result<CycleResult, CycleError> {
    let step = options.output_step_deg;
    if !(step > 0.0 && (720.0 / step - (720.0 / step).round()).abs() < 1e-9) {
        return Err(DynamicsError::invalid("solver.output_step_deg", format!("{step}; must divide 720")).into());
    }
    if !(options.max_dh_over_h > 0.0) {
        return Err(DynamicsError::invalid(
            "solver.max_dh_over_h",
            format!("{}; must be positive", options.max_dh_over_h),
        )
        .into());
    }
    let mut ode = SkirtOde::new(case, options.max_dh_over_h)?;
    let omega = case.omega;
    let t_cycle = 4.0 * std::f64::consts::PI / omega;
    let atol_rate = options.atol_eccentricity * omega;
    let bdf_options = BdfOptions {
        rtol: options.rtol,
        atol: AbsTol::PerComponent(vec![
            options.atol_eccentricity,
            options.atol_eccentricity,
            atol_rate,
            atol_rate,
            options.atol_work,
            options.atol_work,
            options.atol_work,
            options.atol_work,
        ]),
        h_max: options.max_step_deg.to_radians() / omega,
        max_steps: 1_000_000,
        ..Default::default()
    };
    let wrap = |cycle: usize, t: f64, source: BdfError<DynamicsError>| CycleError::Integrator {
        cycle,
        ca_deg: (omega * t).to_degrees().rem_euclid(720.0),
        source,
        partial_rows: Vec::new(),
    };
    // Inside a cycle, an error carries the rows computed so far.
    macro_rules! keep_rows {
        ($result:expr, $rows:expr) => {
            match $result {
                Ok(v) => v,
                Err(mut e) => {
                    if let CycleError::Integrator { partial_rows, .. } | CycleError::Stalled { partial_rows, .. } =
                        &mut e
                    {
                        *partial_rows = std::mem::take(&mut $rows);
                    }
                    return Err(e);
                }
            }
        };
    }
    let mut bdf = Bdf::new(NSTATE, bdf_options).map_err(|e| wrap(0, 0.0, e.cast()))?;
    if options.max_steps_per_degree == 0 {
        return Err(DynamicsError::invalid("solver.max_steps_per_degree", "0; must be at least 1").into());
    }
    let step_budget = (options.max_steps_per_degree as f64 * step).ceil() as usize;
    let n_out = (720.0 / step).round() as usize;
    let mut y0 = [0.0; NSTATE];
    let mut previous: Option<Vec<[f64; 2]>> = None;
    let mut changes = Vec::new();
    let mut result_rows = Vec::new();
    let mut snapshots = Vec::new();
    let mut summary = CycleSummary {
        imep: case.pressure.imep(),
        film_nodes: [case.film.axial_nodes, case.film.circumferential_nodes],
        ..Default::default()
    };
    let mut t0 = 0.0;
    let (mut bdf_steps, mut bdf_rejected) = (0, 0);
    for cycle in 1..=options.max_cycles {
        // Each cycle starts its works and balances at zero.
        y0[4..].iter_mut().for_each(|w| *w = 0.0);
        bdf.init(t0, &y0).map_err(|e| wrap(cycle, t0, e.cast()))?;
        ode.accept(t0, &y0).map_err(|e| wrap(cycle, t0, BdfError::Rhs { t: t0, source: e }))?;
        ode.restart_balances();
        let t_end = t0 + t_cycle;
        bdf.set_stop_time(Some(t_end));
        let mut rows = Vec::with_capacity(n_out + 1);
        let mut ecc = Vec::with_capacity(n_out + 1);
        let mut y = [0.0; NSTATE];
        let mut dydt = [0.0; NSTATE];
        let (mut max_dh, mut slap, mut prev_energy) = (0.0f64, 0.0, 0.0);
        let mut max_dh_ca = 0.0;
        // dh/h of the steps since the last output row.
        let mut pending_dh = 0.0f64;
        let mut emitted = false;
        let mut y_prev = y0;
        let mut cycle_snaps = Vec::new();
        let mut k_out = 0usize;
        let mut steps_since_row = 0usize;
        loop {
            // The integrator's new point is accepted (the transient film
            // steps from it next); the rows inside the step it ended are
            // then written from the point before it.
            if ode.accepted.is_some_and(|a| bdf.t() > a.t) {
                let (t_new, y_new) = (bdf.t(), bdf.y().to_vec());
                keep_rows!(
                    ode.accept(t_new, &y_new).map_err(|e| wrap(cycle, t_new, BdfError::Rhs { t: t_new, source: e })),
                    rows
                );
            }
            // Output rows up to the current integrator time.
            while k_out <= n_out {
                let t_out = t0 + k_out as f64 * step.to_radians() / omega;
                if t_out > bdf.t() + 1e-12 * t_cycle {
                    break;
                }
                if (t_out - bdf.t()).abs() <= 1e-12 * t_cycle {
                    y.copy_from_slice(bdf.y());
                } else {
                    keep_rows!(bdf.interpolate(t_out, &mut y).map_err(|e| wrap(cycle, t_out, e.cast())), rows);
                }
                keep_rows!(
                    ode.evaluate_row(t_out, &y, &mut dydt).map_err(|e| wrap(
                        cycle,
                        t_out,
                        BdfError::Rhs { t: t_out, source: e }
                    )),
                    rows
                );
                let kin = case
                    .crank
                    .state(omega * t_out, omega)
                    .map_err(|e| CycleError::Input(DynamicsError::invalid("engine", e.to_string())))?;
                let ca = k_out as f64 * step;
                rows.push(CycleRow {
                    ca_deg: ca,
                    e_t: y[0],
                    e_b: y[1],
                    sides: side_rows(&ode, &y, -kin.velocity_m_s),
                    balance_residual: ode.last_residual,
                    dh_over_h: pending_dh,
                });
                emitted = true;
                ecc.push([y[0], y[1]]);
                for &s in &options.snapshots_deg {
                    if (s - ca).abs() < 0.5 * step {
                        for side in &ode.sides {
                            let g = side.mesh.grid;
                            cycle_snaps.push(Snapshot {
                                ca_deg: ca,
                                side: side.mesh.side,
                                nx: g.nx,
                                ny: g.ny,
                                z: side.mesh.z.clone(),
                                s: (0..g.ny)
                                    .map(|j| side.mesh.radius * (side.mesh.theta[j] - side.mesh.side.centre()))
                                    .collect(),
                                gap: side.total.clone(),
                                pressure: side.solver.pressure().to_vec(),
                                film_fraction: side.solver.film_fraction().to_vec(),
                                contact_pressure: side.contact.clone(),
                                shear_stress: (0..g.nx * g.ny)
                                    .map(|k| -side.solver.shear_stress(k % g.nx, k / g.nx).0)
                                    .collect(),
                            });
                        }
                    }
                }
                observer.progress(cycle, ca);
                if !observer.keep_going() {
                    return Err(CycleError::Cancelled { cycle, ca_deg: ca });
                }
                k_out += 1;
            }
            if k_out > n_out {
                break;
            }
            if emitted {
                // The rows up to the integrator's time carry the steps so far.
                pending_dh = 0.0;
                emitted = false;
                steps_since_row = 0;
            }
            if steps_since_row >= step_budget {
                let ca_deg = (omega * bdf.t()).to_degrees().rem_euclid(720.0);
                keep_rows!(
                    Err(CycleError::Stalled {
                        cycle,
                        ca_deg,
                        steps: steps_since_row,
                        step_deg: (omega * bdf.step_size()).to_degrees(),
                        residual: ode.last_residual,
                        partial_rows: Vec::new(),
                    }),
                    rows
                );
            }
            keep_rows!(bdf.step(&mut ode).map_err(|e| wrap(cycle, bdf.t(), e)), rows);
            steps_since_row += 1;
            let y_new: [f64; NSTATE] = bdf.y().try_into().expect("state dimension");
            let dh = ode.dh_over_h(&y_prev, &y_new);
            pending_dh = pending_dh.max(dh);
            if dh > max_dh {
                max_dh = dh;
                max_dh_ca = ((bdf.t() - t0) * omega).to_degrees();
            }
            let energy = lateral_energy(&case.inertia, [y_new[2], y_new[3]]);
            if energy < prev_energy {
                slap += prev_energy - energy;
            }
            prev_energy = energy;
            y_prev = y_new;
        }
        // Periodicity against the previous cycle.
        let change = previous.as_ref().map_or(f64::INFINITY, |prev: &Vec<[f64; 2]>| {
            prev.iter().zip(&ecc).fold(0.0f64, |m, (a, b)| m.max((a[0] - b[0]).abs()).max((a[1] - b[1]).abs()))
        });
        changes.push(change);
        observer.cycle_done(cycle, change);
        previous = Some(ecc);
        y0.copy_from_slice(bdf.y());
        let stats = bdf.stats();
        bdf_steps += stats.steps;
        bdf_rejected += stats.rejected_steps;
        bdf.reset_stats();
        t0 = t_end;
        result_rows = rows;
        snapshots = cycle_snaps;
        summary.max_dh_over_h = max_dh;
        summary.max_dh_over_h_ca_deg = max_dh_ca;
        summary.slap_energy = slap;
        summary.cycles_to_periodic = cycle;
        summary.last_cycle_change = change;
        if change <= options.periodic_tolerance {
            summary.periodic = true;
            break;
        }
    }
    // Cycle figures from the last cycle's rows.
    let last = result_rows.last().copied().unwrap_or_default();
    let sides = last.sides;
    summary.friction_work_hydro = sides[0].work_hydro + sides[1].work_hydro;
    summary.friction_work_contact = sides[0].work_contact + sides[1].work_contact;
    summary.friction_work = summary.friction_work_hydro + summary.friction_work_contact;
    summary.friction_work_thrust = sides[0].work_hydro + sides[0].work_contact;
    summary.friction_work_antithrust = sides[1].work_hydro + sides[1].work_contact;
    let displaced = 0.25 * std::f64::consts::PI * case.bore * case.bore * case.crank.stroke_m();
    summary.fmep = summary.friction_work / displaced;
    summary.mean_friction_power = summary.friction_work / t_cycle;
    summary.min_gap = f64::INFINITY;
    for r in &result_rows {
        for s in &r.sides {
            if s.min_gap < summary.min_gap {
                summary.min_gap = s.min_gap;
                summary.min_gap_ca_deg = r.ca_deg;
            }
            summary.peak_contact_pressure = summary.peak_contact_pressure.max(s.peak_contact_pressure);
            if s.peak_film_pressure > summary.peak_film_pressure {
                summary.peak_film_pressure = s.peak_film_pressure;
                summary.peak_film_pressure_ca_deg = r.ca_deg;
            }
        }
    }
    summary.balances = [ode.sides[0].balance.balance(), ode.sides[1].balance.balance()];
    // Friction takes energy out of the piston: a negative friction work is
    // a defect of the physics or of the numerics, never a result.
    let works = [
        ("thrust side, hydrodynamic", sides[0].work_hydro),
        ("thrust side, contact", sides[0].work_contact),
        ("anti-thrust side, hydrodynamic", sides[1].work_hydro),
        ("anti-thrust side, contact", sides[1].work_contact),
    ];
    for (part, work) in works {
        if work < -options.atol_work {
            return Err(CycleError::NegativeWork { part, work });
        }
    }
    let mut counters = ode.counters;
    counters.warm_start_failures = ode.sides.iter().map(|s| s.solver.counters().warm_start_failures).sum();
    counters.bdf_steps = bdf_steps;
    counters.bdf_rejected = bdf_rejected;
    Ok(CycleResult { rows: result_rows, summary, snapshots, counters, cycle_changes: changes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::liner::{LinerTemperature, SkirtOilTemperature};

    fn thermal(alpha_skirt: f64, alpha_liner: f64, top: f64, bottom: f64) -> Thermal {
        Thermal {
            alpha_skirt,
            alpha_liner,
            reference_c: 20.0,
            skirt_top_c: top,
            skirt_bottom_c: bottom,
            liner: SkirtOilTemperature::new(LinerTemperature::new(150.0, 100.0, 0.2).unwrap(), 0.02, 0.09).unwrap(),
        }
    }

    /// A 6-node compliance whose nodes 0 and 5 are held (zero row and
    /// column), with unequal nodal areas (so `C` is not symmetric), and a
    /// dense film sensitivity with a contact diagonal.
    fn coupling_problem() -> (ComplianceMatrix, Vec<f64>, Vec<f64>) {
        let n = 6;
        let area = vec![1.0, 1.5, 0.7, 1.2, 0.9, 1.1];
        let mut g = vec![0.0; n * n];
        for i in 1..5 {
            for j in 1..5 {
                // A smooth, positive definite kernel (m/N).
                g[i * n + j] = 1e-9 * (-((i as f64 - j as f64).powi(2)) / 3.0).exp() + if i == j { 2e-10 } else { 0.0 };
            }
        }
        let c: Vec<f64> = (0..n * n).map(|k| g[k] * area[k % n]).collect();
        let z = (0..n).map(|i| i as f64 * 0.01).collect();
        let compliance = ComplianceMatrix::from_pressure_based(z, vec![0.0; n], area, c).unwrap();
        // dp/dh, column-major, Pa/m: negative on the diagonal, of either sign off it.
        let sensitivity: Vec<f64> = (0..n * n)
            .map(|k| {
                let (r, c) = (k % n, k / n);
                if r == c {
                    -3e9 - 1e8 * r as f64
                } else {
                    4e8 * ((r * 7 + c * 3) % 5) as f64 - 8e8
                }
            })
            .collect();
        let slope = vec![-1e9, 0.0, -5e8, 0.0, -2e9, 0.0];
        (compliance, sensitivity, slope)
    }

    /// The stiffness form of the Newton coupling's step (K = C_FF^-1, held
    /// nodes apart) is the compliance form's step `(J + mu I)^-1 (1 + mu) G`
    /// with `J = I - C (S + D)`, formed and solved directly, to rounding:
    /// with and without the Levenberg shift, and with a residual on the held
    /// nodes (which the coupling never has, but the algebra must carry).
    #[test]
    fn stiffness_form_gives_the_compliance_form_step() {
        let (c, s, d) = coupling_problem();
        let k = std::sync::Arc::new(Stiffness::of(&c).expect("C is invertible on its free nodes"));
        assert_eq!(k.held, vec![0, 5]);
        let mut compliance_form = NewtonJacobian::new(&c, None, &s, &d);
        let mut stiffness_form = NewtonJacobian::new(&c, Some(&k), &s, &d);
        let g = [0.3e-6, -1.0e-6, 0.5e-6, 2.0e-6, -0.7e-6, 0.1e-6];
        for mu in [0.0, 0.25, 4.0, 0.0] {
            let (mut a, mut b) = (g, g);
            compliance_form.solve(mu, &mut a);
            stiffness_form.solve(mu, &mut b);
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() <= 1e-12 * 1e-6 + 1e-9 * x.abs(), "mu = {mu}: {a:?} vs {b:?}");
            }
            // The held nodes keep their residual as the step.
            assert_eq!(b[0], g[0]);
            assert_eq!(b[5], g[5]);
        }
    }

    /// A compliance singular on its free nodes (rank one), or with a zero
    /// row whose column is not zero, has no stiffness form.
    #[test]
    fn singular_compliance_keeps_the_compliance_form() {
        let n = 4;
        let v = [1.0, 2.0, 0.5, 1.5];
        let rank_one: Vec<f64> = (0..n * n).map(|k| 1e-9 * v[k / n] * v[k % n]).collect();
        let z: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let c = ComplianceMatrix::from_pressure_based(z.clone(), vec![0.0; n], vec![1.0; n], rank_one).unwrap();
        assert!(Stiffness::of(&c).is_none());
        let mut one_sided: Vec<f64> = (0..n * n).map(|k| if k / n == k % n { 1e-9 } else { 0.0 }).collect();
        one_sided[0] = 0.0;
        one_sided[n] = 1e-10; // row 1, column 0: node 0's column is not zero.
        let c = ComplianceMatrix::from_pressure_based(z, vec![0.0; n], vec![1.0; n], one_sided).unwrap();
        assert!(Stiffness::of(&c).is_none());
    }

    /// Growth by hand: equal coefficients and temperatures cancel; a skirt
    /// 180 K above the cold state on a 76 mm radius with 2.1e-5 /K closes
    /// the gap by 287.3 um; the liner at 150 C with 1.1e-5 /K opens it by
    /// 108.7 um.
    #[test]
    fn gap_change_by_hand() {
        let r = 0.076;
        assert!(thermal(1.1e-5, 1.1e-5, 150.0, 150.0).gap_change(r, 0.03, 0.09, 150.0).abs() < 1e-18);
        let skirt = thermal(2.1e-5, 0.0, 200.0, 200.0).gap_change(r, 0.0, 0.09, 150.0);
        assert!((skirt + 0.076 * 2.1e-5 * 180.0).abs() < 1e-15, "{skirt}");
        let liner = thermal(0.0, 1.1e-5, 200.0, 200.0).gap_change(r, 0.0, 0.09, 150.0);
        assert!((liner - 0.076 * 1.1e-5 * 130.0).abs() < 1e-15, "{liner}");
        // Linear in z: mid-skirt takes the mean of top and bottom.
        let mid = thermal(2.1e-5, 0.0, 200.0, 100.0).gap_change(r, 0.045, 0.09, 20.0);
        assert!((mid + 0.076 * 2.1e-5 * 130.0).abs() < 1e-15, "{mid}");
    }
}
