//! What `pfric cycle` writes besides its pictures (those are
//! [`crate::plot::cycle`]'s): the per-crank-angle table, the summary JSON and
//! the field snapshots.
//!
//! The cycle driver ([`pfric_dynamics::cycle`]) works in SI units; every
//! output here is in the unit its column or key name ends with:
//!
//! | suffix   | unit            | from SI        |
//! |----------|-----------------|----------------|
//! | `_um`    | micrometre      | m x 1e6        |
//! | `_mm`    | millimetre      | m x 1e3        |
//! | `_mm2`   | square mm       | m^2 x 1e6      |
//! | `_mpa`   | megapascal      | Pa x 1e-6      |
//! | `_kpa`   | kilopascal      | Pa x 1e-3      |
//! | `_mpa_s` | millipascal s   | Pa s x 1e3     |
//! | `_n`, `_w`, `_j`, `_deg` | N, W, J, degrees | unchanged |
//!
//! Files:
//!
//! * [`write_cycle_csv`]: one row per output crank angle of the last cycle;
//! * [`summary_json`] / [`write_summary_json`]: the cycle figures and the
//!   work counters, plus whatever the caller adds (`wall_s`, `case`, `status`);
//! * [`write_snapshots`]: `snapshot_<side>_<ca>deg.csv`, one per field snapshot.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use pfric_dynamics::cycle::{CycleCounters, CycleResult, CycleRow, SideRow, Snapshot};
use pfric_sweep::OutputFile;
use serde_json::{Map, Value};

/// m to um.
pub(crate) const UM_PER_M: f64 = 1e6;
/// m to mm.
pub(crate) const MM_PER_M: f64 = 1e3;
/// m^2 to mm^2.
pub(crate) const MM2_PER_M2: f64 = 1e6;
/// mm^3 per m^3.
const MM3_PER_M3: f64 = 1e9;
/// Pa to MPa.
pub(crate) const MPA_PER_PA: f64 = 1e-6;
/// Pa to kPa.
const KPA_PER_PA: f64 = 1e-3;
/// Pa s to mPa s.
const MPA_S_PER_PA_S: f64 = 1e3;

/// Column prefixes of the two sides, in the order of [`CycleRow::sides`].
const SIDE_PREFIXES: [&str; 2] = ["thrust_", "antithrust_"];

/// Per-side columns of the cycle table, in [`side_values`] order.
const SIDE_COLUMNS: [&str; 12] = [
    "min_gap_um",
    "wetted_area_mm2",
    "hydro_force_n",
    "contact_force_n",
    "hydro_friction_n",
    "contact_friction_n",
    "friction_power_w",
    "viscosity_mpa_s",
    "work_hydro_j",
    "work_contact_j",
    "peak_contact_pressure_mpa",
    "peak_film_pressure_mpa",
];

/// Columns of a snapshot file, in node order.
pub const SNAPSHOT_COLUMNS: [&str; 7] =
    ["z_mm", "s_mm", "gap_um", "pressure_mpa", "film_fraction", "contact_pressure_mpa", "shear_stress_kpa"];

/// Header of the cycle table: `ca_deg,e_t_um,e_b_um`, the twelve per-side
/// columns for `thrust_` then `antithrust_`, `balance_residual_n` and
/// `dh_over_h` (the thesis's Fig. 5.5: the largest relative change of the
/// film thickness over the integrator steps since the previous row).
pub fn cycle_csv_header() -> Vec<String> {
    let mut header = vec!["ca_deg".to_string(), "e_t_um".to_string(), "e_b_um".to_string()];
    for prefix in SIDE_PREFIXES {
        header.extend(SIDE_COLUMNS.iter().map(|c| format!("{prefix}{c}")));
    }
    header.push("balance_residual_n".to_string());
    header.push("dh_over_h".to_string());
    header
}

/// One side's figures in the units of [`SIDE_COLUMNS`].
fn side_values(side: &SideRow) -> [f64; 12] {
    [
        side.min_gap * UM_PER_M,
        side.wetted_area * MM2_PER_M2,
        side.hydro_force,
        side.contact_force,
        side.hydro_friction,
        side.contact_friction,
        side.friction_power,
        side.viscosity * MPA_S_PER_PA_S,
        side.work_hydro,
        side.work_contact,
        side.peak_contact_pressure * MPA_PER_PA,
        side.peak_film_pressure * MPA_PER_PA,
    ]
}

