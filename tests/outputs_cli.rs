//! Issue 13's outputs, files and sweeps items, each reproduced as the issue
//! found it and asserted fixed: case names that escape `out/`, re-runs that
//! mixed two runs in one folder, full disks, merges over another sweep and
//! of foreign rows, reports of partial sweeps, concurrent resumes, changed
//! input files, `--jobs` beyond the runs, and exit codes.
//!
//! Every run is the coarse rigid variant of the shipped case (8 x 4
//! film nodes, a rigid skirt, two cycles: about a second each). Full disks
//! are made by the output layer's fault injection (`PFRIC_FAIL_WRITES=NAME:BYTES`:
//! writes to files named NAME fail with "No space left on device" after
//! BYTES bytes), which needs no root, tmpfs or particular file system, and
//! by the issue's `/dev/full` symlink (Linux, as CI).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use crate::common::sweep_grid::{base_case, pfric, COARSE_RIGID as COARSE, COARSE_RIGID_SET as COARSE_SET};

fn cycle(out: &Path, extra: &[&str]) -> Output {
    pfric()
        .arg("cycle")
        .arg(base_case())
        .arg("--out")
        .arg(out)
        .args(COARSE)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap()
}

fn text(o: &Output) -> String {
    format!("stdout: {}\nstderr: {}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", text(o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The stderr of a command that must fail with exit code `code`.
fn fails(o: &Output, code: i32) -> String {
    assert_eq!(o.status.code(), Some(code), "{}", text(o));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// File names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    n.sort();
    n
}

/// Every file of `dir` (not recursive) with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    names(dir).into_iter().map(|n| (n.clone(), std::fs::read(dir.join(&n)).unwrap_or_default())).collect()
}

/// A grid file on the shipped case, coarse and rigid.
fn grid(dir: &Path, name: &str, design: &str, body: &str) -> PathBuf {
    let path = dir.join(name);
    let text =
        format!("[grid]\nbase = {:?}\ndesign = \"{design}\"\n{COARSE_SET}{body}", base_case().display().to_string());
    std::fs::write(&path, text).unwrap();
    path
}

/// A full-factorial grid of `n` clearances (runs 0..n).
fn clearances(dir: &Path, name: &str, n: usize) -> PathBuf {
    let values: Vec<String> = (0..n).map(|i| format!("{:.1}", 30.0 + 10.0 * i as f64)).collect();
    grid(
        dir,
        name,
        "full-factorial",
        &format!("[[axis]]\nkey = \"skirt.clearance_um\"\nvalues = [{}]\n", values.join(", ")),
    )
}

fn sweep(grid: &Path, out: &Path, extra: &[&str]) -> Output {
    pfric().arg("sweep").arg(grid).arg("--out").arg(out).arg("--quiet").args(extra).output().unwrap()
}

fn merge(dirs: &[&Path], out: &Path) -> Output {
    pfric().args(["sweep", "merge"]).args(dirs).arg("--out").arg(out).args(["--formats", ""]).output().unwrap()
}

/// sweep.csv's rows without the wall-time column.
fn rows(dir: &Path) -> Vec<Vec<String>> {
    let mut rdr = csv::Reader::from_path(dir.join("sweep.csv")).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    let wall = header.iter().position(|h| h == "wall_s").unwrap();
    rdr.records()
        .map(|r| r.unwrap().iter().enumerate().filter(|(i, _)| *i != wall).map(|(_, c)| c.to_string()).collect())
        .collect()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

// ---- 1. case names ------------------------------------------------------

/// Item 1: `case.name = "../../../tmp/escape"` wrote outside the working
/// tree, `""` straight into out/. Both are refused before any run, naming
/// the key, and nothing is written anywhere.
#[test]
fn a_case_name_with_a_path_separator_or_empty_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let work = tmp.path().join("a/b/c");
    std::fs::create_dir_all(&work).unwrap();
    for name in ["\"../../../escape\"", "\"\"", "\"..\"", "\"sub\\\\dir\""] {
        let o = pfric()
            .current_dir(&work)
            .arg("cycle")
            .arg(base_case())
            .args(COARSE)
            .args(["--quiet", "--formats", "", "--set"])
            .arg(format!("case.name={name}"))
            .output()
            .unwrap();
        let err = fails(&o, 2);
        assert!(err.contains("`case.name`") && err.contains("must be a folder name"), "{name}: {err}");
        assert!(names(&work).is_empty(), "{name}: wrote {:?}", names(&work));
        assert!(!tmp.path().join("escape").exists() && !tmp.path().join("a/escape").exists());
    }
    // A plain name is the default folder out/<name>/.
    let o = pfric()
        .current_dir(&work)
        .arg("cycle")
        .arg(base_case())
        .args(COARSE)
        .args(["--quiet", "--formats", "", "--set", "case.name=\"plain\""])
        .output()
        .unwrap();
    ok(&o);
    assert_eq!(names(&work.join("out/plain")), ["cycle.csv", "summary.json"]);
}

// ---- 2. re-running into a folder ------------------------------------------

/// Item 2: a run with snapshots and pictures, then one with another
/// clearance and `--formats ''` into the same --out, left 26 old pictures
/// and 4 old snapshots beside the new results. Now the folder holds the new
/// run's files only; a folder with files pfric did not write is refused
/// before the run and left as it was.
#[test]
fn a_rerun_replaces_the_folder_whole_and_a_foreign_folder_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let first = ok(&cycle(&out, &["--snapshots", "380,410"]));
    assert!(first.contains("4 snapshot files"), "{first}");
    assert!(names(&out).len() > 30, "{:?}", names(&out));
    ok(&cycle(&out, &["--set", "skirt.clearance_um=40", "--formats", ""]));
    assert_eq!(names(&out), ["cycle.csv", "summary.json"], "files of the first run remain");
    assert_eq!(summary(&out)["inputs"]["skirt.clearance_um"], 40.0);
    assert_eq!(names(tmp.path()), ["run"], "a hidden working folder remains");
    // A folder of the user's own files is not pfric's to replace.
    let mine = tmp.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "my notes").unwrap();
    let t0 = Instant::now();
    let err = fails(&cycle(&mine, &["--formats", ""]), 2);
    assert!(err.contains("notes.txt") && err.contains("--out"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(20), "refused only after the run");
    assert_eq!(names(&mine), ["notes.txt"]);
}

// ---- 3. full disks during pfric cycle -------------------------------------

/// Item 3 and the fault test of `pfric cycle`: the disk fills while
/// cycle.csv (then summary.json, written last) is written. The error names
/// the file; the folder keeps the previous run's complete outputs, byte for
/// byte (nothing finished is lost) and no half-written file or folder is
/// left; into a new folder, nothing appears. The issue's `cycle.csv ->
/// /dev/full` in the folder no longer matters: the run writes beside it
/// and replaces the folder whole.
#[test]
fn a_full_disk_during_a_cycle_names_the_file_and_leaves_the_previous_run_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    ok(&cycle(&out, &["--formats", "", "--snapshots", "380"]));
    let before = snapshot(&out);
    assert_eq!(before.len(), 4, "{:?}", names(&out));
    for (file, bytes) in [("cycle.csv", "20000"), ("summary.json", "100"), ("snapshot_thrust_380deg.csv", "10")] {
        let o = pfric()
            .arg("cycle")
            .arg(base_case())
            .arg("--out")
            .arg(&out)
            .args(COARSE)
            .args(["--quiet", "--formats", "", "--snapshots", "380", "--set", "skirt.clearance_um=40"])
            .env("PFRIC_FAIL_WRITES", format!("{file}:{bytes}"))
            .output()
            .unwrap();
        let err = fails(&o, 2);
        assert!(err.contains(file) && err.contains("No space left on device"), "{file}: {err}");
        assert!(snapshot(&out) == before, "{file}: the previous run's folder changed");
        assert_eq!(names(tmp.path()), ["run"], "{file}: a working folder remains");
    }
    let fresh = tmp.path().join("fresh");
    let o = pfric()
        .arg("cycle")
        .arg(base_case())
        .arg("--out")
        .arg(&fresh)
        .args(COARSE)
        .args(["--quiet", "--formats", ""])
        .env("PFRIC_FAIL_WRITES", "cycle.csv:5000")
        .output()
        .unwrap();
    fails(&o, 2);
    assert!(!fresh.exists(), "a folder of a run that could not be written");
    // The reproduction: cycle.csv a link to a full device.
    std::fs::remove_file(out.join("cycle.csv")).unwrap();
    std::os::unix::fs::symlink("/dev/full", out.join("cycle.csv")).unwrap();
    ok(&cycle(&out, &["--formats", "", "--set", "skirt.clearance_um=40"]));
    assert!(!std::fs::symlink_metadata(out.join("cycle.csv")).unwrap().file_type().is_symlink());
    assert_eq!(summary(&out)["inputs"]["skirt.clearance_um"], 40.0);
    assert_eq!(names(&out), ["cycle.csv", "summary.json"]);
}

