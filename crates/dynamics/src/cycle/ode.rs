//! The right-hand side of the piston's equations of motion with the films
//! of both skirt sides ([`SkirtOde`]), the integrator's accepted points and
//! its step controls (`dh/h`, the transient film's oil count).

use pfric_contact::GreenwoodTripp;
use pfric_reynolds::{FilmSolver, FilmSummary, LocalFilm, SolverOptions};

use super::contact::ContactJacobian;
use super::side::{advance_divided_differences, BalanceSums, FilmStart, SideEval, SideState};
use super::{Coupling, CycleCounters, Engine, EngineCase, FilmStorage, SideRow, Thermal, Viscosity};
use crate::bdf::OdeSystem;
use crate::compliance::ComplianceMatrix;
use crate::coupling::{CouplingPoint, JacobianReuse, NestedBudget, Stiffness};
use crate::liner::SkirtOilTemperature;
use crate::lubricant::Oil;
use crate::piston::{PistonInertia, PistonLoads};
use crate::skirt::SideMesh;
use crate::DynamicsError;

/// The integrator's last accepted point and what the system gave there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Accepted {
    pub(crate) t: f64,
    /// The mechanical states (the works do not enter the right-hand side).
    pub(crate) y: [f64; 4],
    pub(crate) dydt: [f64; NSTATE],
    pub(crate) last: [SideEval; 2],
    pub(crate) residual: f64,
}

/// The latest right-hand side evaluated for the integrator's corrector (not
/// for a Jacobian's perturbed states or an output row): the sides' film,
/// deformation and figures are this evaluation's while it is `Some`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CorrectorPoint {
    pub(crate) y: [f64; NSTATE],
    pub(crate) dydt: [f64; NSTATE],
}

/// A failed right-hand side, kept for the message of a run that stops on
/// its budget of failures ([`super::CycleError::Unconverging`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct LastFailure {
    /// Time, s.
    pub(crate) t: f64,
    /// The error with its chain of causes (the film solver's own reason
    /// is a source of `DynamicsError::Film`).
    pub(crate) text: String,
    /// Whether it was the deformation coupling that did not converge.
    pub(crate) coupling: bool,
}

impl LastFailure {
    fn of(t: f64, e: &DynamicsError) -> Self {
        let mut text = e.to_string();
        let mut cause = std::error::Error::source(e);
        while let Some(c) = cause {
            text.push_str(": ");
            text.push_str(&c.to_string());
            cause = c.source();
        }
        Self { t, text, coupling: matches!(e, DynamicsError::Coupling { .. }) }
    }
}

/// The ODE of the piston with its two films.
pub(crate) struct SkirtOde<'a> {
    pub(crate) case: &'a EngineCase,
    /// The Greenwood-Tripp asperity law (None: no contact model).
    pub(crate) asperities: Option<&'a GreenwoodTripp>,
    pub(crate) sides: [SideState; 2],
    pub(crate) counters: CycleCounters,
    pub(crate) last: [SideEval; 2],
    pub(crate) last_residual: f64,
    /// The last right-hand side that failed.
    pub(crate) last_failure: Option<LastFailure>,
    pub(crate) temps: Vec<f64>,
    /// Largest `dh/h` per integrator step (Eq. 5.31).
    pub(crate) max_dh_over_h: f64,
    /// The last accepted step (None before the first evaluation).
    pub(crate) accepted: Option<Accepted>,
    /// Time of the accepted point before it.
    pub(crate) before: Option<f64>,
    /// Whether the evaluation is an output row inside the last step.
    pub(crate) row: bool,
    /// Time of the latest evaluation, s.
    pub(crate) last_t: f64,
    /// Length of a cycle, s.
    pub(crate) t_cycle: f64,
    /// The corrector's latest evaluation, at `last_t` (None once anything
    /// else has been evaluated since).
    pub(crate) corrector: Option<CorrectorPoint>,
    /// Largest move of the gap between the corrector's last evaluation and
    /// the accepted point at which [`SkirtOde::accept`] takes that
    /// evaluation as the accepted point's, m ([`SkirtOde::reuse_gap`]).
    pub(crate) reuse_gap: f64,
}

