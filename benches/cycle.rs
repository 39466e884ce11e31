//! One periodic engine run (three to four cycles from a centred piston) of
//! the reference engine (`pfric_dynamics::reference`, 14 x 7 film nodes per
//! side), on one core: with a rigid skirt, and with the built-in shell
//! compliance under each coupling (`newton`, `fixed-point`), whose time
//! ratio is the figure of merit of Ch. 5. The film solves, factorisations,
//! coupling Jacobians and integrator steps of each run are printed once.
//!
//! Run: `cargo bench -p pfric-dynamics --bench cycle`.

use criterion::{criterion_group, criterion_main, Criterion};
use pfric_dynamics::compliance::SkirtShell;
use pfric_dynamics::cycle::{run, ComplianceSource, Coupling, CycleOptions, Engine, NewtonSystem, Silent};
use pfric_dynamics::reference::waukesha_like;

fn compliant(coupling: Coupling) -> Engine {
    let mut c = waukesha_like();
    c.compliance = ComplianceSource::Shell(SkirtShell::aluminium(c.skirt.radius, 5e-3));
    c.coupling = coupling;
    Engine::new(c).expect("reference engine builds")
}

fn cycle(c: &mut Criterion) {
    let options = CycleOptions { max_cycles: 6, ..Default::default() };
    let cases = [
        ("rigid", Engine::new(waukesha_like()).expect("reference engine builds")),
        (
            "compliant-newton",
            compliant(Coupling::Newton {
                tolerance: 1e-8,
                max_iterations: 200,
                system: NewtonSystem::NestedThenCombined,
            }),
        ),
        (
            "compliant-fixed-point",
            compliant(Coupling::FixedPoint { relaxation: 0.5, tolerance: 1e-8, max_iterations: 200 }),
        ),
    ];
    let mut group = c.benchmark_group("cycle");
    group.sample_size(10);
    for (name, case) in &cases {
        let r = run(case, &options, &mut Silent).expect("reference engine runs");
        eprintln!(
            "{name}: periodic after {} cycles, {:.3} J per cycle; {} film solves, {} factorisations, {} coupling \
             Jacobians, {} BDF steps",
            r.summary.cycles_to_periodic,
            r.summary.friction_work,
            r.counters.reynolds_solves,
            r.counters.factorizations,
            r.counters.coupling_jacobians,
            r.counters.bdf_steps
        );
        let id =
            if *name == "rigid" { "reference-engine-periodic".to_string() } else { format!("reference-engine-{name}") };
        group.bench_function(id, |b| b.iter(|| run(case, &options, &mut Silent).expect("reference engine runs")));
    }
    group.finish();
}

criterion_group!(benches, cycle);
criterion_main!(benches);
