//! Shared by the fuzz targets: the readers take paths, so each target
//! writes its input to a file in a temporary folder of its own process.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// This process's scratch folder (created on first use; left for the
/// system's temp cleaner when libFuzzer exits, as statics are not dropped:
/// `scripts/fuzz` points TMPDIR at a folder it removes).
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        tempfile::Builder::new()
            .prefix("trafficloop-fuzz-")
            .tempdir()
            .expect("a temporary folder")
    })
    .path()
}

/// Writes `bytes` to `rel` under the scratch folder (parents created) and
/// returns the file's path.
pub fn write(rel: &str, bytes: &[u8]) -> PathBuf {
    let path = scratch().join(rel);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).expect("create the scratch sub-folder");
    }
    std::fs::write(&path, bytes).expect("write the fuzz input");
    path
}

/// Splits `data` into two parts: a little-endian u32 length `n` (mod the
/// remaining length + 1), the first `n` bytes, and the rest. Lets one
/// input carry two files.
pub fn split2(data: &[u8]) -> (&[u8], &[u8]) {
    if data.len() < 4 {
        return (data, &[]);
    }
    let n = u32::from_le_bytes(data[..4].try_into().expect("4 bytes")) as usize;
    let rest = &data[4..];
    let n = n % (rest.len() + 1);
    rest.split_at(n)
}

/// Joins two files into one input for [`split2`] (seed writers).
pub fn join2(a: &[u8], b: &[u8]) -> Vec<u8> {
    let mut out = (a.len() as u32).to_le_bytes().to_vec();
    out.extend_from_slice(a);
    out.extend_from_slice(b);
    out
}
