//! Runs `pfric film --json` on generated film files, and the generators of
//! the VALIDATION.md film-solver cases. Shared by `tests/film_validation.rs`
//! (the tolerance tests) and `tests/film_reference_table.rs` (the table of
//! errors in docs/validation/film-references.md), so both run exactly the
//! same cases.
//!
//! Not part of `mod common` (which stays `std`-only and independent of the
//! production code): declare it with
//! `#[path = "common/film_cases.rs"] mod film_cases;`.
#![allow(dead_code)]

use std::process::Command;

use serde_json::Value;

/// The viscosity of every generated case, Pa s.
pub const MU: f64 = 0.01;

pub struct Run {
    pub json: Value,
    /// Rows of x_m, y_m, h_m, p_pa, theta.
    pub field: Vec<[f64; 5]>,
}

impl Run {
    pub fn f(&self, key: &str) -> f64 {
        self.json[key].as_f64().unwrap_or_else(|| panic!("no {key} in {}", self.json))
    }
    pub fn journal(&self, key: &str) -> f64 {
        self.json["journal"][key].as_f64().unwrap()
    }
}

/// Runs `pfric film` on a film file (and an optional gap CSV) and reads the
/// JSON report and the node field.
pub fn film(toml: &str, gap_csv: Option<&str>) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let case = dir.path().join("case.toml");
    std::fs::write(&case, toml).unwrap();
    if let Some(csv) = gap_csv {
        std::fs::write(dir.path().join("gap.csv"), csv).unwrap();
    }
    let field = dir.path().join("field.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_pfric"))
        .arg("film")
        .arg(&case)
        .arg("--json")
        .arg("--field")
        .arg(&field)
        .output()
        .unwrap();
    assert!(out.status.success(), "pfric film failed:\n{}\n{toml}", String::from_utf8_lossy(&out.stderr));
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    let text = std::fs::read_to_string(&field).unwrap();
    let field = text
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|s| s.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3], v[4]]
        })
        .collect();
    Run { json, field }
}

/// Runs `pfric film --json` on a film file on disk.
pub fn film_file(path: &std::path::Path) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_pfric")).arg("film").arg(path).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Observed order of accuracy from errors on grids refined by 2 each time.
pub fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// VALIDATION 1 and 2: a plane slider, gap falling linearly from `h_in` to
/// `h_out` along x, sliding at 1 m/s.
pub fn slider_case(nx: usize, ny: usize, length: f64, width: f64, h_in: f64, h_out: f64, cav: &str) -> String {
    format!(
        "[grid]\nlength_mm = {}\nwidth_mm = {}\nnx = {nx}\nny = {ny}\n\
         [gap]\nkind = \"incline\"\nh_inlet_um = {}\nh_outlet_um = {}\n\
         [motion]\nspeed_m_s = 1.0\n[oil]\nviscosity_pa_s = {MU}\n[solver]\ncavitation = \"{cav}\"\ntolerance = 1e-12\n",
        length * 1e3,
        width * 1e3,
        h_in * 1e6,
        h_out * 1e6
    )
}

/// VALIDATION 3: a rigid cylinder (parabolic gap) on a plane moving at 2 m/s,
/// the minimum gap `x_in` from the inlet edge.
pub fn cylinder_case(nx: usize, x_in: f64, x_out: f64, radius: f64, h0: f64, cav: &str) -> String {
    format!(
        "[grid]\nlength_mm = {}\nwidth_mm = 1.0\nnx = {nx}\nny = 1\n\
         [gap]\nkind = \"parabolic\"\nh_min_um = {}\nradius_mm = {}\nx_min_mm = {}\n\
         [motion]\nspeed_m_s = 2.0\n[oil]\nviscosity_pa_s = {MU}\n[solver]\ncavitation = \"{cav}\"\ntolerance = 1e-12\n",
        (x_in + x_out) * 1e3,
        h0 * 1e6,
        radius * 1e3,
        x_in * 1e3
    )
}

/// The rupture of a cylinder-plane run, measured from the minimum gap: the
/// first node downstream of it where the film has cavitated (p at p_cav for
/// `reynolds`, theta < 1 for `jfo`).
pub fn cylinder_rupture(run: &Run, x_in: f64, cav: &str) -> f64 {
    run.field
        .iter()
        .find(|r| r[0] > x_in && if cav == "jfo" { r[4] < 1.0 - 1e-9 } else { r[3] <= 1e-6 })
        .map(|r| r[0] - x_in)
        .expect("the film must rupture")
}

