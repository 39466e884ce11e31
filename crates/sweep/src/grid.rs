//! Grid files and their expansion into runs.
//!
//! A grid file (TOML, docs/sweep.md) names a base case file, a design, fixed
//! overrides (`[set]`), and axes (`[[axis]]`) or explicit points
//! (`[[point]]`). [`Grid::read`] checks the file's layout; [`Grid::plan`]
//! asks a [`CaseKeys`] validator for the base values, expands the design
//! into numbered runs and validates every run before any of them starts.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::Value;

use crate::error::GridError;

/// How the axes combine into runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Design {
    /// A base run, then each axis swept alone with the others at the base
    /// (the design of the thesis's Fig. 4.39).
    OneAtATime,
    /// Every combination of the axes' values.
    FullFactorial,
    /// An explicit list of points (`[[point]]` tables).
    Points,
    /// `grid.runs` designs drawn at random over the axes, seeded
    /// (`grid.seed`): a Latin hypercube, so each axis's range is cut into
    /// `runs` equal strata and every stratum holds exactly one run (a design
    /// space covered evenly by few runs, e.g. a robustness grid).
    LatinHypercube,
}

impl Design {
    /// The name used in grid files.
    pub fn name(self) -> &'static str {
        match self {
            Design::OneAtATime => "one-at-a-time",
            Design::FullFactorial => "full-factorial",
            Design::Points => "points",
            Design::LatinHypercube => "latin-hypercube",
        }
    }
}

/// Spacing of a `from`/`to`/`steps` axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Spacing {
    /// Equal steps.
    #[default]
    Linear,
    /// Equal ratios (both ends of one sign, not zero).
    Log,
}

/// What the case side of a sweep supplies: the base case's values and a
/// check of a whole run's overrides (the crate itself knows no case keys).
pub trait CaseKeys: Sync {
    /// The base case file's value of `key` in the case file's units
    /// (`Ok(None)`: a known key without a value); `Err` names the key when it
    /// is not a case key.
    fn base_value(&self, key: &str) -> Result<Option<Value>, String>;
    /// Checks the base case with `overrides` applied, as the run will read
    /// it, and returns the files the run reads besides the base case (a gas
    /// table, compliance files: `--resume` and `merge` check their hashes);
    /// `Err` names the file and the key.
    fn check(&self, overrides: &[(String, Value)]) -> Result<Vec<PathBuf>, String>;
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileToml {
    grid: GridToml,
    #[serde(default)]
    set: toml::Table,
    #[serde(default)]
    axis: Vec<AxisToml>,
    #[serde(default)]
    point: Vec<toml::Table>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GridToml {
    name: Option<String>,
    base: String,
    design: Design,
    max_runs: Option<usize>,
    runs: Option<usize>,
    seed: Option<u64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisToml {
    key: String,
    label: Option<String>,
    values: Option<Vec<Value>>,
    from: Option<Value>,
    to: Option<Value>,
    steps: Option<usize>,
    spacing: Option<Spacing>,
    #[serde(default)]
    percent_of_base: bool,
}

/// The values of an axis as written.
#[derive(Debug, Clone, PartialEq)]
enum AxisValues {
    List(Vec<Value>),
    Range {
        from: f64,
        to: f64,
        steps: usize,
        spacing: Spacing,
        whole: bool,
    },
    /// A Latin-hypercube axis's interval, sampled rather than stepped.
    Interval {
        from: f64,
        to: f64,
        spacing: Spacing,
        whole: bool,
    },
}

#[derive(Debug, Clone, PartialEq)]
struct AxisDef {
    key: String,
    label: String,
    values: AxisValues,
    percent_of_base: bool,
}

/// Runs allowed when a grid file states no `max_runs`.
pub const DEFAULT_MAX_RUNS: usize = 1000;

/// A grid file, read and checked for layout (not yet against the case keys).
#[derive(Debug, Clone)]
pub struct Grid {
    /// The grid file.
    pub file: PathBuf,
    /// `grid.name`, or the file name without extension.
    pub name: String,
    /// The base case file (relative paths are taken from the grid file's folder).
    pub base: PathBuf,
    /// The design.
    pub design: Design,
    /// Most runs accepted.
    pub max_runs: usize,
    /// `[set]`: overrides applied to every run, in file order.
    pub fixed: Vec<(String, Value)>,
    axes: Vec<AxisDef>,
    points: Vec<Vec<(String, Value)>>,
    /// Latin hypercube: the number of runs and the seed.
    sample: Option<(usize, u64)>,
}

/// An axis as expanded: its values in the case file's units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// Dotted case key.
    pub key: String,
    /// Name in tables and pictures (default: the key).
    pub label: String,
    /// Values, as the runs set them.
    pub values: Vec<Value>,
    /// For a percent-of-base axis, each value as a percentage of the base.
    pub percents_of_base: Option<Vec<f64>>,
    /// The base case's value (after `[set]`), if it has one.
    pub base: Option<Value>,
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Position in the grid's expansion (0-based, deterministic).
    pub id: usize,
    /// `label=value` of each axis the run sets, or `base`.
    pub label: String,
    /// One-at-a-time: the axis this run varies (`None`: the base run).
    pub axis: Option<usize>,
    /// One-at-a-time: the step along that axis.
    pub step: Option<usize>,
    /// Per axis (column), the value this run sets (`None`: the base value).
    pub values: Vec<Option<Value>>,
    /// Every override of the base case file: `[set]`, then this run's values.
    pub overrides: Vec<(String, Value)>,
}

/// A grid expanded into runs and validated.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Grid name.
    pub name: String,
    /// The design.
    pub design: Design,
    /// Axes (for points: one column per key the points set, in order of appearance).
    pub axes: Vec<Axis>,
    /// Every run, ids 0..n.
    pub runs: Vec<RunSpec>,
    /// The files the runs read besides the grid and the base case, sorted
    /// (hashed into `sweep.json`).
    pub inputs: Vec<PathBuf>,
}

/// Text of a value as written in tables: strings bare, numbers shortest.
pub fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Float(f) => format!("{f}"),
        Value::Integer(i) => format!("{i}"),
        Value::Boolean(b) => format!("{b}"),
        other => other.to_string(),
    }
}

