//! `trafficloop_scenarios::sumocfg::read_sumocfg` on arbitrary bytes as a
//! `.sumocfg`, beside a network and route file it may name (`a.net.xml`,
//! `r.rou.xml`), whose first departure is then read as a run would.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (cfg, routes) = trafficloop_fuzz::split2(data);
    trafficloop_fuzz::write("sumocfg/a.net.xml", b"<net/>");
    let route_file = trafficloop_fuzz::write("sumocfg/r.rou.xml", routes);
    let path = trafficloop_fuzz::write("sumocfg/fuzz.sumocfg", cfg);
    if let Ok(c) = trafficloop_scenarios::sumocfg::read_sumocfg(&path) {
        let _ = trafficloop_scenarios::sumo_time::first_departure(&c.routes);
    }
    let _ = trafficloop_scenarios::sumo_time::first_departure(&[route_file]);
});
