//! Predictors by name: the one place the CLI and the runner turn
//! `--predictor NAME` into a [`Forecaster`].
//!
//! Every predictor is one row of [`PREDICTORS`]; adding a predictor means
//! adding a row there (and nothing else).

use crate::baselines::{ConstantVelocity, CvSamples, LaneFollow, Oracle, Stationary};
use crate::kalman::KalmanConfig;
use std::path::PathBuf;
use std::sync::LazyLock;
use std::time::Duration;
use trafficloop_core::Forecaster;

/// Options every predictor is built from; each uses what applies to it.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictorOptions {
    /// Trained weights, for learned predictors (`dfrnn`).
    pub checkpoint: Option<PathBuf>,
    /// Most modes a multi-modal predictor produces (the forecast request may
    /// ask for fewer). Default 6, the Argoverse K.
    pub modes: usize,
    /// Smoother applied to observed histories.
    pub kalman: KalmanConfig,
    /// Interpreter for `python:` predictors (`--python`; else
    /// `$TRAFFICLOOP_PYTHON`, the active venv's, `python3`).
    pub python: Option<PathBuf>,
    /// Time limit for a `python:` predictor's start and for each answer.
    pub python_timeout: Duration,
}

impl Default for PredictorOptions {
    fn default() -> Self {
        Self {
            checkpoint: None,
            modes: 6,
            kalman: KalmanConfig::default(),
            python: None,
            python_timeout: crate::python::DEFAULT_TIMEOUT,
        }
    }
}

/// `--predictor` named a predictor that does not exist.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown predictor `{name}`; known predictors: {}, or python:FILE.py:Class / python:package.module:Class for your own",
    names().join(", ")
)]
pub struct UnknownPredictor {
    /// The name asked for.
    pub name: String,
}

/// Why [`by_name`] gave no predictor.
#[derive(Debug, thiserror::Error)]
pub enum RegistryError {
    /// No predictor has that name.
    #[error(transparent)]
    Unknown(#[from] UnknownPredictor),
    /// The predictor exists but could not be built (bad options, unreadable checkpoint).
    #[error("predictor `{name}`: {reason}")]
    Build {
        /// Predictor name.
        name: String,
        /// What went wrong and how to fix it.
        reason: String,
    },
}

/// Builds a predictor from options.
pub type Builder = fn(&PredictorOptions) -> Result<Box<dyn Forecaster>, RegistryError>;

/// One registered predictor.
#[derive(Debug, Clone, Copy)]
pub struct Entry {
    /// Name used on the command line and in reports.
    pub name: &'static str,
    /// One line for `--help` and the README.
    pub summary: &'static str,
    /// Constructor.
    pub build: Builder,
}

/// Every predictor, in the order `names()` lists them.
pub const PREDICTORS: &[Entry] = &[
    Entry {
        name: "cv",
        summary: "constant velocity: the last Kalman-smoothed velocity, one mode",
        build: |o| Ok(Box::new(ConstantVelocity::new(o.kalman))),
    },
    Entry {
        name: "cv-samples",
        summary: "constant velocity with K deterministic heading/speed samples",
        build: |o| Ok(Box::new(CvSamples::new(o.kalman, modes(o, "cv-samples")?))),
    },
    Entry {
        name: "lane-follow",
        summary: "constant speed along every reachable lane branch, one mode per branch",
        build: |o| {
            Ok(Box::new(LaneFollow::new(
                o.kalman,
                modes(o, "lane-follow")?,
            )))
        },
    },
    Entry {
        name: "oracle",
        summary: "the ground-truth future (upper bound; reads the scene's future)",
        build: |_| Ok(Box::new(Oracle)),
    },
    Entry {
        name: "stationary",
        summary: "every agent stands still (a deliberately bad predictor for closed-loop tests)",
        build: |_| Ok(Box::new(Stationary)),
    },
    Entry {
        name: "dfrnn",
        summary: "DF-RNN (Mello Rella et al., IROS 2021), the trained network loaded from --checkpoint",
        build: |o| {
            let path = o.checkpoint.as_ref().ok_or_else(|| RegistryError::Build {
                name: "dfrnn".into(),
                reason: "needs --checkpoint PATH (a .dfrnn file written by `trafficloop train`)"
                    .into(),
            })?;
            let model =
                crate::dfrnn::DfRnn::from_checkpoint(path).map_err(|e| RegistryError::Build {
                    name: "dfrnn".into(),
                    reason: e.to_string(),
                })?;
            Ok(Box::new(model))
        },
    },
];

fn modes(o: &PredictorOptions, name: &'static str) -> Result<usize, RegistryError> {
    if o.modes == 0 {
        return Err(RegistryError::Build {
            name: name.into(),
            reason: "modes is 0; ask for at least 1 mode (default 6)".into(),
        });
    }
    Ok(o.modes)
}

static NAMES: LazyLock<Vec<&'static str>> =
    LazyLock::new(|| PREDICTORS.iter().map(|e| e.name).collect());

/// Names of every registered predictor.
pub fn names() -> &'static [&'static str] {
    &NAMES
}

/// The predictor called `name`, built from `opts`: a registered name, or
/// `python:...` for a Python predictor ([`crate::python`]), whose process is
/// started (or joined) now.
pub fn by_name(name: &str, opts: &PredictorOptions) -> Result<Box<dyn Forecaster>, RegistryError> {
    if crate::python::spec::PythonSpec::is_python(name) {
        let p = crate::python::PythonPredictor::start(
            name,
            opts.python.as_deref(),
            opts.python_timeout,
            opts.kalman,
        )
        .map_err(|reason| RegistryError::Build {
            name: name.to_string(),
            reason,
        })?;
        return Ok(Box::new(p));
    }
    let entry = PREDICTORS
        .iter()
        .find(|e| e.name == name)
        .ok_or_else(|| UnknownPredictor {
            name: name.to_string(),
        })?;
    (entry.build)(opts)
}
