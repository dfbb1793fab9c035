//! Native training shards: many whole [`Scene`]s (map crop, every
//! `AgentState` field, maneuver labels) in one file that loads fast.
//!
//! Layout (little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `TLSHARD\0` |
//! | 4 | format version ([`VERSION`]) |
//! | 8 | number of scenes |
//! | 8 | payload length in bytes |
//! | 4 | CRC32 (crc32fast) of the 28 bytes above and the payload |
//! | n | payload: postcard encoding of `Vec<SceneRecord>` |
//!
//! postcard writes f64 as its 8 raw bytes, so a read gives back exactly the
//! values written.

use crate::atomic::write_atomic;
use crate::error::{DatasetError, Result};
use crate::scene_record::{SceneRecord, check_scene};
use std::io::Write;
use std::path::Path;
use trafficloop_core::Scene;

/// First bytes of every shard.
pub const MAGIC: [u8; 8] = *b"TLSHARD\0";
/// Shard format version this build writes and reads.
pub const VERSION: u32 = 1;
/// File extension of shards.
pub const EXTENSION: &str = "tlshard";
const HEADER: usize = 8 + 4 + 8 + 8 + 4;

/// Writes `scenes` to a shard at `path` (atomically).
pub fn write_shard(path: &Path, scenes: &[Scene]) -> Result<()> {
    for s in scenes {
        check_scene(s).map_err(DatasetError::Invalid)?;
    }
    let records: Vec<SceneRecord> = scenes.iter().map(SceneRecord::from_scene).collect();
    let payload = postcard::to_stdvec(&records).map_err(|e| {
        DatasetError::Invalid(format!("cannot encode scenes for {}: {e}", path.display()))
    })?;
    let mut head = Vec::with_capacity(HEADER);
    head.extend_from_slice(&MAGIC);
    head.extend_from_slice(&VERSION.to_le_bytes());
    head.extend_from_slice(&(scenes.len() as u64).to_le_bytes());
    head.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    let mut crc = crc32fast::Hasher::new();
    crc.update(&head);
    crc.update(&payload);
    head.extend_from_slice(&crc.finalize().to_le_bytes());
    write_atomic(path, |w| {
        w.write_all(&head)
            .and_then(|_| w.write_all(&payload))
            .map_err(|e| DatasetError::io(path, e))
    })
}

/// Reads every scene of a shard. A foreign file, a truncated file, another
/// format version or a checksum mismatch is an error naming the file.
pub fn read_shard(path: &Path) -> Result<Vec<Scene>> {
    let bytes = std::fs::read(path).map_err(|e| DatasetError::io(path, e))?;
    if bytes.len() < HEADER || bytes[..8] != MAGIC {
        return Err(DatasetError::format(
            path,
            "not a trafficloop native shard (the file does not start with the `TLSHARD` header)",
        ));
    }
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().expect("4 bytes"));
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().expect("8 bytes"));
    let version = u32_at(8);
    let count = u64_at(12);
    let len = u64_at(20);
    let stored = u32_at(28);
    let payload = &bytes[HEADER..];
    let mut crc = crc32fast::Hasher::new();
    crc.update(&bytes[..28]);
    crc.update(payload);
    let computed = crc.finalize();
    if payload.len() as u64 != len {
        return Err(DatasetError::format(
            path,
            format!(
                "truncated or padded: the header announces {len} payload bytes, the file has {}",
                payload.len()
            ),
        ));
    }
    if computed != stored {
        return Err(DatasetError::Checksum {
            path: path.to_path_buf(),
            stored,
            computed,
        });
    }
    if version != VERSION {
        return Err(DatasetError::Version {
            path: path.to_path_buf(),
            found: version,
            expected: VERSION,
        });
    }
    let records: Vec<SceneRecord> = postcard::from_bytes(payload)
        .map_err(|e| DatasetError::format(path, format!("payload does not decode: {e}")))?;
    if records.len() as u64 != count {
        return Err(DatasetError::format(
            path,
            format!(
                "the header announces {count} scenes, the payload holds {}",
                records.len()
            ),
        ));
    }
    records.into_iter().map(|r| r.into_scene(path)).collect()
}
