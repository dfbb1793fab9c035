//! Builds a rerun recording from a [`ScenarioLog`]: one recording (store) per
//! scenario run; a file with several scenario runs is one RRD stream holding
//! several recordings, which the viewer lists side by side.

mod agents;
mod forecasts;
mod map;
mod misc;

pub use agents::{arrow_length, footprint};

use crate::VizError;
use crate::layout;
use crate::rrd::RecordingBuilder;
use rerun::components::Color;
use rerun::external::re_log_encoding::Encoder;
use rerun::{EntityPath, RecordingInfo, Transform3D};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use trafficloop_core::P2;
use trafficloop_rundir::RunDirError;
use trafficloop_rundir::log::ScenarioLog;

/// World point to rerun's f32 position.
pub(crate) fn pt(p: &P2) -> [f32; 2] {
    [p.x as f32, p.y as f32]
}

/// Style colour to a rerun component.
pub(crate) fn color(c: crate::style::Rgba) -> Color {
    Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])
}

/// The recording id of a scenario run: derived from its name and seed only,
/// so the same run always gets the same id (and rebuilt recordings merge
/// with, or compare against, the live one).
pub fn recording_id(name: &str, seed: u64) -> String {
    format!("{name}-seed{seed}")
}

fn build(log: &ScenarioLog<'_>) -> Result<RecordingBuilder, VizError> {
    log.validate()?;
    let mut b = RecordingBuilder::new(log.dt);
    b.log_static(
        EntityPath::properties(),
        &RecordingInfo::new().with_name(log.name),
    );
    for root in layout::SPATIAL_ROOTS {
        b.log_static(
            layout::path(&[root]),
            &Transform3D::from_scale([1.0f32, -1.0, 1.0]),
        );
    }
    map::log_map(&mut b, log.map);
    map::log_signals(&mut b, log.map, log.signals);
    let mut tracks: Vec<&trafficloop_core::Track> = log.tracks.iter().collect();
    tracks.sort_by_key(|t| t.id);
    for t in tracks {
        agents::log_track(&mut b, t, log.history_steps, log.future_steps);
    }
    forecasts::log_forecasts(&mut b, log.tracks, log.forecasts);
    misc::log_ego_plans(&mut b, log.ego_plans);
    misc::log_events(&mut b, log.events);
    misc::log_series(&mut b, log.metric_series);
    Ok(b)
}

/// Writes a recording file scenario by scenario: one rerun recording (store)
/// per scenario run, all in one RRD stream. The runner creates it once,
/// calls [`RecordingWriter::add`] after each scenario (in suite order, for a
/// reproducible file) and [`RecordingWriter::finish`] at the end.
pub struct RecordingWriter {
    path: PathBuf,
    app_id: String,
    encoder: Encoder<BufWriter<File>>,
}

impl RecordingWriter {
    /// Creates (or replaces) the file `path`.
    pub fn create(path: &Path, app_id: &str) -> Result<Self, VizError> {
        let file = File::create(path).map_err(|source| RunDirError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let encoder = crate::rrd::encoder(BufWriter::new(file)).map_err(|e| at(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            app_id: app_id.to_owned(),
            encoder,
        })
    }

    /// Adds one scenario run as its own recording.
    pub fn add(&mut self, log: &ScenarioLog<'_>) -> Result<(), VizError> {
        build(log)?
            .encode_into(
                &mut self.encoder,
                &self.app_id,
                &recording_id(log.name, log.seed),
            )
            .map_err(|e| at(&self.path, e))?;
        self.encoder
            .flush_blocking()
            .map_err(|e| at(&self.path, VizError::Rerun(e.to_string())))
    }

    /// Finishes the stream and flushes the file.
    pub fn finish(mut self) -> Result<(), VizError> {
        self.encoder
            .finish()
            .map_err(|e| at(&self.path, VizError::Rerun(e.to_string())))?;
        self.encoder
            .flush_blocking()
            .map_err(|e| at(&self.path, VizError::Rerun(e.to_string())))
    }
}

/// Names the file in an encoding error.
fn at(path: &Path, e: VizError) -> VizError {
    match e {
        VizError::Rerun(m) => VizError::Rerun(format!("{}: {m}", path.display())),
        other => other,
    }
}

/// Encodes one scenario run as a complete RRD stream in memory
/// (deterministic: the same log gives the same bytes, with no clock or
/// random ids inside).
pub fn encode_scenario(app_id: &str, log: &ScenarioLog<'_>) -> Result<Vec<u8>, VizError> {
    let b = build(log)?;
    let mut encoder = crate::rrd::encoder(Vec::new())?;
    b.encode_into(&mut encoder, app_id, &recording_id(log.name, log.seed))?;
    encoder
        .finish()
        .map_err(|e| VizError::Rerun(e.to_string()))?;
    encoder
        .into_inner()
        .map_err(|e| VizError::Rerun(e.to_string()))
}

/// Writes `scenarios` to `path` (replacing it): one recording per scenario,
/// in the order given.
pub fn write_recording(
    path: &Path,
    app_id: &str,
    scenarios: &[ScenarioLog<'_>],
) -> Result<(), VizError> {
    let mut w = RecordingWriter::create(path, app_id)?;
    for s in scenarios {
        w.add(s)?;
    }
    w.finish()
}
