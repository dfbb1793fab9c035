//! A run's demand, requested and admitted: the rapier backend admits a
//! queued arrival only when its spawn place is free, so a saturated entry
//! lane lets in less than the scenario asked for, and the summary says so.

use trafficloop_core::{AgentId, AgentKind, LaneKind, Map, SimEvent};
use trafficloop_rundir::DemandStats;
use trafficloop_scenarios::Scenario;
use trafficloop_scenarios::spec::Backend;

/// What `sc` requested and what entered `map` during the run (`events`),
/// the ego (if the run had one) not counted.
pub fn of_run(
    sc: &Scenario,
    map: &Map,
    events: &[SimEvent],
    ego: Option<AgentId>,
    steps: u64,
) -> DemandStats {
    let (mut vehicles, mut pedestrians) = (0u64, 0u64);
    for e in events {
        if let SimEvent::Spawn { agent, kind, .. } = e
            && Some(*agent) != ego
        {
            if *kind == AgentKind::Pedestrian {
                pedestrians += 1;
            } else {
                vehicles += 1;
            }
        }
    }
    let requested = matches!(sc.backend, Backend::Rapier).then(|| {
        let sidewalk_entries = map
            .entry_lanes()
            .filter(|l| l.kind == LaneKind::Sidewalk)
            .count();
        (
            sc.traffic.flows.iter().map(|f| f.per_hour).sum::<f64>(),
            sc.traffic.pedestrians_per_hour * sidewalk_entries as f64,
        )
    });
    DemandStats {
        simulated_s: steps as f64 * sc.traffic.dt,
        requested_vehicles_per_hour: requested.map(|r| r.0),
        requested_pedestrians_per_hour: requested.map(|r| r.1),
        admitted_vehicles: vehicles,
        admitted_pedestrians: pedestrians,
    }
}
