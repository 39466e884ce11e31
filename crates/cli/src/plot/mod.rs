//! The one picture backend of pfric: every picture (the cycle's charts and
//! maps, the sweep's and the report's charts, the oil's curves) is drawn by
//! [`draw_to`] in one of the [`Format`]s, from the one `--formats` list
//! ([`picture_formats`]).
//!
//! A [`Drawing`] is anything that draws itself onto a plotters drawing area
//! of either backend. The common one is here: a [`LineChart`] is a title,
//! axis labels, optional log axes and several labelled [`Series`]; [`render`]
//! draws one or more charts side by side into a file whose extension picks
//! the backend (`.svg` vector, `.png` bitmap). The crank-angle charts and
//! field maps of a cycle (`crate::output::cycle`) and the tornado chart of a
//! sweep (`crate::plot::sweep`) are Drawings of their own.
//! Text uses the DejaVu Sans font shipped in `assets/fonts/` (registered once
//! with plotters' `ab_glyph` loader, so no system font is needed).

pub mod cycle;
pub(crate) mod sweep;
pub mod vtk;

use std::path::Path;

use anyhow::{anyhow, bail, Context};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");

/// One labelled curve.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points, drawn in order.
    pub points: Vec<(f64, f64)>,
}

/// One chart panel.
#[derive(Debug, Clone, Default)]
pub struct LineChart {
    /// Caption above the plot.
    pub title: String,
    /// x-axis description.
    pub x_label: String,
    /// y-axis description.
    pub y_label: String,
    /// Logarithmic x axis (non-positive x are dropped).
    pub log_x: bool,
    /// Logarithmic y axis (non-positive y are dropped).
    pub log_y: bool,
    /// Curves.
    pub series: Vec<Series>,
}

/// Output format, from the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics.
    Svg,
    /// Portable network graphics.
    Png,
}

impl Format {
    /// `svg` or `png` (case-insensitive, an optional leading dot), as the
    /// `--formats` lists give them.
    pub fn parse(name: &str) -> anyhow::Result<Self> {
        match name.trim_start_matches('.').to_ascii_lowercase().as_str() {
            "svg" => Ok(Format::Svg),
            "png" => Ok(Format::Png),
            other => bail!("unknown picture format `{other}`; expected svg or png"),
        }
    }

    /// File extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }

    /// `.svg` or `.png` (case-insensitive); anything else is an error.
    pub fn from_path(path: &Path) -> anyhow::Result<Self> {
        match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => bail!("plot file {} must end in .svg or .png", path.display()),
        }
    }
}

pub(crate) fn register_font() -> anyhow::Result<()> {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        bail!("the bundled font assets/fonts/DejaVuSans.ttf could not be loaded")
    }
}

/// A picture: draws itself onto a drawing area of either backend.
pub(crate) trait Drawing {
    /// Draws onto `root` (the whole picture).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()>;
}

/// The picture backend: draws `picture` into `path` as `format`, `size`
/// pixels; an error names the file.
pub(crate) fn draw_to(picture: &impl Drawing, path: &Path, format: Format, size: (u32, u32)) -> anyhow::Result<()> {
    register_font()?;
    match format {
        Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            picture.draw(&root).with_context(|| format!("drawing {}", path.display()))?;
            root.present().map_err(|e| anyhow!("writing {}: {e}", path.display()))?;
        }
        Format::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            picture.draw(&root).with_context(|| format!("drawing {}", path.display()))?;
            root.present().map_err(|e| anyhow!("writing {}: {e}", path.display()))?;
        }
    }
    // plotters reports some write failures only on drop: check the file exists.
    std::fs::metadata(path).with_context(|| format!("picture {} was not written", path.display()))?;
    Ok(())
}

/// Line charts side by side.
struct Charts<'a>(&'a [LineChart]);

impl Drawing for Charts<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        draw_all(root, self.0)
    }
}

