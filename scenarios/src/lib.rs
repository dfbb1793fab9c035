//! trafficloop-scenarios: scenario and suite files (TOML), the procedural
//! lane-map generators for the rapier backend, and demand resolution into
//! the backend-independent `sim::TrafficConfig`.
//!
//! ```no_run
//! let suite = trafficloop_scenarios::load_suite("scenarios/suites/smoke.toml".as_ref())?;
//! for run in suite.runs() {
//!     let scenario = run.instantiate()?;
//!     println!("{}: {} lanes", run.run_id().to_string(), scenario.map.lanes().len());
//! }
//! # Ok::<(), trafficloop_scenarios::ScenarioError>(())
//! ```
#![warn(missing_docs)]

mod check;
pub mod error;
mod file;
pub mod generators;
mod randomize;
pub mod scenario;
pub mod spec;
pub mod suite;
pub mod sumo;
pub mod sumo_time;
pub mod sumocfg;
mod sweep;

pub use error::ScenarioError;
pub use file::RouteFile as EgoRoute;
pub use generators::{GENERATORS, GeneratedMap, MapParams};
pub use scenario::{ForecastSettings, Scenario};
pub use spec::{Backend, Demand, EgoSettings, ScenarioSpec, load_scenario};
pub use suite::{RunSpec, Suite, load_suite};
