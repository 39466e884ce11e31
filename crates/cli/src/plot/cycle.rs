//! The pictures of a cycle (`pfric cycle`, drawn by the one picture backend,
//! [`crate::plot`]): eccentricities, friction force (both sides summed and
//! per side), cumulative friction work, minimum gap and wetted area against
//! crank angle (0..720 deg, ticks every 90 deg), and for every snapshot a
//! gap map and a film-pressure map over the skirt side (z down the vertical
//! axis with the skirt top at the top, arc position s across, with a colour
//! bar). Values in the units of the cycle's tables (`crate::output::cycle`).

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use pfric_dynamics::cycle::{CycleResult, CycleRow, SideRow, Snapshot};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::{draw_to, register_font, Drawing, Format};
use crate::output::cycle::{ca_label, check_snapshot, snapshot_stem, MM2_PER_M2, MM_PER_M, MPA_PER_PA, UM_PER_M};

/// Size of a crank-angle chart, pixels.
const CHART_SIZE: (u32, u32) = (1000, 600);
/// Size of a field map, pixels.
const MAP_SIZE: (u32, u32) = (900, 720);

/// Line colours: the "tab10" blue, red, green, orange, and black for totals.
const BLUE_LINE: RGBColor = RGBColor(31, 119, 180);
const RED_LINE: RGBColor = RGBColor(214, 39, 40);
const GREEN_LINE: RGBColor = RGBColor(44, 160, 44);
const ORANGE_LINE: RGBColor = RGBColor(255, 127, 14);
const TOTAL_LINE: RGBColor = RGBColor(0, 0, 0);

/// One labelled curve of a crank-angle chart.
struct Curve {
    /// Legend text.
    label: String,
    /// (crank angle in degrees, value) points.
    points: Vec<(f64, f64)>,
    /// Line colour.
    color: RGBColor,
    /// Dashed rather than solid.
    dashed: bool,
}

/// A chart against crank angle, 0..720 deg with ticks every 90 deg.
struct CrankChart {
    /// Caption.
    title: String,
    /// y-axis description, with the unit.
    y_label: String,
    /// Curves.
    curves: Vec<Curve>,
}

/// Which colour scale a field map uses.
#[derive(Clone, Copy, Debug)]
enum ColourScale {
    /// Dark blue (small) to yellow (large): gaps.
    Viridis,
    /// Black (small) through red to pale yellow (large): pressures.
    Inferno,
}

impl ColourScale {
    /// Colour at `u` in 0..=1 (clamped), linear between 9 anchors.
    fn at(self, u: f64) -> RGBColor {
        const VIRIDIS: [(u8, u8, u8); 9] = [
            (68, 1, 84),
            (71, 44, 122),
            (59, 81, 139),
            (44, 113, 142),
            (33, 144, 141),
            (39, 173, 129),
            (92, 200, 99),
            (170, 220, 50),
            (253, 231, 37),
        ];
        const INFERNO: [(u8, u8, u8); 9] = [
            (0, 0, 4),
            (31, 12, 72),
            (85, 15, 109),
            (136, 34, 106),
            (186, 54, 85),
            (227, 89, 51),
            (249, 140, 10),
            (249, 201, 50),
            (252, 255, 164),
        ];
        let anchors = match self {
            ColourScale::Viridis => &VIRIDIS,
            ColourScale::Inferno => &INFERNO,
        };
        let u = if u.is_finite() { u.clamp(0.0, 1.0) } else { 0.0 };
        let x = u * (anchors.len() - 1) as f64;
        let k = (x.floor() as usize).min(anchors.len() - 2);
        let f = x - k as f64;
        let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
        let (a, b) = (anchors[k], anchors[k + 1]);
        RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
    }
}

/// A field of one snapshot drawn as a heat map over the skirt side.
struct FieldMap<'a> {
    /// Caption.
    title: String,
    /// Colour-bar description, with the unit.
    scale_label: String,
    /// The snapshot (grid coordinates in m).
    snapshot: &'a Snapshot,
    /// Value per node, in the unit of `scale_label`, the snapshot's order.
    values: Vec<f64>,
    /// Colour scale.
    scale: ColourScale,
}

