//! The per-step state read through libsumo's C++ API ([`SOURCE`],
//! `bulk.cpp`): one C call advances SUMO and returns every vehicle and
//! walking person, departures, arrivals, teleports, signal states and
//! collisions as plain arrays, which become our [`StepRows`].
//!
//! Why C++: libsumo's Python wrappers build Python objects for every
//! variable of every vehicle, ~0.8 us per variable and vehicle-step against
//! SUMO's own ~4 us per vehicle-step; reading four variables that way more
//! than doubled the run time. The reader links against the `_libsumo.so`
//! the embedded Python imported, so it drives that very simulation (Python
//! still starts it, adds and commands the ego and closes it).
//!
//! It is compiled on first use with the system C++ compiler (`$CXX`, else
//! `c++`) against the headers of the venv's eclipse-sumo and cached in the
//! venv as `trafficloop/sumo-bulk-<hash>.so`, the hash covering the source,
//! the interface version and the libsumo path, so a changed source or
//! another venv never loads a stale reader.

use super::env::{SumoEnv, missing};
use super::state::StepRows;
use std::ffi::{CStr, CString, c_char, c_int};
use std::path::{Path, PathBuf};
use std::process::Command;
use trafficloop_core::simulator::SimError;

/// The C++ source of the reader.
pub const SOURCE: &str = include_str!("bulk.cpp");

/// Layout version of the C interface (`tl_bulk_abi` in the source).
const ABI: u32 = 2;

#[repr(C)]
struct Row {
    handle: u32,
    x: f64,
    y: f64,
    angle: f64,
    speed: f64,
    lane: i64,
}

#[repr(C)]
struct NewAgent {
    handle: u32,
    length: f64,
    width: f64,
    id: *const c_char,
    vclass: *const c_char,
}

#[repr(C)]
struct Signal {
    id: *const c_char,
    state: *const c_char,
}

#[repr(C)]
struct Collision {
    collider_is_person: u8,
    collider: u32,
    victim_is_person: u8,
    victim: u32,
}

/// `TlStep` of the source: (pointer, length) pairs, valid until the next call.
#[repr(C)]
struct RawStep {
    vehicles: *const Row,
    n_vehicles: usize,
    persons: *const Row,
    n_persons: usize,
    new_vehicles: *const NewAgent,
    n_new_vehicles: usize,
    new_persons: *const NewAgent,
    n_new_persons: usize,
    arrived_vehicles: *const u32,
    n_arrived_vehicles: usize,
    arrived_persons: *const u32,
    n_arrived_persons: usize,
    teleport_start: *const u32,
    n_teleport_start: usize,
    teleport_end: *const u32,
    n_teleport_end: usize,
    signals: *const Signal,
    n_signals: usize,
    collisions: *const Collision,
    n_collisions: usize,
}

type StepFn = unsafe extern "C" fn(*mut RawStep) -> c_int;
type AdvanceFn = unsafe extern "C" fn() -> c_int;
type ResetFn = unsafe extern "C" fn(*const *const c_char, usize) -> c_int;
type ErrorFn = unsafe extern "C" fn() -> *const c_char;
type AbiFn = unsafe extern "C" fn() -> u32;

/// The loaded reader. libsumo holds one simulation per process, and so
/// does the reader: it reads whatever simulation Python last started.
pub struct BulkReader {
    step: StepFn,
    advance: AdvanceFn,
    reset: ResetFn,
    error: ErrorFn,
    /// Keeps the functions above loaded.
    _lib: libloading::Library,
}

/// Where the reader for this source and venv is cached.
pub fn library_path(env: &SumoEnv) -> PathBuf {
    let mut h = crc32fast::Hasher::new();
    h.update(SOURCE.as_bytes());
    h.update(&ABI.to_le_bytes());
    h.update(env.site_packages.to_string_lossy().as_bytes());
    env.venv
        .join("trafficloop")
        .join(format!("sumo-bulk-{:08x}.so", h.finalize()))
}

/// The C++ compiler the reader is built with: `$CXX`, else `c++`.
pub fn compiler() -> String {
    std::env::var("CXX").unwrap_or_else(|_| "c++".into())
}

