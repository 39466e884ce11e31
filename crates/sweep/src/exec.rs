//! Running a plan: the worker pool, the store and the progress reports.
//!
//! The runs of the shard fan out over a local rayon pool of `jobs` threads
//! (first runs first). Each worker reports the start and the outcome of its
//! run over a channel to the calling thread, which alone writes `sweep.csv`
//! (one row per finished run, flushed at once, in the order runs finish) and
//! tells the [`Observer`]. A run that fails or panics is recorded as
//! `failed` with its message and the sweep goes on. When every run of the
//! shard has been attempted, `sweep.csv` is rewritten sorted by run id, so
//! the finished file does not depend on `jobs` (except the `wall_s` column).

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::error::SweepError;
use crate::grid::{Plan, RunSpec, Shard};
use crate::lock::Lock;
use crate::store::{write_atomic, Appender, Completion, Manifest, Table, COMPLETE_FILE, STATUS_FAILED, STATUS_OK};

/// One figure of a run's summary.
#[derive(Debug, Clone, PartialEq)]
pub enum Figure {
    /// A real number (written shortest round-trip).
    Real(f64),
    /// A count.
    Int(i64),
    /// A flag.
    Bool(bool),
    /// Text.
    Text(String),
}

impl std::fmt::Display for Figure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Figure::Real(x) if x.is_finite() => write!(f, "{x}"),
            Figure::Real(_) => Ok(()),
            Figure::Int(i) => write!(f, "{i}"),
            Figure::Bool(b) => write!(f, "{b}"),
            Figure::Text(s) => f.write_str(s),
        }
    }
}

/// A run's figures by column name.
pub type Figures = BTreeMap<String, Figure>;

/// Runs one point of the grid: its figures, or an error message (the whole
/// cause chain). Called from the pool's threads.
pub trait Runner: Sync {
    /// Runs `run`.
    fn run(&self, run: &RunSpec) -> Result<Figures, String>;
    /// `--resume`: whether run `id`, `ok` in `sweep.csv`, has every output
    /// the runner keeps besides its row (a kept run's folder); one that has
    /// not is run again.
    fn outputs_complete(&self, id: usize) -> bool {
        let _ = id;
        true
    }
}

impl<F: Fn(&RunSpec) -> Result<Figures, String> + Sync> Runner for F {
    fn run(&self, run: &RunSpec) -> Result<Figures, String> {
        self(run)
    }
}

/// Where a sweep stands.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Status {
    /// Runs of this shard.
    pub total: usize,
    /// Runs finished, including those found done by `--resume`.
    pub done: usize,
    /// Of those, failed.
    pub failed: usize,
    /// Found done in `sweep.csv` by `--resume` (not run again).
    pub skipped: usize,
    /// Running now.
    pub in_flight: usize,
    /// The run in flight for the longest time, and how long.
    pub slowest: Option<(String, Duration)>,
}

/// Receives progress on the calling thread; the sweep itself never prints.
pub trait Observer {
    /// Before the first run.
    fn begin(&mut self, status: &Status) {
        let _ = status;
    }
    /// A run finished (its row is in `sweep.csv`).
    fn finished(&mut self, run: &RunSpec, outcome: &Result<Figures, String>, wall_s: f64, status: &Status) {
        let _ = (run, outcome, wall_s, status);
    }
    /// About four times a second while runs are in flight.
    fn tick(&mut self, status: &Status) {
        let _ = status;
    }
}

/// An observer that ignores everything.
pub struct Quiet;
impl Observer for Quiet {}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct Options {
    /// Output folder (`sweep.csv`, `sweep.json`).
    pub out_dir: PathBuf,
    /// Worker threads (at least 1).
    pub jobs: usize,
    /// Slice of the grid to run.
    pub shard: Shard,
    /// Continue the sweep in `out_dir`: keep its `ok` rows, redo the rest.
    pub resume: bool,
    /// Name and version of the program, for `sweep.json`.
    pub tool: String,
    /// The grid file and the base case file (hashed into `sweep.json`).
    pub files: (PathBuf, PathBuf),
}

