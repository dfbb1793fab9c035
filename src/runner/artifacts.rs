//! The files of one run folder beside its three tables (which the run
//! streams as it goes): `map.json`, `events.json`, `scenario.json` and the
//! PNG snapshot; and, with `--rrd`, the suite's rerun recording.

use anyhow::{Context, Result};
use std::path::Path;
use trafficloop_core::map::{SignalId, SignalState};
use trafficloop_core::{Map, P2, SimEvent};
use trafficloop_rundir::layout;
use trafficloop_rundir::{EgoPlan, PredictorForecasts, ScenarioLog, SignalSample};
use trafficloop_scenarios::Scenario;

/// What a finished run keeps in memory for its folder's other files.
pub struct RunRecord<'a> {
    /// The map it ran on.
    pub map: &'a Map,
    /// Events of every step.
    pub events: &'a [SimEvent],
    /// Signal states whenever they changed (and at step 0).
    pub signals: &'a [(u64, Vec<(SignalId, SignalState)>)],
    /// The ego's planned paths every few steps.
    pub ego_plans: &'a [(u64, Vec<P2>)],
    /// Per predictor, the forecast set the snapshot may draw
    /// ([`super::forecast_files::ForecastTotals::fullest`]).
    pub fullest: &'a [PredictorForecasts],
}

/// Writes `map.json`, `events.json`, `scenario.json` and, if the run
/// scored any forecast, the snapshot into the run folder `dir`, whose
/// `tracks.parquet` is already written.
pub fn write_run_artifacts(
    dir: &Path,
    run: &str,
    sc: &Scenario,
    rec: &RunRecord<'_>,
) -> Result<()> {
    let signals: Vec<SignalSample> = rec
        .signals
        .iter()
        .map(|(step, states)| SignalSample {
            step: *step,
            states: states.clone(),
        })
        .collect();
    let ego_plans: Vec<EgoPlan> = rec
        .ego_plans
        .iter()
        .map(|(step, points)| EgoPlan {
            step: *step,
            points: points.clone(),
        })
        .collect();
    let (history_steps, future_steps) = (sc.forecasting.obs_steps, sc.forecasting.fut_steps);
    // The snapshot draws the fullest set of the first predictor by name
    // (`viz::snapshot_scenario`), and of the tracks only the steps its
    // trails reach.
    let drawn = rec
        .fullest
        .iter()
        .min_by(|a, b| a.predictor.cmp(&b.predictor));
    let tracks = match drawn {
        Some(set) => {
            let s = set.made_at_step;
            let steps = s.saturating_sub(history_steps as u64)..=s + future_steps as u64;
            trafficloop_rundir::scenario::read_tracks_in(&dir.join(layout::TRACKS), steps)?
        }
        None => Vec::new(),
    };
    let log = ScenarioLog {
        name: run,
        seed: sc.seed,
        dt: sc.traffic.dt,
        history_steps,
        future_steps,
        map: rec.map,
        tracks: &tracks,
        signals: &signals,
        forecasts: rec.fullest,
        events: rec.events,
        ego_plans: &ego_plans,
        metric_series: &[],
    };
    log.validate()?;
    trafficloop_rundir::scenario::write_scenario_files(dir, &log)
        .with_context(|| format!("writing the run data of {run}"))?;
    if drawn.is_some() {
        trafficloop_viz::snapshot_scenario(&dir.join(layout::SNAPSHOT), &log, None)
            .with_context(|| format!("drawing the snapshot of {run}"))?;
    }
    Ok(())
}

/// Writes `<out>/recording.rrd`: one recording per finished run (ordered
/// by run name, as `trafficloop viz` lists them), drawn from the run data
/// on disk — the same path `trafficloop viz` takes, so both give the same file.
pub fn write_suite_recording(out: &Path, run_dirs: &[std::path::PathBuf]) -> Result<()> {
    let mut run_dirs = run_dirs.to_vec();
    run_dirs.sort();
    let path = out.join(layout::RECORDING);
    let tmp = out.join(".recording.rrd.tmp");
    let mut w = trafficloop_viz::RecordingWriter::create(&tmp, trafficloop_viz::APP_ID)?;
    for dir in &run_dirs {
        let data = trafficloop_rundir::scenario::read_scenario_dir(dir)?;
        w.add(&data.as_log())?;
    }
    w.finish()?;
    std::fs::rename(&tmp, &path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
