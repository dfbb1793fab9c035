//! Reads a SUMO `.net.xml` (quick-xml, streaming) into plain records of the
//! elements the map needs: edges with their lanes, junctions, connections
//! and traffic-light programs. Unknown elements and attributes are skipped.

use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};
use std::path::Path;
use trafficloop_core::geom::P2;

/// What an edge is (`function` attribute).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeFunction {
    /// A road between junctions (no `function`, or `normal`/`connector`).
    Normal,
    /// A lane inside a junction (`internal`).
    Internal,
    /// A pedestrian crossing (`crossing`).
    Crossing,
    /// A pedestrian walking area (`walkingarea`).
    WalkingArea,
}

/// `<lane>`.
#[derive(Debug, Clone, PartialEq)]
pub struct NetLane {
    /// SUMO lane id.
    pub id: String,
    /// Index within its edge (0 = rightmost).
    pub index: usize,
    /// Speed limit (m/s).
    pub speed: f64,
    /// Length SUMO uses (m).
    pub length: f64,
    /// Width (m); SUMO's default 3.2 m when absent.
    pub width: f64,
    /// Shape points.
    pub shape: Vec<P2>,
    /// `allow` list, if given.
    pub allow: Option<String>,
    /// `disallow` list, if given.
    pub disallow: Option<String>,
}

/// `<edge>`.
#[derive(Debug, Clone, PartialEq)]
pub struct NetEdge {
    /// SUMO edge id.
    pub id: String,
    /// Its function.
    pub function: EdgeFunction,
    /// Junction it starts at (`from`; internal edges have none).
    pub from: String,
    /// Junction it ends at (`to`).
    pub to: String,
    /// Edges a crossing crosses (`crossingEdges`).
    pub crossing_edges: Vec<String>,
    /// Lanes in file order.
    pub lanes: Vec<NetLane>,
}

/// `<junction>`.
#[derive(Debug, Clone, PartialEq)]
pub struct NetJunction {
    /// SUMO junction id.
    pub id: String,
    /// `type` (priority, traffic_light, internal, dead_end, ...).
    pub kind: String,
    /// Outline.
    pub shape: Vec<P2>,
}

/// `<connection>`.
#[derive(Debug, Clone, PartialEq)]
pub struct NetConnection {
    /// From edge id.
    pub from: String,
    /// To edge id.
    pub to: String,
    /// From lane index.
    pub from_lane: usize,
    /// To lane index.
    pub to_lane: usize,
    /// Internal lane the connection runs through, if any.
    pub via: Option<String>,
    /// Controlling traffic light, if any.
    pub tl: Option<String>,
    /// Signal index within the traffic light's state string.
    pub link_index: Option<usize>,
}

/// `<phase>`.
#[derive(Debug, Clone, PartialEq)]
pub struct NetPhase {
    /// Duration (s).
    pub duration: f64,
    /// One character per link index (`G g y r u o O s`).
    pub state: String,
}

/// `<tlLogic>`.
#[derive(Debug, Clone, PartialEq)]
pub struct NetTlLogic {
    /// Traffic-light id.
    pub id: String,
    /// Program start offset (s): phase 0 begins at `offset`.
    pub offset: f64,
    /// Phases in order.
    pub phases: Vec<NetPhase>,
}

/// A parsed network.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NetFile {
    /// Edges in file order.
    pub edges: Vec<NetEdge>,
    /// Junctions in file order.
    pub junctions: Vec<NetJunction>,
    /// Connections in file order.
    pub connections: Vec<NetConnection>,
    /// Traffic-light programs (the first program per id).
    pub tl_logics: Vec<NetTlLogic>,
}

/// SUMO's default lane width (m).
pub const DEFAULT_LANE_WIDTH: f64 = 3.2;

/// A parse problem, located in the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct NetError {
    /// The file.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    fn err(&self, pos: usize, message: String) -> NetError {
        let line = self.text.as_bytes()[..pos.min(self.text.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        NetError {
            file: self.file.to_string(),
            line,
            message,
        }
    }
}

/// Attributes of one element, decoded.
struct Attrs(Vec<(String, String)>);

impl Attrs {
    fn read(e: &BytesStart<'_>) -> Result<Self, String> {
        let mut v = Vec::new();
        for a in e.attributes() {
            let a = a.map_err(|e| format!("bad attribute: {e}"))?;
            let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
            let value = a
                .unescape_value()
                .map_err(|e| format!("bad value of `{key}`: {e}"))?
                .into_owned();
            v.push((key, value));
        }
        Ok(Self(v))
    }