/// Largest [`SkirtOde::oil_miss`] of an accepted step: the oil count of a
/// cycle then closes to about this share of the oil through the film.
pub(crate) const OIL_MISS_TOLERANCE: f64 = 1e-3;
/// Largest oil the move from the corrector's last evaluation to the
/// accepted point may store, as a share of [`OIL_MISS_TOLERANCE`], for
/// [`SkirtOde::accept`] to take that evaluation ([`SkirtOde::moved_oil`]).
/// The content then carried on is short of the accepted gap's by that oil,
/// which the next step's limit leaves out ([`FilmStart::shift`]) but the
/// cycle's oil count keeps: at a tenth of the limit, the count misses by at
/// most 1e-4 of the oil through the film over the cycle, a tenth of its own
/// tolerance, even if every move stored oil the same way (where the oil
/// through the step sets the limit's scale; where the floor of what the
/// gap holds sets it, near the dead centres, 1e-4 of that floor a step).
pub(crate) const REUSE_OIL_SHARE: f64 = 1e-1;
/// Smallest oil scale of [`SkirtOde::oil_miss`] as a share of the oil the
/// film's gap can hold (where the sliding nearly stops and little oil goes
/// through).
pub(crate) const OIL_MISS_FLOOR: f64 = 1e-2;

/// A step shorter than this share of the cycle is the accepted point itself
/// (the integrator's start and a cycle's first output row evaluate there).
pub(crate) const SAME_POINT: f64 = 1e-12;

pub(crate) const NSTATE: usize = 8;

/// Film pressure at the skirt's edges, gauge, Pa: the crankcase's, the zero
/// the film's gauge pressures are measured from.
pub(crate) const BOUNDARY_PRESSURE: f64 = 0.0;

impl<'a> SkirtOde<'a> {
    pub(crate) fn new(engine: &'a Engine, max_dh_over_h: f64, atol_eccentricity: f64) -> Result<Self, DynamicsError> {
        let case = engine.case();
        let surfaces = engine.surfaces()?;
        let make = |mesh: &SideMesh, compliance: Option<ComplianceMatrix>| -> Result<SideState, DynamicsError> {
            let f = &case.film;
            let mesh = mesh.clone();
            let (n, nx) = (mesh.grid.len(), mesh.grid.nx);
            let options =
                SolverOptions { cavitation: f.cavitation, tolerance: 1e-9, max_iterations: 100, ..Default::default() };
            let solver = FilmSolver::new(mesh.grid, options)
                .map_err(|source| DynamicsError::FilmSetup { key: "film", source })?;
            let newton = compliance.is_some() && matches!(case.coupling, Coupling::Newton { .. });
            let stiffness = compliance.as_ref().filter(|_| newton).and_then(Stiffness::of).map(std::sync::Arc::new);
            Ok(SideState {
                mesh,
                solver,
                model: surfaces.film.clone(),
                wavy: surfaces.wavy.clone(),
                compliance,
                gap: vec![0.0; n],
                rate: vec![0.0; n],
                elastic: vec![0.0; n],
                elastic_new: vec![0.0; n],
                residual_prev: vec![0.0; n],
                thermal_gap: vec![0.0; n],
                mu: vec![0.0; n],
                contact: vec![0.0; n],
                contact_jacobian: ContactJacobian::new(nx, n),
                total: vec![0.0; n],
                shear: vec![0.0; n],
                sensitivity: if newton { vec![0.0; n * n] } else { Vec::new() },
                newton: None,
                jacobian_reuse: JacobianReuse::default(),
                nested_budget: NestedBudget::default(),
                stiffness,
                newton_step: vec![0.0; n],
                best_elastic: vec![0.0; n],
                accepted: FilmStart::new(n),
                before: FilmStart::new(n),
                elastic_rate: vec![0.0; n],
                elastic_curvature: vec![0.0; n],
                row_rate: vec![0.0; n],
                elastic_time: f64::NAN,
                reference_gap: vec![0.0; n],
                film: FilmSummary::default(),
                balance: BalanceSums::default(),
            })
        };
        let [thrust, anti] = engine.meshes();
        let [c_thrust, c_anti] = engine.compliance();
        let sides = [make(thrust, c_thrust.clone())?, make(anti, c_anti.clone())?];
        let n = sides[0].mesh.grid.len();
        Ok(Self {
            case,
            asperities: engine.asperities(),
            sides,
            counters: CycleCounters::default(),
            last: [SideEval::default(); 2],
            last_residual: 0.0,
            last_failure: None,
            temps: vec![0.0; n],
            max_dh_over_h,
            accepted: None,
            before: None,
            row: false,
            last_t: 0.0,
            t_cycle: 4.0 * std::f64::consts::PI / case.omega,
            corrector: None,
            reuse_gap: Self::reuse_gap(case.coupling, atol_eccentricity),
        })
    }

