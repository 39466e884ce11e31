//! The sensitivity table of a one-at-a-time sweep (the thesis's Fig. 4.39):
//! for each axis, a chosen total figure (friction work) and its parts at
//! each step from the 0 % to the 100 % end of the axis's range, their
//! change relative to the base run, and the axes ranked by the size of
//! their effect (largest minus smallest total along the axis).
//!
//! Rows are looked up by run id, so the table does not depend on the order
//! of `sweep.csv`.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use crate::error::SweepError;
use crate::grid::Design;
use crate::store::{csv_line, write_atomic, Manifest, Table, STATUS_OK};

/// Which figures the table reports.
#[derive(Debug, Clone)]
pub struct Measure {
    /// The figure axes are ranked by (e.g. `friction_work_j`).
    pub total: String,
    /// Its parts, reported beside it (e.g. hydrodynamic and contact).
    pub parts: Vec<String>,
    /// Unit of the figures, for headings ("J").
    pub unit: String,
    /// A text column whose non-empty cells are listed under their axis's
    /// table in `sensitivity.md` (e.g. a run re-run on a finer grid), so a
    /// number that came about differently from its neighbours says so.
    pub note: Option<String>,
}

/// One run's figures in the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Run id.
    pub run_id: usize,
    /// `ok`, `failed`, or `missing` (no row).
    pub status: String,
    /// The total figure (`None` unless the run is ok and has it).
    pub total: Option<f64>,
    /// The parts, in [`Measure::parts`] order.
    pub parts: Vec<Option<f64>>,
    /// Total relative to the base run's, percent.
    pub change_pct: Option<f64>,
    /// The run's [`Measure::note`] cell (empty: none).
    pub note: String,
}

/// One step of an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Position along the axis, 0-based.
    pub step: usize,
    /// 100 * step / (steps - 1): 0 at the first value, 100 at the last.
    pub percent_of_range: f64,
    /// The value as written in `sweep.csv`.
    pub value: String,
    /// Its number, if the value is one.
    pub number: Option<f64>,
    /// The run's figures.
    pub point: Point,
}

/// One axis of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisEffect {
    /// Axis index in the grid.
    pub axis: usize,
    /// Case key.
    pub key: String,
    /// Label.
    pub label: String,
    /// 1 = largest effect.
    pub rank: usize,
    /// The steps, 0 % to 100 % of the range.
    pub steps: Vec<Step>,
    /// Largest minus smallest total over the axis's ok steps.
    pub effect: Option<f64>,
    /// The effect as a percentage of the base total.
    pub effect_pct: Option<f64>,
}

/// The sensitivity table.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// The figures reported.
    pub measure: Measure,
    /// The base run.
    pub base: Point,
    /// Axes, largest effect first.
    pub axes: Vec<AxisEffect>,
}

impl PartialEq for Measure {
    fn eq(&self, o: &Self) -> bool {
        self.total == o.total && self.parts == o.parts && self.unit == o.unit && self.note == o.note
    }
}

fn point(table: &Table, rows: &HashMap<usize, usize>, id: usize, measure: &Measure, base: Option<f64>) -> Point {
    let Some(&r) = rows.get(&id) else {
        return Point {
            run_id: id,
            status: "missing".into(),
            total: None,
            parts: vec![None; measure.parts.len()],
            change_pct: None,
            note: String::new(),
        };
    };
    let status = table.get(r, "status").to_string();
    let ok = status == STATUS_OK;
    let num = |name: &str| if ok { table.get(r, name).parse::<f64>().ok().filter(|x| x.is_finite()) } else { None };
    let total = num(&measure.total);
    let change_pct = match (total, base) {
        (Some(t), Some(b)) if b != 0.0 => Some((t - b) / b * 100.0),
        _ => None,
    };
    let note = measure.note.as_deref().map(|c| table.get(r, c).trim().to_string()).unwrap_or_default();
    Point { run_id: id, status, total, parts: measure.parts.iter().map(|p| num(p)).collect(), change_pct, note }
}

