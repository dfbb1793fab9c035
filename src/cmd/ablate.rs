//! `trafficloop ablate`: trains and evaluates the rows of Table II of the
//! DF-RNN paper on one dataset and writes the table in the paper's form
//! (minADE, minFDE, MR, DAC at K = 6) plus the K = 1 columns.
//!
//! Every row starts from the same base config (`--config`, or the defaults)
//! and seed and changes one switch. Each row trains into `<out>/<row>/`
//! (checkpoints, `metrics.jsonl`) and is scored on the test split into
//! `<out>/<row>/result.json`; a row with a result is not redone, a row with
//! only a checkpoint resumes its training, so an interrupted ablation
//! continues where it stopped. `<out>/ablation.md` and `ablation.json` hold
//! the table of every finished row.
//!
//! In the rows without map or without social interaction, explicit training
//! keeps the nets that still differ: the map-only net without a map (or the
//! social-only net without social attention) would duplicate another.

use super::eval::{load_scenes, scene_bar};
use super::train::Bar;
use crate::evaluate::{PredictorScores, evaluate_scenes, table_header, table_row};
use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use trafficloop_core::Forecaster;
use trafficloop_dataset::atomic::write_bytes_atomic;
use trafficloop_predictor::dfrnn::train::{LAST_CHECKPOINT, TrainOptions, train};
use trafficloop_predictor::dfrnn::{DfRnn, DfRnnConfig};

