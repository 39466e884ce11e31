//! `pfric sweep GRID.toml [--out DIR] [--jobs N] [--shard K/N] [--resume] [--keep-runs] [--formats svg,png] [--quiet]`
//! and `pfric sweep merge DIR... [--out DIR] [--formats svg,png]`; `--slurm` and
//! `pfric sweep status` are in `cmd/slurm.rs`.
//!
//! The engine side of the parameter sweep (the generic part is the
//! `pfric-sweep` crate): the grid's runs are validated against the case-key
//! registry by reading and building each run's case exactly as `pfric cycle
//! --set` would, and each run takes the case its check built and runs the
//! cycle with the film solver single-threaded, and its figures
//! are those of `summary.json`. A progress bar on stderr (off with
//! `--quiet`, and off when stderr is not a terminal), the sensitivity table
//! and its pictures for one-at-a-time sweeps. docs/sweep.md describes grid
//! files and the outputs.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{Map, Value as Json};
use toml::Value;

use pfric_dynamics::cycle::{CycleResult, Silent};
use pfric_sweep::{
    merge, run as run_sweep, sensitivity, CaseKeys, Completion, Design, Figure, Figures, Grid, Lock, Manifest, Measure,
    Observer, Options, RunSpec, Runner, Shard, Status, Table,
};

use crate::case::engine::{build, CycleCase, KEYS};
use crate::case::keys;
use crate::io::out_dir::Staged;
use crate::output::cycle::{summary_json, write_cycle_csv, write_summary_json};
use crate::plot::sweep::write_sensitivity_plots;
use crate::{Exit, EXIT_RUNS_FAILED};

/// Arguments of `pfric sweep`.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `merge`: join the output folders of shards.
    #[command(subcommand)]
    pub action: Option<SweepAction>,
    /// Grid file (TOML; docs/sweep.md).
    #[arg(required = true)]
    pub grid: Option<PathBuf>,
    /// Output folder (default: out/<grid name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Runs at a time, one core each (default: all cores).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run only the K-th of N slices of the grid (run ids with id % N = K - 1).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Continue the sweep in the output folder: keep its ok rows, redo the rest.
    #[arg(long)]
    pub resume: bool,
    /// Also keep each run's cycle.csv and summary.json in runs/<run id>/.
    #[arg(long)]
    pub keep_runs: bool,
    /// Picture formats of the sensitivity plots, comma separated (svg, png; empty: none).
    #[arg(long, value_name = "FMT,...", value_delimiter = ',', default_value = "svg,png")]
    pub formats: Vec<String>,
    /// Exit 0 even when runs failed (default: exit code 1, docs/sweep.md).
    #[arg(long)]
    pub allow_failed_runs: bool,
    /// Validate the grid and list its runs without running any.
    #[arg(long)]
    pub check: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run the sweep on a Slurm cluster: write batch scripts into the output folder (a job
    /// array of --tasks shards and a merge job) and submit them with sbatch (docs/cluster.md).
    /// With --resume: submit the shards that miss runs. --jobs is then the CPUs of each task
    /// (default 1).
    #[arg(long, conflicts_with_all = ["shard", "check", "quiet"])]
    pub slurm: bool,
    /// With --slurm: shards, one Slurm task each (default: one per --jobs runs, at most 100).
    #[arg(long, value_name = "N", requires = "slurm")]
    pub tasks: Option<usize>,
    /// With --slurm: an sbatch option for every job, written as an #SBATCH line (repeatable):
    /// --slurm-arg=--partition=short --slurm-arg=--time=2:00:00.
    #[arg(long = "slurm-arg", value_name = "ARG", requires = "slurm", allow_hyphen_values = true)]
    pub slurm_args: Vec<String>,
    /// With --slurm: one allocation running each shard as an srun step, then the merge,
    /// instead of a job array and a merge job.
    #[arg(long, requires = "slurm")]
    pub srun_steps: bool,
    /// With --slurm: write the scripts and print the sbatch commands; submit nothing.
    #[arg(long, requires = "slurm")]
    pub dry_run: bool,
}

