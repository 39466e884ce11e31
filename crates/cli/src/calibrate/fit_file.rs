//! FIT.toml, the calibration file: one registry of its keys (in the form of
//! the case-key registry, [`crate::case::keys`]) drives the parsing, the messages
//! (file, key, accepted range) and the generated key section of
//! docs/calibrate.md. Reading validates everything once into a [`Fit`]:
//! every parameter key and every `set` table through the case-key registry,
//! every figure name against summary.json's, every trace file's rows.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};

use crate::case::engine::KEYS as CASE_KEYS;
use crate::case::keys::{self, Applies, Default, KeySpec, Kind};

/// The derived figure `contact_share`: contact friction work over total
/// friction work of the cycle (summary.json's `friction_work_contact_j` /
/// `friction_work_j`), the figure of the thesis's Fig. 4.8.
pub const CONTACT_SHARE: &str = "contact_share";

/// The quantities a measured trace can hold, as cycle.csv gives them
/// summed (or, for the gap, the smaller) over both skirt sides.
pub const TRACE_QUANTITIES: &[&str] = &["friction_force_n", "friction_power_w", "min_gap_um"];

const BIG: f64 = 1e12;

/// `[fit]`: the run as a whole.
pub static FIT_KEYS: &[KeySpec] = &[
    KeySpec {
        path: "fit.base",
        kind: Kind::Path,
        unit: "-",
        default: Default::Required,
        doc: "The case file every run starts from (relative to FIT.toml).",
        applies: Applies::Always,
    },
    KeySpec {
        path: "fit.optimiser",
        kind: Kind::Choice(&["nelder-mead", "particle-swarm"]),
        unit: "-",
        default: Default::Text("nelder-mead"),
        doc: "argmin's Nelder-Mead simplex (one point at a time; the runs of a point in parallel) or particle \
              swarm (a swarm's points in parallel). docs/calibrate.md compares them on the worked example.",
        applies: Applies::Always,
    },
    KeySpec {
        path: "fit.max_iterations",
        kind: Kind::Int { min: 1, max: 10000 },
        unit: "-",
        default: Default::Int(40),
        doc: "Iterations of the optimiser (Nelder-Mead: 1 to n+2 points each; particle swarm: one swarm each).",
        applies: Applies::Always,
    },
    KeySpec {
        path: "fit.tolerance",
        kind: Kind::Real { min: 0.0, max: BIG, to_si: 1.0 },
        unit: "-",
        default: Default::Real(1e-3),
        doc: "Nelder-Mead stops when the standard deviation of the objective over the simplex falls below this \
              (objective: the sum of squared residuals, each in standard deviations of its target).",
        applies: Applies::Always,
    }
    .when("fit.optimiser", &["nelder-mead"]),
    KeySpec {
        path: "fit.initial_step_pct",
        kind: Kind::Real { min: 0.1, max: 50.0, to_si: 1.0 },
        unit: "%",
        default: Default::Real(15.0),
        doc: "Size of Nelder-Mead's first simplex, percent of each parameter's bounds (in its scaling).",
        applies: Applies::Always,
    }
    .when("fit.optimiser", &["nelder-mead"]),
    KeySpec {
        path: "fit.particles",
        kind: Kind::Int { min: 2, max: 500 },
        unit: "-",
        default: Default::Int(8),
        doc: "Particles of the swarm.",
        applies: Applies::Always,
    }
    .when("fit.optimiser", &["particle-swarm"]),
    KeySpec {
        path: "fit.seed",
        kind: Kind::Int { min: 0, max: 4_294_967_295 },
        unit: "-",
        default: Default::Int(1),
        doc: "Seed of the swarm's random numbers: the same seed gives the same path, so `--resume` replays it.",
        applies: Applies::Always,
    }
    .when("fit.optimiser", &["particle-swarm"]),
    KeySpec {
        path: "fit.jacobian_step_pct",
        kind: Kind::Real { min: 0.01, max: 25.0, to_si: 1.0 },
        unit: "%",
        default: Default::Real(2.0),
        doc: "Step of the central differences of the residuals at the optimum, percent of each parameter's \
              bounds (in its scaling); large enough to rise above the cycle solver's tolerances.",
        applies: Applies::Always,
    },
];

