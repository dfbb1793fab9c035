//! Finding the project's Python environment (`.venv` with eclipse-sumo and
//! libsumo, made by `scripts/bootstrap`) and starting the embedded CPython
//! on it. Everything that can be missing is reported by one error that says
//! what is missing and that `scripts/bootstrap` fixes it.

use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use trafficloop_core::simulator::SimError;

/// Environment variable naming the venv explicitly.
pub const VENV_VAR: &str = "TRAFFICLOOP_VENV";

/// The SUMO installation the backend uses.
#[derive(Debug, Clone, PartialEq)]
pub struct SumoEnv {
    /// The venv root.
    pub venv: PathBuf,
    /// Its `site-packages` (holds `libsumo`, `sumo`, `traci`).
    pub site_packages: PathBuf,
    /// `SUMO_HOME` (the `sumo` package's data folder).
    pub sumo_home: PathBuf,
    /// Folder of the `sumo`, `netgenerate`, `python` executables.
    pub bin: PathBuf,
}

impl SumoEnv {
    /// An executable of the venv (`sumo`, `netgenerate`, `python`).
    pub fn tool(&self, name: &str) -> PathBuf {
        self.bin.join(name)
    }

    /// `randomTrips.py` of this SUMO.
    pub fn random_trips_script(&self) -> PathBuf {
        self.sumo_home.join("tools").join("randomTrips.py")
    }
}

/// The one error for a missing or broken SUMO environment.
pub fn missing(what: impl std::fmt::Display) -> SimError {
    SimError::Setup(format!(
        "SUMO backend: {what}. Run `scripts/bootstrap` in the repository root: it creates .venv with \
         eclipse-sumo and libsumo 1.28.0 (or point {VENV_VAR} at such a venv)"
    ))
}

/// Finds the venv: `$TRAFFICLOOP_VENV`, else `.venv` in the current folder
/// or one above it, else `.venv` above this crate's source folder.
pub fn find_venv() -> Result<PathBuf, SimError> {
    let starts: Vec<PathBuf> = [
        std::env::current_dir().ok(),
        Some(PathBuf::from(env!("CARGO_MANIFEST_DIR"))),
    ]
    .into_iter()
    .flatten()
    .collect();
    find_venv_in(std::env::var_os(VENV_VAR).map(PathBuf::from), &starts)
}

/// [`find_venv`] with its inputs given: an explicit venv (the variable's
/// value), else `.venv` in or above any of `starts`.
pub fn find_venv_in(explicit: Option<PathBuf>, starts: &[PathBuf]) -> Result<PathBuf, SimError> {
    if let Some(p) = explicit {
        return if p.join("pyvenv.cfg").is_file() {
            Ok(p)
        } else {
            Err(missing(format!(
                "{VENV_VAR}={} is not a Python venv (no pyvenv.cfg)",
                p.display()
            )))
        };
    }
    for start in starts {
        for dir in start.ancestors() {
            let v = dir.join(".venv");
            if v.join("pyvenv.cfg").is_file() {
                return Ok(v);
            }
        }
    }
    Err(missing(
        "no .venv found in the current folder, above it, or above the trafficloop sources",
    ))
}

fn site_packages(venv: &Path) -> Result<PathBuf, SimError> {
    let lib = venv.join("lib");
    let entries = std::fs::read_dir(&lib)
        .map_err(|e| missing(format!("cannot read {}: {e}", lib.display())))?;
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("site-packages"))
        .filter(|p| p.is_dir())
        .collect();
    found.sort();
    let sp = found
        .pop()
        .ok_or_else(|| missing(format!("{} has no python3.*/site-packages", lib.display())))?;
    for pkg in ["libsumo", "sumo", "traci"] {
        if !sp.join(pkg).is_dir() {
            return Err(missing(format!(
                "Python package `{pkg}` is not installed in {}",
                sp.display()
            )));
        }
    }
    Ok(sp)
}

/// Locates the venv, starts the embedded interpreter (once per process),
/// puts the venv's site-packages on `sys.path`, sets `SUMO_HOME` from the
/// `sumo` package and checks that `libsumo` imports.
pub fn prepare() -> Result<SumoEnv, SimError> {
    prepare_venv(find_venv()?)
}

/// [`prepare`] for a given venv folder.
pub fn prepare_venv(venv: PathBuf) -> Result<SumoEnv, SimError> {
    let site = site_packages(&venv)?;
    let bin = venv.join("bin");
    for tool in ["sumo", "netgenerate", "python"] {
        if !bin.join(tool).is_file() {
            return Err(missing(format!(
                "`{tool}` is missing from {}",
                bin.display()
            )));
        }
    }
    Python::initialize();
    let sumo_home = Python::attach(|py| -> PyResult<Result<PathBuf, SimError>> {
        let sys = py.import("sys")?;
        let vi = sys.getattr("version_info")?;
        let (major, minor): (u32, u32) = (vi.getattr("major")?.extract()?, vi.getattr("minor")?.extract()?);
        let want = format!("python{major}.{minor}");
        if site.parent().and_then(|p| p.file_name()).is_some_and(|n| n != want.as_str()) {
            return Ok(Err(missing(format!(
                "{} was made for another Python than the embedded {want} (rebuild it with that Python)",
                site.display()
            ))));
        }
        py.import("site")?.call_method1("addsitedir", (site.to_string_lossy().as_ref(),))?;
        let home: String = match py.import("sumo") {
            Ok(m) => m.getattr("SUMO_HOME")?.extract()?,
            Err(e) => return Ok(Err(missing(format!("`import sumo` failed: {e}")))),
        };
        py.import("os")?.getattr("environ")?.set_item("SUMO_HOME", &home)?;
        if let Err(e) = py.import("libsumo") {
            return Ok(Err(missing(format!("`import libsumo` failed: {e}"))));
        }
        Ok(Ok(PathBuf::from(home)))
    })
    .map_err(|e| missing(format!("the embedded Python failed: {e}")))??;
    Ok(SumoEnv {
        venv,
        site_packages: site,
        sumo_home,
        bin,
    })
}
