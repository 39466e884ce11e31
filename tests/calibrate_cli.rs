//! `pfric calibrate` (issue 14, docs/calibrate.md): known parameters are
//! recovered from synthetic measurements pfric made with them (a friction
//! force, power and minimum-gap trace and a summary figure), a relation
//! between two runs moves a fit to where it holds, a parameter
//! no target depends on is named not identifiable, a killed calibration
//! resumes on its finished runs and follows the same path, and bad FIT.toml
//! inputs are refused naming the file, the key and the accepted range.
//! Every run is issue 13's coarse rigid variant of the shipped case (8 x 4
//! film nodes, rigid skirt, two cycles: about a second each).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::common::sweep_grid::{base_case, ok, pfric, refused, COARSE_RIGID, COARSE_RIGID_SET};
use serde_json::Value;

/// The clearance and oil film the synthetic measurements are made with.
const TRUE_CLEARANCE_UM: f64 = 40.0;
const TRUE_FILM_UM: f64 = 30.0;

/// Runs `pfric cycle` on the coarse rigid case with `sets` into `dir`.
fn truth_run(dir: &Path, sets: &[&str]) -> PathBuf {
    let mut cmd = pfric();
    cmd.arg("cycle").arg(base_case()).args(COARSE_RIGID).args(["--quiet", "--formats", ""]).arg("--out").arg(dir);
    for s in sets {
        cmd.args(["--set", s]);
    }
    ok(&cmd.output().unwrap());
    dir.to_path_buf()
}

/// The friction-force trace (both sides, hydrodynamic plus contact) of a
/// cycle.csv, every 10 degrees, as a measured trace file.
fn write_trace(cycle_csv: &Path, trace: &Path) {
    write_trace_of(cycle_csv, trace, "friction_force_n");
}

/// A measured trace file of `quantity` from a cycle.csv, every 10 degrees,
/// as docs/calibrate.md defines it: the friction force or power summed over
/// both sides, or the smaller of the two sides' minimum gaps.
fn write_trace_of(cycle_csv: &Path, trace: &Path, quantity: &str) {
    let mut rdr = csv::Reader::from_path(cycle_csv).unwrap();
    let h: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let (columns, smaller): (&[&str], bool) = match quantity {
        "friction_force_n" => (&["hydro_friction_n", "contact_friction_n"], false),
        "friction_power_w" => (&["friction_power_w"], false),
        "min_gap_um" => (&["min_gap_um"], true),
        other => panic!("no trace quantity {other}"),
    };
    let cols: Vec<usize> =
        ["thrust_", "antithrust_"].iter().flat_map(|s| columns.iter().map(move |c| col(&format!("{s}{c}")))).collect();
    let mut text = format!("ca_deg,{quantity}\n");
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let ca: f64 = rec[0].parse().unwrap();
        if ca % 10.0 == 0.0 && ca < 720.0 {
            let values = cols.iter().map(|&c| rec[c].parse::<f64>().unwrap());
            let v = if smaller { values.fold(f64::INFINITY, f64::min) } else { values.sum() };
            text.push_str(&format!("{ca},{v}\n"));
        }
    }
    std::fs::write(trace, text).unwrap();
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn calibration(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("calibration.json")).unwrap()).unwrap()
}

fn calibrate(fit: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    pfric()
        .arg("calibrate")
        .arg(fit)
        .arg("--out")
        .arg(out)
        .args(["--jobs", "2", "--quiet"])
        .args(extra)
        .output()
        .unwrap()
}

fn fit_header(base: &Path, fit: &str) -> String {
    format!("[fit]\nbase = {:?}\n{fit}\n{COARSE_RIGID_SET}", base.display().to_string())
}

