//! Helpers shared by the end-to-end tests.

use serde_json::Value;

/// A summary without its timing fields (`wall_s`, `latency_ms_per_scene`),
/// the only ones that vary between identical runs.
pub fn without_timing(mut v: Value) -> Value {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(m) => {
                m.remove("wall_s");
                m.remove("latency_ms_per_scene");
                m.values_mut().for_each(strip);
            }
            Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut v);
    v
}
