//! Cavitation inside the grooves (issue 10, item 4a): the homogenised
//! `[waviness]` model assumes a full film across every wavelength; a
//! groove-resolved JFO film cavitates on the grooves' flanks wherever the
//! macro pressure is below the groove's own pressure swing. These tests
//! measure, through `pfric film --json` as a user runs it, how much that
//! matters: against the groove-resolved film (every groove node by node in a
//! `kind = "file"` gap, an independent discretisation of the same physics),
//! on the flooded strip the issue quotes and on axial strips of the shipped
//! engine case (cases/waukesha-f18gl.toml) at the cycle's own conditions.
//! The numbers and where they come from: docs/validation/groove-cavitation.md.
//!
//! The resolved reference. A sawtooth sampled on a uniform grid converges at
//! first order in the nodes per groove `n` (the drop falls between two
//! nodes). Two samplings are used, converging from opposite sides: `Mid`
//! (nodes at mid-cell phases, the ramp's node values span
//! `-A (1 - 1/n) .. +A (1 - 1/n)`) and `Ends` (the ramp's nodes span exactly
//! `-A .. +A`). Each is extrapolated from `n` and `2n` (Richardson, order 1);
//! the two extrapolations agreeing is the check that the reference is
//! converged, their mean is the reference.

use crate::common::film_cases::{film, rel, Run};

/// How the grooves' gradual flank faces the sliding: the sawtooth ramps
/// slowly through `2 A` and drops back at once. `Diverging`: the gap grows
/// along the slow ramp in the direction the liner moves (the ramp is a
/// diverging wedge, the drop a step closing the gap); `Converging`: the
/// reverse. The homogenised model cannot tell them apart.
#[derive(Clone, Copy, Debug)]
enum Ramp {
    Diverging,
    Converging,
}

/// Where the nodes of each groove sit on the sawtooth.
#[derive(Clone, Copy, Debug)]
enum Sampling {
    /// At the phases `(k + 1/2)/n`: the drop falls half a cell from a node.
    Mid,
    /// At the phases `k/(n - 1)`: the ramp's nodes reach both `-A` and `+A`.
    Ends,
}

/// The gap of a strip of `grooves` sawtooth grooves of `amplitude_um` on the
/// macro gap `macro_um(x / length)`, `per` nodes a groove, sliding at
/// `speed`, as one CSV row (um).
fn resolved_gap(
    macro_um: &dyn Fn(f64) -> f64,
    grooves: usize,
    per: usize,
    amplitude_um: f64,
    ramp: Ramp,
    speed: f64,
    sampling: Sampling,
) -> String {
    let n = grooves * per + 1;
    // +1: the gap rises along +x over the ramp.
    let rises = match ramp {
        Ramp::Diverging => speed > 0.0,
        Ramp::Converging => speed < 0.0,
    };
    let sign = if rises { 1.0 } else { -1.0 };
    let values: Vec<String> = (0..n)
        .map(|i| {
            let u = i as f64 / (n - 1) as f64;
            let wave = match sampling {
                Sampling::Mid => {
                    let xi = (u * grooves as f64 + 0.5 / per as f64).rem_euclid(1.0);
                    2.0 * xi - 1.0
                }
                Sampling::Ends => 2.0 * (i % per) as f64 / (per - 1) as f64 - 1.0,
            };
            format!("{}", macro_um(u) + sign * amplitude_um * wave)
        })
        .collect();
    values.join(",") + "\n"
}

/// The smooth macro gap on `n` nodes, as one CSV row (um).
fn macro_gap(macro_um: &dyn Fn(f64) -> f64, n: usize) -> String {
    let values: Vec<String> = (0..n).map(|i| format!("{}", macro_um(i as f64 / (n - 1) as f64))).collect();
    values.join(",") + "\n"
}