    fn get(&self, k: &str) -> Option<&str> {
        self.0
            .iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.as_str())
    }

    fn req(&self, elem: &str, k: &str) -> Result<&str, String> {
        self.get(k)
            .ok_or_else(|| format!("<{elem}> lacks the `{k}` attribute"))
    }

    fn num<T: std::str::FromStr>(&self, elem: &str, k: &str) -> Result<Option<T>, String> {
        self.get(k)
            .map(|v| {
                v.trim()
                    .parse::<T>()
                    .map_err(|_| format!("<{elem} {k}=\"{v}\">: not a number"))
            })
            .transpose()
    }

    fn req_num<T: std::str::FromStr>(&self, elem: &str, k: &str) -> Result<T, String> {
        self.num(elem, k)?
            .ok_or_else(|| format!("<{elem}> lacks the `{k}` attribute"))
    }
}

/// Parses a SUMO shape `"x,y x,y ..."` (a third coordinate, z, is dropped).
pub fn parse_shape(s: &str) -> Result<Vec<P2>, String> {
    s.split_whitespace()
        .map(|pt| {
            let mut it = pt.split(',');
            let mut c = || it.next().and_then(|v| v.parse::<f64>().ok());
            match (c(), c()) {
                (Some(x), Some(y)) => Ok(P2::new(x, y)),
                _ => Err(format!("bad shape point `{pt}` (want x,y)")),
            }
        })
        .collect()
}

/// Reads and parses a `.net.xml` file (or a gzipped one, `.net.xml.gz`).
pub fn read_net(path: &Path) -> Result<NetFile, NetError> {
    let file = path.display().to_string();
    let text = crate::sumo::files::read_text(path).map_err(|e| NetError {
        file: file.clone(),
        line: 0,
        message: format!("cannot read the network: {e}"),
    })?;
    parse_net(&file, &text)
}

