//! `pfric report DIR... [--out DIR]`: the tables and pictures of the
//! validation report (docs/validation.md) from sweep outputs.
//!
//! Each DIR is a sweep output folder (`sweep.json` and `sweep.csv`, as
//! `pfric sweep` writes them) or a folder whose sub-folders are. Per sweep the
//! report writes, into `--out`:
//!
//! * a section of `tables.md`: one row per run (friction work total,
//!   hydrodynamic, contact, thrust, anti-thrust, minimum gap and its crank
//!   angle, largest dh/h per step, slap energy, periodic, status) and the
//!   errors of failed runs;
//! * `<sweep>.svg` (and/or `.png`): friction work against the swept value,
//!   its split, and the minimum gap (not for a `points` design);
//! * `<sweep>_cycle.svg` when the sweep kept its runs (`--keep-runs`): the
//!   thrust side's minimum gap and wetted area against crank angle, one line
//!   per run (the thesis's Figs. 4.4-4.6 style);
//! * `<sweep>_dh_over_h.svg` when the kept runs' cycle.csv have the
//!   `dh_over_h` column: the largest dh/h per integrator step against crank
//!   angle, one line per run, on a log axis, with the thesis's 5 % (its
//!   Fig. 5.5).
//!
//! A sweep whose sweep.csv has `max_dh_over_h_ca_deg` (pfric since the
//! dh_over_h column) also gets a `dh/h at (deg)` column in its table.
//!
//! The tables depend only on the sweep.csv / sweep.json contents: sweeps are
//! sorted by name, rows by run id, numbers printed with fixed decimals, and
//! no time or wall time is written, so the same inputs give the same bytes.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use pfric_dynamics::lubricant::OilLibrary;
use pfric_sweep::{Completion, Manifest, ManifestAxis, Table, COMPLETE_FILE};

use crate::plot::{render, LineChart, Series};

/// Arguments of `pfric report`.
#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    /// Sweep output folders (with sweep.json and sweep.csv), or folders holding them.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Folder for tables.md and the pictures.
    #[arg(long, value_name = "DIR", default_value = "docs/validation")]
    pub out: PathBuf,
    /// Picture formats, comma separated (svg, png; empty: tables only).
    #[arg(long, value_name = "FMT,...", value_delimiter = ',', default_value = "svg")]
    pub formats: Vec<String>,
}

/// One row of sweep.csv, by column name.
#[derive(Debug, Clone)]
struct Row {
    run_id: usize,
    cells: BTreeMap<String, String>,
}

impl Row {
    fn text(&self, col: &str) -> &str {
        self.cells.get(col).map(String::as_str).unwrap_or("")
    }
    fn num(&self, col: &str) -> Option<f64> {
        self.text(col).trim().parse::<f64>().ok().filter(|v| v.is_finite())
    }
    fn ok(&self) -> bool {
        self.text("status") == "ok"
    }
}

/// One sweep's outputs.
#[derive(Debug)]
struct Study {
    dir: PathBuf,
    manifest: Manifest,
    rows: Vec<Row>,
    /// Runs of the grid that sweep.csv lacks (a stopped sweep, a shard, a
    /// merge without every shard).
    missing: Vec<usize>,
    /// Whether the command that wrote the folder finished
    /// (`sweep-complete.json`).
    finished: bool,
}

impl Study {
    /// The note of a partial or unfinished sweep, for every title; empty for
    /// a complete one.
    fn partial_note(&self) -> String {
        let total = self.rows.len() + self.missing.len();
        match (self.missing.is_empty(), self.finished) {
            (true, true) => String::new(),
            (false, _) => format!(" (partial: {} of {total} runs)", self.rows.len()),
            (true, false) => " (unfinished sweep)".into(),
        }
    }
}

/// The figures every row of the tables shows: column, header, decimals.
const FIGURES: &[(&str, &str, usize)] = &[
    ("friction_work_j", "W total (J)", 3),
    ("friction_work_hydro_j", "W hydro (J)", 3),
    ("friction_work_contact_j", "W contact (J)", 4),
    ("friction_work_thrust_j", "W thrust (J)", 3),
    ("friction_work_antithrust_j", "W anti-thrust (J)", 3),
    ("min_gap_um", "min gap (um)", 2),
    ("min_gap_ca_deg", "at (deg)", 0),
    ("max_dh_over_h", "max dh/h", 4),
    ("slap_energy_j", "slap (J)", 4),
];

