//! `pfric film FILE.toml [--json] [--field OUT.csv]`: one steady film solve.
//!
//! The film file is read against its key registry and converted to SI once
//! (`crate::case::film`, docs/film-file.md); this is the solve and its report.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use pfric_reynolds::{FilmSolver, FilmSummary};

pub use crate::case::film::{FilmCase, Journal};

/// Arguments of `pfric film`.
#[derive(clap::Args, Debug)]
pub struct FilmArgs {
    /// Film problem file (TOML).
    pub file: PathBuf,
    /// Print one JSON object with the results on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write the node fields (x_m,y_m,h_m,p_pa,theta) to this CSV file.
    #[arg(long, value_name = "OUT.csv")]
    pub field: Option<PathBuf>,
}

/// The JSON result of `pfric film --json`.
#[derive(Debug, Serialize, Deserialize)]
pub struct FilmReport {
    pub cavitation: String,
    pub nx: usize,
    pub ny: usize,
    pub unknowns: usize,
    pub load_n: f64,
    pub centre_of_pressure_x_m: f64,
    pub centre_of_pressure_y_m: f64,
    pub p_max_pa: f64,
    pub x_p_max_m: f64,
    pub y_p_max_m: f64,
    /// Axial force on the moving surface (its traction), N.
    pub friction_moving_n: f64,
    /// The whole axial force on the stationary surface (wall shear, groove
    /// flanks and slope pressure), N; by momentum balance `-friction_moving_n`.
    pub friction_stationary_n: f64,
    /// The wall shear alone on the stationary surface, N.
    pub wall_shear_stationary_n: f64,
    /// `(friction_stationary_n + friction_moving_n) / |friction_moving_n|`.
    pub momentum_balance: f64,
    /// Power the moving surface puts into the film, W.
    pub friction_power_w: f64,
    /// Power the squeeze puts into the film, W.
    pub squeeze_power_w: f64,
    /// Viscous dissipation of the velocity profile (its Couette part at the
    /// nodes, its pressure-driven part over the scheme's faces), W.
    pub dissipation_w: f64,
    /// `(friction_power_w + squeeze_power_w - dissipation_w) / dissipation_w`.
    pub energy_balance: f64,
    /// Oil entering through the edges, m^3/s.
    pub flow_in_m3_s: f64,
    /// Oil leaving through the edges, m^3/s.
    pub flow_out_m3_s: f64,
    /// `(flow_in - flow_out - storage_rate)` over the largest of the flows,
    /// the storage rate and `U h_min W / 2`.
    pub mass_balance: f64,
    pub flow_out_x_start_m3_s: f64,
    pub flow_out_x_end_m3_s: f64,
    pub flow_out_y_start_m3_s: f64,
    pub flow_out_y_end_m3_s: f64,
    pub storage_rate_m3_s: f64,
    pub wetted_area_m2: f64,
    pub wetted_fraction: f64,
    pub cavitated_fraction: f64,
    pub min_gap_m: f64,
    pub newton_iterations: usize,
    pub factorizations: usize,
    pub symbolic_factorizations: usize,
    pub solve_ms: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub journal: Option<JournalReport>,
}

/// Journal-bearing figures, for `gap.kind = "journal"`.
#[derive(Debug, Serialize, Deserialize)]
pub struct JournalReport {
    /// Eccentricity ratio e / c of the case.
    pub eccentricity_ratio: f64,
    /// Magnitude of the load the film carries, N.
    pub load_n: f64,
    /// Angle between the load line and the line of centres, degrees.
    pub attitude_deg: f64,
    /// Sommerfeld number (mu N / P)(R / c)^2, N in rev/s, P = W / (L D).
    pub sommerfeld: f64,
}

