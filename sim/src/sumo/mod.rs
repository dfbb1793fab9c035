//! The SUMO backend (feature `sumo`): SUMO driven through libsumo inside an
//! embedded CPython (pyo3), implementing [`Simulator`].
//!
//! - Setup ([`SumoSim::new`]): finds the project's `.venv` ([`mod@env`]), makes
//!   the network and demand if the config asks for generated ones
//!   ([`generate`]), parses the `.net.xml` into our [`Map`] ([`net`]) and
//!   starts libsumo with step length 0.1 s.
//! - Python ([`DRIVER`]) starts libsumo, adds and commands the ego and
//!   closes it. Each step is one C call into the [`bulk`] reader, which
//!   advances that same simulation through libsumo's C++ API and reads every
//!   agent back as plain arrays; [`state`] converts the rows (front bumper ->
//!   centre, compass -> math heading, stable ids, events, maneuver labels).
//! - Step `k` of ours is SUMO's time `start_s + k * 0.1` s: `reset` runs
//!   SUMO's first step, so step 0 holds what SUMO's `--fcd-output` writes
//!   at `--begin` (= [`SumoConfig::start_s`]).
//!
//! **One simulation per process.** libsumo keeps a single global simulation
//! and is not thread-safe, so at most one `SumoSim` may exist in a process
//! at a time: a second `SumoSim::new` while one is alive is an error (not a
//! silent restart). Run parallel SUMO scenarios in separate processes.

pub mod additional;
pub mod bulk;
pub mod config;
pub mod env;
pub mod files;
pub mod generate;
pub mod net;
pub mod state;

pub use config::{NetGenerate, NetKind, RandomTrips, SumoConfig, SumoNet, VTypeParams};
pub use env::SumoEnv;
pub use net::NetIndex;

use pyo3::prelude::*;
use pyo3::types::PyModule;
use state::Tracker;
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use trafficloop_core::agent::{AgentId, AgentState};
use trafficloop_core::map::{Map, SignalId, SignalState};
use trafficloop_core::simulator::{EgoCommand, SimError, SimEvent, Simulator};

/// The Python side of the backend: start, ego commands, close.
pub const DRIVER: &str = include_str!("driver.py");

/// SUMO id of the ego vehicle.
pub const EGO_ID: &str = "ego";

/// Step length (s).
pub const DT: f64 = 0.1;

/// How long a SUMO lane change takes (s): `--lanechange.duration`, which a
/// `.sumocfg` may set otherwise (0 is SUMO's own one-step jump).
pub const LANE_CHANGE_S: f64 = 3.0;

static ACTIVE: AtomicBool = AtomicBool::new(false);

/// Holds the process's one libsumo slot while a `SumoSim` lives.
struct ProcessSlot;

impl ProcessSlot {
    fn acquire() -> Result<Self, SimError> {
        ACTIVE.compare_exchange(false, true, Ordering::AcqRel, Ordering::Acquire).map(|_| ProcessSlot).map_err(|_| {
            SimError::Setup(
                "another SumoSim is alive in this process: libsumo holds one simulation per process and is \
                 not thread-safe; run parallel SUMO scenarios in separate processes"
                    .into(),
            )
        })
    }
}

impl Drop for ProcessSlot {
    fn drop(&mut self) {
        ACTIVE.store(false, Ordering::Release);
    }
}

enum WorkDir {
    Temp(tempfile::TempDir),
    Given(PathBuf),
}

impl WorkDir {
    fn path(&self) -> &Path {
        match self {
            Self::Temp(t) => t.path(),
            Self::Given(p) => p,
        }
    }
}

fn py_err(step: Option<u64>, what: &str, e: PyErr) -> SimError {
    let reason = format!("{what}: {e}");
    match step {
        Some(step) => SimError::Step { step, reason },
        None => SimError::Setup(format!("SUMO {reason}")),
    }
}

/// A failed step of the C++ reader, as our step `step`.
fn reader_err(step: u64, reason: String) -> SimError {
    SimError::Step {
        step,
        reason: format!("libsumo step: {reason}"),
    }
}

/// SUMO through libsumo (see the module docs).
pub struct SumoSim {
    config: SumoConfig,
    env: SumoEnv,
    work: WorkDir,
    net_path: PathBuf,
    route_paths: Vec<PathBuf>,
    additional_paths: Vec<PathBuf>,
    seed: u64,
    map: Arc<Map>,
    index: NetIndex,
    driver: Py<PyModule>,
    reader: bulk::BulkReader,
    tracker: Tracker,
    step: u64,
    states: Vec<AgentState>,
    events: Vec<SimEvent>,
    running: bool,
    _slot: ProcessSlot,
}

