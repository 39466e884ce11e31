//! Pictures of a one-at-a-time sweep's sensitivity table:
//!
//! * `sensitivity`: friction work per cycle against percent of each
//!   parameter's range, one line per parameter, beside the change relative
//!   to the base case (the thesis's Fig. 4.39);
//! * `tornado`: per parameter, ranked, the change at the 0 % and at the
//!   100 % end of its range;
//! * `friction_<n>_<label>`: per parameter, friction work total,
//!   hydrodynamic and contact against its value (Figs. 4.8, 4.10, 4.21,
//!   4.27, 4.33, 4.35), against percent of range for a text parameter.
//!
//! Line charts go through [`crate::plot::render`]; the tornado chart is drawn
//! here with the same bundled font.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use pfric_sweep::{AxisEffect, Sensitivity};

use crate::plot::{draw_to, render, Drawing, Format, LineChart, Series};

/// `friction_3_oil grade` -> `friction_3_oil-grade`: file-name safe.
fn slug(label: &str) -> String {
    let s: String =
        label.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' || c == '_' { c } else { '-' }).collect();
    let s = s.trim_matches('-').to_string();
    if s.is_empty() {
        "axis".into()
    } else {
        s
    }
}

/// Whether the positive values of totals span more than two decades (a
/// rigid skirt pressed onto the liner can give friction work 10^4 times the
/// base), in which case the chart's y axis is drawn logarithmic.
fn wide_spread(totals: &[Series]) -> bool {
    let ys = totals.iter().flat_map(|s| s.points.iter().map(|p| p.1)).filter(|y| y.is_finite() && *y > 0.0);
    let (lo, hi) = ys.fold((f64::INFINITY, 0.0f64), |(lo, hi), y| (lo.min(y), hi.max(y)));
    hi > 100.0 * lo
}

fn plottable(chart: &LineChart) -> bool {
    chart.series.iter().any(|s| s.points.iter().any(|(x, y)| x.is_finite() && y.is_finite()))
}

/// The Fig. 4.39 panels.
fn overview(s: &Sensitivity) -> Vec<LineChart> {
    let series = |f: &dyn Fn(&pfric_sweep::Step) -> Option<f64>| {
        s.axes
            .iter()
            .map(|a| Series {
                label: a.label.clone(),
                points: a.steps.iter().filter_map(|st| f(st).map(|y| (st.percent_of_range, y))).collect(),
            })
            .collect::<Vec<_>>()
    };
    let mut absolute = LineChart {
        title: "Friction work over each parameter's range".into(),
        x_label: "percent of range (%)".into(),
        y_label: format!("friction work per cycle ({})", s.measure.unit),
        series: series(&|st| st.point.total),
        ..LineChart::default()
    };
    absolute.log_y = wide_spread(&absolute.series);
    vec![
        absolute,
        LineChart {
            title: "Change relative to the base case".into(),
            x_label: "percent of range (%)".into(),
            y_label: "change of friction work (%)".into(),
            series: series(&|st| st.point.change_pct),
            ..LineChart::default()
        },
    ]
}

/// Per-axis friction work split hydrodynamic / contact.
fn axis_chart(s: &Sensitivity, a: &AxisEffect) -> LineChart {
    let numeric = a.steps.iter().all(|st| st.number.is_some());
    let x = |st: &pfric_sweep::Step| if numeric { st.number.unwrap_or(f64::NAN) } else { st.percent_of_range };
    let mut series = vec![Series {
        label: "total".into(),
        points: a.steps.iter().filter_map(|st| st.point.total.map(|y| (x(st), y))).collect(),
    }];
    let names = ["hydrodynamic", "contact"];
    for (i, part) in s.measure.parts.iter().enumerate() {
        series.push(Series {
            label: names.get(i).map_or(part.clone(), |n| n.to_string()),
            points: a.steps.iter().filter_map(|st| st.point.parts[i].map(|y| (x(st), y))).collect(),
        });
    }
    let x_label = if numeric {
        format!("{} ({})", a.label, a.key)
    } else {
        let ends = match (a.steps.first(), a.steps.last()) {
            (Some(f), Some(l)) => format!(": 0 % = {}, 100 % = {}", f.value, l.value),
            _ => String::new(),
        };
        format!("{}{ends} (percent of range)", a.label)
    };
    let mut chart = LineChart {
        title: format!("Friction work against {}", a.label),
        x_label,
        y_label: format!("friction work per cycle ({})", s.measure.unit),
        series,
        ..LineChart::default()
    };
    chart.log_y = wide_spread(&chart.series[..1]);
    chart
}

/// Free band above the rows for the legend, in rows.
const LEGEND_BAND: f64 = 0.8;
const LOW: RGBColor = RGBColor(31, 119, 180);
const HIGH: RGBColor = RGBColor(255, 127, 14);

