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
        Kind::Real { .. } => "a number".into(),
        Kind::Int { .. } => "a whole number".into(),
        Kind::Choice(c) => format!("one of {}", c.join(", ")),
        Kind::Bool => "true or false".into(),
        Kind::Path => "a file path (string)".into(),
        Kind::Text => "a string".into(),
    }
}

fn accepted(kind: &Kind) -> String {
    match kind {
        Kind::Real { min, max, .. } => format!("accepted range {min} to {max}"),
        Kind::Int { min, max } => format!("accepted range {min} to {max}"),
        other => format!("must be {}", type_name(other)),
    }
}

/// Validates one given value against its spec.
fn check(file: &Path, spec: &KeySpec, v: &toml::Value) -> Result<Value> {
    let bad = |what: &dyn std::fmt::Display| anyhow!("{}: `{}` = {}: {what}", file.display(), spec.path, v);
    match spec.kind {
        Kind::Real { min, max, to_si } => {
            let x = match v {
                toml::Value::Float(f) => *f,
                toml::Value::Integer(i) => *i as f64,
                _ => return Err(bad(&format_args!("must be {} in {}", type_name(&spec.kind), spec.unit))),
            };
            if !(x.is_finite() && x >= min && x <= max) {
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

/// Reads `file` against `registry`, with `overrides` (`path`, value text)
/// applied on top, as `--set` does.
pub fn read(registry: &'static [KeySpec], file: &Path, overrides: &[(String, String)]) -> Result<Values> {
    let text = std::fs::read_to_string(file).with_context(|| format!("cannot read {}", file.display()))?;
    let table: toml::Table =
        toml::from_str(&text).map_err(|e| anyhow!("{}: {}", file.display(), e.to_string().trim_end()))?;
    let mut flat = Vec::new();
    flatten("", &table, &mut flat);
    for (path, value) in overrides {
        let parsed = parse_set_value(value);
        match flat.iter_mut().find(|(p, _)| p == path) {
            Some(slot) => slot.1 = parsed,
            None => flat.push((path.clone(), parsed)),
        }
    }
    from_flat(registry, file, flat)
}

/// Validates flattened `(path, value)` pairs.
pub fn from_flat(registry: &'static [KeySpec], file: &Path, flat: Vec<(String, toml::Value)>) -> Result<Values> {
    let mut given = BTreeMap::new();
    for (path, v) in flat {
        let Some(spec) = spec(registry, &path) else {
            let hint = nearest(registry, &path).map(|n| format!("; did you mean `{n}`?")).unwrap_or_default();
            bail!("{}: unknown key `{path}`{hint} (see docs/case-reference.md)", file.display());
        };
        given.insert(spec.path, v);
    }
    let mut values = BTreeMap::new();
    for spec in registry {
        let value = match given.get(spec.path) {
            Some(v) => Some(check(file, spec, v)?),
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
    Ok(Values { file: file.to_path_buf(), values, given })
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
    let mut out = String::new();
    let _ = writeln!(out, "# {title}\n\n{intro}\n");
    let mut section = "";
    for spec in registry {
        let sec = spec.path.split('.').next().unwrap_or("");
        if sec != section {
            section = sec;
            let _ =
                writeln!(out, "\n## `[{sec}]`\n\n| key | unit | default | accepted | meaning |\n|---|---|---|---|---|");
        }
        let acc = match spec.kind {
            Kind::Real { min, max, .. } => format!("{min} to {max}"),
            Kind::Int { min, max } => format!("{min} to {max}"),
            Kind::Choice(c) => c.iter().map(|x| format!("`{x}`")).collect::<Vec<_>>().join(", "),
            Kind::Bool => "true, false".into(),
            Kind::Path => "file path".into(),
            Kind::Text => "text".into(),
        };
        let key = spec.path.split_once('.').map_or(spec.path, |(_, k)| k);
        let _ = writeln!(out, "| `{key}` | {} | {} | {acc} | {} |", spec.unit, default_text(spec), spec.doc);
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
        },
        KeySpec {
            path: "a.n",
            kind: Kind::Int { min: 1, max: 9 },
            unit: "-",
            default: Default::Int(3),
            doc: "a count",
        },
        KeySpec {
            path: "b.mode",
            kind: Kind::Choice(&["x", "y"]),
            unit: "-",
            default: Default::Text("x"),
            doc: "a mode",
        },
    ];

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
    }
}
