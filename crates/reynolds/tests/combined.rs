//! `FilmSolver::solve_with_foundation` (the film, the deformation and the
//! contact as one Newton system) against two independent checks:
//!
//! * the film solved alone (a fresh solver, cold, to 1e-13) at the answer's
//!   gap gives a pressure whose deflection, with the contact pressure at that
//!   gap, is the answer's deformation: `|C (p - p_b + p_c(h)) - d|` is within
//!   the deformation tolerance plus what the film's own tolerance leaves;
//! * the nested Newton coupling (a film converged at each deformation, then a
//!   Newton step on the deformation alone with the film's
//!   `pressure_gap_jacobian`), run to convergence where it converges, reaches
//!   the same deformation to within twice the tolerance.

use faer::linalg::solvers::Solve;
use faer::Mat;
use pfric_reynolds::{
    Cavitation, CoupledError, CoupledOptions, ElasticFoundation, FilmProblem, FilmSolver, Grid, NodeField, Smooth,
    SolverOptions, Start, Storage,
};

const P_B: f64 = 1e5;
const P_CAV: f64 = 0.9e5;

/// A dense, smooth, positive compliance (m/Pa) over the grid's nodes, with
/// an exponential contact law `p_c = P_0 exp(-h / lambda)`.
struct Foundation {
    c: Mat<f64>,
    contact_p0: f64,
    contact_lambda: f64,
    slope: Vec<f64>,
}

impl Foundation {
    fn new(grid: Grid, stiffness: f64) -> Self {
        let n = grid.len();
        let at = |k: usize| (grid.x(k % grid.nx) / 0.02, grid.y(k / grid.nx) / 0.01);
        let c = Mat::from_fn(n, n, |i, j| {
            let ((xi, yi), (xj, yj)) = (at(i), at(j));
            let d2 = (xi - xj).powi(2) + (yi - yj).powi(2);
            (-d2 / 0.02).exp() / stiffness
        });
        Self { c, contact_p0: 2e7, contact_lambda: 0.5e-6, slope: vec![0.0; n] }
    }

    fn contact(&self, h: f64) -> (f64, f64) {
        let p = self.contact_p0 * (-h / self.contact_lambda).exp();
        (p, -p / self.contact_lambda)
    }

    /// `C (p - p_b + p_c(h)) - d`.
    fn residual_of(&mut self, pressure: &[f64], gap: &[f64], deformation: &[f64], out: &mut [f64]) {
        let n = gap.len();
        let mut load = vec![0.0; n];
        for k in 0..n {
            let (pc, slope) = self.contact(gap[k]);
            self.slope[k] = slope;
            load[k] = pressure[k] - P_B + pc;
        }
        for i in 0..n {
            out[i] = (0..n).map(|j| self.c[(i, j)] * load[j]).sum::<f64>() - deformation[i];
        }
    }

    /// Solves `(I - C (S + D)) x = rhs` in place.
    fn solve_linearised(&self, sensitivity: &[f64], rhs: &mut [f64]) {
        let n = rhs.len();
        let m = Mat::from_fn(n, n, |i, j| sensitivity[i + j * n] + if i == j { self.slope[j] } else { 0.0 });
        let j = Mat::<f64>::identity(n, n) - &self.c * &m;
        let mut b = Mat::from_fn(n, 1, |i, _| rhs[i]);
        j.partial_piv_lu().solve_in_place(b.as_mut());
        for i in 0..n {
            rhs[i] = b[(i, 0)];
        }
    }
}

#[derive(Debug, thiserror::Error)]
#[error("never")]
struct Never;

impl ElasticFoundation for Foundation {
    type Error = Never;

    fn residual(&mut self, pressure: &[f64], gap: &[f64], deformation: &[f64], out: &mut [f64]) -> Result<(), Never> {
        self.residual_of(pressure, gap, deformation, out);
        Ok(())
    }

