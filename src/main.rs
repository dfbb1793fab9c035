//! `trafficloop`: closed-loop traffic simulation benchmark for trajectory prediction.

mod cmd;
mod evaluate;
mod runner;
mod shipped;

use clap::{Parser, Subcommand};

/// Command line of trafficloop.
#[derive(Parser, Debug)]
#[command(
    name = "trafficloop",
    version,
    about = "Closed-loop traffic simulation benchmark for trajectory prediction"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a suite: simulate, forecast, score, write summary.json/summary.md/forecasts.parquet.
    Run(cmd::run::RunArgs),
    /// Generate training data from a suite (Argoverse 2, Argoverse 1 or native shards).
    Generate(cmd::generate::GenerateArgs),
    /// Join the shard folders of a suite or dataset (`--shard I/N`) into one.
    Merge(cmd::merge::MergeArgs),
    /// Train DF-RNN on a dataset.
    Train(cmd::train::TrainArgs),
    /// Draw one training curve from the metrics logs of a model's training stages.
    Curve(cmd::curve::CurveArgs),
    /// Score predictors on dataset scenes (a generated split or Argoverse files).
    Eval(cmd::eval::EvalArgs),
    /// Train and score the rows of the DF-RNN paper's ablation study (Table II).
    Ablate(cmd::ablate::AblateArgs),
    /// Build a rerun recording offline from a finished run or a dataset scene.
    Viz(cmd::viz::VizArgs),
    /// Write a DF-RNN checkpoint's weights and config as safetensors (for PyTorch and others).
    ExportWeights(cmd::export::ExportArgs),
    /// Copy a DF-RNN checkpoint with other input settings (e.g. `--set
    /// model.lane_projection.enabled=true`), the weights unchanged.
    Reconfigure(cmd::reconfigure::ReconfigureArgs),
    /// Runs one SUMO job of a suite (started by `trafficloop run`; libsumo
    /// holds one simulation per process).
    #[command(hide = true)]
    Worker(runner::worker::WorkerArgs),
}

fn main() -> std::process::ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("TRAFFICLOOP_LOG")
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(a) => cmd::run::run(a),
        Command::Generate(a) => cmd::generate::run(a),
        Command::Merge(a) => cmd::merge::run(a),
        Command::Train(a) => cmd::train::run(a),
        Command::Curve(a) => cmd::curve::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Ablate(a) => cmd::ablate::run(a),
        Command::Viz(a) => cmd::viz::run(a),
        Command::ExportWeights(a) => cmd::export::run(a),
        Command::Reconfigure(a) => cmd::reconfigure::run(a),
        Command::Worker(a) => runner::worker::main(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