/// `[[parameter]]`: one fitted case key each.
pub static PARAMETER_KEYS: &[KeySpec] = &[
    KeySpec {
        path: "parameter.key",
        kind: Kind::Text,
        unit: "-",
        default: Default::Required,
        doc: "The case key fitted (docs/case-reference.md): a real-valued key, in its unit.",
        applies: Applies::Always,
    },
    KeySpec {
        path: "parameter.min",
        kind: Kind::Real { min: -BIG, max: BIG, to_si: 1.0 },
        unit: "key's",
        default: Default::Required,
        doc: "Lower bound of the search, inside the key's accepted range.",
        applies: Applies::Always,
    },
    KeySpec {
        path: "parameter.max",
        kind: Kind::Real { min: -BIG, max: BIG, to_si: 1.0 },
        unit: "key's",
        default: Default::Required,
        doc: "Upper bound of the search, above `min`, inside the key's accepted range.",
        applies: Applies::Always,
    },
    KeySpec {
        path: "parameter.start",
        kind: Kind::Real { min: -BIG, max: BIG, to_si: 1.0 },
        unit: "key's",
        default: Default::None,
        doc: "Start of the search, within the bounds (default: the base case's value, or the middle of the \
              bounds when that is outside them).",
        applies: Applies::Always,
    },
    KeySpec {
        path: "parameter.scale",
        kind: Kind::Choice(&["linear", "log"]),
        unit: "-",
        default: Default::Text("linear"),
        doc: "Search in the value or in its logarithm (for values spanning decades; needs `min` > 0).",
        applies: Applies::Always,
    },
    KeySpec {
        path: "parameter.plausible_min",
        kind: Kind::Real { min: -BIG, max: BIG, to_si: 1.0 },
        unit: "key's",
        default: Default::None,
        doc: "Lower end of the physically plausible range (reported against the fitted value; give with \
              `plausible_max` and `source`).",
        applies: Applies::Always,
    },
    KeySpec {
        path: "parameter.plausible_max",
        kind: Kind::Real { min: -BIG, max: BIG, to_si: 1.0 },
        unit: "key's",
        default: Default::None,
        doc: "Upper end of the plausible range.",
        applies: Applies::Always,
    },
    KeySpec {
        path: "parameter.source",
        kind: Kind::Text,
        unit: "-",
        default: Default::None,
        doc: "Where the plausible range comes from (a handbook, a drawing, a measurement), written into \
              calibration.json and the calibrated case.",
        applies: Applies::Always,
    },
];

/// `[[target]]`: one measurement each.
pub static TARGET_KEYS: &[KeySpec] = &[
    KeySpec {
        path: "target.name",
        kind: Kind::Text,
        unit: "-",
        default: Default::None,
        doc: "Name in the outputs (default: `target N`).",
        applies: Applies::Always,
    },
    KeySpec {
        path: "target.kind",
        kind: Kind::Choice(&["summary", "trace", "relation"]),
        unit: "-",
        default: Default::Required,
        doc: "`summary`: a figure of a run's summary.json against `value`; `trace`: a measured CSV over the \
              cycle against the run's cycle.csv; `relation`: the figure of run `above` exceeds that of run \
              `below` by at least `at_least_pct`.",
        applies: Applies::Always,
    },
    KeySpec {
        path: "target.figure",
        kind: Kind::Text,
        unit: "-",
        default: Default::None,
        doc: "A numeric figure of summary.json (`friction_work_j`, `fmep_kpa`, `min_gap_um`, ...) or \
              `contact_share` (contact over total friction work). Required.",
        applies: Applies::Always,
    }
    .when("target.kind", &["summary", "relation"]),
    KeySpec {
        path: "target.value",
        kind: Kind::Real { min: -BIG, max: BIG, to_si: 1.0 },
        unit: "figure's",
        default: Default::None,
        doc: "The measured value of the figure. Required.",
        applies: Applies::Always,
    }
    .when("target.kind", &["summary"]),
    KeySpec {
        path: "target.file",
        kind: Kind::Path,
        unit: "-",
        default: Default::None,
        doc: "CSV with a header: `ca_deg` (0 to 720, 360 firing TDC) and a column named as `quantity`; at least 3 \
              rows. Required.",
        applies: Applies::Always,
    }
    .when("target.kind", &["trace"]),
    KeySpec {
        path: "target.quantity",
        kind: Kind::Choice(TRACE_QUANTITIES),
        unit: "-",
        default: Default::Text("friction_force_n"),
        doc: "What the trace measures: the skirt's friction force or power summed over both sides, or the \
              smaller minimum gap of the two; the run's value is interpolated at the trace's angles.",
        applies: Applies::Always,
    }
    .when("target.kind", &["trace"]),
    KeySpec {
        path: "target.at_least_pct",
        kind: Kind::Real { min: -1000.0, max: 1000.0, to_si: 1.0 },
        unit: "%",
        default: Default::Real(0.0),
        doc: "How far run `above`'s figure must exceed run `below`'s, percent of `below`'s; short of it, the \
              shortfall in percent points is the residual.",
        applies: Applies::Always,
    }
    .when("target.kind", &["relation"]),
    KeySpec {
        path: "target.uncertainty",
        kind: Kind::Positive { max: BIG, to_si: 1.0 },
        unit: "target's",
        default: Default::None,
        doc: "One standard deviation of the measurement (of each trace point; of a relation, in percent points): \
              the residual is the misfit over it. Give this or `weight`.",
        applies: Applies::Always,
    },
    KeySpec {
        path: "target.weight",
        kind: Kind::Positive { max: BIG, to_si: 1.0 },
        unit: "1/target's",
        default: Default::None,
        doc: "The residual is the misfit times this (the same as `uncertainty` = 1 / `weight`): the reported \
              standard deviations are then as good as the weights.",
        applies: Applies::Always,
    },
];

