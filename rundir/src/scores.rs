//! `forecasts.parquet`: one row per scored forecast, with its group keys,
//! its K = 1 and K = 6 errors, and the forecast itself (modes as lists).

use anyhow::{Context, Result};
use arrow::array::{
    ArrayRef, BooleanBuilder, Float64Builder, ListBuilder, RecordBatch, StringBuilder,
    UInt32Builder, UInt64Builder,
};
use arrow::datatypes::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use std::path::Path;
use std::sync::Arc;
use trafficloop_core::Forecast;
use trafficloop_metrics::ForecastEvaluation;

/// One forecast with its evaluation, as stored per run.
#[derive(Debug, Clone)]
pub struct ScoredForecast {
    /// Index of the predictor in the run's predictor list.
    pub predictor: usize,
    /// Step the forecast was made at (its present step).
    pub made_at_step: u64,
    /// The forecast.
    pub forecast: Forecast,
    /// Its scores.
    pub evaluation: ForecastEvaluation,
}

/// Identifies the run a set of rows came from.
pub struct RunKeys<'a> {
    /// Scenario name.
    pub scenario: &'a str,
    /// Seed.
    pub seed: u64,
    /// Predictor names, indexed by `ScoredForecast::predictor`.
    pub predictors: &'a [String],
}

macro_rules! cols {
    ($($name:ident : $b:ty),* $(,)?) => {
        #[derive(Default)]
        struct Columns { $($name: $b),* }
    };
}

cols! {
    scenario: StringBuilder, seed: UInt64Builder, predictor: StringBuilder, made_at_step: UInt64Builder,
    agent_id: UInt32Builder, kind: StringBuilder, maneuver: StringBuilder, complete: BooleanBuilder,
    future_steps: UInt32Builder, valid_future_steps: UInt32Builder, num_modes: UInt32Builder,
    min_ade_k1: Float64Builder, min_fde_k1: Float64Builder, miss_k1: BooleanBuilder, dac_k1: Float64Builder,
    min_ade_k6: Float64Builder, min_fde_k6: Float64Builder, miss_k6: BooleanBuilder, dac_k6: Float64Builder,
    brier_min_fde_k6: Float64Builder, p_min_ade_k6: Float64Builder, p_min_fde_k6: Float64Builder,
    best_mode_k6: UInt32Builder, p_best_k6: Float64Builder,
    ade_1s_k6: Float64Builder, fde_1s_k6: Float64Builder, ade_2s_k6: Float64Builder, fde_2s_k6: Float64Builder,
    ade_3s_k6: Float64Builder, fde_3s_k6: Float64Builder,
    probabilities: ListBuilder<Float64Builder>, modes_x: ListBuilder<Float64Builder>, modes_y: ListBuilder<Float64Builder>,
}

