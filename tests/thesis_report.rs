//! `pfric report` on committed sweep outputs (tests/fixtures/thesis: the
//! 4-4-clearance sweep, with its failed 0 um run, the App. B points sweep, and
//! the Fig. 5.5 sweep run with `--keep-runs`, its runs' cycle.csv cut down to
//! the four columns the report reads; copied from `pfric sweep
//! cases/thesis/...`): the tables and pictures are byte-for-byte the same on
//! a second run, the tables hold the inputs' numbers in the documented fixed
//! formats, and the Fig. 5.5 picture is drawn from runs whose dh/h column
//! holds the sweep's per-cycle maximum.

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
    for name in ["tables.md", "4-4-clearance.svg", "5-5-dh-over-h_cycle.svg", "5-5-dh-over-h_dh_over_h.svg"] {
        let (x, y) = (std::fs::read(a.join(name)).unwrap(), std::fs::read(b.join(name)).unwrap());
        assert!(x == y, "{name} differs between two runs on the same inputs");
    }
    // A points sweep gets a table but no picture; the Fig. 5.5 picture only
    // where the sweep kept its runs and their cycle.csv have dh_over_h.
    assert!(!a.join("b-viscosity-model.svg").exists());
    assert!(!a.join("5-5-dh-over-h.svg").exists());
    assert!(!a.join("4-4-clearance_dh_over_h.svg").exists() && !a.join("b-viscosity-model_dh_over_h.svg").exists());
    let svg = std::fs::read_to_string(a.join("5-5-dh-over-h_dh_over_h.svg")).unwrap();
    for legend in ["base", "solver.max_dh_over_h=0.05", "solver.max_dh_over_h=10", "thesis: 5 %"] {
        assert!(svg.contains(legend), "no `{legend}` in the Fig. 5.5 picture");
    }
    let tables = std::fs::read_to_string(a.join("tables.md")).unwrap();
    // Sweeps in name order.
    let (i44, ib) = (tables.find("## 4-4-clearance").unwrap(), tables.find("## b-viscosity-model").unwrap());
    assert!(i44 < ib);
    // Every ok row of the input appears with its figures at the documented decimals.
    for sweep in ["4-4-clearance", "b-viscosity-model", "5-5-dh-over-h"] {
        // This sweep's section (two sweeps can share a row's `| 0 | base |`).
        let start = tables.find(&format!("## {sweep}\n")).unwrap();
        let section = &tables[start..];
        let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
        let mut reader = csv::Reader::from_path(fixtures().join(sweep).join("sweep.csv")).unwrap();
        let h = reader.headers().unwrap().clone();
        let col = |n: &str| h.iter().position(|x| x == n).unwrap();
        for rec in reader.records() {
            let rec = rec.unwrap();
            let num = |n: &str| rec[col(n)].parse::<f64>().unwrap();
            // Sweeps that record the crank angle of the largest dh/h show it
            // after `max dh/h` (0 decimals); older sweeps have no such column.
            let dh_at = match h.iter().position(|x| x == "max_dh_over_h_ca_deg") {
                Some(i) => format!(" {:.0} |", rec[i].parse::<f64>().unwrap()),
                None => String::new(),
            };
            if &rec[col("status")] == "ok" {
                let cells = format!(
                    "| {:.3} | {:.3} | {:.4} | {:.3} | {:.3} | {:.2} | {:.0} | {:.4} |{dh_at} {:.4} | {} | ok |",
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
                    section.lines().find(|l| l.starts_with(&row)).unwrap_or_else(|| panic!("{sweep}: no row {row}"));
                assert!(line.ends_with(&cells), "{sweep}: row\n{line}\ndoes not end with\n{cells}");
            } else {
                // A failed run is listed as failed, with its error.
                let line = format!("| {} | {} |", &rec[col("run_id")], &rec[col("label")]);
                let row = section.lines().find(|l| l.starts_with(&line)).unwrap();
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

/// The Fig. 5.5 fixture's runs: the largest value of each run's dh_over_h
/// column is the sweep's `max_dh_over_h` (the same number, so to 1e-12
/// relative: printed and parsed through shortest round-trip decimals), at a
/// row within 2 degrees of `max_dh_over_h_ca_deg` (rows are 1 degree apart,
/// and a row holds the largest dh/h of the steps around it, one of which may
/// span more than a degree). So the picture shows the numbers the table
/// reports. Its 2-degree bins keep that peak: the report's bin maximum, not
/// a sample.
#[test]
fn fig_5_5_runs_hold_the_sweeps_maximum() {
    let dir = fixtures().join("5-5-dh-over-h");
    let mut reader = csv::Reader::from_path(dir.join("sweep.csv")).unwrap();
    let h = reader.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let mut runs = 0;
    for rec in reader.records() {
        let rec = rec.unwrap();
        let (max, at) = (
            rec[col("max_dh_over_h")].parse::<f64>().unwrap(),
            rec[col("max_dh_over_h_ca_deg")].parse::<f64>().unwrap(),
        );
        let mut cycle = csv::Reader::from_path(dir.join("runs").join(&rec[col("run_id")]).join("cycle.csv")).unwrap();
        let ch = cycle.headers().unwrap().clone();
        let (ica, idh) =
            (ch.iter().position(|x| x == "ca_deg").unwrap(), ch.iter().position(|x| x == "dh_over_h").unwrap());
        let rows: Vec<(f64, f64)> = cycle
            .records()
            .map(|r| {
                let r = r.unwrap();
                (r[ica].parse().unwrap(), r[idh].parse().unwrap())
            })
            .collect();
        let peak = rows.iter().map(|r| r.1).fold(0.0, f64::max);
        assert!((peak - max).abs() <= 1e-12 * max, "run {}: column max {peak} vs sweep {max}", &rec[0]);
        assert!(
            rows.iter().any(|r| r.1 == peak && (r.0 - at).abs() <= 2.0),
            "run {}: no peak row near {at} deg",
            &rec[0]
        );
        runs += 1;
    }
    assert_eq!(runs, 3);
}