/// Flattens nested tables into dotted keys (`[set] film.axial_nodes = 10`
/// and `[set] "film.axial_nodes" = 10` are the same key); the case readers
/// of the CLI flatten their files with it too.
pub fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, Value)>) {
    for (k, v) in table {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            Value::Table(t) => flatten(&path, t, out),
            other => out.push((path, other.clone())),
        }
    }
}

fn scalar(v: &Value) -> bool {
    matches!(v, Value::String(_) | Value::Integer(_) | Value::Float(_) | Value::Boolean(_))
}

fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Rounds away binary noise of spaced values (10.049999999999999 -> 10.05).
fn tidy(x: f64) -> f64 {
    format!("{x:.12e}").parse().unwrap_or(x)
}

impl Grid {
    /// Reads and checks a grid file's layout.
    pub fn read(file: &Path) -> Result<Grid, GridError> {
        let text =
            std::fs::read_to_string(file).map_err(|source| GridError::Read { file: file.to_path_buf(), source })?;
        Grid::parse(file, &text)
    }

    /// Parses grid-file text (`file` names it in messages and anchors `base`).
    pub fn parse(file: &Path, text: &str) -> Result<Grid, GridError> {
        let syntax = |message: String| GridError::Syntax { file: file.to_path_buf(), message };
        let invalid = |message: String| GridError::Invalid { file: file.to_path_buf(), message };
        let raw: FileToml = toml::from_str(text).map_err(|e| syntax(e.to_string().trim_end().replace('\n', " ")))?;
        let name = match raw.grid.name {
            Some(n) if n.trim().is_empty() => return Err(invalid("`grid.name` is empty".into())),
            Some(n) => n,
            None => file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "sweep".into()),
        };
        if name.contains(['/', '\\']) {
            return Err(invalid(format!("`grid.name` = {name:?}: must not contain a path separator")));
        }
        let base = file.parent().unwrap_or(Path::new(".")).join(&raw.grid.base);
        let max_runs = raw.grid.max_runs.unwrap_or(DEFAULT_MAX_RUNS);
        if max_runs == 0 {
            return Err(invalid("`grid.max_runs` = 0: must be at least 1".into()));
        }
        let latin = raw.grid.design == Design::LatinHypercube;
        let sample = match (latin, raw.grid.runs, raw.grid.seed) {
            (true, Some(0), _) => return Err(invalid("`grid.runs` = 0: must be at least 1".into())),
            (true, Some(runs), Some(seed)) => Some((runs, seed)),
            (true, None, _) => {
                return Err(invalid("`design = \"latin-hypercube\"` needs `grid.runs`, the number of designs".into()))
            }
            (true, _, None) => {
                return Err(invalid(
                    "`design = \"latin-hypercube\"` needs `grid.seed` (a whole number), so the grid draws the \
                     same designs every time"
                        .into(),
                ))
            }
            (false, None, None) => None,
            (false, _, _) => {
                return Err(invalid(format!(
                    "`grid.runs` and `grid.seed` belong to `design = \"latin-hypercube\"`, not `{}`",
                    raw.grid.design.name()
                )))
            }
        };
        let mut fixed = Vec::new();
        flatten("", &raw.set, &mut fixed);
        for (k, v) in &fixed {
            if !scalar(v) {
                return Err(invalid(format!("`set.{k}` = {v}: must be a number, string or boolean")));
            }
        }
        let mut axes = Vec::new();
        for (i, a) in raw.axis.into_iter().enumerate() {
            let at = |what: String| invalid(format!("axis {} (`{}`): {what}", i + 1, a.key));
            if a.key.trim().is_empty() {
                return Err(invalid(format!("axis {}: `key` is empty", i + 1)));
            }
            if axes.iter().any(|x: &AxisDef| x.key == a.key) {
                return Err(at("the key has another axis already".into()));
            }
            if fixed.iter().any(|(k, _)| *k == a.key) {
                return Err(at("the key is also in `[set]`; give it one place".into()));
            }
            let values = match (&a.values, &a.from, &a.to, a.steps) {
                (Some(list), None, None, None) => {
                    if list.is_empty() {
                        return Err(at("`values` is empty".into()));
                    }
                    if let Some(v) = list.iter().find(|v| !scalar(v)) {
                        return Err(at(format!("value {v}: must be a number, string or boolean")));
                    }
                    if a.spacing.is_some() {
                        return Err(at("`spacing` applies to `from`/`to`/`steps` only".into()));
                    }
                    AxisValues::List(list.clone())
                }
                (None, Some(from), Some(to), None) if latin => {
                    let (Some(f), Some(t)) = (number(from), number(to)) else {
                        return Err(at(format!("`from` = {from}, `to` = {to}: must be numbers")));
                    };
                    if !(f.is_finite() && t.is_finite() && f < t) {
                        return Err(at(format!("`from` = {f}, `to` = {t}: must be finite with `from` < `to`")));
                    }
                    let spacing = a.spacing.unwrap_or_default();
                    if spacing == Spacing::Log && f <= 0.0 {
                        return Err(at(format!("`spacing = \"log\"` needs `from` > 0 (got {f})")));
                    }
                    let whole = matches!((from, to), (Value::Integer(_), Value::Integer(_))) && !a.percent_of_base;
                    AxisValues::Interval { from: f, to: t, spacing, whole }
                }
                (_, _, _, Some(_)) if latin => {
                    return Err(at("`steps` does not apply to a latin-hypercube axis, which is sampled over \
                                   `from`..`to`: give `from` and `to` only (or `values` to choose among)"
                        .into()))
                }
                (None, Some(from), Some(to), Some(steps)) => {
                    let (Some(f), Some(t)) = (number(from), number(to)) else {
                        return Err(at(format!("`from` = {from}, `to` = {to}: must be numbers")));
                    };
                    if !(f.is_finite() && t.is_finite()) {
                        return Err(at("`from` and `to` must be finite".into()));
                    }
                    if steps == 0 {
                        return Err(at("`steps` = 0: the axis is empty".into()));
                    }
                    if steps == 1 && f != t {
                        return Err(at("`steps` = 1 with `from` != `to`: give at least 2 steps".into()));
                    }
                    let spacing = a.spacing.unwrap_or_default();
                    if spacing == Spacing::Log && f * t <= 0.0 {
                        return Err(at(format!(
                            "`spacing = \"log\"` needs `from` and `to` of one sign and not zero (got {f} and {t})"
                        )));
                    }
                    let whole = matches!((from, to), (Value::Integer(_), Value::Integer(_))) && !a.percent_of_base;
                    if whole && steps >= 2 && (t - f).abs() < (steps - 1) as f64 {
                        return Err(at(format!(
                            "{steps} steps from {f} to {t}: there are not that many whole numbers in the range"
                        )));
                    }
                    AxisValues::Range { from: f, to: t, steps, spacing, whole }
                }
                (None, None, None, None) => return Err(at("give `values`, or `from`, `to` and `steps`".into())),
                _ => return Err(at("give either `values` or all of `from`, `to` and `steps`, not a mix".into())),
            };
            if a.percent_of_base {
                let nums = match &values {
                    AxisValues::List(l) => l.iter().all(|v| number(v).is_some()),
                    AxisValues::Range { .. } | AxisValues::Interval { .. } => true,
                };
                if !nums {
                    return Err(at("`percent_of_base = true` needs numeric percentages".into()));
                }
            }
            let label = match a.label {
                Some(l) if l.trim().is_empty() => return Err(at("`label` is empty".into())),
                Some(l) => l,
                None => a.key.clone(),
            };
            axes.push(AxisDef { key: a.key, label, values, percent_of_base: a.percent_of_base });
        }
        let mut points = Vec::new();
        for (i, p) in raw.point.iter().enumerate() {
            let mut flat = Vec::new();
            flatten("", p, &mut flat);
            for (k, v) in &flat {
                if !scalar(v) {
                    return Err(invalid(format!("point {}: `{k}` = {v}: must be a number, string or boolean", i + 1)));
                }
                if fixed.iter().any(|(f, _)| f == k) {
                    return Err(invalid(format!("point {}: `{k}` is also in `[set]`; give it one place", i + 1)));
                }
            }
            points.push(flat);
        }
        match raw.grid.design {
            Design::Points => {
                if !axes.is_empty() {
                    return Err(invalid("`design = \"points\"` takes `[[point]]` tables, not `[[axis]]`".into()));
                }
                if points.is_empty() {
                    return Err(invalid("`design = \"points\"` needs at least one `[[point]]` table".into()));
                }
            }
            d => {
                if !points.is_empty() {
                    return Err(invalid(format!(
                        "`design = \"{}\"` takes `[[axis]]` tables; `[[point]]` belongs to `design = \"points\"`",
                        d.name()
                    )));
                }
                if axes.is_empty() {
                    return Err(invalid(format!("`design = \"{}\"` needs at least one `[[axis]]`", d.name())));
                }
            }
        }
        Ok(Grid {
            file: file.to_path_buf(),
            name,
            base,
            design: raw.grid.design,
            max_runs,
            fixed,
            axes,
            points,
            sample,
        })
    }

    /// Number of runs the grid expands to (saturating).
    pub fn run_count(&self) -> usize {
        let len = |a: &AxisDef| match &a.values {
            AxisValues::List(l) => l.len(),
            AxisValues::Range { steps, .. } => *steps,
            AxisValues::Interval { .. } => 1,
        };
        match self.design {
            Design::OneAtATime => self.axes.iter().map(len).fold(1usize, |n, l| n.saturating_add(l)),
            Design::FullFactorial => self.axes.iter().map(len).fold(1usize, |n, l| n.saturating_mul(l)),
            Design::Points => self.points.len(),
            Design::LatinHypercube => self.sample.map_or(0, |(runs, _)| runs),
        }
    }

    /// Expands the grid into runs against the base case, and validates every
    /// run with `keys` before returning.
    pub fn plan(&self, keys: &dyn CaseKeys) -> Result<Plan, GridError> {
        let invalid = |message: String| GridError::Invalid { file: self.file.clone(), message };
        let total = self.run_count();
        if total > self.max_runs {
            return Err(invalid(format!(
                "the {} design expands to {} runs, more than `grid.max_runs` = {}",
                self.design.name(),
                if total == usize::MAX { "too many".to_string() } else { total.to_string() },
                self.max_runs
            )));
        }
        let base_of = |key: &str, place: &str| -> Result<Option<Value>, GridError> {
            if let Some((_, v)) = self.fixed.iter().find(|(k, _)| k == key) {
                return Ok(Some(v.clone()));
            }
            keys.base_value(key).map_err(|m| invalid(format!("{place} `{key}`: {m}")))
        };
        for (k, _) in &self.fixed {
            keys.base_value(k).map_err(|m| invalid(format!("`[set]` key `{k}`: {m}")))?;
        }
        let mut axes = Vec::new();
        match self.design {
            Design::Points => {
                for (i, p) in self.points.iter().enumerate() {
                    for (k, _) in p {
                        if !axes.iter().any(|a: &Axis| a.key == *k) {
                            let base = base_of(k, &format!("point {}:", i + 1))?;
                            axes.push(Axis {
                                key: k.clone(),
                                label: k.clone(),
                                values: Vec::new(),
                                percents_of_base: None,
                                base,
                            });
                        }
                    }
                }
            }
            Design::LatinHypercube => {
                let (runs, seed) = self.sample.expect("a latin-hypercube grid has runs and a seed");
                let mut draw = SplitMix64(seed);
                for (i, a) in self.axes.iter().enumerate() {
                    let place = format!("axis {} key", i + 1);
                    let base = base_of(&a.key, &place)?;
                    let sampled =
                        AxisDef { values: AxisValues::List(latin_column(&a.values, runs, &mut draw)), ..a.clone() };
                    axes.push(expand_axis(&sampled, base).map_err(|m| invalid(format!("{place} `{}`: {m}", a.key)))?);
                }
            }
            _ => {
                for (i, a) in self.axes.iter().enumerate() {
                    let place = format!("axis {} key", i + 1);
                    let base = base_of(&a.key, &place)?;
                    axes.push(expand_axis(a, base).map_err(|m| invalid(format!("{place} `{}`: {m}", a.key)))?);
                }
            }
        }
        let fixed = self.fixed.clone();
        let with = |sets: &[(usize, Value)]| {
            let mut o = fixed.clone();
            o.extend(sets.iter().map(|(a, v)| (axes[*a].key.clone(), v.clone())));
            o
        };
        let label_of = |sets: &[(usize, Value)]| {
            if sets.is_empty() {
                return "base".to_string();
            }
            sets.iter()
                .map(|(a, v)| match &axes[*a].percents_of_base {
                    Some(p) => {
                        let step = axes[*a].values.iter().position(|x| x == v).unwrap_or(0);
                        format!("{}={}%", axes[*a].label, tidy(p[step]))
                    }
                    None => format!("{}={}", axes[*a].label, value_text(v)),
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        let mut runs = Vec::with_capacity(total);
        let mut push = |axis: Option<usize>, step: Option<usize>, sets: Vec<(usize, Value)>| {
            let mut values = vec![None; axes.len()];
            for (a, v) in &sets {
                values[*a] = Some(v.clone());
            }
            runs.push(RunSpec { id: runs.len(), label: label_of(&sets), axis, step, values, overrides: with(&sets) });
        };
        match self.design {
            Design::OneAtATime => {
                push(None, None, Vec::new());
                for (a, axis) in axes.iter().enumerate() {
                    for (s, v) in axis.values.iter().enumerate() {
                        push(Some(a), Some(s), vec![(a, v.clone())]);
                    }
                }
            }
            Design::FullFactorial => {
                let mut idx = vec![0usize; axes.len()];
                'outer: loop {
                    push(None, None, idx.iter().enumerate().map(|(a, &s)| (a, axes[a].values[s].clone())).collect());
                    // The last axis changes fastest.
                    for a in (0..axes.len()).rev() {
                        idx[a] += 1;
                        if idx[a] < axes[a].values.len() {
                            continue 'outer;
                        }
                        idx[a] = 0;
                    }
                    break;
                }
            }
            Design::LatinHypercube => {
                // Run i takes the i-th sample of every axis.
                for i in 0..total {
                    push(None, None, axes.iter().enumerate().map(|(a, axis)| (a, axis.values[i].clone())).collect());
                }
            }
            Design::Points => {
                for p in &self.points {
                    let sets = p
                        .iter()
                        .map(|(k, v)| (axes.iter().position(|a| a.key == *k).expect("column per key"), v.clone()))
                        .collect();
                    push(None, None, sets);
                }
            }
        }
        if self.design == Design::Points {
            for axis in axes.iter_mut() {
                let vals: Vec<Value> = self
                    .points
                    .iter()
                    .filter_map(|p| p.iter().find(|(k, _)| *k == axis.key).map(|(_, v)| v.clone()))
                    .collect();
                axis.values = vals;
            }
        }
        let mut failures = Vec::new();
        let mut inputs = std::collections::BTreeSet::new();
        for r in &runs {
            match keys.check(&r.overrides) {
                Ok(files) => inputs.extend(files),
                Err(m) => failures.push(format!("run {} ({}): {m}", r.id, r.label)),
            }
        }
        if !failures.is_empty() {
            let count = failures.len();
            let mut first = failures.into_iter().take(5).collect::<Vec<_>>().join("\n  ");
            if count > 5 {
                first.push_str(&format!("\n  ... and {} more", count - 5));
            }
            return Err(GridError::Runs { file: self.file.clone(), count, total: runs.len(), first });
        }
        let inputs = inputs.into_iter().filter(|f| *f != self.base).collect();
        Ok(Plan { name: self.name.clone(), design: self.design, axes, runs, inputs })
    }
}

/// Expands an axis definition against the base value.
fn expand_axis(a: &AxisDef, base: Option<Value>) -> Result<Axis, String> {
    let raw: Vec<Value> = match &a.values {
        AxisValues::List(l) => l.clone(),
        AxisValues::Range { from, to, steps, spacing, whole } => (0..*steps)
            .map(|i| {
                let t = if *steps == 1 { 0.0 } else { i as f64 / (*steps - 1) as f64 };
                let x = if i + 1 == *steps {
                    *to
                } else {
                    match spacing {
                        Spacing::Linear => from + (to - from) * t,
                        Spacing::Log => from * (to / from).powf(t),
                    }
                };
                if *whole {
                    Value::Integer(x.round() as i64)
                } else {
                    Value::Float(tidy(x))
                }
            })
            .collect(),
        AxisValues::Interval { .. } => unreachable!("a latin-hypercube axis is sampled before it is expanded"),
    };
    if !a.percent_of_base {
        return Ok(Axis { key: a.key.clone(), label: a.label.clone(), values: raw, percents_of_base: None, base });
    }
    let b = match base.as_ref().and_then(number) {
        Some(b) => b,
        None => {
            return Err(format!(
                "`percent_of_base = true` needs a numeric base value; the base case has {}",
                base.as_ref().map_or("none".to_string(), |v| v.to_string())
            ))
        }
    };
    if b == 0.0 {
        // Every percentage of 0 is 0: the axis's runs would all be the base.
        return Err("`percent_of_base = true` on a key whose base value is 0: every percentage of it is 0, so \
                    every run of the axis would be the base run; give the values themselves (`values` or \
                    `from`/`to`) instead"
            .to_string());
    }
    let percents: Vec<f64> = raw.iter().map(|v| number(v).expect("checked numeric")).collect();
    let values = percents.iter().map(|p| Value::Float(tidy(b * p / 100.0))).collect();
    Ok(Axis { key: a.key.clone(), label: a.label.clone(), values, percents_of_base: Some(percents), base })
}

/// The `runs` samples of one Latin-hypercube axis, in run order: a random
/// permutation of the axis's `runs` equal strata, and a uniform point inside
/// each (an interval's value there; for a list, the entry that position falls
/// on, so each entry gets its share of the runs).
fn latin_column(values: &AxisValues, runs: usize, draw: &mut SplitMix64) -> Vec<Value> {
    // Fisher-Yates over the strata, then one jitter per run.
    let mut strata: Vec<usize> = (0..runs).collect();
    for i in (1..runs).rev() {
        strata.swap(i, draw.below(i + 1));
    }
    strata
        .into_iter()
        .map(|stratum| {
            let u = (stratum as f64 + draw.unit()) / runs as f64;
            match values {
                AxisValues::Interval { from, to, spacing, whole } => {
                    let at = |u: f64| match spacing {
                        Spacing::Linear => from + (to - from) * u,
                        Spacing::Log => from * (to / from).powf(u),
                    };
                    let x = at(u);
                    if *whole {
                        return Value::Integer(x.round() as i64);
                    }
                    // Four significant digits of the range (a readable
                    // table), kept inside the run's stratum.
                    let q = 10f64.powf((to - from).log10().floor() - 3.0);
                    let (lo, hi) = (at(stratum as f64 / runs as f64), at((stratum + 1) as f64 / runs as f64));
                    let mut r = (x / q).round() * q;
                    if r < lo {
                        r = (lo / q).ceil() * q;
                    }
                    if r >= hi {
                        r = ((hi / q).ceil() - 1.0) * q;
                    }
                    Value::Float(tidy(if (lo..hi).contains(&r) { r } else { x }))
                }
                AxisValues::List(list) => list[((u * list.len() as f64) as usize).min(list.len() - 1)].clone(),
                AxisValues::Range { .. } => unreachable!("a latin-hypercube axis has no steps"),
            }
        })
        .collect()
}

/// SplitMix64 (Steele, Lea and Flood 2014), the seeded stream of the Latin
/// hypercube. Written here rather than taken from a crate because a grid's
/// run list must never change: `--resume`, shards and `sweep merge` match
/// runs by id, so the draw must not move with a dependency's upgrade.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), from the top 53 bits.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in 0..n for 1 <= n < 2^32 (multiply-shift; its bias, below
    /// n / 2^32, is nothing against a grid's few hundred runs).
    fn below(&mut self, n: usize) -> usize {
        (((self.next() >> 32) * n as u64) >> 32) as usize
    }
}

