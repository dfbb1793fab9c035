//! `trafficloop_dataset::native::read_shard` on arbitrary bytes as a shard
//! (header, checksum and payload as given).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = trafficloop_fuzz::write("fuzz.tlshard", data);
    let _ = trafficloop_dataset::native::read_shard(&path);
});
