//! `trafficloop_scenarios::load_suite` on arbitrary bytes as a suite file,
//! with inline `[[scenarios]]`. A suite naming `scenario_files` would make
//! the loader read other files (anywhere, given `..` or absolute paths), so
//! such inputs are skipped: scenario files have their own target.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        // Not UTF-8: the loader refuses it before parsing; still run it.
        let path = trafficloop_fuzz::write("suite/fuzz.toml", data);
        let _ = trafficloop_scenarios::load_suite(&path);
        return;
    };
    // The loader parses with toml's DeTable too; a document it cannot
    // parse never gets to `scenario_files`.
    if let Ok(doc) = toml::de::DeTable::parse(text)
        && doc.get_ref().contains_key("scenario_files")
    {
        return;
    }
    let path = trafficloop_fuzz::write("suite/fuzz.toml", data);
    let _ = trafficloop_scenarios::load_suite(&path);
});
