//! Values the readers used to accept and should not (issue 13, items 9-20),
//! each reproduced as the issue found it on the shipped Waukesha case, on
//! the coarse rigid variant where a run is needed (8 x 4 film nodes, a rigid
//! skirt, two cycles: about 3 s a run). Every refusal must name the file
//! (or the `--set`), the key or line, and what is accepted.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::sweep_grid::{base_case as case, pfric, COARSE_RIGID as RIGID};

/// `pfric cycle` on `file` into `out` with the rigid variant, `extra`
/// arguments after it, no pictures.
fn cycle(file: &Path, out: &Path, extra: &[&str]) -> Output {
    pfric()
        .arg("cycle")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--formats", ""])
        .args(RIGID)
        .args(extra)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The error of a run that must be refused; a refusal exits 2 and leaves
/// no output folder behind (nothing ran).
fn refused(o: &Output, out: &Path) -> String {
    assert_eq!(o.status.code(), Some(2), "expected a refusal; stdout: {}\nstderr: {}", stdout(o), stderr(o));
    assert!(!out.exists(), "a refused run must not create its folder {}", out.display());
    stderr(o)
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "stdout: {}\nstderr: {}", stdout(o), stderr(o));
    stdout(o)
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// A gas table of `rows` (ca_deg, pressure_bar) written to `dir/name`.
fn table(dir: &Path, name: &str, header: &str, rows: &[(f64, f64)]) -> PathBuf {
    let mut text = format!("# written by tests/hostile_values.rs\n{header}\n");
    for (a, b) in rows {
        text.push_str(&format!("{a},{b}\n"));
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// An absolute pressure trace every 10 deg over the whole cycle: about 2.4
/// bar of boost through gas exchange, a compression and firing peak of
/// about 120 bar at 370 deg (the Waukesha's Wiebe cycle peaks near 118).
fn engine_trace() -> Vec<(f64, f64)> {
    (0..=72)
        .map(|i| {
            let ca = i as f64 * 10.0;
            let firing = 118.0 * (-((ca - 370.0) / 25.0).powi(2)).exp();
            (ca, 2.4 + firing)
        })
        .collect()
}

fn set_table(path: &Path) -> Vec<String> {
    ["--set".into(), "gas.source=table".into(), "--set".into(), format!("gas.table=\"{}\"", path.display())].into()
}

/// Item 9: a row of 1e12 bar (which hung the run), 1e6 bar (which drove the
/// skirt through the liner with exit 0), -5 bar absolute, and a table of
/// half the cycle (IMEP 0) are refused naming the file and its line; a
/// whole-cycle table of plausible pressures runs.
#[test]
fn gas_table_pressures_and_coverage_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for (name, bad, what) in [("huge.csv", 1e12, "1000000000000"), ("big.csv", 1e6, "1000000"), ("neg.csv", -5.0, "-5")]
    {
        let mut rows = engine_trace();
        rows[37].1 = bad; // the row at 370 deg, file line 3 + 37
        let t = table(dir.path(), name, "ca_deg,pressure_bar", &rows);
        let args = set_table(&t);
        let e = refused(&cycle(&case(), &out, &args.iter().map(String::as_str).collect::<Vec<_>>()), &out);
        assert!(e.contains(&format!("{name}:40")) && e.contains("pressure_bar") && e.contains(what), "{e}");
        assert!(e.contains("500 bar") && e.contains("gas.table"), "{e}");
    }
    // Gauge tables are held to the same absolute limits.
    let t = table(dir.path(), "gauge.csv", "ca_deg,pressure_bar", &[(0.0, -2.0), (360.0, 50.0), (720.0, -2.0)]);
    let mut args = set_table(&t);
    args.extend(["--set".into(), "gas.table_pressure=gauge".into()]);
    let e = refused(&cycle(&case(), &out, &args.iter().map(String::as_str).collect::<Vec<_>>()), &out);
    assert!(e.contains("gauge.csv:3") && e.contains("gauge against the crankcase"), "{e}");
    // Half the cycle: the widest step is the wrap from 360 round to 720.
    let half: Vec<(f64, f64)> = engine_trace().into_iter().filter(|r| r.0 <= 360.0).collect();
    let t = table(dir.path(), "half.csv", "ca_deg,pressure_bar", &half);
    let args = set_table(&t);
    let e = refused(&cycle(&case(), &out, &args.iter().map(String::as_str).collect::<Vec<_>>()), &out);
    assert!(e.contains("half.csv") && e.contains("no rows between 360 and 720 deg"), "{e}");
    assert!(e.contains("30 deg apart"), "{e}");
    // The whole cycle runs, and its IMEP is that of a firing engine (the
    // Wiebe default gives 1599 kPa; this trace about 1000-2000).
    let t = table(dir.path(), "good.csv", "ca_deg,pressure_bar", &engine_trace());
    let args = set_table(&t);
    ok(&cycle(&case(), &out, &args.iter().map(String::as_str).collect::<Vec<_>>()));
    let imep = summary(&out)["imep_kpa"].as_f64().unwrap();
    assert!(imep > 300.0 && imep < 3000.0, "IMEP {imep} kPa");
}

/// Item 10: a profile drop of 1e9 um (a 1 km minimum gap with exit 0) and a
/// fraction outside the skirt are refused naming the file and line.
#[test]
fn profile_table_values_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for (name, rows, key) in [
        ("drop.csv", vec![(0.0, 30.0), (0.5, 0.0), (1.0, 1e9)], "drop_um"),
        ("frac.csv", vec![(0.0, 30.0), (0.5, 0.0), (1.0, 20.0), (7.0, 20.0)], "fraction"),
    ] {
        let t = table(dir.path(), name, "fraction,drop_um", &rows);
        let set = format!("skirt.profile_table=\"{}\"", t.display());
        let o = cycle(&case(), &out, &["--set", "skirt.profile=table", "--set", &set]);
        let e = refused(&o, &out);
        let line = rows.len() + 2;
        assert!(e.contains(&format!("{name}:{line}")) && e.contains(key) && e.contains("skirt.profile_table"), "{e}");
    }
}

/// An FE compliance file of three nodes with matrix `rows` (m/N).
fn compliance_file(dir: &Path, name: &str, rows: [[f64; 3]; 3]) -> PathBuf {
    let mut text = String::from("[nodes]\nz_mm,s_mm\n0,-10\n45,0\n90,10\n[matrix m/N]\n");
    for r in rows {
        text.push_str(&format!("{},{},{}\n", r[0], r[1], r[2]));
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Item 11: negative, negative-diagonal, non-symmetric and indefinite
/// matrices are refused naming the file and the first offending entry.
/// (A faithful matrix, the built-in model's written out, runs: tests/
/// cycle_cli.rs, fe_compliance_file_reproduces_the_built_in_model.)
#[test]
fn compliance_matrices_must_be_symmetric_positive_definite() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let g = 1e-8;
    let cases = [
        ("negative.csv", [[-g, 0.0, 0.0], [0.0, -g, 0.0], [0.0, 0.0, -g]], "entry (1, 1)"),
        ("diagonal.csv", [[g, 0.0, 0.0], [0.0, -g, 0.0], [0.0, 0.0, g]], "entry (2, 2)"),
        // Asymmetric by 1e-3 of the diagonal, 100 times the tolerance.
        ("asymmetric.csv", [[g, 0.1 * g, 0.0], [0.1 * g, g, 0.0], [0.0, 1e-3 * g, g]], "entry (3, 2)"),
        ("indefinite.csv", [[g, 2.0 * g, 0.0], [2.0 * g, g, 0.0], [0.0, 0.0, g]], "fails at row 2"),
        // A node held fixed (zero diagonal) that another node's force moves.
        ("fixed.csv", [[g, 0.5 * g, 0.0], [0.5 * g, 0.0, 0.0], [0.0, 0.0, g]], "entry (2, 1)"),
    ];
    for (name, rows, entry) in cases {
        let f = compliance_file(dir.path(), name, rows);
        let set = format!("compliance.thrust_file=\"{}\"", f.display());
        let e = refused(&cycle(&case(), &out, &["--set", "compliance.model=file", "--set", &set]), &out);
        assert!(e.contains(name) && e.contains(entry), "{name}: {e}");
    }
    // Within the stated tolerance (1e-5 of the largest diagonal entry) a
    // rounded export's asymmetry is accepted: the reader goes on to map the
    // three nodes onto the film grid, which they do not cover.
    let f = compliance_file(
        dir.path(),
        "rounded.csv",
        [[g, 0.1 * g, 0.0], [0.1 * g * (1.0 + 1e-6), g, 0.0], [0.0, 0.0, g]],
    );
    let set = format!("compliance.thrust_file=\"{}\"", f.display());
    let e = refused(&cycle(&case(), &out, &["--set", "compliance.model=file", "--set", &set]), &out);
    assert!(!e.contains("symmetric") && !e.contains("positive definite"), "{e}");
}

/// Item 12: `percent_of_base = true` on a key whose base is 0 (every run
/// the base run, an effect of 0 %) is refused naming the grid and the axis.
#[test]
fn percent_of_a_zero_base_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let grid = dir.path().join("zero.toml");
    std::fs::write(
        &grid,
        format!(
            "[grid]\nbase = {:?}\ndesign = \"one-at-a-time\"\n[[axis]]\nkey = \"engine.pin_offset_mm\"\nfrom = 50\n\
             to = 150\nsteps = 3\npercent_of_base = true\n",
            case().display().to_string()
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = pfric().arg("sweep").arg(&grid).arg("--out").arg(&out).arg("--quiet").output().unwrap();
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("zero.toml") && e.contains("engine.pin_offset_mm") && e.contains("base value is 0"), "{e}");
}

/// A waviness whose flanks are steeper than the crests' contact theory
/// allows (100 um on a 10 um pitch) is refused before anything runs,
/// naming the `--set`s that gave it and the keys that together make the
/// crests' wave; a sweep refuses
/// the same waviness on its axis in its check of every run, before its
/// first run starts (the surface tables are built when a run starts, but
/// their inputs are checked with the case).
#[test]
fn a_texture_that_cannot_be_tabulated_is_refused_with_its_keys() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("steep");
    let o = cycle(&case(), &out, &["--set", "skirt.waviness_um=100", "--set", "skirt.waviness_wavelength_mm=0.01"]);
    let e = refused(&o, &out);
    assert!(
        e.contains("--set skirt.waviness_um=100")
            && e.contains("--set skirt.waviness_wavelength_mm=0.01")
            && e.contains("`skirt.waviness_wavelength_mm`")
            && e.contains("flank slope"),
        "{e}"
    );

    let grid = dir.path().join("steep.toml");
    std::fs::write(
        &grid,
        format!(
            "[grid]\nbase = {:?}\ndesign = \"full-factorial\"\n{}skirt.waviness_wavelength_mm = 0.01\n\
             [[axis]]\nkey = \"skirt.waviness_um\"\nvalues = [1.0, 100.0]\n",
            case().display().to_string(),
            crate::common::sweep_grid::COARSE_RIGID_SET,
        ),
    )
    .unwrap();
    let sweep_out = dir.path().join("sweep");
    let o = pfric().arg("sweep").arg(&grid).arg("--out").arg(&sweep_out).arg("--quiet").output().unwrap();
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("skirt.waviness_um") && e.contains("flank slope"), "{e}");
    assert!(!sweep_out.join("sweep.csv").exists(), "no run may start: {e}");
}

