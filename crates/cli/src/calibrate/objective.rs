//! The objective: each target's residuals (misfit over one standard
//! deviation) from the runs of one point, and their sum of squares.

use anyhow::{bail, Result};
use serde_json::Value as Json;

use super::fit_file::{Fit, Target, TargetKind, CONTACT_SHARE};
use super::store::{RunKey, RunResult};

/// The runs a point needs, target by target (a relation needs two).
pub fn runs_of(fit: &Fit, values: &[f64]) -> Vec<Vec<RunKey>> {
    let run = |own: &[(String, String)]| {
        let mut sets = fit.set.clone();
        sets.extend(own.iter().cloned());
        sets.extend(fit.parameters.iter().zip(values).map(|(p, x)| (p.key.clone(), format!("{x}"))));
        RunKey::new(&sets)
    };
    fit.targets
        .iter()
        .map(|t| match &t.kind {
            TargetKind::Summary { set, .. } | TargetKind::Trace { set, .. } => vec![run(set)],
            TargetKind::Relation { above, below, .. } => vec![run(above), run(below)],
        })
        .collect()
}

/// A figure of a run: summary.json's, or the derived contact share.
pub fn figure(r: &RunResult, name: &str) -> Result<f64> {
    let num = |k: &str| match &r.summary[k] {
        Json::Number(n) => n.as_f64().filter(|x| x.is_finite()),
        _ => None,
    };
    let x = if name == CONTACT_SHARE {
        match (num("friction_work_contact_j"), num("friction_work_j")) {
            (Some(c), Some(t)) if t != 0.0 => Some(c / t),
            _ => None,
        }
    } else {
        num(name)
    };
    match x {
        Some(x) => Ok(x),
        None => bail!("the run's summary.json has no finite `{name}`"),
    }
}

/// A run's trace of `quantity` over the cycle, from its cycle.csv.
pub fn trace(r: &RunResult, quantity: &str) -> Result<Vec<(f64, f64)>> {
    let col = |name: &str| r.header.iter().position(|h| h == name);
    let Some(ca) = col("ca_deg") else { bail!("the run's cycle.csv has no ca_deg column") };
    let sides = ["thrust_", "antithrust_"];
    let cols = |names: &[&str]| -> Result<Vec<usize>> {
        let mut out = Vec::new();
        for s in sides {
            for n in names {
                match col(&format!("{s}{n}")) {
                    Some(c) => out.push(c),
                    None => bail!("the run's cycle.csv has no {s}{n} column"),
                }
            }
        }
        Ok(out)
    };
    let (columns, min) = match quantity {
        "friction_force_n" => (cols(&["hydro_friction_n", "contact_friction_n"])?, false),
        "friction_power_w" => (cols(&["friction_power_w"])?, false),
        "min_gap_um" => (cols(&["min_gap_um"])?, true),
        other => bail!("unknown trace quantity {other}"),
    };
    Ok(r.rows
        .iter()
        .map(|row| {
            let vals = columns.iter().map(|&c| row[c]);
            let v = if min { vals.fold(f64::INFINITY, f64::min) } else { vals.sum() };
            (row[ca], v)
        })
        .collect())
}

/// Linear interpolation of a trace at `ca` (degrees, wrapped into the
/// 720-degree cycle; the trace's last row meets its first one cycle on).
pub fn interpolate(model: &[(f64, f64)], ca: f64) -> f64 {
    let n = model.len();
    if n == 1 {
        return model[0].1;
    }
    let (first, last) = (model[0], model[n - 1]);
    let x = ca.rem_euclid(720.0);
    let i = model.partition_point(|p| p.0 <= x);
    let (a, b) = if i == 0 {
        ((last.0 - 720.0, last.1), first)
    } else if i == n {
        (last, (first.0 + 720.0, first.1))
    } else {
        (model[i - 1], model[i])
    };
    if b.0 == a.0 {
        return a.1;
    }
    a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
}

/// One target's residuals from its runs' results.
pub fn residuals(t: &Target, results: &[&RunResult]) -> Result<Vec<f64>> {
    Ok(match &t.kind {
        TargetKind::Summary { figure: f, value, .. } => vec![(figure(results[0], f)? - value) / t.sigma],
        TargetKind::Trace { quantity, points, .. } => {
            let model = trace(results[0], quantity)?;
            if model.is_empty() {
                bail!("the run's cycle.csv has no rows");
            }
            points.iter().map(|(ca, m)| (interpolate(&model, *ca) - m) / t.sigma).collect()
        }
        TargetKind::Relation { figure: f, at_least_pct, .. } => {
            let (a, b) = (figure(results[0], f)?, figure(results[1], f)?);
            if b == 0.0 {
                bail!("run `below`'s {f} is 0: a percent above it is undefined");
            }
            let pct = (a - b) / b.abs() * 100.0;
            vec![(at_least_pct - pct).max(0.0) / t.sigma]
        }
    })
}