/// A JFO strip (`ny = 1`) on a gap file, boundary and cavitation pressure 0,
/// with the homogenised waviness when `waviness_um` is given and a starved
/// inlet when `supply_um` is.
fn strip_case(
    length_mm: f64,
    width_mm: f64,
    nx: usize,
    speed: f64,
    viscosity: f64,
    waviness_um: Option<f64>,
    supply_um: Option<f64>,
) -> String {
    let waviness =
        waviness_um.map_or(String::new(), |a| format!("[waviness]\nprofile = \"sawtooth\"\namplitude_um = {a}\n"));
    let supply = supply_um.map_or(String::new(), |h| format!("[supply]\noil_film_um = {h}\n"));
    format!(
        "[grid]\nlength_mm = {length_mm}\nwidth_mm = {width_mm}\nnx = {nx}\nny = 1\n\
         [gap]\nkind = \"file\"\nfile = \"gap.csv\"\n\
         [motion]\nspeed_m_s = {speed}\n[oil]\nviscosity_pa_s = {viscosity}\n\
         [pressure]\nboundary_pa = 0.0\ncavitation_pa = 0.0\n{waviness}{supply}\
         [solver]\ncavitation = \"jfo\"\ntolerance = 1e-10\nmax_iterations = 300\n"
    )
}

/// Load, liner force and the oil through the strip (its inflow) of a run.
fn measures(run: &Run) -> [f64; 3] {
    [run.f("load_n"), run.f("friction_moving_n"), run.f("flow_in_m3_s")]
}

const MEASURES: [&str; 3] = ["load", "liner force", "flow"];

// ---------------------------------------------------------------------------
// The flooded strip of the issue
// ---------------------------------------------------------------------------

/// The strip: uniform 20 um gap, 10 um sawtooth, 10 m/s, 0.01 Pa s,
/// flooded, boundary = cavitation pressure = 0; 10 mm long (20 grooves of
/// 0.5 mm), 60 mm wide.
const FLOOD_GAP_UM: f64 = 20.0;
const FLOOD_AMPLITUDE_UM: f64 = 10.0;
const FLOOD_SPEED: f64 = 10.0;
const FLOOD_VISCOSITY: f64 = 0.01;
const FLOOD_LENGTH_MM: f64 = 10.0;
const FLOOD_WIDTH_MM: f64 = 60.0;

fn flooded(resolved: Option<(usize, Ramp)>) -> Run {
    let uniform = |_: f64| FLOOD_GAP_UM;
    let case =
        |nx, waviness| strip_case(FLOOD_LENGTH_MM, FLOOD_WIDTH_MM, nx, FLOOD_SPEED, FLOOD_VISCOSITY, waviness, None);
    match resolved {
        None => film(&case(201, Some(FLOOD_AMPLITUDE_UM)), Some(&macro_gap(&uniform, 201))),
        Some((per, ramp)) => film(
            &case(20 * per + 1, None),
            Some(&resolved_gap(&uniform, 20, per, FLOOD_AMPLITUDE_UM, ramp, FLOOD_SPEED, Sampling::Mid)),
        ),
    }
}

