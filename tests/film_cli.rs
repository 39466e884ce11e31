//! `pfric film` as a user meets it: output formats, exit codes, and film files
//! with mistakes, each of which must stop with a message naming the file,
//! the key and what is accepted.

use std::path::{Path, PathBuf};
use std::process::Command;

fn pfric() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pfric"))
}

const SLIDER: &str = r#"
[grid]
length_mm = 20.0
width_mm = 10.0
nx = 41
ny = 1

[gap]
kind = "incline"
h_inlet_um = 20.0
h_outlet_um = 10.0

[motion]
speed_m_s = 1.0

[oil]
viscosity_pa_s = 0.01
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `pfric film` on `text` and returns (success, stdout, stderr).
fn run_film(text: &str, extra: &[&str]) -> (bool, String, String, PathBuf) {
    let dir = tempfile::tempdir().unwrap().keep();
    let file = write(&dir, "case.toml", text);
    let out = pfric().arg("film").arg(&file).args(extra).output().unwrap();
    (out.status.success(), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap(), file)
}

fn expect_error(text: &str, needles: &[&str]) {
    let (ok, _, err, file) = run_film(text, &["--json"]);
    assert!(!ok, "expected failure for:\n{text}");
    assert!(err.contains(&file.display().to_string()), "the message must name the file: {err}");
    for n in needles {
        assert!(err.contains(n), "message lacks `{n}`: {err}");
    }
}

#[test]
fn json_output_has_the_documented_keys() {
    let (ok, out, err, _) = run_film(SLIDER, &["--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for key in [
        "load_n",
        "p_max_pa",
        "x_p_max_m",
        "friction_moving_n",
        "friction_stationary_n",
        "cavitated_fraction",
        "min_gap_m",
        "newton_iterations",
        "factorizations",
        "solve_ms",
    ] {
        assert!(v[key].is_number(), "missing {key} in {out}");
    }
    assert!(v["load_n"].as_f64().unwrap() > 0.0);
    // The outlet's 10 um converted to metres (10 * 1e-6, a unit in the last
    // place below 1e-5), read back exactly (serde_json's float_roundtrip).
    assert_eq!(v["min_gap_m"].as_f64().unwrap(), 10.0 * 1e-6);
}

#[test]
fn field_csv_has_one_row_per_node() {
    let dir = tempfile::tempdir().unwrap();
    let field = dir.path().join("field.csv");
    let (ok, out, err, _) = run_film(SLIDER, &["--field", field.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("load"), "readable summary expected: {out}");
    let text = std::fs::read_to_string(&field).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "x_m,y_m,h_m,p_pa,theta");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 41);
    // First node: x = 0, inlet gap 20 um, ambient pressure.
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[0][2] - 20e-6).abs() < 1e-15);
    assert_eq!(rows[0][3], 0.0);
    assert!((rows[40][0] - 0.02).abs() < 1e-15);
}

#[test]
fn unknown_key_is_rejected() {
    expect_error(&SLIDER.replace("nx = 41", "nx = 41\nnxx = 3"), &["nxx"]);
    expect_error(&format!("{SLIDER}\n[extra]\na = 1\n"), &["extra"]);
}

#[test]
fn missing_key_is_rejected() {
    expect_error(&SLIDER.replace("viscosity_pa_s = 0.01", ""), &["viscosity_pa_s"]);
    expect_error(&SLIDER.replace("h_outlet_um = 10.0", ""), &["gap.h_outlet_um", "incline"]);
}

#[test]
fn out_of_range_values_name_key_and_range() {
    expect_error(&SLIDER.replace("nx = 41", "nx = 2"), &["grid.nx", "accepted range 3"]);
    expect_error(
        &SLIDER.replace("viscosity_pa_s = 0.01", "viscosity_pa_s = -0.01"),
        &["oil.viscosity_pa_s", "positive"],
    );
    expect_error(&SLIDER.replace("h_inlet_um = 20.0", "h_inlet_um = 0.0"), &["gap.h_inlet_um", "positive"]);
    expect_error(
        &SLIDER.replace("viscosity_pa_s = 0.01", "viscosity_pa_s = 0.01\n[pressure]\ncavitation_pa = 1e5"),
        &["pressure.cavitation_pa", "boundary_pa"],
    );
}

#[test]
fn wrong_type_is_rejected() {
    expect_error(&SLIDER.replace("nx = 41", "nx = \"many\""), &["nx"]);
    expect_error(&SLIDER.replace("nx = 41", "nx = 41.5"), &["nx"]);
}

#[test]
fn bad_choices_list_the_accepted_ones() {
    expect_error(&SLIDER.replace("kind = \"incline\"", "kind = \"wedge\""), &["gap.kind", "incline", "journal"]);
    expect_error(&format!("{SLIDER}\n[solver]\ncavitation = \"elrod\"\n"), &["solver.cavitation", "jfo", "reynolds"]);
    expect_error(
        &SLIDER.replace("h_outlet_um = 10.0", "h_outlet_um = 10.0\nradius_mm = 5.0"),
        &["gap.radius_mm", "incline"],
    );
    expect_error(
        &SLIDER.replace(
            "kind = \"incline\"\nh_inlet_um = 20.0\nh_outlet_um = 10.0",
            "kind = \"journal\"\nclearance_um = 20.0\neccentricity_ratio = 0.5",
        ),
        &["grid.periodic_x"],
    );
}

#[test]
fn bad_gap_file_names_row_and_column() {
    let dir = tempfile::tempdir().unwrap().keep();
    let case = SLIDER.replace("kind = \"incline\"\nh_inlet_um = 20.0\nh_outlet_um = 10.0", "file = \"gap.csv\"");
    let file = write(&dir, "case.toml", &case);
    let run = |csv: &str| {
        write(&dir, "gap.csv", csv);
        let out = pfric().arg("film").arg(&file).output().unwrap();
        assert!(!out.status.success());
        String::from_utf8(out.stderr).unwrap()
    };
    let good: Vec<String> = (0..41).map(|i| format!("{}", 20.0 - 10.0 * i as f64 / 40.0)).collect();
    let err = run(&good[..40].join(","));
    assert!(err.contains("40 values") && err.contains("grid.nx = 41"), "{err}");
    let mut bad = good.clone();
    bad[7] = "abc".into();
    let err = run(&bad.join(","));
    assert!(err.contains("row 1, column 8") && err.contains("abc"), "{err}");
    let err = run(&format!("{}\n{}", good.join(","), good.join(",")));
    assert!(err.contains("2 rows") && err.contains("grid.ny = 1"), "{err}");
    // The same file, correct, solves.
    write(&dir, "gap.csv", &good.join(","));
    let out = pfric().arg("film").arg(&file).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn missing_file_is_an_error_not_a_panic() {
    let out = pfric().args(["film", "/nonexistent/case.toml"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("/nonexistent/case.toml") && !err.contains("panicked"), "{err}");
}
