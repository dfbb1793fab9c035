//! The files of one run directory beyond `result.json` and `forecasts.parquet`:
//! the viz run data (map, tracks, forecasts, events), a PNG snapshot and,
//! with `--rrd`, the run's rerun recording — all from the in-memory run.

use super::execute::RunOutput;
use anyhow::{Context, Result};
use std::path::Path;
use trafficloop_rundir::layout;
use trafficloop_rundir::{EgoPlan, PredictorForecasts, ScenarioLog, ScoreLabel, SignalSample};
use trafficloop_scenarios::Scenario;

/// Name of the per-run snapshot.

/// Groups the scored forecasts by (step, predictor), in the order made.
fn forecast_sets(out: &RunOutput, names: &[String]) -> Vec<PredictorForecasts> {
    let mut sets: Vec<PredictorForecasts> = Vec::new();
    for f in &out.forecasts {
        let name = &names[f.predictor];
        let same = sets
            .last()
            .is_some_and(|s| s.made_at_step == f.made_at_step && &s.predictor == name);
        if !same {
            sets.push(PredictorForecasts {
                predictor: name.clone(),
                made_at_step: f.made_at_step,
                forecasts: Vec::new(),
                scores: Vec::new(),
            });
        }
        let set = sets.last_mut().expect("pushed above");
        set.forecasts.push(f.forecast.clone());
        let k6 = &f.evaluation.k6;
        set.scores.push(Some(ScoreLabel {
            min_ade: k6.min_ade,
            min_fde: k6.min_fde,
            miss: k6.miss,
        }));
    }
    sets
}

/// Writes the viz run data and the snapshot.
pub fn write_run_artifacts(
    dir: &Path,
    run: &str,
    sc: &Scenario,
    out: &RunOutput,
    names: &[String],
) -> Result<()> {
    let forecasts = forecast_sets(out, names);
    let signals: Vec<SignalSample> = out
        .signals
        .iter()
        .map(|(step, states)| SignalSample {
            step: *step,
            states: states.clone(),
        })
        .collect();
    let ego_plans: Vec<EgoPlan> = out
        .ego_plans
        .iter()
        .map(|(step, points)| EgoPlan {
            step: *step,
            points: points.clone(),
        })
        .collect();
    let log = ScenarioLog {
        name: run,
        seed: sc.seed,
        dt: sc.traffic.dt,
        history_steps: sc.forecasting.obs_steps,
        future_steps: sc.forecasting.fut_steps,
        map: &out.map,
        tracks: &out.tracks,
        signals: &signals,
        forecasts: &forecasts,
        events: &out.events,
        ego_plans: &ego_plans,
        metric_series: &[],
    };
    trafficloop_rundir::scenario::write_scenario_dir(dir, &log)
        .with_context(|| format!("writing the run data of {run}"))?;
    if !forecasts.is_empty() {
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
