//! Argoverse 1 motion-forecasting CSV: one file per scene with the columns
//! `TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME`, rows ordered by time,
//! `OBJECT_TYPE` `AV` (the ego), `AGENT` (the focal agent) or `OTHERS`, as
//! argoverse-api's `ArgoverseForecastingLoader` reads with pandas.
//!
//! Layout written by [`write_scene`]: `<root>/data/<id>.csv` plus the map
//! crop in Argoverse 2 JSON at `<root>/maps/log_map_archive_<id>.json`
//! (Argoverse 1 ships city maps separately; the JSON keeps our crops usable).
//! Track ids are written as `00000000-0000-0000-0000-<id, 12 digits>`.
//!
//! AV1 stores positions only. The reader estimates velocities by central
//! differences of positions (one-sided at gaps and ends), headings from the
//! velocity (held from the neighbour when slower than 0.5 m/s), and
//! accelerations from the velocities; every agent is a `Vehicle` (AV1 has
//! no types); the scored agent is the `AGENT`.
//!
//! Every real Argoverse 1 sequence has an `AV` track, the recording
//! vehicle, and common preprocessing code indexes it (for example
//! `df[df.OBJECT_TYPE == "AV"].iloc[0]`), so a scene without an ego is
//! written with a stand-in: [`av_track`]. Reading such a file back gives
//! that track as the scene's ego.

use crate::atomic::write_atomic;
use crate::av2;
use crate::error::{DatasetError, Result};
use crate::scene_record::check_scene;
use serde::Deserialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use trafficloop_core::{AgentId, AgentKind, AgentState, Map, MapSpec, P2, Scene, Track, V2};

/// Observed steps of an Argoverse 1 scene (2 s at 10 Hz).
pub const AV1_OBS_STEPS: usize = 20;

fn track_uuid(id: AgentId) -> String {
    format!("00000000-0000-0000-0000-{:012}", id.0)
}

/// The agent number of a track id as [`track_uuid`] writes it (exactly that
/// form, so two spellings never give one number).
fn parse_uuid(s: &str) -> Option<u32> {
    let digits = s.strip_prefix("00000000-0000-0000-0000-")?;
    let n: u32 = digits.parse().ok()?;
    (format!("{n:012}") == digits).then_some(n)
}

/// The track written as `AV`: the scene's ego or, for a scene without
/// one, a stand-in recording vehicle among the other non-focal tracks: a
/// vehicle before other kinds, then the most valid observed steps, the
/// most valid steps in all, the nearest to the focal agent at the present
/// step and the lowest id. `None` only when the focal agent is alone.
pub fn av_track(scene: &Scene) -> Option<AgentId> {
    if scene.ego.is_some() {
        return scene.ego;
    }
    let present = scene.obs_steps.checked_sub(1)?;
    let focal = scene.track(scene.focal)?.states.get(present)?.position;
    let valid = |t: &Track, steps: std::ops::Range<usize>| {
        t.states
            .get(steps)
            .map_or(0, |s| s.iter().filter(|x| x.valid).count())
    };
    let distance = |t: &Track| {
        t.states
            .get(present)
            .filter(|s| s.valid)
            .map_or(f64::INFINITY, |s| (s.position - focal).norm())
    };
    scene
        .tracks
        .iter()
        .filter(|t| t.id != scene.focal && valid(t, 0..t.states.len()) > 0)
        .min_by(|a, b| {
            let vehicle = |t: &Track| t.kind != AgentKind::Vehicle;
            vehicle(a)
                .cmp(&vehicle(b))
                .then(valid(b, 0..scene.obs_steps).cmp(&valid(a, 0..scene.obs_steps)))
                .then(valid(b, 0..b.states.len()).cmp(&valid(a, 0..a.states.len())))
                .then(distance(a).total_cmp(&distance(b)))
                .then(a.id.cmp(&b.id))
        })
        .map(|t| t.id)
}

/// Writes `scene` as CSV to `path` (atomically), its ego or [`av_track`]'s
/// stand-in as `AV`.
pub fn write_csv(path: &Path, scene: &Scene) -> Result<()> {
    check_scene(scene).map_err(DatasetError::Invalid)?;
    let av = av_track(scene);
    let start = scene.tracks.first().map(|t| t.start_step).unwrap_or(0);
    let ids: Vec<String> = scene.tracks.iter().map(|t| track_uuid(t.id)).collect();
    let city = scene.map.name();
    write_atomic(path, |w| {
        let mut out = csv::Writer::from_writer(w);
        let err = |e: csv::Error| DatasetError::format(path, format!("csv: {e}"));
        out.write_record([
            "TIMESTAMP",
            "TRACK_ID",
            "OBJECT_TYPE",
            "X",
            "Y",
            "CITY_NAME",
        ])
        .map_err(err)?;
        for k in 0..scene.obs_steps + scene.fut_steps {
            let ts = (((start + k as u64) as f64 * scene.dt) * 1e6).round() / 1e6;
            let ts = ts.to_string();
            for (t, id) in scene.tracks.iter().zip(&ids) {
                let s = &t.states[k];
                if !s.valid {
                    continue;
                }
                let ty = if Some(t.id) == av {
                    "AV"
                } else if t.id == scene.focal {
                    "AGENT"
                } else {
                    "OTHERS"
                };
                let (x, y) = (s.position.x.to_string(), s.position.y.to_string());
                out.write_record([ts.as_str(), id.as_str(), ty, x.as_str(), y.as_str(), city])
                    .map_err(err)?;
            }
        }
        out.flush().map_err(|e| DatasetError::io(path, e))
    })
}

