//! PNG histograms with plotters. plotters draws text with ab_glyph, which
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
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| DatasetError::io(dir, e))?;
    let tmp = dir.join(format!(
        ".tmp-{}",
        path.file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("plot.png")
    ));
    draw(&tmp, h).map_err(|e| DatasetError::format(path, format!("drawing the histogram: {e}")))?;
    std::fs::rename(&tmp, path).map_err(|e| DatasetError::io(path, e))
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
