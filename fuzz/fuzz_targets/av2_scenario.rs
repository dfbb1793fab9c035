//! `trafficloop_dataset::av2::read_scenario` on arbitrary bytes as
//! `scenario_<id>.parquet`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = trafficloop_fuzz::write("scenario_fuzz.parquet", data);
    let _ = trafficloop_dataset::av2::read_scenario(&path);
});