// ---- sweeps: full disks, merges, reports ----------------------------------

/// The fault test of `pfric sweep`: the disk fills after the first row of
/// sweep.csv. The error names sweep.csv; the first run's row is kept, the
/// folder has no completion marker, `pfric report` calls it partial and
/// unfinished, and `--resume` completes it to the uninterrupted sweep's
/// rows. Then the disk fills while the sensitivity table is written (every
/// row is in): still no marker, no half-written table, and `--resume`
/// writes the table and the marker without running anything again.
#[test]
fn a_full_disk_during_a_sweep_loses_no_finished_run_and_the_folder_says_unfinished() {
    let tmp = tempfile::tempdir().unwrap();
    let g = grid(
        tmp.path(),
        "ooat.toml",
        "one-at-a-time",
        "[[axis]]\nkey = \"skirt.clearance_um\"\nlabel = \"clearance\"\nvalues = [30.0, 60.0]\n",
    );
    let reference = tmp.path().join("reference");
    ok(&sweep(&g, &reference, &["--jobs", "1", "--formats", ""]));
    let csv = std::fs::read_to_string(reference.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4);
    // The header, the first row and half the second fit.
    let limit = lines[0].len() + 1 + lines[1].len() + 1 + lines[2].len() / 2;
    let out = tmp.path().join("full");
    let o = pfric()
        .arg("sweep")
        .arg(&g)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--jobs", "1", "--formats", ""])
        .env("PFRIC_FAIL_WRITES", format!("sweep.csv:{limit}"))
        .output()
        .unwrap();
    let err = fails(&o, 2);
    assert!(err.contains("sweep.csv") && err.contains("No space left on device"), "{err}");
    let kept = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    // The first run's row (up to its wall time) is there, whole.
    let first_row = &lines[1][..lines[1].rfind(',').unwrap() + 1];
    assert!(kept.starts_with(&format!("{}\n{first_row}", lines[0])), "{kept}");
    assert_eq!(kept.lines().count(), 3, "the header, the first row and half the second: {kept}");
    assert!(!out.join("sweep-complete.json").exists() && !out.join("sensitivity.csv").exists());
    assert!(!out.join("sweep.lock").exists(), "the lock outlives the sweep");
    let report_dir = tmp.path().join("report");
    let rep = ok(&pfric().arg("report").arg(&out).arg("--out").arg(&report_dir).output().unwrap());
    assert!(rep.contains("partial: 1 of 3 runs"), "{rep}");
    let tables = std::fs::read_to_string(report_dir.join("tables.md")).unwrap();
    assert!(tables.contains("**Partial sweep: 2 of the grid's 3 runs are missing** (run 1, 2)"), "{tables}");
    assert!(tables.contains("**Unfinished sweep**"), "{tables}");
    let resumed = ok(&sweep(&g, &out, &["--resume", "--jobs", "1", "--formats", ""]));
    assert!(
        resumed.contains("2 run now (0 failed), 1 kept from before, a half-written last line dropped"),
        "{resumed}"
    );
    assert_eq!(rows(&out), rows(&reference));
    assert!(out.join("sweep-complete.json").is_file() && out.join("sensitivity.md").is_file());

    // The disk fills while the sensitivity table is written.
    std::fs::remove_file(out.join("sweep-complete.json")).unwrap();
    let o = pfric()
        .arg("sweep")
        .arg(&g)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--resume", "--formats", ""])
        .env("PFRIC_FAIL_WRITES", "sensitivity.md:100")
        .output()
        .unwrap();
    let err = fails(&o, 2);
    assert!(err.contains("sensitivity.md") && err.contains("No space left on device"), "{err}");
    let left = names(&out);
    assert!(!left.iter().any(|n| n == "sweep-complete.json" || n.starts_with("sensitivity.md")), "{left:?}");
    assert_eq!(rows(&out), rows(&reference), "the finished rows are kept");
    let rep = ok(&pfric().arg("report").arg(&out).arg("--out").arg(&report_dir).output().unwrap());
    assert!(rep.contains("(unfinished sweep)"), "{rep}");
    let resumed = ok(&sweep(&g, &out, &["--resume", "--formats", ""]));
    assert!(resumed.contains("0 run now (0 failed), 3 kept from before"), "{resumed}");
    assert!(out.join("sweep-complete.json").is_file() && out.join("sensitivity.md").is_file());
}

