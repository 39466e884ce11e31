//! `pfric calibrate FIT.toml [--out DIR] [--jobs N] [--resume] [--quiet] [--set KEY=VALUE]...`:
//! fits case keys to measurements (docs/calibrate.md): the arguments and the
//! fit's orchestration; the parts are in `crate::calibrate`.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

use pfric_sweep::Lock;

use crate::calibrate::optimise::{Evaluation, Evaluator};
use crate::calibrate::{fit_file, optimise, output, store};

/// Arguments of `pfric calibrate`.
#[derive(clap::Args, Debug)]
pub struct CalibrateArgs {
    /// Calibration file (TOML; docs/calibrate.md).
    #[arg(required_unless_present = "reference")]
    pub fit: Option<PathBuf>,
    /// Output folder (default: out/calibrate-<fit file name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Runs at a time, one core each (default: all cores).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Continue the calibration in the output folder: re-use its finished runs (by their inputs' hash).
    #[arg(long)]
    pub resume: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Override a key: `fit.*` keys of FIT.toml's [fit], any other a case key of every run (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Print the FIT.toml key reference (the generated section of docs/calibrate.md) and exit.
    #[arg(long, conflicts_with_all = ["fit", "out", "jobs", "resume", "set"])]
    pub reference: bool,
}

/// The marker written last: the folder holds a finished calibration.
pub const COMPLETE_FILE: &str = "calibrate-complete.json";
/// What the folder's runs were made from, checked by `--resume`.
const INPUTS_FILE: &str = "calibrate-inputs.json";

/// The hashes of everything a calibration reads: FIT.toml, the base case,
/// the trace files, the command line's `--set`s.
fn inputs_record(fit: &fit_file::Fit, sets: &[(String, String)]) -> Result<serde_json::Value> {
    let mut traces = serde_json::Map::new();
    for t in &fit.targets {
        if let fit_file::TargetKind::Trace { file, .. } = &t.kind {
            traces.insert(file.display().to_string(), pfric_sweep::hash_file(file)?.into());
        }
    }
    Ok(serde_json::json!({
        "tool": crate::cmd::sweep::tool(),
        "fit_file": fit.file.display().to_string(),
        "fit_hash": pfric_sweep::hash_file(&fit.file)?,
        "base_hash": pfric_sweep::hash_file(&fit.base)?,
        "traces": traces,
        "set": sets.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>(),
    }))
}

/// Prepares `dir`: a new calibration refuses a folder that holds one; a
/// `--resume` refuses one made from other inputs.
fn prepare(dir: &Path, resume: bool, record: &serde_json::Value) -> Result<()> {
    let inputs = dir.join(INPUTS_FILE);
    if inputs.exists() {
        if !resume {
            bail!(
                "{} holds a calibration already: pass --resume to continue it (its finished runs are re-used), or \
                 choose another --out",
                dir.display()
            );
        }
        let text = std::fs::read_to_string(&inputs).with_context(|| format!("cannot read {}", inputs.display()))?;
        let old: serde_json::Value =
            serde_json::from_str(&text).with_context(|| format!("{}: not JSON", inputs.display()))?;
        for key in ["fit_hash", "base_hash", "traces", "set", "tool"] {
            if old[key] != record[key] {
                bail!(
                    "cannot resume in {}: its calibration was made from other inputs (`{key}` differs: {} then, {} now); \
                     choose another --out",
                    dir.display(),
                    old[key],
                    record[key]
                );
            }
        }
    } else if dir.join("runs").exists() {
        bail!(
            "{} holds runs/ but no {INPUTS_FILE}: it is not a calibration folder; choose another --out",
            dir.display()
        );
    }
    // From here on the folder is being written: not complete until the end.
    let marker = dir.join(COMPLETE_FILE);
    if marker.exists() {
        std::fs::remove_file(&marker).with_context(|| format!("cannot remove {}", marker.display()))?;
    }
    let text = serde_json::to_string_pretty(record)? + "\n";
    pfric_sweep::write_atomic(&inputs, text.as_bytes())?;
    Ok(())
}

/// Runs `pfric calibrate`.
pub fn run(args: &CalibrateArgs, out: &mut dyn Write) -> Result<()> {
    if args.reference {
        write!(out, "{}", fit_file::reference())?;
        return Ok(());
    }
    let t0 = std::time::Instant::now();
    let fit_path = args.fit.as_ref().context("a FIT.toml is required")?;
    let sets = crate::cmd::cycle::parse_sets(&args.set)?;
    let fit = fit_file::read(fit_path, &sets)?;
    let jobs = crate::cmd::sweep::local_jobs(args.jobs)?;
    let stem = fit_path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "fit".into());
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("calibrate-{stem}")));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let _lock = Lock::acquire(&dir, "pfric calibrate")?;
    let record = inputs_record(&fit, &sets)?;
    prepare(&dir, args.resume, &record)?;
    // Each run is single-threaded inside, so N jobs use N cores.
    faer::set_global_parallelism(faer::Par::Seq);
    let mut store = store::Store::open(&dir, &fit.file, &fit.base, jobs)?;

    let bar = (!args.quiet).then(|| {
        let b = ProgressBar::new(fit.max_iterations);
        b.set_style(
            ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} {pos} points, {msg}")
                .expect("static template")
                .progress_chars("=> "),
        );
        b
    });
    let mut progress = |history: &[Evaluation], runs: Option<&pfric_sweep::Status>| {
        let Some(b) = &bar else { return };
        b.set_length(b.length().unwrap_or(0).max(history.len() as u64 + 1));
        b.set_position(history.len() as u64);
        let best = history.iter().map(|e| e.objective).fold(f64::INFINITY, f64::min);
        let runs = runs.map(|s| format!(", runs of this batch {}/{}", s.done, s.total)).unwrap_or_default();
        b.set_message(format!("best objective {best:.4e}{runs}"));
    };
    let evaluator = Evaluator::new(&fit, &mut store, &mut progress);
    let outcome = optimise::optimise(&fit, &evaluator);
    let outcome = match outcome {
        Ok(o) => o,
        Err(e) => {
            if let Some(b) = &bar {
                b.finish_and_clear();
            }
            return Err(e.context("the optimiser stopped"));
        }
    };
    let history = evaluator.history.borrow().clone();
    let best =
        history.iter().filter(|e| e.objective.is_finite()).min_by(|a, b| a.objective.total_cmp(&b.objective)).cloned();
    let Some(best) = best else {
        if let Some(b) = &bar {
            b.finish_and_clear();
        }
        let why = history.first().and_then(|e| e.residuals.as_ref().err().cloned()).unwrap_or_default();
        bail!("no point of the calibration could be evaluated (every point had a failed run; the first: {why})");
    };
    let jac = output::jacobian(&fit, &evaluator, &best);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let jac = jac?;
    drop(evaluator);
    let report = output::Report {
        fit: &fit,
        dir: &dir,
        history: &history,
        best: &best,
        jacobian: &jac,
        iterations: outcome.iterations,
        termination: &outcome.termination,
        runs_ran: store.ran,
        runs_reused: store.reused,
        wall_s: t0.elapsed().as_secs_f64(),
        jobs,
    };
    report.write(out)?;
    // The last write: the folder holds a finished calibration.
    let marker = serde_json::json!({"by": "calibrate", "points": history.len(), "objective": best.objective});
    pfric_sweep::write_atomic(&dir.join(COMPLETE_FILE), (serde_json::to_string_pretty(&marker)? + "\n").as_bytes())?;
    Ok(())
}
