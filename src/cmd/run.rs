//! `trafficloop run` (being written).

/// Arguments of `trafficloop run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {}

/// Runs the subcommand.
pub fn run(_args: RunArgs) -> anyhow::Result<()> {
    anyhow::bail!("`trafficloop run` is not built yet")
}