/// The elastic squeeze of the compliant shipped skirt with a quasi-steady
/// film or the fixed-point coupling is refused when the case is read, as
/// every setting is, naming the `--set` that ruled it out, and no output
/// folder is made (both used to start the run and leave a summary.json of
/// a failed cycle).
#[test]
fn settings_the_elastic_squeeze_rules_out_are_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    for (set, says) in [
        ("film.storage=quasi-steady", "true with film.storage = \"quasi-steady\""),
        ("compliance.coupling=fixed-point", "true with compliance.coupling = \"fixed-point\""),
    ] {
        let out = dir.path().join(set.replace(['=', '.'], "-"));
        let o = pfric()
            .arg("cycle")
            .arg(case())
            .arg("--out")
            .arg(&out)
            .args(["--quiet", "--formats", "", "--set", set])
            .output()
            .unwrap();
        let e = refused(&o, &out);
        assert!(
            e.contains(&format!("--set {set}")) && e.contains("`compliance.elastic_squeeze`") && e.contains(says),
            "{e}"
        );
    }
}

fn film_file(dir: &Path, gap: &str) -> PathBuf {
    let p = dir.join("film.toml");
    std::fs::write(
        &p,
        format!(
            "[grid]\nlength_mm = 20.0\nwidth_mm = 20.0\nnx = 21\nny = 3\n[gap]\n{gap}\n[motion]\nspeed_m_s = 1.0\n\
             [oil]\nviscosity_pa_s = 0.01\n"
        ),
    )
    .unwrap();
    p
}

