//! Constant-acceleration Kalman filter with a Rauch-Tung-Striebel backward
//! pass: turns noisy, gappy position samples into smoothed position,
//! velocity and acceleration at every sample time.
//!
//! The DF-RNN paper smooths its inputs with a bidirectional Kalman filter
//! that also yields velocity and acceleration and fills gaps; the paper does
//! not fix the motion model, so we use the usual constant-acceleration model
//! driven by white jerk noise (state `[x, y, vx, vy, ax, ay]`), a forward
//! filter and an RTS smoother. The step length comes from the sample times,
//! so irregular sampling and missing samples need no special handling: a
//! missing sample is a prediction without an update.
//!
//! Baselines (constant velocity, lane following) and the DF-RNN feature
//! pipeline share this module, so every predictor sees the same kinematics.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use trafficloop_core::{AgentState, P2, V2};

type Vec6 = SVector<f64, 6>;
type Mat6 = SMatrix<f64, 6, 6>;
type Mat2x6 = SMatrix<f64, 2, 6>;
type Mat2 = SMatrix<f64, 2, 2>;

/// Noise model of the smoother.
///
/// Defaults are chosen for road users sampled at 10 Hz by a tracker or a
/// simulator: 0.1 m position noise (good tracking; the simulator's positions
/// are exact, real Argoverse tracks are noisier), a jerk spectral density of
/// 2 (m/s^3)^2/Hz, which lets acceleration change by about 1.4 m/s^2 within a
/// second (hard braking onset, turning), and a vague prior on the first
/// state's velocity (50 m/s) and acceleration (10 m/s^2) so the data, not the
/// prior, decide them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KalmanConfig {
    /// Standard deviation of each position sample, per axis (m).
    pub measurement_std: f64,
    /// Power spectral density of the white jerk that drives the model,
    /// per axis ((m/s^3)^2/Hz). Larger follows manoeuvres faster, smooths less.
    pub jerk_psd: f64,
    /// Prior standard deviation of the initial velocity, per axis (m/s).
    pub initial_velocity_std: f64,
    /// Prior standard deviation of the initial acceleration, per axis (m/s^2).
    pub initial_acceleration_std: f64,
}

impl Default for KalmanConfig {
    fn default() -> Self {
        Self {
            measurement_std: 0.1,
            jerk_psd: 2.0,
            initial_velocity_std: 50.0,
            initial_acceleration_std: 10.0,
        }
    }
}

impl KalmanConfig {
    /// Checks that every parameter is a finite positive number.
    pub fn validate(&self) -> Result<(), KalmanError> {
        let fields = [
            ("measurement_std", self.measurement_std),
            ("jerk_psd", self.jerk_psd),
            ("initial_velocity_std", self.initial_velocity_std),
            ("initial_acceleration_std", self.initial_acceleration_std),
        ];
        for (field, value) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(KalmanError::BadConfig { field, value });
            }
        }
        Ok(())
    }
}

/// Smoothed kinematics, one entry per input sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// Smoothed position (m).
    pub position: Vec<P2>,
    /// Smoothed velocity (m/s).
    pub velocity: Vec<V2>,
    /// Smoothed acceleration (m/s^2).
    pub acceleration: Vec<V2>,
    /// Posterior standard deviation of the position, per axis (m); large
    /// where a gap was filled far from any sample.
    pub position_std: Vec<V2>,
    /// Whether the step had a sample (false = filled gap or extrapolation).
    pub observed: Vec<bool>,
}

impl Smoothed {
    /// Number of steps.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// No steps at all ([`smooth_track`] never returns an empty result).
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
}

/// Why a track cannot be smoothed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KalmanError {
    /// `times` and `positions` differ in length.
    #[error(
        "kalman smoother: {times} sample times but {positions} positions; pass one time per position"
    )]
    LengthMismatch {
        /// Number of times.
        times: usize,
        /// Number of positions.
        positions: usize,
    },
    /// No position sample at all.
    #[error("kalman smoother: the track has no valid position sample; at least one is needed")]
    NoSamples,
    /// Times must increase strictly.
    #[error(
        "kalman smoother: sample time {index} ({time}) is not after the previous one ({previous}); times must increase strictly"
    )]
    TimeNotIncreasing {
        /// Index of the offending time.
        index: usize,
        /// Its value (s).
        time: f64,
        /// The previous time (s).
        previous: f64,
    },
    /// A time or coordinate is NaN or infinite.
    #[error("kalman smoother: sample {index} has a NaN or infinite time or coordinate")]
    NonFinite {
        /// Index of the sample.
        index: usize,
    },
    /// A configuration value is unusable.
    #[error("kalman config: `{field}` must be a finite number > 0, got {value}")]
    BadConfig {
        /// Field name.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The covariance lost positive definiteness (numerically degenerate input).
    #[error(
        "kalman smoother: covariance became singular at step {index}; the sample times are too close together"
    )]
    Singular {
        /// Step index.
        index: usize,
    },
}