/// Tables of case keys (any key of docs/case-reference.md, in its unit),
/// taken out of the file before the registry checks the rest, each then
/// read through the case-key registry.
pub static CASE_TABLES: &[(&str, &str)] = &[
    ("set", "Case keys every run sets on top of `fit.base` (a coarse film grid, a rigid skirt)."),
    ("target.set", "Case keys of this target's run, on top of `[set]` (the operating point of the measurement)."),
    ("target.above", "Relation: case keys of the run whose figure must be the larger."),
    ("target.below", "Relation: case keys of the run whose figure must be the smaller."),
];

/// How a parameter is searched.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// In its value.
    Linear,
    /// In its logarithm.
    Log,
}

/// One fitted case key.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// The case key.
    pub key: String,
    /// Unit of the key (docs/case-reference.md).
    pub unit: &'static str,
    /// Bounds, in the key's unit.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// Start, within the bounds.
    pub start: f64,
    /// Scaling of the search.
    pub scale: Scale,
    /// Plausible range and its source.
    pub plausible: Option<(f64, f64, String)>,
}

impl Parameter {
    /// The value at `u` in 0..1 of the bounds (in the parameter's scaling),
    /// rounded to 6 significant digits: the runs' inputs are short, and the
    /// same `u` always gives the same run (the run store's key).
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let x = match self.scale {
            Scale::Linear => self.min + u * (self.max - self.min),
            Scale::Log => self.min * (self.max / self.min).powf(u),
        };
        let x: f64 = format!("{x:.5e}").parse().expect("a formatted number reads back");
        x.clamp(self.min, self.max)
    }

    /// The `u` of value `x`.
    pub fn unit_of(&self, x: f64) -> f64 {
        match self.scale {
            Scale::Linear => (x - self.min) / (self.max - self.min),
            Scale::Log => (x / self.min).ln() / (self.max / self.min).ln(),
        }
    }

    /// dx/du at `x`: converts a standard deviation in `u` to the key's unit.
    pub fn dx_du(&self, x: f64) -> f64 {
        match self.scale {
            Scale::Linear => self.max - self.min,
            Scale::Log => x * (self.max / self.min).ln(),
        }
    }
}

/// Case overrides (`key`, value as `--set` text), validated.
pub type Sets = Vec<(String, String)>;

/// What a target compares.
#[derive(Clone, Debug)]
pub enum TargetKind {
    /// A summary figure against a value.
    Summary {
        /// Figure name.
        figure: String,
        /// Measured value.
        value: f64,
        /// The run's own case keys.
        set: Sets,
    },
    /// A trace over the cycle.
    Trace {
        /// The file.
        file: PathBuf,
        /// What it measures.
        quantity: String,
        /// (crank angle, value) rows.
        points: Vec<(f64, f64)>,
        /// The run's own case keys.
        set: Sets,
    },
    /// Run `above`'s figure exceeds run `below`'s by `at_least_pct`.
    Relation {
        /// Figure name.
        figure: String,
        /// Percent.
        at_least_pct: f64,
        /// Keys of the larger run.
        above: Sets,
        /// Keys of the smaller run.
        below: Sets,
    },
}