    fn step(&mut self, sensitivity: &[f64], pressure_step: &[f64], residual: &mut [f64]) -> Result<(), Never> {
        let n = residual.len();
        for i in 0..n {
            residual[i] += (0..n).map(|j| self.c[(i, j)] * pressure_step[j]).sum::<f64>();
        }
        self.solve_linearised(sensitivity, residual);
        Ok(())
    }

    fn compliance_scale(&self) -> f64 {
        (0..self.c.nrows()).map(|i| (0..self.c.ncols()).map(|j| self.c[(i, j)]).sum::<f64>()).fold(0.0, f64::max)
    }

    fn step_limit(&self, gap: &[f64], step: &[f64]) -> f64 {
        gap.iter().zip(step).fold(1.0f64, |t, (h, d)| if *d < 0.0 && -d > 0.5 * h { t.min(0.5 * h / -d) } else { t })
    }
}

fn film<'a>(gap: &'a [f64], squeeze: &'a [f64], model: &'a Smooth) -> FilmProblem<'a> {
    FilmProblem {
        gap,
        viscosity: NodeField::Uniform(0.01),
        speed: 5.0,
        storage: Storage::Squeeze(NodeField::PerNode(squeeze)),
        boundary_pressure: P_B,
        cavitation_pressure: P_CAV,
        supply: None,
        model,
    }
}

/// The converging-diverging pad of tests/sensitivity.rs (12 x 6 nodes, part
/// of it ruptured), at a 4 um minimum rigid gap.
fn pad() -> (Grid, Vec<f64>, Vec<f64>) {
    let grid = Grid::new(12, 6, 0.02, 0.01).unwrap();
    let n = grid.len();
    let (mut gap, mut squeeze) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            let x = grid.x(i) / 0.02 - 0.45;
            let y = grid.y(j) / 0.01 - 0.5;
            gap[grid.index(i, j)] = 4e-6 * (1.0 + 12.0 * x * x + 0.6 * y * y - 0.3 * x);
            squeeze[grid.index(i, j)] = -2e-4 * (1.0 + 0.5 * y);
        }
    }
    (grid, gap, squeeze)
}

const OPTIONS: SolverOptions = SolverOptions {
    cavitation: Cavitation::Jfo,
    tolerance: 1e-12,
    max_iterations: 100,
    kernel: pfric_reynolds::LuKernel::NestedDissection,
};

/// The pressure per node of the film solved alone, cold, at `gap`.
fn film_alone(grid: Grid, gap: &[f64], squeeze: &[f64]) -> Vec<f64> {
    let model = Smooth::default();
    let mut s = FilmSolver::new(grid, SolverOptions { tolerance: 1e-13, ..OPTIONS }).unwrap();
    s.solve(&film(gap, squeeze, &model), Start::Cold).unwrap();
    s.pressure().to_vec()
}

/// The nested Newton coupling, plain (full steps): the reference method.
fn nested(grid: Grid, rigid: &[f64], squeeze: &[f64], foundation: &mut Foundation, tolerance: f64) -> Option<Vec<f64>> {
    let n = grid.len();
    let model = Smooth::default();
    let mut s = FilmSolver::new(grid, OPTIONS).unwrap();
    let mut d = vec![0.0; n];
    let (mut gap, mut g, mut sens) = (rigid.to_vec(), vec![0.0; n], vec![0.0; n * n]);
    for _ in 0..50 {
        for k in 0..n {
            gap[k] = rigid[k] + d[k];
        }
        let pb = film(&gap, squeeze, &model);
        s.solve(&pb, Start::Warm).ok()?;
        foundation.residual_of(s.pressure(), &gap, &d, &mut g);
        if g.iter().fold(0.0f64, |m, v| m.max(v.abs())) <= tolerance {
            return Some(d);
        }
        s.pressure_gap_jacobian(&pb, &mut sens).ok()?;
        foundation.solve_linearised(&sens, &mut g);
        let t = foundation.step_limit(&gap, &g);
        for k in 0..n {
            d[k] += t * g[k];
        }
    }
    None
}

