//! The batched DF-RNN forecaster (the groups of nearby targets in padded
//! batches, one forward pass each, the groups' shared features computed
//! once) gives the same forecasts as running each group through the network
//! alone, on scenes of a short rapier simulation (a town grid) with the
//! shipped checkpoint: 1, 2 and many groups, with agent and polyline
//! padding. On the same scenes, the lane completion swaps only the least
//! likely modes, for lane-follow's.

use std::path::Path;
use std::sync::Arc;
use trafficloop_core::traffic::{AgentMix, Flow};
use trafficloop_core::{
    AgentId, Forecast, ForecastRequest, Forecaster, LaneKind, Map, RunId, Scene, Simulator,
    TrackRecorder, TrafficConfig, V2,
};
use trafficloop_predictor::KalmanConfig;
use trafficloop_predictor::baselines::LaneFollow;
use trafficloop_predictor::dfrnn::data::features::scene_inputs_around;
use trafficloop_predictor::dfrnn::forecaster::{Batching as DfPath, GROUP_RADIUS_M, target_groups};
use trafficloop_predictor::dfrnn::{Device, DfRnn};
use trafficloop_predictor::mode_ranking::ModeRankingConfig;
use trafficloop_scenarios::generators::{MapParams, town};
use trafficloop_sim::RapierSim;

const OBS: usize = 20;
const FUT: usize = 30;

fn model() -> DfRnn {
    let ckpt = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/dfrnn-h64r.dfrnn");
    DfRnn::from_checkpoint(&ckpt).expect("the shipped checkpoint loads")
}

/// A town-grid scene after `steps` simulated steps: every agent observed
/// over the whole window.
fn town_scene(steps: u64) -> Scene {
    let map = Arc::new(
        Map::build(
            MapParams::TownGrid(town::TownGridParams::default())
                .generate(3)
                .expect("generate")
                .spec,
        )
        .expect("build"),
    );
    let traffic = TrafficConfig {
        flows: map
            .entry_lanes()
            .filter(|l| l.kind != LaneKind::Sidewalk)
            .map(|l| Flow {
                lane: l.id,
                per_hour: 1200.0,
                mix: AgentMix::default(),
            })
            .collect(),
        pedestrians_per_hour: 300.0,
        ..Default::default()
    };
    let mut sim = RapierSim::new(map.clone(), traffic, 3).expect("setup");
    let mut rec = TrackRecorder::new();
    rec.record(0, sim.agents());
    for step in 1..=steps {
        sim.step().expect("step");
        rec.record(step, sim.agents());
    }
    let start = steps + 1 - OBS as u64;
    let tracks: Vec<_> = rec
        .tracks()
        .values()
        .filter(|t| t.covers(start, OBS))
        .map(|t| t.window(start, OBS + FUT))
        .collect();
    assert!(tracks.len() > 20, "{} tracks", tracks.len());
    let scored: Vec<_> = tracks.iter().map(|t| t.id).collect();
    Scene {
        id: RunId::new("town", 3).scene(start),
        map,
        dt: sim.dt(),
        obs_steps: OBS,
        fut_steps: FUT,
        focal: scored[0],
        scored,
        tracks,
        ego: None,
    }
}

/// `scene` with `n` copies of `of`'s track, 0.5 m apart sideways: a group
/// of more targets than `model.max_agents` (its input scene has more agents
/// than the others', which are padded).
fn with_crowd(mut scene: Scene, of: AgentId, n: usize) -> (Scene, Vec<AgentId>) {
    let base = scene.track(of).expect("track").clone();
    let next = scene.tracks.iter().map(|t| t.id.0).max().unwrap_or(0) + 1;
    let mut ids = vec![of];
    for k in 0..n {
        let mut t = base.clone();
        let id = AgentId(next + k as u32);
        t.id = id;
        let shift = V2::new(0.0, 0.5 * (k as f64 + 1.0));
        for s in &mut t.states {
            s.id = id;
            s.position += shift;
        }
        scene.tracks.push(t);
        ids.push(id);
    }
    scene.scored.extend(ids[1..].iter().copied());
    (scene, ids)
}

