//! The off-road loss: hand-computed distances to lane strips, the loss of a
//! hand-placed prediction on the test map (two straight lanes 3.5 m wide at
//! y = 0 and y = 3.5, so the road spans y in [-1.75, 5.25]), its gradient
//! and its tolerance of ground truth that is itself off the input's lanes.

mod dfrnn_support;

use burn::tensor::{Device, Tensor, TensorData};
use dfrnn_support::{scene, tiny_config};
use trafficloop_core::LaneKind;
use trafficloop_predictor::dfrnn::Prediction;
use trafficloop_predictor::dfrnn::data::batch::Batch;
use trafficloop_predictor::dfrnn::data::features::{SceneInputs, scene_inputs};
use trafficloop_predictor::dfrnn::train::init_model;
use trafficloop_predictor::dfrnn::train::loss::scalar;
use trafficloop_predictor::dfrnn::train::offroad::{
    OffroadRate, OffroadTargets, STEP_STRIDE, Segment, offroad_distance, offroad_loss, segments,
};
use trafficloop_predictor::dfrnn::train::training_loss;

const ROAD_TOP: f32 = 5.25;
const ROAD_BOTTOM: f32 = -1.75;

#[test]
fn offroad_distance_is_the_distance_to_the_nearest_lane_strip() {
    let lane = Segment {
        start: [0.0, 0.0],
        end: [10.0, 0.0],
        half_width: 2.0,
    };
    assert_eq!(lane.offroad([5.0, 3.0]), 1.0);
    assert_eq!(lane.offroad([5.0, -1.5]), -0.5);
    // Beyond the end: the distance to the end point.
    assert!((lane.offroad([13.0, 4.0]) - 3.0).abs() < 1e-6);
    let other = Segment {
        start: [0.0, 10.0],
        end: [10.0, 10.0],
        half_width: 1.0,
    };
    // 6 m from the first lane's centre (4 m off its strip), 4 m from the second's (3 m off).
    assert!((offroad_distance([5.0, 6.0], &[lane, other]) - 3.0).abs() < 1e-6);
    assert_eq!(offroad_distance([5.0, 6.0], &[]), f32::INFINITY);
    // Sidewalks (no half width) give no segments; each polyline gives one per point pair.
    let polys = vec![
        vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]],
        vec![[0.0, 5.0], [1.0, 5.0]],
    ];
    assert_eq!(segments(&polys, &[Some(1.0), None]).len(), 2);
    assert_eq!(segments(&polys, &[Some(1.0), Some(2.0)]).len(), 3);
}

fn inputs() -> (SceneInputs, trafficloop_predictor::dfrnn::DfRnnConfig) {
    let mut cfg = tiny_config();
    cfg.model.rotate_to_anchor = false;
    let s = scene(3, 3);
    let inputs = scene_inputs(&s, &cfg.model, &[]).unwrap();
    assert!(
        inputs
            .polylines
            .iter()
            .all(|p| p.kind == LaneKind::Vehicle && p.width == 3.5),
        "the test map's lanes are 3.5 m vehicle lanes"
    );
    assert!(inputs.polylines.len() < cfg.model.max_polylines);
    assert_eq!(
        inputs.coverage.radius_m, 50.0,
        "every lane within the map radius is in"
    );
    (inputs, cfg)
}

/// Modes at the truth, `lift` metres above it and `lift` metres below it.
fn prediction(batch: &Batch, modes: usize, lift: f32, device: &Device) -> Prediction {
    let t = batch.targets.as_ref().unwrap();
    let steps = t.positions[0].len();
    let n = t.positions.len();
    let mut v = vec![0.0f32; n * steps * modes * 2];
    for (r, row) in t.positions.iter().enumerate() {
        for (k, p) in row.iter().enumerate() {
            let p = p.unwrap_or([0.0, 0.0]);
            for m in 0..modes {
                let dy = [0.0, lift, -lift][m % 3];
                let o = ((r * steps + k) * modes + m) * 2;
                v[o] = p[0];
                v[o + 1] = p[1] + dy;
            }
        }
    }
    let shape = [n, steps, modes, 2];
    let t4 = |v: Vec<f32>| Tensor::<4>::from_data(TensorData::new(v, shape), device);
    Prediction {
        pos_mean: t4(v).require_grad(),
        vel_mean: t4(vec![0.0; n * steps * modes * 2]),
        pos_log_std: t4(vec![0.0; n * steps * modes * 2]),
        vel_log_std: t4(vec![0.0; n * steps * modes * 2]),
        logits: Tensor::<3>::zeros([n, steps, modes], device),
    }
}

