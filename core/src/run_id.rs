//! The names of scenario runs and of the scenes cut from them: one spelling,
//! used for run folders, dataset scene ids and the summary's links.
//!
//! A run is `{scenario}__seed{seed}`, and `{scenario}__seed{seed}__{predictor}`
//! when the run belongs to one predictor (a scenario with an ego, whose
//! traffic depends on that predictor's plans). A scene of a run is
//! `{run}_{first_step:06}`, the window's first step zero-padded so that ids
//! sort in time order.

use std::fmt;

/// What separates the scenario name from the seed.
const SEED: &str = "__seed";

/// The identity of one scenario run.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RunId {
    /// The scenario's name (a single safe path component, see the scenario
    /// checks).
    pub scenario: String,
    /// The run's seed.
    pub seed: u64,
    /// The predictor the run belongs to, in its file-safe form; `None` for
    /// runs shared by every predictor.
    pub predictor: Option<String>,
}

impl RunId {
    /// The run of `scenario` with `seed`, shared by every predictor.
    pub fn new(scenario: impl Into<String>, seed: u64) -> RunId {
        RunId {
            scenario: scenario.into(),
            seed,
            predictor: None,
        }
    }

    /// This run, owned by one predictor (`predictor` already file-safe).
    pub fn for_predictor(mut self, predictor: impl Into<String>) -> RunId {
        self.predictor = Some(predictor.into());
        self
    }

    /// The id of this run's scene whose window starts at `first_step`.
    pub fn scene(&self, first_step: u64) -> String {
        format!("{self}_{first_step:06}")
    }
}

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{SEED}{}", self.scenario, self.seed)?;
        if let Some(p) = &self.predictor {
            write!(f, "__{p}")?;
        }
        Ok(())
    }
}

/// The scenario a run name or scene id belongs to, e.g. `urban_road` of
/// `urban_road__seed9_000200`; `None` for ids made elsewhere (Argoverse
/// logs).
pub fn scenario_of(id: &str) -> Option<&str> {
    id.split_once(SEED)
        .map(|(scenario, _)| scenario)
        .filter(|s| !s.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_names_are_spelled_one_way() {
        let shared = RunId::new("urban_road", 9);
        assert_eq!(shared.to_string(), "urban_road__seed9");
        let owned = shared.clone().for_predictor("lane-follow");
        assert_eq!(owned.to_string(), "urban_road__seed9__lane-follow");
        assert_eq!(shared.scene(200), "urban_road__seed9_000200");
        assert_eq!(scenario_of(&owned.scene(7)), Some("urban_road"));
    }

    #[test]
    fn scenario_of_reads_run_names_and_scene_ids() {
        assert_eq!(scenario_of("urban_road__seed9"), Some("urban_road"));
        assert_eq!(scenario_of("urban_road__seed9_000200"), Some("urban_road"));
        assert_eq!(scenario_of("a_b__c__seed3_000001"), Some("a_b__c"));
        assert_eq!(scenario_of("0a1b2c3d-log"), None);
        assert_eq!(scenario_of("__seed3"), None);
    }
}
