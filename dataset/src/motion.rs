//! Motion quantities readers must estimate when a format does not store them.

use trafficloop_core::{AgentState, V2};

/// Accelerations by central differences of valid velocities (one-sided at
/// gaps and ends, zero for an isolated state).
pub fn fill_accelerations(states: &mut [AgentState], dt: f64) {
    let v: Vec<Option<V2>> = states
        .iter()
        .map(|s| s.valid.then_some(s.velocity))
        .collect();
    for i in 0..states.len() {
        let Some(vi) = v[i] else { continue };
        let prev = i.checked_sub(1).and_then(|j| v[j]);
        let next = v.get(i + 1).copied().flatten();
        states[i].acceleration = match (prev, next) {
            (Some(p), Some(n)) => (n - p) / (2.0 * dt),
            (None, Some(n)) => (n - vi) / dt,
            (Some(p), None) => (vi - p) / dt,
            (None, None) => V2::zeros(),
        };
    }
}

/// Curvature (1/m) of the path at a state, `|v x a| / |v|^3`, or `None`
/// below 1 m/s where it is dominated by noise.
pub fn curvature(s: &AgentState) -> Option<f64> {
    let v = s.speed();
    (v >= 1.0).then(|| {
        (s.velocity.x * s.acceleration.y - s.velocity.y * s.acceleration.x).abs() / (v * v * v)
    })
}
