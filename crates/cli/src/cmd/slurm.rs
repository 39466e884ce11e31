//! `pfric sweep GRID --slurm [--tasks N] [--jobs J] [--slurm-arg ARG]... [--srun-steps] [--resume] [--dry-run]`
//! and `pfric sweep status DIR... [--complete]`.
//!
//! A sweep on a Slurm cluster is the sweep's own shards (`--shard K/N`)
//! run as Slurm work and joined by `pfric sweep merge`: pfric writes plain
//! batch scripts into the output folder and submits them with `sbatch`;
//! Slurm does the queueing, the requeueing and the accounting. The folder:
//!
//! ```text
//! OUT/slurm/sweep-slurm.json   what was split how and submitted when (job ids)
//! OUT/slurm/tasks.sbatch       the job array: task K runs shard K/N into OUT/shards/K/
//! OUT/slurm/merge.sbatch       the merge, after the array has ended (afterany)
//! OUT/slurm/steps.sbatch       --srun-steps: one allocation, one srun step per shard, then the merge
//! OUT/slurm/logs/              shard-K.out, merge.out, steps.out (appended on every attempt)
//! OUT/shards/K/                shard K's run store (sweep.json, sweep.csv)
//! OUT/sweep.csv, sweep.json    the merged sweep, written once every run has a row
//! ```
//!
//! The run stores, not Slurm's job states, say what is done: every task
//! resumes its shard's store (so a requeued task redoes only the runs
//! without a row), the merge runs whatever the tasks' states and merges
//! only a complete grid, and a resubmission (`--resume`) runs the shards
//! that still miss runs. Slurm's states are shown beside the stores' counts
//! by `pfric sweep status` when `scontrol` is there. docs/cluster.md.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};

use pfric_sweep::{hash_file, shard_progress, write_atomic, Grid, Manifest, Plan, Shard, ShardProgress};

use crate::cmd::sweep::SweepArgs;

/// Format tag of `sweep-slurm.json`.
const FORMAT: &str = "pfric-slurm/1";
/// Default most tasks: one run per task up to this many, so that a first
/// submission does not flood a queue (docs/cluster.md, how many tasks).
const DEFAULT_MAX_TASKS: usize = 100;
/// How long `sbatch` may take to answer.
const SBATCH_TIMEOUT: Duration = Duration::from_secs(60);
/// How long `scontrol` may take to answer (without munged, Slurm clients hang for minutes).
const SCONTROL_TIMEOUT: Duration = Duration::from_secs(20);

/// sbatch options that pfric writes itself, each with what to use instead.
const RESERVED: [(&str, Option<char>, &str); 9] = [
    ("--array", Some('a'), "pfric sets the array to the shards; choose their number with --tasks"),
    ("--output", Some('o'), "the logs go to OUT/slurm/logs/"),
    ("--error", Some('e'), "the logs go to OUT/slurm/logs/"),
    ("--dependency", Some('d'), "pfric makes the merge depend on the array"),
    ("--ntasks", Some('n'), "a task is one shard; choose the shards with --tasks"),
    ("--cpus-per-task", Some('c'), "use --jobs N, the runs at a time in each task"),
    ("--open-mode", None, "the logs are appended, so a requeued task's log keeps every attempt"),
    ("--parsable", None, "pfric reads the job id itself"),
    ("--wait", Some('W'), "pfric submits and returns; follow with pfric sweep status"),
];

/// How the shards run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// A job array of one task per shard, and a merge job.
    Array,
    /// One allocation of one task per shard, an srun step each, then the merge.
    Steps,
}

/// One `sbatch` of the sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Submission {
    /// Array or steps.
    pub mode: Mode,
    /// The shards it runs (empty: only the merge).
    pub shards: Vec<usize>,
    /// The job array (array mode) or the allocation of the steps and the merge (steps mode).
    pub work_job: Option<String>,
    /// The merge job (array mode).
    pub merge_job: Option<String>,
    /// When, in seconds since 1970 (UTC).
    pub submitted_unix_s: u64,
}

/// `OUT/slurm/sweep-slurm.json`: the grid, its split, and every submission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Record {
    /// [`FORMAT`].
    pub format: String,
    /// The grid file, absolute.
    pub grid_file: String,
    /// Its hash (as in the shards' sweep.json).
    pub grid_hash: String,
    /// The base case's hash.
    pub base_hash: String,
    /// Runs of the grid.
    pub runs_total: usize,
    /// Shards (one Slurm task each).
    pub tasks: usize,
    /// CPUs of each task (`--jobs`).
    pub cpus_per_task: usize,
    /// Oldest first.
    pub submissions: Vec<Submission>,
}

fn record_path(out: &Path) -> PathBuf {
    out.join("slurm").join("sweep-slurm.json")
}

fn shard_dir(out: &Path, k: usize) -> PathBuf {
    out.join("shards").join(k.to_string())
}

impl Record {
    /// Reads `OUT/slurm/sweep-slurm.json`, `None` if there is none.
    fn read(out: &Path) -> Result<Option<Record>> {
        let path = record_path(out);
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
        let r: Record = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a record of `pfric sweep --slurm`", path.display()))?;
        if r.format != FORMAT {
            bail!("{}: format `{}`, expected `{FORMAT}`", path.display(), r.format);
        }
        Ok(Some(r))
    }

