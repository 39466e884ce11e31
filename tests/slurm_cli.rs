//! `pfric sweep --slurm` on a real Slurm: a job array and its merge give
//! exactly the local sweep; a failing task ends the merge (it does not wait
//! forever) and `pfric sweep status` reports both; a resubmission runs only
//! the failed shard; the srun-steps variant survives a requeue by resuming.
//!
//! These tests need a running Slurm (`sbatch` and `scontrol` answering), so
//! they are `#[ignore]`d in a plain `cargo test`; `.ci/run` starts a
//! single-node Slurm (`.ci/slurm start DIR`, with SLURM_CONF) and runs them
//! with `cargo test --release -p pfric-cli --test integration -- --ignored slurm_cli::`.
//! Run so without a Slurm, they fail, naming what is missing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use crate::common::sweep_grid::{local_sweep, ok, pfric, refused, rows, small_grid};

/// The coarse 6-run grid's jobs go from submission to merged in 2-10 s on
/// two cores; a job not ended after this long is a failure, not slowness.
const JOB_DEADLINE: Duration = Duration::from_secs(180);

/// Runs a Slurm client with a deadline (a client without munged hangs for minutes).
fn client(program: &str, args: &[&str]) -> Output {
    let o = Command::new("timeout")
        .arg("30")
        .arg(program)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run `timeout 30 {program}`: {e}"));
    assert!(o.status.code() != Some(124), "`{program} {}` did not answer in 30 s: is munged running?", args.join(" "));
    o
}

/// Fails loudly unless a Slurm controller answers: these tests never skip.
fn require_slurm() {
    for (program, args) in [("sbatch", vec!["--version"]), ("scontrol", vec!["ping"])] {
        let o = Command::new("timeout").arg("30").arg(program).args(&args).output();
        let fine = o.as_ref().is_ok_and(|o| {
            o.status.success()
                && String::from_utf8_lossy(&o.stdout).contains(if program == "scontrol" { "UP" } else { "slurm" })
        });
        assert!(
            fine,
            "these tests need a running Slurm: `{program} {}` gave {:?}. Start one with \
             `.ci/slurm start DIR` and `export SLURM_CONF=DIR/slurm.conf` (what .ci/run does)",
            args.join(" "),
            o.map(|o| format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr)))
        );
    }
}

/// A job's `JobState` (every record's, for an array), from `scontrol show job -o`.
fn states(job: &str) -> Vec<String> {
    let o = client("scontrol", &["show", "job", "-o", job]);
    assert!(o.status.success(), "scontrol show job {job}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout)
        .split_whitespace()
        .filter_map(|t| t.strip_prefix("JobState="))
        .map(String::from)
        .collect()
}

fn ended(state: &str) -> bool {
    !matches!(state, "PENDING" | "RUNNING" | "REQUEUED" | "CONFIGURING" | "COMPLETING" | "SUSPENDED" | "REQUEUE_HOLD")
}

/// Every log of the sweep in `out`, for a failure message.
fn logs(out: &Path) -> String {
    let mut paths: Vec<PathBuf> =
        std::fs::read_dir(out.join("slurm/logs")).map(|d| d.flatten().map(|e| e.path()).collect()).unwrap_or_default();
    paths.sort();
    paths.iter().map(|p| format!("== {}\n{}", p.display(), std::fs::read_to_string(p).unwrap_or_default())).collect()
}

/// Waits until every record of `job` has ended, and checks their states
/// (sorted); on a failure prints the sweep's logs. `sbatch --wait` is no
/// use: it returns 0 for a job cancelled for its dependency.
fn wait_ended(job: &str, out: &Path, expect: &[&str]) {
    let t0 = Instant::now();
    loop {
        let mut s = states(job);
        if !s.is_empty() && s.iter().all(|s| ended(s)) {
            s.sort();
            assert_eq!(s, expect, "job {job}; logs:\n{}", logs(out));
            return;
        }
        assert!(
            t0.elapsed() < JOB_DEADLINE,
            "job {job} still {s:?} after {} s; logs:\n{}",
            JOB_DEADLINE.as_secs(),
            logs(out)
        );
        std::thread::sleep(Duration::from_millis(250));
    }
}

/// The job ids of the latest submission, from OUT/slurm/sweep-slurm.json.
fn jobs(out: &Path) -> (Option<String>, Option<String>) {
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("slurm/sweep-slurm.json")).unwrap()).unwrap();
    let last = rec["submissions"].as_array().unwrap().last().unwrap().clone();
    let id = |k: &str| last[k].as_str().map(String::from);
    (id("work_job"), id("merge_job"))
}

