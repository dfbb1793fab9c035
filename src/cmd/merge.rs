//! `trafficloop merge`: joins the folders of a sharded suite (`run
//! --shard I/N`) or dataset (`generate --shard I/N`) into the folder one
//! machine would have written.

use crate::runner::merge::{MergeRequest, merge};
use std::path::PathBuf;

/// Arguments of `trafficloop merge`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The merged folder (the shard folders may sit inside it, e.g. OUT/shards/).
    pub out: PathBuf,
    /// Every shard folder of the split, in any order.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Replace merged results already in OUT.
    #[arg(long)]
    pub overwrite: bool,
    /// No progress display.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// Runs the subcommand.
pub fn run(args: MergeArgs) -> anyhow::Result<()> {
    let quiet = args.quiet;
    let path = merge(MergeRequest {
        out: args.out,
        shards: args.shards,
        overwrite: args.overwrite,
        quiet,
    })?;
    if !quiet {
        println!("{}", path.display());
    }
    Ok(())
}