fn compare(name: &str, reference: &[Forecast], got: &[Forecast]) -> (f64, f64) {
    assert_eq!(reference.len(), got.len(), "{name}: forecast count");
    let (mut dp, mut dq) = (0.0f64, 0.0f64);
    for (r, g) in reference.iter().zip(got) {
        assert_eq!(r.agent, g.agent, "{name}: agent order");
        assert_eq!(
            r.modes.len(),
            g.modes.len(),
            "{name}: modes of {:?}",
            r.agent
        );
        for (pr, pg) in r.probabilities.iter().zip(&g.probabilities) {
            dq = dq.max((pr - pg).abs());
        }
        for (mr, mg) in r.modes.iter().zip(&g.modes) {
            assert_eq!(mr.len(), mg.len(), "{name}: steps");
            for (a, b) in mr.iter().zip(mg) {
                dp = dp.max((a - b).norm());
            }
        }
        let (sr, sg) = (r.std_devs.as_ref().unwrap(), g.std_devs.as_ref().unwrap());
        for (mr, mg) in sr.iter().zip(sg) {
            for (a, b) in mr.iter().zip(mg) {
                dp = dp.max((a.0 - b.0).abs()).max((a.1 - b.1).abs());
            }
        }
    }
    assert!(
        dp <= 1e-5,
        "{name}: forecasts {dp:.3e} m apart (at most 1e-5)"
    );
    assert!(
        dq <= 1e-6,
        "{name}: probabilities {dq:.3e} apart (at most 1e-6)"
    );
    (dp, dq)
}

/// Forecasts `targets` on every path and compares them with the per-group
/// path; returns the group count and the padding seen (agents, polylines).
fn check(model: &DfRnn, name: &str, scene: &Scene, targets: &[AgentId]) -> (usize, bool, bool) {
    let cfg = &model.model().cfg;
    let groups = target_groups(scene, targets, GROUP_RADIUS_M);
    let inputs: Vec<_> = groups
        .iter()
        .map(|g| scene_inputs_around(scene, g[0], cfg, g).expect("inputs"))
        .collect();
    let agents: Vec<usize> = inputs.iter().map(|i| i.agents.len()).collect();
    let polys: Vec<usize> = inputs.iter().map(|i| i.polylines.len()).collect();
    let pad_agents = agents.iter().min() != agents.iter().max();
    let pad_polys = polys.iter().min() != polys.iter().max();
    let reference = model
        .predict_with(scene, targets, FUT, 6, DfPath::PerGroup)
        .expect("per group");
    let batched = model.predict(scene, targets, FUT, 6).expect("batched");
    let (dp, dq) = compare(name, &reference, &batched);
    let collated = model
        .predict_with(scene, targets, FUT, 6, DfPath::Collated)
        .expect("collated");
    compare(name, &reference, &collated);
    // K = 1 and a shorter horizon take the same path.
    let short = model.predict(scene, targets, 12, 1).expect("short");
    let short_ref = model
        .predict_with(scene, targets, 12, 1, DfPath::PerGroup)
        .expect("short per group");
    compare(name, &short_ref, &short);
    let range = |v: &[usize]| (*v.iter().min().unwrap(), *v.iter().max().unwrap());
    eprintln!(
        "{name}: {} targets, {} groups, agents {:?}, polylines {:?} (min, max): max {dp:.2e} m, probabilities {dq:.2e}",
        targets.len(),
        groups.len(),
        range(&agents),
        range(&polys)
    );
    (groups.len(), pad_agents, pad_polys)
}

#[test]
fn batched_forecasts_equal_the_per_group_path() {
    let model = model();
    let scene = town_scene(400);

    // One group: the focal agent alone.
    let (g, _, _) = check(&model, "one group", &scene, &[scene.focal]);
    assert_eq!(g, 1);

    // Two groups: the focal agent and the target farthest from it.
    let present = |id: AgentId| scene.track(id).unwrap().states[OBS - 1].position;
    let far = *scene
        .scored
        .iter()
        .max_by(|a, b| {
            (present(**a) - present(scene.focal))
                .norm()
                .total_cmp(&(present(**b) - present(scene.focal)).norm())
        })
        .unwrap();
    let (g, _, _) = check(&model, "two groups", &scene, &[scene.focal, far]);
    assert_eq!(g, 2);

    // Many groups: every agent a target.
    let (g, _, pad_polys) = check(&model, "many groups", &scene, &scene.scored);
    assert!(g > 5, "{g} groups");

    // Many groups with agent padding: a crowd of more targets than
    // `model.max_agents` around one agent.
    let max_agents = model.model().cfg.max_agents;
    let (crowded, _) = with_crowd(scene.clone(), far, max_agents + 3);
    let (g, pad_agents, pad_polys_2) = check(&model, "crowd", &crowded, &crowded.scored);
    assert!(g > 5, "{g} groups");
    assert!(
        pad_agents,
        "the crowd's group has more agents than the others"
    );
    assert!(
        pad_polys || pad_polys_2,
        "some group has fewer polylines than another"
    );
}