/// The crank angle of the largest dh/h: a table column only for sweeps whose
/// sweep.csv has it (older sweeps keep their tables as they were).
const DH_ANGLE: (&str, &str, usize) = ("max_dh_over_h_ca_deg", "dh/h at (deg)", 0);

/// The figures of a study's table: [`FIGURES`], and [`DH_ANGLE`] after
/// `max dh/h` when the sweep has it.
fn figures(study: &Study) -> Vec<(&'static str, &'static str, usize)> {
    let has_angle = study.rows.iter().any(|r| r.cells.contains_key(DH_ANGLE.0));
    let mut out = Vec::new();
    for f in FIGURES {
        out.push(*f);
        if f.0 == "max_dh_over_h" && has_angle {
            out.push(DH_ANGLE);
        }
    }
    out
}

fn fixed(v: Option<f64>, decimals: usize) -> String {
    match v {
        // -0.000 and 0.000 print the same.
        Some(x) => {
            let s = format!("{x:.decimals$}");
            if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
                s[1..].to_string()
            } else {
                s
            }
        }
        None => "-".into(),
    }
}

/// One sweep folder, read with the sweep store's own readers
/// (`sweep.json` as [`Manifest::read`], `sweep.csv` as [`Table::read`] against
/// the manifest's header, dropping a last line cut short as `--resume` does).
fn read_study(dir: &Path) -> Result<Study> {
    let json_path = dir.join("sweep.json");
    let manifest = Manifest::read(dir)?;
    let csv_path = dir.join("sweep.csv");
    let (table, _cut_short) = Table::read(&csv_path, &manifest.columns)?;
    let mut rows = Vec::with_capacity(table.rows.len());
    for (r, cells) in table.rows.iter().enumerate() {
        let run_id = table.id(r).expect("Table::read checks every run_id");
        let cells = table.columns.iter().cloned().zip(cells.iter().cloned()).collect();
        rows.push(Row { run_id, cells });
    }
    if rows.is_empty() {
        bail!("{}: no runs", csv_path.display());
    }
    rows.sort_by_key(|r| r.run_id);
    if rows.windows(2).any(|w| w[0].run_id == w[1].run_id) {
        bail!("{}: a run id appears twice", csv_path.display());
    }
    if let Some(r) = rows.iter().find(|r| !manifest.runs.iter().any(|m| m.id == r.run_id)) {
        bail!("{}: run_id {} is not a run of the grid in {}", csv_path.display(), r.run_id, json_path.display());
    }
    let missing: Vec<usize> =
        manifest.runs.iter().map(|m| m.id).filter(|id| rows.binary_search_by_key(id, |r| r.run_id).is_err()).collect();
    let finished = Completion::read(dir)?.is_some();
    Ok(Study { dir: dir.to_path_buf(), manifest, rows, missing, finished })
}

