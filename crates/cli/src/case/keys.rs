//! A registry of case-file keys: one definition per key (type, unit,
//! default, accepted range, meaning) that the parser, `--set`, the sweep's
//! axes and `docs/case-reference.md` all read, so they cannot drift apart.
//!
//! A case file is TOML; every leaf is addressed by its dotted path
//! (`skirt.clearance_um`). Parsing flattens the file, rejects any path the
//! registry does not know (suggesting the nearest known one), applies
//! `--set path=value` overrides, checks types and ranges, fills defaults and
//! converts engineering units to SI once.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};

/// What a key holds.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// A real number in the key's unit, converted to SI by `to_si`.
    Real {
        /// Smallest accepted value (inclusive), in the key's unit.
        min: f64,
        /// Largest accepted value (inclusive).
        max: f64,
        /// Factor from the key's unit to SI.
        to_si: f64,
    },
    /// A real number above 0 (0 itself refused: a length, a viscosity) and
    /// at most `max`, in the key's unit, converted to SI by `to_si`.
    Positive {
        /// Largest accepted value (inclusive).
        max: f64,
        /// Factor from the key's unit to SI.
        to_si: f64,
    },
    /// A whole number.
    Int {
        /// Smallest accepted.
        min: i64,
        /// Largest accepted.
        max: i64,
    },
    /// One of a fixed set of names.
    Choice(&'static [&'static str]),
    /// true / false.
    Bool,
    /// A path, relative to the case file's folder.
    Path,
    /// Free text (a name).
    Text,
}