/// One target.
#[derive(Clone, Debug)]
pub struct Target {
    /// Name in the outputs.
    pub name: String,
    /// What it compares.
    pub kind: TargetKind,
    /// One standard deviation (1 / weight).
    pub sigma: f64,
    /// Whether `sigma` came from an uncertainty (else from a weight).
    pub from_uncertainty: bool,
}

/// A validated FIT.toml.
#[derive(Clone, Debug)]
pub struct Fit {
    /// The file.
    pub file: PathBuf,
    /// The base case.
    pub base: PathBuf,
    /// `[set]` and the command line's case `--set`s.
    pub set: Sets,
    /// Fitted keys.
    pub parameters: Vec<Parameter>,
    /// Measurements.
    pub targets: Vec<Target>,
    /// `fit.optimiser`.
    pub optimiser: String,
    /// `fit.max_iterations`.
    pub max_iterations: u64,
    /// `fit.tolerance` (Nelder-Mead).
    pub tolerance: f64,
    /// `fit.initial_step_pct` (Nelder-Mead).
    pub initial_step_pct: f64,
    /// `fit.particles` (particle swarm).
    pub particles: usize,
    /// `fit.seed` (particle swarm).
    pub seed: u64,
    /// `fit.jacobian_step_pct`.
    pub jacobian_step_pct: f64,
}

/// Flattens a TOML table into dotted paths.
fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(t) => flatten(&path, t, out),
            other => out.push((path, other.clone())),
        }
    }
}

/// A table of case keys as `--set` pairs (checked later, with the base case).
fn case_table(whence: &str, v: &toml::Value) -> Result<Sets> {
    let toml::Value::Table(t) = v else { bail!("{whence}: must be a table of case keys") };
    let mut flat = Vec::new();
    flatten("", t, &mut flat);
    Ok(flat.into_iter().map(|(k, v)| (k, v.to_string())).collect())
}

/// Validates one `[[section]]` table against `registry`; `whence` names it
/// in messages (`fit.toml [[target]] 2`). Returns its values and the case
/// tables it held.
fn read_entry(
    registry: &'static [KeySpec],
    section: &str,
    whence: &Path,
    table: &toml::Table,
) -> Result<(keys::Values, BTreeMap<String, Sets>)> {
    let mut t = table.clone();
    let mut tables = BTreeMap::new();
    for (path, _) in CASE_TABLES {
        if let Some(name) = path.strip_prefix(&format!("{section}.")) {
            if let Some(v) = t.remove(name) {
                tables.insert(name.to_string(), case_table(&format!("{}: `{path}`", whence.display()), &v)?);
            }
        }
    }
    let mut flat = Vec::new();
    flatten(section, &t, &mut flat);
    let values = keys::from_flat(registry, whence, flat)?;
    Ok((values, tables))
}

/// The reference of FIT.toml's keys (the generated section of docs/calibrate.md).
pub fn reference() -> String {
    let mut out = String::new();
    for (title, registry) in [
        ("[fit]", FIT_KEYS),
        ("[[parameter]] (one per fitted key)", PARAMETER_KEYS),
        ("[[target]] (one per measurement)", TARGET_KEYS),
    ] {
        let body = keys::reference_markdown("x", "x", registry);
        // Drop the registry page's own title and section heading: this page has its own.
        let table: String = body.lines().skip_while(|l| !l.starts_with("| key")).collect::<Vec<_>>().join("\n");
        let _ = write!(out, "### `{title}`\n\n{table}\n\n");
    }
    let _ = writeln!(out, "### Tables of case keys\n\n| table | meaning |\n|---|---|");
    for (path, doc) in CASE_TABLES {
        let _ = writeln!(out, "| `[{path}]` | {doc} |");
    }
    out
}