/// Transition matrix of the constant-acceleration model over `dt`.
fn transition(dt: f64) -> Mat6 {
    let mut f = Mat6::identity();
    for axis in 0..2 {
        f[(axis, 2 + axis)] = dt;
        f[(axis, 4 + axis)] = 0.5 * dt * dt;
        f[(2 + axis, 4 + axis)] = dt;
    }
    f
}

/// Process noise of white jerk with spectral density `q` over `dt`
/// (the exact discretisation of the continuous model).
fn process_noise(dt: f64, q: f64) -> Mat6 {
    let (d2, d3, d4, d5) = (dt * dt, dt.powi(3), dt.powi(4), dt.powi(5));
    let block = [
        [d5 / 20.0, d4 / 8.0, d3 / 6.0],
        [d4 / 8.0, d3 / 3.0, d2 / 2.0],
        [d3 / 6.0, d2 / 2.0, dt],
    ];
    let mut m = Mat6::zeros();
    for (i, row) in block.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            for axis in 0..2 {
                m[(2 * i + axis, 2 * j + axis)] = q * v;
            }
        }
    }
    m
}

fn observation() -> Mat2x6 {
    let mut h = Mat2x6::zeros();
    h[(0, 0)] = 1.0;
    h[(1, 1)] = 1.0;
    h
}

fn check_input(times: &[f64], positions: &[Option<P2>]) -> Result<P2, KalmanError> {
    if times.len() != positions.len() {
        return Err(KalmanError::LengthMismatch {
            times: times.len(),
            positions: positions.len(),
        });
    }
    for (i, (t, p)) in times.iter().zip(positions).enumerate() {
        let finite_p = p.is_none_or(|p| p.x.is_finite() && p.y.is_finite());
        if !t.is_finite() || !finite_p {
            return Err(KalmanError::NonFinite { index: i });
        }
        if i > 0 && *t <= times[i - 1] {
            return Err(KalmanError::TimeNotIncreasing {
                index: i,
                time: *t,
                previous: times[i - 1],
            });
        }
    }
    positions
        .iter()
        .flatten()
        .next()
        .copied()
        .ok_or(KalmanError::NoSamples)
}

/// Smooths a track of position samples taken at `times` (seconds, strictly
/// increasing); `None` marks a missing sample, which is filled from the
/// motion model. Returns position, velocity and acceleration at every step.
pub fn smooth_track(
    times: &[f64],
    positions: &[Option<P2>],
    cfg: &KalmanConfig,
) -> Result<Smoothed, KalmanError> {
    cfg.validate()?;
    let first = check_input(times, positions)?;
    let n = times.len();
    let h = observation();
    let r = Mat2::identity() * cfg.measurement_std.powi(2);

    // Prior on the first step: centred on the first sample; the position
    // prior is vague too when that sample comes later in the track.
    let mut x = Vec6::zeros();
    x[0] = first.x;
    x[1] = first.y;
    let pos_var = (cfg.initial_velocity_std * (times[n - 1] - times[0]).max(1.0)).powi(2);
    let mut p = Mat6::from_diagonal(&Vec6::from([
        pos_var,
        pos_var,
        cfg.initial_velocity_std.powi(2),
        cfg.initial_velocity_std.powi(2),
        cfg.initial_acceleration_std.powi(2),
        cfg.initial_acceleration_std.powi(2),
    ]));

    // Forward pass: keep the predicted and filtered moments for the RTS pass.
    let mut pred: Vec<(Vec6, Mat6)> = Vec::with_capacity(n);
    let mut filt: Vec<(Vec6, Mat6)> = Vec::with_capacity(n);
    let mut transitions: Vec<Mat6> = Vec::with_capacity(n);
    for i in 0..n {
        if i > 0 {
            let dt = times[i] - times[i - 1];
            let f = transition(dt);
            x = f * x;
            p = f * p * f.transpose() + process_noise(dt, cfg.jerk_psd);
            transitions.push(f);
        }
        pred.push((x, p));
        if let Some(z) = positions[i] {
            let innovation = SVector::<f64, 2>::new(z.x, z.y) - h * x;
            let s = h * p * h.transpose() + r;
            let s_chol = s.cholesky().ok_or(KalmanError::Singular { index: i })?;
            // K = P H^T S^-1, computed as (S^-1 H P)^T since S and P are symmetric.
            let k = s_chol.solve(&(h * p)).transpose();
            x += k * innovation;
            // Joseph form keeps P symmetric positive definite.
            let ikh = Mat6::identity() - k * h;
            p = ikh * p * ikh.transpose() + k * r * k.transpose();
        }
        filt.push((x, p));
    }

    // Backward (RTS) pass.
    let mut smooth = filt.clone();
    for i in (0..n.saturating_sub(1)).rev() {
        let f = transitions[i];
        let (xf, pf) = filt[i];
        let (xp, pp) = pred[i + 1];
        let chol = pp
            .cholesky()
            .ok_or(KalmanError::Singular { index: i + 1 })?;
        // C = Pf F^T Pp^-1 = (Pp^-1 F Pf)^T.
        let c = chol.solve(&(f * pf)).transpose();
        let (xs_next, ps_next) = smooth[i + 1];
        let xs = xf + c * (xs_next - xp);
        let ps = pf + c * (ps_next - pp) * c.transpose();
        smooth[i] = (xs, 0.5 * (ps + ps.transpose()));
    }

    Ok(Smoothed {
        position: smooth.iter().map(|(x, _)| P2::new(x[0], x[1])).collect(),
        velocity: smooth.iter().map(|(x, _)| V2::new(x[2], x[3])).collect(),
        acceleration: smooth.iter().map(|(x, _)| V2::new(x[4], x[5])).collect(),
        position_std: smooth
            .iter()
            .map(|(_, p)| V2::new(p[(0, 0)].max(0.0).sqrt(), p[(1, 1)].max(0.0).sqrt()))
            .collect(),
        observed: positions.iter().map(Option::is_some).collect(),
    })
}