/// Items 4, 5 and 6 on one grid of three runs, its two shards and a whole
/// sweep: `merge --out` over the finished sweep's folder is refused and
/// leaves it as it was (an earlier merge of the same grid is replaced); a
/// shard row whose run id is not in the grid, or not in the shard, is
/// refused naming the row; `pfric report` on a merge missing a shard, and
/// on a sweep killed after 2 of 3 runs, says partial in its table and in
/// the picture's title.
#[test]
fn merges_refuse_another_sweep_and_foreign_rows_and_reports_say_partial() {
    let tmp = tempfile::tempdir().unwrap();
    let g = clearances(tmp.path(), "three.toml", 3);
    let whole = tmp.path().join("whole");
    ok(&sweep(&g, &whole, &["--jobs", "2", "--keep-runs"]));
    let (s1, s2) = (tmp.path().join("s1"), tmp.path().join("s2"));
    ok(&sweep(&g, &s1, &["--shard", "1/2"]));
    ok(&sweep(&g, &s2, &["--shard", "2/2"]));

    // 4. Over a finished sweep: refused, untouched.
    let before = snapshot(&whole);
    let err = fails(&merge(&[&s1, &s2], &whole), 2);
    assert!(err.contains("holds another sweep") && err.contains("--out"), "{err}");
    assert!(snapshot(&whole) == before);
    assert!(whole.join("runs/2/summary.json").is_file());
    let merged = tmp.path().join("merged");
    ok(&merge(&[&s1, &s2], &merged));
    assert_eq!(rows(&merged), rows(&whole));
    // Merging again into an earlier merge of the same grid replaces it.
    ok(&merge(&[&s1, &s2], &merged));
    assert_eq!(rows(&merged), rows(&whole));

    // 5. A row that is not a run of the grid, then one of the other shard.
    let csv = s1.join("sweep.csv");
    let good = std::fs::read_to_string(&csv).unwrap();
    let first_row = good.lines().nth(1).unwrap().to_string();
    let alien = first_row.replacen("0,", "99,", 1);
    std::fs::write(&csv, format!("{good}{alien}\n")).unwrap();
    let err = fails(&merge(&[&s1, &s2], &tmp.path().join("bad")), 2);
    assert!(err.contains("sweep.csv") && err.contains("row 4 (run_id 99)") && err.contains("runs 0 to 2"), "{err}");
    let s2_row = std::fs::read_to_string(s2.join("sweep.csv")).unwrap().lines().nth(1).unwrap().to_string();
    std::fs::write(&csv, format!("{good}{s2_row}\n")).unwrap();
    let err = fails(&merge(&[&s1], &tmp.path().join("bad")), 2);
    assert!(err.contains("row 4 (run_id 1)") && err.contains("shard 1/2"), "{err}");
    std::fs::write(&csv, &good).unwrap();

    // 6. A merge missing a shard, and a sweep killed after 2 of 3 runs
    // (its folder as the kill leaves it: two rows, no completion marker).
    let half = tmp.path().join("half");
    let said = ok(&merge(&[&s1], &half));
    assert!(said.contains("1 runs are in no folder"), "{said}");
    let killed = tmp.path().join("killed");
    std::fs::create_dir(&killed).unwrap();
    std::fs::copy(whole.join("sweep.json"), killed.join("sweep.json")).unwrap();
    let text = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    let two: Vec<&str> = text.lines().take(3).collect();
    std::fs::write(killed.join("sweep.csv"), two.join("\n") + "\n").unwrap();
    // Both folders hold the grid `three`: one report each.
    for (dir, present) in [(&half, 2), (&killed, 2)] {
        let report_dir = dir.with_extension("report");
        let rep = ok(&pfric().arg("report").arg(dir).arg("--out").arg(&report_dir).output().unwrap());
        let note = format!("(partial: {present} of 3 runs)");
        assert!(rep.contains(&note), "{rep}");
        let tables = std::fs::read_to_string(report_dir.join("tables.md")).unwrap();
        assert!(tables.contains("**Partial sweep: 1 of the grid's 3 runs are missing**"), "{tables}");
        assert!(tables.contains(&format!("## three {note}")), "{tables}");
        let svg = std::fs::read_to_string(report_dir.join("three.svg")).unwrap();
        assert!(svg.contains(&note), "the picture's title does not say partial");
    }
    // The killed sweep's folder has no completion marker: unfinished too.
    let tables = std::fs::read_to_string(killed.with_extension("report").join("tables.md")).unwrap();
    assert!(tables.contains("**Unfinished sweep**"), "{tables}");
}

