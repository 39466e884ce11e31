//! The trends of the thesis's Chapter 4 (MODEL.md Section 11), run through
//! the real `pfric sweep` on the reduced grids of `cases/thesis/ci/` (the
//! shipped case and its 20 x 10 film grid, only a few points of each range;
//! a 10 x 5 grid was tried and rejected because the compliant skirt's Newton
//! coupling fails on most of its runs). Each test asserts the direction of
//! the thesis's trend where pfric reproduces it, and what pfric does, with
//! the reason, where it does not (docs/validation.md discusses each). The
//! numbers quoted are the full sweeps' (docs/validation/tables.md), on the
//! physics with conservation (liner traction, transient film, elastic
//! squeeze).
//!
//! Cost: a run of the shipped case takes 45-90 s on one core since the film
//! is transient and feels the elastic squeeze, so the default test run
//! (what CI runs) keeps the four studies that carry the model's main
//! statements (viscosity, oil film, waviness, the viscosity model: 10
//! runs, about 6 minutes on two cores); the other five (13 runs) are
//! `#[ignore]`d and run with `cargo test --release -p pfric-cli --test integration --
//! --ignored thesis_trends::` (about 30 minutes, most of it the 125 um clearance's eight
//! slapping cycles), and every one of their points is in the
//! full sweeps that docs/validation.md is made from.
//!
//! Margins: the shipped film grid is 0.75 % from a grid 1.5 times as fine in
//! friction work (docs/grid-study.md), so a difference of friction work is
//! asserted only when it is larger than 5 % of the smaller value unless
//! stated otherwise; contact work, which is a small difference of large
//! asperity pressures, is asserted by factors (2x), not percent.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

type Row = BTreeMap<String, String>;

fn grid(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/thesis/ci").join(format!("{name}.toml"))
}

/// Runs `pfric sweep` on a CI grid; returns its folder (kept alive) and rows by run id.
fn sweep(name: &str, keep_runs: bool) -> (tempfile::TempDir, Vec<Row>) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(name);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_pfric"));
    // Exit 0 with failed runs too (exit code 1 otherwise): every run the
    // tests read is checked to be ok by `run`, as before exit codes existed.
    cmd.arg("sweep").arg(grid(name)).arg("--out").arg(&out).args(["--jobs", "2", "--quiet", "--formats", ""]);
    cmd.arg("--allow-failed-runs");
    if keep_runs {
        cmd.arg("--keep-runs");
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "pfric sweep {name}: {}", String::from_utf8_lossy(&o.stderr));
    let mut reader = csv::Reader::from_path(out.join("sweep.csv")).unwrap();
    let headers = reader.headers().unwrap().clone();
    let rows: Vec<Row> = reader
        .records()
        .map(|r| headers.iter().zip(r.unwrap().iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect())
        .collect();
    (dir, rows)
}

/// The run whose `key` column is `value`, which must have finished.
fn run<'a>(rows: &'a [Row], key: &str, value: &str) -> &'a Row {
    let r = rows.iter().find(|r| r[key] == value).unwrap_or_else(|| panic!("no run with {key} = {value}"));
    assert_eq!(r["status"], "ok", "run {key} = {value} failed: {}", r["error"]);
    r
}

fn f(r: &Row, col: &str) -> f64 {
    r[col].parse().unwrap_or_else(|_| panic!("{col} = `{}` is not a number", r[col]))
}

const W: &str = "friction_work_j";
const HYDRO: &str = "friction_work_hydro_j";
const CONTACT: &str = "friction_work_contact_j";

/// a > b by more than `margin` (a fraction of b).
fn above(a: f64, b: f64, margin: f64, what: &str) {
    assert!(a > b * (1.0 + margin), "{what}: {a} is not above {b} by {:.0} %", margin * 100.0);
}

