//! Offline evaluation: predictors scored on dataset scenes (a split written
//! by `trafficloop generate`, or Argoverse files) with the metrics of
//! `trafficloop run` (definitions in the README, Metrics), used by
//! `trafficloop eval` and `trafficloop ablate`.
//!
//! Each scene is forecast once per predictor for its scored agents, from the
//! scene with its future hidden (only the oracle sees it), and every
//! forecast is scored against the scene's own future with its map for DAC.

pub mod map_reliance;
pub mod submission;

use crate::runner::scenes::evaluate_in_scene;
use anyhow::{Context, Result};
use indicatif::ProgressBar;
use map_reliance::{MapReliance, RelianceAccumulator, empty_map, without_map};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;
use trafficloop_core::run_id::scenario_of;
use trafficloop_core::{Forecast, ForecastRequest, Forecaster, Scene};
use trafficloop_metrics::{
    EXCURSION_DEPTH_BINS_M, GroupStats, GroupSummary, MISS_THRESHOLD_M, MetricBlock,
    ModeDiagnostics, ModeReport, PredictionAccumulator, PredictionSummary, ScoreContext,
};

/// Modes asked of every predictor (the Argoverse K).
pub const EVAL_MODES: usize = 6;

/// Scenes handed to a predictor at once ([`Forecaster::forecast_batch`]):
/// a Python model gets them in one request, so a GPU can batch them.
pub const EVAL_BATCH_SCENES: usize = 16;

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

/// One source's accumulators over a set of scenes: the one scoring path
/// of `trafficloop eval`, shared by predictors ([`evaluate_scenes`]) and
/// submission files ([`submission::score_submission`]).
#[derive(Debug, Clone)]
pub struct Scoring {
    acc: PredictionAccumulator,
    diag: ModeDiagnostics,
    by_scenario: BTreeMap<String, GroupStats>,
    reliance: Option<RelianceAccumulator>,
    scenes: usize,
    /// Seconds spent forecasting (added by the caller).
    pub forecast_seconds: f64,
}

impl Scoring {
    /// Empty accumulators; `map_reliance` also collects [`MapReliance`]
    /// (fed by [`Scoring::add_without_map`]).
    pub fn new(map_reliance: bool) -> Self {
        Self {
            acc: PredictionAccumulator::new(),
            diag: ModeDiagnostics::new(MISS_THRESHOLD_M),
            by_scenario: BTreeMap::new(),
            reliance: map_reliance.then(RelianceAccumulator::default),
            scenes: 0,
            forecast_seconds: 0.0,
        }
    }

    /// Scores one scene's forecasts against its future (`scene` carries
    /// it), DAC against its map; `name` is the source, for errors.
    pub fn add(&mut self, scene: &Scene, forecasts: &[Forecast], name: &str) -> Result<()> {
        let scenario = scenario_of(&scene.id);
        let ctx = ScoreContext::new(scene.dt).with_map(&scene.map);
        self.scenes += 1;
        for f in forecasts {
            let scored =
                evaluate_in_scene(f, scene, &ctx).with_context(|| format!("predictor `{name}`"))?;
            if let Some((e, truth)) = scored {
                self.acc.add(&e);
                if let Some(s) = scenario {
                    self.by_scenario.entry(s.to_string()).or_default().add(&e);
                }
                if e.complete {
                    self.diag.add(f, &truth, e.kind, Some(&scene.map));
                }
            }
        }
        Ok(())
    }

    /// Adds the same scene's forecasts made without the map (`with`: those
    /// made with it) to the map reliance.
    pub fn add_without_map(
        &mut self,
        scene: &Scene,
        with: &[Forecast],
        without: &[Forecast],
        name: &str,
    ) -> Result<()> {
        let ctx = ScoreContext::new(scene.dt).with_map(&scene.map);
        if let Some(r) = &mut self.reliance {
            r.add(scene, &ctx, with, without)
                .with_context(|| format!("predictor `{name}`"))?;
        }
        Ok(())
    }

