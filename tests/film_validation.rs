//! The film solver against the references of VALIDATION.md (film solver,
//! items 1-7), solved through `pfric film --json` exactly as a user would.
//! Each test names its reference, states its tolerance and why, and shows the
//! error falling with the grid (second order where the solution is smooth).
//!
//! The references are in the `pfric-references` crate (crates/references), derived independently
//! of the solver (closed forms, series, quadrature).

use crate::common::film_cases::{
    cavitated_zone, cylinder_case, cylinder_rupture, disk_case, film, film_file, journal_case, mass_residual, orders,
    pocket_case, rel, skirt_patch_path, slider_case, strip_case, MU,
};
use pfric_references::{
    finite_slider_load, long_journal, short_journal_ocvirk, squeeze_disk_load, squeeze_strip_load, CylinderPlane,
    InclinedSlider, LongBearingBc, PocketedPadJfo, RAIMONDI_BOYD_FULL_LD1,
};

/// VALIDATION 1: infinitely wide fixed-incline slider, K = 2 (Hamrock et al.
/// ch. 8). Load, peak pressure and both friction forces converge at second
/// order (observed order within 0.1 of 2); on 321 nodes the load and
/// frictions are within 4e-5 and the peak within 1e-5 (the nodal maximum of a
/// smooth peak is off by O(dx^2)); its position within half a node spacing.
#[test]
fn incline_slider_matches_closed_form_at_second_order() {
    let (l, h0, k, width) = (0.02, 10e-6, 2.0, 0.01);
    let r = InclinedSlider::new(k, l, 1.0, MU, h0);
    let mut err = [vec![], vec![], vec![], vec![], vec![]];
    for nx in [41, 81, 161, 321] {
        let run = film(&slider_case(nx, 1, l, width, k * h0, h0, "jfo"), None);
        err[0].push(rel(run.f("load_n"), r.load() * width));
        err[1].push(rel(run.f("friction_moving_n"), r.friction_moving() * width));
        // The whole axial force on the pad: its wall shear plus the pressure
        // on its incline, (K - 1) h0 W / L (momentum balance).
        err[2].push(rel(
            run.f("friction_stationary_n"),
            (r.friction_stationary() + r.pressure_force_x_on_stationary()) * width,
        ));
        err[4].push(rel(run.f("wall_shear_stationary_n"), r.friction_stationary() * width));
        err[3].push(rel(run.f("p_max_pa"), r.p_max()));
        let dx = l / (nx - 1) as f64;
        assert!((run.f("x_p_max_m") - r.x_max()).abs() <= 0.5 * dx + 1e-12, "nx {nx}");
        assert_eq!(run.f("cavitated_fraction"), 0.0);
    }
    for (name, e) in ["load", "friction moving", "axial force stationary", "wall shear stationary"]
        .iter()
        .zip(err[..3].iter().chain(&err[4..]))
    {
        for p in orders(e) {
            assert!((p - 2.0).abs() < 0.1, "{name}: orders {:?} errors {e:?}", orders(e));
        }
        assert!(e[3] < 4e-5, "{name}: {e:?}");
    }
    assert!(err[3][3] < 1e-5 && err[3][3] < err[3][0], "peak: {:?}", err[3]);
}

/// VALIDATION 2: finite plane slider with side leakage, K = 2, against the
/// Fourier-series solution (load known to 1e-9). Second order at B/L = 1
/// (error 2e-3 on 41 x 41, within 1e-3 on 81 x 81 nodes); within 5e-4 for
/// B/L = 1/2 and 2 on 161 nodes along x with square cells.
#[test]
fn finite_width_slider_matches_fourier_series() {
    let (l, h0, k) = (0.02, 10e-6, 2.0);
    let mut errs = vec![];
    for n in [21, 41, 81] {
        let reference = finite_slider_load(k, l, l, 1.0, MU, h0).load;
        let run = film(&slider_case(n, n, l, l, k * h0, h0, "none"), None);
        errs.push(rel(run.f("load_n"), reference));
    }
    for p in orders(&errs) {
        assert!((p - 2.0).abs() < 0.15, "orders {:?} errors {errs:?}", orders(&errs));
    }
    for ratio in [0.5, 2.0] {
        let b = ratio * l;
        let reference = finite_slider_load(k, l, b, 1.0, MU, h0).load;
        let ny = ((160.0 * ratio) as usize) + 1;
        let run = film(&slider_case(161, ny, l, b, k * h0, h0, "none"), None);
        let e = rel(run.f("load_n"), reference);
        assert!(e < 5e-4, "B/L = {ratio}: error {e}");
    }
    assert!(errs[2] < 1e-3, "{errs:?}");
}