/// The default of a key.
#[derive(Clone, Copy, Debug)]
pub enum Default {
    /// The key must be given.
    Required,
    /// The key may be omitted; nothing is assumed.
    None,
    /// A real default in the key's unit.
    Real(f64),
    /// An integer default.
    Int(i64),
    /// A text or choice default.
    Text(&'static str),
    /// A boolean default.
    Bool(bool),
}

/// When a key takes effect. A key given where it does not apply would be
/// silently ignored, so reading refuses it and names the key that makes it
/// apply (see [`from_flat`] for the one exception, a mode switched by `--set`).
#[derive(Clone, Copy, Debug)]
pub enum Applies {
    /// Always.
    Always,
    /// Only when the key `.0` is one of `.1`.
    When(&'static str, &'static [&'static str]),
    /// Only when the key `.0` is none of `.1`.
    Unless(&'static str, &'static [&'static str]),
    /// Only when the key `.0` is given.
    With(&'static str),
}

/// One key of a case file.
#[derive(Clone, Copy, Debug)]
pub struct KeySpec {
    /// Dotted path.
    pub path: &'static str,
    /// Type and range.
    pub kind: Kind,
    /// Unit as written in the docs ("mm", "um", "-").
    pub unit: &'static str,
    /// Default.
    pub default: Default,
    /// What it means (one sentence; estimates say so).
    pub doc: &'static str,
    /// When it takes effect.
    pub applies: Applies,
}

impl KeySpec {
    /// The key applies only when `key` is one of `values`.
    pub const fn when(mut self, key: &'static str, values: &'static [&'static str]) -> Self {
        self.applies = Applies::When(key, values);
        self
    }
    /// The key applies only when `key` is none of `values`.
    pub const fn unless(mut self, key: &'static str, values: &'static [&'static str]) -> Self {
        self.applies = Applies::Unless(key, values);
        self
    }
}

/// Where a key's value came from, in the order they override each other.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Origin {
    /// The registry's default.
    Default,
    /// The case file.
    File,
    /// A `--set` override (or a sweep axis, which is one).
    Set,
}

/// A validated value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// In SI units.
    Real(f64),
    /// Whole number.
    Int(i64),
    /// Choice or text.
    Text(String),
    /// Boolean.
    Bool(bool),
    /// Absolute path.
    Path(PathBuf),
}

/// A case read against a registry: every known key's value (SI), and where
/// each came from.
#[derive(Clone, Debug)]
pub struct Values {
    /// The file it was read from.
    pub file: PathBuf,
    values: BTreeMap<&'static str, Value>,
    given: BTreeMap<&'static str, toml::Value>,
    origins: BTreeMap<&'static str, Origin>,
}

impl Values {
    /// Real value of `path` in SI units (panics on a registry mismatch,
    /// which is a programming error caught by the tests).
    pub fn real(&self, path: &str) -> f64 {
        match self.values.get(path) {
            Some(Value::Real(v)) => *v,
            other => panic!("key {path} is not a real with a value: {other:?}"),
        }
    }
    /// Optional real value.
    pub fn real_opt(&self, path: &str) -> Option<f64> {
        match self.values.get(path) {
            Some(Value::Real(v)) => Some(*v),
            _ => None,
        }
    }
    /// Integer value.
    pub fn int(&self, path: &str) -> i64 {
        match self.values.get(path) {
            Some(Value::Int(v)) => *v,
            other => panic!("key {path} is not an integer with a value: {other:?}"),
        }
    }
    /// Text or choice value.
    pub fn text(&self, path: &str) -> &str {
        match self.values.get(path) {
            Some(Value::Text(v)) => v,
            other => panic!("key {path} is not a text with a value: {other:?}"),
        }
    }
    /// Optional text.
    pub fn text_opt(&self, path: &str) -> Option<&str> {
        match self.values.get(path) {
            Some(Value::Text(v)) => Some(v),
            _ => None,
        }
    }
    /// Boolean value.
    pub fn bool(&self, path: &str) -> bool {
        match self.values.get(path) {
            Some(Value::Bool(v)) => *v,
            other => panic!("key {path} is not a boolean with a value: {other:?}"),
        }
    }
    /// Optional path.
    pub fn path_opt(&self, path: &str) -> Option<&Path> {
        match self.values.get(path) {
            Some(Value::Path(p)) => Some(p),
            _ => None,
        }
    }
    /// Every file the case names (the values of its path keys), in key order.
    pub fn files(&self) -> Vec<&Path> {
        self.values
            .values()
            .filter_map(|v| match v {
                Value::Path(p) => Some(p.as_path()),
                _ => None,
            })
            .collect()
    }
    /// The keys as given, in the file's units (for records of a run).
    pub fn given(&self) -> &BTreeMap<&'static str, toml::Value> {
        &self.given
    }
    /// Where `path`'s value came from.
    pub fn origin(&self, path: &str) -> Origin {
        self.origins.get(path).copied().unwrap_or(Origin::Default)
    }
    /// Who to blame for `path`'s value in a message: the case file, or
    /// `--set path=value` when the value came from the command line.
    pub fn source_of(&self, path: &str) -> String {
        match (self.origin(path), self.given.get(path)) {
            (Origin::Set, Some(v)) => format!("--set {path}={}", set_text(v)),
            _ => self.file.display().to_string(),
        }
    }
}

/// A value as `--set` would write it.
fn set_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Edit distance, for "did you mean".
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

fn nearest(registry: &[KeySpec], path: &str) -> Option<&'static str> {
    registry.iter().map(|k| (distance(k.path, path), k.path)).min().filter(|(d, _)| *d <= 4).map(|(_, p)| p)
}

/// Finds a key's spec.
pub fn spec<'a>(registry: &'a [KeySpec], path: &str) -> Option<&'a KeySpec> {
    registry.iter().find(|k| k.path == path)
}

/// Parses a `--set` value the way TOML would (`1.5`, `true`, `"SAE-20"`, or
/// a bare word taken as a string).
pub fn parse_set_value(text: &str) -> toml::Value {
    let snippet = format!("v = {text}");
    match toml::from_str::<toml::Table>(&snippet) {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| toml::Value::String(text.to_string())),
        Err(_) => toml::Value::String(text.to_string()),
    }
}

fn type_name(kind: &Kind) -> String {
    match kind {
        Kind::Real { .. } | Kind::Positive { .. } => "a number".into(),
        Kind::Int { .. } => "a whole number".into(),
        Kind::Choice(c) => format!("one of {}", c.join(", ")),
        Kind::Bool => "true or false".into(),
        Kind::Path => "a file path (string)".into(),
        Kind::Text => "a string".into(),
    }
}

/// A range bound as a reader takes it in: `1e12`, not thirteen digits, and
/// `1e-300`, not three hundred.
fn bound(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn accepted(kind: &Kind) -> String {
    match kind {
        Kind::Real { min, max, .. } => format!("accepted range {} to {}", bound(*min), bound(*max)),
        Kind::Positive { max, .. } => format!("must be positive, at most {}", bound(*max)),
        Kind::Int { min, max } => format!("accepted range {min} to {max}"),
        other => format!("must be {}", type_name(other)),
    }
}

/// Validates one given value against its spec; `source` says where it came
/// from (the case file, or the `--set` that overrode it).
fn check(file: &Path, source: &Source, spec: &KeySpec, v: &toml::Value) -> Result<Value> {
    let bad = |what: &dyn std::fmt::Display| match source {
        Source::File => anyhow!("{}: `{}` = {}: {what}", file.display(), spec.path, v),
        Source::Set { file_value } => {
            let was = match file_value {
                Some(f) => format!("instead of the {f} of {}", file.display()),
                None => format!("on top of {}", file.display()),
            };
            anyhow!("--set {}={}: {what} (given {was})", spec.path, set_text(v))
        }
    };
    match spec.kind {
        Kind::Real { to_si, .. } | Kind::Positive { to_si, .. } => {
            let x = match v {
                toml::Value::Float(f) => *f,
                toml::Value::Integer(i) => *i as f64,
                _ => return Err(bad(&format_args!("must be {} in {}", type_name(&spec.kind), spec.unit))),
            };
            if !x.is_finite() {
                return Err(bad(&format_args!("not finite; {} {}", accepted(&spec.kind), spec.unit)));
            }
            let inside = match spec.kind {
                Kind::Positive { max, .. } => x > 0.0 && x <= max,
                Kind::Real { min, max, .. } => x >= min && x <= max,
                _ => unreachable!("real kinds only"),
            };
            if !inside {
                return Err(bad(&format_args!("out of range; {} {}", accepted(&spec.kind), spec.unit)));
            }
            Ok(Value::Real(x * to_si))
        }
        Kind::Int { min, max } => {
            let toml::Value::Integer(i) = v else {
                return Err(bad(&format_args!("must be {}", type_name(&spec.kind))));
            };
            if *i < min || *i > max {
                return Err(bad(&format_args!("out of range; {}", accepted(&spec.kind))));
            }
            Ok(Value::Int(*i))
        }
        Kind::Choice(choices) => {
            let toml::Value::String(s) = v else {
                return Err(bad(&format_args!("must be {}", type_name(&spec.kind))));
            };
            if !choices.contains(&s.as_str()) {
                return Err(bad(&format_args!("not accepted; {}", type_name(&spec.kind))));
            }
            Ok(Value::Text(s.clone()))
        }
        Kind::Bool => match v {
            toml::Value::Boolean(b) => Ok(Value::Bool(*b)),
            _ => Err(bad(&"must be true or false")),
        },
        Kind::Text => match v {
            toml::Value::String(s) => Ok(Value::Text(s.clone())),
            _ => Err(bad(&"must be a string")),
        },
        Kind::Path => match v {
            toml::Value::String(s) => {
                let p = Path::new(s);
                Ok(Value::Path(if p.is_absolute() {
                    p.to_path_buf()
                } else {
                    file.parent().unwrap_or(Path::new(".")).join(p)
                }))
            }
            _ => Err(bad(&"must be a file path (string)")),
        },
    }
}

/// Where a given value came from, for [`check`]'s message.
enum Source {
    File,
    /// A `--set`, with the file's value it replaced.
    Set {
        file_value: Option<toml::Value>,
    },
}

/// Reads `file` against `registry`, with `overrides` (`path`, value text)
/// applied on top, as `--set` does (an engine case: an unknown key points
/// to docs/case-reference.md).
pub fn read(registry: &'static [KeySpec], file: &Path, overrides: &[(String, String)]) -> Result<Values> {
    read_documented(registry, CASE_REFERENCE, file, overrides)
}

/// The page an engine case's unknown key points to.
const CASE_REFERENCE: &str = "docs/case-reference.md";

/// [`read`] for a registry documented on the page `doc` (the page an
/// unknown key's message points to).
pub fn read_documented(
    registry: &'static [KeySpec],
    doc: &str,
    file: &Path,
    overrides: &[(String, String)],
) -> Result<Values> {
    let text = std::fs::read_to_string(file).with_context(|| format!("cannot read {}", file.display()))?;
    let table: toml::Table =
        toml::from_str(&text).map_err(|e| anyhow!("{}: {}", file.display(), e.to_string().trim_end()))?;
    let mut flat = Vec::new();
    pfric_sweep::flatten("", &table, &mut flat);
    let mut flat: Vec<(String, toml::Value, Origin)> = flat.into_iter().map(|(p, v)| (p, v, Origin::File)).collect();
    let mut replaced = BTreeMap::new();
    for (path, value) in overrides {
        let parsed = parse_set_value(value);
        match flat.iter_mut().find(|(p, _, _)| p == path) {
            Some(slot) => {
                if slot.2 == Origin::File {
                    replaced.insert(path.clone(), slot.1.clone());
                }
                slot.1 = parsed;
                slot.2 = Origin::Set;
            }
            None => flat.push((path.clone(), parsed, Origin::Set)),
        }
    }
    validate(registry, doc, file, flat, &replaced)
}

/// Validates flattened `(path, value)` pairs, all from `file`.
pub fn from_flat(registry: &'static [KeySpec], file: &Path, flat: Vec<(String, toml::Value)>) -> Result<Values> {
    let flat = flat.into_iter().map(|(p, v)| (p, v, Origin::File)).collect();
    validate(registry, CASE_REFERENCE, file, flat, &BTreeMap::new())
}

/// The text of a governing key's value, as the conditions of [`Applies`] name it.
fn condition_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A key given where it does not apply is an error, unless the key that
/// governs it was switched at a later layer than the key was given: the
/// case file's keys of one mode lie dormant when `--set` (or a sweep axis)
/// switches the mode, so one case file serves both modes.
fn check_applies(
    registry: &'static [KeySpec],
    file: &Path,
    given: &BTreeMap<&'static str, toml::Value>,
    origins: &BTreeMap<&'static str, Origin>,
) -> Result<()> {
    for spec in registry {
        let Some(v) = given.get(spec.path) else { continue };
        let governor = match spec.applies {
            Applies::Always => continue,
            Applies::When(k, _) | Applies::Unless(k, _) | Applies::With(k) => k,
        };
        let gspec = self::spec(registry, governor).expect("conditions name registry keys");
        let gvalue = given.get(governor).cloned().or_else(|| default_toml(gspec));
        let applies = match (spec.applies, &gvalue) {
            (Applies::When(_, values), Some(g)) => values.contains(&condition_text(g).as_str()),
            (Applies::When(..), None) => false,
            (Applies::Unless(_, values), Some(g)) => !values.contains(&condition_text(g).as_str()),
            (Applies::Unless(..), None) => true,
            (Applies::With(_), _) => given.contains_key(governor),
            (Applies::Always, _) => true,
        };
        let origin = origins.get(spec.path).copied().unwrap_or(Origin::Default);
        let gorigin = origins.get(governor).copied().unwrap_or(Origin::Default);
        if applies || gorigin > origin {
            continue;
        }
        let whence = match origin {
            Origin::Set => format!("--set {}={}", spec.path, set_text(v)),
            _ => format!("{}: `{}` = {v}", file.display(), spec.path),
        };
        let now = match (&gvalue, gorigin) {
            (None, _) => format!("`{governor}` is not given"),
            (Some(g), Origin::Default) => format!("`{governor}` is {g}, its default"),
            (Some(g), Origin::File) => format!("{} has `{governor}` = {g}", file.display()),
            (Some(g), Origin::Set) => format!("--set {governor}={}", set_text(g)),
        };
        bail!("{whence}: does not apply: {} ({now}); remove it or set `{governor}`", applies_text(&spec.applies));
    }
    Ok(())
}

/// "used only with `key = ...`" for a condition.
fn applies_text(a: &Applies) -> String {
    let list = |values: &[&str]| values.iter().map(|v| format!("\"{v}\"")).collect::<Vec<_>>().join(" or ");
    match a {
        Applies::Always => "always used".into(),
        Applies::When(k, values) => format!("used only with `{k}` = {}", list(values)),
        Applies::Unless(k, values) => format!("not used with `{k}` = {}", list(values)),
        Applies::With(k) => format!("used only with `{k}` given"),
    }
}

/// A key's default as the TOML value a file would give.
fn default_toml(spec: &KeySpec) -> Option<toml::Value> {
    match spec.default {
        Default::Real(x) => Some(toml::Value::Float(x)),
        Default::Int(i) => Some(toml::Value::Integer(i)),
        Default::Text(t) => Some(toml::Value::String(t.to_string())),
        Default::Bool(b) => Some(toml::Value::Boolean(b)),
        Default::Required | Default::None => None,
    }
}

fn validate(
    registry: &'static [KeySpec],
    doc: &str,
    file: &Path,
    flat: Vec<(String, toml::Value, Origin)>,
    replaced: &BTreeMap<String, toml::Value>,
) -> Result<Values> {
    let mut given = BTreeMap::new();
    let mut origins = BTreeMap::new();
    for (path, v, origin) in flat {
        let Some(spec) = spec(registry, &path) else {
            let hint = nearest(registry, &path).map(|n| format!("; did you mean `{n}`?")).unwrap_or_default();
            match origin {
                Origin::Set => {
                    bail!("--set {path}: unknown key `{path}` of the case {}{hint} (see {doc})", file.display())
                }
                _ => bail!("{}: unknown key `{path}`{hint} (see {doc})", file.display()),
            }
        };
        given.insert(spec.path, v);
        origins.insert(spec.path, origin);
    }
    let mut values = BTreeMap::new();
    for spec in registry {
        let value = match given.get(spec.path) {
            Some(v) => {
                let source = match origins.get(spec.path) {
                    Some(Origin::Set) => Source::Set { file_value: replaced.get(spec.path).cloned() },
                    _ => Source::File,
                };
                Some(check(file, &source, spec, v)?)
            }
            None => match spec.default {
                Default::Required => bail!(
                    "{}: `{}` is missing; it is required ({} {}: {})",
                    file.display(),
                    spec.path,
                    type_name(&spec.kind),
                    spec.unit,
                    spec.doc
                ),
                Default::None => None,
                Default::Real(x) => match spec.kind {
                    Kind::Real { to_si, .. } => Some(Value::Real(x * to_si)),
                    _ => unreachable!("real default on a non-real key {}", spec.path),
                },
                Default::Int(i) => Some(Value::Int(i)),
                Default::Text(t) => Some(Value::Text(t.to_string())),
                Default::Bool(b) => Some(Value::Bool(b)),
            },
        };
        if let Some(v) = value {
            values.insert(spec.path, v);
        }
    }
    check_applies(registry, file, &given, &origins)?;
    Ok(Values { file: file.to_path_buf(), values, given, origins })
}

fn default_text(spec: &KeySpec) -> String {
    match spec.default {
        Default::Required => "required".into(),
        Default::None => "(none)".into(),
        Default::Real(x) => format!("{x}"),
        Default::Int(i) => format!("{i}"),
        Default::Text(t) => format!("`{t}`"),
        Default::Bool(b) => format!("{b}"),
    }
}

/// The Markdown reference of a registry (docs/case-reference.md is this text).
pub fn reference_markdown(title: &str, intro: &str, registry: &[KeySpec]) -> String {
    reference_markdown_with_notes(title, intro, registry, &[], "")
}

/// What a reference page says about one section of its file, besides the
/// keys' table.
pub struct SectionNote {
    /// The section (`gap` for `[gap]`).
    pub section: &'static str,
    /// Added to the section's heading (" (required)").
    pub heading: &'static str,
    /// Paragraphs after the section's table (Markdown, may be empty).
    pub text: &'static str,
}

/// [`reference_markdown`] with prose of its own per section and a closing
/// part (`outro`, Markdown) after the last section (docs/film-file.md).
pub fn reference_markdown_with_notes(
    title: &str,
    intro: &str,
    registry: &[KeySpec],
    notes: &[SectionNote],
    outro: &str,
) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# {title}\n\n{intro}\n");
    let mut section = "";
    let note = |sec: &str| notes.iter().find(|n| n.section == sec);
    let close = |out: &mut String, sec: &str| {
        if let Some(n) = note(sec).filter(|n| !n.text.is_empty()) {
            let _ = writeln!(out, "\n{}", n.text.trim_end());
        }
    };
    for spec in registry {
        let sec = spec.path.split('.').next().unwrap_or("");
        if sec != section {
            close(&mut out, section);
            section = sec;
            let heading = note(sec).map_or("", |n| n.heading);
            let _ = writeln!(
                out,
                "\n## `[{sec}]`{heading}\n\n| key | unit | default | accepted | meaning |\n|---|---|---|---|---|"
            );
        }
        let acc = match spec.kind {
            Kind::Real { min, max, .. } => format!("{} to {}", bound(min), bound(max)),
            Kind::Positive { max, .. } => format!("above 0, at most {}", bound(max)),
            Kind::Int { min, max } => format!("{min} to {max}"),
            Kind::Choice(c) => c.iter().map(|x| format!("`{x}`")).collect::<Vec<_>>().join(", "),
            Kind::Bool => "true, false".into(),
            Kind::Path => "file path".into(),
            Kind::Text => "text".into(),
        };
        let key = spec.path.split_once('.').map_or(spec.path, |(_, k)| k);
        let when = match spec.applies {
            Applies::Always => String::new(),
            a => {
                let t = applies_text(&a);
                format!(" {}{}.", t[..1].to_uppercase(), &t[1..])
            }
        };
        let _ = writeln!(out, "| `{key}` | {} | {} | {acc} | {}{when} |", spec.unit, default_text(spec), spec.doc);
    }
    close(&mut out, section);
    if !outro.is_empty() {
        let _ = writeln!(out, "\n{}", outro.trim_end());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    static KEYS: &[KeySpec] = &[
        KeySpec {
            path: "a.length_mm",
            kind: Kind::Real { min: 0.0, max: 10.0, to_si: 1e-3 },
            unit: "mm",
            default: Default::Required,
            doc: "a length",
            applies: Applies::Always,
        },
        KeySpec {
            path: "a.n",
            kind: Kind::Int { min: 1, max: 9 },
            unit: "-",
            default: Default::Int(3),
            doc: "a count",
            applies: Applies::Always,
        },
        KeySpec {
            path: "b.mode",
            kind: Kind::Choice(&["x", "y"]),
            unit: "-",
            default: Default::Text("x"),
            doc: "a mode",
            applies: Applies::Always,
        },
    ];

    static CONDITIONAL: &[KeySpec] = &[
        KeySpec {
            path: "m.mode",
            kind: Kind::Choice(&["x", "y"]),
            unit: "-",
            default: Default::Text("x"),
            doc: "a mode",
            applies: Applies::Always,
        },
        KeySpec {
            path: "m.y_only",
            kind: Kind::Real { min: 0.0, max: 1.0, to_si: 1.0 },
            unit: "-",
            default: Default::None,
            doc: "used in mode y",
            applies: Applies::When("m.mode", &["y"]),
        },
    ];

    fn read_conditional(text: &str, sets: &[(&str, &str)]) -> Result<Values> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.toml");
        std::fs::write(&p, text).unwrap();
        let sets: Vec<(String, String)> = sets.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
        read(CONDITIONAL, &p, &sets)
    }

    /// A key that does not apply is refused where it was given, naming the
    /// key that governs it; a file's key of one mode lies dormant when a
    /// `--set` switches the mode.
    #[test]
    fn keys_that_do_not_apply() {
        let e = read_conditional("[m]\ny_only = 0.5\n", &[]).unwrap_err().to_string();
        assert!(
            e.contains("m.toml") && e.contains("`m.y_only`") && e.contains("`m.mode` is \"x\", its default"),
            "{e}"
        );
        let e = read_conditional("[m]\nmode = \"x\"\n", &[("m.y_only", "0.5")]).unwrap_err().to_string();
        assert!(e.starts_with("--set m.y_only=0.5: does not apply") && e.contains("m.toml has `m.mode`"), "{e}");
        assert!(read_conditional("[m]\nmode = \"y\"\ny_only = 0.5\n", &[]).is_ok());
        // Dormant: the file's y key under a --set that leaves mode y.
        let v = read_conditional("[m]\nmode = \"y\"\ny_only = 0.5\n", &[("m.mode", "x")]).unwrap();
        assert_eq!(v.origin("m.mode"), Origin::Set);
        assert_eq!(v.origin("m.y_only"), Origin::File);
    }

    fn read_str(text: &str, sets: &[(&str, &str)]) -> Result<Values> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.toml");
        std::fs::write(&p, text).unwrap();
        let sets: Vec<(String, String)> = sets.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
        read(KEYS, &p, &sets)
    }

