//! Collision classification from the two footprints at contact, with an
//! at-fault flag where the geometry decides it.

use serde::{Deserialize, Serialize};
use trafficloop_core::geom::{unit, wrap_angle};
use trafficloop_core::{AgentId, AgentKind, AgentState};

/// Heading difference (rad) under which two agents count as aligned (45°).
const ALIGNED: f64 = std::f64::consts::FRAC_PI_4;
/// Heading difference (rad) over which they count as opposed (135°).
const OPPOSED: f64 = 3.0 * std::f64::consts::FRAC_PI_4;

/// How two agents met.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CollisionType {
    /// Aligned headings, front face against rear face.
    RearEnd,
    /// Aligned headings, side against side (lane change, squeeze).
    SideSwipe,
    /// Opposed headings.
    HeadOn,
    /// Crossing at an angle.
    Angle,
    /// One of the two was standing still and the other drove into it.
    WithStopped,
    /// Both were standing still.
    BothStopped,
    /// A state of one of the two is missing at the contact step.
    Unknown,
}

impl CollisionType {
    /// Lower-case name used in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            CollisionType::RearEnd => "rear_end",
            CollisionType::SideSwipe => "side_swipe",
            CollisionType::HeadOn => "head_on",
            CollisionType::Angle => "angle",
            CollisionType::WithStopped => "with_stopped",
            CollisionType::BothStopped => "both_stopped",
            CollisionType::Unknown => "unknown",
        }
    }
}

/// One collision, as reported by the backend and classified here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollisionRecord {
    /// Step the contact began.
    pub step: u64,
    /// First agent.
    pub a: AgentId,
    /// Second agent.
    pub b: AgentId,
    /// Their kinds.
    pub kinds: (AgentKind, AgentKind),
    /// Relative speed at contact (m/s), from the backend.
    pub relative_speed: f64,
    /// Geometry of the contact.
    pub collision_type: CollisionType,
    /// The agent at fault, where geometry decides: the follower in a
    /// rear-end, the moving agent hitting a stopped one; `None` otherwise.
    pub at_fault: Option<AgentId>,
}

/// Classifies a contact between `a` and `b` from their states at the
/// contact step. `stopped_speed` (m/s) is the speed under which an agent
/// counts as standing still.
///
/// The rules (a subset of nuPlan's at-fault logic that needs no intent):
/// both stopped -> no fault; one stopped -> the moving one; headings within
/// 45° -> rear-end if the footprints touch front-to-back (the longitudinal
/// gap exceeds the lateral gap), the follower at fault, else a side-swipe
/// with no fault decided; headings over 135° apart -> head-on; otherwise an
/// angle collision. Head-on, angle and side-swipe need right-of-way or
/// lane-change intent to assign fault, so they get `None`.
pub fn classify_collision(
    a: &AgentState,
    b: &AgentState,
    stopped_speed: f64,
) -> (CollisionType, Option<AgentId>) {
    let (a_stopped, b_stopped) = (a.speed() < stopped_speed, b.speed() < stopped_speed);
    match (a_stopped, b_stopped) {
        (true, true) => return (CollisionType::BothStopped, None),
        (true, false) => return (CollisionType::WithStopped, Some(b.id)),
        (false, true) => return (CollisionType::WithStopped, Some(a.id)),
        (false, false) => {}
    }
    let dpsi = wrap_angle(b.heading - a.heading).abs();
    if dpsi >= OPPOSED {
        return (CollisionType::HeadOn, None);
    }
    if dpsi > ALIGNED {
        return (CollisionType::Angle, None);
    }
    let d = b.position - a.position;
    let ahead = unit(a.heading);
    let lon = d.dot(&ahead);
    let lat = ahead.x * d.y - ahead.y * d.x;
    let gap_lon = lon.abs() - (a.length + b.length) / 2.0;
    let gap_lat = lat.abs() - (a.width + b.width) / 2.0;
    if gap_lon >= gap_lat {
        let follower = if lon > 0.0 { a.id } else { b.id };
        (CollisionType::RearEnd, Some(follower))
    } else {
        (CollisionType::SideSwipe, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trafficloop_core::{P2, V2};

    fn car(id: u32, x: f64, y: f64, heading: f64, speed: f64) -> AgentState {
        let mut s = AgentState::invalid(AgentId(id), AgentKind::Vehicle);
        s.valid = true;
        s.position = P2::new(x, y);
        s.heading = heading;
        s.velocity = unit(heading) * speed;
        s
    }

    #[test]
    fn rear_end_blames_the_follower_either_way_round() {
        let leader = car(1, 4.6, 0.1, 0.0, 3.0);
        let follower = car(2, 0.0, 0.0, 0.05, 8.0);
        assert_eq!(
            classify_collision(&follower, &leader, 0.05),
            (CollisionType::RearEnd, Some(AgentId(2)))
        );
        assert_eq!(
            classify_collision(&leader, &follower, 0.05),
            (CollisionType::RearEnd, Some(AgentId(2)))
        );
    }

    #[test]
    fn side_swipe_head_on_and_stopped() {
        let a = car(1, 0.0, 0.0, 0.0, 10.0);
        let b = car(2, 1.0, 1.9, 0.1, 10.0);
        assert_eq!(
            classify_collision(&a, &b, 0.05),
            (CollisionType::SideSwipe, None)
        );
        let c = car(3, 4.6, 0.0, std::f64::consts::PI, 10.0);
        assert_eq!(classify_collision(&a, &c, 0.05).0, CollisionType::HeadOn);
        let d = car(4, 3.0, 3.0, std::f64::consts::FRAC_PI_2, 10.0);
        assert_eq!(classify_collision(&a, &d, 0.05).0, CollisionType::Angle);
        let mut e = car(5, 4.6, 0.0, 0.0, 0.0);
        e.velocity = V2::zeros();
        assert_eq!(
            classify_collision(&e, &a, 0.05),
            (CollisionType::WithStopped, Some(AgentId(1)))
        );
    }
}
