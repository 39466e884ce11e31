//! The engine case file of `pfric cycle`: every key defined once in
//! [`KEYS`] (the parser, `--set`, the sweep axes and docs/case-reference.md
//! all read it), and the conversion of a validated case into the dynamics
//! crate's [`EngineCase`].

use anyhow::{bail, Context, Result};

use pfric_contact::Material;
use pfric_dynamics::compliance::{EdgeSupport, SkirtShell, MAX_DENSE_NODES};
use pfric_dynamics::cycle::{
    ComplianceSource, CondensedCompliance, ContactSettings, Coupling, CycleOptions, Engine, EngineCase, FilmSettings,
    FilmStorage, MachiningWaviness, NewtonSystem, Texture, Thermal, Viscosity,
};
use pfric_dynamics::gas::{CylinderGeometry, CylinderPressure, Interpolation, SingleZoneParams};
use pfric_dynamics::kinematics::{omega_from_rpm, SliderCrank};
use pfric_dynamics::liner::{LinerTemperature, SkirtOilTemperature};
use pfric_dynamics::lubricant::{Oil, OilLibrary};
use pfric_dynamics::piston::PistonInertia;
use pfric_dynamics::skirt::Side;
use pfric_dynamics::skirt::{Profile, SkirtGeometry};
use pfric_dynamics::surfaces::SurfaceCache;
use pfric_dynamics::DynamicsError;
use pfric_reynolds::waviness::WaveProfile;

use crate::case::compliance::{
    check_compliance, combine, matrix_unit_line, parse_compliance_csv, parse_dense_matrix, parse_matrix_market,
    parse_node_table, ComplianceUnit, FeCompliance,
};
use crate::case::keys::{Applies, Default as D, KeySpec, Kind, Values};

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
    KeySpec { path, kind: Kind::Real { min, max, to_si }, unit, default, doc, applies: Applies::Always }
}

