//! Shared support for the tests of `pfric sweep --slurm` (tests/cluster_cli.rs
//! without Slurm, tests/slurm_cli.rs with a real one) and of issue 13's
//! hostile inputs and outputs (tests/hostile_values.rs, tests/outputs_cli.rs):
//! the binary, the shipped Waukesha case and its coarse rigid variant, a
//! coarse rigid grid around it (each run well under a second), and sweep.csv
//! read without its wall-time column.
//! Include with `#[path = "common/sweep_grid.rs"] mod sweep_grid;`.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn pfric() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pfric"))
}

pub fn base_case() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/waukesha-f18gl.toml").canonicalize().unwrap()
}

/// Issue 13's coarse rigid variant of the shipped case, as `--set`
/// arguments: 8 x 4 film nodes, a rigid skirt, at most two cycles.
pub const COARSE_RIGID: [&str; 8] = [
    "--set",
    "film.axial_nodes=8",
    "--set",
    "film.circumferential_nodes=4",
    "--set",
    "compliance.model=rigid",
    "--set",
    "solver.max_cycles=2",
];

/// [`COARSE_RIGID`] as a grid's `[set]` table.
pub const COARSE_RIGID_SET: &str =
    "[set]\nfilm.axial_nodes = 8\nfilm.circumferential_nodes = 4\ncompliance.model = \"rigid\"\nsolver.max_cycles = 2\n";

/// A full-factorial grid of 6 runs (3 clearances x 2 oils) on a coarse
/// film grid, a rigid skirt and at most 2 cycles, written as `dir/name`.
pub fn small_grid(dir: &Path, name: &str) -> PathBuf {
    let path = dir.join(name);
    let text = format!(
        "[grid]\nbase = {:?}\ndesign = \"full-factorial\"\n{COARSE_RIGID_SET}\
         [[axis]]\nkey = \"skirt.clearance_um\"\nvalues = [30.0, 50.0, 80.0]\n\
         [[axis]]\nkey = \"oil.grade\"\nvalues = [\"SAE-20\", \"SAE-40\"]\n",
        base_case().display().to_string()
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// The output of a command that must succeed (else a panic with its stdout and stderr).
pub fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The stderr of a command that must fail.
pub fn refused(o: &Output) -> String {
    assert!(!o.status.success(), "accepted:\n{}", String::from_utf8_lossy(&o.stdout));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// sweep.csv's header and rows without the wall-time column (the only
/// column that differs between two runs of one grid), sorted by run id.
pub fn rows(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut rdr = csv::Reader::from_path(dir.join("sweep.csv")).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    let wall = header.iter().position(|h| h == "wall_s").unwrap();
    let mut rows: Vec<Vec<String>> = rdr
        .records()
        .map(|r| r.unwrap().iter().enumerate().filter(|(i, _)| *i != wall).map(|(_, c)| c.to_string()).collect())
        .collect();
    rows.sort_by_key(|r| r[0].parse::<usize>().unwrap());
    let header = header.into_iter().filter(|h| h != "wall_s").collect();
    (header, rows)
}

/// A local `pfric sweep` of `grid` into `out`: the reference a cluster run must equal.
pub fn local_sweep(grid: &Path, out: &Path) {
    ok(&pfric().arg("sweep").arg(grid).arg("--out").arg(out).args(["--quiet", "--jobs", "2"]).output().unwrap());
}