/// The sweep folders named by `dirs`: each itself, or its sub-folders with a sweep.json.
fn find_studies(dirs: &[PathBuf]) -> Result<Vec<Study>> {
    let mut found: Vec<PathBuf> = Vec::new();
    for d in dirs {
        if !d.is_dir() {
            bail!("{}: not a folder", d.display());
        }
        if d.join("sweep.json").is_file() {
            found.push(d.clone());
            continue;
        }
        let mut subs: Vec<PathBuf> = std::fs::read_dir(d)
            .with_context(|| format!("listing {}", d.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.join("sweep.json").is_file())
            .collect();
        if subs.is_empty() {
            bail!("{}: neither a sweep output folder (sweep.json, sweep.csv) nor a folder of them", d.display());
        }
        subs.sort();
        found.extend(subs);
    }
    let mut studies = found.iter().map(|d| read_study(d)).collect::<Result<Vec<_>>>()?;
    studies.sort_by(|a, b| a.manifest.name.cmp(&b.manifest.name));
    if let Some(w) = studies.windows(2).find(|w| w[0].manifest.name == w[1].manifest.name) {
        bail!("two sweeps named `{}`: {} and {}", w[0].manifest.name, w[0].dir.display(), w[1].dir.display());
    }
    Ok(studies)
}

/// The x value of a run on an axis: a percent-of-base axis by its percent
/// (from the label, `ovality=88%`), an oil grade by its viscosity at 100 C,
/// a number as it is. None for a value with no number.
fn axis_x(row: &Row, axis: &ManifestAxis, oils: &OilLibrary) -> Option<f64> {
    let prefix = format!("{}=", axis.label);
    let from_label =
        row.text("label").split(", ").find_map(|part| part.strip_prefix(prefix.as_str())).map(str::to_string);
    if let Some(p) = from_label.as_deref().and_then(|v| v.strip_suffix('%')) {
        return p.parse().ok();
    }
    let value = row.text(&axis.key);
    if let Ok(v) = value.parse::<f64>() {
        return Some(v);
    }
    if axis.key == "oil.grade" {
        return oils.get(value).ok().and_then(|o| o.kinematic_viscosity_cst(100.0).ok());
    }
    None
}

fn axis_x_label(study: &Study, axis: &ManifestAxis) -> String {
    if study
        .rows
        .iter()
        .any(|r| r.text("label").contains(&format!("{}=", axis.label)) && r.text("label").ends_with('%'))
    {
        format!("{} (% of base)", axis.label)
    } else if axis.key == "oil.grade" {
        "oil grade: viscosity at 100 C (cSt)".into()
    } else {
        format!("{} ({})", axis.label, axis.key)
    }
}

fn failed_note(rows: &[&Row]) -> String {
    let failed: Vec<String> = rows.iter().filter(|r| !r.ok()).map(|r| r.run_id.to_string()).collect();
    if failed.is_empty() {
        String::new()
    } else {
        format!(" (failed, not drawn: run {})", failed.join(", "))
    }
}

fn split_chart(title: String, x_label: String, points: &[(f64, &Row)]) -> LineChart {
    let line = |label: &str, col: &str| Series {
        label: label.into(),
        points: points.iter().filter_map(|(x, r)| r.num(col).filter(|_| r.ok()).map(|y| (*x, y))).collect(),
    };
    LineChart {
        title,
        x_label,
        y_label: "friction work per cycle (J)".into(),
        series: vec![
            line("total", "friction_work_j"),
            line("hydrodynamic", "friction_work_hydro_j"),
            line("contact", "friction_work_contact_j"),
        ],
        ..LineChart::default()
    }
}

fn gap_chart(x_label: String, groups: &[(String, Vec<(f64, &Row)>)]) -> LineChart {
    LineChart {
        title: "Smallest film gap of the cycle".into(),
        x_label,
        y_label: "minimum gap (um)".into(),
        series: groups
            .iter()
            .map(|(label, pts)| Series {
                label: label.clone(),
                points: pts
                    .iter()
                    .filter_map(|(x, r)| r.num("min_gap_um").filter(|_| r.ok()).map(|y| (*x, y)))
                    .collect(),
            })
            .collect(),
        ..LineChart::default()
    }
}

fn sorted_points<'a>(
    rows: impl Iterator<Item = &'a Row>,
    axis: &ManifestAxis,
    oils: &OilLibrary,
) -> Vec<(f64, &'a Row)> {
    let mut pts: Vec<(f64, &Row)> = rows.filter_map(|r| axis_x(r, axis, oils).map(|x| (x, r))).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.run_id.cmp(&b.1.run_id)));
    pts
}