/// Every key of an engine case file.
pub static KEYS: &[KeySpec] = &[
    KeySpec { path: "case.name", kind: Kind::Text, unit: "-", default: D::None, doc: "Name of the case (default: the file name); names the output folder `out/<name>/`, so one folder name: not empty, no `/` or `\\`, not `.` or `..`.", applies: Applies::Always },
    real("engine.bore_mm", 20.0, 2000.0, MM, "mm", D::Required, "Cylinder bore."),
    real("engine.stroke_mm", 10.0, 3000.0, MM, "mm", D::Required, "Stroke (twice the crank radius)."),
    real("engine.rod_length_mm", 20.0, 10000.0, MM, "mm", D::Required, "Connecting-rod length, pin to crank pin."),
    real("engine.speed_rpm", 10.0, 30000.0, 1.0, "rpm", D::Required, "Crank speed."),
    real("engine.pin_offset_mm", -50.0, 50.0, MM, "mm", D::Real(0.0), "Pin offset from the bore axis toward the major-thrust side."),
    KeySpec { path: "gas.source", kind: Kind::Choice(&["wiebe", "table"]), unit: "-", default: D::Text("wiebe"), doc: "Cylinder pressure: the built-in single-zone Wiebe cycle or a table.", applies: Applies::Always },
    KeySpec { path: "gas.table", kind: Kind::Path, unit: "-", default: D::None, doc: "CSV of `ca_deg,pressure_bar` over the 720-deg cycle (360 = firing TDC), increasing, with rows at most 30 deg apart round the cycle (the wrap from the last row to the first + 720 counts: a table of half the cycle is refused). Pressures above 0 and at most 500 bar absolute: peak firing pressures reach about 250 bar in heavy-duty diesels, so 500 bar holds any engine and still stops a unit slip (kPa written as bar).", applies: Applies::When("gas.source", &["table"]) },
    KeySpec { path: "gas.table_pressure", kind: Kind::Choice(&["absolute", "gauge"]), unit: "-", default: D::Text("absolute"), doc: "Whether the table's pressures are absolute or gauge against the crankcase.", applies: Applies::When("gas.source", &["table"]) },
    real("gas.crankcase_bar", 0.5, 5.0, BAR, "bar", D::Real(1.01325), "Crankcase pressure (absolute)."),
    real("gas.compression_ratio", 4.0, 30.0, 1.0, "-", D::Real(11.0), "Geometric compression ratio (Wiebe cycle)."),
    real("gas.intake_bar", 0.3, 10.0, BAR, "bar", D::Real(2.4), "Intake manifold (boost) pressure, absolute (Wiebe cycle).").when("gas.source", &["wiebe"]),
    real("gas.intake_temp_c", -40.0, 200.0, 1.0, "C", D::Real(53.85), "Intake manifold temperature (Wiebe cycle).").when("gas.source", &["wiebe"]),
    real("gas.exhaust_bar", 0.5, 10.0, BAR, "bar", D::Real(2.1), "Exhaust back pressure, absolute (Wiebe cycle).").when("gas.source", &["wiebe"]),
    real("gas.heat_release_kj", 0.0, 1000.0, 1e3, "kJ", D::Real(9.9), "Heat released per cycle (Wiebe cycle).").when("gas.source", &["wiebe"]),
    real("gas.burn_start_deg", 300.0, 400.0, 1.0, "deg", D::Real(340.0), "Crank angle of the start of combustion.").when("gas.source", &["wiebe"]),
    real("gas.burn_duration_deg", 5.0, 150.0, 1.0, "deg", D::Real(45.0), "Combustion duration.").when("gas.source", &["wiebe"]),
    real("gas.wiebe_a", 1.0, 10.0, 1.0, "-", D::Real(5.0), "Wiebe efficiency parameter a.").when("gas.source", &["wiebe"]),
    real("gas.wiebe_m", 0.0, 5.0, 1.0, "-", D::Real(2.0), "Wiebe form factor m.").when("gas.source", &["wiebe"]),
    real("gas.n_compression", 1.0, 1.7, 1.0, "-", D::Real(1.35), "Polytropic exponent of compression.").when("gas.source", &["wiebe"]),
    real("gas.n_expansion", 1.0, 1.7, 1.0, "-", D::Real(1.30), "Polytropic exponent of expansion.").when("gas.source", &["wiebe"]),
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
    KeySpec { path: "skirt.profile", kind: Kind::Choice(&["power", "table"]), unit: "-", default: D::Text("power"), doc: "Barrel profile: `drop |z - z_c|^n` or a table.", applies: Applies::Always },
    real("skirt.profile_exponent", 0.0, 20.0, 1.0, "-", D::Real(2.0), "Exponent n of the power profile (2 parabolic ... 8 flat).").when("skirt.profile", &["power"]),
    real("skirt.profile_drop_um", 0.0, 1000.0, UM, "um", D::Real(30.0), "Profile drop at the skirt end farther from the crown.").when("skirt.profile", &["power"]),
    real("skirt.crown_fraction", 0.0, 1.0, 1.0, "-", D::Real(0.5), "Crown position as a fraction of skirt length from the top.").when("skirt.profile", &["power"]),
    KeySpec { path: "skirt.profile_table", kind: Kind::Path, unit: "-", default: D::None, doc: "CSV of `fraction,drop_um` (fraction of skirt length from the top, 0..1; drop inward from the widest point, 0 to 1000 um, the limit of `profile_drop_um`).", applies: Applies::When("skirt.profile", &["table"]) },
    real("skirt.ovality_um", 0.0, 2000.0, UM, "um", D::Real(0.0), "Diametral ovality (narrower across the pin)."),
    real("skirt.ovality_percent", 0.0, 300.0, 0.01, "%", D::Real(100.0), "Scales the ovality (thesis Section 4.6 sweeps it)."),
    real("skirt.waviness_um", 0.0, 100.0, UM, "um", D::Real(0.0), "Machining waviness amplitude (crest above the mean line)."),
    real("skirt.waviness_wavelength_mm", 0.01, 10.0, MM, "mm", D::Real(0.25), "Waviness wavelength (groove pitch)."),
    KeySpec { path: "skirt.waviness_profile", kind: Kind::Choice(&["sawtooth", "sinusoid"]), unit: "-", default: D::Text("sawtooth"), doc: "Groove shape.", applies: Applies::Always },
    real("skirt.roughness_um", 0.0, 20.0, UM, "um", D::Real(0.2), "Composite RMS roughness of skirt and liner."),
    real("skirt.peklenik", 1.0 / 9.0, 9.0, 1.0, "-", D::Real(1.0), "Peklenik number of the roughness."),
    real("skirt.youngs_gpa", 1.0, 500.0, 1e9, "GPa", D::Real(72.0), "Skirt material Young's modulus (contact)."),
    real("skirt.poisson", 0.0, 0.5, 1.0, "-", D::Real(0.33), "Skirt material Poisson ratio."),
    real("liner.youngs_gpa", 1.0, 500.0, 1e9, "GPa", D::Real(110.0), "Liner Young's modulus (contact)."),
    real("liner.poisson", 0.0, 0.5, 1.0, "-", D::Real(0.28), "Liner Poisson ratio."),
    real("liner.t_top_c", -40.0, 400.0, 1.0, "C", D::Required, "Liner temperature at its top (Woschni square-root law, App. B). The oil takes the liner's temperature: with an oil from the library or `custom`, -40 to 250 C, the range its viscosity law is taken to hold over (SAE J300's coldest test to about the flash point of engine oils, ASTM D92)."),
    real("liner.t_bottom_c", -40.0, 400.0, 1.0, "C", D::Required, "Liner temperature at its bottom (the same oil limit as `t_top_c`)."),
    real("liner.length_mm", 10.0, 5000.0, MM, "mm", D::Required, "Liner length for the temperature law."),
    real("liner.ring_top_land_mm", 0.0, 500.0, MM, "mm", D::Required, "Distance from the liner top to the skirt top with the piston at TDC (RTL)."),
    KeySpec { path: "oil.grade", kind: Kind::Text, unit: "-", default: D::Text("SAE-40"), doc: "Oil from the library (`pfric oil list`); `constant` with `viscosity_mpa_s`; or `custom` with the Vogel constants.", applies: Applies::Always },
    real("oil.viscosity_mpa_s", 0.01, 10000.0, 1e-3, "mPa s", D::None, "Constant dynamic viscosity, for `grade = \"constant\"`.").when("oil.grade", &["constant"]),
    real("oil.vogel_k_cst", 1e-6, 100.0, 1.0, "cSt", D::None, "Vogel k of a `custom` oil: nu = k exp(theta1 / (theta2 + T)).").when("oil.grade", &["custom"]),
    real("oil.vogel_theta1_c", 1.0, 1e5, 1.0, "C", D::None, "Vogel theta1 of a `custom` oil.").when("oil.grade", &["custom"]),
    real("oil.vogel_theta2_c", -200.0, 1e4, 1.0, "C", D::None, "Vogel theta2 of a `custom` oil.").when("oil.grade", &["custom"]),
    real("oil.density_kg_m3", 500.0, 1500.0, 1.0, "kg/m^3", D::Real(850.0), "Density of a `custom` or `constant` oil.").when("oil.grade", &["custom", "constant"]),
    real("oil.film_um", 0.0, 10000.0, UM, "um", D::Real(50.0), "Oil layer on the liner feeding the skirt's leading edge (0: dry).").when("oil.flooded", &["false"]),
    KeySpec { path: "oil.flooded", kind: Kind::Bool, unit: "-", default: D::Bool(false), doc: "Ignore `film_um` and flood the skirt.", applies: Applies::Always },
    KeySpec { path: "oil.per_node", kind: Kind::Bool, unit: "-", default: D::Bool(false), doc: "Viscosity at each node's liner temperature instead of the skirt mid-point.", applies: Applies::Unless("oil.grade", &["constant"]) },
    real("oil.cross_m", 0.1, 3.0, 1.0, "-", D::Real(1.0), "Cross exponent m of multigrade shear thinning.").unless("oil.grade", &["constant", "custom"]),
    KeySpec { path: "contact.model", kind: Kind::Choice(&["greenwood-tripp", "none"]), unit: "-", default: D::Text("greenwood-tripp"), doc: "Asperity (and wavy-crest) contact.", applies: Applies::Always },
    real("contact.eta_beta_sigma", 1e-4, 1.0, 1.0, "-", D::Real(0.04), "Roughness parameter eta beta sigma.").when("contact.model", &["greenwood-tripp"]),
    real("contact.sigma_over_beta", 1e-6, 0.1, 1.0, "-", D::Real(0.001), "Roughness parameter sigma / beta.").when("contact.model", &["greenwood-tripp"]),
    real("contact.boundary_friction", 0.0, 1.0, 1.0, "-", D::Real(0.1), "Boundary friction coefficient.").when("contact.model", &["greenwood-tripp"]),
    KeySpec { path: "compliance.model", kind: Kind::Choice(&["built-in", "file", "rigid"]), unit: "-", default: D::Text("built-in"), doc: "Skirt compliance: the built-in shell model, condensed-FE files, or a rigid skirt.", applies: Applies::Always },
    KeySpec { path: "compliance.thrust_file", kind: Kind::Path, unit: "-", default: D::None, doc: "FE compliance of the thrust side: one `.csv` with `[nodes]` (z_mm,s_mm) and `[matrix m/N|mm/N|um/N]` blocks, or a bare matrix (`.csv` rows or `.mtx` MatrixMarket) with `nodes_file` and `file_unit`. The matrix must be a compliance: symmetric to 1e-5 of its largest diagonal entry (reciprocity; a six-digit export rounds by 5e-7), no negative diagonal entry, and positive definite over its free nodes (a node held by a support has a zero diagonal entry, row and column); the first entry that is not is named.", applies: Applies::When("compliance.model", &["file"]) },
    KeySpec { path: "compliance.antithrust_file", kind: Kind::Path, unit: "-", default: D::None, doc: "FE compliance of the anti-thrust side (default: the thrust side's).", applies: Applies::When("compliance.model", &["file"]) },
    KeySpec { path: "compliance.nodes_file", kind: Kind::Path, unit: "-", default: D::None, doc: "Node table (z_mm,s_mm; s from the side's centre line) for a bare compliance matrix.", applies: Applies::When("compliance.model", &["file"]) },
    KeySpec { path: "compliance.file_unit", kind: Kind::Choice(&["m/N", "mm/N", "um/N"]), unit: "-", default: D::Text("m/N"), doc: "Unit of a bare compliance matrix (force-based: displacement per nodal force).", applies: Applies::With("compliance.nodes_file") },
    real("compliance.thickness_mm", 0.5, 100.0, MM, "mm", D::Real(5.0), "Skirt wall thickness (built-in model).").when("compliance.model", &["built-in"]),
    real("compliance.youngs_gpa", 1.0, 500.0, 1e9, "GPa", D::Real(72.0), "Skirt Young's modulus (built-in model).").when("compliance.model", &["built-in"]),
    real("compliance.poisson", 0.0, 0.5, 1.0, "-", D::Real(0.33), "Skirt Poisson ratio (built-in model).").when("compliance.model", &["built-in"]),
    KeySpec { path: "compliance.side_support", kind: Kind::Choice(&["simply-supported", "clamped"]), unit: "-", default: D::Text("simply-supported"), doc: "How the pin bosses hold the skirt's side edges.", applies: Applies::When("compliance.model", &["built-in"]) },
    KeySpec { path: "compliance.coupling", kind: Kind::Choice(&["newton", "combined", "fixed-point"]), unit: "-", default: D::Text("newton"), doc: "Deformation coupling: `newton` (Newton's method on the deformation with the converged film's and the contact's linearisation, the film solved at each iterate; where it does not converge within 40 iterations, the combined system takes over), `combined` (Ch. 5's combined system carried to its end: film pressure, film fraction, deformation and contact as one Newton system with a decreasing merit, at every evaluation; slower, for comparison) or `fixed-point` (the legacy relaxed iteration; fails to converge where the skirt presses on the liner).", applies: Applies::Unless("compliance.model", &["rigid"]) },
    real("compliance.relaxation", 0.01, 1.0, 1.0, "-", D::Real(0.5), "Initial relaxation of the fixed-point coupling (then adapted by Aitken's rule).").when("compliance.coupling", &["fixed-point"]),
    KeySpec { path: "compliance.elastic_squeeze", kind: Kind::Bool, unit: "-", default: D::Bool(true), doc: "The film feels the rate of the skirt's elastic deformation as well as the rigid motion's (MODEL.md Section 4). Needs `film.storage = \"transient\"` and `compliance.coupling = \"newton\"` or `\"combined\"`; `false` is the quasi-static deformation.", applies: Applies::Unless("compliance.model", &["rigid"]) },
    real("compliance.tolerance_um", 1e-6, 10.0, UM, "um", D::Real(0.001), "Largest change of the elastic gap accepted as converged. Keep it a tenth of `solver.atol_um` or less: the coupling's residual is noise in the integrator's right-hand side, and noise near the integrator's tolerance makes its Newton iterations fail (on the shipped case 0.01 um cost 800 failed iterations and 40 % more film solves per cycle than 0.001 um).").unless("compliance.model", &["rigid"]),
    KeySpec { path: "compliance.max_iterations", kind: Kind::Int { min: 1, max: 10000 }, unit: "-", default: D::Int(200), doc: "Coupling iterations per evaluation.", applies: Applies::Unless("compliance.model", &["rigid"]) },
    KeySpec { path: "thermal.enabled", kind: Kind::Bool, unit: "-", default: D::Bool(false), doc: "Thermal growth of skirt and liner (off in the thesis baseline).", applies: Applies::Always },
    real("thermal.alpha_skirt_per_k", 0.0, 1e-4, 1.0, "1/K", D::Real(2.1e-5), "Skirt expansion coefficient (aluminium 2.1e-5).").when("thermal.enabled", &["true"]),
    real("thermal.alpha_liner_per_k", 0.0, 1e-4, 1.0, "1/K", D::Real(1.1e-5), "Liner expansion coefficient (cast iron 1.1e-5).").when("thermal.enabled", &["true"]),
    real("thermal.reference_c", -40.0, 100.0, 1.0, "C", D::Real(20.0), "Temperature of the cold (as-machined) clearance and profile.").when("thermal.enabled", &["true"]),
    real("thermal.skirt_top_c", -40.0, 500.0, 1.0, "C", D::Real(200.0), "Skirt temperature at its top (ESTIMATE by default).").when("thermal.enabled", &["true"]),
    real("thermal.skirt_bottom_c", -40.0, 500.0, 1.0, "C", D::Real(150.0), "Skirt temperature at its bottom (ESTIMATE by default).").when("thermal.enabled", &["true"]),
    KeySpec { path: "film.axial_nodes", kind: Kind::Int { min: 3, max: 400 }, unit: "-", default: D::Int(20), doc: "Film nodes along the skirt, per side. With a compliant skirt (`compliance.model` other than `rigid`) axial x circumferential nodes are at most 20000 per side: its compliance is a dense matrix (3.2 GB at 20000 nodes); a rigid skirt has no such limit.", applies: Applies::Always },
    KeySpec { path: "film.circumferential_nodes", kind: Kind::Int { min: 3, max: 400 }, unit: "-", default: D::Int(10), doc: "Film nodes across each side (see `axial_nodes` for the 20000-node limit of a compliant skirt).", applies: Applies::Always },
    KeySpec { path: "film.cavitation", kind: Kind::Choice(&["jfo", "reynolds", "half-sommerfeld", "none"]), unit: "-", default: D::Text("jfo"), doc: "Cavitation model.", applies: Applies::Always },
    real("film.cavitation_bar", -1.0, 0.0, BAR, "bar", D::Real(0.0), "Cavitation pressure, gauge against the crankcase (at most 0)."),
    KeySpec { path: "film.storage", kind: Kind::Choice(&["quasi-steady", "transient"]), unit: "-", default: D::Text("transient"), doc: "How the film stores oil in time: `transient` (`d(theta h)/dt`, the film's oil carried from each integrator step to the next: a closing, ruptured film fills instead of expelling oil it does not hold, and a dry skirt stays dry) or `quasi-steady` (the legacy squeeze `dh/dt` at a frozen film fraction, several times cheaper: where a ruptured zone closes it expels oil at the full-film rate and so creates oil, by as much as summary.json's oil balances show; needs `compliance.elastic_squeeze = false`).", applies: Applies::Always },
    real("solver.rtol", 1e-8, 1e-2, 1.0, "-", D::Real(1e-4), "Relative tolerance of the BDF integrator."),
    real("solver.atol_um", 1e-6, 10.0, UM, "um", D::Real(0.01), "Absolute tolerance on the eccentricities."),
    KeySpec { path: "solver.max_cycles", kind: Kind::Int { min: 1, max: 100 }, unit: "-", default: D::Int(8), doc: "Cycles allowed to become periodic.", applies: Applies::Always },
    real("solver.periodic_tolerance_um", 1e-4, 100.0, UM, "um", D::Real(0.5), "Cycles are periodic when e_t, e_b repeat within this."),
    real("solver.output_step_deg", 0.1, 10.0, 1.0, "deg", D::Real(1.0), "Output step (must divide 720)."),
    real("solver.max_step_deg", 0.01, 30.0, 1.0, "deg", D::Real(2.0), "Largest integrator step."),
    KeySpec { path: "solver.refine_on_failure", kind: Kind::Bool, unit: "-", default: D::Bool(true), doc: "When the deformation coupling fails to converge, run the case once more on a film grid 1.5 times as fine each way (recorded in summary.json as `first_attempt`, and in the film_*_nodes figures).", applies: Applies::Always },
    KeySpec { path: "solver.max_impacts_per_cycle", kind: Kind::Int { min: 1, max: 1_000_000 }, unit: "-", default: D::Int(pfric_dynamics::cycle::MAX_IMPACTS_PER_CYCLE as i64), doc: "Impacts of the skirt on the liner (both sides) allowed in one cycle before the run stops: a piston damped by its oil film slaps a few times a cycle (0-16 measured), a dry liner rattles on its asperities about 100 times, without end and with a friction that depends on the integrator's tolerance (48 % between solver.rtol 1e-4 and 1e-5 over a cycle) (summary.json's `thrust_impacts`, `antithrust_impacts` give the count).", applies: Applies::Always },
    real("solver.max_dh_over_h", 0.001, 10.0, 1.0, "-", D::Real(0.1), "Largest relative change of the film thickness in one integrator step (the thesis's dh/h control, Eq. 5.31; 10 practically turns it off)."),
];

