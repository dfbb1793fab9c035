//! `trafficloop_dataset::av2::read_submission` on arbitrary bytes as a
//! submission parquet.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = trafficloop_fuzz::write("submission.parquet", data);
    let _ = trafficloop_dataset::av2::read_submission(&path);
});
