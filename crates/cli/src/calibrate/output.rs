//! What a calibration leaves: the report on stdout, calibration.json, the
//! calibrated case (the base case with `[set]` and the fitted values, each
//! marked as fitted), and the objective's history as a picture.

use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use serde_json::{json, Value as Json};

use super::fit_file::{Fit, TargetKind};
use super::identify::{analyse, Identifiability};
use super::optimise::{Evaluation, Evaluator};
use crate::case::engine::KEYS;
use crate::case::keys;
use crate::plot::{render, LineChart, Series};

/// The residuals' Jacobian at `best` in the search coordinates, by central
/// differences (one-sided at a bound), all its points in one batch; or why
/// it could not be had (a failed run).
pub fn jacobian(fit: &Fit, ev: &Evaluator, best: &Evaluation) -> Result<std::result::Result<Vec<Vec<f64>>, String>> {
    let h = fit.jacobian_step_pct / 100.0;
    let n = best.u.len();
    let mut points = Vec::new();
    for j in 0..n {
        let (mut lo, mut hi) = (best.u.clone(), best.u.clone());
        hi[j] = (best.u[j] + h).min(1.0);
        lo[j] = (best.u[j] - h).max(0.0);
        points.push(lo);
        points.push(hi);
    }
    let evals = ev.evaluate(&points, false)?;
    let mut columns = Vec::new();
    for j in 0..n {
        let (lo, hi) = (&evals[2 * j], &evals[2 * j + 1]);
        let (rl, rh) = match (&lo.residuals, &hi.residuals) {
            (Ok(a), Ok(b)) => (a.concat(), b.concat()),
            (Err(e), _) | (_, Err(e)) => {
                return Ok(Err(format!("a run of the differences of {} failed: {e}", fit.parameters[j].key)))
            }
        };
        // The step actually taken, after rounding the values to 6 digits.
        let p = &fit.parameters[j];
        let du = p.unit_of(hi.values[j]) - p.unit_of(lo.values[j]);
        columns.push(rh.iter().zip(&rl).map(|(a, b)| (a - b) / du).collect::<Vec<f64>>());
    }
    let m = columns.first().map_or(0, Vec::len);
    Ok(Ok((0..m).map(|i| columns.iter().map(|c| c[i]).collect()).collect()))
}

/// A UTC date-time as `YYYY-MM-DD HH:MM UTC` (days from the epoch to the
/// civil date by Hinnant's algorithm).
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02} UTC", rem / 3600, (rem % 3600) / 60)
}

/// Everything the report is made of.
pub struct Report<'a> {
    /// The fit.
    pub fit: &'a Fit,
    /// Its folder.
    pub dir: &'a Path,
    /// Every point the optimiser evaluated.
    pub history: &'a [Evaluation],
    /// The best.
    pub best: &'a Evaluation,
    /// The Jacobian at the best point, or why there is none.
    pub jacobian: &'a std::result::Result<Vec<Vec<f64>>, String>,
    /// Optimiser iterations.
    pub iterations: u64,
    /// Why it stopped.
    pub termination: &'a str,
    /// Runs run now.
    pub runs_ran: usize,
    /// Runs found in the store.
    pub runs_reused: usize,
    /// Wall time, s.
    pub wall_s: f64,
    /// Jobs.
    pub jobs: usize,
}

fn num(x: f64) -> Json {
    if x.is_finite() {
        json!(x)
    } else {
        Json::Null
    }
}