/// Arguments of `trafficloop ablate`.
#[derive(clap::Args, Debug)]
pub struct AblateArgs {
    /// Dataset root with `train/`, `val/` and `test/` (what `trafficloop generate` writes).
    #[arg(long)]
    pub data: PathBuf,
    /// Output folder (one subfolder per row, the table at the top).
    #[arg(long)]
    pub out: PathBuf,
    /// Base config every row changes one switch of (default: the built-in defaults).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Epochs per row (overrides `train.epochs`; reduced runs say so in the table).
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Use an evenly spaced subset of this many training scenes.
    #[arg(long)]
    pub train_scenes: Option<usize>,
    /// Validate each epoch on an evenly spaced subset of this many validation
    /// scenes (the table is always scored on the whole test split).
    #[arg(long)]
    pub val_scenes: Option<usize>,
    /// Rows to run, comma-separated (default: all, in the paper's order).
    #[arg(long, value_delimiter = ',')]
    pub rows: Vec<String>,
    /// Seed of every row.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// No progress bars.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// One row of Table II: a name, the paper's label and the switch it flips.
pub struct AblationRow {
    /// Folder and `--rows` name.
    pub name: &'static str,
    /// The row's label in the table.
    pub label: &'static str,
    /// Changes the base config into the row's.
    pub apply: fn(&mut DfRnnConfig),
}

/// The rows of Table II, in the paper's order.
pub const ROWS: [AblationRow; 7] = [
    AblationRow {
        name: "full",
        label: "DF-RNN (full)",
        apply: |_| {},
    },
    AblationRow {
        name: "no-explicit",
        label: "w/o explicit training",
        apply: |c| c.train.explicit_training = false,
    },
    AblationRow {
        name: "no-augment",
        label: "w/o random transformations",
        apply: |c| c.train.augment = false,
    },
    AblationRow {
        name: "no-soft-wta",
        label: "w/o soft WTA",
        apply: |c| c.train.soft_wta = false,
    },
    AblationRow {
        name: "map-in-encoder",
        label: "map in the encoder",
        apply: |c| c.model.ablation.decoder_map = false,
    },
    AblationRow {
        name: "no-map",
        label: "w/o map",
        apply: |c| {
            c.model.ablation.map = false;
            c.train.explicit_training = false;
        },
    },
    AblationRow {
        name: "no-social",
        label: "w/o social interaction",
        apply: |c| {
            c.model.ablation.social = false;
            c.train.explicit_training = false;
        },
    },
];

const RESULT: &str = "result.json";

/// Runs the subcommand.
pub fn run(args: AblateArgs) -> Result<()> {
    let rows = selected_rows(&args.rows)?;
    let base = match &args.config {
        Some(p) => DfRnnConfig::load(p)?,
        None => DfRnnConfig::default(),
    };
    for dir in ["train", "val", "test"] {
        if !args.data.join(dir).is_dir() {
            bail!(
                "{} has no {dir}/ folder; ablate needs the train/val/test split of `trafficloop generate --suite S --out {}`",
                args.data.display(),
                args.data.display()
            );
        }
    }
    let train_scenes = super::subset(
        load_scenes(&args.data.join("train"), false)?,
        args.train_scenes,
    );
    let val = super::subset(load_scenes(&args.data.join("val"), false)?, args.val_scenes);
    let test = load_scenes(&args.data.join("test"), false)?;
    let epochs = args.epochs.unwrap_or(base.train.epochs);
    eprintln!(
        "ablation: {} rows, {} training scenes, {} validation, {} test, {epochs} epochs per row",
        rows.len(),
        train_scenes.len(),
        val.len(),
        test.len()
    );
    let mut results = Vec::new();
    for row in rows {
        let dir = args.out.join(row.name);
        let result = dir.join(RESULT);
        if result.is_file() {
            let text = std::fs::read_to_string(&result)
                .with_context(|| format!("reading {}", result.display()))?;
            let scores: PredictorScores = serde_json::from_str(&text).with_context(|| {
                format!(
                    "{} is not a result of this command; delete it to redo the row",
                    result.display()
                )
            })?;
            eprintln!("{}: done before ({})", row.name, result.display());
            results.push((row, scores));
            continue;
        }
        let mut cfg = base.clone();
        (row.apply)(&mut cfg);
        eprintln!("{}: training into {}", row.name, dir.display());
        let opts = TrainOptions {
            seed: args.seed,
            epochs: Some(epochs),
            out_dir: dir.clone(),
            resume: dir.join(LAST_CHECKPOINT).is_file(),
            init: None,
            device: trafficloop_predictor::dfrnn::Device::flex(),
        };
        train(&cfg, &train_scenes, &val, &opts, &mut Bar::new(&dir))?;
        let model = DfRnn::from_checkpoint(&dir.join(LAST_CHECKPOINT))?;
        let mut predictors: Vec<Box<dyn Forecaster>> = vec![Box::new(model)];
        let bar = scene_bar(test.len(), args.quiet, row.name);
        let mut scores = evaluate_scenes(&test, &mut predictors, Some(&bar), false)?.remove(0);
        bar.finish_and_clear();
        scores.predictor = row.name.to_string();
        write_bytes_atomic(&result, &serde_json::to_vec_pretty(&scores)?)?;
        results.push((row, scores));
    }
    let table = ablation_table(&results, epochs, train_scenes.len(), test.len());
    println!("{table}");
    write_bytes_atomic(&args.out.join("ablation.md"), table.as_bytes())?;
    let json: Vec<_> = results.iter().map(|(_, s)| s).collect();
    write_bytes_atomic(
        &args.out.join("ablation.json"),
        &serde_json::to_vec_pretty(&json)?,
    )?;
    Ok(())
}

fn selected_rows(names: &[String]) -> Result<Vec<&'static AblationRow>> {
    if names.is_empty() {
        return Ok(ROWS.iter().collect());
    }
    names
        .iter()
        .map(|n| {
            ROWS.iter().find(|r| r.name == n).with_context(|| {
                let known: Vec<_> = ROWS.iter().map(|r| r.name).collect();
                format!(
                    "--rows: unknown row `{n}`; the rows are {}",
                    known.join(", ")
                )
            })
        })
        .collect()
}

fn ablation_table(
    results: &[(&AblationRow, PredictorScores)],
    epochs: usize,
    train_scenes: usize,
    test_scenes: usize,
) -> String {
    let mut s = format!(
        "DF-RNN ablation (Table II rows), {epochs} epochs on {train_scenes} training scenes, \
         scored on {test_scenes} test scenes (complete futures)\n\n{}",
        table_header("row")
    );
    for (row, scores) in results {
        s.push_str(&format!(
            "| {} {}\n",
            row.label,
            table_row(&scores.metrics.overall.complete)
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_changes_the_config_except_full() {
        let base = DfRnnConfig::default();
        for row in &ROWS {
            let mut c = base.clone();
            (row.apply)(&mut c);
            assert_eq!(row.name == "full", c == base, "row {}", row.name);
            c.validate().expect("row configs are valid");
        }
    }

    #[test]
    fn unknown_rows_are_named_in_the_error() {
        let Err(e) = selected_rows(&["full".into(), "nope".into()]) else {
            panic!("an unknown row is an error");
        };
        assert!(format!("{e}").contains("unknown row `nope`"));
        assert_eq!(selected_rows(&[]).unwrap().len(), ROWS.len());
    }
}