/// Highest absolute cylinder pressure a gas table may hold, bar. Peak firing
/// pressures of production engines reach about 250 bar (heavy-duty diesels;
/// the latest designs approach 300); 500 bar leaves room for any engine and
/// still stops a unit slip (kPa or Pa written as bar), which would otherwise
/// drive the skirt through the liner or stall the integrator.
pub const GAS_TABLE_MAX_BAR: f64 = 500.0;

/// Widest step between successive rows of a gas table, deg, counting the
/// wrap from the last row to the first plus 720: the table is periodic over
/// the four-stroke cycle, and a wider step (a table of 0..360 deg only)
/// would have half the cycle drawn as a straight line.
pub const GAS_TABLE_MAX_STEP_DEG: f64 = 30.0;

/// Largest drop a profile table may give, um: the limit of
/// `skirt.profile_drop_um` (a barrel drop is tens of micrometres; 1 mm is
/// already twice the largest clearance a skirt runs with).
pub const PROFILE_TABLE_MAX_DROP_UM: f64 = 1000.0;

/// Two named columns of a CSV (with a header line), with the file line of
/// each row (for messages).
struct Columns {
    xs: Vec<f64>,
    ys: Vec<f64>,
    lines: Vec<u64>,
}

/// Reads two named columns of a CSV with a header line (`#` comments).
fn read_two_columns(path: &std::path::Path, names: (&str, &str)) -> Result<Columns> {
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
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
    let mut c = Columns { xs: Vec::new(), ys: Vec::new(), lines: Vec::new() };
    let mut record = csv::StringRecord::new();
    loop {
        let more = rdr.read_record(&mut record).with_context(|| format!("{}: unreadable row", path.display()))?;
        if !more {
            break;
        }
        let line = record.position().map_or(0, |p| p.line());
        let parse = |i: usize, name: &str| -> Result<f64> {
            let v = record.get(i).unwrap_or("");
            let x: f64 =
                v.parse().with_context(|| format!("{}:{line}: `{name}` = `{v}` is not a number", path.display()))?;
            if !x.is_finite() {
                bail!("{}:{line}: `{name}` = `{v}` is not finite", path.display());
            }
            Ok(x)
        };
        c.xs.push(parse(a, names.0)?);
        c.ys.push(parse(b, names.1)?);
        c.lines.push(line);
    }
    if c.xs.is_empty() {
        bail!("{}: no rows of `{}` and `{}` under the header line", path.display(), names.0, names.1);
    }
    Ok(c)
}

