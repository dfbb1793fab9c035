//! Forecasts: every mode as a line strip coloured by rank, per-forecast
//! errors, and the running means of the scored forecasts.

use super::{color, pt};
use crate::layout;
use crate::rrd::RecordingBuilder;
use crate::style;
use rerun::components::{DrawOrder, Radius};
use rerun::{Clear, EntityPath, LineStrips2D, Scalars, SeriesLines};
use std::collections::BTreeMap;
use trafficloop_core::{AgentId, Track};
use trafficloop_rundir::log::{PredictorForecasts, ScoreLabel, rank_modes};

/// Draw order of forecast modes (above agents).
const FORECAST_ORDER: f32 = 30.0;

/// Logs all forecast sets of all predictors, with their scores.
pub(super) fn log_forecasts(
    b: &mut RecordingBuilder,
    tracks: &[Track],
    sets: &[PredictorForecasts],
) {
    let by_agent: BTreeMap<AgentId, &Track> = tracks.iter().map(|t| (t.id, t)).collect();
    let mut by_predictor: BTreeMap<&str, Vec<&PredictorForecasts>> = BTreeMap::new();
    for set in sets {
        by_predictor
            .entry(set.predictor.as_str())
            .or_default()
            .push(set);
    }
    for (predictor, mut sets) in by_predictor {
        sets.sort_by_key(|s| s.made_at_step);
        let mut shown: BTreeMap<String, EntityPath> = BTreeMap::new();
        let mut scored: BTreeMap<u64, Vec<ScoreLabel>> = BTreeMap::new();
        for set in sets {
            let step = set.made_at_step;
            let mut now: BTreeMap<String, EntityPath> = BTreeMap::new();
            for (i, f) in set.forecasts.iter().enumerate() {
                let start = by_agent
                    .get(&f.agent)
                    .and_then(|t| t.at(step))
                    .map(|s| pt(&s.position));
                for (rank, &k) in rank_modes(&f.probabilities).iter().enumerate() {
                    let p = f.probabilities[k];
                    let line: Vec<[f32; 2]> =
                        start.into_iter().chain(f.modes[k].iter().map(pt)).collect();
                    let path = layout::forecast_mode(predictor, f.agent, rank);
                    b.log(
                        path.clone(),
                        step,
                        &LineStrips2D::new([line])
                            .with_colors([color(style::mode_color(rank, p))])
                            .with_radii([Radius::new_scene_units(style::mode_radius(p))])
                            .with_labels([format!("p={p:.2}")])
                            .with_draw_order(DrawOrder::from(
                                FORECAST_ORDER + (6 - rank.min(6)) as f32 * 0.1,
                            )),
                    );
                    now.insert(path.to_string(), path);
                }
                if let Some(Some(score)) = set.scores.get(i) {
                    let err = |m: &str| layout::forecast_error(predictor, f.agent, m);
                    b.log(err("min_ade"), step, &Scalars::new([score.min_ade]));
                    b.log(err("min_fde"), step, &Scalars::new([score.min_fde]));
                    b.log(
                        err("miss"),
                        step,
                        &Scalars::new([if score.miss { 1.0 } else { 0.0 }]),
                    );
                    scored
                        .entry(step + f.horizon() as u64)
                        .or_default()
                        .push(*score);
                }
            }
            for (key, path) in &shown {
                if !now.contains_key(key) {
                    b.log(path.clone(), step, &Clear::flat());
                }
            }
            shown = now;
        }
        log_running(b, predictor, &scored);
    }
}

/// Running means over the forecasts scored so far, logged at the step each
/// forecast became scorable (made at + horizon).
fn log_running(b: &mut RecordingBuilder, predictor: &str, scored: &BTreeMap<u64, Vec<ScoreLabel>>) {
    if scored.is_empty() {
        return;
    }
    let names = [
        ("min_ade", "minADE"),
        ("min_fde", "minFDE"),
        ("miss_rate", "miss rate"),
        ("forecasts", "scored forecasts"),
    ];
    for (metric, name) in names {
        b.log_static(
            layout::running_metric(predictor, metric),
            &SeriesLines::new().with_names([format!("{predictor} {name}")]),
        );
    }
    let (mut n, mut ade, mut fde, mut misses) = (0usize, 0.0f64, 0.0f64, 0usize);
    for (&step, scores) in scored {
        for s in scores {
            n += 1;
            ade += s.min_ade;
            fde += s.min_fde;
            misses += usize::from(s.miss);
        }
        let nf = n as f64;
        b.log(
            layout::running_metric(predictor, "min_ade"),
            step,
            &Scalars::new([ade / nf]),
        );
        b.log(
            layout::running_metric(predictor, "min_fde"),
            step,
            &Scalars::new([fde / nf]),
        );
        b.log(
            layout::running_metric(predictor, "miss_rate"),
            step,
            &Scalars::new([misses as f64 / nf]),
        );
        b.log(
            layout::running_metric(predictor, "forecasts"),
            step,
            &Scalars::new([nf]),
        );
    }
}
