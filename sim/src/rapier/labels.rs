//! Ground-truth maneuver labels, read from the driver model's own state
//! (lane change in progress, binding constraint, junction lane turn), not
//! inferred from the trajectory.

use crate::drivers::idm::Constraint;
use crate::drivers::mover::Mover;
use trafficloop_core::agent::{AgentKind, Maneuver};
use trafficloop_core::map::{Map, TurnKind};

/// Below this speed (m/s) an agent counts as standing.
const STANDING: f64 = 0.3;

/// The label of `m` after its step.
pub(super) fn label(map: &Map, m: &Mover) -> Maneuver {
    if let Some(lc) = m.lc {
        return if lc.left {
            Maneuver::LaneChangeLeft
        } else {
            Maneuver::LaneChangeRight
        };
    }
    if m.kind == AgentKind::Pedestrian {
        return if m.waiting {
            Maneuver::Yielding
        } else if m.speed < STANDING {
            Maneuver::Stationary
        } else {
            Maneuver::Straight
        };
    }
    if m.why == Constraint::Yield {
        return Maneuver::Yielding;
    }
    if m.speed < STANDING {
        return Maneuver::Stationary;
    }
    let lane = map.lane(m.route.current());
    if lane.is_intersection {
        match lane.turn {
            TurnKind::Left | TurnKind::UTurn => return Maneuver::LeftTurn,
            TurnKind::Right => return Maneuver::RightTurn,
            TurnKind::Straight => {}
        }
    }
    let braking_to_stop = m.accel < -0.8 && m.speed * m.speed / (-2.0 * m.accel) < 40.0;
    if braking_to_stop && matches!(m.why, Constraint::Stop | Constraint::Leader) {
        return Maneuver::Stopping;
    }
    if m.since_stop < 5.0 && m.accel > 0.2 {
        return Maneuver::Starting;
    }
    Maneuver::Straight
}
