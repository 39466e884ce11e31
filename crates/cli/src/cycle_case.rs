//! The engine case file of `pfric cycle`: every key defined once in
//! [`KEYS`] (the parser, `--set`, the sweep axes and docs/case-reference.md
//! all read it), and the conversion of a validated case into the dynamics
//! crate's [`EngineCase`].

use anyhow::{bail, Context, Result};

use pfric_contact::{GreenwoodTripp, Material, Roughness};
use pfric_dynamics::compliance::{ComplianceMatrix, EdgeSupport, SkirtGrid, SkirtShell};
use pfric_dynamics::cycle::{
    ContactSettings, Coupling, CycleOptions, EngineCase, FilmSettings, FilmStorage, Texture, Thermal, Viscosity,
};
use pfric_dynamics::gas::{CylinderGeometry, CylinderPressure, Interpolation, SingleZoneParams};
use pfric_dynamics::kinematics::{omega_from_rpm, SliderCrank};
use pfric_dynamics::liner::{LinerTemperature, SkirtOilTemperature};
use pfric_dynamics::lubricant::{Oil, OilLibrary};
use pfric_dynamics::piston::PistonInertia;
use pfric_dynamics::skirt::{Profile, SkirtGeometry};
use pfric_reynolds::waviness::WaveProfile;
use pfric_reynolds::Cavitation;

use crate::compliance_io::{
    combine, parse_compliance_csv, parse_dense_matrix, parse_matrix_market, parse_node_table, ComplianceUnit,
    FeCompliance,
};
use crate::keys::{Default as D, KeySpec, Kind, Values};

const MM: f64 = 1e-3;
const UM: f64 = 1e-6;
const BAR: f64 = 1e5;

const fn real(
    path: &'static str,
    min: f64,
    max: f64,
    to_si: f64,
    unit: &'static str,
    default: D,
    doc: &'static str,
) -> KeySpec {
    KeySpec { path, kind: Kind::Real { min, max, to_si }, unit, default, doc }
}