/// One picture.
enum Picture<'a> {
    /// A chart against crank angle.
    Crank(CrankChart),
    /// A heat map of a snapshot field.
    Map(FieldMap<'a>),
}

/// The crank-angle axis: 0..720 deg, labelled grid lines every 90 deg and
/// light ones every 30 deg.
struct CrankAxis;

impl CrankAxis {
    /// Length of the cycle, degrees.
    const CYCLE_DEG: f64 = 720.0;
}

impl Ranged for CrankAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, ca_deg: &f64, limit: (i32, i32)) -> i32 {
        let pixels = (limit.1 - limit.0) as f64;
        limit.0 + (pixels * ca_deg / Self::CYCLE_DEG + 1e-3).floor() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        let step = if hint.weight().allow_light_points() { 30.0 } else { 90.0 };
        let n = (Self::CYCLE_DEG / step).round() as usize;
        (0..=n).map(|k| step * k as f64).collect()
    }

    fn range(&self) -> std::ops::Range<f64> {
        0.0..Self::CYCLE_DEG
    }
}

/// Compact tick text: 1e-5 rather than 0.00001, 0.5 rather than 0.500.
fn tick_label(v: f64) -> String {
    let a = v.abs();
    if a < 1e-12 {
        "0".to_string()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}").replace(".0e", "e")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A curve over the rows of the last cycle.
fn curve(rows: &[CycleRow], label: &str, color: RGBColor, dashed: bool, value: impl Fn(&CycleRow) -> f64) -> Curve {
    Curve { label: label.to_string(), points: rows.iter().map(|r| (r.ca_deg, value(r))).collect(), color, dashed }
}

/// The crank-angle charts, with their file stems.
fn crank_charts(rows: &[CycleRow]) -> Vec<(String, CrankChart)> {
    let both = |f: fn(&SideRow) -> f64| move |r: &CycleRow| f(&r.sides[0]) + f(&r.sides[1]);
    vec![
        (
            "eccentricity".to_string(),
            CrankChart {
                title: "Piston eccentricities".to_string(),
                y_label: "eccentricity, um".to_string(),
                curves: vec![
                    curve(rows, "e_t (skirt top)", BLUE_LINE, false, |r| r.e_t * UM_PER_M),
                    curve(rows, "e_b (skirt bottom)", RED_LINE, false, |r| r.e_b * UM_PER_M),
                ],
            },
        ),
        (
            "friction_force".to_string(),
            CrankChart {
                title: "Skirt friction force, thrust + anti-thrust".to_string(),
                y_label: "friction force on skirt (+ down), N".to_string(),
                curves: vec![
                    curve(rows, "hydrodynamic", BLUE_LINE, false, both(|s| s.hydro_friction)),
                    curve(rows, "contact", RED_LINE, false, both(|s| s.contact_friction)),
                    curve(rows, "total", TOTAL_LINE, false, both(|s| s.hydro_friction + s.contact_friction)),
                ],
            },
        ),
        (
            "friction_force_sides".to_string(),
            CrankChart {
                title: "Skirt friction force per side".to_string(),
                y_label: "friction force on skirt (+ down), N".to_string(),
                curves: vec![
                    curve(rows, "thrust, hydrodynamic", BLUE_LINE, false, |r| r.sides[0].hydro_friction),
                    curve(rows, "thrust, contact", RED_LINE, false, |r| r.sides[0].contact_friction),
                    curve(rows, "anti-thrust, hydrodynamic", BLUE_LINE, true, |r| r.sides[1].hydro_friction),
                    curve(rows, "anti-thrust, contact", RED_LINE, true, |r| r.sides[1].contact_friction),
                ],
            },
        ),
        (
            "friction_work".to_string(),
            CrankChart {
                title: "Cumulative skirt friction work, thrust + anti-thrust".to_string(),
                y_label: "friction work, J".to_string(),
                curves: vec![
                    curve(rows, "hydrodynamic", BLUE_LINE, false, both(|s| s.work_hydro)),
                    curve(rows, "contact", RED_LINE, false, both(|s| s.work_contact)),
                    curve(rows, "total", TOTAL_LINE, false, both(|s| s.work_hydro + s.work_contact)),
                ],
            },
        ),
        (
            "min_gap".to_string(),
            CrankChart {
                title: "Minimum gap".to_string(),
                y_label: "minimum gap, um".to_string(),
                curves: vec![
                    curve(rows, "thrust", GREEN_LINE, false, |r| r.sides[0].min_gap * UM_PER_M),
                    curve(rows, "anti-thrust", ORANGE_LINE, false, |r| r.sides[1].min_gap * UM_PER_M),
                ],
            },
        ),
        (
            "wetted_area".to_string(),
            CrankChart {
                title: "Wetted skirt area".to_string(),
                y_label: "wetted area, mm^2".to_string(),
                curves: vec![
                    curve(rows, "thrust", GREEN_LINE, false, |r| r.sides[0].wetted_area * MM2_PER_M2),
                    curve(rows, "anti-thrust", ORANGE_LINE, false, |r| r.sides[1].wetted_area * MM2_PER_M2),
                ],
            },
        ),
        (
            "dh_over_h".to_string(),
            CrankChart {
                title: "Largest dh/h per integrator step (Eq. 5.31)".to_string(),
                y_label: "dh/h, %".to_string(),
                curves: vec![curve(rows, "both sides", BLUE_LINE, false, |r| 100.0 * r.dh_over_h)],
            },
        ),
    ]
}

/// Human name of a snapshot's side and crank angle, for captions.
fn snapshot_caption(snapshot: &Snapshot) -> String {
    let side = match snapshot.side.name() {
        "thrust" => "thrust side",
        _ => "anti-thrust side",
    };
    format!("{side}, {} deg CA", ca_label(snapshot.ca_deg))
}

/// The two maps of a snapshot, with their file stems.
fn snapshot_maps(snapshot: &Snapshot) -> [(String, FieldMap<'_>); 2] {
    let stem = snapshot_stem(snapshot);
    let caption = snapshot_caption(snapshot);
    [
        (
            format!("gap_map_{stem}"),
            FieldMap {
                title: format!("Gap, {caption}"),
                scale_label: "gap, um".to_string(),
                snapshot,
                values: snapshot.gap.iter().map(|h| h * UM_PER_M).collect(),
                scale: ColourScale::Viridis,
            },
        ),
        (
            format!("pressure_map_{stem}"),
            FieldMap {
                title: format!("Film pressure, {caption}"),
                scale_label: "film pressure, MPa".to_string(),
                snapshot,
                values: snapshot.pressure.iter().map(|p| p * MPA_PER_PA).collect(),
                scale: ColourScale::Inferno,
            },
        ),
    ]
}

/// Writes the pictures of a cycle into `dir` (created if missing), each in
/// every one of `formats` (`"svg"`, `"png"`), and returns the files written:
///
/// * `eccentricity`: e_t and e_b against crank angle (thesis Fig. 4.x);
/// * `friction_force`: friction force of both sides summed, hydrodynamic,
///   contact and total (Figs. 4.18-4.19);
/// * `friction_force_sides`: the same per side (thrust solid, anti-thrust dashed);
/// * `friction_work`: cumulative friction work, hydrodynamic, contact and
///   total (Fig. 4.20);
/// * `min_gap`: minimum gap per side (Fig. 4.4);
/// * `wetted_area`: wetted area per side (Fig. 4.16);
/// * `dh_over_h`: the largest relative change of the film thickness per
///   integrator step, in percent (Fig. 5.5);
/// * per snapshot, `gap_map_<side>_<ca>deg` and `pressure_map_<side>_<ca>deg`:
///   heat maps of the gap and the film pressure over the side, z from the
///   skirt top downwards on the vertical axis, arc position s across, with a
///   colour bar (Figs. 4.14-4.15).
///
/// Crank-angle axes run 0..720 deg with ticks every 90 deg. An unknown
/// format is an error before anything is drawn; a table without rows has
/// nothing to plot and is an error too.
pub fn write_plots(dir: &Path, result: &CycleResult, formats: &[&str]) -> Result<Vec<PathBuf>> {
    let mut chosen = Vec::new();
    for name in formats {
        let format = Format::parse(name)?;
        if !chosen.contains(&format) {
            chosen.push(format);
        }
    }
    if chosen.is_empty() {
        return Ok(Vec::new());
    }
    if result.rows.is_empty() {
        bail!("the cycle has no output rows to plot");
    }
    for snapshot in &result.snapshots {
        check_snapshot(snapshot)?;
    }
    register_font()?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;

    let mut pictures: Vec<(String, Picture<'_>, (u32, u32))> =
        crank_charts(&result.rows).into_iter().map(|(stem, chart)| (stem, Picture::Crank(chart), CHART_SIZE)).collect();
    let mut seen = HashSet::new();
    for snapshot in &result.snapshots {
        if seen.insert(snapshot_stem(snapshot)) {
            for (stem, map) in snapshot_maps(snapshot) {
                pictures.push((stem, Picture::Map(map), MAP_SIZE));
            }
        }
    }

    let mut written = Vec::new();
    for (stem, picture, size) in &pictures {
        for &format in &chosen {
            let path = dir.join(format!("{stem}.{}", format.extension()));
            draw_to(picture, &path, format, *size)?;
            written.push(path);
        }
    }
    Ok(written)
}

impl Drawing for Picture<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        match self {
            Picture::Crank(chart) => draw_crank_chart(root, chart),
            Picture::Map(map) => draw_field_map(root, map),
        }
    }
}

/// Smallest and largest finite value, or `None` if there is none.
fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values.into_iter().filter(|v| v.is_finite()).fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Widens a range that is a single value, so it can be drawn.
fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi > lo {
        (lo, hi)
    } else {
        let m = (lo.abs() * 0.01).max(1e-6);
        (lo - m, hi + m)
    }
}

