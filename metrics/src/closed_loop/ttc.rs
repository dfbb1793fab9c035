//! Time to collision: both footprints (oriented boxes) projected forward at
//! constant velocity until they touch, by parry2d's shape cast.

use parry2d::math::{Pose, Vector};
use parry2d::query::{ShapeCastOptions, cast_shapes};
use parry2d::shape::Cuboid;
use trafficloop_core::AgentState;

/// Earliest time `t` in `[0, horizon_s]` at which the boxes of `a` and `b`,
/// moved at their current velocities (headings held), touch; `Some(0.0)`
/// when they already overlap, `None` when they stay apart.
///
/// Coordinates are taken relative to `a` before the f32 conversion parry
/// needs, so far-from-origin maps lose no precision.
pub fn time_to_collision(a: &AgentState, b: &AgentState, horizon_s: f64) -> Option<f64> {
    let d = b.position - a.position;
    let dv = b.velocity - a.velocity;
    let reach = (a.length.hypot(a.width) + b.length.hypot(b.width)) / 2.0;
    if d.norm() - reach > dv.norm() * horizon_s {
        return None; // cannot meet within the horizon
    }
    let shape_a = Cuboid::new(Vector::new((a.length / 2.0) as f32, (a.width / 2.0) as f32));
    let shape_b = Cuboid::new(Vector::new((b.length / 2.0) as f32, (b.width / 2.0) as f32));
    let pose_a = Pose::new(Vector::ZERO, a.heading as f32);
    let pose_b = Pose::new(Vector::new(d.x as f32, d.y as f32), b.heading as f32);
    let vel_a = Vector::new(a.velocity.x as f32, a.velocity.y as f32);
    let vel_b = Vector::new(b.velocity.x as f32, b.velocity.y as f32);
    let options = ShapeCastOptions {
        stop_at_penetration: true,
        ..ShapeCastOptions::with_max_time_of_impact(horizon_s as f32)
    };
    let hit = cast_shapes(&pose_a, vel_a, &shape_a, &pose_b, vel_b, &shape_b, options).ok()??;
    Some(f64::from(hit.time_of_impact))
}

#[cfg(test)]
mod tests {
    use super::*;
    use trafficloop_core::geom::unit;
    use trafficloop_core::{AgentId, AgentKind, P2};

    fn car(x: f64, y: f64, heading: f64, speed: f64) -> AgentState {
        let mut s = AgentState::invalid(AgentId(0), AgentKind::Vehicle);
        s.position = P2::new(x, y);
        s.heading = heading;
        s.velocity = unit(heading) * speed;
        s
    }

    #[test]
    fn closing_gap_over_closing_speed() {
        // 10 m between centres, 4.6 m long cars: 5.4 m gap closed at 6 m/s.
        let a = car(1000.0, 2000.0, 0.0, 10.0);
        let b = car(1010.0, 2000.0, 0.0, 4.0);
        let t = time_to_collision(&a, &b, 5.0).unwrap();
        assert!((t - 0.9).abs() < 1e-3, "{t}");
        assert!(time_to_collision(&a, &b, 0.5).is_none());
        // Moving apart: no collision.
        assert!(time_to_collision(&b, &car(1020.0, 2000.0, 0.0, 10.0), 5.0).is_none());
    }

    #[test]
    fn overlap_is_zero_and_rotated_boxes_count() {
        let a = car(0.0, 0.0, 0.0, 1.0);
        let b = car(2.0, 0.5, 0.3, 1.0);
        assert_eq!(time_to_collision(&a, &b, 1.0), Some(0.0));
        // b crosses a's path from the side: its nose (0.95 m half-width
        // after rotation, 2.3 m half-length) reaches a's side at y = 0.95.
        let b = car(0.0, 10.0, -std::f64::consts::FRAC_PI_2, 5.0);
        let mut a = car(0.0, 0.0, 0.0, 0.0);
        a.velocity = trafficloop_core::V2::zeros();
        let t = time_to_collision(&a, &b, 5.0).unwrap();
        assert!((t - (10.0 - 0.95 - 2.3) / 5.0).abs() < 1e-3, "{t}");
    }
}
