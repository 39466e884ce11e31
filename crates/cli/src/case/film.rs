//! The film file of `pfric film`: every key defined once in [`KEYS`] (the
//! parser, the messages naming file, key and accepted range, and
//! docs/film-file.md all read it), and the conversion of a validated file
//! into a [`FilmCase`] in SI units.
//!
//! The registry checks each key on its own (type, range, whether it applies
//! to the gap kind); what depends on several keys (the node counts of a
//! periodic grid, a pocket inside the film, the cavitation model against
//! the pressures) is checked here, where the case is built.

use std::path::Path;

use anyhow::{Context, Result};

use pfric_reynolds::flow_factors::PatirCheng;
use pfric_reynolds::waviness::{WaveProfile, WavyFilmModel};
use pfric_reynolds::{Cavitation, FilmModel, FilmProblem, Grid, NodeField, Smooth, SolverOptions, Storage};

use crate::case::check::Checker;
use crate::case::keys::{self, Applies, Default as D, KeySpec, Kind, SectionNote, Values};

const UM: f64 = 1e-6;
const MM: f64 = 1e-3;

/// Smallest gap a film file may give, m: the floor at which the smooth film
/// model evaluates any thinner gap (`pfric_reynolds::Smooth::min_gap`). A
/// thinner gap would be solved as this one without a word, so it is refused.
pub const GAP_FLOOR_M: f64 = 1e-9;
/// The same in um, as messages and gap files give it.
const GAP_FLOOR_UM: f64 = 0.001;
/// Why, in the words of the messages.
const GAP_FLOOR_WHY: &str = "the film model evaluates thinner gaps at the floor, and surfaces that close are in \
                             contact, which a film file does not model";

/// The gap kinds, each with the keys it takes (all required).
const GAP_KINDS: &[(&str, &[&str])] = &[
    ("file", &["file"]),
    ("uniform", &["h_um"]),
    ("incline", &["h_inlet_um", "h_outlet_um"]),
    ("parabolic", &["h_min_um", "radius_mm", "x_min_mm"]),
    ("journal", &["clearance_um", "eccentricity_ratio"]),
    ("pocket", &["h_um", "pocket_h_um", "pocket_start_mm", "pocket_end_mm"]),
];
const GAP_KIND_NAMES: &[&str] = &["file", "uniform", "incline", "parabolic", "journal", "pocket"];
/// The kinds other than `file`: `gap.file` applies unless one of them is named
/// (a film file may give `gap.file` without `gap.kind`).
const FORMULA_KINDS: &[&str] = &["uniform", "incline", "parabolic", "journal", "pocket"];
/// The cavitation models' names (`crate::case::cavitation` reads them; a test
/// holds the two together).
const CAVITATION_NAMES: &[&str] = &["none", "half-sommerfeld", "reynolds", "jfo"];

const fn key(path: &'static str, kind: Kind, unit: &'static str, default: D, doc: &'static str) -> KeySpec {
    KeySpec { path, kind, unit, default, doc, applies: Applies::Always }
}
const fn positive(path: &'static str, max: f64, to_si: f64, unit: &'static str, doc: &'static str) -> KeySpec {
    key(path, Kind::Positive { max, to_si }, unit, D::Required, doc)
}
const fn real(
    path: &'static str,
    min: f64,
    max: f64,
    to_si: f64,
    unit: &'static str,
    default: D,
    doc: &'static str,
) -> KeySpec {
    key(path, Kind::Real { min, max, to_si }, unit, default, doc)
}
const fn with(mut spec: KeySpec, governor: &'static str) -> KeySpec {
    spec.applies = Applies::With(governor);
    spec
}
const fn optional(mut spec: KeySpec) -> KeySpec {
    spec.default = D::None;
    spec
}