/// One row of the cycle table as numbers, in header order and units.
pub fn cycle_row_values(row: &CycleRow) -> Vec<f64> {
    let mut values = vec![row.ca_deg, row.e_t * UM_PER_M, row.e_b * UM_PER_M];
    for side in &row.sides {
        values.extend(side_values(side));
    }
    values.push(row.balance_residual);
    values.push(row.dh_over_h);
    values
}

/// One row of the cycle table, in header order.
fn cycle_csv_record(row: &CycleRow) -> Vec<String> {
    cycle_row_values(row).into_iter().map(number).collect()
}

/// A number as CSV text: plain decimals for moderate magnitudes, exponent
/// form for very small or very large ones; always the shortest text that
/// reads back to the same `f64` (`inf`, `NaN` as Rust spells them).
pub(crate) fn number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Writes the cycle table: one row per output crank angle of the last
/// cycle, columns as [`cycle_csv_header`].
pub fn write_cycle_csv(path: &Path, result: &CycleResult) -> Result<()> {
    let mut w = csv_writer(path)?;
    let writing = || format!("writing {}", path.display());
    w.write_record(cycle_csv_header()).with_context(writing)?;
    for row in &result.rows {
        w.write_record(cycle_csv_record(row)).with_context(writing)?;
    }
    w.flush().with_context(writing)?;
    Ok(())
}

/// A CSV writer on a new file `path` (through the output layer, whose
/// errors name the file).
pub fn csv_writer(path: &Path) -> Result<csv::Writer<OutputFile>> {
    let file = OutputFile::create(path, path).with_context(|| format!("creating {}", path.display()))?;
    Ok(csv::Writer::from_writer(file))
}