/// Subcommands of `pfric sweep`.
#[derive(clap::Subcommand, Debug)]
pub enum SweepAction {
    /// Join shard output folders of one grid into one sweep.csv (and the
    /// sensitivity table once every run is there).
    Merge(MergeArgs),
    /// Runs done, failed and missing per shard of a sharded or Slurm sweep, read from the run
    /// stores, with the Slurm job states when scontrol is there.
    Status(crate::cmd::slurm::StatusArgs),
}

/// Arguments of `pfric sweep merge`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Output folders of `pfric sweep --shard K/N`.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Folder of the merged sweep (default: out/<grid name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Picture formats, comma separated (svg, png; empty: none).
    #[arg(long, value_name = "FMT,...", value_delimiter = ',', default_value = "svg,png")]
    pub formats: Vec<String>,
}

/// `name version`, recorded in sweep.json.
pub(crate) fn tool() -> String {
    format!("pfric {}", env!("CARGO_PKG_VERSION"))
}

/// A toml value as `--set` text (TOML syntax: strings quoted).
fn set_text(v: &Value) -> String {
    v.to_string()
}

fn to_sets(overrides: &[(String, Value)]) -> Vec<(String, String)> {
    overrides.iter().map(|(k, v)| (k.clone(), set_text(v))).collect()
}

/// A key's default in the case file's units, as a toml value.
fn default_value(spec: &keys::KeySpec) -> Option<Value> {
    match spec.default {
        keys::Default::Real(x) => Some(Value::Float(x)),
        keys::Default::Int(i) => Some(Value::Integer(i)),
        keys::Default::Text(t) => Some(Value::String(t.to_string())),
        keys::Default::Bool(b) => Some(Value::Boolean(b)),
        keys::Default::Required | keys::Default::None => None,
    }
}

/// Bytes of built cases the pre-flight check keeps for their runs (the
/// compliant skirt's dense compliance is nearly all of a built case): a
/// default 20 x 10 grid's case holds 0.6 MB, so a sweep of a thousand of
/// them is kept whole, while a grid study of fine film grids, whose cases
/// hold up to 6.4 GB each, keeps its runs' read values only and builds each
/// case when its run starts (holding every one at once would exhaust the
/// memory).
const KEPT_CASES_BYTES: usize = 1 << 30;

/// A run's case as the pre-flight check leaves it for the run: built, or
/// (past [`KEPT_CASES_BYTES`]) read and validated, built when the run starts.
enum Checked {
    Built(Box<(keys::Values, CycleCase)>),
    Read(keys::Values),
}

/// The bytes a built case holds in its compliance matrices.
fn case_bytes(case: &CycleCase) -> usize {
    case.engine.compliance().iter().flatten().map(|c| c.len() * c.len() * std::mem::size_of::<f64>()).sum()
}

/// The checks' cases waiting for their runs, by the runs' overrides (two
/// runs of one grid may have the same).
#[derive(Default)]
struct Waiting {
    cases: HashMap<String, Vec<Checked>>,
    kept_bytes: usize,
}

/// The case-key registry as the sweep's validator: base values from the
/// base case file, and each run checked by reading and building its case
/// (as `pfric cycle --set` would). The check's case is handed to the run
/// ([`EngineKeys::take`]): each run's case is read and built once.
pub(crate) struct EngineKeys {
    base: PathBuf,
    values: keys::Values,
    waiting: Mutex<Waiting>,
    /// Most bytes of built cases to keep ([`KEPT_CASES_BYTES`]).
    keep_bytes: usize,
    /// Cases built (by checks and runs): one per run while they fit in
    /// `keep_bytes`, two for a run past it.
    builds: AtomicUsize,
}

/// The key of a run's overrides in [`Waiting`].
fn overrides_key(overrides: &[(String, Value)]) -> String {
    overrides.iter().map(|(k, v)| format!("{k}={}\n", set_text(v))).collect()
}