/// Smooths consecutive agent states sampled every `dt` seconds (invalid
/// states are gaps): the form tracks and scenes come in.
pub fn smooth_states(
    states: &[AgentState],
    dt: f64,
    cfg: &KalmanConfig,
) -> Result<Smoothed, KalmanError> {
    let times: Vec<f64> = (0..states.len()).map(|i| i as f64 * dt).collect();
    let positions: Vec<Option<P2>> = states
        .iter()
        .map(|s| s.valid.then_some(s.position))
        .collect();
    smooth_track(&times, &positions, cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transition_and_noise_match_the_constant_acceleration_model() {
        let f = transition(0.5);
        let x = Vec6::from([1.0, 2.0, 3.0, 4.0, 2.0, -2.0]);
        let y = f * x;
        assert!((y[0] - (1.0 + 1.5 + 0.25)).abs() < 1e-12);
        assert!((y[1] - (2.0 + 2.0 - 0.25)).abs() < 1e-12);
        assert!((y[2] - 4.0).abs() < 1e-12 && (y[3] - 3.0).abs() < 1e-12);
        let q = process_noise(1.0, 6.0);
        assert!((q[(0, 0)] - 0.3).abs() < 1e-12 && (q[(4, 4)] - 6.0).abs() < 1e-12);
        assert_eq!(q[(0, 1)], 0.0);
        assert!((q - q.transpose()).norm() < 1e-15);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let cfg = KalmanConfig::default();
        let p = Some(P2::new(0.0, 0.0));
        assert_eq!(
            smooth_track(&[0.0], &[p, p], &cfg),
            Err(KalmanError::LengthMismatch {
                times: 1,
                positions: 2
            })
        );
        assert_eq!(
            smooth_track(&[0.0, 1.0], &[None, None], &cfg),
            Err(KalmanError::NoSamples)
        );
        assert!(matches!(
            smooth_track(&[0.0, 0.0], &[p, p], &cfg),
            Err(KalmanError::TimeNotIncreasing { index: 1, .. })
        ));
        let bad = KalmanConfig {
            jerk_psd: -1.0,
            ..cfg
        };
        assert!(matches!(
            smooth_track(&[0.0], &[p], &bad),
            Err(KalmanError::BadConfig {
                field: "jerk_psd",
                ..
            })
        ));
        let msg = KalmanError::BadConfig {
            field: "jerk_psd",
            value: -1.0,
        }
        .to_string();
        assert!(msg.contains("jerk_psd") && msg.contains("> 0"), "{msg}");
    }

    #[test]
    fn a_single_sample_gives_a_standing_agent() {
        let s = smooth_track(
            &[0.0, 0.1, 0.2],
            &[None, Some(P2::new(3.0, 4.0)), None],
            &KalmanConfig::default(),
        )
        .unwrap();
        for i in 0..3 {
            assert!((s.position[i] - P2::new(3.0, 4.0)).norm() < 1e-9);
            assert!(s.velocity[i].norm() < 1e-9);
        }
        assert_eq!(s.observed, vec![false, true, false]);
    }
}
