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
//!    contact pressure; the skirt's compliance adds `dh = C p_total`;
//! 5. the resultants load the equations of motion ([`crate::piston`]), which
//!    give `e''`; the friction powers `F_f U` drive the work states.
//!
//! # The deformation coupling
//!
//! On a compliant skirt each evaluation solves `dh = C p_total(h0 + dh)` on
//! each side by Newton's method (thesis Ch. 5's combined system): the
//! Jacobian `I - C (dp/dh + dp_c/dh)` comes from the converged film's own
//! linearisation and the contact law's slope, is kept across iterations and
//! evaluations while the residual falls fast (the reuse policy,
//! `coupling::JacobianReuse`), and the step is globalised by backtracking, a
//! Levenberg shift where backtracking stalls, acceptance of a stall within
//! ten times the tolerance (the film's discrete jumps), and a limiter that
//! closes no gap by more than half. The relaxed fixed-point iteration with
//! Aitken's rule ([`Coupling::FixedPoint`]) is the legacy method; it diverges
//! where the skirt presses on the liner. A run whose coupling fails anyway
//! can be retried on a finer film grid ([`run_refining`]).
//!
//! # Where things are
//!
//! - [`crate::case`]: what defines a run and its validated [`Engine`];
//! - this module: [`run`] (the cycles until periodic) and [`run_refining`];
//! - `ode`: the right-hand side (`SkirtOde::evaluate`: viscosity, thermal
//!   gap, film, contact, coupling, resultants) and the step controls;
//! - `side`: the state each skirt side carries through a run;
//! - `result`: rows, snapshots, summary, counters and [`CycleError`];
//! - `crate::coupling`: the Newton coupling's linear algebra and policy.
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

use crate::bdf::{AbsTol, Bdf, BdfError, BdfOptions, BdfStats};
use crate::case::refined_film_nodes;
use crate::piston::PistonInertia;
use crate::DynamicsError;

pub(crate) mod contact;
pub(crate) mod ode;
mod result;
pub(crate) mod side;

pub use result::{CycleCounters, CycleError, CycleResult, CycleRow, CycleSummary, FilmBalance, SideRow, Snapshot};

use ode::{side_rows, SkirtOde, NSTATE};

pub use crate::case::{
    ComplianceSource, CondensedCompliance, ContactSettings, Coupling, Engine, EngineCase, FilmSettings, FilmStorage,
    MachiningWaviness, NewtonSystem, Texture, Thermal, Viscosity,
};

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
    /// Impacts of the skirt on the liner (both sides) allowed in one cycle
    /// before the run stops as [`CycleError::Rattling`]
    /// ([`MAX_IMPACTS_PER_CYCLE`]).
    pub max_impacts_per_cycle: usize,
    /// Failed right-hand sides allowed in one cycle before the run stops as
    /// [`CycleError::Unconverging`] ([`MAX_FAILED_EVALUATIONS_PER_CYCLE`]).
    pub max_failed_evaluations_per_cycle: usize,
    /// When the deformation coupling fails, run the case once more on a film
    /// grid 1.5 times as fine each way ([`run_refining`]).
    pub refine_on_failure: bool,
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
            max_impacts_per_cycle: MAX_IMPACTS_PER_CYCLE,
            max_failed_evaluations_per_cycle: MAX_FAILED_EVALUATIONS_PER_CYCLE,
            refine_on_failure: false,
        }
    }
}