fn film(file: &Path) -> Output {
    pfric().arg("film").arg(file).arg("--json").output().unwrap()
}

/// Items 13 and 17: a gap below the film model's 1 nm floor (which was
/// solved as 1 nm without a word: 3e4 N where mu U A / h is 3e10) is
/// refused, from a formula or a file; a gap file's `inf` is "not finite".
#[test]
fn film_gaps_below_the_floor_and_not_finite_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let e = stderr(&film(&film_file(dir.path(), "kind = \"incline\"\nh_inlet_um = 1e-9\nh_outlet_um = 1e-9")));
    assert!(e.contains("film.toml") && e.contains("incline") && e.contains("floor of 0.001 um"), "{e}");
    let rows = |cell: &str| {
        let mut t = String::new();
        for j in 0..3 {
            let row: Vec<String> = (0..21).map(|i| if i == 4 && j == 1 { cell.into() } else { "10".into() }).collect();
            t.push_str(&row.join(","));
            t.push('\n');
        }
        std::fs::write(dir.path().join("gap.csv"), t).unwrap();
        stderr(&film(&film_file(dir.path(), "kind = \"file\"\nfile = \"gap.csv\"")))
    };
    let e = rows("inf");
    assert!(e.contains("gap.csv") && e.contains("row 2, column 5") && e.contains("not finite"), "{e}");
    assert!(!e.contains("must be positive"), "{e}");
    let e = rows("1e-9");
    assert!(e.contains("gap.csv") && e.contains("row 2, column 5") && e.contains("floor of 0.001 um"), "{e}");
    // At the floor the film is solved as given: an incline from 2 nm to the
    // 1 nm floor carries the slider's load, 6 mu U L^2 W (ln 2 - 2/3) / h0^2
    // hugely (2e9 N here); not 0.
    let o = film(&film_file(dir.path(), "kind = \"incline\"\nh_inlet_um = 0.002\nh_outlet_um = 0.001"));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|_| panic!("{}", stderr(&o)));
    let load = r["load_n"].as_f64().unwrap();
    assert!(load > 1e8, "load {load} N");
}