/// Compiles the reader with `cxx` into `out` (through a temporary file in
/// the same folder, renamed into place, so processes compiling at once are
/// safe).
pub fn compile(env: &SumoEnv, cxx: &str, out: &Path) -> Result<(), SimError> {
    let dir = out.parent().expect("library path has a folder");
    std::fs::create_dir_all(dir)
        .map_err(|e| missing(format!("cannot create {}: {e}", dir.display())))?;
    let src = tempfile::Builder::new()
        .suffix(".cpp")
        .tempfile_in(dir)
        .and_then(|mut f| {
            std::io::Write::write_all(&mut f, SOURCE.as_bytes())?;
            Ok(f)
        })
        .map_err(|e| {
            missing(format!(
                "cannot write the C++ reader into {}: {e}",
                dir.display()
            ))
        })?;
    let tmp = tempfile::Builder::new()
        .suffix(".so")
        .tempfile_in(dir)
        .map_err(|e| missing(format!("cannot create a file in {}: {e}", dir.display())))?;
    let libsumo_dir = env.site_packages.join("libsumo");
    let output = Command::new(cxx)
        .args(["-O2", "-std=c++17", "-fPIC", "-shared", "-I"])
        .arg(env.sumo_home.join("include"))
        .arg(src.path())
        .arg("-o")
        .arg(tmp.path())
        .arg(format!("-L{}", libsumo_dir.display()))
        .arg("-l:_libsumo.so")
        .arg(format!("-Wl,-rpath,{}", libsumo_dir.display()))
        .output()
        .map_err(|e| {
            SimError::Setup(format!(
                "SUMO backend: the C++ compiler `{cxx}` could not be run ({e}). The backend compiles a small \
                 reader against libsumo's C++ API on first use: install a C++ compiler (`apt install g++`) \
                 or point CXX at one"
            ))
        })?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let tail: Vec<&str> = stderr.lines().rev().take(12).collect();
        let tail: Vec<&str> = tail.into_iter().rev().collect();
        return Err(missing(format!(
            "compiling the libsumo C++ reader with `{cxx}` against {} failed ({}):\n{}",
            env.sumo_home.join("include").display(),
            output.status,
            tail.join("\n")
        )));
    }
    tmp.persist(out).map_err(|e| {
        missing(format!(
            "cannot move the compiled reader to {}: {e}",
            out.display()
        ))
    })?;
    Ok(())
}

impl BulkReader {
    /// Loads the reader for `env`, compiling it first if it is not cached.
    pub fn load(env: &SumoEnv) -> Result<Self, SimError> {
        let path = library_path(env);
        if !path.is_file() {
            compile(env, &compiler(), &path)?;
        }
        Self::load_from(&path)
    }

    /// Loads a compiled reader.
    pub fn load_from(path: &Path) -> Result<Self, SimError> {
        let bad = |e: libloading::Error| {
            missing(format!(
                "cannot load the libsumo C++ reader {} ({e}); delete it to have it rebuilt",
                path.display()
            ))
        };
        // SAFETY: the library is our own `bulk.cpp`, whose exported
        // functions have exactly these signatures (checked by `tl_bulk_abi`);
        // its initialisers only build empty containers.
        unsafe {
            let lib = libloading::Library::new(path).map_err(bad)?;
            let abi: AbiFn = *lib.get::<AbiFn>(b"tl_bulk_abi\0").map_err(bad)?;
            if abi() != ABI {
                return Err(missing(format!(
                    "{} has interface version {} but this build expects {ABI}; delete it to have it rebuilt",
                    path.display(),
                    abi()
                )));
            }
            Ok(Self {
                step: *lib.get::<StepFn>(b"tl_bulk_step\0").map_err(bad)?,
                advance: *lib.get::<AdvanceFn>(b"tl_bulk_advance\0").map_err(bad)?,
                reset: *lib.get::<ResetFn>(b"tl_bulk_reset\0").map_err(bad)?,
                error: *lib.get::<ErrorFn>(b"tl_bulk_error\0").map_err(bad)?,
                _lib: lib,
            })
        }
    }