/// Reads a gas table and checks it covers the cycle with pressures an engine
/// can hold; returns crank angles (deg) and absolute pressures (bar).
pub(crate) fn read_gas_table(path: &std::path::Path, gauge: bool, crankcase_bar: f64) -> Result<(Vec<f64>, Vec<f64>)> {
    let c = read_two_columns(path, ("ca_deg", "pressure_bar"))?;
    let name = path.display();
    let (lo, hi) = if gauge { (-crankcase_bar, GAS_TABLE_MAX_BAR - crankcase_bar) } else { (0.0, GAS_TABLE_MAX_BAR) };
    let kind = if gauge { "gauge against the crankcase (gas.crankcase_bar)" } else { "absolute" };
    let mut absolute = Vec::with_capacity(c.ys.len());
    for ((&ca, &p), &line) in c.xs.iter().zip(&c.ys).zip(&c.lines) {
        if !(-720.0..=1440.0).contains(&ca) {
            bail!("{name}:{line}: `ca_deg` = {ca}: out of range; the table runs over one cycle, 0 to 720 deg");
        }
        if !(p > lo && p <= hi) {
            bail!(
                "{name}:{line}: `pressure_bar` = {p}: out of range; accepted above {lo} up to {hi} bar {kind} \
                 (absolute pressure is positive, and {GAS_TABLE_MAX_BAR} bar is about twice the peak firing \
                 pressure of a heavy-duty diesel)"
            );
        }
        absolute.push(if gauge { p + crankcase_bar } else { p });
    }
    for w in 1..c.xs.len() {
        if c.xs[w] <= c.xs[w - 1] {
            bail!(
                "{name}:{}: `ca_deg` = {} does not increase (the row before has {})",
                c.lines[w],
                c.xs[w],
                c.xs[w - 1]
            );
        }
    }
    let (first, last) = (c.xs[0], c.xs[c.xs.len() - 1]);
    let mut widest = (first + 720.0 - last, *c.lines.last().expect("rows"), last, first + 720.0);
    for w in 1..c.xs.len() {
        let step = c.xs[w] - c.xs[w - 1];
        if step > widest.0 {
            widest = (step, c.lines[w], c.xs[w - 1], c.xs[w]);
        }
    }
    if widest.0 > GAS_TABLE_MAX_STEP_DEG + 1e-9 {
        bail!(
            "{name}:{}: no rows between {} and {} deg ({} deg); a gas table must cover the whole 720-deg cycle \
             with rows at most {GAS_TABLE_MAX_STEP_DEG} deg apart (the step from the last row round to the \
             first plus 720 counts)",
            widest.1,
            widest.2,
            widest.3,
            widest.0
        );
    }
    Ok((c.xs, absolute))
}