/// Section 4.2: thicker oil raises the minimum gap near 360 deg; in pfric's
/// default engine friction is hydrodynamic (no grade touches the liner once
/// the film keeps its oil and resists the skirt's deformation rate), so the
/// thesis's hydrodynamic-dominated branch applies: thinner oil lowers
/// friction. The thesis's fall of the wetted area with viscosity near TDC is
/// not pfric's: there the transient film wets the whole skirt with every
/// grade (the oil it carries through the stroke's reversal); over the whole
/// cycle the wetted area rises with viscosity.
#[test]
fn viscosity_4_2() {
    let (dir, rows) = sweep("4-2-viscosity", true);
    let (thin, thick) = (run(&rows, "oil.grade", "SAE-20"), run(&rows, "oil.grade", "SAE-50"));
    // Hydrodynamic: contact is nothing beside the total (below 1e-6 J of 9.5 J).
    assert!(f(thin, CONTACT) < 1e-3 * f(thin, W), "SAE-20 contact {} of {}", f(thin, CONTACT), f(thin, W));
    // ... so the thicker oil costs more (SAE-50 has 2.5x the viscosity: 9.47
    // -> 20.66 J; 20 % margin).
    above(f(thick, W), f(thin, W), 0.20, "friction work SAE-50 vs SAE-20");
    // Figs. 4.4-4.6 near firing TDC (340-400 deg), thrust side, and the whole
    // cycle, from the kept cycle.csv.
    let window = |r: &Row| {
        let path = dir.path().join("4-2-viscosity/runs").join(&r["run_id"]).join("cycle.csv");
        let mut reader = csv::Reader::from_path(&path).unwrap();
        let h = reader.headers().unwrap().clone();
        let col = |n: &str| h.iter().position(|x| x == n).unwrap();
        let (ca, gap, area) = (col("ca_deg"), col("thrust_min_gap_um"), col("thrust_wetted_area_mm2"));
        let mut min_gap = f64::INFINITY;
        let (mut area_sum, mut n) = (0.0, 0.0);
        let (mut cycle_area, mut rows) = (0.0, 0.0);
        for rec in reader.records() {
            let rec = rec.unwrap();
            let v = |i: usize| rec[i].parse::<f64>().unwrap();
            if (340.0..=400.0).contains(&v(ca)) {
                min_gap = min_gap.min(v(gap));
                area_sum += v(area);
                n += 1.0;
            }
            cycle_area += v(area);
            rows += 1.0;
        }
        (min_gap, area_sum / n, cycle_area / rows)
    };
    let ((gap20, tdc20, cycle20), (gap50, tdc50, cycle50)) = (window(thin), window(thick));
    // The gap rises by 8 um (11.4 -> 19.6) on the shipped grid: assert 3 um (far above grid error).
    assert!(gap50 > gap20 + 3.0, "min gap near TDC: SAE-50 {gap50} um vs SAE-20 {gap20} um");
    // Near TDC the whole skirt is wetted with both (7161 and 7163 mm^2): within 1 %.
    assert!((tdc50 - tdc20).abs() < 0.01 * tdc20, "wetted area near TDC: SAE-50 {tdc50} vs SAE-20 {tdc20} mm^2");
    // Over the cycle the thicker oil wets more (6384 -> 7144 mm^2, +12 %): assert 5 %.
    above(cycle50, cycle20, 0.05, "mean wetted area over the cycle, SAE-50 vs SAE-20");
}

/// Section 4.3: friction falls as the oil film grows until contact vanishes,
/// then rises (more hydrodynamic drag). The CI grid holds the two points past
/// the contact (the thin end is the full sweep's, docs/validation.md): from
/// 20 to 50 um more film wets more area and drags more (13.21 -> 15.36 J),
/// and the contact left at 20 um is 1 % of the total.
#[test]
fn oil_film_4_3() {
    let (_d, rows) = sweep("4-3-oil-film", false);
    let (thin, base) = (run(&rows, "oil.film_um", "20"), run(&rows, "oil.film_um", "50"));
    // Contact at 20 um: 0.06 J of 13.1 J on the shipped grid; below 3 %.
    assert!(f(thin, CONTACT) < 0.03 * f(thin, W), "contact at 20 um {} of {}", f(thin, CONTACT), f(thin, W));
    assert!(f(base, CONTACT) < 1e-6, "contact at 50 um {}", f(base, CONTACT));
    // Past the contact: more film, more drag (+16 %; 5 % margin).
    above(f(base, W), f(thin, W), 0.05, "friction work 50 um vs 20 um film");
    above(f(base, HYDRO), f(thin, HYDRO), 0.05, "hydrodynamic work 50 um vs 20 um film");
}

/// Section 4.4 (20 um oil film): the thesis's friction falls slightly from
/// 0 to 50 um, then rises (slap); 50 um is the optimum. pfric's has the same
/// optimum: it falls steeply to 50 um (a tighter skirt shears a thinner
/// film: 52.0, 24.3, 13.1 J at 0, 20, 50 um) and rises past it as the loose
/// piston slaps onto the liner (slap energy 0.006, 0.67, 6.2 J at 20, 50,
/// 100 um; contact 0, 0.06, 16.8 J).
#[test]
#[ignore = "3 runs at 20 um oil film, the 125 um one slapping for eight cycles without becoming periodic: about 20 minutes; run with --ignored"]
fn clearance_4_4() {
    let (_d, rows) = sweep("4-4-clearance", false);
    let c = |v: &str| run(&rows, "skirt.clearance_um", v);
    let (tight, base, loose) = (c("20"), c("50"), c("125"));
    // The optimum at 50 um: 24.3 J at 20 um, 13.1 J at 50 um, 44.7 J at 125 um (10 % margins).
    above(f(tight, W), f(base, W), 0.10, "friction work 20 vs 50 um");
    above(f(loose, W), f(base, W), 0.10, "friction work 125 vs 50 um");
    // The slap grows with the clearance (0.006, 0.67, 11.5 J at 20, 50, 125 um): 2x.
    assert!(f(loose, "slap_energy_j") > 2.0 * f(base, "slap_energy_j"));
    assert!(f(base, "slap_energy_j") > 2.0 * f(tight, "slap_energy_j"));
    // ... and with it the contact: none at 20 um, 0.06 J at 50 um, 34.3 J at 125 um (2x).
    assert!(
        f(loose, CONTACT) > 2.0 * f(base, CONTACT),
        "contact 125 um {} vs 50 um {}",
        f(loose, CONTACT),
        f(base, CONTACT)
    );
    assert!(f(base, CONTACT) > f(tight, CONTACT), "contact 50 um {} vs 20 um {}", f(base, CONTACT), f(tight, CONTACT));
}

