//! Open roads without junctions: a multi-lane straight or curved road
//! (`road`) and an S-curve (`s_curve`). Entry/exit groups are `west` (the
//! start of the axis) and `east` (its end).

use super::builder::{GeneratedMap, MapBuilder};
use super::curves::PathBuilder;
use super::network::{Edge, End, Network, RoadStyle};
use super::params::{ParamError, count, lane_and_speed, range};
use serde::Deserialize;
use trafficloop_core::P2;

/// Speed limit on a curve of `radius`: lateral acceleration at most 3 m/s^2.
fn curve_speed(speed: f64, radius: f64) -> f64 {
    speed.min((3.0 * radius).sqrt()).max(8.0)
}

/// `generator = "road"`: a straight (`curve_deg = 0`) or constant-radius
/// curved multi-lane road.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RoadParams {
    /// Length along the axis (m).
    pub length: f64,
    /// Vehicle lanes per direction.
    pub lanes: usize,
    /// Two directions (false = one carriageway, e.g. a motorway section).
    pub two_way: bool,
    /// Lane width (m).
    pub lane_width: f64,
    /// Speed limit (m/s); lowered on tight curves to sqrt(3 m/s^2 x radius).
    pub speed: f64,
    /// Total heading change along the road (degrees, positive = left).
    pub curve_deg: f64,
    /// Bike lanes right of the vehicle lanes.
    pub bike_lanes: bool,
    /// Sidewalks on both sides.
    pub sidewalks: bool,
}

impl Default for RoadParams {
    fn default() -> Self {
        Self {
            length: 400.0,
            lanes: 2,
            two_way: true,
            lane_width: 3.5,
            speed: 13.9,
            curve_deg: 0.0,
            bike_lanes: false,
            sidewalks: false,
        }
    }
}

impl RoadParams {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), ParamError> {
        range("length", self.length, 100.0, 3000.0)?;
        count("lanes", self.lanes, 1, 4)?;
        lane_and_speed(self.lane_width, self.speed)?;
        range("curve_deg", self.curve_deg, -270.0, 270.0)?;
        if self.curve_deg != 0.0 {
            let radius = self.length / self.curve_deg.to_radians().abs();
            if radius < 40.0 {
                return Err(ParamError::new(
                    "curve_deg",
                    format!(
                        "gives a radius of {radius:.1} m; the radius (length / angle) must be >= 40 m"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Builds the map.
    pub fn generate(&self) -> Result<GeneratedMap, ParamError> {
        let mut path = PathBuilder::new(P2::origin(), 0.0);
        let mut speed = self.speed;
        if self.curve_deg == 0.0 {
            path = path.straight(self.length);
        } else {
            let angle = self.curve_deg.to_radians();
            let radius = self.length / angle.abs();
            speed = curve_speed(speed, radius);
            path = path.turn(radius, angle);
        }
        let style = RoadStyle {
            lanes: self.lanes,
            one_way: !self.two_way,
            lane_width: self.lane_width,
            speed,
            pockets: false,
            sidewalks: self.sidewalks,
            bike_lanes: self.bike_lanes,
        };
        open_road("road", path.finish(), style)
    }
}

/// `generator = "s_curve"`: straight lead-in, a left bend, a right bend of
/// the same radius and angle, straight lead-out.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SCurveParams {
    /// Straight before and after the bends (m).
    pub lead_length: f64,
    /// Bend radius of the axis (m).
    pub radius: f64,
    /// Heading change of each bend (degrees).
    pub angle_deg: f64,
    /// Vehicle lanes per direction.
    pub lanes: usize,
    /// Two directions.
    pub two_way: bool,
    /// Lane width (m).
    pub lane_width: f64,
    /// Speed limit (m/s); lowered in the bends like [`RoadParams::speed`].
    pub speed: f64,
    /// Bike lanes.
    pub bike_lanes: bool,
    /// Sidewalks.
    pub sidewalks: bool,
}

impl Default for SCurveParams {
    fn default() -> Self {
        Self {
            lead_length: 80.0,
            radius: 80.0,
            angle_deg: 60.0,
            lanes: 1,
            two_way: true,
            lane_width: 3.5,
            speed: 16.7,
            bike_lanes: false,
            sidewalks: false,
        }
    }
}

impl SCurveParams {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), ParamError> {
        range("lead_length", self.lead_length, 20.0, 1000.0)?;
        range("radius", self.radius, 40.0, 1000.0)?;
        range("angle_deg", self.angle_deg, 10.0, 120.0)?;
        count("lanes", self.lanes, 1, 3)?;
        lane_and_speed(self.lane_width, self.speed)
    }

    /// Builds the map.
    pub fn generate(&self) -> Result<GeneratedMap, ParamError> {
        let a = self.angle_deg.to_radians();
        let axis = PathBuilder::new(P2::origin(), 0.0)
            .straight(self.lead_length)
            .turn(self.radius, a)
            .turn(self.radius, -a)
            .straight(self.lead_length)
            .finish();
        let style = RoadStyle {
            lanes: self.lanes,
            one_way: !self.two_way,
            lane_width: self.lane_width,
            speed: curve_speed(self.speed, self.radius),
            pockets: false,
            sidewalks: self.sidewalks,
            bike_lanes: self.bike_lanes,
        };
        open_road("s_curve", axis, style)
    }
}

fn open_road(name: &str, axis: Vec<P2>, style: RoadStyle) -> Result<GeneratedMap, ParamError> {
    let net = Network {
        nodes: Vec::new(),
        edges: vec![Edge {
            axis,
            a: End::Free("west".into()),
            b: End::Free("east".into()),
            style,
        }],
    };
    let mut b = MapBuilder::new(name);
    net.build(&mut b)
        .map_err(|m| ParamError::new("length", m))?;
    Ok(b.finish())
}
