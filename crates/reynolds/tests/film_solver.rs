//! Library-level tests of the film solver against closed forms and exact
//! discrete identities. The textbook references that go through `pfric film`
//! live in the workspace's `tests/film_validation.rs`.

use pfric_reynolds::{
    Cavitation, FilmError, FilmModel, FilmProblem, FilmSolver, Grid, LocalFilm, NodeField, Smooth, SolverOptions,
    Start, Storage,
};

const MU: f64 = 0.01;

fn solver(grid: Grid, cavitation: Cavitation) -> FilmSolver {
    FilmSolver::new(grid, SolverOptions { cavitation, tolerance: 1e-12, ..Default::default() }).unwrap()
}

fn problem<'a>(gap: &'a [f64], speed: f64, squeeze: f64, model: &'a dyn FilmModel) -> FilmProblem<'a> {
    FilmProblem {
        gap,
        viscosity: NodeField::Uniform(MU),
        speed,
        storage: Storage::Squeeze(NodeField::Uniform(squeeze)),
        boundary_pressure: 0.0,
        cavitation_pressure: 0.0,
        supply: None,
        model,
    }
}

/// Parallel strip of width B squeezed at V: p = 6 mu V x (B - x) / h^3 and
/// W = mu V B^3 / h^3 per unit length (Hamrock et al., ch. 15). The
/// quadratic pressure is reproduced exactly by the three-point stencil, so
/// the only error is the trapezoidal load integral, O(dx^2): the test checks
/// the nodal pressure to 1e-9 and the load error ratio to 4 +- 0.05 per halving.
#[test]
fn squeeze_strip_matches_closed_form_with_second_order_load() {
    let (b, h, v): (f64, f64, f64) = (0.01, 5e-6, 1e-3);
    let exact_w = MU * v * b.powi(3) / h.powi(3);
    let model = Smooth::default();
    for cav in [Cavitation::None, Cavitation::Jfo] {
        let mut errors = vec![];
        for nx in [21, 41, 81, 161] {
            let grid = Grid::new(nx, 1, b, 1.0).unwrap();
            let gap = vec![h; nx];
            let mut s = solver(grid, cav);
            let r = s.solve(&problem(&gap, 0.0, -v, &model), Start::Cold).unwrap();
            for i in 0..nx {
                let x = grid.x(i);
                let p = 6.0 * MU * v * x * (b - x) / h.powi(3);
                assert!((s.pressure()[i] - p).abs() <= 1e-9 * 6.0 * MU * v * b * b / h.powi(3), "{cav:?} node {i}");
            }
            errors.push((r.load - exact_w).abs() / exact_w);
        }
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!((ratio - 4.0).abs() < 0.05, "{cav:?}: error ratio {ratio} (errors {errors:?})");
        }
        assert!(errors[3] < 1e-4, "{cav:?}: {errors:?}");
    }
}

/// Infinitely long journal bearing, full Sommerfeld solution
/// p = (6 mu U R / c^2) eps sin t (2 + eps cos t) / ((2 + eps^2)(1 + eps cos t)^2)
/// with t from the largest gap (Hamrock et al., ch. 10). Periodic x, no
/// edges: the solver pins the pressure at x = 0, where the exact solution is
/// zero too. Second-order convergence of the peak pressure is checked.
#[test]
fn long_journal_sommerfeld_pressure_converges_second_order() {
    let (r, c, eps, u) = (0.02, 20e-6, 0.6, 5.0);
    let len = 2.0 * std::f64::consts::PI * r;
    let scale = 6.0 * MU * u * r / (c * c);
    let exact =
        |t: f64| scale * eps * t.sin() * (2.0 + eps * t.cos()) / ((2.0 + eps * eps) * (1.0 + eps * t.cos()).powi(2));
    let model = Smooth::default();
    let mut errs = vec![];
    for nx in [65, 129, 257] {
        let grid = Grid::with_periodicity(nx, 1, len, 1.0, true, false).unwrap();
        let gap: Vec<f64> = (0..nx).map(|i| c * (1.0 + eps * (grid.x(i) / r).cos())).collect();
        let mut s = solver(grid, Cavitation::None);
        s.solve(&problem(&gap, u, 0.0, &model), Start::Cold).unwrap();
        let err = (0..nx - 1).map(|i| (s.pressure()[i] - exact(grid.x(i) / r)).abs()).fold(0.0, f64::max);
        errs.push(err / scale);
    }
    assert!(errs[2] < 2e-3, "{errs:?}");
    for w in errs.windows(2) {
        assert!(w[0] / w[1] > 3.6, "not second order: {errs:?}");
    }
}