    fn write(&self, out: &Path) -> Result<()> {
        let mut text = serde_json::to_string_pretty(self).expect("a record serialises");
        text.push('\n');
        Ok(write_atomic(&record_path(out), text.as_bytes())?)
    }
}

/// `--slurm`'s request, validated once.
struct Request {
    pfric: PathBuf,
    grid: PathBuf,
    out: PathBuf,
    name: String,
    tasks: usize,
    cpus: usize,
    extra: Vec<String>,
    keep_runs: bool,
    formats: Vec<String>,
}

/// A path as it is written into a batch script, in double quotes: refused
/// when it holds what a script or an `#SBATCH` line would read otherwise.
fn script_path(path: &Path, what: &str) -> Result<String> {
    let text = path.to_str().with_context(|| format!("--slurm: {what} {} is not UTF-8", path.display()))?;
    if let Some(c) = text.chars().find(|c| c.is_whitespace() || c.is_control() || "\"'`$\\%".contains(*c)) {
        bail!(
            "--slurm: {what} {text} contains {c:?}, which a batch script or an #SBATCH line would not read as \
             written; choose a path without spaces, quotes, `$`, `%` or backslashes"
        );
    }
    Ok(text.to_string())
}

/// Checks an `--slurm-arg`: an sbatch option, not one pfric writes itself.
fn check_slurm_arg(arg: &str) -> Result<()> {
    if !arg.starts_with('-') || arg.len() < 2 {
        bail!("--slurm-arg `{arg}`: expected an sbatch option such as --partition=short or --time=2:00:00");
    }
    if arg.chars().any(|c| c.is_control()) {
        bail!("--slurm-arg {arg:?}: an option must be one line");
    }
    let name = arg.split(['=', ' ']).next().unwrap_or(arg);
    for (long, short, instead) in RESERVED {
        let hit = if let Some(rest) = name.strip_prefix("--") {
            // sbatch takes unambiguous prefixes of long options.
            rest.len() >= 3 && long[2..].starts_with(rest)
        } else {
            short.is_some_and(|s| name[1..].starts_with(s))
        };
        if hit {
            bail!("--slurm-arg {arg}: {instead}");
        }
    }
    Ok(())
}

/// `1-3,5,7-8` of ascending shard numbers.
fn ranges(shards: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < shards.len() {
        let mut j = i;
        while j + 1 < shards.len() && shards[j + 1] == shards[j] + 1 {
            j += 1;
        }
        parts.push(if j == i { shards[i].to_string() } else { format!("{}-{}", shards[i], shards[j]) });
        i = j + 1;
    }
    parts.join(",")
}

/// The `#SBATCH` lines every job gets after its own.
fn extra_lines(req: &Request) -> String {
    req.extra.iter().map(|a| format!("#SBATCH {a}\n")).collect()
}

/// The command that runs shard `$K` (a shell variable) of the grid.
fn shard_command(req: &Request, pfric: &str, grid: &str, out: &str, jobs: &str) -> String {
    format!(
        "\"{pfric}\" sweep \"{grid}\" --shard \"$K/{n}\" --out \"{out}/shards/$K\" --resume --jobs {jobs} --quiet{keep}",
        n = req.tasks,
        keep = if req.keep_runs { " --keep-runs" } else { "" }
    )
}

/// The merge's two commands: only a complete grid is merged.
fn merge_commands(req: &Request, pfric: &str, out: &str) -> String {
    let shards = if req.tasks == 1 { "1".to_string() } else { format!("{{1..{}}}", req.tasks) };
    format!(
        "# Merge only when every run of the grid has a row; otherwise say which\n\
         # shards miss runs (run them with `pfric sweep ... --slurm --resume`) and fail.\n\
         \"{pfric}\" sweep status \"{out}\" --complete\n\
         \"{pfric}\" sweep merge \"{out}\"/shards/{shards} --out \"{out}\" --formats \"{}\"\n",
        req.formats.join(",")
    )
}

struct Paths {
    pfric: String,
    grid: String,
    out: String,
}

fn paths(req: &Request) -> Result<Paths> {
    Ok(Paths {
        pfric: script_path(&req.pfric, "the pfric program")?,
        grid: script_path(&req.grid, "the grid file")?,
        out: script_path(&req.out, "the output folder")?,
    })
}

/// The job array's script: task K runs shard K/N.
fn tasks_script(req: &Request, p: &Paths, shards: &[usize]) -> String {
    let n = req.tasks;
    format!(
        "#!/bin/bash\n\
         # pfric sweep of {grid} on Slurm, written by `pfric sweep --slurm` (docs/cluster.md).\n\
         # A job array: task K runs shard K/{n} of the grid into {out}/shards/K/.\n\
         # Each task resumes its shard's run store, so a requeued or resubmitted task\n\
         # redoes only the runs that have no row yet. Without Slurm, run task K with\n\
         #     SLURM_ARRAY_TASK_ID=K bash {out}/slurm/tasks.sbatch\n\
         #SBATCH --job-name=pfric-{name}\n\
         #SBATCH --array={array}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --output={out}/slurm/logs/shard-%a.out\n\
         #SBATCH --open-mode=append\n\
         #SBATCH --requeue\n\
         {extra}\
         set -euo pipefail\n\
         K=${{SLURM_ARRAY_TASK_ID:?the shard to run, 1 to {n}}}\n\
         echo \"pfric: shard $K/{n} on $(hostname), $(date -u '+%F %T UTC'), restart ${{SLURM_RESTART_COUNT:-0}}\"\n\
         exec {cmd}\n",
        grid = p.grid,
        out = p.out,
        name = req.name,
        array = ranges(shards),
        cpus = req.cpus,
        extra = extra_lines(req),
        cmd = shard_command(req, &p.pfric, &p.grid, &p.out, &format!("\"${{SLURM_CPUS_PER_TASK:-{}}}\"", req.cpus)),
    )
}

