//! Parameter checking shared by the generators, and the signal-timing block
//! that every junction generator accepts.

use super::network::SignalTiming;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

/// A generator parameter out of range: the field (relative to `[map]`) and
/// what is allowed.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// Dotted field path below `map`, e.g. `lanes` or `signals.amber_s`.
    pub field: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl ParamError {
    /// An error on `field`.
    pub fn new(field: &str, message: impl Into<String>) -> Self {
        Self {
            field: field.to_string(),
            message: message.into(),
        }
    }
}

/// Checks `lo <= v <= hi`.
pub fn range(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            format!("must be between {lo} and {hi}, got {v}"),
        ))
    }
}

/// Checks `lo <= v <= hi` for counts.
pub fn count(field: &str, v: usize, lo: usize, hi: usize) -> Result<(), ParamError> {
    if v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            format!("must be between {lo} and {hi}, got {v}"),
        ))
    }
}

/// Realistic vehicle lane widths (m).
pub const LANE_WIDTH: (f64, f64) = (3.0, 3.7);
/// Allowed speed limits for vehicle lanes (m/s): 30 km/h to 130 km/h.
pub const SPEED: (f64, f64) = (8.0, 36.0);

/// Checks a lane width and a speed limit.
pub fn lane_and_speed(width: f64, speed: f64) -> Result<(), ParamError> {
    range("lane_width", width, LANE_WIDTH.0, LANE_WIDTH.1)?;
    range("speed", speed, SPEED.0, SPEED.1)
}

/// Fixed-time signal plan (`[map.signals]`); defaults (also listed in
/// scenarios/README.md): 25 s green, 10 s protected left (only with turn
/// lanes), 3 s amber, 2 s all-red. The cycle offset of each controller is
/// drawn from the run seed.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SignalParams {
    /// Through/right green per axis (s).
    pub green_s: f64,
    /// Protected left green per axis (s), used with turn lanes.
    pub left_green_s: f64,
    /// Amber (s).
    pub amber_s: f64,
    /// All-red clearance (s).
    pub all_red_s: f64,
}

impl Default for SignalParams {
    fn default() -> Self {
        Self {
            green_s: 25.0,
            left_green_s: 10.0,
            amber_s: 3.0,
            all_red_s: 2.0,
        }
    }
}

impl SignalParams {
    /// Checks the durations.
    pub fn validate(&self) -> Result<(), ParamError> {
        range("signals.green_s", self.green_s, 5.0, 120.0)?;
        range("signals.left_green_s", self.left_green_s, 3.0, 60.0)?;
        range("signals.amber_s", self.amber_s, 2.0, 6.0)?;
        range("signals.all_red_s", self.all_red_s, 0.0, 5.0)
    }

    /// A timing with a random cycle offset drawn from `rng`.
    pub fn timing(&self, rng: &mut impl Rng) -> SignalTiming {
        let cycle =
            2.0 * (self.green_s + self.left_green_s + 2.0 * (self.amber_s + self.all_red_s));
        SignalTiming {
            green_s: self.green_s,
            left_green_s: self.left_green_s,
            amber_s: self.amber_s,
            all_red_s: self.all_red_s,
            offset_s: rng.random_range(0.0..cycle),
        }
    }
}

/// The generator's random stream for a run seed (map variations such as
/// signal offsets and roundabout arm jitter).
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ 0x6d61_7067_656e)
}