impl EngineKeys {
    pub(crate) fn new(base: &Path) -> Result<EngineKeys> {
        let values = keys::read(KEYS, base, &[])?;
        Ok(EngineKeys {
            base: base.to_path_buf(),
            values,
            waiting: Mutex::new(Waiting::default()),
            keep_bytes: KEPT_CASES_BYTES,
            builds: AtomicUsize::new(0),
        })
    }

    fn build(&self, values: &keys::Values) -> Result<CycleCase, String> {
        self.builds.fetch_add(1, Ordering::Relaxed);
        build(values).map_err(|e| format!("{e:#}"))
    }

    /// The cases built so far.
    #[cfg(test)]
    pub(crate) fn builds(&self) -> usize {
        self.builds.load(Ordering::Relaxed)
    }

    /// Drops the checked cases of the runs `keep` does not want (those of
    /// other shards), which would otherwise be held to the end.
    pub(crate) fn retain_runs<'a>(&self, keep: impl Iterator<Item = &'a RunSpec>) {
        let mut wanted: HashMap<String, usize> = HashMap::new();
        for r in keep {
            *wanted.entry(overrides_key(&r.overrides)).or_default() += 1;
        }
        let mut waiting = self.waiting.lock().expect("no check panicked");
        waiting.cases.retain(|k, cases| {
            cases.truncate(wanted.get(k).copied().unwrap_or(0));
            !cases.is_empty()
        });
        waiting.kept_bytes = waiting
            .cases
            .values()
            .flatten()
            .map(|c| match c {
                Checked::Built(b) => case_bytes(&b.1),
                Checked::Read(_) => 0,
            })
            .sum();
    }

    /// The case of a run with `overrides`, as its check left it: built, or
    /// read and built now. A run the plan did not check (none in a sweep:
    /// the plan checks every run) is read and built here.
    pub(crate) fn take(&self, overrides: &[(String, Value)]) -> Result<(keys::Values, CycleCase), String> {
        let checked = {
            let mut waiting = self.waiting.lock().expect("no check panicked");
            let key = overrides_key(overrides);
            let checked = waiting.cases.get_mut(&key).and_then(Vec::pop);
            if waiting.cases.get(&key).is_some_and(Vec::is_empty) {
                waiting.cases.remove(&key);
            }
            if let Some(Checked::Built(b)) = &checked {
                waiting.kept_bytes -= case_bytes(&b.1);
            }
            checked
        };
        match checked {
            Some(Checked::Built(b)) => Ok(*b),
            Some(Checked::Read(values)) => {
                let case = self.build(&values)?;
                Ok((values, case))
            }
            None => {
                let values = keys::read(KEYS, &self.base, &to_sets(overrides)).map_err(|e| format!("{e:#}"))?;
                let case = self.build(&values)?;
                Ok((values, case))
            }
        }
    }
}

impl CaseKeys for EngineKeys {
    fn base_value(&self, key: &str) -> Result<Option<Value>, String> {
        let Some(spec) = keys::spec(KEYS, key) else {
            // The registry's own message, with its "did you mean".
            let probe = vec![(key.to_string(), Value::Boolean(false))];
            return Err(match keys::from_flat(KEYS, &self.base, probe) {
                Err(e) => e.to_string(),
                Ok(_) => format!("`{key}` is not a case key"),
            });
        };
        Ok(self.values.given().get(spec.path).cloned().or_else(|| default_value(spec)))
    }

    fn check(&self, overrides: &[(String, Value)]) -> Result<Vec<PathBuf>, String> {
        let values = keys::read(KEYS, &self.base, &to_sets(overrides)).map_err(|e| format!("{e:#}"))?;
        let case = self.build(&values)?;
        // The files the run reads (a path key naming no file is one the
        // case does not use: building it would have failed otherwise).
        let files = values.files().into_iter().filter(|p| p.is_file()).map(Path::to_path_buf).collect();
        let mut waiting = self.waiting.lock().expect("no check panicked");
        let bytes = case_bytes(&case);
        let checked = if waiting.kept_bytes + bytes <= self.keep_bytes {
            waiting.kept_bytes += bytes;
            Checked::Built(Box::new((values, case)))
        } else {
            Checked::Read(values)
        };
        waiting.cases.entry(overrides_key(overrides)).or_default().push(checked);
        Ok(files)
    }
}

