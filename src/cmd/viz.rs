//! `trafficloop viz`: builds a rerun recording offline from a finished run
//! directory (or one scenario directory of it), without re-simulating, or
//! from an exported Argoverse 2 dataset scene folder.

use anyhow::{Context as _, bail};
use std::path::PathBuf;
use trafficloop_rundir::layout;
use trafficloop_rundir::scenario;

/// Arguments of `trafficloop viz`.
#[derive(clap::Args, Debug)]
pub struct VizArgs {
    /// A finished run directory (`trafficloop run` output with `scenarios/`),
    /// one scenario directory inside it, or an exported Argoverse 2 scene
    /// folder (`scenario_<id>.parquet` + `log_map_archive_<id>.json`).
    pub input: PathBuf,
    /// Only this scenario run (a directory name under `<run-dir>/scenarios/`).
    #[arg(long)]
    pub scenario: Option<String>,
    /// The recording to write (`.rrd`; one recording per scenario run).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: VizArgs) -> anyhow::Result<()> {
    if is_av2_scene(&args.input) {
        return scene(&args);
    }
    let dirs = scenario_dirs(&args)?;
    let data = dirs
        .iter()
        .map(|d| {
            scenario::read_scenario_dir(d)
                .with_context(|| format!("reading scenario run {}", d.display()))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let logs: Vec<_> = data.iter().map(|d| d.as_log()).collect();
    trafficloop_viz::write_recording(&args.output, trafficloop_viz::APP_ID, &logs)
        .with_context(|| format!("writing {}", args.output.display()))?;
    eprintln!(
        "wrote {} ({} scenario run(s))",
        args.output.display(),
        logs.len()
    );
    Ok(())
}

/// An AV2 scene folder holds a `scenario_*.parquet` file.
fn is_av2_scene(dir: &std::path::Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|entries| {
        entries.filter_map(Result::ok).any(|e| {
            e.file_name()
                .to_str()
                .is_some_and(|n| n.starts_with("scenario_") && n.ends_with(".parquet"))
        })
    })
}

/// Draws a dataset scene: its map and tracks (history and ground-truth
/// future over the scene's observation and future windows); scenes carry no
/// forecasts, events or seed (the recording id uses seed 0).
fn scene(args: &VizArgs) -> anyhow::Result<()> {
    if args.scenario.is_some() {
        bail!(
            "--scenario selects a run's scenario; {} is a single dataset scene",
            args.input.display()
        );
    }
    let scene = trafficloop_dataset::av2::read_scenario_dir(&args.input)
        .with_context(|| format!("reading Argoverse 2 scene {}", args.input.display()))?;
    let log = trafficloop_viz::ScenarioLog {
        name: &scene.id,
        seed: 0,
        dt: scene.dt,
        history_steps: scene.obs_steps,
        future_steps: scene.fut_steps,
        map: &scene.map,
        tracks: &scene.tracks,
        signals: &[],
        forecasts: &[],
        events: &[],
        ego_plans: &[],
        metric_series: &[],
    };
    trafficloop_viz::write_recording(&args.output, trafficloop_viz::APP_ID, &[log])
        .with_context(|| format!("writing {}", args.output.display()))?;
    eprintln!("wrote {} (scene {})", args.output.display(), scene.id);
    Ok(())
}

/// The scenario directories the arguments select.
fn scenario_dirs(args: &VizArgs) -> anyhow::Result<Vec<PathBuf>> {
    let input = &args.input;
    if input.join(layout::SCENARIO).is_file() {
        if args.scenario.is_some() {
            bail!(
                "{} is already one scenario directory; drop --scenario",
                input.display()
            );
        }
        return Ok(vec![input.clone()]);
    }
    if !input.join(layout::SCENARIOS_DIR).is_dir() {
        bail!(
            "{} is neither a run directory (with scenarios/), a scenario directory (with {}) \
             nor an Argoverse 2 scene folder (with scenario_<id>.parquet)",
            input.display(),
            layout::SCENARIO
        );
    }
    let all = scenario::scenario_dirs(input)?;
    match &args.scenario {
        None if all.is_empty() => {
            bail!("{} has no scenario runs under scenarios/", input.display())
        }
        None => Ok(all),
        Some(name) => {
            let found: Vec<PathBuf> = all
                .iter()
                .filter(|d| d.file_name().is_some_and(|n| n == name.as_str()))
                .cloned()
                .collect();
            if found.is_empty() {
                let names: Vec<String> = all
                    .iter()
                    .filter_map(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
                    .collect();
                bail!(
                    "no scenario run `{name}` in {}; available: {}",
                    input.display(),
                    names.join(", ")
                );
            }
            Ok(found)
        }
    }
}
