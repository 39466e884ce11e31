//! The cycle driver on a coarse Waukesha-like engine (rigid skirt, JFO
//! cavitation): VALIDATION.md "Piston dynamics" checks that do not need a
//! fine grid.

use pfric_dynamics::cycle::{CycleError, CycleOptions, CycleResult, Engine, EngineCase, Silent};
use pfric_dynamics::kinematics::omega_from_rpm;

/// Runs `case` (built into its validated [`Engine`]).
fn run(
    case: &EngineCase,
    options: &CycleOptions,
    observer: &mut dyn pfric_dynamics::cycle::CycleObserver,
) -> Result<CycleResult, CycleError> {
    let engine = Engine::new(case.clone()).expect("the reference engine builds");
    pfric_dynamics::cycle::run(&engine, options, observer)
}

fn case() -> EngineCase {
    pfric_dynamics::reference::waukesha_like()
}

fn result() -> &'static CycleResult {
    use std::sync::OnceLock;
    static R: OnceLock<CycleResult> = OnceLock::new();
    R.get_or_init(|| run(&case(), &CycleOptions { max_cycles: 6, ..Default::default() }, &mut Silent).unwrap())
}

/// Cycles repeat: the change of e_t, e_b between the last two cycles is
/// below the 0.5 um tolerance, reached within six cycles from a centred start.
#[test]
fn reaches_a_periodic_cycle() {
    let r = result();
    assert!(r.summary.periodic, "changes {:?}", r.cycle_changes);
    assert!(r.summary.last_cycle_change <= 0.5e-6);
    assert_eq!(r.rows.len(), 721);
    assert_eq!(r.rows[0].ca_deg, 0.0);
    assert_eq!(r.rows[720].ca_deg, 720.0);
}

/// VALIDATION "Energy": the friction work integrated by the BDF (as
/// quadrature states under its error control) equals an independent
/// composite-Simpson integral of the friction-power column sampled every
/// degree, within 1 % (the power has kinks where the film ruptures, which
/// limit Simpson's accuracy on a 1-degree grid).
#[test]
fn friction_work_matches_the_integrated_power() {
    let r = result();
    let dt = 1f64.to_radians() / omega_from_rpm(1800.0);
    for side in 0..2 {
        let p: Vec<f64> = r.rows.iter().map(|row| row.sides[side].friction_power).collect();
        let mut simpson = p[0] + p[720];
        for (k, v) in p.iter().enumerate().take(720).skip(1) {
            simpson += if k % 2 == 1 { 4.0 * v } else { 2.0 * v };
        }
        simpson *= dt / 3.0;
        let last = r.rows[720].sides[side];
        let w = last.work_hydro + last.work_contact;
        assert!(w > 0.0 && simpson > 0.0, "side {side}: {w} {simpson}");
        assert!(((w - simpson) / w).abs() < 0.01, "side {side}: BDF work {w} J, Simpson {simpson} J");
    }
    let s = r.summary;
    assert!((s.friction_work - (s.friction_work_thrust + s.friction_work_antithrust)).abs() < 1e-12 * s.friction_work);
    assert!((s.friction_work - (s.friction_work_hydro + s.friction_work_contact)).abs() < 1e-12 * s.friction_work);
}

/// VALIDATION "Energy": the lateral force balance holds to round-off at
/// every output row (1e-9 of the largest lateral film force).
#[test]
fn lateral_force_balance_holds_at_every_row() {
    let r = result();
    let scale = r
        .rows
        .iter()
        .flat_map(|row| row.sides.iter().map(|s| (s.hydro_force + s.contact_force).abs()))
        .fold(0.0f64, f64::max);
    assert!(scale > 100.0, "the skirt must carry load: {scale}");
    for row in &r.rows {
        assert!(row.balance_residual.abs() <= 1e-9 * scale, "ca {}: residual {}", row.ca_deg, row.balance_residual);
    }
}

