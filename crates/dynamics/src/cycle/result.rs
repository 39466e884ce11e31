//! What a cycle run gives back: the rows at the output crank angles, the
//! film snapshots, the cycle figures and balances, the work counters, and
//! the errors a run can end with (keeping the rows computed so far).

use super::EngineCase;
use crate::bdf::BdfError;
use crate::skirt::Side;
use crate::DynamicsError;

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
    /// Impacts of the skirt on the liner over the cycle, per side (thrust,
    /// anti-thrust): the accepted integrator steps at which the side comes
    /// within the asperities' reach after a step with no contact at all.
    pub impacts: [usize; 2],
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
    /// Integrator steps cut by the system's own limits (the `dh/h` control
    /// and the transient film's oil count), retried shorter.
    pub bdf_limited: usize,
    /// Corrector iterations that failed, each retried with a shorter step:
    /// a diverging corrector or a right-hand side that failed (a film or
    /// coupling that did not converge at the corrector's iterate).
    pub bdf_newton_failures: usize,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: usize,
    /// Right-hand sides that failed (a film or coupling that did not
    /// converge at the integrator's iterate), each retried with a shorter
    /// step.
    pub failed_evaluations: usize,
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
    /// Evaluations whose film and deformation were solved as one system
    /// (the nested Newton coupling failed there, or the case asks for the
    /// combined system).
    pub coupling_combined: usize,
    /// Newton iterations of the combined system.
    pub combined_iterations: usize,
    /// Output rows whose coupling failed at the accepted step's elastic
    /// rate and were solved as a step of their own from that step's start.
    pub rows_as_steps: usize,
    /// Accepted integrator points whose film is the corrector's last
    /// evaluation (within the gap's resolution) rather than one of their
    /// own.
    pub accepted_as_evaluated: usize,
}