#[test]
fn combined_system_meets_the_film_solved_alone_and_the_nested_newton() {
    let (grid, rigid, squeeze) = pad();
    let n = grid.len();
    let model = Smooth::default();
    let tolerance = 1e-10;
    // Soft enough that the film's peak pressure (several MPa) deflects the
    // pad by a sizeable share of its gap.
    let mut foundation = Foundation::new(grid, 2e13);
    let mut solver = FilmSolver::new(grid, OPTIONS).unwrap();
    solver.solve(&film(&rigid, &squeeze, &model), Start::Cold).unwrap();
    let rigid_peak = solver.pressure().iter().fold(0.0f64, |m, v| m.max(*v));
    let mut d = vec![0.0; n];
    let options = CoupledOptions { tolerance, max_iterations: 60 };
    let outcome = solver
        .solve_with_foundation(&film(&rigid, &squeeze, &model), &rigid, &mut d, &mut foundation, options)
        .expect("the combined system converges");
    assert!(outcome.residual <= tolerance);
    let d_max = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let peak = solver.pressure().iter().fold(0.0f64, |m, v| m.max(*v));
    eprintln!(
        "{} iterations; deformation up to {:.3} um; peak pressure {:.3} MPa (rigid {:.3} MPa)",
        outcome.iterations,
        d_max * 1e6,
        peak * 1e-6,
        rigid_peak * 1e-6
    );
    // The coupling matters here: the deformation is a sizeable share of the
    // 1.5 um minimum gap and moves the peak pressure by more than 5 %.
    assert!(d_max > 0.1e-6, "deformation {d_max:e} m");
    assert!((peak - rigid_peak).abs() > 0.05 * rigid_peak);
    // First check: the film alone at the answer's gap. Its pressure differs
    // from the combined answer's by the film tolerance (1e-12 of a scale of
    // ~10 MPa, through a compliance of ~1e-12 m/Pa per node): negligible
    // against the deformation tolerance, so the bound is the tolerance x 2.
    let gap: Vec<f64> = (0..n).map(|k| rigid[k] + d[k]).collect();
    let alone = film_alone(grid, &gap, &squeeze);
    for (a, b) in alone.iter().zip(solver.pressure()) {
        assert!((a - b).abs() <= 1e-8 * peak, "film alone {a} Pa against combined {b} Pa");
    }
    let mut g = vec![0.0; n];
    foundation.residual_of(&alone, &gap, &d, &mut g);
    let worst = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(worst <= 2.0 * tolerance, "deformation residual of the film alone {worst:e} m");
    // Second check: the nested Newton coupling's answer.
    let reference =
        nested(grid, &rigid, &squeeze, &mut foundation, tolerance).expect("the nested Newton converges here");
    // Both answers leave a residual below the tolerance, so they differ by
    // J^-1 of at most twice it; J = I - C (S + D) is the identity plus a
    // stiffening part here, whose inverse does not amplify.
    let apart = d.iter().zip(&reference).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    eprintln!("combined and nested deformations {apart:.2e} m apart (tolerance {tolerance:.0e} m)");
    assert!(apart <= 2.0 * tolerance, "combined and nested deformations {apart:e} m apart");
}

/// Only JFO has the complementarity the combined system is written for.
#[test]
fn combined_system_needs_jfo() {
    let (grid, rigid, squeeze) = pad();
    let model = Smooth::default();
    let mut foundation = Foundation::new(grid, 2e13);
    let mut solver = FilmSolver::new(grid, SolverOptions { cavitation: Cavitation::Reynolds, ..OPTIONS }).unwrap();
    let mut d = vec![0.0; grid.len()];
    let options = CoupledOptions { tolerance: 1e-10, max_iterations: 10 };
    let e = solver.solve_with_foundation(&film(&rigid, &squeeze, &model), &rigid, &mut d, &mut foundation, options);
    assert!(matches!(e, Err(CoupledError::Film(_))), "{e:?}");
}
