//! The skirt's deformation coupled to its film, `dh = C p_total(h0 + dh)`
//! (MODEL.md Section 8, thesis Ch. 5): the linear algebra of the Newton
//! coupling, its Jacobian `J = I - C (dp/dh + dp_c/dh)` in the compliance
//! or the stiffness form ([`NewtonJacobian`], [`Stiffness`]), and the
//! constants of its globalisation (backtracking, Levenberg shift, stall
//! acceptance, step limiter), and the iteration itself on one side
//! ([`SideState::solve_coupled`]). The relaxed fixed-point iteration with
//! Aitken's rule is the legacy method.

use pfric_contact::GreenwoodTripp;
use pfric_reynolds::{
    CoupledError, CoupledOptions, ElasticFoundation, FilmModel, FilmProblem, NodeField, Start, Storage,
};

use crate::compliance::ComplianceMatrix;
use crate::cycle::contact::{contact_pressure, ContactJacobian, ContactLaw};
use crate::cycle::ode::BOUNDARY_PRESSURE;
use crate::cycle::side::{extrapolated_deformation, SideEval, SideState};
use crate::cycle::{Coupling, CycleCounters, EngineCase, NewtonSystem};
use crate::skirt::SideMesh;
use crate::DynamicsError;

/// The Newton coupling rebuilds its Jacobian when the residual falls by less
/// than this factor in one iteration (a fresh Jacobian gives quadratic
/// convergence; a kept one still gives a fast linear rate while the state
/// has moved little).
pub(crate) const NEWTON_SLOW: f64 = 0.25;
/// Shortest fraction of a Newton step the coupling's backtracking tries
/// before it takes the step anyway (with a fresh Jacobian).
pub(crate) const NEWTON_MIN_DAMPING: f64 = 1.0 / 64.0;
/// A Newton coupling whose backtracking stalls (no step lowers the
/// residual) is accepted if its residual is within this factor of the
/// tolerance, and counted in [`CycleCounters::coupling_stalls`].
pub(crate) const NEWTON_STALL_FACTOR: f64 = 10.0;
/// First Levenberg-Marquardt shift of a stalled Newton coupling (then x4 on
/// every further stall, /4 on every full step that lowers the residual).
pub(crate) const NEWTON_MIN_LEVENBERG: f64 = 0.25;
/// Largest shift: beyond it the step is nearly the fixed-point one, which
/// diverges where the skirt presses on the liner.
pub(crate) const NEWTON_MAX_LEVENBERG: f64 = 16.0;
/// Gap below which the Newton coupling's step limiter measures the closing
/// against this value instead, m (a gap at or below zero, where wavy crests
/// touch, may still close by this much).
pub(crate) const NEWTON_GAP_FLOOR: f64 = 0.1e-6;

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
pub(crate) struct NewtonJacobian {
    /// `J` (compliance form, n x n) or `K - M_FF` (stiffness form).
    pub(crate) matrix: faer::Mat<f64>,
    pub(crate) lu: faer::linalg::solvers::PartialPivLu<f64>,
    /// The same with the Levenberg shift, factorised, for the last `mu > 0` asked for.
    pub(crate) shifted: Option<(f64, faer::linalg::solvers::PartialPivLu<f64>)>,
    /// The stiffness form's `K` and node sets, and `M_FX`.
    pub(crate) stiffness: Option<(std::sync::Arc<Stiffness>, faer::Mat<f64>)>,
    /// Free-node right-hand side of the stiffness form.
    pub(crate) scratch: Vec<f64>,
    pub(crate) n: usize,
}

/// Steps within this ratio of a Newton coupling Jacobian's own keep it: the
/// chord iteration contracts while the Jacobian's `1/dt` part is within a
/// factor of the true one (its error factor is about `1 - dt_J/dt`).
pub(crate) const JACOBIAN_STEP_RATIO: std::ops::RangeInclusive<f64> = 0.5..=2.0;

/// Where a side's Newton coupling stands with its Jacobian.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) enum JacobianState {
    /// None built yet.
    #[default]
    Missing,
    /// Built, with the film linearised at this transient step (None: the
    /// quasi-steady start). The elastic squeeze makes `dp/dh` grow like
    /// `1/dt`, so a Jacobian serves only steps near its own.
    Built {
        /// The film step, s.
        step: Option<f64>,
    },
}