    /// How far the gap may move between the corrector's last evaluation
    /// and the accepted point for [`SkirtOde::accept`] to take that
    /// evaluation as the accepted point's, m.
    ///
    /// The corrector evaluates at an iterate and then adds its last
    /// correction, which lies below its Newton tolerance (0.1 of the error
    /// test), so the accepted state is not one it evaluated. Evaluating
    /// there again costs a film solve and a factorisation per side per
    /// step, a fifth of the shipped case's film solves. A deforming skirt's
    /// gap is known only to the coupling's tolerance, so a move ten times
    /// smaller is below what the evaluation resolves anyway; a rigid skirt's
    /// gap is exact, and a move of 1 % of the integrator's absolute
    /// tolerance on the eccentricities is below what the integrator resolves.
    /// On the shipped case the last correction moves the gap by 2e-11 m on
    /// average; with [`REUSE_OIL_SHARE`] as well, 77 % of the accepted
    /// points are taken. The content a point so taken carries on differs
    /// from the accepted point's own by at most a tenth of the oil count's
    /// tolerance for a step (the coupling's noise sets that, not the move;
    /// the tests below).
    pub(crate) fn reuse_gap(coupling: Coupling, atol_eccentricity: f64) -> f64 {
        match coupling {
            Coupling::Newton { tolerance, .. } | Coupling::FixedPoint { tolerance, .. } => 0.1 * tolerance,
            Coupling::Rigid => 0.01 * atol_eccentricity,
        }
    }

    /// The corrector's last evaluation, if it is the accepted point's
    /// `(t, y)` within [`SkirtOde::reuse_gap`] and, for a transient film,
    /// within [`REUSE_OIL_SHARE`] of the oil count's tolerance: the same
    /// time; every node's gap within the bound, both by the eccentricities
    /// (a node's rigid gap moves by at most the larger change of `e_t`,
    /// `e_b`) and by their rates over the step `dt` (the transient film's
    /// stored oil takes the rate times the step); and the oil the move
    /// would store ([`SkirtOde::moved_oil`]) a small share of what the
    /// oil count allows a step.
    fn corrector_at(&self, t: f64, y: &[f64], dt: f64) -> Option<CorrectorPoint> {
        let c = self.corrector?;
        if self.last_t != t {
            return None;
        }
        let position = (c.y[0] - y[0]).abs().max((c.y[1] - y[1]).abs());
        let rate = (c.y[2] - y[2]).abs().max((c.y[3] - y[3]).abs()) * dt;
        if position.max(rate) > self.reuse_gap {
            return None;
        }
        let transient = self.case.film.storage == FilmStorage::Transient;
        if transient && self.moved_oil(&c.y, y, dt) > REUSE_OIL_SHARE * OIL_MISS_TOLERANCE {
            return None;
        }
        Some(c)
    }

    /// The oil a film would store moving from the state `from` to `to` at
    /// its present film fraction, on the worse side, as a share of the
    /// oil count's scale for a step `dt` (the oil through the film in the
    /// step, floored as in [`SkirtOde::oil_miss`]).
    ///
    /// Why it matters: a film taken at `from` for the accepted point `to`
    /// carries `from`'s oil content into the next step, whose storage term
    /// sees only `to`'s gap moving on; the difference is oil the cycle's
    /// count misses. The next step's limit must not see it either
    /// ([`FilmStart::shift`]): it would cut the step, which makes the same
    /// oil a larger share of a shorter step, and so on (taking every
    /// corrector's evaluation, with neither, the shipped case's step fell
    /// to 1.5e-10 s at 327.6 deg).
    fn moved_oil(&self, from: &[f64], to: &[f64], dt: f64) -> f64 {
        let move_by = [to[0] - from[0], to[1] - from[1]];
        let rate_by = [to[2] - from[2], to[3] - from[3]];
        self.oil_share(dt, |side, k, theta, f| {
            // The gap's move, and its rate's over the step (the stored oil
            // takes the rate times the step).
            let dh = side.mesh.normal_move(k, move_by);
            let dr = side.mesh.normal_move(k, rate_by) * dt;
            theta * f.volume_rate_per_gap * (dh.abs() + dr.abs())
        })
    }

