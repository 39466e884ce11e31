//! `pfric sweep --slurm` without Slurm: the batch scripts written by
//! `--dry-run` are plain bash, and bash runs them here as Slurm would (the
//! array task's number in SLURM_ARRAY_TASK_ID), so what they do is tested
//! for real: a task runs its shard, the merge refuses an incomplete grid
//! and merges a complete one into exactly the local sweep; `pfric sweep
//! status` counts a partly done sweep from its run stores, and a
//! resubmission runs only the shards that miss runs and resumes them.
//! tests/slurm_cli.rs submits the same scripts to a real Slurm.

use std::path::Path;
use std::process::{Command, Output};

use crate::common::sweep_grid::{local_sweep, ok, pfric, refused, rows, small_grid};

fn slurm(grid: &Path, out: &Path, extra: &[&str]) -> Output {
    pfric().arg("sweep").arg(grid).arg("--slurm").arg("--out").arg(out).args(extra).output().unwrap()
}

/// Runs a batch script with bash, as a Slurm node would (task `task` of an array).
fn bash(script: &Path, task: Option<usize>) -> Output {
    let mut c = Command::new("bash");
    c.arg(script).env_remove("SLURM_CPUS_PER_TASK").env_remove("SLURM_RESTART_COUNT");
    match task {
        Some(k) => c.env("SLURM_ARRAY_TASK_ID", k.to_string()),
        None => c.env_remove("SLURM_ARRAY_TASK_ID"),
    };
    c.output().unwrap()
}

fn status(dirs: &[&Path], extra: &[&str]) -> Output {
    pfric().args(["sweep", "status"]).args(dirs).args(extra).output().unwrap()
}

/// The row of shard `k` in a status table: (runs, done, failed, missing).
fn shard_row(text: &str, k: &str) -> (usize, usize, usize, usize) {
    let line = text
        .lines()
        .find(|l| l.split_whitespace().next() == Some(k))
        .unwrap_or_else(|| panic!("no row {k} in\n{text}"));
    let n: Vec<usize> = line.split_whitespace().skip(1).take(4).map(|c| c.parse().unwrap_or(usize::MAX)).collect();
    (n[0], n[1], n[2], n[3])
}

#[test]
fn dry_run_scripts_run_by_bash_give_the_local_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_grid(dir.path(), "small.toml");
    let local = dir.path().join("local");
    local_sweep(&g, &local);
    // A local sweep's folder is not taken over.
    let e = refused(&slurm(&g, &local, &["--resume", "--dry-run"]));
    assert!(e.contains("not run with --slurm"), "{e}");
    assert!(!local.join("slurm").exists());
    let out = dir.path().join("cluster");
    let text = ok(&slurm(&g, &out, &["--tasks", "3", "--dry-run", "--slurm-arg=--partition=short", "--formats", ""]));
    assert!(text.contains("6 runs in 3 shards (2 to 2 runs each), 1 CPU per task"), "{text}");
    assert!(text.contains("dry run, nothing submitted (shards 1-3)"), "{text}");
    let (tasks, merge) = (out.join("slurm/tasks.sbatch"), out.join("slurm/merge.sbatch"));
    assert!(text.contains(&format!("array=$(sbatch --parsable {})", tasks.display())), "{text}");
    assert!(text.contains(&format!("sbatch --dependency=afterany:$array {}", merge.display())), "{text}");
    let t = std::fs::read_to_string(&tasks).unwrap();
    for line in ["#SBATCH --array=1-3", "#SBATCH --cpus-per-task=1", "#SBATCH --requeue", "#SBATCH --partition=short"] {
        assert!(t.lines().any(|l| l == line), "{line} missing from\n{t}");
    }
    assert!(t.contains("--shard \"$K/3\"") && t.contains("--resume"), "{t}");
    let m = std::fs::read_to_string(&merge).unwrap();
    for line in ["#SBATCH --kill-on-invalid-dep=yes", "#SBATCH --partition=short"] {
        assert!(m.lines().any(|l| l == line), "{line} missing from\n{m}");
    }
    // Nothing is submitted: the status says so, and counts every run missing.
    let s = ok(&status(&[&out], &[]));
    assert!(s.contains("not submitted yet"), "{s}");
    assert_eq!(shard_row(&s, "all"), (6, 0, 0, 6), "{s}");
    // Without any task run, the merge refuses and writes nothing.
    let o = bash(&merge, None);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("6 of 6 runs have no row yet"), "{o:?}");
    assert!(!out.join("sweep.csv").exists());
    // The array's tasks, as Slurm runs them, then the merge.
    for k in 1..=3 {
        let text = ok(&bash(&tasks, Some(k)));
        assert!(text.contains(&format!("pfric: shard {k}/3")) && text.contains("2 run now (0 failed)"), "{text}");
    }
    // Every shard done, not merged: a resubmission is the merge alone.
    let text = ok(&slurm(&g, &out, &["--resume", "--dry-run", "--srun-steps", "--formats", ""]));
    assert!(text.contains("no shard to run: only the merge"), "{text}");
    assert!(text.contains(&format!("    sbatch {}\n", merge.display())), "{text}");
    let text = ok(&bash(&merge, None));
    assert!(text.contains("every run has a row") && text.contains("6 rows from 3 folders"), "{text}");
    assert_eq!(rows(&out), rows(&local), "the merged cluster sweep differs from the local one");
    let s = ok(&status(&[&out], &["--complete"]));
    assert_eq!(shard_row(&s, "all"), (6, 6, 0, 0), "{s}");
    assert!(s.contains(&format!("merged: {}", out.join("sweep.csv").display())), "{s}");
    // A finished sweep is not submitted again.
    let text = ok(&slurm(&g, &out, &["--resume", "--dry-run"]));
    assert!(text.contains("nothing to submit"), "{text}");
}