    /// The numbers, under the source's name.
    pub fn finish(&self, name: &str) -> PredictorScores {
        PredictorScores {
            predictor: name.to_string(),
            scenes: self.scenes,
            forecast_seconds: self.forecast_seconds,
            metrics: PredictionSummary::from_accumulator(&self.acc),
            modes: self.diag.report(),
            by_scenario: self
                .by_scenario
                .iter()
                .map(|(k, g)| (k.clone(), g.summary()))
                .collect(),
            map_reliance: self.reliance.as_ref().map(RelianceAccumulator::finish),
        }
    }
}

/// Scores every predictor on every scene, in scene order; with
/// `map_reliance` every scene is also forecast without its map
/// ([`map_reliance`]). Each scene is forecast for its scored agents over
/// its own future (`Scene::fut_steps`; [`with_horizon`] cuts it).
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
    let mut scoring = vec![Scoring::new(map_reliance); predictors.len()];
    for chunk in scenes.chunks(EVAL_BATCH_SCENES) {
        let hidden: Vec<Scene> = chunk.iter().map(Scene::without_future).collect();
        for (p, score) in predictors.iter_mut().zip(&mut scoring) {
            let requests: Vec<ForecastRequest<'_>> = chunk
                .iter()
                .zip(&hidden)
                .map(|(scene, hidden)| ForecastRequest {
                    scene: if p.needs_future() { scene } else { hidden },
                    targets: &scene.scored,
                    horizon: scene.fut_steps,
                    modes: EVAL_MODES,
                })
                .collect();
            let t0 = Instant::now();
            let batch = p.forecast_batch(&requests).with_context(|| {
                format!(
                    "predictor `{}` on scenes {} to {}",
                    p.name(),
                    chunk[0].id,
                    chunk[chunk.len() - 1].id
                )
            })?;
            score.forecast_seconds += t0.elapsed().as_secs_f64();
            for ((scene, request), forecasts) in chunk.iter().zip(&requests).zip(&batch) {
                if let Some(empty) = &empty {
                    let bare = without_map(request.scene, empty);
                    let without = p
                        .forecast(&ForecastRequest {
                            scene: &bare,
                            ..*request
                        })
                        .with_context(|| {
                            format!(
                                "predictor `{}` on scene {} without its map (--map-reliance)",
                                p.name(),
                                scene.id
                            )
                        })?;
                    score.add_without_map(scene, forecasts, &without, p.name())?;
                }
                score.add(scene, forecasts, p.name())?;
            }
        }
        if let Some(bar) = progress {
            bar.inc(chunk.len() as u64);
        }
    }
    Ok(predictors
        .iter()
        .zip(&scoring)
        .map(|(p, s)| s.finish(p.name()))
        .collect())
}

/// `scene` with its future cut to the first `steps` steps (`steps` at most
/// `scene.fut_steps`): what `trafficloop eval --horizon` scores.
pub fn with_horizon(scene: &Scene, steps: usize) -> Scene {
    assert!(
        steps <= scene.fut_steps,
        "horizon {steps} past the scene's future of {}",
        scene.fut_steps
    );
    let mut s = scene.clone();
    s.fut_steps = steps;
    for t in &mut s.tracks {
        t.states.truncate(scene.obs_steps + steps);
    }
    s
}

/// The future horizon `trafficloop eval` forecasts and scores: the
/// dataset's window (every scene's `fut_steps`; Argoverse 2 files: 60
/// steps, 6 s) unless `--horizon` asks for fewer steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Horizon {
    /// Future steps forecast and scored.
    pub steps: usize,
    /// The same in seconds.
    pub seconds: f64,
    /// `dataset window` or `--horizon`.
    pub from: String,
    /// The future lengths (steps) of the dataset's scenes.
    pub dataset_future_steps: Vec<usize>,
}