/// Reads a profile table: fractions of the skirt length (0..1) and drops (m).
pub(crate) fn read_profile_table(path: &std::path::Path) -> Result<(Vec<f64>, Vec<f64>)> {
    let c = read_two_columns(path, ("fraction", "drop_um"))?;
    let name = path.display();
    for ((&f, &d), &line) in c.xs.iter().zip(&c.ys).zip(&c.lines) {
        if !(0.0..=1.0).contains(&f) {
            bail!("{name}:{line}: `fraction` = {f}: out of range; accepted range 0 to 1 (of the skirt length)");
        }
        if !(0.0..=PROFILE_TABLE_MAX_DROP_UM).contains(&d) {
            bail!(
                "{name}:{line}: `drop_um` = {d}: out of range; accepted range 0 to {PROFILE_TABLE_MAX_DROP_UM} um \
                 (the limit of skirt.profile_drop_um; drops are measured inward from the widest point)"
            );
        }
    }
    Ok((c.xs, c.ys.iter().map(|d| d * UM).collect()))
}

/// Reads a condensed-FE compliance file (CSV, or MatrixMarket with the node
/// table of `compliance.nodes_file`).
fn read_fe_compliance(v: &Values, path: &std::path::Path) -> Result<FeCompliance> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let name = path.display().to_string();
    let fe = parse_fe_compliance(v, path, &text)?;
    check_compliance(&fe.matrix, &name)?;
    Ok(fe)
}