/// Figures that lead the figure columns, in this order.
const LEAD_FIGURES: [&str; 9] = [
    "friction_work_j",
    "friction_work_hydro_j",
    "friction_work_contact_j",
    "friction_work_thrust_j",
    "friction_work_antithrust_j",
    "fmep_kpa",
    "mean_friction_power_w",
    "min_gap_um",
    "periodic",
];

/// The figure column of a run retried on a finer film grid
/// (`solver.refine_on_failure`): the first grid and its error, in one line;
/// empty for a run that was not retried.
const FIRST_ATTEMPT: &str = "first_attempt";

/// The figure columns: every scalar of summary.json and [`FIRST_ATTEMPT`],
/// the friction figures first, then the others in alphabetical order.
pub(crate) fn figure_names() -> Vec<String> {
    match summary_json(&CycleResult::default(), Map::new()) {
        Json::Object(m) => {
            let mut names: Vec<String> =
                m.into_iter().filter(|(_, v)| !(v.is_array() || v.is_object())).map(|(k, _)| k).collect();
            names.push(FIRST_ATTEMPT.to_string());
            names.sort_by_key(|n| (LEAD_FIGURES.iter().position(|l| l == n).unwrap_or(LEAD_FIGURES.len()), n.clone()));
            names
        }
        _ => Vec::new(),
    }
}

fn figures_of(summary: &Json, names: &[String]) -> Figures {
    let mut f = Figures::new();
    for n in names {
        let fig = match &summary[n.as_str()] {
            Json::Number(x) if x.is_i64() => Figure::Int(x.as_i64().expect("i64")),
            Json::Number(x) => Figure::Real(x.as_f64().unwrap_or(f64::NAN)),
            Json::Bool(b) => Figure::Bool(*b),
            Json::String(s) => Figure::Text(s.clone()),
            _ => continue,
        };
        f.insert(n.clone(), fig);
    }
    f
}

/// One run: the base case with the run's overrides, the cycle, the figures
/// of summary.json.
struct EngineRunner<'a> {
    /// The plan's checks, holding each run's case.
    keys: &'a EngineKeys,
    figures: Vec<String>,
    keep: Option<PathBuf>,
}

impl EngineRunner<'_> {
    fn keep(
        &self,
        run: &RunSpec,
        result: &std::result::Result<CycleResult, String>,
        first_attempt: Option<Json>,
    ) -> Result<(), String> {
        let Some(root) = &self.keep else { return Ok(()) };
        let target = root.join(run.id.to_string());
        let io = |e: anyhow::Error| format!("keeping run {} in {}: {e:#}", run.id, target.display());
        std::fs::create_dir_all(root).map_err(|e| io(e.into()))?;
        // Written whole beside runs/<id>/ and renamed into place: a kept run
        // folder is complete or absent (the sweep holds the folder's lock, so
        // the run id tells the writers apart).
        let staged = Staged::begin(&target, "run").map_err(io)?;
        let dir = staged.path().to_path_buf();
        let mut extra = Map::new();
        extra.insert("run_id".into(), run.id.into());
        extra.insert("label".into(), run.label.clone().into());
        let inputs: Map<String, Json> =
            run.overrides.iter().map(|(k, v)| (k.clone(), serde_json::to_value(v).unwrap_or(Json::Null))).collect();
        extra.insert("overrides".into(), inputs.into());
        if let Some(first) = first_attempt {
            extra.insert("first_attempt".into(), first);
        }
        match result {
            Ok(r) => {
                extra.insert("status".into(), if r.summary.periodic { "ok" } else { "not-periodic" }.into());
                write_cycle_csv(&dir.join("cycle.csv"), r).map_err(io)?;
                write_summary_json(&dir.join("summary.json"), r, extra).map_err(io)?;
            }
            Err(msg) => {
                extra.insert("status".into(), "failed".into());
                extra.insert("error".into(), msg.clone().into());
                let text = serde_json::to_string_pretty(&Json::Object(extra)).expect("json");
                pfric_sweep::write_file(&dir.join("summary.json"), (text + "\n").as_bytes())
                    .map_err(|e| io(e.into()))?;
            }
        }
        staged.commit().map_err(io)
    }
}