#[test]
fn a_resubmission_runs_only_the_shards_that_miss_runs_and_resumes_them() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_grid(dir.path(), "small.toml");
    let local = dir.path().join("local");
    local_sweep(&g, &local);
    let out = dir.path().join("cluster");
    ok(&slurm(&g, &out, &["--tasks", "3", "--dry-run", "--formats", ""]));
    let tasks = out.join("slurm/tasks.sbatch");
    for k in [1, 2] {
        ok(&bash(&tasks, Some(k)));
    }
    // Shard 2 killed after its first run: its second row is gone, its
    // first stays; shard 3 never ran.
    let csv2 = out.join("shards/2/sweep.csv");
    let text = std::fs::read_to_string(&csv2).unwrap();
    let kept: Vec<&str> = text.lines().take(2).collect();
    std::fs::write(&csv2, kept.join("\n") + "\n").unwrap();
    let shard1 = std::fs::read(out.join("shards/1/sweep.csv")).unwrap();
    let s = ok(&status(&[&out], &[]));
    assert_eq!(shard_row(&s, "1/3"), (2, 2, 0, 0), "{s}");
    assert_eq!(shard_row(&s, "2/3"), (2, 1, 0, 1), "{s}");
    assert_eq!(shard_row(&s, "3/3"), (2, 0, 0, 2), "{s}");
    assert!(s.contains("3 runs have no row yet, in shards 2-3") && s.contains("--slurm --resume"), "{s}");
    let e = refused(&status(&[&out], &["--complete"]));
    assert!(e.contains("3 of 6 runs have no row yet (shards 2-3): not merging"), "{e}");
    // Without --resume the started sweep is not touched.
    let e = refused(&slurm(&g, &out, &["--dry-run"]));
    assert!(e.contains("--resume"), "{e}");
    // Another split of the same folder is refused.
    let e = refused(&slurm(&g, &out, &["--resume", "--dry-run", "--tasks", "2"]));
    assert!(e.contains("holds shard 1/3"), "{e}");
    // The resubmission: only shards 2 and 3, with the split and the CPUs of before.
    let text = ok(&slurm(&g, &out, &["--resume", "--dry-run", "--formats", ""]));
    assert!(text.contains("resuming: 3 of 6 runs have a row; 1 of 3 shards complete"), "{text}");
    assert!(text.contains("(shards 2-3)"), "{text}");
    let t = std::fs::read_to_string(&tasks).unwrap();
    assert!(t.lines().any(|l| l == "#SBATCH --array=2-3"), "{t}");
    // The same in one allocation: one srun step per shard to run.
    ok(&slurm(&g, &out, &["--resume", "--dry-run", "--srun-steps", "--formats", ""]));
    let steps = std::fs::read_to_string(out.join("slurm/steps.sbatch")).unwrap();
    assert!(steps.lines().any(|l| l == "#SBATCH --ntasks=2") && steps.contains("for K in 2 3; do"), "{steps}");
    assert!(steps.contains("srun --ntasks=1 --nodes=1 --cpus-per-task=1 --exact"), "{steps}");
    // The resubmitted tasks resume: shard 2 keeps its row and runs the other.
    let text = ok(&bash(&tasks, Some(2)));
    assert!(text.contains("1 run now (0 failed), 1 kept from before"), "{text}");
    ok(&bash(&tasks, Some(3)));
    ok(&bash(&out.join("slurm/merge.sbatch"), None));
    assert_eq!(rows(&out), rows(&local));
    assert_eq!(std::fs::read(out.join("shards/1/sweep.csv")).unwrap(), shard1, "a complete shard was run again");
}