    fn last_error(&self) -> String {
        // SAFETY: `tl_bulk_error` returns a NUL-terminated string owned by
        // the reader, valid until its next call.
        unsafe { cstr((self.error)()) }
    }

    /// Starts bookkeeping for the simulation Python has just started, with
    /// our lane order (SUMO lane id -> index into `lane_ids`).
    pub fn reset(&self, lane_ids: &[String]) -> Result<(), String> {
        let owned: Vec<CString> = lane_ids
            .iter()
            .map(|s| {
                CString::new(s.as_str()).map_err(|_| format!("lane id `{s}` contains a NUL byte"))
            })
            .collect::<Result<_, _>>()?;
        let ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: `ptrs` holds `ptrs.len()` valid C strings for the call.
        match unsafe { (self.reset)(ptrs.as_ptr(), ptrs.len()) } {
            0 => Ok(()),
            _ => Err(self.last_error()),
        }
    }

    /// Advances SUMO by one step without reading anything back (libsumo's
    /// own cost, for the overhead benchmark). What happens in such steps is
    /// missed, so the run must be reset before it is read again.
    pub fn advance_unread(&self) -> Result<(), String> {
        // SAFETY: `tl_bulk_advance` takes no arguments.
        match unsafe { (self.advance)() } {
            0 => Ok(()),
            _ => Err(self.last_error()),
        }
    }

    /// Advances SUMO by one step and reads it back.
    pub fn step(&self) -> Result<StepRows, String> {
        let mut raw = std::mem::MaybeUninit::<RawStep>::uninit();
        // SAFETY: on success `tl_bulk_step` fills every field of `raw`.
        if unsafe { (self.step)(raw.as_mut_ptr()) } != 0 {
            return Err(self.last_error());
        }
        // SAFETY: filled above; its arrays stay valid until the next call
        // into the reader, and everything is copied out before that.
        let raw = unsafe { raw.assume_init() };
        unsafe {
            let rows = |p: *const Row, n: usize| -> Vec<(u32, f64, f64, f64, f64, i64)> {
                slice(p, n)
                    .iter()
                    .map(|r| (r.handle, r.x, r.y, r.angle, r.speed, r.lane))
                    .collect()
            };
            Ok(StepRows {
                new_vehicles: slice(raw.new_vehicles, raw.n_new_vehicles)
                    .iter()
                    .map(|a| (a.handle, cstr(a.id), a.length, a.width, cstr(a.vclass)))
                    .collect(),
                vehicles: rows(raw.vehicles, raw.n_vehicles),
                new_persons: slice(raw.new_persons, raw.n_new_persons)
                    .iter()
                    .map(|a| (a.handle, cstr(a.id), a.length, a.width))
                    .collect(),
                persons: rows(raw.persons, raw.n_persons),
                arrived_vehicles: slice(raw.arrived_vehicles, raw.n_arrived_vehicles).to_vec(),
                arrived_persons: slice(raw.arrived_persons, raw.n_arrived_persons).to_vec(),
                teleport_start: slice(raw.teleport_start, raw.n_teleport_start).to_vec(),
                teleport_end: slice(raw.teleport_end, raw.n_teleport_end).to_vec(),
                signals: slice(raw.signals, raw.n_signals)
                    .iter()
                    .map(|s| (cstr(s.id), cstr(s.state)))
                    .collect(),
                collisions: slice(raw.collisions, raw.n_collisions)
                    .iter()
                    .map(|c| {
                        (
                            c.collider_is_person != 0,
                            c.collider,
                            c.victim_is_person != 0,
                            c.victim,
                        )
                    })
                    .collect(),
            })
        }
    }
}

/// A C array as a slice (empty for a null pointer or length 0).
///
/// # Safety
/// `p` points to `n` valid values that outlive the returned slice.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if p.is_null() || n == 0 {
        &[]
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

/// A C string as an owned `String` (lossy; empty for null).
///
/// # Safety
/// `p` is null or a valid NUL-terminated string.
unsafe fn cstr(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: guaranteed by the caller.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}