/// Off-road distance (m) of world height `y` on the test map: beyond the
/// nearer lane strip (3.5 m lanes centred on y = 0 and y = 3.5).
fn strip_distance(y: f32) -> f32 {
    y.abs().min((y - 3.5).abs()) - 1.75
}

/// The hand value: the mean over rows with a future, sampled steps and
/// modes of how far each mode is beyond the road's edge, or within
/// `margin` of its lane strip's edge where the truth is not (world y; the
/// frame is the world shifted to the anchor), counting only points within
/// the map radius (50 m) less half a lane of the anchor.
fn hand_loss(inputs: &SceneInputs, lift: f32, margin: f32, modes: usize, steps: usize) -> f64 {
    let oy = inputs.origin.y as f32;
    let within = 50.0 - 1.75;
    let sampled: Vec<usize> = (0..steps)
        .filter(|k| (steps - 1 - k).is_multiple_of(STEP_STRIDE))
        .collect();
    let (mut sum, mut count) = (0.0f64, 0usize);
    for fut in &inputs.future {
        for &k in &sampled {
            let Some(z) = fut[k] else { continue };
            let tolerance = strip_distance(z[1] + oy).max(-margin);
            for m in 0..modes {
                let dy = [0.0, lift, -lift][m % 3];
                let y = z[1] + oy + dy;
                if z[0].hypot(z[1] + dy) <= within {
                    if margin == 0.0 {
                        // The plain hinge is the distance beyond the road's edge.
                        let beyond = (y - ROAD_TOP).max(ROAD_BOTTOM - y).max(0.0);
                        assert!((beyond - (strip_distance(y) - tolerance).max(0.0)).abs() < 1e-5);
                    }
                    sum += (strip_distance(y) - tolerance).max(0.0) as f64;
                }
                count += 1;
            }
        }
    }
    sum / count as f64
}

#[test]
fn the_loss_is_how_far_the_modes_leave_the_road_and_pushes_them_back() {
    let (inputs, cfg) = inputs();
    let device = Device::flex().autodiff();
    let batch = Batch::collate(std::slice::from_ref(&inputs), &cfg.model, &device, true);
    let targets = OffroadTargets::of(&batch, cfg.model.fut_steps).unwrap();
    let modes = cfg.model.modes;
    for (lift, margin) in [
        (0.0f32, 0.0f32),
        (1.0, 0.0),
        (6.0, 0.0),
        (12.0, 0.0),
        (0.0, 0.5),
        (1.5, 0.5),
        (12.0, 0.5),
    ] {
        let pred = prediction(&batch, modes, lift, &device);
        let got = scalar(offroad_loss(&pred, &targets, margin as f64));
        let want = hand_loss(&inputs, lift, margin, modes, cfg.model.fut_steps);
        assert!(
            (got - want).abs() < 1e-3,
            "lift {lift}, margin {margin}: loss {got}, by hand {want}"
        );
        if lift == 1.5 {
            // 1.5 m off the truth stays on the road, but within the margin
            // of its lane's edge or across the lane line.
            assert_eq!(
                hand_loss(&inputs, lift, 0.0, modes, cfg.model.fut_steps),
                0.0
            );
            assert!(
                want > 0.05,
                "the margin costs the modes near the edge: {want}"
            );
        }
        if lift == 12.0 && margin == 0.0 {
            assert!(want > 5.0, "the lifted modes are well off the road");
            let grads = offroad_loss(&pred, &targets, margin as f64).backward();
            let g: Vec<f32> = pred
                .pos_mean
                .grad(&grads)
                .unwrap()
                .into_data()
                .try_to_vec::<f32>()
                .unwrap();
            let t = batch.targets.as_ref().unwrap();
            let last = cfg.model.fut_steps - 1;
            // Agent 0's rows: index ((agent * steps + step) * modes + mode) * 2 + axis.
            let at = |m: usize, c: usize| g[(last * modes + m) * 2 + c];
            assert!(t.positions[0][last].is_some());
            assert_eq!(at(0, 1), 0.0, "the mode on the road is left alone");
            assert!(
                at(1, 1) > 0.0,
                "the mode above is pushed down: {}",
                at(1, 1)
            );
            assert!(at(2, 1) < 0.0, "the mode below is pushed up: {}", at(2, 1));
            assert_eq!(at(1, 0), 0.0, "along the straight lane nothing changes");
            // Steps between the sampled ones get no gradient.
            let between = g[((last - 1) * modes + 1) * 2 + 1];
            assert_eq!(between, 0.0);
        }
    }
}