/// Every key of an engine case file.
pub static KEYS: &[KeySpec] = &[
    KeySpec { path: "case.name", kind: Kind::Text, unit: "-", default: D::None, doc: "Name of the case (default: the file name); names the output folder `out/<name>/`, so one folder name: not empty, no `/` or `\\`, not `.` or `..`." },
    real("engine.bore_mm", 20.0, 2000.0, MM, "mm", D::Required, "Cylinder bore."),
    real("engine.stroke_mm", 10.0, 3000.0, MM, "mm", D::Required, "Stroke (twice the crank radius)."),
    real("engine.rod_length_mm", 20.0, 10000.0, MM, "mm", D::Required, "Connecting-rod length, pin to crank pin."),
    real("engine.speed_rpm", 10.0, 30000.0, 1.0, "rpm", D::Required, "Crank speed."),
    real("engine.pin_offset_mm", -50.0, 50.0, MM, "mm", D::Real(0.0), "Pin offset from the bore axis toward the major-thrust side."),
    KeySpec { path: "gas.source", kind: Kind::Choice(&["wiebe", "table"]), unit: "-", default: D::Text("wiebe"), doc: "Cylinder pressure: the built-in single-zone Wiebe cycle or a table." },
    KeySpec { path: "gas.table", kind: Kind::Path, unit: "-", default: D::None, doc: "CSV of `ca_deg,pressure_bar` over 0..720 deg (360 = firing TDC), for `source = \"table\"`." },
    KeySpec { path: "gas.table_pressure", kind: Kind::Choice(&["absolute", "gauge"]), unit: "-", default: D::Text("absolute"), doc: "Whether the table's pressures are absolute or gauge against the crankcase." },
    real("gas.crankcase_bar", 0.5, 5.0, BAR, "bar", D::Real(1.01325), "Crankcase pressure (absolute)."),
    real("gas.compression_ratio", 4.0, 30.0, 1.0, "-", D::Real(11.0), "Geometric compression ratio (Wiebe cycle)."),
    real("gas.intake_bar", 0.3, 10.0, BAR, "bar", D::Real(2.4), "Intake manifold (boost) pressure, absolute (Wiebe cycle)."),
    real("gas.intake_temp_c", -40.0, 200.0, 1.0, "C", D::Real(53.85), "Intake manifold temperature (Wiebe cycle)."),
    real("gas.exhaust_bar", 0.5, 10.0, BAR, "bar", D::Real(2.1), "Exhaust back pressure, absolute (Wiebe cycle)."),
    real("gas.heat_release_kj", 0.0, 1000.0, 1e3, "kJ", D::Real(9.9), "Heat released per cycle (Wiebe cycle)."),
    real("gas.burn_start_deg", 300.0, 400.0, 1.0, "deg", D::Real(340.0), "Crank angle of the start of combustion."),
    real("gas.burn_duration_deg", 5.0, 150.0, 1.0, "deg", D::Real(45.0), "Combustion duration."),
    real("gas.wiebe_a", 1.0, 10.0, 1.0, "-", D::Real(5.0), "Wiebe efficiency parameter a."),
    real("gas.wiebe_m", 0.0, 5.0, 1.0, "-", D::Real(2.0), "Wiebe form factor m."),
    real("gas.n_compression", 1.0, 1.7, 1.0, "-", D::Real(1.35), "Polytropic exponent of compression."),
    real("gas.n_expansion", 1.0, 1.7, 1.0, "-", D::Real(1.30), "Polytropic exponent of expansion."),
    real("piston.mass_kg", 0.01, 1000.0, 1.0, "kg", D::Required, "Piston mass without pin."),
    real("piston.pin_mass_kg", 0.0, 1000.0, 1.0, "kg", D::Required, "Piston pin mass."),
    real("piston.inertia_kg_m2", 1e-7, 100.0, 1.0, "kg m^2", D::Required, "Piston rotational inertia about its centre of gravity (axis along the pin)."),
    real("piston.pin_depth_mm", -500.0, 500.0, MM, "mm", D::Required, "Depth of the pin axis below the skirt top."),
    real("piston.cg_depth_mm", -500.0, 500.0, MM, "mm", D::Required, "Depth of the centre of gravity below the skirt top."),
    real("piston.cg_offset_mm", -50.0, 50.0, MM, "mm", D::Real(0.0), "Centre-of-gravity offset toward thrust."),
    real("skirt.length_mm", 5.0, 1000.0, MM, "mm", D::Required, "Skirt length at 100 % size."),
    real("skirt.arc_deg", 5.0, 170.0, 1.0f64 * std::f64::consts::PI / 180.0, "deg", D::Required, "Angular width of each skirt side at 100 % size."),
    real("skirt.size_percent", 30.0, 150.0, 0.01, "%", D::Real(100.0), "Skirt size: scales length and arc together (thesis Section 4.7)."),
    real("skirt.clearance_um", -200.0, 1000.0, UM, "um", D::Required, "Radial cold clearance (negative: interference fit)."),
    KeySpec { path: "skirt.profile", kind: Kind::Choice(&["power", "table"]), unit: "-", default: D::Text("power"), doc: "Barrel profile: `drop |z - z_c|^n` or a table." },
    real("skirt.profile_exponent", 0.0, 20.0, 1.0, "-", D::Real(2.0), "Exponent n of the power profile (2 parabolic ... 8 flat)."),
    real("skirt.profile_drop_um", 0.0, 1000.0, UM, "um", D::Real(30.0), "Profile drop at the skirt end farther from the crown."),
    real("skirt.crown_fraction", 0.0, 1.0, 1.0, "-", D::Real(0.5), "Crown position as a fraction of skirt length from the top."),
    KeySpec { path: "skirt.profile_table", kind: Kind::Path, unit: "-", default: D::None, doc: "CSV of `fraction,drop_um` (fraction of skirt length from the top, 0..1), for `profile = \"table\"`." },
    real("skirt.ovality_um", 0.0, 2000.0, UM, "um", D::Real(0.0), "Diametral ovality (narrower across the pin)."),
    real("skirt.ovality_percent", 0.0, 300.0, 0.01, "%", D::Real(100.0), "Scales the ovality (thesis Section 4.6 sweeps it)."),
    real("skirt.waviness_um", 0.0, 100.0, UM, "um", D::Real(0.0), "Machining waviness amplitude (crest above the mean line)."),
    real("skirt.waviness_wavelength_mm", 0.01, 10.0, MM, "mm", D::Real(0.25), "Waviness wavelength (groove pitch)."),
    KeySpec { path: "skirt.waviness_profile", kind: Kind::Choice(&["sawtooth", "sinusoid"]), unit: "-", default: D::Text("sawtooth"), doc: "Groove shape." },
    real("skirt.roughness_um", 0.0, 20.0, UM, "um", D::Real(0.2), "Composite RMS roughness of skirt and liner."),
    real("skirt.peklenik", 1.0 / 9.0, 9.0, 1.0, "-", D::Real(1.0), "Peklenik number of the roughness."),
    real("skirt.youngs_gpa", 1.0, 500.0, 1e9, "GPa", D::Real(72.0), "Skirt material Young's modulus (contact)."),
    real("skirt.poisson", 0.0, 0.5, 1.0, "-", D::Real(0.33), "Skirt material Poisson ratio."),
    real("liner.youngs_gpa", 1.0, 500.0, 1e9, "GPa", D::Real(110.0), "Liner Young's modulus (contact)."),
    real("liner.poisson", 0.0, 0.5, 1.0, "-", D::Real(0.28), "Liner Poisson ratio."),
    real("liner.t_top_c", -40.0, 400.0, 1.0, "C", D::Required, "Liner temperature at its top (Woschni square-root law, App. B)."),
    real("liner.t_bottom_c", -40.0, 400.0, 1.0, "C", D::Required, "Liner temperature at its bottom."),
    real("liner.length_mm", 10.0, 5000.0, MM, "mm", D::Required, "Liner length for the temperature law."),
    real("liner.ring_top_land_mm", 0.0, 500.0, MM, "mm", D::Required, "Distance from the liner top to the skirt top with the piston at TDC (RTL)."),
    KeySpec { path: "oil.grade", kind: Kind::Text, unit: "-", default: D::Text("SAE-40"), doc: "Oil from the library (`pfric oil list`); `constant` with `viscosity_mpa_s`; or `custom` with the Vogel constants." },
    real("oil.viscosity_mpa_s", 0.01, 10000.0, 1e-3, "mPa s", D::None, "Constant dynamic viscosity, for `grade = \"constant\"`."),
    real("oil.vogel_k_cst", 1e-6, 100.0, 1.0, "cSt", D::None, "Vogel k of a `custom` oil: nu = k exp(theta1 / (theta2 + T))."),
    real("oil.vogel_theta1_c", 1.0, 1e5, 1.0, "C", D::None, "Vogel theta1 of a `custom` oil."),
    real("oil.vogel_theta2_c", -200.0, 1e4, 1.0, "C", D::None, "Vogel theta2 of a `custom` oil."),
    real("oil.density_kg_m3", 500.0, 1500.0, 1.0, "kg/m^3", D::Real(850.0), "Density of a `custom` or `constant` oil."),
    real("oil.film_um", 0.0, 10000.0, UM, "um", D::Real(50.0), "Oil layer on the liner feeding the skirt's leading edge (0: dry)."),
    KeySpec { path: "oil.flooded", kind: Kind::Bool, unit: "-", default: D::Bool(false), doc: "Ignore `film_um` and flood the skirt." },
    KeySpec { path: "oil.per_node", kind: Kind::Bool, unit: "-", default: D::Bool(false), doc: "Viscosity at each node's liner temperature instead of the skirt mid-point." },
    real("oil.cross_m", 0.1, 3.0, 1.0, "-", D::Real(1.0), "Cross exponent m of multigrade shear thinning."),
    KeySpec { path: "contact.model", kind: Kind::Choice(&["greenwood-tripp", "none"]), unit: "-", default: D::Text("greenwood-tripp"), doc: "Asperity (and wavy-crest) contact." },
    real("contact.eta_beta_sigma", 1e-4, 1.0, 1.0, "-", D::Real(0.04), "Roughness parameter eta beta sigma."),
    real("contact.sigma_over_beta", 1e-6, 0.1, 1.0, "-", D::Real(0.001), "Roughness parameter sigma / beta."),
    real("contact.boundary_friction", 0.0, 1.0, 1.0, "-", D::Real(0.1), "Boundary friction coefficient."),
    KeySpec { path: "compliance.model", kind: Kind::Choice(&["built-in", "file", "rigid"]), unit: "-", default: D::Text("built-in"), doc: "Skirt compliance: the built-in shell model, condensed-FE files, or a rigid skirt." },
    KeySpec { path: "compliance.thrust_file", kind: Kind::Path, unit: "-", default: D::None, doc: "FE compliance of the thrust side: one `.csv` with `[nodes]` (z_mm,s_mm) and `[matrix m/N|mm/N|um/N]` blocks, or a bare matrix (`.csv` rows or `.mtx` MatrixMarket) with `nodes_file` and `file_unit`." },
    KeySpec { path: "compliance.antithrust_file", kind: Kind::Path, unit: "-", default: D::None, doc: "FE compliance of the anti-thrust side (default: the thrust side's)." },
    KeySpec { path: "compliance.nodes_file", kind: Kind::Path, unit: "-", default: D::None, doc: "Node table (z_mm,s_mm; s from the side's centre line) for a bare compliance matrix." },
    KeySpec { path: "compliance.file_unit", kind: Kind::Choice(&["m/N", "mm/N", "um/N"]), unit: "-", default: D::Text("m/N"), doc: "Unit of a bare compliance matrix (force-based: displacement per nodal force)." },
    real("compliance.thickness_mm", 0.5, 100.0, MM, "mm", D::Real(5.0), "Skirt wall thickness (built-in model)."),
    real("compliance.youngs_gpa", 1.0, 500.0, 1e9, "GPa", D::Real(72.0), "Skirt Young's modulus (built-in model)."),
    real("compliance.poisson", 0.0, 0.5, 1.0, "-", D::Real(0.33), "Skirt Poisson ratio (built-in model)."),
    KeySpec { path: "compliance.side_support", kind: Kind::Choice(&["simply-supported", "clamped"]), unit: "-", default: D::Text("simply-supported"), doc: "How the pin bosses hold the skirt's side edges." },
    KeySpec { path: "compliance.coupling", kind: Kind::Choice(&["newton", "fixed-point"]), unit: "-", default: D::Text("newton"), doc: "Deformation coupling: `newton` (Ch. 5's combined system, Newton's method with the film's and the contact's linearisation) or `fixed-point` (the legacy relaxed iteration; fails to converge where the skirt presses on the liner)." },
    real("compliance.relaxation", 0.01, 1.0, 1.0, "-", D::Real(0.5), "Initial relaxation of the fixed-point coupling (then adapted by Aitken's rule)."),
    KeySpec { path: "compliance.elastic_squeeze", kind: Kind::Bool, unit: "-", default: D::Bool(true), doc: "The film feels the rate of the skirt's elastic deformation as well as the rigid motion's (MODEL.md Section 4). Needs `film.storage = \"transient\"` and `compliance.coupling = \"newton\"`; `false` is the quasi-static deformation." },
    real("compliance.tolerance_um", 1e-6, 10.0, UM, "um", D::Real(0.01), "Largest change of the elastic gap accepted as converged."),
    KeySpec { path: "compliance.max_iterations", kind: Kind::Int { min: 1, max: 10000 }, unit: "-", default: D::Int(200), doc: "Coupling iterations per evaluation." },
    KeySpec { path: "thermal.enabled", kind: Kind::Bool, unit: "-", default: D::Bool(false), doc: "Thermal growth of skirt and liner (off in the thesis baseline)." },
    real("thermal.alpha_skirt_per_k", 0.0, 1e-4, 1.0, "1/K", D::Real(2.1e-5), "Skirt expansion coefficient (aluminium 2.1e-5)."),
    real("thermal.alpha_liner_per_k", 0.0, 1e-4, 1.0, "1/K", D::Real(1.1e-5), "Liner expansion coefficient (cast iron 1.1e-5)."),
    real("thermal.reference_c", -40.0, 100.0, 1.0, "C", D::Real(20.0), "Temperature of the cold (as-machined) clearance and profile."),
    real("thermal.skirt_top_c", -40.0, 500.0, 1.0, "C", D::Real(200.0), "Skirt temperature at its top (ESTIMATE by default)."),
    real("thermal.skirt_bottom_c", -40.0, 500.0, 1.0, "C", D::Real(150.0), "Skirt temperature at its bottom (ESTIMATE by default)."),
    KeySpec { path: "film.axial_nodes", kind: Kind::Int { min: 3, max: 400 }, unit: "-", default: D::Int(20), doc: "Film nodes along the skirt, per side." },
    KeySpec { path: "film.circumferential_nodes", kind: Kind::Int { min: 3, max: 400 }, unit: "-", default: D::Int(10), doc: "Film nodes across each side." },
    KeySpec { path: "film.cavitation", kind: Kind::Choice(&["jfo", "reynolds", "half-sommerfeld", "none"]), unit: "-", default: D::Text("jfo"), doc: "Cavitation model." },
    real("film.cavitation_bar", -1.0, 0.0, BAR, "bar", D::Real(0.0), "Cavitation pressure, gauge against the crankcase (at most 0)."),
    KeySpec { path: "film.storage", kind: Kind::Choice(&["quasi-steady", "transient"]), unit: "-", default: D::Text("transient"), doc: "How the film stores oil in time: `transient` (`d(theta h)/dt`, the film's oil carried from each integrator step to the next: a closing, ruptured film fills instead of expelling oil it does not hold, and a dry skirt stays dry) or `quasi-steady` (the legacy squeeze `dh/dt` at a frozen film fraction, several times cheaper: where a ruptured zone closes it expels oil at the full-film rate and so creates oil, by as much as summary.json's oil balances show; needs `compliance.elastic_squeeze = false`)." },
    real("solver.rtol", 1e-8, 1e-2, 1.0, "-", D::Real(1e-4), "Relative tolerance of the BDF integrator."),
    real("solver.atol_um", 1e-6, 10.0, UM, "um", D::Real(0.01), "Absolute tolerance on the eccentricities."),
    KeySpec { path: "solver.max_cycles", kind: Kind::Int { min: 1, max: 100 }, unit: "-", default: D::Int(8), doc: "Cycles allowed to become periodic." },
    real("solver.periodic_tolerance_um", 1e-4, 100.0, UM, "um", D::Real(0.5), "Cycles are periodic when e_t, e_b repeat within this."),
    real("solver.output_step_deg", 0.1, 10.0, 1.0, "deg", D::Real(1.0), "Output step (must divide 720)."),
    real("solver.max_step_deg", 0.01, 30.0, 1.0, "deg", D::Real(2.0), "Largest integrator step."),
    KeySpec { path: "solver.refine_on_failure", kind: Kind::Bool, unit: "-", default: D::Bool(true), doc: "When the deformation coupling fails to converge, run the case once more on a film grid 1.5 times as fine each way (recorded in summary.json as `first_attempt`, and in the film_*_nodes figures)." },
    real("solver.max_dh_over_h", 0.001, 10.0, 1.0, "-", D::Real(0.1), "Largest relative change of the film thickness in one integrator step (the thesis's dh/h control, Eq. 5.31; 10 practically turns it off)."),
];