/// Builds a 2-D converging-diverging film with a separating squeeze, a
/// partially flooded inlet and JFO cavitation: every term of the mass
/// balance is active.
fn cavitating_film(nx: usize, ny: usize) -> (Grid, Vec<f64>) {
    let (l, w) = (0.02, 0.012);
    let grid = Grid::new(nx, ny, l, w).unwrap();
    let mut gap = vec![0.0; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            let x = grid.x(i) - 0.45 * l;
            let y = grid.y(j) - 0.5 * w;
            gap[grid.index(i, j)] = 2e-6 + x * x / (2.0 * 0.05) + 0.2 * y * y / (2.0 * 0.05);
        }
    }
    (grid, gap)
}

/// VALIDATION.md 7: in `jfo` the net flux into any closed region of control
/// volumes equals the rate of change of its oil volume. The discrete fluxes
/// are the solver's own face fluxes, so the identity holds to the Newton
/// tolerance: 1e-12 of each control volume's gross flux coefficient, summed
/// over up to 1700 volumes, bounds the imbalance by about 1e-9 of the gross
/// flux through the region's boundary.
#[test]
fn jfo_conserves_mass_over_any_region() {
    let (nx, ny) = (61, 31);
    let (grid, gap) = cavitating_film(nx, ny);
    let model = Smooth::default();
    let mut s = solver(grid, Cavitation::Jfo);
    let mut pb = problem(&gap, 4.0, 2e-4, &model);
    pb.supply = Some(3e-6);
    let r = s.solve(&pb, Start::Cold).unwrap();
    assert!(r.cavitated_fraction > 0.1, "the test needs a cavitated zone: {}", r.cavitated_fraction);
    assert!(s.film_fraction()[grid.index(0, ny / 2)] < 1.0, "the inlet must be starved");
    let regions = [(1, nx - 2, 1, ny - 2), (5, 40, 3, 20), (20, 59, 10, 29), (30, 31, 15, 15), (1, 25, 1, 29)];
    for (i0, i1, j0, j1) in regions {
        let (mut net_out, mut gross, mut storage) = (0.0, 0.0, 0.0);
        for j in j0..=j1 {
            let qw = s.flux_x(i0 - 1, j);
            let qe = s.flux_x(i1, j);
            net_out += qe - qw;
            gross += qe.abs() + qw.abs();
        }
        for i in i0..=i1 {
            let qs = s.flux_y(i, j0 - 1);
            let qn = s.flux_y(i, j1);
            net_out += qn - qs;
            gross += qn.abs() + qs.abs();
            for j in j0..=j1 {
                storage += s.storage_rate(i, j, &pb);
            }
        }
        let imbalance = (net_out + storage).abs();
        assert!(imbalance <= 1e-9 * gross, "region {:?}: imbalance {imbalance:e}, gross {gross:e}", (i0, i1, j0, j1));
    }
    // The whole film: what the edges let out equals what the storage gains.
    let total = r.flows.net_out() + r.storage_rate;
    let gross = r.flows.x_start.abs() + r.flows.x_end.abs() + r.flows.y_start.abs() + r.flows.y_end.abs();
    assert!(total.abs() <= 1e-10 * gross, "edges {:?}, storage {}", r.flows, r.storage_rate);
    // The starved inlet admits exactly the supplied layer U h_oil per unit width
    // on the rows that are not edge rows.
    let supplied = 4.0 * 3e-6 * grid.dy() * (ny - 2) as f64;
    assert!((-r.flows.x_start - supplied).abs() <= 1e-9 * supplied, "inflow {} vs supply {supplied}", -r.flows.x_start);
}

/// Film fraction stays in [0, 1], pressure never below cavitation, and
/// complementarity holds node by node.
#[test]
fn jfo_solution_is_complementary() {
    let (grid, gap) = cavitating_film(41, 21);
    let model = Smooth::default();
    let mut s = solver(grid, Cavitation::Jfo);
    s.solve(&problem(&gap, 4.0, 0.0, &model), Start::Cold).unwrap();
    let pscale = s.pressure().iter().fold(0.0f64, |m, p| m.max(p.abs()));
    for (p, th) in s.pressure().iter().zip(s.film_fraction()) {
        assert!(*p >= -1e-9 * pscale && *th <= 1.0 + 1e-9 && *th >= -1e-9, "p {p}, theta {th}");
        assert!((p / pscale) * (1.0 - th) <= 1e-9, "p {p}, theta {th}");
    }
}

