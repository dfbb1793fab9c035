//! A serialisable mirror of [`Scene`]: the scene with its map as the
//! [`MapSpec`] it was built from (a `Map` holds spatial indices that are
//! rebuilt on load, not stored).

use crate::error::{DatasetError, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;
use trafficloop_core::{AgentId, Map, MapSpec, Scene, Track};

/// Everything of a [`Scene`], in a form serde can write.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SceneRecord {
    /// Scene id.
    pub id: String,
    /// Step length (s).
    pub dt: f64,
    /// Observed steps.
    pub obs_steps: usize,
    /// Future steps.
    pub fut_steps: usize,
    /// Tracks with every `AgentState` field and label.
    pub tracks: Vec<Track>,
    /// Focal agent.
    pub focal: AgentId,
    /// Scored agents.
    pub scored: Vec<AgentId>,
    /// Ego, if any.
    pub ego: Option<AgentId>,
    /// The (cropped) map.
    pub map: MapSpec,
}

impl SceneRecord {
    /// Copies a scene.
    pub fn from_scene(s: &Scene) -> Self {
        Self {
            id: s.id.clone(),
            dt: s.dt,
            obs_steps: s.obs_steps,
            fut_steps: s.fut_steps,
            tracks: s.tracks.clone(),
            focal: s.focal,
            scored: s.scored.clone(),
            ego: s.ego,
            map: s.map.spec().clone(),
        }
    }

    /// Rebuilds the scene (and its map); `path` names the file in errors.
    pub fn into_scene(self, path: &Path) -> Result<Scene> {
        let map = Map::build(self.map)
            .map_err(|e| DatasetError::format(path, format!("scene {}: map: {e}", self.id)))?;
        let scene = Scene {
            id: self.id,
            map: Arc::new(map),
            dt: self.dt,
            obs_steps: self.obs_steps,
            fut_steps: self.fut_steps,
            tracks: self.tracks,
            focal: self.focal,
            scored: self.scored,
            ego: self.ego,
        };
        check_scene(&scene).map_err(|r| DatasetError::format(path, r))?;
        Ok(scene)
    }
}

/// Checks the invariants every reader and writer relies on: every track has
/// `obs + fut` states, the focal and scored agents have tracks. Returns the
/// problem in words.
pub fn check_scene(s: &Scene) -> std::result::Result<(), String> {
    let len = s.obs_steps + s.fut_steps;
    if s.obs_steps == 0 {
        return Err(format!("scene {}: obs_steps is 0", s.id));
    }
    if !(s.dt > 0.0 && s.dt.is_finite()) {
        return Err(format!("scene {}: dt must be > 0 s, got {}", s.id, s.dt));
    }
    for t in &s.tracks {
        if t.states.len() != len {
            return Err(format!(
                "scene {}: track {} has {} states, the window has {len}",
                s.id,
                t.id,
                t.states.len()
            ));
        }
    }
    for id in std::iter::once(&s.focal).chain(&s.scored) {
        if s.track(*id).is_none() {
            return Err(format!(
                "scene {}: agent {id} is focal or scored but has no track",
                s.id
            ));
        }
    }
    Ok(())
}
