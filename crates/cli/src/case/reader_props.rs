//! Generated-input tests of the readers (issue 13): the engine case (with
//! `--set`), the sweep grid, the film file, the gas and profile tables and
//! the FE compliance files, fed the shipped files mutated and text made up.
//! Each input must be read or refused: no panic (proptest fails on one), no
//! hang (each read runs under a watchdog), and every refusal names the file
//! (or the `--set`) and the key or the line.
//!
//! They call the readers in-process (the readers live in this binary
//! crate), so a few hundred inputs a reader take seconds in release.

use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

use crate::case::engine::{build, read_gas_table, read_profile_table, KEYS};
use crate::case::keys;

/// Longest a single read may take. Reading and building a case (the
/// built-in compliance of a 40 x 40 grid included) takes well under a
/// second in release; a hang shows as this timeout.
const WATCHDOG: Duration = Duration::from_secs(20);

/// Runs `f` on another thread; panics if it takes longer than [`WATCHDOG`]
/// (the thread is then abandoned, and the test fails).
fn within<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)));
    });
    match rx.recv_timeout(WATCHDOG) {
        Ok(Ok(v)) => v,
        Ok(Err(panic)) => std::panic::resume_unwind(panic),
        Err(_) => panic!("{what}: no answer within {WATCHDOG:?} (a hang)"),
    }
}

/// A runner of `cases` inputs (`PROPTEST_CASES` overrides it, as proptest's
/// own convention: a long local hunt runs the same tests with more).
fn runner(cases: u32) -> TestRunner {
    // Failures print the shrunk input, which is what a regression test is
    // written from; nothing is persisted into the source tree.
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(cases);
    TestRunner::new(Config { cases, failure_persistence: None, ..Config::default() })
}

/// `message` names `file` (by its file name) or a `--set`.
fn names_file_or_set(message: &str, file: &Path) -> bool {
    let name = file.file_name().unwrap().to_string_lossy();
    message.contains(name.as_ref()) || message.contains("--set ")
}

/// `message` names a key (in backticks, as every key message does) or a
/// line (`file:N`, `line N`, `row N`).
fn names_key_or_line(message: &str, file: &Path) -> bool {
    let name = file.file_name().unwrap().to_string_lossy();
    let line_ref = message
        .match_indices(&format!("{name}:"))
        .any(|(i, m)| message[i + m.len()..].chars().next().is_some_and(|c| c.is_ascii_digit()));
    // `--set key=value` names its key too.
    let set = message.match_indices("--set ").any(|(i, m)| message[i + m.len()..].split_once('=').is_some());
    line_ref || set || message.contains('`') || message.contains("line ") || message.contains("row ")
}

fn shipped(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

/// A value of the kind a case or film file may hold, in range or not.
fn toml_value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| if x.is_finite() { format!("{x:e}") } else { "nan".into() }),
        (-1e4f64..1e4).prop_map(|x| format!("{x}")),
        prop_oneof![Just("inf"), Just("-inf"), Just("nan"), Just("0"), Just("-0.0"), Just("1e308")]
            .prop_map(str::to_string),
        any::<i64>().prop_map(|i| i.to_string()),
        (-5i64..60).prop_map(|i| i.to_string()),
        any::<bool>().prop_map(|b| b.to_string()),
        "[a-z0-9 ./_-]{0,12}".prop_map(|s| format!("{s:?}")),
        prop_oneof![
            Just("\"table\""),
            Just("\"wiebe\""),
            Just("\"rigid\""),
            Just("\"file\""),
            Just("\"built-in\""),
            Just("\"constant\""),
            Just("\"custom\""),
            Just("\"SAE-20\""),
            Just("\"fixed-point\""),
            Just("\"power\""),
            Just("\"none\""),
            Just("[1, 2]"),
            Just("{ a = 1 }"),
        ]
        .prop_map(str::to_string),
    ]
}

/// A registry key (most often) or a made-up one.
fn case_key() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (0..KEYS.len()).prop_map(|i| KEYS[i].path.to_string()),
        1 => "[a-z]{1,8}\\.[a-z_]{1,12}",
    ]
}

/// A `--set` for `key`: node counts are kept small enough that a generated
/// case that does build (a compliant skirt's dense compliance grows as the
/// square of the nodes) stays quick; every other key takes any value.
fn override_for(key: String) -> BoxedStrategy<(String, String)> {
    let small = matches!(key.as_str(), "film.axial_nodes" | "film.circumferential_nodes");
    if small {
        (-2i64..45).prop_map(move |n| (key.clone(), n.to_string())).boxed()
    } else {
        toml_value().prop_map(move |v| (key.clone(), v)).boxed()
    }
}

