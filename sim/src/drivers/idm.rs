//! Intelligent Driver Model (Treiber, Hennecke, Helbing 2000) and the
//! bookkeeping of the most restrictive constraint ahead of an agent.

use super::params::DriverParams;

/// IDM acceleration towards desired speed `v0` behind a leader at bumper
/// gap `gap` (m) approached with closing speed `dv` (own minus leader's speed).
pub(crate) fn accel(p: &DriverParams, v: f64, v0: f64, gap: f64, dv: f64) -> f64 {
    let free = free_term(p, v, v0);
    let s_star = p.min_gap + (v * p.headway + v * dv / (2.0 * (p.accel * p.decel).sqrt())).max(0.0);
    let g = gap.max(0.1);
    p.accel * (free - (s_star / g) * (s_star / g))
}

/// IDM acceleration on a free road.
pub(crate) fn free(p: &DriverParams, v: f64, v0: f64) -> f64 {
    p.accel * free_term(p, v, v0)
}

fn free_term(p: &DriverParams, v: f64, v0: f64) -> f64 {
    let r = v / v0.max(0.1);
    let rd = if p.delta == 4.0 {
        (r * r) * (r * r)
    } else {
        r.powf(p.delta)
    };
    1.0 - rd
}

/// Why an agent accelerates the way it does (for the maneuver labels).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) enum Constraint {
    /// Nothing ahead: free-road driving.
    #[default]
    Free,
    /// Following another agent.
    Leader,
    /// Stopping for a signal, a lane end or a speed limit ahead.
    Stop,
    /// Giving way at a conflict or crosswalk.
    Yield,
}

/// The tightest acceleration found so far and what imposed it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limit {
    /// Acceleration (m/s^2).
    pub accel: f64,
    /// What imposed it.
    pub why: Constraint,
    /// A yield constraint was active (even if another one was tighter).
    pub yielding: bool,
}

impl Limit {
    /// Starts from free-road acceleration.
    pub(crate) fn free(a: f64) -> Self {
        Self {
            accel: a,
            why: Constraint::Free,
            yielding: false,
        }
    }

    /// Applies an acceleration bound imposed by `why`.
    pub(crate) fn bound(&mut self, a: f64, why: Constraint) {
        if why == Constraint::Yield {
            self.yielding = true;
        }
        if a < self.accel {
            self.accel = a;
            self.why = why;
        }
    }
}
