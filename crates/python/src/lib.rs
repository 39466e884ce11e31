//! `pfric._pfric`: the native half of the `pfric` Python package.
//!
//! Every function reads its input the way the `pfric` command line does
//! (the `pfric_cli` library: the case-key registry, `--set`, the film file,
//! the oil library), so a bad key raises with the CLI's message, naming the
//! file (or the case dict), the key and the accepted range. The runs release
//! the GIL; a cycle asks Python for pending signals at output rows, every 50 ms
//! (its observer's `keep_going`), so Ctrl-C stops it there and raises
//! `KeyboardInterrupt`. The Python half (`python/pfric/__init__.py`) turns
//! the plain dicts and arrays returned here into the result objects.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use pfric_cli::case::engine::{build, KEYS};
use pfric_cli::case::keys;
use pfric_cli::cmd::cycle::{balance_warnings, error_chain, run_case, summary_extra, Attempt};
use pfric_cli::output::cycle::{cycle_csv_header, cycle_row_values, summary_json, SNAPSHOT_COLUMNS};
use pfric_dynamics::cycle::{CycleError, CycleObserver};

create_exception!(
    _pfric,
    PfricError,
    PyValueError,
    "A bad case, film file, key or value, or a failed run; the message is the pfric CLI's."
);

/// An anyhow error as the CLI prints it (`error: {e:#}` less the prefix).
fn to_py(e: anyhow::Error) -> PyErr {
    PfricError::new_err(format!("{e:#}"))
}

/// The label a case dict goes by in messages and in summary.json's `case_file`.
const DICT_LABEL: &str = "<case dict>";

/// A case given as a dict, written where the registry can read it, and
/// removed when dropped. Relative file paths in the dict are taken from the
/// current folder (a file's would be from its own folder).
struct DictCase {
    dir: PathBuf,
    file: PathBuf,
}

impl DictCase {
    fn new(toml_text: &str) -> anyhow::Result<Self> {
        static COUNT: AtomicU64 = AtomicU64::new(0);
        let dir = std::env::temp_dir().join(format!(
            "pfric-case-{}-{}",
            std::process::id(),
            COUNT.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir)?;
        let file = dir.join("case.toml");
        std::fs::write(&file, toml_text)?;
        Ok(Self { dir, file })
    }
}

impl Drop for DictCase {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// Turns a case dict (as JSON text) into TOML text, with the registry's
/// path keys made absolute against the current folder.
fn dict_to_toml(json: &str) -> anyhow::Result<String> {
    let value: serde_json::Value = serde_json::from_str(json)?;
    let mut table: toml::Table = toml::Table::try_from(value)
        .map_err(|e| anyhow::anyhow!("{DICT_LABEL}: not a TOML-like table of tables: {e}"))?;
    let cwd = std::env::current_dir()?;
    absolutise(&mut table, "", &cwd);
    Ok(toml::to_string(&table)?)
}

fn absolutise(table: &mut toml::Table, prefix: &str, cwd: &Path) {
    for (k, v) in table.iter_mut() {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(t) => absolutise(t, &path, cwd),
            toml::Value::String(s) => {
                if matches!(keys::spec(KEYS, &path).map(|s| s.kind), Some(keys::Kind::Path))
                    && Path::new(s).is_relative()
                {
                    *s = cwd.join(&*s).display().to_string();
                }
            }
            _ => {}
        }
    }
}

/// Replaces the temporary file of a dict case by its label.
fn relabel(text: String, dict: &Option<DictCase>) -> String {
    match dict {
        Some(d) => text.replace(&d.file.display().to_string(), DICT_LABEL),
        None => text,
    }
}

/// The cycle's observer: asks Python for signals at an output row, at most
/// every [`SIGNAL_CHECK_INTERVAL`].
struct Interruptible {
    interrupt: Option<PyErr>,
    last_check: Instant,
}

/// How often a run takes the GIL to look for Ctrl-C. Taking it at every row
/// (thousands a second on a coarse grid) starves Python's other threads of
/// it: a `threading.Timer` that sends the signal, or a user's own worker,
/// would wait for the run to end.
const SIGNAL_CHECK_INTERVAL: std::time::Duration = std::time::Duration::from_millis(50);

impl Interruptible {
    fn new() -> Self {
        Self { interrupt: None, last_check: Instant::now() }
    }
}

impl CycleObserver for Interruptible {
    fn keep_going(&mut self) -> bool {
        if self.interrupt.is_some() {
            return false;
        }
        if self.last_check.elapsed() < SIGNAL_CHECK_INTERVAL {
            return true;
        }
        self.last_check = Instant::now();
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            self.interrupt = Some(e);
            return false;
        }
        true
    }
}