/// The panels of a study's summary picture; empty for a `points` design.
fn study_charts(study: &Study, oils: &OilLibrary) -> Vec<LineChart> {
    let m = &study.manifest;
    let all: Vec<&Row> = study.rows.iter().collect();
    match (m.design.name(), m.axes.len()) {
        ("full-factorial", 1) => {
            let axis = &m.axes[0];
            let pts = sorted_points(study.rows.iter(), axis, oils);
            let xl = axis_x_label(study, axis);
            vec![
                split_chart(format!("{}: friction work{}", m.name, failed_note(&all)), xl.clone(), &pts),
                gap_chart(xl, &[("min gap".into(), pts.clone())]),
            ]
        }
        ("full-factorial", 2) => {
            // One line per value of the first (slowest) axis, against the second.
            let (group_axis, x_axis) = (&m.axes[0], &m.axes[1]);
            let mut groups: Vec<(String, Vec<(f64, &Row)>)> = Vec::new();
            for r in &study.rows {
                let g = r.text(&group_axis.key).to_string();
                if !groups.iter().any(|(name, _)| *name == g) {
                    let pts = sorted_points(study.rows.iter().filter(|o| o.text(&group_axis.key) == g), x_axis, oils);
                    groups.push((g, pts));
                }
            }
            let xl = axis_x_label(study, x_axis);
            let per_group = |title: &str, col: &str| LineChart {
                title: title.into(),
                x_label: xl.clone(),
                y_label: "friction work per cycle (J)".into(),
                series: groups
                    .iter()
                    .map(|(g, pts)| Series {
                        label: g.clone(),
                        points: pts
                            .iter()
                            .filter_map(|(x, r)| r.num(col).filter(|_| r.ok()).map(|y| (*x, y)))
                            .collect(),
                    })
                    .collect(),
                ..LineChart::default()
            };
            vec![
                per_group(&format!("{}: total{}", m.name, failed_note(&all)), "friction_work_j"),
                per_group("hydrodynamic", "friction_work_hydro_j"),
                per_group("contact", "friction_work_contact_j"),
            ]
        }
        ("one-at-a-time", _) => m
            .axes
            .iter()
            .enumerate()
            .map(|(i, axis)| {
                let members: Vec<&Row> = study
                    .rows
                    .iter()
                    .filter(|r| {
                        m.runs.iter().any(|run| run.id == r.run_id && (run.axis == Some(i) || run.axis.is_none()))
                    })
                    .collect();
                let pts = sorted_points(members.iter().copied(), axis, oils);
                split_chart(
                    format!("{}: {}{}", m.name, axis.label, failed_note(&members)),
                    axis_x_label(study, axis),
                    &pts,
                )
            })
            .collect(),
        _ => Vec::new(),
    }
}

/// (crank angle, column) of a kept run's cycle.csv.
fn cycle_series(path: &Path, col: &str) -> Result<Vec<(f64, f64)>> {
    let mut reader = csv::Reader::from_path(path).with_context(|| format!("reading {}", path.display()))?;
    let headers = reader.headers()?.clone();
    let find = |name: &str| {
        headers.iter().position(|h| h == name).with_context(|| format!("{}: no `{name}` column", path.display()))
    };
    let (ica, icol) = (find("ca_deg")?, find(col)?);
    let mut out = Vec::new();
    for record in reader.records() {
        let record = record.with_context(|| format!("reading {}", path.display()))?;
        let parse = |i: usize| record.get(i).and_then(|v| v.parse::<f64>().ok());
        // Every second degree: keeps the picture under 100 kB with four runs.
        if let (Some(x), Some(y)) = (parse(ica), parse(icol)) {
            if x.rem_euclid(2.0) < 1e-9 {
                out.push((x, y));
            }
        }
    }
    Ok(out)
}

/// (crank angle, largest value) of a kept run's cycle.csv column over 2-degree
/// bins (x - 2, x] at even x: a row's dh/h is the largest over the steps since
/// the previous row, so the bin maximum keeps every peak where sampling every
/// second row would drop half of them. None if the file has no such column.
fn cycle_bin_max(path: &Path, col: &str) -> Result<Option<Vec<(f64, f64)>>> {
    let mut reader = csv::Reader::from_path(path).with_context(|| format!("reading {}", path.display()))?;
    let headers = reader.headers()?.clone();
    let (Some(ica), Some(icol)) = (headers.iter().position(|h| h == "ca_deg"), headers.iter().position(|h| h == col))
    else {
        return Ok(None);
    };
    let mut bins: BTreeMap<i64, f64> = BTreeMap::new();
    for record in reader.records() {
        let record = record.with_context(|| format!("reading {}", path.display()))?;
        let parse = |i: usize| record.get(i).and_then(|v| v.parse::<f64>().ok()).filter(|v| v.is_finite());
        if let (Some(x), Some(y)) = (parse(ica), parse(icol)) {
            let key = (x / 2.0 - 1e-9).ceil() as i64;
            let e = bins.entry(key).or_insert(y);
            *e = e.max(y);
        }
    }
    Ok(Some(bins.into_iter().map(|(k, y)| (2.0 * k as f64, y)).collect()))
}