/// A text mutation: drop a line, duplicate one, or splice in junk.
#[derive(Clone, Debug)]
enum Edit {
    Drop(usize),
    Duplicate(usize),
    Insert(usize, String),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::Drop),
        any::<usize>().prop_map(Edit::Duplicate),
        (any::<usize>(), prop_oneof![".{0,30}", "[a-z_]{1,10} = [0-9.e+-]{1,8}", "\\[[a-z]{1,8}\\]"])
            .prop_map(|(i, s)| Edit::Insert(i, s)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for e in edits {
        let n = lines.len().max(1);
        match e {
            Edit::Drop(i) if !lines.is_empty() => {
                lines.remove(i % n);
            }
            Edit::Duplicate(i) if !lines.is_empty() => {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            Edit::Insert(i, s) => lines.insert(i % (lines.len() + 1), s.clone()),
            Edit::Truncate(i) => {
                let keep = i % (text.len() + 1);
                let mut cut: String = lines.join("\n");
                while !cut.is_char_boundary(keep.min(cut.len())) {
                    cut.pop();
                }
                cut.truncate(keep.min(cut.len()));
                lines = cut.lines().map(str::to_string).collect();
            }
            _ => {}
        }
    }
    lines.join("\n") + "\n"
}

/// The shipped Waukesha case on its coarse rigid variant's grid, so a
/// generated case that builds does so in milliseconds (the mutations may
/// switch the compliance back on).
fn base_case_text() -> String {
    std::fs::read_to_string(shipped("cases/waukesha-f18gl.toml"))
        .unwrap()
        .replace("axial_nodes = 20", "axial_nodes = 8")
        .replace("circumferential_nodes = 10", "circumferential_nodes = 4")
}

#[test]
fn case_reader_reads_or_names_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let base = base_case_text();
    let inputs = (
        proptest::collection::vec(edit(), 0..3),
        proptest::collection::vec(case_key().prop_flat_map(override_for), 0..4),
    );
    let accepted = Cell::new(0usize);
    let n = Cell::new(0usize);
    runner(1000)
        .run(&inputs, |(edits, sets)| {
            n.set(n.get() + 1);
            let n = n.get();
            let file = dir.path().join(format!("case{n}.toml"));
            std::fs::write(&file, apply(&base, &edits)).unwrap();
            let f = file.clone();
            let s = sets.clone();
            let outcome = within("reading a case", move || {
                keys::read(KEYS, &f, &s).and_then(|v| build(&v).map(|_| ())).map_err(|e| format!("{e:#}"))
            });
            match outcome {
                Ok(()) => accepted.set(accepted.get() + 1),
                Err(m) => {
                    prop_assert!(names_file_or_set(&m, &file), "no file or --set named: {m}\n{sets:?}");
                    prop_assert!(names_key_or_line(&m, &file), "no key or line named: {m}\n{sets:?}");
                }
            }
            Ok(())
        })
        .unwrap();
    // The generator must reach past the first check, or it tests little.
    let accepted = accepted.get();
    assert!(accepted >= 10, "only {accepted} of the generated cases were read");
}

#[test]
fn grid_reader_reads_or_names_file_and_key() {
    use pfric_sweep::Grid;
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path().join("base.toml");
    std::fs::write(
        &base,
        base_case_text()
            .replace("model = \"built-in\"", "model = \"rigid\"")
            .replace("thickness_mm = 5.0           # ESTIMATE\ncoupling = \"newton\"\n", ""),
    )
    .unwrap();
    let keys = crate::cmd::sweep::EngineKeys::new(&base).unwrap();
    let axis = (
        case_key(),
        prop_oneof![
            proptest::collection::vec(toml_value(), 0..4).prop_map(|v| format!("values = [{}]", v.join(", "))),
            (toml_value(), toml_value(), -1i64..6).prop_map(|(a, b, s)| format!("from = {a}\nto = {b}\nsteps = {s}")),
        ],
        any::<bool>(),
    )
        .prop_map(|(k, v, pct)| format!("[[axis]]\nkey = \"{k}\"\n{v}\npercent_of_base = {pct}\n"));
    let inputs = (
        prop_oneof![Just("one-at-a-time"), Just("full-factorial"), Just("points"), Just("sideways")],
        proptest::collection::vec(axis, 0..3),
        proptest::collection::vec(case_key().prop_flat_map(override_for), 0..2),
        proptest::collection::vec(edit(), 0..2),
    );
    let n = Cell::new(0usize);
    runner(500)
        .run(&inputs, |(design, axes, sets, edits)| {
            n.set(n.get() + 1);
            let n = n.get();
            let set: String = sets.iter().map(|(k, v)| format!("{k:?} = {v}\n")).collect();
            let text = format!(
                "[grid]\nbase = \"base.toml\"\ndesign = \"{design}\"\nmax_runs = 20\n[set]\n{set}{}",
                axes.concat()
            );
            let text = apply(&text, &edits);
            let file = dir.path().join(format!("grid{n}.toml"));
            std::fs::write(&file, &text).unwrap();
            let f = file.clone();
            let k = crate::cmd::sweep::EngineKeys::new(&base).unwrap();
            let outcome = within("reading a grid", move || {
                Grid::read(&f).and_then(|g| g.plan(&k).map(|_| ())).map_err(|e| e.to_string()) as Result<(), String>
            });
            if let Err(m) = outcome {
                prop_assert!(names_file_or_set(&m, &file), "no file named: {m}\n{text}");
                prop_assert!(names_key_or_line(&m, &file), "no key or line named: {m}\n{text}");
            }
            Ok(())
        })
        .unwrap();
    drop(keys);
}

