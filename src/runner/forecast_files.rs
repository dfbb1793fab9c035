//! A run's scored forecasts, written as they are scored: one row each in
//! `forecasts.parquet`, every point in `modes.parquet`, each added to its
//! predictor's accumulator and to the stability comparison. What stays in
//! memory is bounded: the accumulators, one row group per table, the
//! forecasts stability still compares, and each predictor's fullest
//! forecast set, the one the run's snapshot draws.

use super::stability::StabilityTracker;
use anyhow::Result;
use std::path::Path;
use trafficloop_core::TrackRecorder;
use trafficloop_metrics::{PredictionAccumulator, StabilityStats};
use trafficloop_rundir::scenario::modes::ModesWriter;
use trafficloop_rundir::scores::ScoresWriter;
use trafficloop_rundir::{PredictorForecasts, RunKeys, ScoreLabel, ScoredForecast, layout};

/// Where the scored forecasts of one run go.
pub struct ForecastFiles {
    scenario: String,
    seed: u64,
    names: Vec<String>,
    scores: ScoresWriter,
    modes: ModesWriter,
    accumulators: Vec<PredictionAccumulator>,
    stability: StabilityTracker,
    fullest: Vec<Option<PredictorForecasts>>,
}

/// What a run's forecasts came to once it has ended.
pub struct ForecastTotals {
    /// Per predictor, its exact accumulator.
    pub accumulators: Vec<PredictionAccumulator>,
    /// Per predictor, its forecast stability.
    pub stability: Vec<StabilityStats>,
    /// Per predictor that scored any forecast, its set with the most
    /// forecasts (the earliest of equals): what the snapshot draws.
    pub fullest: Vec<PredictorForecasts>,
}

impl ForecastFiles {
    /// The forecast tables of run `run` (scenario `scenario`, `seed`) of
    /// the predictors `names`, forecasting every `every` steps, in the run
    /// folder `dir`.
    pub fn create(
        dir: &Path,
        run: &str,
        (scenario, seed): (&str, u64),
        names: &[String],
        every: u64,
    ) -> Result<Self> {
        Ok(Self {
            scenario: scenario.to_owned(),
            seed,
            names: names.to_vec(),
            scores: ScoresWriter::create(&dir.join(layout::FORECASTS))?,
            modes: ModesWriter::create(&dir.join(layout::MODES), run)?,
            accumulators: vec![PredictionAccumulator::new(); names.len()],
            stability: StabilityTracker::new(names.len(), every),
            fullest: vec![None; names.len()],
        })
    }

    /// Adds the scored forecasts that predictor `predictor` made at step
    /// `made_at`; `tracks` holds that step (for the stability poses).
    pub fn add(
        &mut self,
        predictor: usize,
        made_at: u64,
        scored: Vec<ScoredForecast>,
        tracks: &TrackRecorder,
    ) -> Result<()> {
        if scored.is_empty() {
            return Ok(());
        }
        let keys = RunKeys {
            scenario: &self.scenario,
            seed: self.seed,
            predictors: &self.names,
        };
        for f in &scored {
            self.scores.push(&keys, f)?;
            self.accumulators[predictor].add(&f.evaluation);
            let pose = tracks
                .tracks()
                .get(&f.forecast.agent)
                .and_then(|t| t.at(made_at));
            self.stability.add(f, pose);
        }
        let scores = scored
            .iter()
            .map(|f| {
                let k6 = &f.evaluation.k6;
                Some(ScoreLabel {
                    min_ade: k6.min_ade,
                    min_fde: k6.min_fde,
                    miss: k6.miss,
                })
            })
            .collect();
        let set = PredictorForecasts {
            predictor: self.names[predictor].clone(),
            made_at_step: made_at,
            forecasts: scored.into_iter().map(|f| f.forecast).collect(),
            scores,
        };
        self.modes.push(&set)?;
        let fullest = &mut self.fullest[predictor];
        if fullest
            .as_ref()
            .is_none_or(|f| set.forecasts.len() > f.forecasts.len())
        {
            *fullest = Some(set);
        }
        Ok(())
    }

    /// Closes both tables.
    pub fn finish(self) -> Result<ForecastTotals> {
        self.scores.close()?;
        self.modes.close()?;
        Ok(ForecastTotals {
            accumulators: self.accumulators,
            stability: self.stability.finish(),
            fullest: self.fullest.into_iter().flatten().collect(),
        })
    }
}