/// Writes `<root>/data/<id>.csv` and `<root>/maps/log_map_archive_<id>.json`;
/// returns the CSV path.
pub fn write_scene(root: &Path, scene: &Scene) -> Result<PathBuf> {
    let csv = root.join("data").join(format!("{}.csv", scene.id));
    write_csv(&csv, scene)?;
    av2::write_map(
        &root.join("maps").join(av2::map_file(&scene.id)),
        &scene.map,
    )?;
    Ok(csv)
}

#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct Row {
    TIMESTAMP: f64,
    TRACK_ID: String,
    OBJECT_TYPE: String,
    X: f64,
    Y: f64,
    CITY_NAME: String,
}

/// Reads an AV1 CSV with `obs_steps` observed steps (20 for Argoverse 1).
/// The map is `../maps/log_map_archive_<stem>.json` (or the same name beside
/// the CSV) when present, else an empty map named after the city.
pub fn read_csv(path: &Path, obs_steps: usize) -> Result<Scene> {
    let bad = |r: String| DatasetError::format(path, r);
    let mut reader = csv::Reader::from_path(path).map_err(|e| bad(format!("csv: {e}")))?;
    let rows: Vec<Row> = reader
        .deserialize()
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| bad(format!("not an Argoverse 1 forecasting CSV (TIMESTAMP,TRACK_ID,OBJECT_TYPE,X,Y,CITY_NAME): {e}")))?;
    if rows.is_empty() {
        return Err(bad("no rows".into()));
    }
    let limit = av2::MAX_ABS_POSITION_M;
    for (i, r) in rows.iter().enumerate() {
        // Data row i is line i + 2 (after the header).
        if !r.TIMESTAMP.is_finite() || r.TIMESTAMP < 0.0 {
            return Err(bad(format!(
                "line {}: TIMESTAMP is {}; expected a finite number of seconds >= 0",
                i + 2,
                r.TIMESTAMP
            )));
        }
        for (name, v) in [("X", r.X), ("Y", r.Y)] {
            if v.is_nan() || v.abs() > limit {
                return Err(bad(format!(
                    "line {}: {name} is {v:e}; expected a finite coordinate of at most {limit:e} m in magnitude",
                    i + 2
                )));
            }
        }
    }
    let mut stamps: Vec<f64> = rows.iter().map(|r| r.TIMESTAMP).collect();
    stamps.sort_by(f64::total_cmp);
    stamps.dedup();
    let n = stamps.len();
    if n <= obs_steps {
        return Err(bad(format!(
            "{n} timestamps, need more than the {obs_steps} observed steps"
        )));
    }
    if n as i64 > av2::MAX_TIMESTAMPS {
        return Err(bad(format!(
            "{n} distinct timestamps; expected at most {} (Argoverse 1: 50)",
            av2::MAX_TIMESTAMPS
        )));
    }
    let dt = (stamps[n - 1] - stamps[0]) / (n - 1) as f64;
    let (lo, hi) = (
        av2::STEP_NS_RANGE.0 as f64 / 1e9,
        av2::STEP_NS_RANGE.1 as f64 / 1e9,
    );
    if !(dt >= lo && dt <= hi) {
        return Err(bad(format!(
            "{n} timestamps from {} to {} s are a step of {dt:.3e} s; expected {lo} to {hi} s (Argoverse 1: 0.1 s)",
            stamps[0],
            stamps[n - 1]
        )));
    }
    let start_step = (stamps[0] / dt).round().max(0.0) as u64;
    let mut order: Vec<&str> = Vec::new();
    let mut listed: std::collections::HashSet<&str> = std::collections::HashSet::new();
    for r in &rows {
        if listed.insert(&r.TRACK_ID) {
            order.push(&r.TRACK_ID);
        }
    }
    if order.len().saturating_mul(n) > av2::MAX_STATES {
        return Err(bad(format!(
            "{} tracks x {n} timestamps = {} states; this reader holds at most {} per scene (Argoverse 1: ~2500)",
            order.len(),
            order.len().saturating_mul(n),
            av2::MAX_STATES
        )));
    }
    let max = order
        .iter()
        .filter_map(|s| parse_uuid(s))
        .max()
        .map_or(0u64, |m| m as u64 + 1);
    let mut others: Vec<&str> = order
        .iter()
        .copied()
        .filter(|s| parse_uuid(s).is_none())
        .collect();
    others.sort();
    if max + others.len() as u64 > u32::MAX as u64 + 1 {
        return Err(bad(format!(
            "track ids up to {} and {} other ids do not fit the 32-bit agent ids",
            max - 1,
            others.len()
        )));
    }
    let max = max as u32;
    let id_of = |s: &str| {
        parse_uuid(s)
            .map(AgentId)
            .unwrap_or_else(|| AgentId(max + others.binary_search(&s).expect("listed") as u32))
    };
    let slot: HashMap<&str, usize> = order.iter().enumerate().map(|(i, s)| (*s, i)).collect();
    let kind = AgentKind::Vehicle;
    let mut tracks: Vec<Track> = order
        .iter()
        .map(|s| {
            let id = id_of(s);
            Track {
                id,
                kind,
                start_step,
                states: vec![AgentState::invalid(id, kind); n],
            }
        })
        .collect();
    let (mut focal, mut ego) = (None, None);
    for r in &rows {
        let k = stamps
            .binary_search_by(|t| t.total_cmp(&r.TIMESTAMP))
            .expect("listed");
        let t = &mut tracks[slot[r.TRACK_ID.as_str()]];
        match r.OBJECT_TYPE.as_str() {
            "AGENT" => focal = Some(t.id),
            "AV" => ego = Some(t.id),
            "OTHERS" => {}
            other => {
                return Err(bad(format!(
                    "OBJECT_TYPE `{other}`: expected AV, AGENT or OTHERS"
                )));
            }
        }
        let s = &mut t.states[k];
        if s.valid {
            return Err(bad(format!(
                "track {} has two rows at TIMESTAMP {}; expected one row per track and timestamp",
                r.TRACK_ID, r.TIMESTAMP
            )));
        }
        s.position = P2::new(r.X, r.Y);
        s.valid = true;
        s.is_ego = r.OBJECT_TYPE == "AV";
    }
    let focal = focal.ok_or_else(|| bad("no AGENT track".into()))?;
    for t in &mut tracks {
        estimate_motion(&mut t.states, dt);
    }
    let map = load_side_map(path, &rows[0].CITY_NAME)?;
    let id = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_string();
    Ok(Scene {
        id,
        map: Arc::new(map),
        dt,
        obs_steps,
        fut_steps: n - obs_steps,
        tracks,
        focal,
        scored: vec![focal],
        ego,
    })
}

