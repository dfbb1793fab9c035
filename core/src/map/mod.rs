//! The lane map: lanes and their graph, drivable area, crosswalks, stop lines
//! and traffic signals, with the spatial queries every crate needs.
//!
//! Geometry (what is where) lives in the `lane` and `area` modules; the lane
//! graph (what connects to what) in `graph`; consistency checks in [`validate`].

mod area;
mod drivable;
mod graph;
mod index;
mod lane;
mod signal;
pub mod validate;

pub use area::{Crosswalk, StopLine};
pub use graph::{LaneSequence, RouteError};
pub use lane::{Lane, LaneConflict, LaneId, LaneKind, LanePosition, TurnKind};
pub use signal::{SignalController, SignalHead, SignalId, SignalPhase, SignalState};

use crate::geom::{P2, Polyline, point_in_polygon, segment_distance};
use index::SpatialIndex;
use serde::{Deserialize, Serialize};

/// A named group of entry (or exit) lanes, e.g. the "west" arm of a junction.
/// Demand in scenario files refers to entries by these names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedLanes {
    /// Name used in scenario files.
    pub name: String,
    /// Lanes of the group.
    pub lanes: Vec<LaneId>,
}

/// The raw description of a map, as generators and parsers produce it.
/// [`Map::build`] turns it into a queryable [`Map`].
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct MapSpec {
    /// Name of the map (shown in reports; the AV2 "city").
    pub name: String,
    /// Lanes; `LaneId(i)` must be the i-th lane.
    pub lanes: Vec<LaneSpec>,
    /// Extra drivable polygons (junction areas, shoulders) beyond the lane strips.
    pub junction_areas: Vec<Vec<P2>>,
    /// Pedestrian crossings.
    pub crosswalks: Vec<Crosswalk>,
    /// Stop lines.
    pub stop_lines: Vec<StopLine>,
    /// Signal heads, each bound to a lane.
    pub signal_heads: Vec<SignalHead>,
    /// Fixed-time signal controllers.
    pub signal_controllers: Vec<SignalController>,
    /// Named entry groups (for demand).
    pub entries: Vec<NamedLanes>,
}

/// One lane as generators describe it, before geometry is indexed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LaneSpec {
    /// Centerline, in driving direction, >= 2 points.
    pub centerline: Vec<P2>,
    /// Width in metres.
    pub width: f64,
    /// Speed limit in m/s.
    pub speed_limit: f64,
    /// What uses the lane.
    pub kind: LaneKind,
    /// Inside a junction.
    pub is_intersection: bool,
    /// Lanes that lead into this one.
    pub predecessors: Vec<LaneId>,
    /// Lanes this one leads to.
    pub successors: Vec<LaneId>,
    /// Neighbour to the left, same direction.
    pub left: Option<LaneId>,
    /// Neighbour to the right, same direction.
    pub right: Option<LaneId>,
}

impl LaneSpec {
    /// A 3.5 m vehicle lane at 15 m/s along `centerline`, outside junctions,
    /// linked to nothing: the lane hand-built maps start from (set the rest
    /// with `LaneSpec { successors, ..LaneSpec::vehicle(points) }`).
    pub fn vehicle(centerline: Vec<P2>) -> Self {
        Self {
            centerline,
            width: 3.5,
            speed_limit: 15.0,
            kind: LaneKind::Vehicle,
            is_intersection: false,
            predecessors: Vec::new(),
            successors: Vec::new(),
            left: None,
            right: None,
        }
    }
}

/// A queryable lane map. Immutable once built; share it with `Arc`.
#[derive(Debug, Clone)]
pub struct Map {
    name: String,
    lanes: Vec<Lane>,
    drivable: Vec<Vec<P2>>,
    crosswalks: Vec<Crosswalk>,
    stop_lines: Vec<StopLine>,
    signal_heads: Vec<SignalHead>,
    signal_controllers: Vec<SignalController>,
    entries: Vec<NamedLanes>,
    lane_index: SpatialIndex,
    drivable_index: SpatialIndex,
    spec: MapSpec,
}