fn submit(grid: &Path, out: &Path, extra: &[&str]) -> String {
    ok(&pfric().arg("sweep").arg(grid).arg("--slurm").arg("--out").arg(out).args(extra).output().unwrap())
}

fn status(out: &Path) -> Output {
    pfric().args(["sweep", "status"]).arg(out).output().unwrap()
}

/// The line of shard `k` in a status table.
fn shard_line<'a>(text: &'a str, k: &str) -> &'a str {
    text.lines().find(|l| l.split_whitespace().next() == Some(k)).unwrap_or_else(|| panic!("no row {k} in\n{text}"))
}

fn setup() -> (tempfile::TempDir, PathBuf, PathBuf) {
    require_slurm();
    // Under the target folder, not /tmp: a cluster's nodes share the
    // project's filesystem, and so do this node's jobs.
    let root = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let dir = tempfile::tempdir_in(root).unwrap();
    let g = small_grid(dir.path(), "small.toml");
    let local = dir.path().join("local");
    local_sweep(&g, &local);
    (dir, g, local)
}

#[test]
#[ignore = "needs a running Slurm: .ci/run starts one and runs these with --ignored"]
fn a_job_array_and_its_merge_give_the_local_sweep() {
    let (dir, g, local) = setup();
    let out = dir.path().join("cluster");
    let text = submit(&g, &out, &["--tasks", "3", "--formats", ""]);
    let (array, merge) = jobs(&out);
    let (array, merge) = (array.unwrap(), merge.unwrap());
    assert!(text.contains(&format!("submitted job array {array} (shards 1-3) and merge job {merge}")), "{text}");
    assert!(text.contains(&format!("squeue -j {array},{merge}")), "{text}");
    wait_ended(&merge, &out, &["COMPLETED"]);
    wait_ended(&array, &out, &["COMPLETED"; 3]);
    assert_eq!(rows(&out), rows(&local), "the merged Slurm sweep differs from the local one");
    let s = ok(&status(&out));
    for k in 1..=3 {
        let line = shard_line(&s, &format!("{k}/3"));
        assert!(line.contains(&format!("COMPLETED (job {array}_{k})")), "{s}");
    }
    assert!(s.contains(&format!("merge job {merge}: COMPLETED")) && s.contains("every run has a row"), "{s}");
}

#[test]
#[ignore = "needs a running Slurm: .ci/run starts one and runs these with --ignored"]
fn a_failing_task_ends_the_merge_and_a_resubmission_runs_only_its_shard() {
    let (dir, g, local) = setup();
    let out = dir.path().join("cluster");
    // Submitted held, so that shard 2's store can be spoiled before any task
    // starts: its task then fails (exit 2) on an unreadable sweep.json.
    submit(&g, &out, &["--tasks", "3", "--formats", "", "--slurm-arg=--hold"]);
    let (array, merge) = jobs(&out);
    let (array, merge) = (array.unwrap(), merge.unwrap());
    // While its jobs are queued, the sweep is not submitted twice.
    let e = refused(&pfric().arg("sweep").arg(&g).args(["--slurm", "--resume", "--out"]).arg(&out).output().unwrap());
    assert!(e.contains("still in Slurm's queue") && e.contains(&array), "{e}");
    let shard2 = out.join("shards/2");
    std::fs::create_dir_all(&shard2).unwrap();
    std::fs::write(shard2.join("sweep.json"), "{ this is not a manifest\n").unwrap();
    for job in [&array, &merge] {
        let o = client("scontrol", &["release", job]);
        assert!(o.status.success(), "scontrol release {job}: {}", String::from_utf8_lossy(&o.stderr));
    }
    // The merge ends (afterany), fails for the missing runs and merges nothing.
    wait_ended(&merge, &out, &["FAILED"]);
    wait_ended(&array, &out, &["COMPLETED", "COMPLETED", "FAILED"]);
    assert!(!out.join("sweep.csv").exists(), "an incomplete sweep was merged");
    let log = std::fs::read_to_string(out.join("slurm/logs/merge.out")).unwrap();
    assert!(log.contains("2 of 6 runs have no row yet (shard 2): not merging"), "{log}");
    let log = std::fs::read_to_string(out.join("slurm/logs/shard-2.out")).unwrap();
    assert!(log.contains("not a sweep manifest"), "{log}");
    let s = ok(&status(&out));
    let line = shard_line(&s, "2/3");
    assert!(line.contains(&format!("FAILED exit 2:0 (job {array}_2)")), "{s}");
    assert!(s.contains("not a sweep manifest"), "{s}");
    assert!(shard_line(&s, "1/3").contains("COMPLETED") && shard_line(&s, "all").contains(" 4 "), "{s}");
    assert!(s.contains(&format!("merge job {merge}: FAILED exit 2:0")), "{s}");
    assert!(s.contains("2 runs have no row yet, in shard 2") && s.contains("--slurm --resume"), "{s}");

    // The fault repaired, a resubmission runs shard 2 alone, then the merge.
    std::fs::remove_file(shard2.join("sweep.json")).unwrap();
    let before: Vec<Vec<u8>> =
        [1, 3].iter().map(|k| std::fs::read(out.join(format!("shards/{k}/sweep.csv"))).unwrap()).collect();
    let text = submit(&g, &out, &["--resume", "--formats", ""]);
    assert!(text.contains("resuming: 4 of 6 runs have a row; 2 of 3 shards complete"), "{text}");
    let (array2, merge2) = jobs(&out);
    let (array2, merge2) = (array2.unwrap(), merge2.unwrap());
    assert!(text.contains(&format!("submitted job array {array2} (shard 2) and merge job {merge2}")), "{text}");
    wait_ended(&merge2, &out, &["COMPLETED"]);
    wait_ended(&array2, &out, &["COMPLETED"]);
    assert_eq!(rows(&out), rows(&local));
    for (k, b) in [1, 3].iter().zip(before) {
        assert_eq!(std::fs::read(out.join(format!("shards/{k}/sweep.csv"))).unwrap(), b, "shard {k} ran again");
    }
    let s = ok(&status(&out));
    assert!(shard_line(&s, "2/3").contains(&format!("COMPLETED (job {array2}_2)")), "{s}");
    assert!(shard_line(&s, "1/3").contains(&format!("COMPLETED (job {array}_1)")), "{s}");
    assert!(s.contains("2 submissions") && s.contains(&format!("merge job {merge2}: COMPLETED")), "{s}");
}

