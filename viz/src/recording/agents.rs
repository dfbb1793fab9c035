//! Agents: oriented box outline, heading arrow, observed-history trail and
//! ground-truth future, every step the agent is present.

use super::{color, pt};
use crate::layout;
use crate::rrd::RecordingBuilder;
use crate::style;
use rerun::components::{DrawOrder, Radius};
use rerun::{Arrows2D, Clear, LineStrips2D};
use trafficloop_core::{AgentState, P2, Track};

/// Draw order of agent boxes (above the map, below forecasts).
const AGENT_ORDER: f32 = 20.0;
/// Draw order of trails.
const TRAIL_ORDER: f32 = 15.0;

/// The four corners of an agent's footprint, counter-clockwise from front-left.
pub fn footprint(s: &AgentState) -> [P2; 4] {
    let (c, sn) = (s.heading.cos(), s.heading.sin());
    let (hl, hw) = (s.length / 2.0, s.width / 2.0);
    let at = |dx: f64, dy: f64| {
        P2::new(
            s.position.x + dx * c - dy * sn,
            s.position.y + dx * sn + dy * c,
        )
    };
    [at(hl, hw), at(-hl, hw), at(-hl, -hw), at(hl, -hw)]
}

/// Length of the heading arrow: past the front of the box, at least 1 m.
pub fn arrow_length(s: &AgentState) -> f64 {
    (s.length * 0.75).max(1.0)
}

fn positions(track: &Track, from: u64, to: u64) -> Vec<[f32; 2]> {
    (from..=to)
        .filter_map(|k| track.at(k))
        .map(|s| pt(&s.position))
        .collect()
}

/// Contiguous valid positions from `step` forward, at most `len` steps ahead.
fn future(track: &Track, step: u64, len: usize) -> Vec<[f32; 2]> {
    (step..=step + len as u64)
        .map_while(|k| track.at(k))
        .map(|s| pt(&s.position))
        .collect()
}

/// Logs one agent's track. The whole `/agents/<id>` subtree is cleared at the
/// first step of every gap and after the track ends, so absent agents vanish.
pub(super) fn log_track(
    b: &mut RecordingBuilder,
    track: &Track,
    history_steps: usize,
    future_steps: usize,
) {
    let mut present = false;
    for (i, s) in track.states.iter().enumerate() {
        let step = track.start_step + i as u64;
        if !s.valid {
            if present {
                b.log(layout::agent(track.id), step, &Clear::recursive());
            }
            present = false;
            continue;
        }
        present = true;
        let rgba = style::agent_color(s.kind, s.is_ego);
        let label = if s.is_ego {
            format!("ego {}", s.id)
        } else {
            s.id.to_string()
        };
        let mut outline: Vec<[f32; 2]> = footprint(s).iter().map(pt).collect();
        outline.push(outline[0]);
        b.log(
            layout::agent_part(track.id, "box"),
            step,
            &LineStrips2D::new([outline])
                .with_colors([color(rgba)])
                .with_radii([Radius::new_scene_units(0.12)])
                .with_labels([label])
                .with_draw_order(DrawOrder::from(AGENT_ORDER)),
        );
        let dir = trafficloop_core::geom::unit(s.heading) * arrow_length(s);
        b.log(
            layout::agent_part(track.id, "heading"),
            step,
            &Arrows2D::from_vectors([[dir.x as f32, dir.y as f32]])
                .with_origins([pt(&s.position)])
                .with_colors([color(rgba)])
                .with_radii([Radius::new_scene_units(0.08)])
                .with_draw_order(DrawOrder::from(AGENT_ORDER)),
        );
        let from = step
            .saturating_sub(history_steps.saturating_sub(1) as u64)
            .max(track.start_step);
        b.log(
            layout::agent_part(track.id, "history"),
            step,
            &LineStrips2D::new([positions(track, from, step)])
                .with_colors([color(style::HISTORY)])
                .with_radii([Radius::new_scene_units(0.07)])
                .with_draw_order(DrawOrder::from(TRAIL_ORDER)),
        );
        b.log(
            layout::agent_part(track.id, "future"),
            step,
            &LineStrips2D::new([future(track, step, future_steps)])
                .with_colors([color(style::GROUND_TRUTH)])
                .with_radii([Radius::new_scene_units(0.07)])
                .with_draw_order(DrawOrder::from(TRAIL_ORDER)),
        );
    }
    if present {
        b.log(
            layout::agent(track.id),
            track.end_step() + 1,
            &Clear::recursive(),
        );
    }
}
