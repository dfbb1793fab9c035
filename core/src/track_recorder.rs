//! Records a running simulation into per-agent tracks.

use crate::agent::{AgentId, AgentState, Track};
use std::collections::{BTreeMap, HashMap};

/// Accumulates the agents of every step into [`Track`]s (gaps become
/// invalid states). A long run keeps only a window of recent steps in
/// memory: [`TrackRecorder::drain_before`] hands the older states out, to
/// be written to disk, and the tracks go on from where they were cut.
#[derive(Debug, Clone, Default)]
pub struct TrackRecorder {
    tracks: BTreeMap<AgentId, Track>,
    /// Agents absent since every state of theirs was drained: an empty
    /// track starting at the step it would continue at, so an agent that
    /// comes back is padded from there as if nothing had been drained.
    gone: HashMap<AgentId, Track>,
}

impl TrackRecorder {
    /// An empty recorder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records the agents present at `step`.
    pub fn record(&mut self, step: u64, agents: &[AgentState]) {
        for a in agents {
            let gone = &mut self.gone;
            let track = self.tracks.entry(a.id).or_insert_with(|| {
                gone.remove(&a.id).unwrap_or_else(|| Track {
                    id: a.id,
                    kind: a.kind,
                    start_step: step,
                    states: Vec::new(),
                })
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

    /// Tracks recorded so far, by agent id: every state since the last
    /// [`TrackRecorder::drain_before`].
    pub fn tracks(&self) -> &BTreeMap<AgentId, Track> {
        &self.tracks
    }

    /// Removes and returns every state before `step`: one piece per agent
    /// that had such states, sorted by agent id. Each piece continues the
    /// agent's previous piece, so the pieces of an agent in the order
    /// drained are its whole track.
    pub fn drain_before(&mut self, step: u64) -> Vec<Track> {
        let mut pieces = Vec::new();
        let mut emptied = Vec::new();
        for (id, t) in &mut self.tracks {
            if t.start_step >= step {
                continue;
            }
            let n = ((step - t.start_step) as usize).min(t.states.len());
            let rest = t.states.split_off(n);
            let states = std::mem::replace(&mut t.states, rest);
            pieces.push(Track {
                id: *id,
                kind: t.kind,
                start_step: t.start_step,
                states,
            });
            t.start_step += n as u64;
            if t.states.is_empty() {
                emptied.push(*id);
            }
        }
        for id in emptied {
            let t = self.tracks.remove(&id).expect("listed above");
            self.gone.insert(id, t);
        }
        pieces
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

    fn agent(id: u32, x: f64) -> AgentState {
        let mut a = AgentState::invalid(AgentId(id), AgentKind::Vehicle);
        a.valid = true;
        a.position.x = x;
        a
    }

    #[test]
    fn gaps_are_padded_with_invalid_states() {
        let mut r = TrackRecorder::new();
        let a = agent(7, 0.0);
        r.record(3, &[a]);
        r.record(5, &[a]);
        let t = &r.into_tracks()[0];
        assert_eq!(t.start_step, 3);
        assert_eq!(t.states.len(), 3);
        assert!(t.at(3).is_some() && t.at(4).is_none() && t.at(5).is_some());
    }

    /// An agent present at steps 0..=3 and 9..=11 (absent in between,
    /// drained while absent), another at 2..=11: the pieces drained every
    /// few steps, joined per agent, are exactly the tracks of a recorder
    /// that kept everything.
    #[test]
    fn drained_pieces_join_into_the_tracks_of_a_full_recording() {
        let mut full = TrackRecorder::new();
        let mut windowed = TrackRecorder::new();
        let mut pieces: BTreeMap<AgentId, Vec<Track>> = BTreeMap::new();
        for step in 0..12u64 {
            let mut present = Vec::new();
            if !(4..9).contains(&step) {
                present.push(agent(1, step as f64));
            }
            if step >= 2 {
                present.push(agent(2, -(step as f64)));
            }
            full.record(step, &present);
            windowed.record(step, &present);
            if step % 3 == 2 {
                for p in windowed.drain_before(step - 1) {
                    pieces.entry(p.id).or_default().push(p);
                }
                assert!(windowed.tracks().values().all(|t| t.start_step >= step - 1));
            }
        }
        for p in windowed.drain_before(u64::MAX) {
            pieces.entry(p.id).or_default().push(p);
        }
        assert!(windowed.tracks().is_empty());
        let joined: Vec<Track> = pieces
            .into_values()
            .map(|ps| {
                let mut t = ps[0].clone();
                for p in &ps[1..] {
                    assert_eq!(p.start_step, t.start_step + t.states.len() as u64);
                    t.states.extend_from_slice(&p.states);
                }
                t
            })
            .collect();
        let expected = full.into_tracks();
        assert_eq!(joined, expected);
        assert_eq!(expected[0].states.len(), 12, "the gap 4..9 is padded");
    }
}