/// Reads and validates `file`; `cli_sets` are the command line's `--set`s:
/// `fit.*` keys override `[fit]`, any other is a case key added to `[set]`.
pub fn read(file: &Path, cli_sets: &[(String, String)]) -> Result<Fit> {
    let text = std::fs::read_to_string(file).with_context(|| format!("cannot read {}", file.display()))?;
    let mut table: toml::Table =
        toml::from_str(&text).map_err(|e| anyhow!("{}: {}", file.display(), e.to_string().trim_end()))?;
    let known = ["fit", "set", "parameter", "target"];
    if let Some(k) = table.keys().find(|k| !known.contains(&k.as_str())) {
        bail!("{}: unknown table or key `{k}`; FIT.toml has [fit], [set], [[parameter]], [[target]] (see docs/calibrate.md)", file.display());
    }
    // [fit], with the command line's fit.* on top.
    let fit_table = match table.remove("fit") {
        Some(toml::Value::Table(t)) => t,
        Some(_) => bail!("{}: `fit` must be a table", file.display()),
        None => bail!("{}: `[fit]` is missing; it needs at least `base`", file.display()),
    };
    let mut flat = Vec::new();
    flatten("fit", &fit_table, &mut flat);
    let mut fit_flat: Vec<(String, toml::Value)> = flat;
    let mut case_sets = match table.remove("set") {
        Some(v) => case_table(&format!("{}: `[set]`", file.display()), &v)?,
        None => Vec::new(),
    };
    for (k, v) in cli_sets {
        if k.starts_with("fit.") {
            let parsed = keys::parse_set_value(v);
            match fit_flat.iter_mut().find(|(p, _)| p == k) {
                Some(slot) => slot.1 = parsed,
                None => fit_flat.push((k.clone(), parsed)),
            }
        } else {
            case_sets.push((k.clone(), v.clone()));
        }
    }
    // A file's key of one optimiser lies dormant when a --set switches the
    // optimiser (as a case file's keys do under a --set of their mode).
    let from_cli: Vec<&String> = cli_sets.iter().map(|(k, _)| k).filter(|k| k.starts_with("fit.")).collect();
    fit_flat.retain(|(path, _)| {
        let Some(Applies::When(governor, _)) = keys::spec(FIT_KEYS, path).map(|s| s.applies) else { return true };
        from_cli.contains(&path)
            || !from_cli.iter().any(|k| *k == governor)
            || keys::spec(FIT_KEYS, path).is_some_and(|s| match s.applies {
                Applies::When(_, values) => cli_sets
                    .iter()
                    .any(|(k, v)| k == governor && values.contains(&keys::parse_set_value(v).as_str().unwrap_or(v))),
                _ => true,
            })
    });
    let fit = keys::from_flat(FIT_KEYS, file, fit_flat).map_err(|e| {
        // A bad value from the command line is blamed on its --set.
        let text = e.to_string();
        match cli_sets.iter().find(|(k, _)| k.starts_with("fit.") && text.contains(&format!("`{k}`"))) {
            Some((k, v)) => anyhow!("--set {k}={v}: {text}"),
            None => e,
        }
    })?;
    let base = fit.path_opt("fit.base").expect("required").to_path_buf();
    if !base.is_file() {
        bail!("{}: `fit.base` = {:?}: no such case file", file.display(), base.display().to_string());
    }
    // The base case with [set] must read: a bad key is named with its table.
    let base_values = keys::read(CASE_KEYS, &base, &case_sets)
        .with_context(|| format!("{}: `[set]` (and --set) on the base case {}", file.display(), base.display()))?;

    let entries = |name: &str, table: &mut toml::Table| -> Result<Vec<toml::Table>> {
        match table.remove(name) {
            None => Ok(Vec::new()),
            Some(toml::Value::Array(a)) => a
                .into_iter()
                .map(|v| match v {
                    toml::Value::Table(t) => Ok(t),
                    _ => bail!("{}: `{name}` must be an array of tables ([[{name}]])", file.display()),
                })
                .collect(),
            Some(_) => bail!("{}: `{name}` must be an array of tables ([[{name}]])", file.display()),
        }
    };
    let param_tables = entries("parameter", &mut table)?;
    let target_tables = entries("target", &mut table)?;
    if param_tables.is_empty() {
        bail!("{}: no [[parameter]]: name at least one case key to fit", file.display());
    }
    if target_tables.is_empty() {
        bail!("{}: no [[target]]: give at least one measurement to fit to", file.display());
    }

    let mut parameters: Vec<Parameter> = Vec::new();
    for (i, t) in param_tables.iter().enumerate() {
        let whence = PathBuf::from(format!("{} [[parameter]] {}", file.display(), i + 1));
        let (v, _) = read_entry(PARAMETER_KEYS, "parameter", &whence, t)?;
        parameters.push(parameter(&whence, &v, &base, &case_sets, &base_values)?);
        if parameters[..i].iter().any(|p| p.key == parameters[i].key) {
            bail!("{}: `parameter.key` = {:?} is fitted twice", whence.display(), parameters[i].key);
        }
    }
    let mut targets = Vec::new();
    for (i, t) in target_tables.iter().enumerate() {
        let whence = PathBuf::from(format!("{} [[target]] {}", file.display(), i + 1));
        let (v, tables) = read_entry(TARGET_KEYS, "target", &whence, t)?;
        targets.push(target(&whence, i, &v, &tables, &base, &case_sets, &parameters)?);
    }
    Ok(Fit {
        file: file.to_path_buf(),
        base,
        set: case_sets,
        parameters,
        targets,
        optimiser: fit.text("fit.optimiser").to_string(),
        max_iterations: fit.int("fit.max_iterations") as u64,
        tolerance: fit.real("fit.tolerance"),
        initial_step_pct: fit.real("fit.initial_step_pct"),
        particles: fit.int("fit.particles") as usize,
        seed: fit.int("fit.seed") as u64,
        jacobian_step_pct: fit.real("fit.jacobian_step_pct"),
    })
}