/// Item 6's other side: a complete sweep's report carries no partial or
/// unfinished note.
#[test]
fn a_report_of_a_complete_sweep_has_no_partial_note() {
    let tmp = tempfile::tempdir().unwrap();
    let g = clearances(tmp.path(), "two.toml", 2);
    let out = tmp.path().join("s");
    ok(&sweep(&g, &out, &[]));
    let report_dir = tmp.path().join("report");
    let rep = ok(&pfric().arg("report").arg(&out).arg("--out").arg(&report_dir).output().unwrap());
    assert!(!rep.contains("partial") && !rep.contains("unfinished"), "{rep}");
    let tables = std::fs::read_to_string(report_dir.join("tables.md")).unwrap();
    assert!(tables.contains("## two\n") && !tables.contains("Partial") && !tables.contains("Unfinished"), "{tables}");
}

// ---- 7. concurrent resumes ------------------------------------------------

/// Item 7: two `pfric sweep --resume` on one folder both ran the remaining
/// runs. The second now finds `sweep.lock` with the first's pid and exits
/// with code 2 naming it; the first finishes with each run once. A lock
/// left by a killed sweep (its pid gone) is stale and taken over.
#[test]
fn a_second_sweep_on_a_locked_folder_is_refused_and_a_stale_lock_taken_over() {
    let tmp = tempfile::tempdir().unwrap();
    let g = clearances(tmp.path(), "five.toml", 5);
    let out = tmp.path().join("s");
    let mut first = pfric()
        .arg("sweep")
        .arg(&g)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--resume", "--jobs", "1"])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let lock = out.join("sweep.lock");
    let t0 = Instant::now();
    while !lock.exists() {
        assert!(t0.elapsed() < Duration::from_secs(60), "no sweep.lock after a minute");
        assert!(first.try_wait().unwrap().is_none(), "the first sweep ended before it took its lock");
        std::thread::sleep(Duration::from_millis(5));
    }
    let second = sweep(&g, &out, &["--resume", "--jobs", "1"]);
    let still_running = first.try_wait().unwrap().is_none();
    let err = fails(&second, 2);
    assert!(
        err.contains("sweep.lock") && err.contains(&format!("held by pid {}", first.id())),
        "{err} (first still running: {still_running})"
    );
    assert!(first.wait().unwrap().success());
    let ids: Vec<String> = rows(&out).into_iter().map(|r| r[0].clone()).collect();
    assert_eq!(ids, ["0", "1", "2", "3", "4"], "each run once");
    assert!(!lock.exists());
    // A killed sweep's lock: a pid no process has any more.
    let mut gone = Command::new("true").spawn().unwrap();
    let dead = gone.id();
    gone.wait().unwrap();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    std::fs::write(&lock, format!("pid={dead}\nhost={}\nsince_unix_s=0\n", host.trim())).unwrap();
    let again = ok(&sweep(&g, &out, &["--resume"]));
    assert!(again.contains("0 run now (0 failed), 5 kept from before"), "{again}");
    assert!(!lock.exists());
}

