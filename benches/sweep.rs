//! Parallel efficiency of `pfric sweep`: a 16-run full-factorial grid
//! (4 clearances x 4 oils around the shipped Waukesha case) run with 1 job and
//! with N jobs (default: all cores), each `SWEEP_BENCH_REPEATS` times (default
//! 3); prints the median wall times and the efficiency t(1) / (N t(N)).
//!
//!     cargo bench -p pfric-cli --bench sweep
//!
//! The runs use the case's film grid with `solver.max_cycles = 3` and a rigid
//! skirt (about 2 s a run alone), so one measurement takes about half a
//! minute with one job. The wall time of a sweep is measured around the
//! `pfric` process: it includes validating the grid and writing the outputs.
//! Each sweep's line also says how much CPU it got: on a machine busy with
//! other work a sweep gets less than its N cores and the efficiency measured
//! drops for reasons that are not the sweep's.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

fn grid(dir: &Path) -> std::path::PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/waukesha-f18gl.toml").canonicalize().unwrap();
    let text = format!(
        "[grid]\nname = \"bench16\"\nbase = {:?}\ndesign = \"full-factorial\"\n\
         [set]\nsolver.max_cycles = 3\ncompliance.model = \"rigid\"\n\
         [[axis]]\nkey = \"skirt.clearance_um\"\nvalues = [30.0, 50.0, 70.0, 90.0]\n\
         [[axis]]\nkey = \"oil.grade\"\nvalues = [\"SAE-20\", \"SAE-30\", \"SAE-40\", \"SAE-50\"]\n",
        base.display().to_string()
    );
    let path = dir.join("bench16.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// CPU time (user + system, s) of this process's finished children, from
/// /proc/self/stat (Linux; `None` elsewhere). /proc reports it in ticks of
/// 1/100 s.
fn children_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name in parentheses start at field 3 (state);
    // cutime and cstime are fields 16 and 17.
    let rest: Vec<&str> = stat[stat.rfind(')')? + 1..].split_whitespace().collect();
    let ticks = |field: usize| rest.get(field - 3).and_then(|t| t.parse::<f64>().ok());
    Some((ticks(16)? + ticks(17)?) / 100.0)
}

/// One sweep with `jobs`: its wall time, the sum of its runs' wall times, and
/// the CPU time the `pfric` process got (if known).
fn sweep(grid: &Path, out: &Path, jobs: usize) -> (f64, f64, Option<f64>) {
    let _ = std::fs::remove_dir_all(out);
    let cpu0 = children_cpu_s();
    let t0 = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_pfric"))
        .arg("sweep")
        .arg(grid)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--formats", "", "--jobs", &jobs.to_string()])
        .output()
        .unwrap();
    let wall = t0.elapsed().as_secs_f64();
    let cpu = children_cpu_s().zip(cpu0).map(|(b, a)| b - a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut rdr = csv::Reader::from_path(out.join("sweep.csv")).unwrap();
    let col = rdr.headers().unwrap().iter().position(|h| h == "wall_s").unwrap();
    let runs: Vec<f64> = rdr.records().map(|r| r.unwrap()[col].parse().unwrap()).collect();
    assert_eq!(runs.len(), 16);
    (wall, runs.iter().sum(), cpu)
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

fn main() {
    // `cargo test` builds benches too and runs them with no `--bench`: do nothing then.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let repeats: usize = std::env::var("SWEEP_BENCH_REPEATS").ok().and_then(|s| s.parse().ok()).unwrap_or(3);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let dir = tempfile::tempdir().unwrap();
    let g = grid(dir.path());
    let mut medians = Vec::new();
    for jobs in [1, cores] {
        let mut walls = Vec::new();
        let mut run_sums = Vec::new();
        for i in 0..repeats {
            let (wall, runs, cpu) = sweep(&g, &dir.path().join(format!("out{jobs}_{i}")), jobs);
            // Below 100 % the machine was busy with other work: the sweep
            // did not get its `jobs` cores.
            let share =
                cpu.map(|c| format!(", CPU {c:.1} s = {:.0} % of {jobs} cores", 100.0 * c / (wall * jobs as f64)));
            println!(
                "sweep/16 runs/jobs {jobs}: {wall:.2} s (runs' own wall times sum to {runs:.2} s{})",
                share.unwrap_or_default()
            );
            walls.push(wall);
            run_sums.push(runs);
        }
        let (m, r) = (median(walls), median(run_sums));
        println!("sweep/16 runs/jobs {jobs}: median {m:.2} s over {repeats} sweeps, {:.3} s per run", r / 16.0);
        medians.push((jobs, m));
    }
    let (t1, (n, tn)) = (medians[0].1, medians[1]);
    println!(
        "parallel efficiency with {n} jobs: t(1) / ({n} t({n})) = {t1:.2} / ({n} x {tn:.2}) = {:.3}",
        t1 / (n as f64 * tn)
    );
}