impl Runner for EngineRunner<'_> {
    /// With `--keep-runs`, an ok run without its complete folder is run again.
    fn outputs_complete(&self, id: usize) -> bool {
        self.keep.as_ref().is_none_or(|root| root.join(id.to_string()).join("summary.json").is_file())
    }

    fn run(&self, run: &RunSpec) -> std::result::Result<Figures, String> {
        // The case the plan's check read and built.
        let (values, case) = self.keys.take(&run.overrides)?;
        // A coupling failure is retried on a finer film grid (with
        // solver.refine_on_failure); the grid run is in the figures.
        let attempt = crate::cmd::cycle::run_case(values, case, &mut Silent);
        let (first_json, first_text) = (attempt.first_attempt_json(), attempt.first_attempt_text());
        let grid = attempt.film_grid();
        let result = attempt.result.map_err(|e| match &first_text {
            // A failed run's figures are empty, so the error names both attempts.
            Some(first) => format!(
                "on the {} x {} film grid: {}; the first attempt, on {first}",
                grid[0],
                grid[1],
                crate::cmd::cycle::error_chain(&e)
            ),
            None => crate::cmd::cycle::error_chain(&e),
        });
        self.keep(run, &result, first_json)?;
        let result = result?;
        let mut figures = figures_of(&summary_json(&result, Map::new()), &self.figures);
        if let Some(text) = first_text {
            figures.insert(FIRST_ATTEMPT.to_string(), Figure::Text(text));
        }
        Ok(figures)
    }
}

/// The progress bar: runs done/failed/total, ETA, the slowest run in flight.
struct Bar {
    bar: Option<ProgressBar>,
}

impl Bar {
    fn show(&self, s: &Status) {
        if let Some(b) = &self.bar {
            b.set_position(s.done as u64);
            let slow = s
                .slowest
                .as_ref()
                .map(|(label, t)| format!(", slowest in flight: {label} {:.0} s", t.as_secs_f64()))
                .unwrap_or_default();
            b.set_message(format!("{} failed, {} running{slow}", s.failed, s.in_flight));
        }
    }
}

impl Observer for Bar {
    fn begin(&mut self, s: &Status) {
        if let Some(b) = &self.bar {
            b.set_length(s.total as u64);
            b.set_position(s.done as u64);
            b.reset_eta();
            if s.skipped > 0 {
                b.println(format!("{} of {} runs already done; running the rest", s.skipped, s.total));
            }
        }
    }
    fn finished(&mut self, run: &RunSpec, outcome: &std::result::Result<Figures, String>, wall_s: f64, s: &Status) {
        if let (Some(b), Err(e)) = (&self.bar, outcome) {
            b.println(format!("run {} ({}) failed after {wall_s:.1} s: {e}", run.id, run.label));
        }
        self.show(s);
    }
    fn tick(&mut self, s: &Status) {
        self.show(s);
    }
}

/// The friction figures of the sensitivity table.
pub fn friction_measure() -> Measure {
    Measure {
        total: "friction_work_j".into(),
        parts: vec!["friction_work_hydro_j".into(), "friction_work_contact_j".into()],
        unit: "J".into(),
        note: Some(FIRST_ATTEMPT.into()),
    }
}

/// Whether `name` is a file [`write_outputs`] writes (the sensitivity
/// table and its pictures), which a new write of the folder replaces.
fn is_sensitivity_output(name: &str) -> bool {
    let picture = name.ends_with(".svg") || name.ends_with(".png");
    matches!(name, "sensitivity.csv" | "sensitivity.md" | "sensitivity.csv.tmp" | "sensitivity.md.tmp")
        || (picture
            && (name.starts_with("sensitivity.") || name.starts_with("tornado.") || name.starts_with("friction_")))
}