/// Every target's residuals of a point, or why there are none (a failed run).
pub fn point_residuals(
    fit: &Fit,
    runs: &[Vec<RunKey>],
    outcome: &dyn Fn(&RunKey) -> Option<std::result::Result<RunResult, String>>,
) -> std::result::Result<Vec<Vec<f64>>, String> {
    let mut out = Vec::new();
    for (t, keys) in fit.targets.iter().zip(runs) {
        let mut results = Vec::new();
        for k in keys {
            match outcome(k) {
                Some(Ok(r)) => results.push(r),
                Some(Err(e)) => return Err(format!("{}: the run failed: {e}", t.name)),
                None => return Err(format!("{}: the run is missing", t.name)),
            }
        }
        let refs: Vec<&RunResult> = results.iter().collect();
        out.push(residuals(t, &refs).map_err(|e| format!("{}: {e:#}", t.name))?);
    }
    Ok(out)
}

/// Sum of squares.
pub fn objective(residuals: &[Vec<f64>]) -> f64 {
    residuals.iter().flatten().map(|r| r * r).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(work: f64, contact: f64) -> RunResult {
        let header = ["ca_deg", "thrust_hydro_friction_n", "thrust_contact_friction_n", "thrust_friction_power_w"]
            .iter()
            .chain(&["thrust_min_gap_um", "antithrust_hydro_friction_n", "antithrust_contact_friction_n"])
            .chain(&["antithrust_friction_power_w", "antithrust_min_gap_um"])
            .map(|s| s.to_string())
            .collect();
        RunResult {
            summary: serde_json::json!({"friction_work_j": work, "friction_work_contact_j": contact}),
            header,
            rows: vec![
                vec![0.0, 1.0, 2.0, 10.0, 5.0, 3.0, 4.0, 20.0, 7.0],
                vec![360.0, 2.0, 0.0, 1.0, 9.0, 0.0, 0.0, 1.0, 8.0],
            ],
        }
    }

    fn target(kind: TargetKind, sigma: f64) -> Target {
        Target { name: "t".into(), kind, sigma, from_uncertainty: true }
    }

    /// A relation is met (residual 0) when run `above` exceeds run `below`
    /// by the percent asked; short of it, the shortfall over sigma.
    #[test]
    fn relation_residual_is_the_shortfall() {
        let rel = |pct| TargetKind::Relation {
            figure: "friction_work_j".into(),
            at_least_pct: pct,
            above: vec![],
            below: vec![],
        };
        let (a, b) = (run(11.0, 0.0), run(10.0, 0.0));
        // 11 is 10 % above 10.
        assert_eq!(residuals(&target(rel(5.0), 1.0), &[&a, &b]).unwrap(), vec![0.0]);
        let r = residuals(&target(rel(25.0), 5.0), &[&a, &b]).unwrap();
        assert!((r[0] - 3.0).abs() < 1e-12, "{r:?}");
        // The contact share is contact over total work.
        assert_eq!(figure(&run(8.0, 2.0), CONTACT_SHARE).unwrap(), 0.25);
        let s = TargetKind::Summary { figure: CONTACT_SHARE.into(), value: 0.5, set: vec![] };
        assert_eq!(residuals(&target(s, 0.125), &[&run(8.0, 2.0)]).unwrap(), vec![-2.0]);
    }

    /// Trace quantities sum both sides' friction (or take the smaller gap).
    #[test]
    fn trace_quantities_from_cycle_csv() {
        let r = run(1.0, 0.0);
        assert_eq!(trace(&r, "friction_force_n").unwrap(), vec![(0.0, 10.0), (360.0, 2.0)]);
        assert_eq!(trace(&r, "friction_power_w").unwrap(), vec![(0.0, 30.0), (360.0, 2.0)]);
        assert_eq!(trace(&r, "min_gap_um").unwrap(), vec![(0.0, 5.0), (360.0, 8.0)]);
        let t = TargetKind::Trace {
            file: "m.csv".into(),
            quantity: "friction_force_n".into(),
            points: vec![(180.0, 5.0)],
            set: vec![],
        };
        // Model at 180 deg: 6 N, halfway between 10 and 2.
        assert_eq!(residuals(&target(t, 0.5), &[&r]).unwrap(), vec![2.0]);
    }

    /// Interpolation is linear between rows and wraps round the cycle.
    #[test]
    fn interpolation_wraps_the_cycle() {
        let m = [(0.0, 0.0), (360.0, 36.0), (719.0, 71.9)];
        assert!((interpolate(&m, 180.0) - 18.0).abs() < 1e-12);
        assert!((interpolate(&m, 720.0) - 0.0).abs() < 1e-12);
        // Between 719 and 720 (= 0): from 71.9 down to 0.
        assert!((interpolate(&m, 719.5) - 35.95).abs() < 1e-9);
    }
}