impl Report<'_> {
    fn identifiability(&self) -> Option<Identifiability> {
        let names: Vec<String> = self.fit.parameters.iter().map(|p| p.key.clone()).collect();
        self.jacobian.as_ref().ok().map(|j| analyse(j, &names))
    }

    /// Prints the report and writes calibration.json, the calibrated case
    /// and the history pictures.
    pub fn write(&self, out: &mut dyn Write) -> Result<()> {
        let fit = self.fit;
        let id = self.identifiability();
        let date = utc_now();
        let target_names: Vec<String> = fit.targets.iter().map(|t| t.name.clone()).collect();
        let mut params = Vec::new();
        let mut lines = Vec::new();
        for (j, p) in fit.parameters.iter().enumerate() {
            let x = self.best.values[j];
            let sd = id.as_ref().and_then(|i| i.sd_u[j]).map(|s| s * p.dx_du(x).abs());
            let reason = id.as_ref().and_then(|i| i.not_identifiable[j].clone());
            let plausible = p
                .plausible
                .as_ref()
                .map(|(lo, hi, src)| json!({"min": lo, "max": hi, "source": src, "inside": (*lo..=*hi).contains(&x)}));
            let at_bound = x <= p.min || x >= p.max;
            params.push(json!({
                "key": p.key, "unit": p.unit, "value": x, "start": p.start, "min": p.min, "max": p.max,
                "scale": if p.scale == super::fit_file::Scale::Log { "log" } else { "linear" },
                "sd": sd.map_or(Json::Null, num), "identifiable": id.as_ref().map(|_| reason.is_none()),
                "not_identifiable_because": reason, "at_bound": at_bound, "plausible": plausible,
            }));
            let pin = match (&id, &reason, sd) {
                (None, _, _) => "identifiability not computed".to_string(),
                (_, Some(why), _) => format!("NOT IDENTIFIABLE: {why}"),
                (_, None, Some(s)) => format!("+- {s:.4} {} (1 sd)", p.unit),
                _ => String::new(),
            };
            let mut line = format!("  {:<28} {x:>12.6} {:<6} {pin}", p.key, p.unit);
            if at_bound {
                line.push_str(" [at a bound of the search]");
            }
            if let Some((lo, hi, _)) = &p.plausible {
                if !(*lo..=*hi).contains(&x) {
                    let _ = write!(line, " [outside the plausible {lo} to {hi}]");
                }
            }
            lines.push(line);
        }
        let residuals = self.best.residuals.as_ref().map_err(Clone::clone);
        let targets: Vec<Json> = fit
            .targets
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let r = residuals.as_ref().ok().map(|r| r[i].clone()).unwrap_or_default();
                let rms = (r.iter().map(|x| x * x).sum::<f64>() / r.len().max(1) as f64).sqrt();
                let kind = match &t.kind {
                    TargetKind::Summary { figure, value, .. } => json!({"kind": "summary", "figure": figure, "value": value}),
                    TargetKind::Trace { file, quantity, points, .. } => json!({
                        "kind": "trace", "file": file.display().to_string(), "quantity": quantity, "points": points.len()}),
                    TargetKind::Relation { figure, at_least_pct, .. } => {
                        json!({"kind": "relation", "figure": figure, "at_least_pct": at_least_pct})
                    }
                };
                json!({"name": t.name, "target": kind, "sigma": t.sigma, "sigma_from": if t.from_uncertainty {"uncertainty"} else {"weight"},
                       "rms_residual_sd": num(rms), "contribution": num(r.iter().map(|x| x * x).sum())})
            })
            .collect();
        let history: Vec<Json> = self
            .history
            .iter()
            .map(|e| json!({"values": e.values, "objective": num(e.objective), "error": e.residuals.as_ref().err()}))
            .collect();
        let ident = match (&id, self.jacobian) {
            (Some(i), _) => json!({
                "hessian_jtj_search_coordinates": i.hessian, "eigenvalues": i.eigenvalues,
                "correlation": i.correlation, "sd_search_coordinates": i.sd_u,
                "jacobian_step_pct": fit.jacobian_step_pct}),
            (None, Err(e)) => json!({"not_computed": e}),
            (None, Ok(_)) => Json::Null,
        };
        let calibration = json!({
            "tool": crate::cmd::sweep::tool(), "date": date, "fit_file": fit.file.display().to_string(),
            "base": fit.base.display().to_string(), "optimiser": fit.optimiser, "iterations": self.iterations,
            "termination": self.termination, "points": self.history.len(), "objective": num(self.best.objective),
            "runs_run": self.runs_ran, "runs_reused": self.runs_reused, "wall_s": self.wall_s, "jobs": self.jobs,
            "parameters": params, "targets": targets, "identifiability": ident, "history": history,
        });
        let text = serde_json::to_string_pretty(&calibration)? + "\n";
        pfric_sweep::write_atomic(&self.dir.join("calibration.json"), text.as_bytes())?;
        let case_path = self.dir.join("calibrated.toml");
        let case = calibrated_case(fit, &self.best.values, self.dir, &target_names, &date)?;
        pfric_sweep::write_atomic(&case_path, case.as_bytes())?;
        // The calibrated case must read as any case does.
        keys::read(KEYS, &case_path, &[]).with_context(|| format!("the calibrated case {}", case_path.display()))?;
        let pictures = self.write_history()?;

        writeln!(out, "pfric calibrate {}  ->  {}", fit.file.display(), self.dir.display())?;
        writeln!(
            out,
            "  {}: {} iterations, {} points ({}), {} runs run, {} re-used, {:.1} s with {} jobs",
            fit.optimiser,
            self.iterations,
            self.history.len(),
            self.termination,
            self.runs_ran,
            self.runs_reused,
            self.wall_s,
            self.jobs
        )?;
        writeln!(
            out,
            "  best objective {:.6e} (sum of squared residuals, in standard deviations)",
            self.best.objective
        )?;
        for l in lines {
            writeln!(out, "{l}")?;
        }
        if let Err(e) = self.jacobian {
            writeln!(out, "  identifiability not computed: {e}")?;
        }
        if fit.targets.iter().any(|t| !t.from_uncertainty) {
            writeln!(out, "  note: targets with a weight count as uncertainty 1/weight; the deviations are as good as the weights")?;
        }
        writeln!(
            out,
            "  wrote calibration.json, calibrated.toml, {}",
            pictures.iter().map(|p| p.as_str()).collect::<Vec<_>>().join(", ")
        )?;
        Ok(())
    }

    fn write_history(&self) -> Result<Vec<String>> {
        let mut all = Vec::new();
        let mut best = Vec::new();
        let mut low = f64::INFINITY;
        for (i, e) in self.history.iter().enumerate() {
            if e.objective.is_finite() {
                all.push(((i + 1) as f64, e.objective));
                low = low.min(e.objective);
                best.push(((i + 1) as f64, low));
            }
        }
        let chart = LineChart {
            title: format!("pfric calibrate {}: objective per point", self.fit.file.display()),
            x_label: "point evaluated".into(),
            y_label: "objective (sum of squared residuals)".into(),
            log_x: false,
            log_y: all.iter().all(|p| p.1 > 0.0),
            series: vec![
                Series { label: "point".into(), points: all },
                Series { label: "best so far".into(), points: best },
            ],
        };
        let mut names = Vec::new();
        for ext in ["svg", "png"] {
            let name = format!("history.{ext}");
            // Drawn beside its place and renamed: a picture is whole or absent.
            let tmp = self.dir.join(format!(".history.partial.{ext}"));
            render(std::slice::from_ref(&chart), &tmp, (900, 560))?;
            std::fs::rename(&tmp, self.dir.join(&name)).with_context(|| format!("cannot write {name}"))?;
            names.push(name);
        }
        Ok(names)
    }
}

