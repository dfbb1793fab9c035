//! `generator = "roundabout"`: a single-lane roundabout with 3-5 two-way
//! arms, counter-clockwise circulation (right-hand traffic), entries that
//! merge into the ring and exits that diverge from it. Arms are named
//! `arm0`, `arm1`, ... counter-clockwise from east; the seed jitters their
//! angles by up to `jitter_deg`.

use super::builder::{GeneratedMap, MapBuilder};
use super::curves::{arc, bezier};
use super::network::{CURB_GAP, MIN_TURN_SPEED, SIDEWALK_WIDTH, TURN_LATERAL_ACCEL, WALK_SPEED};
use super::params::{ParamError, count, lane_and_speed, range, rng};
use rand::Rng;
use serde::Deserialize;
use std::f64::consts::{FRAC_PI_2, TAU};
use trafficloop_core::geom::unit;
use trafficloop_core::{LaneId, LaneKind, P2};

/// Width of the circulating lane (m).
pub const RING_WIDTH: f64 = 4.5;

/// Parameters of the roundabout.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RoundaboutParams {
    /// Number of arms.
    pub arms: usize,
    /// Radius of the circulating lane's centreline (m).
    pub radius: f64,
    /// Arm length beyond the entry/exit curves (m).
    pub arm_length: f64,
    /// Arm lane width (m).
    pub lane_width: f64,
    /// Arm speed limit (m/s).
    pub speed: f64,
    /// Random perturbation of the arm angles (degrees, drawn from the seed).
    pub jitter_deg: f64,
    /// Sidewalks along the arms.
    pub sidewalks: bool,
}

impl Default for RoundaboutParams {
    fn default() -> Self {
        Self {
            arms: 4,
            radius: 18.0,
            arm_length: 100.0,
            lane_width: 3.5,
            speed: 13.9,
            jitter_deg: 8.0,
            sidewalks: true,
        }
    }
}

impl RoundaboutParams {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), ParamError> {
        count("arms", self.arms, 3, 5)?;
        range("radius", self.radius, 12.0, 40.0)?;
        range("arm_length", self.arm_length, 40.0, 1000.0)?;
        lane_and_speed(self.lane_width, self.speed)?;
        range("jitter_deg", self.jitter_deg, 0.0, 15.0)
    }

    /// Builds the map.
    pub fn generate(&self, seed: u64) -> Result<GeneratedMap, ParamError> {
        let mut rng = rng(seed);
        let n = self.arms;
        let r = self.radius;
        let w = self.lane_width;
        let thetas: Vec<f64> = (0..n)
            .map(|k| {
                let j = if self.jitter_deg > 0.0 {
                    rng.random_range(-self.jitter_deg..=self.jitter_deg)
                } else {
                    0.0
                };
                TAU * k as f64 / n as f64 + j.to_radians()
            })
            .collect();
        let min_gap = (0..n)
            .map(|k| (thetas[(k + 1) % n] - thetas[k]).rem_euclid(TAU))
            .fold(f64::INFINITY, f64::min);
        // Entry/exit points sit `delta` either side of each arm on the ring.
        let delta = ((w + 6.0) / r).min(0.3 * min_gap);
        let flare = 12.0 + w;
        let ring_speed = (TURN_LATERAL_ACCEL * r)
            .sqrt()
            .clamp(MIN_TURN_SPEED, self.speed);
        let mut b = MapBuilder::new("roundabout");
        let mut entries = Vec::new();
        let mut exits = Vec::new();
        for (k, th) in thetas.iter().enumerate() {
            let side = unit(th + FRAC_PI_2) * (w / 2.0);
            let (near, far) = (
                unit(*th) * (r + flare),
                unit(*th) * (r + flare + self.arm_length),
            );
            let inbound = b.lane(
                vec![P2::from(far + side), P2::from(near + side)],
                w,
                self.speed,
                LaneKind::Vehicle,
                false,
            );
            let outbound = b.lane(
                vec![P2::from(near - side), P2::from(far - side)],
                w,
                self.speed,
                LaneKind::Vehicle,
                false,
            );
            let name = format!("arm{k}");
            b.entry(&name, &[inbound]);
            b.exit(&name, &[outbound]);
            entries.push(inbound);
            exits.push(outbound);
            if self.sidewalks {
                let off = unit(th + FRAC_PI_2) * (w + CURB_GAP + SIDEWALK_WIDTH / 2.0);
                b.lane(
                    vec![P2::from(far + off), P2::from(near + off)],
                    SIDEWALK_WIDTH,
                    WALK_SPEED,
                    LaneKind::Sidewalk,
                    false,
                );
                b.lane(
                    vec![P2::from(near - off), P2::from(far - off)],
                    SIDEWALK_WIDTH,
                    WALK_SPEED,
                    LaneKind::Sidewalk,
                    false,
                );
            }
        }
        // Ring segments: exit point x_k -> entry point e_k (past arm k), then
        // e_k -> x_{k+1}.
        let ring = |b: &mut MapBuilder, a0: f64, a1: f64| {
            let a1 = if a1 <= a0 { a1 + TAU } else { a1 };
            b.lane(
                arc(P2::origin(), r, a0, a1),
                RING_WIDTH,
                ring_speed,
                LaneKind::Vehicle,
                true,
            )
        };
        let past: Vec<LaneId> = thetas
            .iter()
            .map(|th| ring(&mut b, th - delta, th + delta))
            .collect();
        let between: Vec<LaneId> = (0..n)
            .map(|k| ring(&mut b, thetas[k] + delta, thetas[(k + 1) % n] - delta))
            .collect();
        for k in 0..n {
            b.link(past[k], between[k]);
            b.link(between[k], past[(k + 1) % n]);
            let (p0, h0) = b.end_of(entries[k]);
            let (p3, h3) = b.start_of(between[k]);
            let entry = b.lane(
                bezier(p0, h0, p3, h3),
                w,
                ring_speed,
                LaneKind::Vehicle,
                true,
            );
            b.link(entries[k], entry);
            b.link(entry, between[k]);
            let (p0, h0) = b.start_of(past[k]);
            let (p3, h3) = b.start_of(exits[k]);
            let exit = b.lane(
                bezier(p0, h0, p3, h3),
                w,
                ring_speed,
                LaneKind::Vehicle,
                true,
            );
            let pred = between[(k + n - 1) % n];
            b.link(pred, exit);
            b.link(exit, exits[k]);
        }
        Ok(b.finish())
    }
}
