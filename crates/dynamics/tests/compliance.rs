//! Verification of the skirt compliance against closed-form elastic solutions,
//! and of the FE interpolation and reciprocity (the modal form's test is in
//! src/compliance/modal.rs, as the modal form is compiled for tests only).
//!
//! Each acceptance test states its tolerance and prints the errors over a grid
//! sequence with the observed convergence order `log2(e_coarse / e_fine)`
//! (run with `--nocapture` to see them).

use pfric_dynamics::compliance::*;
use std::f64::consts::PI;

fn uniform(n: usize, p: f64) -> Vec<f64> {
    vec![p; n]
}

fn edges(top: EdgeSupport, bottom: EdgeSupport, sides: EdgeSupport) -> SkirtEdges {
    SkirtEdges { top, bottom, sides }
}

/// Orders log2(e_k / e_{k+1}) for halved spacings.
fn orders(errs: &[f64]) -> Vec<f64> {
    errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

fn report(name: &str, ns: &[usize], errs: &[f64]) {
    let o = orders(errs);
    for (k, (n, e)) in ns.iter().zip(errs).enumerate() {
        let ord = if k == 0 { String::from("   -") } else { format!("{:.3}", o[k - 1]) };
        println!("{name}: n = {n:4}  rel. error = {e:.3e}  order = {ord}");
    }
}

const D: f64 = 1000.0; // N m
const NU: f64 = 0.3;

// --- a. cantilever in cylindrical bending -----------------------------------

/// Clamped top, free bottom, no foundation, uniform q: tip w = q L^4 / (8 D)
/// with D = E t^3 / (12 (1 - nu^2)). Lumped loads make the scheme second
/// order (error h^2 / (3 L^2) from the tip's missing load moment).
/// Tolerance: 1e-3 at nx = 41, orders within 2 +- 0.1.
#[test]
fn a_cantilever_strip_tip_deflection_second_order() {
    let (l, b, q): (f64, f64, f64) = (0.1, 0.05, 1e5);
    let exact = q * l.powi(4) / (8.0 * D);
    let plate =
        PlateOnFoundation::new(D, NU, 0.0, edges(EdgeSupport::Clamped, EdgeSupport::Free, EdgeSupport::Free)).unwrap();
    let ns = [6, 11, 21, 41, 81];
    let mut errs = Vec::new();
    for &nx in &ns {
        let g = SkirtGrid::new(nx, 1, l, b).unwrap();
        let w = plate.deflection(&g, &uniform(g.len(), q)).unwrap();
        errs.push((w[nx - 1] - exact).abs() / exact);
    }
    report("cantilever strip", &ns, &errs);
    assert!(errs[3] < 1e-3, "{errs:?}");
    for o in orders(&errs) {
        assert!((o - 2.0).abs() < 0.1, "order {o}");
    }

    // The 2D plate with symmetry side edges is the same strip (exactly).
    let g1 = SkirtGrid::new(21, 1, l, b).unwrap();
    let w1 = plate.deflection(&g1, &uniform(21, q)).unwrap();
    let sym =
        PlateOnFoundation { edges: edges(EdgeSupport::Clamped, EdgeSupport::Free, EdgeSupport::Symmetric), ..plate };
    let g2 = SkirtGrid::new(21, 5, l, b).unwrap();
    let w2 = sym.deflection(&g2, &uniform(g2.len(), q)).unwrap();
    for j in 0..5 {
        for i in 0..21 {
            assert!((w2[g2.index(i, j)] - w1[i]).abs() < 1e-10 * exact);
        }
    }
    // (Free side edges with nu = 0 are cylindrical bending too, but there the
    // lumped side-edge loads lack the consistent edge moment q ds^2 / 12, an
    // O(ds^2) difference; not an exact identity, so not asserted here.)
}

// --- b. hoop-stress (foundation) limit ---------------------------------------

/// A long skirt strip under uniform pressure far from the ring belt deflects
/// as the hoop-stress solution w = p R^2 / (E t) (the free bottom edge is
/// compatible with the uniform state). The lumped load lacks the consistent
/// end moment q dz^2/12 at the free edge, which deflects it by
/// (beta dz)^2 / 6 of w_hoop: 1.67e-3 at beta dz = 0.1. Tolerance: 2e-3 at the
/// bottom edge, and everywhere beyond 6 / beta of the clamped top within 4e-3
/// (the e^-6 decay of the ring-belt disturbance).
#[test]
fn b_long_shell_hoop_stress_solution() {
    let shell = SkirtShell {
        edges: edges(EdgeSupport::Clamped, EdgeSupport::Free, EdgeSupport::Symmetric),
        ..SkirtShell::aluminium(0.076, 0.005)
    };
    let (p, r, t, e) = (1e6, 0.076, 0.005, 72e9);
    let w_hoop = p * r * r / (e * t);
    let beta = shell.decay_rate();
    let l = 14.0 / beta;
    let plate = shell.plate().unwrap();
    for (nx, ny) in [(141, 1), (141, 3)] {
        let g = SkirtGrid::new(nx, ny, l, 0.05).unwrap();
        let w = plate.deflection(&g, &uniform(g.len(), p)).unwrap();
        let bottom = (w[g.index(nx - 1, ny - 1)] - w_hoop).abs() / w_hoop;
        println!("hoop limit (ny = {ny}): w_hoop = {:.4} um, bottom rel. error {bottom:.2e}", w_hoop * 1e6);
        assert!(bottom < 2e-3, "{bottom}");
        for i in 0..nx {
            if beta * g.z(i) > 6.0 {
                assert!((w[g.index(i, 0)] - w_hoop).abs() < 4e-3 * w_hoop);
            }
        }
    }
    // The "support stiffness" simplification is the same limit, node by node.
    let g = SkirtGrid::new(5, 3, 0.09, 0.08).unwrap();
    let local = ComplianceMatrix::local_support(&g, shell.hoop_foundation_modulus()).unwrap();
    let mut dh = vec![0.0; g.len()];
    local.apply(&uniform(g.len(), p), &mut dh).unwrap();
    assert!(dh.iter().all(|d| (d - w_hoop).abs() < 1e-12 * w_hoop));
}

// --- c. beam on elastic foundation (Hetenyi) ---------------------------------

/// Semi-infinite strip clamped at z = 0 under uniform q (Hetenyi 1946):
/// w = (q/k) [1 - e^{-beta z} (cos beta z + sin beta z)], beta = (k / 4D)^(1/4).
/// The largest error sits at the far free end (the lumped load's missing end
/// moment, (beta dz)^2 / 6 of q/k); near the clamped end the Hermite elements
/// are fourth order. Tolerances: whole strip 2e-3 of q/k at beta dz = 0.1,
/// orders 2 +- 0.15; z < 8 / beta 1e-5 at beta dz = 0.1, orders > 3.5.
#[test]
fn c_hetenyi_clamped_semi_infinite_strip() {
    let k = 6e10;
    let beta = (k / (4.0 * D)).powf(0.25);
    let q = 1e6;
    let l = 32.0 / beta;
    let plate =
        PlateOnFoundation::new(D, NU, k, edges(EdgeSupport::Clamped, EdgeSupport::Free, EdgeSupport::Free)).unwrap();
    let ns = [81, 161, 321, 641];
    let (mut errs, mut near) = (Vec::new(), Vec::new());
    for &nx in &ns {
        let g = SkirtGrid::new(nx, 1, l, 0.05).unwrap();
        let w = plate.deflection(&g, &uniform(nx, q)).unwrap();
        let err = |i: usize| {
            let x = beta * g.z(i);
            let exact = q / k * (1.0 - (-x).exp() * (x.cos() + x.sin()));
            (w[i] - exact).abs() / (q / k)
        };
        errs.push((0..nx).map(err).fold(0.0, f64::max));
        near.push((0..nx).filter(|&i| beta * g.z(i) < 8.0).map(err).fold(0.0, f64::max));
    }
    report("Hetenyi clamped end, whole strip", &ns, &errs);
    report("Hetenyi clamped end, z < 8/beta", &ns, &near);
    assert!(errs[2] < 2e-3, "{errs:?}");
    for o in orders(&errs) {
        assert!((o - 2.0).abs() < 0.15, "order {o}");
    }
    assert!(near[2] < 1e-5, "{near:?}");
    for o in orders(&near) {
        assert!(o > 3.5, "order {o}");
    }
}

/// Line load P (N per metre of arc) far from the ends of a long strip:
/// w = P beta / (2 k). A point force needs no lumping, so the Hermite
/// elements show their fourth order. Tolerance: 1e-6 at beta dz = 0.125,
/// orders 4 +- 0.15.
#[test]
fn c_hetenyi_line_load_far_from_edges() {
    let k = 6e10;
    let beta = (k / (4.0 * D)).powf(0.25);
    let (p_line, b) = (1e4, 0.05);
    let exact = p_line * beta / (2.0 * k);
    let l = 24.0 / beta;
    let plate =
        PlateOnFoundation::new(D, NU, k, edges(EdgeSupport::Free, EdgeSupport::Free, EdgeSupport::Free)).unwrap();
    let ns = [49, 97, 193, 385];
    let mut errs = Vec::new();
    for &nx in &ns {
        let g = SkirtGrid::new(nx, 1, l, b).unwrap();
        let mut f = vec![0.0; nx];
        f[nx / 2] = p_line * b;
        let w = plate.deflection_under_forces(&g, &f).unwrap();
        errs.push((w[nx / 2] - exact).abs() / exact);
    }
    report("Hetenyi line load", &ns, &errs);
    assert!(errs[2] < 2e-6 && errs[3] < 1e-7, "{errs:?}");
    for o in orders(&errs) {
        assert!((o - 4.0).abs() < 0.15, "order {o}");
    }
}

// --- d. simply supported square plate (Navier) -------------------------------

fn navier_centre(q: f64, a: f64) -> f64 {
    let mut s = 0.0;
    for m in (1..400).step_by(2) {
        for n in (1..400).step_by(2) {
            let (mf, nf) = (m as f64, n as f64);
            // sin(m pi/2) sin(n pi/2) = (-1)^((m + n)/2 - 1) for odd m, n
            let sign = if ((m + n) / 2) % 2 == 1 { 1.0 } else { -1.0 };
            s += sign / (mf * nf * ((mf * mf + nf * nf) / (a * a)).powi(2));
        }
    }
    16.0 * q / (PI.powi(6) * D) * s
}

/// Simply supported square plate under uniform q: w_max = alpha q a^4 / D,
/// alpha = 0.00406 (Timoshenko & Woinowsky-Krieger Table 8, nu = 0.3), the
/// Navier double series. Tolerance: 2e-3 from the series at 33 x 33 nodes,
/// orders within 2 +- 0.15; the table's 3 digits within 0.1 %.
#[test]
fn d_simply_supported_square_plate_navier() {
    let (a, q): (f64, f64) = (0.1, 1e5);
    let exact = navier_centre(q, a);
    let alpha = exact * D / (q * a.powi(4));
    println!("Navier series alpha = {alpha:.7}");
    assert!((alpha - 0.00406).abs() < 0.000005);
    let ss = EdgeSupport::SimplySupported;
    let plate = PlateOnFoundation::new(D, NU, 0.0, edges(ss, ss, ss)).unwrap();
    let ns = [9, 17, 33, 65];
    let mut errs = Vec::new();
    for &n in &ns {
        let g = SkirtGrid::new(n, n, a, a).unwrap();
        let w = plate.deflection(&g, &uniform(g.len(), q)).unwrap();
        errs.push((w[g.index(n / 2, n / 2)] - exact).abs() / exact);
    }
    report("SS square plate", &ns, &errs);
    assert!(errs[2] < 2e-3, "{errs:?}");
    for o in orders(&errs) {
        assert!((o - 2.0).abs() < 0.15, "order {o}");
    }
}

// --- e. symmetry, positive definiteness, reciprocity -------------------------

fn skirt_grid(nx: usize, ny: usize) -> SkirtGrid {
    let r: f64 = 0.076;
    SkirtGrid::new(nx, ny, 0.09, r * 65f64.to_radians()).unwrap()
}

/// Maxwell-Betti: the deflection at node a under a unit force at node b equals
/// the deflection at b under a unit force at a (raw solves, before any
/// symmetrisation), to 1e-10; C = G diag(A) matches a direct solve.
#[test]
fn e_reciprocity_symmetry_positive_definite() {
    let g = skirt_grid(13, 9);
    let shell = SkirtShell::aluminium(0.076, 0.005);
    let plate = shell.plate().unwrap();
    let n = g.len();
    let pairs = [(g.index(5, 4), g.index(12, 1)), (g.index(3, 2), g.index(9, 7)), (g.index(12, 4), g.index(12, 5))];
    for (a, b) in pairs {
        let mut fa = vec![0.0; n];
        fa[a] = 1.0;
        let mut fb = vec![0.0; n];
        fb[b] = 1.0;
        let wa = plate.deflection_under_forces(&g, &fa).unwrap();
        let wb = plate.deflection_under_forces(&g, &fb).unwrap();
        let scale = wa[a].max(wb[b]);
        assert!((wa[b] - wb[a]).abs() < 1e-10 * scale, "{} vs {}", wa[b], wb[a]);
    }
    let c = shell.compliance(&g).unwrap();
    assert!(c.is_symmetric(1e-15));
    let p: Vec<f64> = (0..n).map(|i| 1e6 * (1.0 + 0.3 * (i as f64 * 0.37).sin())).collect();
    let mut dh = vec![0.0; n];
    c.apply(&p, &mut dh).unwrap();
    let direct = plate.deflection(&g, &p).unwrap();
    let scale = direct.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (x, y) in dh.iter().zip(&direct) {
        assert!((x - y).abs() < 1e-10 * scale);
    }
    // The ring-belt nodes and the pin-boss nodes do not move.
    for j in 0..g.ny {
        assert_eq!(c.diagonal()[g.index(0, j)], 0.0);
    }
    // G positive definite on the free nodes: src/compliance/modal.rs
    // (`positive_definite_on_free_nodes`), where the eigen-decomposition lives.
}

#[test]
fn unsupported_structure_is_an_error() {
    let f = EdgeSupport::Free;
    let plate = PlateOnFoundation::new(D, NU, 0.0, edges(f, f, f)).unwrap();
    let g = SkirtGrid::new(5, 4, 0.1, 0.1).unwrap();
    assert!(matches!(plate.compliance(&g), Err(ComplianceError::Unsupported { .. })));
    // With the hoop foundation a free panel is held.
    let held = PlateOnFoundation { foundation_pa_per_m: 1e10, ..plate };
    assert!(held.compliance(&g).is_ok());
}

// --- 2. FE compliance interpolated onto the grid ------------------------------

#[test]
fn fe_nodes_coinciding_with_grid_reproduce_exactly() {
    let g = skirt_grid(9, 7);
    let c = SkirtShell::aluminium(0.076, 0.005).compliance(&g).unwrap();
    let n = g.len();
    let (z, s) = g.node_coordinates();
    // FE nodes in a shuffled order (a permutation), force-based matrix.
    let perm: Vec<usize> = (0..n).map(|k| (k * 17 + 5) % n).collect();
    let fz: Vec<f64> = perm.iter().map(|&k| z[k]).collect();
    let fs: Vec<f64> = perm.iter().map(|&k| s[k]).collect();
    let mut gfe = vec![0.0; n * n];
    for a in 0..n {
        for b in 0..n {
            gfe[a * n + b] = c.force_based(perm[a], perm[b]);
        }
    }
    let (ci, method) = ComplianceMatrix::from_fe(&g, &fz, &fs, &gfe, 0.0).unwrap();
    assert_eq!(method, InterpolationMethod::Bilinear);
    let scale = c.diagonal().iter().cloned().fold(0.0, f64::max);
    for (x, y) in ci.as_row_major().iter().zip(c.as_row_major()) {
        assert!((x - y).abs() <= 1e-15 * scale);
    }
    // Scattered FE nodes that include the grid nodes (plus extra nodes in
    // between): the grid values are still taken exactly.
    let mut sz = fz.clone();
    let mut ss = fs.clone();
    sz.push(0.0123);
    ss.push(0.004);
    sz.push(0.0456);
    ss.push(-0.011);
    let m = sz.len();
    let mut gs = vec![0.0; m * m];
    for a in 0..m {
        for b in 0..m {
            gs[a * m + b] = if a < n && b < n {
                gfe[a * n + b]
            } else if a == b {
                1e-9
            } else {
                0.0
            };
        }
    }
    let (cs, method) = ComplianceMatrix::from_fe(&g, &sz, &ss, &gs, 0.0).unwrap();
    assert_eq!(method, InterpolationMethod::NearestTriangle);
    for (x, y) in cs.as_row_major().iter().zip(c.as_row_major()) {
        assert!((x - y).abs() <= 1e-15 * scale);
    }
}

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn fe_interpolation_is_exact_for_linear_fields_and_energy_conjugate() {
    let g = skirt_grid(17, 11);
    let (z, s) = g.node_coordinates();
    let half_b = 0.5 * g.arc_width_m;
    let lin = |z: f64, s: f64| 3e-6 + 2e-4 * z - 5e-4 * s;
    // Structured, coarser, non-uniform FE node grid covering the skirt.
    let zs = [0.0, 0.012, 0.03, 0.05, 0.071, 0.09];
    let ss = [-half_b, -0.02, 0.003, 0.025, half_b];
    let (mut fz, mut fs) = (Vec::new(), Vec::new());
    for &a in &zs {
        for &b in &ss {
            fz.push(a);
            fs.push(b);
        }
    }
    // Scattered FE nodes: random points plus the four corners.
    let mut seed = 7u64;
    let (mut rz, mut rs) = (vec![0.0, 0.09, 0.0, 0.09], vec![-half_b, -half_b, half_b, half_b]);
    for _ in 0..60 {
        rz.push(0.09 * lcg(&mut seed));
        rs.push(half_b * (2.0 * lcg(&mut seed) - 1.0));
    }
    for (fz, fs, method) in
        [(&fz, &fs, InterpolationMethod::Bilinear), (&rz, &rs, InterpolationMethod::NearestTriangle)]
    {
        let w = InterpolationWeights::new(fz, fs, &z, &s, 1e-3).unwrap();
        assert_eq!(w.method(), method);
        let u_fe: Vec<f64> = fz.iter().zip(fs.iter()).map(|(&a, &b)| lin(a, b)).collect();
        let mut u = vec![0.0; g.len()];
        w.interpolate(&u_fe, &mut u).unwrap();
        for k in 0..g.len() {
            assert!(
                (u[k] - lin(z[k], s[k])).abs() < 1e-12 * 3e-6,
                "{method:?} node {k}: {} vs {}, {:?}",
                u[k],
                lin(z[k], s[k]),
                w.row(k)
            );
        }
        // Energy-conjugate pair and force conservation.
        let f: Vec<f64> = (0..g.len()).map(|_| lcg(&mut seed) - 0.3).collect();
        let v: Vec<f64> = (0..fz.len()).map(|_| lcg(&mut seed)).collect();
        let mut ffe = vec![0.0; fz.len()];
        w.spread(&f, &mut ffe).unwrap();
        let mut wv = vec![0.0; g.len()];
        w.interpolate(&v, &mut wv).unwrap();
        let lhs: f64 = ffe.iter().zip(&v).map(|(a, b)| a * b).sum();
        let rhs: f64 = f.iter().zip(&wv).map(|(a, b)| a * b).sum();
        assert!((lhs - rhs).abs() < 1e-12 * lhs.abs().max(1.0));
        assert!((ffe.iter().sum::<f64>() - f.iter().sum::<f64>()).abs() < 1e-12 * g.len() as f64);
        // A symmetric FE matrix stays symmetric in the force-based form.
        let m = fz.len();
        let mut gfe = vec![0.0; m * m];
        for a in 0..m {
            for b in 0..m {
                let d2 = (fz[a] - fz[b]).powi(2) + (fs[a] - fs[b]).powi(2);
                gfe[a * m + b] = 1e-9 * (-d2 / 4e-4).exp();
            }
        }
        let (c, _) = ComplianceMatrix::from_fe(&g, fz, fs, &gfe, 1e-3).unwrap();
        assert!(c.reciprocity_defect() < 1e-14, "{}", c.reciprocity_defect());
    }
    // Film nodes outside the FE nodes are refused.
    let short: Vec<f64> = fz.iter().map(|v| v * 0.5).collect();
    assert!(matches!(
        InterpolationWeights::new(&short, &fs, &z, &s, 1e-3),
        Err(ComplianceError::OutsideFeNodes { .. })
    ));
}

/// A coarse "FE" matrix (the built-in model on an 11 x 7 grid) interpolated
/// onto a 21 x 13 film grid. For a uniform film pressure the spread forces are
/// the coarse grid's own nodal loads (the transpose of bilinear interpolation
/// integrates the coarse hat functions exactly), so the film deflection is
/// the bilinear interpolant of the coarse solution (tolerance 1e-12). The
/// difference from the model built on the fine grid is the coarse model's
/// own discretisation error (printed).
#[test]
fn coarse_fe_matrix_onto_fine_grid() {
    let shell = SkirtShell::aluminium(0.076, 0.005);
    let coarse = skirt_grid(11, 7);
    let fine = skirt_grid(21, 13);
    let cc = shell.compliance(&coarse).unwrap();
    let m = coarse.len();
    let gfe: Vec<f64> = (0..m * m).map(|k| cc.force_based(k / m, k % m)).collect();
    let (ci, method) = ComplianceMatrix::from_fe(&fine, cc.node_z(), cc.node_s(), &gfe, 0.0).unwrap();
    assert_eq!(method, InterpolationMethod::Bilinear);
    assert!(ci.is_symmetric(1e-14));
    let p = uniform(fine.len(), 1e6);
    let mut a = vec![0.0; fine.len()];
    ci.apply(&p, &mut a).unwrap();
    let mut wc = vec![0.0; m];
    cc.apply(&uniform(m, 1e6), &mut wc).unwrap();
    let (fz, fs) = fine.node_coordinates();
    let w = InterpolationWeights::new(cc.node_z(), cc.node_s(), &fz, &fs, 0.0).unwrap();
    let mut interp = vec![0.0; fine.len()];
    w.interpolate(&wc, &mut interp).unwrap();
    let wmax = interp.iter().cloned().fold(0.0, f64::max);
    for (x, y) in a.iter().zip(&interp) {
        assert!((x - y).abs() < 1e-12 * wmax);
    }
    let cf = shell.compliance(&fine).unwrap();
    let mut b = vec![0.0; fine.len()];
    cf.apply(&p, &mut b).unwrap();
    let bmax = b.iter().cloned().fold(0.0, f64::max);
    let err = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / bmax;
    println!(
        "coarse FE (11x7) onto 21x13: max dh {:.3} um vs fine model {:.3} um, max diff {err:.3e} of max",
        wmax * 1e6,
        bmax * 1e6
    );
    assert!(err < 0.1, "{err}");
}

// --- magnitudes and timing ---------------------------------------------------

/// Waukesha-sized aluminium skirt (R = 76 mm, L_s = 90 mm, 65 deg arc) under a
/// uniform 1 MPa, on the 40 x 24 grid; prints the build time.
#[test]
fn waukesha_skirt_magnitude_and_timing() {
    let r = 0.076;
    let g = SkirtGrid::new(40, 24, 0.09, r * 65f64.to_radians()).unwrap();
    let p = uniform(g.len(), 1e6);
    for (t, sides) in [
        (0.005, EdgeSupport::SimplySupported),
        (0.005, EdgeSupport::Clamped),
        (0.004, EdgeSupport::SimplySupported),
        (0.006, EdgeSupport::SimplySupported),
    ] {
        let shell = SkirtShell { edges: SkirtEdges { sides, ..SkirtEdges::default() }, ..SkirtShell::aluminium(r, t) };
        let start = std::time::Instant::now();
        let c = shell.compliance(&g).unwrap();
        let el = start.elapsed();
        let mut dh = vec![0.0; g.len()];
        c.apply(&p, &mut dh).unwrap();
        let max = dh.iter().cloned().fold(0.0, f64::max);
        let mid = dh[g.index(g.nx / 2, g.ny / 2)];
        let bottom = dh[g.index(g.nx - 1, g.ny / 2)];
        let hoop = 1e6 * r * r / (shell.youngs_modulus_pa * t);
        println!(
            "t = {:.0} mm, sides {sides:?}: max dh {:.2} um, mid-skirt {:.2} um, bottom centre {:.2} um, \
             hoop p R^2/(E t) {:.2} um, 1/beta {:.1} mm; C (960 nodes) built in {el:.2?}",
            t * 1e3,
            max * 1e6,
            mid * 1e6,
            bottom * 1e6,
            hoop * 1e6,
            1e3 / shell.decay_rate()
        );
        assert!(max > 0.2 * hoop && max < 3.0 * hoop);
        assert!(el.as_secs_f64() < 30.0);
    }
}
