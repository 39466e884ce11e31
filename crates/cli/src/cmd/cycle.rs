//! `pfric cycle CASE.toml [--out DIR] [--set key=value]... [--snapshots 380,410] [--vtk] [--quiet]`
//!
//! Reads an engine case, runs cycles until periodic and writes the last
//! cycle's table, summary, field snapshots and pictures. The progress bar
//! goes to stderr (and only to a terminal); `--quiet` turns it off.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

use pfric_dynamics::cycle::{run_refining, CycleError, CycleObserver, CycleResult, FirstAttempt};

use crate::case::engine::{build, KEYS};
use crate::case::keys;
use crate::io::out_dir::{pid_tag, Staged};
use crate::output::cycle::{summary_json, write_cycle_csv, write_snapshots, write_summary_json};
use crate::plot::cycle::write_plots;

/// Arguments of `pfric cycle`.
#[derive(clap::Args, Debug)]
pub struct CycleArgs {
    /// Engine case file (TOML); keys in docs/case-reference.md.
    pub case: PathBuf,
    /// Output folder (default: out/<case name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Override a case key: `--set oil.grade=SAE-20` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Crank angles (deg) at which to keep the film fields, comma separated.
    #[arg(long, value_name = "CA,CA,...", value_delimiter = ',')]
    pub snapshots: Vec<f64>,
    /// Picture formats, comma separated (svg, png; empty: none).
    #[arg(long, value_name = "FMT,...", value_delimiter = ',', default_value = "svg,png")]
    pub formats: Vec<String>,
    /// Also write the films for ParaView: skirt.pvd and vtk/skirt_<ca>deg.vtu
    /// at every output crank angle, or at --snapshots when given.
    #[arg(long)]
    pub vtk: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Parses `key=value` overrides.
pub fn parse_sets(sets: &[String]) -> Result<Vec<(String, String)>> {
    sets.iter()
        .map(|s| {
            let (k, v) =
                s.split_once('=').with_context(|| format!("--set {s}: expected KEY=VALUE, e.g. oil.grade=SAE-20"))?;
            Ok((k.trim().to_string(), v.trim().to_string()))
        })
        .collect()
}

struct Progress {
    bar: Option<ProgressBar>,
    max_cycles: usize,
}

impl CycleObserver for Progress {
    fn progress(&mut self, cycle: usize, ca_deg: f64) {
        if let Some(b) = &self.bar {
            b.set_position(((cycle - 1) as f64 * 720.0 + ca_deg) as u64);
            b.set_message(format!("cycle {cycle}/{}, {ca_deg:.0} deg", self.max_cycles));
        }
    }
    fn cycle_done(&mut self, cycle: usize, change: f64) {
        if let Some(b) = &self.bar {
            if change.is_finite() {
                b.println(format!("cycle {cycle}: e_t, e_b changed by {:.3} um", change * 1e6));
            } else {
                b.println(format!("cycle {cycle}: done"));
            }
        }
    }
}

/// A run of a case file, with the finer-grid retry of `solver.refine_on_failure`
/// ([`run_refining`]).
pub struct Attempt {
    /// The case file's values, as read (once).
    pub values: keys::Values,
    /// Its case; after a retry, the engine is the finer grid's.
    pub case: crate::case::engine::CycleCase,
    /// The outcome.
    pub result: std::result::Result<CycleResult, CycleError>,
    /// After a retry: the first grid and its failure.
    pub first_attempt: Option<FirstAttempt>,
    /// The film grid `result` belongs to (dynamics' `CycleRun::film_nodes`).
    film_nodes: [usize; 2],
}

impl Attempt {
    /// The film grid of the run that produced `result`: axial,
    /// circumferential nodes (after a retry whose finer engine could not be
    /// built, the finer grid, not the engine's).
    pub fn film_grid(&self) -> [usize; 2] {
        self.film_nodes
    }

