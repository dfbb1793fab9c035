//! The on-disk shape of a scenario (serde structs, unknown fields
//! rejected) and the defaults of every optional field.

use serde::Deserialize;
use trafficloop_core::Uniform;
use trafficloop_core::traffic::DriverDistributions;

/// `[lo, hi]` or a single number (a constant) in a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(untagged)]
pub enum RangeValue {
    /// A constant.
    One(f64),
    /// A uniform range.
    Two([f64; 2]),
}

impl RangeValue {
    /// As a `Uniform`.
    pub fn uniform(self) -> Uniform {
        match self {
            Self::One(v) => Uniform::new(v, v),
            Self::Two([lo, hi]) => Uniform::new(lo, hi),
        }
    }
}

impl From<Uniform> for RangeValue {
    fn from(u: Uniform) -> Self {
        Self::Two([u.lo, u.hi])
    }
}

fn default_dt() -> f64 {
    0.1
}
fn default_seeds() -> Vec<u64> {
    vec![0]
}
fn default_warmup() -> f64 {
    10.0
}

/// Which simulation backend runs a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BackendName {
    /// Embedded rapier2d simulation on a generated or custom map.
    #[default]
    Rapier,
    /// SUMO through libsumo on a SUMO network.
    Sumo,
}

/// A scenario file, except `[map]` (parsed separately by generator name).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub backend: BackendName,
    pub duration_s: f64,
    #[serde(default = "default_warmup")]
    pub warmup_s: f64,
    #[serde(default = "default_dt")]
    pub dt: f64,
    #[serde(default = "default_seeds")]
    pub seeds: Vec<u64>,
    #[serde(default)]
    pub demand: DemandFile,
    #[serde(default)]
    pub mix: MixFile,
    #[serde(default)]
    pub drivers: DriversFile,
    #[serde(default)]
    pub forecasting: crate::ForecastSettings,
    #[serde(default)]
    pub ego: Option<EgoFile>,
    #[serde(default)]
    pub sumo: Option<SumoFile>,
}

/// `[demand]`.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct DemandFile {
    pub default_per_hour: f64,
    pub pedestrians_per_hour: f64,
    pub cyclist_share: f64,
    pub flows: Vec<FlowFile>,
}

impl Default for DemandFile {
    fn default() -> Self {
        Self {
            default_per_hour: 400.0,
            pedestrians_per_hour: 0.0,
            cyclist_share: 0.0,
            flows: Vec::new(),
        }
    }
}

/// `[[demand.flows]]`.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct FlowFile {
    pub entry: String,
    pub per_hour: f64,
}

/// `[mix]`: relative weights of motorised kinds.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct MixFile {
    pub vehicle: f64,
    pub bus: f64,
    pub motorcyclist: f64,
}

impl Default for MixFile {
    fn default() -> Self {
        Self {
            vehicle: 0.9,
            bus: 0.05,
            motorcyclist: 0.05,
        }
    }
}

/// `[drivers]`: one range per driver-model parameter (defaults from
/// `DriverDistributions::default`, listed in scenarios/README.md).
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct DriversFile {
    pub desire_factor: RangeValue,
    pub time_headway: RangeValue,
    pub max_accel: RangeValue,
    pub comfort_decel: RangeValue,
    pub min_gap: RangeValue,
    pub delta: f64,
    pub politeness: RangeValue,
    pub safe_decel: f64,
    pub lane_change_threshold: RangeValue,
    pub lane_change_duration: RangeValue,
    pub gap_acceptance: RangeValue,
    pub sigma: f64,
}

impl Default for DriversFile {
    fn default() -> Self {
        let d = DriverDistributions::default();
        Self {
            desire_factor: d.desire_factor.into(),
            time_headway: d.time_headway.into(),
            max_accel: d.max_accel.into(),
            comfort_decel: d.comfort_decel.into(),
            min_gap: d.min_gap.into(),
            delta: d.delta,
            politeness: d.politeness.into(),
            safe_decel: d.safe_decel,
            lane_change_threshold: d.lane_change_threshold.into(),
            lane_change_duration: d.lane_change_duration.into(),
            gap_acceptance: d.gap_acceptance.into(),
            sigma: d.sigma,
        }
    }
}

/// `[ego].route`: entry and exit group names, or explicit lane ids.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum RouteFile {
    /// `{ from = "west", to = "east" }`.
    Named {
        /// Entry group.
        from: String,
        /// Exit group.
        to: String,
    },
    /// `[0, 7, 12]`.
    Lanes(Vec<u32>),
}

/// `[ego]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EgoFile {
    pub route: RouteFile,
    #[serde(default)]
    pub start_s: f64,
    #[serde(default)]
    pub desired_speed: Option<f64>,
    #[serde(default)]
    pub start_time: f64,
}

/// `[sumo]`: a `.sumocfg`, or a network file or netgenerate settings, and
/// route files or randomTrips settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SumoFile {
    #[serde(default)]
    pub sumocfg: Option<String>,
    #[serde(default)]
    pub net: Option<String>,
    #[serde(default)]
    pub routes: Vec<String>,
    #[serde(default)]
    pub netgenerate: Option<crate::sumo::NetGenerate>,
    #[serde(default)]
    pub random_trips: Option<crate::sumo::RandomTrips>,
}