fn parameter(
    whence: &Path,
    v: &keys::Values,
    base: &Path,
    case_sets: &Sets,
    base_values: &keys::Values,
) -> Result<Parameter> {
    let w = whence.display();
    let key = v.text("parameter.key").to_string();
    let Some(spec) = keys::spec(CASE_KEYS, &key) else {
        // The case registry's own message, with its "did you mean".
        let probe = vec![(key.clone(), toml::Value::Boolean(false))];
        let why = keys::from_flat(CASE_KEYS, base, probe).err().map(|e| e.to_string()).unwrap_or_default();
        bail!("{w}: `parameter.key` = {key:?}: not a case key ({why})");
    };
    let Kind::Real { min: kmin, max: kmax, to_si } = spec.kind else {
        bail!("{w}: `parameter.key` = {key:?}: only real-valued case keys can be fitted; this one is not");
    };
    let (min, max) = (v.real("parameter.min"), v.real("parameter.max"));
    if min >= max {
        bail!("{w}: `parameter.min` = {min} must be below `parameter.max` = {max}");
    }
    if min < kmin || max > kmax {
        bail!(
            "{w}: bounds {min} to {max} {}: outside the accepted range of `{key}`, {kmin} to {kmax} {}",
            spec.unit,
            spec.unit
        );
    }
    let scale = if v.text("parameter.scale") == "log" { Scale::Log } else { Scale::Linear };
    if scale == Scale::Log && min <= 0.0 {
        bail!("{w}: `parameter.scale` = \"log\" needs `parameter.min` > 0 (it is {min})");
    }
    // The key must apply to the base case with [set] (not dormant).
    for x in [min, max] {
        let mut sets = case_sets.clone();
        sets.push((key.clone(), format!("{x}")));
        keys::read(CASE_KEYS, base, &sets).with_context(|| format!("{w}: `{key}` at its bound {x}"))?;
    }
    let start = match v.real_opt("parameter.start") {
        Some(s) if (min..=max).contains(&s) => s,
        Some(s) => bail!("{w}: `parameter.start` = {s}: out of range; accepted range {min} to {max} (the bounds)"),
        None => match base_values.real_opt(&key).map(|x| x / to_si) {
            Some(b) if (min..=max).contains(&b) => b,
            _ => match scale {
                Scale::Linear => 0.5 * (min + max),
                Scale::Log => (min * max).sqrt(),
            },
        },
    };
    let plausible = match (v.real_opt("parameter.plausible_min"), v.real_opt("parameter.plausible_max")) {
        (None, None) => {
            if v.text_opt("parameter.source").is_some() {
                bail!("{w}: `parameter.source` is given without `plausible_min` and `plausible_max`");
            }
            None
        }
        (Some(lo), Some(hi)) if lo <= hi => {
            let Some(src) = v.text_opt("parameter.source").filter(|s| !s.trim().is_empty()) else {
                bail!("{w}: a plausible range needs its `parameter.source` (where the range comes from)");
            };
            Some((lo, hi, src.to_string()))
        }
        (Some(lo), Some(hi)) => bail!("{w}: `parameter.plausible_min` = {lo} is above `plausible_max` = {hi}"),
        _ => bail!("{w}: give both `parameter.plausible_min` and `parameter.plausible_max`, or neither"),
    };
    Ok(Parameter { key, unit: spec.unit, min, max, start, scale, plausible })
}