    /// summary.json's `first_attempt` after a retry: the first grid's
    /// `film_axial_nodes`, `film_circumferential_nodes` and its `error`.
    pub fn first_attempt_json(&self) -> Option<serde_json::Value> {
        let first = self.first_attempt.as_ref()?;
        Some(serde_json::json!({
            "film_axial_nodes": first.film_nodes[0],
            "film_circumferential_nodes": first.film_nodes[1],
            "error": error_chain(&first.error),
        }))
    }

    /// The same in one line, for a sweep.csv cell: `20 x 10: <error>`.
    pub fn first_attempt_text(&self) -> Option<String> {
        let first = self.first_attempt.as_ref()?;
        Some(format!("{} x {}: {}", first.film_nodes[0], first.film_nodes[1], error_chain(&first.error)))
    }
}

/// Runs a built case (`values` read, `case` built from them), retrying a
/// deformation-coupling failure on a finer film grid when
/// `solver.refine_on_failure` is on (dynamics' [`run_refining`]).
pub fn run_case(
    values: keys::Values,
    case: crate::case::engine::CycleCase,
    observer: &mut dyn CycleObserver,
) -> Attempt {
    let crate::case::engine::CycleCase { engine, options, name } = case;
    let run = run_refining(engine, &options, observer);
    let case = crate::case::engine::CycleCase { engine: run.engine, options, name };
    Attempt { values, case, result: run.result, first_attempt: run.first_attempt, film_nodes: run.film_nodes }
}

/// summary.json's keys about the run rather than the cycle: `case`,
/// `case_file`, `wall_s`, `inputs` (the keys given) and, after a retry,
/// `first_attempt` (the caller adds `status`).
pub fn summary_extra(attempt: &Attempt, wall_s: f64) -> serde_json::Map<String, serde_json::Value> {
    let values = &attempt.values;
    let mut extra = serde_json::Map::new();
    extra.insert("case".into(), attempt.case.name.clone().into());
    extra.insert("case_file".into(), values.file.display().to_string().into());
    extra.insert("wall_s".into(), wall_s.into());
    // After a retry the inputs show the grid that ran.
    let mut given = values.given().clone();
    if attempt.first_attempt.is_some() {
        let [axial, circumferential] = attempt.film_grid();
        given.insert("film.axial_nodes", toml::Value::Integer(axial as i64));
        given.insert("film.circumferential_nodes", toml::Value::Integer(circumferential as i64));
    }
    let given: serde_json::Map<String, serde_json::Value> = given
        .iter()
        .map(|(k, v)| (k.to_string(), serde_json::to_value(v).unwrap_or(serde_json::Value::Null)))
        .collect();
    extra.insert("inputs".into(), given.into());
    if let Some(first) = attempt.first_attempt_json() {
        extra.insert("first_attempt".into(), first);
    }
    extra
}

/// Runs `pfric cycle`.
pub fn run_cycle(args: &CycleArgs, out: &mut dyn Write) -> Result<()> {
    let sets = parse_sets(&args.set)?;
    // Everything the command line asks for is checked before the run.
    let formats = crate::plot::picture_formats(&args.formats)?;
    let formats: Vec<&str> = formats.iter().map(String::as_str).collect();
    let values = keys::read(KEYS, &args.case, &sets)?;
    let mut case = build(&values)?;
    let (snapshots, snapshot_notes) = snapshot_angles(&args.snapshots, case.options.output_step_deg)?;
    case.options.snapshots_deg = snapshots;
    // ParaView's frames without --snapshots: the fields at every output row
    // (only the frames are written; the snapshot CSVs and maps stay as asked).
    let every_row = args.vtk && args.snapshots.is_empty();
    if every_row {
        let step = case.options.output_step_deg;
        case.options.snapshots_deg = (0..=(720.0 / step).round() as usize).map(|k| k as f64 * step).collect();
    }
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(&case.name));
    // Written beside `dir` and renamed into place when complete: `dir` keeps
    // the previous run's outputs until then (refused now, before the run,
    // if it holds files pfric did not write).
    let staged = Staged::begin(&dir, &pid_tag())?;
    let stage = staged.path().to_path_buf();
    // A write error names the file in the working folder; say whose it is.
    let unwritten = || {
        format!("cannot write the outputs of {} (it keeps what it held before; this run's are removed)", dir.display())
    };
    let bar = (!args.quiet).then(|| {
        let b = ProgressBar::new((case.options.max_cycles * 720) as u64);
        b.set_style(
            ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} {msg} (ETA {eta})")
                .expect("static template")
                .progress_chars("=> "),
        );
        b
    });
    let mut progress = Progress { bar, max_cycles: case.options.max_cycles };
    let t0 = Instant::now();
    let attempt = run_case(values, case, &mut progress);
    let wall = t0.elapsed().as_secs_f64();
    if let Some(b) = &progress.bar {
        b.finish_and_clear();
    }
    let mut extra = summary_extra(&attempt, wall);
    let grid = attempt.film_grid();
    let Attempt { values, case, result, first_attempt, .. } = attempt;
    let mut result = match result {
        Ok(r) => r,
        Err(e) => {
            // Keep what was computed: the failing cycle's rows so far go to
            // cycle.csv, and summary.json records the failure.
            let mut failed = serde_json::Map::new();
            failed.insert("status".into(), "failed".into());
            // The whole chain, down to the film or coupling that failed.
            failed.insert("error".into(), error_chain(&e).into());
            let kept_rows = e.partial_rows().is_some_and(|(_, rows)| !rows.is_empty());
            if let Some((cycle, partial_rows)) = e.partial_rows() {
                if kept_rows {
                    let partial =
                        pfric_dynamics::cycle::CycleResult { rows: partial_rows.to_vec(), ..Default::default() };
                    write_cycle_csv(&stage.join("cycle.csv"), &partial).with_context(unwritten)?;
                    failed.insert("incomplete_rows".into(), partial_rows.len().into());
                    failed.insert("incomplete_cycle".into(), cycle.into());
                }
            }
            // The work up to the failure, to tell a slow failure from a fast one.
            if let Some(c) = e.counters() {
                for (key, n) in crate::output::cycle::counter_fields(c) {
                    failed.insert(key.into(), n.into());
                }
            }
            failed.extend(extra);
            let path = stage.join("summary.json");
            let text = serde_json::to_string_pretty(&serde_json::Value::Object(failed))? + "\n";
            pfric_sweep::write_file(&path, text.as_bytes())
                .with_context(|| format!("writing {}", path.display()))
                .with_context(unwritten)?;
            staged.commit()?;
            let retry = match &first_attempt {
                Some(FirstAttempt { film_nodes: first, .. }) => {
                    format!(
                        " on the {} x {} film grid, after its coupling had failed on {} x {} (summary.json: \
                         first_attempt)",
                        grid[0], grid[1], first[0], first[1]
                    )
                }
                None => String::new(),
            };
            let advice = e.advice().map(|a| format!("; {a}")).unwrap_or_default();
            // No row at all (the run stopped at its start: its setup, or its
            // first evaluation at 0 deg), and so no cycle.csv: say so.
            let what = if kept_rows { "cycle.csv keeps the rows computed so far" } else { "no row was computed" };
            return Err(anyhow::Error::new(e).context(format!(
                "{}: the cycle failed{retry} (summary.json in {} records it, {what}){advice}",
                values.file.display(),
                dir.display()
            )));
        }
    };
    extra.insert("status".into(), if result.summary.periodic { "ok" } else { "not-periodic" }.into());
    // The ParaView frames first: with frames at every row, the fields of
    // the rows are kept for them only, not as snapshot files.
    let frames = if args.vtk {
        let (pvd, n) = crate::plot::vtk::write_vtk(&stage, case.engine.case(), &result.rows, &result.snapshots)
            .with_context(unwritten)?;
        if every_row {
            result.snapshots.clear();
        }
        Some((dir.join(pvd.file_name().expect("a file")), n))
    } else {
        None
    };
    write_cycle_csv(&stage.join("cycle.csv"), &result).with_context(unwritten)?;
    let snaps = write_snapshots(&stage, &result).with_context(unwritten)?;
    let pictures =
        if formats.is_empty() { Vec::new() } else { write_plots(&stage, &result, &formats).with_context(unwritten)? };
    // summary.json last: the record that the run finished.
    write_summary_json(&stage.join("summary.json"), &result, extra.clone()).with_context(unwritten)?;
    staged.commit()?;
    let s = summary_json(&result, extra);
    let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
    writeln!(out, "pfric cycle {}  ->  {}", values.file.display(), dir.display())?;
    if let Some(FirstAttempt { film_nodes: first, .. }) = &first_attempt {
        writeln!(
            out,
            "  the deformation coupling failed on the {} x {} film grid (summary.json: first_attempt); re-ran on {} x {}",
            first[0], first[1], grid[0], grid[1]
        )?;
    }
    writeln!(
        out,
        "  friction work   {:9.3} J per cycle (hydrodynamic {:.3}, contact {:.3}; thrust {:.3}, anti-thrust {:.3})",
        f("friction_work_j"),
        f("friction_work_hydro_j"),
        f("friction_work_contact_j"),
        f("friction_work_thrust_j"),
        f("friction_work_antithrust_j")
    )?;
    writeln!(
        out,
        "  FMEP            {:9.3} kPa   mean friction power {:.1} W",
        f("fmep_kpa"),
        f("mean_friction_power_w")
    )?;
    writeln!(
        out,
        "  minimum gap     {:9.3} um at {:.0} deg   peak contact pressure {:.2} MPa",
        f("min_gap_um"),
        f("min_gap_ca_deg"),
        f("peak_contact_pressure_mpa")
    )?;
    writeln!(
        out,
        "  peak film pressure {:6.2} MPa at {:.0} deg",
        f("peak_film_pressure_mpa"),
        f("peak_film_pressure_ca_deg")
    )?;
    writeln!(
        out,
        "  IMEP            {:9.1} kPa   slap energy {:.4} J   max dh/h per step {:.3}",
        f("imep_kpa"),
        f("slap_energy_j"),
        f("max_dh_over_h")
    )?;
    writeln!(
        out,
        "  impacts on the liner  {} thrust, {} anti-thrust (last cycle)",
        result.summary.impacts[0], result.summary.impacts[1]
    )?;
    writeln!(
        out,
        "  {} after {} cycles; {} film solves, {} factorisations, {} BDF steps, {:.2} s",
        if result.summary.periodic { "periodic" } else { "NOT periodic" },
        result.summary.cycles_to_periodic,
        result.counters.reynolds_solves,
        result.counters.factorizations,
        result.counters.bdf_steps,
        wall
    )?;
    let balances = &result.summary.balances;
    writeln!(
        out,
        "  balances (thrust, anti-thrust): oil {:.1e}, {:.1e}; energy {:.1e}, {:.1e}",
        balances[0].mass_balance, balances[1].mass_balance, balances[0].energy_balance, balances[1].energy_balance
    )?;
    for warning in balance_warnings(&result) {
        eprintln!("warning: {}: {warning}", values.file.display());
    }
    for note in &snapshot_notes {
        writeln!(out, "  {note}")?;
    }
    let mut angles: Vec<f64> = result.snapshots.iter().map(|s| s.ca_deg).collect();
    angles.dedup();
    let at = if angles.is_empty() {
        String::new()
    } else {
        format!(" (at {} deg)", angles.iter().map(|a| format!("{a}")).collect::<Vec<_>>().join(", "))
    };
    writeln!(out, "  wrote cycle.csv, summary.json, {} snapshot files{at}, {} pictures", snaps.len(), pictures.len())?;
    if let Some((pvd, n)) = frames {
        writeln!(out, "  wrote {} with {n} frame{} for ParaView", pvd.display(), if n == 1 { "" } else { "s" })?;
    }
    Ok(())
}