#[test]
fn film_reader_reads_or_names_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let slider = std::fs::read_to_string(shipped("cases/film/slider.toml")).unwrap();
    let keys = [
        "grid.length_mm",
        "grid.width_mm",
        "grid.nx",
        "grid.ny",
        "gap.kind",
        "gap.h_um",
        "gap.h_inlet_um",
        "gap.h_outlet_um",
        "gap.file",
        "motion.speed_m_s",
        "oil.viscosity_pa_s",
        "pressure.boundary_pa",
        "pressure.cavitation_pa",
        "solver.cavitation",
        "solver.tolerance",
    ];
    let change = ((0..keys.len()), toml_value());
    let inputs = (proptest::collection::vec(change, 0..3), proptest::collection::vec(edit(), 0..2));
    let n = Cell::new(0usize);
    runner(1000)
        .run(&inputs, |(changes, edits)| {
            n.set(n.get() + 1);
            let n = n.get();
            // A gap file for `gap.file`: three rows of made-up values.
            std::fs::write(dir.path().join("gap.csv"), "10,20,inf\n1e-12,5,x\n1,2,3\n").unwrap();
            let mut text = slider.clone();
            for (k, v) in &changes {
                let (section, key) = keys[*k].split_once('.').unwrap();
                text = text.replace(&format!("[{section}]\n"), &format!("[{section}]\n{key} = {v}\n"));
            }
            let text = apply(&text, &edits);
            let file = dir.path().join(format!("film{n}.toml"));
            std::fs::write(&file, &text).unwrap();
            let f = file.clone();
            let outcome = within("reading a film file", move || {
                crate::cmd::film::FilmCase::from_file(&f).map(|_| ()).map_err(|e| format!("{e:#}"))
            });
            if let Err(m) = outcome {
                prop_assert!(names_file_or_set(&m, &file), "no file named: {m}\n{text}");
                prop_assert!(names_key_or_line(&m, &file), "no key or line named: {m}\n{text}");
            }
            Ok(())
        })
        .unwrap();
}

/// A CSV cell: a number of any size, or junk.
fn cell() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (-100.0f64..900.0).prop_map(|x| format!("{x}")),
        1 => any::<f64>().prop_map(|x| format!("{x:e}")),
        1 => prop_oneof![Just("inf"), Just("nan"), Just(""), Just("x"), Just("1e999"), Just("-0")].prop_map(str::to_string),
    ]
}

fn csv_text(header: &'static str) -> impl Strategy<Value = String> {
    let row = proptest::collection::vec(cell(), 0..4).prop_map(|c| c.join(","));
    (prop_oneof![4 => Just(header.to_string()), 1 => "[a-z_,]{0,20}"], proptest::collection::vec(row, 0..40))
        .prop_map(|(h, rows)| format!("# generated\n{h}\n{}\n", rows.join("\n")))
}

