//! docs/validation/film-references.md: the film-solver references of
//! VALIDATION.md (items 1-7) as a table of the error against each reference
//! at a default (coarse) and a fine grid.
//!
//! The test re-runs every case through `pfric film --json` (the same case
//! generators as `tests/film_validation.rs`, which holds the tolerances and
//! the convergence-order checks), formats the table and fails if the
//! committed file differs. To rewrite the file after a deliberate change:
//!
//!     PFRIC_WRITE_TABLES=1 cargo test --release --test integration -- film_reference_table::
//!
//! Errors are printed with three significant digits (`{:.2e}`: two would
//! put the squeezed strip's error, exactly 6.25e-4 up to round-off, on a
//! rounding boundary), node-position errors in tenths of a node spacing, and
//! anything below 1e-6 (round-off and solver tolerance, which could flip a
//! digit between machines) as "< 1e-6"; the mass-conservation residual,
//! which is round-off by construction (1.5e-15 here), as "< 1e-9". No printed
//! figure lies within 1e-4 (relative) of a rounding boundary, so the same
//! build gives the same bytes, and a changed digit means a changed solver.
//!
//! The test also checks what a table reader takes from it: where the grid is
//! the only error source the fine grid's error is the smaller one.

use crate::common::film_cases::{
    cavitated_zone, cylinder_case, cylinder_rupture, disk_case, film, film_file, journal_case, mass_residual,
    pocket_case, rel, skirt_patch_path, slider_case, strip_case, MU,
};
use pfric_references::{
    finite_slider_load, long_journal, short_journal_ocvirk, squeeze_disk_load, squeeze_strip_load, CylinderPlane,
    InclinedSlider, LongBearingBc, PocketedPadJfo, RAIMONDI_BOYD_FULL_LD1,
};

/// How an error is measured and printed.
#[derive(Clone, Copy)]
enum Kind {
    /// |computed - reference| / |reference|.
    Relative,
    /// |computed - reference| in degrees.
    Degrees,
    /// |computed - reference| / node spacing (a free boundary found as a node).
    NodeSpacings,
    /// Round-off by construction: printed as a bound.
    RoundOff,
}

struct Row {
    case: &'static str,
    quantity: &'static str,
    kind: Kind,
    default_grid: String,
    default_err: f64,
    fine_grid: Option<String>,
    fine_err: f64,
    /// The grid is the only error source, so the fine error must be smaller.
    grid_limited: bool,
}

fn fmt(kind: Kind, e: f64) -> String {
    match kind {
        Kind::Relative | Kind::Degrees if e < 1e-6 => "< 1e-6".into(),
        Kind::Relative => format!("{e:.2e}"),
        Kind::Degrees => format!("{e:.2e} deg"),
        Kind::NodeSpacings => format!("{e:.1} dx"),
        Kind::RoundOff if e < 1e-9 => "< 1e-9".into(),
        Kind::RoundOff => format!("{e:.2e}"),
    }
}

fn nodes(nx: usize, ny: usize) -> String {
    if ny == 1 {
        format!("{nx}")
    } else {
        format!("{nx} x {ny}")
    }
}

#[allow(clippy::too_many_arguments)]
fn row(
    case: &'static str,
    quantity: &'static str,
    kind: Kind,
    grids: (String, String),
    errs: (f64, f64),
    grid_limited: bool,
) -> Row {
    Row {
        case,
        quantity,
        kind,
        default_grid: grids.0,
        default_err: errs.0,
        fine_grid: Some(grids.1),
        fine_err: errs.1,
        grid_limited,
    }
}