/// Reads `ca_deg,value` rows of a CSV (with a header line) into two columns.
fn read_two_columns(path: &std::path::Path, names: (&str, &str)) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let headers = rdr.headers().with_context(|| format!("{}: no header line", path.display()))?.clone();
    let col = |name: &str| {
        headers.iter().position(|h| h == name).with_context(|| {
            format!(
                "{}: needs a column `{name}` (header: {})",
                path.display(),
                headers.iter().collect::<Vec<_>>().join(",")
            )
        })
    };
    let (a, b) = (col(names.0)?, col(names.1)?);
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for (r, rec) in rdr.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: row {}", path.display(), r + 2))?;
        let parse = |i: usize, name: &str| -> Result<f64> {
            let v = rec.get(i).unwrap_or("");
            v.parse::<f64>()
                .with_context(|| format!("{}: row {}, `{name}` = `{v}` is not a number", path.display(), r + 2))
        };
        xs.push(parse(a, names.0)?);
        ys.push(parse(b, names.1)?);
    }
    Ok((xs, ys))
}

/// Reads a condensed-FE compliance file (CSV, or MatrixMarket with the node
/// table of `compliance.nodes_file`).
fn read_fe_compliance(v: &Values, path: &std::path::Path) -> Result<FeCompliance> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let name = path.display().to_string();
    let mtx = path.extension().and_then(|e| e.to_str()) == Some("mtx");
    match v.path_opt("compliance.nodes_file") {
        // One file: nodes and matrix blocks together (CSV only).
        None if !mtx => parse_compliance_csv(&text, &name),
        None => anyhow::bail!(
            "{}: `compliance.nodes_file` is required with a MatrixMarket compliance file ({name})",
            v.file.display()
        ),
        // Two files: a node table and a bare matrix (CSV rows or MatrixMarket).
        Some(nodes_path) => {
            let nodes_text =
                std::fs::read_to_string(nodes_path).with_context(|| format!("cannot read {}", nodes_path.display()))?;
            let unit = ComplianceUnit::parse(v.text("compliance.file_unit")).expect("registry choices are units");
            let nodes = parse_node_table(&nodes_text, &nodes_path.display().to_string())?;
            let matrix =
                if mtx { parse_matrix_market(&text, &name, unit)? } else { parse_dense_matrix(&text, &name, unit)? };
            combine(nodes, matrix, &nodes_path.display().to_string(), &name)
        }
    }
}

