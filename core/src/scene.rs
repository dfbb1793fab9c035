//! A forecasting sample: map, aligned tracks of all agents over an
//! observation + future window, and which agents are focal and scored.

use crate::agent::{AgentId, Track};
use crate::map::Map;
use std::sync::Arc;

/// One forecasting sample (Argoverse-style scenario).
#[derive(Debug, Clone)]
pub struct Scene {
    /// Unique id (scenario name, seed and step).
    pub id: String,
    /// The map (shared, possibly a crop).
    pub map: Arc<Map>,
    /// Step length in seconds.
    pub dt: f64,
    /// Observed steps (history, including the present step).
    pub obs_steps: usize,
    /// Future steps.
    pub fut_steps: usize,
    /// All agents, each with exactly `obs_steps + fut_steps` states aligned
    /// to the window; invalid states mark what is unknown or absent.
    pub tracks: Vec<Track>,
    /// The focal (anchor) agent.
    pub focal: AgentId,
    /// Agents whose forecasts are scored.
    pub scored: Vec<AgentId>,
    /// The ego vehicle, if present.
    pub ego: Option<AgentId>,
}

impl Scene {
    /// Track of an agent.
    pub fn track(&self, id: AgentId) -> Option<&Track> {
        self.tracks.iter().find(|t| t.id == id)
    }

    /// Absolute step of the present (last observed) state.
    pub fn present_step(&self) -> u64 {
        self.tracks.first().map(|t| t.start_step).unwrap_or(0) + self.obs_steps as u64 - 1
    }

    /// A copy with every future state marked invalid, for forecasters that
    /// must not see the future.
    pub fn without_future(&self) -> Scene {
        let mut s = self.clone();
        for t in &mut s.tracks {
            for st in t.states.iter_mut().skip(self.obs_steps) {
                st.valid = false;
            }
        }
        s
    }
}