/// Sets `path` (dotted) to `v` in a nested table.
fn set_nested(t: &mut toml::Table, path: &str, v: toml::Value) {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts.pop().expect("a dotted key");
    let mut cur = t;
    for p in parts {
        cur = cur
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .expect("case sections are tables");
    }
    cur.insert(last.to_string(), v);
}

/// The calibrated case: the base case with the fitted values
/// (its file paths made absolute, so it runs from the calibration folder),
/// each fitted key marked in a comment above it.
pub fn calibrated_case(fit: &Fit, values: &[f64], dir: &Path, targets: &[String], date: &str) -> Result<String> {
    let base = keys::read(KEYS, &fit.base, &[])?;
    let text = std::fs::read_to_string(&fit.base)?;
    let mut table: toml::Table = toml::from_str(&text)?;
    for spec in KEYS {
        if let (keys::Kind::Path, Some(p)) = (spec.kind, base.path_opt(spec.path)) {
            if base.given().contains_key(spec.path) {
                set_nested(&mut table, spec.path, toml::Value::String(p.display().to_string()));
            }
        }
    }
    for (p, x) in fit.parameters.iter().zip(values) {
        set_nested(&mut table, &p.key, toml::Value::Float(*x));
    }
    // Its own name, so its runs do not write into the base case's out/<name>/.
    set_nested(
        &mut table,
        "case.name",
        toml::Value::String(format!(
            "{}-calibrated",
            base.text_opt("case.name").map_or_else(
                || fit.base.file_stem().map_or("case".into(), |s| s.to_string_lossy().into_owned()),
                String::from
            )
        )),
    );
    let body = toml::to_string(&table)?;
    // The fit's [set] is not written in: it may switch a mode whose keys the
    // base case gives (a rigid skirt under a file with a wall thickness).
    let sets = if fit.set.is_empty() {
        "none".to_string()
    } else {
        fit.set.iter().map(|(k, v)| format!("--set {k}={v}")).collect::<Vec<_>>().join(" ")
    };
    let mut out = format!(
        "# Calibrated case: {} with {} fitted values,\n# by pfric calibrate {} ({}), {date}.\n\
         # Targets: {}.\n# The runs of the fit had, on top of this file: {sets}\n# (run it with the same to reproduce the fit).\n",
        fit.base.display(),
        fit.parameters.len(),
        dir.display(),
        fit.file.display(),
        targets.join("; ")
    );
    let mut section = String::new();
    for line in body.lines() {
        let trimmed = line.trim();
        if trimmed.starts_with('[') {
            section = trimmed.trim_matches(|c| c == '[' || c == ']').to_string();
        } else if let Some((k, _)) = trimmed.split_once(" = ") {
            let full = if section.is_empty() { k.to_string() } else { format!("{section}.{k}") };
            if let Some(p) = fit.parameters.iter().find(|p| p.key == full) {
                let range = p
                    .plausible
                    .as_ref()
                    .map(|(lo, hi, s)| format!("; plausible {lo} to {hi} ({s})"))
                    .unwrap_or_default();
                let _ = writeln!(
                    out,
                    "# FITTED by pfric calibrate {} on {date} (bounds {} to {}{range})",
                    dir.display(),
                    p.min,
                    p.max
                );
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    Ok(out)
}