/// `lane-follow`'s forecasts of `targets` in `scene`, six modes each.
fn lane_follow(scene: &Scene, targets: &[AgentId]) -> Vec<Forecast> {
    let request = ForecastRequest {
        scene,
        targets,
        horizon: FUT,
        modes: 6,
    };
    LaneFollow::new(KalmanConfig::default(), 6)
        .forecast(&request)
        .expect("lane-follow")
}

/// With `model.lane_completion` on (its speed-changing, stop and road-speed
/// branches off), every
/// forecast keeps DF-RNN's most likely modes; the ones it loses are its
/// least likely, and what takes their place is lane-follow's forecast of
/// the same agent.
#[test]
fn lane_completion_swaps_the_least_likely_modes_for_lane_follow_modes() {
    let shipped = model();
    let with_completion = |on: bool| {
        let mut weights = shipped.model().clone();
        weights.cfg.lane_completion.enabled = on;
        // lane-follow's own modes only (the pool's other kinds are the unit
        // tests'); which modes are least
        // likely is the network's, before the ranking.
        weights.cfg.lane_completion.max_acceleration_mps2 = 0.0;
        weights.cfg.lane_completion.max_deceleration_mps2 = 0.0;
        weights.cfg.lane_completion.stop_deceleration_mps2 = 0.0;
        weights.cfg.lane_completion.road_speed_mps2 = 0.0;
        weights.cfg.mode_ranking.enabled = false;
        DfRnn::new(weights, &Device::flex())
    };
    let (plain, completed) = (with_completion(false), with_completion(true));
    let replaceable = shipped.model().cfg.lane_completion.modes;
    let scene = town_scene(400);
    let targets = scene.scored.clone();
    let before = plain.predict(&scene, &targets, FUT, 6).expect("plain");
    let after = completed
        .predict(&scene, &targets, FUT, 6)
        .expect("completed");
    let lanes = lane_follow(&scene, &targets);
    let mut changed = 0;
    for ((b, a), l) in before.iter().zip(&after).zip(&lanes) {
        assert_eq!((b.agent, a.agent, a.modes.len()), (l.agent, b.agent, 6));
        assert!((a.probabilities.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        let gone: Vec<usize> = (0..6).filter(|k| !a.modes.contains(&b.modes[*k])).collect();
        assert!(
            gone.len() <= replaceable,
            "{:?}: {} modes replaced",
            b.agent,
            gone.len()
        );
        assert_eq!(
            gone,
            (6 - gone.len()..6).collect::<Vec<_>>(),
            "{:?}: the least likely go",
            b.agent
        );
        for m in a.modes.iter().filter(|m| !b.modes.contains(m)) {
            let of_lanes = l
                .modes
                .iter()
                .any(|x| x.iter().zip(m).all(|(p, q)| (p - q).norm() < 1e-9));
            assert!(of_lanes, "{:?}: a new mode is lane-follow's", b.agent);
        }
        changed += usize::from(!gone.is_empty());
    }
    assert!(
        changed * 10 >= targets.len(),
        "{changed} of {} forecasts completed",
        targets.len()
    );
}

/// With `model.mode_ranking` on, every forecast has the same modes as with
/// it off, most likely first, with the probabilities the ranking gives them
/// against lane-follow's forecast of the same agent.
#[test]
fn mode_ranking_reweighs_the_same_modes_against_lane_follow() {
    let shipped = model();
    let with_ranking = |on: bool| {
        let mut weights = shipped.model().clone();
        weights.cfg.mode_ranking = ModeRankingConfig {
            enabled: on,
            ..Default::default()
        };
        DfRnn::new(weights, &Device::flex())
    };
    let (plain, ranked) = (with_ranking(false), with_ranking(true));
    let scene = town_scene(400);
    let targets = scene.scored.clone();
    let before = plain.predict(&scene, &targets, FUT, 6).expect("plain");
    let after = ranked.predict(&scene, &targets, FUT, 6).expect("ranked");
    let lanes = lane_follow(&scene, &targets);
    let mut new_top = 0;
    for ((b, a), l) in before.iter().zip(&after).zip(&lanes) {
        let mut want = b.clone();
        ModeRankingConfig {
            enabled: true,
            ..Default::default()
        }
        .rank(l, &mut want);
        assert_eq!(a.modes, want.modes, "{:?}", a.agent);
        for (p, q) in a.probabilities.iter().zip(&want.probabilities) {
            assert!((p - q).abs() < 1e-9, "{:?}: {p} against {q}", a.agent);
        }
        assert!(a.probabilities.windows(2).all(|w| w[0] >= w[1]));
        assert!(b.modes.iter().all(|m| a.modes.contains(m)));
        new_top += usize::from(a.modes[0] != b.modes[0]);
    }
    assert!(new_top > 0, "the ranking put no other mode on top");
}