impl Horizon {
    /// The horizon for `scenes` (non-empty): `asked` (`--horizon`), which
    /// must be between 1 and every scene's future, else the scenes' own
    /// future, which must then be the same for all.
    pub fn choose(scenes: &[Scene], asked: Option<usize>) -> Result<Horizon> {
        let first = scenes.first().context("no scenes to score")?;
        let lengths: BTreeMap<usize, &str> = scenes
            .iter()
            .map(|s| (s.fut_steps, s.id.as_str()))
            .rev()
            .collect();
        let dataset_future_steps: Vec<usize> = lengths.keys().copied().collect();
        let (&shortest, short_id) = lengths.iter().next().expect("non-empty");
        let (steps, from) = match asked {
            Some(0) => anyhow::bail!("--horizon 0: must be at least 1 future step"),
            Some(h) if h > shortest => anyhow::bail!(
                "--horizon {h}: scene {short_id} has only {shortest} future steps; ask for at most {shortest}"
            ),
            Some(h) => (h, "--horizon"),
            None if lengths.len() > 1 => anyhow::bail!(
                "the scenes have futures of different lengths ({} steps; e.g. scene {short_id} has {shortest}): pass --horizon N with N <= {shortest} to score every scene at one horizon",
                dataset_future_steps
                    .iter()
                    .map(usize::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            None => (shortest, "dataset window"),
        };
        Ok(Horizon {
            steps,
            seconds: (steps as f64 * first.dt * 1e6).round() / 1e6,
            from: from.to_string(),
            dataset_future_steps,
        })
    }

    /// `scenes` cut to this horizon ([`with_horizon`]); unchanged when it
    /// is their whole future.
    pub fn apply(&self, scenes: Vec<Scene>) -> Vec<Scene> {
        scenes
            .into_iter()
            .map(|s| {
                if s.fut_steps == self.steps {
                    s
                } else {
                    with_horizon(&s, self.steps)
                }
            })
            .collect()
    }

    /// For the report, e.g. `horizon 60 steps = 6.0 s, the dataset's window`.
    pub fn describe(&self) -> String {
        let window = self
            .dataset_future_steps
            .iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join("/");
        let why = if self.from == "--horizon" {
            format!("from --horizon; the dataset's future: {window} steps")
        } else {
            "the dataset's window".to_string()
        };
        format!(
            "horizon {} steps = {:.1} s, {why}",
            self.steps, self.seconds
        )
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use trafficloop_dataset::{Window, synthetic::synthetic_scenes};

    #[test]
    fn horizon_follows_the_window_unless_asked_and_cuts_the_future() {
        let av2 = synthetic_scenes(2, Window::AV2);
        let h = Horizon::choose(&av2, None).unwrap();
        assert_eq!((h.steps, h.from.as_str()), (60, "dataset window"));
        assert_eq!(h.seconds, 6.0);
        let h = Horizon::choose(&av2, Some(30)).unwrap();
        assert_eq!((h.steps, h.from.as_str()), (30, "--horizon"));
        let cut = h.apply(av2.clone());
        for (c, s) in cut.iter().zip(&av2) {
            assert_eq!((c.obs_steps, c.fut_steps), (50, 30));
            assert!(c.tracks.iter().all(|t| t.states.len() == 80));
            assert_eq!(c.tracks[0].states[..80], s.tracks[0].states[..80]);
        }
        let err = Horizon::choose(&av2, Some(61)).unwrap_err().to_string();
        assert!(err.contains("only 60 future steps"), "{err}");
        assert!(Horizon::choose(&av2, Some(0)).is_err());
        // Mixed windows need --horizon.
        let mut mixed = synthetic_scenes(1, Window::AV1);
        mixed.extend(av2);
        let err = Horizon::choose(&mixed, None).unwrap_err().to_string();
        assert!(err.contains("30, 60") && err.contains("--horizon"), "{err}");
        assert_eq!(Horizon::choose(&mixed, Some(30)).unwrap().steps, 30);
    }
}