fn parse_fe_compliance(v: &Values, path: &std::path::Path, text: &str) -> Result<FeCompliance> {
    let name = path.display().to_string();
    let mtx = path.extension().and_then(|e| e.to_str()) == Some("mtx");
    match v.path_opt("compliance.nodes_file") {
        // One file: nodes and matrix blocks together (CSV only).
        None if !mtx => parse_compliance_csv(text, &name),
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
            // A unit given twice, by the key and by the file's `[matrix unit]`
            // line, would have one of them silently ignored.
            if !mtx && v.given().contains_key("compliance.file_unit") {
                if let Some(line) = matrix_unit_line(text) {
                    anyhow::bail!(
                        "{}: `compliance.file_unit` does not apply: {name}:{line} carries its own unit in its \
                         `[matrix ...]` line; remove one of the two",
                        v.source_of("compliance.file_unit")
                    );
                }
            }
            let matrix =
                if mtx { parse_matrix_market(text, &name, unit)? } else { parse_dense_matrix(text, &name, unit)? };
            combine(nodes, matrix, &nodes_path.display().to_string(), &name)
        }
    }
}

/// A validated case turned into the dynamics crate's inputs.
pub struct CycleCase {
    /// The engine and piston, validated: side meshes and compliance built.
    pub engine: Engine,
    /// Integration and output settings (snapshots added by the caller).
    pub options: CycleOptions,
    /// Case name.
    pub name: String,
}

/// Who set `keys` (the case file or `--set`), each once.
fn sources_of<'a>(v: &Values, keys: impl IntoIterator<Item = &'a str>) -> String {
    let mut sources: Vec<String> = keys.into_iter().map(|k| v.source_of(k)).collect();
    sources.sort();
    sources.dedup();
    sources.join(", ")
}