/// The cold clearance is recovered from a friction-force trace at 1800 rpm
/// and the friction work at 1200 rpm that pfric made at 40 um, starting the
/// fit at 60 um: within three of the standard deviations the fit reports
/// (the data are exact, so the error is the optimiser's convergence, which
/// `fit.tolerance` keeps far below one deviation; three leaves room for the
/// 4-decimal trace file). The calibrated case carries the value, marked.
#[test]
fn recovers_a_known_clearance_from_synthetic_measurements() {
    let tmp = tempfile::tempdir().unwrap();
    let film = format!("oil.film_um={TRUE_FILM_UM}");
    let clearance = format!("skirt.clearance_um={TRUE_CLEARANCE_UM}");
    let fast = truth_run(&tmp.path().join("t1800"), &[&clearance, &film]);
    let slow = truth_run(&tmp.path().join("t1200"), &[&clearance, &film, "engine.speed_rpm=1200"]);
    write_trace(&fast.join("cycle.csv"), &tmp.path().join("trace.csv"));
    let work = summary(&slow)["friction_work_j"].as_f64().unwrap();
    let fit = tmp.path().join("fit.toml");
    std::fs::write(
        &fit,
        format!(
            "{}oil.film_um = {TRUE_FILM_UM}\n\
             [[parameter]]\nkey = \"skirt.clearance_um\"\nmin = 20.0\nmax = 80.0\nstart = 60.0\n\
             plausible_min = 20.0\nplausible_max = 150.0\nsource = \"thesis Section 4.4\"\n\
             [[target]]\nname = \"trace\"\nkind = \"trace\"\nfile = \"trace.csv\"\nuncertainty = 2.0\n\
             [[target]]\nname = \"work at 1200 rpm\"\nkind = \"summary\"\nfigure = \"friction_work_j\"\n\
             value = {work}\nuncertainty = 0.05\nset.engine.speed_rpm = 1200.0\n",
            fit_header(&base_case(), "max_iterations = 20\ntolerance = 1e-4")
        ),
    )
    .unwrap();
    let out = tmp.path().join("cal");
    let text = ok(&calibrate(&fit, &out, &[]));
    assert!(text.contains("skirt.clearance_um"), "{text}");
    let c = calibration(&out);
    let p = &c["parameters"][0];
    let (x, sd) = (p["value"].as_f64().unwrap(), p["sd"].as_f64().unwrap());
    assert_eq!(p["identifiable"], true, "{p}");
    assert!(sd > 0.0 && sd < 5.0, "the targets pin the clearance: sd {sd} um");
    assert!((x - TRUE_CLEARANCE_UM).abs() <= 3.0 * sd, "fitted {x} um, truth {TRUE_CLEARANCE_UM}, sd {sd}: {text}");
    assert_eq!(p["plausible"]["inside"], true);
    assert!(out.join("calibrate-complete.json").is_file() && out.join("history.svg").is_file());
    let case = std::fs::read_to_string(out.join("calibrated.toml")).unwrap();
    let marked = case.lines().position(|l| l.starts_with("# FITTED by pfric calibrate")).expect(&case);
    let value_line = case.lines().nth(marked + 1).unwrap();
    assert!(value_line.starts_with("clearance_um = "), "{case}");
    let written: f64 = value_line.trim_start_matches("clearance_um = ").parse().unwrap();
    assert_eq!(written, x);
    // Every point's runs are in the run store, one folder per distinct input hash.
    let runs = std::fs::read_dir(out.join("runs")).unwrap().count();
    assert_eq!(runs as u64, c["runs_run"].as_u64().unwrap(), "{c}");
}

/// Fits the clearance (20-80 um from `start`, the coarse rigid case at the
/// truth's oil film, Nelder-Mead to 1e-4) to `targets` in `dir`: the
/// printout and calibration.json.
fn fit_clearance(dir: &Path, start: f64, targets: &str) -> (String, Value) {
    let fit = dir.join("fit.toml");
    std::fs::write(
        &fit,
        format!(
            "{}oil.film_um = {TRUE_FILM_UM}\n\
             [[parameter]]\nkey = \"skirt.clearance_um\"\nmin = 20.0\nmax = 80.0\nstart = {start:?}\n{targets}",
            fit_header(&base_case(), "max_iterations = 20\ntolerance = 1e-4")
        ),
    )
    .unwrap();
    let out = dir.join("cal");
    let text = ok(&calibrate(&fit, &out, &[]));
    (text, calibration(&out))
}