fn draw_crank_chart<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, chart: &CrankChart) -> Result<()> {
    let (lo, hi) = finite_range(chart.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1))).unwrap_or((0.0, 1.0));
    let (lo, hi) = widen(lo, hi);
    let pad = 0.05 * (hi - lo);
    let (y0, y1) = (lo - pad, hi + pad);
    let mut ctx = ChartBuilder::on(root)
        .caption(&chart.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(CrankAxis, y0..y1)
        .map_err(|e| anyhow!("{e}"))?;
    let x_fmt = |v: &f64| format!("{v:.0}");
    let y_fmt = |v: &f64| tick_label(*v);
    ctx.configure_mesh()
        .y_labels(8)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(RGBColor(220, 220, 220))
        .light_line_style(RGBColor(242, 242, 242))
        .x_desc("crank angle, deg")
        .y_desc(chart.y_label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    if y0 < 0.0 && y1 > 0.0 {
        ctx.draw_series(LineSeries::new([(0.0, 0.0), (720.0, 0.0)], RGBColor(150, 150, 150).stroke_width(1)))
            .map_err(|e| anyhow!("{e}"))?;
    }
    for c in &chart.curves {
        let style = c.color.stroke_width(2);
        let pts: Vec<(f64, f64)> = c.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
        if c.dashed {
            ctx.draw_series(DashedLineSeries::new(pts, 8, 5, style))
                .map_err(|e| anyhow!("{e}"))?
                .label(c.label.as_str())
                .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 24, y)], 8, 5, style));
        } else {
            ctx.draw_series(LineSeries::new(pts, style))
                .map_err(|e| anyhow!("{e}"))?
                .label(c.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        }
    }
    ctx.configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// Cell edges around nodes at `x` (sorted either way): midway between