/// The rod pushes the piston to the thrust side during expansion: the
/// thrust side carries more lateral load than the anti-thrust side there,
/// and the anti-thrust side more during compression (ca 180..360).
#[test]
fn thrust_side_carries_the_expansion_load() {
    let r = result();
    let load = |range: std::ops::Range<usize>, side: usize| -> f64 {
        r.rows[range].iter().map(|row| (row.sides[side].hydro_force + row.sides[side].contact_force).abs()).sum()
    };
    assert!(load(370..450, 0) > 2.0 * load(370..450, 1), "expansion: {} vs {}", load(370..450, 0), load(370..450, 1));
    assert!(load(200..340, 1) > load(200..340, 0), "compression: {} vs {}", load(200..340, 1), load(200..340, 0));
}

/// Same input, same output.
#[test]
fn runs_are_deterministic() {
    let again = run(&case(), &CycleOptions { max_cycles: 6, ..Default::default() }, &mut Silent).unwrap();
    let r = result();
    assert_eq!(again.summary.friction_work, r.summary.friction_work);
    assert_eq!(again.rows[400].e_t, r.rows[400].e_t);
}

// ------------------------------------------------------------ compliant skirt

use pfric_dynamics::compliance::SkirtShell;
use pfric_dynamics::cycle::{ComplianceSource, Coupling, FilmStorage};

/// The reference engine with the built-in shell compliance (5 mm aluminium
/// wall) on both sides and the given coupling.
fn compliant(coupling: Coupling) -> EngineCase {
    let mut c = case();
    c.compliance = ComplianceSource::Shell(SkirtShell::aluminium(c.skirt.radius, 5e-3));
    c.coupling = coupling;
    c
}

/// The same with the transient film and the elastic squeeze.
fn squeezing(coupling: Coupling) -> EngineCase {
    let mut c = compliant(coupling);
    c.film.storage = FilmStorage::Transient;
    c.elastic_squeeze = true;
    c
}

/// The transient film with the quasi-static deformation (no elastic squeeze).
fn quasi_static(coupling: Coupling) -> EngineCase {
    EngineCase { elastic_squeeze: false, ..squeezing(coupling) }
}

const NEWTON: Coupling = Coupling::Newton {
    tolerance: 1e-8,
    max_iterations: 200,
    system: pfric_dynamics::cycle::NewtonSystem::NestedThenCombined,
};
const FIXED_POINT: Coupling = Coupling::FixedPoint { relaxation: 0.5, tolerance: 1e-8, max_iterations: 200 };

/// A coupling that fails at the integrator's iterates (here a fixed-point
/// iteration allowed only 3 sweeps, far too few to meet 1e-8 m) makes every
/// failed step retry shorter; once a cycle has more failed evaluations than
/// its budget the run stops as `Unconverging` (checked after each accepted
/// step, so it names the step's end; the last failure was at a trial step
/// from there), with the count, the last failure's crank angle and message, the rows so far, the failures among
/// the counters, and the retry on a finer grid offered (a coupling failure).
#[test]
fn a_run_whose_evaluations_keep_failing_stops_on_its_budget() {
    let starved = compliant(Coupling::FixedPoint { relaxation: 0.5, tolerance: 1e-8, max_iterations: 3 });
    let options = CycleOptions { max_cycles: 1, max_failed_evaluations_per_cycle: 5, ..Default::default() };
    match run(&starved, &options, &mut Silent) {
        Err(e @ CycleError::Unconverging { .. }) => {
            assert!(e.is_coupling_failure());
            let text = e.to_string();
            assert!(text.contains("6 evaluations") && text.contains("fixed-point"), "{text}");
            assert!(text.contains("oil.film_um") && text.contains("film.axial_nodes"), "{text}");
            let counters = *e.counters().expect("counters");
            let CycleError::Unconverging { cycle, failures, last_ca_deg, ca_deg, .. } = e else { unreachable!() };
            assert_eq!((cycle, failures, counters.failed_evaluations), (1, 6, 6));
            // The failure was at a trial step from the accepted point the
            // run stopped at, at most one largest step (2 deg) ahead.
            assert!(ca_deg <= last_ca_deg && last_ca_deg <= ca_deg + 2.0, "failure at {last_ca_deg}, stop at {ca_deg}");
        }
        Ok(r) => panic!("expected the failures to stop the run; it ran ({} failed)", r.counters.failed_evaluations),
        Err(e) => panic!("expected the failures to stop the run, got: {e}"),
    }
    let zero = CycleOptions { max_failed_evaluations_per_cycle: 0, ..options };
    assert!(run(&starved, &zero, &mut Silent).unwrap_err().to_string().contains("max_failed_evaluations_per_cycle"));
}