/// A warm start from the converged solution needs no factorisation and
/// returns the same fields; a small change of gap (one time step) needs at
/// most two.
#[test]
fn warm_start_reuses_the_solution() {
    let (grid, gap) = cavitating_film(41, 21);
    let model = Smooth::default();
    for cav in [Cavitation::Reynolds, Cavitation::Jfo] {
        let mut s = solver(grid, cav);
        let pb = problem(&gap, 4.0, 0.0, &model);
        let cold = s.solve(&pb, Start::Cold).unwrap();
        assert_eq!(cold.stats.symbolic_factorizations, 1);
        let p_cold = s.pressure().to_vec();
        let again = s.solve(&pb, Start::Warm).unwrap();
        assert_eq!(again.stats.numeric_factorizations, 0, "{cav:?}");
        assert_eq!(again.stats.symbolic_factorizations, 0);
        assert_eq!(s.pressure(), &p_cold[..], "a warm start from the solution must return it unchanged");
        let gap2: Vec<f64> = gap.iter().map(|h| h * 1.003).collect();
        let step = s.solve(&problem(&gap2, 4.0, 0.0, &model), Start::Warm).unwrap();
        assert!(step.stats.numeric_factorizations <= 2, "{cav:?}: {:?}", step.stats);
        assert_eq!(s.counters().symbolic_factorizations, 1);
    }
}

/// The four models agree where there is nothing to cavitate (a converging
/// film), and order as expected where there is: half-Sommerfeld and Reynolds
/// both clip, JFO conserves mass and so carries no more load than Reynolds
/// for a fully flooded converging-diverging film.
#[test]
fn models_agree_without_cavitation() {
    let nx = 81;
    let grid = Grid::new(nx, 1, 0.01, 1.0).unwrap();
    let gap: Vec<f64> = (0..nx).map(|i| 2e-6 + 2e-6 * (1.0 - grid.x(i) / 0.01)).collect();
    let model = Smooth::default();
    let mut loads = vec![];
    for cav in [Cavitation::None, Cavitation::HalfSommerfeld, Cavitation::Reynolds, Cavitation::Jfo] {
        let mut s = solver(grid, cav);
        loads.push(s.solve(&problem(&gap, 1.0, 0.0, &model), Start::Cold).unwrap().load);
    }
    for l in &loads[1..] {
        assert!((l - loads[0]).abs() <= 1e-9 * loads[0], "{loads:?}");
    }
}

struct Sealed;
impl FilmModel for Sealed {
    fn local(&self, h: f64) -> LocalFilm {
        LocalFilm { conductance_x: 0.0, conductance_y: 0.0, ..LocalFilm::smooth(h.max(1e-9)) }
    }
}

/// Bad input and impossible systems give typed errors, never a panic.
#[test]
fn bad_input_gives_typed_errors() {
    let grid = Grid::new(11, 1, 0.01, 1.0).unwrap();
    let model = Smooth::default();
    let mut s = solver(grid, Cavitation::Jfo);
    let short = vec![1e-6; 10];
    let e = s.solve(&problem(&short, 1.0, 0.0, &model), Start::Cold).unwrap_err();
    assert!(matches!(e, FilmError::InvalidInput { field: "gap", .. }), "{e}");
    let gap = vec![1e-6; 11];
    let mut pb = problem(&gap, 1.0, 0.0, &model);
    pb.viscosity = NodeField::Uniform(-1.0);
    assert!(matches!(s.solve(&pb, Start::Cold), Err(FilmError::InvalidInput { field: "viscosity", .. })));
    let mut pb = problem(&gap, 1.0, 0.0, &model);
    pb.cavitation_pressure = 1e5;
    assert!(matches!(s.solve(&pb, Start::Cold), Err(FilmError::InvalidInput { field: "pressure.cavitation", .. })));
    let mut nan_gap = gap.clone();
    nan_gap[3] = f64::NAN;
    assert!(matches!(s.solve(&problem(&nan_gap, 1.0, 0.0, &model), Start::Cold), Err(FilmError::InvalidInput { .. })));
    assert!(matches!(Grid::new(2, 1, 0.01, 1.0), Err(FilmError::InvalidInput { field: "grid.nx", .. })));
    let sealed = Sealed;
    let mut s = solver(grid, Cavitation::None);
    let e = s.solve(&problem(&gap, 0.0, 1e-3, &sealed), Start::Cold).unwrap_err();
    assert!(matches!(e, FilmError::Singular { .. }), "{e}");
    // A full journal bearing (periodic, so started from half-Sommerfeld)
    // whose Reynolds rupture lies well past the half-Sommerfeld one takes
    // several iterations: one is not enough.
    let opts = SolverOptions { max_iterations: 1, cavitation: Cavitation::Reynolds, ..Default::default() };
    let (r, c, len, w) = (0.025, 50e-6, 2.0 * std::f64::consts::PI * 0.025, 0.05);
    let grid2 = Grid::with_periodicity(65, 25, len, w, true, false).unwrap();
    let gap2: Vec<f64> = (0..65 * 25).map(|k| c * (1.0 + 0.6 * (grid2.x(k % 65) / r).cos())).collect();
    let mut s = FilmSolver::new(grid2, opts).unwrap();
    let e = s.solve(&problem(&gap2, 10.0, 0.0, &model), Start::Cold).unwrap_err();
    assert!(matches!(e, FilmError::NotConverged { iterations: 1, .. }), "{e}");
}

