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

/// Largest |x| and |y| (m) of a custom lane's centreline point.
pub const MAX_ABS_COORDINATE_M: f64 = 1e5;
/// Longest custom lane (m): the map checks sample every lane once a metre,
/// so a lane 1e9 m long took minutes to load (the generators' longest
/// lanes are a few kilometres).
pub const MAX_LANE_LENGTH_M: f64 = 1e4;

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
        for (i, l) in self.lanes.iter().enumerate() {
            let field = format!("lanes[{i}].centerline");
            for (j, p) in l.centerline.iter().enumerate() {
                if !(p[0].abs() <= MAX_ABS_COORDINATE_M && p[1].abs() <= MAX_ABS_COORDINATE_M) {
                    return Err(ParamError::new(
                        &field,
                        format!(
                            "point {j} is [{:e}, {:e}]; coordinates must be finite and at most {MAX_ABS_COORDINATE_M:e} m in magnitude",
                            p[0], p[1]
                        ),
                    ));
                }
            }
            let length: f64 = l
                .centerline
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                .sum();
            if length > MAX_LANE_LENGTH_M {
                return Err(ParamError::new(
                    &field,
                    format!(
                        "the lane is {length:.0} m long; a custom lane may be at most {MAX_LANE_LENGTH_M:e} m long (split it into successive lanes)"
                    ),
                ));
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn lane(centerline: Vec<[f64; 2]>) -> CustomLane {
        CustomLane {
            centerline,
            width: default_width(),
            speed_limit: default_speed(),
            kind: default_kind(),
            is_intersection: false,
            successors: vec![],
            left: None,
            right: None,
        }
    }

    /// `generate` on a one-lane map, given 10 s: the map checks used to
    /// sample a lane once a metre, so a lane 1e9 m long (found by `cargo
    /// fuzz`, target scenario_toml) ran for minutes, and 1e300 m forever.
    #[allow(clippy::result_large_err)] // the test sends the generator's own Result through a channel
    fn generate_one(centerline: Vec<[f64; 2]>) -> Result<GeneratedMap, ParamError> {
        let group = |name: &str| CustomGroup {
            name: name.into(),
            lanes: vec![0],
        };
        let map = CustomMap {
            name: default_name(),
            lanes: vec![lane(centerline)],
            entries: vec![group("a")],
            exits: vec![group("b")],
        };
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || tx.send(map.generate()));
        rx.recv_timeout(std::time::Duration::from_secs(10))
            .expect("generate answers within 10 s")
    }

    #[test]
    fn a_lane_too_long_is_an_error_naming_it_not_a_hang() {
        let e = generate_one(vec![[0.0, 0.0], [9e4, 0.0], [9e4, 9e4]]).unwrap_err();
        assert_eq!(e.field, "lanes[0].centerline");
        assert!(e.message.contains("at most 1e4 m long"), "{}", e.message);
        let e = generate_one(vec![[0.0, 0.0], [1e300, 0.0]]).unwrap_err();
        assert_eq!(e.field, "lanes[0].centerline");
        assert!(
            e.message.contains("point 1 is [1e300, 0e0]"),
            "{}",
            e.message
        );
        // Long but allowed: loads.
        generate_one(vec![[0.0, 0.0], [9e3, 0.0]]).unwrap();
    }
}
