//! The homogenised waviness factors against the production solver run on a
//! grid that resolves every groove (MODEL.md Section 5, VALIDATION.md "Flow
//! factors": "proved against a groove-resolving fine-grid solution").
//!
//! An incline slider (5 -> 10 um over 10 mm, converging) carries machining
//! grooves of amplitude A across the sliding direction. The resolved film has
//! the local gap `h(x) + w(x / lambda)` on 128 nodes per groove (the
//! friction's pressure-gradient term is taken from nodal differences, which
//! need that many nodes to resolve the jump of dp/dx at the sawtooth's drop:
//! with 32 per groove the friction stalls at a 1 % difference); the
//! homogenised film has the mean gap `h(x)` on 201 nodes and the waviness
//! model. Homogenisation is exact as lambda / L -> 0, so the difference in
//! load and in both friction forces must shrink as the grooves get finer,
//! and be small (below 1 %) with 160 grooves.

use pfric_reynolds::waviness::{WaveProfile, WavyFilmModel};
use pfric_reynolds::{
    Cavitation, FilmModel, FilmProblem, FilmSolver, FilmSummary, Grid, NodeField, Smooth, SolverOptions, Start, Storage,
};

const L: f64 = 0.01;
const MU: f64 = 0.01;

fn mean_gap(x: f64) -> f64 {
    10e-6 - 5e-6 * x / L
}

fn solve(nx: usize, gap: &[f64], model: &dyn FilmModel) -> FilmSummary {
    let grid = Grid::new(nx, 1, L, 1.0).unwrap();
    let mut s = FilmSolver::new(grid, SolverOptions { cavitation: Cavitation::None, ..Default::default() }).unwrap();
    let pb = FilmProblem {
        gap,
        viscosity: NodeField::Uniform(MU),
        speed: 2.0,
        storage: Storage::Squeeze(NodeField::Uniform(0.0)),
        boundary_pressure: 0.0,
        cavitation_pressure: 0.0,
        supply: None,
        model,
    };
    s.solve(&pb, Start::Cold).unwrap()
}

fn compare(profile: WaveProfile, amplitude: f64) {
    let wavy = WavyFilmModel::new(profile, amplitude, Smooth::default()).unwrap();
    let nx_h = 201;
    let grid_h = Grid::new(nx_h, 1, L, 1.0).unwrap();
    let gap_h: Vec<f64> = (0..nx_h).map(|i| mean_gap(grid_h.x(i))).collect();
    let homog = solve(nx_h, &gap_h, &wavy);
    let smooth = solve(nx_h, &gap_h, &Smooth::default());
    // The grooves must matter, or the test proves nothing.
    assert!((homog.load / smooth.load - 1.0).abs() > 0.05, "{profile:?}: waviness changes the load by too little");
    let mut diffs = vec![];
    for grooves in [20usize, 40, 80, 160] {
        let per = 128;
        let nx = grooves * per + 1;
        let grid = Grid::new(nx, 1, L, 1.0).unwrap();
        let lambda = L / grooves as f64;
        // Sample the wave at mid-cell phases so that the sawtooth's drop falls
        // between two nodes (on a face), where the solver treats it exactly.
        let gap: Vec<f64> = (0..nx)
            .map(|i| {
                let x = grid.x(i);
                let xi = (x / lambda + 0.5 / per as f64).rem_euclid(1.0);
                mean_gap(x) + wavy.wave(xi)
            })
            .collect();
        let r = solve(nx, &gap, &Smooth::default());
        diffs.push([
            (r.load - homog.load).abs() / homog.load,
            (r.friction_moving - homog.friction_moving).abs() / homog.friction_moving.abs(),
            (r.friction_stationary - homog.friction_stationary).abs() / homog.friction_stationary.abs(),
        ]);
    }
    for k in 0..3 {
        let d: Vec<f64> = diffs.iter().map(|d| d[k]).collect();
        assert!(d[3] < 0.01, "{profile:?} quantity {k}: {d:?}");
        assert!(d[3] < d[0], "{profile:?} quantity {k}: not converging {d:?}");
    }
}

#[test]
fn sawtooth_grooves_homogenise() {
    compare(WaveProfile::Sawtooth, 2e-6);
}

#[test]
fn sinusoidal_grooves_homogenise() {
    compare(WaveProfile::Sinusoid, 3e-6);
}