/// The numbers, and their cause. Closed forms (local gap `s`
/// uniform on [h - A, h + A] = [10, 30] um over the wavelength):
///
/// * homogenised, a full Couette film (no macro pressure): liner force
///   `mu U (4 <1/s> - 3 <s^-2>^2/<s^-3>) L W` = 4.1833 N, flow `U C_e W / 2`
///   with `C_e = <s^-2>/<s^-3>` = 15 um: 4.5e-6 m^3/s;
/// * resolved, diverging flanks: every ramp ruptures at once and the oil
///   rides through the grooves as a striated film at ambient pressure, as
///   thick as the crest gap: flow `U (h - A) W / 2` = 3.0e-6 m^3/s, liner
///   force `mu U (h - A) <s^-2> L W` = 2.0000 N, no load.
///
/// The resolved film reaches them at first order (the error halves with the
/// nodes per groove); extrapolated from 64 and 128 nodes a groove it is
/// within 0.1 % (measured 0.03 % and 0.04 %), and at 128 within 2 %
/// (1.5 %). With the flanks the other way round (a converging ramp, the drop
/// diverging) the grooves build pressure (up to 0.12 MPa), no node
/// cavitates, and the resolved film agrees with the homogenised one within 0.2 % (measured 0.05 %, flow
/// 0.01 %): the factor two of the issue belongs to diverging flanks at a
/// macro pressure equal to the cavitation pressure.
#[test]
fn flooded_strip_halves_the_liner_force_only_on_diverging_flanks() {
    let (h, a) = (FLOOD_GAP_UM * 1e-6, FLOOD_AMPLITUDE_UM * 1e-6);
    let (u, mu, length, width) = (FLOOD_SPEED, FLOOD_VISCOSITY, FLOOD_LENGTH_MM * 1e-3, FLOOD_WIDTH_MM * 1e-3);
    let (lo, hi) = (h - a, h + a);
    let w1 = (hi / lo).ln() / (hi - lo);
    let w2 = (1.0 / lo - 1.0 / hi) / (hi - lo);
    let w3 = 0.5 * (1.0 / (lo * lo) - 1.0 / (hi * hi)) / (hi - lo);
    let area = length * width;
    let full = -mu * u * (4.0 * w1 - 3.0 * w2 * w2 / w3) * area;
    let full_flow = u * (w2 / w3) * width / 2.0;
    let striated = -mu * u * lo * w2 * area;
    let striated_flow = u * lo * width / 2.0;
    assert!((full + 4.1833).abs() < 1e-4 && (striated + 2.0).abs() < 1e-9, "{full} {striated}");

    let homog = flooded(None);
    // Exact to the homogenisation's quadrature (measured 2e-9).
    assert!(rel(homog.f("friction_moving_n"), full) < 1e-8, "{} vs {full}", homog.f("friction_moving_n"));
    assert!(rel(homog.f("flow_in_m3_s"), full_flow) < 1e-6, "{}", homog.f("flow_in_m3_s"));

    let diverging: Vec<[f64; 3]> = [64, 128].iter().map(|&n| measures(&flooded(Some((n, Ramp::Diverging))))).collect();
    let force = 2.0 * diverging[1][1] - diverging[0][1];
    let flow = 2.0 * diverging[1][2] - diverging[0][2];
    assert!(rel(force, striated) < 1e-3, "extrapolated liner force {force} vs {striated}");
    assert!(rel(flow, striated_flow) < 1e-3, "extrapolated flow {flow} vs {striated_flow}");
    assert!(rel(diverging[1][1], striated) < 0.02, "{:?}", diverging);
    assert!(diverging.iter().all(|m| m[0].abs() < 1e-6), "no load at ambient pressure: {diverging:?}");
    // The error halves: first order.
    let (e64, e128) = (rel(diverging[0][1], striated), rel(diverging[1][1], striated));
    assert!(e128 < 0.6 * e64 && e128 > 0.4 * e64, "{e64} {e128}");

    let converging: Vec<[f64; 3]> =
        [64, 128].iter().map(|&n| measures(&flooded(Some((n, Ramp::Converging))))).collect();
    let force = 2.0 * converging[1][1] - converging[0][1];
    let flow = 2.0 * converging[1][2] - converging[0][2];
    assert!(rel(force, full) < 2e-3, "converging flanks: {force} vs the homogenised {full}");
    assert!(rel(flow, full_flow) < 2e-3, "converging flanks: {flow} vs {full_flow}");
}

// ---------------------------------------------------------------------------
// The engine cycle's conditions
// ---------------------------------------------------------------------------

