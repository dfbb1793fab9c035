//! The driver models of the rapier backend: how each agent decides, every
//! step, how hard to accelerate, whether to change lanes and where to steer.
//!
//! | file | model |
//! |---|---|
//! | `idm` | Intelligent Driver Model car following, and the bookkeeping of the binding constraint |
//! | `drive` | one agent's longitudinal decision: IDM bounded by every constraint along its route ahead |
//! | `mobil` | MOBIL lane changes |
//! | `junction` | right of way, signal compliance and gap acceptance at conflicts |
//! | `pedestrian` | pedestrians on sidewalks and at crosswalks |
//! | `pursuit` | pure-pursuit steering of a kinematic bicycle |
//! | `params` | per-agent driver parameters and per-kind limits |
//! | `route` | an agent's route through the lane graph |
//! | `mover` | an agent's driving state (kinematics, route progress, memory) |
//! | `geo`, `occupancy` | per-lane facts and the lane index the models read |
//!
//! The models read the world through `drive::Ctx` and ask the physics
//! engine one thing (`drive::Sweep`), so they know nothing of rapier's
//! bodies or colliders beyond a handle.

pub(crate) mod drive;
pub(crate) mod geo;
pub(crate) mod idm;
pub(crate) mod junction;
pub(crate) mod mobil;
pub(crate) mod mover;
pub(crate) mod occupancy;
pub(crate) mod params;
pub(crate) mod pedestrian;
pub(crate) mod pursuit;
pub(crate) mod route;