/// The table of a one-at-a-time sweep from its manifest and rows.
pub fn sensitivity(manifest: &Manifest, table: &Table, measure: &Measure) -> Result<Sensitivity, SweepError> {
    if manifest.design != Design::OneAtATime {
        return Err(SweepError::Request(format!(
            "a sensitivity table needs a one-at-a-time sweep; this one is {}",
            manifest.design.name()
        )));
    }
    for name in std::iter::once(&measure.total).chain(&measure.parts) {
        if table.column(name).is_none() {
            return Err(SweepError::Request(format!("sweep.csv has no column `{name}` for the sensitivity table")));
        }
    }
    let rows: HashMap<usize, usize> = (0..table.rows.len()).filter_map(|r| table.id(r).map(|id| (id, r))).collect();
    let base_run = manifest.runs.iter().find(|r| r.axis.is_none()).map(|r| r.id).unwrap_or(0);
    let base = point(table, &rows, base_run, measure, None);
    let base_total = base.total;
    let base = Point { change_pct: base_total.map(|_| 0.0), ..base };
    let mut axes: Vec<AxisEffect> = manifest
        .axes
        .iter()
        .enumerate()
        .map(|(a, axis)| {
            let n = axis.values.len();
            let mut steps: Vec<Step> = manifest
                .runs
                .iter()
                .filter(|r| r.axis == Some(a))
                .map(|r| {
                    let s = r.step.unwrap_or(0);
                    let value = axis.values.get(s).cloned().unwrap_or_default();
                    Step {
                        step: s,
                        percent_of_range: if n > 1 { 100.0 * s as f64 / (n - 1) as f64 } else { 0.0 },
                        number: value.parse().ok(),
                        value,
                        point: point(table, &rows, r.id, measure, base_total),
                    }
                })
                .collect();
            steps.sort_by_key(|s| s.step);
            let totals: Vec<f64> = steps.iter().filter_map(|s| s.point.total).collect();
            let effect = (!totals.is_empty()).then(|| {
                totals.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                    - totals.iter().cloned().fold(f64::INFINITY, f64::min)
            });
            let effect_pct = match (effect, base_total) {
                (Some(e), Some(b)) if b != 0.0 => Some(e / b.abs() * 100.0),
                _ => None,
            };
            AxisEffect { axis: a, key: axis.key.clone(), label: axis.label.clone(), rank: 0, steps, effect, effect_pct }
        })
        .collect();
    // Largest effect first; axes without one last; ties in grid order.
    axes.sort_by(|x, y| match (x.effect, y.effect) {
        (Some(a), Some(b)) => b.total_cmp(&a).then(x.axis.cmp(&y.axis)),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => x.axis.cmp(&y.axis),
    });
    for (i, a) in axes.iter_mut().enumerate() {
        a.rank = i + 1;
    }
    Ok(Sensitivity { measure: measure.clone(), base, axes })
}

fn opt(x: Option<f64>) -> String {
    x.map(|v| format!("{v}")).unwrap_or_default()
}

fn fixed(x: Option<f64>, digits: usize) -> String {
    x.map(|v| format!("{v:.digits$}")).unwrap_or_else(|| "-".into())
}

impl Sensitivity {
    /// `sensitivity.csv`: the base row, then every step of every axis in rank order.
    pub fn to_csv(&self) -> Vec<u8> {
        let m = &self.measure;
        let mut header: Vec<String> =
            ["rank", "axis", "key", "step", "percent_of_range", "value", "run_id", "status"].map(String::from).to_vec();
        header.push(m.total.clone());
        header.extend(m.parts.iter().cloned());
        header.push("change_pct".into());
        let mut out = csv_line(&header);
        let mut line = |lead: [String; 6], p: &Point| {
            let mut cells: Vec<String> = lead.to_vec();
            cells.push(p.run_id.to_string());
            cells.push(p.status.clone());
            cells.push(opt(p.total));
            cells.extend(p.parts.iter().map(|x| opt(*x)));
            cells.push(opt(p.change_pct));
            out.extend(csv_line(&cells));
        };
        line(["".into(), "base".into(), "".into(), "".into(), "".into(), "".into()], &self.base);
        for a in &self.axes {
            for s in &a.steps {
                line(
                    [
                        a.rank.to_string(),
                        a.label.clone(),
                        a.key.clone(),
                        s.step.to_string(),
                        format!("{}", s.percent_of_range),
                        s.value.clone(),
                    ],
                    &s.point,
                );
            }
        }
        out
    }