/// Section 4.5 with SAE-40: the thesis's flatter profile lowers friction by
/// removing contact while hydrodynamic friction rises slightly. pfric's base
/// has almost no contact to remove, so only the hydrodynamic rise shows and a
/// flatter profile costs friction; its contact even grows slightly (the flat
/// x^8 skirt's ends come closer to the liner at slap, min gap at 360 deg).
#[test]
#[ignore = "2 runs of the shipped case, about 2 minutes; run with --ignored"]
fn profile_4_5() {
    let (_d, rows) = sweep("4-5-profile", false);
    let (sharp, flat) = (run(&rows, "skirt.profile_exponent", "2"), run(&rows, "skirt.profile_exponent", "8"));
    // Hydrodynamic friction rises with the flatter profile (15.36 -> 18.97 J on the shipped grid): 5 %.
    above(f(flat, HYDRO), f(sharp, HYDRO), 0.05, "hydrodynamic work x^8 vs x^2");
    // So does the total: pfric's disagreement with Fig. 4.21, asserted.
    above(f(flat, W), f(sharp, W), 0.05, "friction work x^8 vs x^2");
    // Contact stays below 1 % of the total for both.
    assert!(f(flat, CONTACT) < 0.01 * f(flat, W) && f(sharp, CONTACT) < 0.01 * f(sharp, W));
}

/// Section 4.6 (100 um oil film, 20 um waviness): the thesis's less ovality
/// lowers contact and the net. pfric's skirt does not touch at any ovality
/// (4e-9 J at 100 %, none at 50 %), and the rounder skirt wets more area, so
/// its hydrodynamic friction, and the net, rise: pfric's disagreement.
#[test]
#[ignore = "2 runs at 100 um oil film, about 2 minutes; run with --ignored"]
fn ovality_4_6() {
    let (_d, rows) = sweep("4-6-ovality", false);
    let (full, half) = (run(&rows, "label", "ovality=100%"), run(&rows, "label", "ovality=50%"));
    // No contact to remove: below 1e-6 J in both (of 19 J).
    assert!(
        f(full, CONTACT) < 1e-6 && f(half, CONTACT) < 1e-6,
        "contact {} and {}",
        f(full, CONTACT),
        f(half, CONTACT)
    );
    // Hydrodynamic work rises (18.71 -> 19.23 J, +2.8 %): assert +1 %, which the
    // grid error (0.75 %) cannot produce, and so does the net.
    above(f(half, HYDRO), f(full, HYDRO), 0.01, "hydrodynamic work 50 % vs 100 % ovality");
    above(f(half, W), f(full, W), 0.01, "friction work 50 % vs 100 % ovality");
}

/// Section 4.7 (100 um oil film, 20 um waviness): a smaller skirt raises
/// contact friction sharply and lowers the hydrodynamic part, as in the
/// thesis (full sweep: contact 0, 0, 1.8, 24.2, 52.5 J and hydrodynamic
/// 18.7, 17.3, 16.8, 16.2, 14.5 J at 100, 94, 88, 82, 76 %; all five converge
/// on the shipped grid now).
#[test]
#[ignore = "2 runs, one pressed on the liner, about 3 minutes; run with --ignored"]
fn skirt_size_4_7() {
    let (_d, rows) = sweep("4-7-skirt-size", false);
    let (full, small) = (run(&rows, "skirt.size_percent", "100"), run(&rows, "skirt.size_percent", "82"));
    // Contact: none -> 24.2 J on the shipped grid; assert a factor of 10.
    assert!(
        f(small, CONTACT) > 10.0 * f(full, CONTACT),
        "contact 82 % {} vs 100 % {}",
        f(small, CONTACT),
        f(full, CONTACT)
    );
    above(f(small, W), f(full, W), 0.5, "friction work 82 % vs 100 %");
    above(f(full, HYDRO), f(small, HYDRO), 0.10, "hydrodynamic work 100 % vs 82 %");
}

