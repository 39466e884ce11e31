//! `pfric cycle` as a user runs it: the shipped Waukesha case (on a coarse
//! film grid so the test is quick), its outputs, `--set`, and bad input.

use std::path::Path;
use std::process::Command;

fn case() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/waukesha-f18gl.toml")
}

/// Largest oil-count miss of a side over the cycle, relative to the oil
/// through it: the limit above which `pfric cycle` warns (measured on the
/// 12 x 6 grid: 4.8e-4 thrust, 1.4e-4 anti-thrust).
const MASS_LIMIT: f64 = 1e-3;
/// Largest energy miss of a side on the coarse 12 x 6 grid: measured -2.9e-3
/// thrust, 4.4e-3 anti-thrust since the dissipation's pressure part is
/// summed over the scheme's faces (-1.8e-2 thrust with nodal differences of
/// the pressure); what is left is the liner traction's grid error, falling
/// with the grid. About twice the larger.
const ENERGY_LIMIT: f64 = 1e-2;

fn pfric() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pfric"))
}

/// Runs `pfric cycle` on the shipped case into `dir/sub` on a coarse grid
/// (`nodes` axial x half as many across) with extra `--set` arguments, and
/// returns the summary.
fn run_case(dir: &Path, sub: &str, nodes: usize, extra: &[&str]) -> serde_json::Value {
    let d = dir.join(sub);
    let out = pfric()
        .arg("cycle")
        .arg(case())
        .args(["--out", d.to_str().unwrap(), "--quiet", "--formats", ""])
        .args(["--set", &format!("film.axial_nodes={nodes}")])
        .args(["--set", &format!("film.circumferential_nodes={}", nodes / 2)])
        .args(extra)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
}

/// Runs `pfric cycle` on the shipped case into `dir` with a `--set` for each
/// `key=value` of `sets`, expecting it to fail; returns stderr and the
/// summary.json the failure leaves.
fn failing_case(dir: &Path, sets: &[&str]) -> (String, serde_json::Value) {
    let mut cmd = pfric();
    cmd.arg("cycle").arg(case()).args(["--out", dir.to_str().unwrap(), "--quiet", "--formats", ""]);
    for set in sets {
        cmd.args(["--set", set]);
    }
    let out = cmd.output().unwrap();
    assert!(!out.status.success());
    let summary = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    (String::from_utf8(out.stderr).unwrap(), summary)
}

