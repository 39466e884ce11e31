//! `pfric cycle --vtk`: the skirt's films as ParaView files.
//!
//! One VTK XML unstructured grid per output crank angle,
//! `vtk/skirt_<ca>deg.vtu`, holds both skirt sides wrapped on the bore in
//! 3-D (mm): `x = R cos(theta)`, `y = R sin(theta)` with theta from the
//! thrust line, and `z = -(piston position + depth below the skirt top)`,
//! so z is 0 at the skirt top at TDC and the skirt moves down the bore as
//! the cycle is animated. The cells are the film grid's quadrilaterals
//! (cell data `side`: 0 thrust, 1 anti-thrust); the point data are the
//! snapshot CSV's columns in the same units (`gap_um`, `pressure_mpa`,
//! `film_fraction`, `contact_pressure_mpa`, `shear_stress_kpa`, `z_mm`,
//! `s_mm`) and, where the case has a liner temperature profile,
//! `liner_temperature_c` at each node's liner position. The field data are
//! the crank angle (`TimeValue`, `crank_angle_deg`), the piston position
//! (`piston_position_mm`, down from TDC), the eccentricities (`e_t_um`,
//! `e_b_um`) and the liner temperature at the skirt mid-point
//! (`liner_temperature_mid_c`, when the case has one). `skirt.pvd` lists the
//! frames by crank angle, so ParaView opens the cycle as one animation.
//!
//! The XML is written here rather than with a crate: an ASCII unstructured
//! grid is a few fixed elements around whitespace-separated numbers, and the
//! Rust VTK crate (vtkio) has its XML support only in a release candidate
//! that would bring an XML and a parser stack for what is forty lines of
//! `write!`. Numbers are written as the CSV files write them (the shortest
//! text that reads back to the same f64), so a reader gets the snapshot
//! CSV's values exactly.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use pfric_dynamics::cycle::{CycleRow, EngineCase, Snapshot, Viscosity};
use pfric_dynamics::liner::SkirtOilTemperature;
use pfric_dynamics::skirt::Side;

use crate::output::cycle::{check_snapshot, number, snapshot_stem};

/// m to mm.
const MM_PER_M: f64 = 1e3;

/// The collection file, in the output folder.
pub const COLLECTION: &str = "skirt.pvd";
/// The folder of the frames, in the output folder.
pub const FRAMES: &str = "vtk";

/// A named array of one value per point (or cell, or one in all).
struct Array {
    name: &'static str,
    values: Vec<f64>,
}

/// The liner temperature profile a case has, if any (the oil's, else the
/// thermal growth's).
fn liner_temperature(engine: &EngineCase) -> Option<&SkirtOilTemperature> {
    match &engine.viscosity {
        Viscosity::Oil { temperature, .. } => Some(temperature),
        Viscosity::Constant(_) => engine.thermal.as_ref().map(|t| &t.liner),
    }
}

/// `ca_deg` as in the snapshot files' names: `skirt_<ca>deg`.
fn frame_stem(thrust: &Snapshot) -> String {
    let stem = snapshot_stem(thrust);
    format!("skirt_{}", stem.trim_start_matches("thrust_"))
}

/// Appends a `<DataArray>` of `values` (ASCII, Float64).
fn data_array(xml: &mut String, name: &str, components: usize, values: impl IntoIterator<Item = f64>) {
    let _ = write!(xml, "        <DataArray type=\"Float64\" Name=\"{name}\"");
    if components > 1 {
        let _ = write!(xml, " NumberOfComponents=\"{components}\"");
    }
    xml.push_str(" format=\"ascii\">\n          ");
    for (n, v) in values.into_iter().enumerate() {
        if n > 0 {
            xml.push(if n % 12 == 0 { '\n' } else { ' ' });
        }
        xml.push_str(&number(v));
    }
    xml.push_str("\n        </DataArray>\n");
}

/// Appends an integer `<DataArray>`.
fn int_array(xml: &mut String, name: &str, kind: &str, values: impl IntoIterator<Item = usize>) {
    let _ = write!(xml, "        <DataArray type=\"{kind}\" Name=\"{name}\" format=\"ascii\">\n          ");
    for (n, v) in values.into_iter().enumerate() {
        if n > 0 {
            xml.push(if n % 24 == 0 { '\n' } else { ' ' });
        }
        let _ = write!(xml, "{v}");
    }
    xml.push_str("\n        </DataArray>\n");
}

