//! `log_map_archive_<id>.json`: the vector map of an Argoverse 2 scenario,
//! as `av2.map.map_api.ArgoverseStaticMap.from_json` reads it.
//!
//! Writing: every non-sidewalk lane is a lane segment with id = its lane
//! index; left/right boundaries are the centerline offset by half the width;
//! mark types follow the lane graph (`DASHED_WHITE` towards a same-direction
//! neighbour, `DOUBLE_SOLID_YELLOW` when an opposite-direction lane runs
//! along the left edge, `NONE` inside junctions, `SOLID_WHITE` otherwise).
//! Drivable areas (lane strips and junction areas) and crosswalks get the
//! ids after the lanes, so every id of the file is unique.

use crate::atomic::write_atomic;
use crate::error::{DatasetError, Result};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use trafficloop_core::geom::{Polyline, segment_intersection, strip_polygon, wrap_angle};
use trafficloop_core::map::{Crosswalk, LaneSpec};
use trafficloop_core::{Lane, LaneId, LaneKind, Map, MapSpec, P2, V2};

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Point {
    x: f64,
    y: f64,
    #[serde(default)]
    z: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct LaneSegment {
    id: i64,
    is_intersection: bool,
    lane_type: String,
    left_lane_boundary: Vec<Point>,
    left_lane_mark_type: String,
    left_neighbor_id: Option<i64>,
    predecessors: Vec<i64>,
    right_lane_boundary: Vec<Point>,
    right_lane_mark_type: String,
    right_neighbor_id: Option<i64>,
    successors: Vec<i64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct DrivableArea {
    area_boundary: Vec<Point>,
    id: i64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct PedestrianCrossing {
    edge1: Vec<Point>,
    edge2: Vec<Point>,
    id: i64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct StaticMap {
    drivable_areas: BTreeMap<String, DrivableArea>,
    lane_segments: BTreeMap<String, LaneSegment>,
    #[serde(default)]
    pedestrian_crossings: BTreeMap<String, PedestrianCrossing>,
}

fn pts(points: &[P2]) -> Vec<Point> {
    points
        .iter()
        .map(|p| Point {
            x: p.x,
            y: p.y,
            z: 0.0,
        })
        .collect()
}

fn lane_type(kind: LaneKind) -> Option<&'static str> {
    match kind {
        LaneKind::Vehicle => Some("VEHICLE"),
        LaneKind::Bike => Some("BIKE"),
        LaneKind::Bus => Some("BUS"),
        LaneKind::Sidewalk => None,
    }
}

/// Is there an opposite-direction drivable lane just beyond the left edge of `lane`?
fn opposing_on_left(map: &Map, lane: &Lane) -> bool {
    let (c, h) = lane.centerline.at(lane.length() / 2.0);
    let probe = c + V2::new(-h.sin(), h.cos()) * lane.width;
    map.lanes_within(&probe, lane.width / 2.0)
        .into_iter()
        .any(|(id, pos)| {
            let other = map.lane(id);
            id != lane.id
                && other.kind.is_drivable()
                && wrap_angle(pos.heading - h).abs() > 150f64.to_radians()
        })
}

fn build(map: &Map) -> StaticMap {
    let exported = |id: &LaneId| lane_type(map.lane(*id).kind).is_some();
    let mut lane_segments = BTreeMap::new();
    for l in map.lanes() {
        let Some(ty) = lane_type(l.kind) else {
            continue;
        };
        let (left, right) = l.boundaries();
        let left_n = l.left.filter(exported);
        let right_n = l.right.filter(exported);
        let (lm, rm) = if l.is_intersection {
            ("NONE", "NONE")
        } else {
            let lm = if left_n.is_some() {
                "DASHED_WHITE"
            } else if opposing_on_left(map, l) {
                "DOUBLE_SOLID_YELLOW"
            } else {
                "SOLID_WHITE"
            };
            (
                lm,
                if right_n.is_some() {
                    "DASHED_WHITE"
                } else {
                    "SOLID_WHITE"
                },
            )
        };
        let id = l.id.0 as i64;
        lane_segments.insert(
            id.to_string(),
            LaneSegment {
                id,
                is_intersection: l.is_intersection,
                lane_type: ty.to_string(),
                left_lane_boundary: pts(&left),
                left_lane_mark_type: lm.to_string(),
                left_neighbor_id: left_n.map(|n| n.0 as i64),
                predecessors: l
                    .predecessors
                    .iter()
                    .filter(|p| exported(p))
                    .map(|p| p.0 as i64)
                    .collect(),
                right_lane_boundary: pts(&right),
                right_lane_mark_type: rm.to_string(),
                right_neighbor_id: right_n.map(|n| n.0 as i64),
                successors: l
                    .successors
                    .iter()
                    .filter(|s| exported(s))
                    .map(|s| s.0 as i64)
                    .collect(),
            },
        );
    }
    let mut next = map.lanes().len() as i64;
    let mut drivable_areas = BTreeMap::new();
    for a in map.drivable_areas() {
        drivable_areas.insert(
            next.to_string(),
            DrivableArea {
                area_boundary: pts(a),
                id: next,
            },
        );
        next += 1;
    }
    let mut pedestrian_crossings = BTreeMap::new();
    for c in map.crosswalks() {
        if c.polygon.len() != 4 {
            continue;
        }
        pedestrian_crossings.insert(
            next.to_string(),
            PedestrianCrossing {
                edge1: pts(&c.edge1()),
                edge2: pts(&c.edge2()),
                id: next,
            },
        );
        next += 1;
    }
    StaticMap {
        drivable_areas,
        lane_segments,
        pedestrian_crossings,
    }
}

/// The map as the AV2 JSON document (for tests and tools).
pub fn map_to_json(map: &Map) -> serde_json::Value {
    serde_json::to_value(build(map)).expect("the map document serialises")
}

/// Writes the map to `path` (atomically).
pub fn write_map(path: &Path, map: &Map) -> Result<()> {
    let doc = build(map);
    write_atomic(path, |w| {
        serde_json::to_writer(w, &doc).map_err(|e| DatasetError::format(path, format!("json: {e}")))
    })
}

/// Default speed limit (m/s) for lanes read from AV2, which stores none:
/// 50 km/h for vehicle and bus lanes, 20 km/h for bike lanes.
pub fn default_speed_limit(kind: LaneKind) -> f64 {
    match kind {
        LaneKind::Bike => 20.0 / 3.6,
        _ => 50.0 / 3.6,
    }
}

/// Longest lane segment (m) a map may hold: longer ones would be
/// resampled into millions of points by every consumer.
pub const MAX_LANE_LENGTH_M: f64 = 1e5;

/// Every point of the map within [`super::MAX_ABS_POSITION_M`] (the bound
/// of the scenario positions), naming the first that is not.
fn check_points(doc: &StaticMap) -> std::result::Result<(), String> {
    let limit = super::MAX_ABS_POSITION_M;
    let check = |what: String, points: &[Point]| {
        for (i, p) in points.iter().enumerate() {
            for (axis, v) in [("x", p.x), ("y", p.y), ("z", p.z)] {
                if v.is_nan() || v.abs() > limit {
                    return Err(format!(
                        "{what}[{i}].{axis} is {v:e}; expected a coordinate of at most {limit:e} m in magnitude"
                    ));
                }
            }
        }
        Ok(())
    };
    for s in doc.lane_segments.values() {
        check(
            format!("lane segment {}: left_lane_boundary", s.id),
            &s.left_lane_boundary,
        )?;
        check(
            format!("lane segment {}: right_lane_boundary", s.id),
            &s.right_lane_boundary,
        )?;
    }
    for a in doc.drivable_areas.values() {
        check(
            format!("drivable area {}: area_boundary", a.id),
            &a.area_boundary,
        )?;
    }
    for c in doc.pedestrian_crossings.values() {
        check(format!("pedestrian crossing {}: edge1", c.id), &c.edge1)?;
        check(format!("pedestrian crossing {}: edge2", c.id), &c.edge2)?;
    }
    Ok(())
}

fn p2(points: &[Point]) -> Vec<P2> {
    points.iter().map(|p| P2::new(p.x, p.y)).collect()
}

/// Midline of two boundaries: pointwise mean when they have the same number
/// of vertices, else both resampled to the larger count by arc length (as
/// av2's `compute_midpoint_line`).
fn midline(left: &Polyline, right: &Polyline) -> Vec<P2> {
    let (l, r) = (left.points(), right.points());
    if l.len() == r.len() {
        return l
            .iter()
            .zip(r)
            .map(|(a, b)| P2::from((a.coords + b.coords) / 2.0))
            .collect();
    }
    let n = l.len().max(r.len());
    (0..n)
        .map(|i| {
            let f = i as f64 / (n - 1) as f64;
            let a = left.at(f * left.length()).0;
            let b = right.at(f * right.length()).0;
            P2::from((a.coords + b.coords) / 2.0)
        })
        .collect()
}

/// Reads an AV2 map. Lanes become `LaneId`s in order of their AV2 ids;
/// centerlines are the boundary midlines, widths twice the mean distance of
/// the boundary vertices from the centerline, speed limits
/// from `default_speed_limit`; links to lanes outside the file are dropped.
/// Drivable areas that are exactly a lane's strip are left to the lane (so
/// our own files read back to the map that was written); the rest become
/// junction areas. Crosswalks get the vehicle lanes whose centerline crosses
/// them. `city` names the map. Every coordinate must be at most
/// [`super::MAX_ABS_POSITION_M`] in magnitude, every lane segment at most
/// [`MAX_LANE_LENGTH_M`] long and lane segment ids unique.
pub fn read_map(path: &Path, city: &str) -> Result<Map> {
    let text = std::fs::read(path).map_err(|e| DatasetError::io(path, e))?;
    let doc: StaticMap = serde_json::from_slice(&text)
        .map_err(|e| DatasetError::format(path, format!("not an Argoverse 2 map archive: {e}")))?;
    let bad = |r: String| DatasetError::format(path, r);
    check_points(&doc).map_err(bad)?;
    let mut segs: Vec<&LaneSegment> = doc.lane_segments.values().collect();
    segs.sort_by_key(|s| s.id);
    if let Some(w) = segs.windows(2).find(|w| w[0].id == w[1].id) {
        return Err(bad(format!(
            "lane segment id {} appears twice; expected unique ids",
            w[0].id
        )));
    }
    let index: HashMap<i64, LaneId> = segs
        .iter()
        .enumerate()
        .map(|(i, s)| (s.id, LaneId(i as u32)))
        .collect();
    let links = |ids: &[i64]| {
        ids.iter()
            .filter_map(|i| index.get(i).copied())
            .collect::<Vec<_>>()
    };
    let mut lanes = Vec::with_capacity(segs.len());
    let mut strips = Vec::new();
    for s in &segs {
        let kind = match s.lane_type.as_str() {
            "VEHICLE" => LaneKind::Vehicle,
            "BIKE" => LaneKind::Bike,
            "BUS" => LaneKind::Bus,
            other => {
                return Err(bad(format!(
                    "lane segment {}: unknown lane_type `{other}`",
                    s.id
                )));
            }
        };
        let poly = |b: &[Point], side: &str| {
            Polyline::new(p2(b))
                .map_err(|e| bad(format!("lane segment {}: {side}_lane_boundary: {e}", s.id)))
        };
        let (left, right) = (
            poly(&s.left_lane_boundary, "left")?,
            poly(&s.right_lane_boundary, "right")?,
        );
        let center = Polyline::new(midline(&left, &right)).map_err(|e| {
            bad(format!(
                "lane segment {}: boundaries give no centerline: {e}",
                s.id
            ))
        })?;
        if center.length() > MAX_LANE_LENGTH_M {
            return Err(bad(format!(
                "lane segment {}: its centerline is {:.3e} m long; expected at most {MAX_LANE_LENGTH_M:e} m (Argoverse 2 lane segments are tens of metres)",
                s.id,
                center.length()
            )));
        }
        let dist = |b: &Polyline| {
            b.points()
                .iter()
                .map(|p| center.project(p).distance)
                .sum::<f64>()
                / b.points().len() as f64
        };
        let width = dist(&left) + dist(&right);
        if width.is_nan() || width <= 0.0 {
            return Err(bad(format!(
                "lane segment {}: left and right boundaries coincide",
                s.id
            )));
        }
        strips.push(strip_polygon(&center, width / 2.0));
        lanes.push(LaneSpec {
            centerline: center.points().to_vec(),
            width,
            speed_limit: default_speed_limit(kind),
            kind,
            is_intersection: s.is_intersection,
            predecessors: links(&s.predecessors),
            successors: links(&s.successors),
            left: s.left_neighbor_id.and_then(|i| index.get(&i).copied()),
            right: s.right_neighbor_id.and_then(|i| index.get(&i).copied()),
        });
    }
    let mut areas: Vec<&DrivableArea> = doc.drivable_areas.values().collect();
    areas.sort_by_key(|a| a.id);
    let same = |a: &[P2], b: &[P2]| {
        a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p - q).norm() < 1e-6)
    };
    let junction_areas: Vec<Vec<P2>> = areas
        .iter()
        .map(|a| p2(&a.area_boundary))
        .filter(|a| a.len() >= 3 && !strips.iter().any(|s| same(s, a)))
        .collect();
    let mut crossings: Vec<&PedestrianCrossing> = doc.pedestrian_crossings.values().collect();
    crossings.sort_by_key(|c| c.id);
    let mut crosswalks = Vec::new();
    for c in crossings {
        if c.edge1.len() != 2 || c.edge2.len() != 2 {
            return Err(bad(format!(
                "pedestrian crossing {}: edge1 and edge2 need 2 points each",
                c.id
            )));
        }
        let polygon = vec![
            p2(&c.edge1)[0],
            p2(&c.edge1)[1],
            p2(&c.edge2)[1],
            p2(&c.edge2)[0],
        ];
        let crossing_lanes = lanes
            .iter()
            .enumerate()
            .filter(|(_, l)| l.kind != LaneKind::Sidewalk && crosses(&l.centerline, &polygon))
            .map(|(i, _)| LaneId(i as u32))
            .collect();
        crosswalks.push(Crosswalk {
            polygon,
            lane: None,
            crossing_lanes,
        });
    }
    let spec = MapSpec {
        name: city.to_string(),
        lanes,
        junction_areas,
        crosswalks,
        ..Default::default()
    };
    Map::build(spec).map_err(|e| bad(format!("map does not build: {e}")))
}

fn crosses(line: &[P2], polygon: &[P2]) -> bool {
    line.windows(2).any(|s| {
        (0..polygon.len()).any(|i| {
            segment_intersection(&s[0], &s[1], &polygon[i], &polygon[(i + 1) % polygon.len()])
                .is_some()
        })
    })
}