/// Checks a run's case keys: the base case with `[set]`, `own` and the
/// parameters at their starts reads.
fn check_run(whence: &str, base: &Path, case_sets: &Sets, own: &Sets, parameters: &[Parameter]) -> Result<()> {
    if let Some((k, _)) = own.iter().find(|(k, _)| parameters.iter().any(|p| &p.key == k)) {
        bail!("{whence}: sets `{k}`, which is fitted (a [[parameter]]); a run cannot both fix and fit it");
    }
    let mut sets = case_sets.clone();
    sets.extend(own.iter().cloned());
    sets.extend(parameters.iter().map(|p| (p.key.clone(), format!("{}", p.start))));
    keys::read(CASE_KEYS, base, &sets).with_context(|| format!("{whence}: the run's case keys"))?;
    Ok(())
}

fn figure(whence: &Path, v: &keys::Values) -> Result<String> {
    let Some(f) = v.text_opt("target.figure") else {
        bail!("{}: `target.figure` is missing; it is required for this kind", whence.display());
    };
    let names = crate::cmd::sweep::figure_names();
    let numeric = names.iter().any(|n| n == f && n != "periodic" && n != "first_attempt");
    if f != CONTACT_SHARE && !numeric {
        bail!(
            "{}: `target.figure` = {f:?}: not a numeric figure of summary.json; accepted: {CONTACT_SHARE}, {}",
            whence.display(),
            names.iter().filter(|n| *n != "periodic" && *n != "first_attempt").cloned().collect::<Vec<_>>().join(", ")
        );
    }
    Ok(f.to_string())
}

fn target(
    whence: &Path,
    index: usize,
    v: &keys::Values,
    tables: &BTreeMap<String, Sets>,
    base: &Path,
    case_sets: &Sets,
    parameters: &[Parameter],
) -> Result<Target> {
    let w = whence.display().to_string();
    let kind_name = v.text("target.kind");
    let allowed: &[&str] = match kind_name {
        "relation" => &["above", "below"],
        _ => &["set"],
    };
    if let Some(k) = tables.keys().find(|k| !allowed.contains(&k.as_str())) {
        bail!("{w}: `target.{k}` does not apply to kind {kind_name:?}; it takes {}", allowed.join(", "));
    }
    let own = |name: &str| tables.get(name).cloned().unwrap_or_default();
    let kind = match kind_name {
        "summary" => {
            let figure = figure(whence, v)?;
            let Some(value) = v.real_opt("target.value") else {
                bail!("{w}: `target.value` is missing; a summary target needs the measured value");
            };
            check_run(&format!("{w} `target.set`"), base, case_sets, &own("set"), parameters)?;
            TargetKind::Summary { figure, value, set: own("set") }
        }
        "trace" => {
            let Some(file) = v.path_opt("target.file") else {
                bail!("{w}: `target.file` is missing; a trace target needs its CSV");
            };
            let quantity = v.text("target.quantity").to_string();
            let points = read_trace(file, &quantity).with_context(|| format!("{w}: `target.file`"))?;
            check_run(&format!("{w} `target.set`"), base, case_sets, &own("set"), parameters)?;
            TargetKind::Trace { file: file.to_path_buf(), quantity, points, set: own("set") }
        }
        _ => {
            let figure = figure(whence, v)?;
            let (above, below) = (own("above"), own("below"));
            if above.is_empty() && below.is_empty() {
                bail!("{w}: a relation needs `[target.above]` and `[target.below]` case keys that tell its runs apart");
            }
            check_run(&format!("{w} `target.above`"), base, case_sets, &above, parameters)?;
            check_run(&format!("{w} `target.below`"), base, case_sets, &below, parameters)?;
            TargetKind::Relation { figure, at_least_pct: v.real("target.at_least_pct"), above, below }
        }
    };
    let (sigma, from_uncertainty) = match (v.real_opt("target.uncertainty"), v.real_opt("target.weight")) {
        (Some(u), None) => (u, true),
        (None, Some(wt)) => (1.0 / wt, false),
        (Some(_), Some(_)) => bail!("{w}: give `target.uncertainty` or `target.weight`, not both"),
        (None, None) => bail!("{w}: give `target.uncertainty` (one standard deviation) or `target.weight`"),
    };
    let name = v.text_opt("target.name").map(String::from).unwrap_or_else(|| format!("target {}", index + 1));
    Ok(Target { name, kind, sigma, from_uncertainty })
}