/// The Newton coupling's Jacobian-reuse policy: the Jacobian is kept across
/// iterations and evaluations (a chord method) and rebuilt, at the current
/// gap, when there is none yet, when the residual falls by less than
/// [`NEWTON_SLOW`] in one iteration, when a step had to be shortened, or,
/// while an oil film's elastic squeeze makes the Jacobian depend on the
/// step, when the film's step left [`JACOBIAN_STEP_RATIO`] of its own.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct JacobianReuse {
    state: JacobianState,
}

impl JacobianReuse {
    /// Whether to rebuild before the next Newton step: `change` and
    /// `previous_change` are the last two residuals, `damping` the
    /// backtracking's last step fraction, `squeezing` whether the elastic
    /// squeeze acts on an oil film, `step` the film step now.
    pub(crate) fn must_rebuild(
        &self,
        change: f64,
        previous_change: f64,
        damping: f64,
        squeezing: bool,
        step: Option<f64>,
    ) -> bool {
        let JacobianState::Built { step: own } = self.state else { return true };
        let slow = change > NEWTON_SLOW * previous_change || damping < 1.0;
        let other_step = squeezing
            && match (own, step) {
                (Some(a), Some(b)) => !JACOBIAN_STEP_RATIO.contains(&(b / a)),
                (a, b) => a.is_some() != b.is_some(),
            };
        slow || other_step
    }

    /// A Jacobian was built with the film at `step`.
    pub(crate) fn rebuilt(&mut self, step: Option<f64>) {
        self.state = JacobianState::Built { step };
    }
}

/// The Newton coupling's step limiter: the fraction (at most 1) of the step
/// `d` that closes no node's gap `h` by more than half of what it is
/// (Eq. 5.31's dh/h applied to the coupling iterate: the film is linearised
/// in h, and a gap driven through zero leaves the film model). Gaps below
/// [`NEWTON_GAP_FLOOR`] count as the floor.
pub(crate) fn closing_limit(h: &[f64], d: &[f64]) -> f64 {
    let mut t: f64 = 1.0;
    for (h, &d) in h.iter().zip(d) {
        let h = h.max(NEWTON_GAP_FLOOR);
        if d < 0.0 && -d > 0.5 * h {
            t = t.min(0.5 * h / -d);
        }
    }
    t
}

/// The stiffness `K = C_FF^-1` of a side's compliance on its free nodes.
#[derive(Debug)]
pub(crate) struct Stiffness {
    /// Nodes whose row and column of `C` are not zero.
    pub(crate) free: Vec<usize>,
    /// Nodes held fixed: zero row and column of `C`.
    pub(crate) held: Vec<usize>,
    /// Each node's place: whether it is free, and its index among the free
    /// nodes or among the held ones.
    pub(crate) place: Vec<(bool, usize)>,
    /// `C_FF^-1`, free x free.
    pub(crate) k: faer::Mat<f64>,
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
    pub(crate) fn of(compliance: &ComplianceMatrix) -> Option<Self> {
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
        let mut place = vec![(false, 0usize); n];
        for (p, &f) in free.iter().enumerate() {
            place[f] = (true, p);
        }
        for (p, &h) in held.iter().enumerate() {
            place[h] = (false, p);
        }
        (worst <= Self::MAX_DEFECT).then_some(Self { free, held, place, k })
    }
}

