//! Predictors written in Python: `-p python:FILE.py:Class` or
//! `-p python:package.module:Class?key=value`.
//!
//! The user's own interpreter runs `python -m trafficloop.serve` (the
//! package in this repository's `python/` folder) as a child process, and
//! the two talk over its stdin/stdout with Arrow IPC streams. A subprocess
//! rather than embedded CPython keeps the user's Python version, their
//! CUDA torch and any crash of their model out of our process. One process
//! serves every worker thread of a run, so a model is loaded once.
//!
//! - [`spec`]: the predictor name and its constructor options.
//! - [`wire`]: message framing; [`columns`]: table building blocks.
//! - [`frame`]: the scene frame requests are expressed in.
//! - [`request`] / [`reply`]: the `predict` message and its checked answer.
//! - [`process`]: the child process, its time limit and its stderr.
//!
//! `python/README.md` documents the protocol, table by table.

pub mod columns;
pub mod frame;
pub mod process;
pub mod reply;
pub mod request;
pub mod spec;
pub mod wire;

use crate::kalman::KalmanConfig;
use frame::Frame;
use process::{CallError, Session};
use request::{FramedRequest, encode_predict};
use spec::PythonSpec;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, LazyLock, Mutex};
use std::time::Duration;
use trafficloop_core::{Forecast, ForecastError, ForecastRequest, Forecaster};

/// Version of the request/reply schema; the Python package states the one
/// it speaks in its `ready` answer, and a mismatch is refused.
pub const PROTOCOL_VERSION: u32 = 1;

/// Default time limit for the predictor's constructor and for each answer.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(120);

/// The interpreter to run: `--python`, else `$TRAFFICLOOP_PYTHON`, else the
/// active virtual environment's, else `python3` on the PATH.
pub fn interpreter(explicit: Option<&Path>) -> PathBuf {
    if let Some(p) = explicit {
        return p.to_path_buf();
    }
    if let Some(p) = std::env::var_os("TRAFFICLOOP_PYTHON").filter(|p| !p.is_empty()) {
        return PathBuf::from(p);
    }
    if let Some(venv) = std::env::var_os("VIRTUAL_ENV").filter(|p| !p.is_empty()) {
        let p = Path::new(&venv).join("bin").join("python");
        if p.is_file() {
            return p;
        }
    }
    PathBuf::from("python3")
}

/// A predictor process shared by every [`PythonPredictor`] with the same
/// interpreter and name; restarted on the next call after it died.
pub struct Server {
    python: PathBuf,
    spec: PythonSpec,
    timeout: Duration,
    session: Mutex<Option<Session>>,
}

type ServerKey = (PathBuf, String);

static SERVERS: LazyLock<Mutex<HashMap<ServerKey, Arc<Server>>>> =
    LazyLock::new(|| Mutex::new(HashMap::new()));

impl Server {
    /// The shared server for `spec` run by `python`, started (so a missing
    /// package or a constructor that raises is reported now).
    pub fn shared(python: &Path, spec: PythonSpec, timeout: Duration) -> Result<Arc<Self>, String> {
        let key = (python.to_path_buf(), spec.name.clone());
        let server = {
            let mut all = SERVERS
                .lock()
                .map_err(|_| "server table poisoned".to_string())?;
            all.entry(key)
                .or_insert_with(|| {
                    Arc::new(Self {
                        python: python.to_path_buf(),
                        spec,
                        timeout,
                        session: Mutex::new(None),
                    })
                })
                .clone()
        };
        server.with_session(|_| Ok(())).map_err(|e| match e {
            ForecastError::Failed(m) | ForecastError::BadInput(m) => m,
        })?;
        Ok(server)
    }