    /// The worse side's oil summed by `node_oil(side, k, theta_k, film)`
    /// (m of oil height per node) over the film's interior nodes, each once,
    /// as a share of the oil count's scale for a step `dt`: the oil through
    /// the film in the step, or [`OIL_MISS_FLOOR`] of what the gap holds if
    /// more (the floor is a share of what the gap can hold, not of the oil
    /// in it: a dry film's round-off must not set the step). The measure of
    /// both [`SkirtOde::oil_miss`] and [`SkirtOde::moved_oil`].
    fn oil_share(&self, dt: f64, node_oil: impl Fn(&SideState, usize, f64, &LocalFilm) -> f64) -> f64 {
        let mut worst = 0.0f64;
        for side in &self.sides {
            let g = side.mesh.grid;
            let theta = side.solver.film_fraction();
            let (mut oil, mut capacity) = (0.0, 0.0);
            for j in 0..g.ny {
                for i in 0..g.nx {
                    if g.on_edge(i, j) || g.canonical(i, j) != (i, j) {
                        continue;
                    }
                    let k = g.index(i, j);
                    let f = side.local_film(k);
                    oil += node_oil(side, k, theta[k], &f);
                    capacity += f.volume_height;
                }
            }
            let through = dt * side.film.flows.total_in.max(side.film.flows.total_out);
            let scale = through.max(OIL_MISS_FLOOR * capacity * g.dx() * g.dy());
            if scale > 0.0 {
                worst = worst.max((oil * g.dx() * g.dy()).abs() / scale);
            }
        }
        worst
    }