/// A dry liner (no oil on it) has nothing to damp the piston's lateral
/// motion: the skirt bounces on its asperities, and the run stops as
/// `Rattling` once the impacts of one cycle exceed the limit, in cycle 1,
/// with the rows computed so far and the count per side. The impacts are
/// counted at the integrator's accepted steps and the rows are interpolated
/// between them; where the steps are much shorter than the 1-deg rows, as in
/// this rattle (measured), each side has at least as many impacts as the
/// touch-downs its rows show. The damped reference engine runs under the
/// same limit (with no impact at all).
#[test]
fn a_dry_liner_stops_on_its_impacts_and_a_damped_piston_runs() {
    let touchdowns = |rows: &[pfric_dynamics::cycle::CycleRow], side: usize| {
        rows.windows(2)
            .filter(|w| w[0].sides[side].contact_force == 0.0 && w[1].sides[side].contact_force != 0.0)
            .count()
    };
    let r = result();
    assert_eq!(r.summary.impacts, [0, 0]);
    let limit = CycleOptions::default().max_impacts_per_cycle;

    // The compliant skirt with the transient film, which keeps the liner
    // dry (the quasi-steady one expels oil it does not hold wherever the gap
    // closes), and the shipped case's 10 um waviness: on the reference
    // engine's smooth skirt the asperity contact is so stiff that its first
    // bounce already stops on the step budget (at 15 deg, within a second).
    let mut dry = squeezing(NEWTON);
    dry.film.oil_film = Some(0.0);
    dry.texture.waviness = Some(pfric_dynamics::cycle::MachiningWaviness {
        profile: pfric_reynolds::waviness::WaveProfile::Sawtooth,
        amplitude: 10e-6,
        wavelength: 0.25e-3,
    });
    (dry.film.axial_nodes, dry.film.circumferential_nodes) = (8, 4);
    match run(&dry, &CycleOptions { max_cycles: 1, ..Default::default() }, &mut Silent) {
        Err(e @ CycleError::Rattling { .. }) => {
            let text = e.to_string();
            assert!(text.contains("oil.film_um") && text.contains("solver.max_impacts_per_cycle"), "{text}");
            let CycleError::Rattling { cycle, ca_deg, impacts, partial_rows, .. } = e else { unreachable!() };
            assert_eq!((cycle, impacts[0] + impacts[1]), (1, limit + 1), "{impacts:?}");
            let last = partial_rows.last().expect("rows before the stop").ca_deg;
            assert!(ca_deg >= last && ca_deg < last + 1.0, "stopped at {ca_deg} after the row at {last}");
            let seen = [touchdowns(&partial_rows, 0), touchdowns(&partial_rows, 1)];
            assert!(seen[0] + seen[1] > 0 && seen[0] <= impacts[0] && seen[1] <= impacts[1], "{seen:?} {impacts:?}");
        }
        Ok(r) => panic!("expected the rattle to stop the run; it ran with impacts {:?}", r.summary.impacts),
        Err(e) => panic!("expected the rattle to stop the run, got: {e}"),
    }
    let zero = CycleOptions { max_impacts_per_cycle: 0, ..Default::default() };
    assert!(run(&dry, &zero, &mut Silent).unwrap_err().to_string().contains("max_impacts_per_cycle"));
}