impl Plan {
    /// Text of each axis cell of a run: its value, or the base value.
    pub fn cells(&self, run: &RunSpec) -> Vec<String> {
        run.values
            .iter()
            .zip(&self.axes)
            .map(|(v, a)| v.as_ref().or(a.base.as_ref()).map(value_text).unwrap_or_default())
            .collect()
    }
}

/// `--shard K/N`: the K-th (1-based) of N slices; run `id` belongs to shard
/// `id % N + 1`, so heavy and light runs spread evenly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based slice number.
    pub index: usize,
    /// Number of slices.
    pub count: usize,
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N` with 1 <= K <= N.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {text}: expected K/N with 1 <= K <= N, e.g. 2/4");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) =
            (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether run `id` is in this shard.
    pub fn contains(&self, id: usize) -> bool {
        id % self.count == self.index - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// A validator over a small made-up registry: real keys with ranges and a
    /// text key with choices.
    /// Base value and accepted range of each key.
    type Registry = BTreeMap<&'static str, (Value, Option<(f64, f64)>)>;

    struct Keys(Registry);

    fn keys() -> Keys {
        let mut m = BTreeMap::new();
        m.insert("a.x", (Value::Float(10.0), Some((0.0, 100.0))));
        m.insert("a.y", (Value::Float(2.0), Some((0.0, 20.0))));
        m.insert("a.n", (Value::Integer(5), Some((1.0, 50.0))));
        m.insert("b.oil", (Value::String("SAE-40".into()), None));
        Keys(m)
    }

    impl CaseKeys for Keys {
        fn base_value(&self, key: &str) -> Result<Option<Value>, String> {
            self.0.get(key).map(|(v, _)| Some(v.clone())).ok_or_else(|| format!("unknown key `{key}`"))
        }
        fn check(&self, overrides: &[(String, Value)]) -> Result<Vec<std::path::PathBuf>, String> {
            for (k, v) in overrides {
                let (_, range) = self.0.get(k.as_str()).ok_or_else(|| format!("base.toml: unknown key `{k}`"))?;
                if let (Some((lo, hi)), Some(x)) = (range, number(v)) {
                    if x < *lo || x > *hi {
                        return Err(format!("base.toml: `{k}` = {v}: out of range; accepted range {lo} to {hi}"));
                    }
                }
            }
            Ok(Vec::new())
        }
    }

    fn grid(text: &str) -> Result<Grid, GridError> {
        Grid::parse(Path::new("/tmp/g/test-grid.toml"), text)
    }

    fn plan(text: &str) -> Result<Plan, GridError> {
        grid(text)?.plan(&keys())
    }

    const HEAD: &str = "[grid]\nbase = \"base.toml\"\n";

    #[test]
    fn one_at_a_time_has_a_base_run_then_each_axis_alone() {
        let p = plan(&format!(
            "{HEAD}design = \"one-at-a-time\"\n[set]\na.n = 3\n\
             [[axis]]\nkey = \"a.x\"\nfrom = 20.0\nto = 0.1\nsteps = 5\n\
             [[axis]]\nkey = \"b.oil\"\nlabel = \"oil\"\nvalues = [\"SAE-20\", \"SAE-50\"]\n"
        ))
        .unwrap();
        assert_eq!(p.name, "test-grid");
        assert_eq!(p.runs.len(), 1 + 5 + 2);
        assert_eq!(p.runs[0].label, "base");
        assert_eq!(p.runs[0].overrides, vec![("a.n".to_string(), Value::Integer(3))]);
        let xs: Vec<f64> = p.axes[0].values.iter().map(|v| number(v).unwrap()).collect();
        assert_eq!(xs, vec![20.0, 15.025, 10.05, 5.075, 0.1]);
        assert_eq!(p.runs[3].label, "a.x=10.05");
        assert_eq!((p.runs[3].axis, p.runs[3].step), (Some(0), Some(2)));
        assert_eq!(p.runs[7].label, "oil=SAE-50");
        assert_eq!(p.runs[7].overrides[1], ("b.oil".to_string(), Value::String("SAE-50".into())));
        // Cells show the base value of the axes a run does not set.
        assert_eq!(p.cells(&p.runs[7]), vec!["10".to_string(), "SAE-50".to_string()]);
        assert!(p.runs.iter().enumerate().all(|(i, r)| r.id == i));
    }

    #[test]
    fn full_factorial_is_every_combination_last_axis_fastest() {
        let p = plan(&format!(
            "{HEAD}design = \"full-factorial\"\n\
             [[axis]]\nkey = \"a.x\"\nvalues = [1, 2, 3]\n\
             [[axis]]\nkey = \"a.y\"\nfrom = 1.0\nto = 16.0\nsteps = 5\nspacing = \"log\"\n\
             [[axis]]\nkey = \"b.oil\"\nvalues = [\"SAE-20\", \"SAE-30\"]\n"
        ))
        .unwrap();
        assert_eq!(p.runs.len(), 3 * 5 * 2);
        let ys: Vec<f64> = p.axes[1].values.iter().map(|v| number(v).unwrap()).collect();
        assert_eq!(ys, vec![1.0, 2.0, 4.0, 8.0, 16.0]);
        assert_eq!(p.runs[0].label, "a.x=1 a.y=1 b.oil=SAE-20");
        assert_eq!(p.runs[1].label, "a.x=1 a.y=1 b.oil=SAE-30");
        assert_eq!(p.runs[2].label, "a.x=1 a.y=2 b.oil=SAE-20");
        assert_eq!(p.runs[29].label, "a.x=3 a.y=16 b.oil=SAE-30");
        let mut labels: Vec<&str> = p.runs.iter().map(|r| r.label.as_str()).collect();
        labels.sort();
        labels.dedup();
        assert_eq!(labels.len(), 30, "every combination once");
    }

    #[test]
    fn explicit_points_and_percent_axes() {
        let p = plan(&format!(
            "{HEAD}design = \"points\"\n[[point]]\n[[point]]\na.x = 30.0\n\
             [[point]]\nb.oil = \"SAE-20\"\na.x = 40.0\n"
        ))
        .unwrap();
        assert_eq!(p.runs.len(), 3);
        assert_eq!(p.axes.iter().map(|a| a.key.as_str()).collect::<Vec<_>>(), vec!["a.x", "b.oil"]);
        assert_eq!(p.runs[0].label, "base");
        assert_eq!(p.cells(&p.runs[0]), vec!["10", "SAE-40"]);
        assert_eq!(p.cells(&p.runs[2]), vec!["40", "SAE-20"]);
        // Percent of the base value (a.x = 10): 50..150 %.
        let p = plan(&format!(
            "{HEAD}design = \"one-at-a-time\"\n\
             [[axis]]\nkey = \"a.x\"\nlabel = \"x\"\nfrom = 50\nto = 150\nsteps = 3\npercent_of_base = true\n"
        ))
        .unwrap();
        assert_eq!(p.axes[0].values, vec![Value::Float(5.0), Value::Float(10.0), Value::Float(15.0)]);
        assert_eq!(p.runs[1].label, "x=50%");
        // Whole-number ranges stay whole numbers.
        let p =
            plan(&format!("{HEAD}design = \"one-at-a-time\"\n[[axis]]\nkey = \"a.n\"\nfrom = 2\nto = 8\nsteps = 4\n"))
                .unwrap();
        assert_eq!(p.axes[0].values, [2, 4, 6, 8].map(Value::Integer).to_vec());
    }

    #[test]
    fn bad_grids_are_refused_naming_file_and_key() {
        let msg = |text: String| plan(&text).unwrap_err().to_string();
        let ooat = format!("{HEAD}design = \"one-at-a-time\"\n");
        let e = msg(format!("{ooat}[[axis]]\nkey = \"a.xx\"\nvalues = [1.0]\n"));
        assert!(e.contains("test-grid.toml") && e.contains("`a.xx`") && e.contains("unknown key"), "{e}");
        let e = msg(format!("{ooat}[[axis]]\nkey = \"a.x\"\nvalues = []\n"));
        assert!(e.contains("test-grid.toml") && e.contains("a.x") && e.contains("empty"), "{e}");
        let e = msg(format!("{ooat}[[axis]]\nkey = \"a.x\"\nfrom = 1.0\nto = 2.0\nsteps = 0\n"));
        assert!(e.contains("a.x") && e.contains("empty"), "{e}");
        let e = msg(format!("{ooat}[[axis]]\nkey = \"a.x\"\nvalues = [5.0, 500.0]\n"));
        assert!(
            e.contains("test-grid.toml")
                && e.contains("1 of 3 runs")
                && e.contains("`a.x` = 500")
                && e.contains("0 to 100"),
            "{e}"
        );
        let e = msg(format!("{ooat}[[axis]]\nkey = \"a.x\"\nvalus = [5.0]\n"));
        assert!(e.contains("test-grid.toml") && e.contains("unknown field `valus`"), "{e}");
        let e = msg(format!("{ooat}max_runs = 4\n[[axis]]\nkey = \"a.x\"\nfrom = 1.0\nto = 2.0\nsteps = 4\n"));
        assert!(e.contains("5 runs") && e.contains("max_runs` = 4"), "{e}");
        let e = msg(format!("{ooat}[set]\na.zz = 1\n[[axis]]\nkey = \"a.x\"\nvalues = [1.0]\n"));
        assert!(e.contains("`[set]` key `a.zz`"), "{e}");
        let e = msg(format!("{ooat}[[axis]]\nkey = \"a.x\"\nfrom = 0.0\nto = 2.0\nsteps = 3\nspacing = \"log\"\n"));
        assert!(e.contains("log"), "{e}");
        let e = msg(format!("{ooat}[[axis]]\nkey = \"b.oil\"\nvalues = [\"SAE-20\"]\npercent_of_base = true\n"));
        assert!(e.contains("numeric"), "{e}");
        let e = msg(format!("{ooat}[[point]]\na.x = 1.0\n"));
        assert!(e.contains("[[point]]"), "{e}");
        let e = msg(format!(
            "{HEAD}design = \"full-factorial\"\nmax_runs = 100\n\
             [[axis]]\nkey = \"a.x\"\nfrom = 1.0\nto = 2.0\nsteps = 1000\n"
        ));
        assert!(e.contains("1000 runs"), "{e}");
        let e = msg(format!("{ooat}[[axis]]\nkey = \"a.n\"\nfrom = 1\nto = 3\nsteps = 5\n"));
        assert!(e.contains("whole numbers"), "{e}");
    }

    #[test]
    fn shards_partition_the_grid_exactly_once() {
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        for bad in ["0/3", "4/3", "1/0", "x/2", "3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        for n in 1..=7 {
            for runs in [1usize, 6, 17, 30] {
                let mut seen = vec![0; runs];
                for k in 1..=n {
                    let s = Shard::parse(&format!("{k}/{n}")).unwrap();
                    for (id, count) in seen.iter_mut().enumerate() {
                        if s.contains(id) {
                            *count += 1;
                        }
                    }
                }
                assert!(seen.iter().all(|&c| c == 1), "n = {n}, runs = {runs}: {seen:?}");
            }
        }
    }

    const LATIN: &str = "[grid]\nbase = \"base.toml\"\ndesign = \"latin-hypercube\"\n";

    fn latin(runs: usize, seed: u64) -> Plan {
        plan(&format!(
            "{LATIN}runs = {runs}\nseed = {seed}\n\
             [[axis]]\nkey = \"a.x\"\nfrom = 0.0\nto = 100.0\n\
             [[axis]]\nkey = \"a.n\"\nfrom = 1\nto = 50\n\
             [[axis]]\nkey = \"a.y\"\nfrom = 50.0\nto = 150.0\npercent_of_base = true\n\
             [[axis]]\nkey = \"b.oil\"\nvalues = [\"SAE-20\", \"SAE-30\", \"SAE-40\", \"SAE-50\"]\n"
        ))
        .unwrap()
    }

    fn column(p: &Plan, axis: usize) -> Vec<f64> {
        p.runs.iter().map(|r| number(r.values[axis].as_ref().unwrap()).unwrap()).collect()
    }

    /// The defining property of a Latin hypercube: with n runs, each axis's
    /// range cut into n equal strata holds exactly one run in each stratum
    /// (checked by counting, independently of how the draw is made); a list
    /// axis gives each entry n / entries runs; whole-number ends give whole
    /// numbers; a percent axis scales the base (2.0) by 50-150 %.
    #[test]
    fn latin_hypercube_puts_one_run_in_every_stratum() {
        let n = 40;
        let p = latin(n, 7);
        assert_eq!(p.runs.len(), n);
        assert_eq!(p.design, Design::LatinHypercube);
        let x = column(&p, 0);
        // Four significant digits of the range: 100 -> steps of 0.1.
        assert!(x.iter().all(|v| (v * 10.0 - (v * 10.0).round()).abs() < 1e-9), "{x:?}");
        let mut strata = vec![0; n];
        for v in &x {
            assert!((0.0..100.0).contains(v), "{v}");
            strata[(v / 100.0 * n as f64) as usize] += 1;
        }
        assert!(strata.iter().all(|&c| c == 1), "{strata:?}");
        let y = column(&p, 2);
        let mut strata = vec![0; n];
        for v in &y {
            assert!((1.0..3.0).contains(v), "{v}");
            strata[((v - 1.0) / 2.0 * n as f64) as usize] += 1;
        }
        assert!(strata.iter().all(|&c| c == 1), "{strata:?}");
        assert!(p.runs.iter().all(|r| matches!(r.values[1], Some(Value::Integer(1..=50)))));
        for oil in ["SAE-20", "SAE-30", "SAE-40", "SAE-50"] {
            let count = p.runs.iter().filter(|r| r.values[3] == Some(Value::String(oil.into()))).count();
            assert_eq!(count, n / 4, "{oil}");
        }
        // Every run sets every axis, and says so in its label.
        assert!(p.runs.iter().all(|r| r.overrides.len() == 4 && r.label.contains("b.oil=")));
    }

    /// The seed fixes the designs (a grid's run ids must mean the same runs
    /// on every machine and after --resume); another seed draws others; the
    /// axes are drawn independently, so two axes are not the same permutation.
    #[test]
    fn latin_hypercube_is_fixed_by_its_seed() {
        let (a, b, c) = (latin(40, 7), latin(40, 7), latin(40, 8));
        assert_eq!(a.runs, b.runs);
        assert_ne!(column(&a, 0), column(&c, 0));
        let rank = |v: &[f64]| {
            let mut idx: Vec<usize> = (0..v.len()).collect();
            idx.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
            idx
        };
        assert_ne!(rank(&column(&a, 0)), rank(&column(&a, 2)));
        // SplitMix64's published first output for seed 0 (the reference
        // implementation, Vigna's splitmix64.c): the stream is the standard one.
        assert_eq!(SplitMix64(0).next(), 0xe220_a839_7b1d_cdaf);
    }

    #[test]
    fn latin_hypercube_input_errors_say_what_to_write() {
        let axis = "[[axis]]\nkey = \"a.x\"\nfrom = 0.0\nto = 100.0\n";
        let e = |t: &str| grid(t).unwrap_err().to_string();
        assert!(e(&format!("{LATIN}seed = 1\n{axis}")).contains("needs `grid.runs`"));
        assert!(e(&format!("{LATIN}runs = 10\n{axis}")).contains("needs `grid.seed`"));
        assert!(e(&format!("{LATIN}runs = 0\nseed = 1\n{axis}")).contains("`grid.runs` = 0"));
        let stepped = format!("{LATIN}runs = 10\nseed = 1\n{axis}steps = 4\n");
        assert!(e(&stepped).contains("`steps` does not apply"), "{}", e(&stepped));
        let reversed = format!("{LATIN}runs = 10\nseed = 1\n[[axis]]\nkey = \"a.x\"\nfrom = 5.0\nto = 1.0\n");
        assert!(e(&reversed).contains("`from` < `to`"));
        let other = format!("{HEAD}design = \"one-at-a-time\"\nruns = 10\n{axis}steps = 3\n");
        assert!(e(&other).contains("belong to `design = \"latin-hypercube\"`"), "{}", e(&other));
        // A sample outside a key's accepted range is refused before any run.
        let wide = format!("{LATIN}runs = 10\nseed = 1\n[[axis]]\nkey = \"a.x\"\nfrom = 50.0\nto = 500.0\n");
        assert!(plan(&wide).unwrap_err().to_string().contains("accepted range 0 to 100"));
    }
}