/// The thesis's Fig. 5.5 for a sweep whose kept runs have the `dh_over_h`
/// column: dh/h (%) against crank angle, one line per run, log axis, and the
/// thesis's 5 %. None if no kept run has the column.
fn dh_chart(study: &Study) -> Result<Option<LineChart>> {
    let mut series = Vec::new();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in study.rows.iter().filter(|r| r.ok()) {
        let path = study.dir.join("runs").join(r.run_id.to_string()).join("cycle.csv");
        if !path.is_file() {
            continue;
        }
        if let Some(pts) = cycle_bin_max(&path, "dh_over_h")? {
            let pts: Vec<(f64, f64)> = pts.into_iter().map(|(x, y)| (x, 100.0 * y)).collect();
            for (x, _) in &pts {
                lo = lo.min(*x);
                hi = hi.max(*x);
            }
            series.push(Series { label: r.text("label").to_string(), points: pts });
        }
    }
    if series.is_empty() {
        return Ok(None);
    }
    series.push(Series { label: "thesis: 5 %".into(), points: vec![(lo, 5.0), (hi, 5.0)] });
    Ok(Some(LineChart {
        title: format!("{}: largest dh/h per step (Fig. 5.5)", study.manifest.name),
        x_label: "crank angle (deg, 360 = firing TDC)".into(),
        y_label: "dh/h (%), largest over 2 deg".into(),
        log_y: true,
        series,
        ..LineChart::default()
    }))
}

/// The per-crank-angle picture of a sweep that kept its runs, if it did.
fn cycle_charts(study: &Study) -> Result<Option<Vec<LineChart>>> {
    let kept: Vec<(&Row, PathBuf)> = study
        .rows
        .iter()
        .filter(|r| r.ok())
        .map(|r| (r, study.dir.join("runs").join(r.run_id.to_string()).join("cycle.csv")))
        .filter(|(_, p)| p.is_file())
        .collect();
    if kept.is_empty() {
        return Ok(None);
    }
    let series = |col: &str, window: Option<(f64, f64)>| -> Result<Vec<Series>> {
        kept.iter()
            .map(|(r, p)| {
                let pts = cycle_series(p, col)?
                    .into_iter()
                    .filter(|(x, _)| window.is_none_or(|(a, b)| *x >= a && *x <= b))
                    .collect();
                Ok(Series { label: r.text("label").to_string(), points: pts })
            })
            .collect()
    };
    let chart = |title: &str, y: &str, s: Vec<Series>| LineChart {
        title: title.into(),
        x_label: "crank angle (deg, 360 = firing TDC)".into(),
        y_label: y.into(),
        series: s,
        ..LineChart::default()
    };
    Ok(Some(vec![
        chart("Thrust side: minimum gap", "minimum gap (um)", series("thrust_min_gap_um", None)?),
        chart("Close-up near firing TDC", "minimum gap (um)", series("thrust_min_gap_um", Some((330.0, 450.0)))?),
        chart("Thrust side: wetted area", "wetted area (mm^2)", series("thrust_wetted_area_mm2", None)?),
    ]))
}

fn escape(text: &str) -> String {
    text.replace('|', "\\|").replace(['\n', '\r'], " ")
}