#[test]
fn gas_and_profile_tables_read_or_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let n = Cell::new(0usize);
    let inputs = (csv_text("ca_deg,pressure_bar"), any::<bool>(), csv_text("fraction,drop_um"));
    runner(1000)
        .run(&inputs, |(gas, gauge, profile)| {
            n.set(n.get() + 1);
            let n = n.get();
            let g = dir.path().join(format!("gas{n}.csv"));
            let p = dir.path().join(format!("profile{n}.csv"));
            std::fs::write(&g, &gas).unwrap();
            std::fs::write(&p, &profile).unwrap();
            let (g2, p2) = (g.clone(), p.clone());
            let (gas_result, profile_result) = within("reading tables", move || {
                (
                    read_gas_table(&g2, gauge, 1.01325).map(|_| ()).map_err(|e| format!("{e:#}")),
                    read_profile_table(&p2).map(|_| ()).map_err(|e| format!("{e:#}")),
                )
            });
            for (r, file, text) in [(gas_result, &g, &gas), (profile_result, &p, &profile)] {
                if let Err(m) = r {
                    prop_assert!(names_file_or_set(&m, file), "no file named: {m}\n{text}");
                    prop_assert!(names_key_or_line(&m, file), "no column or line named: {m}\n{text}");
                }
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn compliance_readers_read_or_name_file_and_line() {
    use crate::case::compliance::{
        check_compliance, parse_compliance_csv, parse_dense_matrix, parse_matrix_market, ComplianceUnit,
    };
    // A matrix of `n` rows: near a valid compliance (diagonally dominant,
    // symmetric) with some entries replaced by junk or by any number.
    let matrix = (1usize..6).prop_flat_map(|n| {
        proptest::collection::vec(prop_oneof![8 => Just(None), 1 => cell().prop_map(Some)], n * n)
            .prop_map(move |junk| (n, junk))
    });
    let inputs = (
        matrix,
        prop_oneof![Just(""), Just(" um/N"), Just(" mm/N"), Just(" furlong/N")],
        proptest::collection::vec(edit(), 0..2),
        any::<bool>(),
    );
    runner(1000)
        .run(&inputs, |((n, junk), unit, edits, symmetric_mm)| {
            let entry = |i: usize, j: usize| match &junk[i * n + j] {
                Some(c) => c.clone(),
                None if i == j => "2e-8".to_string(),
                None => format!("{:e}", 1e-9 / (1.0 + (i as f64 - j as f64).abs())),
            };
            let mut one = String::from("[nodes]\nz_mm,s_mm\n");
            for k in 0..n {
                one.push_str(&format!("{},{}\n", 10 * k, 5 * k));
            }
            one.push_str(&format!("[matrix{unit}]\n"));
            for i in 0..n {
                one.push_str(&(0..n).map(|j| entry(i, j)).collect::<Vec<_>>().join(","));
                one.push('\n');
            }
            let one = apply(&one, &edits);
            let field = if symmetric_mm { "symmetric" } else { "general" };
            let mut mm = format!("%%MatrixMarket matrix coordinate real {field}\n{n} {n} {}\n", n * n);
            for i in 0..n {
                for j in 0..n {
                    mm.push_str(&format!("{} {} {}\n", i + 1, j + 1, entry(i, j)));
                }
            }
            let mm = apply(&mm, &edits);
            let (a, b) = (one.clone(), mm.clone());
            let results = within("reading compliance files", move || {
                let unit = ComplianceUnit::MicrometrePerNewton;
                let csv = parse_compliance_csv(&a, "fe.csv").and_then(|fe| check_compliance(&fe.matrix, "fe.csv"));
                let dense = parse_dense_matrix(&a.replace("[nodes]", "# [nodes]"), "bare.csv", unit)
                    .and_then(|m| check_compliance(&m, "bare.csv"));
                let market = parse_matrix_market(&b, "fe.mtx", unit).and_then(|m| check_compliance(&m, "fe.mtx"));
                [
                    csv.map_err(|e| format!("{e:#}")),
                    dense.map_err(|e| format!("{e:#}")),
                    market.map_err(|e| format!("{e:#}")),
                ]
            });
            for (r, name, text) in results
                .into_iter()
                .zip(["fe.csv", "bare.csv", "fe.mtx"])
                .zip([&one, &one, &mm])
                .map(|((r, n), t)| (r, n, t))
            {
                if let Err(m) = r {
                    let file = Path::new(name);
                    prop_assert!(names_file_or_set(&m, file), "no file named: {m}\n{text}");
                    // A whole-matrix property names its entry or row instead of a line.
                    let located = names_key_or_line(&m, file) || m.contains("entry (") || m.contains("row ");
                    let whole = [
                        "no [nodes]",
                        "no [matrix]",
                        "no FE nodes",
                        "empty",
                        "entries, the size line",
                        "values, expected",
                    ];
                    prop_assert!(located || whole.iter().any(|w| m.contains(w)), "no line or entry named: {m}\n{text}");
                }
            }
            Ok(())
        })
        .unwrap();
}
