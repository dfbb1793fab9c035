//! The SUMO network reader on arbitrary bytes as a `.net.xml`: parsing,
//! the conversion to our lane map and the map's own checks
//! (`trafficloop_sim::sumo::net::load_map`, what every SUMO run does first).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = trafficloop_fuzz::write("fuzz.net.xml", data);
    let _ = trafficloop_sim::sumo::net::load_map(&path);
});