impl NewtonJacobian {
    pub(crate) fn new(
        compliance: &ComplianceMatrix,
        stiffness: Option<&std::sync::Arc<Stiffness>>,
        sensitivity: &[f64],
        contact: &ContactJacobian,
    ) -> Self {
        use faer::linalg::matmul::matmul;
        use faer::{Accum, Mat, MatRef, Par};
        let n = compliance.len();
        let s = MatRef::from_column_major_slice(sensitivity, n, n);
        let (j, stiffness) = match stiffness {
            Some(st) => {
                // J = K - (S + D) over the free nodes and M_FX = S + D, with
                // D the contact's stencil: S first, then the few entries D
                // touches, each as (S + D) (the same values as entry by entry
                // but for the sign of a zero, without a stencil lookup for
                // every entry).
                let (free, held) = (&st.free, &st.held);
                let mut j = Mat::<f64>::from_fn(free.len(), free.len(), |r, c| st.k[(r, c)] - s[(free[r], free[c])]);
                let mut m_fx = Mat::<f64>::from_fn(free.len(), held.len(), |r, c| s[(free[r], held[c])]);
                for (r, c, d) in contact.entries() {
                    let ((r_free, pr), (c_free, pc)) = (st.place[r], st.place[c]);
                    match (r_free, c_free) {
                        (true, true) => j[(pr, pc)] = st.k[(pr, pc)] - (s[(r, c)] + d),
                        (true, false) => m_fx[(pr, pc)] = s[(r, c)] + d,
                        _ => {}
                    }
                }
                (j, Some((st.clone(), m_fx)))
            }
            None => {
                let c = MatRef::from_row_major_slice(compliance.as_row_major(), n, n);
                let mut mm = s.to_owned();
                for (r, c, d) in contact.entries() {
                    mm[(r, c)] += d;
                }
                let mut j = Mat::<f64>::identity(n, n);
                matmul(j.as_mut(), Accum::Add, c, mm.as_ref(), -1.0, Par::Seq);
                (j, None)
            }
        };
        let nf = j.nrows();
        Self { lu: j.partial_piv_lu(), matrix: j, shifted: None, stiffness, scratch: vec![0.0; nf], n }
    }

    /// Overwrites `rhs` with the step `(J + mu I)^-1 (1 + mu) rhs`: Newton's
    /// for `mu = 0`, tending to the plain fixed-point step `rhs` as `mu`
    /// grows (Levenberg-Marquardt's interpolation, for where Newton's steps
    /// stall). A new `mu` costs one dense factorisation.
    pub(crate) fn solve(&mut self, mu: f64, rhs: &mut [f64]) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The nested budget follows its stated rule: full until a handover,
    /// short for RECENT_HANDOVER converged evaluations after the last one,
    /// full again at once where the combined system failed too.
    #[test]
    fn nested_budget_is_short_only_after_a_recent_handover() {
        let mut b = NestedBudget::default();
        assert_eq!(b.iterations(), NESTED_NEWTON_BUDGET);
        b.converged();
        assert_eq!(b.iterations(), NESTED_NEWTON_BUDGET);
        b.handed_over();
        for _ in 0..RECENT_HANDOVER {
            assert_eq!(b.iterations(), SHORT_NESTED_BUDGET);
            b.converged();
        }
        assert_eq!(b.iterations(), NESTED_NEWTON_BUDGET);
        b.handed_over();
        b.converged();
        b.handed_over();
        for _ in 0..RECENT_HANDOVER - 1 {
            b.converged();
        }
        assert_eq!(b.iterations(), SHORT_NESTED_BUDGET, "a handover restarts the count");
        b.failed();
        assert_eq!(b.iterations(), NESTED_NEWTON_BUDGET);
    }