/// The tables.md section of one sweep.
fn study_table(study: &Study) -> String {
    let m = &study.manifest;
    let mut s = String::new();
    let _ = writeln!(s, "## {}{}\n", m.name, study.partial_note());
    let ok = study.rows.iter().filter(|r| r.ok()).count();
    let _ = writeln!(
        s,
        "Design `{}`; {} runs, {} ok, {} failed.\n",
        m.design.name(),
        study.rows.len(),
        ok,
        study.rows.len() - ok
    );
    if !study.missing.is_empty() {
        let ids: Vec<String> = study.missing.iter().take(20).map(|i| i.to_string()).collect();
        let _ = writeln!(
            s,
            "**Partial sweep: {} of the grid's {} runs are missing** (run {}{}); the table and pictures are not the \
             whole grid's.\n",
            study.missing.len(),
            study.rows.len() + study.missing.len(),
            ids.join(", "),
            if study.missing.len() > 20 { ", ..." } else { "" }
        );
    }
    if !study.finished {
        let _ = writeln!(
            s,
            "**Unfinished sweep**: its folder has no `{COMPLETE_FILE}`: the command that wrote it was stopped or cut \
             short (`pfric sweep --resume` completes it), is still running, or is a pfric older than the marker.\n"
        );
    }
    let axis_cols: Vec<&str> = m.axes.iter().map(|a| a.key.as_str()).collect();
    // Keys set by points (columns between `label` and the first figure).
    let mut point_cols: Vec<String> = Vec::new();
    if axis_cols.is_empty() {
        if let Some(first) = study.rows.first() {
            point_cols = first.cells.keys().filter(|k| k.contains('.') && !k.ends_with("_j")).cloned().collect();
        }
    }
    let mut header = vec!["run".to_string(), "label".to_string()];
    header.extend(axis_cols.iter().map(|k| format!("`{k}`")));
    header.extend(point_cols.iter().map(|k| format!("`{k}`")));
    let figs = figures(study);
    header.extend(figs.iter().map(|(_, h, _)| h.to_string()));
    // The film grid, for sweeps that record it (a run retried on a finer
    // grid after a coupling failure differs from the others).
    let has_grid = study.rows.iter().any(|r| r.cells.contains_key("film_axial_nodes"));
    if has_grid {
        header.push("film grid".into());
    }
    header.push("periodic".into());
    header.push("status".into());
    let _ = writeln!(s, "| {} |", header.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(header.len()));
    for r in &study.rows {
        let mut cells = vec![r.run_id.to_string(), escape(r.text("label"))];
        cells.extend(axis_cols.iter().map(|k| escape(r.text(k))));
        cells.extend(point_cols.iter().map(|k| escape(r.text(k))));
        cells.extend(figs.iter().map(|(col, _, d)| fixed(r.num(col).filter(|_| r.ok()), *d)));
        if has_grid {
            cells.push(if r.ok() {
                format!("{} x {}", escape(r.text("film_axial_nodes")), escape(r.text("film_circumferential_nodes")))
            } else {
                "-".into()
            });
        }
        cells.push(if r.ok() { escape(r.text("periodic")) } else { "-".into() });
        cells.push(escape(r.text("status")));
        let _ = writeln!(s, "| {} |", cells.join(" | "));
    }
    let retried: Vec<&Row> = study.rows.iter().filter(|r| r.ok() && !r.text("first_attempt").is_empty()).collect();
    if !retried.is_empty() {
        let _ =
            writeln!(s, "\nRuns re-run on a finer film grid after the coupling failed (`solver.refine_on_failure`):\n");
        for r in retried {
            let _ = writeln!(
                s,
                "- run {} ({}): first on {}",
                r.run_id,
                escape(r.text("label")),
                escape(r.text("first_attempt"))
            );
        }
    }
    let failed: Vec<&Row> = study.rows.iter().filter(|r| !r.ok()).collect();
    if !failed.is_empty() {
        let _ = writeln!(s, "\nFailed runs:\n");
        for r in failed {
            let _ = writeln!(s, "- run {} ({}): {}", r.run_id, escape(r.text("label")), escape(r.text("error")));
        }
    }
    s.push('\n');
    s
}

