//! Constant velocity with K heading/speed samples: a deterministic spread of
//! constant-velocity hypotheses around the smoothed present velocity.

use super::history::{check_request, constant_velocity, present_state};
use crate::kalman::KalmanConfig;
use serde::{Deserialize, Serialize};
use trafficloop_core::geom::unit;
use trafficloop_core::{Forecast, ForecastError, ForecastRequest, Forecaster};

/// Spread of the samples. Mode 0 is plain constant velocity; the other K-1
/// modes sit on a ring of `ring_radius` standard deviations in the
/// (heading, speed) plane, evenly spaced and starting on the speed-up axis so
/// that left and right heading offsets come in mirror pairs. Probabilities
/// are the Gaussian density at each sample, normalised.
///
/// Defaults: a heading standard deviation of 0.15 rad (about 9 degrees,
/// the spread of a 3-second constant-velocity forecast's heading error on
/// urban traffic) widened by 0.5 rad·m/s / speed for slow agents, whose
/// direction is unsure; a speed standard deviation of 20 % of the speed plus
/// 0.5 m/s (a stopped agent may pull away); ring at 1.5 standard deviations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SampleSpread {
    /// Heading standard deviation at high speed (rad).
    pub heading_std: f64,
    /// Extra heading standard deviation times speed (rad·m/s): adds
    /// `heading_std_slow / speed`, capped at pi/2 in total.
    pub heading_std_slow: f64,
    /// Speed standard deviation as a fraction of the speed.
    pub speed_std_rel: f64,
    /// Speed standard deviation floor (m/s).
    pub speed_std_abs: f64,
    /// Distance of the outer samples from the centre, in standard deviations.
    pub ring_radius: f64,
}

impl Default for SampleSpread {
    fn default() -> Self {
        Self {
            heading_std: 0.15,
            heading_std_slow: 0.5,
            speed_std_rel: 0.2,
            speed_std_abs: 0.5,
            ring_radius: 1.5,
        }
    }
}

/// Standardised (heading, speed) offsets and their normalised probabilities
/// for `k` modes (the centre first, then the ring).
pub fn sample_pattern(k: usize, ring_radius: f64) -> (Vec<(f64, f64)>, Vec<f64>) {
    let mut offsets = vec![(0.0, 0.0)];
    let ring = k.saturating_sub(1);
    for j in 0..ring {
        let angle = std::f64::consts::FRAC_PI_2 + std::f64::consts::TAU * j as f64 / ring as f64;
        offsets.push((ring_radius * angle.cos(), ring_radius * angle.sin()));
    }
    let density: Vec<f64> = offsets
        .iter()
        .map(|(a, b)| (-(a * a + b * b) / 2.0).exp())
        .collect();
    let total: f64 = density.iter().sum();
    (offsets, density.iter().map(|d| d / total).collect())
}

/// The sampled constant-velocity baseline (`cv-samples`).
#[derive(Debug, Clone, Default)]
pub struct CvSamples {
    /// Smoother applied to the observed history.
    pub kalman: KalmanConfig,
    /// Most modes produced (the request may ask for fewer).
    pub modes: usize,
    /// Spread of the samples.
    pub spread: SampleSpread,
}

impl CvSamples {
    /// A sampled constant-velocity forecaster producing up to `modes` modes.
    pub fn new(kalman: KalmanConfig, modes: usize) -> Self {
        Self {
            kalman,
            modes,
            spread: SampleSpread::default(),
        }
    }
}

impl Forecaster for CvSamples {
    fn name(&self) -> &str {
        "cv-samples"
    }

    fn forecast(&mut self, request: &ForecastRequest<'_>) -> Result<Vec<Forecast>, ForecastError> {
        check_request(request)?;
        let k = request.modes.min(self.modes.max(1));
        let (offsets, probabilities) = sample_pattern(k, self.spread.ring_radius);
        let sp = self.spread;
        let scene = request.scene;
        request
            .targets
            .iter()
            .map(|&id| {
                let now = present_state(scene, id, &self.kalman)?;
                let heading_std = (sp.heading_std + sp.heading_std_slow / now.speed.max(1e-3))
                    .min(std::f64::consts::FRAC_PI_2);
                let speed_std = sp.speed_std_rel * now.speed + sp.speed_std_abs;
                let modes = offsets
                    .iter()
                    .enumerate()
                    .map(|(i, (dh, dv))| {
                        if i == 0 {
                            // The centre is exactly the smoothed velocity.
                            return constant_velocity(
                                now.position,
                                now.velocity,
                                scene.dt,
                                request.horizon,
                            );
                        }
                        let speed = (now.speed + dv * speed_std).max(0.0);
                        let v = unit(now.heading + dh * heading_std) * speed;
                        constant_velocity(now.position, v, scene.dt, request.horizon)
                    })
                    .collect();
                Ok(Forecast {
                    agent: id,
                    modes,
                    probabilities: probabilities.clone(),
                    std_devs: None,
                })
            })
            .collect()
    }
}
