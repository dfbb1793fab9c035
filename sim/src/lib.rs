//! trafficloop-sim: the simulation backends behind
//! [`trafficloop_core::Simulator`], and the driver models of our own.
//!
//! - [`rapier`]: the embedded backend, every agent a kinematic rapier2d body.
//! - [`drivers`]: the behaviour its agents follow (IDM, MOBIL, pure pursuit,
//!   junction right of way, pedestrians), free of the physics engine except
//!   for the one sensing query it asks of it.
//! - `sumo` (feature `sumo`): SUMO through libsumo.
#![warn(missing_docs)]

pub mod drivers;
pub mod rapier;
#[cfg(feature = "sumo")]
pub mod sumo;

pub use rapier::RapierSim;