/// The clearance is recovered from the other two trace quantities, a
/// friction-power trace and a minimum-gap trace of one cycle that pfric made
/// at 40 um, starting at 60 um: within three reported deviations, as above,
/// and at the best point each trace's misfit is a small part of its
/// uncertainty (the data are exact but for the 4 decimals of cycle.csv), so
/// each was compared with the same quantity of the run (a power read as a
/// force, or the two sides' gaps summed, would leave a misfit of many
/// deviations).
#[test]
fn recovers_a_known_clearance_from_power_and_minimum_gap_traces() {
    let tmp = tempfile::tempdir().unwrap();
    let film = format!("oil.film_um={TRUE_FILM_UM}");
    let clearance = format!("skirt.clearance_um={TRUE_CLEARANCE_UM}");
    let truth = truth_run(&tmp.path().join("truth"), &[&clearance, &film]);
    write_trace_of(&truth.join("cycle.csv"), &tmp.path().join("power.csv"), "friction_power_w");
    write_trace_of(&truth.join("cycle.csv"), &tmp.path().join("gap.csv"), "min_gap_um");
    let (text, c) = fit_clearance(
        tmp.path(),
        60.0,
        "[[target]]\nname = \"power\"\nkind = \"trace\"\nfile = \"power.csv\"\n\
         quantity = \"friction_power_w\"\nuncertainty = 20.0\n\
         [[target]]\nname = \"gap\"\nkind = \"trace\"\nfile = \"gap.csv\"\n\
         quantity = \"min_gap_um\"\nuncertainty = 0.5\n",
    );
    let p = &c["parameters"][0];
    let (x, sd) = (p["value"].as_f64().unwrap(), p["sd"].as_f64().unwrap());
    assert_eq!(p["identifiable"], true, "{p}");
    assert!((x - TRUE_CLEARANCE_UM).abs() <= 3.0 * sd, "fitted {x} um, truth {TRUE_CLEARANCE_UM}, sd {sd}: {text}");
    for t in c["targets"].as_array().unwrap() {
        assert_eq!(t["target"]["kind"], "trace", "{t}");
        let misfit = t["rms_residual_sd"].as_f64().unwrap();
        assert!(misfit < 0.1, "{}: rms misfit {misfit} sd at the best point: {text}", t["name"]);
    }
}

/// A relation between two runs bounds a parameter without pinning it:
/// "the friction work at 1800 rpm exceeds that at 1200 rpm by at least X
/// %", where the excess falls as the clearance opens (the runs below
/// measure it at 20 um and at the start, 50 um, and X is set half-way), is
/// violated at the start and met where the fit ends, which two fresh
/// `pfric cycle` runs at the fitted clearance confirm. Met, its residual is
/// zero over a range of clearances, so the fit names the clearance not
/// identifiable rather than reporting a deviation.
///
/// The start is where the excess falls steeply (38.5 % at 45 um, 32.4 % at
/// 55 um): these coarse, two-cycle runs carry a noise of a few tenths of a
/// percent point from clearance to clearance (the integrator's tolerance,
/// differenced between two runs) and a bump of about 1 point near 57 um,
/// where a fit starting on the flat side (75 um) stalled.
#[test]
fn a_relation_target_moves_the_fit_to_where_it_holds() {
    let tmp = tempfile::tempdir().unwrap();
    let film = format!("oil.film_um={TRUE_FILM_UM}");
    let excess = |clearance: f64, name: &str| {
        let c = format!("skirt.clearance_um={clearance}");
        let fast = summary(&truth_run(&tmp.path().join(format!("{name}-1800")), &[&c, &film]));
        let slow = summary(&truth_run(&tmp.path().join(format!("{name}-1200")), &[&c, &film, "engine.speed_rpm=1200"]));
        let (f, s) = (fast["friction_work_j"].as_f64().unwrap(), slow["friction_work_j"].as_f64().unwrap());
        100.0 * (f - s) / s
    };
    let (tight, start) = (excess(20.0, "tight"), excess(50.0, "start"));
    assert!(
        tight > start + 4.0,
        "the excess must fall with the clearance: {tight:.2} % at 20 um, {start:.2} % at 50 um"
    );
    let at_least = 0.5 * (tight + start);
    let (text, c) = fit_clearance(
        tmp.path(),
        50.0,
        &format!(
            "[[target]]\nname = \"faster rubs more\"\nkind = \"relation\"\nfigure = \"friction_work_j\"\n\
             at_least_pct = {at_least}\nuncertainty = 1.0\n\
             [target.above]\nengine.speed_rpm = 1800.0\n[target.below]\nengine.speed_rpm = 1200.0\n"
        ),
    );
    let p = &c["parameters"][0];
    let x = p["value"].as_f64().unwrap();
    assert!(x < 50.0, "the fit stayed at the start, {x} um: {text}");
    assert_eq!(c["targets"][0]["rms_residual_sd"].as_f64().unwrap(), 0.0, "{text}");
    let confirmed = excess(x, "fitted");
    assert!(confirmed >= at_least, "at the fitted {x} um the excess is {confirmed:.3} %, short of {at_least:.3} %");
    assert_eq!(p["identifiable"], false, "{p}");
    assert!(p["sd"].is_null(), "{p}");
}

