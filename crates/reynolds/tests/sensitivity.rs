//! `FilmSolver::pressure_gap_jacobian` against a second method: central
//! differences of complete re-solves, node by node.
//!
//! The reference perturbs one node's gap by `+-1e-5` of itself, solves the
//! film again to 1e-13 and differences the pressures; its truncation error is
//! of relative order `(1e-5)^2` and its round-off `1e-13 / 1e-5`, both below
//! 1e-6 of a column's largest entry, while the Jacobian's own forward
//! differences of the residual are accurate to about 1e-7. The tolerance,
//! 1e-5 of the column's largest entry, leaves room for both and is still
//! four orders below anything a Newton coupling would notice. Nodes on the
//! rupture boundary can switch side under the reference's perturbation
//! (where `p` is not differentiable); the grids are chosen so none does,
//! and the test checks that the active set is the same in all three solves.

use pfric_reynolds::flow_factors::PatirCheng;
use pfric_reynolds::{
    Cavitation, FilmModel, FilmProblem, FilmSolver, Grid, NodeField, Smooth, SolverOptions, Start, Storage,
};

/// The test film: 0.01 Pa s, 1 bar at the edges, cavitation at 0.9 bar.
fn film<'a>(gap: &'a [f64], speed: f64, squeeze: &'a [f64], model: &'a dyn FilmModel) -> FilmProblem<'a> {
    FilmProblem {
        gap,
        viscosity: NodeField::Uniform(0.01),
        speed,
        storage: Storage::Squeeze(NodeField::PerNode(squeeze)),
        boundary_pressure: 1e5,
        cavitation_pressure: 0.9e5,
        supply: None,
        model,
    }
}

fn check(grid: Grid, cavitation: Cavitation, gap: &[f64], speed: f64, squeeze: &[f64], model: &dyn FilmModel) {
    let n = grid.len();
    let options = SolverOptions { cavitation, tolerance: 1e-13, max_iterations: 100, ..Default::default() };
    let problem = |gap: &'_ [f64]| -> Vec<f64> {
        let mut s = FilmSolver::new(grid, options).unwrap();
        s.solve(&film(gap, speed, squeeze, model), Start::Cold).unwrap();
        s.pressure().to_vec()
    };
    let mut solver = FilmSolver::new(grid, options).unwrap();
    let pb = film(gap, speed, squeeze, model);
    solver.solve(&pb, Start::Cold).unwrap();
    let p0 = solver.pressure().to_vec();
    let ruptured = |p: &[f64]| p.iter().map(|v| *v <= 0.9e5 + 1e-6).collect::<Vec<_>>();
    if cavitation != Cavitation::None {
        let count = ruptured(&p0).iter().filter(|r| **r).count();
        assert!(count > 0 && count < n / 2, "{cavitation:?}: {count} ruptured nodes; the test needs a rupture");
    }
    let mut jac = vec![0.0; n * n];
    let before = solver.counters().numeric_factorizations;
    solver.pressure_gap_jacobian(&pb, &mut jac).unwrap();
    assert_eq!(solver.counters().numeric_factorizations, before + 1, "one factorisation per Jacobian");
    // The solution is untouched.
    assert_eq!(solver.pressure(), &p0[..]);
    let mut reference = vec![0.0; n * n];
    for j in 0..n {
        let mut g = gap.to_vec();
        let dh = 1e-5 * gap[j];
        g[j] = gap[j] + dh;
        let plus = problem(&g);
        g[j] = gap[j] - dh;
        let minus = problem(&g);
        assert_eq!(ruptured(&plus), ruptured(&p0), "{cavitation:?}: node {j} moves the rupture boundary");
        assert_eq!(ruptured(&minus), ruptured(&p0), "{cavitation:?}: node {j} moves the rupture boundary");
        for i in 0..n {
            reference[i + j * n] = (plus[i] - minus[i]) / (2.0 * dh);
        }
    }
    // Relative to the largest sensitivity: entries far from a node are
    // small, and their reference is then mostly round-off.
    let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.0);
    let mut worst = 0.0f64;
    for (k, (a, b)) in jac.iter().zip(&reference).enumerate() {
        let e = (a - b).abs() / scale;
        assert!(e <= 1e-5, "{cavitation:?}: dp_{}/dh_{} = {a:e} against {b:e} (scale {scale:e})", k % n, k / n);
        worst = worst.max(e);
    }
    eprintln!("{cavitation:?}: largest error {worst:.1e} of the largest sensitivity {scale:.3e} Pa/m");
}

/// A converging-diverging pad (a tilted parabola) on 12 x 6 nodes, sliding
/// and squeezed, so part of it ruptures: every cavitation model.
#[test]
fn jacobian_matches_resolves_for_every_cavitation_model() {
    let grid = Grid::new(12, 6, 0.02, 0.01).unwrap();
    let n = grid.len();
    let mut gap = vec![0.0; n];
    let mut squeeze = vec![0.0; n];
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            let x = grid.x(i) / 0.02 - 0.45;
            let y = grid.y(j) / 0.01 - 0.5;
            gap[grid.index(i, j)] = 4e-6 * (1.0 + 12.0 * x * x + 0.6 * y * y - 0.3 * x);
            squeeze[grid.index(i, j)] = -2e-4 * (1.0 + 0.5 * y);
        }
    }
    for cavitation in [Cavitation::None, Cavitation::Reynolds, Cavitation::Jfo] {
        check(grid, cavitation, &gap, 5.0, &squeeze, &Smooth::default());
    }
}

/// With Patir-Cheng flow factors (roughness comparable to the gap) the film
/// coefficients are no longer powers of `h`; the same agreement holds.
#[test]
fn jacobian_matches_resolves_with_flow_factors() {
    let grid = Grid::new(10, 5, 0.02, 0.01).unwrap();
    let n = grid.len();
    let mut gap = vec![0.0; n];
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            let x = grid.x(i) / 0.02 - 0.5;
            gap[grid.index(i, j)] = 2e-6 * (1.0 + 10.0 * x * x) + 1e-7 * j as f64;
        }
    }
    let squeeze = vec![-1e-4; n];
    let model = PatirCheng::new(0.8e-6, 1.0, 0.5).unwrap();
    check(grid, Cavitation::Jfo, &gap, 3.0, &squeeze, &model);
}