impl CycleOptions {
    /// Checks the settings [`run`] cannot take: an output step that does not
    /// divide the 720-deg cycle, a `dh/h` limit that is not positive, a zero
    /// step budget.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let step = self.output_step_deg;
        if !(step > 0.0 && (720.0 / step - (720.0 / step).round()).abs() < 1e-9) {
            return Err(DynamicsError::invalid("solver.output_step_deg", format!("{step}; must divide 720")));
        }
        if !(self.max_dh_over_h > 0.0) {
            return Err(DynamicsError::invalid(
                "solver.max_dh_over_h",
                format!("{}; must be positive", self.max_dh_over_h),
            ));
        }
        if self.max_steps_per_degree == 0 {
            return Err(DynamicsError::invalid("max_steps_per_degree", "0; must be at least 1"));
        }
        if self.max_failed_evaluations_per_cycle == 0 {
            return Err(DynamicsError::invalid("max_failed_evaluations_per_cycle", "0; must be at least 1"));
        }
        if self.max_impacts_per_cycle == 0 {
            return Err(DynamicsError::invalid("solver.max_impacts_per_cycle", "0; must be at least 1"));
        }
        Ok(())
    }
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
    /// Asked after each output row, after `progress`, and after each
    /// integrator step (a degree can take minutes where the steps are
    /// short): false stops the run there with [`CycleError::Cancelled`] (a
    /// caller that saw Ctrl-C; the driver itself never looks at signals).
    fn keep_going(&mut self) -> bool {
        true
    }
}

/// An observer that ignores everything.
pub struct Silent;
impl CycleObserver for Silent {}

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
/// within seconds. Where every step is a failed coupling retried shorter
/// (robustness design 24: a starved film in contact) a step costs a hundred
/// times more and the stop takes minutes. A count, not a time, so the
/// outcome never depends on the machine's load.
pub const MAX_STEPS_PER_DEGREE: usize = 2000;

/// Impacts of the skirt on the liner (both sides together) allowed in one
/// cycle before the run stops as [`CycleError::Rattling`], by default.
///
/// An impact is an accepted integrator step at which a side comes within the
/// asperities' reach after a step with none of its nodes there. A piston
/// damped by its squeeze film slaps a few times a cycle, in bursts after the
/// dead centres: measured 0 on the shipped case, 5 on the thesis engine at
/// 50 um oil film, 6 at 150 um clearance, and at most 16 on the robustness
/// grid's loosest skirts (design 3, 148 um: 11 thrust-side touch-downs
/// between 369 and 407 deg, the skirt's waviness crests engaging and letting
/// go as it slaps through its film). A dry liner (`oil.film_um = 0`) has
/// nothing damping the piston's lateral motion: it bounces on its
/// asperities every 5-15 deg all cycle long, about 100 impacts a cycle (on
/// 20 x 10 and on 10 x 5), and with the contact's friction feeding the
/// rattle its bounces grow until the integrator needs steps of 1e-4 deg (the
/// stop on the step budget, [`MAX_STEPS_PER_DEGREE`], then took 23
/// minutes). Such a rattle's friction is the integrator's, not the design's:
/// over the first cycle on 10 x 5, 386 J at `rtol` 1e-4 and 261 J at 1e-5.
/// 48 is three times the most the settled runs measured here need, and
/// stops a dry liner within its first cycle. It also stops robustness
/// design 36 (140 um clearance on an 8.8 um oil film: 49 impacts by 652 deg
/// of its first cycle), which ran at stop 23. With the limit raised it
/// does not settle: 48 impacts in its fourth cycle, the cycles differing
/// by 330-380 um, 91 % of its friction work contact, its thrust film's
/// energy balance 3.9e-2 off (docs/performance.md, stop 27). Nor does
/// design 31 (2.9 um oil film): 89 impacts in its fourth cycle, the cycles
/// differing by 215-239 um, 97 % of its friction work contact (stop 28).
/// A count, not a time, so the outcome never depends on the machine's
/// load.
pub const MAX_IMPACTS_PER_CYCLE: usize = 48;