/// The merge job's script.
fn merge_script(req: &Request, p: &Paths) -> String {
    format!(
        "#!/bin/bash\n\
         # pfric sweep of {grid} on Slurm: the merge of its {n} shards, written by\n\
         # `pfric sweep --slurm` (docs/cluster.md). Submitted with\n\
         # --dependency=afterany:<job array>, so it starts when every task has ended\n\
         # in any state: a failed or cancelled task cannot leave it waiting.\n\
         #SBATCH --job-name=pfric-{name}-merge\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={out}/slurm/logs/merge.out\n\
         #SBATCH --open-mode=append\n\
         #SBATCH --kill-on-invalid-dep=yes\n\
         #SBATCH --requeue\n\
         {extra}\
         set -euo pipefail\n\
         {merge}",
        grid = p.grid,
        n = req.tasks,
        out = p.out,
        name = req.name,
        extra = extra_lines(req),
        merge = merge_commands(req, &p.pfric, &p.out),
    )
}

/// `--srun-steps`: one allocation, one step per shard, then the merge.
fn steps_script(req: &Request, p: &Paths, shards: &[usize]) -> String {
    let list: Vec<String> = shards.iter().map(|k| k.to_string()).collect();
    format!(
        "#!/bin/bash\n\
         # pfric sweep of {grid} on Slurm, written by `pfric sweep --slurm --srun-steps`\n\
         # (docs/cluster.md). One allocation of one task per shard: an srun step runs\n\
         # shard K/{n} of the grid into {out}/shards/K/, then the shards are merged.\n\
         # Each step resumes its shard's run store, so a requeued job redoes only the\n\
         # runs that have no row yet.\n\
         #SBATCH --job-name=pfric-{name}\n\
         #SBATCH --ntasks={tasks}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --output={out}/slurm/logs/steps.out\n\
         #SBATCH --open-mode=append\n\
         #SBATCH --requeue\n\
         {extra}\
         set -uo pipefail\n\
         echo \"pfric: shards {shards} of {n} on $SLURM_JOB_NODELIST, $(date -u '+%F %T UTC'), restart ${{SLURM_RESTART_COUNT:-0}}\"\n\
         for K in {list}; do\n\
         \x20   srun --ntasks=1 --nodes=1 --cpus-per-task={cpus} --exact \\\n\
         \x20       --output=\"{out}/slurm/logs/shard-$K.out\" --open-mode=append \\\n\
         \x20       {cmd} &\n\
         done\n\
         # A failed step leaves its shard's runs missing; the status below names them.\n\
         wait\n\
         set -e\n\
         {merge}",
        grid = p.grid,
        n = req.tasks,
        out = p.out,
        name = req.name,
        tasks = shards.len(),
        cpus = req.cpus,
        extra = extra_lines(req),
        shards = ranges(shards),
        list = list.join(" "),
        cmd = shard_command(req, &p.pfric, &p.grid, &p.out, &req.cpus.to_string()),
        merge = merge_commands(req, &p.pfric, &p.out),
    )
}

/// What an external program said, or why it said nothing.
struct ToolOutput {
    ok: bool,
    stdout: String,
    stderr: String,
}

/// Runs `cmd` with a deadline; its output, or an error naming the program.
fn run_tool(cmd: &mut Command, timeout: Duration) -> Result<ToolOutput> {
    let name = cmd.get_program().to_string_lossy().into_owned();
    let mut child = match cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn() {
        Ok(c) => c,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            bail!("`{name}` is not on PATH: is this a Slurm login node? (docs/cluster.md)")
        }
        Err(e) => bail!("cannot run `{name}`: {e}"),
    };
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut s = String::new();
            let _ = r.read_to_string(&mut s);
            s
        })
    };
    let out = drain(Box::new(child.stdout.take().expect("piped")));
    let err = drain(Box::new(child.stderr.take().expect("piped")));
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().with_context(|| format!("waiting for `{name}`"))? {
            break s;
        }
        if t0.elapsed() > timeout {
            let _ = child.kill();
            let _ = child.wait();
            bail!(
                "`{name}` did not answer in {} s: is the Slurm controller up, and munged running (`munge -n | unmunge`)?",
                timeout.as_secs()
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Ok(ToolOutput {
        ok: status.success(),
        stdout: out.join().unwrap_or_default(),
        stderr: err.join().unwrap_or_default(),
    })
}

/// `sbatch --parsable ARGS... SCRIPT`: the job id.
fn sbatch(args: &[String], script: &Path) -> Result<String> {
    let o = run_tool(Command::new("sbatch").arg("--parsable").args(args).arg(script), SBATCH_TIMEOUT)?;
    if !o.ok {
        bail!("sbatch {}: {}", script.display(), o.stderr.trim());
    }
    // `--parsable` prints `jobid` or `jobid;cluster`.
    let id = o.stdout.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!("sbatch {}: answered `{}`, not a job id", script.display(), o.stdout.trim());
    }
    Ok(id)
}

