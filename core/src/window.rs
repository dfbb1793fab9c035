//! Forecasting windows: how many observed and future steps a scene holds.

/// Observed + future steps of one scene, at the simulation step (0.1 s).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// History steps, the present (last observed) step included.
    pub obs_steps: usize,
    /// Future steps to forecast.
    pub fut_steps: usize,
}

impl Window {
    /// Argoverse 1 forecasting: 2 s observed + 3 s future at 10 Hz.
    pub const AV1: Window = Window {
        obs_steps: 20,
        fut_steps: 30,
    };
    /// Argoverse 2 motion forecasting: 5 s observed + 6 s future at 10 Hz.
    pub const AV2: Window = Window {
        obs_steps: 50,
        fut_steps: 60,
    };

    /// Total steps.
    pub fn len(&self) -> usize {
        self.obs_steps + self.fut_steps
    }

    /// A window always has steps; kept for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Parses `av1` or `av2` (the `--window` values of `trafficloop generate`).
    pub fn parse(name: &str) -> Option<Window> {
        match name {
            "av1" => Some(Window::AV1),
            "av2" => Some(Window::AV2),
            _ => None,
        }
    }
}
