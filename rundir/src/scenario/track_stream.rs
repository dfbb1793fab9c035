//! `tracks.parquet` of a run that keeps only recent steps in memory. The
//! run hands over the older states as they age, a piece per agent
//! ([`trafficloop_core::TrackRecorder::drain_before`]); the pieces go to a
//! spill file in the run's folder as they come, with an index of where
//! each agent's pieces lie. At the end the table is written in its order
//! (agent, then step) by reading the pieces back agent by agent, and the
//! spill is removed. Memory holds the index (a few numbers per piece) and
//! one row group, never the run.

use super::tracks::TracksWriter;
use crate::RunDirError;
use crate::layout::TRACKS_SPILL as SPILL;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use trafficloop_core::{AgentId, Track};

/// Steps a finished stream covered: the first and the last step of any
/// state, `None` when no state was recorded.
pub type StepSpan = Option<(u64, u64)>;

/// The tracks of one run on their way to `tracks.parquet`.
pub struct TrackStream {
    scenario: String,
    dir: PathBuf,
    spill: BufWriter<File>,
    written: u64,
    /// Byte offset and length of every piece, per agent in the order given.
    pieces: BTreeMap<AgentId, Vec<(u64, usize)>>,
    span: StepSpan,
}

impl TrackStream {
    /// Starts the tracks of scenario run `scenario` in the run folder `dir`.
    pub fn create(dir: &Path, scenario: &str) -> Result<Self, RunDirError> {
        let path = dir.join(SPILL);
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(&path)
            .map_err(|e| RunDirError::io(&path, e))?;
        Ok(Self {
            scenario: scenario.to_owned(),
            dir: dir.to_owned(),
            spill: BufWriter::with_capacity(1 << 20, file),
            written: 0,
            pieces: BTreeMap::new(),
            span: None,
        })
    }

    /// Adds `pieces`, each continuing the previous piece of its agent.
    pub fn push(&mut self, pieces: Vec<Track>) -> Result<(), RunDirError> {
        let path = self.dir.join(SPILL);
        for p in pieces.iter().filter(|p| !p.states.is_empty()) {
            let bytes = postcard::to_allocvec(p)
                .map_err(|e| RunDirError::bad_file(&path, format!("encoding a track: {e}")))?;
            self.spill
                .write_all(&bytes)
                .map_err(|e| RunDirError::io(&path, e))?;
            self.pieces
                .entry(p.id)
                .or_default()
                .push((self.written, bytes.len()));
            self.written += bytes.len() as u64;
            let (first, last) = (p.start_step, p.end_step());
            self.span = Some(match self.span {
                Some((a, b)) => (a.min(first), b.max(last)),
                None => (first, last),
            });
        }
        Ok(())
    }

    /// Writes `tracks.parquet` into the run folder and removes the spill;
    /// gives the steps covered.
    pub fn finish(self) -> Result<StepSpan, RunDirError> {
        let spill_path = self.dir.join(SPILL);
        let mut file = self
            .spill
            .into_inner()
            .map_err(|e| RunDirError::io(&spill_path, e.into_error()))?;
        let out = self.dir.join(crate::layout::TRACKS);
        let mut writer = TracksWriter::create(&out, &self.scenario)?;
        let mut buf = Vec::new();
        for places in self.pieces.values() {
            for &(offset, len) in places {
                buf.resize(len, 0);
                file.seek(SeekFrom::Start(offset))
                    .and_then(|_| file.read_exact(&mut buf))
                    .map_err(|e| RunDirError::io(&spill_path, e))?;
                let piece: Track = postcard::from_bytes(&buf).map_err(|e| {
                    RunDirError::bad_file(&spill_path, format!("decoding a track: {e}"))
                })?;
                writer.push(&piece)?;
            }
        }
        writer.close()?;
        drop(file);
        std::fs::remove_file(&spill_path).map_err(|e| RunDirError::io(&spill_path, e))?;
        Ok(self.span)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{read_tracks, write_tracks};
    use trafficloop_core::{AgentKind, AgentState, TrackRecorder};

    /// Three agents over 300 steps, one leaving and coming back, drained
    /// every 7 steps: the streamed file has the bytes of the file written
    /// from the whole recording, and the spill is gone.
    #[test]
    fn a_streamed_table_has_the_bytes_of_one_written_whole() {
        let dir = tempfile::tempdir().unwrap();
        let mut full = TrackRecorder::new();
        let mut windowed = TrackRecorder::new();
        let mut stream = TrackStream::create(dir.path(), "s").unwrap();
        for step in 0..300u64 {
            let present: Vec<AgentState> = (0..3u32)
                .filter(|&i| i != 1 || !(100..140).contains(&step))
                .filter(|&i| i != 2 || step >= 50)
                .map(|i| {
                    let mut a = AgentState::invalid(AgentId(i), AgentKind::Cyclist);
                    a.valid = true;
                    a.position.x = step as f64 * 0.1 + i as f64;
                    a
                })
                .collect();
            full.record(step, &present);
            windowed.record(step, &present);
            if step % 7 == 0 && step > 20 {
                stream.push(windowed.drain_before(step - 20)).unwrap();
            }
        }
        stream.push(windowed.drain_before(u64::MAX)).unwrap();
        assert_eq!(stream.finish().unwrap(), Some((0, 299)));
        let whole = dir.path().join("whole.parquet");
        let tracks = full.into_tracks();
        write_tracks(&whole, "s", &tracks).unwrap();
        let streamed = dir.path().join(crate::layout::TRACKS);
        assert_eq!(
            std::fs::read(&streamed).unwrap(),
            std::fs::read(&whole).unwrap()
        );
        assert_eq!(read_tracks(&streamed).unwrap(), tracks);
        assert!(!dir.path().join(SPILL).exists());
    }
}