    /// `sensitivity.md`: the ranking, then one table per axis.
    pub fn to_markdown(&self, title: &str) -> String {
        let m = &self.measure;
        let u = &m.unit;
        let mut out = String::new();
        let _ = writeln!(out, "# Sensitivity: {title}\n");
        let _ = writeln!(
            out,
            "One-at-a-time sweep: each parameter moved over its range with the others at the base case. \
             `{}` per cycle in {u}; the effect is the largest minus the smallest value along the range.\n",
            m.total
        );
        match self.base.total {
            Some(t) => {
                let parts: Vec<String> =
                    m.parts.iter().zip(&self.base.parts).map(|(n, x)| format!("{n} {}", fixed(*x, 4))).collect();
                let _ = writeln!(
                    out,
                    "Base case (run {}): {} = {t:.4} {u} ({}).\n",
                    self.base.run_id,
                    m.total,
                    parts.join(", ")
                );
            }
            None => {
                let _ = writeln!(
                    out,
                    "Base case (run {}): {}; changes relative to it are not available.\n",
                    self.base.run_id, self.base.status
                );
            }
        }
        let _ = writeln!(
            out,
            "| rank | parameter | key | 0 % of range | 100 % of range | {t} at 0 % ({u}) | {t} at 100 % ({u}) | change at 0 % | change at 100 % | effect ({u}) | effect (% of base) |",
            t = m.total
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|---|");
        for a in &self.axes {
            let (first, last) = (a.steps.first(), a.steps.last());
            let val = |s: Option<&Step>| s.map(|s| s.value.clone()).unwrap_or_default();
            let tot = |s: Option<&Step>| fixed(s.and_then(|s| s.point.total), 4);
            let chg = |s: Option<&Step>| {
                s.and_then(|s| s.point.change_pct).map(|c| format!("{c:+.1} %")).unwrap_or_else(|| "-".into())
            };
            let _ = writeln!(
                out,
                "| {} | {} | `{}` | {} | {} | {} | {} | {} | {} | {} | {} |",
                a.rank,
                a.label,
                a.key,
                val(first),
                val(last),
                tot(first),
                tot(last),
                chg(first),
                chg(last),
                fixed(a.effect, 4),
                a.effect_pct.map(|e| format!("{e:.1} %")).unwrap_or_else(|| "-".into())
            );
        }
        for a in &self.axes {
            let _ = writeln!(out, "\n## {}. {} (`{}`)\n", a.rank, a.label, a.key);
            let mut head = format!("| % of range | value | run | status | {} ({u}) |", m.total);
            let mut rule = "|---|---|---|---|---|".to_string();
            for p in &m.parts {
                let _ = write!(head, " {p} ({u}) |");
                rule.push_str("---|");
            }
            head.push_str(" change |");
            rule.push_str("---|");
            let _ = writeln!(out, "{head}\n{rule}");
            for s in &a.steps {
                let mut line = format!(
                    "| {:.0} | {} | {} | {} | {} |",
                    s.percent_of_range,
                    s.value,
                    s.point.run_id,
                    s.point.status,
                    fixed(s.point.total, 4)
                );
                for x in &s.point.parts {
                    let _ = write!(line, " {} |", fixed(*x, 4));
                }
                let _ = write!(
                    line,
                    " {} |",
                    s.point.change_pct.map(|c| format!("{c:+.1} %")).unwrap_or_else(|| "-".into())
                );
                let _ = writeln!(out, "{line}");
            }
            let notes: Vec<&Step> = a.steps.iter().filter(|s| !s.point.note.is_empty()).collect();
            if let (Some(column), false) = (&m.note, notes.is_empty()) {
                let _ = writeln!(out, "\nNotes (`{column}`):\n");
                for s in notes {
                    let _ =
                        writeln!(out, "- run {} ({}): {}", s.point.run_id, s.value, s.point.note.replace('\n', " "));
                }
            }
        }
        out
    }

    /// Writes `sensitivity.csv` and `sensitivity.md` into `dir`.
    pub fn write(&self, dir: &Path, title: &str) -> Result<(), SweepError> {
        write_atomic(&dir.join("sensitivity.csv"), &self.to_csv())?;
        write_atomic(&dir.join("sensitivity.md"), self.to_markdown(title).as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exec::{run, Figure, Figures, Options, Quiet};
    use crate::grid::{CaseKeys, Grid, RunSpec, Shard};
    use toml::Value;

    struct Keys;
    impl CaseKeys for Keys {
        fn base_value(&self, key: &str) -> Result<Option<Value>, String> {
            Ok(Some(match key {
                "o.grade" => Value::String("B".into()),
                _ => Value::Float(2.0),
            }))
        }
        fn check(&self, _: &[(String, Value)]) -> Result<Vec<std::path::PathBuf>, String> {
            Ok(Vec::new())
        }
    }

    /// w = hydro + contact; hydro = x, contact = 4 / y; grade C fails.
    fn model(run: &RunSpec) -> Result<Figures, String> {
        let x = match &run.values[0] {
            Some(Value::Float(f)) => *f,
            _ => 2.0,
        };
        let y = match &run.values[1] {
            Some(Value::Float(f)) => *f,
            _ => 2.0,
        };
        let grade = match &run.values[2] {
            Some(Value::String(s)) => s.clone(),
            _ => "B".into(),
        };
        if grade == "C" {
            return Err("no such oil".into());
        }
        let (h, c) = (x + if grade == "A" { 0.5 } else { 0.0 }, 4.0 / y);
        let note = if x == 3.0 { "re-run on a finer grid" } else { "" };
        Ok(Figures::from([
            ("w".into(), Figure::Real(h + c)),
            ("wh".into(), Figure::Real(h)),
            ("wc".into(), Figure::Real(c)),
            ("note".into(), Figure::Text(note.into())),
        ]))
    }

    #[test]
    fn axes_are_ranked_by_effect_with_changes_relative_to_the_base() {
        let dir = tempfile::tempdir().unwrap();
        let g = dir.path().join("g.toml");
        std::fs::write(
            &g,
            "[grid]\nbase = \"b.toml\"\ndesign = \"one-at-a-time\"\n\
             [[axis]]\nkey = \"m.x\"\nlabel = \"x\"\nfrom = 1.0\nto = 3.0\nsteps = 3\n\
             [[axis]]\nkey = \"m.y\"\nlabel = \"y\"\nvalues = [1.0, 4.0]\n\
             [[axis]]\nkey = \"o.grade\"\nlabel = \"grade\"\nvalues = [\"A\", \"B\", \"C\"]\n",
        )
        .unwrap();
        std::fs::write(dir.path().join("b.toml"), "").unwrap();
        let plan = Grid::read(&g).unwrap().plan(&Keys).unwrap();
        let options = Options {
            out_dir: dir.path().join("out"),
            jobs: 2,
            shard: Shard::ALL,
            resume: false,
            tool: "test".into(),
            files: (g.clone(), dir.path().join("b.toml")),
        };
        let figs = vec!["w".to_string(), "wh".to_string(), "wc".to_string(), "note".to_string()];
        let report = run(&plan, &figs, &model, &mut Quiet, &options).unwrap();
        let measure = Measure {
            total: "w".into(),
            parts: vec!["wh".into(), "wc".into()],
            unit: "J".into(),
            note: Some("note".into()),
        };
        let s = sensitivity(&report.manifest, &report.table, &measure).unwrap();
        // Base: x = 2, y = 2: w = 4.
        assert_eq!(s.base.total, Some(4.0));
        let labels: Vec<&str> = s.axes.iter().map(|a| a.label.as_str()).collect();
        // y: 4 / 1 - 4 / 4 = 3; x: 2; grade: 0.5 (C failed).
        assert_eq!(labels, vec!["y", "x", "grade"]);
        assert_eq!(s.axes[0].effect, Some(3.0));
        assert_eq!(s.axes[0].effect_pct, Some(75.0));
        let y = &s.axes[0].steps;
        assert_eq!((y[0].percent_of_range, y[1].percent_of_range), (0.0, 100.0));
        assert_eq!(y[0].point.total, Some(6.0));
        assert_eq!(y[0].point.parts, vec![Some(2.0), Some(4.0)]);
        assert_eq!(y[0].point.change_pct, Some(50.0));
        let x = &s.axes[1].steps;
        assert_eq!(x.iter().map(|s| s.percent_of_range).collect::<Vec<_>>(), vec![0.0, 50.0, 100.0]);
        let grade = &s.axes[2].steps;
        assert_eq!(grade[2].point.status, "failed");
        assert_eq!(grade[2].point.total, None);
        assert_eq!(s.axes[2].effect, Some(0.5));
        // The table is the same from rows in any order.
        let mut shuffled = report.table.clone();
        shuffled.rows.reverse();
        assert_eq!(sensitivity(&report.manifest, &shuffled, &measure).unwrap(), s);
        s.write(&options.out_dir, "test").unwrap();
        let csv = std::fs::read_to_string(options.out_dir.join("sensitivity.csv")).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "rank,axis,key,step,percent_of_range,value,run_id,status,w,wh,wc,change_pct");
        assert_eq!(lines[1], ",base,,,,,0,ok,4,2,2,0");
        assert_eq!(lines[2], "1,y,m.y,0,0,1,4,ok,6,2,4,50");
        assert_eq!(lines.len(), 1 + 1 + 2 + 3 + 3);
        let md = std::fs::read_to_string(options.out_dir.join("sensitivity.md")).unwrap();
        assert!(
            md.contains("| 1 | y | `m.y` | 1 | 4 | 6.0000 | 3.0000 | +50.0 % | -25.0 % | 3.0000 | 75.0 % |"),
            "{md}"
        );
        assert!(md.contains("| 100 | C | 8 | failed | - | - | - | - |"), "{md}");
        // The note column: only the x = 3 run has one, listed under x's table.
        assert_eq!(x[2].point.note, "re-run on a finer grid");
        assert_eq!(md.matches("- run ").count(), 1, "{md}");
        assert!(md.contains("\nNotes (`note`):\n\n- run 3 (3): re-run on a finer grid\n"), "{md}");
        // Not for other designs.
        let mut m = report.manifest.clone();
        m.design = Design::FullFactorial;
        assert!(sensitivity(&m, &report.table, &measure).is_err());
    }
}
