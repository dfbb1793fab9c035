//! `generator = "custom"`: lanes listed in the scenario file itself. The
//! map is checked with `sim::map::validate::check` like a generated one, so
//! a disconnected or kinked custom map is an error naming the lane.

use super::builder::{GeneratedMap, MapBuilder};
use super::params::ParamError;
use serde::Deserialize;
use trafficloop_core::map::validate;
use trafficloop_core::{LaneId, LaneKind, Map, P2};

fn default_width() -> f64 {
    3.5
}
fn default_speed() -> f64 {
    13.9
}
fn default_kind() -> LaneKind {
    LaneKind::Vehicle
}

/// One lane of a custom map (`[[map.lanes]]`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomLane {
    /// Centreline `[[x, y], ...]` in driving direction (m).
    pub centerline: Vec<[f64; 2]>,
    /// Width (m).
    #[serde(default = "default_width")]
    pub width: f64,
    /// Speed limit (m/s).
    #[serde(default = "default_speed")]
    pub speed_limit: f64,
    /// `vehicle`, `bike`, `bus` or `sidewalk`.
    #[serde(default = "default_kind")]
    pub kind: LaneKind,
    /// Inside a junction.
    #[serde(default)]
    pub is_intersection: bool,
    /// Indices of the lanes this one leads to (predecessors are derived).
    #[serde(default)]
    pub successors: Vec<u32>,
    /// Same-direction neighbour on the left.
    #[serde(default)]
    pub left: Option<u32>,
    /// Same-direction neighbour on the right.
    #[serde(default)]
    pub right: Option<u32>,
}

/// A named group of lanes (`[[map.entries]]`, `[[map.exits]]`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomGroup {
    /// Name used by demand and ego routes.
    pub name: String,
    /// Lane indices.
    pub lanes: Vec<u32>,
}

/// A map written out lane by lane.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomMap {
    /// Map name.
    #[serde(default = "default_name")]
    pub name: String,
    /// Lanes; lane i is `LaneId(i)`.
    pub lanes: Vec<CustomLane>,
    /// Named entries.
    #[serde(default)]
    pub entries: Vec<CustomGroup>,
    /// Named exits.
    #[serde(default)]
    pub exits: Vec<CustomGroup>,
}

fn default_name() -> String {
    "custom".into()
}

impl CustomMap {
    /// Builds the map and checks it: references, geometry and every
    /// `validate::check` invariant. Errors name the lane (`lanes[i]`).
    pub fn generate(&self) -> Result<GeneratedMap, ParamError> {
        if self.lanes.is_empty() {
            return Err(ParamError::new(
                "lanes",
                "a custom map needs at least one lane",
            ));
        }
        let n = self.lanes.len() as u32;
        let mut b = MapBuilder::new(&self.name);
        for l in &self.lanes {
            let pts = l.centerline.iter().map(|p| P2::new(p[0], p[1])).collect();
            b.lane(pts, l.width, l.speed_limit, l.kind, l.is_intersection);
        }
        let bad = |field: String, id: u32| {
            ParamError::new(
                &field,
                format!(
                    "refers to lane {id}, but the map has lanes 0..{}",
                    n.saturating_sub(1)
                ),
            )
        };
        for (i, l) in self.lanes.iter().enumerate() {
            for s in &l.successors {
                if *s >= n {
                    return Err(bad(format!("lanes[{i}].successors"), *s));
                }
                b.link(LaneId(i as u32), LaneId(*s));
            }
            for (field, side) in [("left", l.left), ("right", l.right)] {
                if let Some(s) = side
                    && s >= n
                {
                    return Err(bad(format!("lanes[{i}].{field}"), s));
                }
            }
            if let Some(s) = l.left {
                b.spec_mut().lanes[i].left = Some(LaneId(s));
            }
            if let Some(s) = l.right {
                b.spec_mut().lanes[i].right = Some(LaneId(s));
            }
        }
        for (list, groups) in [("entries", &self.entries), ("exits", &self.exits)] {
            for (g, group) in groups.iter().enumerate() {
                if let Some(bad_id) = group.lanes.iter().find(|id| **id >= n) {
                    return Err(bad(format!("{list}[{g}].lanes"), *bad_id));
                }
                let ids: Vec<LaneId> = group.lanes.iter().map(|i| LaneId(*i)).collect();
                if list == "entries" {
                    b.entry(&group.name, &ids)
                } else {
                    b.exit(&group.name, &ids)
                }
            }
        }
        let generated = b.finish();
        let map = Map::build(generated.spec.clone()).map_err(|e| match &e {
            trafficloop_core::map::MapError::BadLane { lane, reason } => {
                ParamError::new(&format!("lanes[{lane}]"), reason.clone())
            }
            trafficloop_core::map::MapError::DanglingLane { lane, .. } => {
                ParamError::new(&format!("lanes[{lane}]"), e.to_string())
            }
        })?;
        if let Some(issue) = validate::check(&map).into_iter().next() {
            return Err(ParamError::new(
                &format!("lanes[{}]", issue.lane),
                format!(
                    "lane {} {} (a custom map must be connected and smooth)",
                    issue.lane, issue.problem
                ),
            ));
        }
        Ok(generated)
    }
}