fn load_side_map(csv: &Path, city: &str) -> Result<Map> {
    let stem = csv.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
    let name = av2::map_file(stem);
    let dir = csv.parent().unwrap_or(Path::new("."));
    let candidates = [dir.join("..").join("maps").join(&name), dir.join(&name)];
    match candidates.iter().find(|p| p.exists()) {
        Some(p) => av2::read_map(p, city),
        None => Ok(Map::build(MapSpec {
            name: city.to_string(),
            ..Default::default()
        })
        .expect("an empty map builds")),
    }
}

/// Velocities, headings and accelerations from positions (see module doc).
fn estimate_motion(states: &mut [AgentState], dt: f64) {
    let p: Vec<Option<P2>> = states
        .iter()
        .map(|s| s.valid.then_some(s.position))
        .collect();
    for i in 0..states.len() {
        let Some(pi) = p[i] else { continue };
        let prev = i.checked_sub(1).and_then(|j| p[j]);
        let next = p.get(i + 1).copied().flatten();
        states[i].velocity = match (prev, next) {
            (Some(a), Some(b)) => (b - a) / (2.0 * dt),
            (None, Some(b)) => (b - pi) / dt,
            (Some(a), None) => (pi - a) / dt,
            (None, None) => V2::zeros(),
        };
    }
    let mut last: Option<f64> = None;
    let mut pending = Vec::new();
    for (i, s) in states.iter_mut().enumerate().filter(|(_, s)| s.valid) {
        if s.speed() >= 0.5 {
            let h = s.velocity.y.atan2(s.velocity.x);
            s.heading = h;
            last = Some(h);
        } else if let Some(h) = last {
            s.heading = h;
        } else {
            pending.push(i);
        }
    }
    if let Some(first) = states
        .iter()
        .find(|s| s.valid && s.speed() >= 0.5)
        .map(|s| s.heading)
    {
        for i in pending {
            states[i].heading = first;
        }
    }
    crate::motion::fill_accelerations(states, dt);
}
