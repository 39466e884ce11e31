//! `pfric film FILE.toml [--json] [--field OUT.csv]`: one steady film solve.
//!
//! The film file is read in engineering units (the unit is in each key's
//! name) and converted to SI once, here; see `docs/film-file.md`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use pfric_reynolds::flow_factors::PatirCheng;
use pfric_reynolds::waviness::{WaveProfile, Waviness};
use pfric_reynolds::{
    Cavitation, FilmModel, FilmProblem, FilmSolver, FilmSummary, Grid, NodeField, Smooth, SolverOptions, Storage,
};

use crate::input::{read_toml, Checker};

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

/// Arguments of `pfric film`.
#[derive(clap::Args, Debug)]
pub struct FilmArgs {
    /// Film problem file (TOML).
    pub file: PathBuf,
    /// Print one JSON object with the results on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write the node fields (x_m,y_m,h_m,p_pa,theta) to this CSV file.
    #[arg(long, value_name = "OUT.csv")]
    pub field: Option<PathBuf>,
}

/// The film file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmFile {
    pub grid: GridSection,
    pub gap: GapSection,
    #[serde(default)]
    pub motion: MotionSection,
    pub oil: OilSection,
    #[serde(default)]
    pub pressure: PressureSection,
    #[serde(default)]
    pub solver: SolverSection,
    pub roughness: Option<RoughnessSection>,
    pub waviness: Option<WavinessSection>,
    pub supply: Option<SupplySection>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSection {
    pub length_mm: f64,
    pub width_mm: f64,
    pub nx: usize,
    pub ny: usize,
    #[serde(default)]
    pub periodic_x: bool,
    #[serde(default)]
    pub periodic_y: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GapSection {
    /// `file`, `uniform`, `incline`, `parabolic`, `journal`, `pocket`.
    pub kind: Option<String>,
    pub file: Option<String>,
    pub h_um: Option<f64>,
    pub h_inlet_um: Option<f64>,
    pub h_outlet_um: Option<f64>,
    pub h_min_um: Option<f64>,
    pub radius_mm: Option<f64>,
    pub x_min_mm: Option<f64>,
    pub clearance_um: Option<f64>,
    pub eccentricity_ratio: Option<f64>,
    pub pocket_h_um: Option<f64>,
    pub pocket_start_mm: Option<f64>,
    pub pocket_end_mm: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSection {
    #[serde(default)]
    pub speed_m_s: f64,
    #[serde(default)]
    pub squeeze_m_s: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OilSection {
    pub viscosity_pa_s: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureSection {
    #[serde(default)]
    pub boundary_pa: f64,
    #[serde(default)]
    pub cavitation_pa: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    pub cavitation: Option<String>,
    pub tolerance: Option<f64>,
    pub max_iterations: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoughnessSection {
    pub sigma_um: f64,
    pub gamma: f64,
    pub moving_variance_ratio: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WavinessSection {
    pub profile: String,
    pub amplitude_um: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupplySection {
    pub oil_film_um: f64,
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

impl FilmCase {
    /// Reads and validates a film file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let raw: FilmFile = read_toml(path)?;
        Self::from_raw(raw, path)
    }

    fn from_raw(raw: FilmFile, path: &Path) -> Result<Self> {
        let ck = Checker { file: path };
        let g = &raw.grid;
        let length = ck.positive("grid.length_mm", g.length_mm, 1e5)? * MM;
        let width = ck.positive("grid.width_mm", g.width_mm, 1e5)? * MM;
        let nx = ck.count("grid.nx", g.nx, if g.periodic_x { 4 } else { 3 }, 20_000)?;
        let ny = if g.ny == 1 { 1 } else { ck.count("grid.ny", g.ny, if g.periodic_y { 4 } else { 3 }, 20_000)? };
        if g.ny == 1 && g.periodic_y {
            return Err(ck.error("grid.periodic_y", true, "an infinitely wide film (ny = 1) cannot be periodic in y"));
        }
        ck.count("grid.nx * grid.ny", nx * ny, 3, 4_000_000)?;
        let grid = Grid::with_periodicity(nx, ny, length, width, g.periodic_x, g.periodic_y)
            .map_err(|e| ck.error("grid", format_args!("{nx} x {ny}"), e))?;
        let (gap, journal) = build_gap(&ck, &raw.gap, &grid)?;
        // (Up to the rounding of um to m: a gap given as 0.001 um is the floor.)
        if let Some(k) = gap.iter().position(|&h| h < GAP_FLOOR_M * (1.0 - 1e-12)) {
            // A file's values were checked one by one; this is a formula's.
            let (i, j) = (k % grid.nx, k / grid.nx);
            let kind = raw.gap.kind.as_deref().unwrap_or("file");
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
        let viscosity = ck.positive("oil.viscosity_pa_s", raw.oil.viscosity_pa_s, 1e4)?;
        let speed = ck.range("motion.speed_m_s", raw.motion.speed_m_s, -1e3, 1e3)?;
        let squeeze = ck.range("motion.squeeze_m_s", raw.motion.squeeze_m_s, -1e3, 1e3)?;
        let boundary_pressure = ck.range("pressure.boundary_pa", raw.pressure.boundary_pa, -1e9, 1e10)?;
        let cavitation_pressure = ck.range("pressure.cavitation_pa", raw.pressure.cavitation_pa, -1e9, 1e10)?;
        let cavitation = match raw.solver.cavitation.as_deref().unwrap_or("jfo") {
            "none" => Cavitation::None,
            "half-sommerfeld" => Cavitation::HalfSommerfeld,
            "reynolds" => Cavitation::Reynolds,
            "jfo" => Cavitation::Jfo,
            other => {
                return Err(ck.error(
                    "solver.cavitation",
                    format_args!("\"{other}\""),
                    "one of none, half-sommerfeld, reynolds, jfo",
                ))
            }
        };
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
        let mut options = SolverOptions { cavitation, ..Default::default() };
        if let Some(t) = raw.solver.tolerance {
            options.tolerance = ck.range("solver.tolerance", t, 1e-15, 1e-2)?;
        }
        if let Some(m) = raw.solver.max_iterations {
            options.max_iterations = ck.count("solver.max_iterations", m, 1, 10_000)?;
        }
        let supply = match &raw.supply {
            Some(s) => {
                let h = ck.range("supply.oil_film_um", s.oil_film_um, 0.0, 1e5)? * UM;
                if grid.periodic_x && cavitation == Cavitation::Jfo {
                    return Err(ck.error(
                        "supply.oil_film_um",
                        s.oil_film_um,
                        "a film periodic in x (grid.periodic_x) has no upstream edge to supply oil through",
                    ));
                }
                Some(h)
            }
            None => None,
        };
        let model = build_model(&ck, raw.roughness.as_ref(), raw.waviness.as_ref())?;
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

fn build_model(
    ck: &Checker<'_>,
    roughness: Option<&RoughnessSection>,
    waviness: Option<&WavinessSection>,
) -> Result<Box<dyn FilmModel>> {
    let rough = match roughness {
        Some(r) => {
            let sigma = ck.positive("roughness.sigma_um", r.sigma_um, 1e3)? * UM;
            let gamma = ck.range("roughness.gamma", r.gamma, 1.0 / 9.0, 9.0)?;
            let vr = ck.range("roughness.moving_variance_ratio", r.moving_variance_ratio.unwrap_or(0.5), 0.0, 1.0)?;
            Some(
                PatirCheng::new(sigma, gamma, vr)
                    .map_err(|e| ck.error("roughness", format_args!("sigma {sigma} m, gamma {gamma}"), e))?,
            )
        }
        None => None,
    };
    let Some(w) = waviness else {
        return Ok(match rough {
            Some(r) => Box::new(r),
            None => Box::new(Smooth::default()),
        });
    };
    let profile = match w.profile.as_str() {
        "sawtooth" => WaveProfile::Sawtooth,
        "sinusoid" => WaveProfile::Sinusoid,
        other => return Err(ck.error("waviness.profile", format_args!("\"{other}\""), "one of sawtooth, sinusoid")),
    };
    let amplitude = ck.range("waviness.amplitude_um", w.amplitude_um, 0.0, 1e4)? * UM;
    Ok(match rough {
        Some(r) => Box::new(
            Waviness::rough(profile, amplitude, r).map_err(|e| ck.error("waviness.amplitude_um", w.amplitude_um, e))?,
        ),
        None => Box::new(
            Waviness::new(profile, amplitude, Smooth::default())
                .map_err(|e| ck.error("waviness.amplitude_um", w.amplitude_um, e))?,
        ),
    })
}

/// Builds the nodal gap (m) from the `[gap]` section.
fn build_gap(ck: &Checker<'_>, s: &GapSection, grid: &Grid) -> Result<(Vec<f64>, Option<Journal>)> {
    let kind = match (&s.kind, &s.file) {
        (Some(k), _) => k.as_str(),
        (None, Some(_)) => "file",
        (None, None) => {
            return Err(ck
                .missing("gap.kind", "give gap.kind (file, uniform, incline, parabolic, journal, pocket) or gap.file"))
        }
    };
    let all: [(&str, bool); 12] = [
        ("file", s.file.is_some()),
        ("h_um", s.h_um.is_some()),
        ("h_inlet_um", s.h_inlet_um.is_some()),
        ("h_outlet_um", s.h_outlet_um.is_some()),
        ("h_min_um", s.h_min_um.is_some()),
        ("radius_mm", s.radius_mm.is_some()),
        ("x_min_mm", s.x_min_mm.is_some()),
        ("clearance_um", s.clearance_um.is_some()),
        ("eccentricity_ratio", s.eccentricity_ratio.is_some()),
        ("pocket_h_um", s.pocket_h_um.is_some()),
        ("pocket_start_mm", s.pocket_start_mm.is_some()),
        ("pocket_end_mm", s.pocket_end_mm.is_some()),
    ];
    let allowed: &[&str] = match kind {
        "file" => &["file"],
        "uniform" => &["h_um"],
        "incline" => &["h_inlet_um", "h_outlet_um"],
        "parabolic" => &["h_min_um", "radius_mm", "x_min_mm"],
        "journal" => &["clearance_um", "eccentricity_ratio"],
        "pocket" => &["h_um", "pocket_h_um", "pocket_start_mm", "pocket_end_mm"],
        other => {
            return Err(ck.error(
                "gap.kind",
                format_args!("\"{other}\""),
                "one of file, uniform, incline, parabolic, journal, pocket",
            ))
        }
    };
    for (key, given) in all {
        if given && !allowed.contains(&key) {
            return Err(ck.error(
                &format!("gap.{key}"),
                "(given)",
                format_args!("gap.kind = \"{kind}\" takes only {}", allowed.join(", ")),
            ));
        }
    }
    let need = |key: &str, v: Option<f64>| {
        ck.required(&format!("gap.{key}"), v, format_args!("gap.kind = \"{kind}\" needs it"))
    };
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
    match kind {
        "file" => {
            let file = ck.relative_path(s.file.as_deref().expect("kind file implies gap.file or error above"));
            gap = read_gap_csv(&file, nx, ny).with_context(|| format!("{}: `gap.file`", ck.file.display()))?;
        }
        "uniform" => {
            let h = ck.positive("gap.h_um", need("h_um", s.h_um)?, 1e6)? * UM;
            fill(&mut gap, &|_| h);
        }
        "incline" => {
            let h1 = ck.positive("gap.h_inlet_um", need("h_inlet_um", s.h_inlet_um)?, 1e6)? * UM;
            let h2 = ck.positive("gap.h_outlet_um", need("h_outlet_um", s.h_outlet_um)?, 1e6)? * UM;
            let l = grid.length;
            fill(&mut gap, &|x| h1 + (h2 - h1) * x / l);
        }
        "parabolic" => {
            let h0 = ck.positive("gap.h_min_um", need("h_min_um", s.h_min_um)?, 1e6)? * UM;
            let r = ck.positive("gap.radius_mm", need("radius_mm", s.radius_mm)?, 1e6)? * MM;
            let xc = ck.range("gap.x_min_mm", need("x_min_mm", s.x_min_mm)?, 0.0, grid.length / MM)? * MM;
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
            let c = ck.positive("gap.clearance_um", need("clearance_um", s.clearance_um)?, 1e6)? * UM;
            let eps =
                ck.range("gap.eccentricity_ratio", need("eccentricity_ratio", s.eccentricity_ratio)?, 0.0, 0.99)?;
            let radius = grid.length / (2.0 * std::f64::consts::PI);
            fill(&mut gap, &|x| c * (1.0 + eps * (x / radius).cos()));
            journal = Some(Journal { radius, clearance: c, eccentricity_ratio: eps });
        }
        "pocket" => {
            let h = ck.positive("gap.h_um", need("h_um", s.h_um)?, 1e6)? * UM;
            let hp = ck.positive("gap.pocket_h_um", need("pocket_h_um", s.pocket_h_um)?, 1e6)? * UM;
            let a =
                ck.range("gap.pocket_start_mm", need("pocket_start_mm", s.pocket_start_mm)?, 0.0, grid.length / MM)?
                    * MM;
            let b =
                ck.range("gap.pocket_end_mm", need("pocket_end_mm", s.pocket_end_mm)?, a / MM, grid.length / MM)? * MM;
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
        _ => unreachable!("kinds checked above"),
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

/// The JSON result of `pfric film --json`.
#[derive(Debug, Serialize, Deserialize)]
pub struct FilmReport {
    pub cavitation: String,
    pub nx: usize,
    pub ny: usize,
    pub unknowns: usize,
    pub load_n: f64,
    pub centre_of_pressure_x_m: f64,
    pub centre_of_pressure_y_m: f64,
    pub p_max_pa: f64,
    pub x_p_max_m: f64,
    pub y_p_max_m: f64,
    /// Axial force on the moving surface (its traction), N.
    pub friction_moving_n: f64,
    /// The whole axial force on the stationary surface (wall shear, groove
    /// flanks and slope pressure), N; by momentum balance `-friction_moving_n`.
    pub friction_stationary_n: f64,
    /// The wall shear alone on the stationary surface, N.
    pub wall_shear_stationary_n: f64,
    /// `(friction_stationary_n + friction_moving_n) / |friction_moving_n|`.
    pub momentum_balance: f64,
    /// Power the moving surface puts into the film, W.
    pub friction_power_w: f64,
    /// Power the squeeze puts into the film, W.
    pub squeeze_power_w: f64,
    /// Viscous dissipation by quadrature of the velocity profile, W.
    pub dissipation_w: f64,
    /// `(friction_power_w + squeeze_power_w - dissipation_w) / dissipation_w`.
    pub energy_balance: f64,
    /// Oil entering through the edges, m^3/s.
    pub flow_in_m3_s: f64,
    /// Oil leaving through the edges, m^3/s.
    pub flow_out_m3_s: f64,
    /// `(flow_in - flow_out - storage_rate)` over the largest of the flows,
    /// the storage rate and `U h_min W / 2`.
    pub mass_balance: f64,
    pub flow_out_x_start_m3_s: f64,
    pub flow_out_x_end_m3_s: f64,
    pub flow_out_y_start_m3_s: f64,
    pub flow_out_y_end_m3_s: f64,
    pub storage_rate_m3_s: f64,
    pub wetted_area_m2: f64,
    pub wetted_fraction: f64,
    pub cavitated_fraction: f64,
    pub min_gap_m: f64,
    pub newton_iterations: usize,
    pub factorizations: usize,
    pub symbolic_factorizations: usize,
    pub solve_ms: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub journal: Option<JournalReport>,
}

/// Journal-bearing figures, for `gap.kind = "journal"`.
#[derive(Debug, Serialize, Deserialize)]
pub struct JournalReport {
    /// Eccentricity ratio e / c of the case.
    pub eccentricity_ratio: f64,
    /// Magnitude of the load the film carries, N.
    pub load_n: f64,
    /// Angle between the load line and the line of centres, degrees.
    pub attitude_deg: f64,
    /// Sommerfeld number (mu N / P)(R / c)^2, N in rev/s, P = W / (L D).
    pub sommerfeld: f64,
}

fn journal_report(solver: &FilmSolver, case: &FilmCase, j: Journal) -> JournalReport {
    // x = R phi with phi from the largest gap in the direction of sliding;
    // the line of centres points to phi = pi (smallest gap).
    let along = -solver.integrate_pressure(|x, _| (x / j.radius).cos());
    let across = solver.integrate_pressure(|x, _| (x / j.radius).sin()).abs();
    let load = along.hypot(across);
    let rev_per_s = case.speed.abs() / (2.0 * std::f64::consts::PI * j.radius);
    let unit_load = load / (case.grid.width * 2.0 * j.radius);
    JournalReport {
        eccentricity_ratio: j.eccentricity_ratio,
        load_n: load,
        attitude_deg: across.atan2(along).to_degrees(),
        sommerfeld: case.viscosity * rev_per_s / unit_load * (j.radius / j.clearance).powi(2),
    }
}

/// `imbalance / scale`, 0 when both vanish (a film with nothing to balance).
fn relative(imbalance: f64, scale: f64) -> f64 {
    if scale > 0.0 {
        imbalance / scale
    } else if imbalance == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// Solves a film case and builds its report (shared with the tests).
pub fn solve_case(case: &FilmCase) -> Result<(FilmSolver, FilmReport)> {
    let mut solver = FilmSolver::new(case.grid, case.options)?;
    let t0 = Instant::now();
    let s: FilmSummary = solver.solve_instant(&case.problem())?;
    let solve_ms = t0.elapsed().as_secs_f64() * 1e3;
    let report = FilmReport {
        cavitation: case.options.cavitation.name().to_string(),
        nx: case.grid.nx,
        ny: case.grid.ny,
        unknowns: solver.unknowns(),
        load_n: s.load,
        centre_of_pressure_x_m: s.centre_x,
        centre_of_pressure_y_m: s.centre_y,
        p_max_pa: s.p_max,
        x_p_max_m: s.x_p_max,
        y_p_max_m: s.y_p_max,
        friction_moving_n: s.friction_moving,
        friction_stationary_n: s.friction_stationary,
        wall_shear_stationary_n: s.wall_shear_stationary,
        momentum_balance: relative(s.friction_stationary + s.friction_moving, s.friction_moving.abs()),
        friction_power_w: s.friction_power,
        squeeze_power_w: s.squeeze_power,
        dissipation_w: s.dissipation,
        energy_balance: relative(s.friction_power + s.squeeze_power - s.dissipation, s.dissipation),
        flow_in_m3_s: s.flows.total_in,
        flow_out_m3_s: s.flows.total_out,
        mass_balance: relative(
            s.flows.total_in - s.flows.total_out - s.storage_rate,
            // Round-off of an empty film is measured against what the
            // sliding could carry through it.
            s.flows
                .total_in
                .max(s.flows.total_out)
                .max(s.storage_rate.abs())
                .max(0.5 * case.speed.abs() * s.min_gap.max(0.0) * case.grid.width),
        ),
        flow_out_x_start_m3_s: s.flows.x_start,
        flow_out_x_end_m3_s: s.flows.x_end,
        flow_out_y_start_m3_s: s.flows.y_start,
        flow_out_y_end_m3_s: s.flows.y_end,
        storage_rate_m3_s: s.storage_rate,
        wetted_area_m2: s.wetted_area,
        wetted_fraction: s.wetted_fraction,
        cavitated_fraction: s.cavitated_fraction,
        min_gap_m: s.min_gap,
        newton_iterations: s.stats.newton_iterations,
        factorizations: s.stats.numeric_factorizations,
        symbolic_factorizations: s.stats.symbolic_factorizations,
        solve_ms,
        journal: case.journal.map(|j| journal_report(&solver, case, j)),
    };
    Ok((solver, report))
}

/// Runs `pfric film`.
pub fn run(args: &FilmArgs, out: &mut dyn Write) -> Result<()> {
    let case = FilmCase::from_file(&args.file)?;
    let (solver, report) = solve_case(&case).with_context(|| format!("solving {}", args.file.display()))?;
    if let Some(path) = &args.field {
        write_field(path, &solver).with_context(|| format!("writing {}", path.display()))?;
    }
    if args.json {
        serde_json::to_writer(&mut *out, &report)?;
        writeln!(out)?;
    } else {
        print_summary(out, &args.file, &report)?;
    }
    Ok(())
}

fn write_field(path: &Path, solver: &FilmSolver) -> Result<()> {
    let g = solver.grid();
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(["x_m", "y_m", "h_m", "p_pa", "theta"])?;
    let (p, th, h) = (solver.pressure(), solver.film_fraction(), solver.gap());
    for j in 0..g.ny {
        for i in 0..g.nx {
            let k = g.index(i, j);
            w.write_record(&[
                format!("{:e}", g.x(i)),
                format!("{:e}", g.y(j)),
                format!("{:e}", h[k]),
                format!("{:e}", p[k]),
                format!("{}", th[k]),
            ])?;
        }
    }
    w.flush()?;
    Ok(())
}

fn print_summary(out: &mut dyn Write, file: &Path, r: &FilmReport) -> Result<()> {
    writeln!(
        out,
        "film {}  ({} x {} nodes, {} unknowns, cavitation {})",
        file.display(),
        r.nx,
        r.ny,
        r.unknowns,
        r.cavitation
    )?;
    writeln!(
        out,
        "  load                 {:>12.4e} N   (centre of pressure x = {:.4} mm)",
        r.load_n,
        r.centre_of_pressure_x_m * 1e3
    )?;
    writeln!(
        out,
        "  peak pressure        {:>12.4e} Pa  at x = {:.4} mm, y = {:.4} mm",
        r.p_max_pa,
        r.x_p_max_m * 1e3,
        r.y_p_max_m * 1e3
    )?;
    writeln!(out, "  friction, moving     {:>12.4e} N", r.friction_moving_n)?;
    writeln!(
        out,
        "  friction, stationary {:>12.4e} N   (wall shear {:.4e} N; momentum balance {:.1e})",
        r.friction_stationary_n, r.wall_shear_stationary_n, r.momentum_balance
    )?;
    writeln!(
        out,
        "  power in, friction   {:>12.4e} W   squeeze {:.4e} W; dissipation {:.4e} W (energy balance {:.1e})",
        r.friction_power_w, r.squeeze_power_w, r.dissipation_w, r.energy_balance
    )?;
    writeln!(out, "  minimum gap          {:>12.4} um", r.min_gap_m * 1e6)?;
    writeln!(
        out,
        "  wetted / cavitated   {:>11.1} % / {:.1} %",
        r.wetted_fraction * 100.0,
        r.cavitated_fraction * 100.0
    )?;
    writeln!(out, "  flow out x=0 / x=L   {:>12.4e} / {:.4e} m^3/s", r.flow_out_x_start_m3_s, r.flow_out_x_end_m3_s)?;
    writeln!(
        out,
        "  flow in / out        {:>12.4e} / {:.4e} m^3/s, storage {:.4e} m^3/s (mass balance {:.1e})",
        r.flow_in_m3_s, r.flow_out_m3_s, r.storage_rate_m3_s, r.mass_balance
    )?;
    if let Some(j) = &r.journal {
        writeln!(
            out,
            "  journal: load {:.4e} N, attitude {:.2} deg, Sommerfeld number {:.4}",
            j.load_n, j.attitude_deg, j.sommerfeld
        )?;
    }
    writeln!(
        out,
        "  solver: {} Newton iterations, {} numeric + {} symbolic factorisations, {:.3} ms",
        r.newton_iterations, r.factorizations, r.symbolic_factorizations, r.solve_ms
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    /// The floor a film file is held to is the one the smooth model applies.
    #[test]
    fn gap_floor_is_the_smooth_models() {
        assert_eq!(super::GAP_FLOOR_M, pfric_reynolds::Smooth::default().min_gap);
        assert!((super::GAP_FLOOR_UM * super::UM - super::GAP_FLOOR_M).abs() < 1e-24);
    }
}