/// What a cycle run hands back before it becomes Python objects.
struct CycleOutcome {
    summary: String,
    header: Vec<String>,
    columns: Vec<Vec<f64>>,
    snapshots: Vec<SnapshotData>,
    warnings: Vec<String>,
    frames: Option<(PathBuf, usize)>,
}

struct SnapshotData {
    side: &'static str,
    ca_deg: f64,
    nx: usize,
    ny: usize,
    z_mm: Vec<f64>,
    s_mm: Vec<f64>,
    /// The node fields in the snapshot CSV's units, grid order (z fastest).
    fields: Vec<(&'static str, Vec<f64>)>,
}

/// Runs a cycle: `case` a file (or a dict's TOML), `sets` as `--set`.
#[allow(clippy::too_many_arguments)]
fn run_cycle(
    file: &Path,
    dict: &Option<DictCase>,
    sets: &[(String, String)],
    snapshots: &[f64],
    vtk: Option<&Path>,
    observer: &mut Interruptible,
) -> anyhow::Result<CycleOutcome> {
    for s in snapshots {
        if !(0.0..=720.0).contains(s) {
            anyhow::bail!("snapshots {s}: crank angles must lie within 0..720 deg");
        }
    }
    let values = keys::read(KEYS, file, sets)?;
    let mut case = build(&values)?;
    let every_row = vtk.is_some() && snapshots.is_empty();
    case.options.snapshots_deg = if every_row {
        let step = case.options.output_step_deg;
        (0..=(720.0 / step).round() as usize).map(|k| k as f64 * step).collect()
    } else {
        snapshots.to_vec()
    };
    let t0 = Instant::now();
    let attempt = run_case(values, case, observer);
    let wall = t0.elapsed().as_secs_f64();
    let mut extra = summary_extra(&attempt, wall);
    let Attempt { values, case, result, .. } = attempt;
    let label = if dict.is_some() { DICT_LABEL.to_string() } else { values.file.display().to_string() };
    let mut result = match result {
        Ok(r) => r,
        Err(CycleError::Cancelled { cycle, ca_deg }) => {
            anyhow::bail!("{label}: the cycle was interrupted in cycle {cycle} at {ca_deg:.0} deg")
        }
        Err(e) => anyhow::bail!("{label}: the cycle failed: {}", error_chain(&e)),
    };
    extra.insert("case_file".into(), label.into());
    extra.insert("status".into(), if result.summary.periodic { "ok" } else { "not-periodic" }.into());
    let frames = match vtk {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
            let written = pfric_cli::plot::vtk::write_vtk(dir, case.engine.case(), &result.rows, &result.snapshots)?;
            if every_row {
                result.snapshots.clear();
            }
            Some(written)
        }
        None => None,
    };
    let summary = serde_json::to_string(&summary_json(&result, extra))?;
    let header = cycle_csv_header();
    let mut columns = vec![Vec::with_capacity(result.rows.len()); header.len()];
    for row in &result.rows {
        for (c, v) in columns.iter_mut().zip(cycle_row_values(row)) {
            c.push(v);
        }
    }
    let snapshots = result
        .snapshots
        .iter()
        .map(|s| SnapshotData {
            side: s.side.name(),
            ca_deg: s.ca_deg,
            nx: s.nx,
            ny: s.ny,
            z_mm: s.z.iter().map(|z| z * 1e3).collect(),
            s_mm: s.s.iter().map(|v| v * 1e3).collect(),
            fields: vec![
                ("gap_um", s.gap.iter().map(|v| v * 1e6).collect()),
                ("pressure_mpa", s.pressure.iter().map(|v| v * 1e-6).collect()),
                ("film_fraction", s.film_fraction.clone()),
                ("contact_pressure_mpa", s.contact_pressure.iter().map(|v| v * 1e-6).collect()),
                ("shear_stress_kpa", s.shear_stress.iter().map(|v| v * 1e-3).collect()),
            ],
        })
        .collect();
    Ok(CycleOutcome { summary, header, columns, snapshots, warnings: balance_warnings(&result), frames })
}

