//! Where a scenario run sits in a suite's `[sweep]`: the value each swept
//! parameter took, so that reports can show a metric as a function of it.

use serde::{Deserialize, Serialize};

/// The value one swept parameter took in a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepValue {
    /// The scenario field swept, as a dotted path (`drivers.time_headway`).
    pub parameter: String,
    /// The value, as written in the suite (`1.5`, `[0.9, 1.1]`).
    pub value: String,
    /// The value as a number, where it is one (for ordering and plots).
    pub number: Option<f64>,
    /// Whether it is the value the scenario has without the sweep (its
    /// file's, else the default): the in-distribution point.
    pub in_distribution: bool,
}
