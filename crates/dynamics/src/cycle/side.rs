//! The state one skirt side carries through a run: its mesh, film solver
//! and model, compliance, the work vectors of an evaluation, the film at the
//! integrator's accepted points and the running balances.

use std::sync::Arc;

use pfric_contact::WavyContact;
use pfric_reynolds::{FilmModel, FilmSolver, FilmSummary, LocalFilm};

use super::contact::ContactJacobian;
use super::{FilmBalance, Snapshot};
use crate::compliance::ComplianceMatrix;
use crate::coupling::{JacobianReuse, NestedBudget, NewtonJacobian, Stiffness};
use crate::skirt::SideMesh;

/// State of one skirt side during the run.
pub(crate) struct SideState {
    pub(crate) mesh: SideMesh,
    pub(crate) solver: FilmSolver,
    /// The film model (shared with the other side, [`crate::surfaces`]).
    pub(crate) model: Arc<dyn FilmModel>,
    /// The wavy crests' contact (shared likewise).
    pub(crate) wavy: Option<Arc<WavyContact>>,
    pub(crate) compliance: Option<ComplianceMatrix>,
    pub(crate) gap: Vec<f64>,
    pub(crate) rate: Vec<f64>,
    pub(crate) elastic: Vec<f64>,
    pub(crate) elastic_new: Vec<f64>,
    pub(crate) residual_prev: Vec<f64>,
    pub(crate) thermal_gap: Vec<f64>,
    pub(crate) mu: Vec<f64>,
    pub(crate) contact: Vec<f64>,
    /// d(contact pressure)/d(gap) over each node's stencil, Pa/m.
    pub(crate) contact_jacobian: ContactJacobian,
    pub(crate) total: Vec<f64>,
    pub(crate) shear: Vec<f64>,
    /// dp/dh of the film (n x n, column-major), for the Newton coupling.
    pub(crate) sensitivity: Vec<f64>,
    /// The Newton coupling's factorised Jacobian, kept across evaluations.
    pub(crate) newton: Option<NewtonJacobian>,
    /// When the Newton coupling rebuilds `newton`.
    pub(crate) jacobian_reuse: JacobianReuse,
    /// The nested Newton coupling's budget at the next evaluation.
    pub(crate) nested_budget: NestedBudget,
    /// `K = C^-1` for the Newton coupling's stiffness form (None: singular
    /// `C`, or no Newton coupling).
    pub(crate) stiffness: Option<std::sync::Arc<Stiffness>>,
    /// The Newton coupling's last step (from `residual_prev`), m.
    pub(crate) newton_step: Vec<f64>,
    /// The nested Newton coupling's deformation of lowest residual, m: where
    /// the combined system starts when the nested iteration fails.
    pub(crate) best_elastic: Vec<f64>,
    /// Film fraction, mean gap and elastic deformation at the integrator's
    /// last accepted step: where the transient film's oil content and the
    /// elastic squeeze rate start from.
    pub(crate) accepted: FilmStart,
    /// The same at the accepted point before it (where the output rows
    /// inside the last step start from).
    pub(crate) before: FilmStart,
    /// The elastic deformation's rate over the last accepted step, m/s.
    pub(crate) elastic_rate: Vec<f64>,
    /// The second divided difference of the deformation over the last
    /// three accepted points, m/s^2 (0 until there are three): with
    /// `elastic_rate` the quadratic through them, which
    /// [`extrapolated_deformation`] evaluates.
    pub(crate) elastic_curvature: Vec<f64>,
    /// An output row's gap rate: the rigid motion's and the last step's
    /// elastic rate, m/s.
    pub(crate) row_rate: Vec<f64>,
    /// Time of the evaluation `elastic` belongs to, s.
    pub(crate) elastic_time: f64,
    /// The gap the elastic squeeze rate is measured from: the rigid gap now
    /// plus the accepted deformation, m.
    pub(crate) reference_gap: Vec<f64>,
    /// The film's figures of the last evaluation.
    pub(crate) film: FilmSummary,
    /// The balances of the cycle so far.
    pub(crate) balance: BalanceSums,
}

/// The film at an accepted point of the integrator, where a transient film
/// step starts from: film fraction, mean gap and elastic deformation.
pub(crate) struct FilmStart {
    pub(crate) fraction: Vec<f64>,
    pub(crate) volume: Vec<f64>,
    pub(crate) elastic: Vec<f64>,
    /// Per node, what the accepted state's gap holds beyond `volume`, m
    /// (the mean gap's change times its slope): nonzero where the film is
    /// the corrector's last evaluation, a move short of the accepted point
    /// (`SkirtOde::accept`), so that the next step's oil count measures
    /// its own storage, not that move.
    pub(crate) shift: Vec<f64>,
}

impl FilmStart {
    pub(crate) fn new(n: usize) -> Self {
        Self { fraction: vec![1.0; n], volume: vec![0.0; n], elastic: vec![0.0; n], shift: vec![0.0; n] }
    }
}

/// Running sums of one side's balances over a cycle, from the film at each
/// accepted integrator step times the step (the transient film's own time
/// discretisation, so the oil count closes with it).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BalanceSums {
    pub(crate) oil_in: f64,
    pub(crate) oil_out: f64,
    pub(crate) oil_at_start: f64,
    pub(crate) oil_now: f64,
    pub(crate) gap_volume: f64,
    pub(crate) friction_work: f64,
    pub(crate) squeeze_work: f64,
    pub(crate) dissipation: f64,
}

impl BalanceSums {
    pub(crate) fn restart(&mut self) {
        *self =
            Self { oil_at_start: self.oil_now, oil_now: self.oil_now, gap_volume: self.gap_volume, ..Self::default() };
    }