// ---- 8. files a run reads -------------------------------------------------

/// Item 8: `--resume` hashed only the grid and base case, so a changed gas
/// table mixed two sweeps silently. sweep.json now records every file the
/// runs read, and a resume or merge after the table changed is refused
/// naming it; with the table restored the resume goes on.
#[test]
fn a_changed_gas_table_refuses_resume_and_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let table = tmp.path().join("gas.csv");
    // A motored-plus-firing curve: 1 bar plus a 60-bar peak at 370 deg.
    let write_table = |peak: f64| {
        let mut t = String::from("ca_deg,pressure_bar\n");
        for i in 0..=144 {
            let ca = 5.0 * i as f64;
            t.push_str(&format!("{ca},{}\n", 1.0 + peak * (-((ca - 370.0) / 30.0).powi(2)).exp()));
        }
        std::fs::write(&table, t).unwrap();
    };
    write_table(60.0);
    let g = grid(
        tmp.path(),
        "gas.toml",
        "full-factorial",
        &format!(
            "gas.source = \"table\"\ngas.table = {:?}\n[[axis]]\nkey = \"skirt.clearance_um\"\nvalues = [30.0, 40.0]\n",
            table.display().to_string()
        ),
    );
    let out = tmp.path().join("s");
    ok(&sweep(&g, &out, &[]));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let inputs = manifest["inputs"].as_array().unwrap();
    assert_eq!(inputs.len(), 1, "{manifest}");
    assert!(inputs[0]["file"].as_str().unwrap().ends_with("gas.csv"));
    let (s1, s2) = (tmp.path().join("s1"), tmp.path().join("s2"));
    ok(&sweep(&g, &s1, &["--shard", "1/2"]));
    write_table(61.0);
    let err = fails(&sweep(&g, &out, &["--resume"]), 2);
    assert!(err.contains("cannot resume") && err.contains("gas.csv") && err.contains("other input files"), "{err}");
    ok(&sweep(&g, &s2, &["--shard", "2/2"]));
    let err = fails(&merge(&[&s1, &s2], &tmp.path().join("m")), 2);
    assert!(err.contains("cannot merge") && err.contains("gas.csv"), "{err}");
    write_table(60.0);
    let again = ok(&sweep(&g, &out, &["--resume"]));
    assert!(again.contains("0 run now (0 failed), 2 kept from before"), "{again}");
}

