//! Offline evaluation: predictors scored on dataset scenes (a split written
//! by `trafficloop generate`, or Argoverse files) with the metrics of
//! `trafficloop run` (DESIGN §7), used by `trafficloop eval` and
//! `trafficloop ablate`.
//!
//! Each scene is forecast once per predictor for its scored agents, from the
//! scene with its future hidden (only the oracle sees it), and every
//! forecast is scored against the scene's own future with its map for DAC.

pub mod map_reliance;

use crate::runner::scenes::evaluate_in_scene;
use anyhow::{Context, Result};
use indicatif::ProgressBar;
use map_reliance::{MapReliance, RelianceAccumulator, empty_map, without_map};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;
use trafficloop_metrics::{
    EXCURSION_DEPTH_BINS_M, GroupStats, GroupSummary, MISS_THRESHOLD_M, MetricBlock,
    ModeDiagnostics, ModeReport, PredictionAccumulator, PredictionSummary, ScoreContext,
};
use trafficloop_scenarios::suite::scenario_of;
use trafficloop_sim::{ForecastRequest, Forecaster, Scene};

/// Modes asked of every predictor (the Argoverse K).
pub const EVAL_MODES: usize = 6;

/// One predictor's numbers over a set of scenes.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PredictorScores {
    /// Predictor name.
    pub predictor: String,
    /// Scenes forecast.
    pub scenes: usize,
    /// Seconds spent in `forecast`.
    pub forecast_seconds: f64,
    /// The metrics, with the field names of summary.json.
    pub metrics: PredictionSummary,
    /// Per-mode diagnostics over the complete futures (which mode wins, how
    /// drivable each is, along- vs cross-track error of the winner).
    pub modes: ModeReport,
    /// The same metrics per scenario, for scenes whose ids name one (those
    /// `trafficloop generate` writes; not Argoverse logs).
    #[serde(default)]
    pub by_scenario: BTreeMap<String, GroupSummary>,
    /// How much the forecasts depend on the map, when asked for
    /// (`--map-reliance`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_reliance: Option<MapReliance>,
}

/// Scores every predictor on every scene, in scene order; with
/// `map_reliance` every scene is also forecast without its map
/// ([`map_reliance`]).
pub fn evaluate_scenes(
    scenes: &[Scene],
    predictors: &mut [Box<dyn Forecaster>],
    progress: Option<&ProgressBar>,
    map_reliance: bool,
) -> Result<Vec<PredictorScores>> {
    let empty = if map_reliance {
        Some(empty_map()?)
    } else {
        None
    };
    let mut reliance = vec![RelianceAccumulator::default(); predictors.len()];
    let mut acc = vec![PredictionAccumulator::new(); predictors.len()];
    let mut diag = vec![ModeDiagnostics::new(MISS_THRESHOLD_M); predictors.len()];
    let mut seconds = vec![0.0; predictors.len()];
    let mut by_scenario: Vec<BTreeMap<String, GroupStats>> =
        vec![BTreeMap::new(); predictors.len()];
    for scene in scenes {
        let scenario = scenario_of(&scene.id);
        let hidden = scene.without_future();
        let ctx = ScoreContext::new(scene.dt).with_map(&scene.map);
        for (i, p) in predictors.iter_mut().enumerate() {
            let request = ForecastRequest {
                scene: if p.needs_future() { scene } else { &hidden },
                targets: &scene.scored,
                horizon: scene.fut_steps,
                modes: EVAL_MODES,
            };
            let t0 = Instant::now();
            let forecasts = p
                .forecast(&request)
                .with_context(|| format!("predictor `{}` on scene {}", p.name(), scene.id))?;
            seconds[i] += t0.elapsed().as_secs_f64();
            if let Some(empty) = &empty {
                let bare = without_map(request.scene, empty);
                let without = p
                    .forecast(&ForecastRequest {
                        scene: &bare,
                        ..request
                    })
                    .with_context(|| {
                        format!(
                            "predictor `{}` on scene {} without its map (--map-reliance)",
                            p.name(),
                            scene.id
                        )
                    })?;
                reliance[i]
                    .add(scene, &ctx, &forecasts, &without)
                    .with_context(|| format!("predictor `{}`", p.name()))?;
            }
            for f in forecasts {
                let scored = evaluate_in_scene(&f, scene, &ctx)
                    .with_context(|| format!("predictor `{}`", p.name()))?;
                if let Some((e, truth)) = scored {
                    acc[i].add(&e);
                    if let Some(name) = scenario {
                        by_scenario[i].entry(name.to_string()).or_default().add(&e);
                    }
                    if e.complete {
                        diag[i].add(&f, &truth, e.kind, Some(&scene.map));
                    }
                }
            }
        }
        if let Some(bar) = progress {
            bar.inc(1);
        }
    }
    Ok(predictors
        .iter()
        .zip(acc.iter().zip(seconds).zip(&diag).zip(&by_scenario))
        .zip(&reliance)
        .map(|((p, (((a, s), d), b)), r)| PredictorScores {
            predictor: p.name().to_string(),
            scenes: scenes.len(),
            forecast_seconds: s,
            metrics: PredictionSummary::from_accumulator(a),
            modes: d.report(),
            by_scenario: b.iter().map(|(k, g)| (k.clone(), g.summary())).collect(),
            map_reliance: map_reliance.then(|| r.finish()),
        })
        .collect())
}

