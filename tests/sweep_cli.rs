//! `pfric sweep` as a user runs it, on the real engine: small grids around the
//! shipped Waukesha case on a coarse film grid and a rigid skirt (each run
//! well under a second), a run that fails in the solver, a sweep killed and
//! resumed, shards merged, and bad grid files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn pfric() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pfric"))
}

fn base_case() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/waukesha-f18gl.toml").canonicalize().unwrap()
}

/// Fixed overrides that make every run cheap.
const CHEAP: &str = "[set]\nfilm.axial_nodes = 10\nfilm.circumferential_nodes = 6\nsolver.max_cycles = 3\n";

/// Writes a grid file `name` in `dir` on the shipped case.
fn grid(dir: &Path, name: &str, design: &str, body: &str) -> PathBuf {
    let path = dir.join(name);
    let text = format!("[grid]\nbase = {:?}\ndesign = \"{design}\"\n{body}", base_case().display().to_string());
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(grid: &Path, out: &Path, extra: &[&str]) -> Output {
    pfric().arg("sweep").arg(grid).arg("--out").arg(out).args(["--quiet"]).args(extra).output().unwrap()
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "stdout: {}\nstderr: {}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// sweep.csv's rows without the wall-time column, sorted by run id.
fn rows(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut rdr = csv::Reader::from_path(dir.join("sweep.csv")).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    let wall = header.iter().position(|h| h == "wall_s").unwrap();
    let mut rows: Vec<Vec<String>> = rdr
        .records()
        .map(|r| r.unwrap().iter().enumerate().filter(|(i, _)| *i != wall).map(|(_, c)| c.to_string()).collect())
        .collect();
    rows.sort_by_key(|r| r[0].parse::<usize>().unwrap());
    (header, rows)
}

fn cell<'a>(header: &[String], row: &'a [String], name: &str) -> &'a str {
    &row[header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"))]
}

/// A one-at-a-time grid of 4 runs: base, two clearances, one oil.
fn small_ooat(dir: &Path, name: &str) -> PathBuf {
    grid(
        dir,
        name,
        "one-at-a-time",
        &format!(
            "{CHEAP}compliance.model = \"rigid\"\n\
             [[axis]]\nkey = \"skirt.clearance_um\"\nlabel = \"clearance\"\nvalues = [30.0, 80.0]\n\
             [[axis]]\nkey = \"oil.grade\"\nlabel = \"oil\"\nvalues = [\"SAE-20\"]\n"
        ),
    )
}

#[test]
fn a_failing_run_does_not_stop_the_sweep_and_jobs_do_not_change_results() {
    let dir = tempfile::tempdir().unwrap();
    // The third point passes validation but fails in the solver: the
    // fixed-point skirt coupling cannot converge to 1e-6 um in one iteration.
    let g = grid(
        dir.path(),
        "points.toml",
        "points",
        &format!(
            "{CHEAP}[[point]]\ncompliance.model = \"rigid\"\n\
             [[point]]\ncompliance.model = \"rigid\"\nskirt.clearance_um = 80.0\noil.grade = \"SAE-20\"\n\
             [[point]]\ncompliance.model = \"built-in\"\ncompliance.coupling = \"fixed-point\"\ncompliance.elastic_squeeze = false\ncompliance.max_iterations = 1\ncompliance.tolerance_um = 1e-6\n"
        ),
    );
    let mut results = Vec::new();
    for jobs in ["1", "2"] {
        let out = dir.path().join(format!("jobs{jobs}"));
        // A partly failed sweep exits 1 (tests/outputs_cli.rs), 0 when allowed.
        let text = ok(&sweep(&g, &out, &["--jobs", jobs, "--keep-runs", "--allow-failed-runs"]));
        assert!(text.contains("3 runs: 3 run now (1 failed)"), "{text}");
        results.push(rows(&out));
    }
    assert_eq!(results[0], results[1], "results depend on --jobs");
    let (header, rows) = &results[0];
    assert_eq!(rows.len(), 3);
    for r in &rows[..2] {
        assert_eq!(cell(header, r, "status"), "ok");
        let w: f64 = cell(header, r, "friction_work_j").parse().unwrap();
        assert!(w > 1.0 && w < 100.0, "{w}");
    }
    assert_eq!(cell(header, &rows[1], "oil.grade"), "SAE-20");
    assert_eq!(cell(header, &rows[0], "oil.grade"), "SAE-40", "the base value of a column a point does not set");
    assert_eq!(cell(header, &rows[2], "status"), "failed");
    assert!(cell(header, &rows[2], "error").contains("did not converge"), "{:?}", rows[2]);
    // A coupling failure is retried once on a grid 1.5 times as fine
    // (solver.refine_on_failure), which fails here too: the error names both.
    assert!(cell(header, &rows[2], "error").starts_with("on the 15 x 9 film grid: "), "{:?}", rows[2]);
    assert!(cell(header, &rows[2], "error").contains("; the first attempt, on 10 x 6: "), "{:?}", rows[2]);
    assert_eq!(cell(header, &rows[0], "first_attempt"), "", "a run that was not retried");
    assert_eq!(cell(header, &rows[0], "film_axial_nodes"), "10");
    assert_eq!(cell(header, &rows[2], "friction_work_j"), "");
    // --keep-runs: each run's own outputs, as pfric cycle writes them.
    let runs = dir.path().join("jobs2/runs");
    assert_eq!(std::fs::read_to_string(runs.join("1/cycle.csv")).unwrap().lines().count(), 722);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(runs.join("1/summary.json")).unwrap()).unwrap();
    assert_eq!(s["overrides"]["skirt.clearance_um"], 80.0);
    assert_eq!(s["friction_work_j"].as_f64().unwrap().to_string(), cell(header, &rows[1], "friction_work_j"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(runs.join("2/summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "failed");
    assert_eq!(s["error"].as_str().unwrap(), cell(header, &rows[2], "error"));
    assert_eq!(s["first_attempt"]["film_axial_nodes"], 10);
    assert_eq!(s["first_attempt"]["film_circumferential_nodes"], 6);
}

#[test]
fn a_killed_sweep_resumes_to_the_same_sweep_csv() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid(
        dir.path(),
        "resume.toml",
        "one-at-a-time",
        &format!("{CHEAP}compliance.model = \"rigid\"\n[[axis]]\nkey = \"skirt.clearance_um\"\nvalues = [30.0, 40.0, 60.0, 70.0, 80.0]\n"),
    );
    let reference = dir.path().join("whole");
    ok(&sweep(&g, &reference, &["--jobs", "2"]));
    let out = dir.path().join("killed");
    let mut child =
        pfric().arg("sweep").arg(&g).arg("--out").arg(&out).args(["--quiet", "--jobs", "1"]).spawn().unwrap();
    let csv = out.join("sweep.csv");
    let t0 = Instant::now();
    loop {
        let lines = std::fs::read_to_string(&csv).map(|t| t.lines().count()).unwrap_or(0);
        if lines >= 2 {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "no row in sweep.csv after a minute");
        assert!(child.try_wait().unwrap().is_none(), "the sweep ended before it could be killed");
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
    assert!((1..6).contains(&done), "{done} rows when killed");
    // Without --resume the folder is not overwritten.
    let again = sweep(&g, &out, &[]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    let text = ok(&sweep(&g, &out, &["--resume", "--jobs", "2"]));
    assert!(text.contains(&format!("{} run now (0 failed), {done} kept from before", 6 - done)), "{text}");
    assert_eq!(rows(&out), rows(&reference));
}

#[test]
fn shards_merge_into_the_whole_sweep_and_a_changed_grid_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let g = small_ooat(dir.path(), "small.toml");
    let whole = dir.path().join("whole");
    let text = ok(&sweep(&g, &whole, &["--formats", "svg"]));
    assert!(text.contains("4 runs: 4 run now (0 failed)"), "{text}");
    // The one-at-a-time outputs.
    for f in ["sweep.json", "sensitivity.csv", "sensitivity.md", "sensitivity.svg", "tornado.svg"] {
        assert!(whole.join(f).exists(), "{f} missing");
    }
    assert!(whole.join("friction_1_clearance.svg").exists() && whole.join("friction_2_oil.svg").exists());
    let sens = std::fs::read_to_string(whole.join("sensitivity.csv")).unwrap();
    let lines: Vec<&str> = sens.lines().collect();
    assert!(lines[0].starts_with("rank,axis,key,step,percent_of_range,value,run_id,status,friction_work_j"), "{sens}");
    assert!(lines[1].starts_with(",base,,,,,0,ok,"), "{sens}");
    assert_eq!(lines.len(), 5, "{sens}");
    // Clearance and oil both move friction work; each ranked once.
    let ranks: Vec<&str> = lines[2..].iter().map(|l| l.split(',').next().unwrap()).collect();
    assert!(ranks.contains(&"1") && ranks.contains(&"2"), "{sens}");

    let mut shards = Vec::new();
    for k in ["1/2", "2/2"] {
        let out = dir.path().join(format!("shard{}", &k[..1]));
        let text = ok(&sweep(&g, &out, &["--shard", k, "--jobs", "1"]));
        assert!(text.contains("2 runs in shard") && text.contains("pfric sweep merge"), "{text}");
        assert!(!out.join("sensitivity.csv").exists());
        shards.push(out);
    }
    let merged = dir.path().join("merged");
    let o = pfric()
        .args(["sweep", "merge"])
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .args(["--formats", ""])
        .output()
        .unwrap();
    let text = ok(&o);
    assert!(text.contains("4 rows from 2 folders"), "{text}");
    assert_eq!(rows(&merged), rows(&whole));
    assert_eq!(
        std::fs::read_to_string(merged.join("sensitivity.csv")).unwrap(),
        sens,
        "the merged sweep's sensitivity table"
    );

    // A shard of an edited grid file is not merged.
    let text = std::fs::read_to_string(&g).unwrap();
    std::fs::write(&g, text.replace("values = [30.0, 80.0]", "values = [30.0, 90.0]")).unwrap();
    let other = dir.path().join("other");
    ok(&sweep(&g, &other, &["--shard", "2/2", "--check"]));
    ok(&sweep(&g, &other, &["--shard", "2/2"]));
    let o = pfric()
        .args(["sweep", "merge"])
        .arg(&shards[0])
        .arg(&other)
        .arg("--out")
        .arg(dir.path().join("bad"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("another grid file") && e.contains("other"), "{e}");
}

#[test]
fn grid_file_mistakes_are_refused_before_any_run_naming_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let refused = |name: &str, body: &str, design: &str| {
        let g = grid(dir.path(), name, design, body);
        let o = sweep(&g, &out, &[]);
        assert!(!o.status.success(), "{name} was accepted");
        assert!(!out.join("sweep.csv").exists(), "{name}: a run started");
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(e.contains(name), "{e}");
        e
    };
    let ooat = "one-at-a-time";
    let e = refused("typo.toml", "[[axis]]\nkey = \"skirt.clearence_um\"\nvalues = [30.0]\n", ooat);
    assert!(e.contains("`skirt.clearence_um`") && e.contains("did you mean `skirt.clearance_um`"), "{e}");
    let e = refused("range.toml", "[[axis]]\nkey = \"skirt.clearance_um\"\nvalues = [30.0, 5000.0]\n", ooat);
    assert!(e.contains("skirt.clearance_um") && e.contains("5000") && e.contains("-200 to 1000"), "{e}");
    let e = refused("oil.toml", "[[axis]]\nkey = \"oil.grade\"\nvalues = [\"SAE-20\", \"SAE-99\"]\n", ooat);
    assert!(e.contains("oil.grade") && e.contains("SAE-99"), "{e}");
    let e = refused("empty.toml", "[[axis]]\nkey = \"skirt.clearance_um\"\nvalues = []\n", ooat);
    assert!(e.contains("skirt.clearance_um") && e.contains("empty"), "{e}");
    let e = refused(
        "many.toml",
        "max_runs = 10\n[[axis]]\nkey = \"skirt.clearance_um\"\nfrom = 10.0\nto = 100.0\nsteps = 4\n\
         [[axis]]\nkey = \"skirt.profile_exponent\"\nfrom = 2.0\nto = 8.0\nsteps = 4\n",
        "full-factorial",
    );
    assert!(e.contains("16 runs") && e.contains("max_runs` = 10"), "{e}");
    let e = refused("field.toml", "[[axis]]\nkey = \"skirt.clearance_um\"\nvalue = [30.0]\n", ooat);
    assert!(e.contains("unknown field `value`"), "{e}");
    let e = refused(
        "set.toml",
        "[set]\nfilm.axial_node = 10\n[[axis]]\nkey = \"skirt.clearance_um\"\nvalues = [30.0]\n",
        ooat,
    );
    assert!(e.contains("film.axial_node") && e.contains("did you mean `film.axial_nodes`"), "{e}");
}

#[test]
fn the_shipped_fig4_39_grid_is_valid() {
    let g = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/fig4-39.toml");
    let o = pfric().arg("sweep").arg(&g).arg("--check").output().unwrap();
    let text = ok(&o);
    assert!(text.contains("one-at-a-time design") && text.contains("25 runs, every run valid"), "{text}");
    for label in ["waviness=0.1", "oil film=0", "profile exponent=8", "clearance=150", "oil grade=SAE-50"] {
        assert!(text.contains(label), "{label}: {text}");
    }
}

/// The shipped robustness grid (issue 12) checks: 40 Latin-hypercube designs,
/// every one valid, each setting all nine parameters.
#[test]
fn the_shipped_robustness_grid_is_valid() {
    let g = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/robustness.toml");
    let text = ok(&pfric().arg("sweep").arg(&g).arg("--check").output().unwrap());
    assert!(text.contains("latin-hypercube design") && text.contains("40 runs, every run valid"), "{text}");
    let runs: Vec<&str> = text.lines().filter(|l| l.contains("clearance=")).collect();
    assert_eq!(runs.len(), 40, "{text}");
    assert!(runs.iter().all(|l| l.matches('=').count() == 9), "{text}");
}
