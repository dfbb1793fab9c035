//! Cutting forecasting scenes out of recorded simulation tracks.
//!
//! Windows of `obs + fut` steps start every `stride` steps from
//! `first_step` (after warm-up). Each window gives at most one scene, whose
//! **focal agent** is chosen by one of two rules ([`FocalRule`];
//! deterministic, documented so users know what the data favours).
//! Candidates are the non-ego agents valid at every step of the window and
//! not focal in an earlier window that overlaps this one (no near-duplicate
//! scenes of one agent). [`FocalRule::Interest`], the default, favours
//! manoeuvres as Argoverse's focal tracks do:
//!
//! 1. Interest score of a candidate over the window's states:
//!    `3·[turns] + 3·[changes lane] + 2·[stops, starts or yields] +
//!    min(|Δheading| / 90°, 1) + (fraction of steps with another agent
//!    within interaction_radius) − 2·[stationary more than half the
//!    window]`, where `[x]` is 1 when any state of the window carries that
//!    [`Maneuver`] label (ground truth from the driver model), and
//!    Δheading is the heading change from the first to the last state.
//! 2. The highest score wins; ties go to the lower agent id.
//!
//! [`FocalRule::Moving`] draws the focal agent among the moving candidates
//! (some speed >= 0.5 m/s), each as likely as the next (ChaCha8 seeded
//! with the window's start step, so the same tracks give the same
//! scenes). The scenes then hold the traffic a closed-loop run scores
//! (every moving agent) in its own proportions, where interest favours
//! turns and stops.
//!
//! **Scored agents**: the focal agent, then (by id) every other non-ego
//! agent valid over the whole window, within `scored_radius` of the focal
//! agent at the present step, and moving (some speed >= 0.5 m/s).
//! **Context**: every agent with a valid state within `crop_radius` of the
//! focal agent's present position. The map is `Map::crop` around that
//! position with the same radius; lane ids in the states are remapped to
//! the crop (`None` for lanes outside it).

use rand::SeedableRng;
use rand::seq::IndexedRandom;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::sync::Arc;
use trafficloop_core::Window;
use trafficloop_core::geom::wrap_angle;
use trafficloop_core::{AgentId, AgentState, LaneId, Maneuver, Map, P2, Scene, Track};

/// Settings of scene extraction.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtractConfig {
    /// Observed + future steps.
    pub window: Window,
    /// Steps between the starts of consecutive windows (default: the
    /// observed steps, so windows overlap and more agents become focal).
    pub stride: usize,
    /// First step a window may start at (the end of warm-up).
    pub first_step: u64,
    /// Radius (m) of the map crop and of the context agents around the focal
    /// agent (default 100 m, about an Argoverse 2 scenario map).
    pub crop_radius: f64,
    /// Radius (m) within which another agent counts as interacting (default 10 m).
    pub interaction_radius: f64,
    /// Radius (m) around the focal agent of the scored agents (default 30 m).
    pub scored_radius: f64,
    /// How each window's focal agent is chosen (default: by interest).
    pub focal: FocalRule,
}

/// How a window's focal agent is chosen among the candidates (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FocalRule {
    /// The most interesting candidate: turns, lane changes, stops and
    /// company score (Argoverse's habit; the data favours manoeuvres).
    #[default]
    Interest,
    /// A moving candidate drawn uniformly (seeded by the window's start):
    /// the data holds traffic in the proportions a closed-loop run scores.
    Moving,
}

impl FocalRule {
    /// Every rule, in the order of [`FocalRule::name`]s a CLI lists.
    pub const ALL: [FocalRule; 2] = [FocalRule::Interest, FocalRule::Moving];

    /// The rule's name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            FocalRule::Interest => "interest",
            FocalRule::Moving => "moving",
        }
    }

    /// The rule named `name`, if any.
    pub fn parse(name: &str) -> Option<FocalRule> {
        FocalRule::ALL.into_iter().find(|r| r.name() == name)
    }
}

impl ExtractConfig {
    /// Defaults for a window.
    pub fn new(window: Window) -> Self {
        Self {
            window,
            stride: window.obs_steps.max(1),
            first_step: 0,
            crop_radius: 100.0,
            interaction_radius: 10.0,
            scored_radius: 30.0,
            focal: FocalRule::Interest,
        }
    }
}

/// Cuts the scenes of one simulation run. `name` prefixes the scene ids
/// (`<name>_<start step>`, reduced to `[A-Za-z0-9_-]` so ids are file names).
pub fn extract_scenes(
    name: &str,
    map: &Arc<Map>,
    tracks: &[Track],
    dt: f64,
    cfg: &ExtractConfig,
) -> Vec<Scene> {
    let len = cfg.window.len();
    let Some(last) = tracks
        .iter()
        .filter(|t| !t.states.is_empty())
        .map(|t| t.end_step())
        .max()
    else {
        return Vec::new();
    };
    let prefix = sanitize_id(name);
    let stride = cfg.stride.max(1) as u64;
    let mut recent_focal: BTreeMap<AgentId, u64> = BTreeMap::new();
    let mut scenes = Vec::new();
    let mut from = cfg.first_step;
    while from + len as u64 - 1 <= last {
        if let Some(scene) = cut_window(&prefix, map, tracks, dt, cfg, from, &mut recent_focal) {
            scenes.push(scene);
        }
        from += stride;
    }
    scenes
}

