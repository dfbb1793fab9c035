//! The closed-loop metrics (ego and background traffic) as an observer.

use crate::runner::closed_loop::{Now, Observer};
use anyhow::Result;
use trafficloop_metrics::closed_loop::ClosedLoopRecorder;

impl Observer for ClosedLoopRecorder {
    fn observe(&mut self, now: &mut Now<'_>) -> Result<()> {
        // Step 0 is the state right after reset: no step has happened yet,
        // so there are no events to count.
        let events = if now.step() == 0 {
            &[][..]
        } else {
            now.sim().events()
        };
        ClosedLoopRecorder::observe(self, now.step(), now.sim().agents(), events)?;
        Ok(())
    }
}
