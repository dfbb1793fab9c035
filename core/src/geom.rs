//! Geometry shared by every crate: f64 points and vectors (nalgebra), and
//! polylines with exact projection queries (parry2d).
//!
//! World coordinates are f64 metres. parry2d works in f32, so queries convert
//! at the boundary; at the map scales we use (a few km) the error is below
//! 1e-3 m, far under any tolerance that matters for lanes.

use nalgebra::{Point2, Vector2};
use parry2d::math::Vector as PVec;
use parry2d::query::PointQueryWithLocation;
use parry2d::shape::{Polyline as ParryPolyline, SegmentPointLocation};

/// A point in world coordinates (metres).
pub type P2 = Point2<f64>;
/// A vector in world coordinates (metres, m/s, m/s^2).
pub type V2 = Vector2<f64>;

/// Converts a world point to parry's f32 vector.
pub fn to_parry(p: &P2) -> PVec {
    PVec::new(p.x as f32, p.y as f32)
}

/// Converts parry's f32 vector to a world point.
pub fn from_parry(v: PVec) -> P2 {
    P2::new(v.x as f64, v.y as f64)
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

/// Heading (radians, x axis = 0, counter-clockwise) of a direction vector.
pub fn heading_of(v: &V2) -> f64 {
    v.y.atan2(v.x)
}

/// Unit vector for a heading.
pub fn unit(heading: f64) -> V2 {
    V2::new(heading.cos(), heading.sin())
}

/// Where a point projects onto a polyline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolylineProjection {
    /// Closest point on the polyline.
    pub point: P2,
    /// Euclidean distance from the query point to `point`.
    pub distance: f64,
    /// Arc length of `point` along the polyline from its first vertex.
    pub arc_length: f64,
    /// Heading of the polyline at `point` (of the segment it lies on).
    pub heading: f64,
    /// Signed lateral offset: positive when the query point is left of the line.
    pub lateral: f64,
    /// Index of the segment holding `point`.
    pub segment: usize,
}

/// A polyline with cumulative arc lengths and a parry2d shape for queries.
#[derive(Clone)]
pub struct Polyline {
    points: Vec<P2>,
    cumulative: Vec<f64>,
    shape: ParryPolyline,
}

impl std::fmt::Debug for Polyline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Polyline")
            .field("points", &self.points)
            .finish()
    }
}

impl PartialEq for Polyline {
    fn eq(&self, other: &Self) -> bool {
        self.points == other.points
    }
}

impl Polyline {
    /// Builds a polyline; needs at least two points. Repeated consecutive
    /// points are dropped so every segment has a direction.
    pub fn new(points: Vec<P2>) -> Result<Self, GeomError> {
        let mut clean: Vec<P2> = Vec::with_capacity(points.len());
        for p in points {
            if !p.x.is_finite() || !p.y.is_finite() {
                return Err(GeomError::NonFinite);
            }
            if clean.last().is_none_or(|q| (p - q).norm() > 1e-9) {
                clean.push(p);
            }
        }
        if clean.len() < 2 {
            return Err(GeomError::TooFewPoints(clean.len()));
        }
        let mut cumulative = Vec::with_capacity(clean.len());
        let mut acc = 0.0;
        cumulative.push(0.0);
        for w in clean.windows(2) {
            acc += (w[1] - w[0]).norm();
            cumulative.push(acc);
        }
        let shape = ParryPolyline::new(clean.iter().map(to_parry).collect(), None);
        Ok(Self {
            points: clean,
            cumulative,
            shape,
        })
    }

    /// The vertices.
    pub fn points(&self) -> &[P2] {
        &self.points
    }

    /// Total arc length.
    pub fn length(&self) -> f64 {
        *self.cumulative.last().unwrap_or(&0.0)
    }

    /// Cumulative arc length at each vertex.
    pub fn cumulative(&self) -> &[f64] {
        &self.cumulative
    }

