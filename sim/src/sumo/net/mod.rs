//! SUMO networks: the `.net.xml` parser ([`xml`]) and the conversion to our
//! lane map ([`convert`]).

pub mod convert;
pub mod xml;

pub use convert::{NetIndex, TlInfo};
pub use xml::{NetError, NetFile, read_net};

use std::path::Path;
use trafficloop_core::map::Map;

/// Reads a `.net.xml` and builds our [`Map`] and the SUMO id tables.
pub fn load_map(path: &Path) -> Result<(Map, NetIndex), String> {
    let net = read_net(path).map_err(|e| e.to_string())?;
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .map(|n| n.trim_end_matches(".xml").trim_end_matches(".net"))
        .unwrap_or("sumo");
    let (spec, idx) =
        convert::to_map_spec(&net, name).map_err(|e| format!("{}: {e}", path.display()))?;
    let map = Map::build(spec).map_err(|e| {
        let lane = match &e {
            trafficloop_core::map::MapError::BadLane { lane, .. }
            | trafficloop_core::map::MapError::DanglingLane { lane, .. } => idx
                .lane_ids
                .get(*lane as usize)
                .cloned()
                .unwrap_or_default(),
        };
        format!("{}: SUMO lane `{lane}`: {e}", path.display())
    })?;
    Ok((map, idx))
}