/// Writes the rows of one or more runs to `path` (complete file or nothing:
/// the caller writes into a temporary directory that is renamed when done).
pub fn write(path: &Path, runs: &[(RunKeys<'_>, &[ScoredForecast])]) -> Result<()> {
    let mut c = Columns::default();
    for (keys, rows) in runs {
        for r in rows.iter() {
            let e = &r.evaluation;
            c.scenario.append_value(keys.scenario);
            c.seed.append_value(keys.seed);
            c.predictor.append_value(&keys.predictors[r.predictor]);
            c.made_at_step.append_value(r.made_at_step);
            c.agent_id.append_value(e.agent.0);
            c.kind.append_value(e.kind.as_str());
            c.maneuver.append_value(e.maneuver.as_str());
            c.complete.append_value(e.complete);
            c.future_steps.append_value(e.future_steps as u32);
            c.valid_future_steps
                .append_value(e.valid_future_steps as u32);
            c.num_modes.append_value(r.forecast.modes.len() as u32);
            c.min_ade_k1.append_value(e.k1.min_ade);
            c.min_fde_k1.append_value(e.k1.min_fde);
            c.miss_k1.append_value(e.k1.miss);
            c.dac_k1.append_option(e.k1.dac);
            c.min_ade_k6.append_value(e.k6.min_ade);
            c.min_fde_k6.append_value(e.k6.min_fde);
            c.miss_k6.append_value(e.k6.miss);
            c.dac_k6.append_option(e.k6.dac);
            c.brier_min_fde_k6.append_value(e.k6.brier_min_fde);
            c.p_min_ade_k6.append_value(e.k6.p_min_ade);
            c.p_min_fde_k6.append_value(e.k6.p_min_fde);
            c.best_mode_k6.append_value(e.k6.best_mode as u32);
            c.p_best_k6.append_value(e.k6.p_best);
            let h = &e.k6.horizons;
            c.ade_1s_k6.append_option(h[0].map(|h| h.min_ade));
            c.fde_1s_k6.append_option(h[0].map(|h| h.min_fde));
            c.ade_2s_k6.append_option(h[1].map(|h| h.min_ade));
            c.fde_2s_k6.append_option(h[1].map(|h| h.min_fde));
            c.ade_3s_k6.append_option(h[2].map(|h| h.min_ade));
            c.fde_3s_k6.append_option(h[2].map(|h| h.min_fde));
            c.probabilities
                .append_value(r.forecast.probabilities.iter().map(|p| Some(*p)));
            c.modes_x
                .append_value(r.forecast.modes.iter().flatten().map(|p| Some(p.x)));
            c.modes_y
                .append_value(r.forecast.modes.iter().flatten().map(|p| Some(p.y)));
        }
    }
    let list = |n: &str| {
        Field::new(
            n,
            DataType::List(Arc::new(Field::new("item", DataType::Float64, true))),
            false,
        )
    };
    let f = |n: &str, t: DataType, null: bool| Field::new(n, t, null);
    use DataType::*;
    let mut fields = vec![
        f("scenario", Utf8, false),
        f("seed", UInt64, false),
        f("predictor", Utf8, false),
        f("made_at_step", UInt64, false),
        f("agent_id", UInt32, false),
        f("kind", Utf8, false),
        f("maneuver", Utf8, false),
        f("complete", Boolean, false),
        f("future_steps", UInt32, false),
        f("valid_future_steps", UInt32, false),
        f("num_modes", UInt32, false),
        f("min_ade_k1", Float64, false),
        f("min_fde_k1", Float64, false),
        f("miss_k1", Boolean, false),
        f("dac_k1", Float64, true),
        f("min_ade_k6", Float64, false),
        f("min_fde_k6", Float64, false),
        f("miss_k6", Boolean, false),
        f("dac_k6", Float64, true),
        f("brier_min_fde_k6", Float64, false),
        f("p_min_ade_k6", Float64, false),
        f("p_min_fde_k6", Float64, false),
        f("best_mode_k6", UInt32, false),
        f("p_best_k6", Float64, false),
    ];
    for n in [
        "ade_1s_k6",
        "fde_1s_k6",
        "ade_2s_k6",
        "fde_2s_k6",
        "ade_3s_k6",
        "fde_3s_k6",
    ] {
        fields.push(f(n, Float64, true));
    }
    fields.push(list("probabilities"));
    fields.push(list("modes_x"));
    fields.push(list("modes_y"));
    let schema = Arc::new(Schema::new(fields));
    let arrays: Vec<ArrayRef> = vec![
        Arc::new(c.scenario.finish()),
        Arc::new(c.seed.finish()),
        Arc::new(c.predictor.finish()),
        Arc::new(c.made_at_step.finish()),
        Arc::new(c.agent_id.finish()),
        Arc::new(c.kind.finish()),
        Arc::new(c.maneuver.finish()),
        Arc::new(c.complete.finish()),
        Arc::new(c.future_steps.finish()),
        Arc::new(c.valid_future_steps.finish()),
        Arc::new(c.num_modes.finish()),
        Arc::new(c.min_ade_k1.finish()),
        Arc::new(c.min_fde_k1.finish()),
        Arc::new(c.miss_k1.finish()),
        Arc::new(c.dac_k1.finish()),
        Arc::new(c.min_ade_k6.finish()),
        Arc::new(c.min_fde_k6.finish()),
        Arc::new(c.miss_k6.finish()),
        Arc::new(c.dac_k6.finish()),
        Arc::new(c.brier_min_fde_k6.finish()),
        Arc::new(c.p_min_ade_k6.finish()),
        Arc::new(c.p_min_fde_k6.finish()),
        Arc::new(c.best_mode_k6.finish()),
        Arc::new(c.p_best_k6.finish()),
        Arc::new(c.ade_1s_k6.finish()),
        Arc::new(c.fde_1s_k6.finish()),
        Arc::new(c.ade_2s_k6.finish()),
        Arc::new(c.fde_2s_k6.finish()),
        Arc::new(c.ade_3s_k6.finish()),
        Arc::new(c.fde_3s_k6.finish()),
        Arc::new(c.probabilities.finish()),
        Arc::new(c.modes_x.finish()),
        Arc::new(c.modes_y.finish()),
    ];
    let batch =
        RecordBatch::try_new(schema.clone(), arrays).context("building the forecasts table")?;
    let file =
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = ArrowWriter::try_new(file, schema, None)?;
    w.write(&batch)?;
    w.close()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
