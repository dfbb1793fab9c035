//! Incremental construction of a [`MapSpec`]: lanes, graph links, neighbours
//! and named entry/exit groups, shared by every generator.

use trafficloop_core::map::{LaneSpec, NamedLanes};
use trafficloop_core::{LaneId, LaneKind, MapSpec, P2};

/// A generated map: the spec `Map::build` takes, plus named exit groups
/// (the spec only carries entries) so ego routes can name their destination.
#[derive(Debug, Clone)]
pub struct GeneratedMap {
    /// The map description.
    pub spec: MapSpec,
    /// Named exit groups ("west" = lanes leaving the map on the west arm).
    pub exits: Vec<NamedLanes>,
}

/// Collects lanes and links; ids are assigned in insertion order.
pub struct MapBuilder {
    spec: MapSpec,
    exits: Vec<NamedLanes>,
}

impl MapBuilder {
    /// An empty map called `name`.
    pub fn new(name: &str) -> Self {
        Self {
            spec: MapSpec {
                name: name.to_string(),
                ..Default::default()
            },
            exits: Vec::new(),
        }
    }

    /// Adds a lane and returns its id.
    pub fn lane(
        &mut self,
        centerline: Vec<P2>,
        width: f64,
        speed: f64,
        kind: LaneKind,
        junction: bool,
    ) -> LaneId {
        let id = LaneId(self.spec.lanes.len() as u32);
        self.spec.lanes.push(LaneSpec {
            centerline,
            width,
            speed_limit: speed,
            kind,
            is_intersection: junction,
            predecessors: Vec::new(),
            successors: Vec::new(),
            left: None,
            right: None,
        });
        id
    }

    /// The lane spec of `id`.
    pub fn get(&self, id: LaneId) -> &LaneSpec {
        &self.spec.lanes[id.index()]
    }

    /// Last centreline point and heading of a lane.
    pub fn end_of(&self, id: LaneId) -> (P2, f64) {
        let c = &self.get(id).centerline;
        let (a, b) = (c[c.len() - 2], c[c.len() - 1]);
        (b, (b.y - a.y).atan2(b.x - a.x))
    }

    /// First centreline point and heading of a lane.
    pub fn start_of(&self, id: LaneId) -> (P2, f64) {
        let c = &self.get(id).centerline;
        (c[0], (c[1].y - c[0].y).atan2(c[1].x - c[0].x))
    }

    /// Links `from -> to` (successor and predecessor, once).
    pub fn link(&mut self, from: LaneId, to: LaneId) {
        let s = &mut self.spec.lanes[from.index()].successors;
        if !s.contains(&to) {
            s.push(to);
        }
        let p = &mut self.spec.lanes[to.index()].predecessors;
        if !p.contains(&from) {
            p.push(from);
        }
    }

    /// Marks `left` and `right` as same-direction neighbours.
    pub fn neighbours(&mut self, left: LaneId, right: LaneId) {
        self.spec.lanes[left.index()].right = Some(right);
        self.spec.lanes[right.index()].left = Some(left);
    }

    /// Sets lanes, left to right, as a neighbour chain.
    pub fn neighbour_chain(&mut self, lanes: &[LaneId]) {
        for w in lanes.windows(2) {
            self.neighbours(w[0], w[1]);
        }
    }

    /// Adds lanes to the entry group `name` (created on first use).
    pub fn entry(&mut self, name: &str, lanes: &[LaneId]) {
        add_named(&mut self.spec.entries, name, lanes);
    }

    /// Adds lanes to the exit group `name` (created on first use).
    pub fn exit(&mut self, name: &str, lanes: &[LaneId]) {
        add_named(&mut self.exits, name, lanes);
    }

    /// Mutable access to the spec for features (signals, crosswalks, areas).
    pub fn spec_mut(&mut self) -> &mut MapSpec {
        &mut self.spec
    }

    /// Finishes the map.
    pub fn finish(self) -> GeneratedMap {
        GeneratedMap {
            spec: self.spec,
            exits: self.exits,
        }
    }
}

fn add_named(groups: &mut Vec<NamedLanes>, name: &str, lanes: &[LaneId]) {
    match groups.iter_mut().find(|g| g.name == name) {
        Some(g) => g.lanes.extend_from_slice(lanes),
        None => groups.push(NamedLanes {
            name: name.to_string(),
            lanes: lanes.to_vec(),
        }),
    }
}