/// Errors building a map from a [`MapSpec`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapError {
    /// A lane's geometry is unusable.
    #[error("lane {lane}: {reason}")]
    BadLane {
        /// Lane index.
        lane: u32,
        /// What is wrong.
        reason: String,
    },
    /// A reference to a lane that does not exist.
    #[error("lane {lane} refers to lane {target} in `{field}`, but the map has only {count} lanes")]
    DanglingLane {
        /// Referring lane.
        lane: u32,
        /// Missing target.
        target: u32,
        /// Field holding the reference.
        field: &'static str,
        /// Number of lanes.
        count: usize,
    },
}

impl Map {
    /// Builds the map: lane polylines, junction conflicts, drivable area
    /// (every non-sidewalk lane strip, the junction areas and the patches
    /// at kinked lane joints, see the `drivable` module) and indices.
    pub fn build(spec: MapSpec) -> Result<Self, MapError> {
        let count = spec.lanes.len();
        let check = |lane: usize, ids: &[LaneId], field: &'static str| -> Result<(), MapError> {
            for id in ids {
                if id.index() >= count {
                    return Err(MapError::DanglingLane {
                        lane: lane as u32,
                        target: id.0,
                        field,
                        count,
                    });
                }
            }
            Ok(())
        };
        let mut lanes = Vec::with_capacity(count);
        for (i, l) in spec.lanes.iter().enumerate() {
            check(i, &l.predecessors, "predecessors")?;
            check(i, &l.successors, "successors")?;
            check(i, l.left.as_slice(), "left")?;
            check(i, l.right.as_slice(), "right")?;
            if !(l.width > 0.0 && l.width.is_finite()) {
                return Err(MapError::BadLane {
                    lane: i as u32,
                    reason: format!("width must be > 0, got {}", l.width),
                });
            }
            if !(l.speed_limit > 0.0 && l.speed_limit.is_finite()) {
                return Err(MapError::BadLane {
                    lane: i as u32,
                    reason: format!("speed_limit must be > 0 m/s, got {}", l.speed_limit),
                });
            }
            let centerline =
                Polyline::new(l.centerline.clone()).map_err(|e| MapError::BadLane {
                    lane: i as u32,
                    reason: format!("centerline: {e}"),
                })?;
            lanes.push(Lane::new(LaneId(i as u32), l, centerline));
        }
        lane::compute_conflicts(&mut lanes);
        let drivable = drivable::drivable_polygons(&lanes, &spec.junction_areas);
        let lane_index = SpatialIndex::from_polylines(lanes.iter().map(|l| l.centerline.points()));
        let drivable_index = SpatialIndex::from_polygons(&drivable);
        Ok(Self {
            name: spec.name.clone(),
            lanes,
            drivable,
            crosswalks: spec.crosswalks.clone(),
            stop_lines: spec.stop_lines.clone(),
            signal_heads: spec.signal_heads.clone(),
            signal_controllers: spec.signal_controllers.clone(),
            entries: spec.entries.clone(),
            lane_index,
            drivable_index,
            spec,
        })
    }

    /// The description this map was built from (for export and cropping).
    pub fn spec(&self) -> &MapSpec {
        &self.spec
    }

    /// Map name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// All lanes; `lanes()[id.index()]` is lane `id`.
    pub fn lanes(&self) -> &[Lane] {
        &self.lanes
    }

    /// One lane.
    pub fn lane(&self, id: LaneId) -> &Lane {
        &self.lanes[id.index()]
    }

    /// Drivable-area polygons (lane strips and junction areas).
    pub fn drivable_areas(&self) -> &[Vec<P2>] {
        &self.drivable
    }

    /// Pedestrian crossings.
    pub fn crosswalks(&self) -> &[Crosswalk] {
        &self.crosswalks
    }

    /// Stop lines.
    pub fn stop_lines(&self) -> &[StopLine] {
        &self.stop_lines
    }

    /// Signal heads.
    pub fn signal_heads(&self) -> &[SignalHead] {
        &self.signal_heads
    }

    /// Signal controllers.
    pub fn signal_controllers(&self) -> &[SignalController] {
        &self.signal_controllers
    }

    /// Named entry groups.
    pub fn entries(&self) -> &[NamedLanes] {
        &self.entries
    }

    /// Lanes without predecessors (where traffic enters the map).
    pub fn entry_lanes(&self) -> impl Iterator<Item = &Lane> {
        self.lanes.iter().filter(|l| l.predecessors.is_empty())
    }

    /// Lanes without successors (where traffic leaves the map).
    pub fn exit_lanes(&self) -> impl Iterator<Item = &Lane> {
        self.lanes.iter().filter(|l| l.successors.is_empty())
    }

    /// Exact test: is `p` inside any drivable polygon?
    pub fn in_drivable_area(&self, p: &P2) -> bool {
        self.drivable_polygon_at(p, None).is_some()
    }

    /// A drivable polygon (index into [`Map::drivable_areas`]) that contains
    /// `p`, or `None` off the drivable area: the same answer as
    /// [`Map::in_drivable_area`]. `hint` is tried first, so a caller that
    /// passes the answer for a nearby point (the same agent one step
    /// earlier) usually skips the spatial query.
    pub fn drivable_polygon_at(&self, p: &P2, hint: Option<usize>) -> Option<usize> {
        if let Some(h) = hint
            && self
                .drivable
                .get(h)
                .is_some_and(|poly| point_in_polygon(p, poly))
        {
            return Some(h);
        }
        self.drivable_index
            .candidates_at(p, 0.0)
            .find(|&i| point_in_polygon(p, &self.drivable[i]))
    }

    /// How far `p` lies outside the drivable area (m): 0 inside it, else
    /// the distance to the nearest drivable polygon's boundary, or `None`
    /// when no drivable polygon comes within `max_radius`. Says how deep an
    /// off-road excursion is, where [`Map::in_drivable_area`] says only
    /// whether it happened.
    pub fn distance_outside_drivable(&self, p: &P2, max_radius: f64) -> Option<f64> {
        if self.in_drivable_area(p) {
            return Some(0.0);
        }
        let boundary_distance = |poly: &[P2]| {
            (0..poly.len())
                .map(|i| segment_distance(p, &poly[i], &poly[(i + 1) % poly.len()]))
                .fold(f64::INFINITY, f64::min)
        };
        let mut r = 2.0f64.min(max_radius);
        loop {
            let d = self
                .drivable_index
                .candidates_at(p, r)
                .map(|i| boundary_distance(&self.drivable[i]))
                .fold(f64::INFINITY, f64::min);
            // Candidates come from bounding boxes grown by `r`, so only a
            // distance within `r` is sure to be the nearest.
            if d <= r {
                return Some(d);
            }
            if r >= max_radius {
                return None;
            }
            r = (r * 4.0).min(max_radius);
        }
    }

    /// Lanes whose centerline comes within `radius` of `p`, nearest first.
    pub fn lanes_within(&self, p: &P2, radius: f64) -> Vec<(LaneId, LanePosition)> {
        let mut out: Vec<(LaneId, LanePosition)> = self
            .lane_index
            .candidates_at(p, radius)
            .filter_map(|i| {
                let pos = self.lanes[i].position_of(p);
                (pos.distance <= radius).then_some((LaneId(i as u32), pos))
            })
            .collect();
        out.sort_by(|a, b| a.1.distance.total_cmp(&b.1.distance).then(a.0.cmp(&b.0)));
        out
    }

    /// The lane nearest to `p` (searching outwards up to `max_radius`).
    pub fn nearest_lane(&self, p: &P2, max_radius: f64) -> Option<(LaneId, LanePosition)> {
        let mut r = 5.0f64.min(max_radius);
        loop {
            if let Some(hit) = self.lanes_within(p, r).into_iter().next() {
                return Some(hit);
            }
            if r >= max_radius {
                return None;
            }
            r = (r * 4.0).min(max_radius);
        }
    }

    /// The lane that best explains an agent at `p` moving with `heading`:
    /// nearest centerline within `max_radius`, penalising heading mismatch
    /// (so opposite-direction lanes lose) and preferring lanes the point is on.
    pub fn best_lane_for(
        &self,
        p: &P2,
        heading: f64,
        max_radius: f64,
        kinds: &[LaneKind],
    ) -> Option<(LaneId, LanePosition)> {
        self.lanes_within(p, max_radius)
            .into_iter()
            .filter(|(id, _)| kinds.is_empty() || kinds.contains(&self.lane(*id).kind))
            .map(|(id, pos)| {
                let dpsi = crate::geom::wrap_angle(pos.heading - heading).abs();
                let off = (pos.distance - self.lane(id).width / 2.0).max(0.0);
                (id, pos, off + pos.distance * 0.1 + 4.0 * (1.0 - dpsi.cos()))
            })
            .min_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(&b.0)))
            .map(|(id, pos, _)| (id, pos))
    }

    /// Signal head index of the signal controlling `lane`, if any.
    pub fn signal_for_lane(&self, lane: LaneId) -> Option<&SignalHead> {
        self.signal_heads.iter().find(|h| h.lane == lane)
    }

    /// State of a signal head at simulation time `t` seconds.
    pub fn signal_state(&self, head: &SignalHead, t: f64) -> SignalState {
        self.signal_controllers
            .get(head.controller)
            .map(|c| c.state_at(t, head.group))
            .unwrap_or(SignalState::Green)
    }

    /// A copy of the map holding only lanes within `radius` of `center` (their
    /// graph links restricted to kept lanes) and the areas near it.
    pub fn crop(&self, center: &P2, radius: f64) -> Map {
        let keep: Vec<LaneId> = self
            .lanes_within(center, radius)
            .into_iter()
            .map(|(id, _)| id)
            .collect();
        let mut keep_sorted = keep.clone();
        keep_sorted.sort();
        let remap = |id: &LaneId| keep_sorted.binary_search(id).ok().map(|i| LaneId(i as u32));
        let lanes: Vec<LaneSpec> = keep_sorted
            .iter()
            .map(|id| {
                let l = self.lane(*id);
                LaneSpec {
                    centerline: l.centerline.points().to_vec(),
                    width: l.width,
                    speed_limit: l.speed_limit,
                    kind: l.kind,
                    is_intersection: l.is_intersection,
                    predecessors: l.predecessors.iter().filter_map(remap).collect(),
                    successors: l.successors.iter().filter_map(remap).collect(),
                    left: l.left.as_ref().and_then(remap),
                    right: l.right.as_ref().and_then(remap),
                }
            })
            .collect();
        let near = |poly: &[P2]| poly.iter().any(|q| (q - center).norm() <= radius * 1.5);
        let spec = MapSpec {
            name: self.name.clone(),
            lanes,
            junction_areas: self
                .spec
                .junction_areas
                .iter()
                .filter(|a| near(a))
                .cloned()
                .collect(),
            crosswalks: self
                .crosswalks
                .iter()
                .filter(|c| near(&c.polygon))
                .map(|c| Crosswalk {
                    lane: c.lane.as_ref().and_then(remap),
                    crossing_lanes: c.crossing_lanes.iter().filter_map(remap).collect(),
                    polygon: c.polygon.clone(),
                })
                .collect(),
            stop_lines: self
                .stop_lines
                .iter()
                .filter_map(|s| remap(&s.lane).map(|lane| StopLine { lane, ..s.clone() }))
                .collect(),
            signal_heads: self
                .signal_heads
                .iter()
                .filter_map(|h| remap(&h.lane).map(|lane| SignalHead { lane, ..h.clone() }))
                .collect(),
            signal_controllers: self.signal_controllers.clone(),
            entries: Vec::new(),
        };
        Map::build(spec).expect("a crop of a valid map is valid")
    }
}