/// Both couplings solve the same equations (the quasi-static deformation,
/// which is all the fixed-point iteration can carry), `dh = C p_total(h0 +
/// dh)` to 0.01 um at every evaluation, so their cycles agree to what that
/// tolerance and the integrator's rtol = 1e-4 allow: friction work within
/// 0.2 % (measured: 0.11 %) and the eccentricities within 0.2 um all cycle
/// long (measured: 0.07 um; the compliance moves them by tens of um against
/// the rigid skirt, which the test checks too, so the agreement means
/// something). Newton needs fewer film solves for it (measured: 3.6x fewer).
#[test]
fn newton_and_fixed_point_couplings_agree() {
    let options = CycleOptions { max_cycles: 6, ..Default::default() };
    let newton = run(&compliant(NEWTON), &options, &mut Silent).unwrap();
    let fixed = run(&compliant(FIXED_POINT), &options, &mut Silent).unwrap();
    let rigid = result();
    let (wn, wf) = (newton.summary.friction_work, fixed.summary.friction_work);
    eprintln!(
        "work: newton {wn:.4} J, fixed-point {wf:.4} J, rigid {:.4} J; film solves {} / {}; jacobians {}",
        rigid.summary.friction_work,
        newton.counters.reynolds_solves,
        fixed.counters.reynolds_solves,
        newton.counters.coupling_jacobians
    );
    assert!((wn - wf).abs() <= 2e-3 * wf, "newton {wn} J, fixed-point {wf} J");
    let mut diff: f64 = 0.0;
    let mut moved: f64 = 0.0;
    for ((a, b), r) in newton.rows.iter().zip(&fixed.rows).zip(&rigid.rows) {
        diff = diff.max((a.e_t - b.e_t).abs()).max((a.e_b - b.e_b).abs());
        moved = moved.max((a.e_t - r.e_t).abs()).max((a.e_b - r.e_b).abs());
    }
    eprintln!("largest eccentricity difference {:.3} um; compliance moves them by {:.3} um", diff * 1e6, moved * 1e6);
    assert!(diff <= 0.2e-6, "eccentricities differ by {diff:e} m");
    assert!(moved >= 10.0 * diff, "the compliance must matter for the comparison to mean something");
    assert!(newton.counters.reynolds_solves < fixed.counters.reynolds_solves);
    assert!(newton.counters.coupling_jacobians > 0);
}

/// Where the skirt presses on the liner (15 um clearance, 15 um of oil), the
/// contact stiffness makes the fixed-point iteration diverge; Newton's
/// coupling, with the contact law's slope in its Jacobian, converges there.
#[test]
fn newton_coupling_converges_in_contact_where_fixed_point_fails() {
    let press = |coupling| {
        let mut c = compliant(coupling);
        c.skirt.clearance = 15e-6;
        c.film.oil_film = Some(15e-6);
        c
    };
    let options = CycleOptions { max_cycles: 2, periodic_tolerance: 1e-3, ..Default::default() };
    match run(&press(FIXED_POINT), &options, &mut Silent) {
        Err(CycleError::Integrator { source, .. }) => {
            let text = format!("{source:?}");
            assert!(text.contains("Coupling") && text.contains("fixed-point"), "{text}");
        }
        other => panic!("the fixed-point coupling was expected to fail: {:?}", other.map(|r| r.summary)),
    }
    let newton = run(&press(NEWTON), &options, &mut Silent).unwrap();
    eprintln!(
        "newton in contact: {:.3} J ({:.3} J contact), peak contact {:.2} MPa",
        newton.summary.friction_work,
        newton.summary.friction_work_contact,
        newton.summary.peak_contact_pressure * 1e-6
    );
    assert!(newton.summary.friction_work_contact > 0.0 && newton.summary.peak_contact_pressure > 0.0);
}

/// Eq. 5.31: with `max_dh_over_h = 0.02` no step changes the film thickness
/// by more than 2 % (the run's reported maximum), it takes more steps than
/// with the default 0.1, and the friction work moves by less than 0.5 %.
#[test]
fn dh_over_h_control_bounds_the_step() {
    let loose = result();
    let tight =
        run(&case(), &CycleOptions { max_cycles: 6, max_dh_over_h: 0.02, ..Default::default() }, &mut Silent).unwrap();
    eprintln!(
        "dh/h: default {:.4} in {} steps; limited to 0.02: {:.4} in {} steps; work {:.4} / {:.4} J",
        loose.summary.max_dh_over_h,
        loose.counters.bdf_steps,
        tight.summary.max_dh_over_h,
        tight.counters.bdf_steps,
        loose.summary.friction_work,
        tight.summary.friction_work
    );
    assert!(loose.summary.max_dh_over_h <= 0.1 && loose.summary.max_dh_over_h > 0.02);
    assert!(tight.summary.max_dh_over_h <= 0.02);
    assert!(tight.counters.bdf_steps > loose.counters.bdf_steps);
    let (a, b) = (loose.summary.friction_work, tight.summary.friction_work);
    assert!((a - b).abs() <= 5e-3 * a, "{a} J against {b} J");
}