    /// A 6-node compliance whose nodes 0 and 5 are held (zero row and
    /// column), with unequal nodal areas (so `C` is not symmetric), and a
    /// dense film sensitivity with a contact stencil (a row of six nodes:
    /// each node's contact pressure also depends on its neighbours' gaps).
    fn coupling_problem() -> (ComplianceMatrix, Vec<f64>, ContactJacobian) {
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
        let contact = ContactJacobian::with_entries(
            n,
            n,
            &[(0, 0, -1e9), (2, 2, -5e8), (2, 3, -1e8), (4, 4, -2e9), (4, 3, -3e8), (3, 4, -2e8)],
        );
        (compliance, sensitivity, contact)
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
}

/// Iterations of the nested Newton coupling (a film converged at each
/// deformation) before the combined system takes over.
pub(crate) const NESTED_NEWTON_BUDGET: usize = 40;

/// Iterations of the nested Newton coupling, within [`RECENT_HANDOVER`]
/// evaluations of a handover to the combined system ([`NestedBudget`]).
pub(crate) const SHORT_NESTED_BUDGET: usize = 8;

/// Converged nested evaluations after a handover during which a side keeps
/// the short budget.
pub(crate) const RECENT_HANDOVER: usize = 32;

/// How many iterations a side's nested Newton coupling gets before the
/// combined system takes over, under the nested-then-combined coupling
/// ([`NewtonSystem::NestedThenCombined`]).
///
/// Where the nested coupling converges it does so in a few iterations (about
/// three a side and evaluation on the shipped case and on the robustness
/// grid); where the film's rupture moves with the deformation it cycles
/// through its whole budget of [`NESTED_NEWTON_BUDGET`] film solves, and the
/// combined system then solves the same point in a few iterations. Such
/// points come in spells: robustness design 24 (a 2.2 um oil film in
/// contact) handed over at an evaluation of nearly every step from 17 deg on,
/// between evaluations that converged nested, 43 film solves a step. Within
/// [`RECENT_HANDOVER`] converged evaluations of a handover the nested
/// coupling gets [`SHORT_NESTED_BUDGET`] iterations; a handover restarts
/// that count. Where the combined system fails too the side returns to the
/// full budget (as after any failed evaluation), so the integrator's retry
/// at a shorter step takes the path it took before. A run that never hands
/// over never leaves the full budget (the shipped case's cycle.csv is the
/// same to the byte). Where it hands over, both systems meet the same
/// tolerance but may settle in another discrete state of the film's rupture:
/// on the robustness grid (stop 25, 20 x 10) the friction work of the eight
/// runs that handed over moved by 3e-5 to 6.8e-4 of itself, inside the 2e-3
/// the integrator's tolerance is held to. The film solves fell about three
/// times for design 24 (to 29.5 deg: 30 400 -> 10 300) and for the others
/// moved by -2 % to +33 % (design 3, which handed over 58 times instead of
/// 18 and took 33 % more steps).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct NestedBudget {
    /// Converged evaluations left with the short budget.
    recent: usize,
}

impl NestedBudget {
    /// Iterations of the nested coupling at the next evaluation.
    pub(crate) fn iterations(&self) -> usize {
        if self.recent > 0 {
            SHORT_NESTED_BUDGET
        } else {
            NESTED_NEWTON_BUDGET
        }
    }

    /// The nested coupling converged.
    pub(crate) fn converged(&mut self) {
        self.recent = self.recent.saturating_sub(1);
    }

    /// The nested coupling spent its budget and the combined system
    /// converged.
    pub(crate) fn handed_over(&mut self) {
        self.recent = RECENT_HANDOVER;
    }

    /// Neither converged.
    pub(crate) fn failed(&mut self) {
        self.recent = 0;
    }
}

/// Newton iterations of the combined system (film, deformation and contact
/// as one system) before it gives up: it converges in 5 to 30 where it
/// converges at all.
pub(crate) const COMBINED_MAX_ITERATIONS: usize = 100;

/// A side's skirt under its film, for the combined system: the deformation
/// `dh = C (p - p_b + p_c(h))` with the contact pressure of the rough wavy
/// surface (or the asperities) at the total gap.
struct SkirtFoundation<'a> {
    compliance: &'a ComplianceMatrix,
    stiffness: Option<&'a std::sync::Arc<Stiffness>>,
    law: ContactLaw<'a>,
    mesh: &'a SideMesh,
    ca_deg: f64,
    contact: &'a mut [f64],
    jacobian: &'a mut ContactJacobian,
    load: &'a mut [f64],
}

