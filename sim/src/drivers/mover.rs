//! The backend's own per-agent state: kinematics, route progress, lane
//! change in progress, and the driver model's memory.

use super::idm::Constraint;
use super::params::{DriverParams, KindLimits};
use super::route::Route;
use rapier2d::prelude::RigidBodyHandle;
use trafficloop_core::agent::{AgentId, AgentKind, Maneuver};
use trafficloop_core::geom::{P2, V2};
use trafficloop_core::map::LaneId;

/// A lane change in progress: the agent already follows `to`, its lateral
/// offset from `to` shrinking from `d0` to zero over `duration`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LaneChange {
    /// Lane left.
    pub from: LaneId,
    /// Lane entered.
    pub to: LaneId,
    /// Towards the left neighbour.
    pub left: bool,
    /// Seconds since it began.
    pub elapsed: f64,
    /// Total duration (s).
    pub duration: f64,
    /// Lateral offset from `to` when it began (m).
    pub d0: f64,
    /// Arc length on `from` (kept for followers there).
    pub s_from: f64,
}

impl LaneChange {
    /// Fraction done, 0..1.
    pub(crate) fn progress(&self) -> f64 {
        (self.elapsed / self.duration).clamp(0.0, 1.0)
    }

    /// Lateral offset from the target lane `t` seconds from now.
    pub(crate) fn offset_in(&self, t: f64) -> f64 {
        let u = ((self.elapsed + t) / self.duration).clamp(0.0, 1.0);
        let smooth = u * u * (3.0 - 2.0 * u);
        self.d0 * (1.0 - smooth)
    }
}

/// One simulated agent.
#[derive(Debug, Clone)]
pub(crate) struct Mover {
    pub id: AgentId,
    pub kind: AgentKind,
    pub is_ego: bool,
    pub length: f64,
    pub width: f64,
    pub p: DriverParams,
    pub lim: KindLimits,
    /// Centre of the footprint.
    pub pos: P2,
    pub heading: f64,
    /// Speed along the heading (m/s, >= 0).
    pub speed: f64,
    /// Longitudinal acceleration applied in the last step.
    pub accel: f64,
    pub steer: f64,
    pub velocity: V2,
    pub acc_vec: V2,
    pub route: Route,
    /// Arc length of the centre on the current lane.
    pub s: f64,
    /// Segment of the current lane's centerline holding `s`.
    pub seg: usize,
    /// Signed lateral offset of the centre from the current lane.
    pub lateral: f64,
    /// Preferred lateral offset within the lane (cyclists keep to the edge).
    pub edge_offset: f64,
    pub lc: Option<LaneChange>,
    /// Acceleration noise state (m/s^2).
    pub noise: f64,
    /// Seconds since the agent last stood still (for the "starting" label).
    pub since_stop: f64,
    /// What limited the acceleration in the last step.
    pub why: Constraint,
    pub yielding: bool,
    /// Seconds until MOBIL looks at the neighbours again.
    pub mobil_timer: f64,
    pub body: RigidBodyHandle,
    pub off_road: bool,
    pub maneuver: Maneuver,
    /// Pedestrian: standing at a crosswalk waiting for a gap.
    pub waiting: bool,
    /// Leaves the map at the end of this step.
    pub gone: bool,
    /// Simulation time (s) it last drove onto a junction lane.
    pub entered_junction: f64,
}

impl Mover {
    /// Lateral offset the agent steers to, `t` seconds ahead.
    pub(crate) fn target_offset(&self, t: f64) -> f64 {
        self.edge_offset + self.lc.map_or(0.0, |lc| lc.offset_in(t))
    }
}
