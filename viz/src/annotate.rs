//! What makes a snapshot readable on its own: a title (scenario, seed,
//! time), a legend naming every colour drawn (agents by kind, history,
//! ground truth, the predictor's modes) and a scale bar. Text needs a
//! TrueType font (`trafficloop_dataset::plot::font_ready`); without one the
//! scale bar is still drawn and the text is left out.

use crate::snapshot::Snapshot;
use crate::style::{self, Rgba};
use plotters::coord::Shift;
use plotters::prelude::*;
use trafficloop_core::AgentKind;

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

fn rgba(c: Rgba) -> RGBAColor {
    RGBAColor(c[0], c[1], c[2], c[3] as f64 / 255.0)
}

/// A legend entry: a filled box (agents) or a line (paths).
enum Swatch {
    Box(Rgba),
    Line(Rgba),
}

/// The legend of what `s` draws, in drawing order.
fn legend(s: &Snapshot<'_>) -> Vec<(String, Swatch)> {
    let mut out = Vec::new();
    let present: Vec<_> = s.tracks.iter().filter_map(|t| t.at(s.step)).collect();
    for kind in AgentKind::ALL {
        if present.iter().any(|a| a.kind == kind && !a.is_ego) {
            out.push((
                kind.as_str().to_string(),
                Swatch::Box(style::agent_color(kind, false)),
            ));
        }
    }
    if present.iter().any(|a| a.is_ego) {
        out.push((
            "ego".into(),
            Swatch::Box(style::agent_color(AgentKind::Vehicle, true)),
        ));
    }
    if !present.is_empty() {
        out.push(("observed history".into(), Swatch::Line(style::HISTORY)));
        if s.future_steps > 0 {
            out.push((
                "ground-truth future".into(),
                Swatch::Line(style::GROUND_TRUTH),
            ));
        }
    }
    if !s.forecasts.is_empty() {
        let who = s.predictor.clone().unwrap_or_else(|| "forecast".into());
        out.push((
            format!("{who}: most probable mode"),
            Swatch::Line(style::mode_color(0, 0.6)),
        ));
        if s.forecasts.iter().any(|f| f.modes.len() > 1) {
            out.push((
                format!("{who}: other modes"),
                Swatch::Line(style::mode_color(1, 0.2)),
            ));
        }
    }
    out
}

/// The longest 1-2-5 x 10^k length (m) at most `max_m`.
fn nice_length(max_m: f64) -> f64 {
    let k = max_m.log10().floor();
    let base = 10f64.powf(k);
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|f| f * base)
        .find(|&l| l <= max_m)
        .unwrap_or(base)
}

/// Draws the title, legend and scale bar of `s` onto `root`, whose scale is
/// `m_per_px` metres per pixel.
pub(crate) fn annotate(root: &Area<'_>, s: &Snapshot<'_>, m_per_px: f64) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let text = trafficloop_dataset::plot::font_ready().is_ok();
    let (w, h) = (s.width as i32, s.height as i32);
    let font = |size: i32| ("sans-serif", size).into_font().color(&BLACK);
    let panel = rgba([255, 255, 255, 215]);
    // Scale bar, bottom left.
    let len_m = nice_length((s.width as f64 / 5.0) * m_per_px);
    let len_px = (len_m / m_per_px).round() as i32;
    let (x0, y0) = (16, h - 16);
    root.draw(&Rectangle::new(
        [(x0 - 8, y0 - 30), (x0 + len_px + 8, y0 + 8)],
        panel.filled(),
    ))
    .map_err(|e| err(&e))?;
    for seg in [
        vec![(x0, y0), (x0 + len_px, y0)],
        vec![(x0, y0 - 5), (x0, y0 + 5)],
        vec![(x0 + len_px, y0 - 5), (x0 + len_px, y0 + 5)],
    ] {
        root.draw(&PathElement::new(seg, BLACK.stroke_width(2)))
            .map_err(|e| err(&e))?;
    }
    if !text {
        return Ok(());
    }
    let label = if len_m >= 1.0 {
        format!("{len_m:.0} m")
    } else {
        format!("{len_m} m")
    };
    root.draw(&Text::new(label, (x0, y0 - 26), font(16)))
        .map_err(|e| err(&e))?;
    // Title, top left.
    if let Some(title) = &s.title {
        let tw = (title.chars().count() as i32 * 9 + 16).min(w - 8);
        root.draw(&Rectangle::new([(4, 4), (4 + tw, 32)], panel.filled()))
            .map_err(|e| err(&e))?;
        root.draw(&Text::new(title.clone(), (12, 10), font(18)))
            .map_err(|e| err(&e))?;
    }
    // Legend, top right.
    let entries = legend(s);
    if entries.is_empty() {
        return Ok(());
    }
    let widest = entries
        .iter()
        .map(|(l, _)| l.chars().count())
        .max()
        .unwrap_or(0) as i32;
    let lw = 40 + widest * 8;
    let (lx, ly) = (w - lw - 8, 40);
    let lh = 10 + 20 * entries.len() as i32;
    root.draw(&Rectangle::new(
        [(lx, ly), (lx + lw, ly + lh)],
        panel.filled(),
    ))
    .map_err(|e| err(&e))?;
    root.draw(&Rectangle::new(
        [(lx, ly), (lx + lw, ly + lh)],
        BLACK.stroke_width(1),
    ))
    .map_err(|e| err(&e))?;
    for (i, (label, swatch)) in entries.into_iter().enumerate() {
        let y = ly + 14 + 20 * i as i32;
        match swatch {
            Swatch::Box(c) => root.draw(&Rectangle::new(
                [(lx + 8, y - 6), (lx + 24, y + 6)],
                rgba(c).filled(),
            )),
            Swatch::Line(c) => root.draw(&PathElement::new(
                vec![(lx + 6, y), (lx + 26, y)],
                rgba(c).stroke_width(3),
            )),
        }
        .map_err(|e| err(&e))?;
        root.draw(&Text::new(label, (lx + 32, y - 7), font(14)))
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn scale_bars_are_round_lengths() {
        assert_eq!(super::nice_length(37.0), 20.0);
        assert_eq!(super::nice_length(120.0), 100.0);
        assert_eq!(super::nice_length(6.0), 5.0);
        assert_eq!(super::nice_length(0.3), 0.2);
    }
}
