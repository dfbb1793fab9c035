//! Scoring an Argoverse 2 submission file (`trafficloop eval --submission`):
//! the forecasts it holds for each scene, matched and checked by
//! [`trafficloop_dataset::av2::submission`], go through the same
//! [`Scoring`] as a predictor's.

use super::{PredictorScores, Scoring};
use anyhow::Result;
use indicatif::ProgressBar;
use std::path::Path;
use trafficloop_core::Scene;
use trafficloop_dataset::av2::MatchedSubmission;

/// The name a submission's row has in the report: `submission:<file name>`.
pub fn submission_name(path: &Path) -> String {
    let file = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    format!("submission:{file}")
}

/// Scores `matched` (from `Submission::forecasts_for` on the same scenes,
/// with their whole futures) on `scenes`, whose futures may have been cut
/// to a shorter horizon ([`super::with_horizon`]): each trajectory is then
/// scored on its first `Scene::fut_steps` steps.
pub fn score_submission(
    scenes: &[Scene],
    matched: MatchedSubmission,
    name: &str,
    progress: Option<&ProgressBar>,
) -> Result<PredictorScores> {
    anyhow::ensure!(
        matched.forecasts.len() == scenes.len(),
        "{} scenes but forecasts for {}",
        scenes.len(),
        matched.forecasts.len()
    );
    let mut scoring = Scoring::new(false);
    for (scene, mut forecasts) in scenes.iter().zip(matched.forecasts) {
        for f in &mut forecasts {
            for m in &mut f.modes {
                m.truncate(scene.fut_steps);
            }
        }
        scoring.add(scene, &forecasts, name)?;
        if let Some(bar) = progress {
            bar.inc(1);
        }
    }
    Ok(scoring.finish(name))
}
