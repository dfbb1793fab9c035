//! Scenario oversampling (`train.oversample`, ours): which training scenes
//! an epoch visits, and how often. The corpus holds every scenario in equal
//! measure of scenes, but a rare geometry (the S-curve, roundabouts) gives
//! few of the steps the network learns curvature from; repeating its scenes
//! spends more steps there without changing the data on disk.

use std::collections::BTreeMap;
use trafficloop_core::Scene;
use trafficloop_core::run_id::scenario_of;

/// The indices into `train` one epoch visits before shuffling: every scene
/// once, and the scenes of each scenario named in `factors` that many times
/// in all, in scene order. Errors name a factor whose scenario has no
/// training scene (a typo would otherwise silently oversample nothing).
pub fn epoch_pool(
    train: &[Scene],
    factors: &BTreeMap<String, usize>,
) -> Result<Vec<usize>, String> {
    let names: Vec<&str> = train
        .iter()
        .map(|s| scenario_of(&s.id).unwrap_or(&s.id))
        .collect();
    if let Some(missing) = factors.keys().find(|f| !names.contains(&f.as_str())) {
        let mut present = names.clone();
        present.sort_unstable();
        present.dedup();
        return Err(format!(
            "train.oversample names scenario {missing:?}, which no training scene comes from; the training scenes come from: {}",
            present.join(", ")
        ));
    }
    Ok(names
        .iter()
        .enumerate()
        .flat_map(|(k, name)| std::iter::repeat_n(k, factors.get(*name).copied().unwrap_or(1)))
        .collect())
}