/// Removes the sensitivity table and pictures an earlier write of `dir`
/// left, so that the folder never holds pictures of two sweeps (an earlier
/// `--formats`, an earlier merge).
fn clear_outputs(dir: &Path) -> Result<()> {
    let entries = std::fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot list {}", dir.display()))?;
        if entry.file_type().is_ok_and(|t| t.is_file()) && is_sensitivity_output(&entry.file_name().to_string_lossy()) {
            std::fs::remove_file(entry.path()).with_context(|| format!("cannot remove {}", entry.path().display()))?;
        }
    }
    Ok(())
}

/// Writes the sensitivity table and pictures of a complete one-at-a-time
/// sweep into `dir` (after removing an earlier write's); returns the
/// ranking lines to print.
fn write_outputs(dir: &Path, manifest: &Manifest, table: &Table, formats: &[String]) -> Result<Vec<String>> {
    clear_outputs(dir)?;
    if manifest.design != Design::OneAtATime {
        return Ok(Vec::new());
    }
    let s = sensitivity(manifest, table, &friction_measure())?;
    s.write(dir, &manifest.name)?;
    let pictures = write_sensitivity_plots(dir, &s, formats)?;
    let mut lines = vec![format!(
        "  base case: {}",
        s.base.total.map(|t| format!("friction work {t:.3} J per cycle")).unwrap_or_else(|| s.base.status.clone())
    )];
    for a in &s.axes {
        let (first, last) = (a.steps.first(), a.steps.last());
        let end = |x: Option<&pfric_sweep::Step>| {
            x.map(|s| {
                format!("{} {}", s.value, s.point.total.map(|t| format!("{t:.3} J")).unwrap_or(s.point.status.clone()))
            })
            .unwrap_or_default()
        };
        lines.push(format!(
            "  {}. {:<24} effect {} ({} -> {})",
            a.rank,
            a.label,
            a.effect_pct.map(|e| format!("{e:5.1} %")).unwrap_or_else(|| "    -".into()),
            end(first),
            end(last)
        ));
    }
    lines.push(format!(
        "  wrote sensitivity.csv, sensitivity.md{}",
        if pictures.is_empty() { String::new() } else { format!(" and {} pictures", pictures.len()) }
    ));
    Ok(lines)
}