#[test]
fn truth_off_the_input_lanes_sets_the_tolerance() {
    let (mut inputs, cfg) = inputs();
    // Move the truth 3 m above the road's edge: a mode at the truth costs
    // nothing, a mode 1 m above it costs 1 m at every step.
    let oy = inputs.origin.y as f32;
    for fut in &mut inputs.future {
        for z in fut.iter_mut().flatten() {
            z[1] = ROAD_TOP + 3.0 - oy;
        }
    }
    let device = Device::flex().autodiff();
    let batch = Batch::collate(std::slice::from_ref(&inputs), &cfg.model, &device, true);
    let targets = OffroadTargets::of(&batch, cfg.model.fut_steps).unwrap();
    let modes = cfg.model.modes;
    let at_truth = scalar(offroad_loss(
        &prediction(&batch, modes, 0.0, &device),
        &targets,
        0.5,
    ));
    assert!(at_truth.abs() < 1e-4, "at the truth: {at_truth}");
    let lifted = scalar(offroad_loss(
        &prediction(&batch, modes, 1.0, &device),
        &targets,
        0.0,
    ));
    // One mode of three is 1 m above the truth (where it lies within the
    // covered disc); the one below is on the road side of it.
    let steps = cfg.model.fut_steps;
    let lifted_points: Vec<[f32; 2]> = inputs
        .future
        .iter()
        .flat_map(|f| f.iter().enumerate())
        .filter(|(k, _)| (steps - 1 - k) % STEP_STRIDE == 0)
        .filter_map(|(_, z)| z.map(|z| [z[0], z[1] + 1.0]))
        .collect();
    let covered = lifted_points
        .iter()
        .filter(|p| p[0].hypot(p[1]) <= 50.0 - 1.75)
        .count();
    let want = covered as f64 / (lifted_points.len() * modes) as f64;
    assert!(want > 0.25, "most of the lifted points are covered: {want}");
    assert!(
        (lifted - want).abs() < 1e-3,
        "lifted by 1 m: {lifted} vs {want}"
    );
}

#[test]
fn the_weight_adds_the_term_to_the_nets_that_see_the_map() {
    let (inputs, mut cfg) = inputs();
    let device = Device::flex();
    let batch = Batch::collate(std::slice::from_ref(&inputs), &cfg.model, &device, true);
    let model = init_model(&cfg.model, &device, 4);
    let (plain, _) = training_loss(&model, &batch, &cfg, 1.0);
    cfg.train.offroad_weight = 2.0;
    let (weighted, nll) = training_loss(&model, &batch, &cfg, 1.0);
    let targets = OffroadTargets::of(&batch, cfg.model.fut_steps).unwrap();
    let term = |net| {
        scalar(offroad_loss(
            &model.forward(&batch, net, cfg.model.fut_steps),
            &targets,
            0.0,
        ))
    };
    use trafficloop_predictor::dfrnn::Net;
    let want = scalar(plain) + 2.0 * (term(Net::Full) + term(Net::MapOnly));
    let got = scalar(weighted);
    assert!(
        (got - want).abs() < 1e-3 * want.abs().max(1.0),
        "{got} vs {want}"
    );
    assert!(term(Net::Full) > 0.0, "an untrained model leaves the road");
    assert!(scalar(nll).is_finite());

    cfg.train.offroad_weight = -1.0;
    let err = cfg.validate().unwrap_err().to_string();
    assert!(err.contains("train.offroad_weight"), "{err}");
    cfg.train.offroad_weight = 2.0;
    cfg.train.offroad_margin_m = -0.5;
    let err = cfg.validate().unwrap_err().to_string();
    assert!(err.contains("train.offroad_margin_m"), "{err}");
}

#[test]
fn coverage_is_where_the_input_holds_every_lane() {
    let (full, mut cfg) = inputs();
    cfg.model.max_polylines = 4;
    let s = scene(3, 3);
    let cut = scene_inputs(&s, &cfg.model, &[]).unwrap();
    assert_eq!(cut.polylines.len(), 4);
    let r = cut.coverage.radius_m;
    assert!(r > 0.0 && r < 50.0, "cut to {r} m");
    // Every lane point of the full input within the cut radius is in the cut input.
    let kept: Vec<[f32; 2]> = cut
        .polylines
        .iter()
        .flat_map(|p| p.points.clone())
        .collect();
    let mut checked = 0;
    for p in full.polylines.iter().flat_map(|p| p.points.clone()) {
        if p[0].hypot(p[1]) < r {
            checked += 1;
            assert!(kept.contains(&p), "{p:?} within {r} m is missing");
        }
    }
    assert!(checked > 4, "{checked} points checked");
    // and at least one lane point just beyond it is not.
    assert!(
        full.polylines
            .iter()
            .flat_map(|p| p.points.clone())
            .any(|p| p[0].hypot(p[1]) < r + 20.0 && !kept.contains(&p))
    );
    // The augmentation moves the disc with everything else.
    let mut moved = cut.clone();
    trafficloop_predictor::dfrnn::data::features::transform(
        &mut moved,
        std::f64::consts::FRAC_PI_2,
        [1.0, 2.0],
    );
    assert!((moved.coverage.center[0] - 1.0).abs() < 1e-6);
    assert!((moved.coverage.center[1] - 2.0).abs() < 1e-6);
    assert_eq!(moved.coverage.radius_m, r);
}