fn rows() -> Vec<Row> {
    let mut out = vec![];

    // 1. Infinitely wide incline slider, K = 2 (jfo; the film never ruptures).
    {
        let (l, h0, k, width) = (0.02, 10e-6, 2.0, 0.01);
        let r = InclinedSlider::new(k, l, 1.0, MU, h0);
        let g = [41, 321];
        let runs: Vec<_> = g.iter().map(|&nx| film(&slider_case(nx, 1, l, width, k * h0, h0, "jfo"), None)).collect();
        let e = |f: &dyn Fn(&crate::common::film_cases::Run) -> f64| (f(&runs[0]), f(&runs[1]));
        let grids = || (nodes(g[0], 1), nodes(g[1], 1));
        let case = "1 incline slider K = 2";
        out.push(row(case, "load", Kind::Relative, grids(), e(&|x| rel(x.f("load_n"), r.load() * width)), true));
        out.push(row(case, "peak pressure", Kind::Relative, grids(), e(&|x| rel(x.f("p_max_pa"), r.p_max())), true));
        out.push(row(
            case,
            "friction, moving surface",
            Kind::Relative,
            grids(),
            e(&|x| rel(x.f("friction_moving_n"), r.friction_moving() * width)),
            true,
        ));
        out.push(row(
            case,
            "axial force, stationary surface",
            Kind::Relative,
            grids(),
            e(&|x| {
                rel(
                    x.f("friction_stationary_n"),
                    (r.friction_stationary() + r.pressure_force_x_on_stationary()) * width,
                )
            }),
            true,
        ));
        out.push(row(
            case,
            "wall shear, stationary surface",
            Kind::Relative,
            grids(),
            e(&|x| rel(x.f("wall_shear_stationary_n"), r.friction_stationary() * width)),
            true,
        ));
    }

    // 2. Finite plane slider, B/L = 1, against the Fourier series.
    {
        let (l, h0, k) = (0.02, 10e-6, 2.0);
        let reference = finite_slider_load(k, l, l, 1.0, MU, h0).load;
        let e: Vec<f64> = [21, 81]
            .iter()
            .map(|&n| rel(film(&slider_case(n, n, l, l, k * h0, h0, "none"), None).f("load_n"), reference))
            .collect();
        out.push(row(
            "2 finite slider B/L = 1 (Fourier series)",
            "load",
            Kind::Relative,
            (nodes(21, 21), nodes(81, 81)),
            (e[0], e[1]),
            true,
        ));
    }

    // 3. Cylinder on a plane, inlet at 10 a, Reynolds exit condition.
    {
        let (radius, h0): (f64, f64) = (0.01, 1e-6);
        let a = (2.0 * radius * h0).sqrt();
        let (x_in, x_out) = (10.0 * a, 3.0 * a);
        let reference = CylinderPlane::finite_inlet(MU, 2.0, 0.0, radius, h0, x_in);
        for (cav, case) in [("reynolds", "3 cylinder-plane, `reynolds`"), ("jfo", "3 cylinder-plane, `jfo`")] {
            let g = [201, 801];
            let mut load = vec![];
            let mut rupture = vec![];
            for nx in g {
                let run = film(&cylinder_case(nx, x_in, x_out, radius, h0, cav), None);
                let dx = (x_in + x_out) / (nx - 1) as f64;
                load.push(rel(run.f("load_n") / 1e-3, reference.load_per_length()));
                rupture.push((cylinder_rupture(&run, x_in, cav) - reference.x_rupture()).abs() / dx);
            }
            let grids = || (nodes(g[0], 1), nodes(g[1], 1));
            out.push(row(case, "load", Kind::Relative, grids(), (load[0], load[1]), true));
            out.push(row(case, "rupture position", Kind::NodeSpacings, grids(), (rupture[0], rupture[1]), false));
        }
    }

    // 4a. Long journal, Swift-Stieber, eps = 0.6.
    {
        let (radius, c, eps) = (0.025, 50e-6, 0.6);
        let r = long_journal(LongBearingBc::Reynolds, eps, MU, 10.0 / radius, radius, c);
        for (cav, case) in
            [("reynolds", "4a long journal eps = 0.6, `reynolds`"), ("jfo", "4a long journal eps = 0.6, `jfo`")]
        {
            let g = [129, 513];
            let runs: Vec<_> =
                g.iter().map(|&nx| film(&journal_case(nx, 1, radius, 0.05, c, eps, cav), None)).collect();
            let s: Vec<f64> = runs.iter().map(|x| rel(x.journal("sommerfeld"), r.sommerfeld)).collect();
            let phi: Vec<f64> =
                runs.iter().map(|x| (x.journal("attitude_deg") - r.attitude_angle.to_degrees()).abs()).collect();
            let grids = || (nodes(g[0], 1), nodes(g[1], 1));
            out.push(row(case, "Sommerfeld number", Kind::Relative, grids(), (s[0], s[1]), true));
            out.push(row(case, "attitude angle", Kind::Degrees, grids(), (phi[0], phi[1]), true));
        }
    }

    // 4b. Short bearing: Ocvirk is the L/D -> 0 limit, so at L/D = 1/8 the
    // error is mostly the theory's, not the grid's.
    {
        let (radius, c, eps) = (0.025, 50e-6, 0.5);
        let length = 0.125 * 2.0 * radius;
        let o = short_journal_ocvirk(eps, MU, 10.0 / radius, radius, c, length);
        let g = [(129, 33), (257, 65)];
        let runs: Vec<_> = g
            .iter()
            .map(|&(nx, ny)| film(&journal_case(nx, ny, radius, length, c, eps, "half-sommerfeld"), None))
            .collect();
        let s: Vec<f64> = runs.iter().map(|x| rel(x.journal("sommerfeld"), o.sommerfeld)).collect();
        let phi: Vec<f64> =
            runs.iter().map(|x| (x.journal("attitude_deg") - o.attitude_angle.to_degrees()).abs()).collect();
        let grids = || (nodes(g[0].0, g[0].1), nodes(g[1].0, g[1].1));
        let case = "4b short journal L/D = 1/8, eps = 0.5 (Ocvirk)";
        out.push(row(case, "Sommerfeld number", Kind::Relative, grids(), (s[0], s[1]), false));
        out.push(row(case, "attitude angle", Kind::Degrees, grids(), (phi[0], phi[1]), false));
    }

    // 4c. Finite journal L/D = 1 against Raimondi and Boyd (three figures).
    {
        let (radius, c) = (0.025, 50e-6);
        let g = [(129, 49), (257, 97)];
        let worst: Vec<f64> = g
            .iter()
            .map(|&(nx, ny)| {
                RAIMONDI_BOYD_FULL_LD1
                    .iter()
                    .filter(|r| (0.15..=0.85).contains(&r.eps()))
                    .map(|r| {
                        let run = film(&journal_case(nx, ny, radius, 2.0 * radius, c, r.eps(), "reynolds"), None);
                        rel(run.journal("sommerfeld"), r.sommerfeld)
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        out.push(row(
            "4c finite journal L/D = 1 (Raimondi-Boyd)",
            "Sommerfeld number, worst of eps = 0.2 ... 0.8",
            Kind::Relative,
            (nodes(g[0].0, g[0].1), nodes(g[1].0, g[1].1)),
            (worst[0], worst[1]),
            false,
        ));
    }

    // 5a, 5b. Squeeze films.
    {
        let (b, h, v) = (0.01, 5e-6, 1e-3);
        let e: Vec<f64> = [41, 161]
            .iter()
            .map(|&nx| rel(film(&strip_case(nx, v), None).f("load_n") / 1e-3, squeeze_strip_load(MU, b, h, v)))
            .collect();
        out.push(row("5a squeezed strip", "load", Kind::Relative, (nodes(41, 1), nodes(161, 1)), (e[0], e[1]), true));
        let (radius, h, v) = (0.01, 10e-6, 1e-3);
        let e: Vec<f64> = [41, 161]
            .iter()
            .map(|&n| {
                let (toml, csv) = disk_case(n, radius, v);
                rel(film(&toml, Some(&csv)).f("load_n"), squeeze_disk_load(MU, radius, h, v))
            })
            .collect();
        out.push(row(
            "5b squeezed disk (staircase edge)",
            "load",
            Kind::Relative,
            (nodes(41, 41), nodes(161, 161)),
            (e[0], e[1]),
            true,
        ));
    }

    // 6. Almqvist pocketed pad, JFO.
    {
        let r = PocketedPadJfo::almqvist();
        let (p_max, _) = r.p_max();
        let g = [1001, 4001];
        let mut peak = vec![];
        let mut theta = vec![];
        let mut rupture = vec![];
        let mut reform = vec![];
        for nx in g {
            let run = film(&pocket_case(nx), None);
            let dx = 0.02 / (nx - 1) as f64;
            let (first, last, mid) = cavitated_zone(&run);
            peak.push(rel(run.f("p_max_pa"), p_max));
            theta.push(rel(mid, r.theta_cav));
            rupture.push((first - r.x_rupture).abs() / dx);
            reform.push((last - r.x_reformation).abs() / dx);
        }
        let grids = || (nodes(g[0], 1), nodes(g[1], 1));
        let case = "6 pocketed pad (Almqvist et al.), `jfo`";
        out.push(row(case, "peak pressure", Kind::Relative, grids(), (peak[0], peak[1]), true));
        out.push(row(case, "film fraction in the pocket", Kind::Relative, grids(), (theta[0], theta[1]), true));
        out.push(row(case, "rupture position", Kind::NodeSpacings, grids(), (rupture[0], rupture[1]), false));
        out.push(row(case, "reformation position", Kind::NodeSpacings, grids(), (reform[0], reform[1]), false));
    }

    // 7. Mass conservation on the shipped skirt patch (its gap file fixes the grid).
    {
        let v = film_file(&skirt_patch_path());
        out.push(Row {
            case: "7 mass conservation, cases/film/skirt-patch.toml",
            quantity: "net / gross edge flux",
            kind: Kind::RoundOff,
            default_grid: nodes(81, 49),
            default_err: mass_residual(&v),
            fine_grid: None,
            fine_err: f64::NAN,
            grid_limited: false,
        });
    }
    out
}

fn table(rows: &[Row]) -> String {
    let mut s = String::new();
    s.push_str("<!-- Generated by tests/film_reference_table.rs; do not edit. Regenerate with\n");
    s.push_str("     PFRIC_WRITE_TABLES=1 cargo test --release --test integration -- film_reference_table:: -->\n\n");
    s.push_str("# Film solver against the VALIDATION.md references\n\n");
    s.push_str("Error of `pfric film` against each reference at a default (coarse) and a\n");
    s.push_str("fine grid. Relative errors unless marked: `deg` is an absolute angle,\n");
    s.push_str("`dx` a free boundary's distance from the reference in node spacings (it is\n");
    s.push_str("found as a node). The tolerances and convergence orders are asserted in\n");
    s.push_str("tests/film_validation.rs; see docs/validation.md for what each row means.\n\n");
    s.push_str("| reference | quantity | default grid | error | fine grid | error |\n");
    s.push_str("|---|---|---|---|---|---|\n");
    for r in rows {
        let (fg, fe) = match &r.fine_grid {
            Some(g) => (g.clone(), fmt(r.kind, r.fine_err)),
            None => ("-".into(), "-".into()),
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.case,
            r.quantity,
            r.default_grid,
            fmt(r.kind, r.default_err),
            fg,
            fe
        ));
    }
    s
}

/// docs/validation/film-references.md is what the runs give, byte for byte.
#[test]
fn film_reference_table_is_current() {
    let rows = rows();
    for r in rows.iter().filter(|r| r.grid_limited) {
        assert!(
            r.fine_err < r.default_err,
            "{} / {}: fine {} not below default {}",
            r.case,
            r.quantity,
            r.fine_err,
            r.default_err
        );
    }
    let text = table(&rows);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/validation/film-references.md");
    if std::env::var_os("PFRIC_WRITE_TABLES").is_some() {
        std::fs::write(path, &text).unwrap();
        return;
    }
    let on_disk = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        on_disk == text,
        "docs/validation/film-references.md is out of date; regenerate with\n  \
         PFRIC_WRITE_TABLES=1 cargo test --release --test integration -- film_reference_table::\nnew text:\n{text}"
    );
}