/// A validated case turned into the dynamics crate's inputs.
pub struct CycleCase {
    /// The engine and piston.
    pub engine: EngineCase,
    /// Integration and output settings (snapshots added by the caller).
    pub options: CycleOptions,
    /// Case name.
    pub name: String,
}

/// Builds the engine case from validated values.
pub fn build(v: &Values) -> Result<CycleCase> {
    let file = v.file.display().to_string();
    let err = |key: &str, e: &dyn std::fmt::Display| anyhow::anyhow!("{file}: `{key}`: {e}");
    let bore = v.real("engine.bore_mm");
    let stroke = v.real("engine.stroke_mm");
    let rod = v.real("engine.rod_length_mm");
    let pin_offset = v.real("engine.pin_offset_mm");
    let crank = SliderCrank::from_stroke(stroke, rod, pin_offset).map_err(|e| err("engine.rod_length_mm", &e))?;
    let omega = omega_from_rpm(v.real("engine.speed_rpm"));
    let crankcase = v.real("gas.crankcase_bar");
    let pressure: CylinderPressure = match v.text("gas.source") {
        "wiebe" => {
            let p = SingleZoneParams {
                bore_m: bore,
                stroke_m: stroke,
                rod_length_m: rod,
                pin_offset_m: pin_offset,
                compression_ratio: v.real("gas.compression_ratio"),
                intake_pressure_pa: v.real("gas.intake_bar"),
                intake_temperature_k: v.real("gas.intake_temp_c") + 273.15,
                exhaust_pressure_pa: v.real("gas.exhaust_bar"),
                crankcase_pressure_pa: crankcase,
                compression_exponent: v.real("gas.n_compression"),
                expansion_exponent: v.real("gas.n_expansion"),
                heat_release_j: v.real("gas.heat_release_kj"),
                combustion_start_deg: v.real("gas.burn_start_deg"),
                combustion_duration_deg: v.real("gas.burn_duration_deg"),
                wiebe_a: v.real("gas.wiebe_a"),
                wiebe_m: v.real("gas.wiebe_m"),
                ..SingleZoneParams::default()
            };
            p.generate().map_err(|e| err("gas", &e))?.cylinder_pressure().clone()
        }
        _ => {
            let path = v
                .path_opt("gas.table")
                .with_context(|| format!("{file}: `gas.table` is required for `gas.source = \"table\"`"))?;
            let (ca, p_bar) = read_two_columns(path, ("ca_deg", "pressure_bar"))?;
            let gauge = v.text("gas.table_pressure") == "gauge";
            let p: Vec<f64> = p_bar.iter().map(|b| b * BAR - if gauge { 0.0 } else { crankcase }).collect();
            let geometry =
                CylinderGeometry::new(crank, bore, v.real("gas.compression_ratio")).map_err(|e| err("gas", &e))?;
            CylinderPressure::from_table(&ca, &p, Interpolation::Linear, geometry).map_err(|e| err("gas.table", &e))?
        }
    };
    let skirt_length = v.real("skirt.length_mm");
    let size = v.real("skirt.size_percent");
    let inertia = PistonInertia {
        piston_mass: v.real("piston.mass_kg"),
        pin_mass: v.real("piston.pin_mass_kg"),
        inertia: v.real("piston.inertia_kg_m2"),
        pin_depth: v.real("piston.pin_depth_mm"),
        cg_depth: v.real("piston.cg_depth_mm"),
        pin_offset,
        cg_offset: v.real("piston.cg_offset_mm"),
        skirt_length: skirt_length * size,
    };
    inertia.validate().map_err(|e| err("piston", &e))?;
    let profile = match v.text("skirt.profile") {
        "power" => Profile::PowerLaw {
            drop: v.real("skirt.profile_drop_um"),
            exponent: v.real("skirt.profile_exponent"),
            crown_fraction: v.real("skirt.crown_fraction"),
        },
        _ => {
            let path = v.path_opt("skirt.profile_table").with_context(|| {
                format!("{file}: `skirt.profile_table` is required for `skirt.profile = \"table\"`")
            })?;
            let (fraction, drop_um) = read_two_columns(path, ("fraction", "drop_um"))?;
            Profile::Table { fraction, drop: drop_um.iter().map(|d| d * UM).collect() }
        }
    };
    let radius = 0.5 * bore;
    let skirt = SkirtGeometry {
        radius,
        length: skirt_length,
        arc: v.real("skirt.arc_deg"),
        size_scale: size,
        clearance: v.real("skirt.clearance_um"),
        profile,
        ovality: v.real("skirt.ovality_um") * v.real("skirt.ovality_percent"),
    };
    skirt.validate().map_err(|e| err("skirt", &e))?;
    let cavitation = match v.text("film.cavitation") {
        "jfo" => Cavitation::Jfo,
        "reynolds" => Cavitation::Reynolds,
        "half-sommerfeld" => Cavitation::HalfSommerfeld,
        _ => Cavitation::None,
    };
    let film = FilmSettings {
        axial_nodes: v.int("film.axial_nodes") as usize,
        circumferential_nodes: v.int("film.circumferential_nodes") as usize,
        cavitation,
        oil_film: if v.bool("oil.flooded") { None } else { Some(v.real("oil.film_um")) },
        boundary_pressure: 0.0,
        cavitation_pressure: v.real("film.cavitation_bar"),
        storage: match v.text("film.storage") {
            "transient" => FilmStorage::Transient,
            _ => FilmStorage::QuasiSteady,
        },
    };
    let amplitude = v.real("skirt.waviness_um");
    let wave = match v.text("skirt.waviness_profile") {
        "sawtooth" => WaveProfile::Sawtooth,
        _ => WaveProfile::Sinusoid,
    };
    let texture = Texture {
        roughness: v.real("skirt.roughness_um"),
        gamma: v.real("skirt.peklenik"),
        waviness: (amplitude > 0.0).then(|| (wave, amplitude, v.real("skirt.waviness_wavelength_mm"))),
    };
    let skirt_oil = SkirtOilTemperature::new(
        LinerTemperature::new(v.real("liner.t_top_c"), v.real("liner.t_bottom_c"), v.real("liner.length_mm"))
            .map_err(|e| err("liner", &e))?,
        v.real("liner.ring_top_land_mm"),
        skirt.scaled_length(),
    )
    .map_err(|e| err("liner", &e))?;
    let grade = v.text("oil.grade");
    let viscosity = if grade == "constant" {
        let mu = v
            .real_opt("oil.viscosity_mpa_s")
            .with_context(|| format!("{file}: `oil.viscosity_mpa_s` is required for `oil.grade = \"constant\"`"))?;
        Viscosity::Constant(mu)
    } else if grade == "custom" {
        let need = |key: &str| {
            v.real_opt(key).with_context(|| format!("{file}: `{key}` is required for `oil.grade = \"custom\"`"))
        };
        let vogel = pfric_dynamics::lubricant::Vogel::new(
            need("oil.vogel_k_cst")?,
            need("oil.vogel_theta1_c")?,
            need("oil.vogel_theta2_c")?,
        )
        .map_err(|e| err("oil.vogel_k_cst", &e))?;
        let oil = Oil::vogel("custom", v.real("oil.density_kg_m3"), vogel).map_err(|e| err("oil", &e))?;
        Viscosity::Oil { oil, temperature: skirt_oil.clone(), per_node: v.bool("oil.per_node") }
    } else {
        let oil: Oil = OilLibrary::builtin().get(grade).map_err(|e| err("oil.grade", &e))?.clone();
        let oil = if oil.is_shear_thinning() {
            oil.with_cross_exponent(v.real("oil.cross_m")).map_err(|e| err("oil.cross_m", &e))?
        } else {
            oil
        };
        Viscosity::Oil { oil, temperature: skirt_oil.clone(), per_node: v.bool("oil.per_node") }
    };
    let contact = match v.text("contact.model") {
        "none" => None,
        _ => {
            let sigma = texture.roughness.max(1e-9);
            let roughness = Roughness::new(sigma, v.real("contact.eta_beta_sigma"), v.real("contact.sigma_over_beta"))
                .map_err(|e| err("contact", &e))?;
            let skirt_mat = Material::new(v.real("skirt.youngs_gpa"), v.real("skirt.poisson"))
                .map_err(|e| err("skirt.youngs_gpa", &e))?;
            let liner_mat = Material::new(v.real("liner.youngs_gpa"), v.real("liner.poisson"))
                .map_err(|e| err("liner.youngs_gpa", &e))?;
            let asperities = GreenwoodTripp::new(roughness, &skirt_mat, &liner_mat).map_err(|e| err("contact", &e))?;
            Some(ContactSettings { asperities, boundary_friction: v.real("contact.boundary_friction") })
        }
    };
    let coupling = || match v.text("compliance.coupling") {
        "fixed-point" => Coupling::FixedPoint {
            relaxation: v.real("compliance.relaxation"),
            tolerance: v.real("compliance.tolerance_um"),
            max_iterations: v.int("compliance.max_iterations") as usize,
        },
        _ => Coupling::Newton {
            tolerance: v.real("compliance.tolerance_um"),
            max_iterations: v.int("compliance.max_iterations") as usize,
        },
    };
    // The compliance acts on the film grid's nodes.
    let grid = SkirtGrid::new(
        film.axial_nodes,
        film.circumferential_nodes,
        skirt.scaled_length(),
        radius * skirt.scaled_arc(),
    )
    .map_err(|e| err("compliance", &e))?;
    let (compliance, coupling) = match v.text("compliance.model") {
        "rigid" => ([None, None], Coupling::Rigid),
        "file" => {
            let thrust = v.path_opt("compliance.thrust_file").with_context(|| {
                format!("{file}: `compliance.thrust_file` is required for `compliance.model = \"file\"`")
            })?;
            let anti = v.path_opt("compliance.antithrust_file").unwrap_or(thrust);
            let load = |path: &std::path::Path, key: &str| -> Result<ComplianceMatrix> {
                let fe = read_fe_compliance(v, path)?;
                let (c, _) =
                    ComplianceMatrix::from_fe(&grid, &fe.nodes.z_m, &fe.nodes.s_m, &fe.matrix.values, 0.1 * grid.dz())
                        .map_err(|e| anyhow::anyhow!("{file}: `{key}` ({}): {e}", path.display()))?;
                Ok(c)
            };
            (
                [Some(load(thrust, "compliance.thrust_file")?), Some(load(anti, "compliance.antithrust_file")?)],
                coupling(),
            )
        }
        _ => {
            let mut shell = SkirtShell::aluminium(radius, v.real("compliance.thickness_mm"));
            shell.youngs_modulus_pa = v.real("compliance.youngs_gpa");
            shell.poisson_ratio = v.real("compliance.poisson");
            shell.edges.sides = match v.text("compliance.side_support") {
                "clamped" => EdgeSupport::Clamped,
                _ => EdgeSupport::SimplySupported,
            };
            let c = shell.compliance(&grid).map_err(|e| err("compliance", &e))?;
            ([Some(c.clone()), Some(c)], coupling())
        }
    };
    let step = v.real("solver.output_step_deg");
    if ((720.0 / step) - (720.0 / step).round()).abs() > 1e-9 {
        bail!("{file}: `solver.output_step_deg` = {step}: must divide 720");
    }
    let options = CycleOptions {
        rtol: v.real("solver.rtol"),
        atol_eccentricity: v.real("solver.atol_um"),
        max_cycles: v.int("solver.max_cycles") as usize,
        periodic_tolerance: v.real("solver.periodic_tolerance_um"),
        output_step_deg: step,
        max_step_deg: v.real("solver.max_step_deg"),
        max_dh_over_h: v.real("solver.max_dh_over_h"),
        ..CycleOptions::default()
    };
    let name = v.text_opt("case.name").map(str::to_string).unwrap_or_else(|| {
        v.file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "case".into())
    });
    // The name is the default output folder out/<name>/: one folder name,
    // never a path out of out/ (as `grid.name`).
    if name.trim().is_empty() || name.contains(['/', '\\']) || name == "." || name == ".." {
        bail!(
            "{}: `case.name` = {name:?}: must be a folder name (not empty, no `/` or `\\`, not `.` or `..`): it names \
             the output folder out/<name>/",
            v.file.display()
        );
    }
    let thermal = if v.bool("thermal.enabled") {
        let liner = skirt_oil.clone();
        Some(Thermal {
            alpha_skirt: v.real("thermal.alpha_skirt_per_k"),
            alpha_liner: v.real("thermal.alpha_liner_per_k"),
            reference_c: v.real("thermal.reference_c"),
            skirt_top_c: v.real("thermal.skirt_top_c"),
            skirt_bottom_c: v.real("thermal.skirt_bottom_c"),
            liner,
        })
    } else {
        None
    };
    Ok(CycleCase {
        engine: EngineCase {
            crank,
            omega,
            bore,
            pressure,
            inertia,
            skirt,
            film,
            texture,
            viscosity,
            contact,
            compliance,
            coupling,
            elastic_squeeze: v.bool("compliance.elastic_squeeze"),
            thermal,
        },
        options,
        name,
    })
}

/// docs/case-reference.md, generated from [`KEYS`].
pub fn reference() -> String {
    crate::keys::reference_markdown(
        "Engine case files (`pfric cycle CASE.toml`)",
        "Every key of an engine case file, generated from the definitions the parser uses \
         (`pfric case-reference` prints this page; a test fails when the two drift apart). \
         Units are in the key names; pfric converts to SI once. Unknown keys, missing required keys, \
         wrong types and values out of range stop with a message naming the file, the key and the \
         accepted range. Any key can be overridden from the command line with \
         `--set section.key=value`. Crank angle 360 deg is firing TDC; x is positive toward the major-thrust side.",
        KEYS,
    )
}
