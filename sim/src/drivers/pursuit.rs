//! Lateral control and motion: pursuit of a point ahead on the route centerline (plus
//! the lane-change / road-edge offset) steering a kinematic bicycle model
//! with steering-angle and steering-rate limits; and the agent's progress
//! along its lanes, projected incrementally (O(1) per step).

use super::mover::Mover;
use trafficloop_core::geom::{P2, Polyline, V2, heading_of, unit, wrap_angle};
use trafficloop_core::map::Map;

/// Point and heading at `s` metres along the route from the start of the
/// current lane (past the known route: straight on from its end).
pub(crate) fn route_point(map: &Map, m: &Mover, s: f64) -> (P2, f64) {
    let mut s = s;
    let mut k = 0;
    loop {
        let lane = map.lane(m.route.ahead(k).expect("route has a current lane"));
        let len = lane.length();
        if s <= len {
            return lane.centerline.at(s.max(0.0));
        }
        match m.route.ahead(k + 1) {
            Some(n) if lane.successors.contains(&n) => {
                s -= len;
                k += 1;
            }
            _ => {
                let (end, h) = lane.centerline.at(len);
                return (end + unit(h) * (s - len), h);
            }
        }
    }
}

/// Steers and moves a wheeled agent for one step with longitudinal
/// acceleration `accel`; returns the distance travelled.
pub(crate) fn drive(map: &Map, m: &mut Mover, accel: f64, dt: f64) -> f64 {
    let v = m.speed;
    let v1 = v + accel * dt;
    let (ds, v1) = if v1 < 0.0 {
        (
            if accel < 0.0 {
                (v * v / (-2.0 * accel)).min(v * dt)
            } else {
                0.0
            },
            0.0,
        )
    } else {
        ((v + v1) / 2.0 * dt, v1)
    };
    let wb = m.lim.wheelbase;
    // The front axle aims at a point on the path ahead (its velocity points
    // along the front wheels), so the front follows the lane and the rear
    // cuts slightly inside in turns, as with real long vehicles.
    let ld = 2.5 + 0.35 * v.max(v1);
    let x = wb * (m.lim.track - 0.5);
    let (target, th) = route_point(map, m, m.s + x + ld);
    let offset = m.target_offset(ld / v.max(1.0));
    let target = target + V2::new(-th.sin(), th.cos()) * offset;
    let rear = m.pos - unit(m.heading) * (wb / 2.0);
    let aim = m.pos + unit(m.heading) * x;
    let to = target - aim;
    // Steering that moves the aiming point towards the target (exact for the
    // front axle; the kinematic bicycle relation for points behind it).
    let beta = wrap_angle(heading_of(&to) - m.heading);
    let want = (wb / (wb * m.lim.track) * beta.tan().clamp(-5.0, 5.0)).atan();
    let rate = m.lim.max_steer_rate * dt;
    m.steer = want
        .clamp(m.steer - rate, m.steer + rate)
        .clamp(-m.lim.max_steer, m.lim.max_steer);
    let dpsi = ds / wb * m.steer.tan();
    let rear = rear + unit(m.heading + dpsi / 2.0) * ds;
    m.heading = wrap_angle(m.heading + dpsi);
    m.pos = rear + unit(m.heading) * (wb / 2.0);
    m.accel = (v1 - v) / dt;
    m.speed = v1;
    ds
}

/// Moves a pedestrian `ds` metres along its lanes, at its lateral offset.
pub(crate) fn walk(map: &Map, m: &mut Mover, v: f64, dt: f64) {
    let ds = v * dt;
    m.accel = (v - m.speed) / dt;
    m.speed = v;
    let (p, h) = route_point(map, m, m.s + ds);
    m.pos = p + V2::new(-h.sin(), h.cos()) * m.edge_offset;
    m.heading = h;
}

/// Arc length and signed lateral offset of `p` on `line`, searching from
/// segment `seg` (updated) towards the point: O(1) for small moves.
pub(crate) fn project(line: &Polyline, p: &P2, seg: &mut usize) -> (f64, f64) {
    let pts = line.points();
    let cum = line.cumulative();
    let n = pts.len();
    let mut i = (*seg).min(n - 2);
    let mut forward = false;
    loop {
        let (a, b) = (pts[i], pts[i + 1]);
        let d = b - a;
        let t = (p - a).dot(&d) / d.norm_squared();
        if t > 1.0 && i + 2 < n {
            i += 1;
            forward = true;
            continue;
        }
        if t < 0.0 && i > 0 && !forward {
            i -= 1;
            continue;
        }
        let len = d.norm();
        let t = match (i == 0, i == n - 2) {
            (true, true) => t,
            (true, false) => t.min(1.0),
            (false, true) => t.max(0.0),
            (false, false) => t.clamp(0.0, 1.0),
        };
        let off = p - a;
        *seg = i;
        return (cum[i] + t * len, (d.x * off.y - d.y * off.x) / len);
    }
}

/// Updates `m.s`, `m.lateral` and the current lane after a move of `ds`
/// metres; returns false when the agent ran off the end of its route.
pub(crate) fn progress(map: &Map, m: &mut Mover, ds: f64) -> bool {
    if let Some(lc) = m.lc.as_mut() {
        lc.s_from += ds;
    }
    loop {
        let lane = map.lane(m.route.current());
        let (s, lat) = project(&lane.centerline, &m.pos, &mut m.seg);
        m.s = s;
        m.lateral = lat;
        if s <= lane.length() {
            return true;
        }
        let next = m.route.ahead(1);
        match next {
            Some(n) if lane.successors.contains(&n) => {
                m.route.advance();
                m.seg = 0;
                if let Some(lc) = m.lc.as_mut() {
                    // The lane being left continues too: keep the agent listed
                    // on the continuation it still overlaps.
                    let pos = m.pos;
                    let next_from = map
                        .lane(lc.from)
                        .successors
                        .iter()
                        .map(|&l| (l, map.lane(l).position_of(&pos)))
                        .filter(|(_, p)| p.distance < 4.0)
                        .min_by(|a, b| a.1.distance.total_cmp(&b.1.distance));
                    match next_from {
                        Some((l, p)) => {
                            lc.from = l;
                            lc.s_from = p.s;
                        }
                        None => lc.s_from = f64::INFINITY,
                    }
                }
            }
            _ if lane.successors.is_empty() => return false,
            _ => {
                // A planned neighbour link was missed: continue on a successor.
                m.route.drop_ahead();
                return true;
            }
        }
    }
}