/// Every key of a film file.
#[rustfmt::skip]
pub static KEYS: &[KeySpec] = &[
    positive("grid.length_mm", 1e5, MM, "mm", "Extent along x, the sliding direction."),
    positive("grid.width_mm", 1e5, MM, "mm", "Extent along y (the strip width if `ny = 1`)."),
    key("grid.nx", Kind::Int { min: 3, max: 20_000 }, "-", D::Required, "Nodes along x; at least 4 with `periodic_x`."),
    key("grid.ny", Kind::Int { min: 1, max: 20_000 }, "-", D::Required, "Nodes along y: 1 (an infinitely wide film), or at least 3 (4 with `periodic_y`). `nx * ny` may be at most 4,000,000."),
    key("grid.periodic_x", Kind::Bool, "-", D::Bool(false), "x closes on itself (journal bearing); the last node repeats the first."),
    key("grid.periodic_y", Kind::Bool, "-", D::Bool(false), "y closes on itself (not with `ny = 1`)."),
    key("gap.kind", Kind::Choice(GAP_KIND_NAMES), "-", D::None, "Shape of the gap (table below); `file` when only `gap.file` is given."),
    key("gap.file", Kind::Path, "-", D::None, "CSV of `ny` rows of `nx` gaps in um, relative to the film file; `#` starts a comment.").unless("gap.kind", FORMULA_KINDS),
    optional(positive("gap.h_um", 1e6, UM, "um", "Gap (`uniform`); the gap outside the pocket (`pocket`).")).when("gap.kind", &["uniform", "pocket"]),
    optional(positive("gap.h_inlet_um", 1e6, UM, "um", "Gap at x = 0.")).when("gap.kind", &["incline"]),
    optional(positive("gap.h_outlet_um", 1e6, UM, "um", "Gap at x = L.")).when("gap.kind", &["incline"]),
    optional(positive("gap.h_min_um", 1e6, UM, "um", "Smallest gap, at `x_min_mm`.")).when("gap.kind", &["parabolic"]),
    optional(positive("gap.radius_mm", 1e6, MM, "mm", "Radius of the cylinder on the plane.")).when("gap.kind", &["parabolic"]),
    real("gap.x_min_mm", 0.0, 1e5, MM, "mm", D::None, "Where the gap is smallest, at most `grid.length_mm`.").when("gap.kind", &["parabolic"]),
    optional(positive("gap.clearance_um", 1e6, UM, "um", "Radial clearance c.")).when("gap.kind", &["journal"]),
    real("gap.eccentricity_ratio", 0.0, 0.99, 1.0, "-", D::None, "Eccentricity e / c.").when("gap.kind", &["journal"]),
    optional(positive("gap.pocket_h_um", 1e6, UM, "um", "Gap inside the pocket.")).when("gap.kind", &["pocket"]),
    real("gap.pocket_start_mm", 0.0, 1e5, MM, "mm", D::None, "Where the pocket starts, at most `grid.length_mm`.").when("gap.kind", &["pocket"]),
    real("gap.pocket_end_mm", 0.0, 1e5, MM, "mm", D::None, "Where the pocket ends, from `pocket_start_mm` to `grid.length_mm`.").when("gap.kind", &["pocket"]),
    real("motion.speed_m_s", -1e3, 1e3, 1.0, "m/s", D::Real(0.0), "Velocity of the lower surface along +x."),
    real("motion.squeeze_m_s", -1e3, 1e3, 1.0, "m/s", D::Real(0.0), "dh/dt, positive when the surfaces separate."),
    positive("oil.viscosity_pa_s", 1e4, 1.0, "Pa s", "Dynamic viscosity."),
    real("pressure.boundary_pa", -1e9, 1e10, 1.0, "Pa", D::Real(0.0), "Pressure on the non-periodic edges."),
    real("pressure.cavitation_pa", -1e9, 1e10, 1.0, "Pa", D::Real(0.0), "Cavitation pressure; at most `boundary_pa` for `reynolds` and `jfo`."),
    key("solver.cavitation", Kind::Choice(CAVITATION_NAMES), "-", D::Text("jfo"), "Cavitation model (below)."),
    real("solver.tolerance", 1e-15, 1e-2, 1.0, "-", D::Real(1e-10), "Scaled mass and complementarity residual."),
    key("solver.max_iterations", Kind::Int { min: 1, max: 10_000 }, "-", D::Int(60), "Newton iterations per solve."),
    optional(positive("roughness.sigma_um", 1e3, UM, "um", "Composite RMS roughness; giving it adds the roughness.")),
    with(real("roughness.gamma", 1.0 / 9.0, 9.0, 1.0, "-", D::None, "Peklenik number (> 1: ridges along the sliding direction); required with `sigma_um`."), "roughness.sigma_um"),
    with(real("roughness.moving_variance_ratio", 0.0, 1.0, 1.0, "-", D::Real(0.5), "Share of the roughness variance on the moving surface."), "roughness.sigma_um"),
    key("waviness.profile", Kind::Choice(&["sawtooth", "sinusoid"]), "-", D::None, "Groove shape; giving it adds the waviness."),
    with(real("waviness.amplitude_um", 0.0, 1e4, UM, "um", D::None, "Half of the peak-to-valley height; required with `profile`."), "waviness.profile"),
    real("supply.oil_film_um", 0.0, 1e5, UM, "um", D::None, "Oil layer carried by the sliding surface; giving it starves the inlet."),
];