impl CycleCounters {
    /// The integrator's counts: steps, rejected, limited, corrector failures.
    pub(crate) fn bdf_counts(&self) -> [usize; 4] {
        [self.bdf_steps, self.bdf_rejected, self.bdf_limited, self.bdf_newton_failures]
    }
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

/// One side's oil and energy balance over the last cycle (MODEL.md
/// Section 4): independent computations of the same physics, which must
/// agree to the discretisation's accuracy.
///
/// * Mass: the oil that came in through the film's edges (the starved
///   inlet's supply included) less what went out, against the change of the
///   oil the film holds, counted node by node.
/// * Energy: the friction power of the liner's traction plus the power of
///   the squeeze (rigid and elastic), against the viscous dissipation of
///   the velocity profile (its Couette part at the nodes, its
///   pressure-driven part over the film scheme's faces).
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
        /// The run's work counters up to the failure.
        counters: CycleCounters,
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
        /// The run's work counters up to the stall.
        counters: CycleCounters,
    },
    /// The skirt struck the liner more often in one cycle than any
    /// film-damped piston does ([`CycleOptions::max_impacts_per_cycle`]):
    /// nothing damps its lateral motion (the model has no structural
    /// damping), so it rattles on its asperities without end, never becomes
    /// periodic, and the integrator must follow each bounce. Its friction
    /// would then hinge on the integrator's tolerance, not on the design.
    #[error(
        "cycle {cycle}, crank angle {ca_deg:.1} deg: the skirt struck the liner {} times in this cycle (thrust {}, \
         anti-thrust {}; solver.max_impacts_per_cycle = {limit}): too little damps the piston's lateral motion (no \
         oil film on the liner, or one too thin to squeeze), so it rattles on its asperity contact, and a rattle's \
         friction depends on the integrator's tolerance, not on the design (the model has no structural damping; \
         only the oil film damps the piston); give the liner more oil (oil.film_um), or raise \
         solver.max_impacts_per_cycle to follow the rattle anyway (a loose skirt on a thin oil film can strike \
         this often in its first cycle: raise the limit to see whether it settles)",
        impacts[0] + impacts[1],
        impacts[0],
        impacts[1]
    )]
    Rattling {
        /// Cycle, 1-based.
        cycle: usize,
        /// Crank angle of the impact that exceeded the limit, degrees.
        ca_deg: f64,
        /// Impacts so far in this cycle, per side (thrust, anti-thrust).
        impacts: [usize; 2],
        /// The limit it exceeded.
        limit: usize,
        /// The output rows of the failing cycle up to the stop.
        partial_rows: Vec<CycleRow>,
        /// The run's work counters up to the stop.
        counters: CycleCounters,
    },
    /// More right-hand sides failed in one cycle than a run that is going on
    /// needs ([`CycleOptions::max_failed_evaluations_per_cycle`]): each
    /// failure (a film or coupling that did not converge at the
    /// integrator's iterate) is retried with a shorter step and costs the
    /// coupling's whole iteration budget, so a run that fails at every step
    /// creeps for minutes before it meets the step budget.
    #[error(
        "cycle {cycle}, crank angle {ca_deg:.2} deg: {failures} evaluations of the film and the deformation failed \
         to converge in this cycle (each retried with a shorter step; at most {limit} allowed); the last, at a trial \
         step to {last_ca_deg:.2} deg: {last_failure}. The film cannot be solved here at this grid and step (a film \
         starved in contact, most likely): try more oil (oil.film_um) or a finer film grid (film.axial_nodes, \
         film.circumferential_nodes)"
    )]
    Unconverging {
        /// Cycle, 1-based.
        cycle: usize,
        /// Crank angle at the stop, degrees.
        ca_deg: f64,
        /// Failed evaluations in this cycle.
        failures: usize,
        /// The limit they exceeded.
        limit: usize,
        /// Crank angle of the last failure, degrees.
        last_ca_deg: f64,
        /// The last failure's message, with its chain of causes.
        last_failure: String,
        /// Whether the last failure was the deformation coupling's (which a
        /// finer film grid mends, [`Self::is_coupling_failure`]).
        coupling: bool,
        /// The output rows of the failing cycle up to the stop.
        partial_rows: Vec<CycleRow>,
        /// The run's work counters up to the stop.
        counters: CycleCounters,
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
            | CycleError::Rattling { .. }
            | CycleError::Unconverging { .. }
            | CycleError::Cancelled { .. } => None,
        }
    }

    /// Whether the run failed in the deformation coupling (which a finer film
    /// grid mends, [`crate::cycle::run_refining`]): at one step, or at too
    /// many in a cycle.
    pub fn is_coupling_failure(&self) -> bool {
        matches!(
            self,
            CycleError::Integrator { source: BdfError::Rhs { source: DynamicsError::Coupling { .. }, .. }, .. }
                | CycleError::Unconverging { coupling: true, .. }
        )
    }

    /// The run's work counters up to a failure of the integration (none for
    /// bad input, a negative work or a cancelled run).
    pub fn counters(&self) -> Option<&CycleCounters> {
        match self {
            CycleError::Integrator { counters, .. }
            | CycleError::Stalled { counters, .. }
            | CycleError::Rattling { counters, .. }
            | CycleError::Unconverging { counters, .. } => Some(counters),
            CycleError::Input(_) | CycleError::NegativeWork { .. } | CycleError::Cancelled { .. } => None,
        }
    }

    /// The cycle a failure happened in and the output rows it had computed.
    pub fn partial_rows(&self) -> Option<(usize, &[CycleRow])> {
        match self {
            CycleError::Integrator { cycle, partial_rows, .. }
            | CycleError::Stalled { cycle, partial_rows, .. }
            | CycleError::Rattling { cycle, partial_rows, .. }
            | CycleError::Unconverging { cycle, partial_rows, .. } => Some((*cycle, partial_rows)),
            CycleError::Input(_) | CycleError::NegativeWork { .. } | CycleError::Cancelled { .. } => None,
        }
    }
}

impl CycleSummary {
    /// The cycle's figures from its rows: the works (the last row's
    /// integrals) by kind and side, FMEP over the displaced volume, the mean
    /// friction power over the cycle's length `t_cycle` (s), and the
    /// smallest gap, peak contact and peak film pressure with their crank
    /// angles.
    pub(crate) fn add_cycle_figures(&mut self, rows: &[CycleRow], case: &EngineCase, t_cycle: f64) {
        let last = rows.last().copied().unwrap_or_default();
        let sides = last.sides;
        self.friction_work_hydro = sides[0].work_hydro + sides[1].work_hydro;
        self.friction_work_contact = sides[0].work_contact + sides[1].work_contact;
        self.friction_work = self.friction_work_hydro + self.friction_work_contact;
        self.friction_work_thrust = sides[0].work_hydro + sides[0].work_contact;
        self.friction_work_antithrust = sides[1].work_hydro + sides[1].work_contact;
        let displaced = 0.25 * std::f64::consts::PI * case.bore * case.bore * case.crank.stroke_m();
        self.fmep = self.friction_work / displaced;
        self.mean_friction_power = self.friction_work / t_cycle;
        self.min_gap = f64::INFINITY;
        for r in rows {
            for s in &r.sides {
                if s.min_gap < self.min_gap {
                    self.min_gap = s.min_gap;
                    self.min_gap_ca_deg = r.ca_deg;
                }
                self.peak_contact_pressure = self.peak_contact_pressure.max(s.peak_contact_pressure);
                if s.peak_film_pressure > self.peak_film_pressure {
                    self.peak_film_pressure = s.peak_film_pressure;
                    self.peak_film_pressure_ca_deg = r.ca_deg;
                }
            }
        }
    }
}
