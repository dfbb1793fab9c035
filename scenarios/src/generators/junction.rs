//! Single junctions: the 4-way `intersection` and the `t_junction`, both
//! signalised or unsignalised, with optional left-turn pockets, crosswalks,
//! sidewalks and bike lanes. Arms are named by compass direction
//! (`east` = +x, `north` = +y); each name is both an entry and an exit group.

use super::builder::{GeneratedMap, MapBuilder};
use super::network::{Edge, End, Network, Node, RoadStyle, junction_setback};
use super::params::{ParamError, SignalParams, count, lane_and_speed, range, rng};
use serde::Deserialize;
use trafficloop_core::P2;
use trafficloop_core::geom::unit;

/// Options every junction generator shares.
#[derive(Debug, Clone, PartialEq)]
struct JunctionStyle {
    lane_width: f64,
    speed: f64,
    turn_lanes: bool,
    sidewalks: bool,
    bike_lanes: bool,
}

impl JunctionStyle {
    fn road(&self, lanes: usize) -> RoadStyle {
        RoadStyle {
            lanes,
            one_way: false,
            lane_width: self.lane_width,
            speed: self.speed,
            pockets: self.turn_lanes,
            sidewalks: self.sidewalks,
            bike_lanes: self.bike_lanes,
        }
    }
}

/// One junction at the origin with straight arms reaching `length` beyond
/// the junction's stop lines, at the given (name, angle in degrees, lanes
/// per direction).
fn single_junction(
    name: &str,
    arms: &[(&str, f64, usize)],
    length: f64,
    style: &JunctionStyle,
    signal: Option<&SignalParams>,
    crosswalks: bool,
    seed: u64,
) -> Result<GeneratedMap, ParamError> {
    let mut rng = rng(seed);
    let node = Node {
        pos: P2::origin(),
        signal: signal.map(|s| s.timing(&mut rng)),
        crosswalks,
    };
    let widths: Vec<(f64, f64)> = arms
        .iter()
        .map(|a| (a.1.to_radians(), style.road(a.2).half_width()))
        .collect();
    let reach = junction_setback(&widths, crosswalks) + length;
    let edges = arms
        .iter()
        .map(|(arm, deg, lanes)| Edge {
            axis: vec![P2::origin(), P2::origin() + unit(deg.to_radians()) * reach],
            a: End::Node(0),
            b: End::Free(arm.to_string()),
            style: style.road(*lanes),
        })
        .collect();
    let net = Network {
        nodes: vec![node],
        edges,
    };
    let mut b = MapBuilder::new(name);
    net.build(&mut b)
        .map_err(|m| ParamError::new("arm_length", m))?;
    Ok(b.finish())
}

/// `generator = "intersection"`: a 4-way intersection.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IntersectionParams {
    /// Length of each arm beyond the junction's stop lines (m).
    pub arm_length: f64,
    /// Lanes per direction on the east-west road.
    pub lanes_ew: usize,
    /// Lanes per direction on the north-south road.
    pub lanes_ns: usize,
    /// Lane width (m).
    pub lane_width: f64,
    /// Speed limit (m/s).
    pub speed: f64,
    /// Fixed-time signals (false = unsignalised, priority by gap acceptance).
    pub signalised: bool,
    /// Left-turn pockets with protected left phases.
    pub turn_lanes: bool,
    /// Crosswalks across every arm.
    pub crosswalks: bool,
    /// Sidewalks along every arm.
    pub sidewalks: bool,
    /// Bike lanes along every arm.
    pub bike_lanes: bool,
    /// Signal plan.
    pub signals: SignalParams,
}

impl Default for IntersectionParams {
    fn default() -> Self {
        Self {
            arm_length: 120.0,
            lanes_ew: 2,
            lanes_ns: 1,
            lane_width: 3.5,
            speed: 13.9,
            signalised: true,
            turn_lanes: false,
            crosswalks: true,
            sidewalks: true,
            bike_lanes: false,
            signals: SignalParams::default(),
        }
    }
}