/// The tornado chart: one row per axis (rank 1 on top), bars from zero to
/// the change at the 0 % (upper half) and 100 % (lower half) end.
fn draw_tornado<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, s: &Sensitivity) -> Result<()> {
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let rows: Vec<(&str, Option<f64>, Option<f64>)> = s
        .axes
        .iter()
        .map(|a| {
            (
                a.label.as_str(),
                a.steps.first().and_then(|st| st.point.change_pct),
                a.steps.last().and_then(|st| st.point.change_pct),
            )
        })
        .collect();
    let n = rows.len().max(1) as f64;
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for (_, a, b) in &rows {
        for v in [a, b].into_iter().flatten() {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    let pad = ((hi - lo) * 0.08).max(1.0);
    let mut chart = ChartBuilder::on(root)
        .caption("Change of friction work at the ends of each range", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(170)
        .build_cartesian_2d((lo - pad)..(hi + pad), 0.0..(n + LEGEND_BAND))
        .map_err(|e| anyhow!("{e}"))?;
    let fmt = |v: &f64| format!("{v:.0}");
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(0)
        .x_labels(10)
        .x_label_formatter(&fmt)
        .x_desc("change relative to the base case (%)")
        .light_line_style(RGBColor(238, 238, 238))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    // Row i (rank i + 1) spans y in [n - i - 1, n - i].
    let top = |i: usize| n - i as f64;
    let mut low_bars = Vec::new();
    let mut high_bars = Vec::new();
    for (i, (_, a, b)) in rows.iter().enumerate() {
        let y = top(i);
        if let Some(a) = a {
            low_bars.push(Rectangle::new([(0.0, y - 0.15), (*a, y - 0.5)], LOW.filled()));
        }
        if let Some(b) = b {
            high_bars.push(Rectangle::new([(0.0, y - 0.5), (*b, y - 0.85)], HIGH.filled()));
        }
    }
    chart
        .draw_series(low_bars)
        .map_err(|e| anyhow!("{e}"))?
        .label("0 % of range")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], LOW.filled()));
    chart
        .draw_series(high_bars)
        .map_err(|e| anyhow!("{e}"))?
        .label("100 % of range")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], HIGH.filled()));
    chart
        .draw_series(std::iter::once(PathElement::new(vec![(0.0, 0.0), (0.0, n)], BLACK.stroke_width(1))))
        .map_err(|e| anyhow!("{e}"))?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    // Parameter names left of the plot, centred on their rows.
    let style = TextStyle::from(("sans-serif", 15).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
    for (i, (label, _, _)) in rows.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(lo - pad, top(i) - 0.5));
        root.draw(&Text::new(format!("{}. {label}", i + 1), (px - 8, py), style.clone()))
            .map_err(|e| anyhow!("{e}"))?;
    }
    Ok(())
}

/// The tornado chart of a sensitivity table, as a picture.
struct Tornado<'a>(&'a Sensitivity);

impl Drawing for Tornado<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        draw_tornado(root, self.0)
    }
}

fn tornado(path: &Path, s: &Sensitivity, size: (u32, u32)) -> Result<()> {
    draw_to(&Tornado(s), path, Format::from_path(path)?, size)
}

/// Writes the pictures in each of `formats` (`svg`, `png`) into `dir`. A
/// picture with nothing to draw (every run of it failed) is left out.
pub fn write_sensitivity_plots(dir: &Path, s: &Sensitivity, formats: &[String]) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let panels = overview(s);
    let has_change = s.axes.iter().any(|a| a.steps.iter().any(|st| st.point.change_pct.is_some()));
    for ext in formats {
        if plottable(&panels[0]) {
            let path = dir.join(format!("sensitivity.{ext}"));
            let charts = if has_change { &panels[..] } else { &panels[..1] };
            render(charts, &path, (700 * charts.len() as u32, 560))?;
            written.push(path);
        }
        if has_change {
            let path = dir.join(format!("tornado.{ext}"));
            let rows = s.axes.len().max(1) as f64 + LEGEND_BAND;
            tornado(&path, s, (900, 120 + (70.0 * rows) as u32))?;
            written.push(path);
        }
        for a in &s.axes {
            let chart = axis_chart(s, a);
            if plottable(&chart) {
                let path = dir.join(format!("friction_{}_{}.{ext}", a.axis + 1, slug(&a.label)));
                render(&[chart], &path, (800, 560))?;
                written.push(path);
            }
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_are_file_name_safe() {
        assert_eq!(slug("oil grade"), "oil-grade");
        assert_eq!(slug("skirt.waviness_um"), "skirt.waviness_um");
        assert_eq!(slug("x^2 -> x^8"), "x-2----x-8");
        assert_eq!(slug("%%"), "axis");
    }
}
