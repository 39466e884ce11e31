//! The shipped case end to end: `pfric cycle cases/waukesha-f18gl.toml`
//! (20 x 10 film nodes per side, built-in compliance, cycles until periodic),
//! as a user runs it but without pictures, on one core. The counters of the
//! run (film solves, factorisations, coupling Jacobians, BDF steps and
//! rejected steps, cycles) are printed once from its summary.json, so a
//! change of speed can be told apart from a change of work.
//!
//!     cargo bench -p pfric-cli --bench shipped_case
//!
//! One run takes about 35 s on the 2-core development machine; criterion's
//! smallest sample (10 runs) makes a measurement about six minutes.

use std::path::Path;
use std::process::Command;

use criterion::{criterion_group, criterion_main, Criterion};

fn run(out: &Path) -> serde_json::Value {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/waukesha-f18gl.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_pfric"))
        .arg("cycle")
        .arg(&case)
        .args(["--out", out.to_str().expect("utf-8 temp path"), "--quiet", "--formats", ""])
        .output()
        .expect("pfric starts");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json written");
    serde_json::from_str(&text).expect("summary.json parses")
}

fn shipped_case(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let s = run(&out);
    eprintln!(
        "shipped case: {} J per cycle, periodic after {} cycles; {} film solves, {} factorisations, {} coupling \
         Jacobians, {} BDF steps ({} rejected), {:.1} s",
        s["friction_work_j"],
        s["cycles_to_periodic"],
        s["reynolds_solves"],
        s["factorizations"],
        s["coupling_jacobians"],
        s["bdf_steps"],
        s["bdf_rejected_steps"],
        s["wall_s"].as_f64().unwrap_or(f64::NAN)
    );
    let mut group = c.benchmark_group("cycle");
    group.sample_size(10);
    group.bench_function("shipped-case-end-to-end", |b| b.iter(|| run(&out)));
    group.finish();
}

criterion_group!(benches, shipped_case);
criterion_main!(benches);