    fn with_session<T>(
        &self,
        f: impl FnOnce(&mut Session) -> Result<T, ForecastError>,
    ) -> Result<T, ForecastError> {
        let mut guard = self
            .session
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        if guard.is_none() {
            let s = Session::start(&self.python, &self.spec, self.timeout).map_err(|e| {
                ForecastError::Failed(format!(
                    "starting `{} -m trafficloop.serve` for {}: {}",
                    self.python.display(),
                    self.spec.name,
                    call_text(e)
                ))
            })?;
            *guard = Some(s);
        }
        let session = guard.as_mut().expect("just started");
        let out = f(session);
        if let Err(ForecastError::Failed(m)) = &out
            && m.starts_with(DEAD)
        {
            // The process is gone or was stopped: the next call starts a new one.
            *guard = None;
        }
        out
    }

    /// Forecasts several requests in one message (they must share horizon and modes).
    pub fn predict(
        &self,
        requests: &[&ForecastRequest<'_>],
        kalman: &KalmanConfig,
    ) -> Result<Vec<Vec<Forecast>>, ForecastError> {
        self.with_session(|s| {
            let framed: Vec<(&ForecastRequest<'_>, Frame)> = requests
                .iter()
                .map(|r| (*r, Frame::of_scene(r.scene, s.frame)))
                .collect();
            let scenes: Vec<FramedRequest<'_>> = framed
                .iter()
                .map(|(r, f)| FramedRequest {
                    request: r,
                    frame: *f,
                })
                .collect();
            let msg = encode_predict(&scenes, &mut s.maps, kalman);
            let reply = s.call(&msg).map_err(|e| match e {
                CallError::Raised(tb) => ForecastError::Failed(format!(
                    "{}: predict raised an exception:\n{tb}",
                    s.name()
                )),
                CallError::Dead(m) => ForecastError::Failed(format!("{DEAD}{}: {m}", s.name())),
            })?;
            let mut out = reply::decode_prediction(&reply, &framed)
                .map_err(|e| ForecastError::Failed(format!("{}: bad prediction: {e}", s.name())))?;
            for (forecasts, r) in out.iter_mut().zip(requests) {
                s.refinements.apply(r.scene, kalman, forecasts)?;
            }
            Ok(out)
        })
    }
}

/// Marks errors after which the process is gone.
const DEAD: &str = "predictor process stopped: ";

fn call_text(e: CallError) -> String {
    match e {
        CallError::Raised(tb) => format!("the constructor raised an exception:\n{tb}"),
        CallError::Dead(m) => m,
    }
}

/// A Python predictor in the loop: a handle on its shared [`Server`].
pub struct PythonPredictor {
    server: Arc<Server>,
    kalman: KalmanConfig,
}

impl PythonPredictor {
    /// Parses `name` (`python:...`), starts (or joins) its server.
    pub fn start(
        name: &str,
        python: Option<&Path>,
        timeout: Duration,
        kalman: KalmanConfig,
    ) -> Result<Self, String> {
        let spec = PythonSpec::parse(name)?;
        let python = interpreter(python);
        let server = Server::shared(&python, spec, timeout)?;
        Ok(Self { server, kalman })
    }
}

impl Forecaster for PythonPredictor {
    fn name(&self) -> &str {
        &self.server.spec.name
    }

    fn forecast(&mut self, request: &ForecastRequest<'_>) -> Result<Vec<Forecast>, ForecastError> {
        let mut out = self.forecast_batch(&[*request])?;
        Ok(out.pop().unwrap_or_default())
    }

    fn forecast_batch(
        &mut self,
        requests: &[ForecastRequest<'_>],
    ) -> Result<Vec<Vec<Forecast>>, ForecastError> {
        let mut out = Vec::with_capacity(requests.len());
        // One message per run of requests with the same horizon and modes.
        let mut start = 0;
        while start < requests.len() {
            let (h, k) = (requests[start].horizon, requests[start].modes);
            let end = requests[start..]
                .iter()
                .position(|r| (r.horizon, r.modes) != (h, k))
                .map_or(requests.len(), |i| start + i);
            let group: Vec<&ForecastRequest<'_>> = requests[start..end].iter().collect();
            out.extend(self.server.predict(&group, &self.kalman)?);
            start = end;
        }
        Ok(out)
    }
}