/// Section 4.8 (20 um clearance, 50 um oil film): the thesis's friction
/// rises fast above about 5 um waviness; so does pfric's, now that its
/// friction is the liner's traction (the groove flanks' pressure included):
/// 25.28 J at 0.1 um, 27.70 J at 10 um, 37.85 J at 20 um. Before, by the
/// skirt's wall shear alone, the total fell with the waviness. The wavy crests
/// touch only at 20 um (0.80 J). Roughness at 1/10 of the waviness is
/// negligible, as in the thesis.
#[test]
fn waviness_roughness_4_8() {
    let (_d, rows) = sweep("4-8-waviness", false);
    let base = rows.iter().find(|r| r["label"] == "base").unwrap();
    assert_eq!(base["status"], "ok", "base failed: {}", base["error"]);
    let smooth = run(&rows, "label", "skirt.waviness_um=0.1");
    let wavy = run(&rows, "label", "skirt.waviness_um=20");
    let rough = run(&rows, "label", "skirt.roughness_um=1");
    // The total rises with the waviness: +9.6 % from 0.1 to 10 um (assert
    // 5 %), +37 % from 10 to 20 um (assert 20 %).
    above(f(base, W), f(smooth, W), 0.05, "friction work 10 vs 0.1 um waviness");
    above(f(wavy, W), f(base, W), 0.20, "friction work 20 vs 10 um waviness");
    // The crests touch at 20 um (0.80 J of 37.8 J, each node carrying the
    // contact law's mean over its cell; 1.86 J when sampled at the nodes;
    // assert 1 %), not at 10 or 0.1 um.
    assert!(f(wavy, CONTACT) > 0.01 * f(wavy, W), "contact 20 um {} of {}", f(wavy, CONTACT), f(wavy, W));
    assert!(
        f(base, CONTACT) < 1e-6 && f(smooth, CONTACT) < 1e-6,
        "contact {} {}",
        f(base, CONTACT),
        f(smooth, CONTACT)
    );
    // Roughness 0.2 -> 1 um at 10 um waviness: 0.06 % on the shipped grid; within 2 % (negligible).
    let change = (f(rough, W) - f(base, W)).abs() / f(base, W);
    assert!(change < 0.02, "roughness 1 um changes friction work by {:.1} %", change * 100.0);
}

/// App. B: a constant viscosity against SAE-40's temperature-dependent one.
/// The constant is SAE-40 at the liner's mean temperature (140 C, 4.78 mPa s),
/// an ESTIMATE of the legacy constant. The skirt meets oil from 175 C (TDC,
/// 2.8 mPa s) to 105 C (BDC, 9.8 mPa s); friction work is made mostly at
/// mid-stroke, where the skirt's liner temperature is below the mean, so the
/// Vogel oil gives more friction than the constant.
#[test]
fn viscosity_model_b() {
    let (_d, rows) = sweep("b-viscosity-model", false);
    let vogel = run(&rows, "oil.grade", "SAE-40");
    let constant = run(&rows, "oil.grade", "constant");
    // 15.36 J against 9.31 J on the shipped grid (+65 %): assert +20 %, far above the grid error.
    above(f(vogel, W), f(constant, W), 0.20, "friction work Vogel vs constant viscosity");
}

/// Ch. 5, Fig. 5.5 (x^8 profile, 70 um oil film): dh/h per step stays small.
/// pfric bounds it (solver.max_dh_over_h), but with the transient film the
/// integrator's own step control (the film's oil count per step) keeps it
/// below 3 % all cycle (0.026 with the default 0.1 limit, 0.030 with 0.05),
/// so the limit no longer binds: the per-cycle maximum respects both limits
/// and the friction work is the same to 0.5 % (measured: identical to five
/// figures).
#[test]
#[ignore = "2 runs of the x^8 case, about 3 minutes; run with --ignored"]
fn dh_over_h_5_5() {
    let (_d, rows) = sweep("5-5-dh-over-h", false);
    let default = run(&rows, "solver.max_dh_over_h", "0.1");
    let tight = run(&rows, "solver.max_dh_over_h", "0.05");
    assert!(f(default, "max_dh_over_h") <= 0.1 + 1e-12, "max dh/h {}", f(default, "max_dh_over_h"));
    assert!(f(tight, "max_dh_over_h") <= 0.05 + 1e-12, "max dh/h {}", f(tight, "max_dh_over_h"));
    let d = (f(default, W) - f(tight, W)).abs() / f(tight, W);
    assert!(d < 0.005, "friction work changes by {:.2} % between dh/h limits 0.1 and 0.05", d * 100.0);
}