#[test]
fn the_map_window_can_sit_ahead_of_the_anchor() {
    let (_, mut cfg) = inputs();
    cfg.model.map_radius_m = 10.0;
    let s = scene(3, 3);
    let around = scene_inputs(&s, &cfg.model, &[]).unwrap();
    cfg.model.map_lookahead_s = 2.0;
    let ahead = scene_inputs(&s, &cfg.model, &[]).unwrap();
    // The anchor drives along +x at constant speed: its present velocity
    // (m/s) is its last observed step's, in the unrotated frame.
    let hist = &ahead.history[0];
    let v = hist[hist.len() - 1];
    let want = [2.0 * v[2], 2.0 * v[3]];
    assert!(v[2] > 3.0, "the anchor moves forward at {} m/s", v[2]);
    let c = ahead.coverage.center;
    assert!(
        (c[0] - want[0]).abs() < 1e-3 && (c[1] - want[1]).abs() < 1e-3,
        "centre {c:?}, want {want:?}"
    );
    assert_eq!(around.coverage.center, [0.0, 0.0]);
    let xs = |i: &SceneInputs| -> Vec<f32> {
        i.polylines
            .iter()
            .flat_map(|p| p.points.iter().map(|q| q[0]))
            .collect()
    };
    // Every segment comes within the radius of its input's centre ...
    for (input, centre) in [(&around, [0.0, 0.0]), (&ahead, c)] {
        assert!(!input.polylines.is_empty());
        for p in &input.polylines {
            let near = p
                .points
                .iter()
                .map(|q| (q[0] - centre[0]).hypot(q[1] - centre[1]))
                .fold(f32::INFINITY, f32::min);
            assert!(near <= 10.0 + 1e-4, "a segment {near} m from {centre:?}");
        }
    }
    // ... so the window ahead reaches farther ahead and less far behind.
    let max = |v: Vec<f32>| v.into_iter().fold(f32::NEG_INFINITY, f32::max);
    let min = |v: Vec<f32>| v.into_iter().fold(f32::INFINITY, f32::min);
    assert!(max(xs(&ahead)) > max(xs(&around)) + 5.0);
    assert!(min(xs(&ahead)) > min(xs(&around)) + 5.0);
}

#[test]
fn the_rate_counts_the_modes_that_leave_the_road() {
    let (inputs, cfg) = inputs();
    let device = Device::flex().autodiff();
    let batch = Batch::collate(std::slice::from_ref(&inputs), &cfg.model, &device, true);
    let targets = OffroadTargets::of(&batch, cfg.model.fut_steps).unwrap();
    let (modes, steps) = (cfg.model.modes, cfg.model.fut_steps);
    // Modes 6 m above and below the truth leave the road wherever they are
    // covered; a row counts them if any of its sampled points is.
    let rows = inputs
        .future
        .iter()
        .filter(|f| f.iter().any(Option::is_some));
    let (mut want_off, mut want_modes) = (0, 0);
    for fut in rows {
        want_modes += modes;
        for dy in [6.0f32, -6.0] {
            let covered = fut.iter().enumerate().any(|(k, z)| {
                (steps - 1 - k) % STEP_STRIDE == 0
                    && z.is_some_and(|z| z[0].hypot(z[1] + dy) <= 50.0 - 1.75)
            });
            want_off += covered as usize;
        }
    }
    let mut rate = OffroadRate::default();
    rate.add(&prediction(&batch, modes, 6.0, &device), &targets);
    assert_eq!((rate.off, rate.modes), (want_off, want_modes));
    assert!(want_off > 0);
    let mean = scalar(offroad_loss(
        &prediction(&batch, modes, 6.0, &device),
        &targets,
        0.0,
    ));
    assert!((rate.mean_excess() - mean).abs() < 1e-4);
    let mut on_road = OffroadRate::default();
    on_road.add(&prediction(&batch, modes, 0.0, &device), &targets);
    assert_eq!(on_road.rate(), 0.0);
}