/// Runs `pfric sweep`.
pub fn run(args: &SweepArgs, out: &mut dyn Write) -> Result<()> {
    match &args.action {
        Some(SweepAction::Merge(m)) => return run_merge(m, out),
        Some(SweepAction::Status(s)) => return crate::cmd::slurm::run_status(s, out),
        None => {}
    }
    let grid_path = args.grid.as_ref().context("a grid file is required")?;
    let formats = crate::plot::picture_formats(&args.formats)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s).map_err(anyhow::Error::msg)?,
        None => Shard::ALL,
    };
    let jobs = local_jobs(args.jobs)?;
    let grid = Grid::read(grid_path)?;
    let keys = EngineKeys::new(&grid.base).with_context(|| format!("{}: the base case", grid_path.display()))?;
    let plan = grid.plan(&keys)?;
    if args.slurm {
        return crate::cmd::slurm::submit(args, grid_path, &grid, &plan, out);
    }
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(&plan.name));
    if args.check {
        let in_shard = plan.runs.iter().filter(|r| shard.contains(r.id)).count();
        writeln!(
            out,
            "{}: {} design on {}, {} runs{}, every run valid",
            grid_path.display(),
            plan.design.name(),
            grid.base.display(),
            plan.runs.len(),
            if shard == Shard::ALL { String::new() } else { format!(" ({in_shard} in shard {shard})") }
        )?;
        for r in plan.runs.iter().filter(|r| shard.contains(r.id)) {
            writeln!(out, "  {:>4}  {}", r.id, r.label)?;
        }
        return Ok(());
    }
    // One writer per folder for the whole command, sensitivity outputs and
    // completion marker included (the sweep's own lock is this one, shared).
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let _lock = Lock::acquire(&dir, "pfric sweep")?;
    // Each run is single-threaded inside, so N jobs use N cores.
    faer::set_global_parallelism(faer::Par::Seq);
    let figures = figure_names();
    // The other shards' cases are not run here.
    keys.retain_runs(plan.runs.iter().filter(|r| shard.contains(r.id)));
    let runner = EngineRunner { keys: &keys, figures: figures.clone(), keep: args.keep_runs.then(|| dir.join("runs")) };
    let bar = (!args.quiet).then(|| {
        let b = ProgressBar::new(0);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs, {msg} (ETA {eta})",
            )
            .expect("static template")
            .progress_chars("=> "),
        );
        b
    });
    let mut observer = Bar { bar };
    let options = Options {
        out_dir: dir.clone(),
        jobs,
        shard,
        resume: args.resume,
        tool: tool(),
        files: (grid_path.clone(), grid.base.clone()),
    };
    let report = run_sweep(&plan, &figures, &runner, &mut observer, &options);
    if let Some(b) = &observer.bar {
        b.finish_and_clear();
    }
    let report = report?;
    writeln!(out, "pfric sweep {}  ->  {}", grid_path.display(), dir.display())?;
    writeln!(
        out,
        "  {} design, {} runs{}: {} run now ({} failed){}{}, {:.1} s with {} jobs",
        plan.design.name(),
        report.total,
        if shard == Shard::ALL { String::new() } else { format!(" in shard {shard} of {}", plan.runs.len()) },
        report.ran,
        report.failed,
        if report.skipped > 0 { format!(", {} kept from before", report.skipped) } else { String::new() },
        if report.repaired { ", a half-written last line dropped" } else { "" },
        report.wall_s,
        report.jobs
    )?;
    let failed_total = (0..report.table.rows.len()).filter(|&r| report.table.get(r, "status") != "ok").count();
    if failed_total > 0 {
        writeln!(out, "  {failed_total} runs failed: their error is in sweep.csv; --resume runs them again")?;
    }
    if shard != Shard::ALL {
        writeln!(out, "  shard {shard} done; join the shards' folders with `pfric sweep merge DIR...`")?;
    } else {
        for line in write_outputs(&dir, &report.manifest, &report.table, &formats)? {
            writeln!(out, "{line}")?;
        }
    }
    // The last write: the folder is complete.
    Completion::of("sweep", &report.manifest, &report.table).write(&dir)?;
    if failed_total > 0 && !args.allow_failed_runs {
        return Err(anyhow::Error::new(Exit {
            code: EXIT_RUNS_FAILED,
            message: format!(
                "{failed_total} of {} runs failed (exit code {EXIT_RUNS_FAILED}; --allow-failed-runs exits 0)",
                report.total
            ),
        }));
    }
    Ok(())
}

