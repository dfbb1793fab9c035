//! Shared by the av2 cross-check test and the benchmark: random forecasts
//! (with ties and degenerate cases), the binary exchange files read by
//! `tests/reference/av2_metrics.py`, and the reference Python interpreter.
#![allow(dead_code)]

use rand::Rng;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use trafficloop_core::{AgentId, Forecast, P2};

/// One forecast with its ground truth.
pub struct Case {
    pub forecast: Forecast,
    pub gt: Vec<P2>,
    pub valid: Vec<bool>,
}

fn walk(rng: &mut impl Rng, start: P2, t: usize, speed: f64) -> Vec<P2> {
    let mut p = start;
    let mut heading: f64 = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    (0..t)
        .map(|_| {
            heading += rng.random_range(-0.1..0.1);
            p += trafficloop_core::V2::new(heading.cos(), heading.sin()) * speed * 0.1;
            p
        })
        .collect()
}

/// A random forecast; `flavour` picks a degenerate case (ties, equal modes,
/// stationary, exact hits, FDE exactly 2 m, partial futures, zero probabilities).
pub fn random_case(rng: &mut impl Rng, flavour: usize, id: u32) -> Case {
    let t = match flavour {
        9 => 30,
        _ => rng.random_range(1..=60),
    };
    let n = match flavour {
        9 => 6,
        _ => rng.random_range(1..=8),
    };
    let start = P2::new(
        rng.random_range(-100.0..100.0),
        rng.random_range(-100.0..100.0),
    );
    let speed = rng.random_range(0.0..20.0);
    let gt = walk(rng, start, t, speed);
    let mut modes: Vec<Vec<P2>> = (0..n)
        .map(|_| {
            let v = rng.random_range(0.0..20.0);
            walk(rng, start, t, v)
        })
        .collect();
    let mut probs: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..1.0)).collect();
    let mut valid = vec![true; t];
    match flavour {
        1 if n >= 2 => {
            // FDE tie: a copy of one mode elsewhere, with its own probability.
            let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
            modes[b] = modes[a].clone();
            if rng.random_bool(0.5) {
                probs[b] = probs[a];
            }
        }
        2 => probs.iter_mut().for_each(|p| *p = 1.0 / n as f64),
        3 => {
            let m = modes[0].clone();
            modes.iter_mut().for_each(|x| *x = m.clone());
        }
        4 => {
            modes
                .iter_mut()
                .for_each(|m| m.iter_mut().for_each(|p| *p = start));
            let g = if rng.random_bool(0.5) { start } else { gt[0] };
            return Case {
                forecast: Forecast {
                    agent: AgentId(id),
                    modes,
                    probabilities: probs,
                    std_devs: None,
                },
                gt: vec![g; t],
                valid,
            };
        }
        5 => {
            let i = rng.random_range(0..n);
            modes[i] = gt.clone();
        }
        6 => {
            // Integer coordinates so the final error is exactly 2.0 (or just over).
            let gt: Vec<P2> = (0..t).map(|s| P2::new(s as f64, 3.0)).collect();
            let modes: Vec<Vec<P2>> = (0..n)
                .map(|k| {
                    gt.iter()
                        .map(|p| P2::new(p.x + 2.0 + k as f64 * 0.5, p.y))
                        .collect()
                })
                .collect();
            return Case {
                forecast: Forecast {
                    agent: AgentId(id),
                    modes,
                    probabilities: probs,
                    std_devs: None,
                },
                gt,
                valid,
            };
        }
        7 => {
            valid.iter_mut().for_each(|v| *v = rng.random_bool(0.6));
            let keep = rng.random_range(0..t);
            valid[keep] = true;
        }
        8 => {
            for p in probs.iter_mut() {
                if rng.random_bool(0.5) {
                    *p = 0.0;
                }
            }
            let i = rng.random_range(0..n);
            probs[i] = probs[i].max(0.01);
        }
        _ => {}
    }
    Case {
        forecast: Forecast {
            agent: AgentId(id),
            modes,
            probabilities: probs,
            std_devs: None,
        },
        gt,
        valid,
    }
}

/// Writes the cases in the exchange format of `av2_metrics.py` (`reps`:
/// how often its bench mode repeats the timed loop).
pub fn write_exchange(
    dir: &Path,
    cases: &[Case],
    ks: &[usize],
    horizon_steps: &[usize],
    reps: usize,
) {
    let mut modes = Vec::new();
    let mut probs = Vec::new();
    let mut gt = Vec::new();
    let mut valid = Vec::new();
    let mut shapes = Vec::new();
    for c in cases {
        shapes.push(vec![c.forecast.modes.len(), c.gt.len()]);
        for m in &c.forecast.modes {
            for p in m {
                modes.extend_from_slice(&p.x.to_le_bytes());
                modes.extend_from_slice(&p.y.to_le_bytes());
            }
        }
        for p in &c.forecast.probabilities {
            probs.extend_from_slice(&p.to_le_bytes());
        }
        for p in &c.gt {
            gt.extend_from_slice(&p.x.to_le_bytes());
            gt.extend_from_slice(&p.y.to_le_bytes());
        }
        valid.extend(c.valid.iter().map(|&v| u8::from(v)));
    }
    let meta = serde_json::json!({ "forecasts": shapes, "ks": ks, "horizon_steps": horizon_steps, "reps": reps });
    std::fs::write(dir.join("meta.json"), meta.to_string()).unwrap();
    for (name, bytes) in [
        ("modes.f64", &modes),
        ("probs.f64", &probs),
        ("gt.f64", &gt),
        ("valid.u8", &valid),
    ] {
        std::fs::File::create(dir.join(name))
            .unwrap()
            .write_all(bytes)
            .unwrap();
    }
}

/// Reads `out.f64` written by the reference script.
pub fn read_f64s(path: &Path) -> Vec<f64> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// The reference interpreter `.venv-ref/bin/python` at the repository root;
/// panics with the fix when the venv is missing (the test must not pass silently).
pub fn reference_python() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf();
    let py = root.join(".venv-ref/bin/python");
    let ok = py.exists()
        && Command::new(&py)
            .args(["-c", "import av2.datasets.motion_forecasting.eval.metrics"])
            .status()
            .map(|s| s.success())
            .unwrap_or(false);
    assert!(
        ok,
        "the reference venv {} with the av2 package is missing or broken: run scripts/bootstrap (from {})",
        py.display(),
        root.display()
    );
    py
}

/// Path of the reference helper script.
pub fn reference_script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/av2_metrics.py")
}

/// Runs the reference script; panics with its stderr on failure.
pub fn run_reference(mode: &str, dir: &Path) -> String {
    let out = Command::new(reference_python())
        .arg(reference_script())
        .arg(mode)
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "av2_metrics.py {mode} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}