/// One record of `scontrol show job -o`.
#[derive(Debug, Clone, PartialEq)]
struct JobState {
    /// `JobId`.
    job: String,
    /// `ArrayTaskId` (a number, or a pending range such as `2-4,7%2`).
    array_task: Option<String>,
    /// `JobState`.
    state: String,
    /// `ExitCode` (`code:signal`).
    exit: String,
    /// `Reason` of a pending job.
    reason: String,
}

impl JobState {
    /// States in which a job will not run again by itself.
    fn ended(&self) -> bool {
        matches!(
            self.state.as_str(),
            "COMPLETED"
                | "FAILED"
                | "CANCELLED"
                | "TIMEOUT"
                | "NODE_FAIL"
                | "PREEMPTED"
                | "BOOT_FAIL"
                | "DEADLINE"
                | "OUT_OF_MEMORY"
        )
    }

    fn describe(&self) -> String {
        let mut s = self.state.clone();
        if self.ended() && self.state != "COMPLETED" {
            s.push_str(&format!(" exit {}", self.exit));
        }
        if self.state == "PENDING" && !self.reason.is_empty() && self.reason != "None" {
            s.push_str(&format!(" ({})", self.reason));
        }
        s
    }
}

/// Parses the output of `scontrol show job -o`.
fn parse_scontrol(text: &str) -> Vec<JobState> {
    text.lines()
        .filter(|l| l.contains("JobId="))
        .map(|line| {
            let field =
                |key: &str| line.split_whitespace().find_map(|t| t.strip_prefix(key).and_then(|v| v.strip_prefix('=')));
            JobState {
                job: field("JobId").unwrap_or("").to_string(),
                array_task: field("ArrayTaskId").map(String::from),
                state: field("JobState").unwrap_or("").to_string(),
                exit: field("ExitCode").unwrap_or("").to_string(),
                reason: field("Reason").unwrap_or("").to_string(),
            }
        })
        .collect()
}

/// The shard numbers of an `ArrayTaskId` (`3`, `1-4`, `2,5-6%2`).
fn array_tasks(spec: &str) -> Vec<usize> {
    let spec = spec.split('%').next().unwrap_or("");
    let mut out = Vec::new();
    for part in spec.split(',') {
        match part.split_once('-') {
            Some((a, b)) => {
                if let (Ok(a), Ok(b)) = (a.parse::<usize>(), b.parse::<usize>()) {
                    out.extend(a..=b);
                }
            }
            None => out.extend(part.parse::<usize>().ok()),
        }
    }
    out
}

/// Slurm's records of job `id`; empty when Slurm no longer knows it.
fn show_job(id: &str) -> Result<Vec<JobState>> {
    let o = run_tool(Command::new("scontrol").args(["show", "job", "-o", id]), SCONTROL_TIMEOUT)?;
    if !o.ok {
        if o.stderr.contains("Invalid job id") {
            return Ok(Vec::new());
        }
        bail!("scontrol show job {id}: {}", o.stderr.trim());
    }
    Ok(parse_scontrol(&o.stdout))
}

/// Where the runs of a sweep stand: per shard, from the stores.
struct Standing {
    grid_file: String,
    runs_total: usize,
    /// Shard k at k - 1: its progress, or why its store cannot be read.
    shards: Vec<std::result::Result<ShardProgress, String>>,
}

impl Standing {
    fn incomplete(&self) -> Vec<usize> {
        (1..=self.shards.len()).filter(|&k| !self.shards[k - 1].as_ref().is_ok_and(|p| p.complete())).collect()
    }
}

/// The shards of a `--slurm` folder, each checked against the record's hashes.
fn slurm_standing(out: &Path, rec: &Record) -> Standing {
    let shards = (1..=rec.tasks)
        .map(|k| {
            let dir = shard_dir(out, k);
            let p = shard_progress(&dir, Shard { index: k, count: rec.tasks }, rec.runs_total)
                .map_err(|e| e.to_string())?;
            if let Some(m) = &p.manifest {
                if m.grid_hash != rec.grid_hash || m.base_hash != rec.base_hash {
                    return Err(format!(
                        "{} comes from another grid file or base case ({} {}, {}) than {} submitted",
                        dir.display(),
                        m.grid_file,
                        m.grid_hash,
                        m.base_hash,
                        record_path(out).display()
                    ));
                }
            }
            Ok(p)
        })
        .collect();
    Standing { grid_file: rec.grid_file.clone(), runs_total: rec.runs_total, shards }
}

/// Seconds since 1970.
fn now_s() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs())
}

/// Jobs of `rec` that Slurm still has queued or running.
fn active_jobs(rec: &Record) -> Result<Vec<String>> {
    let mut active = Vec::new();
    for s in &rec.submissions {
        for id in s.work_job.iter().chain(&s.merge_job) {
            let states = show_job(id)?;
            let live: Vec<&JobState> = states.iter().filter(|j| !j.ended()).collect();
            if !live.is_empty() {
                active.push(format!("{id} ({})", live.iter().map(|j| j.state.as_str()).collect::<Vec<_>>().join(", ")));
            }
        }
    }
    Ok(active)
}

