//! Spatial index over polylines or polygons (parry2d BVH of their AABBs).

use crate::geom::P2;
use parry2d::bounding_volume::Aabb;
use parry2d::math::Vector as PVec;
use parry2d::partitioning::{Bvh, BvhBuildStrategy};

/// AABB tree answering "which items may lie within r of p".
#[derive(Clone)]
pub(super) struct SpatialIndex {
    bvh: Bvh,
}

impl std::fmt::Debug for SpatialIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpatialIndex")
            .field("leaves", &self.bvh.leaf_count())
            .finish()
    }
}

fn aabb_of<'a>(points: impl IntoIterator<Item = &'a P2>) -> Aabb {
    let (mut lo, mut hi) = (PVec::splat(f32::MAX), PVec::splat(f32::MIN));
    for p in points {
        let v = PVec::new(p.x as f32, p.y as f32);
        lo = lo.min(v);
        hi = hi.max(v);
    }
    // Pad by a millimetre so f32 rounding never drops an item on the border.
    Aabb::new(lo - PVec::splat(1e-3), hi + PVec::splat(1e-3))
}

impl SpatialIndex {
    /// Index of polylines, one leaf per polyline.
    pub(super) fn from_polylines<'a>(lines: impl Iterator<Item = &'a [P2]>) -> Self {
        let leaves: Vec<Aabb> = lines.map(aabb_of).collect();
        Self {
            bvh: Bvh::from_leaves(BvhBuildStrategy::default(), &leaves),
        }
    }

    /// Index of polygons, one leaf per polygon.
    pub(super) fn from_polygons(polys: &[Vec<P2>]) -> Self {
        let leaves: Vec<Aabb> = polys.iter().map(|p| aabb_of(p.iter())).collect();
        Self {
            bvh: Bvh::from_leaves(BvhBuildStrategy::default(), &leaves),
        }
    }

    /// Items whose box intersects the square of half-size `r` around `p`.
    pub(super) fn candidates_at(&self, p: &P2, r: f64) -> impl Iterator<Item = usize> + '_ {
        let c = PVec::new(p.x as f32, p.y as f32);
        let half = PVec::splat(r as f32 + 1e-3);
        let query = Aabb::new(c - half, c + half);
        let mut hits: Vec<usize> = self
            .bvh
            .intersect_aabb(&query)
            .map(|i| i as usize)
            .collect();
        hits.sort_unstable();
        hits.into_iter()
    }
}