/// The shipped case's skirt side: 90 mm long, a 60-degree arc of the 152 mm
/// bore wide (79.587 mm; the strip has no side leakage, so forces are per
/// width times this), 10 um sawtooth waviness of 0.25 mm (360 grooves), a
/// 50 um oil layer on the liner.
const SKIRT_MM: f64 = 90.0;
const ARC_MM: f64 = 79.587_013_890_941_4;
const GROOVES: usize = 360;
const AMPLITUDE_UM: f64 = 10.0;
const OIL_FILM_UM: f64 = 50.0;

/// One instant of the shipped cycle (`pfric cycle cases/waukesha-f18gl.toml`
/// at commit 7197ec0, 20 x 10 film nodes): the gap of the axial column of
/// nodes next to the side's centre line (s = +4.42 mm) at the 20 axial nodes
/// from the skirt top down, the sliding speed of the liner along z (+ down)
/// and the viscosity, from the snapshot CSV and cycle.csv.
struct Instant {
    name: &'static str,
    speed: f64,
    viscosity: f64,
    gap_um: [f64; 20],
}

/// Natural cubic spline through the 20 equally spaced nodes, at `u` in [0, 1].
fn spline(y: &[f64; 20]) -> impl Fn(f64) -> f64 {
    let n = y.len();
    let h = 1.0 / (n - 1) as f64;
    // Second derivatives: M_0 = M_{n-1} = 0, tridiagonal (1, 4, 1) inside.
    let mut m = vec![0.0; n];
    let (mut c, mut d) = (vec![0.0; n], vec![0.0; n]);
    for i in 1..n - 1 {
        let rhs = 6.0 * (y[i + 1] - 2.0 * y[i] + y[i - 1]) / (h * h);
        let den = 4.0 - c[i - 1];
        c[i] = 1.0 / den;
        d[i] = (rhs - d[i - 1]) / den;
    }
    for i in (1..n - 1).rev() {
        m[i] = d[i] - c[i] * m[i + 1];
    }
    let y = *y;
    move |u: f64| {
        let i = ((u / h) as usize).min(n - 2);
        let (t, s) = (u - i as f64 * h, (i + 1) as f64 * h - u);
        m[i] * s.powi(3) / (6.0 * h)
            + m[i + 1] * t.powi(3) / (6.0 * h)
            + (y[i] / h - m[i] * h / 6.0) * s
            + (y[i + 1] / h - m[i + 1] * h / 6.0) * t
    }
}

/// The homogenised strip on the smooth macro gap (4321 nodes: the macro
/// film is converged to 1e-4 there).
fn homogenised(at: &Instant) -> Run {
    let g = spline(&at.gap_um);
    film(
        &strip_case(SKIRT_MM, ARC_MM, 4321, at.speed, at.viscosity, Some(AMPLITUDE_UM), Some(OIL_FILM_UM)),
        Some(&macro_gap(&g, 4321)),
    )
}

fn resolved(at: &Instant, per: usize, ramp: Ramp, sampling: Sampling) -> [f64; 3] {
    let g = spline(&at.gap_um);
    let text = strip_case(SKIRT_MM, ARC_MM, GROOVES * per + 1, at.speed, at.viscosity, None, Some(OIL_FILM_UM));
    measures(&film(&text, Some(&resolved_gap(&g, GROOVES, per, AMPLITUDE_UM, ramp, at.speed, sampling))))
}

