//! Momentum, mass and energy balance of single films, through `pfric film
//! --json` as a user runs it, each against a reference computed without the
//! solver (closed forms, a groove-resolved film, quadrature of the velocity
//! profile). MODEL.md Sections 4-5; issue "friction that obeys momentum, mass
//! and energy balance".

use crate::common::film_cases::{film, rel, MU};
use pfric_references::InclinedSlider;

/// The incline of the issue: h 20 -> 10 um over 40 mm, 60 mm wide, 10 m/s.
fn incline_case(nx: usize, cavitation: &str, supply_um: Option<f64>) -> String {
    let supply = supply_um.map_or(String::new(), |h| format!("[supply]\noil_film_um = {h}\n"));
    format!(
        "[grid]\nlength_mm = 40.0\nwidth_mm = 60.0\nnx = {nx}\nny = 1\n\
         [gap]\nkind = \"incline\"\nh_inlet_um = 20.0\nh_outlet_um = 10.0\n\
         [motion]\nspeed_m_s = 10.0\n[oil]\nviscosity_pa_s = {MU}\n{supply}\
         [solver]\ncavitation = \"{cavitation}\"\ntolerance = 1e-12\nmax_iterations = 1000\n"
    )
}

const WIDTH: f64 = 0.06;

/// Momentum, item 1 of the issue: on the incline the liner's force is the
/// closed form (18.542 N), and the whole axial force on the pad (its wall
/// shear, 14.729 N, plus the pressure on its slope, W dh / L) is minus the
/// liner's within 0.1 % (the bar; the discrete sum of
/// d(h p)/dx is second order, 1e-4 on 201 nodes). The wall shear alone,
/// the old friction, misses a fifth of it.
#[test]
fn incline_axial_forces_balance() {
    let r = InclinedSlider::new(2.0, 0.04, 10.0, MU, 10e-6);
    let run = film(&incline_case(201, "none", None), None);
    let liner = run.f("friction_moving_n");
    assert!(rel(liner, r.friction_moving() * WIDTH) < 1e-3, "liner {liner} vs {}", r.friction_moving() * WIDTH);
    assert!((liner + 18.542).abs() < 0.01, "{liner}");
    let pad = run.f("friction_stationary_n");
    assert!(rel(pad, -liner) < 1e-3, "pad {pad} liner {liner}");
    let expected_pad = (r.friction_stationary() + r.pressure_force_x_on_stationary()) * WIDTH;
    assert!(rel(pad, expected_pad) < 1e-3, "{pad} {expected_pad}");
    let wall = run.f("wall_shear_stationary_n");
    assert!(rel(wall, r.friction_stationary() * WIDTH) < 1e-3 && (wall - 14.729).abs() < 0.01, "{wall}");
    assert!(run.f("momentum_balance").abs() < 1e-3);
}

/// Energy: the friction power `-F_liner U` equals the viscous dissipation
/// `int mu U^2/h + h^3 p'^2 / (12 mu) dx` of the analytic incline, by
/// composite Simpson quadrature of the closed-form pressure gradient
/// (20 000 panels: 1e-12), within 1e-3 on 201 nodes (second order: the
/// solver's dissipation is a nodal quadrature of its own profile), and the
/// reported balance agrees.
#[test]
fn incline_dissipation_matches_quadrature_of_the_profile() {
    let r = InclinedSlider::new(2.0, 0.04, 10.0, MU, 10e-6);
    let n = 20_000;
    let dx = 0.04 / n as f64;
    let phi = |x: f64| {
        let h = r.gap(x);
        let g = r.dpdx(x);
        MU * 100.0 / h + h * h * h * g * g / (12.0 * MU)
    };
    let simpson = (0..=n)
        .map(|i| {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * phi(i as f64 * dx)
        })
        .sum::<f64>()
        * dx
        / 3.0;
    let reference = simpson * WIDTH;
    // The closed form: dissipation = friction power on a steady film.
    assert!(rel(reference, -r.friction_moving() * WIDTH * 10.0) < 1e-9, "{reference}");
    let mut errors = vec![];
    for nx in [101, 201] {
        let run = film(&incline_case(nx, "none", None), None);
        errors.push(rel(run.f("dissipation_w"), reference));
        assert!(run.f("energy_balance").abs() < 1e-3, "nx {nx}: {}", run.f("energy_balance"));
    }
    assert!(errors[1] < 1e-3 && errors[1] < 0.3 * errors[0], "{errors:?}");
}