/// `pfric sweep GRID --slurm`.
pub fn submit(args: &SweepArgs, grid_path: &Path, grid: &Grid, plan: &Plan, out: &mut dyn Write) -> Result<()> {
    let formats = crate::plot::picture_formats(&args.formats)?;
    let mode = if args.srun_steps { Mode::Steps } else { Mode::Array };
    for a in &args.slurm_args {
        check_slurm_arg(a)?;
    }
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(&plan.name));
    let dir = std::path::absolute(&dir).with_context(|| format!("--out {}", dir.display()))?;
    let rec_old = Record::read(&dir)?;
    let runs = plan.runs.len();
    let cpus = match (args.jobs, &rec_old) {
        (Some(0), _) => bail!("--jobs 0: at least one job is needed"),
        (Some(j), _) => j,
        (None, Some(r)) => r.cpus_per_task,
        (None, None) => 1,
    };
    let tasks = match (args.tasks, &rec_old) {
        (Some(0), _) => bail!("--tasks 0: at least one task is needed"),
        (Some(n), _) if n > runs => {
            bail!("--tasks {n}: the grid {} has {runs} runs, so at most {runs} tasks", grid_path.display())
        }
        (Some(n), Some(r)) if n != r.tasks && !r.submissions.is_empty() => bail!(
            "--tasks {n}: {} was split into {} shards when it was submitted; a sweep keeps its split \
             (pass --tasks {} or choose another --out)",
            dir.display(),
            r.tasks,
            r.tasks
        ),
        (Some(n), _) => n,
        // The split of before: its shards may hold runs (submitted, or run by hand).
        (None, Some(r)) => r.tasks,
        (None, _) => runs.div_ceil(cpus).min(DEFAULT_MAX_TASKS),
    };
    let req = Request {
        pfric: std::env::current_exe().context("the path of this pfric program")?,
        grid: std::path::absolute(grid_path).with_context(|| grid_path.display().to_string())?,
        out: dir.clone(),
        name: plan.name.clone(),
        tasks,
        cpus,
        extra: args.slurm_args.clone(),
        keep_runs: args.keep_runs,
        formats,
    };
    let p = paths(&req)?;
    let rec_new = Record {
        format: FORMAT.into(),
        grid_file: p.grid.clone(),
        grid_hash: hash_file(&req.grid)?,
        base_hash: hash_file(&grid.base)?,
        runs_total: runs,
        tasks,
        cpus_per_task: cpus,
        submissions: rec_old.as_ref().map(|r| r.submissions.clone()).unwrap_or_default(),
    };
    if let Some(old) = &rec_old {
        if old.grid_hash != rec_new.grid_hash || old.base_hash != rec_new.base_hash {
            bail!(
                "{} holds a Slurm sweep of another grid file or base case ({} {}); choose another --out",
                dir.display(),
                old.grid_file,
                old.grid_hash
            );
        }
    }
    // The stores of this split: each must be this grid's (same columns and runs too).
    let figures = crate::cmd::sweep::figure_names();
    let standing = slurm_standing(&dir, &rec_new);
    let mut started = !rec_new.submissions.is_empty();
    for (k, s) in (1..=tasks).zip(&standing.shards) {
        let s = s.as_ref().map_err(|e| anyhow::anyhow!("{e}"))?;
        if let Some(m) = &s.manifest {
            let mine = Manifest::new(
                plan,
                &figures,
                (grid_path, &grid.base),
                Shard { index: k, count: tasks },
                &crate::cmd::sweep::tool(),
            )?;
            if let Some(why) = mine.mismatch(m, &s.dir) {
                bail!("cannot run shard {k}/{tasks}: {why}");
            }
            started = true;
        }
    }
    if let Ok(entries) = std::fs::read_dir(dir.join("shards")) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.parse::<usize>().map_or(true, |k| k == 0 || k > tasks) {
                bail!(
                    "{} is not one of the {tasks} shards: the folder holds another split or other files; \
                     choose another --out",
                    e.path().display()
                );
            }
        }
    }
    let merged = dir.join("sweep.json").exists();
    if merged && rec_old.is_none() {
        bail!(
            "{} holds a sweep that was not run with --slurm (it has no slurm/sweep-slurm.json); \
             choose another --out",
            dir.display()
        );
    }
    if merged {
        let m = Manifest::read(&dir)?;
        if m.grid_hash != rec_new.grid_hash || m.base_hash != rec_new.base_hash {
            bail!("{} holds a sweep of another grid file or base case; choose another --out", dir.display());
        }
        started = true;
    }
    if started && !args.resume {
        bail!(
            "{} holds this sweep already (submitted or run before): pass --resume to run the shards that \
             miss runs, or choose another --out",
            dir.display()
        );
    }
    let to_run = standing.incomplete();
    // Every shard complete but not merged: the merge job alone, in either mode.
    let mode = if to_run.is_empty() { Mode::Array } else { mode };
    writeln!(out, "pfric sweep {} --slurm  ->  {}", grid_path.display(), dir.display())?;
    writeln!(
        out,
        "  {} design, {runs} runs in {tasks} shards ({} to {} runs each), {cpus} CPU{} per task",
        plan.design.name(),
        runs / tasks,
        runs.div_ceil(tasks),
        if cpus == 1 { "" } else { "s" }
    )?;
    let done: usize = standing.shards.iter().flatten().map(|p| p.done + p.failed).sum();
    if started {
        writeln!(
            out,
            "  resuming: {done} of {runs} runs have a row; {} of {tasks} shards complete",
            tasks - to_run.len()
        )?;
    }
    if to_run.is_empty() && merged {
        writeln!(out, "  every run has a row and the shards are merged in {}: nothing to submit", dir.display())?;
        return Ok(());
    }
    if !args.dry_run && !rec_new.submissions.is_empty() {
        let active = active_jobs(&rec_new)?;
        if !active.is_empty() {
            bail!(
                "jobs of this sweep are still in Slurm's queue: {}; wait for them (pfric sweep status {}) \
                 or cancel them with scancel before resubmitting",
                active.join(", "),
                dir.display()
            );
        }
    }
    let slurm = dir.join("slurm");
    std::fs::create_dir_all(slurm.join("logs")).with_context(|| format!("creating {}", slurm.display()))?;
    std::fs::create_dir_all(dir.join("shards")).with_context(|| format!("creating {}/shards", dir.display()))?;
    let mut wrote = Vec::new();
    let write = |name: &str, text: String, wrote: &mut Vec<PathBuf>| -> Result<PathBuf> {
        let path = slurm.join(name);
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
        wrote.push(path.clone());
        Ok(path)
    };
    // (work script, its sbatch arguments, whether a merge job follows)
    let (work, merge) = match mode {
        Mode::Array => {
            let merge = write("merge.sbatch", merge_script(&req, &p), &mut wrote)?;
            let work = if to_run.is_empty() {
                None
            } else {
                Some(write("tasks.sbatch", tasks_script(&req, &p, &to_run), &mut wrote)?)
            };
            (work, Some(merge))
        }
        Mode::Steps => (Some(write("steps.sbatch", steps_script(&req, &p, &to_run), &mut wrote)?), None),
    };
    let names: Vec<String> = wrote.iter().map(|w| w.display().to_string()).collect();
    writeln!(out, "  wrote {}", names.join(" and "))?;
    let what = if to_run.is_empty() {
        "no shard to run: only the merge".to_string()
    } else {
        format!("shard{} {}", if to_run.len() == 1 { "" } else { "s" }, ranges(&to_run))
    };
    // The folder is described before anything is submitted.
    rec_new.write(&dir)?;
    if args.dry_run {
        writeln!(out, "  dry run, nothing submitted ({what}); to submit by hand:")?;
        match (&work, &merge) {
            (Some(w), Some(m)) => {
                writeln!(out, "    array=$(sbatch --parsable {})", w.display())?;
                writeln!(out, "    sbatch --dependency=afterany:$array {}", m.display())?;
            }
            (Some(w), None) => writeln!(out, "    sbatch {}", w.display())?,
            (None, Some(m)) => writeln!(out, "    sbatch {}", m.display())?,
            (None, None) => unreachable!("a merge or a work script is always written"),
        }
        return Ok(());
    }
    let mut rec = rec_new;
    let mut sub =
        Submission { mode, shards: to_run.clone(), work_job: None, merge_job: None, submitted_unix_s: now_s() };
    if let Some(w) = &work {
        sub.work_job = Some(sbatch(&[], w)?);
    }
    // Record the work job before submitting the merge, so a failing second
    // sbatch loses no job id.
    rec.submissions.push(sub.clone());
    rec.write(&dir)?;
    if let Some(m) = &merge {
        let dep: Vec<String> = sub.work_job.iter().map(|a| format!("--dependency=afterany:{a}")).collect();
        let id = sbatch(&dep, m).with_context(|| {
            format!(
                "the shards are submitted ({}), the merge is not; once they have ended, submit it with \
                 pfric sweep {} --slurm --resume --out {}",
                sub.work_job.as_deref().unwrap_or("-"),
                grid_path.display(),
                dir.display()
            )
        })?;
        sub.merge_job = Some(id);
        *rec.submissions.last_mut().expect("pushed above") = sub.clone();
        rec.write(&dir)?;
    }
    let ids: Vec<&str> = sub.work_job.iter().chain(&sub.merge_job).map(String::as_str).collect();
    match (mode, &sub.work_job, &sub.merge_job) {
        (Mode::Array, Some(a), Some(m)) => {
            writeln!(out, "  submitted job array {a} ({what}) and merge job {m} (starts when the array has ended)")?
        }
        (Mode::Array, None, Some(m)) => writeln!(out, "  submitted merge job {m} ({what})")?,
        (_, Some(j), _) => writeln!(out, "  submitted job {j}: {what} as srun steps, then the merge")?,
        _ => unreachable!("a job was submitted"),
    }
    writeln!(out, "  follow:  squeue -j {}   or   pfric sweep status {}", ids.join(","), dir.display())?;
    writeln!(out, "  logs:    {}/", slurm.join("logs").display())?;
    writeln!(out, "  cancel:  scancel {}", ids.join(" "))?;
    Ok(())
}