/// Runs an engine cycle; see `pfric.cycle` for the Python signature.
///
/// `case` is a file path, or `case_json` a case dict as JSON text; `sets`
/// `(key, value)` pairs as `--set` takes them. Returns a dict with
/// `summary` (summary.json's text), `columns` (cycle.csv's, as numpy
/// arrays), `snapshots` and `warnings`.
#[pyfunction]
#[pyo3(signature = (case=None, case_json=None, sets=Vec::new(), snapshots=Vec::new(), vtk=None))]
fn cycle<'py>(
    py: Python<'py>,
    case: Option<PathBuf>,
    case_json: Option<String>,
    sets: Vec<(String, String)>,
    snapshots: Vec<f64>,
    vtk: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = match (&case, &case_json) {
        (None, Some(json)) => Some(dict_to_toml(json).and_then(|t| DictCase::new(&t)).map_err(to_py)?),
        (Some(_), None) => None,
        _ => return Err(PfricError::new_err("give the case as a file path or as a dict")),
    };
    let file = match (&case, &dict) {
        (Some(f), _) => f.clone(),
        (None, Some(d)) => d.file.clone(),
        (None, None) => unreachable!("checked above"),
    };
    let mut observer = Interruptible::new();
    let outcome = py.detach(|| {
        // One run per call; the film solver may use every core.
        run_cycle(&file, &dict, &sets, &snapshots, vtk.as_deref(), &mut observer)
    });
    if let Some(interrupt) = observer.interrupt {
        return Err(interrupt);
    }
    let outcome = outcome.map_err(|e| PfricError::new_err(relabel(format!("{e:#}"), &dict)))?;
    let out = PyDict::new(py);
    out.set_item("summary", relabel(outcome.summary, &dict))?;
    let columns = PyDict::new(py);
    for (name, values) in outcome.header.iter().zip(outcome.columns) {
        columns.set_item(name, values.into_pyarray(py))?;
    }
    out.set_item("columns", columns)?;
    let snaps = PyList::empty(py);
    for s in outcome.snapshots {
        let d = PyDict::new(py);
        d.set_item("side", s.side)?;
        d.set_item("ca_deg", s.ca_deg)?;
        d.set_item("z_mm", PyArray1::from_vec(py, s.z_mm))?;
        d.set_item("s_mm", PyArray1::from_vec(py, s.s_mm))?;
        for (name, values) in s.fields {
            let grid = Array2::from_shape_vec((s.ny, s.nx), values).map_err(|e| PfricError::new_err(e.to_string()))?;
            d.set_item(name, grid.into_pyarray(py))?;
        }
        snaps.append(d)?;
    }
    out.set_item("snapshots", snaps)?;
    out.set_item("warnings", outcome.warnings)?;
    if let Some((pvd, frames)) = outcome.frames {
        out.set_item("vtk", (pvd, frames))?;
    }
    Ok(out)
}

/// Solves one film file (`pfric film FILE`): returns the report (`pfric
/// film --json`'s text) and the nodal fields as (ny, nx) arrays in SI
/// units with the node coordinates.
#[pyfunction]
fn film<'py>(py: Python<'py>, file: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let solved = py.detach(|| -> anyhow::Result<_> {
        let case = pfric_cli::cmd::film::FilmCase::from_file(&file)?;
        let (solver, report) =
            pfric_cli::cmd::film::solve_case(&case).map_err(|e| e.context(format!("solving {}", file.display())))?;
        let g = solver.grid();
        let x: Vec<f64> = (0..g.nx).map(|i| g.x(i)).collect();
        let y: Vec<f64> = (0..g.ny).map(|j| g.y(j)).collect();
        // Grid order is x fastest, as the arrays' last axis.
        let order: Vec<usize> =
            (0..g.ny).flat_map(|j| (0..g.nx).map(move |i| (i, j))).map(|(i, j)| g.index(i, j)).collect();
        let pick = |v: &[f64]| order.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        let fields = vec![
            ("gap_m", pick(solver.gap())),
            ("pressure_pa", pick(solver.pressure())),
            ("film_fraction", pick(solver.film_fraction())),
        ];
        Ok((serde_json::to_string(&report)?, g.nx, g.ny, x, y, fields))
    });
    let (report, nx, ny, x, y, fields) = solved.map_err(to_py)?;
    let out = PyDict::new(py);
    out.set_item("report", report)?;
    out.set_item("x_m", PyArray1::from_vec(py, x))?;
    out.set_item("y_m", PyArray1::from_vec(py, y))?;
    for (name, values) in fields {
        let grid = Array2::from_shape_vec((ny, nx), values).map_err(|e| PfricError::new_err(e.to_string()))?;
        out.set_item(name, grid.into_pyarray(py))?;
    }
    Ok(out)
}