/// Fig. 5.5's curve: every integrator step's dh/h lands in the rows it
/// spans (or, if it spans none, the next row), so the rows' largest value is
/// the cycle's maximum, found in a row next to the crank angle reported for
/// the end of that step.
#[test]
fn rows_carry_the_dh_over_h_of_their_steps() {
    let r = result();
    let largest = r.rows.iter().fold(0.0f64, |m, row| m.max(row.dh_over_h));
    assert_eq!(largest, r.summary.max_dh_over_h);
    let ca = r.summary.max_dh_over_h_ca_deg;
    let near: Vec<f64> =
        r.rows.iter().filter(|row| (row.ca_deg - ca).abs() <= 1.0 + 1e-9).map(|row| row.dh_over_h).collect();
    assert!(near.contains(&r.summary.max_dh_over_h), "at {ca} deg: {near:?}");
    assert!(r.rows.iter().filter(|row| row.dh_over_h > 0.0).count() > 600, "most rows see a step");
}

/// The fixed-point coupling cannot carry the elastic squeeze (its gain is
/// the squeeze film's time constant over the step, far above one): asked
/// to, the engine is refused when it is built, with the key to change,
/// before any run starts, instead of crawling.
#[test]
fn fixed_point_with_elastic_squeeze_is_refused() {
    match Engine::new(squeezing(FIXED_POINT)) {
        Err(e) => {
            let text = e.to_string();
            assert!(text.contains("compliance.elastic_squeeze") && text.contains("newton"), "{text}");
        }
        Ok(_) => panic!("the fixed-point coupling with the elastic squeeze must be refused"),
    }
}

/// The elastic squeeze (MODEL.md Section 4): the film resists the rate of
/// the skirt's deformation too. Against the quasi-static deformation the
/// same Newton coupling then gives a different cycle (the squeeze film
/// delays the deformation), and both balance their films' oil and energy.
#[test]
fn elastic_squeeze_changes_the_cycle_and_keeps_the_balances() {
    let options = CycleOptions { max_cycles: 6, ..Default::default() };
    let with = run(&squeezing(NEWTON), &options, &mut Silent).unwrap();
    let without = run(&quasi_static(NEWTON), &options, &mut Silent).unwrap();
    let (a, b) = (with.summary.friction_work, without.summary.friction_work);
    eprintln!("friction work with the elastic squeeze {a:.4} J, quasi-static {b:.4} J");
    let mut moved: f64 = 0.0;
    for (x, y) in with.rows.iter().zip(&without.rows) {
        moved = moved.max((x.e_t - y.e_t).abs()).max((x.e_b - y.e_b).abs());
    }
    assert!(moved > 0.2e-6, "the elastic squeeze moves the skirt by only {moved:e} m");
    // With the elastic squeeze each side's oil count closes to 1e-3 of the
    // oil through it; without it the deformation changes the gap the film
    // does not store, and the count misses by several times that (measured
    // on this 14 x 7 grid: 5e-3 on the thrust side). Energy: the liner's
    // friction work plus the squeeze work against the dissipation by
    // quadrature, to the coarse grid's discretisation error (measured
    // 4.0e-3 at most with the dissipation's pressure part summed over the
    // faces; -1.9e-2 with it from nodal differences).
    let worst = |r: &CycleResult| r.summary.balances.iter().fold(0.0f64, |m, b| m.max(b.mass_balance.abs()));
    for b in &with.summary.balances {
        assert!(b.mass_balance.abs() < 1e-3, "{b:?}");
    }
    assert!(worst(&without) > 2.0 * worst(&with), "{:?} vs {:?}", without.summary.balances, with.summary.balances);
    for r in [&with, &without] {
        for b in &r.summary.balances {
            // About twice the 4.0e-3 measured.
            assert!(b.energy_balance.abs() < 1e-2, "{b:?}");
        }
    }
}