#[test]
fn status_reads_shard_folders_of_any_sharded_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_grid(dir.path(), "small.toml");
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    ok(&pfric().arg("sweep").arg(&g).args(["--shard", "1/2", "--quiet", "--out"]).arg(&a).output().unwrap());
    let s = ok(&status(&[&a], &[]));
    assert_eq!(shard_row(&s, "1/2"), (3, 3, 0, 0), "{s}");
    assert_eq!(shard_row(&s, "2/2"), (3, usize::MAX, usize::MAX, 3), "{s}");
    assert!(s.contains("no folder of shard 2/2 given") && s.contains("--shard K/2 --resume"), "{s}");
    refused(&status(&[&a], &["--complete"]));
    ok(&pfric().arg("sweep").arg(&g).args(["--shard", "2/2", "--quiet", "--out"]).arg(&b).output().unwrap());
    let s = ok(&status(&[&b, &a], &["--complete"]));
    assert_eq!(shard_row(&s, "all"), (6, 6, 0, 0), "{s}");
    assert!(s.contains("every run has a row"), "{s}");
    let e = refused(&status(&[&a, &a], &[]));
    assert!(e.contains("both hold shard 1/2"), "{e}");
    let e = refused(&status(&[&dir.path().join("nowhere")], &[]));
    assert!(e.contains("nowhere") && e.contains("neither a folder of `pfric sweep --slurm`"), "{e}");
}

#[test]
fn slurm_requests_that_cannot_work_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_grid(dir.path(), "small.toml");
    let out = dir.path().join("cluster");
    for (args, says) in [
        (vec!["--tasks", "7"], "has 6 runs, so at most 6 tasks"),
        (vec!["--tasks", "0"], "--tasks 0"),
        (vec!["--slurm-arg=--array=1-9"], "choose their number with --tasks"),
        (vec!["--slurm-arg", "-c4"], "use --jobs N"),
        (vec!["--slurm-arg=partition=short"], "expected an sbatch option"),
        (vec!["--shard", "1/2"], "cannot be used with"),
        (vec!["--formats", "jpg"], "unknown picture format `jpg`"),
    ] {
        let e = refused(&slurm(&g, &out, &args));
        assert!(e.contains(says), "{args:?}: {e}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    let e = refused(&pfric().arg("sweep").arg(&g).args(["--tasks", "2"]).output().unwrap());
    assert!(e.contains("--slurm"), "{e}");
    let spaced = dir.path().join("my runs");
    let e = refused(&slurm(&g, &spaced, &["--dry-run"]));
    assert!(e.contains("the output folder") && e.contains("without spaces"), "{e}");
    assert!(!spaced.exists());
    // No sbatch on PATH: a clear error, and no submission recorded.
    let e =
        refused(&pfric().arg("sweep").arg(&g).arg("--slurm").arg("--out").arg(&out).env("PATH", "").output().unwrap());
    assert!(e.contains("`sbatch` is not on PATH"), "{e}");
    let s = ok(&status(&[&out], &[]));
    assert!(s.contains("not submitted yet"), "{s}");
}
