//! The event log of a run: what the backend reported (collisions, agents
//! entering and leaving, off-road steps) and the signal states whenever they
//! changed.

use crate::runner::closed_loop::{Now, Observer};
use anyhow::Result;
use trafficloop_core::map::{SignalId, SignalState};
use trafficloop_core::{AgentId, SimEvent};

/// Every event of a run, and the signal states at step 0 and at every step
/// they changed.
#[derive(Default)]
pub struct EventLog {
    /// Events, in step order.
    pub events: Vec<SimEvent>,
    /// `(step, states)` at step 0 and whenever a signal changed.
    pub signals: Vec<(u64, Vec<(SignalId, SignalState)>)>,
    /// The ego, once it has been present.
    pub ego: Option<AgentId>,
}

impl Observer for EventLog {
    fn observe(&mut self, now: &mut Now<'_>) -> Result<()> {
        if now.step() > 0 {
            self.events.extend_from_slice(now.sim().events());
        }
        self.ego = self.ego.or(now.sim().ego());
        let states = now.sim().signal_states();
        if self.signals.last().is_none_or(|(_, s)| *s != states) {
            self.signals.push((now.step(), states));
        }
        Ok(())
    }
}
