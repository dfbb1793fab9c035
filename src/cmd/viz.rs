//! `trafficloop viz` (being written).

/// Arguments of `trafficloop viz`.
#[derive(clap::Args, Debug)]
pub struct VizArgs {}

/// Runs the subcommand.
pub fn run(_args: VizArgs) -> anyhow::Result<()> {
    anyhow::bail!("`trafficloop viz` is not built yet")
}
