//! `pfric oil`: the lubricant library on the command line.
//!
//! * `pfric oil list [--json]`: every built-in oil, its source table and its
//!   low-shear kinematic viscosity at 40 and 100 C.
//! * `pfric oil NAME [--temp-c T] [--shear-rate G] [--cross-m M] [--json]`:
//!   density, kinematic and dynamic viscosity at T (low shear, and
//!   Cross-thinned at G for multigrades).
//! * `--plot FILE.svg|FILE.png`: viscosity against temperature, and for
//!   multigrades against shear rate at three temperatures.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use pfric_dynamics::lubricant::{Oil, OilLibrary, ViscosityModel};
use serde::Serialize;

use crate::plot::{render, LineChart, Series};

/// Arguments of `pfric oil`.
#[derive(clap::Args, Debug)]
pub struct OilArgs {
    /// Oil name (see `pfric oil list`), or `list`.
    pub name: String,
    /// Oil temperature (deg C), within -40 to 250 C (the viscosity laws' range).
    #[arg(long, default_value_t = 100.0, allow_hyphen_values = true)]
    pub temp_c: f64,
    /// Shear rate (1/s) for the Cross shear thinning of multigrades.
    #[arg(long)]
    pub shear_rate: Option<f64>,
    /// Cross exponent m (Table 3 does not give it; default 1).
    #[arg(long)]
    pub cross_m: Option<f64>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write a viscosity plot; .svg or .png.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

#[derive(Serialize)]
struct ListEntry<'a> {
    name: &'a str,
    source: &'static str,
    rho_kg_m3: f64,
    nu40_cst: f64,
    nu100_cst: f64,
    mu_inf_over_mu0: f64,
}

#[derive(Serialize)]
struct Evaluation<'a> {
    name: &'a str,
    source: &'static str,
    temp_c: f64,
    rho_kg_m3: f64,
    /// Viscosity at the requested shear rate (low shear if none given).
    nu_cst: f64,
    mu_pa_s: f64,
    /// Low-shear values.
    nu0_cst: f64,
    mu0_pa_s: f64,
    shear_rate_1_s: Option<f64>,
    critical_shear_rate_1_s: Option<f64>,
    mu_inf_over_mu0: f64,
    vogel: Option<VogelJson>,
}

#[derive(Serialize)]
struct VogelJson {
    k_cst: f64,
    theta1_c: f64,
    theta2_c: f64,
}

fn viscosity_ratio(oil: &Oil) -> f64 {
    match oil.model() {
        ViscosityModel::Vogel { cross: Some(c), .. } => c.viscosity_ratio(),
        _ => 1.0,
    }
}

/// Runs `pfric oil`.
pub fn run(args: &OilArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let library = OilLibrary::builtin();
    if args.name.eq_ignore_ascii_case("list") {
        return list(&library, args.json, out);
    }
    pfric_dynamics::lubricant::check_temperature_c(args.temp_c)
        .map_err(|e| anyhow::anyhow!("--temp-c {}: {e}", args.temp_c))?;
    let mut oil = library.get(&args.name)?.clone();
    if let Some(m) = args.cross_m {
        oil = oil.with_cross_exponent(m)?;
    }
    if let Some(g) = args.shear_rate {
        if !(g.is_finite() && g >= 0.0) {
            anyhow::bail!("--shear-rate must be a non-negative number of 1/s, got {g}");
        }
    }
    evaluate(&oil, args, out)?;
    if let Some(path) = &args.plot {
        plot(&oil, args, path)?;
        if !args.json {
            writeln!(out, "plot written to {}", path.display())?;
        }
    }
    Ok(())
}

fn list(library: &OilLibrary, json: bool, out: &mut dyn Write) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    for oil in library.oils() {
        rows.push(ListEntry {
            name: oil.name(),
            source: oil.source().label(),
            rho_kg_m3: oil.density_kg_m3(),
            nu40_cst: oil.kinematic_viscosity_cst(40.0)?,
            nu100_cst: oil.kinematic_viscosity_cst(100.0)?,
            mu_inf_over_mu0: viscosity_ratio(oil),
        });
    }
    if json {
        serde_json::to_writer_pretty(&mut *out, &rows)?;
        writeln!(out)?;
        return Ok(());
    }
    writeln!(
        out,
        "{:<8} {:<22} {:>9} {:>10} {:>11} {:>10}",
        "name", "source", "rho", "nu(40 C)", "nu(100 C)", "mu_inf/mu0"
    )?;
    writeln!(out, "{:<8} {:<22} {:>9} {:>10} {:>11} {:>10}", "", "", "kg/m^3", "cSt", "cSt", "")?;
    for r in rows {
        writeln!(
            out,
            "{:<8} {:<22} {:>9.0} {:>10.2} {:>11.2} {:>10.2}",
            r.name, r.source, r.rho_kg_m3, r.nu40_cst, r.nu100_cst, r.mu_inf_over_mu0
        )?;
    }
    Ok(())
}