/// Failed right-hand sides allowed in one cycle before the run stops as
/// [`CycleError::Unconverging`], by default.
///
/// A failed evaluation (the film or the coupling not converging at the
/// integrator's iterate) is retried with a shorter step, and the integrator
/// gives up only after ten failures in a row on one step, so a run that
/// fails at nearly every step could otherwise take nine failures a step for
/// the whole step budget ([`MAX_STEPS_PER_DEGREE`]), each costing the
/// coupling's full iteration budget (about half a second on 20 x 10):
/// robustness design 24 before the combined system's polish failed 470
/// times in its first 31 deg and took 233 s to stall. The robustness grid's
/// 24 runs measured at stop 25 (ids 0-23, all converging) had at most 188
/// corrector failures over a whole run of three cycles (each failed
/// evaluation is one); 300 a cycle stops a run that keeps failing within a
/// few minutes at worst without touching any of them. A count, not a time.
pub const MAX_FAILED_EVALUATIONS_PER_CYCLE: usize = 300;

/// Runs cycles from a centred piston until periodic and reports the last.
pub fn run(
    engine: &Engine,
    options: &CycleOptions,
    observer: &mut dyn CycleObserver,
) -> Result<CycleResult, CycleError> {
    let case = engine.case();
    options.validate()?;
    let step = options.output_step_deg;
    let mut ode = SkirtOde::new(engine, options.max_dh_over_h, options.atol_eccentricity)?;
    let omega = case.omega;
    let t_cycle = 4.0 * std::f64::consts::PI / omega;
    let bdf_options = integrator_options(options, omega);
    // An integrator failure, with the rows of the failing cycle computed so
    // far (taken from `rows`), so that nothing computed is lost.
    let fail =
        |cycle: usize, t: f64, source: BdfError<DynamicsError>, rows: &mut Vec<CycleRow>, counters: CycleCounters| {
            CycleError::Integrator {
                cycle,
                ca_deg: (omega * t).to_degrees().rem_euclid(720.0),
                source,
                partial_rows: std::mem::take(rows),
                counters,
            }
        };
    let mut bdf = Bdf::new(NSTATE, bdf_options)
        .map_err(|e| fail(0, 0.0, e.cast(), &mut Vec::new(), counters_so_far(&ode, BdfStats::default(), [0; 4])))?;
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
    // The integrator's counts of the cycles done (its stats restart each cycle).
    let mut done = [0usize; 4];
    // Whether each side was within the asperities' reach at the last
    // accepted step (set from the start's evaluation in cycle 1).
    let mut touching = [false; 2];
    for cycle in 1..=options.max_cycles {
        // Each cycle starts its works and balances at zero.
        y0[4..].iter_mut().for_each(|w| *w = 0.0);
        bdf.init(t0, &y0)
            .map_err(|e| fail(cycle, t0, e.cast(), &mut Vec::new(), counters_so_far(&ode, bdf.stats(), done)))?;
        ode.accept(t0, &y0).map_err(|e| {
            fail(
                cycle,
                t0,
                BdfError::Rhs { t: t0, source: e },
                &mut Vec::new(),
                counters_so_far(&ode, bdf.stats(), done),
            )
        })?;
        ode.restart_balances();
        if cycle == 1 {
            touching = ode.last.map(|side| side.fx_contact != 0.0);
        }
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
        // Impacts of each side in this cycle; `touching` carries over from
        // the step before (across cycles too).
        let mut impacts = [0usize; 2];
        let failed_before = ode.counters.failed_evaluations;
        loop {
            // The integrator's new point is accepted (the transient film
            // steps from it next); the rows inside the step it ended are
            // then written from the point before it.
            if ode.accepted.is_some_and(|a| bdf.t() > a.t) {
                let (t_new, y_new) = (bdf.t(), bdf.y().to_vec());
                ode.accept(t_new, &y_new).map_err(|e| {
                    let c = counters_so_far(&ode, bdf.stats(), done);
                    fail(cycle, t_new, BdfError::Rhs { t: t_new, source: e }, &mut rows, c)
                })?;
                for (si, side) in ode.last.iter().enumerate() {
                    let now = side.fx_contact != 0.0;
                    if now && !touching[si] {
                        impacts[si] += 1;
                    }
                    touching[si] = now;
                }
                if impacts[0] + impacts[1] > options.max_impacts_per_cycle {
                    return Err(CycleError::Rattling {
                        cycle,
                        ca_deg: (omega * t_new).to_degrees().rem_euclid(720.0),
                        impacts,
                        limit: options.max_impacts_per_cycle,
                        partial_rows: rows,
                        counters: counters_so_far(&ode, bdf.stats(), done),
                    });
                }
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
                    bdf.interpolate(t_out, &mut y).map_err(|e| {
                        fail(cycle, t_out, e.cast(), &mut rows, counters_so_far(&ode, bdf.stats(), done))
                    })?;
                }
                ode.evaluate_row(t_out, &y, &mut dydt).map_err(|e| {
                    let c = counters_so_far(&ode, bdf.stats(), done);
                    fail(cycle, t_out, BdfError::Rhs { t: t_out, source: e }, &mut rows, c)
                })?;
                let kin = case.crank.state(omega * t_out, omega).map_err(|e| CycleError::Input(e.into()))?;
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
                        cycle_snaps.extend(ode.sides.iter().map(|side| side.snapshot(ca)));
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
                return Err(CycleError::Stalled {
                    cycle,
                    ca_deg,
                    steps: steps_since_row,
                    step_deg: (omega * bdf.step_size()).to_degrees(),
                    residual: ode.last_residual,
                    partial_rows: rows,
                    counters: counters_so_far(&ode, bdf.stats(), done),
                });
            }
            bdf.step(&mut ode)
                .map_err(|e| fail(cycle, bdf.t(), e, &mut rows, counters_so_far(&ode, bdf.stats(), done)))?;
            let failures = ode.counters.failed_evaluations - failed_before;
            if failures > options.max_failed_evaluations_per_cycle {
                let last = ode.last_failure.take().unwrap_or_default();
                return Err(CycleError::Unconverging {
                    cycle,
                    ca_deg: (omega * bdf.t()).to_degrees().rem_euclid(720.0),
                    failures,
                    limit: options.max_failed_evaluations_per_cycle,
                    last_ca_deg: (omega * last.t).to_degrees().rem_euclid(720.0),
                    last_failure: last.text,
                    coupling: last.coupling,
                    partial_rows: rows,
                    counters: counters_so_far(&ode, bdf.stats(), done),
                });
            }
            steps_since_row += 1;
            if !observer.keep_going() {
                return Err(CycleError::Cancelled { cycle, ca_deg: k_out.saturating_sub(1) as f64 * step });
            }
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
        done = counters_so_far(&ode, bdf.stats(), done).bdf_counts();
        bdf.reset_stats();
        t0 = t_end;
        result_rows = rows;
        snapshots = cycle_snaps;
        summary.max_dh_over_h = max_dh;
        summary.max_dh_over_h_ca_deg = max_dh_ca;
        summary.slap_energy = slap;
        summary.impacts = impacts;
        summary.cycles_to_periodic = cycle;
        summary.last_cycle_change = change;
        if change <= options.periodic_tolerance {
            summary.periodic = true;
            break;
        }
    }
    summary.add_cycle_figures(&result_rows, case, t_cycle);
    summary.balances = [ode.sides[0].balance.balance(), ode.sides[1].balance.balance()];
    check_works(&result_rows.last().copied().unwrap_or_default().sides, options.atol_work)?;
    let counters = counters_so_far(&ode, BdfStats::default(), done);
    Ok(CycleResult { rows: result_rows, summary, snapshots, counters, cycle_changes: changes })
}