/// Arguments of `pfric sweep status`.
#[derive(clap::Args, Debug)]
pub struct StatusArgs {
    /// A folder of `pfric sweep --slurm`, or output folders of `pfric sweep --shard K/N`.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Fail unless every run of the grid has a row (what the merge job checks first).
    #[arg(long)]
    pub complete: bool,
}

/// Shard folders of `pfric sweep --shard K/N` (or one whole sweep).
fn shard_folders_standing(dirs: &[PathBuf]) -> Result<Standing> {
    let first = Manifest::read(&dirs[0]).with_context(|| {
        format!(
            "{} is neither a folder of `pfric sweep --slurm` (it has no slurm/sweep-slurm.json) nor a sweep folder",
            dirs[0].display()
        )
    })?;
    let n = first.shard.count;
    let mut given: Vec<Option<PathBuf>> = vec![None; n];
    for d in dirs {
        let m = Manifest::read(d)?;
        if let Some(why) = first.mismatch(&m, d) {
            bail!("{why}");
        }
        if m.shard.count != n {
            bail!("{} holds shard {}, {} a shard of {n}", d.display(), m.shard, dirs[0].display());
        }
        if let Some(other) = given[m.shard.index - 1].replace(d.clone()) {
            bail!("{} and {} both hold shard {}", other.display(), d.display(), m.shard);
        }
    }
    let shards = given
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let shard = Shard { index: i + 1, count: n };
            match d {
                Some(d) => shard_progress(d, shard, first.runs_total).map_err(|e| e.to_string()),
                None => Err(format!("no folder of shard {shard} given: its runs count as missing")),
            }
        })
        .collect();
    Ok(Standing { grid_file: first.grid_file.clone(), runs_total: first.runs_total, shards })
}

