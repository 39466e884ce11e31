//! The headline numbers of the references, pinned: the values the
//! production-solver comparisons rely on, printed with
//! `cargo test --release -p pfric-references -- --nocapture headline`. (Each
//! reference module's own tests hold its solution against quadrature or an
//! independent solver: closed forms against quadrature, the finite-slider
//! series against a 2-D finite-difference solution, the JFO references
//! against an independent finite-volume active-set solver, ...)

use crate::*;

#[test]
fn headline_reference_values() {
    // 1. Inclined slider, K = 2: W h0^2/(mu U L^2) = 6 (ln 2 - 2/3), peak at 2L/3.
    let s = InclinedSlider::new(2.0, 1.0, 1.0, 1.0, 1.0);
    assert!((s.load() - 0.158_883_083).abs() < 1e-9);
    assert!((s.x_max() - 2.0 / 3.0).abs() < 1e-15 && (s.p_max() - 0.25).abs() < 1e-15);
    // 2. Finite slider, K = 2, B/L = 1.
    let f = finite_slider_load(2.0, 1.0, 1.0, 1.0, 1.0, 1.0);
    assert!((f.load_coefficient - 0.069_276_48).abs() < 1e-8, "{f:?}");
    // 3. Cylinder on plane, flooded: x_c = 0.47513 a, W/L = 4.8950 mu u_mean R/h0.
    let c = CylinderPlane::flooded(1.0, 2.0, 0.0, 1.0, 1.0);
    assert!((c.gamma_c.tan() - 0.475_13).abs() < 1e-5 && (c.load_coefficient() - 4.894_97).abs() < 1e-5);
    // 4. Swift-Stieber long bearing at eps = 0.6.
    let j = long_journal(LongBearingBc::Reynolds, 0.6, 1.0, 1.0, 1.0, 1e-3);
    assert!((j.theta_end.to_degrees() - 213.078).abs() < 1e-3);
    // 6. Almqvist pocketed pad.
    let pad = PocketedPadJfo::almqvist();
    pad.verify(10_000).unwrap();
    let (pmax, xpmax) = pad.p_max();
    assert!((pmax - 475e3).abs() < 1e-6 && (xpmax - 5e-3).abs() < 1e-15);
    assert!((pad.x_reformation - 4.212_93e-3).abs() < 1e-8);
    println!("inclined slider K=2: Wbar = {:.9}", s.load());
    println!(
        "finite slider K=2 B/L=1: Wbar = {:.9} (side-leakage factor {:.5})",
        f.load_coefficient, f.side_leakage_factor
    );
    println!("cylinder: x_c/a = {:.6}, W h0/(L mu u_mean R) = {:.6}", c.gamma_c.tan(), c.load_coefficient());
    println!(
        "Swift-Stieber eps=0.6: theta_c = {:.3} deg, S = {:.5}, phi = {:.2} deg",
        j.theta_end.to_degrees(),
        j.sommerfeld,
        j.attitude_angle.to_degrees()
    );
    println!(
        "Almqvist pad: rupture {:.4} mm, reformation {:.4} mm, theta_cav {:.7}, p_max {:.1} kPa at {:.1} mm",
        pad.x_rupture * 1e3,
        pad.x_reformation * 1e3,
        pad.theta_cav,
        pmax / 1e3,
        xpmax * 1e3
    );
}