    /// Heading of segment `i`.
    pub fn segment_heading(&self, i: usize) -> f64 {
        let i = i.min(self.points.len() - 2);
        heading_of(&(self.points[i + 1] - self.points[i]))
    }

    /// Heading at the first vertex.
    pub fn start_heading(&self) -> f64 {
        self.segment_heading(0)
    }

    /// Heading at the last vertex.
    pub fn end_heading(&self) -> f64 {
        self.segment_heading(self.points.len() - 2)
    }

    /// Point and heading at arc length `s` (clamped to the polyline).
    pub fn at(&self, s: f64) -> (P2, f64) {
        let s = s.clamp(0.0, self.length());
        let i = match self
            .cumulative
            .binary_search_by(|c| c.partial_cmp(&s).unwrap_or(std::cmp::Ordering::Less))
        {
            Ok(i) => i.min(self.points.len() - 2),
            Err(i) => i.saturating_sub(1).min(self.points.len() - 2),
        };
        let seg_len = self.cumulative[i + 1] - self.cumulative[i];
        let t = if seg_len > 0.0 {
            (s - self.cumulative[i]) / seg_len
        } else {
            0.0
        };
        let p = self.points[i] + (self.points[i + 1] - self.points[i]) * t;
        (p, self.segment_heading(i))
    }

    /// Projects a point onto the polyline (parry2d closest-point query).
    pub fn project(&self, p: &P2) -> PolylineProjection {
        let (proj, (seg, loc)) = self
            .shape
            .project_local_point_and_get_location(to_parry(p), true);
        let seg = seg as usize;
        let a = self.points[seg];
        let b = self.points[seg + 1];
        let t = match loc {
            SegmentPointLocation::OnVertex(0) => 0.0,
            SegmentPointLocation::OnVertex(_) => 1.0,
            SegmentPointLocation::OnEdge([_, v]) => v as f64,
        };
        // Recompute the closest point in f64 from the segment parameter.
        let dir = b - a;
        let len2 = dir.norm_squared();
        let t = if len2 > 0.0 {
            ((p - a).dot(&dir) / len2).clamp(0.0, 1.0)
        } else {
            t
        };
        let _ = proj;
        let point = a + dir * t;
        let offset = p - point;
        let cross = dir.x * offset.y - dir.y * offset.x;
        let distance = offset.norm();
        PolylineProjection {
            point,
            distance,
            arc_length: self.cumulative[seg] + t * len2.sqrt(),
            heading: heading_of(&dir),
            lateral: if cross >= 0.0 { distance } else { -distance },
            segment: seg,
        }
    }

    /// Unit normal (to the left) at vertex `i`, bisecting the corner there;
    /// at an end, the end segment's normal. Offsets and the corner lines
    /// that split a path into stretches of arc length both run along it.
    pub fn vertex_normal(&self, i: usize) -> V2 {
        let n = self.points.len();
        let h = if i == 0 {
            self.segment_heading(0)
        } else if i >= n - 1 {
            self.segment_heading(n - 2)
        } else {
            let h0 = self.segment_heading(i - 1);
            let h1 = self.segment_heading(i);
            h0 + wrap_angle(h1 - h0) / 2.0
        };
        V2::new(-h.sin(), h.cos())
    }

    /// Points offset laterally by `d` (positive = left), along vertex normals.
    pub fn offset(&self, d: f64) -> Vec<P2> {
        let n = self.points.len();
        (0..n)
            .map(|i| {
                // Keep the offset distance exact at mitred corners.
                let scale = if i > 0 && i < n - 1 {
                    let half =
                        wrap_angle(self.segment_heading(i) - self.segment_heading(i - 1)) / 2.0;
                    1.0 / half.cos().max(0.2)
                } else {
                    1.0
                };
                self.points[i] + self.vertex_normal(i) * d * scale
            })
            .collect()
    }