/// Item 14: oil temperatures outside the viscosity laws' range (-40 to 250
/// C) are refused, by `pfric oil` and by a case whose liner is that hot.
#[test]
fn oil_temperatures_outside_the_valid_range_are_refused() {
    for t in ["1e6", "-41", "251"] {
        let o = pfric().args(["oil", "SAE-40", "--temp-c", t]).output().unwrap();
        assert_eq!(o.status.code(), Some(2));
        let e = stderr(&o);
        assert!(e.contains("--temp-c") && e.contains("-40 to 250 C"), "{e}");
    }
    for t in ["-40", "250"] {
        let o = pfric().args(["oil", "SAE-40", "--temp-c", t, "--json"]).output().unwrap();
        ok(&o);
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let e = refused(&cycle(&case(), &out, &["--set", "liner.t_top_c=300"]), &out);
    assert!(e.contains("--set liner.t_top_c=300") && e.contains("-40 to 250 C"), "{e}");
}

/// Item 15: keys that do not apply are refused, naming the key that makes
/// them apply; a file's keys of one mode lie dormant when `--set` switches
/// the mode (the rigid variant itself runs a file with `thickness_mm`).
#[test]
fn keys_that_do_not_apply_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // In the case file.
    let text = std::fs::read_to_string(case()).unwrap().replace("[gas]\n", "[gas]\ntable = \"p.csv\"\n");
    let file = dir.path().join("with-table.toml");
    std::fs::write(&file, text).unwrap();
    let e = refused(&cycle(&file, &out, &[]), &out);
    assert!(
        e.contains("with-table.toml") && e.contains("`gas.table`") && e.contains("`gas.source` = \"table\""),
        "{e}"
    );
    // From the command line.
    let e = refused(&cycle(&case(), &out, &["--set", "oil.viscosity_mpa_s=5"]), &out);
    assert!(e.contains("--set oil.viscosity_mpa_s=5") && e.contains("`oil.grade` = \"constant\""), "{e}");
    let e = refused(&cycle(&case(), &out, &["--set", "compliance.thickness_mm=4"]), &out);
    assert!(e.contains("compliance.thickness_mm") && e.contains("--set compliance.model=rigid"), "{e}");
    // A unit for a file whose blocks carry their own.
    let f = compliance_file(dir.path(), "blocks.csv", [[1e-8, 0.0, 0.0], [0.0, 1e-8, 0.0], [0.0, 0.0, 1e-8]]);
    let set = format!("compliance.thrust_file=\"{}\"", f.display());
    let o =
        cycle(&case(), &out, &["--set", "compliance.model=file", "--set", &set, "--set", "compliance.file_unit=um/N"]);
    let e = refused(&o, &out);
    assert!(e.contains("compliance.file_unit") && e.contains("compliance.nodes_file"), "{e}");
    // ... and for a bare matrix that names its unit in a `[matrix]` line.
    std::fs::write(dir.path().join("nodes.csv"), "z_mm,s_mm\n0,-10\n45,0\n90,10\n").unwrap();
    std::fs::write(dir.path().join("bare.csv"), "[matrix um/N]\n1,0,0\n0,1,0\n0,0,1\n").unwrap();
    let sets = [
        "compliance.model=file".to_string(),
        format!("compliance.thrust_file=\"{}\"", dir.path().join("bare.csv").display()),
        format!("compliance.nodes_file=\"{}\"", dir.path().join("nodes.csv").display()),
        "compliance.file_unit=mm/N".to_string(),
    ];
    let args: Vec<&str> = sets.iter().flat_map(|s| ["--set", s.as_str()]).collect();
    let e = refused(&cycle(&case(), &out, &args), &out);
    assert!(e.contains("compliance.file_unit") && e.contains("bare.csv:1"), "{e}");
}