impl ElasticFoundation for SkirtFoundation<'_> {
    type Error = DynamicsError;

    fn residual(
        &mut self,
        pressure: &[f64],
        gap: &[f64],
        deformation: &[f64],
        out: &mut [f64],
    ) -> Result<(), DynamicsError> {
        // A node beyond the contact law's reach is an error only if the
        // answer has it (checked on the answer by the caller).
        contact_pressure(self.law, self.mesh, self.ca_deg, gap, self.contact, self.jacobian)?;
        for k in 0..gap.len() {
            self.load[k] = pressure[k] - BOUNDARY_PRESSURE + self.contact[k];
        }
        self.compliance
            .apply(self.load, out)
            .map_err(|source| DynamicsError::Compliance { side: Some(self.mesh.side), source })?;
        for (g, d) in out.iter_mut().zip(deformation) {
            *g -= d;
        }
        Ok(())
    }

    fn step(&mut self, sensitivity: &[f64], pressure_step: &[f64], residual: &mut [f64]) -> Result<(), DynamicsError> {
        self.compliance
            .apply(pressure_step, self.load)
            .map_err(|source| DynamicsError::Compliance { side: Some(self.mesh.side), source })?;
        for (r, c) in residual.iter_mut().zip(self.load.iter()) {
            *r += c;
        }
        NewtonJacobian::new(self.compliance, self.stiffness, sensitivity, self.jacobian).solve(0.0, residual);
        Ok(())
    }

    fn compliance_scale(&self) -> f64 {
        let n = self.compliance.len();
        self.compliance.as_row_major().chunks(n).map(|row| row.iter().sum::<f64>()).fold(0.0, f64::max)
    }

    fn step_limit(&self, gap: &[f64], step: &[f64]) -> f64 {
        closing_limit(gap, step)
    }
}

/// Where and how a side's film and deformation are solved together: the
/// evaluation's time and crank angle, the sliding speed, the transient
/// film's step (None: the steady start, or a quasi-steady film), whether it
/// is an output row inside the last step, and the step length under which
/// two times are the same point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CouplingPoint {
    pub(crate) t: f64,
    pub(crate) ca_deg: f64,
    pub(crate) speed: f64,
    pub(crate) step: Option<f64>,
    pub(crate) row: bool,
    pub(crate) same_point: f64,
    /// An output row solved as a step from the accepted step's start (the
    /// elastic squeeze from the row's own deformation over its own time)
    /// instead of at that step's elastic rate: the retry of a row whose
    /// coupling failed, where the rate held fixed leaves the deformation
    /// free to fold.
    pub(crate) row_as_step: bool,
    /// Length of the last accepted step, s (0 before there is one): where
    /// the quadratic start's last step ends.
    pub(crate) last_step: f64,
}

/// A side's film problem at the total gap `gap`: everything else is fixed
/// for one coupled evaluation.
fn side_problem<'a>(
    gap: &'a [f64],
    mu: &'a [f64],
    model: &'a dyn FilmModel,
    speed: f64,
    storage: Storage<'a>,
    case: &EngineCase,
) -> FilmProblem<'a> {
    FilmProblem {
        gap,
        viscosity: NodeField::PerNode(mu),
        speed,
        storage,
        boundary_pressure: BOUNDARY_PRESSURE,
        cavitation_pressure: case.film.cavitation_pressure,
        supply: case.film.oil_film,
        model,
    }
}

impl SideState {
    /// Solves the side's film with its elastic deformation, `dh = C
    /// p_total(h0 + dh)`, by the case's coupling: one film solve for a rigid
    /// skirt; the relaxed fixed-point iteration with Aitken's rule; or
    /// Newton's method on `G(dh) = C p_total(h0 + dh) - dh` with the
    /// Jacobian `I - C (dp/dh + dp_c/dh)` ([`NewtonJacobian`], rebuilt by
    /// [`JacobianReuse`]), backtracking on the residual's max norm, a
    /// Levenberg shift where Newton's direction leads nowhere, the closing
    /// limiter, and a stall accepted within [`NEWTON_STALL_FACTOR`] of the
    /// tolerance. Leaves the converged film, contact and deformation in the
    /// side's buffers and the wetted area and peak contact pressure in `ev`;
    /// a coupling that does not converge is [`DynamicsError::Coupling`]
    /// with the advice for its kind.
    pub(crate) fn solve_coupled(
        &mut self,
        case: &EngineCase,
        asperities: Option<&GreenwoodTripp>,
        at: &CouplingPoint,
        counters: &mut CycleCounters,
        ev: &mut SideEval,
    ) -> Result<(), DynamicsError> {
        let result = self.solve_coupled_once(case, asperities, at, counters, ev);
        if result.is_err() {
            // Whatever failed (the film, the contact, the coupling), the
            // integrator's retry at a shorter step takes the full budget.
            self.nested_budget.failed();
        }
        result
    }