/// The periodic Couette film with 10 um sawtooth grooves on a 20 um gap.
fn couette_case(resolved: Option<usize>) -> (String, Option<String>) {
    let (nx, gap, waviness) = match resolved {
        None => (
            201,
            "kind = \"uniform\"\nh_um = 20.0\n".to_string(),
            "[waviness]\nprofile = \"sawtooth\"\namplitude_um = 10.0\n",
        ),
        Some(n) => (n, "kind = \"file\"\nfile = \"gap.csv\"\n".to_string(), ""),
    };
    let text = format!(
        "[grid]\nlength_mm = 10.0\nwidth_mm = 10.0\nnx = {nx}\nny = 1\nperiodic_x = true\n[gap]\n{gap}\
         [motion]\nspeed_m_s = 10.0\n[oil]\nviscosity_pa_s = {MU}\n{waviness}\
         [solver]\ncavitation = \"none\"\ntolerance = 1e-12\n"
    );
    let csv = resolved.map(|n| {
        // 20 grooves of 0.5 mm resolved node by node, sampled at mid-cell
        // phases so the sawtooth's drop falls between two nodes.
        let grooves = 20.0;
        let values: Vec<String> = (0..n)
            .map(|i| {
                let x = i as f64 / (n - 1) as f64;
                let per = (n - 1) as f64 / grooves;
                let xi = (x * grooves + 0.5 / per).rem_euclid(1.0);
                format!("{}", 20.0 + 10.0 * (2.0 * xi - 1.0))
            })
            .collect();
        values.join(",") + "\n"
    });
    (text, csv)
}

/// The closed form of the grooved Couette film (no mean pressure gradient,
/// local gap uniform on [10, 30] um): tau_liner = -mu U (4 <1/h> - 3
/// <h^-2>^2 / <h^-3>), the wall shear of the grooved surface
/// mu U (3 <h^-2>^2/<h^-3> - 2 <1/h>), over 10 x 10 mm.
fn couette_closed_form() -> (f64, f64) {
    let (lo, hi): (f64, f64) = (10e-6, 30e-6);
    let w1 = (hi / lo).ln() / (hi - lo);
    let w2 = (1.0 / lo - 1.0 / hi) / (hi - lo);
    let w3 = 0.5 * (1.0 / (lo * lo) - 1.0 / (hi * hi)) / (hi - lo);
    let (mu_u, area) = (MU * 10.0, 1e-4);
    (-mu_u * (4.0 * w1 - 3.0 * w2 * w2 / w3) * area, mu_u * (3.0 * w2 * w2 / w3 - 2.0 * w1) * area)
}

/// Momentum, item 1: the grooved Couette film. The liner feels -0.6972 N;
/// the grooved surface's wall shear is only +0.4014 N, the rest is the
/// pressure on the groove flanks. Three independent computations agree:
/// the closed form, the homogenised film (flank model) and a groove-resolved
/// film whose flank force is `-p dh/dx` of its resolved gap. Tolerances: the
/// homogenised film is exact to its quadrature (1e-9); the resolved one is
/// about first order in the groove resolution (the drop of the sawtooth
/// sits on one face; 128 nodes a groove: within 2 %).
#[test]
fn grooved_couette_film_balances_through_its_flanks() {
    let (liner_ref, wall_ref) = couette_closed_form();
    assert!((liner_ref + 0.6972).abs() < 1e-4 && (wall_ref - 0.4014).abs() < 1e-4, "{liner_ref} {wall_ref}");
    let (text, _) = couette_case(None);
    let homog = film(&text, None);
    assert!(rel(homog.f("friction_moving_n"), liner_ref) < 1e-9);
    assert!(rel(homog.f("wall_shear_stationary_n"), wall_ref) < 1e-9);
    assert!(rel(homog.f("friction_stationary_n"), -liner_ref) < 1e-9);
    let (mut errors, mut energy) = (vec![], vec![]);
    for per in [64, 128] {
        let n = 20 * per + 1;
        let (text, csv) = couette_case(Some(n));
        let resolved = film(&text, csv.as_deref());
        let (liner, pad) = (resolved.f("friction_moving_n"), resolved.f("friction_stationary_n"));
        errors.push(rel(liner, liner_ref));
        assert!(rel(pad, -liner) < 1e-3, "{per} a groove: pad {pad}, liner {liner}");
        assert!(rel(pad, homog.f("friction_stationary_n")) < 0.03, "{per} a groove: {pad}");
        energy.push(resolved.f("energy_balance").abs());
    }
    assert!(errors[1] < 0.02 && errors[1] < errors[0], "{errors:?}");
    // The resolved film's friction takes p' from nodal differences across
    // the sawtooth's drop: first order in the groove resolution (measured
    // -1.3e-2 and -6.6e-3 with 64 and 128 nodes a groove; the dissipation's
    // pressure part is summed over the faces, where the drop sits).
    assert!(energy[1] < 0.01 && energy[1] < 0.7 * energy[0], "{energy:?}");
    assert!(homog.f("energy_balance").abs() < 1e-9, "{}", homog.f("energy_balance"));
}

