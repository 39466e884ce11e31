//! The transient JFO film (`Storage::Transient`): oil is neither created nor
//! destroyed. The reference is a count: the oil let in and out through the
//! film's edges, summed over the steps, against the oil the film holds node
//! by node at the start and at the end (MODEL.md Section 4; VALIDATION.md
//! film solver, item 7).

use pfric_reynolds::{
    Cavitation, FilmProblem, FilmSolver, FilmSummary, Grid, NodeField, Smooth, SolverOptions, Storage,
};

const MU: f64 = 0.01;

/// A starved, converging skirt-like patch (40 x 30 mm, 12 -> 6 um plus a
/// parabolic crown across) that closes and opens again over 40 steps.
struct Patch {
    grid: Grid,
    base: Vec<f64>,
}

impl Patch {
    fn new() -> Self {
        let grid = Grid::new(41, 21, 0.04, 0.03).unwrap();
        let mut base = vec![0.0; grid.len()];
        for j in 0..grid.ny {
            for i in 0..grid.nx {
                let (x, y) = (grid.x(i) / 0.04, grid.y(j) / 0.03 - 0.5);
                base[grid.index(i, j)] = 12e-6 - 6e-6 * x + 8e-6 * y * y;
            }
        }
        Self { grid, base }
    }

    /// The gap moved by `offset` (m). The tests move it piecewise linearly
    /// in time with kinks on step ends, so a step's gap change is exactly its
    /// end rate times the step, as the transient storage takes it.
    fn gap(&self, offset: f64) -> Vec<f64> {
        self.base.iter().map(|h| h + offset).collect()
    }
}

fn solve_steps(
    supply: Option<f64>,
    offsets: &[f64],
    dt: f64,
    pressures: (f64, f64),
) -> (f64, f64, f64, f64, Vec<FilmSummary>) {
    let patch = Patch::new();
    let mut solver = FilmSolver::new(
        patch.grid,
        SolverOptions { cavitation: Cavitation::Jfo, tolerance: 1e-12, ..Default::default() },
    )
    .unwrap();
    let model = Smooth::default();
    let n = patch.grid.len();
    let gap0 = patch.gap(offsets[0]);
    let steady = FilmProblem {
        gap: &gap0,
        viscosity: NodeField::Uniform(MU),
        speed: 5.0,
        storage: Storage::Squeeze(NodeField::Uniform(0.0)),
        boundary_pressure: pressures.0,
        cavitation_pressure: pressures.1,
        supply,
        model: &model,
    };
    let first = solver.solve(&steady, pfric_reynolds::Start::Cold).unwrap();
    let (mut fraction, mut volume) = (vec![0.0; n], vec![0.0; n]);
    let (mut oil_in, mut oil_out) = (0.0, 0.0);
    let mut summaries = vec![];
    for w in offsets.windows(2) {
        solver.oil_state(&mut fraction, &mut volume);
        let gap = patch.gap(w[1]);
        let rate = (w[1] - w[0]) / dt;
        let pb = FilmProblem {
            gap: &gap,
            storage: Storage::Transient {
                dt,
                rate: NodeField::Uniform(rate),
                previous_fraction: &fraction,
                previous_volume: &volume,
                reference_gap: None,
            },
            ..steady
        };
        let s = solver.solve(&pb, pfric_reynolds::Start::Warm).unwrap();
        oil_in += s.flows.total_in * dt;
        oil_out += s.flows.total_out * dt;
        summaries.push(s);
    }
    let last = summaries.last().unwrap().oil_volume;
    (first.oil_volume, last, oil_in, oil_out, summaries)
}

/// A starved patch (4 um layer) squeezed shut by 4 um and opened again,
/// piecewise linearly: the film ruptures, fills and empties. The oil count
/// closes to round-off (1e-12 of the oil through), while a closing ruptured
/// film really changes its content (the test would be empty otherwise).
#[test]
fn squeezed_partly_filled_film_keeps_its_oil() {
    let steps = 40;
    let offsets: Vec<f64> = (0..=steps)
        .map(|k| {
            let s = k as f64 / steps as f64;
            -4e-6 * (1.0 - (2.0 * s - 1.0).abs())
        })
        .collect();
    let (start, end, oil_in, oil_out, summaries) = solve_steps(Some(4e-6), &offsets, 2e-4, (1e5, 0.9e5));
    assert!(summaries.iter().any(|s| s.cavitated_fraction > 0.1), "the film must be partly filled");
    let stored: Vec<f64> = summaries.iter().map(|s| s.oil_volume).collect();
    let swing = stored.iter().fold(0.0f64, |m, v| m.max((v - start).abs()));
    assert!(swing > 1e-3 * start, "the content must change: {swing:e} of {start:e}");
    let imbalance = oil_in - oil_out - (end - start);
    assert!(imbalance.abs() < 1e-12 * oil_in.max(oil_out), "in {oil_in:e} out {oil_out:e} stored {:e}", end - start);
}

/// A dry patch (no supply) squeezed shut stays dry: no oil, no load, at
/// every step.
#[test]
fn dry_film_stays_dry_when_squeezed() {
    let offsets: Vec<f64> = (0..=10).map(|k| -0.4e-6 * k as f64).collect();
    let (start, end, oil_in, oil_out, summaries) = solve_steps(Some(0.0), &offsets, 2e-4, (0.0, 0.0));
    assert!(start.abs() < 1e-15, "{start:e}");
    assert!(end.abs() < 1e-15, "{end:e}");
    assert!(oil_in == 0.0 && oil_out.abs() < 1e-18, "{oil_in} {oil_out}");
    assert!(
        summaries.iter().all(|s| s.load.abs() < 1e-9),
        "{:?}",
        summaries.iter().map(|s| s.load).collect::<Vec<_>>()
    );
}
