//! Order-independent exact sums, so accumulators merged in any order (one
//! per parallel scenario, combined as they finish) give bit-identical totals.
//!
//! Floating-point addition is not associative: `(a + b) + c` and
//! `a + (b + c)` can differ in the last bit, so summing f64 values in merge
//! order would make a suite's numbers depend on which scenario finished
//! first. [`ExactSum`] instead rounds each added value once to a multiple of
//! 2^-40 (about 9.1e-13; far below any metric's meaning) and adds the
//! resulting integers in an `i128`. Integer addition is associative and
//! commutative, so every order of `add` and `merge` gives the same integer,
//! and [`ExactSum::value`] converts it to f64 the same way every time.
//! The range is ±2^87 (about 1.5e26): with coordinates capped at 1e9 m, no
//! run can reach it; beyond it the sum saturates instead of wrapping.

use serde::{Deserialize, Serialize};

/// Fractional bits of the fixed-point representation.
const FRAC_BITS: i32 = 40;
/// 2^FRAC_BITS.
const SCALE: f64 = (1u64 << FRAC_BITS) as f64;

/// An exact, mergeable sum of f64 values (fixed point, 2^-40 resolution).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ExactSum {
    units: i128,
}

impl ExactSum {
    /// Adds a finite value (rounded once to the 2^-40 grid, half to even).
    pub fn add(&mut self, v: f64) {
        let q = (v * SCALE).round_ties_even() as i128;
        self.units = self.units.saturating_add(q);
    }

    /// Adds another sum; exact and order-independent.
    pub fn merge(&mut self, other: &ExactSum) {
        self.units = self.units.saturating_add(other.units);
    }

    /// The sum as f64.
    pub fn value(&self) -> f64 {
        self.units as f64 / SCALE
    }

    /// Mean over `n` values, `None` when `n == 0`.
    pub fn mean(&self, n: u64) -> Option<f64> {
        (n > 0).then(|| self.value() / n as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_order_does_not_change_the_bits() {
        // Values whose f64 sum depends on the order.
        let vals = [1e8, 1e-8, -1e8, 3.3, 1e-9, 7.77, 0.1, 0.2];
        let mut forward = ExactSum::default();
        vals.iter().for_each(|v| forward.add(*v));
        let mut backward = ExactSum::default();
        vals.iter().rev().for_each(|v| backward.add(*v));
        let (mut a, mut b) = (ExactSum::default(), ExactSum::default());
        vals[..3].iter().for_each(|v| a.add(*v));
        vals[3..].iter().for_each(|v| b.add(*v));
        b.merge(&a);
        assert_eq!(forward, backward);
        assert_eq!(forward, b);
        let plain: f64 = vals.iter().sum();
        assert!((forward.value() - plain).abs() < 1e-8);
    }

    #[test]
    fn mean_of_nothing_is_none() {
        assert_eq!(ExactSum::default().mean(0), None);
        let mut s = ExactSum::default();
        s.add(1.5);
        s.add(2.5);
        assert_eq!(s.mean(2), Some(2.0));
    }
}