fn journal_report(solver: &FilmSolver, case: &FilmCase, j: Journal) -> JournalReport {
    // x = R phi with phi from the largest gap in the direction of sliding;
    // the line of centres points to phi = pi (smallest gap).
    let along = -solver.integrate_pressure(|x, _| (x / j.radius).cos());
    let across = solver.integrate_pressure(|x, _| (x / j.radius).sin()).abs();
    let load = along.hypot(across);
    let rev_per_s = case.speed.abs() / (2.0 * std::f64::consts::PI * j.radius);
    let unit_load = load / (case.grid.width * 2.0 * j.radius);
    JournalReport {
        eccentricity_ratio: j.eccentricity_ratio,
        load_n: load,
        attitude_deg: across.atan2(along).to_degrees(),
        sommerfeld: case.viscosity * rev_per_s / unit_load * (j.radius / j.clearance).powi(2),
    }
}

/// `imbalance / scale`, 0 when both vanish (a film with nothing to balance).
fn relative(imbalance: f64, scale: f64) -> f64 {
    if scale > 0.0 {
        imbalance / scale
    } else if imbalance == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// Solves a film case and builds its report (shared with the tests).
pub fn solve_case(case: &FilmCase) -> Result<(FilmSolver, FilmReport)> {
    let mut solver = FilmSolver::new(case.grid, case.options)?;
    let t0 = Instant::now();
    let s: FilmSummary = solver.solve_instant(&case.problem())?;
    let solve_ms = t0.elapsed().as_secs_f64() * 1e3;
    let report = FilmReport {
        cavitation: case.options.cavitation.name().to_string(),
        nx: case.grid.nx,
        ny: case.grid.ny,
        unknowns: solver.unknowns(),
        load_n: s.load,
        centre_of_pressure_x_m: s.centre_x,
        centre_of_pressure_y_m: s.centre_y,
        p_max_pa: s.p_max,
        x_p_max_m: s.x_p_max,
        y_p_max_m: s.y_p_max,
        friction_moving_n: s.friction_moving,
        friction_stationary_n: s.friction_stationary,
        wall_shear_stationary_n: s.wall_shear_stationary,
        momentum_balance: relative(s.friction_stationary + s.friction_moving, s.friction_moving.abs()),
        friction_power_w: s.friction_power,
        squeeze_power_w: s.squeeze_power,
        dissipation_w: s.dissipation,
        energy_balance: relative(s.friction_power + s.squeeze_power - s.dissipation, s.dissipation),
        flow_in_m3_s: s.flows.total_in,
        flow_out_m3_s: s.flows.total_out,
        mass_balance: relative(
            s.flows.total_in - s.flows.total_out - s.storage_rate,
            // Round-off of an empty film is measured against what the
            // sliding could carry through it.
            s.flows
                .total_in
                .max(s.flows.total_out)
                .max(s.storage_rate.abs())
                .max(0.5 * case.speed.abs() * s.min_gap.max(0.0) * case.grid.width),
        ),
        flow_out_x_start_m3_s: s.flows.x_start,
        flow_out_x_end_m3_s: s.flows.x_end,
        flow_out_y_start_m3_s: s.flows.y_start,
        flow_out_y_end_m3_s: s.flows.y_end,
        storage_rate_m3_s: s.storage_rate,
        wetted_area_m2: s.wetted_area,
        wetted_fraction: s.wetted_fraction,
        cavitated_fraction: s.cavitated_fraction,
        min_gap_m: s.min_gap,
        newton_iterations: s.stats.newton_iterations,
        factorizations: s.stats.numeric_factorizations,
        symbolic_factorizations: s.stats.symbolic_factorizations,
        solve_ms,
        journal: case.journal.map(|j| journal_report(&solver, case, j)),
    };
    Ok((solver, report))
}

/// Runs `pfric film`.
pub fn run(args: &FilmArgs, out: &mut dyn Write) -> Result<()> {
    let case = FilmCase::from_file(&args.file)?;
    let (solver, report) = solve_case(&case).with_context(|| format!("solving {}", args.file.display()))?;
    if let Some(path) = &args.field {
        write_field(path, &solver).with_context(|| format!("writing {}", path.display()))?;
    }
    if args.json {
        serde_json::to_writer(&mut *out, &report)?;
        writeln!(out)?;
    } else {
        print_summary(out, &args.file, &report)?;
    }
    Ok(())
}

fn write_field(path: &Path, solver: &FilmSolver) -> Result<()> {
    let g = solver.grid();
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(["x_m", "y_m", "h_m", "p_pa", "theta"])?;
    let (p, th, h) = (solver.pressure(), solver.film_fraction(), solver.gap());
    for j in 0..g.ny {
        for i in 0..g.nx {
            let k = g.index(i, j);
            w.write_record(&[
                format!("{:e}", g.x(i)),
                format!("{:e}", g.y(j)),
                format!("{:e}", h[k]),
                format!("{:e}", p[k]),
                format!("{}", th[k]),
            ])?;
        }
    }
    w.flush()?;
    Ok(())
}

fn print_summary(out: &mut dyn Write, file: &Path, r: &FilmReport) -> Result<()> {
    writeln!(
        out,
        "film {}  ({} x {} nodes, {} unknowns, cavitation {})",
        file.display(),
        r.nx,
        r.ny,
        r.unknowns,
        r.cavitation
    )?;
    writeln!(
        out,
        "  load                 {:>12.4e} N   (centre of pressure x = {:.4} mm)",
        r.load_n,
        r.centre_of_pressure_x_m * 1e3
    )?;
    writeln!(
        out,
        "  peak pressure        {:>12.4e} Pa  at x = {:.4} mm, y = {:.4} mm",
        r.p_max_pa,
        r.x_p_max_m * 1e3,
        r.y_p_max_m * 1e3
    )?;
    writeln!(out, "  friction, moving     {:>12.4e} N", r.friction_moving_n)?;
    writeln!(
        out,
        "  friction, stationary {:>12.4e} N   (wall shear {:.4e} N; momentum balance {:.1e})",
        r.friction_stationary_n, r.wall_shear_stationary_n, r.momentum_balance
    )?;
    writeln!(
        out,
        "  power in, friction   {:>12.4e} W   squeeze {:.4e} W; dissipation {:.4e} W (energy balance {:.1e})",
        r.friction_power_w, r.squeeze_power_w, r.dissipation_w, r.energy_balance
    )?;
    writeln!(out, "  minimum gap          {:>12.4} um", r.min_gap_m * 1e6)?;
    writeln!(
        out,
        "  wetted / cavitated   {:>11.1} % / {:.1} %",
        r.wetted_fraction * 100.0,
        r.cavitated_fraction * 100.0
    )?;
    writeln!(out, "  flow out x=0 / x=L   {:>12.4e} / {:.4e} m^3/s", r.flow_out_x_start_m3_s, r.flow_out_x_end_m3_s)?;
    writeln!(
        out,
        "  flow in / out        {:>12.4e} / {:.4e} m^3/s, storage {:.4e} m^3/s (mass balance {:.1e})",
        r.flow_in_m3_s, r.flow_out_m3_s, r.storage_rate_m3_s, r.mass_balance
    )?;
    if let Some(j) = &r.journal {
        writeln!(
            out,
            "  journal: load {:.4e} N, attitude {:.2} deg, Sommerfeld number {:.4}",
            j.load_n, j.attitude_deg, j.sommerfeld
        )?;
    }
    writeln!(
        out,
        "  solver: {} Newton iterations, {} numeric + {} symbolic factorisations, {:.3} ms",
        r.newton_iterations, r.factorizations, r.symbolic_factorizations, r.solve_ms
    )?;
    Ok(())
}

/// `pfric film-reference`: prints docs/film-file.md.
pub fn print_reference(out: &mut dyn Write) -> Result<()> {
    write!(out, "{}", crate::case::film::reference())?;
    Ok(())
}