/// `pfric sweep status DIR...`.
pub fn run_status(args: &StatusArgs, out: &mut dyn Write) -> Result<()> {
    let slurm_dir = match args.dirs.as_slice() {
        [d] if record_path(d).exists() => Some(d.clone()),
        _ => None,
    };
    let (standing, rec) = match &slurm_dir {
        Some(d) => {
            let rec = Record::read(d)?.expect("checked above");
            (slurm_standing(d, &rec), Some(rec))
        }
        None => {
            if let Some(d) = args.dirs.iter().find(|d| record_path(d).exists()) {
                bail!("{} is a folder of `pfric sweep --slurm`: give it alone", d.display());
            }
            (shard_folders_standing(&args.dirs)?, None)
        }
    };
    let n = standing.shards.len();
    writeln!(
        out,
        "pfric sweep status {}",
        args.dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(" ")
    )?;
    writeln!(
        out,
        "  grid {}: {} runs in {n} shard{}",
        standing.grid_file,
        standing.runs_total,
        if n == 1 { "" } else { "s" }
    )?;

    // Slurm's view: the state of each shard's latest task, and of the merge.
    let mut task_state: Vec<Option<String>> = vec![None; n];
    let mut notes: Vec<String> = Vec::new();
    let mut queued = false;
    if let Some(rec) = &rec {
        match rec.submissions.last() {
            None => notes.push("not submitted yet".into()),
            Some(_) => match slurm_states(rec, &mut task_state) {
                Ok((lines, active)) => {
                    notes.extend(lines);
                    queued = active;
                }
                Err(e) => notes.push(format!("no Slurm job states: {e:#}")),
            },
        }
    }
    let with_slurm = rec.is_some();
    writeln!(
        out,
        "  {:>7} {:>5} {:>5} {:>7} {:>8}{}",
        "shard",
        "runs",
        "done",
        "failed",
        "missing",
        if with_slurm { "  slurm" } else { "" }
    )?;
    let (mut runs, mut done, mut failed, mut missing) = (0, 0, 0, 0);
    for (i, s) in standing.shards.iter().enumerate() {
        let shard = format!("{}/{n}", i + 1);
        let slurm = task_state[i].as_ref().map(|s| format!("  {s}")).unwrap_or_default();
        match s {
            Ok(p) => {
                writeln!(
                    out,
                    "  {shard:>7} {:>5} {:>5} {:>7} {:>8}{slurm}",
                    p.runs,
                    p.done,
                    p.failed,
                    p.missing.len()
                )?;
                (runs, done, failed, missing) =
                    (runs + p.runs, done + p.done, failed + p.failed, missing + p.missing.len());
            }
            Err(e) => {
                let r = (0..standing.runs_total).filter(|id| id % n == i).count();
                writeln!(out, "  {shard:>7} {r:>5} {:>5} {:>7} {r:>8}{slurm}", "-", "-")?;
                writeln!(out, "          {e}")?;
                (runs, missing) = (runs + r, missing + r);
            }
        }
    }
    writeln!(out, "  {:>7} {runs:>5} {done:>5} {failed:>7} {missing:>8}", "all")?;
    for note in &notes {
        writeln!(out, "  {note}")?;
    }
    if let Some(d) = &slurm_dir {
        let log_dir = d.join("slurm").join("logs");
        writeln!(out, "  logs in {}/", log_dir.display())?;
        if d.join("sweep.json").exists() && d.join("sweep.csv").exists() {
            writeln!(out, "  merged: {}", d.join("sweep.csv").display())?;
        }
    }
    let bad: Vec<usize> = standing.incomplete();
    if !bad.is_empty() {
        let again = match &slurm_dir {
            Some(d) => format!("pfric sweep {} --slurm --resume --out {}", standing.grid_file, d.display()),
            None => format!("pfric sweep {} --shard K/{n} --resume --out DIR", standing.grid_file),
        };
        let (m, which) = (missing, format!("shard{} {}", if bad.len() == 1 { "" } else { "s" }, ranges(&bad)));
        if queued {
            writeln!(out, "  {m} runs have no row yet, in {which}; jobs of the sweep are still queued or running")?;
        } else {
            writeln!(out, "  {m} runs have no row yet, in {which}; run them with\n    {again}")?;
        }
        if args.complete {
            bail!("{missing} of {} runs have no row yet ({which}): not merging", standing.runs_total);
        }
    } else {
        writeln!(out, "  every run has a row")?;
    }
    Ok(())
}

