//! `trafficloop_dataset::av1::read_csv` (20 observed steps, as Argoverse 1)
//! on arbitrary bytes as `data/<id>.csv`. No map file exists beside it, so
//! the reader builds the empty map (the map JSON has its own target), and
//! `data/../maps` stays inside the scratch folder.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = trafficloop_fuzz::write("av1/data/fuzz.csv", data);
    let _ = trafficloop_dataset::av1::read_csv(&path, trafficloop_dataset::av1::AV1_OBS_STEPS);
});
