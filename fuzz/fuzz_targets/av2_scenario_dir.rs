//! `trafficloop_dataset::av2::read_scenario_dir` on a folder holding a
//! scenario parquet and a map JSON, both from the input
//! (`trafficloop_fuzz::split2`: u32 length of the parquet, the parquet,
//! the JSON).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (parquet, json) = trafficloop_fuzz::split2(data);
    let pq = trafficloop_fuzz::write("dir/scenario_fuzz.parquet", parquet);
    trafficloop_fuzz::write("dir/log_map_archive_fuzz.json", json);
    let dir = pq.parent().expect("the scenario folder");
    let _ = trafficloop_dataset::av2::read_scenario_dir(dir);
});