    pub(crate) fn add(&mut self, film: &FilmSummary, dt: f64) {
        self.oil_in += film.flows.total_in * dt;
        self.oil_out += film.flows.total_out * dt;
        self.friction_work += film.friction_power * dt;
        self.squeeze_work += film.squeeze_power * dt;
        self.dissipation += film.dissipation * dt;
        self.oil_now = film.oil_volume;
        self.gap_volume = self.gap_volume.max(film.gap_volume);
    }

    pub(crate) fn balance(&self) -> FilmBalance {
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

/// The deformation of a node at `s` seconds after an accepted point, on
/// the quadratic through the last three accepted deformations (Newton's
/// form): `from + s rate + curvature s (s + other)`, with `from` the
/// deformation at that point, `rate` and `curvature` the first and second
/// divided differences, and `other` the time from the point to the other
/// end of the last step (`+dt_last` from the last accepted point,
/// `-dt_last` from the one before it, where an output row inside the last
/// step starts).
///
/// Why: the Newton coupling's residual at its start is the extrapolation's
/// error; a quadratic start instead of the linear one halved the
/// coupling's Jacobians and cut its film solves by a fifth on robustness
/// design 28 (docs/performance.md, stop 26).
#[inline]
pub(crate) fn extrapolated_deformation(from: f64, rate: f64, curvature: f64, s: f64, other: f64) -> f64 {
    from + s * rate + curvature * s * (s + other)
}

/// Moves a node's divided differences on by an accepted step of `dt` from
/// deformation `old` to `new`, the step before it `last_step` long (0: none
/// yet, so the curvature stays 0 and the extrapolation linear).
#[inline]
pub(crate) fn advance_divided_differences(
    rate: &mut f64,
    curvature: &mut f64,
    new: f64,
    old: f64,
    dt: f64,
    last_step: f64,
) {
    let next = (new - old) / dt;
    *curvature = if last_step > 0.0 { (next - *rate) / (dt + last_step) } else { 0.0 };
    *rate = next;
}

/// Figures of one evaluation of one side.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct SideEval {
    pub(crate) fx_hydro: f64,
    pub(crate) fx_contact: f64,
    pub(crate) m_normal: f64,
    pub(crate) ff_hydro: f64,
    pub(crate) ff_contact: f64,
    pub(crate) m_friction: f64,
    pub(crate) min_gap: f64,
    pub(crate) wetted_area: f64,
    pub(crate) peak_contact: f64,
    /// Largest gauge film pressure, Pa.
    pub(crate) peak_film: f64,
    pub(crate) mu_mid: f64,
}

impl SideState {
    /// The film model at node `k` of the total gap `total`: the solver's own
    /// evaluation where its last assembly was at that gap (the step
    /// controls read every node after every evaluation, and the model's
    /// lookups are a large share of a cycle), else evaluated here. The
    /// model is a pure function of the gap, so both give the same bits.
    pub(crate) fn local_film(&self, k: usize) -> LocalFilm {
        let h = self.total[k];
        if self.solver.gap()[k] == h {
            self.solver.node_films()[k]
        } else {
            self.model.local(h)
        }
    }

    /// The side's film fields at crank angle `ca` (deg): node positions,
    /// gap, pressure, film fraction, contact pressure and the shear stress
    /// on the skirt, as the last evaluation left them.
    pub(crate) fn snapshot(&self, ca: f64) -> Snapshot {
        let g = self.mesh.grid;
        Snapshot {
            ca_deg: ca,
            side: self.mesh.side,
            nx: g.nx,
            ny: g.ny,
            z: self.mesh.z.clone(),
            s: (0..g.ny).map(|j| self.mesh.radius * (self.mesh.theta[j] - self.mesh.side.centre())).collect(),
            gap: self.total.clone(),
            pressure: self.solver.pressure().to_vec(),
            film_fraction: self.solver.film_fraction().to_vec(),
            contact_pressure: self.contact.clone(),
            shear_stress: (0..g.nx * g.ny).map(|k| -self.solver.shear_stress(k % g.nx, k / g.nx).0).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deformation quadratic in time is extrapolated exactly, after
    /// accepted steps of unequal length, both from the last accepted point
    /// and, for an output row inside the last step, from the one before it;
    /// after one step alone the extrapolation is linear. Tolerance: a few
    /// hundred round-offs of values of order one.
    #[test]
    fn a_quadratic_deformation_is_extrapolated_exactly() {
        let e = |t: f64| 2.0 + 3.0 * t - 5.0 * t * t;
        let (t0, t1, t2) = (0.0, 0.3, 0.7);
        let (mut rate, mut curvature, mut last) = (0.0, 0.0, 0.0);
        advance_divided_differences(&mut rate, &mut curvature, e(t1), e(t0), t1 - t0, last);
        last = t1 - t0;
        assert_eq!(curvature, 0.0);
        let linear = extrapolated_deformation(e(t1), rate, curvature, 0.2, last);
        assert!((linear - (e(t1) + 0.2 * (e(t1) - e(t0)) / (t1 - t0))).abs() < 1e-13);
        advance_divided_differences(&mut rate, &mut curvature, e(t2), e(t1), t2 - t1, last);
        last = t2 - t1;
        for s in [0.05, 0.4, 1.3] {
            let ahead = extrapolated_deformation(e(t2), rate, curvature, s, last);
            assert!((ahead - e(t2 + s)).abs() < 1e-12 * e(t2 + s).abs().max(1.0), "{s}: {ahead} vs {}", e(t2 + s));
        }
        for s in [0.1, 0.25] {
            let row = extrapolated_deformation(e(t1), rate, curvature, s, -last);
            assert!((row - e(t1 + s)).abs() < 1e-12, "{s}: {row} vs {}", e(t1 + s));
        }
    }
}