    /// [`Self::solve_coupled`] without the nested budget's reset on an error.
    fn solve_coupled_once(
        &mut self,
        case: &EngineCase,
        asperities: Option<&GreenwoodTripp>,
        at: &CouplingPoint,
        counters: &mut CycleCounters,
        ev: &mut SideEval,
    ) -> Result<(), DynamicsError> {
        let CouplingPoint { t, ca_deg, speed, step, row, row_as_step, last_step, .. } = *at;
        let mesh = &self.mesh;
        let iterations = match (&self.compliance, case.coupling) {
            (Some(_), Coupling::FixedPoint { max_iterations, .. }) => max_iterations,
            // The nested Newton iteration either converges in a few
            // iterations or cycles; past its budget the combined system
            // takes over.
            (Some(_), Coupling::Newton { system: NewtonSystem::Combined, .. }) => 1,
            (Some(_), Coupling::Newton { max_iterations, .. }) => max_iterations.min(self.nested_budget.iterations()),
            _ => 1,
        };
        let coupled = self.compliance.is_some() && !matches!(case.coupling, Coupling::Rigid);
        let nested_then_combined =
            coupled && matches!(case.coupling, Coupling::Newton { system: NewtonSystem::NestedThenCombined, .. });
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
        let from = if row { &self.before } else { &self.accepted };
        for k in 0..self.gap.len() {
            self.reference_gap[k] = self.gap[k] + from.elastic[k];
            self.row_rate[k] = self.rate[k] + if elastic_squeeze { self.elastic_rate[k] } else { 0.0 };
        }
        // The coupling starts from the last deformation at this time (the
        // integrator's Newton iterates and Jacobian columns share a
        // time), else from where the step starts, moved on along the
        // quadratic through the last three accepted deformations: with
        // the elastic squeeze the deformation moves at a finite,
        // continuous rate (without it, from where the step starts).
        if coupled && step.is_some() && (row_as_step || (t - self.elastic_time).abs() > at.same_point) {
            let s = if elastic_squeeze { step.unwrap_or(0.0) } else { 0.0 };
            let other = if row { -last_step } else { last_step };
            for k in 0..self.gap.len() {
                self.elastic[k] = extrapolated_deformation(
                    from.elastic[k],
                    self.elastic_rate[k],
                    self.elastic_curvature[k],
                    s,
                    other,
                );
            }
        }
        self.elastic_time = t;
        // The film's oil is carried from the last accepted step (a
        // transient JFO step, so a closing, ruptured film fills instead
        // of expelling oil it does not hold); the squeeze rate is the
        // rigid motion's plus the elastic deformation's over the step
        // (for an output row inside an accepted step, that step's).
        // Before the first step: the steady film at the start.
        let storage = match step {
            Some(dt) => Storage::Transient {
                dt,
                rate: NodeField::PerNode(if row && !row_as_step { &self.row_rate } else { &self.rate }),
                previous_fraction: &from.fraction,
                previous_volume: &from.volume,
                reference_gap: (elastic_squeeze && (!row || row_as_step)).then_some(self.reference_gap.as_slice()),
            },
            None => Storage::Squeeze(NodeField::PerNode(&self.rate)),
        };
        // A node deeper in the liner than the contact law reaches, in the
        // latest iterate: an error if that iterate is the answer.
        let mut too_deep: Option<(DynamicsError, f64)> = None;
        let mut best_change = f64::INFINITY;
        let mut last_stats = None;
        // The combined system's iterations and film residual, where it failed.
        let mut combined = None;
        // The combined system converged after the nested coupling had not.
        let mut handed_over = false;
        for iteration in 0..iterations {
            // Gap with the current deformation.
            for k in 0..self.gap.len() {
                self.total[k] = self.gap[k] + self.elastic[k];
            }
            let problem = side_problem(&self.total, &self.mu, self.model.as_ref(), speed, storage, case);
            // The summary (friction, dissipation, flows) is formed once,
            // for the last solve, after the iteration.
            let stats = self.solver.solve_state(&problem, Start::Warm).map_err(|source| DynamicsError::Film {
                side: mesh.side.name(),
                ca_deg,
                source,
            })?;
            counters.reynolds_solves += 1;
            counters.factorizations += stats.numeric_factorizations;
            counters.coarse_factorizations += stats.coarse_factorizations;
            counters.film_newton_iterations += stats.newton_iterations;
            last_stats = Some(stats);
            // Contact pressure from the gap to the crests' mean line, and
            // its slope (for the Newton coupling).
            let (peak, deepest) = contact_pressure(
                ContactLaw::of(self.wavy.as_deref(), asperities),
                mesh,
                ca_deg,
                &self.total,
                &mut self.contact,
                &mut self.contact_jacobian,
            )?;
            ev.peak_contact = peak;
            too_deep = deepest;
            let Some(c) = &self.compliance else { break };
            if case.coupling == Coupling::Rigid {
                break;
            }
            let p = self.solver.pressure();
            for k in 0..self.gap.len() {
                self.shear[k] = p[k] - BOUNDARY_PRESSURE + self.contact[k];
            }
            c.apply(&self.shear, &mut self.elastic_new)
                .map_err(|source| DynamicsError::Compliance { side: Some(mesh.side), source })?;
            // Residual of the coupling, G = C p_total(h) - dh.
            change = 0.0;
            for k in 0..self.gap.len() {
                let r = self.elastic_new[k] - self.elastic[k];
                change = f64::max(change, r.abs());
                self.elastic_new[k] = r;
            }
            counters.coupling_iterations += 1;
            if change < best_change {
                best_change = change;
                self.best_elastic.copy_from_slice(&self.elastic);
            }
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
                    for k in 0..self.gap.len() {
                        let dr = self.elastic_new[k] - self.residual_prev[k];
                        num += self.residual_prev[k] * dr;
                        den += dr * dr;
                    }
                    if iteration > 0 && den > 0.0 {
                        omega = (-omega * num / den).clamp(0.01 * relaxation, 1.0);
                    }
                    for k in 0..self.gap.len() {
                        let r = self.elastic_new[k];
                        self.elastic[k] += omega * r;
                        self.residual_prev[k] = r;
                    }
                }
                Coupling::Newton { tolerance, system, .. } => {
                    if change <= tolerance {
                        converged = true;
                        break;
                    }
                    if system == NewtonSystem::Combined {
                        // The film solved at the start deformation is the
                        // combined system's start.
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
                        for k in 0..self.gap.len() {
                            self.elastic[k] = self.residual_prev[k] + damping * self.newton_step[k];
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
                        counters.coupling_stalls += 1;
                        converged = true;
                        break;
                    }
                    if !decreased {
                        // Newton's direction leads nowhere from here:
                        // lean towards the fixed-point direction.
                        levenberg = (4.0 * levenberg).clamp(NEWTON_MIN_LEVENBERG, NEWTON_MAX_LEVENBERG);
                        counters.coupling_levenberg += 1;
                    }
                    // Only an oil film's elastic squeeze depends on the
                    // step (a dry film's Jacobian is the contact's).
                    let (oil_volume, gap_volume) = self.solver.film_volumes();
                    let squeezing = elastic_squeeze && oil_volume > 1e-3 * gap_volume;
                    if self.jacobian_reuse.must_rebuild(change, previous_change, damping, squeezing, step) {
                        self.solver
                            .pressure_gap_jacobian(&problem, &mut self.sensitivity)
                            .map_err(|source| DynamicsError::Film { side: mesh.side.name(), ca_deg, source })?;
                        counters.factorizations += 1;
                        counters.coupling_jacobians += 1;
                        self.newton = Some(NewtonJacobian::new(
                            c,
                            self.stiffness.as_ref(),
                            &self.sensitivity,
                            &self.contact_jacobian,
                        ));
                        self.jacobian_reuse.rebuilt(step);
                    }
                    let jac = self.newton.as_mut().expect("built above");
                    // Step: J d = G, with J = I - C (dp/dh + dp_c/dh).
                    jac.solve(levenberg, &mut self.elastic_new);
                    let t = closing_limit(&self.total, &self.elastic_new);
                    for k in 0..self.gap.len() {
                        self.residual_prev[k] = self.elastic[k];
                        self.newton_step[k] = t * self.elastic_new[k];
                        self.elastic[k] += self.newton_step[k];
                    }
                    damping = 1.0;
                    previous_change = change;
                }
            }
        }
        if let Some(stats) = last_stats {
            // The last solve's gap: the iteration sets the total gap only
            // before each solve.
            let problem = side_problem(&self.total, &self.mu, self.model.as_ref(), speed, storage, case);
            self.film = self.solver.summary(&problem, stats);
            ev.wetted_area = self.film.wetted_area;
        }
        if !converged && matches!(case.coupling, Coupling::Newton { .. }) {
            // The nested iteration saw only the deformation's residual of a
            // film whose ruptured zone jumps with it; the combined system
            // moves both together with a merit that decreases (pfric_reynolds'
            // solve_with_foundation), from the nested iteration's best point.
            let Coupling::Newton { tolerance, max_iterations, .. } = case.coupling else { unreachable!() };
            self.elastic.copy_from_slice(&self.best_elastic);
            let problem = side_problem(&self.total, &self.mu, self.model.as_ref(), speed, storage, case);
            let mut foundation = SkirtFoundation {
                compliance: self.compliance.as_ref().expect("coupled"),
                stiffness: self.stiffness.as_ref(),
                law: ContactLaw::of(self.wavy.as_deref(), asperities),
                mesh,
                ca_deg,
                contact: &mut self.contact,
                jacobian: &mut self.contact_jacobian,
                load: &mut self.shear,
            };
            let options = CoupledOptions { tolerance, max_iterations: max_iterations.min(COMBINED_MAX_ITERATIONS) };
            counters.coupling_combined += 1;
            match self.solver.solve_with_foundation(&problem, &self.gap, &mut self.elastic, &mut foundation, options) {
                Ok(outcome) => {
                    counters.reynolds_solves += 1;
                    counters.factorizations += outcome.summary.stats.numeric_factorizations;
                    counters.combined_iterations += outcome.iterations;
                    self.film = outcome.summary;
                    ev.wetted_area = outcome.summary.wetted_area;
                    for k in 0..self.gap.len() {
                        self.total[k] = self.gap[k] + self.elastic[k];
                    }
                    let (peak, deepest) = contact_pressure(
                        ContactLaw::of(self.wavy.as_deref(), asperities),
                        mesh,
                        ca_deg,
                        &self.total,
                        &mut self.contact,
                        &mut self.contact_jacobian,
                    )?;
                    ev.peak_contact = peak;
                    too_deep = deepest;
                    // The nested Newton's Jacobian belongs to another film.
                    self.jacobian_reuse = JacobianReuse::default();
                    converged = true;
                    change = outcome.residual;
                    handed_over = true;
                }
                Err(CoupledError::Foundation(e)) => return Err(e),
                Err(CoupledError::Film(source)) => {
                    return Err(DynamicsError::Film { side: mesh.side.name(), ca_deg, source })
                }
                Err(CoupledError::NotConverged { iterations: spent, deformation_residual, film_residual, .. }) => {
                    counters.combined_iterations += spent;
                    change = deformation_residual;
                    combined = Some((spent, film_residual));
                }
            }
        }
        if nested_then_combined {
            match (converged, handed_over) {
                (true, false) => self.nested_budget.converged(),
                (true, true) => self.nested_budget.handed_over(),
                (false, _) => self.nested_budget.failed(),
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
                    "nor did the film, deformation and contact solved as one system: a film and \
                     deformation that fold (no answer near the start) or a grid too coarse for the \
                     film; try a finer film grid (film.axial_nodes, film.circumferential_nodes), a \
                     smaller solver.max_step_deg or a larger compliance.tolerance_um",
                ),
            };
            return Err(DynamicsError::Coupling {
                side: mesh.side.name(),
                ca_deg,
                iterations,
                residual: change,
                coupling,
                advice,
                combined,
            });
        }
        if let Some((e, _)) = too_deep {
            return Err(e);
        }
        Ok(())
    }
}