// ---- 21. --jobs beyond the runs -------------------------------------------

/// Item 21: `--jobs 100000` on a 3-run sweep spawned thousands of threads
/// and stalled. The jobs are capped at the cores (with a note) and at the
/// runs; the sweep finishes as quickly as with `--jobs 2` would.
#[test]
fn jobs_are_capped_at_the_runs_and_the_cores() {
    let tmp = tempfile::tempdir().unwrap();
    let g = clearances(tmp.path(), "three.toml", 3);
    let out = tmp.path().join("s");
    let mut child = pfric()
        .arg("sweep")
        .arg(&g)
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--jobs", "100000"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Three coarse runs take seconds; two minutes is a stall.
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(120) {
            child.kill().unwrap();
            panic!("pfric sweep --jobs 100000 on 3 runs did not finish in two minutes");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let o = child.wait_with_output().unwrap();
    let said = ok(&o);
    let cores = std::thread::available_parallelism().unwrap().get();
    let used = cores.min(3);
    assert!(said.contains(&format!("with {used} jobs")), "{said}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("note: --jobs 100000: running {cores} at a time")), "{err}");
    assert_eq!(rows(&out).len(), 3);
}

// ---- 22. exit codes -------------------------------------------------------

/// Item 22: a sweep with failed runs exited 0. It now exits 1 (after
/// writing every output), 0 with `--allow-failed-runs`, and `--help`
/// lists the codes.
#[test]
fn a_partly_failed_sweep_exits_1_unless_allowed() {
    let tmp = tempfile::tempdir().unwrap();
    // The second point passes validation but fails in the solver: the
    // fixed-point coupling of the built-in skirt cannot converge to 1e-6 um
    // in one iteration (tests/sweep_cli.rs uses the same point).
    let g = tmp.path().join("points.toml");
    let coarse = "film.axial_nodes = 8\nfilm.circumferential_nodes = 4\nsolver.max_cycles = 2\n";
    std::fs::write(
        &g,
        format!(
            "[grid]\nbase = {:?}\ndesign = \"points\"\n[set]\n{coarse}\
             [[point]]\ncompliance.model = \"rigid\"\n\
             [[point]]\ncompliance.model = \"built-in\"\ncompliance.coupling = \"fixed-point\"\n\
             compliance.elastic_squeeze = false\ncompliance.max_iterations = 1\ncompliance.tolerance_um = 1e-6\n\
             solver.refine_on_failure = false\n",
            base_case().display().to_string()
        ),
    )
    .unwrap();
    let out = tmp.path().join("s");
    let o = sweep(&g, &out, &[]);
    let err = fails(&o, 1);
    assert!(err.contains("1 of 2 runs failed") && err.contains("--allow-failed-runs"), "{err}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("2 runs: 2 run now (1 failed)"), "{}", text(&o));
    assert!(out.join("sweep-complete.json").is_file(), "the outputs are written before the exit code");
    let again = ok(&sweep(&g, &out, &["--resume", "--allow-failed-runs"]));
    assert!(again.contains("1 run now (1 failed), 1 kept from before"), "{again}");
    // Bad input is 2.
    fails(&sweep(&tmp.path().join("no-such-grid.toml"), &out, &[]), 2);
    let help = ok(&pfric().arg("--help").output().unwrap());
    assert!(help.contains("Exit codes: 0 success; 1 a sweep finished but some of its runs failed"), "{help}");
}