/// The run's counters so far: the system's, the films' warm-start
/// failures, and the integrator's of the cycles done (`done`, as
/// [`CycleCounters::bdf_counts`]) plus the current cycle's `stats`.
fn counters_so_far(ode: &SkirtOde<'_>, stats: BdfStats, done: [usize; 4]) -> CycleCounters {
    let mut c = ode.counters;
    c.warm_start_failures = ode.sides.iter().map(|s| s.solver.counters().warm_start_failures).sum();
    c.bdf_steps = done[0] + stats.steps;
    c.bdf_rejected = done[1] + stats.rejected_steps;
    c.bdf_limited = done[2] + stats.limited_steps;
    c.bdf_newton_failures = done[3] + stats.newton_failures;
    c
}

/// The integrator's options for `options` at crank speed `omega` (rad/s):
/// the eccentricities' absolute tolerance, the same per unit time for
/// their rates, the works' own, and the largest step in time.
fn integrator_options(options: &CycleOptions, omega: f64) -> BdfOptions {
    let atol_rate = options.atol_eccentricity * omega;
    BdfOptions {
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
    }
}
/// Friction takes energy out of the piston: a negative friction work is a
/// defect of the physics or of the numerics, never a result.
fn check_works(sides: &[SideRow; 2], atol_work: f64) -> Result<(), CycleError> {
    let works = [
        ("thrust side, hydrodynamic", sides[0].work_hydro),
        ("thrust side, contact", sides[0].work_contact),
        ("anti-thrust side, hydrodynamic", sides[1].work_hydro),
        ("anti-thrust side, contact", sides[1].work_contact),
    ];
    for (part, work) in works {
        if work < -atol_work {
            return Err(CycleError::NegativeWork { part, work });
        }
    }
    Ok(())
}