    /// Resamples to points spaced at most `step` metres apart (ends kept).
    pub fn resampled(&self, step: f64) -> Vec<P2> {
        let len = self.length();
        let n = ((len / step).ceil() as usize).max(1);
        (0..=n)
            .map(|i| self.at(len * i as f64 / n as f64).0)
            .collect()
    }
}

/// Closed polygon outline (no repeated last vertex) for `lane_strip` style areas.
pub fn strip_polygon(center: &Polyline, half_width: f64) -> Vec<P2> {
    let mut left = center.offset(half_width);
    let mut right = center.offset(-half_width);
    right.reverse();
    left.append(&mut right);
    left
}

/// Exact point-in-polygon test (parry2d), for simple polygons of any convexity.
pub fn point_in_polygon(p: &P2, polygon: &[P2]) -> bool {
    let poly: Vec<PVec> = polygon.iter().map(to_parry).collect();
    parry2d::utils::point_in_poly2d(to_parry(p), &poly)
}

/// Distance from `p` to the segment `a-b` (m).
pub fn segment_distance(p: &P2, a: &P2, b: &P2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// Intersection point of segments `a0-a1` and `b0-b1` with the parameters
/// along each, or `None` when they do not cross.
pub fn segment_intersection(a0: &P2, a1: &P2, b0: &P2, b1: &P2) -> Option<(P2, f64, f64)> {
    let r = a1 - a0;
    let s = b1 - b0;
    let denom = r.x * s.y - r.y * s.x;
    if denom.abs() < 1e-12 {
        return None;
    }
    let q = b0 - a0;
    let t = (q.x * s.y - q.y * s.x) / denom;
    let u = (q.x * r.y - q.y * r.x) / denom;
    if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
        Some((a0 + r * t, t, u))
    } else {
        None
    }
}

/// Geometry construction errors.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeomError {
    /// A polyline needs two distinct points.
    #[error("a polyline needs at least 2 distinct points, got {0}")]
    TooFewPoints(usize),
    /// NaN or infinite coordinate.
    #[error("a coordinate is NaN or infinite")]
    NonFinite,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_gives_arc_length_heading_and_side() {
        let pl = Polyline::new(vec![
            P2::new(0.0, 0.0),
            P2::new(10.0, 0.0),
            P2::new(10.0, 10.0),
        ])
        .unwrap();
        let pr = pl.project(&P2::new(4.0, 1.5));
        assert!((pr.arc_length - 4.0).abs() < 1e-9);
        assert!((pr.distance - 1.5).abs() < 1e-9);
        assert!(pr.lateral > 0.0);
        assert!(pr.heading.abs() < 1e-9);
        let pr = pl.project(&P2::new(11.0, 5.0));
        assert!((pr.arc_length - 15.0).abs() < 1e-6);
        assert!((pr.heading - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert!(pr.lateral < 0.0);
        assert!((pl.length() - 20.0).abs() < 1e-12);
        let (p, h) = pl.at(12.5);
        assert!((p - P2::new(10.0, 2.5)).norm() < 1e-12);
        assert!((h - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn polygon_containment_is_exact_for_concave_shapes() {
        let l = vec![
            P2::new(0.0, 0.0),
            P2::new(4.0, 0.0),
            P2::new(4.0, 1.0),
            P2::new(1.0, 1.0),
            P2::new(1.0, 4.0),
            P2::new(0.0, 4.0),
        ];
        assert!(point_in_polygon(&P2::new(0.5, 3.0), &l));
        assert!(point_in_polygon(&P2::new(3.0, 0.5), &l));
        assert!(!point_in_polygon(&P2::new(3.0, 3.0), &l));
    }

    #[test]
    fn too_short_polyline_is_an_error() {
        assert_eq!(
            Polyline::new(vec![P2::new(1.0, 1.0), P2::new(1.0, 1.0)]).unwrap_err(),
            GeomError::TooFewPoints(1)
        );
    }
}