/// VALIDATION 3: rigid cylinder on a plane, Reynolds exit condition. The
/// reference is the closed form with the inlet at the domain's edge
/// (x_in = 10 a, a = sqrt(2 R h0)); the fully flooded classical load
/// W/L = 4.896 mu u_mean R / h0 is approached as x_in grows (checked on the
/// reference). Both `reynolds` and `jfo` find the rupture within 1.5 node
/// spacings and the load within 0.3 % on 801 nodes, the error falling with
/// the grid (the free boundary makes the load converge at first order or
/// better: one node's worth of film is where the rupture lies).
#[test]
fn cylinder_plane_rupture_and_load() {
    let (radius, h0): (f64, f64) = (0.01, 1e-6);
    let a = (2.0 * radius * h0).sqrt();
    let (x_in, x_out) = (10.0 * a, 3.0 * a);
    let reference = CylinderPlane::finite_inlet(MU, 2.0, 0.0, radius, h0, x_in);
    let flooded = CylinderPlane::flooded(MU, 2.0, 0.0, radius, h0);
    // The classical number, from the flooded reference (u_mean = U/2 = 1 m/s).
    assert!((flooded.load_per_length() * h0 / (MU * 1.0 * radius) - 4.896).abs() < 2e-3);
    for cav in ["reynolds", "jfo"] {
        let mut errs = vec![];
        for nx in [201, 401, 801] {
            let run = film(&cylinder_case(nx, x_in, x_out, radius, h0, cav), None);
            let dx = (x_in + x_out) / (nx - 1) as f64;
            errs.push(rel(run.f("load_n") / 1e-3, reference.load_per_length()));
            let rupture = cylinder_rupture(&run, x_in, cav);
            assert!(
                (rupture - reference.x_rupture()).abs() <= 1.5 * dx,
                "{cav} nx {nx}: rupture {rupture:e} vs {:e} (dx {dx:e})",
                reference.x_rupture()
            );
        }
        assert!(errs[2] < 3e-3 && errs[2] < errs[0], "{cav}: {errs:?}");
    }
}

/// VALIDATION 4a: infinitely long journal bearing with the Reynolds
/// (Swift-Stieber) condition, eps = 0.6: Sommerfeld number and attitude angle
/// (closed form with the rupture angle found by root finding). Within 0.5 %
/// and 0.3 deg on 513 nodes, converging; `reynolds` and `jfo` agree (a
/// flooded JFO film ruptures where Swift-Stieber says).
#[test]
fn long_journal_swift_stieber() {
    let (radius, c, eps) = (0.025, 50e-6, 0.6);
    let omega = 10.0 / radius;
    let r = long_journal(LongBearingBc::Reynolds, eps, MU, omega, radius, c);
    for cav in ["reynolds", "jfo"] {
        let mut errs = vec![];
        for nx in [129, 257, 513] {
            let run = film(&journal_case(nx, 1, radius, 0.05, c, eps, cav), None);
            errs.push(rel(run.journal("sommerfeld"), r.sommerfeld));
            if nx == 513 {
                let phi = run.journal("attitude_deg");
                assert!(
                    (phi - r.attitude_angle.to_degrees()).abs() < 0.3,
                    "{cav}: {phi} vs {}",
                    r.attitude_angle.to_degrees()
                );
            }
        }
        assert!(errs[2] < 5e-3 && errs[2] < errs[0], "{cav}: {errs:?}");
    }
}

/// VALIDATION 4b: short-bearing (Ocvirk) theory is the L/D -> 0 limit of the
/// finite bearing with the half-Sommerfeld condition. At eps = 0.5 the finite
/// solution approaches Ocvirk's Sommerfeld number and attitude angle as L/D
/// falls: within 3 % at L/D = 1/8 and closer than at L/D = 1/4.
#[test]
fn short_journal_approaches_ocvirk() {
    let (radius, c, eps) = (0.025, 50e-6, 0.5);
    let omega = 10.0 / radius;
    let mut errs = vec![];
    for ld in [0.25, 0.125] {
        let length = ld * 2.0 * radius;
        let o = short_journal_ocvirk(eps, MU, omega, radius, c, length);
        let run = film(&journal_case(129, 33, radius, length, c, eps, "half-sommerfeld"), None);
        let e = rel(run.journal("sommerfeld"), o.sommerfeld);
        let dphi = (run.journal("attitude_deg") - o.attitude_angle.to_degrees()).abs();
        errs.push((e, dphi));
    }
    assert!(errs[1].0 < 0.03 && errs[1].0 < errs[0].0, "{errs:?}");
    assert!(errs[1].1 < 2.0 && errs[1].1 < errs[0].1, "{errs:?}");
}

/// VALIDATION 4c: finite journal bearing L/D = 1 against Raimondi and Boyd
/// (1958), Swift-Stieber condition. Their table has three significant figures
/// from a coarse relaxation solution; we agree within 3 % for
/// eps = 0.2 ... 0.8 on 129 x 49 nodes.
#[test]
fn finite_journal_matches_raimondi_boyd() {
    let (radius, c) = (0.025, 50e-6);
    for row in RAIMONDI_BOYD_FULL_LD1.iter().filter(|r| (0.15..=0.85).contains(&r.eps())) {
        let run = film(&journal_case(129, 49, radius, 2.0 * radius, c, row.eps(), "reynolds"), None);
        let e = rel(run.journal("sommerfeld"), row.sommerfeld);
        assert!(e < 0.03, "eps {}: S {} vs {} ({e})", row.eps(), run.journal("sommerfeld"), row.sommerfeld);
    }
}