/// What [`run_refining`] gives back: the outcome of the attempt that ran
/// last, its engine, and after a retry the first attempt's grid and failure.
#[derive(Debug)]
pub struct CycleRun {
    /// The engine of the attempt that gave `result` (the refined one after a
    /// retry).
    pub engine: Engine,
    /// Its outcome.
    pub result: Result<CycleResult, CycleError>,
    /// The film grid `result` belongs to (axial, circumferential nodes):
    /// `engine`'s, or, when the retry's finer engine could not be built, the
    /// finer grid it was refused for (`engine` is then the first one).
    pub film_nodes: [usize; 2],
    /// After a retry: the first attempt.
    pub first_attempt: Option<FirstAttempt>,
}

/// The first attempt of a run retried on a finer film grid.
#[derive(Debug)]
pub struct FirstAttempt {
    /// Its film grid: axial, circumferential nodes.
    pub film_nodes: [usize; 2],
    /// Its failure, in the deformation coupling.
    pub error: CycleError,
}

/// Runs `engine` ([`run`]) and, when the run fails in the deformation
/// coupling and [`CycleOptions::refine_on_failure`] is on, runs it once more
/// on a film grid 1.5 times as fine each way ([`Engine::refined`]): a coarse
/// grid's rupture boundary can keep switching nodes with every coupling
/// iterate, and the finer grid converges (docs/grid-study.md). The retry is
/// recorded in [`CycleRun::first_attempt`], never hidden. A finer grid that
/// cannot be built (a dense compliance beyond its size) is the retry's
/// failure.
pub fn run_refining(engine: Engine, options: &CycleOptions, observer: &mut dyn CycleObserver) -> CycleRun {
    let result = run(&engine, options, observer);
    let film_nodes = engine_film_nodes(&engine);
    let mut attempt = CycleRun { engine, result, film_nodes, first_attempt: None };
    while options.refine_on_failure && attempt.first_attempt.is_none() {
        let error = match attempt.result {
            Err(e) if e.is_coupling_failure() => e,
            result => return CycleRun { result, ..attempt },
        };
        let first = FirstAttempt { film_nodes: attempt.film_nodes, error };
        attempt = match attempt.engine.refined() {
            Ok(finer) => {
                let result = run(&finer, options, observer);
                let film_nodes = engine_film_nodes(&finer);
                CycleRun { engine: finer, result, film_nodes, first_attempt: Some(first) }
            }
            Err(e) => CycleRun {
                film_nodes: refined_film_nodes(first.film_nodes),
                engine: attempt.engine,
                result: Err(e.into()),
                first_attempt: Some(first),
            },
        };
    }
    attempt
}

/// The film grid of `engine`: axial, circumferential nodes.
fn engine_film_nodes(engine: &Engine) -> [usize; 2] {
    let film = engine.case().film;
    [film.axial_nodes, film.circumferential_nodes]
}