/// The step budget between output rows: a run that needs more steps than it
/// allows stops as `Stalled`, at once, with the rows computed so far, the
/// crank angle past the last row, and what to try. (A budget of one step per
/// degree stalls the reference engine wherever a row needs two steps, near
/// the first dead centre's slap at the latest.)
#[test]
fn a_run_out_of_step_budget_stops_with_its_rows() {
    use pfric_dynamics::cycle::CycleError;
    let options = CycleOptions { max_cycles: 1, max_steps_per_degree: 1, ..Default::default() };
    match run(&case(), &options, &mut Silent) {
        Err(e @ CycleError::Stalled { .. }) => {
            let text = e.to_string();
            assert!(text.contains("film.axial_nodes") && text.contains("solver.rtol"), "{text}");
            let CycleError::Stalled { cycle, ca_deg, steps, partial_rows, .. } = e else { unreachable!() };
            assert_eq!((cycle, steps), (1, 1));
            let last = partial_rows.last().expect("rows before the stall").ca_deg;
            assert!(ca_deg > last && ca_deg < last + 1.0, "stalled at {ca_deg} after the row at {last}");
        }
        other => panic!("expected a stall, got {:?}", other.map(|r| r.summary.friction_work)),
    }
    let zero = CycleOptions { max_steps_per_degree: 0, ..options };
    assert!(run(&case(), &zero, &mut Silent).unwrap_err().to_string().contains("max_steps_per_degree"));
}

/// An observer that stops after `rows` output rows.
struct StopAfter {
    rows: usize,
    seen: Vec<(usize, f64)>,
}

impl pfric_dynamics::cycle::CycleObserver for StopAfter {
    fn progress(&mut self, cycle: usize, ca_deg: f64) {
        self.seen.push((cycle, ca_deg));
    }
    fn keep_going(&mut self) -> bool {
        self.seen.len() < self.rows
    }
}

/// An observer's `keep_going` = false stops the run at that row, with the
/// cycle and crank angle of the last row in the error (a caller's Ctrl-C).
#[test]
fn an_observer_stops_the_run_at_a_row() {
    let mut observer = StopAfter { rows: 10, seen: Vec::new() };
    let err = run(&case(), &CycleOptions::default(), &mut observer).unwrap_err();
    assert!(
        matches!(err, pfric_dynamics::cycle::CycleError::Cancelled { cycle: 1, ca_deg } if ca_deg == 9.0),
        "{err:?}"
    );
    assert_eq!(observer.seen.len(), 10);
    assert_eq!(err.to_string(), "cancelled in cycle 1 at crank angle 9 deg");
}

/// An observer that asks to stop at its `stop_at`-th question, and counts
/// the rows it saw.
struct StopAtQuestion {
    stop_at: usize,
    asked: usize,
    rows: usize,
}

impl pfric_dynamics::cycle::CycleObserver for StopAtQuestion {
    fn progress(&mut self, _cycle: usize, _ca_deg: f64) {
        self.rows += 1;
    }
    fn keep_going(&mut self) -> bool {
        self.asked += 1;
        self.asked < self.stop_at
    }
}

/// The driver asks `keep_going` after each integrator step too, not only at
/// the rows, so a Ctrl-C is seen within one step where the steps are short
/// (a creeping degree can take minutes): the reference engine takes several
/// steps per 1-deg row near the first dead centre, so it is asked more often
/// than it writes rows, and a stop at the 40th question comes before the
/// 40th row, at the last row written.
#[test]
fn an_observer_is_asked_after_each_step_too() {
    let mut observer = StopAtQuestion { stop_at: 40, asked: 0, rows: 0 };
    let err = run(&case(), &CycleOptions::default(), &mut observer).unwrap_err();
    let pfric_dynamics::cycle::CycleError::Cancelled { cycle, ca_deg } = err else { panic!("{err:?}") };
    assert_eq!(cycle, 1);
    assert!(observer.rows < 40, "{} rows for 40 questions", observer.rows);
    assert_eq!(ca_deg, (observer.rows - 1) as f64, "the last row written");
}
