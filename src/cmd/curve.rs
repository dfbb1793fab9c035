//! `trafficloop curve`: one training curve for a model trained in stages.
//!
//! Every `trafficloop train` run draws its own `training_curve.png`. A
//! model trained in stages (`--init` from the previous stage, as the
//! shipped DF-RNN is) has one `metrics.jsonl` per stage, each counting its
//! epochs from 1 (or several stages' logs in one file); this draws them end
//! to end, in the order given: wherever the epoch number does not grow, a
//! new stage starts after the last epoch drawn.

use super::train::{curve_chart, read_metrics};
use anyhow::Context;
use std::path::PathBuf;

/// Arguments of `trafficloop curve`.
#[derive(clap::Args, Debug)]
pub struct CurveArgs {
    /// The stages' `metrics.jsonl` logs, in training order
    #[arg(required = true)]
    pub metrics: Vec<PathBuf>,
    /// PNG to write
    #[arg(long)]
    pub out: PathBuf,
    /// Chart title
    #[arg(long, default_value = "DF-RNN training")]
    pub title: String,
}

/// Draws the stages' epochs end to end into `--out`; nothing is written
/// when a log is missing or malformed.
pub fn run(args: CurveArgs) -> anyhow::Result<()> {
    let mut rows: Vec<serde_json::Value> = Vec::new();
    // Epoch numbers restart (at 1) where a stage starts; x continues.
    let (mut offset, mut previous, mut last_x) = (0.0, f64::NEG_INFINITY, 0.0);
    for path in &args.metrics {
        let stage = read_metrics(path)?;
        anyhow::ensure!(!stage.is_empty(), "{} has no epoch records", path.display());
        for mut r in stage {
            let epoch = r["epoch"].as_f64().expect("read_metrics checks it");
            if epoch <= previous {
                offset = last_x;
            }
            previous = epoch;
            last_x = epoch + offset;
            r["epoch"] = last_x.into();
            rows.push(r);
        }
    }
    let chart = curve_chart(&rows, args.title);
    trafficloop_dataset::plot::line_chart_png(&args.out, &chart)
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "{} epochs from {} logs, to epoch {last_x} -> {}",
        rows.len(),
        args.metrics.len(),
        args.out.display()
    );
    Ok(())
}