const INTRO: &str = "A film file describes one lubricating film between a lower surface that
slides along +x and a stationary upper surface. Units are in the key names;
pfric converts to SI once, when it reads the file. Unknown keys, missing
required keys, wrong types and values out of range are rejected with a
message naming the file, the key and the accepted range. This page is
generated from the film file's key registry (`crates/cli/src/case/film.rs`;
`pfric film-reference` prints it, and a test fails when the two drift apart).

Nodes include both ends of each direction: `x_i = i L/(nx-1)`,
`y_j = j W/(ny-1)`. With `ny = 1` the film is infinitely wide (no side
leakage) and forces and flows are per unit width times `width_mm`. Load is
the integral of `p - boundary_pa` over the film.";

const NOTES: &[SectionNote] = &[
    SectionNote { section: "grid", heading: " (required)", text: "" },
    SectionNote {
        section: "gap",
        heading: " (required)",
        text: "`kind` selects the shape; each kind takes only its own keys, and all of them.

| kind | keys | gap h(x) |
|---|---|---|
| `file` | `file` | `ny` rows of `nx` values in um |
| `uniform` | `h_um` | constant |
| `incline` | `h_inlet_um`, `h_outlet_um` | linear from x = 0 to x = L |
| `parabolic` | `h_min_um`, `radius_mm`, `x_min_mm` | `h_min + (x - x_min)^2 / (2 R)` (cylinder on a plane) |
| `journal` | `clearance_um`, `eccentricity_ratio` | `c (1 + eps cos(x/R))`, `R = length/(2 pi)`; needs `periodic_x` |
| `pocket` | `h_um`, `pocket_h_um`, `pocket_start_mm`, `pocket_end_mm` | `pocket_h` inside the pocket, `h` outside; a node on an edge takes the mean |

Gaps must be finite and at least 0.001 um (1 nm) at every node: the film model evaluates any
thinner gap at that floor (surfaces that close are in contact, which a film file does not
model), so a thinner gap would be solved as 1 nm without a word; it is refused instead, naming
the node (or the gap file's row and column). With `[roughness]`, the Patir-Cheng factors
hold their values at h / sigma = 0.5 below that ratio (the range of their fits).",
    },
    SectionNote { section: "oil", heading: " (required)", text: "" },
    SectionNote {
        section: "pressure",
        heading: "",
        text: "A film with no non-periodic edge (periodic in every direction it has) takes
its pressure reference at the first node, held at `boundary_pa`.",
    },
    SectionNote {
        section: "solver",
        heading: "",
        text: "* `none`: sub-cavitation pressures are kept (full Sommerfeld).
* `half-sommerfeld`: solve, then clip pressures below `cavitation_pa`.
* `reynolds`: the Reynolds (Swift-Stieber) condition as a complementarity
  problem: `p >= p_cav`, the film's mass residual `>= 0`, one of them zero.
* `jfo`: mass-conserving Jakobsson-Floberg-Olsson / Elrod-Adams cavitation
  with film fraction theta: `p >= p_cav`, `theta <= 1`, one of them at its bound.",
    },
    SectionNote { section: "roughness", heading: " (optional): Patir-Cheng flow factors", text: "" },
    SectionNote {
        section: "waviness",
        heading: " (optional): machining grooves across the sliding direction",
        text: "The grooves are far shorter than the grid spacing and enter through exact
homogenised flow and shear factors. The gap of the film is measured to the
mean line of the wave. With `[roughness]`, the roughness rides on the wave.",
    },
    SectionNote {
        section: "supply",
        heading: " (optional): a starved inlet",
        text: "In `jfo` the oil enters through the upstream edge at the flux
`U * oil_film` (film fraction `min(1, 2 h_oil/h)` there); ahead of the
first full-film node of each line the oil is that layer, riding on the
moving surface without touching the other, and shears nothing. In the legacy
models nodes whose gap exceeds the layer are unwetted (pressure held at
`boundary_pa`, no shear).

With `squeeze_m_s` in `jfo` the film is solved an instant after it stood
steady at its gap: the steady film fixes how much oil the gap holds (none,
for a dry closing film), a short transient step gives the squeeze's
pressure on it. Without sliding the steady film fixes no film fraction, and
the quasi-steady squeeze of a full film is solved instead.",
    },
];

const OUTPUT: &str = "## Output

`--json` prints one object: `load_n`, `centre_of_pressure_x_m`,
`centre_of_pressure_y_m`, `p_max_pa`, `x_p_max_m`, `y_p_max_m`,
`friction_moving_n` (the x-force of the film on the flat moving surface,
its traction; negative), `friction_stationary_n` (the whole x-force on the
stationary surface: its wall shear, the pressure on the groove flanks and
the gauge pressure on its slope; by momentum balance minus the moving
surface's), `wall_shear_stationary_n` (the wall shear alone),
`momentum_balance` (`(stationary + moving) / |moving|`), `friction_power_w`
(`-F_moving U`), `squeeze_power_w` (the power of the squeeze on the film),
`dissipation_w` (viscous dissipation, a quadrature of the velocity profile
across the gap), `energy_balance` (`(friction + squeeze - dissipation) /
dissipation`), `flow_out_*_m3_s` (volume flow out through each edge,
negative = in), `flow_in_m3_s` and `flow_out_m3_s` (all edge faces' inflow
and outflow), `mass_balance` (`(in - out - storage)` over the largest flow,
or over `U h_min W / 2` for a film with no flow), `storage_rate_m3_s`,
`wetted_area_m2`, `wetted_fraction`,
`cavitated_fraction`, `min_gap_m`, `newton_iterations`, `factorizations`,
`symbolic_factorizations`, `solve_ms`, `unknowns`, `nx`, `ny`,
`cavitation`, and for `kind = \"journal\"` a `journal` object with `load_n`,
`attitude_deg` and `sommerfeld` (`(mu N / P)(R / c)^2`, N in rev/s, P the
load per projected area).

`--field OUT.csv` writes `x_m,y_m,h_m,p_pa,theta` for every node.";

/// The page an unknown key's message points to.
const DOC: &str = "docs/film-file.md";

/// docs/film-file.md, generated from [`KEYS`].
pub fn reference() -> String {
    keys::reference_markdown_with_notes("Film files (`pfric film FILE.toml`)", INTRO, KEYS, NOTES, OUTPUT)
}

/// Journal-bearing geometry, when the gap is `kind = "journal"`.
#[derive(Clone, Copy, Debug)]
pub struct Journal {
    pub radius: f64,
    pub clearance: f64,
    pub eccentricity_ratio: f64,
}

/// A validated film case in SI units.
pub struct FilmCase {
    pub grid: Grid,
    pub gap: Vec<f64>,
    pub viscosity: f64,
    pub speed: f64,
    pub squeeze: f64,
    pub boundary_pressure: f64,
    pub cavitation_pressure: f64,
    pub supply: Option<f64>,
    pub options: SolverOptions,
    pub model: Box<dyn FilmModel>,
    pub journal: Option<Journal>,
}

/// A real key's value as the file wrote it, in the key's unit (for the
/// checks against another key's value, which messages give in that unit).
fn as_written(v: &Values, path: &str) -> Option<f64> {
    match v.given().get(path)? {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

impl FilmCase {
    /// Reads and validates a film file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let values = keys::read_documented(KEYS, DOC, path, &[])?;
        Self::from_values(&values)
    }

    /// Builds the case from a file read against [`KEYS`].
    pub fn from_values(v: &Values) -> Result<Self> {
        let path = v.file.as_path();
        let ck = Checker { file: path };
        let (periodic_x, periodic_y) = (v.bool("grid.periodic_x"), v.bool("grid.periodic_y"));
        let (length, width) = (v.real("grid.length_mm"), v.real("grid.width_mm"));
        let (nx, ny) = (v.int("grid.nx") as usize, v.int("grid.ny") as usize);
        let nx = ck.count("grid.nx", nx, if periodic_x { 4 } else { 3 }, 20_000)?;
        let ny = if ny == 1 { 1 } else { ck.count("grid.ny", ny, if periodic_y { 4 } else { 3 }, 20_000)? };
        if ny == 1 && periodic_y {
            return Err(ck.error("grid.periodic_y", true, "an infinitely wide film (ny = 1) cannot be periodic in y"));
        }
        ck.count("grid.nx * grid.ny", nx * ny, 3, 4_000_000)?;
        let grid = Grid::with_periodicity(nx, ny, length, width, periodic_x, periodic_y)
            .map_err(|e| ck.error("grid", format_args!("{nx} x {ny}"), e))?;
        let (gap, journal) = build_gap(&ck, v, &grid)?;
        // (Up to the rounding of um to m: a gap given as 0.001 um is the floor.)
        if let Some(k) = gap.iter().position(|&h| h < GAP_FLOOR_M * (1.0 - 1e-12)) {
            // A file's values were checked one by one; this is a formula's.
            let (i, j) = (k % grid.nx, k / grid.nx);
            let kind = v.text_opt("gap.kind").unwrap_or("file");
            anyhow::bail!(
                "{}: `gap.kind` = \"{kind}\" gives a gap of {} um at node ({}, {}) (x = {} mm), below the film's \
                 floor of {GAP_FLOOR_UM} um (1 nm; {GAP_FLOOR_WHY}); raise its gap keys",
                path.display(),
                gap[k] / UM,
                i + 1,
                j + 1,
                grid.x(i) / MM
            );
        }
        let viscosity = v.real("oil.viscosity_pa_s");
        let speed = v.real("motion.speed_m_s");
        let squeeze = v.real("motion.squeeze_m_s");
        let boundary_pressure = v.real("pressure.boundary_pa");
        let cavitation_pressure = v.real("pressure.cavitation_pa");
        let cavitation = super::cavitation(v.text("solver.cavitation")).expect("the registry's choices are the names");
        if cavitation == Cavitation::Jfo
            && grid.periodic_x
            && grid.has_edges()
            && boundary_pressure <= cavitation_pressure
        {
            return Err(ck.error(
                "pressure.boundary_pa",
                boundary_pressure,
                format_args!(
                    "a jfo film periodic in x takes oil only through its side edges: boundary_pa must exceed \
                     cavitation_pa = {cavitation_pressure}; or use solver.cavitation = \"reynolds\""
                ),
            ));
        }
        if cavitation_pressure > boundary_pressure && matches!(cavitation, Cavitation::Reynolds | Cavitation::Jfo) {
            return Err(ck.error(
                "pressure.cavitation_pa",
                cavitation_pressure,
                format_args!("must not exceed pressure.boundary_pa = {boundary_pressure}"),
            ));
        }
        let options = SolverOptions {
            cavitation,
            tolerance: v.real("solver.tolerance"),
            max_iterations: v.int("solver.max_iterations") as usize,
            ..Default::default()
        };
        let supply = v.real_opt("supply.oil_film_um");
        if supply.is_some() && grid.periodic_x && cavitation == Cavitation::Jfo {
            return Err(ck.error(
                "supply.oil_film_um",
                as_written(v, "supply.oil_film_um").expect("given"),
                "a film periodic in x (grid.periodic_x) has no upstream edge to supply oil through",
            ));
        }
        let model = build_model(&ck, v)?;
        Ok(Self {
            grid,
            gap,
            viscosity,
            speed,
            squeeze,
            boundary_pressure,
            cavitation_pressure,
            supply,
            options,
            model,
            journal,
        })
    }

    /// The solver problem for this case.
    pub fn problem(&self) -> FilmProblem<'_> {
        FilmProblem {
            gap: &self.gap,
            viscosity: NodeField::Uniform(self.viscosity),
            speed: self.speed,
            storage: Storage::Squeeze(NodeField::Uniform(self.squeeze)),
            boundary_pressure: self.boundary_pressure,
            cavitation_pressure: self.cavitation_pressure,
            supply: self.supply,
            model: self.model.as_ref(),
        }
    }
}

fn build_model(ck: &Checker<'_>, v: &Values) -> Result<Box<dyn FilmModel>> {
    let rough = match v.real_opt("roughness.sigma_um") {
        Some(sigma) => {
            let why = "[roughness] needs it with sigma_um";
            let gamma = ck.required("roughness.gamma", v.real_opt("roughness.gamma"), why)?;
            let vr = v.real("roughness.moving_variance_ratio");
            Some(
                PatirCheng::new(sigma, gamma, vr)
                    .map_err(|e| ck.error("roughness", format_args!("sigma {sigma} m, gamma {gamma}"), e))?,
            )
        }
        None => None,
    };
    let Some(profile) = v.text_opt("waviness.profile") else {
        return Ok(match rough {
            Some(r) => Box::new(r),
            None => Box::new(Smooth::default()),
        });
    };
    let profile = match profile {
        "sawtooth" => WaveProfile::Sawtooth,
        _ => WaveProfile::Sinusoid,
    };
    let amplitude =
        ck.required("waviness.amplitude_um", v.real_opt("waviness.amplitude_um"), "[waviness] needs it with profile")?;
    let written = as_written(v, "waviness.amplitude_um").expect("given");
    Ok(match rough {
        Some(r) => Box::new(
            WavyFilmModel::rough(profile, amplitude, r).map_err(|e| ck.error("waviness.amplitude_um", written, e))?,
        ),
        None => Box::new(
            WavyFilmModel::new(profile, amplitude, Smooth::default())
                .map_err(|e| ck.error("waviness.amplitude_um", written, e))?,
        ),
    })
}

/// Builds the nodal gap (m) from the `[gap]` keys.
fn build_gap(ck: &Checker<'_>, v: &Values, grid: &Grid) -> Result<(Vec<f64>, Option<Journal>)> {
    let kind = match (v.text_opt("gap.kind"), v.path_opt("gap.file")) {
        (Some(k), _) => k,
        (None, Some(_)) => "file",
        (None, None) => {
            return Err(ck
                .missing("gap.kind", "give gap.kind (file, uniform, incline, parabolic, journal, pocket) or gap.file"))
        }
    };
    let need = |key: &str| {
        let path = format!("gap.{key}");
        let given = v.real_opt(&path).or_else(|| v.path_opt(&path).map(|_| 0.0));
        ck.required(&path, given, format_args!("gap.kind = \"{kind}\" needs it"))
    };
    let (_, takes) = GAP_KINDS.iter().find(|(k, _)| *k == kind).expect("the registry's choices are the kinds");
    for key in *takes {
        need(key)?;
    }
    let (nx, ny) = (grid.nx, grid.ny);
    let mut gap = vec![0.0; nx * ny];
    let mut journal = None;
    let fill = |gap: &mut Vec<f64>, f: &dyn Fn(f64) -> f64| {
        for j in 0..ny {
            for i in 0..nx {
                gap[grid.index(i, j)] = f(grid.x(i));
            }
        }
    };
    let real = |key: &str| v.real(&format!("gap.{key}"));
    // A position along the film, at most its length (in mm, as written).
    let along = |key: &str, lo: f64| -> Result<f64> {
        let path = format!("gap.{key}");
        Ok(ck.range(&path, as_written(v, &path).expect("required above"), lo, grid.length / MM)? * MM)
    };
    match kind {
        "file" => {
            let file = v.path_opt("gap.file").expect("required above");
            gap = read_gap_csv(file, nx, ny).with_context(|| format!("{}: `gap.file`", ck.file.display()))?;
        }
        "uniform" => {
            let h = real("h_um");
            fill(&mut gap, &|_| h);
        }
        "incline" => {
            let (h1, h2) = (real("h_inlet_um"), real("h_outlet_um"));
            let l = grid.length;
            fill(&mut gap, &|x| h1 + (h2 - h1) * x / l);
        }
        "parabolic" => {
            let (h0, r) = (real("h_min_um"), real("radius_mm"));
            let xc = along("x_min_mm", 0.0)?;
            fill(&mut gap, &|x| h0 + (x - xc) * (x - xc) / (2.0 * r));
        }
        "journal" => {
            if !grid.periodic_x {
                return Err(ck.error(
                    "grid.periodic_x",
                    false,
                    "gap.kind = \"journal\" needs grid.periodic_x = true (x runs round the circumference)",
                ));
            }
            let (c, eps) = (real("clearance_um"), real("eccentricity_ratio"));
            let radius = grid.length / (2.0 * std::f64::consts::PI);
            fill(&mut gap, &|x| c * (1.0 + eps * (x / radius).cos()));
            journal = Some(Journal { radius, clearance: c, eccentricity_ratio: eps });
        }
        "pocket" => {
            let (h, hp) = (real("h_um"), real("pocket_h_um"));
            let a = along("pocket_start_mm", 0.0)?;
            let b = along("pocket_end_mm", a / MM)?;
            // A node takes the pocket depth when it lies inside the pocket; a
            // node exactly on a pocket edge takes the mean of the two depths,
            // so the step sits on the node and is resolved symmetrically.
            let tol = 1e-9 * grid.length;
            fill(&mut gap, &|x| {
                if (x - a).abs() <= tol || (x - b).abs() <= tol {
                    0.5 * (h + hp)
                } else if x > a && x < b {
                    hp
                } else {
                    h
                }
            });
        }
        _ => unreachable!("the registry's choices are the kinds"),
    }
    Ok((gap, journal))
}

/// Reads `ny` rows of `nx` gap values in micrometres.
fn read_gap_csv(path: &Path, nx: usize, ny: usize) -> Result<Vec<f64>> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let mut out = Vec::with_capacity(nx * ny);
    let mut rows = 0;
    for (r, rec) in rdr.records().enumerate() {
        let rec = rec.with_context(|| format!("{}: row {}", path.display(), r + 1))?;
        if rec.len() != nx {
            anyhow::bail!("{}: row {} has {} values, grid.nx = {nx}", path.display(), r + 1, rec.len());
        }
        for (c, v) in rec.iter().enumerate() {
            let h: f64 = v.parse().map_err(|_| {
                anyhow::anyhow!("{}: row {}, column {}: `{v}` is not a number", path.display(), r + 1, c + 1)
            })?;
            if !h.is_finite() {
                anyhow::bail!("{}: row {}, column {}: gap `{v}` is not finite", path.display(), r + 1, c + 1);
            }
            if !(h >= GAP_FLOOR_UM) {
                anyhow::bail!(
                    "{}: row {}, column {}: gap {h} um is below the film's floor of {GAP_FLOOR_UM} um (1 nm; \
                     {GAP_FLOOR_WHY})",
                    path.display(),
                    r + 1,
                    c + 1
                );
            }
            out.push(h * UM);
        }
        rows += 1;
    }
    if rows != ny {
        anyhow::bail!("{}: {rows} rows, grid.ny = {ny}", path.display());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The floor a film file is held to is the one the smooth model applies.
    #[test]
    fn gap_floor_is_the_smooth_models() {
        assert_eq!(GAP_FLOOR_M, pfric_reynolds::Smooth::default().min_gap);
        assert!((GAP_FLOOR_UM * UM - GAP_FLOOR_M).abs() < 1e-24);
    }

    /// docs/film-file.md is exactly what the registry generates.
    #[test]
    fn film_file_reference_is_up_to_date() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/film-file.md");
        let on_disk = std::fs::read_to_string(path).expect("docs/film-file.md exists");
        assert!(
            on_disk == reference(),
            "docs/film-file.md is stale: regenerate it with `pfric film-reference > docs/film-file.md`"
        );
    }

    /// The registry's defaults are the solver's, its choices the names the
    /// builder reads, and every gap kind's keys are registry keys that apply
    /// to that kind.
    #[test]
    fn registry_agrees_with_the_builder() {
        let solver = SolverOptions::default();
        let spec = |p: &str| keys::spec(KEYS, p).unwrap_or_else(|| panic!("{p} is a key"));
        assert!(matches!(spec("solver.tolerance").default, D::Real(t) if t == solver.tolerance));
        assert!(matches!(spec("solver.max_iterations").default, D::Int(m) if m as usize == solver.max_iterations));
        assert!(matches!(spec("solver.cavitation").default, D::Text(c) if c == solver.cavitation.name()));
        for name in CAVITATION_NAMES {
            assert!(super::super::cavitation(name).is_some(), "{name}");
        }
        assert_eq!(CAVITATION_NAMES.len(), super::super::CAVITATION_MODELS.len());
        assert_eq!(GAP_KINDS.iter().map(|(k, _)| *k).collect::<Vec<_>>(), GAP_KIND_NAMES);
        for (kind, takes) in GAP_KINDS {
            for key in *takes {
                let s = spec(&format!("gap.{key}"));
                let applies = match s.applies {
                    Applies::When("gap.kind", kinds) => kinds.contains(kind),
                    Applies::Unless("gap.kind", kinds) => !kinds.contains(kind),
                    _ => false,
                };
                assert!(applies, "gap.{key} must apply to kind {kind}");
            }
        }
    }
}