impl IntersectionParams {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), ParamError> {
        range("arm_length", self.arm_length, 60.0, 1000.0)?;
        count("lanes_ew", self.lanes_ew, 1, 3)?;
        count("lanes_ns", self.lanes_ns, 1, 3)?;
        lane_and_speed(self.lane_width, self.speed)?;
        self.signals.validate()
    }

    /// Builds the map; the seed draws the signal offset.
    pub fn generate(&self, seed: u64) -> Result<GeneratedMap, ParamError> {
        let style = JunctionStyle {
            lane_width: self.lane_width,
            speed: self.speed,
            turn_lanes: self.turn_lanes,
            sidewalks: self.sidewalks,
            bike_lanes: self.bike_lanes,
        };
        let arms = [
            ("east", 0.0, self.lanes_ew),
            ("north", 90.0, self.lanes_ns),
            ("west", 180.0, self.lanes_ew),
            ("south", 270.0, self.lanes_ns),
        ];
        let signal = self.signalised.then_some(&self.signals);
        single_junction(
            "intersection",
            &arms,
            self.arm_length,
            &style,
            signal,
            self.crosswalks,
            seed,
        )
    }
}

/// `generator = "t_junction"`: a through road (west-east) and a stem
/// (`south`) meeting it at `stem_angle_deg`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TJunctionParams {
    /// Length of each arm beyond the junction's stop lines (m).
    pub arm_length: f64,
    /// Lanes per direction on the through road.
    pub main_lanes: usize,
    /// Lanes per direction on the stem.
    pub stem_lanes: usize,
    /// Angle between the east arm and the stem, clockwise (degrees; 90 = perpendicular).
    pub stem_angle_deg: f64,
    /// Lane width (m).
    pub lane_width: f64,
    /// Speed limit (m/s).
    pub speed: f64,
    /// Fixed-time signals.
    pub signalised: bool,
    /// Left-turn pockets.
    pub turn_lanes: bool,
    /// Crosswalks across every arm.
    pub crosswalks: bool,
    /// Sidewalks.
    pub sidewalks: bool,
    /// Bike lanes.
    pub bike_lanes: bool,
    /// Signal plan.
    pub signals: SignalParams,
}

impl Default for TJunctionParams {
    fn default() -> Self {
        Self {
            arm_length: 120.0,
            main_lanes: 1,
            stem_lanes: 1,
            stem_angle_deg: 90.0,
            lane_width: 3.5,
            speed: 13.9,
            signalised: false,
            turn_lanes: false,
            crosswalks: true,
            sidewalks: true,
            bike_lanes: false,
            signals: SignalParams::default(),
        }
    }
}

impl TJunctionParams {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), ParamError> {
        range("arm_length", self.arm_length, 60.0, 1000.0)?;
        count("main_lanes", self.main_lanes, 1, 3)?;
        count("stem_lanes", self.stem_lanes, 1, 2)?;
        range("stem_angle_deg", self.stem_angle_deg, 60.0, 120.0)?;
        lane_and_speed(self.lane_width, self.speed)?;
        self.signals.validate()
    }

    /// Builds the map; the seed draws the signal offset.
    pub fn generate(&self, seed: u64) -> Result<GeneratedMap, ParamError> {
        let style = JunctionStyle {
            lane_width: self.lane_width,
            speed: self.speed,
            turn_lanes: self.turn_lanes,
            sidewalks: self.sidewalks,
            bike_lanes: self.bike_lanes,
        };
        let arms = [
            ("east", 0.0, self.main_lanes),
            ("west", 180.0, self.main_lanes),
            ("south", -self.stem_angle_deg, self.stem_lanes),
        ];
        let signal = self.signalised.then_some(&self.signals);
        single_junction(
            "t_junction",
            &arms,
            self.arm_length,
            &style,
            signal,
            self.crosswalks,
            seed,
        )
    }
}