/// Runs `pfric report`.
pub fn run(args: &ReportArgs, out: &mut dyn Write) -> Result<()> {
    let formats = crate::plot::picture_formats(&args.formats)?;
    let studies = find_studies(&args.dirs)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let oils = OilLibrary::builtin();
    let mut tables = String::from(
        "# Tables of the validation report\n\nWritten by `pfric report` from the sweeps' sweep.csv; \
         see docs/validation.md for the commands. Friction work per cycle (J) over the last cycle, \
         both skirt sides; `min gap` is the smallest film gap of the cycle on either side and `at` its crank angle; \
         `max dh/h` the largest relative change of the film thickness in one integrator step (and, for \
         sweeps that record it, `dh/h at` its crank angle); `film grid` (for sweeps that record it) is the \
         axial x circumferential film nodes per side of the run, and a run re-run on a finer grid after its \
         coupling failed is listed below its table with its first error; a failed run \
         shows `-` and its error below its table.\n\n",
    );
    for study in &studies {
        tables.push_str(&study_table(study));
        let name = &study.manifest.name;
        let note = study.partial_note();
        if !note.is_empty() {
            writeln!(out, "{}: {name}{note}", study.dir.display())?;
        }
        // Every picture of a partial sweep says so in its title.
        let titled = |mut charts: Vec<LineChart>| {
            for c in &mut charts {
                c.title.push_str(&note);
            }
            charts
        };
        let charts = titled(study_charts(study, &oils));
        for ext in &formats {
            if !charts.is_empty() {
                let path = args.out.join(format!("{name}.{ext}"));
                render(&charts, &path, (560 * charts.len() as u32, 420))?;
                writeln!(out, "wrote {}", path.display())?;
            }
            if let Some(cc) = cycle_charts(study)?.map(titled) {
                let path = args.out.join(format!("{name}_cycle.{ext}"));
                render(&cc, &path, (560 * cc.len() as u32, 420))?;
                writeln!(out, "wrote {}", path.display())?;
            }
            if let Some(dh) = dh_chart(study)?.map(|c| titled(vec![c])) {
                let path = args.out.join(format!("{name}_dh_over_h.{ext}"));
                render(&dh, &path, (900, 480))?;
                writeln!(out, "wrote {}", path.display())?;
            }
        }
    }
    let path = args.out.join("tables.md");
    std::fs::write(&path, tables).with_context(|| format!("writing {}", path.display()))?;
    writeln!(out, "wrote {} ({} sweeps)", path.display(), studies.len())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dh/h spike on an odd degree survives the 2-degree bins (sampling
    /// every second row, as the gap pictures do, would drop it), each bin
    /// (x - 2, x] is drawn at its even end, and a cycle.csv without the
    /// column gives no series.
    #[test]
    fn bin_maximum_keeps_odd_degree_peaks() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cycle.csv");
        std::fs::write(&path, "ca_deg,dh_over_h\n0,0\n1,0.01\n2,0.02\n3,0.15\n4,0.03\n5,0.01\n").unwrap();
        let pts = cycle_bin_max(&path, "dh_over_h").unwrap().unwrap();
        assert_eq!(pts, vec![(0.0, 0.0), (2.0, 0.02), (4.0, 0.15), (6.0, 0.01)]);
        std::fs::write(&path, "ca_deg,thrust_min_gap_um\n0,10\n").unwrap();
        assert!(cycle_bin_max(&path, "dh_over_h").unwrap().is_none());
    }

    /// A sweep that records the film grid gets a `film grid` column, and a
    /// run re-run on a finer grid is listed with its first attempt; a sweep
    /// without the columns keeps its table as it was.
    #[test]
    fn a_retried_run_is_listed_with_its_first_grid() {
        let row = |id: usize, label: &str, grid: [&str; 2], first: &str| {
            let mut cells: BTreeMap<String, String> = [
                ("label", label),
                ("friction_work_j", "12.5"),
                ("film_axial_nodes", grid[0]),
                ("film_circumferential_nodes", grid[1]),
                ("first_attempt", first),
                ("status", "ok"),
                ("periodic", "true"),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
            cells.insert("x.y".into(), id.to_string());
            Row { run_id: id, cells }
        };
        let manifest = Manifest {
            format: "pfric-sweep/1".into(),
            tool: "pfric test".into(),
            name: "s".into(),
            design: pfric_sweep::Design::FullFactorial,
            grid_file: String::new(),
            grid_hash: String::new(),
            base_file: String::new(),
            base_hash: String::new(),
            inputs: Vec::new(),
            shard: pfric_sweep::Shard::ALL,
            runs_total: 2,
            columns: Vec::new(),
            axes: vec![ManifestAxis {
                key: "x.y".into(),
                label: "x".into(),
                values: Vec::new(),
                percents_of_base: None,
                base: None,
            }],
            runs: Vec::new(),
        };
        let rows = vec![
            row(0, "x=0", ["30", "15"], "20 x 10: skirt deformation did not converge"),
            row(1, "x=1", ["20", "10"], ""),
        ];
        let study = Study { dir: PathBuf::new(), manifest, rows, missing: Vec::new(), finished: true };
        let table = study_table(&study);
        assert!(table.contains("| film grid | periodic | status |"), "{table}");
        assert!(table.contains("| 30 x 15 | true | ok |"), "{table}");
        assert!(table.contains("| 20 x 10 | true | ok |"), "{table}");
        assert!(table.contains("- run 0 (x=0): first on 20 x 10: skirt deformation did not converge\n"), "{table}");
        assert!(!table.contains("- run 1"), "{table}");
        let mut old = study;
        for r in &mut old.rows {
            r.cells.retain(|k, _| !k.starts_with("film_") && k != "first_attempt");
        }
        let table = study_table(&old);
        assert!(!table.contains("film grid") && !table.contains("finer film grid"), "{table}");
    }
}