#[test]
fn shipped_case_runs_and_writes_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = pfric()
        .arg("cycle")
        .arg(case())
        .args(["--out", dir.path().to_str().unwrap(), "--quiet", "--snapshots", "400", "--formats", "svg"])
        .args(["--set", "film.axial_nodes=12", "--set", "film.circumferential_nodes=6"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(dir.path().join("cycle.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("ca_deg,e_t_um,e_b_um,thrust_min_gap_um"), "{header}");
    // The friction power is the liner's traction times the sliding speed.
    // By the skirt's wall shear alone it went to -19.5 W over 373-386 deg,
    // mid-way into the expansion stroke. Now it is negative only within a
    // few degrees of a dead centre and by at most 1e-3 of the cycle's
    // largest: there the sliding is slow and the slap's squeeze drags the
    // liner along, so the liner takes a little work from the film while the
    // dissipation the squeeze pays for stays positive (tests/
    // film_conservation.rs, squeezed_incline_pushes_the_liner; measured on
    // this grid: 361-365 deg, at most -0.13 W against a 427 W peak), and at
    // the dead centres themselves the speed is zero up to round-off.
    let columns: Vec<&str> = header.split(',').collect();
    let power: Vec<usize> = ["thrust_friction_power_w", "antithrust_friction_power_w"]
        .iter()
        .map(|c| columns.iter().position(|h| h == c).unwrap_or_else(|| panic!("no {c}")))
        .collect();
    let rows: Vec<Vec<f64>> = lines.map(|row| row.split(',').map(|c| c.parse::<f64>().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 721);
    let largest = rows.iter().flat_map(|r| power.iter().map(|&c| r[c].abs())).fold(0.0, f64::max);
    assert!(largest > 100.0, "largest friction power {largest} W");
    for row in &rows {
        let from_dead_centre = (row[0] / 180.0 - (row[0] / 180.0).round()).abs() * 180.0;
        for &c in &power {
            let p = row[c];
            assert!(
                p >= -1e-9 * largest || (from_dead_centre <= 10.0 && p >= -1e-3 * largest),
                "negative friction power {p} W at {} deg",
                row[0]
            );
        }
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap()).unwrap();
    for key in [
        "friction_work_j",
        "friction_work_hydro_j",
        "friction_work_contact_j",
        "friction_work_thrust_j",
        "friction_work_antithrust_j",
        "fmep_kpa",
        "mean_friction_power_w",
        "min_gap_um",
        "min_gap_ca_deg",
        "peak_contact_pressure_mpa",
        "slap_energy_j",
        "max_dh_over_h",
        "cycles_to_periodic",
        "reynolds_solves",
        "factorizations",
        "bdf_steps",
        "wall_s",
        "thrust_oil_in_mm3",
        "thrust_oil_out_mm3",
        "thrust_oil_stored_mm3",
        "thrust_film_friction_work_j",
        "thrust_squeeze_work_j",
        "thrust_dissipation_j",
        "antithrust_mass_balance",
        "antithrust_energy_balance",
    ] {
        assert!(s[key].is_number(), "summary.json lacks {key}: {s}");
    }
    // Each side's oil count closes over the cycle (the transient film keeps
    // its oil; what is left is the step's second-order miss, which the
    // integrator holds near 1e-3 of the oil through the film per step), and
    // the liner's friction work plus the squeeze work equals the viscous
    // dissipation (the velocity profile's Couette part at the nodes, its
    // pressure-driven part over the scheme's faces) to the coarse 12 x 6
    // grid's discretisation error (measured -2.9e-3 and 4.4e-3; -4.5e-5 and
    // 1.6e-3 on the shipped 20 x 10 grid).
    for side in ["thrust", "antithrust"] {
        let m = s[format!("{side}_mass_balance")].as_f64().unwrap();
        let e = s[format!("{side}_energy_balance")].as_f64().unwrap();
        assert!(m.abs() < MASS_LIMIT, "{side} oil balance {m:e}");
        assert!(e.abs() < ENERGY_LIMIT, "{side} energy balance {e:e}");
        let hydro = s[format!("{side}_film_friction_work_j")].as_f64().unwrap();
        assert!(hydro > 0.0, "{side} friction work {hydro}");
    }
    assert_eq!(s["status"], "ok", "{s}");
    // The inputs are recorded as given, --set included.
    assert_eq!(s["inputs"]["film.axial_nodes"], 12);
    // FMEP is the friction work over the displaced volume.
    let vd = std::f64::consts::PI / 4.0 * 0.152f64.powi(2) * 0.165;
    let fmep = s["friction_work_j"].as_f64().unwrap() / vd / 1e3;
    assert!((fmep - s["fmep_kpa"].as_f64().unwrap()).abs() < 1e-9 * fmep);
    assert!(dir.path().join("snapshot_thrust_400deg.csv").exists());
    assert!(dir.path().join("eccentricity.svg").exists());
    assert!(dir.path().join("gap_map_thrust_400deg.svg").exists());
}

/// The friction work does not hinge on the integrator's tolerance: a ten
/// times tighter `solver.rtol` moves it by less than 2e-3 on the 12 x 6
/// grid (measured 4e-4: 15.149 against 15.155 J, with 14.0k BDF steps
/// both ways, since the oil count's step limit, not the error test, sets
/// most steps). The bound is twice the oil count's closure (1e-3 of the
/// oil through the film, `MASS_LIMIT`): a run whose friction moved more
/// would be deciding its answer by its tolerance.
#[test]
fn friction_work_does_not_hinge_on_the_integrators_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    let work = |sub: &str, rtol: &str| {
        let set = format!("solver.rtol={rtol}");
        let s = run_case(dir.path(), sub, 12, &["--set", &set]);
        assert_eq!(s["status"], "ok", "{s}");
        s["friction_work_j"].as_f64().unwrap()
    };
    let (default, tight) = (work("default", "1e-4"), work("tight", "1e-5"));
    let change = (tight - default).abs() / default;
    assert!(change < 2e-3, "rtol 1e-4: {default} J, 1e-5: {tight} J (change {change:e})");
}

/// The combined system (film, deformation and contact as one Newton
/// system at every evaluation) and the nested Newton coupling are two
/// methods for the same discrete problem: one cycle of the shipped case on
/// 12 x 6 gives the same friction work and minimum gap from both, to 2e-3
/// (twice the oil count's closure, the accuracy the run itself has), and
/// the combined run did solve its evaluations as one system.
#[test]
fn the_combined_system_and_the_nested_newton_give_the_same_cycle() {
    let dir = tempfile::tempdir().unwrap();
    let run = |coupling: &str| {
        let set = format!("compliance.coupling={coupling}");
        let s = run_case(dir.path(), coupling, 12, &["--set", &set, "--set", "solver.max_cycles=1"]);
        // One cycle, by design: the two methods are compared on it.
        assert_eq!(s["status"], "not-periodic", "{s}");
        s
    };
    let (nested, combined) = (run("newton"), run("combined"));
    assert!(combined["coupling_combined"].as_u64().unwrap() > 0, "{combined}");
    assert!(combined["coupling_jacobians"].as_u64().unwrap() == 0, "{combined}");
    for key in ["friction_work_j", "min_gap_um"] {
        let (a, b) = (nested[key].as_f64().unwrap(), combined[key].as_f64().unwrap());
        assert!((a - b).abs() <= 2e-3 * a.abs(), "{key}: nested {a}, combined {b}");
    }
}

#[test]
fn set_overrides_change_the_result() {
    let dir = tempfile::tempdir().unwrap();
    // A thinner oil shears less: SAE-20 gives less hydrodynamic friction
    // than SAE-50 at the same temperatures (contact aside). Rigid skirt: the
    // override is what is tested, and on this coarse 12 x 6 grid the
    // compliant coupling can stall where SAE-20's film runs thin.
    let work = |sub: &str, grade: &str| {
        let set = format!("oil.grade={grade}");
        run_case(dir.path(), sub, 12, &["--set", &set, "--set", "compliance.model=rigid"])["friction_work_hydro_j"]
            .as_f64()
            .unwrap()
    };
    let (thin, thick) = (work("a", "SAE-20"), work("b", "SAE-50"));
    assert!(thin < thick, "SAE-20 {thin} J vs SAE-50 {thick} J");
}

#[test]
fn bad_keys_and_values_name_file_key_and_range() {
    let err = |args: &[&str]| -> String {
        let out = pfric().arg("cycle").arg(case()).args(["--quiet"]).args(args).output().unwrap();
        assert!(!out.status.success());
        String::from_utf8(out.stderr).unwrap()
    };
    let e = err(&["--set", "skirt.clearence_um=80"]);
    assert!(
        e.contains("waukesha-f18gl.toml") && e.contains("skirt.clearence_um") && e.contains("skirt.clearance_um"),
        "{e}"
    );
    let e = err(&["--set", "skirt.clearance_um=5000"]);
    assert!(e.contains("skirt.clearance_um") && e.contains("-200 to 1000"), "{e}");
    let e = err(&["--set", "film.cavitation=elrod"]);
    assert!(e.contains("film.cavitation") && e.contains("jfo"), "{e}");
    let e = err(&["--set", "oil.grade=SAE-99"]);
    assert!(e.contains("oil.grade") && e.contains("SAE-40"), "{e}");
    let e = err(&["--set", "nonsense"]);
    assert!(e.contains("KEY=VALUE"), "{e}");
}

/// A `custom` oil with SAE-40's Vogel constants and density (App. B) runs
/// exactly as the library's SAE-40: the user-oil keys reach the model.
#[test]
fn custom_oil_keys_reach_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let work = |sub: &str, extra: &[&str]| run_case(dir.path(), sub, 10, extra)["friction_work_j"].as_f64().unwrap();
    let library = work("lib", &["--set", "oil.grade=SAE-40"]);
    let custom = work(
        "custom",
        &[
            "--set",
            "oil.grade=custom",
            "--set",
            "oil.vogel_k_cst=0.0272",
            "--set",
            "oil.vogel_theta1_c=1396",
            "--set",
            "oil.vogel_theta2_c=121.7",
            "--set",
            "oil.density_kg_m3=848",
        ],
    );
    assert_eq!(library, custom);
}

/// A run that fails part-way keeps what it computed: a non-zero exit, a
/// summary.json that says it failed and why, with the work counters up to
/// the failure, and the failing cycle's rows so far in cycle.csv. (A compliant skirt pressed onto the liner, where
/// the fixed-point coupling does not converge, fails in its first cycle;
/// the error names the coupling and what to use instead.)
#[test]
fn a_failed_run_keeps_its_rows() {
    let dir = tempfile::tempdir().unwrap();
    let (err, s) = failing_case(
        dir.path(),
        &[
            "compliance.model=built-in",
            "skirt.clearance_um=15",
            "oil.film_um=15",
            "compliance.coupling=fixed-point",
            "compliance.elastic_squeeze=false",
            "solver.refine_on_failure=false",
        ],
    );
    assert!(err.contains("crank angle") && err.contains("cycle 1"), "{err}");
    assert!(err.contains("fixed-point iterations") && err.contains("compliance.coupling = \"newton\""), "{err}");
    assert_eq!(s["status"], "failed");
    assert!(s["error"].as_str().unwrap().contains("crank angle"));
    let rows = s["incomplete_rows"].as_u64().expect("rows were computed before the failure");
    assert!(rows > 10);
    let text = std::fs::read_to_string(dir.path().join("cycle.csv")).unwrap();
    assert_eq!(text.lines().count() as u64, rows + 1);
    // The work up to the failure is counted: every row solved both sides'
    // films at least once, and the integrator stepped to them.
    let n = |k: &str| s[k].as_u64().unwrap_or_else(|| panic!("{k} missing from a failed run's summary: {s}"));
    assert!(n("reynolds_solves") >= 2 * rows, "{s}");
    assert!(n("bdf_steps") > 0 && n("coupling_iterations") >= 2 * rows, "{s}");
}

/// A coupling failure is retried once on a film grid 1.5 times as fine
/// (`solver.refine_on_failure`, on by default), and the retry is recorded:
/// the message names both grids, summary.json keeps the first attempt's grid
/// and error, and the inputs show the refined grid. (The fixed-point coupling
/// in contact fails on both grids, which makes the retry certain to happen.)
#[test]
fn a_coupling_failure_is_retried_on_a_finer_grid_and_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let (err, s) = failing_case(
        dir.path(),
        &[
            "film.axial_nodes=12",
            "film.circumferential_nodes=6",
            "skirt.clearance_um=15",
            "oil.film_um=15",
            "compliance.coupling=fixed-point",
            "compliance.elastic_squeeze=false",
        ],
    );
    assert!(err.contains("on the 18 x 9 film grid, after its coupling had failed on 12 x 6"), "{err}");
    assert_eq!(s["first_attempt"]["film_axial_nodes"], 12);
    assert_eq!(s["first_attempt"]["film_circumferential_nodes"], 6);
    assert!(s["first_attempt"]["error"].as_str().unwrap().contains("fixed-point iterations"));
    assert_eq!(s["inputs"]["film.axial_nodes"], 18);
    assert_eq!(s["inputs"]["film.circumferential_nodes"], 9);
}

/// A skirt pressed into the liner deeper than the contact law reaches (every
/// crest flat and its asperities compressed 32 sigma) stops at once with the
/// node, the gap and what to change, instead of solving the rough-crest
/// problem directly at every node (which sat at 0 deg for minutes). A cold
/// interference of 200 um, and the default thermal growth (about 200 um at a
/// 200 C skirt, more than the 50 um cold clearance) both do; so does a
/// compliant skirt at 50 um interference, whose coupled answer is still too
/// deep. The generic step-size advice is not given: it would not help. No
/// row was computed, so there is no cycle.csv and the message says so.
#[test]
fn an_interference_beyond_the_contact_law_stops_at_once_and_says_why() {
    for (name, sets) in [
        ("cold", &["skirt.clearance_um=-200", "compliance.model=rigid"][..]),
        ("hot", &["thermal.enabled=true"][..]),
        ("compliant", &["skirt.clearance_um=-50"][..]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let (err, s) = failing_case(dir.path(), sets);
        assert!(err.contains("crank angle 0.00 deg") && err.contains("the skirt overlaps the liner"), "{name}: {err}");
        assert!(err.contains("raise skirt.clearance_um") && err.contains("thermal.skirt_top_c"), "{name}: {err}");
        assert!(err.contains("deepest tabulated state"), "{name}: {err}");
        assert!(!err.contains("solver.max_step_deg"), "{name}: {err}");
        assert!(err.contains("no row was computed") && !dir.path().join("cycle.csv").exists(), "{name}: {err}");
        assert_eq!(s["status"], "failed", "{name}");
    }
}

/// Thermal growth: an aluminium skirt at 150-200 C in a cast-iron liner at
/// 105-175 C closes a 250 um cold clearance by roughly 100-170 um
/// (76 mm x (2.1e-5 x 130..180 K - 1.1e-5 x 85..155 K)), so the hot run
/// runs closer to the liner than the cold one. The measure is the sum of the
/// two sides' smallest gaps averaged over the cycle: the piston's lateral
/// position cancels from it, so it is twice the running clearance plus the
/// profile, and thermal growth must take 200-340 um off it (in the test:
/// more than 150 um). (Rigid skirt: thermal growth is what is tested.)
#[test]
fn thermal_growth_closes_the_clearance() {
    let dir = tempfile::tempdir().unwrap();
    let gap_sum = |enabled: &str| -> f64 {
        let set = format!("thermal.enabled={enabled}");
        let args = ["--set", "skirt.clearance_um=250", "--set", &set, "--set", "compliance.model=rigid"];
        run_case(dir.path(), enabled, 12, &args);
        let mut reader = csv::Reader::from_path(dir.path().join(enabled).join("cycle.csv")).unwrap();
        let header = reader.headers().unwrap().clone();
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        let (t, a) = (col("thrust_min_gap_um"), col("antithrust_min_gap_um"));
        let rows: Vec<f64> = reader
            .records()
            .map(|r| {
                let r = r.unwrap();
                r[t].parse::<f64>().unwrap() + r[a].parse::<f64>().unwrap()
            })
            .collect();
        rows.iter().sum::<f64>() / rows.len() as f64
    };
    let (cold, hot) = (gap_sum("false"), gap_sum("true"));
    assert!(cold - hot > 150.0, "hot {hot} um vs cold {cold} um");
}

/// A condensed-FE compliance file whose nodes are the film grid's reproduces
/// the built-in compliance exactly (the interpolation weights are then the
/// identity): the same friction work from `compliance.model = "file"` with
/// the built-in model's matrix written out, as from `"built-in"`.
#[test]
fn fe_compliance_file_reproduces_the_built_in_model() {
    use pfric_dynamics::compliance::{SkirtGrid, SkirtShell};
    let dir = tempfile::tempdir().unwrap();
    let (nx, ny) = (10, 5);
    let grid = SkirtGrid::new(nx, ny, 0.09, 0.076 * 60f64.to_radians()).unwrap();
    let c = SkirtShell::aluminium(0.076, 0.005).compliance(&grid).unwrap();
    let (z, s) = grid.node_coordinates();
    let mut csv = String::from("# built-in skirt compliance written out\n[nodes]\nz_mm,s_mm\n");
    for k in 0..z.len() {
        csv.push_str(&format!("{},{}\n", z[k] * 1e3, s[k] * 1e3));
    }
    csv.push_str("[matrix m/N]\n");
    for i in 0..z.len() {
        let row: Vec<String> = (0..z.len()).map(|j| format!("{:e}", c.force_based(i, j))).collect();
        csv.push_str(&row.join(","));
        csv.push('\n');
    }
    let fe = dir.path().join("skirt.csv");
    std::fs::write(&fe, csv).unwrap();
    let work = |extra: &[&str], sub: &str| run_case(dir.path(), sub, nx, extra)["friction_work_j"].as_f64().unwrap();
    let built_in = work(&["--set", "compliance.model=built-in"], "builtin");
    let from_file = work(
        &["--set", "compliance.model=file", "--set", &format!("compliance.thrust_file=\"{}\"", fe.display())],
        "file",
    );
    let rigid = work(&["--set", "compliance.model=rigid"], "rigid");
    assert!(((from_file - built_in) / built_in).abs() < 1e-6, "file {from_file} J vs built-in {built_in} J");
    assert!((rigid - built_in).abs() > 1e-3 * built_in, "the compliance must matter: rigid {rigid} J");
}

/// The shipped case on a dry liner (`oil.film_um = 0`) with its compliant
/// skirt: nothing damps the piston, which bounces on its asperities every
/// few degrees, so the run stops in its first cycle on the limit of impacts
/// with a message naming both ways on (an oil film, or the limit raised),
/// summary.json records the failure and cycle.csv keeps the rows computed
/// before it. (Before the limit it crept on 2000 steps a degree for 23
/// minutes before stopping on the step budget in cycle 4.)
#[test]
fn a_dry_liner_stops_on_its_rattle() {
    let dir = tempfile::tempdir().unwrap();
    let (err, s) = failing_case(dir.path(), &["oil.film_um=0", "film.axial_nodes=8", "film.circumferential_nodes=4"]);
    let limit = pfric_dynamics::cycle::MAX_IMPACTS_PER_CYCLE;
    assert!(err.contains(&format!("the skirt struck the liner {} times in this cycle", limit + 1)), "{err}");
    assert!(err.contains("oil.film_um") && err.contains(&format!("solver.max_impacts_per_cycle = {limit}")), "{err}");
    assert_eq!(s["status"], "failed", "{s}");
    assert_eq!(s["incomplete_cycle"], 1, "{s}");
    let rows = std::fs::read_to_string(dir.path().join("cycle.csv")).unwrap().lines().count() - 1;
    assert_eq!(s["incomplete_rows"].as_u64().unwrap() as usize, rows, "{s}");
    assert!(rows > 100, "{rows} rows before the stop");
}

/// Issue 10's dry skirt, `--set oil.film_um=0`: the transient film holds no
/// oil from the first step on (the start holds only what the supply brings),
/// so the skirt carries its whole load on contact: hydrodynamic work below
/// 0.1 % of the total and no film force in any row, on the rigid skirt and on
/// the compliant one with the elastic squeeze (the default). One cycle on the
/// 8 x 4 grid: without a film to damp it the piston rattles and does not
/// become periodic, which does not matter for the count (so the limit on its
/// impacts is lifted; `a_dry_liner_stops_on_its_rattle` has it). The legacy
/// quasi-steady film on the same dry skirt expels oil it does not hold
/// wherever the gap closes (measured: 16 J of "hydrodynamic" work out of
/// 17 J), so the check has teeth.
#[test]
fn a_dry_skirt_carries_its_whole_load_on_contact() {
    let dir = tempfile::tempdir().unwrap();
    let dry =
        ["--set", "oil.film_um=0", "--set", "solver.max_cycles=1", "--set", "solver.max_impacts_per_cycle=100000"];
    for (name, model) in [("rigid", "rigid"), ("compliant", "built-in")] {
        let m = format!("compliance.model={model}");
        let s = run_case(dir.path(), name, 8, &[&dry[..], &["--set", &m]].concat());
        let (hydro, total) = (s["friction_work_hydro_j"].as_f64().unwrap(), s["friction_work_j"].as_f64().unwrap());
        assert!(total > 1.0 && hydro <= 1e-3 * total, "{name}: hydrodynamic {hydro} J of {total} J");
        let mut rows = csv::Reader::from_path(dir.path().join(name).join("cycle.csv")).unwrap();
        let header = rows.headers().unwrap().clone();
        let cols: Vec<usize> = ["thrust_hydro_force_n", "antithrust_hydro_force_n"]
            .iter()
            .map(|c| header.iter().position(|h| h == *c).unwrap())
            .collect();
        for row in rows.records() {
            let row = row.unwrap();
            for &c in &cols {
                let f: f64 = row[c].parse().unwrap();
                assert!(f.abs() < 1e-6, "{name}: film force {f} N at {} deg", &row[0]);
            }
        }
    }
    let legacy = ["--set", "compliance.model=rigid", "--set", "film.storage=quasi-steady"];
    let s = run_case(dir.path(), "quasi-steady", 8, &[&dry[..], &legacy[..]].concat());
    assert!(s["friction_work_hydro_j"].as_f64().unwrap() > 1.0, "{s}");
}
