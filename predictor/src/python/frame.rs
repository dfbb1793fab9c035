//! The scene frame of a request: every position in a request is expressed
//! relative to an origin and a rotation, and every reply is mapped back.

use trafficloop_core::geom::{P2, V2};
use trafficloop_core::{AgentId, Scene};

/// How a predictor wants its scenes framed (its class attribute `frame`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameMode {
    /// Origin at the focal agent's present position, axes of the world.
    Translate,
    /// Origin at the focal agent's present position, x along its heading.
    FocalHeading,
}

impl FrameMode {
    /// Parses the `frame` a predictor declares.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "translate" => Some(Self::Translate),
            "focal-heading" => Some(Self::FocalHeading),
            _ => None,
        }
    }
}

/// `world = R(rotation) * local + origin`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// World position of the local origin (m).
    pub origin: P2,
    /// Angle of the local x axis in the world (rad).
    pub rotation: f64,
    cos: f64,
    sin: f64,
}

impl Frame {
    /// A frame with the given origin and rotation.
    pub fn new(origin: P2, rotation: f64) -> Self {
        let (sin, cos) = rotation.sin_cos();
        Self {
            origin,
            rotation,
            cos,
            sin,
        }
    }

    /// The frame of `scene` for `mode`: at the focal agent's last valid
    /// observed state (the world origin when it has none).
    pub fn of_scene(scene: &Scene, mode: FrameMode) -> Self {
        let present = last_observed(scene, scene.focal);
        let (origin, heading) = present.unwrap_or((P2::origin(), 0.0));
        match mode {
            FrameMode::Translate => Self::new(origin, 0.0),
            FrameMode::FocalHeading => Self::new(origin, heading),
        }
    }

    /// A world point in the frame.
    pub fn point_to_local(&self, p: &P2) -> P2 {
        let d = p - self.origin;
        if self.rotation == 0.0 {
            return P2::new(d.x, d.y);
        }
        P2::new(
            self.cos * d.x + self.sin * d.y,
            -self.sin * d.x + self.cos * d.y,
        )
    }

    /// A world vector (velocity, acceleration) in the frame.
    pub fn vector_to_local(&self, v: &V2) -> V2 {
        if self.rotation == 0.0 {
            return *v;
        }
        V2::new(
            self.cos * v.x + self.sin * v.y,
            -self.sin * v.x + self.cos * v.y,
        )
    }

    /// A local point in the world.
    pub fn point_to_world(&self, x: f64, y: f64) -> P2 {
        if self.rotation == 0.0 {
            return P2::new(x + self.origin.x, y + self.origin.y);
        }
        P2::new(
            self.cos * x - self.sin * y + self.origin.x,
            self.sin * x + self.cos * y + self.origin.y,
        )
    }

    /// Per-axis standard deviations given in the frame, as world-axis
    /// marginals (exact for a diagonal covariance).
    pub fn std_to_world(&self, sx: f64, sy: f64) -> (f64, f64) {
        if self.rotation == 0.0 {
            return (sx, sy);
        }
        let (c2, s2) = (self.cos * self.cos, self.sin * self.sin);
        let (vx, vy) = (sx * sx, sy * sy);
        ((c2 * vx + s2 * vy).sqrt(), (s2 * vx + c2 * vy).sqrt())
    }
}

fn last_observed(scene: &Scene, id: AgentId) -> Option<(P2, f64)> {
    let track = scene.track(id)?;
    track.states[..scene.obs_steps.min(track.states.len())]
        .iter()
        .rev()
        .find(|s| s.valid)
        .map(|s| (s.position, s.heading))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_round_trip_through_a_rotated_frame() {
        let f = Frame::new(P2::new(10.0, -4.0), 0.7);
        let p = P2::new(3.5, 8.25);
        let l = f.point_to_local(&p);
        let back = f.point_to_world(l.x, l.y);
        assert!((back - p).norm() < 1e-12);
        // The local x axis points along the rotation.
        let ahead = f.point_to_world(1.0, 0.0) - f.origin;
        assert!((ahead.y.atan2(ahead.x) - 0.7).abs() < 1e-12);
        let (sx, sy) = f.std_to_world(2.0, 0.0);
        assert!((sx - 2.0 * 0.7f64.cos()).abs() < 1e-12 && (sy - 2.0 * 0.7f64.sin()).abs() < 1e-12);
    }
}
