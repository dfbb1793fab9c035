//! The map as static data, and signal states over time.

use super::{color, pt};
use crate::layout;
use crate::rrd::RecordingBuilder;
use crate::style;
use rerun::components::{DrawOrder, Radius};
use rerun::{LineStrips2D, Points2D};
use std::collections::BTreeMap;
use trafficloop_core::map::{SignalId, SignalState};
use trafficloop_core::{Map, P2};
use trafficloop_rundir::log::SignalSample;

/// Draw orders: map below agents below forecasts.
pub(super) const MAP_ORDER: f32 = 0.0;

fn closed(poly: &[P2]) -> Vec<[f32; 2]> {
    let mut out: Vec<[f32; 2]> = poly.iter().map(pt).collect();
    if let Some(first) = out.first().copied() {
        out.push(first);
    }
    out
}

fn strips(
    path: rerun::EntityPath,
    b: &mut RecordingBuilder,
    lines: Vec<Vec<[f32; 2]>>,
    rgba: style::Rgba,
    radius: f32,
) {
    if lines.is_empty() {
        return;
    }
    b.log_static(
        path,
        &LineStrips2D::new(lines)
            .with_colors([color(rgba)])
            .with_radii([Radius::new_scene_units(radius)])
            .with_draw_order(DrawOrder::from(MAP_ORDER)),
    );
}

/// Logs lane centerlines (coloured by lane kind, labelled `lane <id>`), lane
/// boundaries, drivable-area outlines, crosswalks and stop lines, all static.
pub(super) fn log_map(b: &mut RecordingBuilder, map: &Map) {
    let lanes = map.lanes();
    if !lanes.is_empty() {
        b.log_static(
            layout::centerlines(),
            &LineStrips2D::new(
                lanes
                    .iter()
                    .map(|l| l.centerline.points().iter().map(pt).collect::<Vec<_>>()),
            )
            .with_colors(lanes.iter().map(|l| color(style::lane_color(l.kind))))
            .with_radii([Radius::new_scene_units(0.06)])
            .with_labels(lanes.iter().map(|l| format!("lane {}", l.id)))
            .with_show_labels(false)
            .with_draw_order(DrawOrder::from(MAP_ORDER + 0.3)),
        );
    }
    let bounds = lanes
        .iter()
        .flat_map(|l| {
            let (left, right) = l.boundaries();
            [left, right]
        })
        .map(|side| side.iter().map(pt).collect())
        .collect();
    strips(layout::boundaries(), b, bounds, style::BOUNDARY, 0.04);
    let areas = map.drivable_areas().iter().map(|a| closed(a)).collect();
    strips(layout::drivable_area(), b, areas, style::DRIVABLE, 0.05);
    let walks = map
        .crosswalks()
        .iter()
        .map(|c| closed(&c.polygon))
        .collect();
    strips(layout::crosswalks(), b, walks, style::CROSSWALK, 0.1);
    let stops = map
        .stop_lines()
        .iter()
        .map(|s| s.segment.iter().map(pt).collect())
        .collect();
    strips(layout::stop_lines(), b, stops, style::STOP_LINE, 0.15);
}

/// Logs each signal head as a coloured point labelled with its state, at the
/// steps where its state differs from the last one logged.
pub(super) fn log_signals(b: &mut RecordingBuilder, map: &Map, samples: &[SignalSample]) {
    let heads: BTreeMap<SignalId, P2> = map
        .signal_heads()
        .iter()
        .map(|h| (h.id, h.position))
        .collect();
    let mut ordered: Vec<&SignalSample> = samples.iter().collect();
    ordered.sort_by_key(|s| s.step);
    let mut last: BTreeMap<SignalId, SignalState> = BTreeMap::new();
    for sample in ordered {
        for &(id, state) in &sample.states {
            let Some(pos) = heads.get(&id) else { continue };
            if last.get(&id) == Some(&state) {
                continue;
            }
            last.insert(id, state);
            b.log(
                layout::signal(id),
                sample.step,
                &Points2D::new([pt(pos)])
                    .with_colors([color(style::signal_color(state))])
                    .with_radii([Radius::new_scene_units(0.8)])
                    .with_labels([style::signal_name(state)])
                    .with_draw_order(DrawOrder::from(MAP_ORDER + 0.5)),
            );
        }
    }
}
