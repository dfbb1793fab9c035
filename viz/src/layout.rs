//! The stable entity-path layout of every trafficloop recording (documented
//! in `viz/README.md`; tests and users rely on it, so change it only with a
//! version note there).
//!
//! ```text
//! /map/lanes/centerlines            LineStrips2D  static
//! /map/lanes/boundaries             LineStrips2D  static
//! /map/drivable_area                LineStrips2D  static (closed outlines)
//! /map/crosswalks                   LineStrips2D  static (closed outlines)
//! /map/stop_lines                   LineStrips2D  static
//! /map/signals/<signal>             Points2D      on state changes
//! /agents/<id>/box                  LineStrips2D  every valid step
//! /agents/<id>/heading              Arrows2D      every valid step
//! /agents/<id>/history              LineStrips2D  every valid step
//! /agents/<id>/future               LineStrips2D  every valid step (ground truth)
//! /forecasts/<predictor>/<id>/mode_<k>  LineStrips2D at each forecast step, k = rank
//! /ego/plan                         LineStrips2D  at each planning step
//! /events                           TextLog       at each event
//! /metrics/<predictor>/agents/<id>/{min_ade,min_fde,miss}   Scalars at the forecast step
//! /metrics/<predictor>/running/{min_ade,min_fde,miss_rate,forecasts}  Scalars when scored
//! /metrics/<predictor>/series/<name>  Scalars (extra series from the runner)
//! ```
//!
//! Parts are escaped by rerun, so any predictor name is one path part.

use rerun::{EntityPath, EntityPathPart};
use trafficloop_core::AgentId;
use trafficloop_core::map::SignalId;

/// Top-level entities that hold world-coordinate geometry; each gets a static
/// y-flip so rerun's 2D view (y pointing down) shows the usual map picture.
pub const SPATIAL_ROOTS: [&str; 4] = ["map", "agents", "forecasts", "ego"];

/// Builds a path from parts, each escaped as one part.
pub fn path(parts: &[&str]) -> EntityPath {
    EntityPath::new(parts.iter().map(|p| EntityPathPart::new(*p)).collect())
}

/// `/map/lanes/centerlines`.
pub fn centerlines() -> EntityPath {
    path(&["map", "lanes", "centerlines"])
}

/// `/map/lanes/boundaries`.
pub fn boundaries() -> EntityPath {
    path(&["map", "lanes", "boundaries"])
}

/// `/map/drivable_area`.
pub fn drivable_area() -> EntityPath {
    path(&["map", "drivable_area"])
}

/// `/map/crosswalks`.
pub fn crosswalks() -> EntityPath {
    path(&["map", "crosswalks"])
}

/// `/map/stop_lines`.
pub fn stop_lines() -> EntityPath {
    path(&["map", "stop_lines"])
}

/// `/map/signals/<signal>`.
pub fn signal(id: SignalId) -> EntityPath {
    path(&["map", "signals", &id.0.to_string()])
}

/// `/agents/<id>` (cleared recursively when the agent is absent).
pub fn agent(id: AgentId) -> EntityPath {
    path(&["agents", &id.to_string()])
}

/// `/agents/<id>/<part>` with part `box`, `heading`, `history` or `future`.
pub fn agent_part(id: AgentId, part: &str) -> EntityPath {
    path(&["agents", &id.to_string(), part])
}

/// `/forecasts/<predictor>/<id>/mode_<rank>`.
pub fn forecast_mode(predictor: &str, id: AgentId, rank: usize) -> EntityPath {
    path(&[
        "forecasts",
        predictor,
        &id.to_string(),
        &format!("mode_{rank}"),
    ])
}

/// `/ego/plan`.
pub fn ego_plan() -> EntityPath {
    path(&["ego", "plan"])
}

/// `/events`.
pub fn events() -> EntityPath {
    path(&["events"])
}

/// `/metrics/<predictor>/agents/<id>/<metric>` (per-forecast errors).
pub fn forecast_error(predictor: &str, id: AgentId, metric: &str) -> EntityPath {
    path(&["metrics", predictor, "agents", &id.to_string(), metric])
}

/// `/metrics/<predictor>/running/<metric>` (running means over scored forecasts).
pub fn running_metric(predictor: &str, metric: &str) -> EntityPath {
    path(&["metrics", predictor, "running", metric])
}

/// `/metrics/<predictor>/series/<name>` (extra series from the runner).
pub fn metric_series(predictor: &str, name: &str) -> EntityPath {
    path(&["metrics", predictor, "series", name])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_follow_the_documented_layout() {
        assert_eq!(
            forecast_mode("cv", AgentId(7), 2).to_string(),
            "/forecasts/cv/7/mode_2"
        );
        assert_eq!(agent_part(AgentId(3), "box").to_string(), "/agents/3/box");
        assert_eq!(
            running_metric("dfrnn", "min_fde").to_string(),
            "/metrics/dfrnn/running/min_fde"
        );
        assert_eq!(signal(SignalId(4)).to_string(), "/map/signals/4");
    }

    #[test]
    fn a_slash_in_a_predictor_name_stays_one_part() {
        let p = forecast_mode("dfrnn/v2", AgentId(1), 0);
        assert_eq!(p.len(), 4, "{p}");
    }
}
