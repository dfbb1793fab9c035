//! PNG charts for reports with plotters: the dataset report's histograms
//! and line charts (the training curve of `trafficloop train`). plotters
//! draws text with ab_glyph, which
//! needs a TrueType font registered once: `TRAFFICLOOP_FONT` (a .ttf path)
//! or DejaVu Sans from the usual system locations.

use crate::error::{DatasetError, Result};
use crate::report::Histogram;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

const FONT_PATHS: [&str; 3] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

/// Registers the font (once); the error says how to get one.
pub fn font_ready() -> std::result::Result<(), String> {
    static READY: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    READY
        .get_or_init(|| {
            let mut paths: Vec<String> = std::env::var("TRAFFICLOOP_FONT").into_iter().collect();
            paths.extend(FONT_PATHS.iter().map(|s| s.to_string()));
            let bytes = paths
                .iter()
                .find_map(|p| std::fs::read(p).ok())
                .ok_or_else(|| {
                    format!(
                        "no TrueType font found (tried {}); install fonts-dejavu-core or set TRAFFICLOOP_FONT to a .ttf file",
                        paths.join(", ")
                    )
                })?;
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
                .map_err(|_| "the font file does not parse as TrueType".to_string())
        })
        .clone()
}

/// Draws a histogram to `path` (written beside it, then renamed into place).
pub fn histogram_png(path: &Path, h: &Histogram) -> Result<()> {
    write_png(path, |tmp| draw(tmp, h))
}

/// One line of a [`line_chart_png`]: a label and its (x, y) points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points in x order.
    pub points: Vec<(f64, f64)>,
}

/// A chart of lines sharing one x axis, in stacked panels so series of
/// different units each get their own y axis.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Title above the chart.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// Panels, top to bottom: y label and series.
    pub panels: Vec<(String, Vec<Series>)>,
    /// A vertical line across every panel at this x, with its legend label
    /// (e.g. the in-distribution value of a swept parameter).
    pub marker: Option<(f64, String)>,
}

/// Draws a line chart to `path` (written beside it, then renamed into place).
pub fn line_chart_png(path: &Path, chart: &LineChart) -> Result<()> {
    write_png(path, |tmp| draw_lines(tmp, chart))
}

fn write_png(
    path: &Path,
    draw: impl FnOnce(&Path) -> std::result::Result<(), Box<dyn std::error::Error>>,
) -> Result<()> {
    font_ready().map_err(|e| DatasetError::format(path, e))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| DatasetError::io(dir, e))?;
    let tmp = dir.join(format!(
        ".tmp-{}",
        path.file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("plot.png")
    ));
    draw(&tmp).map_err(|e| DatasetError::format(path, format!("drawing the chart: {e}")))?;
    std::fs::rename(&tmp, path).map_err(|e| DatasetError::io(path, e))
}

const COLORS: [RGBColor; 4] = [BLUE, RED, GREEN, MAGENTA];

fn draw_lines(path: &Path, c: &LineChart) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let height = 40 + 360 * c.panels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (900, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(&c.title, ("sans-serif", 24))?;
    let areas = root.split_evenly((c.panels.len().max(1), 1));
    let all = || {
        c.panels
            .iter()
            .flat_map(|(_, s)| s.iter())
            .flat_map(|s| s.points.iter())
    };
    let x_max = all().map(|p| p.0).fold(1.0_f64, f64::max);
    let x_min = all().map(|p| p.0).fold(x_max, f64::min).min(x_max - 1.0);
    let x_pad = (x_max - x_min) * 0.04;
    for (area, (y_label, series)) in areas.iter().zip(&c.panels) {
        let ys = || {
            series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.1))
                .filter(|y| y.is_finite())
        };
        let (lo, hi) = (
            ys().fold(f64::INFINITY, f64::min),
            ys().fold(f64::NEG_INFINITY, f64::max),
        );
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = ((hi - lo) * 0.08).max(1e-6);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x_min - x_pad)..(x_max + x_pad), (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc(c.x_label.as_str())
            .y_desc(y_label.as_str())
            .draw()?;
        if let Some((x, label)) = &c.marker {
            let grey = RGBColor(120, 120, 120);
            chart
                .draw_series(LineSeries::new(
                    [(*x, lo - pad), (*x, hi + pad)],
                    grey.stroke_width(2),
                ))?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], grey.stroke_width(2))
                });
        }
        for (i, s) in series.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    color.stroke_width(2),
                ))?
                .label(s.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
            chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn draw(path: &Path, h: &Histogram) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let top = h.bins.iter().copied().max().unwrap_or(0).max(1);
    let w = h.max_range / h.bins.len() as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{} — {} states", h.label, h.count()),
            ("sans-serif", 24),
        )
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..h.max_range, 0u64..top + top / 20 + 1)?;
    chart
        .configure_mesh()
        .x_desc(h.label)
        .y_desc("states")
        .draw()?;
    chart.draw_series(h.bins.iter().enumerate().map(|(i, &c)| {
        let x0 = i as f64 * w;
        Rectangle::new([(x0, 0), (x0 + w * 0.95, c)], BLUE.mix(0.7).filled())
    }))?;
    root.present()?;
    Ok(())
}