/// Runs a sweep (`pfric sweep GRID --quiet --formats ''`) into `out`
/// (default: the CLI's, out/<grid name>/); returns the folder, in which
/// sweep.csv holds the table. Ctrl-C is seen when the sweep ends: the runs
/// in flight are not interrupted (the sweep keeps every finished run, and
/// `resume` continues it).
#[pyfunction]
#[pyo3(signature = (grid, jobs=None, out=None, resume=false, keep_runs=false))]
fn sweep(
    py: Python<'_>,
    grid: PathBuf,
    jobs: Option<usize>,
    out: Option<PathBuf>,
    resume: bool,
    keep_runs: bool,
) -> PyResult<(String, PathBuf)> {
    let ran = py.detach(|| -> anyhow::Result<(String, PathBuf)> {
        let dir = match &out {
            Some(d) => d.clone(),
            // As the CLI's default: out/<grid name>/.
            None => PathBuf::from("out").join(pfric_sweep::Grid::read(&grid)?.name),
        };
        let args = pfric_cli::cmd::sweep::SweepArgs {
            action: None,
            grid: Some(grid.clone()),
            out: Some(dir.clone()),
            jobs,
            shard: None,
            resume,
            keep_runs,
            formats: Vec::new(),
            // A partly failed sweep still returns its table: the failed
            // rows say so in their status column.
            allow_failed_runs: true,
            check: false,
            quiet: true,
            slurm: false,
            tasks: None,
            slurm_args: Vec::new(),
            srun_steps: false,
            dry_run: false,
        };
        let mut text = Vec::new();
        pfric_cli::cmd::sweep::run(&args, &mut text)?;
        Ok((String::from_utf8_lossy(&text).into_owned(), dir))
    });
    py.check_signals()?;
    ran.map_err(to_py)
}

/// `pfric oil NAME --temp-c T [--shear-rate G] --json`, as its JSON text.
#[pyfunction]
#[pyo3(signature = (name, temp_c, shear_rate=None))]
fn oil(name: String, temp_c: f64, shear_rate: Option<f64>) -> PyResult<String> {
    if name.eq_ignore_ascii_case("list") {
        return Err(PfricError::new_err("`list` is not an oil: pfric.oils() lists them"));
    }
    let args = pfric_cli::cmd::oil::OilArgs { name, temp_c, shear_rate, cross_m: None, json: true, plot: None };
    let mut text = Vec::new();
    pfric_cli::cmd::oil::run(&args, &mut text).map_err(to_py)?;
    Ok(String::from_utf8_lossy(&text).into_owned())
}

/// `pfric oil list --json`, as its JSON text.
#[pyfunction]
fn oils() -> PyResult<String> {
    let args = pfric_cli::cmd::oil::OilArgs {
        name: "list".into(),
        temp_c: 100.0,
        shear_rate: None,
        cross_m: None,
        json: true,
        plot: None,
    };
    let mut text = Vec::new();
    pfric_cli::cmd::oil::run(&args, &mut text).map_err(to_py)?;
    Ok(String::from_utf8_lossy(&text).into_owned())
}

/// Every case key: path, kind, unit, default, accepted range and meaning.
#[pyfunction]
fn case_keys(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let list = PyList::empty(py);
    for k in KEYS {
        let d = PyDict::new(py);
        d.set_item("key", k.path)?;
        d.set_item("unit", k.unit)?;
        d.set_item("doc", k.doc)?;
        let (kind, range): (&str, Option<(f64, f64)>) = match k.kind {
            keys::Kind::Real { min, max, .. } => ("real", Some((min, max))),
            // (Film-file keys only; the engine case has none.)
            keys::Kind::Positive { max, .. } => ("real", Some((0.0, max))),
            keys::Kind::Int { min, max } => ("int", Some((min as f64, max as f64))),
            keys::Kind::Choice(c) => {
                d.set_item("choices", c.to_vec())?;
                ("choice", None)
            }
            keys::Kind::Bool => ("bool", None),
            keys::Kind::Path => ("path", None),
            keys::Kind::Text => ("text", None),
        };
        d.set_item("kind", kind)?;
        d.set_item("range", range)?;
        match k.default {
            keys::Default::Required => d.set_item("required", true)?,
            keys::Default::None => d.set_item("default", py.None())?,
            keys::Default::Real(x) => d.set_item("default", x)?,
            keys::Default::Int(i) => d.set_item("default", i)?,
            keys::Default::Text(t) => d.set_item("default", t)?,
            keys::Default::Bool(b) => d.set_item("default", b)?,
        }
        list.append(d)?;
    }
    Ok(list)
}

/// The columns of a snapshot's fields, as the snapshot CSV names them.
#[pyfunction]
fn snapshot_columns() -> Vec<&'static str> {
    SNAPSHOT_COLUMNS.to_vec()
}

#[pymodule]
fn _pfric(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("PfricError", m.py().get_type::<PfricError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(cycle, m)?)?;
    m.add_function(wrap_pyfunction!(film, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(oil, m)?)?;
    m.add_function(wrap_pyfunction!(oils, m)?)?;
    m.add_function(wrap_pyfunction!(case_keys, m)?)?;
    m.add_function(wrap_pyfunction!(snapshot_columns, m)?)?;
    Ok(())
}