/// The resolved reference (24 and 48 nodes a groove, 8641 and 17281 nodes,
/// both samplings extrapolated) against the homogenised strip. Returns the
/// homogenised film's relative departure from it, per measure. Asserts the
/// two extrapolations agree within 0.3 % (the reference is converged: their
/// spread measured 0.13 % at most, the raw 48-node results are still up to
/// 2.1 % apart), and the homogenised film is within `limits` of it.
fn compare(at: &Instant, ramp: Ramp, limits: [f64; 3]) -> [f64; 3] {
    let homog = measures(&homogenised(at));
    let extrapolate = |sampling| {
        let (coarse, fine) = (resolved(at, 24, ramp, sampling), resolved(at, 48, ramp, sampling));
        [0, 1, 2].map(|k| 2.0 * fine[k] - coarse[k])
    };
    let (mid, ends) = (extrapolate(Sampling::Mid), extrapolate(Sampling::Ends));
    let mut departure = [0.0; 3];
    for k in 0..3 {
        let reference = 0.5 * (mid[k] + ends[k]);
        assert!(
            rel(mid[k], ends[k]) < 3e-3,
            "{} {ramp:?}: the resolved {} is not converged: {} vs {}",
            at.name,
            MEASURES[k],
            mid[k],
            ends[k]
        );
        departure[k] = homog[k] / reference - 1.0;
        eprintln!(
            "{} {ramp:?} {}: homogenised {:.6e}, resolved {:.6e} (spread {:.2e}): {:+.3} %",
            at.name,
            MEASURES[k],
            homog[k],
            reference,
            rel(mid[k], ends[k]),
            100.0 * departure[k]
        );
        assert!(
            departure[k].abs() < limits[k],
            "{} {ramp:?}: the homogenised {} departs {:+.3} % from the resolved grooves (limit {} %)",
            at.name,
            MEASURES[k],
            100.0 * departure[k],
            100.0 * limits[k]
        );
    }
    departure
}

/// The limits on the homogenised film's load, liner force and flow against
/// the resolved grooves at the cycle's conditions: 2 %, 1.5 %, 1.2 %, over
/// the largest departures measured, 1.42 %, 1.02 %, 0.81 % (all in the table
/// of docs/validation/groove-cavitation.md).
const LIMITS: [f64; 3] = [0.02, 0.015, 0.012];

/// Firing, 380 deg, thrust side: 13.5 kN on the side, the thinnest film of
/// the cycle (16.9 um at the skirt top), 6.6 m/s. A full film at MPa
/// pressures: no groove can cavitate but at the trailing edge. The
/// departures (about 0.5 %, opposite for the two orientations) are the
/// resolved film's finite wavelength, not cavitation.
#[test]
fn loaded_thrust_380deg() {
    let at = Instant {
        name: "thrust 380 deg",
        speed: -6.572798,
        viscosity: 5.621462e-3,
        gap_um: [
            16.8509, 19.9712, 30.3281, 42.2372, 52.6362, 60.2674, 64.9578, 67.1103, 67.3726, 66.4403, 64.9512, 63.4385,
            62.3166, 61.8834, 62.3317, 63.7644, 66.2136, 69.6578, 74.0334, 79.2338,
        ],
    };
    for ramp in [Ramp::Diverging, Ramp::Converging] {
        compare(&at, ramp, LIMITS);
    }
}

/// 400 deg, thrust side: 11.5 kN, 19.5 um, 11.9 m/s; 202 W.
#[test]
fn loaded_thrust_400deg() {
    let at = Instant {
        name: "thrust 400 deg",
        speed: -11.935451,
        viscosity: 6.291649e-3,
        gap_um: [
            19.4544, 20.1527, 27.1679, 36.0469, 44.1450, 50.2591, 54.1136, 55.9473, 56.2306, 55.4893, 54.2084, 52.7899,
            51.5443, 50.7014, 50.4287, 50.8500, 52.0583, 54.1179, 57.0534, 60.8227,
        ],
    };
    for ramp in [Ramp::Diverging, Ramp::Converging] {
        compare(&at, ramp, LIMITS);
    }
}

/// 440 deg, thrust side, mid-stroke of the expansion: 16.0 m/s, 7.2 kN,
/// 25.8 um, 424 W: the largest friction power of the cycle.
#[test]
fn midstroke_thrust_440deg() {
    let at = Instant {
        name: "thrust 440 deg",
        speed: -16.000585,
        viscosity: 8.647562e-3,
        gap_um: [
            26.6432, 25.8179, 29.4963, 34.5503, 39.1006, 42.3198, 44.0879, 44.6782, 44.5252, 44.0747, 43.7006, 43.6728,
            44.1592, 45.2492, 46.9854, 49.3931, 52.4996, 56.3390, 60.9409, 66.3019,
        ],
    };
    for ramp in [Ramp::Diverging, Ramp::Converging] {
        compare(&at, ramp, LIMITS);
    }
}

