//! The DF-RNN checkpoint loader on arbitrary bytes: the input is a
//! checkpoint without its trailing CRC-32, which the target appends, so
//! the fuzzer reaches past the checksum into the header JSON, the config
//! checks, the section lengths and the weights' decoding into a model.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use trafficloop_predictor::dfrnn::checkpoint::Checkpoint;

fuzz_target!(|data: &[u8]| {
    let mut bytes = data.to_vec();
    bytes.extend_from_slice(&crc32fast::hash(data).to_le_bytes());
    let path = Path::new("fuzz.dfrnn");
    if let Ok(c) = Checkpoint::from_bytes(&bytes, path) {
        let _ = c.model(&trafficloop_predictor::dfrnn::Device::flex(), path);
    }
});