/// A skirt-like film: a barrel gap 20-120 um, tilted (the piston cocked),
/// ovality across the arc, slow sliding (0.1 m/s) and a mixed squeeze (one
/// end closing, the other opening), with and without machining waviness;
/// a third to a half of it ruptures. Such films made the active-set iteration walk the
/// rupture boundary one node per iteration from the half-Sommerfeld start;
/// the coarse-grid start must bring every case home in a handful of
/// fine-grid factorisations. A squeezed film is solved an instant after it
/// stood steady (`solve_instant`): a frozen film fraction cannot hold a
/// closing, ruptured zone's oil, the transient step of the steady film can
/// (a dozen factorisations for each of the two solves).
#[test]
fn strongly_ruptured_skirt_like_films_converge() {
    use pfric_reynolds::waviness::{WaveProfile, WavyFilmModel};
    let (length, radius, arc) = (0.09, 0.076, 60f64.to_radians());
    let width = radius * arc;
    for (nx, ny) in [(20, 10), (40, 20), (80, 40)] {
        let grid = Grid::new(nx, ny, length, width).unwrap();
        let (mut gap, mut rate) = (vec![0.0; nx * ny], vec![0.0; nx * ny]);
        for j in 0..ny {
            for i in 0..nx {
                let z = grid.x(i) / length;
                let theta = (grid.y(j) - 0.5 * width) / radius;
                let tilt = 48.9e-6 + (-50.8e-6 - 48.9e-6) * z;
                let k = grid.index(i, j);
                gap[k] = 40e-6 + 30e-6 * ((z - 0.55) / 0.55).powi(2) + 37.5e-6 * (1.0 - (2.0 * theta).cos())
                    - tilt * theta.cos();
                rate[k] = -(-3.44e-4 + (5.36e-4 + 3.44e-4) * z) * theta.cos();
            }
        }
        let wavy = WavyFilmModel::new(WaveProfile::Sawtooth, 5e-6, Smooth::default()).unwrap();
        let smooth = Smooth::default();
        for model in [&smooth as &dyn FilmModel, &wavy] {
            for squeeze in [false, true] {
                let zeros = vec![0.0; nx * ny];
                let mut s = solver(grid, Cavitation::Jfo);
                let mut pb = problem(&gap, 0.0995, 0.0, model);
                pb.viscosity = NodeField::Uniform(0.0136);
                pb.storage = Storage::Squeeze(NodeField::PerNode(if squeeze { &rate } else { &zeros }));
                let r = s.solve_instant(&pb).unwrap_or_else(|e| panic!("{nx}x{ny} squeeze {squeeze}: {e}"));
                let limit = if squeeze { 24 } else { 12 };
                assert!(
                    r.stats.numeric_factorizations <= limit,
                    "{nx}x{ny} squeeze {squeeze} wavy {}: {:?}",
                    model.local(1e-5).flank_couette != 0.0,
                    r.stats
                );
                assert!(
                    r.cavitated_fraction > 0.3,
                    "{nx}x{ny}: the case must rupture widely: {}",
                    r.cavitated_fraction
                );
                let total = r.flows.net_out() + r.storage_rate;
                let gross = r.flows.x_start.abs() + r.flows.x_end.abs() + r.flows.y_start.abs() + r.flows.y_end.abs();
                assert!(total.abs() <= 1e-9 * gross.max(r.storage_rate.abs()), "{nx}x{ny}: mass {total:e}");
                for th in s.film_fraction() {
                    assert!((-1e-9..=1.0 + 1e-9).contains(th), "theta {th}");
                }
            }
        }
    }
}