impl SumoSim {
    /// Sets up and starts a run: finds the venv, generates network/demand
    /// from `seed` where the config asks for it, parses the map, starts
    /// libsumo and runs SUMO's first step (our step 0).
    pub fn new(config: SumoConfig, seed: u64) -> Result<Self, SimError> {
        let slot = ProcessSlot::acquire()?;
        let env = env::prepare()?;
        let reader = bulk::BulkReader::load(&env)?;
        let work = match &config.work_dir {
            Some(p) => {
                std::fs::create_dir_all(p).map_err(|e| {
                    SimError::Setup(format!(
                        "cannot create the SUMO work folder {}: {e}",
                        p.display()
                    ))
                })?;
                WorkDir::Given(p.clone())
            }
            None => WorkDir::Temp(
                tempfile::Builder::new()
                    .prefix("trafficloop-sumo-")
                    .tempdir()
                    .map_err(|e| {
                        SimError::Setup(format!("cannot create a temporary SUMO work folder: {e}"))
                    })?,
            ),
        };
        let driver = Python::attach(|py| -> PyResult<Py<PyModule>> {
            let code = CString::new(DRIVER).expect("driver.py has no NUL bytes");
            Ok(PyModule::from_code(
                py,
                &code,
                c"trafficloop_sumo_driver.py",
                c"trafficloop_sumo_driver",
            )?
            .unbind())
        })
        .map_err(|e| py_err(None, "driver module", e))?;
        let placeholder_map =
            Arc::new(Map::build(Default::default()).map_err(|e| SimError::Setup(e.to_string()))?);
        let mut sim = Self {
            config,
            env,
            work,
            net_path: PathBuf::new(),
            route_paths: Vec::new(),
            additional_paths: Vec::new(),
            seed,
            map: placeholder_map,
            index: NetIndex::default(),
            driver,
            reader,
            tracker: Tracker::default(),
            step: 0,
            states: Vec::new(),
            events: Vec::new(),
            running: false,
            _slot: slot,
        };
        sim.start(seed)?;
        Ok(sim)
    }

    /// The SUMO installation in use.
    pub fn env(&self) -> &SumoEnv {
        &self.env
    }

    /// The network file of the current run.
    pub fn net_path(&self) -> &Path {
        &self.net_path
    }

    /// The route files of the current run (given and generated).
    pub fn route_paths(&self) -> &[PathBuf] {
        &self.route_paths
    }

    /// The SUMO vehicle or person id behind an agent of the current run.
    pub fn sumo_id(&self, id: AgentId) -> Option<&str> {
        self.tracker.sumo_id(id)
    }

    /// SUMO id tables of the current network.
    pub fn net_index(&self) -> &NetIndex {
        &self.index
    }

    /// The additional files SUMO reads in the current run (the work
    /// folder's copies, see [`additional`]).
    pub fn additional_paths(&self) -> &[PathBuf] {
        &self.additional_paths
    }

