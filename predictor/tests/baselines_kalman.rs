//! The Kalman smoother recovers a known constant-acceleration track from
//! noisy samples and fills gaps in it.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trafficloop_core::{P2, V2};
use trafficloop_predictor::{KalmanConfig, smooth_track};

const DT: f64 = 0.1;
const N: usize = 60;
const NOISE: f64 = 0.3;

fn truth(t: f64) -> (P2, V2, V2) {
    let (p0, v0, a) = (P2::new(5.0, -3.0), V2::new(8.0, 2.0), V2::new(-1.5, 0.8));
    (p0 + v0 * t + a * (0.5 * t * t), v0 + a * t, a)
}

/// Gaussian noise by Box-Muller, so the test needs only `rand`.
fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn noisy_samples(seed: u64) -> (Vec<f64>, Vec<Option<P2>>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let times: Vec<f64> = (0..N).map(|i| i as f64 * DT).collect();
    let pos = times
        .iter()
        .map(|&t| Some(truth(t).0 + V2::new(gauss(&mut rng), gauss(&mut rng)) * NOISE))
        .collect();
    (times, pos)
}

fn rms(errors: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = errors.collect();
    (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt()
}

fn config() -> KalmanConfig {
    KalmanConfig {
        measurement_std: NOISE,
        jerk_psd: 0.5,
        ..KalmanConfig::default()
    }
}

#[test]
fn recovers_a_constant_acceleration_track_well_below_the_noise() {
    for seed in 0..5 {
        let (times, samples) = noisy_samples(seed);
        let s = smooth_track(&times, &samples, &config()).unwrap();
        assert_eq!(s.len(), N);
        let raw = rms(times
            .iter()
            .zip(&samples)
            .map(|(t, p)| (p.unwrap() - truth(*t).0).norm()));
        let pos = rms(times
            .iter()
            .enumerate()
            .map(|(i, t)| (s.position[i] - truth(*t).0).norm()));
        let vel = rms(times
            .iter()
            .enumerate()
            .map(|(i, t)| (s.velocity[i] - truth(*t).1).norm()));
        let acc = rms(times
            .iter()
            .enumerate()
            .map(|(i, t)| (s.acceleration[i] - truth(*t).2).norm()));
        assert!(
            pos < 0.4 * raw,
            "seed {seed}: smoothed position rms {pos:.3} m vs raw noise {raw:.3} m"
        );
        // Differencing the raw samples would give a velocity error of about
        // sqrt(2) * 0.42 / 0.1 = 6 m/s; the smoother must do far better.
        assert!(vel < 0.6, "seed {seed}: velocity rms error {vel:.3} m/s");
        assert!(
            acc < 1.0,
            "seed {seed}: acceleration rms error {acc:.3} m/s^2"
        );
        assert!(s.observed.iter().all(|o| *o));
    }
}

#[test]
fn fills_a_gap_from_the_motion_model() {
    let (times, mut samples) = noisy_samples(11);
    for s in &mut samples[25..40] {
        *s = None;
    }
    samples[0] = None; // a leading gap, too
    let s = smooth_track(&times, &samples, &config()).unwrap();
    for i in (25..40).chain([0]) {
        let err = (s.position[i] - truth(times[i]).0).norm();
        assert!(err < 0.5, "step {i}: filled position is {err:.3} m off");
        assert!(!s.observed[i]);
    }
    // Uncertainty grows towards the middle of the gap.
    assert!(
        s.position_std[32].x > s.position_std[25].x && s.position_std[32].x > s.position_std[45].x
    );
}

#[test]
fn irregular_sample_times_use_their_own_step() {
    // Samples exactly on the track at irregular times: the smoother must
    // reproduce them and the true velocity (a model with a fixed dt would not).
    let times: Vec<f64> = (0..30)
        .map(|i| i as f64 * 0.1 + if i % 3 == 0 { 0.04 } else { 0.0 })
        .collect();
    let samples: Vec<Option<P2>> = times.iter().map(|&t| Some(truth(t).0)).collect();
    let cfg = KalmanConfig {
        measurement_std: 0.01,
        ..KalmanConfig::default()
    };
    let s = smooth_track(&times, &samples, &cfg).unwrap();
    for (i, t) in times.iter().enumerate() {
        assert!((s.position[i] - truth(*t).0).norm() < 0.01, "step {i}");
        assert!(
            (s.velocity[i] - truth(*t).1).norm() < 0.1,
            "step {i}: {:?}",
            s.velocity[i]
        );
    }
}

#[test]
fn same_input_gives_identical_output() {
    let (times, samples) = noisy_samples(3);
    let a = smooth_track(&times, &samples, &config()).unwrap();
    let b = smooth_track(&times, &samples, &config()).unwrap();
    assert_eq!(a, b);
}