/// Runs `pfric sweep merge`.
fn run_merge(args: &MergeArgs, out: &mut dyn Write) -> Result<()> {
    let formats = crate::plot::picture_formats(&args.formats)?;
    let first = Manifest::read(args.dirs.first().context("name at least one sweep folder")?)?;
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(&first.name));
    let (manifest, table, missing, _lock) = merge(&args.dirs, &dir)?;
    writeln!(out, "pfric sweep merge  ->  {}", dir.display())?;
    writeln!(
        out,
        "  {} rows from {} folders of grid {} ({} runs)",
        table.rows.len(),
        args.dirs.len(),
        manifest.grid_file,
        manifest.runs_total
    )?;
    if !missing.is_empty() {
        let ids: Vec<String> = missing.iter().take(20).map(|i| i.to_string()).collect();
        writeln!(
            out,
            "  {} runs are in no folder (ids {}{}); the sensitivity table needs them all",
            missing.len(),
            ids.join(", "),
            if missing.len() > 20 { ", ..." } else { "" }
        )?;
        // No sensitivity table of an incomplete grid (nor an earlier merge's).
        clear_outputs(&dir)?;
    } else {
        for line in write_outputs(&dir, &manifest, &table, &formats)? {
            writeln!(out, "{line}")?;
        }
    }
    // The last write: the merge finished (its missing runs are recorded).
    Completion::of("merge", &manifest, &table).write(&dir)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure_columns_are_the_scalars_of_summary_json() {
        let names = figure_names();
        for key in ["friction_work_j", "friction_work_hydro_j", "friction_work_contact_j", "fmep_kpa", "periodic"] {
            assert!(names.iter().any(|n| n == key), "{key} missing from {names:?}");
        }
        assert!(!names.iter().any(|n| n == "cycle_changes_um"));
        assert_eq!(names[..3], ["friction_work_j", "friction_work_hydro_j", "friction_work_contact_j"]);
    }

    fn grid(name: &str) -> Grid {
        Grid::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/thesis/ci").join(name)).unwrap()
    }

    /// The pre-flight check reads and builds each run's case once, and the
    /// run takes that case instead of building its own; a run of another
    /// shard gives its case up.
    #[test]
    fn each_run_case_is_built_once() {
        let grid = grid("4-4-clearance.toml");
        let keys = EngineKeys::new(&grid.base).unwrap();
        let plan = grid.plan(&keys).unwrap();
        assert_eq!(plan.runs.len(), 3);
        assert_eq!(keys.builds(), 3, "the check builds each run's case");
        let shard = Shard::parse("1/2").unwrap();
        keys.retain_runs(plan.runs.iter().filter(|r| shard.contains(r.id)));
        for r in plan.runs.iter().filter(|r| shard.contains(r.id)) {
            let (values, case) = keys.take(&r.overrides).unwrap();
            let clearance = values.real("skirt.clearance_um");
            assert_eq!(case.engine.case().skirt.clearance, clearance, "run {}: its own case", r.id);
            // um in the grid, m in the case: equal to rounding.
            let asked = r.overrides.iter().find(|(k, _)| k == "skirt.clearance_um").unwrap().1.as_float().unwrap();
            assert!((clearance * 1e6 - asked).abs() < 1e-9, "run {}: {clearance} m for {asked} um", r.id);
        }
        assert_eq!(keys.builds(), 3, "the runs took the checks' cases");
        let waiting = keys.waiting.lock().unwrap();
        assert!(waiting.cases.is_empty() && waiting.kept_bytes == 0, "the other shard's case was dropped");
    }

    /// Past the bytes it may keep, the check keeps the read values and the
    /// run builds its case when it starts.
    #[test]
    fn cases_past_the_memory_budget_are_built_by_their_run() {
        let grid = grid("4-2-viscosity.toml");
        let mut keys = EngineKeys::new(&grid.base).unwrap();
        keys.keep_bytes = 0;
        let plan = grid.plan(&keys).unwrap();
        assert_eq!(keys.builds(), plan.runs.len());
        for r in &plan.runs {
            let (values, _) = keys.take(&r.overrides).unwrap();
            let asked = r.overrides.iter().find(|(k, _)| k == "oil.grade").unwrap();
            assert_eq!(Value::String(values.text("oil.grade").into()), asked.1);
        }
        assert_eq!(keys.builds(), 2 * plan.runs.len());
    }

    #[test]
    fn set_text_reads_back_as_the_same_value() {
        for v in [Value::Float(0.1), Value::Float(20.0), Value::Integer(6), Value::String("SAE-20".into())] {
            assert_eq!(keys::parse_set_value(&set_text(&v)), v);
        }
    }
}

/// The runs at a time of a local `--jobs` (sweep and calibrate): all cores
/// by default, and never more than the cores, since each run takes a core
/// (more jobs would only share them, and thousands of threads stall the
/// machine).
pub(crate) fn local_jobs(requested: Option<usize>) -> Result<usize> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    match requested {
        Some(0) => bail!("--jobs 0: at least one job is needed"),
        Some(n) if n > cores => {
            eprintln!("note: --jobs {n}: running {cores} at a time, one per core of this machine");
            Ok(cores)
        }
        Some(n) => Ok(n),
        None => Ok(cores),
    }
}
