//! `trafficloop generate` (being written).

/// Arguments of `trafficloop generate`.
#[derive(clap::Args, Debug)]
pub struct GenerateArgs {}

/// Runs the subcommand.
pub fn run(_args: GenerateArgs) -> anyhow::Result<()> {
    anyhow::bail!("`trafficloop generate` is not built yet")
}