/// neighbours, the end nodes' cells ending at the nodes themselves.
fn cell_edges(x: &[f64]) -> Vec<(f64, f64)> {
    let n = x.len();
    (0..n)
        .map(|i| {
            let a = if i == 0 { x[0] } else { 0.5 * (x[i - 1] + x[i]) };
            let b = if i + 1 == n { x[n - 1] } else { 0.5 * (x[i] + x[i + 1]) };
            (a.min(b), a.max(b))
        })
        .collect()
}

fn draw_field_map<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, map: &FieldMap<'_>) -> Result<()> {
    let snap = map.snapshot;
    let z_mm: Vec<f64> = snap.z.iter().map(|z| z * MM_PER_M).collect();
    let s_mm: Vec<f64> = snap.s.iter().map(|s| s * MM_PER_M).collect();
    let (z0, z1) = widen_extent(finite_range(z_mm.iter().copied()));
    let (s0, s1) = widen_extent(finite_range(s_mm.iter().copied()));
    let (v0, v1) = finite_range(map.values.iter().copied()).unwrap_or((0.0, 1.0));
    let (v0, v1) = widen(v0, v1);

    let body = root.titled(&map.title, ("sans-serif", 20)).map_err(|e| anyhow!("{e}"))?;
    let width = body.dim_in_pixel().0 as i32;
    let (plot_area, bar_area) = body.split_horizontally(width - 130);

    // The vertical axis carries -z so that the skirt top (z = 0) is at the
    // top; its labels show z.
    let mut ctx = ChartBuilder::on(&plot_area)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(s0..s1, -z1..-z0)
        .map_err(|e| anyhow!("{e}"))?;
    let x_fmt = |v: &f64| tick_label(*v);
    let y_fmt = |v: &f64| tick_label(-*v);
    ctx.configure_mesh()
        .disable_mesh()
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_desc("s, arc from the side's centre, mm")
        .y_desc("z, from the skirt top, mm")
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    let z_cells = cell_edges(&z_mm);
    let s_cells = cell_edges(&s_mm);
    let no_value = RGBColor(190, 190, 190);
    let cells = (0..snap.ny).flat_map(|j| (0..snap.nx).map(move |i| (i, j))).map(|(i, j)| {
        let v = map.values[j * snap.nx + i];
        let color = if v.is_finite() { map.scale.at((v - v0) / (v1 - v0)) } else { no_value };
        let (za, zb) = z_cells[i];
        let (sa, sb) = s_cells[j];
        Rectangle::new([(sa, -za), (sb, -zb)], color.filled())
    });
    ctx.draw_series(cells).map_err(|e| anyhow!("{e}"))?;

    // Colour bar: the same vertical margins as the map, the scale on its right.
    let mut bar = ChartBuilder::on(&bar_area)
        .margin(12)
        .margin_left(4)
        .x_label_area_size(45)
        .right_y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, v0..v1)
        .map_err(|e| anyhow!("{e}"))?;
    let v_fmt = |v: &f64| tick_label(*v);
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(8)
        .y_label_formatter(&v_fmt)
        .y_desc(map.scale_label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    const BANDS: usize = 128;
    let band = (v1 - v0) / BANDS as f64;
    bar.draw_series((0..BANDS).map(|k| {
        let a = v0 + k as f64 * band;
        let color = map.scale.at((k as f64 + 0.5) / BANDS as f64);
        Rectangle::new([(0.0, a), (1.0, a + band)], color.filled())
    }))
    .map_err(|e| anyhow!("{e}"))?;
    bar.draw_series(std::iter::once(Rectangle::new([(0.0, v0), (1.0, v1)], BLACK.stroke_width(1))))
        .map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// A coordinate extent to draw over: the data's, widened if a single value.
fn widen_extent(range: Option<(f64, f64)>) -> (f64, f64) {
    let (lo, hi) = range.unwrap_or((0.0, 1.0));
    widen(lo, hi)
}

#[cfg(test)]
mod tests {
    use std::collections::HashSet;

    use super::*;
    use crate::output::cycle::tests::synthetic;

    #[test]
    fn plots_are_valid_svg_and_png() {
        let dir = tempfile::tempdir().unwrap();
        let result = synthetic();
        let files = write_plots(&dir.path().join("plots"), &result, &["svg", "png"]).unwrap();
        let names: HashSet<String> =
            files.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
        let stems = [
            "eccentricity",
            "friction_force",
            "friction_force_sides",
            "friction_work",
            "min_gap",
            "wetted_area",
            "dh_over_h",
            "gap_map_thrust_360deg",
            "pressure_map_thrust_360deg",
            "gap_map_antithrust_372.5deg",
            "pressure_map_antithrust_372.5deg",
        ];
        assert_eq!(files.len(), 2 * stems.len());
        for stem in stems {
            for ext in ["svg", "png"] {
                assert!(names.contains(&format!("{stem}.{ext}")), "missing {stem}.{ext}");
            }
        }
        for path in &files {
            let bytes = std::fs::read(path).unwrap();
            assert!(bytes.len() > 5_000, "{} has only {} bytes", path.display(), bytes.len());
            match path.extension().unwrap().to_str().unwrap() {
                "svg" => {
                    let text = String::from_utf8(bytes).unwrap();
                    let head = text.trim_start();
                    assert!(head.starts_with("<svg") || head.starts_with("<?xml"), "{}", path.display());
                    assert!(text.trim_end().ends_with("</svg>"), "{}", path.display());
                    assert!(text.contains("<text"), "{} has no text", path.display());
                    if path.file_name().unwrap().to_string_lossy().contains("_map_") {
                        // One cell per node plus the colour bar's bands.
                        assert!(text.matches("<rect").count() >= 6 * 4 + 128, "{}", path.display());
                    } else {
                        assert!(text.contains("<polyline") || text.contains("<path"), "{}", path.display());
                    }
                }
                "png" => assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display()),
                other => panic!("unexpected extension {other}"),
            }
        }
        // The crank-angle axis is labelled every 90 deg.
        let svg = std::fs::read_to_string(dir.path().join("plots/eccentricity.svg")).unwrap();
        let texts: Vec<&str> = svg
            .split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim()))
            .collect();
        for tick in ["0", "90", "180", "270", "360", "450", "540", "630", "720", "crank angle, deg"] {
            assert!(texts.contains(&tick), "no label {tick} in {texts:?}");
        }
        assert!(!texts.contains(&"100"), "ticks every 90 deg, not 100: {texts:?}");
    }

    #[test]
    fn plot_formats_are_checked_and_deduplicated() {
        let dir = tempfile::tempdir().unwrap();
        let result = synthetic();
        let err = write_plots(dir.path(), &result, &["svg", "pdf"]).unwrap_err().to_string();
        assert!(err.contains("pdf"), "{err}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing drawn before the check");
        let files = write_plots(dir.path(), &result, &["SVG", "svg"]).unwrap();
        assert_eq!(files.len(), 11);
        assert!(write_plots(dir.path(), &result, &[]).unwrap().is_empty());
        let empty = CycleResult { rows: Vec::new(), ..result };
        assert!(write_plots(dir.path(), &empty, &["svg"]).is_err());
    }

    #[test]
    fn colour_scales_run_between_their_ends() {
        assert_eq!(ColourScale::Viridis.at(0.0), RGBColor(68, 1, 84));
        assert_eq!(ColourScale::Viridis.at(1.0), RGBColor(253, 231, 37));
        assert_eq!(ColourScale::Inferno.at(-3.0), RGBColor(0, 0, 4));
        assert_eq!(ColourScale::Inferno.at(7.0), RGBColor(252, 255, 164));
        assert_eq!(ColourScale::Viridis.at(f64::NAN), RGBColor(68, 1, 84));
        assert_eq!(ca_label(372.50000000000006), "372.5");
        assert_eq!(ca_label(-0.0), "0");
        assert_eq!(cell_edges(&[0.0, 1.0, 3.0]), [(0.0, 0.5), (0.5, 2.0), (2.0, 3.0)]);
    }
}
