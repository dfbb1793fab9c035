//! The loop of one scenario run, in the manner of nuPlan's simulation
//! runner: the ego acts, the backend steps, the tracks are recorded, and
//! every [`Observer`] sees the new step. What a run produces (its events,
//! closed-loop metrics and scored forecasts) comes from its observers; the
//! loop knows none of them.

use super::ego::{EgoDriver, future_by_replay};
use super::progress::Progress;
use anyhow::{Context, Result};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use trafficloop_core::{Forecast, Map, Simulator, TrackRecorder};
use trafficloop_rundir::scenario::TrackStream;
use trafficloop_scenarios::Scenario;

/// Something that watches a run step by step.
pub trait Observer {
    /// Sees step 0 (right after reset) and then every step.
    fn observe(&mut self, now: &mut Now<'_>) -> Result<()>;
}

/// What an observer sees of the run at one step.
pub struct Now<'a> {
    step: u64,
    sim: &'a dyn Simulator,
    tracks: &'a TrackRecorder,
    ego: Option<&'a mut EgoDriver>,
    scenario: &'a Scenario,
}

impl Now<'_> {
    /// The step just simulated.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// The simulation, as it is after this step.
    pub fn sim(&self) -> &dyn Simulator {
        self.sim
    }

    /// Every agent's track up to and including this step, from at least
    /// the window of steps the loop was told to keep.
    pub fn tracks(&self) -> &TrackRecorder {
        self.tracks
    }

    /// Whether the run has an ego that plans with forecasts.
    pub fn has_ego(&self) -> bool {
        self.ego.is_some()
    }

    /// Hands the ego's planner the forecasts its predictor made now.
    pub fn inform_ego(&mut self, forecasts: &[Forecast]) {
        if let Some(ego) = self.ego.as_deref_mut() {
            ego.update_forecasts(self.step, forecasts);
        }
    }

    /// The next `steps` steps as they would happen with the ego holding its
    /// last command, without advancing the run: stepped on a copy of the
    /// simulation ([`Simulator::fork`]), or re-simulated from step 0 with
    /// the commands so far where the backend cannot copy itself. The
    /// recorder holds at least steps `step + 1 ..= step + steps`.
    pub fn look_ahead(&self, steps: usize) -> Result<TrackRecorder> {
        let commands = self.ego.as_deref().map_or(&[][..], |e| &e.commands[..]);
        let fork = if replay_forced() {
            None
        } else {
            self.sim.fork()
        };
        let Some(mut sim) = fork else {
            return future_by_replay(self.scenario, commands, self.step, steps);
        };
        let held = commands.last().map(|(_, c)| *c);
        let mut future = TrackRecorder::new();
        for k in 1..=steps as u64 {
            if let Some(c) = held
                && sim.ego().is_some()
            {
                sim.set_ego_command(c)?;
            }
            sim.step()
                .with_context(|| format!("looking ahead from step {}", self.step))?;
            future.record(self.step + k, sim.agents());
        }
        Ok(future)
    }
}

/// `TRAFFICLOOP_LOOKAHEAD=replay` looks ahead by re-simulating from step 0
/// even where the backend can copy itself: the same futures, the old cost
/// (for `benches/reference/lookahead.sh`, which compares the two).
fn replay_forced() -> bool {
    static REPLAY: OnceLock<bool> = OnceLock::new();
    *REPLAY.get_or_init(|| std::env::var("TRAFFICLOOP_LOOKAHEAD").is_ok_and(|v| v == "replay"))
}

/// Steps between two hand-overs of aged track states to the run's
/// [`TrackStream`].
const HAND_OVER_EVERY: u64 = 64;

/// What the loop itself keeps of a run.
pub struct LoopOutput {
    /// Agent-steps simulated (agents present, summed over steps 0..=total).
    pub agent_steps: u64,
    /// The ego's planned paths every few steps.
    pub ego_plans: Vec<(u64, Vec<trafficloop_core::P2>)>,
}

/// One scenario's simulation with its ego, stepped to the end.
pub struct ClosedLoop<'a> {
    scenario: &'a Scenario,
    sim: Box<dyn Simulator>,
    tracks: TrackRecorder,
    ego: Option<EgoDriver>,
    agent_steps: u64,
}

impl<'a> ClosedLoop<'a> {
    /// The scenario's simulation, reset to step 0 with its seed.
    pub fn new(scenario: &'a Scenario) -> Result<Self> {
        let mut sim = super::backend::build_simulator(scenario)?;
        sim.reset(scenario.seed)
            .with_context(|| format!("resetting scenario `{}`", scenario.name))?;
        Ok(Self {
            scenario,
            sim,
            tracks: TrackRecorder::new(),
            ego: EgoDriver::for_scenario(scenario),
            agent_steps: 0,
        })
    }

    /// The map the simulation runs on.
    pub fn map(&self) -> &Arc<Map> {
        self.sim.map()
    }

    /// Step length (s).
    pub fn dt(&self) -> f64 {
        self.sim.dt()
    }

    /// Runs steps 1..=`total`, showing step 0 and every step to each
    /// observer in order; stops with an error when `cancel` is set. The
    /// tracks go to `tracks_out` as they age: observers see the last
    /// `keep` steps at least, never the whole run, so memory stays flat
    /// however long the run is.
    pub fn run(
        mut self,
        total: u64,
        observers: &mut [&mut dyn Observer],
        (tracks_out, keep): (&mut TrackStream, u64),
        progress: &Progress,
        cancel: &AtomicBool,
    ) -> Result<LoopOutput> {
        self.record(0, observers)?;
        for step in 1..=total {
            if cancel.load(Ordering::Relaxed) {
                anyhow::bail!("interrupted");
            }
            if let Some(ego) = self.ego.as_mut() {
                ego.act(self.sim.as_mut(), step - 1)?;
            }
            self.sim.step().with_context(|| {
                format!(
                    "scenario `{}` seed {}",
                    self.scenario.name, self.scenario.seed
                )
            })?;
            progress.steps.fetch_add(1, Ordering::Relaxed);
            self.record(step, observers)?;
            if step % HAND_OVER_EVERY == 0 && step >= keep {
                tracks_out.push(self.tracks.drain_before(step + 1 - keep))?;
            }
        }
        tracks_out.push(self.tracks.drain_before(u64::MAX))?;
        Ok(LoopOutput {
            agent_steps: self.agent_steps,
            ego_plans: self.ego.map(|e| e.plans).unwrap_or_default(),
        })
    }

    fn record(&mut self, step: u64, observers: &mut [&mut dyn Observer]) -> Result<()> {
        self.agent_steps += self.sim.agents().len() as u64;
        self.tracks.record(step, self.sim.agents());
        let mut now = Now {
            step,
            sim: self.sim.as_ref(),
            tracks: &self.tracks,
            ego: self.ego.as_mut(),
            scenario: self.scenario,
        };
        for o in observers.iter_mut() {
            o.observe(&mut now)?;
        }
        Ok(())
    }
}