/// Draws `charts` side by side into `path` (`size` pixels overall).
pub fn render(charts: &[LineChart], path: &Path, size: (u32, u32)) -> anyhow::Result<()> {
    if charts.is_empty() {
        bail!("nothing to plot");
    }
    let format = Format::from_path(path)?;
    // A chart with nothing to draw is the caller's mistake, not the file's.
    for chart in charts {
        ranges(chart)?;
    }
    draw_to(&Charts(charts), path, format, size)
}

fn draw_all<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, charts: &[LineChart]) -> anyhow::Result<()> {
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let panels = root.split_evenly((1, charts.len()));
    for (panel, chart) in panels.iter().zip(charts) {
        let (xr, yr) = ranges(chart)?;
        match (chart.log_x, chart.log_y) {
            (false, false) => draw(panel, chart, xr.0..xr.1, yr.0..yr.1)?,
            (true, false) => draw(panel, chart, (xr.0..xr.1).log_scale(), yr.0..yr.1)?,
            (false, true) => draw(panel, chart, xr.0..xr.1, (yr.0..yr.1).log_scale())?,
            (true, true) => draw(panel, chart, (xr.0..xr.1).log_scale(), (yr.0..yr.1).log_scale())?,
        }
    }
    Ok(())
}

fn usable(chart: &LineChart, (x, y): (f64, f64)) -> bool {
    x.is_finite() && y.is_finite() && (!chart.log_x || x > 0.0) && (!chart.log_y || y > 0.0)
}

/// Data ranges, padded 5 % on linear axes and to whole decades' fractions on log axes.
fn ranges(chart: &LineChart) -> anyhow::Result<((f64, f64), (f64, f64))> {
    let pts = chart.series.iter().flat_map(|s| s.points.iter().copied()).filter(|&p| usable(chart, p));
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        bail!("chart `{}` has no plottable points", chart.title);
    }
    let pad = |lo: f64, hi: f64, log: bool| {
        if log {
            let (a, b) = (lo.log10(), hi.log10());
            let m = ((b - a) * 0.05).max(0.05);
            (10f64.powf(a - m), 10f64.powf(b + m))
        } else {
            let m = ((hi - lo) * 0.05).max(1e-12 * hi.abs().max(1.0));
            (lo - m, hi + m)
        }
    };
    Ok((pad(x0, x1, chart.log_x), pad(y0, y1, chart.log_y)))
}

/// Distinct, print-safe line colours (the "tab10" set).
const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Compact tick text: 1e6 rather than 1000000.0, 0.5 rather than 0.500.
fn tick_label(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".to_string()
    } else if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}

fn draw<DB, X, Y>(area: &DrawingArea<DB, Shift>, chart: &LineChart, x: X, y: Y) -> anyhow::Result<()>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x, y)
        .map_err(|e| anyhow!("{e}"))?;
    let x_fmt = |v: &f64| tick_label(*v);
    let y_fmt = |v: &f64| tick_label(*v);
    ctx.configure_mesh()
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .light_line_style(RGBColor(238, 238, 238))
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    for (i, s) in chart.series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|&p| usable(chart, p)).collect();
        ctx.draw_series(LineSeries::new(pts, color.stroke_width(2)))
            .map_err(|e| anyhow!("{e}"))?
            .label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    if chart.series.iter().any(|s| !s.label.is_empty()) {
        ctx.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
    }
    Ok(())
}

/// Checks a `--formats` list (svg, png; case and a leading dot ignored),
/// drops empty entries and repeats; the names are the formats' extensions.
pub(crate) fn picture_formats(formats: &[String]) -> anyhow::Result<Vec<String>> {
    let mut out: Vec<String> = Vec::new();
    for f in formats.iter().map(|f| f.trim()).filter(|f| !f.trim_start_matches('.').is_empty()) {
        let name = Format::parse(f).map_err(|e| anyhow!("--formats: {e}"))?.extension().to_string();
        if !out.contains(&name) {
            out.push(name)
        }
    }
    Ok(out)
}