/// Where the macro film ruptures (a macro-cavitated tail: the strip's
/// cavitated fraction is 0.17 to 0.48), the homogenised film, which scales
/// its full-film Couette shear by the film fraction, overstates the liner
/// force of the striated grooves a little: by `h S_m - 1 = 2 (h/A) ln((h +
/// A)/(h - A)) - 4` where the film is cavitated (1.3 % at h = 10 A), so
/// measured +0.2 % to +1.0 % over the whole strip. Asserted: positive, more
/// than 0.1 %, and within the limits.
fn overstated(at: &Instant, ramps: &[Ramp]) {
    for &ramp in ramps {
        let d = compare(at, ramp, LIMITS);
        assert!(d[1] > 1e-3, "{} {ramp:?}: the homogenised liner force should exceed the resolved: {d:?}", at.name);
    }
}

/// Compression mid-stroke, 280 deg, anti-thrust side: 16.0 m/s, 2.7 kN,
/// 37.3 um, 379 W, the anti-thrust side's largest; the film ruptures over
/// the last fifth of the skirt. With diverging flanks the resolved JFO
/// Newton iteration stalls at 44 nodes a groove and more (a node that keeps
/// switching: complementarity residual 5e-5), so only the converging
/// orientation is asserted (at 24 nodes a groove the diverging one departs
/// like it: friction +1.6 %, load -0.3 %, uncorrected for the grid).
#[test]
fn midstroke_antithrust_280deg() {
    let at = Instant {
        name: "anti-thrust 280 deg",
        speed: 16.000585,
        viscosity: 8.647562e-3,
        gap_um: [
            45.3921, 41.2568, 39.2124, 38.4272, 38.3085, 38.4603, 38.6323, 38.6780, 38.5316, 38.2002, 37.7649, 37.3819,
            37.2718, 37.6899, 38.8777, 41.0067, 44.1403, 48.2359, 53.1908, 58.8898,
        ],
    };
    overstated(&at, &[Ramp::Converging]);
}

/// Exhaust mid-stroke, 640 deg, thrust side: lightly loaded (0.4 kN,
/// 65 um), 16.0 m/s, 157 W; a starved inlet and a ruptured half.
#[test]
fn lightly_loaded_thrust_640deg() {
    let at = Instant {
        name: "thrust 640 deg",
        speed: 16.000585,
        viscosity: 8.647562e-3,
        gap_um: [
            104.8365, 98.1349, 92.4311, 87.4665, 83.0544, 79.0812, 75.5019, 72.3338, 69.6454, 67.5375, 66.1080,
            65.4118, 65.4670, 66.2702, 67.8076, 70.0617, 73.0153, 76.6540, 80.9667, 85.9463,
        ],
    };
    overstated(&at, &[Ramp::Diverging, Ramp::Converging]);
}

/// Expansion mid-stroke, 440 deg, anti-thrust side: nearly unloaded (91 N,
/// 84 um), 16.0 m/s, 109 W; starved, half the strip ruptured.
#[test]
fn lightly_loaded_antithrust_440deg() {
    let at = Instant {
        name: "anti-thrust 440 deg",
        speed: -16.000585,
        viscosity: 8.647562e-3,
        gap_um: [
            133.8640, 125.9807, 118.7601, 112.2038, 106.3134, 101.0910, 96.5396, 92.6627, 89.4649, 86.9513, 85.1267,
            83.9938, 83.5508, 83.7874, 84.6828, 86.2151, 88.3714, 91.1525, 94.5726, 98.6523,
        ],
    };
    overstated(&at, &[Ramp::Diverging, Ramp::Converging]);
}