/// What a sweep did.
#[derive(Debug, Clone)]
pub struct Report {
    /// The folder's manifest.
    pub manifest: Manifest,
    /// `sweep.csv` as written at the end, sorted by run id.
    pub table: Table,
    /// Runs of this shard.
    pub total: usize,
    /// Runs found done and kept (`--resume`).
    pub skipped: usize,
    /// Runs run now.
    pub ran: usize,
    /// Of those, failed.
    pub failed: usize,
    /// Whether a half-written last line of `sweep.csv` was dropped.
    pub repaired: bool,
    /// Worker threads used: `jobs`, but no more than the runs to run.
    pub jobs: usize,
    /// Wall time of the whole sweep, s.
    pub wall_s: f64,
}

enum Msg {
    Started(usize, Instant),
    Done(usize, Result<Figures, String>, f64),
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// The row of a finished run.
fn row(plan: &Plan, figures: &[String], run: &RunSpec, outcome: &Result<Figures, String>, wall_s: f64) -> Vec<String> {
    let mut cells = vec![run.id.to_string(), run.label.clone()];
    cells.extend(plan.cells(run));
    match outcome {
        Ok(f) => {
            cells.extend(figures.iter().map(|n| f.get(n).map(|v| v.to_string()).unwrap_or_default()));
            cells.push(STATUS_OK.into());
            cells.push(String::new());
        }
        Err(e) => {
            cells.extend(figures.iter().map(|_| String::new()));
            cells.push(STATUS_FAILED.into());
            cells.push(e.clone());
        }
    }
    cells.push(format!("{wall_s:.3}"));
    cells
}

/// Runs the shard `options.shard` of `plan` with `runner`, writing
/// `sweep.json` and `sweep.csv` into `options.out_dir`. `figures` are the
/// figure columns, in order.
pub fn run(
    plan: &Plan,
    figures: &[String],
    runner: &dyn Runner,
    observer: &mut dyn Observer,
    options: &Options,
) -> Result<Report, SweepError> {
    let t0 = Instant::now();
    if options.jobs == 0 {
        return Err(SweepError::Request("--jobs 0: at least one job is needed".into()));
    }
    let dir = &options.out_dir;
    let manifest = Manifest::new(plan, figures, (&options.files.0, &options.files.1), options.shard, &options.tool)?;
    std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
    // One writer at a time (a caller that holds the lock already shares it).
    let _lock = Lock::acquire(dir, "pfric sweep")?;
    let csv_path = dir.join("sweep.csv");
    let (kept, repaired) = if options.resume {
        resume_rows(&manifest, dir, &csv_path, runner)?
    } else {
        if csv_path.exists() {
            return Err(SweepError::Store {
                path: csv_path,
                message: "exists already: pass --resume to continue that sweep, or choose another --out".into(),
            });
        }
        (Table::new(manifest.columns.clone()), false)
    };
    // From here on the folder is being written: not complete until the
    // caller marks it so.
    Completion::clear(dir)?;
    manifest.write(dir)?;
    write_atomic(&csv_path, &kept.to_csv())?;
    let done: HashSet<usize> = (0..kept.rows.len()).filter_map(|r| kept.id(r)).collect();
    let shard_runs: Vec<&RunSpec> = plan.runs.iter().filter(|r| options.shard.contains(r.id)).collect();
    let pending: Vec<&RunSpec> = shard_runs.iter().copied().filter(|r| !done.contains(&r.id)).collect();
    let mut status = Status { total: shard_runs.len(), done: done.len(), skipped: done.len(), ..Status::default() };
    observer.begin(&status);

    let mut appender = Appender::open(&csv_path)?;
    let mut table = kept;
    // More threads than runs would only wait (and thousands of them stall
    // the machine).
    let jobs = options.jobs.min(pending.len()).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("pfric-sweep-{i}"))
        // The runs get the stack a program's main thread has.
        .stack_size(8 << 20)
        .build()
        .map_err(|e| SweepError::Pool(e.to_string()))?;
    let cancel = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<Msg>();
    let mut failure: Option<SweepError> = None;
    let (mut ran, mut failed) = (0usize, 0usize);
    std::thread::scope(|scope| {
        let pending = &pending;
        let cancel = &cancel;
        scope.spawn(move || {
            pool.scope_fifo(|s| {
                for &run in pending {
                    let tx = tx.clone();
                    s.spawn_fifo(move |_| {
                        if cancel.load(Ordering::Relaxed) {
                            return;
                        }
                        let start = Instant::now();
                        let _ = tx.send(Msg::Started(run.id, start));
                        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| runner.run(run)))
                            .unwrap_or_else(|p| Err(format!("the run panicked: {}", panic_text(p.as_ref()))));
                        let _ = tx.send(Msg::Done(run.id, outcome, start.elapsed().as_secs_f64()));
                    });
                }
            });
            drop(tx);
        });
        let by_id: HashMap<usize, &RunSpec> = pending.iter().map(|r| (r.id, *r)).collect();
        let mut in_flight: HashMap<usize, Instant> = HashMap::new();
        let slowest = |in_flight: &HashMap<usize, Instant>| {
            in_flight.iter().min_by_key(|(id, t)| (**t, **id)).map(|(id, t)| (by_id[id].label.clone(), t.elapsed()))
        };
        loop {
            match rx.recv_timeout(Duration::from_millis(250)) {
                Ok(Msg::Started(id, t)) => {
                    in_flight.insert(id, t);
                }
                Ok(Msg::Done(id, outcome, wall)) => {
                    in_flight.remove(&id);
                    let run = by_id[&id];
                    let cells = row(plan, figures, run, &outcome, wall);
                    if failure.is_none() {
                        if let Err(e) = appender.append(&cells) {
                            // The store is gone: start no more runs.
                            cancel.store(true, Ordering::Relaxed);
                            failure = Some(e);
                        }
                    }
                    table.rows.push(cells);
                    ran += 1;
                    status.done += 1;
                    if outcome.is_err() {
                        failed += 1;
                        status.failed += 1;
                    }
                    status.in_flight = in_flight.len();
                    status.slowest = slowest(&in_flight);
                    observer.finished(run, &outcome, wall, &status);
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    status.in_flight = in_flight.len();
                    status.slowest = slowest(&in_flight);
                    observer.tick(&status);
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
        }
    });
    if let Some(e) = failure {
        return Err(e);
    }
    table.sort_by_id();
    write_atomic(&csv_path, &table.to_csv())?;
    Ok(Report {
        manifest,
        table,
        total: shard_runs.len(),
        skipped: done.len(),
        ran,
        failed,
        repaired,
        jobs,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

/// `--resume`: the `ok` rows of this shard already in `sweep.csv` (first
/// of each run id), after checking that the folder is this sweep's.
fn resume_rows(
    manifest: &Manifest,
    dir: &Path,
    csv_path: &Path,
    runner: &dyn Runner,
) -> Result<(Table, bool), SweepError> {
    if !dir.join("sweep.json").exists() {
        if csv_path.exists() {
            return Err(SweepError::Store {
                path: csv_path.to_path_buf(),
                message: "has no sweep.json beside it, so it cannot be checked against this grid; move it away".into(),
            });
        }
        return Ok((Table::new(manifest.columns.clone()), false));
    }
    let old = Manifest::read(dir)?;
    if let Some(why) = manifest.mismatch(&old, dir) {
        return Err(SweepError::Mismatch { message: format!("cannot resume: {why}") });
    }
    if old.shard != manifest.shard {
        return Err(SweepError::Mismatch {
            message: format!("cannot resume: {} holds shard {}, not {}", dir.display(), old.shard, manifest.shard),
        });
    }
    if !csv_path.exists() {
        return Ok((Table::new(manifest.columns.clone()), false));
    }
    let (mut table, repaired) = Table::read(csv_path, &manifest.columns)?;
    let status = table.column("status").expect("status column");
    let mut seen = HashSet::new();
    table.rows.retain(|r| {
        let id: usize = r[0].parse().expect("checked on reading");
        r[status] == STATUS_OK
            && id < manifest.runs_total
            && manifest.shard.contains(id)
            && runner.outputs_complete(id)
            && seen.insert(id)
    });
    Ok((table, repaired))
}

/// Joins the output folders of shards of one grid into `out`: checks that
/// their manifests agree (same grid, base case and input file hashes, same
/// runs) and that every row is a run of its folder's shard (id and label
/// as the grid has them), and writes one `sweep.csv` sorted by run id and a
/// `sweep.json` of shard 1/1. `out` must not be an input, nor hold another
/// sweep (only an earlier merge of the same grid, which is replaced).
/// Returns the merged table, the ids of runs no folder has, and the lock of
/// `out` (held until the caller has written the rest and marked the folder
/// complete).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(Manifest, Table, Vec<usize>, Lock), SweepError> {
    let Some(first) = dirs.first() else {
        return Err(SweepError::Request("merge: name at least one sweep folder".into()));
    };
    let mut manifest = Manifest::read(first)?;
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    };
    if dirs.iter().any(|d| same(d, out)) {
        return Err(SweepError::Request(format!(
            "merge: the output folder {} is one of the inputs; choose another --out",
            out.display()
        )));
    }
    let mut table = Table::new(manifest.columns.clone());
    let mut from: HashMap<usize, &Path> = HashMap::new();
    for dir in dirs {
        let m = Manifest::read(dir)?;
        if let Some(why) = manifest.mismatch(&m, dir) {
            return Err(SweepError::Mismatch {
                message: format!("cannot merge {} and {}: {why}", first.display(), dir.display()),
            });
        }
        let csv_path = dir.join("sweep.csv");
        let (t, _) = Table::read(&csv_path, &manifest.columns)?;
        let label = t.column("label").expect("label column");
        for (r, cells) in t.rows.into_iter().enumerate() {
            let id: usize = cells[0].parse().expect("checked on reading");
            let row_error = |what: String| SweepError::Store {
                path: csv_path.clone(),
                message: format!("row {} (run_id {id}): {what}; it is not a run of this folder's sweep", r + 2),
            };
            match manifest.runs.iter().find(|run| run.id == id) {
                None => {
                    return Err(row_error(format!("the grid has runs 0 to {}", manifest.runs_total.saturating_sub(1))))
                }
                Some(run) if run.label != cells[label] => {
                    return Err(row_error(format!("label `{}`, the grid's run {id} is `{}`", cells[label], run.label)))
                }
                Some(_) if !m.shard.contains(id) => {
                    return Err(row_error(format!("the folder holds shard {}, which has no run {id}", m.shard)))
                }
                Some(_) => {}
            }
            if let Some(other) = from.insert(id, dir) {
                return Err(SweepError::Mismatch {
                    message: format!(
                        "cannot merge: run {id} is in both {} and {} (row {} of the latter); merge each shard once",
                        other.display(),
                        dir.display(),
                        r + 2
                    ),
                });
            }
            table.rows.push(cells);
        }
    }
    table.sort_by_id();
    let missing: Vec<usize> = (0..manifest.runs_total).filter(|id| !from.contains_key(id)).collect();
    manifest.shard = Shard::ALL;
    std::fs::create_dir_all(out).map_err(SweepError::io(out))?;
    let lock = Lock::acquire(out, "pfric sweep merge")?;
    refuse_other_sweep(&manifest, out)?;
    Completion::clear(out)?;
    manifest.write(out)?;
    write_atomic(&out.join("sweep.csv"), &table.to_csv())?;
    Ok((manifest, table, missing, lock))
}

/// `merge` into `out`: refused when `out` holds a sweep other than an
/// earlier finished merge of the same grid (a sweep's own folder, its kept
/// runs, an unfinished command's folder): merging over it would leave a
/// mixture of two sweeps.
fn refuse_other_sweep(manifest: &Manifest, out: &Path) -> Result<(), SweepError> {
    let holds = ["sweep.json", "sweep.csv", "runs"].into_iter().filter(|n| out.join(n).exists()).collect::<Vec<_>>();
    if holds.is_empty() {
        return Ok(());
    }
    let refuse = |why: String| {
        Err(SweepError::Request(format!(
            "merge: {} holds another sweep ({}): {why}; choose another --out, or remove it first",
            out.display(),
            holds.join(", ")
        )))
    };
    if holds.contains(&"runs") {
        return refuse("its kept runs (runs/) are not the merge's".into());
    }
    match Completion::read(out)? {
        Some(c) if c.by == "merge" => {}
        Some(c) => {
            return refuse(format!("a finished `pfric {}` wrote it", if c.by == "sweep" { "sweep" } else { &c.by }))
        }
        None => return refuse(format!("an unfinished command wrote it (no {COMPLETE_FILE})")),
    }
    let old = Manifest::read(out)?;
    if let Some(why) = manifest.mismatch(&old, out) {
        return refuse(format!("an earlier merge of another sweep: {why}"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CaseKeys, Grid};
    use toml::Value;

    struct AnyKey;
    impl CaseKeys for AnyKey {
        fn base_value(&self, key: &str) -> Result<Option<Value>, String> {
            Ok(Some(match key {
                "m.oil" => Value::String("SAE-40".into()),
                _ => Value::Float(1.0),
            }))
        }
        fn check(&self, _: &[(String, Value)]) -> Result<Vec<std::path::PathBuf>, String> {
            Ok(Vec::new())
        }
    }

    const GRID: &str = "[grid]\nbase = \"base.toml\"\ndesign = \"full-factorial\"\n\
        [[axis]]\nkey = \"m.a\"\nvalues = [1.0, 2.0, 3.0]\n\
        [[axis]]\nkey = \"m.b\"\nfrom = 1.0\nto = 4.0\nsteps = 4\n";

    /// A grid file and a base file in a temporary folder, and its plan.
    fn setup(grid: &str) -> (tempfile::TempDir, Plan, Options) {
        let dir = tempfile::tempdir().unwrap();
        let g = dir.path().join("g.toml");
        std::fs::write(&g, grid).unwrap();
        std::fs::write(dir.path().join("base.toml"), "x = 1\n").unwrap();
        let plan = Grid::read(&g).unwrap().plan(&AnyKey).unwrap();
        let options = Options {
            out_dir: dir.path().join("out"),
            jobs: 2,
            shard: Shard::ALL,
            resume: false,
            tool: "test".into(),
            files: (g, dir.path().join("base.toml")),
        };
        (dir, plan, options)
    }

    fn num(v: &Option<Value>) -> f64 {
        match v {
            Some(Value::Float(f)) => *f,
            _ => 1.0,
        }
    }

    /// The product a*b, and a failure for a = 2, b = 3.
    fn product(run: &RunSpec) -> Result<Figures, String> {
        let (a, b) = (num(&run.values[0]), num(&run.values[1]));
        if a == 2.0 && b == 3.0 {
            return Err("the solver gave up at a = 2, b = 3".into());
        }
        if a == 3.0 && b == 4.0 {
            panic!("index out of bounds");
        }
        Ok(Figures::from([("w".to_string(), Figure::Real(a * b)), ("n".to_string(), Figure::Int(run.id as i64))]))
    }

    fn figures() -> Vec<String> {
        vec!["w".to_string(), "n".to_string()]
    }

    fn content(t: &Table) -> Vec<Vec<String>> {
        let wall = t.column("wall_s").unwrap();
        t.rows
            .iter()
            .map(|r| r.iter().enumerate().filter(|(i, _)| *i != wall).map(|(_, c)| c.clone()).collect())
            .collect()
    }

    #[test]
    fn failures_do_not_stop_the_sweep_and_jobs_do_not_change_results() {
        let (_dir, plan, mut options) = setup(GRID);
        let mut results = Vec::new();
        for jobs in [1, 2, 3] {
            options.jobs = jobs;
            options.out_dir = options.out_dir.with_file_name(format!("out{jobs}"));
            let report = run(&plan, &figures(), &product, &mut Quiet, &options).unwrap();
            assert_eq!((report.total, report.ran, report.failed), (12, 12, 2));
            let text = std::fs::read_to_string(options.out_dir.join("sweep.csv")).unwrap();
            let (t, _) = Table::read(&options.out_dir.join("sweep.csv"), &report.manifest.columns).unwrap();
            assert_eq!(t, report.table, "{text}");
            results.push(content(&t));
        }
        assert_eq!(results[0], results[1]);
        assert_eq!(results[0], results[2]);
        let t = &results[0];
        // Row of a = 2, b = 3 (id 6): failed with the message; a = 3, b = 4 (id 11) panicked.
        assert_eq!(t[6][..4], ["6", "m.a=2 m.b=3", "2", "3"]);
        assert_eq!(t[6][6..], ["failed", "the solver gave up at a = 2, b = 3"]);
        assert_eq!(t[11][6], "failed");
        assert!(t[11][7].contains("panicked: index out of bounds"), "{:?}", t[11]);
        assert_eq!(t[5][4..7], ["4", "5", "ok"]);
    }

    #[test]
    fn resume_keeps_ok_rows_and_redoes_the_rest() {
        let (_dir, plan, mut options) = setup(GRID);
        let calls = std::sync::atomic::AtomicUsize::new(0);
        let counted = |run: &RunSpec| {
            calls.fetch_add(1, Ordering::Relaxed);
            product(run)
        };
        let full = run(&plan, &figures(), &counted, &mut Quiet, &options).unwrap();
        assert_eq!(calls.load(Ordering::Relaxed), 12);
        // Without --resume an existing sweep is not overwritten.
        let e = run(&plan, &figures(), &counted, &mut Quiet, &options).unwrap_err().to_string();
        assert!(e.contains("--resume"), "{e}");
        // Keep rows 0..4 and half of row 4, as a kill would.
        let csv = options.out_dir.join("sweep.csv");
        let text = std::fs::read_to_string(&csv).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let cut = format!("{}\n{}", lines[..5].join("\n"), &lines[5][..7]);
        std::fs::write(&csv, cut).unwrap();
        calls.store(0, Ordering::Relaxed);
        options.resume = true;
        let resumed = run(&plan, &figures(), &counted, &mut Quiet, &options).unwrap();
        assert!(resumed.repaired);
        assert_eq!((resumed.skipped, resumed.ran), (4, 8));
        assert_eq!(calls.load(Ordering::Relaxed), 8);
        assert_eq!(content(&resumed.table), content(&full.table));
        // Resuming a finished sweep redoes only the failed runs.
        calls.store(0, Ordering::Relaxed);
        let again = run(&plan, &figures(), &counted, &mut Quiet, &options).unwrap();
        assert_eq!((again.skipped, again.ran, calls.load(Ordering::Relaxed)), (10, 2, 2));
        assert_eq!(content(&again.table), content(&full.table));
        // Another grid file in the same folder is refused.
        std::fs::write(&options.files.0, GRID.replace("steps = 4", "steps = 4 # edited")).unwrap();
        let e = run(&plan, &figures(), &counted, &mut Quiet, &options).unwrap_err().to_string();
        assert!(e.contains("another grid file"), "{e}");
    }

    #[test]
    fn shards_merge_into_the_whole_sweep_and_mismatches_are_refused() {
        let (dir, plan, mut options) = setup(GRID);
        let whole = run(&plan, &figures(), &product, &mut Quiet, &options).unwrap();
        let mut dirs = Vec::new();
        for k in 1..=3 {
            options.shard = Shard { index: k, count: 3 };
            options.out_dir = dir.path().join(format!("shard{k}"));
            let r = run(&plan, &figures(), &product, &mut Quiet, &options).unwrap();
            assert_eq!(r.total, 4);
            assert!(r.table.rows.iter().all(|row| row[0].parse::<usize>().unwrap() % 3 == k - 1));
            dirs.push(options.out_dir.clone());
        }
        let (m, merged, missing, _lock) = merge(&dirs, &dir.path().join("merged")).unwrap();
        assert!(missing.is_empty());
        assert_eq!(m.shard, Shard::ALL);
        assert_eq!(content(&merged), content(&whole.table));
        let (_, partial, missing, _lock) = merge(&dirs[..2], &dir.path().join("partial")).unwrap();
        assert_eq!(missing, vec![2, 5, 8, 11]);
        assert_eq!(partial.rows.len(), 8);
        // A shard twice.
        let e = merge(&[dirs[0].clone(), dirs[0].clone()], &dir.path().join("twice")).unwrap_err().to_string();
        assert!(e.contains("in both"), "{e}");
        // Not over another sweep's folder (the whole sweep's, unmarked).
        let e = merge(&dirs, &dir.path().join("out")).unwrap_err().to_string();
        assert!(e.contains("holds another sweep") && e.contains("no sweep-complete.json"), "{e}");
        // Over an earlier, finished merge of the same grid: replaced.
        let again = dir.path().join("again");
        let (m, t, _, lock) = merge(&dirs, &again).unwrap();
        Completion::of("merge", &m, &t).write(&again).unwrap();
        drop(lock);
        assert_eq!(content(&merge(&dirs, &again).unwrap().1), content(&whole.table));
        // A row that is not a run of the grid, then one of another shard
        // (shard 1/3 holds runs 0, 3, 6, 9: rows 2 to 5).
        let csv = dirs[0].join("sweep.csv");
        let good = std::fs::read_to_string(&csv).unwrap();
        let first = good.lines().nth(1).unwrap();
        std::fs::write(&csv, format!("{good}{}\n", first.replacen("0,", "12,", 1))).unwrap();
        let e = merge(&dirs, &dir.path().join("alien")).unwrap_err().to_string();
        assert!(e.contains("row 6 (run_id 12)") && e.contains("runs 0 to 11"), "{e}");
        let other_shard = std::fs::read_to_string(dirs[1].join("sweep.csv")).unwrap();
        std::fs::write(&csv, format!("{good}{}\n", other_shard.lines().nth(1).unwrap())).unwrap();
        let e = merge(&dirs[..1], &dir.path().join("alien")).unwrap_err().to_string();
        assert!(e.contains("row 6 (run_id 1)") && e.contains("shard 1/3"), "{e}");
        std::fs::write(&csv, good).unwrap();
        // A shard of an edited grid file.
        std::fs::write(&options.files.0, GRID.replace("[1.0, 2.0, 3.0]", "[1.0, 2.0, 3.0] ")).unwrap();
        options.shard = Shard { index: 3, count: 3 };
        options.out_dir = dir.path().join("edited");
        run(&plan, &figures(), &product, &mut Quiet, &options).unwrap();
        let e = merge(&[dirs[0].clone(), dirs[1].clone(), options.out_dir.clone()], &dir.path().join("bad"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("another grid file") && e.contains("edited"), "{e}");
    }

    #[test]
    fn the_observer_sees_every_run() {
        struct Count(Vec<usize>, Status);
        impl Observer for Count {
            fn finished(&mut self, run: &RunSpec, _: &Result<Figures, String>, _: f64, s: &Status) {
                self.0.push(run.id);
                self.1 = s.clone();
            }
        }
        let (_dir, plan, options) = setup(GRID);
        let mut c = Count(Vec::new(), Status::default());
        run(&plan, &figures(), &product, &mut c, &options).unwrap();
        c.0.sort();
        assert_eq!(c.0, (0..12).collect::<Vec<_>>());
        assert_eq!((c.1.done, c.1.failed, c.1.total), (12, 2, 12));
    }
}
