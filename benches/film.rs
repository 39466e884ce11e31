//! Film-solver benchmarks (issue 2's speed goals).
//!
//! * `factor_solve/*`: one numeric factorisation plus one solve of the
//!   film's five-point system, for the grid's nested-dissection multifrontal
//!   LU and for faer's sparse LU (supernodal and simplicial), at 40x24, 80x48
//!   and 160x96 nodes.
//! * `steady/*`: a whole steady solve of a converging-diverging film that
//!   cavitates (about half its area), `jfo` and `reynolds`, cold (from
//!   nothing) and warm (from the previous step's solution after the gap
//!   changed by 0.2 %, as in a time step). The factorisations each solve
//!   needs are printed once per case.
//!
//! Run: `cargo bench -p pfric-reynolds --bench film`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use pfric_reynolds::multifrontal::GridLayout;
use pfric_reynolds::sparse::{LuKernel, SparseLu};
use pfric_reynolds::{
    Cavitation, FilmProblem, FilmSolver, Grid, LuKernel as Kernel, NodeField, Smooth, SolverOptions, Start, Storage,
};

const SIZES: [(usize, usize); 3] = [(40, 24), (80, 48), (160, 96)];
const LENGTH: f64 = 0.02;
const WIDTH: f64 = 0.012;
const MU: f64 = 0.01;

/// Converging-diverging (barrel) gap, 2 um at its crown, 45 % along x.
fn gap(grid: &Grid) -> Vec<f64> {
    let mut h = vec![0.0; grid.len()];
    for j in 0..grid.ny {
        for i in 0..grid.nx {
            let x = grid.x(i) - 0.45 * LENGTH;
            let y = grid.y(j) - 0.5 * WIDTH;
            h[grid.index(i, j)] = 2e-6 + x * x / 0.1 + 0.2 * y * y / 0.1;
        }
    }
    h
}

/// The pressure matrix of that film on its interior nodes (conductances
/// h^3 / 12 mu on the faces), as a CSC pattern with values.
fn film_matrix(nx: usize, ny: usize) -> (usize, Vec<usize>, Vec<usize>, Vec<f64>, Vec<(usize, usize)>) {
    let grid = Grid::new(nx, ny, LENGTH, WIDTH).unwrap();
    let h = gap(&grid);
    let (mx, my) = (nx - 2, ny - 2);
    let n = mx * my;
    let id = |i: usize, j: usize| (j - 1) * mx + (i - 1);
    let cond = |a: usize, b: usize| (0.5 * (h[a] + h[b])).powi(3) / (12.0 * MU);
    let (mut col_ptr, mut row_idx, mut vals) = (vec![0], vec![], vec![]);
    for j in 1..ny - 1 {
        for i in 1..nx - 1 {
            let k = grid.index(i, j);
            let mut entries = vec![];
            let mut diag = 0.0;
            for (di, dj) in [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)] {
                let (ii, jj) = ((i as i64 + di) as usize, (j as i64 + dj) as usize);
                let g = cond(k, grid.index(ii, jj));
                diag += g;
                if ii >= 1 && ii < nx - 1 && jj >= 1 && jj < ny - 1 {
                    entries.push((id(ii, jj), -g));
                }
            }
            entries.push((id(i, j), diag));
            entries.sort_by_key(|e| e.0);
            for (r, v) in entries {
                row_idx.push(r);
                vals.push(v);
            }
            col_ptr.push(row_idx.len());
        }
    }
    let coords = (0..n).map(|k| (k % mx + 1, k / mx + 1)).collect();
    (n, col_ptr, row_idx, vals, coords)
}

fn factor_solve(c: &mut Criterion) {
    let mut group = c.benchmark_group("factor_solve");
    for (nx, ny) in SIZES {
        let (n, cp, ri, vals, coords) = film_matrix(nx, ny);
        for (name, kernel) in [
            ("nested-dissection", LuKernel::NestedDissection),
            ("faer-supernodal", LuKernel::Supernodal),
            ("faer-simplicial", LuKernel::Simplicial),
        ] {
            if kernel == LuKernel::Simplicial && nx > 80 {
                continue;
            }
            let layout = GridLayout { period_x: None, period_y: None };
            let mut lu = SparseLu::new(n, cp.clone(), ri.clone(), kernel, Some((&coords, layout)));
            lu.values.copy_from_slice(&vals);
            lu.factorize().unwrap();
            let mut rhs = vec![0.0; n];
            group.bench_with_input(BenchmarkId::new(name, format!("{nx}x{ny}")), &(), |b, _| {
                b.iter(|| {
                    lu.factorize().unwrap();
                    rhs.iter_mut().for_each(|v| *v = 1.0);
                    lu.solve_in_place(&mut rhs).unwrap();
                })
            });
            assert_eq!(lu.fallback_count, 0, "the film matrix must not need pivoting");
        }
    }
    group.finish();
}

fn steady(c: &mut Criterion) {
    let model = Smooth::default();
    let mut group = c.benchmark_group("steady");
    group.sample_size(20);
    for cav in [Cavitation::Jfo, Cavitation::Reynolds] {
        for (nx, ny) in SIZES {
            let grid = Grid::new(nx, ny, LENGTH, WIDTH).unwrap();
            let h0 = gap(&grid);
            let h1: Vec<f64> = h0.iter().map(|h| h * 1.002).collect();
            let options = SolverOptions { cavitation: cav, kernel: Kernel::NestedDissection, ..Default::default() };
            fn problem<'a>(h: &'a [f64], model: &'a Smooth) -> FilmProblem<'a> {
                FilmProblem {
                    gap: h,
                    viscosity: NodeField::Uniform(MU),
                    speed: 5.0,
                    storage: Storage::Squeeze(NodeField::Uniform(0.0)),
                    boundary_pressure: 0.0,
                    cavitation_pressure: 0.0,
                    supply: None,
                    model,
                }
            }
            let mut solver = FilmSolver::new(grid, options).unwrap();
            let cold = solver.solve(&problem(&h0, &model), Start::Cold).unwrap();
            let warm = solver.solve(&problem(&h1, &model), Start::Warm).unwrap();
            eprintln!(
                "{} {nx}x{ny}: cold {} factorisations (+ {} on the coarser grids of the start), warm {}; cavitated {:.0} %",
                cav.name(),
                cold.stats.numeric_factorizations,
                cold.stats.coarse_factorizations,
                warm.stats.numeric_factorizations,
                100.0 * cold.cavitated_fraction
            );
            let label = format!("{nx}x{ny}");
            group.bench_with_input(BenchmarkId::new(format!("{}-cold", cav.name()), &label), &(), |b, _| {
                b.iter(|| solver.solve(&problem(&h0, &model), Start::Cold).unwrap())
            });
            let mut flip = false;
            group.bench_with_input(BenchmarkId::new(format!("{}-warm", cav.name()), &label), &(), |b, _| {
                b.iter(|| {
                    flip = !flip;
                    solver.solve(&problem(if flip { &h1 } else { &h0 }, &model), Start::Warm).unwrap()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, factor_solve, steady);
criterion_main!(benches);
