//! `trafficloop_dataset::native::read_shard` past its header checks: the
//! input is the payload (postcard `Vec<SceneRecord>`), and the target
//! writes a valid header for it (magic, version, the scene count the
//! payload's leading varint announces, its length and the CRC32), so the
//! fuzzer exercises the decoding and the scene/map checks behind the
//! checksum.
#![no_main]

use libfuzzer_sys::fuzz_target;
use trafficloop_dataset::native::{MAGIC, VERSION};

/// postcard's varint (LEB128) at the start of `data`, 0 if absent.
fn leading_varint(data: &[u8]) -> u64 {
    let mut v = 0u64;
    for (i, b) in data.iter().take(10).enumerate() {
        v |= ((b & 0x7f) as u64) << (7 * i);
        if b & 0x80 == 0 {
            return v;
        }
    }
    0
}

fuzz_target!(|data: &[u8]| {
    let mut head = Vec::with_capacity(32 + data.len());
    head.extend_from_slice(&MAGIC);
    head.extend_from_slice(&VERSION.to_le_bytes());
    head.extend_from_slice(&leading_varint(data).to_le_bytes());
    head.extend_from_slice(&(data.len() as u64).to_le_bytes());
    let mut crc = crc32fast::Hasher::new();
    crc.update(&head);
    crc.update(data);
    head.extend_from_slice(&crc.finalize().to_le_bytes());
    head.extend_from_slice(data);
    let path = trafficloop_fuzz::write("payload.tlshard", &head);
    let _ = trafficloop_dataset::native::read_shard(&path);
});
