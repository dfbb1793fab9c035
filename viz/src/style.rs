//! Colours and widths shared by the rerun recording and the PNG snapshots,
//! so both pictures read the same way.

use trafficloop_core::map::SignalState;
use trafficloop_core::{AgentKind, LaneKind};

/// An sRGB colour with alpha.
pub type Rgba = [u8; 4];

/// Colour of an agent's box, by kind (the ego has its own).
pub fn agent_color(kind: AgentKind, is_ego: bool) -> Rgba {
    if is_ego {
        return [230, 57, 70, 255];
    }
    match kind {
        AgentKind::Vehicle => [69, 123, 157, 255],
        AgentKind::Bus => [106, 76, 147, 255],
        AgentKind::Cyclist => [42, 157, 143, 255],
        AgentKind::Pedestrian => [244, 162, 97, 255],
        AgentKind::Motorcyclist => [38, 70, 83, 255],
    }
}

/// Colour of a lane centerline, by lane kind.
pub fn lane_color(kind: LaneKind) -> Rgba {
    match kind {
        LaneKind::Vehicle => [150, 150, 150, 255],
        LaneKind::Bike => [42, 157, 143, 200],
        LaneKind::Bus => [106, 76, 147, 200],
        LaneKind::Sidewalk => [200, 170, 120, 200],
    }
}

/// Lane boundaries.
pub const BOUNDARY: Rgba = [90, 90, 90, 255];
/// Drivable-area outlines.
pub const DRIVABLE: Rgba = [120, 120, 120, 160];
/// Drivable-area fill in snapshots.
pub const DRIVABLE_FILL: Rgba = [225, 225, 225, 255];
/// Crosswalk outlines.
pub const CROSSWALK: Rgba = [240, 240, 240, 255];
/// Stop lines.
pub const STOP_LINE: Rgba = [220, 220, 220, 255];
/// Observed-history trails.
pub const HISTORY: Rgba = [40, 40, 40, 200];
/// Ground-truth futures.
pub const GROUND_TRUTH: Rgba = [46, 160, 67, 230];
/// The ego's plan.
pub const EGO_PLAN: Rgba = [230, 57, 70, 200];
/// Snapshot background.
pub const BACKGROUND: Rgba = [255, 255, 255, 255];

/// Colour of a signal head in a state.
pub fn signal_color(state: SignalState) -> Rgba {
    match state {
        SignalState::Green => [0, 200, 0, 255],
        SignalState::Amber => [255, 190, 0, 255],
        SignalState::Red => [220, 0, 0, 255],
    }
}

/// Lower-case name of a signal state.
pub fn signal_name(state: SignalState) -> &'static str {
    match state {
        SignalState::Green => "green",
        SignalState::Amber => "amber",
        SignalState::Red => "red",
    }
}

/// Colour of forecast mode `rank` (0 = most likely), alpha following its
/// probability `p` (a near-zero mode stays faintly visible).
pub fn mode_color(rank: usize, p: f64) -> Rgba {
    const RANKS: [[u8; 3]; 6] = [
        [214, 39, 40],
        [255, 127, 14],
        [148, 103, 189],
        [31, 119, 180],
        [23, 190, 207],
        [140, 86, 75],
    ];
    let [r, g, b] = RANKS[rank % RANKS.len()];
    [r, g, b, mode_alpha(p)]
}

/// Alpha for a mode of probability `p`: 60 at p = 0 up to 255 at p = 1.
pub fn mode_alpha(p: f64) -> u8 {
    (60.0 + 195.0 * p.clamp(0.0, 1.0)).round() as u8
}

/// Line radius (metres) of a mode of probability `p`: 0.05 m up to 0.35 m.
pub fn mode_radius(p: f64) -> f32 {
    (0.05 + 0.30 * p.clamp(0.0, 1.0)) as f32
}
