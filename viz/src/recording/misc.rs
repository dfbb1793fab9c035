//! The ego's plan, simulation events and extra metric series.

use super::{color, pt};
use crate::layout;
use crate::rrd::RecordingBuilder;
use crate::style;
use rerun::components::{DrawOrder, Radius, TextLogLevel};
use rerun::{LineStrips2D, Scalars, SeriesLines, TextLog};
use trafficloop_core::SimEvent;
use trafficloop_rundir::log::{EgoPlan, MetricSeries};

/// Logs the ego's planned path at every planning step.
pub(super) fn log_ego_plans(b: &mut RecordingBuilder, plans: &[EgoPlan]) {
    let mut ordered: Vec<&EgoPlan> = plans.iter().collect();
    ordered.sort_by_key(|p| p.step);
    for plan in ordered {
        b.log(
            layout::ego_plan(),
            plan.step,
            &LineStrips2D::new([plan.points.iter().map(pt).collect::<Vec<_>>()])
                .with_colors([color(style::EGO_PLAN)])
                .with_radii([Radius::new_scene_units(0.25)])
                .with_labels(["ego plan"])
                .with_draw_order(DrawOrder::from(25.0)),
        );
    }
}

/// Step and one-line description of an event; collisions and off-road are warnings.
pub fn describe_event(e: &SimEvent) -> (u64, String, bool) {
    match e {
        SimEvent::Collision {
            step,
            a,
            b,
            kinds,
            relative_speed,
        } => (
            *step,
            format!(
                "collision {a} ({}) - {b} ({}) at {relative_speed:.2} m/s",
                kinds.0.as_str(),
                kinds.1.as_str()
            ),
            true,
        ),
        SimEvent::OffRoad { step, agent } => (*step, format!("agent {agent} off road"), true),
        SimEvent::Spawn { step, agent, kind } => {
            (*step, format!("spawn {agent} ({})", kind.as_str()), false)
        }
        SimEvent::Despawn { step, agent } => (*step, format!("despawn {agent}"), false),
        SimEvent::LaneChange {
            step,
            agent,
            from,
            to,
        } => (
            *step,
            format!("agent {agent} changed lane {from} -> {to}"),
            false,
        ),
        SimEvent::Signal {
            step,
            signal,
            state,
        } => (
            *step,
            format!("signal {} turned {}", signal.0, style::signal_name(*state)),
            false,
        ),
    }
}

/// Logs every event to `/events` as a text log line.
pub(super) fn log_events(b: &mut RecordingBuilder, events: &[SimEvent]) {
    let mut lines: Vec<(u64, String, bool)> = events.iter().map(describe_event).collect();
    lines.sort_by_key(|l| l.0);
    for (step, text, warn) in lines {
        let level = if warn {
            TextLogLevel::WARN
        } else {
            TextLogLevel::INFO
        };
        b.log(
            layout::events(),
            step,
            &TextLog::new(text).with_level(level),
        );
    }
}

/// Logs extra metric series under `/metrics/<predictor>/series/<name>`.
pub(super) fn log_series(b: &mut RecordingBuilder, series: &[MetricSeries]) {
    for s in series {
        let path = layout::metric_series(&s.predictor, &s.name);
        b.log_static(
            path.clone(),
            &SeriesLines::new().with_names([format!("{} {}", s.predictor, s.name)]),
        );
        for &(step, v) in &s.points {
            b.log(path.clone(), step, &Scalars::new([v]));
        }
    }
}