/// A measured trace: `ca_deg` and `quantity` columns, finite, angles in 0..=720.
pub fn read_trace(file: &Path, quantity: &str) -> Result<Vec<(f64, f64)>> {
    let mut rdr = csv::Reader::from_path(file).with_context(|| format!("cannot read {}", file.display()))?;
    let header = rdr.headers().with_context(|| format!("{}: no header", file.display()))?.clone();
    let col = |name: &str| {
        header.iter().position(|h| h.trim() == name).ok_or_else(|| {
            anyhow!(
                "{}: no column `{name}`; the header is `{}` (a trace needs `ca_deg` and `{quantity}`)",
                file.display(),
                header.iter().collect::<Vec<_>>().join(",")
            )
        })
    };
    let (ca, q) = (col("ca_deg")?, col(quantity)?);
    let mut points = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let line = i + 2;
        let rec = rec.with_context(|| format!("{}: line {line}", file.display()))?;
        let num = |c: usize, name: &str| -> Result<f64> {
            let cell = rec.get(c).unwrap_or("").trim();
            cell.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| anyhow!("{}: line {line}, `{name}` = {cell:?}: must be a finite number", file.display()))
        };
        let a = num(ca, "ca_deg")?;
        if !(0.0..=720.0).contains(&a) {
            bail!("{}: line {line}, `ca_deg` = {a}: out of range; accepted range 0 to 720 deg", file.display());
        }
        points.push((a, num(q, quantity)?));
    }
    if points.len() < 3 {
        bail!("{}: {} rows; a trace needs at least 3", file.display(), points.len());
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BEGIN: &str = "<!-- BEGIN generated by `pfric calibrate --reference` -->\n";
    const END: &str = "<!-- END generated -->";

    /// docs/calibrate.md's key section is exactly what the registry generates.
    #[test]
    fn calibrate_doc_key_section_is_up_to_date() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/calibrate.md");
        let doc = std::fs::read_to_string(path).expect("docs/calibrate.md exists");
        let start = doc.find(BEGIN).expect("docs/calibrate.md has the generated section's BEGIN marker") + BEGIN.len();
        let end = doc[start..].find(END).expect("and its END marker") + start;
        assert!(
            doc[start..end] == reference(),
            "docs/calibrate.md's key section is stale: replace it with the output of `pfric calibrate --reference`"
        );
    }

    /// Every key has a unit and a meaning, in its own section; paths are unique.
    #[test]
    fn registries_are_well_formed() {
        let mut seen = std::collections::HashSet::new();
        for (section, registry) in [("fit.", FIT_KEYS), ("parameter.", PARAMETER_KEYS), ("target.", TARGET_KEYS)] {
            for k in registry {
                assert!(seen.insert(k.path), "duplicate key {}", k.path);
                assert!(k.path.starts_with(section) && !k.doc.is_empty() && !k.unit.is_empty(), "{}", k.path);
            }
        }
    }

    /// A parameter's search coordinate maps onto its bounds (log: geometrically)
    /// and back; values are rounded to 6 significant digits.
    #[test]
    fn search_coordinates_map_onto_the_bounds() {
        let p = |scale| Parameter {
            key: "k".into(),
            unit: "um",
            min: 10.0,
            max: 1000.0,
            start: 100.0,
            scale,
            plausible: None,
        };
        let lin = p(Scale::Linear);
        assert_eq!((lin.value(0.0), lin.value(0.5), lin.value(1.0), lin.value(1.7)), (10.0, 505.0, 1000.0, 1000.0));
        let log = p(Scale::Log);
        assert_eq!(log.value(0.5), 100.0);
        assert!((log.unit_of(100.0) - 0.5).abs() < 1e-15);
        assert_eq!(lin.value(1.0 / 3.0), 340.0);
        assert_eq!(lin.value(0.123456789), 132.222);
        // dx/du of log scaling: x ln(max/min).
        assert!((log.dx_du(100.0) - 100.0 * 100f64.ln()).abs() < 1e-9);
    }
}