/// The output angles of `--snapshots`: each requested crank angle on the
/// output grid (multiples of `step`), taken at the nearest output angle when
/// off it, with a note saying so. An angle outside 0..720, or halfway
/// between two output angles (which to take would be a guess), is refused.
pub fn snapshot_angles(requested: &[f64], step: f64) -> Result<(Vec<f64>, Vec<String>)> {
    let mut angles: Vec<f64> = Vec::new();
    let mut notes = Vec::new();
    for &s in requested {
        if !(s.is_finite() && (0.0..=720.0).contains(&s)) {
            anyhow::bail!("--snapshots {s}: crank angles must lie within 0..720 deg");
        }
        let k = s / step;
        let (lo, hi) = (k.floor(), k.ceil());
        let near = k.round();
        // Off the grid by less than rounding of the angle's decimal text.
        let on_grid = (k - near).abs() <= 1e-9 * k.abs().max(1.0);
        if !on_grid && ((k - lo) - (hi - k)).abs() <= 1e-9 * k.abs().max(1.0) {
            anyhow::bail!(
                "--snapshots {s}: halfway between the output angles {} and {} deg (solver.output_step_deg = {step}); \
                 give one of them, or a finer solver.output_step_deg",
                lo * step,
                hi * step
            );
        }
        let ca = near * step;
        if !on_grid {
            notes.push(format!(
                "--snapshots {s}: no output row at that angle (solver.output_step_deg = {step}); the snapshot is \
                 the nearest output angle's, {ca} deg"
            ));
        }
        if !angles.iter().any(|a| (a - ca).abs() < 0.5 * step) {
            angles.push(ca);
        }
    }
    Ok((angles, notes))
}

