//! What every baseline needs from a scene: an agent's smoothed state at the
//! present step, and checks on the request.

use crate::kalman::{KalmanConfig, Smoothed, smooth_states};
use trafficloop_core::geom::heading_of;
use trafficloop_core::{
    AgentId, AgentKind, AgentState, ForecastError, ForecastRequest, P2, Scene, Track, V2,
};

/// Below this speed (m/s) the velocity direction is noise: the agent's own
/// heading is used instead.
pub const MIN_HEADING_SPEED: f64 = 0.5;

/// An agent at the present step, after Kalman smoothing of its observed history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Present {
    /// Agent id.
    pub id: AgentId,
    /// Agent kind.
    pub kind: AgentKind,
    /// Smoothed position (m).
    pub position: P2,
    /// Smoothed velocity (m/s).
    pub velocity: V2,
    /// Smoothed acceleration (m/s^2).
    pub acceleration: V2,
    /// Direction of travel (rad): of the velocity when moving, else the
    /// heading of the last valid observed state.
    pub heading: f64,
    /// Smoothed speed (m/s).
    pub speed: f64,
}

impl Present {
    /// Yaw rate (rad/s) implied by velocity and acceleration; 0 when slow.
    pub fn yaw_rate(&self) -> f64 {
        if self.speed < MIN_HEADING_SPEED {
            return 0.0;
        }
        let (v, a) = (self.velocity, self.acceleration);
        (v.x * a.y - v.y * a.x) / (self.speed * self.speed)
    }
}

/// Rejects requests no baseline can answer (zero horizon or zero modes).
pub fn check_request(request: &ForecastRequest<'_>) -> Result<(), ForecastError> {
    if request.horizon == 0 {
        return Err(ForecastError::BadInput(
            "forecast horizon is 0 steps; ask for at least 1".into(),
        ));
    }
    if request.modes == 0 {
        return Err(ForecastError::BadInput(
            "forecast modes is 0; ask for at least 1".into(),
        ));
    }
    if !(request.scene.dt.is_finite() && request.scene.dt > 0.0) {
        return Err(ForecastError::BadInput(format!(
            "scene {}: step length dt = {} s; it must be > 0",
            request.scene.id, request.scene.dt
        )));
    }
    Ok(())
}

/// The track of `id` in `scene`, or a clear error.
pub fn track_of(scene: &Scene, id: AgentId) -> Result<&Track, ForecastError> {
    scene
        .track(id)
        .ok_or_else(|| ForecastError::BadInput(format!("agent {id} is not in scene {}", scene.id)))
}

/// Smooths the observed part of `id`'s track and returns its present state.
pub fn present_state(
    scene: &Scene,
    id: AgentId,
    kalman: &KalmanConfig,
) -> Result<Present, ForecastError> {
    let track = track_of(scene, id)?;
    let obs = &track.states[..scene.obs_steps.min(track.states.len())];
    let last = Present::last_observed(track, scene.obs_steps).ok_or_else(|| {
        ForecastError::BadInput(format!(
            "agent {id} has no valid observed state in scene {}",
            scene.id
        ))
    })?;
    let sm = smooth_states(obs, scene.dt, kalman)
        .map_err(|e| ForecastError::BadInput(format!("scene {}, agent {id}: {e}", scene.id)))?;
    Ok(Present::from_smoothed(track, last, &sm))
}

impl Present {
    /// The present state of `track` from its smoothed observed window `sm`
    /// (whose last step is the present) and its last valid observed state.
    pub fn from_smoothed(track: &Track, last: &AgentState, sm: &Smoothed) -> Self {
        let i = sm.len() - 1;
        let velocity = sm.velocity[i];
        let speed = velocity.norm();
        let heading = if speed >= MIN_HEADING_SPEED {
            heading_of(&velocity)
        } else {
            last.heading
        };
        Self {
            id: track.id,
            kind: track.kind,
            position: sm.position[i],
            velocity,
            acceleration: sm.acceleration[i],
            heading,
            speed,
        }
    }

    /// The last valid state among the first `obs_steps` of `track`.
    pub fn last_observed(track: &Track, obs_steps: usize) -> Option<&AgentState> {
        track.states[..obs_steps.min(track.states.len())]
            .iter()
            .rev()
            .find(|s| s.valid)
    }
}

/// Positions at future steps 1..=horizon moving from `start` with constant `velocity`.
pub fn constant_velocity(start: P2, velocity: V2, dt: f64, horizon: usize) -> Vec<P2> {
    (1..=horizon)
        .map(|t| start + velocity * (t as f64 * dt))
        .collect()
}
