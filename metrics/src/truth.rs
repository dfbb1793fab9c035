//! Ground truth for a forecast from the track the simulation recorded.

use trafficloop_core::{P2, Track};

/// The future of `track` after `present_step`: positions of steps
/// `present_step + 1 ..= present_step + steps`, with `valid[t]` false where
/// the track has no valid state (not yet spawned, despawned, gap). The
/// position of an invalid step is the origin and is never read by scoring.
pub fn ground_truth(track: &Track, present_step: u64, steps: usize) -> (Vec<P2>, Vec<bool>) {
    (1..=steps as u64)
        .map(|k| match track.at(present_step + k) {
            Some(s) => (s.position, true),
            None => (P2::origin(), false),
        })
        .unzip()
}

#[cfg(test)]
mod tests {
    use super::*;
    use trafficloop_core::{AgentId, AgentKind, AgentState};

    #[test]
    fn future_window_marks_missing_steps_invalid() {
        let states = (0..5)
            .map(|i| {
                let mut s = AgentState::invalid(AgentId(1), AgentKind::Vehicle);
                s.valid = i != 3;
                s.position = P2::new(i as f64, 0.0);
                s
            })
            .collect();
        let track = Track {
            id: AgentId(1),
            kind: AgentKind::Vehicle,
            start_step: 10,
            states,
        };
        let (gt, valid) = ground_truth(&track, 11, 4);
        assert_eq!(valid, vec![true, false, true, false]);
        assert_eq!(gt[0], P2::new(2.0, 0.0));
        assert_eq!(gt[2], P2::new(4.0, 0.0));
    }
}