/// A Markdown table of each predictor's per-mode diagnostics.
pub fn modes_table(scores: &[PredictorScores]) -> String {
    let mut s = String::from(
        "| predictor | mode | forecasts | best share | mean p | mean FDE | drivable |\n\
         |---|---:|---:|---:|---:|---:|---:|\n",
    );
    for p in scores {
        for r in &p.modes.modes {
            s.push_str(&format!(
                "| {} | {} | {} | {:.3} | {:.3} | {:.2} | {} |\n",
                p.predictor,
                r.mode,
                r.forecasts,
                r.best_share,
                r.mean_probability,
                r.mean_fde,
                cell(r.drivable_share, 3)
            ));
        }
    }
    s.push_str(
        "\n| predictor | best-mode final error along (abs / signed) | across | misses | misses mostly along |\n\
         |---|---:|---:|---:|---:|\n",
    );
    for p in scores {
        let m = &p.modes;
        s.push_str(&format!(
            "| {} | {} / {} | {} | {} | {} |\n",
            p.predictor,
            cell(m.best_along_abs_m, 2),
            cell(m.best_along_signed_m, 2),
            cell(m.best_cross_abs_m, 2),
            m.misses,
            cell(m.misses_along_share, 3)
        ));
    }
    s.push_str(&excursions_table(scores));
    s
}

/// A Markdown table of how deep and how early each predictor's on-road
/// modes leave the drivable area (the modes DAC counts against it).
fn excursions_table(scores: &[PredictorScores]) -> String {
    let bins: Vec<String> = EXCURSION_DEPTH_BINS_M
        .iter()
        .map(|e| format!("<= {e} m"))
        .chain([format!(
            "> {} m",
            EXCURSION_DEPTH_BINS_M[EXCURSION_DEPTH_BINS_M.len() - 1]
        )])
        .collect();
    let mut s = format!(
        "\n| predictor | modes tested | off-road | mean depth (m) | {} | first exit (future step) | depth at first exit (m) |\n|---|---:|---:|---:|{}---:|---:|\n",
        bins.join(" | "),
        "---:|".repeat(bins.len())
    );
    for p in scores {
        let x = &p.modes.excursions;
        let shares: Vec<String> = x
            .depth_shares
            .iter()
            .map(|d| format!("{:.3}", d.share))
            .collect();
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            p.predictor,
            x.modes,
            x.offroad_modes,
            cell(x.mean_depth_m, 2),
            shares.join(" | "),
            cell(x.mean_first_exit_step, 1),
            cell(x.mean_first_exit_depth_m, 2)
        ));
    }
    s
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |v| format!("{v:.digits$}"))
}

/// The Markdown header of a table of [`table_row`]s under a first column
/// named `label`: the paper's Table II columns (K = 6) and the same at K = 1.
pub fn table_header(label: &str) -> String {
    format!(
        "| {label} | minADE6 | minFDE6 | MR6 | DAC6 | minADE1 | minFDE1 | MR1 | DAC1 | forecasts |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
    )
}

/// One Markdown table row (without the leading label cell) of the
/// complete-future numbers of a block.
pub fn table_row(b: &MetricBlock) -> String {
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
        cell(b.min_ade_k6, 3),
        cell(b.min_fde_k6, 3),
        cell(b.miss_rate_k6, 3),
        cell(b.dac_k6, 4),
        cell(b.min_ade_k1, 3),
        cell(b.min_fde_k1, 3),
        cell(b.miss_rate_k1, 3),
        cell(b.dac_k1, 4),
        b.forecasts
    )
}

/// A Markdown table of the complete-future numbers per scenario, one row
/// per (scenario, predictor); `None` when no scene named its scenario.
pub fn scenarios_table(scores: &[PredictorScores]) -> Option<String> {
    let names: std::collections::BTreeSet<&String> =
        scores.iter().flat_map(|p| p.by_scenario.keys()).collect();
    if names.is_empty() {
        return None;
    }
    let mut s = table_header("scenario | predictor").replacen("|---|", "|---|---|", 1);
    for name in names {
        for p in scores {
            if let Some(g) = p.by_scenario.get(name) {
                s.push_str(&format!(
                    "| {name} | {} {}\n",
                    p.predictor,
                    table_row(&g.complete)
                ));
            }
        }
    }
    Some(s)
}

/// A Markdown table of each predictor's map reliance (complete futures):
/// the top mode's final shift and the K = 6 / K = 1 numbers with and
/// without the map; `None` when no predictor measured it.
pub fn reliance_table(scores: &[PredictorScores]) -> Option<String> {
    let mut s = String::from(
        "| predictor | top-mode final shift (m) | minFDE6 with / without | MR6 with / without | DAC6 with / without | minFDE1 with / without |\n\
         |---|---:|---:|---:|---:|---:|\n",
    );
    let mut any = false;
    for p in scores {
        let Some(r) = &p.map_reliance else { continue };
        any = true;
        let (w, wo) = (&p.metrics.overall.complete, &r.without_map.complete);
        let pair = |a: Option<f64>, b: Option<f64>, d| format!("{} / {}", cell(a, d), cell(b, d));
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            p.predictor,
            cell(r.top_mode_final_shift_m, 2),
            pair(w.min_fde_k6, wo.min_fde_k6, 3),
            pair(w.miss_rate_k6, wo.miss_rate_k6, 3),
            pair(w.dac_k6, wo.dac_k6, 3),
            pair(w.min_fde_k1, wo.min_fde_k1, 3),
        ));
    }
    any.then_some(s)
}

/// A Markdown table of predictors' complete-future numbers.
pub fn scores_table(scores: &[PredictorScores]) -> String {
    let mut s = table_header("predictor");
    for p in scores {
        s.push_str(&format!(
            "| {} {}\n",
            p.predictor,
            table_row(&p.metrics.overall.complete)
        ));
    }
    s
}
