//! trafficloop-core: the world model every trafficloop crate shares, and
//! the two traits the loop is built on.
//!
//! It holds pure data and the rules that read it: geometry ([`geom`]), the
//! lane map with its graph, drivable area and signals ([`map`]), agents and
//! their tracks ([`agent`]), the forecasting sample ([`scene`]), forecasts
//! and the [`Forecaster`] trait every predictor implements ([`forecast`]),
//! the [`Simulator`] trait every backend implements ([`simulator`]), traffic
//! demand ([`traffic`]), the recorder that turns a running simulation into
//! tracks ([`track_recorder`]), and the identities every output shares: run
//! and scene names ([`run_id`]), forecasting windows ([`window`]) and
//! sweep points ([`sweep`]). No physics engine: the backends live in
//! `trafficloop-sim`, and everything else depends on this crate alone.
#![warn(missing_docs)]

pub mod agent;
pub mod forecast;
pub mod geom;
pub mod map;
pub mod run_id;
pub mod scene;
pub mod simulator;
pub mod sweep;
pub mod track_recorder;
pub mod traffic;
pub mod window;

pub use agent::{AgentId, AgentKind, AgentState, Maneuver, Track};
pub use forecast::{
    Forecast, ForecastError, ForecastRequest, ForecastSetting, Forecaster, SettingField,
    SettingMismatch,
};
pub use geom::{P2, Polyline, V2};
pub use map::{Lane, LaneId, LaneKind, Map, MapSpec};
pub use run_id::RunId;
pub use scene::Scene;
pub use simulator::{EgoCommand, SimError, SimEvent, Simulator};
pub use sweep::SweepValue;
pub use track_recorder::TrackRecorder;
pub use traffic::{TrafficConfig, Uniform};
pub use window::Window;