/// VALIDATION 5a: squeezed parallel strip, W = mu B^3 V / h^3. The nodal
/// pressure is exact on any grid (a quadratic); the load's only error is the
/// trapezoidal rule's, second order, below 1e-4 on 161 nodes.
#[test]
fn squeezed_strip_load_is_second_order() {
    let (b, h, v) = (0.01, 5e-6, 1e-3);
    let mut errs = vec![];
    for nx in [41, 81, 161] {
        let toml = strip_case(nx, v);
        let run = film(&toml, None);
        errs.push(rel(run.f("load_n") / 1e-3, squeeze_strip_load(MU, b, h, v)));
        // Mass: the squeezed-out volume leaves through the two edges.
        let out = run.f("flow_out_x_start_m3_s") + run.f("flow_out_x_end_m3_s");
        assert!((out + run.f("storage_rate_m3_s")).abs() <= 1e-12 * out.abs(), "nx {nx}");
    }
    for p in orders(&errs) {
        assert!((p - 2.0).abs() < 0.1, "{errs:?}");
    }
    assert!(errs[2] < 1e-4, "{errs:?}");
}

/// VALIDATION 5b: squeezed circular disk, W = 3 pi mu R^4 V / (2 h^3). The
/// disk is cut out of a square grid by the legacy wetting mask (nodes whose
/// gap exceeds the oil layer are held at ambient pressure), so its edge is a
/// staircase up to half a node spacing off the circle: the load, which goes
/// as R^4, is off by at most about 4 (dx/2)/R, and the error falls (not
/// monotonically: it depends on how the nodes fall on the circle) to below
/// 1 % on 161 x 161 nodes.
#[test]
fn squeezed_disk_load_converges() {
    let (radius, h, v) = (0.01, 10e-6, 1e-3);
    let side = 2.2 * radius;
    let mut errs = vec![];
    let mut bounds = vec![];
    for n in [41, 81, 161] {
        let d = side / (n - 1) as f64;
        bounds.push(4.0 * 0.5 * d / radius);
        let (toml, csv) = disk_case(n, radius, v);
        let run = film(&toml, Some(&csv));
        errs.push(rel(run.f("load_n"), squeeze_disk_load(MU, radius, h, v)));
    }
    for (e, b) in errs.iter().zip(&bounds) {
        assert!(*e < *b, "error {e} above the staircase bound {b}: {errs:?}");
    }
    assert!(errs[2] < 0.01, "{errs:?}");
}

/// VALIDATION 6: the pocketed pad of Almqvist et al. (2014) with JFO
/// cavitation (p_cav = 50 kPa, ambient 100 kPa). Exact solution: rupture at
/// the pocket's leading step (2 mm), film fraction 0.1000417 in the ruptured
/// zone, reformation at 4.2129 mm, peak 475 kPa at the trailing step (5 mm).
/// On 4001 nodes: rupture and reformation within 2 node spacings, film
/// fraction within 0.2 %, peak within 0.5 %, errors falling with the grid
/// (the gap's steps make it first order).
#[test]
fn almqvist_pocketed_pad() {
    let r = PocketedPadJfo::almqvist();
    let (p_max, _) = r.p_max();
    let mut peak_errs = vec![];
    for nx in [1001, 2001, 4001] {
        let toml = pocket_case(nx);
        let run = film(&toml, None);
        let dx = 0.02 / (nx - 1) as f64;
        let (first, last, mid) = cavitated_zone(&run);
        assert!((first - r.x_rupture).abs() <= 2.0 * dx, "nx {nx}: rupture {first}");
        assert!((last - r.x_reformation).abs() <= 2.0 * dx, "nx {nx}: reformation {last} vs {}", r.x_reformation);
        assert!(rel(mid, r.theta_cav) < 2e-3 || nx < 4001, "theta {mid} vs {}", r.theta_cav);
        peak_errs.push(rel(run.f("p_max_pa"), p_max));
    }
    assert!(peak_errs[2] < 5e-3 && peak_errs[2] < peak_errs[0], "{peak_errs:?}");
}

/// VALIDATION 7: the starved, squeezed, cavitating skirt-like patch shipped
/// in cases/film: what leaves through the edges plus what is stored equals
/// zero to round-off (1e-9 of the gross flow; the solver's own region-by-
/// region check is in crates/reynolds/tests/film_solver.rs).
#[test]
fn shipped_skirt_patch_conserves_mass() {
    let v = film_file(&skirt_patch_path());
    let residual = mass_residual(&v);
    assert!(residual <= 1e-9, "net over gross flux {residual:e}");
    assert!(v["cavitated_fraction"].as_f64().unwrap() > 0.05, "the case must cavitate: {v}");
}