fn evaluate(oil: &Oil, args: &OilArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let t = args.temp_c;
    let rho = oil.density_kg_m3();
    let nu0 = oil.kinematic_viscosity_cst(t)?;
    let mu0 = oil.dynamic_viscosity(t)?;
    let mu = match args.shear_rate {
        Some(g) => oil.dynamic_viscosity_at_shear(t, g)?,
        None => mu0,
    };
    let nu = mu / rho * 1e6;
    let vogel = match oil.model() {
        ViscosityModel::Vogel { vogel, .. } => {
            Some(VogelJson { k_cst: vogel.k_cst(), theta1_c: vogel.theta1_c(), theta2_c: vogel.theta2_c() })
        }
        ViscosityModel::Constant { .. } => None,
    };
    let e = Evaluation {
        name: oil.name(),
        source: oil.source().label(),
        temp_c: t,
        rho_kg_m3: rho,
        nu_cst: nu,
        mu_pa_s: mu,
        nu0_cst: nu0,
        mu0_pa_s: mu0,
        shear_rate_1_s: args.shear_rate,
        critical_shear_rate_1_s: oil.critical_shear_rate(t),
        mu_inf_over_mu0: viscosity_ratio(oil),
        vogel,
    };
    if args.json {
        serde_json::to_writer_pretty(&mut *out, &e)?;
        writeln!(out)?;
        return Ok(());
    }
    writeln!(out, "oil {} ({})", e.name, e.source)?;
    writeln!(out, "  temperature          {:>12.2} C", t)?;
    writeln!(out, "  density              {:>12.1} kg/m^3", rho)?;
    writeln!(out, "  nu, low shear        {:>12.4} cSt", nu0)?;
    writeln!(out, "  mu, low shear        {:>12.6} Pa s", mu0)?;
    if let Some(beta) = e.critical_shear_rate_1_s {
        writeln!(out, "  critical shear rate  {:>12.4e} 1/s (mu_inf/mu0 = {})", beta, e.mu_inf_over_mu0)?;
    }
    if let Some(g) = args.shear_rate {
        writeln!(out, "  at shear rate        {:>12.4e} 1/s:", g)?;
        writeln!(out, "  nu                   {:>12.4} cSt", nu)?;
        writeln!(out, "  mu                   {:>12.6} Pa s", mu)?;
    }
    Ok(())
}

fn plot(oil: &Oil, args: &OilArgs, path: &std::path::Path) -> anyhow::Result<()> {
    // Temperature axis from 20 C (or just above the Vogel pole) to 160 C.
    let t_lo = match oil.model() {
        ViscosityModel::Vogel { vogel, .. } => 20f64.max(-vogel.theta2_c() + 5.0),
        ViscosityModel::Constant { .. } => 20.0,
    };
    let temps: Vec<f64> = (0..=140).map(|i| t_lo + (160.0 - t_lo) * i as f64 / 140.0).collect();
    let mut low = Vec::with_capacity(temps.len());
    for &t in &temps {
        low.push((t, oil.kinematic_viscosity_cst(t)?));
    }
    let mut series = vec![Series { label: "low shear".to_string(), points: low }];
    if let (Some(g), true) = (args.shear_rate, oil.is_shear_thinning()) {
        let mut pts = Vec::with_capacity(temps.len());
        for &t in &temps {
            pts.push((t, oil.dynamic_viscosity_at_shear(t, g)? / oil.density_kg_m3() * 1e6));
        }
        series.push(Series { label: format!("shear rate {g:.1e} 1/s"), points: pts });
    }
    let mut charts = vec![LineChart {
        title: format!("{}: viscosity against temperature", oil.name()),
        x_label: "oil temperature (C)".into(),
        y_label: "kinematic viscosity (cSt)".into(),
        log_x: false,
        log_y: true,
        series,
    }];
    if oil.is_shear_thinning() {
        let mut series = Vec::new();
        let mut temps_shear = vec![40.0, 100.0, 150.0];
        if !temps_shear.iter().any(|t: &f64| (t - args.temp_c).abs() < 1e-9) {
            temps_shear.push(args.temp_c);
        }
        for t in temps_shear {
            let mut pts = Vec::new();
            for i in 0..=140 {
                let g = 10f64.powf(2.0 + 7.0 * i as f64 / 140.0);
                pts.push((g, oil.dynamic_viscosity_at_shear(t, g)? * 1e3));
            }
            series.push(Series { label: format!("{t} C"), points: pts });
        }
        charts.push(LineChart {
            title: format!("{}: Cross shear thinning", oil.name()),
            x_label: "shear rate (1/s)".into(),
            y_label: "dynamic viscosity (mPa s)".into(),
            log_x: true,
            log_y: true,
            series,
        });
    }
    let width = 640 * charts.len() as u32;
    render(&charts, path, (width, 480)).with_context(|| format!("plotting {}", path.display()))
}