    /// Takes `(t, y)` as the integrator's accepted point: the film's oil
    /// content and the elastic deformation there become the start of the
    /// next step, and the step enters the balances. Before the first step
    /// the film is the steady one at `y` (quasi-steady squeeze), holding no
    /// more than the supply brings. The film there is the corrector's last
    /// evaluation where that is the accepted point within
    /// [`SkirtOde::reuse_gap`], and is evaluated otherwise.
    pub(crate) fn accept(&mut self, t: f64, y: &[f64]) -> Result<(), DynamicsError> {
        let mut dydt = [0.0; NSTATE];
        let dt = self.accepted.map(|a| t - a.t);
        if dt.is_some_and(|dt| dt <= SAME_POINT * self.t_cycle) {
            return Ok(());
        }
        let taken = self.corrector_at(t, y, dt.unwrap_or(0.0));
        match taken {
            Some(c) => {
                dydt = c.dydt;
                self.counters.accepted_as_evaluated += 1;
            }
            None => self.evaluate(t, y, &mut dydt)?,
        }
        self.corrector = None;
        let previous_step = self.last_step();
        // The accepted state's move from the evaluated one (none if the
        // accepted point was evaluated itself).
        let moved = taken.map_or([0.0; 2], |c| [y[0] - c.y[0], y[1] - c.y[1]]);
        for side in &mut self.sides {
            std::mem::swap(&mut side.before, &mut side.accepted);
            side.solver.oil_state(&mut side.accepted.fraction, &mut side.accepted.volume);
            side.accepted.elastic.copy_from_slice(&side.elastic);
            for k in 0..side.accepted.shift.len() {
                // The gap falls as the node moves towards the liner.
                let dh = -side.mesh.normal_move(k, moved);
                side.accepted.shift[k] = if dh == 0.0 { 0.0 } else { side.local_film(k).volume_rate_per_gap * dh };
            }
            match dt {
                Some(dt) => {
                    side.balance.add(&side.film, dt);
                    // The divided differences of the deformation over the
                    // last three accepted points.
                    for k in 0..side.elastic.len() {
                        advance_divided_differences(
                            &mut side.elastic_rate[k],
                            &mut side.elastic_curvature[k],
                            side.accepted.elastic[k],
                            side.before.elastic[k],
                            dt,
                            previous_step,
                        );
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
    pub(crate) fn evaluate_row(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), DynamicsError> {
        self.row = self.before.is_some() && self.case.film.storage == FilmStorage::Transient;
        self.corrector = None;
        let result = self.evaluate(t, y, dydt);
        self.row = false;
        result
    }

    /// Starts a cycle's balances from the current oil content.
    pub(crate) fn restart_balances(&mut self) {
        for side in &mut self.sides {
            side.balance.restart();
        }
    }

    /// Loads and accelerations at `(t, y)`; fills `last` with the side figures.
    pub(crate) fn evaluate(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), DynamicsError> {
        let case = self.case;
        let asperities = self.asperities;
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
        let kin = case.crank.state(theta, case.omega)?;
        let gas = case.pressure.gas_force_n(ca_deg)?;
        let speed = -kin.velocity_m_s;
        let e = [y[0], y[1]];
        let de = [y[2], y[3]];
        // Viscosity at the skirt mid-point (and per node).
        let (mu_mid, per_node) = mid_point_viscosity(&case.viscosity, kin.position_m)?;
        let mut evals = [SideEval::default(); 2];
        let last_step = self.last_step();
        for (si, side) in self.sides.iter_mut().enumerate() {
            let mesh = &side.mesh;
            let extra = match &case.thermal {
                Some(th) => {
                    thermal_gap(th, mesh, kin.position_m, &mut self.temps, &mut side.thermal_gap)?;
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
                            .map_err(|source| DynamicsError::Lubricant { key: "liner", source })?;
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
                        .map_err(|source| DynamicsError::Lubricant { key: "oil", source })?;
                    }
                }
            }
            evals[si].mu_mid = mu_mid;
            let point = CouplingPoint {
                t,
                ca_deg,
                speed,
                step,
                row,
                same_point: SAME_POINT * self.t_cycle,
                row_as_step: false,
                last_step,
            };
            match side.solve_coupled(case, asperities, &point, &mut self.counters, &mut evals[si]) {
                Err(DynamicsError::Coupling { .. }) if row && case.elastic_squeeze && step.is_some() => {
                    // The row at the step's elastic rate has no answer near
                    // (the deformation, free of its squeeze, folds): solve it
                    // as a step of its own from the accepted step's start.
                    self.counters.rows_as_steps += 1;
                    let point = CouplingPoint { row_as_step: true, ..point };
                    side.solve_coupled(case, asperities, &point, &mut self.counters, &mut evals[si])?;
                }
                r => r?,
            }
            // Resultants: film normal force, contact force, shear and friction.
            let mu_b = case.contact.as_ref().map_or(0.0, |c| c.boundary_friction);
            resultants(side, &case.inertia, mu_b, speed, &mut evals[si]);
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
    pub(crate) fn oil_miss(&self, dt: f64) -> f64 {
        self.oil_share(dt, |side, k, theta, f| {
            let stored = f.volume_rate_per_gap * (side.rate[k] * dt + side.total[k] - side.reference_gap[k]);
            theta * (stored - (f.volume_height - side.accepted.volume[k] - side.accepted.shift[k]))
        })
    }

    /// Length of the last accepted step, s (0 before the second accepted
    /// point).
    pub(crate) fn last_step(&self) -> f64 {
        match (self.accepted, self.before) {
            (Some(a), Some(b)) => a.t - b,
            _ => 0.0,
        }
    }

    /// Largest relative change of the film thickness over a step from
    /// `y_old` to `y_new` (the thesis's `dh/h`, Eq. 5.31): the change of the
    /// rigid gap at each node against the film thickness (the mean oil-filled
    /// height of the film model; the gap itself for a smooth film) of the
    /// latest evaluation.
    pub(crate) fn dh_over_h(&self, y_old: &[f64], y_new: &[f64]) -> f64 {
        let moved = [y_new[0] - y_old[0], y_new[1] - y_old[1]];
        let mut worst = 0.0f64;
        for side in &self.sides {
            for k in 0..side.total.len() {
                let dh = side.mesh.normal_move(k, moved);
                let film = side.local_film(k).volume_height.max(1e-9);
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
        // At the accepted point itself `evaluate` returns the accepted
        // figures without solving, and the sides keep an older film: no
        // corrector point (accept never takes one there anyway).
        let solves = self.accepted.is_none_or(|a| t - a.t > SAME_POINT * self.t_cycle || y[..4] != a.y);
        let result = self.evaluate(t, y, dydt);
        self.corrector = None;
        if result.is_ok() && solves {
            let mut c = CorrectorPoint { y: [0.0; NSTATE], dydt: [0.0; NSTATE] };
            c.y.copy_from_slice(y);
            c.dydt.copy_from_slice(dydt);
            self.corrector = Some(c);
        }
        if let Err(e) = &result {
            self.counters.failed_evaluations += 1;
            self.last_failure = Some(LastFailure::of(t, e));
        }
        result
    }

    /// Forward differences in the four mechanical states only: nothing
    /// depends on the work states, so their columns are zero (saving four
    /// film-pair evaluations per Jacobian).
    fn jacobian(&mut self, t: f64, y: &[f64], f_y: &[f64], jac: &mut [f64]) -> Result<bool, DynamicsError> {
        self.counters.jacobians += 1;
        // The perturbed states' evaluations replace the sides' figures.
        self.corrector = None;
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

pub(crate) fn side_rows(ode: &SkirtOde<'_>, y: &[f64], speed: f64) -> [SideRow; 2] {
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

/// The oil viscosity at the skirt mid-point with the piston at `position`
/// (m), and what the per-node viscosity needs: the oil, the liner
/// temperature, whether per node, the mid-point temperature.
#[allow(clippy::type_complexity)]
fn mid_point_viscosity(
    viscosity: &Viscosity,
    position: f64,
) -> Result<(f64, Option<(&Oil, &SkirtOilTemperature, bool, f64)>), DynamicsError> {
    Ok(match viscosity {
        Viscosity::Constant(mu) => (*mu, None),
        Viscosity::Oil { oil, temperature, per_node } => {
            let t_mid =
                temperature.mid_point(position).map_err(|source| DynamicsError::Lubricant { key: "liner", source })?;
            let mu = oil.dynamic_viscosity(t_mid).map_err(|source| DynamicsError::Lubricant { key: "oil", source })?;
            (mu, Some((oil, temperature, *per_node, t_mid)))
        }
    })
}

/// The thermal growth's change of the gap at each node of `mesh` with the
/// piston at `position` (m), into `gap`; `temps` holds the liner
/// temperature per axial node.
fn thermal_gap(
    th: &Thermal,
    mesh: &SideMesh,
    position: f64,
    temps: &mut [f64],
    gap: &mut [f64],
) -> Result<(), DynamicsError> {
    let nx = mesh.grid.nx;
    th.liner
        .at_nodes(position, &mesh.z, &mut temps[..nx])
        .map_err(|source| DynamicsError::Lubricant { key: "thermal", source })?;
    for (k, g) in gap.iter_mut().enumerate() {
        let i = k % nx;
        *g = th.gap_change(mesh.radius, mesh.z[i], mesh.length, temps[i]);
    }
    Ok(())
}

/// The film's and the contact's normal forces and moments, and their
/// friction forces and moments, of one side into `ev` (its other figures
/// are the coupling's).
fn resultants(side: &mut SideState, inertia: &PistonInertia, mu_b: f64, speed: f64, ev: &mut SideEval) {
    let mesh = &side.mesh;
    let p = side.solver.pressure();
    for k in 0..side.gap.len() {
        side.shear[k] = p[k] - BOUNDARY_PRESSURE;
    }
    let (fx_h, m_h) = mesh.normal_resultant(&side.shear, inertia.pin_depth);
    let (fx_c, m_c) = mesh.normal_resultant(&side.contact, inertia.pin_depth);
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
    let (ff_h, mf_h) = mesh.axial_resultant(&side.shear, inertia.pin_offset);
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
    let (ff_c, mf_c) = mesh.axial_resultant(&side.shear, inertia.pin_offset);
    ev.fx_hydro = fx_h;
    ev.fx_contact = fx_c;
    ev.m_normal = m_h + m_c;
    ev.ff_hydro = ff_h;
    ev.ff_contact = ff_c;
    ev.m_friction = mf_h + mf_c;
    ev.min_gap = side.total.iter().fold(f64::INFINITY, |m, h| m.min(*h));
    ev.peak_film = (side.film.p_max - BOUNDARY_PRESSURE).max(0.0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bdf::Bdf;
    use crate::compliance::SkirtShell;
    use crate::cycle::{integrator_options, ComplianceSource, CycleOptions, NewtonSystem};

    /// The coupling's tolerance of the tests' engine, m (the shipped one).
    const TOLERANCE: f64 = 1e-9;

    /// The compliant Waukesha-like reference engine with the transient film
    /// and the elastic squeeze.
    fn engine() -> Engine {
        let mut case = crate::reference::waukesha_like();
        case.compliance = ComplianceSource::Shell(SkirtShell::aluminium(case.skirt.radius, 5e-3));
        case.coupling =
            Coupling::Newton { tolerance: TOLERANCE, max_iterations: 200, system: NewtonSystem::NestedThenCombined };
        case.film.storage = FilmStorage::Transient;
        case.elastic_squeeze = true;
        Engine::new(case).expect("the reference engine builds")
    }

    /// Integrates from a centred start to `ca_end` deg as the cycle driver
    /// does (accepting every integrator point), calling `inspect` at each
    /// accepted point before `accept`; returns the accepted steps.
    fn integrate(
        ode: &mut SkirtOde<'_>,
        ca_end: f64,
        mut inspect: impl FnMut(&mut SkirtOde<'_>, f64, &[f64]),
    ) -> usize {
        let options = CycleOptions::default();
        let omega = ode.case.omega;
        let mut bdf = Bdf::new(NSTATE, integrator_options(&options, omega)).unwrap();
        let y0 = [0.0; NSTATE];
        bdf.init(0.0, &y0).unwrap();
        ode.accept(0.0, &y0).unwrap();
        ode.restart_balances();
        let t_end = ca_end.to_radians() / omega;
        bdf.set_stop_time(Some(t_end));
        let mut steps = 0;
        while bdf.t() < t_end {
            bdf.step(ode).unwrap();
            steps += 1;
            let (t, y) = (bdf.t(), bdf.y().to_vec());
            inspect(ode, t, &y);
            ode.accept(t, &y).unwrap();
        }
        steps
    }

    /// Where [`SkirtOde::accept`] takes the corrector's last evaluation as
    /// the accepted point's, a fresh evaluation at the accepted point has
    /// the same film content and deformation, to within what the step and
    /// the coupling resolve.
    ///
    /// What accept keeps of an evaluation is each side's oil content (the
    /// next step starts from it) and its deformation. The fresh evaluation
    /// starts its coupling as at a new time (from the extrapolated
    /// deformation, not from the kept one), so the two agree in
    /// deformation only to the coupling's tolerance (each within about it
    /// of the fixed point); with the gap's move within
    /// [`SkirtOde::reuse_gap`], within 3 tolerances. That noise, not the
    /// move (ten times smaller), sets the difference of a side's oil (the
    /// oil count's own measure), which must stay below half the content's
    /// error control per step, [`OIL_MISS_TOLERANCE`] of the oil through
    /// the film in the step (or of [`OIL_MISS_FLOOR`] of what the gap
    /// holds, as in [`SkirtOde::oil_miss`]), so that the step's own storage
    /// error keeps the other half. From a centred start through the firing
    /// TDC to 420 deg.
    #[test]
    fn an_accepted_point_taken_from_the_corrector_keeps_its_own_film() {
        let engine = engine();
        let options = CycleOptions::default();
        let mut ode = SkirtOde::new(&engine, options.max_dh_over_h, options.atol_eccentricity).unwrap();
        assert_eq!(ode.reuse_gap, 0.1 * TOLERANCE);
        let omega = ode.case.omega;
        let (mut compared, mut worst_oil, mut worst_elastic) = (0usize, 0.0f64, 0.0f64);
        let steps = integrate(&mut ode, 420.0, |ode, t, y| {
            let dt = t - ode.accepted.expect("accepted before").t;
            if ode.corrector_at(t, y, dt).is_none() {
                return;
            }
            let kept: Vec<(f64, Vec<f64>)> =
                ode.sides.iter().map(|s| (s.solver.film_volumes().0, s.elastic.clone())).collect();
            // The accepted point's own evaluation, its coupling started as
            // at a new time; accept then evaluates too.
            ode.corrector = None;
            for side in &mut ode.sides {
                side.elastic_time = f64::NEG_INFINITY;
            }
            let mut dydt = [0.0; NSTATE];
            ode.evaluate(t, y, &mut dydt).unwrap();
            let ca = (omega * t).to_degrees();
            for (side, (oil, elastic)) in ode.sides.iter().zip(&kept) {
                let (own, gap_volume) = side.solver.film_volumes();
                let through = dt * side.film.flows.total_in.max(side.film.flows.total_out);
                let bound = 0.5 * OIL_MISS_TOLERANCE * through.max(OIL_MISS_FLOOR * gap_volume);
                assert!(
                    (oil - own).abs() <= bound,
                    "at {ca:.3} deg the corrector's oil {oil:e} m^3 misses the accepted point's {own:e} by more \
                     than {bound:e}"
                );
                let moved = elastic.iter().zip(&side.elastic).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(
                    moved <= 3.0 * TOLERANCE,
                    "at {ca:.3} deg the corrector's deformation differs from the accepted point's by {moved:e} m"
                );
                worst_oil = worst_oil.max((oil - own).abs() / (2.0 * bound));
                worst_elastic = worst_elastic.max(moved / TOLERANCE);
            }
            compared += 1;
        });
        eprintln!(
            "{compared} of {steps} accepted points taken from the corrector; worst oil {worst_oil:.2e} of the \
             step's tolerance, worst deformation {worst_elastic:.2e} coupling tolerances"
        );
        // The shortcut must be what most points take, or it saves nothing
        // (77 % on the shipped case).
        assert!(compared * 2 > steps, "only {compared} of {steps} accepted points were the corrector's");
    }

    /// The shortcut as the cycle driver runs it, against the same run
    /// evaluating every accepted point: most points are taken
    /// ([`CycleCounters::accepted_as_evaluated`]), the steps do not
    /// collapse (taking every corrector's evaluation, without
    /// [`FilmStart::shift`] and the bounds, made the shipped case's step
    /// fall to 1.5e-10 s), and each side's oil count, an independent
    /// measure (the oil the film holds against the oil through its edges),
    /// closes as well as without the shortcut to within 1e-4 of the oil
    /// through it ([`REUSE_OIL_SHARE`]'s bound on what the moves may
    /// store). To 420 deg from a centred start.
    #[test]
    fn the_shortcut_keeps_the_oil_count_and_the_steps() {
        let engine = engine();
        let options = CycleOptions::default();
        let run = |reuse: bool| {
            let mut ode = SkirtOde::new(&engine, options.max_dh_over_h, options.atol_eccentricity).unwrap();
            if !reuse {
                // No move is within a negative bound: every point evaluated.
                ode.reuse_gap = -1.0;
            }
            let steps = integrate(&mut ode, 420.0, |_, _, _| {});
            let balances = [ode.sides[0].balance.balance(), ode.sides[1].balance.balance()];
            (steps, ode.counters, balances)
        };
        let (steps, counters, with) = run(true);
        let (plain_steps, plain, without) = run(false);
        assert_eq!(plain.accepted_as_evaluated, 0);
        assert!(counters.accepted_as_evaluated * 2 > steps, "{} of {steps}", counters.accepted_as_evaluated);
        assert!(steps as f64 <= 1.05 * plain_steps as f64, "{steps} steps against {plain_steps}");
        assert!(counters.reynolds_solves < plain.reynolds_solves);
        for (a, b) in with.iter().zip(&without) {
            eprintln!("oil count {:e} with the shortcut, {:e} without", a.mass_balance, b.mass_balance);
            assert!((a.mass_balance - b.mass_balance).abs() <= 1e-4, "{a:?} against {b:?}");
        }
        eprintln!(
            "{steps} steps ({} taken), {} film solves; {plain_steps} steps, {} film solves without",
            counters.accepted_as_evaluated, counters.reynolds_solves, plain.reynolds_solves
        );
    }
}
