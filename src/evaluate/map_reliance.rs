//! Map reliance (`trafficloop eval --map-reliance`): how much a predictor's
//! forecasts depend on the map. Every scene is forecast a second time with
//! the map taken away (no lanes, no drivable area in the predictor's
//! view) and both forecasts are compared: how far the most probable mode's
//! final point moves, and the metrics without the map (scored against the
//! same future, with the real map for DAC). A predictor that follows lanes
//! moves a lot; one that extrapolates its history barely moves.

use crate::runner::scenes::evaluate_in_scene;
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::Arc;
use trafficloop_core::{AgentId, Forecast, Map, MapSpec, P2, Scene};
use trafficloop_metrics::{GroupStats, GroupSummary, ScoreContext, prune_top_k};

/// One predictor's map reliance over a set of scenes.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MapReliance {
    /// Forecasts compared (complete futures, present with and without the map).
    pub forecasts: u64,
    /// Mean distance (m) between the final points of the most probable
    /// mode with and without the map.
    pub top_mode_final_shift_m: Option<f64>,
    /// The metrics of the forecasts made without the map.
    pub without_map: GroupSummary,
}

/// Collects [`MapReliance`] scene by scene.
#[derive(Debug, Clone, Default)]
pub struct RelianceAccumulator {
    shift_sum: f64,
    compared: u64,
    without: GroupStats,
}

/// A map with no lanes and no drivable area, for [`without_map`].
pub fn empty_map() -> Result<Arc<Map>> {
    let spec = MapSpec {
        name: "no map (--map-reliance)".into(),
        ..Default::default()
    };
    Ok(Arc::new(
        Map::build(spec).context("building the empty map of --map-reliance")?,
    ))
}

/// `scene` as the predictor sees it without a map.
pub fn without_map(scene: &Scene, empty: &Arc<Map>) -> Scene {
    Scene {
        map: empty.clone(),
        ..scene.clone()
    }
}

/// The final point of the most probable mode (the one K = 1 scores).
fn top_final(f: &Forecast) -> Option<P2> {
    let best = *prune_top_k(&f.probabilities, 1).indices.first()?;
    f.modes.get(best)?.last().copied()
}

impl RelianceAccumulator {
    /// Adds one scene's forecasts made with (`with`) and without
    /// (`without`) the map; `scene` carries the future and the real map.
    pub fn add(
        &mut self,
        scene: &Scene,
        ctx: &ScoreContext,
        with: &[Forecast],
        without: &[Forecast],
    ) -> Result<()> {
        let with_map: HashMap<AgentId, &Forecast> = with.iter().map(|f| (f.agent, f)).collect();
        for f in without {
            let Some((e, _)) = evaluate_in_scene(f, scene, ctx).context("without the map")? else {
                continue;
            };
            self.without.add(&e);
            let pair = with_map.get(&f.agent).and_then(|w| top_final(w));
            if let (true, Some(a), Some(b)) = (e.complete, pair, top_final(f)) {
                self.shift_sum += (a - b).norm();
                self.compared += 1;
            }
        }
        Ok(())
    }

    /// The totals.
    pub fn finish(&self) -> MapReliance {
        MapReliance {
            forecasts: self.compared,
            top_mode_final_shift_m: (self.compared > 0)
                .then(|| self.shift_sum / self.compared as f64),
            without_map: self.without.summary(),
        }
    }
}
