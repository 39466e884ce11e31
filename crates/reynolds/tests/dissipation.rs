//! The viscous dissipation of a film whose gap changes by a large factor
//! within a few cells, and the work of its pressure on a deforming wall,
//! each against a closed form computed without the solver (MODEL.md
//! Section 4: every run reports its energy balance).
//!
//! The film is a skirt pressed against the liner at both ends while its
//! middle deflects away: `h = h_e + dh sin^2(pi x / L)`, 5 um at the ends
//! and 50 um in the middle, 40 mm long, one row across. The wall deforms
//! at `dh/dt = -v sin(pi x / L)` (the middle closing), no sliding. The
//! deformation rate is what the transient storage measures against a
//! reference gap, as the cycle's elastic squeeze does. With the flux
//! `h^3 / (12 mu) dp/dx = int_{L/2}^x dh/dt = v L cos(pi x / L) / pi`:
//!
//! ```text
//! dp/dx       = 12 mu v L cos(pi x / L) / (pi h^3),
//! dissipation = int h^3 / (12 mu) (dp/dx)^2 dx = -int p dh/dt dx  (by parts, ambient ends),
//! ```
//!
//! by adaptive Simpson quadrature (`pfric_references`, to 1e-12 of it).

use pfric_reynolds::{Cavitation, FilmProblem, FilmSolver, Grid, NodeField, Smooth, SolverOptions, Start, Storage};

const L: f64 = 0.04;
const MU: f64 = 0.01;
const H_EDGE: f64 = 5e-6;
const DH: f64 = 45e-6;
const V: f64 = 1e-3;
const DT: f64 = 1e-5;

fn gap(x: f64) -> f64 {
    H_EDGE + DH * (std::f64::consts::PI * x / L).sin().powi(2)
}

fn rate(x: f64) -> f64 {
    -V * (std::f64::consts::PI * x / L).sin()
}

/// The closed-form dissipation per unit width, W/m (about 763 W/m; the
/// quadrature's absolute tolerance 1e-9 W/m is 1e-12 of it).
fn reference() -> f64 {
    let phi = |x: f64| {
        let h = gap(x);
        let g = 12.0 * MU * V * L * (std::f64::consts::PI * x / L).cos() / (std::f64::consts::PI * h * h * h);
        h * h * h * g * g / (12.0 * MU)
    };
    pfric_references::numerics::adaptive_simpson(phi, 0.0, L, 1e-9)
}

/// One transient step on `nx` nodes: (summary, the nodal quadrature of
/// `dissipation_density` with the grid's trapezoid weights).
fn solve(nx: usize) -> (pfric_reynolds::FilmSummary, f64) {
    let grid = Grid::new(nx, 1, L, 1.0).unwrap();
    let mut solver =
        FilmSolver::new(grid, SolverOptions { cavitation: Cavitation::Jfo, tolerance: 1e-12, ..Default::default() })
            .unwrap();
    let model = Smooth::default();
    let h: Vec<f64> = (0..nx).map(|i| gap(grid.x(i))).collect();
    let before: Vec<f64> = (0..nx).map(|i| gap(grid.x(i)) - rate(grid.x(i)) * DT).collect();
    let full = vec![1.0; nx];
    let pb = FilmProblem {
        gap: &h,
        viscosity: NodeField::Uniform(MU),
        speed: 0.0,
        storage: Storage::Transient {
            dt: DT,
            rate: NodeField::Uniform(0.0),
            previous_fraction: &full,
            previous_volume: &before,
            reference_gap: Some(&before),
        },
        boundary_pressure: 0.0,
        cavitation_pressure: 0.0,
        supply: None,
        model: &model,
    };
    let s = solver.solve(&pb, Start::Cold).unwrap();
    let nodal = (0..nx).map(|i| grid.area_weight(i, 0) * solver.dissipation_density(i, 0)).sum();
    (s, nodal)
}

/// The squeeze power of the deforming wall, `-sum (p - p_b) d(theta h)/dt`
/// over the control volumes, and the dissipation both converge to the
/// closed form at second order (measured 4.7e-2, 3.6e-3, 9.6e-4, 2.4e-4 on
/// 11, 21, 41, 81 nodes: asked a fall of at least 3x per halving from 21
/// nodes on, and 1e-3 on 81), and they equal each other on every grid to
/// the solve's tolerance (1e-9): for a smooth film the face sum is the
/// scheme's own energy. The dissipation by nodal differences of the
/// pressure (the summary's until this test) misses by far more where the
/// gap changes by up to 2x between neighbouring nodes (measured 85 %, 19 %,
/// 4.6 %, 0.7 %; asked at least twice the face form's error on 11 and 21
/// nodes), as it did at the clamped ring-belt edge of the cycle's compliant
/// skirts (docs/grid-study.md).
#[test]
fn deforming_wall_work_equals_the_dissipation_of_the_profile() {
    let exact = reference();
    // By parts the dissipation equals the squeeze's work, -int p dh/dt:
    // the reference must be what the film is given to check.
    assert!(exact > 0.0);
    let mut errors = vec![];
    let mut nodal_errors = vec![];
    for nx in [11usize, 21, 41, 81] {
        let (s, nodal) = solve(nx);
        let rel = |v: f64| (v - exact).abs() / exact;
        assert!(
            (s.squeeze_power - s.dissipation).abs() < 1e-9 * exact,
            "nx {nx}: squeeze {} dissipation {}",
            s.squeeze_power,
            s.dissipation
        );
        errors.push(rel(s.dissipation));
        nodal_errors.push(rel(nodal));
        eprintln!("nx {nx}: face {:.3e} nodal {:.3e} (exact {exact:.6e} W/m)", rel(s.dissipation), rel(nodal));
    }
    assert!(errors[3] < 1e-3, "{errors:?}");
    for k in 1..3 {
        assert!(errors[k + 1] < errors[k] / 3.0, "{errors:?}");
    }
    for k in 0..2 {
        assert!(nodal_errors[k] > 2.0 * errors[k], "nx {}: nodal {nodal_errors:?} face {errors:?}", [11, 21][k]);
    }
}
