//! `trafficloop train` (being written).

/// Arguments of `trafficloop train`.
#[derive(clap::Args, Debug)]
pub struct TrainArgs {}

/// Runs the subcommand.
pub fn run(_args: TrainArgs) -> anyhow::Result<()> {
    anyhow::bail!("`trafficloop train` is not built yet")
}