/// Whether `text` names the case key `path` (as a whole name, not as the
/// start of a longer one: `skirt.profile` is not named by
/// `skirt.profile_exponent`).
fn names_key(text: &str, path: &str) -> bool {
    text.match_indices(path).any(|(i, _)| {
        let after = text[i + path.len()..].chars().next();
        !after.is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

/// An error of the keys `keys` together: who set them, the keys, and the
/// cause.
fn texture_error(v: &Values, keys: &[&str], cause: &dyn std::error::Error) -> anyhow::Error {
    let names: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
    anyhow::anyhow!(
        "{}: {}: {}",
        sources_of(v, keys.iter().copied()),
        names.join(", "),
        crate::cmd::cycle::error_chain(cause)
    )
}

/// The surface tables of every engine this process builds
/// ([`SurfaceCache`]): a sweep's runs are threads of one process.
fn surface_cache() -> &'static std::sync::Arc<SurfaceCache> {
    static CACHE: std::sync::OnceLock<std::sync::Arc<SurfaceCache>> = std::sync::OnceLock::new();
    CACHE.get_or_init(Default::default)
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
            let gauge = v.text("gas.table_pressure") == "gauge";
            let (ca, p_abs_bar) = read_gas_table(path, gauge, crankcase / BAR)
                .with_context(|| format!("{}: `gas.table`", v.source_of("gas.table")))?;
            let p: Vec<f64> = p_abs_bar.iter().map(|b| b * BAR - crankcase).collect();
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
            let (fraction, drop) = read_profile_table(path)
                .with_context(|| format!("{}: `skirt.profile_table`", v.source_of("skirt.profile_table")))?;
            Profile::Table { fraction, drop }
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
    let cavitation = crate::case::cavitation(v.text("film.cavitation"))
        .expect("film.cavitation is a registry choice among the cavitation models' names");
    let film = FilmSettings {
        axial_nodes: v.int("film.axial_nodes") as usize,
        circumferential_nodes: v.int("film.circumferential_nodes") as usize,
        cavitation,
        oil_film: if v.bool("oil.flooded") { None } else { Some(v.real("oil.film_um")) },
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
        waviness: (amplitude > 0.0).then(|| MachiningWaviness {
            profile: wave,
            amplitude,
            wavelength: v.real("skirt.waviness_wavelength_mm"),
        }),
    };
    let skirt_oil = SkirtOilTemperature::new(
        LinerTemperature::new(v.real("liner.t_top_c"), v.real("liner.t_bottom_c"), v.real("liner.length_mm"))
            .map_err(|e| err("liner", &e))?,
        v.real("liner.ring_top_land_mm"),
        skirt.scaled_length(),
    )
    .map_err(|e| err("liner", &e))?;
    let grade = v.text("oil.grade");
    if grade != "constant" {
        // The oil takes the liner's temperature, which lies between its top
        // and bottom values over the skirt's travel.
        for key in ["liner.t_top_c", "liner.t_bottom_c"] {
            let t = v.real(key);
            pfric_dynamics::lubricant::check_temperature_c(t).map_err(|e| {
                anyhow::anyhow!(
                    "{}: `{key}` = {t}: {e}; the oil ({grade}) takes the liner's temperature (a constant \
                     viscosity, `oil.grade = \"constant\"`, has no such limit)",
                    v.source_of(key)
                )
            })?;
        }
    }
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
            let skirt_mat = Material::new(v.real("skirt.youngs_gpa"), v.real("skirt.poisson"))
                .map_err(|e| err("skirt.youngs_gpa", &e))?;
            let liner_mat = Material::new(v.real("liner.youngs_gpa"), v.real("liner.poisson"))
                .map_err(|e| err("liner.youngs_gpa", &e))?;
            Some(ContactSettings {
                eta_beta_sigma: v.real("contact.eta_beta_sigma"),
                sigma_over_beta: v.real("contact.sigma_over_beta"),
                skirt: skirt_mat,
                liner: liner_mat,
                boundary_friction: v.real("contact.boundary_friction"),
            })
        }
    };
    let coupling = || match v.text("compliance.coupling") {
        "fixed-point" => Coupling::FixedPoint {
            relaxation: v.real("compliance.relaxation"),
            tolerance: v.real("compliance.tolerance_um"),
            max_iterations: v.int("compliance.max_iterations") as usize,
        },
        "combined" => Coupling::Newton {
            tolerance: v.real("compliance.tolerance_um"),
            max_iterations: v.int("compliance.max_iterations") as usize,
            system: NewtonSystem::Combined,
        },
        _ => Coupling::Newton {
            tolerance: v.real("compliance.tolerance_um"),
            max_iterations: v.int("compliance.max_iterations") as usize,
            system: NewtonSystem::NestedThenCombined,
        },
    };
    // The FE files of each side (the anti-thrust side takes the thrust
    // side's when it has none), for naming them in an error.
    let fe_files = |side: Side| -> Option<(&'static str, &std::path::Path)> {
        let thrust = v.path_opt("compliance.thrust_file")?;
        Some(match side {
            Side::Thrust => ("compliance.thrust_file", thrust),
            Side::AntiThrust => {
                ("compliance.antithrust_file", v.path_opt("compliance.antithrust_file").unwrap_or(thrust))
            }
        })
    };
    let (compliance, coupling) = match v.text("compliance.model") {
        "rigid" => (ComplianceSource::Rigid, Coupling::Rigid),
        "file" => {
            if v.path_opt("compliance.thrust_file").is_none() {
                bail!("{file}: `compliance.thrust_file` is required for `compliance.model = \"file\"`");
            }
            let load = |side: Side| -> Result<CondensedCompliance> {
                let (key, path) = fe_files(side).expect("checked above");
                let fe = read_fe_compliance(v, path).with_context(|| format!("{}: `{key}`", v.source_of(key)))?;
                Ok(CondensedCompliance { z_m: fe.nodes.z_m, s_m: fe.nodes.s_m, g_m_per_n: fe.matrix.values })
            };
            (ComplianceSource::Fe(Box::new([load(Side::Thrust)?, load(Side::AntiThrust)?])), coupling())
        }
        _ => {
            let mut shell = SkirtShell::aluminium(radius, v.real("compliance.thickness_mm"));
            shell.youngs_modulus_pa = v.real("compliance.youngs_gpa");
            shell.poisson_ratio = v.real("compliance.poisson");
            shell.edges.sides = match v.text("compliance.side_support") {
                "clamped" => EdgeSupport::Clamped,
                _ => EdgeSupport::SimplySupported,
            };
            (ComplianceSource::Shell(shell), coupling())
        }
    };
    let options = CycleOptions {
        rtol: v.real("solver.rtol"),
        atol_eccentricity: v.real("solver.atol_um"),
        max_cycles: v.int("solver.max_cycles") as usize,
        periodic_tolerance: v.real("solver.periodic_tolerance_um"),
        output_step_deg: v.real("solver.output_step_deg"),
        max_step_deg: v.real("solver.max_step_deg"),
        max_dh_over_h: v.real("solver.max_dh_over_h"),
        max_impacts_per_cycle: v.int("solver.max_impacts_per_cycle") as usize,
        refine_on_failure: v.bool("solver.refine_on_failure"),
        ..CycleOptions::default()
    };
    options.validate().map_err(|e| match e {
        DynamicsError::InvalidInput { key, reason } => anyhow::anyhow!("{}: `{key}` = {reason}", v.source_of(key)),
        e => anyhow::Error::new(e).context(file.to_string()),
    })?;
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
    let engine = EngineCase {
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
    };
    // The side meshes, the compliance on the film grid and the contact law,
    // built once by the dynamics crate; its errors named by their keys. The
    // surface tables come from the process's cache: the runs of a sweep or
    // a calibration that keep the texture share them.
    let engine = Engine::with_cache(engine, surface_cache()).map_err(|e| match e {
        DynamicsError::DenseCompliance { axial_nodes, circumferential_nodes } => {
            let mut sources = vec![v.source_of("film.axial_nodes"), v.source_of("film.circumferential_nodes")];
            sources.dedup();
            anyhow::anyhow!(
                "{}: `film.axial_nodes` x `film.circumferential_nodes` = {} x {} = {} nodes per side: a \
                 compliant skirt (`compliance.model = \"{}\"`) holds a dense compliance of at most \
                 {MAX_DENSE_NODES} nodes per side ({:.1} GB); use fewer nodes, or `compliance.model = \"rigid\"`",
                sources.join(", "),
                axial_nodes,
                circumferential_nodes,
                axial_nodes * circumferential_nodes,
                v.text("compliance.model"),
                (MAX_DENSE_NODES * MAX_DENSE_NODES * 8) as f64 / 1e9
            )
        }
        DynamicsError::Compliance { side: Some(side), source } => match fe_files(side) {
            Some((key, path)) => anyhow::anyhow!("{file}: `{key}` ({}): {source}", path.display()),
            None => err("compliance", &source),
        },
        DynamicsError::Compliance { side: None, source } => err("compliance", &source),
        DynamicsError::ContactLaw(source) => err("contact", &source),
        // A setting the others rule out: blamed on every key it names.
        DynamicsError::InvalidInput { key, reason } => {
            let named = KEYS.iter().map(|k| k.path).filter(|p| names_key(&reason, p));
            anyhow::anyhow!("{}: `{key}`: {reason}", sources_of(v, std::iter::once(key).chain(named)))
        }
        // The surface texture's film model and crests (checked here, built
        // when the run starts): named by the keys that set them.
        DynamicsError::Roughness(source) => texture_error(v, &["skirt.roughness_um", "skirt.peklenik"], &source),
        DynamicsError::WavyFilm(source) => texture_error(v, &["skirt.waviness_um", "skirt.waviness_profile"], &source),
        DynamicsError::ContactSetup { key: "skirt.waviness", source } => {
            texture_error(v, &["skirt.waviness_um", "skirt.waviness_wavelength_mm", "skirt.waviness_profile"], &source)
        }
        e => anyhow::Error::new(e).context(file.to_string()),
    })?;
    Ok(CycleCase { engine, options, name })
}