/// The fit of [`unidentifiable_fit`]: the clearance against one figure of
/// the truth run, and `oil.cross_m`, the shear thinning of a multigrade oil,
/// which the monograde SAE-40 of the shipped case does not feel: no target
/// depends on it.
fn unidentifiable_fit(dir: &Path) -> PathBuf {
    let t = truth_run(&dir.join("truth"), &[&format!("skirt.clearance_um={TRUE_CLEARANCE_UM}")]);
    let work = summary(&t)["friction_work_j"].as_f64().unwrap();
    let fit = dir.join("fit.toml");
    std::fs::write(
        &fit,
        format!(
            "{}[[parameter]]\nkey = \"skirt.clearance_um\"\nmin = 20.0\nmax = 80.0\nstart = 50.0\n\
             [[parameter]]\nkey = \"oil.cross_m\"\nmin = 0.5\nmax = 2.5\nstart = 1.0\n\
             [[target]]\nkind = \"summary\"\nfigure = \"friction_work_j\"\nvalue = {work}\nweight = 20.0\n",
            fit_header(&base_case(), "max_iterations = 3")
        ),
    )
    .unwrap();
    fit
}

/// A parameter no target responds to is named not identifiable, with the
/// reason, and gets no deviation; the clearance beside it does. Then the
/// same calibration, killed after a few runs finished, resumes: it re-uses
/// those runs by their inputs' hash, runs only the rest, and follows the
/// same path to the same best point.
#[test]
fn an_unidentifiable_parameter_is_named_and_a_killed_calibration_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let fit = unidentifiable_fit(tmp.path());
    let whole = tmp.path().join("whole");
    let text = ok(&calibrate(&fit, &whole, &[]));
    let c = calibration(&whole);
    let cross = &c["parameters"][1];
    assert_eq!(cross["identifiable"], false, "{text}");
    assert!(cross["not_identifiable_because"].as_str().unwrap().contains("no target responds"), "{cross}");
    assert!(cross["sd"].is_null());
    assert!(text.contains("oil.cross_m") && text.contains("NOT IDENTIFIABLE"), "{text}");
    assert_eq!(c["parameters"][0]["identifiable"], true, "{text}");

    // Killed once three runs are in the store.
    let killed = tmp.path().join("killed");
    let mut child = pfric()
        .arg("calibrate")
        .arg(&fit)
        .arg("--out")
        .arg(&killed)
        .args(["--jobs", "2", "--quiet"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let finished = |d: &Path| {
        std::fs::read_dir(d.join("runs"))
            .map(|e| e.flatten().filter(|e| e.path().join("summary.json").is_file()).count())
            .unwrap_or(0)
    };
    let t0 = Instant::now();
    while finished(&killed) < 3 {
        assert!(child.try_wait().unwrap().is_none(), "the calibration ended before it could be killed");
        assert!(t0.elapsed() < Duration::from_secs(300), "no runs finished in 300 s");
        std::thread::sleep(Duration::from_millis(50));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let stored = finished(&killed);
    assert!(!killed.join("calibrate-complete.json").exists(), "a killed calibration looks complete");
    // Without --resume the folder is refused; with it, the stored runs are re-used.
    let e = refused(&calibrate(&fit, &killed, &[]));
    assert!(e.contains("--resume"), "{e}");
    ok(&calibrate(&fit, &killed, &["--resume"]));
    let r = calibration(&killed);
    assert!(r["runs_reused"].as_u64().unwrap() >= stored as u64, "{r}");
    assert_eq!(
        r["runs_run"].as_u64().unwrap() + r["runs_reused"].as_u64().unwrap(),
        c["runs_run"].as_u64().unwrap() + c["runs_reused"].as_u64().unwrap()
    );
    assert_eq!(r["history"], c["history"], "the resumed path differs");
    assert_eq!(r["parameters"][0]["value"], c["parameters"][0]["value"]);
    assert!(killed.join("calibrate-complete.json").is_file());
}

/// Bad FIT.toml inputs are refused before any run, naming the file, the
/// key (and its entry) and the accepted range.
#[test]
fn bad_fit_files_are_refused_naming_file_key_and_range() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("trace.csv"), "ca_deg,friction_force_n\n0,1\n10,2\n900,3\n").unwrap();
    let target = "[[target]]\nkind = \"summary\"\nfigure = \"friction_work_j\"\nvalue = 20.0\nuncertainty = 0.1\n";
    let param = "[[parameter]]\nkey = \"skirt.clearance_um\"\nmin = 20.0\nmax = 80.0\n";
    let cases: Vec<(String, Vec<&str>)> = vec![
        // A bound outside the case key's accepted range.
        (
            format!("[[parameter]]\nkey = \"skirt.clearance_um\"\nmin = 20.0\nmax = 2000.0\n{target}"),
            vec!["[[parameter]] 1", "skirt.clearance_um", "-200 to 1000"],
        ),
        // An unknown case key, with the registry's suggestion.
        (
            format!("[[parameter]]\nkey = \"skirt.clearence_um\"\nmin = 20.0\nmax = 80.0\n{target}"),
            vec!["[[parameter]] 1", "not a case key", "did you mean `skirt.clearance_um`"],
        ),
        // A FIT key out of its range.
        (format!("{param}{target}").replace("[[parameter]]", "[fit2]\n[[parameter]]"), vec!["unknown table or key `fit2`"]),
        (
            format!("{param}{}", target.replace("uncertainty = 0.1", "uncertainty = 0.1\nweight = 3.0")),
            vec!["[[target]] 1", "`target.uncertainty` or `target.weight`, not both"],
        ),
        (
            format!("{param}{}", target.replace("friction_work_j", "friction_wrok_j")),
            vec!["[[target]] 1", "`target.figure` = \"friction_wrok_j\"", "accepted: contact_share"],
        ),
        (
            format!("{param}[[target]]\nkind = \"trace\"\nfile = \"trace.csv\"\nuncertainty = 1.0\n"),
            vec!["trace.csv: line 4", "`ca_deg` = 900", "accepted range 0 to 720"],
        ),
        (
            format!("{param}[[target]]\nkind = \"summary\"\nfigure = \"friction_work_j\"\nvalue = 1.0\nuncertainty = 0.1\nset.skirt.clearance_um = 30.0\n"),
            vec!["[[target]] 1", "sets `skirt.clearance_um`, which is fitted"],
        ),
    ];
    for (i, (body, expect)) in cases.iter().enumerate() {
        let fit = tmp.path().join(format!("bad{i}.toml"));
        let text = format!("[fit]\nbase = {:?}\n", base_case().display().to_string()) + body;
        std::fs::write(&fit, text).unwrap();
        let e = refused(&calibrate(&fit, &tmp.path().join(format!("out{i}")), &[]));
        assert!(e.contains(&format!("bad{i}.toml")), "case {i}: no file named: {e}");
        for x in expect {
            assert!(e.contains(x), "case {i}: `{x}` missing from: {e}");
        }
        assert!(!tmp.path().join(format!("out{i}")).join("runs").exists(), "case {i} ran");
    }
    // A [fit] key out of range and a --set of one.
    let fit = tmp.path().join("bad_fit.toml");
    std::fs::write(&fit, fit_header(&base_case(), "max_iterations = 0") + param + target).unwrap();
    let e = refused(&calibrate(&fit, &tmp.path().join("o"), &[]));
    assert!(e.contains("bad_fit.toml") && e.contains("`fit.max_iterations`") && e.contains("1 to 10000"), "{e}");
    std::fs::write(&fit, fit_header(&base_case(), "") + param + target).unwrap();
    let e = refused(&calibrate(&fit, &tmp.path().join("o"), &["--set", "fit.jacobian_step_pct=90"]));
    assert!(e.contains("`fit.jacobian_step_pct`") && e.contains("0.01 to 25"), "{e}");
}
