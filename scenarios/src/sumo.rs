//! The `[sumo]` section: where a SUMO scenario's network and demand come
//! from (a `.sumocfg`, a network file or `netgenerate`; route files or
//! `randomTrips.py`). Parsed and checked here (paths resolved against the scenario file
//! and required to exist); the SUMO backend runs it.

use serde::Deserialize;
use std::path::PathBuf;

/// Kind of network `netgenerate` builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NetKind {
    /// `--grid`.
    Grid,
    /// `--spider`.
    Spider,
    /// `--rand`.
    Rand,
}

/// `[sumo.netgenerate]`: a generated network.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NetGenerate {
    /// Network kind.
    pub kind: NetKind,
    /// Junctions per side (grid) or arms (spider).
    pub grid_number: usize,
    /// Edge length (m).
    pub grid_length: f64,
    /// Lanes per edge (`--default.lanenumber`).
    pub lanes: usize,
    /// Traffic lights at junctions (`--tls.guess`).
    pub traffic_lights: bool,
    /// Speed limit (m/s, `--default.speed`).
    pub speed: f64,
}

impl Default for NetGenerate {
    fn default() -> Self {
        Self {
            kind: NetKind::Grid,
            grid_number: 3,
            grid_length: 150.0,
            lanes: 1,
            traffic_lights: true,
            speed: 13.9,
        }
    }
}

/// `[sumo.random_trips]`: demand from SUMO's `randomTrips.py`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RandomTrips {
    /// Seconds between departures (`--period`).
    pub period_s: f64,
    /// Weight of fringe edges as trip ends (`--fringe-factor`).
    pub fringe_factor: f64,
    /// Minimum straight-line trip distance (m, `--min-distance`).
    pub min_distance: f64,
}

impl Default for RandomTrips {
    fn default() -> Self {
        Self {
            period_s: 2.0,
            fringe_factor: 5.0,
            min_distance: 200.0,
        }
    }
}

/// Where the network comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum SumoNet {
    /// An existing `.net.xml` (absolute path).
    File(PathBuf),
    /// Built by `netgenerate` at scenario load.
    Generate(NetGenerate),
}

/// A checked `[sumo]` section.
#[derive(Debug, Clone, PartialEq)]
pub struct SumoSettings {
    /// Network.
    pub net: SumoNet,
    /// Route files (absolute paths).
    pub routes: Vec<PathBuf>,
    /// randomTrips demand (seeded per run).
    pub random_trips: Option<RandomTrips>,
    /// The scenario's `[drivers]` when it has one: applied to SUMO's
    /// vehicle types (`tau`, `minGap`, `accel`, `decel`, `speedFactor`,
    /// `speedDev`, `lcCooperative`); without one SUMO's own types stay.
    pub drivers: Option<trafficloop_core::traffic::DriverDistributions>,
    /// The `.sumocfg` the scenario runs, when it names one: its network is
    /// `net` and its route files head `routes`; its additional files, time
    /// window and options are read from here.
    pub sumocfg: Option<crate::sumocfg::SumoCfg>,
    /// SUMO's time at step 0 (s): the `.sumocfg`'s `begin`, or the first
    /// departure when the demand starts later. The warm-up counts from here.
    pub start_s: f64,
}
