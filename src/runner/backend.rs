//! Builds a scenario's simulator: rapier in this process, SUMO (feature
//! `sumo`) from the scenario's `[sumo]` settings. SUMO runs are only built
//! inside worker processes (`super::worker`): libsumo holds one simulation
//! per process.

use anyhow::{Context, Result};
use std::sync::{Mutex, MutexGuard};
use trafficloop_core::Simulator;
use trafficloop_scenarios::{Backend, Scenario};

static SUMO_TURN: Mutex<()> = Mutex::new(());

/// For a SUMO scenario, waits for this process's one libsumo slot and holds
/// it until the guard drops (keep it alive longer than the simulator);
/// `None` for rapier scenarios, which run in parallel freely.
pub fn sumo_turn(sc: &Scenario) -> Option<MutexGuard<'static, ()>> {
    matches!(sc.backend, Backend::Sumo(_))
        .then(|| SUMO_TURN.lock().unwrap_or_else(|e| e.into_inner()))
}

/// Builds the backend of a scenario.
pub fn build_simulator(sc: &Scenario) -> Result<Box<dyn Simulator>> {
    match &sc.backend {
        Backend::Rapier => Ok(Box::new(
            trafficloop_sim::rapier::RapierSim::new(sc.map.clone(), sc.traffic.clone(), sc.seed)
                .with_context(|| format!("setting up scenario `{}`", sc.name))?,
        )),
        #[cfg(feature = "sumo")]
        Backend::Sumo(settings) => Ok(Box::new(
            trafficloop_sim::sumo::SumoSim::new(sumo_config(sc, settings), sc.seed)
                .with_context(|| format!("setting up SUMO scenario `{}`", sc.name))?,
        )),
        #[cfg(not(feature = "sumo"))]
        Backend::Sumo(_) => anyhow::bail!(
            "scenario `{}` uses the SUMO backend, but this trafficloop was built without it: \
             build with `cargo run --release --features sumo -- run ...` (and run scripts/bootstrap once for SUMO's venv)",
            sc.name
        ),
    }
}

/// The SUMO backend's config for a scenario: its `[sumo]` section, with
/// random trips departing until the end of the run.
#[cfg(feature = "sumo")]
pub fn sumo_config(
    sc: &Scenario,
    s: &trafficloop_scenarios::sumo::SumoSettings,
) -> trafficloop_sim::sumo::SumoConfig {
    use trafficloop_scenarios::sumo as spec;
    use trafficloop_sim::sumo as backend;
    let net = match &s.net {
        spec::SumoNet::File(p) => backend::SumoNet::File(p.clone()),
        spec::SumoNet::Generate(g) => backend::SumoNet::Generate(backend::NetGenerate {
            kind: match g.kind {
                spec::NetKind::Grid => backend::NetKind::Grid,
                spec::NetKind::Spider => backend::NetKind::Spider,
                spec::NetKind::Rand => backend::NetKind::Rand,
            },
            number: g.grid_number,
            length: g.grid_length,
            lanes: g.lanes,
            traffic_lights: g.traffic_lights,
            speed: g.speed,
            sidewalks: false,
        }),
    };
    let random_trips = s.random_trips.as_ref().map(|t| backend::RandomTrips {
        period_s: t.period_s,
        fringe_factor: t.fringe_factor,
        min_distance: t.min_distance,
        begin_s: s.start_s,
        end_s: s.start_s + sc.warmup_s + sc.duration_s,
        pedestrian_period_s: None,
    });
    backend::SumoConfig {
        net,
        routes: s.routes.clone(),
        random_trips,
        vtypes: s.drivers.as_ref().map(backend::VTypeParams::from_drivers),
        additional: s
            .sumocfg
            .iter()
            .flat_map(|c| c.additional.clone())
            .collect(),
        start_s: s.start_s,
        options: s.sumocfg.iter().flat_map(|c| c.options.clone()).collect(),
        ..backend::SumoConfig::generated(Default::default(), Default::default())
    }
}

/// Says in the log, once per scenario, what its runs do not take from its
/// `.sumocfg`: another step length (SUMO runs at trafficloop's 0.1 s, the
/// rate every run samples traffic at) and the options left out (outputs,
/// logs, GUI and seed: a run writes only into `--out`).
pub fn note_sumocfgs(scenarios: &[trafficloop_scenarios::ScenarioSpec]) {
    for spec in scenarios {
        let Backend::Sumo(s) = &spec.backend else {
            continue;
        };
        let Some(cfg) = &s.sumocfg else { continue };
        if let Some(step) = cfg.step_length_s
            && (step - spec.dt).abs() > 1e-9
        {
            tracing::warn!(
                "{}: {}'s step-length {step} s is replaced by trafficloop's {} s",
                spec.name,
                cfg.path.display(),
                spec.dt
            );
        }
        if !cfg.left_out.is_empty() {
            tracing::info!(
                "{}: options of {} a run does not use: {}",
                spec.name,
                cfg.path.display(),
                cfg.left_out.join(", ")
            );
        }
    }
}