/// Parses the text of a `.net.xml`; `file` names it in errors.
pub fn parse_net(file: &str, text: &str) -> Result<NetFile, NetError> {
    let ctx = Ctx { file, text };
    let mut reader = Reader::from_str(text);
    let mut net = NetFile::default();
    let mut saw_net = false;
    // Open <edge> / <tlLogic> whose children are being read.
    let mut edge: Option<NetEdge> = None;
    let mut tl: Option<NetTlLogic> = None;
    loop {
        let pos = reader.buffer_position() as usize;
        let ev = reader
            .read_event()
            .map_err(|e| ctx.err(pos, format!("XML error: {e}")))?;
        let (e, is_empty) = match &ev {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(end) => {
                match end.name().as_ref() {
                    b"edge" => net.edges.extend(edge.take()),
                    b"tlLogic" => {
                        if let Some(t) = tl.take()
                            && !net.tl_logics.iter().any(|o| o.id == t.id)
                        {
                            net.tl_logics.push(t);
                        }
                    }
                    _ => {}
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name = e.name().as_ref().to_vec();
        let a = Attrs::read(e).map_err(|m| ctx.err(pos, m))?;
        let res: Result<(), String> = (|| {
            match name.as_slice() {
                b"net" => saw_net = true,
                b"edge" => {
                    let function = match a.get("function").unwrap_or("normal") {
                        "internal" => EdgeFunction::Internal,
                        "crossing" => EdgeFunction::Crossing,
                        "walkingarea" => EdgeFunction::WalkingArea,
                        _ => EdgeFunction::Normal,
                    };
                    let crossing_edges = a
                        .get("crossingEdges")
                        .unwrap_or("")
                        .split_whitespace()
                        .map(String::from)
                        .collect();
                    let ed = NetEdge {
                        id: a.req("edge", "id")?.to_string(),
                        function,
                        from: a.get("from").unwrap_or("").to_string(),
                        to: a.get("to").unwrap_or("").to_string(),
                        crossing_edges,
                        lanes: Vec::new(),
                    };
                    if is_empty {
                        net.edges.push(ed);
                    } else {
                        edge = Some(ed);
                    }
                }
                b"lane" => {
                    let Some(ed) = edge.as_mut() else {
                        return Ok(());
                    };
                    let id = a.req("lane", "id")?.to_string();
                    let shape = parse_shape(a.req("lane", "shape")?)
                        .map_err(|m| format!("lane `{id}`: {m}"))?;
                    ed.lanes.push(NetLane {
                        index: a.req_num("lane", "index")?,
                        speed: a.req_num("lane", "speed")?,
                        length: a.req_num("lane", "length")?,
                        width: a.num("lane", "width")?.unwrap_or(DEFAULT_LANE_WIDTH),
                        shape,
                        allow: a.get("allow").map(String::from),
                        disallow: a.get("disallow").map(String::from),
                        id,
                    });
                }
                b"junction" => {
                    let id = a.req("junction", "id")?.to_string();
                    let shape = match a.get("shape") {
                        Some(s) => parse_shape(s).map_err(|m| format!("junction `{id}`: {m}"))?,
                        None => Vec::new(),
                    };
                    net.junctions.push(NetJunction {
                        id,
                        kind: a.get("type").unwrap_or("").to_string(),
                        shape,
                    });
                }
                b"connection" => net.connections.push(NetConnection {
                    from: a.req("connection", "from")?.to_string(),
                    to: a.req("connection", "to")?.to_string(),
                    from_lane: a.req_num("connection", "fromLane")?,
                    to_lane: a.req_num("connection", "toLane")?,
                    via: a.get("via").map(String::from),
                    tl: a.get("tl").map(String::from),
                    // `linkIndex="-1"`: a connection no light controls.
                    link_index: a
                        .num::<i64>("connection", "linkIndex")?
                        .and_then(|i| usize::try_from(i).ok()),
                }),
                b"tlLogic" => {
                    let t = NetTlLogic {
                        id: a.req("tlLogic", "id")?.to_string(),
                        offset: a.num("tlLogic", "offset")?.unwrap_or(0.0),
                        phases: Vec::new(),
                    };
                    if !is_empty {
                        tl = Some(t);
                    }
                }
                b"phase" => {
                    if let Some(t) = tl.as_mut() {
                        t.phases.push(NetPhase {
                            duration: a.req_num("phase", "duration")?,
                            state: a.req("phase", "state")?.to_string(),
                        });
                    }
                }
                _ => {}
            }
            Ok(())
        })();
        res.map_err(|m| ctx.err(pos, m))?;
    }
    if !saw_net {
        return Err(ctx.err(
            0,
            "not a SUMO network: no <net> element (give a .net.xml from netconvert/netgenerate)"
                .into(),
        ));
    }
    Ok(net)
}

#[cfg(test)]
mod tests {
    use super::*;

    const NET: &str = r#"<?xml version="1.0"?>
<net version="1.20">
  <edge id=":J_0" function="internal">
    <lane id=":J_0_0" index="0" speed="8.00" length="5.00" shape="10.00,-1.60 15.00,-1.60"/>
  </edge>
  <edge id="a" from="X" to="J">
    <lane id="a_0" index="0" speed="13.90" length="10.00" width="3.00" shape="0.00,-1.60 10.00,-1.60"/>
    <lane id="a_1" index="1" allow="bus" speed="13.90" length="10.00" shape="0.00,1.60 10.00,1.60"/>
  </edge>
  <junction id="J" type="traffic_light" x="12" y="0" shape="10,-3 15,-3 15,3 10,3"/>
  <tlLogic id="J" type="static" programID="0" offset="5">
    <phase duration="30" state="Gr"/>
    <phase duration="3" state="yr"/>
  </tlLogic>
  <connection from="a" to="b" fromLane="0" toLane="0" via=":J_0_0" tl="J" linkIndex="0" dir="s" state="O"/>
</net>"#;

    #[test]
    fn reads_edges_lanes_junctions_connections_and_programs() {
        let n = parse_net("t.net.xml", NET).unwrap();
        assert_eq!(n.edges.len(), 2);
        assert_eq!(n.edges[0].function, EdgeFunction::Internal);
        let a = &n.edges[1];
        assert_eq!(
            (a.lanes[0].width, a.lanes[1].width),
            (3.0, DEFAULT_LANE_WIDTH)
        );
        assert_eq!(a.lanes[1].allow.as_deref(), Some("bus"));
        assert_eq!(
            a.lanes[0].shape,
            vec![P2::new(0.0, -1.6), P2::new(10.0, -1.6)]
        );
        assert_eq!(n.junctions[0].shape.len(), 4);
        assert_eq!(n.connections[0].via.as_deref(), Some(":J_0_0"));
        assert_eq!(n.connections[0].link_index, Some(0));
        assert_eq!(n.tl_logics[0].offset, 5.0);
        assert_eq!(n.tl_logics[0].phases[1].state, "yr");
    }

    #[test]
    fn errors_name_the_file_line_and_attribute() {
        let bad = NET.replace(r#"speed="8.00""#, r#"speed="fast""#);
        let e = parse_net("t.net.xml", &bad).unwrap_err();
        assert_eq!(e.line, 4, "{e}");
        assert!(e.to_string().contains("speed=\"fast\""), "{e}");
        let e = parse_net("t.xml", "<routes/>").unwrap_err();
        assert!(e.message.contains("no <net> element"), "{e}");
    }
}
