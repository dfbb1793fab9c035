//! `generator = "town_grid"`: a small town of `rows x cols` junctions joined
//! by straight road segments, with arms leaving the map at the border.
//! Border arms are named `west_r{row}`, `east_r{row}`, `south_c{col}` and
//! `north_c{col}` (row 0 is the southernmost, col 0 the westernmost).

use super::builder::{GeneratedMap, MapBuilder};
use super::network::{Edge, End, Network, Node, RoadStyle, junction_setback};
use super::params::{ParamError, SignalParams, count, lane_and_speed, range, rng};
use serde::Deserialize;
use trafficloop_core::P2;

/// Which junctions get signals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SignalPattern {
    /// Every junction.
    All,
    /// None (all priority/gap acceptance).
    None,
    /// A checkerboard: junctions with even row + col.
    Alternate,
}

/// Parameters of the town grid.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TownGridParams {
    /// Junction rows.
    pub rows: usize,
    /// Junction columns.
    pub cols: usize,
    /// Distance between neighbouring junction centres (m).
    pub block_length: f64,
    /// Length of the border arms beyond the outer junctions' stop lines (m).
    pub arm_length: f64,
    /// Lanes per direction on every road.
    pub lanes: usize,
    /// Lane width (m).
    pub lane_width: f64,
    /// Speed limit (m/s).
    pub speed: f64,
    /// Which junctions are signalised.
    pub signals_at: SignalPattern,
    /// Left-turn pockets before every junction.
    pub turn_lanes: bool,
    /// Crosswalks at every junction.
    pub crosswalks: bool,
    /// Sidewalks along every road.
    pub sidewalks: bool,
    /// Bike lanes along every road.
    pub bike_lanes: bool,
    /// Signal plan (offsets drawn per junction from the seed).
    pub signals: SignalParams,
}

impl Default for TownGridParams {
    fn default() -> Self {
        Self {
            rows: 2,
            cols: 3,
            block_length: 140.0,
            arm_length: 80.0,
            lanes: 1,
            lane_width: 3.5,
            speed: 13.9,
            signals_at: SignalPattern::Alternate,
            turn_lanes: false,
            crosswalks: true,
            sidewalks: true,
            bike_lanes: false,
            signals: SignalParams::default(),
        }
    }
}

impl TownGridParams {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), ParamError> {
        count("rows", self.rows, 1, 5)?;
        count("cols", self.cols, 1, 5)?;
        range("block_length", self.block_length, 80.0, 500.0)?;
        range("arm_length", self.arm_length, 60.0, 500.0)?;
        count("lanes", self.lanes, 1, 2)?;
        lane_and_speed(self.lane_width, self.speed)?;
        self.signals.validate()
    }

    /// Builds the map; the seed draws each junction's signal offset.
    pub fn generate(&self, seed: u64) -> Result<GeneratedMap, ParamError> {
        let mut rng = rng(seed);
        let style = RoadStyle {
            lanes: self.lanes,
            one_way: false,
            lane_width: self.lane_width,
            speed: self.speed,
            pockets: self.turn_lanes,
            sidewalks: self.sidewalks,
            bike_lanes: self.bike_lanes,
        };
        let id = |r: usize, c: usize| r * self.cols + c;
        let pos = |r: usize, c: usize| {
            P2::new(c as f64 * self.block_length, r as f64 * self.block_length)
        };
        let mut nodes = Vec::new();
        for r in 0..self.rows {
            for c in 0..self.cols {
                let signalised = match self.signals_at {
                    SignalPattern::All => true,
                    SignalPattern::None => false,
                    SignalPattern::Alternate => (r + c) % 2 == 0,
                };
                nodes.push(Node {
                    pos: pos(r, c),
                    signal: signalised.then(|| self.signals.timing(&mut rng)),
                    crosswalks: self.crosswalks,
                });
            }
        }
        let hw = style.half_width();
        let square: Vec<(f64, f64)> = (0..4)
            .map(|k| (k as f64 * std::f64::consts::FRAC_PI_2, hw))
            .collect();
        let setback = junction_setback(&square, self.crosswalks);
        let mut edges = Vec::new();
        let mut road = |a: End, pa: P2, b: End, pb: P2| {
            edges.push(Edge {
                axis: vec![pa, pb],
                a,
                b,
                style: style.clone(),
            })
        };
        for r in 0..self.rows {
            for c in 0..self.cols {
                let p = pos(r, c);
                if c + 1 < self.cols {
                    road(
                        End::Node(id(r, c)),
                        p,
                        End::Node(id(r, c + 1)),
                        pos(r, c + 1),
                    );
                }
                if r + 1 < self.rows {
                    road(
                        End::Node(id(r, c)),
                        p,
                        End::Node(id(r + 1, c)),
                        pos(r + 1, c),
                    );
                }
                let arm = self.arm_length + setback;
                if c == 0 {
                    road(
                        End::Node(id(r, c)),
                        p,
                        End::Free(format!("west_r{r}")),
                        p + P2::new(-arm, 0.0).coords,
                    );
                }
                if c + 1 == self.cols {
                    road(
                        End::Node(id(r, c)),
                        p,
                        End::Free(format!("east_r{r}")),
                        p + P2::new(arm, 0.0).coords,
                    );
                }
                if r == 0 {
                    road(
                        End::Node(id(r, c)),
                        p,
                        End::Free(format!("south_c{c}")),
                        p + P2::new(0.0, -arm).coords,
                    );
                }
                if r + 1 == self.rows {
                    road(
                        End::Node(id(r, c)),
                        p,
                        End::Free(format!("north_c{c}")),
                        p + P2::new(0.0, arm).coords,
                    );
                }
            }
        }
        let net = Network { nodes, edges };
        let mut b = MapBuilder::new("town_grid");
        net.build(&mut b)
            .map_err(|m| ParamError::new("block_length", m))?;
        Ok(b.finish())
    }
}
