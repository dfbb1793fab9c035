//! The observers of a scenario run (see [`super::closed_loop::Observer`]):
//! each watches the loop for one kind of output.
//!
//! - [`EventLog`]: the backend's events and every change of the signals.
//! - the closed-loop metrics: `trafficloop_metrics::closed_loop::ClosedLoopRecorder`
//!   observes the run directly ([`traffic`]).
//! - [`Forecasting`]: cuts scenes, asks each predictor, and scores every
//!   forecast once the simulation reaches its horizon.

mod events;
mod forecasting;
mod traffic;

pub use events::EventLog;
pub use forecasting::{Forecasting, Schedule};
