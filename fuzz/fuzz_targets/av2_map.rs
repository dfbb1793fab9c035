//! `trafficloop_dataset::av2::read_map` on arbitrary bytes as
//! `log_map_archive_<id>.json`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = trafficloop_fuzz::write("log_map_archive_fuzz.json", data);
    let _ = trafficloop_dataset::av2::read_map(&path, "fuzz-city");
});
