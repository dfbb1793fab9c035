//! Displacement errors of one trajectory against the ground truth, over a
//! chosen set of future steps (all of them for a complete future, the valid
//! ones for a partial future).

use trafficloop_core::P2;

/// Average and final displacement error of one trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Displacement {
    /// Mean Euclidean error over the steps.
    pub ade: f64,
    /// Euclidean error at the last of the steps.
    pub fde: f64,
}

/// Errors of `mode` against `gt` over `steps` (ascending, non-empty future
/// step indices): ADE is the mean over them, FDE the error at the last one —
/// av2's `compute_ade`/`compute_fde` applied to `mode[steps]`, `gt[steps]`.
pub fn displacement(mode: &[P2], gt: &[P2], steps: &[usize]) -> Displacement {
    let mut sum = 0.0;
    let mut last = 0.0;
    for &t in steps {
        let (dx, dy) = (mode[t].x - gt[t].x, mode[t].y - gt[t].y);
        last = (dx * dx + dy * dy).sqrt();
        sum += last;
    }
    Displacement {
        ade: sum / steps.len() as f64,
        fde: last,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ade_is_the_mean_and_fde_the_last_error() {
        let gt: Vec<P2> = (0..4).map(|i| P2::new(i as f64, 0.0)).collect();
        let mode: Vec<P2> = (0..4).map(|i| P2::new(i as f64, i as f64)).collect();
        let d = displacement(&mode, &gt, &[0, 1, 2, 3]);
        assert!((d.ade - 1.5).abs() < 1e-15);
        assert_eq!(d.fde, 3.0);
        let d = displacement(&mode, &gt, &[1, 2]);
        assert!((d.ade - 1.5).abs() < 1e-15);
        assert_eq!(d.fde, 2.0);
    }
}