/// docs/case-reference.md, generated from [`KEYS`].
pub fn reference() -> String {
    crate::case::keys::reference_markdown(
        "Engine case files (`pfric cycle CASE.toml`)",
        "Every key of an engine case file, generated from the definitions the parser uses \
         (`pfric case-reference` prints this page; a test fails when the two drift apart). \
         Units are in the key names; pfric converts to SI once. Unknown keys, missing required keys, \
         wrong types and values out of range stop with a message naming the file, the key and the \
         accepted range. Any key can be overridden from the command line with \
         `--set section.key=value`; a bad `--set` value is blamed on the `--set`, not the file. A key that does not \
         apply under the case's other keys (`gas.table` with `gas.source = \"wiebe\"`, `oil.viscosity_mpa_s` with \
         a library grade) is refused, naming the key that makes it apply; the keys of the file's own mode lie \
         dormant when a `--set` (or a sweep axis) switches the mode, so `--set compliance.model=rigid` runs a file \
         that sets `compliance.thickness_mm`. Crank angle 360 deg is firing TDC; x is positive toward the major-thrust side.",
        KEYS,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An input error blames a key it names whole, not one its name
    /// starts (the key registry has `skirt.profile` and
    /// `skirt.profile_exponent`), wherever it stands in the text.
    #[test]
    fn an_error_names_a_key_only_as_a_whole_name() {
        assert!(names_key("set skirt.profile = \"power\"", "skirt.profile"));
        assert!(names_key("with film.storage", "film.storage"));
        assert!(names_key("film.storage: no", "film.storage"));
        assert!(!names_key("skirt.profile_exponent = 2", "skirt.profile"));
        assert!(names_key("skirt.profile_exponent and skirt.profile", "skirt.profile"));
        assert!(!names_key("nothing here", "skirt.profile"));
    }

    fn shipped_case() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/waukesha-f18gl.toml")
    }

    fn sets(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
    }

    /// Issue 13 item 20: the rigid skirt has no dense compliance, so the
    /// 20,000-node limit is not its; 400 x 400 builds (running it would
    /// take hours, so this stops at the build).
    #[test]
    fn a_rigid_skirt_takes_any_grid_the_keys_allow() {
        let big = [("film.axial_nodes", "400"), ("film.circumferential_nodes", "400")];
        let mut rigid = sets(&big);
        rigid.push(("compliance.model".into(), "rigid".into()));
        let v = crate::case::keys::read(KEYS, &shipped_case(), &rigid).unwrap();
        let case = build(&v).unwrap();
        assert_eq!(case.engine.case().film.axial_nodes * case.engine.case().film.circumferential_nodes, 160_000);
        let v = crate::case::keys::read(KEYS, &shipped_case(), &sets(&big)).unwrap();
        let e = build(&v).err().expect("a compliant skirt is limited").to_string();
        assert!(e.contains(&MAX_DENSE_NODES.to_string()), "{e}");
    }

    /// The shipped case and every run of every shipped grid read and build
    /// under the stricter rules (keys that do not apply, table ranges, oil
    /// temperatures), as `pfric sweep` checks them before it runs.
    #[test]
    fn shipped_cases_and_grids_read_and_build() {
        let v = crate::case::keys::read(KEYS, &shipped_case(), &[]).unwrap();
        build(&v).unwrap();
        let cases = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases");
        let mut grids = vec![cases.join("fig4-39.toml")];
        for dir in [cases.join("thesis"), cases.join("thesis/ci")] {
            for entry in std::fs::read_dir(dir).unwrap() {
                let p = entry.unwrap().path();
                if p.extension().is_some_and(|e| e == "toml") {
                    grids.push(p);
                }
            }
        }
        assert!(grids.len() >= 19, "{grids:?}");
        for g in grids {
            let grid = pfric_sweep::Grid::read(&g).unwrap();
            let keys = crate::cmd::sweep::EngineKeys::new(&grid.base).unwrap();
            grid.plan(&keys).unwrap_or_else(|e| panic!("{}: {e}", g.display()));
        }
    }
}