/// Replaces every character outside `[A-Za-z0-9_-]` with `_`.
pub fn sanitize_id(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn cut_window(
    prefix: &str,
    map: &Arc<Map>,
    tracks: &[Track],
    dt: f64,
    cfg: &ExtractConfig,
    from: u64,
    recent_focal: &mut BTreeMap<AgentId, u64>,
) -> Option<Scene> {
    let len = cfg.window.len();
    let present = from + cfg.window.obs_steps as u64 - 1;
    let full: Vec<&Track> = tracks
        .iter()
        .filter(|t| t.covers(from, len) && !is_ego(t, from, len))
        .collect();
    let candidates = full.iter().copied().filter(|t| {
        recent_focal
            .get(&t.id)
            .is_none_or(|&start| start + (len as u64) <= from)
    });
    let focal = match cfg.focal {
        FocalRule::Interest => {
            candidates
                .map(|t| (t, interest(t, tracks, from, len, cfg.interaction_radius)))
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.id.cmp(&a.0.id)))?
                .0
        }
        FocalRule::Moving => {
            let moving: Vec<&Track> = candidates.filter(|t| moves(t, from, len)).collect();
            *moving.choose(&mut ChaCha8Rng::seed_from_u64(from))?
        }
    };
    recent_focal.insert(focal.id, from);
    let center = focal.at(present)?.position;
    let crop = map.crop(&center, cfg.crop_radius);
    let kept = crop_lane_ids(map, &center, cfg.crop_radius);
    let remap =
        |l: Option<LaneId>| l.and_then(|id| kept.binary_search(&id).ok().map(|i| LaneId(i as u32)));
    let mut scene_tracks = Vec::new();
    let mut ego = None;
    for t in tracks {
        let near = states_in(t, from, len).any(|s| (s.position - center).norm() <= cfg.crop_radius);
        if !near {
            continue;
        }
        let mut w = t.window(from, len);
        for s in &mut w.states {
            s.lane = remap(s.lane);
        }
        if is_ego(t, from, len) {
            ego = Some(t.id);
        }
        scene_tracks.push(w);
    }
    let mut scored = vec![focal.id];
    for t in &full {
        if t.id == focal.id {
            continue;
        }
        let Some(s) = t.at(present) else { continue };
        if moves(t, from, len) && (s.position - center).norm() <= cfg.scored_radius {
            scored.push(t.id);
        }
    }
    Some(Scene {
        id: format!("{prefix}_{from:06}"),
        map: Arc::new(crop),
        dt,
        obs_steps: cfg.window.obs_steps,
        fut_steps: cfg.window.fut_steps,
        tracks: scene_tracks,
        focal: focal.id,
        scored,
        ego,
    })
}

/// The lane ids `Map::crop` keeps, sorted: crop lane `i` is original lane `ids[i]`.
fn crop_lane_ids(map: &Map, center: &P2, radius: f64) -> Vec<LaneId> {
    let mut ids: Vec<LaneId> = map
        .lanes_within(center, radius)
        .into_iter()
        .map(|(id, _)| id)
        .collect();
    ids.sort();
    ids
}

/// The track has some speed of at least 0.5 m/s in the window.
fn moves(t: &Track, from: u64, len: usize) -> bool {
    states_in(t, from, len).any(|s| s.speed() >= 0.5)
}

/// The valid states of `t` in the `len` steps from `from`.
fn states_in(t: &Track, from: u64, len: usize) -> impl Iterator<Item = &AgentState> {
    (0..len as u64).filter_map(move |k| t.at(from + k))
}

fn is_ego(t: &Track, from: u64, len: usize) -> bool {
    states_in(t, from, len).any(|s| s.is_ego)
}

/// The interest score of the module doc, for a track valid over the window.
fn interest(t: &Track, all: &[Track], from: u64, len: usize, radius: f64) -> f64 {
    let states: Vec<&AgentState> = states_in(t, from, len).collect();
    let has = |f: fn(Maneuver) -> bool| states.iter().any(|s| f(s.maneuver));
    let turn = has(|m| matches!(m, Maneuver::LeftTurn | Maneuver::RightTurn));
    let lane_change = has(|m| matches!(m, Maneuver::LaneChangeLeft | Maneuver::LaneChangeRight));
    let stop_go = has(|m| {
        matches!(
            m,
            Maneuver::Stopping | Maneuver::Starting | Maneuver::Yielding
        )
    });
    let stationary = states
        .iter()
        .filter(|s| s.maneuver == Maneuver::Stationary || s.speed() < 0.5)
        .count();
    let (first, last) = (states[0], states[states.len() - 1]);
    let heading =
        (wrap_angle(last.heading - first.heading).abs() / std::f64::consts::FRAC_PI_2).min(1.0);
    let mut interacting = 0usize;
    for k in 0..len as u64 {
        let Some(me) = t.at(from + k) else { continue };
        let close = all.iter().any(|o| {
            o.id != t.id
                && o.at(from + k)
                    .is_some_and(|s| (s.position - me.position).norm() <= radius)
        });
        interacting += close as usize;
    }
    3.0 * turn as u8 as f64
        + 3.0 * lane_change as u8 as f64
        + 2.0 * stop_go as u8 as f64
        + heading
        + interacting as f64 / len as f64
        - if stationary * 2 > len { 2.0 } else { 0.0 }
}
