//! Records a running simulation into per-agent tracks.

use crate::agent::{AgentId, AgentState, Track};
use std::collections::BTreeMap;

/// Accumulates the agents of every step into [`Track`]s (gaps become invalid states).
#[derive(Debug, Clone, Default)]
pub struct TrackRecorder {
    tracks: BTreeMap<AgentId, Track>,
}

impl TrackRecorder {
    /// An empty recorder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records the agents present at `step`.
    pub fn record(&mut self, step: u64, agents: &[AgentState]) {
        for a in agents {
            let track = self.tracks.entry(a.id).or_insert_with(|| Track {
                id: a.id,
                kind: a.kind,
                start_step: step,
                states: Vec::new(),
            });
            let expected = track.start_step + track.states.len() as u64;
            for _ in expected..step {
                track.states.push(AgentState::invalid(a.id, a.kind));
            }
            if expected <= step {
                track.states.push(*a);
            }
        }
    }

    /// Tracks recorded so far, by agent id.
    pub fn tracks(&self) -> &BTreeMap<AgentId, Track> {
        &self.tracks
    }

    /// Consumes the recorder, giving the tracks sorted by agent id.
    pub fn into_tracks(self) -> Vec<Track> {
        self.tracks.into_values().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::AgentKind;

    #[test]
    fn gaps_are_padded_with_invalid_states() {
        let mut r = TrackRecorder::new();
        let mut a = AgentState::invalid(AgentId(7), AgentKind::Vehicle);
        a.valid = true;
        r.record(3, &[a]);
        r.record(5, &[a]);
        let t = &r.into_tracks()[0];
        assert_eq!(t.start_step, 3);
        assert_eq!(t.states.len(), 3);
        assert!(t.at(3).is_some() && t.at(4).is_none() && t.at(5).is_some());
    }
}