    /// Runs `f` with libsumo's Python module, for what trafficloop does not
    /// read itself (a detector's count, a vehicle type's parameters). Do
    /// not step or close the simulation through it.
    pub fn with_libsumo<R>(
        &self,
        f: impl FnOnce(&Bound<'_, PyModule>) -> PyResult<R>,
    ) -> Result<R, SimError> {
        Python::attach(|py| f(&py.import("libsumo")?))
            .map_err(|e| py_err(Some(self.step), "libsumo query", e))
    }

    /// The `sumo` options of the current run (without the program name):
    /// running `sumo` with these reproduces it exactly (the ego excepted).
    /// Our defaults come first; a `.sumocfg`'s options replace them, except
    /// the files, the time window, the step length and the seed.
    pub fn sumo_args(&self) -> Vec<String> {
        let list = |paths: &[PathBuf]| {
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(",")
        };
        let mut opts: Vec<(String, String)> =
            vec![("net-file".into(), self.net_path.display().to_string())];
        if !self.route_paths.is_empty() {
            opts.push(("route-files".into(), list(&self.route_paths)));
        }
        if !self.additional_paths.is_empty() {
            opts.push(("additional-files".into(), list(&self.additional_paths)));
        }
        let defaults = [
            ("step-length", DT.to_string()),
            ("begin", self.config.start_s.to_string()),
            ("no-step-log", "true".into()),
            ("duration-log.disable", "true".into()),
            ("no-warnings", "true".into()),
            ("collision.action", "warn".into()),
            ("collision.check-junctions", "true".into()),
            // SUMO's default lane change is a 3.2 m sideways jump in one
            // step: ground truth no road has and no forecaster's velocity
            // estimate survives. Over 3 s the car drifts across at about
            // 1 m/s (SUMO's continuous lane change model).
            ("lanechange.duration", LANE_CHANGE_S.to_string()),
            ("seed", generate::sumo_seed(self.seed).to_string()),
            (
                "time-to-teleport",
                self.config.time_to_teleport_s.to_string(),
            ),
        ];
        opts.extend(defaults.map(|(k, v)| (k.to_string(), v)));
        const THE_RUNS: [&str; 7] = [
            "net-file",
            "route-files",
            "additional-files",
            "step-length",
            "begin",
            "end",
            "seed",
        ];
        for (name, value) in &self.config.options {
            if THE_RUNS.contains(&name.as_str()) {
                continue;
            }
            match opts.iter_mut().find(|(n, _)| n == name) {
                Some(o) => o.1 = value.clone(),
                None => opts.push((name.clone(), value.clone())),
            }
        }
        let mut a: Vec<String> = opts
            .into_iter()
            .flat_map(|(n, v)| [format!("--{n}"), v])
            .collect();
        a.extend(self.config.extra_args.iter().cloned());
        a
    }

    /// Advances SUMO one step without reading its state back: what libsumo
    /// costs on its own, which `benches/sumo.rs` sets beside a normal run
    /// to measure our overhead. [`Simulator::agents`] and the events stay
    /// at the last read step, and since departures and arrivals of such
    /// steps are missed, call [`Simulator::reset`] before stepping this run
    /// normally again.
    pub fn advance_unread(&mut self) -> Result<(), SimError> {
        self.reader
            .advance_unread()
            .map_err(|reason| reader_err(self.step + 1, reason))?;
        self.step += 1;
        Ok(())
    }

    fn close(&mut self) {
        if self.running {
            Python::attach(|py| {
                let _ = self.driver.bind(py).call_method0("close");
            });
            self.running = false;
        }
    }

    /// (Re)makes the files of a run for `seed`, loads the map and starts SUMO.
    fn start(&mut self, seed: u64) -> Result<(), SimError> {
        self.close();
        self.seed = seed;
        let dir = self.work.path().to_path_buf();
        let net_path = match &self.config.net {
            SumoNet::File(p) => p.clone(),
            SumoNet::Generate(g) => generate::netgenerate(&self.env, g, seed, &dir)?,
        };
        if net_path != self.net_path || self.index.lane_ids.is_empty() {
            let (map, index) = net::load_map(&net_path).map_err(SimError::Setup)?;
            self.map = Arc::new(map);
            self.index = index;
            self.net_path = net_path;
        }
        let mut routes = self.config.routes.clone();
        for r in &routes {
            if !r.is_file() {
                return Err(SimError::Setup(format!(
                    "SUMO route file {} does not exist",
                    r.display()
                )));
            }
        }
        if let Some(t) = &self.config.random_trips {
            routes.extend(generate::random_trips(
                &self.env,
                t,
                &self.net_path,
                seed,
                &dir,
            )?);
        }
        self.route_paths = routes;
        self.additional_paths = self
            .config
            .additional
            .iter()
            .enumerate()
            .map(|(i, p)| additional::prepare(p, i, &dir))
            .collect::<Result<_, _>>()
            .map_err(SimError::Setup)?;
        let mut args = vec![self.env.tool("sumo").display().to_string()];
        args.extend(self.sumo_args());
        // Marked running first: a start that fails half-way is closed too.
        self.running = true;
        Python::attach(|py| {
            self.driver
                .bind(py)
                .call_method1("start", (args,))
                .map(|_| ())
        })
        .map_err(|e| py_err(None, "libsumo.start", e))?;
        if let Some(v) = self.config.vtypes {
            let args = (
                v.tau,
                v.min_gap,
                v.accel,
                v.decel,
                v.speed_factor,
                v.speed_dev,
                v.lc_cooperative,
            );
            Python::attach(|py| {
                self.driver
                    .bind(py)
                    .call_method1("set_vtypes", args)
                    .map(|_| ())
            })
            .map_err(|e| py_err(None, "setting the vehicle types from [drivers]", e))?;
        }
        self.reader
            .reset(&self.index.lane_ids)
            .map_err(|e| SimError::Setup(format!("SUMO reader: {e}")))?;
        if let Some(ego) = self.config.ego.clone() {
            self.add_ego(&ego)?;
        }
        self.tracker = Tracker::new(&self.index, self.map.signal_heads().len());
        self.step = 0;
        self.advance(0)
    }

    fn add_ego(&mut self, ego: &trafficloop_core::traffic::EgoSpec) -> Result<(), SimError> {
        let mut edges: Vec<String> = Vec::new();
        for l in &ego.route {
            let Some(e) = self.index.lane_edges.get(l.index()) else {
                return Err(SimError::Setup(format!(
                    "ego route lane {l} is not a lane of {}",
                    self.net_path.display()
                )));
            };
            if !self.map.lane(*l).is_intersection && edges.last() != Some(e) {
                edges.push(e.clone());
            }
        }
        let first = ego
            .route
            .first()
            .ok_or_else(|| SimError::Setup("the ego route is empty".into()))?;
        let lane_index = self.index.lane_index[first.index()];
        Python::attach(|py| {
            self.driver
                .bind(py)
                .call_method1(
                    "add_ego",
                    (
                        EGO_ID,
                        edges,
                        self.config.start_s + ego.start_time,
                        ego.start_s,
                        lane_index,
                        ego.desired_speed,
                    ),
                )
                .map(|_| ())
        })
        .map_err(|e| py_err(None, "adding the ego", e))
    }

    /// One SUMO step, read back into states and events as our step `step`.
    fn advance(&mut self, step: u64) -> Result<(), SimError> {
        let rows = self
            .reader
            .step()
            .map_err(|reason| reader_err(step, reason))?;
        let out = self.tracker.update(step, DT, rows, &self.map, EGO_ID);
        self.states = out.states;
        self.events = out.events;
        self.step = step;
        Ok(())
    }
}

impl Drop for SumoSim {
    fn drop(&mut self) {
        self.close();
    }
}

impl Simulator for SumoSim {
    fn backend(&self) -> &'static str {
        "sumo"
    }