    #[test]
    fn values_defaults_units_and_overrides() {
        let v = read_str("[a]\nlength_mm = 2.5\n", &[]).unwrap();
        assert!((v.real("a.length_mm") - 2.5e-3).abs() < 1e-18);
        assert_eq!(v.int("a.n"), 3);
        assert_eq!(v.text("b.mode"), "x");
        let v = read_str("[a]\nlength_mm = 2.5\n", &[("a.n", "7"), ("b.mode", "y")]).unwrap();
        assert_eq!(v.int("a.n"), 7);
        assert_eq!(v.text("b.mode"), "y");
    }

    #[test]
    fn errors_name_file_key_and_range() {
        let e = read_str("[a]\nlength_mm = 20\n", &[]).unwrap_err().to_string();
        assert!(e.contains("c.toml") && e.contains("a.length_mm") && e.contains("0 to 10"), "{e}");
        let e = read_str("[a]\nlenght_mm = 2\n", &[]).unwrap_err().to_string();
        assert!(e.contains("unknown key `a.lenght_mm`") && e.contains("did you mean `a.length_mm`"), "{e}");
        let e = read_str("[a]\nn = 2\n", &[]).unwrap_err().to_string();
        assert!(e.contains("`a.length_mm` is missing"), "{e}");
        let e = read_str("[a]\nlength_mm = 2\n[b]\nmode = \"z\"\n", &[]).unwrap_err().to_string();
        assert!(e.contains("b.mode") && e.contains("one of x, y"), "{e}");
        let e = read_str("[a]\nlength_mm = 2\n", &[("a.n", "1.5")]).unwrap_err().to_string();
        assert!(e.contains("a.n") && e.contains("whole number"), "{e}");
        // A --set is blamed on the --set, with the file's value it replaced.
        let e = read_str("[a]\nlength_mm = 2\n", &[("a.length_mm", "20")]).unwrap_err().to_string();
        assert!(e.starts_with("--set a.length_mm=20: out of range") && e.contains("instead of the 2 of"), "{e}");
        let e = read_str("[a]\nlength_mm = inf\n", &[]).unwrap_err().to_string();
        assert!(e.contains("`a.length_mm` = inf: not finite"), "{e}");
    }
}
