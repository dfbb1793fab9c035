//! One Triple Recurrent Cell step on host buffers.

use super::cell::trc_cell;
use super::dense::{Dense, Layout};
use burn::nn::Linear;

/// Host weights of a `Trc` (`nn::trc`).
#[derive(Debug, Clone)]
pub struct HostTrc {
    h_proj: Dense,
    s_proj: Dense,
    p_proj: Dense,
    hidden: usize,
}

impl HostTrc {
    /// Copies the cell's weights (its `h_proj`, `s_proj` and `p_proj` and
    /// hidden size) to the host.
    pub fn new(h_proj: &Linear, s_proj: &Linear, p_proj: &Linear, hidden: usize) -> Self {
        Self {
            h_proj: Dense::from_linear(h_proj),
            s_proj: Dense::from_linear(s_proj),
            p_proj: Dense::from_linear(p_proj),
            hidden,
        }
    }

    /// Size of the mixture-parameter input `p`.
    pub fn params(&self) -> usize {
        self.p_proj.d_in
    }

    /// `(h [N,H], s [N,S] or None, p [N,P])` with `c` `[N,H]` updated in
    /// place -> `h_new` `[N,H]`, the equations of `Trc::forward`. `gates`
    /// (`[N, 5H]`) is scratch: `H1..H5 h` + biases, `S1..S3 s` added into
    /// its first 3H columns and `P1 P2 p` into its last 2H.
    pub fn step(
        &self,
        h: &[f32],
        s: Option<&[f32]>,
        p: &[f32],
        c: &mut [f32],
        gates: &mut Vec<f32>,
        h_new: &mut [f32],
    ) {
        let d = self.hidden;
        let rows = c.len() / d.max(1);
        gates.resize(rows * 5 * d, 0.0);
        self.h_proj
            .apply(h, gates, Layout::dense(rows, 5 * d), false);
        let block = |cols| Layout::block(rows, cols, 5 * d);
        if let Some(s) = s {
            self.s_proj.apply(s, gates, block(3 * d), true);
        }
        self.p_proj
            .apply(p, &mut gates[3 * d..], block(2 * d), true);
        trc_cell(d, gates, c, h_new);
    }
}
