//! trafficloop-sim: the world model shared by every trafficloop crate (maps,
//! agents, tracks, scenes, forecasts), the `Simulator` and `Forecaster`
//! traits, and the simulation backends.
#![warn(missing_docs)]

pub mod agent;
pub mod forecast;
pub mod geom;
pub mod map;
pub mod planner;
pub mod rapier;
pub mod record;
pub mod scene;
pub mod simulator;
#[cfg(feature = "sumo")]
pub mod sumo;
pub mod traffic;

pub use agent::{AgentId, AgentKind, AgentState, Maneuver, Track};
pub use forecast::{Forecast, ForecastError, ForecastRequest, Forecaster};
pub use geom::{P2, Polyline, V2};
pub use map::{Lane, LaneId, LaneKind, Map, MapSpec};
pub use rapier::RapierSim;
pub use record::TrackRecorder;
pub use scene::Scene;
pub use simulator::{EgoCommand, SimError, SimEvent, Simulator};
pub use traffic::{TrafficConfig, Uniform};