/// Mass, item 2: a closing film (uniform 20 um, 40 x 60 mm, 10 m/s,
/// squeeze -0.01 m/s) with no oil supplied holds no oil, so it carries no
/// load, shears nothing and nothing flows out (the old storage expelled
/// oil at the full squeeze rate and reported 27-48 kN).
#[test]
fn dry_closing_film_carries_nothing() {
    let text = format!(
        "[grid]\nlength_mm = 40.0\nwidth_mm = 60.0\nnx = 41\nny = 31\n[gap]\nkind = \"uniform\"\nh_um = 20.0\n\
         [motion]\nspeed_m_s = 10.0\nsqueeze_m_s = -0.01\n[oil]\nviscosity_pa_s = {MU}\n\
         [pressure]\nboundary_pa = 0.0\ncavitation_pa = 0.0\n[supply]\noil_film_um = 0.0\n\
         [solver]\ncavitation = \"jfo\"\n"
    );
    let run = film(&text, None);
    assert_eq!(run.f("load_n"), 0.0);
    assert_eq!(run.f("friction_moving_n"), 0.0);
    assert!(run.f("flow_out_m3_s").abs() < 1e-12, "{}", run.f("flow_out_m3_s"));
}

/// The starved inlet, item 4: a 6 um layer on the liner meets the incline
/// where the full film's flux `U h0 K'/(K'+1)` equals the supply `U h_oil`,
/// K' = h_oil / (h0 - h_oil) = 1.5: at mid-length. Ahead of that meniscus the
/// layer rides on the liner and touches nothing; the film is an incline
/// slider with K = 1.5 over the second half (closed form). The liner's force
/// is that slider's friction alone, within 0.5 % (the meniscus is resolved to
/// a cell; the error halves with the grid); charging the layer `theta mu U /
/// h` would add 40 % of it.
#[test]
fn starved_inlet_layer_carries_no_shear() {
    let full = InclinedSlider::new(1.5, 0.02, 10.0, MU, 10e-6);
    let reference = full.friction_moving() * WIDTH;
    // What the layer would add if it sheared: int_0^{L/2} theta mu U / h dx
    // with theta h = 2 h_oil.
    let layer: f64 = {
        let n = 10_000;
        let dx = 0.02 / n as f64;
        (0..n)
            .map(|i| {
                let h = 20e-6 - 10e-6 * ((i as f64 + 0.5) * dx) / 0.04;
                2.0 * 6e-6 * MU * 10.0 / (h * h) * dx
            })
            .sum::<f64>()
            * WIDTH
    };
    assert!(layer > 0.3 * reference.abs(), "{layer} {reference}");
    let mut errors = vec![];
    for nx in [401, 801] {
        let run = film(&incline_case(nx, "jfo", Some(6.0)), None);
        errors.push(rel(run.f("friction_moving_n"), reference));
        assert!(run.f("momentum_balance").abs() < 1e-3, "{}", run.f("momentum_balance"));
        assert!(run.f("energy_balance").abs() < 2e-3, "{}", run.f("energy_balance"));
        assert!(run.f("mass_balance").abs() < 1e-9);
    }
    assert!(errors[1] < 5e-3 && errors[1] < 0.7 * errors[0], "{errors:?}");
}

/// The squeeze pushes the liner along: on a squeezed incline the squeezed
/// oil's Poiseuille flow drags the flat liner, whose traction `-int h/2
/// dp/dx dx` is, by parts with ambient edges, `(dh/dx) W / 2` for a linear
/// gap whatever the pressure (h 20 -> 10 um over 40 mm: -1.25e-4 W), plus the
/// Couette drag. So a
/// slowly sliding liner can take work from the film, `-F_liner U < 0`,
/// while the viscous dissipation, which the squeeze pays for, stays positive
/// and balanced: a negative friction power near a dead centre, where the
/// skirt's squeeze is strong and the sliding slow, is physics, not an error
/// (the cycle's is 1e-4 of its peak power, docs/grid-study.md). 401 nodes;
/// the forces are second order (0.1 % at this grid).
#[test]
fn squeezed_incline_pushes_the_liner() {
    let case = |speed: f64| {
        incline_case(401, "none", None)
            .replace("speed_m_s = 10.0", &format!("speed_m_s = {speed}\nsqueeze_m_s = -0.01"))
    };
    for speed in [0.0, 0.01, -0.01] {
        let run = film(&case(speed), None);
        let (load, liner) = (run.f("load_n"), run.f("friction_moving_n"));
        let slope = (10e-6 - 20e-6) / 0.04;
        // The Couette part, -mu U W int dx/h = -mu U W L ln(h_in/h_out) /
        // (h_in - h_out): 1.7e-2 N at 1 cm/s, 1e-3 of the squeeze's.
        let couette = -MU * speed * WIDTH * 0.04 * 2f64.ln() / 10e-6;
        let expected = couette + 0.5 * slope * load;
        assert!(rel(liner, expected) < 1e-3, "U {speed}: liner {liner} vs {expected}");
        let (power, dissipation) = (run.f("friction_power_w"), run.f("dissipation_w"));
        assert!((power - (-liner * speed)).abs() <= 1e-12 * liner.abs(), "{power}");
        assert!(dissipation > 0.0 && run.f("energy_balance").abs() < 1e-3, "{dissipation} {}", run.f("energy_balance"));
        if speed < 0.0 {
            assert!(power < 0.0, "sliding against the squeeze's drag: {power} W");
        }
    }
}
