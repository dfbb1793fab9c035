//! trafficloop-scenarios: scenario and suite files (TOML), the procedural
//! lane-map generators for the rapier backend, and demand resolution into
//! the backend-independent `sim::TrafficConfig`.
#![warn(missing_docs)]

pub mod generators;
