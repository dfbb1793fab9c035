//! Curve sampling for generated lanes: straight lines, circular arcs and
//! cubic Bézier connectors tangent to both ends.
//!
//! Sample spacing is small (0.4 m) so that the chord headings at the ends of
//! a sampled curve stay within a few degrees of the true tangent, which keeps
//! lane joints well inside the validator's 5° limit.

use trafficloop_core::geom::{P2, unit};

/// Longest chord between samples of a curve (m).
pub const SAMPLE_STEP: f64 = 0.4;

/// A cubic Bézier from `p0` (leaving with heading `h0`) to `p3` (arriving
/// with heading `h3`). Handles are 0.39 x the chord, which makes a 90° turn
/// within 0.03% of a circular arc and a lateral shift an S-shaped taper.
pub fn bezier(p0: P2, h0: f64, p3: P2, h3: f64) -> Vec<P2> {
    let chord = (p3 - p0).norm();
    let k = 0.39 * chord;
    let p1 = p0 + unit(h0) * k;
    let p2 = p3 - unit(h3) * k;
    let polygon = (p1 - p0).norm() + (p2 - p1).norm() + (p3 - p2).norm();
    let n = ((polygon / SAMPLE_STEP).ceil() as usize).max(2);
    // Extra samples at a quarter and half of a step from each end: the end
    // chords then follow the tangent closely even where the curvature is
    // highest, keeping joints far below the 5° limit.
    let step = 1.0 / n as f64;
    let mut ts: Vec<f64> = (0..=n).map(|i| i as f64 * step).collect();
    ts.extend([0.25 * step, 0.5 * step, 1.0 - 0.5 * step, 1.0 - 0.25 * step]);
    ts.sort_by(f64::total_cmp);
    ts.into_iter()
        .map(|t| {
            let u = 1.0 - t;
            let c = [u * u * u, 3.0 * u * u * t, 3.0 * u * t * t, t * t * t];
            P2::from(p0.coords * c[0] + p1.coords * c[1] + p2.coords * c[2] + p3.coords * c[3])
        })
        .collect()
}

/// A circular arc around `center` from angle `a0` to `a1` (radians; a1 > a0
/// runs counter-clockwise), one vertex per degree of sweep.
pub fn arc(center: P2, radius: f64, a0: f64, a1: f64) -> Vec<P2> {
    // One vertex per degree (chord headings within 0.5° of the tangent),
    // and at most 5 m apart on large radii.
    let sweep = (a1 - a0).abs();
    let n = ((sweep / 1f64.to_radians())
        .ceil()
        .max((sweep * radius / 5.0).ceil()) as usize)
        .max(2);
    (0..=n)
        .map(|i| {
            let a = a0 + (a1 - a0) * i as f64 / n as f64;
            center + unit(a) * radius
        })
        .collect()
}

/// Appends `next` to `path`, dropping `next`'s first point when it repeats
/// `path`'s last one (joining consecutive pieces of one centreline).
pub fn extend(path: &mut Vec<P2>, next: &[P2]) {
    let skip = match (path.last(), next.first()) {
        (Some(a), Some(b)) if (a - b).norm() < 1e-9 => 1,
        _ => 0,
    };
    path.extend_from_slice(&next[skip..]);
}

/// A reference path made of straight and arc pieces, in driving order,
/// starting at `start` with heading `heading`.
pub struct PathBuilder {
    points: Vec<P2>,
    heading: f64,
}

impl PathBuilder {
    /// Starts a path.
    pub fn new(start: P2, heading: f64) -> Self {
        Self {
            points: vec![start],
            heading,
        }
    }

    fn end(&self) -> P2 {
        *self.points.last().expect("a path has a start point")
    }

    /// Adds a straight piece of `length` metres.
    pub fn straight(mut self, length: f64) -> Self {
        let p = self.end() + unit(self.heading) * length;
        extend(&mut self.points, &[p]);
        self
    }

    /// Adds an arc of `radius` turning by `angle` radians (positive = left).
    pub fn turn(mut self, radius: f64, angle: f64) -> Self {
        if angle == 0.0 {
            return self;
        }
        let side = angle.signum();
        let center = self.end() + unit(self.heading + side * std::f64::consts::FRAC_PI_2) * radius;
        let a0 = self.heading - side * std::f64::consts::FRAC_PI_2;
        let pts = arc(center, radius, a0, a0 + angle);
        extend(&mut self.points, &pts);
        self.heading += angle;
        self
    }

    /// The sampled path.
    pub fn finish(self) -> Vec<P2> {
        self.points
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trafficloop_core::geom::{Polyline, wrap_angle};

    #[test]
    fn bezier_is_tangent_to_both_ends() {
        let pts = bezier(
            P2::new(0.0, 0.0),
            0.0,
            P2::new(10.0, 10.0),
            std::f64::consts::FRAC_PI_2,
        );
        let pl = Polyline::new(pts).unwrap();
        assert!(pl.start_heading().abs().to_degrees() < 2.0);
        assert!(
            wrap_angle(pl.end_heading() - std::f64::consts::FRAC_PI_2)
                .abs()
                .to_degrees()
                < 2.0
        );
        // Close to the quarter circle of radius 10 (length 15.71 m).
        assert!((pl.length() - 15.708).abs() < 0.1, "{}", pl.length());
    }

    #[test]
    fn path_builder_turns_by_the_requested_angle() {
        let pts = PathBuilder::new(P2::origin(), 0.0)
            .straight(10.0)
            .turn(20.0, 1.0)
            .straight(5.0)
            .finish();
        let pl = Polyline::new(pts).unwrap();
        assert!((pl.end_heading() - 1.0).abs() < 1e-9);
        assert!((pl.length() - 35.0).abs() < 0.05, "{}", pl.length());
    }
}
