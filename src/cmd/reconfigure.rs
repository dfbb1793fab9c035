//! `trafficloop reconfigure`: a copy of a DF-RNN checkpoint with other input
//! settings (`model.lane_projection`, the map window, the number of lanes
//! and agents read), the weights and the training state unchanged. Only the
//! `[model]` fields no weight depends on (`INPUT_SETTINGS`) may change; the
//! result passes every check a checkpoint from `trafficloop train` passes.

use anyhow::{Context, bail};
use std::path::PathBuf;
use trafficloop_predictor::dfrnn::{Checkpoint, Device, DfRnnConfig, INPUT_SETTINGS};

/// Arguments of `trafficloop reconfigure`.
#[derive(clap::Args, Debug)]
pub struct ReconfigureArgs {
    /// DF-RNN checkpoint to copy (default: the one shipped in models/)
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// A setting to change, `model.FIELD=VALUE` with a JSON value
    /// (`model.lane_projection.enabled=true`, `model.max_polylines=64`); repeatable
    #[arg(long = "set", value_name = "KEY=VALUE", required = true)]
    pub set: Vec<String>,
    /// Checkpoint file to write (not the one read)
    #[arg(long)]
    pub out: PathBuf,
}

/// Writes the reconfigured copy to `--out`.
pub fn run(args: ReconfigureArgs) -> anyhow::Result<()> {
    let src = args.checkpoint.map_or_else(super::default_checkpoint, Ok)?;
    if let (Ok(a), Ok(b)) = (src.canonicalize(), args.out.canonicalize())
        && a == b
    {
        bail!(
            "reconfigure: --out {} is the checkpoint read; write the copy elsewhere",
            args.out.display()
        );
    }
    let mut ckpt = Checkpoint::load(&src).with_context(|| {
        format!(
            "reconfigure: cannot read the checkpoint {} (pass a .dfrnn file written by `trafficloop train` with --checkpoint)",
            src.display()
        )
    })?;
    let mut config = serde_json::to_value(&ckpt.header.config)?;
    for item in &args.set {
        apply(&mut config, item)?;
    }
    let config: DfRnnConfig = serde_json::from_value(config)
        .map_err(|e| anyhow::anyhow!("reconfigure: --set {}: {e}", args.set.join(" --set ")))?;
    config
        .validate()
        .map_err(|e| anyhow::anyhow!("reconfigure: {e}"))?;
    ckpt.header.config = config;
    // The weights load under the new settings, as `trafficloop run` will load them.
    ckpt.model(&Device::flex(), &src)?;
    ckpt.save(&args.out)?;
    println!("wrote {} from {}", args.out.display(), src.display());
    Ok(())
}

/// Sets `model.FIELD[.SUB]=VALUE` in the checkpoint's config (as JSON).
fn apply(config: &mut serde_json::Value, item: &str) -> anyhow::Result<()> {
    let (key, value) = item.split_once('=').with_context(|| {
        format!(
            "reconfigure: --set {item}: expected KEY=VALUE, e.g. model.lane_projection.enabled=true"
        )
    })?;
    let key = key.trim();
    let path: Vec<&str> = key.split('.').collect();
    let settings = INPUT_SETTINGS.join(", ");
    let field = match path.as_slice() {
        ["model", field, ..] => *field,
        _ => {
            bail!("reconfigure: --set {key}: only `model.` input settings can change ({settings})")
        }
    };
    if !INPUT_SETTINGS.contains(&field) {
        bail!(
            "reconfigure: --set {key}: model.{field} shapes the weights or their meaning; only these input settings can change: {settings} (retrain for another architecture)"
        );
    }
    let value: serde_json::Value = serde_json::from_str(value.trim()).with_context(|| {
        format!("reconfigure: --set {key}={value}: the value must be a number, true, false or a \"string\"")
    })?;
    let mut at = config;
    for (depth, name) in path.iter().enumerate() {
        let here = at
            .as_object_mut()
            .filter(|o| o.contains_key(*name))
            .with_context(|| {
                format!(
                    "reconfigure: --set {key}: {} has no field `{name}`",
                    path[..depth].join(".")
                )
            })?;
        at = here.get_mut(*name).expect("checked");
    }
    *at = value;
    Ok(())
}
