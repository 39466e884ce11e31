//! `pfric report` on committed sweep outputs (tests/fixtures/thesis: the
//! 4-4-clearance sweep, with its failed 0 um run, and the App. B points sweep,
//! copied from `pfric sweep cases/thesis/...`): the tables are byte-for-byte
//! the same on a second run, and they hold the inputs' numbers in the
//! documented fixed formats.

use std::path::{Path, PathBuf};
use std::process::Command;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/thesis")
}

fn report(out: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_pfric"))
        .arg("report")
        .arg(fixtures())
        .arg("--out")
        .arg(out)
        .args(["--formats", "svg"])
        .output()
        .unwrap();
    assert!(o.status.success(), "pfric report: {}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn report_is_byte_stable_and_holds_the_inputs_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    report(&a);
    report(&b);
    for name in ["tables.md", "4-4-clearance.svg"] {
        let (x, y) = (std::fs::read(a.join(name)).unwrap(), std::fs::read(b.join(name)).unwrap());
        assert!(x == y, "{name} differs between two runs on the same inputs");
    }
    // A points sweep gets a table but no picture.
    assert!(!a.join("b-viscosity-model.svg").exists());
    let tables = std::fs::read_to_string(a.join("tables.md")).unwrap();
    // Sweeps in name order.
    let (i44, ib) = (tables.find("## 4-4-clearance").unwrap(), tables.find("## b-viscosity-model").unwrap());
    assert!(i44 < ib);
    // Every ok row of the input appears with its figures at the documented decimals.
    for sweep in ["4-4-clearance", "b-viscosity-model"] {
        let mut reader = csv::Reader::from_path(fixtures().join(sweep).join("sweep.csv")).unwrap();
        let h = reader.headers().unwrap().clone();
        let col = |n: &str| h.iter().position(|x| x == n).unwrap();
        for rec in reader.records() {
            let rec = rec.unwrap();
            let num = |n: &str| rec[col(n)].parse::<f64>().unwrap();
            if &rec[col("status")] == "ok" {
                let cells = format!(
                    "| {:.3} | {:.3} | {:.4} | {:.3} | {:.3} | {:.2} | {:.0} | {:.4} | {:.4} | {} | ok |",
                    num("friction_work_j"),
                    num("friction_work_hydro_j"),
                    num("friction_work_contact_j"),
                    num("friction_work_thrust_j"),
                    num("friction_work_antithrust_j"),
                    num("min_gap_um"),
                    num("min_gap_ca_deg"),
                    num("max_dh_over_h"),
                    num("slap_energy_j"),
                    &rec[col("periodic")],
                );
                let row = format!("| {} | {} |", &rec[col("run_id")], &rec[col("label")]);
                let line =
                    tables.lines().find(|l| l.starts_with(&row)).unwrap_or_else(|| panic!("{sweep}: no row {row}"));
                assert!(line.ends_with(&cells), "{sweep}: row\n{line}\ndoes not end with\n{cells}");
            } else {
                // A failed run is listed as failed, with its error.
                let line = format!("| {} | {} |", &rec[col("run_id")], &rec[col("label")]);
                let row = tables.lines().find(|l| l.starts_with(&line)).unwrap();
                assert!(row.ends_with("| - | failed |"), "{row}");
                let err = &rec[col("error")];
                assert!(!err.is_empty());
                assert!(tables.contains(&format!("- run {} ({}): {}", &rec[col("run_id")], &rec[col("label")], err)));
            }
        }
    }
    // The fixture's clearance = 0 run did fail: the report must say so in the table's count.
    assert!(tables.contains("Design `full-factorial`; 9 runs, 8 ok, 1 failed."));
    // No wall time in the tables.
    assert!(!tables.contains("wall"));
}