/// VALIDATION 4: a journal bearing unrolled into a periodic strip, surface
/// speed 10 m/s.
pub fn journal_case(nx: usize, ny: usize, radius: f64, length: f64, c: f64, eps: f64, cav: &str) -> String {
    format!(
        "[grid]\nlength_mm = {}\nwidth_mm = {}\nnx = {nx}\nny = {ny}\nperiodic_x = true\n\
         [gap]\nkind = \"journal\"\nclearance_um = {}\neccentricity_ratio = {eps}\n\
         [motion]\nspeed_m_s = 10.0\n[oil]\nviscosity_pa_s = {MU}\n[solver]\ncavitation = \"{cav}\"\ntolerance = 1e-11\n",
        2.0 * std::f64::consts::PI * radius * 1e3,
        length * 1e3,
        c * 1e6
    )
}

/// VALIDATION 5a: a 10 mm strip with a uniform 5 um gap closing at `v`.
pub fn strip_case(nx: usize, v: f64) -> String {
    format!(
        "[grid]\nlength_mm = 10.0\nwidth_mm = 1.0\nnx = {nx}\nny = 1\n[gap]\nkind = \"uniform\"\nh_um = 5.0\n\
         [motion]\nsqueeze_m_s = {}\n[oil]\nviscosity_pa_s = {MU}\n",
        -v
    )
}

/// VALIDATION 5b: a disk of `radius` (gap 10 um) cut out of a square of side
/// 2.2 `radius` by the wetting mask (1000 um outside, 20 um oil layer),
/// closing at `v`. Returns the film file and its gap CSV.
pub fn disk_case(n: usize, radius: f64, v: f64) -> (String, String) {
    let side = 2.2 * radius;
    let d = side / (n - 1) as f64;
    let mut csv = String::new();
    for j in 0..n {
        let row: Vec<String> = (0..n)
            .map(|i| {
                let (x, y) = (i as f64 * d - side / 2.0, j as f64 * d - side / 2.0);
                if x.hypot(y) <= radius {
                    "10".into()
                } else {
                    "1000".into()
                }
            })
            .collect();
        csv.push_str(&row.join(","));
        csv.push('\n');
    }
    let toml = format!(
        "[grid]\nlength_mm = {0}\nwidth_mm = {0}\nnx = {n}\nny = {n}\n[gap]\nfile = \"gap.csv\"\n\
         [motion]\nsqueeze_m_s = {1}\n[oil]\nviscosity_pa_s = {MU}\n[solver]\ncavitation = \"none\"\n\
         [supply]\noil_film_um = 20.0\n",
        side * 1e3,
        -v
    );
    (toml, csv)
}

/// VALIDATION 6: the pocketed pad of Almqvist et al. (2014), JFO cavitation.
pub fn pocket_case(nx: usize) -> String {
    format!(
        "[grid]\nlength_mm = 20.0\nwidth_mm = 1.0\nnx = {nx}\nny = 1\n\
         [gap]\nkind = \"pocket\"\nh_um = 1.0\npocket_h_um = 10.0\npocket_start_mm = 2.0\npocket_end_mm = 5.0\n\
         [motion]\nspeed_m_s = 1.0\n[oil]\nviscosity_pa_s = 0.01\n\
         [pressure]\nboundary_pa = 100000.0\ncavitation_pa = 50000.0\n[solver]\ncavitation = \"jfo\"\ntolerance = 1e-12\n"
    )
}

/// The first and last cavitated nodes (theta < 1) of a run, and the film
/// fraction at the middle cavitated node.
pub fn cavitated_zone(run: &Run) -> (f64, f64, f64) {
    let cav: Vec<&[f64; 5]> = run.field.iter().filter(|row| row[4] < 1.0 - 1e-9).collect();
    (cav.first().unwrap()[0], cav.last().unwrap()[0], cav[cav.len() / 2][4])
}

/// VALIDATION 7: the shipped skirt-like patch (cases/film/skirt-patch.toml).
pub fn skirt_patch_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/film/skirt-patch.toml")
}

/// Net flux (edges plus storage) over gross edge flux of a `pfric film` report.
pub fn mass_residual(v: &Value) -> f64 {
    let flows: Vec<f64> =
        ["flow_out_x_start_m3_s", "flow_out_x_end_m3_s", "flow_out_y_start_m3_s", "flow_out_y_end_m3_s"]
            .iter()
            .map(|k| v[k].as_f64().unwrap())
            .collect();
    let gross: f64 = flows.iter().map(|f| f.abs()).sum();
    let net = flows.iter().sum::<f64>() + v["storage_rate_m3_s"].as_f64().unwrap();
    net.abs() / gross
}