/// Items 16 and 17: a bad `--set` is blamed on the `--set` (the file says
/// 152), and `inf` is called not finite rather than out of range.
#[test]
fn set_errors_name_the_set_and_inf_is_not_finite() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let e = refused(&cycle(&case(), &out, &["--set", "engine.bore_mm=0"]), &out);
    assert!(e.starts_with("error: --set engine.bore_mm=0: out of range; accepted range 20 to 2000 mm"), "{e}");
    assert!(e.contains("instead of the 152.0 of") && !e.contains("toml: `engine.bore_mm`"), "{e}");
    let e = refused(&cycle(&case(), &out, &["--set", "engine.bore_mm=inf"]), &out);
    assert!(e.contains("--set engine.bore_mm=inf: not finite"), "{e}");
    // A value from the file is still the file's.
    let text = std::fs::read_to_string(case()).unwrap().replace("bore_mm = 152.0", "bore_mm = 0.0");
    let file = dir.path().join("zero-bore.toml");
    std::fs::write(&file, text).unwrap();
    let e = refused(&cycle(&file, &out, &[]), &out);
    assert!(e.contains("zero-bore.toml: `engine.bore_mm` = 0.0: out of range"), "{e}");
}

/// Item 18: `--formats jpg` is refused before the run, not after it.
#[test]
fn formats_are_checked_before_the_cycle_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = pfric()
        .arg("cycle")
        .arg(case())
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--formats", "svg,jpg"])
        .args(RIGID)
        .output()
        .unwrap();
    let e = refused(&o, &out);
    assert!(e.contains("--formats") && e.contains("`jpg`") && e.contains("svg or png"), "{e}");
}

/// Item 19: an angle halfway between two output rows (380.5, 0.5, 719.5,
/// which wrote nothing) is refused; one off the grid is taken at the
/// nearest output angle and the run says so.
#[test]
fn snapshot_angles_are_written_or_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for angle in ["380.5", "0.5", "719.5"] {
        let e = refused(&cycle(&case(), &out, &["--snapshots", angle]), &out);
        assert!(e.contains(&format!("--snapshots {angle}")) && e.contains("halfway"), "{e}");
    }
    let text = ok(&cycle(&case(), &out, &["--snapshots", "380.3,410"]));
    assert!(text.contains("--snapshots 380.3: no output row") && text.contains("380 deg"), "{text}");
    assert!(text.contains("4 snapshot files (at 380, 410 deg)"), "{text}");
    for side in ["thrust", "antithrust"] {
        for ca in ["380", "410"] {
            assert!(out.join(format!("snapshot_{side}_{ca}deg.csv")).exists(), "{side} {ca}: {text}");
        }
    }
}

/// Item 20: the 20,000-node limit is a compliant skirt's (its dense
/// compliance), said so, and in the case reference. (The rigid skirt's
/// acceptance of 400 x 400 is a unit test of crates/cli/src/case/engine.rs: running it
/// would take hours.)
#[test]
fn the_node_limit_is_the_compliant_skirts_and_documented() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = pfric()
        .arg("cycle")
        .arg(case())
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--set", "film.axial_nodes=400", "--set", "film.circumferential_nodes=400"])
        .output()
        .unwrap();
    let e = refused(&o, &out);
    assert!(e.contains("--set film.axial_nodes=400") && e.contains("160000 nodes") && e.contains("20000"), "{e}");
    assert!(e.contains("compliance.model = \"rigid\""), "{e}");
    let reference = ok(&pfric().arg("case-reference").output().unwrap());
    let row = reference.lines().find(|l| l.starts_with("| `axial_nodes`")).unwrap();
    assert!(row.contains("20000") && row.contains("rigid"), "{row}");
}