#[test]
#[ignore = "needs a running Slurm: .ci/run starts one and runs these with --ignored"]
fn srun_steps_in_one_allocation_resume_after_a_requeue() {
    let (dir, g, local) = setup();
    let out = dir.path().join("cluster");
    let text = submit(&g, &out, &["--tasks", "2", "--srun-steps", "--formats", ""]);
    let (job, merge) = jobs(&out);
    let job = job.unwrap();
    assert!(merge.is_none() && text.contains(&format!("submitted job {job}: shards 1-2 as srun steps")), "{text}");
    // Requeue the job once shard 1 has a finished run (as a preemption with
    // requeue would): the requeued job must keep that run, not redo it.
    let csv = out.join("shards/1/sweep.csv");
    let t0 = Instant::now();
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 2 {
        assert!(t0.elapsed() < JOB_DEADLINE, "no row in {} after {} s", csv.display(), JOB_DEADLINE.as_secs());
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = client("scontrol", &["requeue", &job]);
    assert!(o.status.success(), "scontrol requeue {job}: {}", String::from_utf8_lossy(&o.stderr));
    // Slurm holds a requeued job back for two minutes: once it is pending
    // again, start it now.
    let t0 = Instant::now();
    while states(&job) != ["PENDING"] {
        assert!(t0.elapsed() < Duration::from_secs(60), "job {job} not pending after the requeue: {:?}", states(&job));
        std::thread::sleep(Duration::from_millis(100));
    }
    // Not within the second of the kill: slurmd refuses to launch a job
    // whose credential is from the second it revoked it in ("Job already
    // killed, do not launch batch job"), which is why Slurm waits.
    std::thread::sleep(Duration::from_secs(2));
    let o = client("scontrol", &["update", &format!("JobId={job}"), "StartTime=now"]);
    assert!(o.status.success(), "scontrol update {job} StartTime=now: {}", String::from_utf8_lossy(&o.stderr));
    wait_ended(&job, &out, &["COMPLETED"]);
    assert_eq!(rows(&out), rows(&local));
    let log = std::fs::read_to_string(out.join("slurm/logs/steps.out")).unwrap();
    assert!(log.contains("restart 0") && log.contains("restart 1"), "{log}");
    let shard1 = std::fs::read_to_string(out.join("slurm/logs/shard-1.out")).unwrap();
    assert!(shard1.contains("kept from before"), "the requeued step did not resume:\n{shard1}");
    let s = ok(&status(&out));
    assert!(shard_line(&s, "1/2").contains(&format!("COMPLETED (job {job}, steps)")), "{s}");
}