/// Relative imbalance above which a run's film balances are worth a warning.
pub const BALANCE_WARNING: f64 = 1e-3;

/// The film balances of a run that miss by more than [`BALANCE_WARNING`],
/// as sentences saying what to try.
pub fn balance_warnings(result: &CycleResult) -> Vec<String> {
    let mut warnings = Vec::new();
    for (side, b) in ["thrust", "anti-thrust"].iter().zip(&result.summary.balances) {
        if b.mass_balance.abs() > BALANCE_WARNING {
            warnings.push(format!(
                "the {side} film's oil count misses by {:.1e} of the oil through it over the cycle (limit {:.0e}); \
                 a smaller solver.max_step_deg or solver.rtol resolves the film's transients better",
                b.mass_balance, BALANCE_WARNING
            ));
        }
        if b.energy_balance.abs() > BALANCE_WARNING {
            warnings.push(format!(
                "the {side} film's friction and squeeze work miss its viscous dissipation by {:.1e} (limit {:.0e}); \
                 the film grid does not resolve the film: try more film.axial_nodes and film.circumferential_nodes",
                b.energy_balance, BALANCE_WARNING
            ));
        }
    }
    warnings
}

/// An error and its causes, each once, joined by `: ` (as summary.json and
/// sweep.csv record a failure).
pub fn error_chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(cause) = source {
        let t = cause.to_string();
        if !text.ends_with(&t) {
            text.push_str(": ");
            text.push_str(&t);
        }
        source = cause.source();
    }
    text
}

/// `pfric case-reference`: prints docs/case-reference.md.
pub fn print_reference(out: &mut dyn Write) -> Result<()> {
    write!(out, "{}", crate::case::engine::reference())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    /// docs/case-reference.md is exactly what the registry generates.
    #[test]
    fn case_reference_is_up_to_date() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/case-reference.md");
        let on_disk = std::fs::read_to_string(path).expect("docs/case-reference.md exists");
        assert!(
            on_disk == crate::case::engine::reference(),
            "docs/case-reference.md is stale: regenerate it with `pfric case-reference > docs/case-reference.md`"
        );
    }

    /// Every key has a unit, a meaning and a section; paths are unique.
    #[test]
    fn registry_is_well_formed() {
        let mut seen = std::collections::HashSet::new();
        for k in crate::case::engine::KEYS {
            assert!(seen.insert(k.path), "duplicate key {}", k.path);
            assert!(k.path.contains('.') && !k.doc.is_empty() && !k.unit.is_empty(), "{}", k.path);
        }
    }
}
