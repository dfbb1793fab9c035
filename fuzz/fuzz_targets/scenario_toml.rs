//! `trafficloop_scenarios::load_scenario` on arbitrary bytes as a scenario
//! file (parsing, range checks and the map generator run at load time).
//! `[sumo]` paths are resolved against the scratch folder; the loader only
//! checks that they are files, it reads none.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = trafficloop_fuzz::write("scenario/fuzz.toml", data);
    let _ = trafficloop_scenarios::load_scenario(&path);
});