/// The .vtu text of one crank angle's two sides.
fn frame_xml(engine: &EngineCase, row: &CycleRow, sides: [&Snapshot; 2]) -> Result<String> {
    let ca = row.ca_deg;
    let kin = engine.crank.state_deg(ca, engine.omega).with_context(|| format!("piston position at {ca} deg"))?;
    let position = kin.position_m;
    let radius = engine.skirt.radius;
    let liner = liner_temperature(engine);
    let mut points = Vec::new();
    let mut point_data: Vec<Array> = [
        "gap_um",
        "pressure_mpa",
        "film_fraction",
        "contact_pressure_mpa",
        "shear_stress_kpa",
        "z_mm",
        "s_mm",
        "liner_temperature_c",
    ]
    .into_iter()
    .map(|name| Array { name, values: Vec::new() })
    .collect();
    if liner.is_none() {
        point_data.pop();
    }
    let mut connectivity = Vec::new();
    let mut cell_side = Vec::new();
    for (index, snap) in sides.iter().enumerate() {
        check_snapshot(snap)?;
        let first = points.len() / 3;
        let (nx, ny) = (snap.nx, snap.ny);
        let mut temperature = vec![f64::NAN; nx];
        if let Some(t) = liner {
            t.at_nodes(position, &snap.z, &mut temperature)
                .with_context(|| format!("the liner temperature of the {} side at {ca} deg", snap.side.name()))?;
        }
        for j in 0..ny {
            let theta = snap.side.centre() + snap.s[j] / radius;
            for i in 0..nx {
                let k = j * nx + i;
                points.extend([
                    radius * theta.cos() * MM_PER_M,
                    radius * theta.sin() * MM_PER_M,
                    -(position + snap.z[i]) * MM_PER_M,
                ]);
                let values = [
                    snap.gap[k] * 1e6,
                    snap.pressure[k] * 1e-6,
                    snap.film_fraction[k],
                    snap.contact_pressure[k] * 1e-6,
                    snap.shear_stress[k] * 1e-3,
                    snap.z[i] * MM_PER_M,
                    snap.s[j] * MM_PER_M,
                    temperature[i],
                ];
                for (array, v) in point_data.iter_mut().zip(values) {
                    array.values.push(v);
                }
            }
        }
        for j in 0..ny.saturating_sub(1) {
            for i in 0..nx.saturating_sub(1) {
                let k = first + j * nx + i;
                connectivity.extend([k, k + 1, k + nx + 1, k + nx]);
                cell_side.push(index);
            }
        }
    }
    let mut field = vec![
        Array { name: "TimeValue", values: vec![ca] },
        Array { name: "crank_angle_deg", values: vec![ca] },
        Array { name: "piston_position_mm", values: vec![position * MM_PER_M] },
        Array { name: "e_t_um", values: vec![row.e_t * 1e6] },
        Array { name: "e_b_um", values: vec![row.e_b * 1e6] },
    ];
    if let Some(t) = liner {
        let mid = t.mid_point(position).with_context(|| format!("the liner temperature at {ca} deg"))?;
        field.push(Array { name: "liner_temperature_mid_c", values: vec![mid] });
    }
    let (n_points, n_cells) = (points.len() / 3, cell_side.len());
    let mut xml = String::with_capacity(n_points * 200);
    xml.push_str("<?xml version=\"1.0\"?>\n");
    xml.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n");
    xml.push_str("  <UnstructuredGrid>\n    <FieldData>\n");
    for a in &field {
        let _ = writeln!(
            xml,
            "      <DataArray type=\"Float64\" Name=\"{}\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>",
            a.name,
            number(a.values[0])
        );
    }
    xml.push_str("    </FieldData>\n");
    let _ = writeln!(xml, "    <Piece NumberOfPoints=\"{n_points}\" NumberOfCells=\"{n_cells}\">");
    xml.push_str("      <PointData>\n");
    for a in &point_data {
        data_array(&mut xml, a.name, 1, a.values.iter().copied());
    }
    xml.push_str("      </PointData>\n      <CellData>\n");
    int_array(&mut xml, "side", "Int32", cell_side);
    xml.push_str("      </CellData>\n      <Points>\n");
    data_array(&mut xml, "position_mm", 3, points);
    xml.push_str("      </Points>\n      <Cells>\n");
    int_array(&mut xml, "connectivity", "Int64", connectivity);
    int_array(&mut xml, "offsets", "Int64", (1..=n_cells).map(|c| 4 * c));
    // VTK_QUAD.
    int_array(&mut xml, "types", "UInt8", std::iter::repeat_n(9, n_cells));
    xml.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    Ok(xml)
}

/// Writes one .vtu per crank angle of `snapshots` (each needs both sides,
/// and a row of `rows` at its crank angle) into `dir/vtk/` and the
/// collection `dir/skirt.pvd`; returns the collection's path and the number
/// of frames.
pub fn write_vtk(
    dir: &Path,
    engine: &EngineCase,
    rows: &[CycleRow],
    snapshots: &[Snapshot],
) -> Result<(PathBuf, usize)> {
    let frames = dir.join(FRAMES);
    std::fs::create_dir_all(&frames).with_context(|| format!("creating {}", frames.display()))?;
    let mut angles: Vec<f64> = Vec::new();
    for s in snapshots {
        if !angles.contains(&s.ca_deg) {
            angles.push(s.ca_deg);
        }
    }
    angles.sort_by(f64::total_cmp);
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  \
         <Collection>\n",
    );
    for &ca in &angles {
        let side = |side: Side| {
            snapshots
                .iter()
                .find(|s| s.ca_deg == ca && s.side == side)
                .with_context(|| format!("no {} side snapshot at {ca} deg", side.name()))
        };
        let (thrust, anti) = (side(Side::Thrust)?, side(Side::AntiThrust)?);
        let Some(row) = rows.iter().find(|r| r.ca_deg == ca) else {
            bail!("no cycle row at the snapshot's crank angle {ca} deg");
        };
        let name = format!("{}.vtu", frame_stem(thrust));
        let path = frames.join(&name);
        pfric_sweep::write_file(&path, frame_xml(engine, row, [thrust, anti])?.as_bytes())?;
        let _ = writeln!(pvd, "    <DataSet timestep=\"{}\" part=\"0\" file=\"{FRAMES}/{name}\"/>", number(ca));
    }
    pvd.push_str("  </Collection>\n</VTKFile>\n");
    let path = dir.join(COLLECTION);
    pfric_sweep::write_file(&path, pvd.as_bytes())?;
    Ok((path, angles.len()))
}