    fn reset(&mut self, seed: u64) -> Result<(), SimError> {
        self.start(seed)
    }

    fn step(&mut self) -> Result<(), SimError> {
        self.advance(self.step + 1)
    }

    fn step_index(&self) -> u64 {
        self.step
    }

    fn dt(&self) -> f64 {
        DT
    }

    fn agents(&self) -> &[AgentState] {
        &self.states
    }

    fn map(&self) -> &Arc<Map> {
        &self.map
    }

    /// Speed `v + a dt` through `setSpeed` (SUMO clips it to the vehicle's
    /// acceleration limits; its safe-speed checks are off for the ego, so
    /// the planner is responsible for gaps), and `changeLane` to a lane of
    /// the ego's current edge. Before the ego departs this does nothing.
    fn set_ego_command(&mut self, command: EgoCommand) -> Result<(), SimError> {
        if self.config.ego.is_none() {
            return Err(SimError::NoEgo);
        }
        if !command.acceleration.is_finite() {
            return Err(SimError::Step {
                step: self.step,
                reason: "ego acceleration is not finite".into(),
            });
        }
        let Some(ego) = self.states.iter().find(|s| s.is_ego) else {
            return Ok(());
        };
        let speed = (ego.speed() + command.acceleration * DT).max(0.0);
        let mut lane_index: i64 = -1;
        if let (Some(t), Some(cur)) = (command.target_lane, ego.lane)
            && t != cur
        {
            let edge = &self.index.lane_edges[cur.index()];
            if self.index.lane_edges.get(t.index()) != Some(edge) {
                return Err(SimError::Step {
                    step: self.step,
                    reason: format!(
                        "ego target_lane {t} is not on the ego's current SUMO edge `{edge}`"
                    ),
                });
            }
            lane_index = self.index.lane_index[t.index()] as i64;
        }
        Python::attach(|py| {
            self.driver
                .bind(py)
                .call_method1("command_ego", (EGO_ID, speed, lane_index, 3.0))
                .map(|_| ())
        })
        .map_err(|e| py_err(Some(self.step), "ego command", e))
    }

    fn ego(&self) -> Option<AgentId> {
        self.states.iter().find(|s| s.is_ego).map(|s| s.id)
    }

    fn events(&self) -> &[SimEvent] {
        &self.events
    }

    fn signal_states(&self) -> Vec<(SignalId, SignalState)> {
        self.tracker
            .signal_states()
            .into_iter()
            .enumerate()
            .map(|(i, s)| (SignalId(i as u32), s))
            .collect()
    }
}