/// Fills `task_state` with the latest Slurm state of each shard's task;
/// returns lines about the merge and the submissions, and whether a job of
/// the sweep is still queued or running.
fn slurm_states(rec: &Record, task_state: &mut [Option<String>]) -> Result<(Vec<String>, bool)> {
    let mut lines = Vec::new();
    let mut unknown = Vec::new();
    let mut active = false;
    // The merge job (or the steps job) asking about itself is not a job
    // that could still add rows.
    let me = std::env::var("SLURM_JOB_ID").ok();
    let other = |j: &JobState| me.as_deref() != Some(j.job.as_str());
    for s in &rec.submissions {
        if let Some(id) = &s.work_job {
            let states = show_job(id)?;
            if states.is_empty() {
                unknown.push(id.clone());
            }
            for j in &states {
                active |= !j.ended() && other(j);
                match (s.mode, &j.array_task) {
                    (Mode::Array, Some(t)) => {
                        for k in array_tasks(t) {
                            let job =
                                if array_tasks(t).len() == 1 { format!("{id}_{k}") } else { format!("{id}_[{t}]") };
                            if let Some(slot) = task_state.get_mut(k.wrapping_sub(1)) {
                                *slot = Some(format!("{} (job {job})", j.describe()));
                            }
                        }
                    }
                    _ => {
                        for &k in &s.shards {
                            if let Some(slot) = task_state.get_mut(k.wrapping_sub(1)) {
                                *slot = Some(format!("{} (job {id}, steps)", j.describe()));
                            }
                        }
                    }
                }
            }
        }
    }
    // The latest merge job (older ones are history).
    if let Some(m) = rec.submissions.iter().rev().find_map(|s| s.merge_job.as_ref()) {
        match show_job(m)?.first() {
            Some(j) => {
                active |= !j.ended() && other(j);
                lines.push(format!("merge job {m}: {}", j.describe()))
            }
            None => unknown.push(m.clone()),
        }
    }
    lines.insert(
        0,
        format!(
            "{} submission{}, the last {} s ago",
            rec.submissions.len(),
            if rec.submissions.len() == 1 { "" } else { "s" },
            now_s().saturating_sub(rec.submissions.last().map_or(0, |s| s.submitted_unix_s))
        ),
    );
    if !unknown.is_empty() {
        lines.push(format!(
            "Slurm no longer knows job{} {} (it forgets ended jobs after MinJobAge, 300 s by default)",
            if unknown.len() == 1 { "" } else { "s" },
            unknown.join(", ")
        ));
    }
    Ok((lines, active))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_lists_compress_to_array_ranges_and_back() {
        assert_eq!(ranges(&[1, 2, 3, 5, 7, 8]), "1-3,5,7-8");
        assert_eq!(ranges(&[4]), "4");
        assert_eq!(array_tasks("1-3,5,7-8%2"), vec![1, 2, 3, 5, 7, 8]);
        assert_eq!(array_tasks("6"), vec![6]);
    }

    #[test]
    fn options_pfric_writes_itself_are_refused_in_slurm_args() {
        for ok in ["--partition=short", "--time=2:00:00", "-p short", "--account=eng", "--hold", "--mem=2G"] {
            check_slurm_arg(ok).unwrap_or_else(|e| panic!("{ok}: {e}"));
        }
        for (bad, says) in [
            ("--array=1-4", "--tasks"),
            ("--arr=1-4", "--tasks"),
            ("-a1-4", "--tasks"),
            ("--output=x.log", "logs"),
            ("-c4", "--jobs"),
            ("--cpus-per-task=4", "--jobs"),
            ("--dependency=afterok:1", "merge"),
            ("partition=short", "sbatch option"),
            ("--time=1\n#SBATCH --array=1", "one line"),
        ] {
            let e = check_slurm_arg(bad).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn scontrol_one_line_records_are_read() {
        // As Slurm 22.05 prints them (fields cut for the test).
        let text = "JobId=13 ArrayJobId=12 ArrayTaskId=2 JobName=pfric-g UserId=root(0) JobState=FAILED Reason=NonZeroExitCode Dependency=(null) ExitCode=2:0 RunTime=00:00:01\n\
                    JobId=12 ArrayJobId=12 ArrayTaskId=3-4%2 JobName=pfric-g JobState=PENDING Reason=JobArrayTaskLimit ExitCode=0:0\n";
        let jobs = parse_scontrol(text);
        assert_eq!(jobs.len(), 2);
        assert_eq!((jobs[0].job.as_str(), jobs[0].array_task.as_deref()), ("13", Some("2")));
        assert_eq!(jobs[0].describe(), "FAILED exit 2:0");
        assert!(jobs[0].ended() && !jobs[1].ended());
        assert_eq!(jobs[1].describe(), "PENDING (JobArrayTaskLimit)");
        assert_eq!(array_tasks(jobs[1].array_task.as_deref().unwrap()), vec![3, 4]);
    }

    #[test]
    fn paths_a_script_cannot_hold_are_refused() {
        assert!(script_path(Path::new("/scratch/eng/out/clearance-oil"), "the output folder").is_ok());
        for bad in ["/scratch/my runs", "/scratch/100%", "/scratch/$HOME", "/scratch/\"x\""] {
            let e = script_path(Path::new(bad), "the output folder").unwrap_err().to_string();
            assert!(e.contains("the output folder") && e.contains(bad), "{e}");
        }
    }
}