/// A JSON number, or `null` where JSON has none (infinite or NaN: the
/// change of the first cycle, the minimum gap of an empty table).
fn json_number(v: f64) -> Value {
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

/// The cycle figures and work counters as a JSON object, with the entries of
/// `extra` (the caller's `wall_s`, `case`, `status`, ...) added last; an
/// `extra` key that repeats a figure's key replaces it.
///
/// Keys: `friction_work_j`, `friction_work_hydro_j`, `friction_work_contact_j`,
/// `friction_work_thrust_j`, `friction_work_antithrust_j`, `fmep_kpa`,
/// `mean_friction_power_w`, `min_gap_um`, `min_gap_ca_deg`,
/// `peak_contact_pressure_mpa`, `peak_film_pressure_mpa` and its
/// `peak_film_pressure_ca_deg` (over the output rows), `slap_energy_j`, `max_dh_over_h`,
/// `max_dh_over_h_ca_deg`,
/// `cycles_to_periodic`, `periodic`, `last_cycle_change_um`, `imep_kpa`,
/// `film_axial_nodes`, `film_circumferential_nodes` (the grid run),
/// `cycle_changes_um` (one per cycle run, `null` for the first, which has
/// nothing to compare with), `output_rows`, `snapshots`, and the counters
/// `reynolds_solves`, `factorizations`, `film_newton_iterations`,
/// `bdf_steps`, `bdf_rejected_steps`, `bdf_limited_steps`, `bdf_newton_failures`, `rhs_evaluations`,
/// `failed_evaluations`, `jacobians`,
/// `coupling_iterations`, `coupling_jacobians`, `coupling_stalls`,
/// `coupling_levenberg`, `coupling_combined`, `combined_iterations`, `rows_as_steps`, `accepted_as_evaluated` (totals over the run), and
/// `reynolds_solves_per_cycle`, `factorizations_per_cycle`,
/// `bdf_steps_per_cycle` (totals over the cycles run), and per side
/// (`thrust_`, `antithrust_`) the film's balances over the last cycle:
/// `oil_in_mm3`, `oil_out_mm3`, `oil_stored_mm3`, `mass_balance`
/// (`(in - out - stored) / max(in, out)`), `film_friction_work_j` (the liner's
/// traction), `squeeze_work_j`, `dissipation_j` (of the velocity profile: its
/// Couette part at the nodes, its pressure-driven part over the faces) and `energy_balance` (`(friction + squeeze - dissipation) /
/// dissipation`), and `impacts` (the skirt's impacts on the liner over the
/// last cycle: steps at which the side comes within the asperities' reach
/// after one with no contact).
pub fn summary_json(result: &CycleResult, extra: Map<String, Value>) -> Value {
    let s = &result.summary;
    let c = &result.counters;
    let mut m = Map::new();
    let mut real = |key: &str, v: f64| {
        m.insert(key.to_string(), json_number(v));
    };
    real("friction_work_j", s.friction_work);
    real("friction_work_hydro_j", s.friction_work_hydro);
    real("friction_work_contact_j", s.friction_work_contact);
    real("friction_work_thrust_j", s.friction_work_thrust);
    real("friction_work_antithrust_j", s.friction_work_antithrust);
    real("fmep_kpa", s.fmep * KPA_PER_PA);
    real("mean_friction_power_w", s.mean_friction_power);
    real("min_gap_um", s.min_gap * UM_PER_M);
    real("min_gap_ca_deg", s.min_gap_ca_deg);
    real("peak_contact_pressure_mpa", s.peak_contact_pressure * MPA_PER_PA);
    real("peak_film_pressure_mpa", s.peak_film_pressure * MPA_PER_PA);
    real("peak_film_pressure_ca_deg", s.peak_film_pressure_ca_deg);
    real("slap_energy_j", s.slap_energy);
    real("max_dh_over_h", s.max_dh_over_h);
    real("max_dh_over_h_ca_deg", s.max_dh_over_h_ca_deg);
    real("last_cycle_change_um", s.last_cycle_change * UM_PER_M);
    real("imep_kpa", s.imep * KPA_PER_PA);
    // Work per cycle: the run's totals over the cycles it took.
    let cycles = s.cycles_to_periodic.max(1) as f64;
    real("reynolds_solves_per_cycle", c.reynolds_solves as f64 / cycles);
    real("factorizations_per_cycle", c.factorizations as f64 / cycles);
    real("bdf_steps_per_cycle", c.bdf_steps as f64 / cycles);
    let counts = [
        ("cycles_to_periodic", s.cycles_to_periodic),
        ("film_axial_nodes", s.film_nodes[0]),
        ("film_circumferential_nodes", s.film_nodes[1]),
        ("output_rows", result.rows.len()),
        ("snapshots", result.snapshots.len()),
    ];
    for (key, n) in counts.into_iter().chain(counter_fields(c)) {
        m.insert(key.to_string(), Value::from(n));
    }
    for (side, b) in SIDE_PREFIXES.iter().zip(&s.balances) {
        let mut real = |key: &str, v: f64| {
            m.insert(format!("{side}{key}"), json_number(v));
        };
        real("oil_in_mm3", b.oil_in * MM3_PER_M3);
        real("oil_out_mm3", b.oil_out * MM3_PER_M3);
        real("oil_stored_mm3", b.oil_stored * MM3_PER_M3);
        real("mass_balance", b.mass_balance);
        real("film_friction_work_j", b.friction_work);
        real("squeeze_work_j", b.squeeze_work);
        real("dissipation_j", b.dissipation);
        real("energy_balance", b.energy_balance);
    }
    for (side, n) in SIDE_PREFIXES.iter().zip(s.impacts) {
        m.insert(format!("{side}impacts"), Value::from(n));
    }
    m.insert("periodic".to_string(), Value::Bool(s.periodic));
    m.insert(
        "cycle_changes_um".to_string(),
        Value::Array(result.cycle_changes.iter().map(|&d| json_number(d * UM_PER_M)).collect()),
    );
    m.extend(extra);
    Value::Object(m)
}

/// Writes [`summary_json`] to `path`, pretty-printed.
pub fn write_summary_json(path: &Path, result: &CycleResult, extra: Map<String, Value>) -> Result<()> {
    let mut text = serde_json::to_string_pretty(&summary_json(result, extra))?;
    text.push('\n');
    pfric_sweep::write_file(path, text.as_bytes()).with_context(|| format!("writing {}", path.display()))
}

/// A crank angle as file-name text: `360`, `372.5` (at most three decimals).
pub(crate) fn ca_label(ca_deg: f64) -> String {
    let text = format!("{ca_deg:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// `<side>_<ca>deg`, the name shared by a snapshot's files.
pub fn snapshot_stem(snapshot: &Snapshot) -> String {
    format!("{}_{}deg", snapshot.side.name(), ca_label(snapshot.ca_deg))
}

/// Checks that a snapshot's fields fit its `nx x ny` grid.
pub(crate) fn check_snapshot(snapshot: &Snapshot) -> Result<()> {
    let n = snapshot.nx * snapshot.ny;
    let lengths = [
        ("z", snapshot.z.len(), snapshot.nx),
        ("s", snapshot.s.len(), snapshot.ny),
        ("gap", snapshot.gap.len(), n),
        ("pressure", snapshot.pressure.len(), n),
        ("film_fraction", snapshot.film_fraction.len(), n),
        ("contact_pressure", snapshot.contact_pressure.len(), n),
        ("shear_stress", snapshot.shear_stress.len(), n),
    ];
    for (field, len, expected) in lengths {
        if len != expected {
            bail!(
                "snapshot {}: {field} has {len} values, the {} x {} grid needs {expected}",
                snapshot_stem(snapshot),
                snapshot.nx,
                snapshot.ny
            );
        }
    }
    Ok(())
}

/// Writes one CSV per snapshot, `dir/snapshot_<side>_<ca>deg.csv` (the
/// folder is created if missing), with one row per node in the grid's order
/// (z fastest) and the columns `z_mm` (from the skirt top, down), `s_mm`
/// (arc from the side's centre), `gap_um`, `pressure_mpa` (film),
/// `film_fraction`, `contact_pressure_mpa`, `shear_stress_kpa` (the film's
/// axial shear on the skirt, + down). A snapshot whose side and crank
/// angle repeat an earlier one's is the same field and is written once.
/// Returns the files written.
pub fn write_snapshots(dir: &Path, result: &CycleResult) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    let mut seen = HashSet::new();
    for snapshot in &result.snapshots {
        let stem = snapshot_stem(snapshot);
        if !seen.insert(stem.clone()) {
            continue;
        }
        check_snapshot(snapshot)?;
        let path = dir.join(format!("snapshot_{stem}.csv"));
        let mut w = csv_writer(&path)?;
        let writing = || format!("writing {}", path.display());
        w.write_record(SNAPSHOT_COLUMNS).with_context(writing)?;
        for j in 0..snapshot.ny {
            for i in 0..snapshot.nx {
                let k = j * snapshot.nx + i;
                w.write_record([
                    number(snapshot.z[i] * MM_PER_M),
                    number(snapshot.s[j] * MM_PER_M),
                    number(snapshot.gap[k] * UM_PER_M),
                    number(snapshot.pressure[k] * MPA_PER_PA),
                    number(snapshot.film_fraction[k]),
                    number(snapshot.contact_pressure[k] * MPA_PER_PA),
                    number(snapshot.shear_stress[k] * KPA_PER_PA),
                ])
                .with_context(writing)?;
            }
        }
        w.flush().with_context(writing)?;
        written.push(path);
    }
    Ok(written)
}

/// The work counters of summary.json by key, totals over the run: a
/// finished run's and, up to its failure, a failed run's.
pub fn counter_fields(c: &CycleCounters) -> [(&'static str, usize); 20] {
    [
        ("reynolds_solves", c.reynolds_solves),
        ("factorizations", c.factorizations),
        ("coarse_factorizations", c.coarse_factorizations),
        ("warm_start_failures", c.warm_start_failures),
        ("film_newton_iterations", c.film_newton_iterations),
        ("bdf_steps", c.bdf_steps),
        ("bdf_rejected_steps", c.bdf_rejected),
        ("bdf_limited_steps", c.bdf_limited),
        ("bdf_newton_failures", c.bdf_newton_failures),
        ("rhs_evaluations", c.rhs_evaluations),
        ("failed_evaluations", c.failed_evaluations),
        ("jacobians", c.jacobians),
        ("coupling_iterations", c.coupling_iterations),
        ("coupling_jacobians", c.coupling_jacobians),
        ("coupling_stalls", c.coupling_stalls),
        ("coupling_levenberg", c.coupling_levenberg),
        ("coupling_combined", c.coupling_combined),
        ("combined_iterations", c.combined_iterations),
        ("rows_as_steps", c.rows_as_steps),
        ("accepted_as_evaluated", c.accepted_as_evaluated),
    ]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use pfric_dynamics::cycle::FilmBalance;
    use pfric_dynamics::cycle::{CycleCounters, CycleSummary};
    use pfric_dynamics::skirt::Side;

    /// One side's figures at crank angle `ca` (deg), distinct per side.
    fn side_row(ca: f64, side: usize) -> SideRow {
        let phi = ca.to_radians() + side as f64;
        SideRow {
            min_gap: 3.0e-6 + 1.5e-6 * phi.sin(),
            wetted_area: 1.2e-3 + 4.0e-4 * phi.cos(),
            hydro_force: 800.0 * phi.sin(),
            contact_force: 50.0 * (2.0 * phi).cos().max(0.0),
            hydro_friction: -12.0 * phi.cos(),
            contact_friction: 3.0 * phi.sin().max(0.0),
            friction_power: 150.0 + 40.0 * phi.sin(),
            viscosity: 8.5e-3 + 1.0e-4 * phi.cos(),
            work_hydro: 0.3 * ca / 720.0 + 0.01 * side as f64,
            work_contact: 0.05 * ca / 720.0,
            peak_contact_pressure: 2.0e7 * phi.sin().abs(),
            peak_film_pressure: 3.0e7 * phi.cos().abs(),
        }
    }

    fn snapshot(side: Side, ca_deg: f64, nx: usize, ny: usize) -> Snapshot {
        let n = nx * ny;
        let z: Vec<f64> = (0..nx).map(|i| 0.04 * i as f64 / (nx - 1) as f64).collect();
        let s: Vec<f64> = (0..ny).map(|j| -0.025 + 0.05 * j as f64 / (ny - 1) as f64).collect();
        let gap = (0..n).map(|k| 4.0e-6 + 1.0e-6 * ((k % nx) as f64) + 0.5e-6 * ((k / nx) as f64)).collect();
        let pressure = (0..n).map(|k| 1.0e6 * ((k % nx) as f64 * 0.7).sin().max(0.0)).collect();
        let film_fraction = (0..n).map(|k| if k % 3 == 0 { 0.6 } else { 1.0 }).collect();
        let contact_pressure = (0..n).map(|k| if k % nx == 0 { 3.0e6 } else { 0.0 }).collect();
        let shear_stress = (0..n).map(|k| 2.0e4 - 1.0e3 * (k % nx) as f64).collect();
        Snapshot { ca_deg, side, nx, ny, z, s, gap, pressure, film_fraction, contact_pressure, shear_stress }
    }

    /// A hand-built cycle: rows every 10 deg over 0..=720, two snapshots.
    /// A cycle result made up to exercise every column and picture.
    pub(crate) fn synthetic() -> CycleResult {
        let rows: Vec<CycleRow> = (0..=72)
            .map(|k| {
                let ca = 10.0 * k as f64;
                CycleRow {
                    ca_deg: ca,
                    e_t: 8.0e-6 * ca.to_radians().sin(),
                    e_b: -5.0e-6 * ca.to_radians().cos(),
                    sides: [side_row(ca, 0), side_row(ca, 1)],
                    balance_residual: 1.0e-9 * k as f64,
                    dh_over_h: 0.001 * (k % 7) as f64,
                }
            })
            .collect();
        let summary = CycleSummary {
            friction_work: 0.71,
            friction_work_hydro: 0.61,
            friction_work_contact: 0.10,
            friction_work_thrust: 0.355,
            friction_work_antithrust: 0.365,
            fmep: 12_500.0,
            mean_friction_power: 250.0,
            min_gap: 1.5e-6,
            min_gap_ca_deg: 90.0,
            peak_contact_pressure: 2.0e7,
            peak_film_pressure: 3.5e7,
            peak_film_pressure_ca_deg: 378.0,
            slap_energy: 0.02,
            impacts: [3, 1],
            max_dh_over_h: 0.08,
            max_dh_over_h_ca_deg: 372.5,
            film_nodes: [6, 4],
            cycles_to_periodic: 3,
            periodic: true,
            last_cycle_change: 2.0e-8,
            imep: 1.1e6,
            balances: [
                FilmBalance {
                    oil_in: 2.0e-6,
                    oil_out: 1.9e-6,
                    oil_stored: 0.1e-6,
                    mass_balance: 1e-5,
                    friction_work: 0.3,
                    squeeze_work: 0.05,
                    dissipation: 0.35,
                    energy_balance: -2e-4,
                },
                FilmBalance { oil_in: 1.0e-6, ..Default::default() },
            ],
        };
        let counters = CycleCounters {
            reynolds_solves: 1000,
            factorizations: 900,
            coarse_factorizations: 40,
            warm_start_failures: 2,
            film_newton_iterations: 3000,
            bdf_steps: 400,
            bdf_rejected: 12,
            bdf_limited: 30,
            bdf_newton_failures: 5,
            rhs_evaluations: 1100,
            failed_evaluations: 7,
            jacobians: 30,
            coupling_iterations: 5,
            coupling_jacobians: 2,
            coupling_stalls: 1,
            coupling_levenberg: 3,
            coupling_combined: 4,
            combined_iterations: 9,
            rows_as_steps: 6,
            accepted_as_evaluated: 8,
        };
        CycleResult {
            rows,
            summary,
            snapshots: vec![snapshot(Side::Thrust, 360.0, 6, 4), snapshot(Side::AntiThrust, 372.5, 6, 4)],
            counters,
            cycle_changes: vec![f64::INFINITY, 3.0e-7, 2.0e-8],
        }
    }

    fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
        let mut rdr = csv::Reader::from_path(path).unwrap();
        let header = rdr.headers().unwrap().iter().map(str::to_string).collect();
        let rows = rdr.records().map(|r| r.unwrap().iter().map(|v| v.parse::<f64>().unwrap()).collect()).collect();
        (header, rows)
    }

    #[test]
    fn cycle_csv_header_rows_and_units() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cycle.csv");
        let result = synthetic();
        write_cycle_csv(&path, &result).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let expected_header = "ca_deg,e_t_um,e_b_um,\
            thrust_min_gap_um,thrust_wetted_area_mm2,thrust_hydro_force_n,thrust_contact_force_n,\
            thrust_hydro_friction_n,thrust_contact_friction_n,thrust_friction_power_w,thrust_viscosity_mpa_s,\
            thrust_work_hydro_j,thrust_work_contact_j,thrust_peak_contact_pressure_mpa,\
            thrust_peak_film_pressure_mpa,antithrust_min_gap_um,antithrust_wetted_area_mm2,antithrust_hydro_force_n,antithrust_contact_force_n,\
            antithrust_hydro_friction_n,antithrust_contact_friction_n,antithrust_friction_power_w,\
            antithrust_viscosity_mpa_s,antithrust_work_hydro_j,antithrust_work_contact_j,\
            antithrust_peak_contact_pressure_mpa,antithrust_peak_film_pressure_mpa,balance_residual_n,dh_over_h";
        assert_eq!(text.lines().next().unwrap(), expected_header);
        let (header, rows) = read_csv(&path);
        assert_eq!(header.len(), 3 + 2 * 12 + 2);
        assert_eq!(rows.len(), result.rows.len());
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        for (row, values) in result.rows.iter().zip(&rows) {
            assert_eq!(values.len(), header.len());
            assert_relative_eq!(values[col("ca_deg")], row.ca_deg);
            assert_relative_eq!(values[col("e_t_um")], row.e_t * 1e6, max_relative = 1e-12);
            assert_relative_eq!(values[col("e_b_um")], row.e_b * 1e6, max_relative = 1e-12);
            for (side, prefix) in row.sides.iter().zip(["thrust_", "antithrust_"]) {
                let v = |c: &str| values[col(&format!("{prefix}{c}"))];
                assert_relative_eq!(v("min_gap_um"), side.min_gap * 1e6, max_relative = 1e-12);
                assert_relative_eq!(v("wetted_area_mm2"), side.wetted_area * 1e6, max_relative = 1e-12);
                assert_relative_eq!(v("hydro_force_n"), side.hydro_force, max_relative = 1e-12);
                assert_relative_eq!(v("contact_force_n"), side.contact_force, max_relative = 1e-12);
                assert_relative_eq!(v("hydro_friction_n"), side.hydro_friction, max_relative = 1e-12);
                assert_relative_eq!(v("contact_friction_n"), side.contact_friction, max_relative = 1e-12);
                assert_relative_eq!(v("friction_power_w"), side.friction_power, max_relative = 1e-12);
                assert_relative_eq!(v("viscosity_mpa_s"), side.viscosity * 1e3, max_relative = 1e-12);
                assert_relative_eq!(v("work_hydro_j"), side.work_hydro, max_relative = 1e-12);
                assert_relative_eq!(v("work_contact_j"), side.work_contact, max_relative = 1e-12);
                assert_relative_eq!(
                    v("peak_contact_pressure_mpa"),
                    side.peak_contact_pressure * 1e-6,
                    max_relative = 1e-12
                );
                assert_relative_eq!(v("peak_film_pressure_mpa"), side.peak_film_pressure * 1e-6, max_relative = 1e-12);
            }
            assert_relative_eq!(values[col("balance_residual_n")], row.balance_residual, max_relative = 1e-12);
            assert_relative_eq!(values[col("dh_over_h")], row.dh_over_h, max_relative = 1e-12);
        }
        // A value spot-checked by hand: 3 um + 1.5 um sin(90 deg) at 90 deg, thrust.
        assert_relative_eq!(rows[9][col("thrust_min_gap_um")], 4.5, max_relative = 1e-12);
        assert_relative_eq!(rows[9][col("thrust_peak_contact_pressure_mpa")], 20.0, max_relative = 1e-12);
    }

    #[test]
    fn numbers_read_back_exactly() {
        for v in [0.0, 1.0, -2.5, 1e-4, 9.99e-5, 1.234e-9, 3.0e17, 720.0, 1.0 / 3.0, -7.25e-12] {
            assert_eq!(number(v).parse::<f64>().unwrap(), v, "{}", number(v));
        }
        assert_eq!(number(90.0), "90");
        assert_eq!(number(1.5e-9), "1.5e-9");
        assert_eq!(number(f64::INFINITY), "inf");
    }

    #[test]
    fn summary_keys_and_units() {
        let result = synthetic();
        let mut extra = Map::new();
        extra.insert("wall_s".to_string(), Value::from(12.5));
        extra.insert("case".to_string(), Value::from("cases/demo.toml"));
        extra.insert("status".to_string(), Value::from("ok"));
        let json = summary_json(&result, extra);
        let keys = [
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
            "peak_film_pressure_mpa",
            "peak_film_pressure_ca_deg",
            "slap_energy_j",
            "max_dh_over_h",
            "max_dh_over_h_ca_deg",
            "cycles_to_periodic",
            "periodic",
            "last_cycle_change_um",
            "imep_kpa",
            "reynolds_solves",
            "factorizations",
            "film_newton_iterations",
            "bdf_steps",
            "bdf_rejected_steps",
            "bdf_limited_steps",
            "bdf_newton_failures",
            "rhs_evaluations",
            "failed_evaluations",
            "jacobians",
            "coupling_iterations",
            "coupling_jacobians",
            "coupling_stalls",
            "coupling_levenberg",
            "coupling_combined",
            "combined_iterations",
            "rows_as_steps",
            "accepted_as_evaluated",
            "cycle_changes_um",
            "thrust_oil_out_mm3",
            "thrust_film_friction_work_j",
            "antithrust_mass_balance",
            "antithrust_energy_balance",
            "wall_s",
            "case",
            "status",
        ];
        for key in keys {
            assert!(json.get(key).is_some(), "missing {key}");
        }
        let f = |key: &str| json[key].as_f64().unwrap();
        assert_relative_eq!(f("friction_work_j"), 0.71);
        assert_relative_eq!(f("friction_work_hydro_j"), 0.61);
        assert_relative_eq!(f("friction_work_contact_j"), 0.10);
        assert_relative_eq!(f("friction_work_thrust_j"), 0.355);
        assert_relative_eq!(f("friction_work_antithrust_j"), 0.365);
        assert_relative_eq!(f("fmep_kpa"), 12.5, max_relative = 1e-12);
        assert_relative_eq!(f("imep_kpa"), 1100.0, max_relative = 1e-12);
        assert_relative_eq!(f("mean_friction_power_w"), 250.0);
        assert_relative_eq!(f("min_gap_um"), 1.5, max_relative = 1e-12);
        assert_relative_eq!(f("min_gap_ca_deg"), 90.0);
        assert_relative_eq!(f("peak_contact_pressure_mpa"), 20.0, max_relative = 1e-12);
        assert_relative_eq!(f("slap_energy_j"), 0.02);
        assert_eq!((json["thrust_impacts"].as_u64(), json["antithrust_impacts"].as_u64()), (Some(3), Some(1)));
        assert_relative_eq!(f("peak_film_pressure_mpa"), 35.0, max_relative = 1e-12);
        assert_relative_eq!(f("peak_film_pressure_ca_deg"), 378.0);
        assert_relative_eq!(f("max_dh_over_h"), 0.08);
        assert_relative_eq!(f("max_dh_over_h_ca_deg"), 372.5);
        assert_relative_eq!(f("thrust_oil_in_mm3"), 2000.0, max_relative = 1e-12);
        assert_relative_eq!(f("thrust_oil_stored_mm3"), 100.0, max_relative = 1e-12);
        assert_relative_eq!(f("thrust_mass_balance"), 1e-5);
        assert_relative_eq!(f("thrust_squeeze_work_j"), 0.05);
        assert_relative_eq!(f("thrust_dissipation_j"), 0.35);
        assert_relative_eq!(f("thrust_energy_balance"), -2e-4);
        assert_relative_eq!(f("antithrust_oil_in_mm3"), 1000.0, max_relative = 1e-12);
        assert_eq!(json["film_axial_nodes"], 6);
        assert_eq!(json["film_circumferential_nodes"], 4);
        assert_relative_eq!(f("last_cycle_change_um"), 0.02, max_relative = 1e-12);
        assert_eq!(json["cycles_to_periodic"], 3);
        assert_eq!(json["periodic"], true);
        assert_eq!(json["reynolds_solves"], 1000);
        assert_eq!(json["factorizations"], 900);
        assert_eq!(json["film_newton_iterations"], 3000);
        assert_eq!(json["bdf_steps"], 400);
        assert_eq!(json["bdf_rejected_steps"], 12);
        assert_eq!(json["bdf_limited_steps"], 30);
        assert_eq!(json["bdf_newton_failures"], 5);
        assert_eq!(json["rhs_evaluations"], 1100);
        assert_eq!(json["failed_evaluations"], 7);
        assert_eq!(json["jacobians"], 30);
        assert_eq!(json["coupling_iterations"], 5);
        assert_eq!(json["coupling_jacobians"], 2);
        assert_eq!(json["coupling_stalls"], 1);
        assert_eq!(json["coupling_levenberg"], 3);
        assert_eq!(json["coupling_combined"], 4);
        assert_eq!(json["combined_iterations"], 9);
        assert_eq!(json["rows_as_steps"], 6);
        assert_eq!(json["accepted_as_evaluated"], 8);
        assert_eq!(json["output_rows"], 73);
        assert_eq!(json["snapshots"], 2);
        let changes = json["cycle_changes_um"].as_array().unwrap();
        assert_eq!(changes.len(), 3);
        assert!(changes[0].is_null(), "the first cycle has no change");
        assert_relative_eq!(changes[1].as_f64().unwrap(), 0.3, max_relative = 1e-12);
        assert_relative_eq!(changes[2].as_f64().unwrap(), 0.02, max_relative = 1e-12);
        assert_eq!(json["case"], "cases/demo.toml");
        assert_eq!(json["status"], "ok");
        assert_relative_eq!(f("wall_s"), 12.5);

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        write_summary_json(&path, &result, Map::new()).unwrap();
        let back: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_relative_eq!(back["fmep_kpa"].as_f64().unwrap(), 12.5, max_relative = 1e-12);
        assert!(back.get("status").is_none());
    }

    #[test]
    fn summary_of_a_single_cycle_has_null_change() {
        let mut result = synthetic();
        result.cycle_changes = vec![f64::INFINITY];
        result.summary.last_cycle_change = f64::INFINITY;
        result.summary.periodic = false;
        let json = summary_json(&result, Map::new());
        assert!(json["last_cycle_change_um"].is_null());
        assert_eq!(json["periodic"], false);
        assert!(serde_json::to_string(&json).is_ok());
    }

    #[test]
    fn snapshot_files_rows_and_units() {
        let dir = tempfile::tempdir().unwrap();
        let mut result = synthetic();
        // A repeat of the first snapshot is written once.
        result.snapshots.push(result.snapshots[0].clone());
        let files = write_snapshots(&dir.path().join("snapshots"), &result).unwrap();
        let names: Vec<String> = files.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
        assert_eq!(names, ["snapshot_thrust_360deg.csv", "snapshot_antithrust_372.5deg.csv"]);
        for (path, snap) in files.iter().zip(&result.snapshots) {
            let (header, rows) = read_csv(path);
            assert_eq!(header, SNAPSHOT_COLUMNS);
            assert_eq!(rows.len(), snap.nx * snap.ny);
            for (k, r) in rows.iter().enumerate() {
                let (i, j) = (k % snap.nx, k / snap.nx);
                assert_relative_eq!(r[0], snap.z[i] * 1e3, max_relative = 1e-12);
                assert_relative_eq!(r[1], snap.s[j] * 1e3, max_relative = 1e-12);
                assert_relative_eq!(r[2], snap.gap[k] * 1e6, max_relative = 1e-12);
                assert_relative_eq!(r[3], snap.pressure[k] * 1e-6, max_relative = 1e-12);
                assert_relative_eq!(r[4], snap.film_fraction[k]);
                assert_relative_eq!(r[5], snap.contact_pressure[k] * 1e-6, max_relative = 1e-12);
                assert_relative_eq!(r[6], snap.shear_stress[k] * 1e-3, max_relative = 1e-12);
            }
        }
        // Node (0, 0): z = 0, s = -25 mm, gap 4 um, contact pressure 3 MPa.
        let (_, rows) = read_csv(&files[0]);
        assert_eq!(rows[0], [0.0, -25.0, 4.0, 0.0, 0.6, 3.0, 20.0]);
    }

    #[test]
    fn a_snapshot_that_does_not_fit_its_grid_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let mut result = synthetic();
        result.snapshots[1].pressure.pop();
        let err = write_snapshots(dir.path(), &result).unwrap_err().to_string();
        assert!(err.contains("pressure has 23 values"), "{err}");
        assert!(crate::plot::cycle::write_plots(dir.path(), &result, &["svg"]).is_err());
    }
}
