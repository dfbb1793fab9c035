//! Procedural lane-map generators for the rapier backend, plus custom maps
//! listed lane by lane. Every generator has its own parameter struct with
//! defaults (`[map]` in a scenario file, selected by `generator = "..."`),
//! and produces a `MapSpec` that passes `sim::map::validate::check`.

pub mod builder;
pub mod curves;
pub mod custom;
pub mod junction;
pub mod network;
pub mod params;
pub mod road;
pub mod roundabout;
pub mod taper;
pub mod town;

pub use builder::GeneratedMap;
pub use params::ParamError;

use serde::Deserialize;

/// Names accepted in `map.generator`.
pub const GENERATORS: [&str; 9] = [
    "road",
    "s_curve",
    "merge",
    "lane_drop",
    "intersection",
    "t_junction",
    "roundabout",
    "town_grid",
    "custom",
];

/// A map section: which generator, with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum MapParams {
    /// Straight or curved multi-lane road.
    Road(road::RoadParams),
    /// S-curve.
    SCurve(road::SCurveParams),
    /// On-ramp merge.
    Merge(taper::MergeParams),
    /// Lane drop.
    LaneDrop(taper::LaneDropParams),
    /// 4-way intersection.
    Intersection(junction::IntersectionParams),
    /// T-junction.
    TJunction(junction::TJunctionParams),
    /// Roundabout.
    Roundabout(roundabout::RoundaboutParams),
    /// Town grid.
    TownGrid(town::TownGridParams),
    /// Lanes listed in the file.
    Custom(custom::CustomMap),
}

impl MapParams {
    /// Deserializes the parameters of generator `name` (the `generator` key
    /// already removed). `None` when the name is unknown.
    pub fn deserialize_named<'de, D: serde::Deserializer<'de>>(
        name: &str,
        de: D,
    ) -> Option<Result<Self, D::Error>> {
        Some(match name {
            "road" => road::RoadParams::deserialize(de).map(Self::Road),
            "s_curve" => road::SCurveParams::deserialize(de).map(Self::SCurve),
            "merge" => taper::MergeParams::deserialize(de).map(Self::Merge),
            "lane_drop" => taper::LaneDropParams::deserialize(de).map(Self::LaneDrop),
            "intersection" => junction::IntersectionParams::deserialize(de).map(Self::Intersection),
            "t_junction" => junction::TJunctionParams::deserialize(de).map(Self::TJunction),
            "roundabout" => roundabout::RoundaboutParams::deserialize(de).map(Self::Roundabout),
            "town_grid" => town::TownGridParams::deserialize(de).map(Self::TownGrid),
            "custom" => custom::CustomMap::deserialize(de).map(Self::Custom),
            _ => return None,
        })
    }

    /// The generator name.
    pub fn generator(&self) -> &'static str {
        match self {
            Self::Road(_) => "road",
            Self::SCurve(_) => "s_curve",
            Self::Merge(_) => "merge",
            Self::LaneDrop(_) => "lane_drop",
            Self::Intersection(_) => "intersection",
            Self::TJunction(_) => "t_junction",
            Self::Roundabout(_) => "roundabout",
            Self::TownGrid(_) => "town_grid",
            Self::Custom(_) => "custom",
        }
    }

    /// Checks parameter ranges (custom maps are checked when generated).
    pub fn validate(&self) -> Result<(), ParamError> {
        match self {
            Self::Road(p) => p.validate(),
            Self::SCurve(p) => p.validate(),
            Self::Merge(p) => p.validate(),
            Self::LaneDrop(p) => p.validate(),
            Self::Intersection(p) => p.validate(),
            Self::TJunction(p) => p.validate(),
            Self::Roundabout(p) => p.validate(),
            Self::TownGrid(p) => p.validate(),
            Self::Custom(_) => Ok(()),
        }
    }

    /// Validates and generates the map for a run seed (the seed only varies
    /// details: signal offsets, roundabout arm jitter).
    pub fn generate(&self, seed: u64) -> Result<GeneratedMap, ParamError> {
        self.validate()?;
        match self {
            Self::Road(p) => p.generate(),
            Self::SCurve(p) => p.generate(),
            Self::Merge(p) => p.generate(),
            Self::LaneDrop(p) => p.generate(),
            Self::Intersection(p) => p.generate(seed),
            Self::TJunction(p) => p.generate(seed),
            Self::Roundabout(p) => p.generate(seed),
            Self::TownGrid(p) => p.generate(seed),
            Self::Custom(p) => p.generate(),
        }
    }
}
