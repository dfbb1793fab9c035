//! SUMO time: its text format, and where a run starts. Real route files
//! start at a time of day (a morning peak at 25200 s); a run starts at its
//! earliest departure rather than simulating the empty hours before it.

use flate2::read::MultiGzDecoder;
use quick_xml::Reader;
use quick_xml::events::Event;
use std::io::Read;
use std::path::Path;

/// Parses SUMO's time format: seconds (`54000`, `.2`), `h:m:s` or
/// `d:h:m:s`.
pub fn parse_time(text: &str) -> Option<f64> {
    let nums: Option<Vec<f64>> = text
        .trim()
        .split(':')
        .map(|p| p.trim().parse().ok())
        .collect();
    let t = match nums?.as_slice() {
        [s] => *s,
        [h, m, s] => h * 3600.0 + m * 60.0 + s,
        [d, h, m, s] => d * 86400.0 + h * 3600.0 + m * 60.0 + s,
        _ => return None,
    };
    t.is_finite().then_some(t)
}

/// A route file's text; SUMO reads them gzipped too (the magic bytes decide).
fn read_routes(path: &Path) -> std::io::Result<String> {
    let bytes = std::fs::read(path)?;
    if !bytes.starts_with(&[0x1f, 0x8b]) {
        return String::from_utf8(bytes)
            .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e));
    }
    let mut text = String::new();
    MultiGzDecoder::new(bytes.as_slice()).read_to_string(&mut text)?;
    Ok(text)
}

/// The attribute giving an element's first departure: `depart` for single
/// vehicles, persons and containers, `begin` for flows.
fn departure_attribute(element: &[u8]) -> Option<&'static [u8]> {
    match element {
        b"vehicle" | b"trip" | b"person" | b"container" => Some(b"depart"),
        b"flow" | b"personFlow" | b"containerFlow" => Some(b"begin"),
        _ => None,
    }
}

/// The earliest timed departure in one file's text (`triggered` and other
/// non-numeric departures have no time and are skipped; a flow without
/// `begin` starts at the simulation's begin, so it gives `Some(0)`).
pub fn first_departure_in(text: &str) -> Result<Option<f64>, String> {
    let mut reader = Reader::from_str(text);
    let mut first: Option<f64> = None;
    loop {
        let ev = reader
            .read_event()
            .map_err(|e| format!("not valid XML near byte {}: {e}", reader.buffer_position()))?;
        let e = match &ev {
            Event::Start(e) | Event::Empty(e) => e,
            Event::Eof => break,
            _ => continue,
        };
        let Some(attr) = departure_attribute(e.name().as_ref()) else {
            continue;
        };
        let mut t = if attr == b"begin" { Some(0.0) } else { None };
        for a in e.attributes().flatten() {
            if a.key.as_ref() == attr {
                t = std::str::from_utf8(&a.value).ok().and_then(parse_time);
            }
        }
        if let Some(t) = t {
            first = Some(first.map_or(t, |f: f64| f.min(t)));
        }
    }
    Ok(first)
}

/// The earliest timed departure over `files`; errors name the file.
pub fn first_departure(files: &[impl AsRef<Path>]) -> Result<Option<f64>, String> {
    let mut first: Option<f64> = None;
    for f in files {
        let f = f.as_ref();
        let text = read_routes(f).map_err(|e| format!("cannot read {}: {e}", f.display()))?;
        if let Some(t) = first_departure_in(&text).map_err(|e| format!("{}: {e}", f.display()))? {
            first = Some(first.map_or(t, |x| x.min(t)));
        }
    }
    Ok(first)
}

/// Where a run starts in SUMO time: at `begin`, or at the first departure
/// when the demand starts later, on the 0.1 s grid (rounded down so the
/// first vehicle is inserted).
pub fn start_time(begin_s: f64, first_departure_s: Option<f64>, dt: f64) -> f64 {
    let from = first_departure_s
        .filter(|t| *t > begin_s)
        .unwrap_or(begin_s);
    let steps = (from / dt + 1e-9).floor();
    (steps * dt * 1e6).round() / 1e6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sumo_times_in_every_format() {
        assert_eq!(parse_time("54000"), Some(54000.0));
        assert_eq!(parse_time(".2"), Some(0.2));
        assert_eq!(parse_time("15:0:0"), Some(54000.0));
        assert_eq!(
            parse_time("1:07:00:30"),
            Some(86400.0 + 7.0 * 3600.0 + 30.0)
        );
        assert_eq!(parse_time("soon"), None);
        assert_eq!(parse_time("1:2"), None);
        assert_eq!(parse_time("inf"), None);
    }

    #[test]
    fn the_earliest_departure_of_vehicles_trips_flows_and_persons() {
        let text = r#"<routes>
  <vType id="car"/>
  <trip id="a" depart="7:00:05" from="x" to="y"/>
  <vehicle id="b" depart="25201.5" route="r"/>
  <flow id="c" begin="25300" end="26000" period="10" from="x" to="y"/>
  <person id="p" depart="triggered"><walk edges="x"/></person>
</routes>"#;
        assert_eq!(first_departure_in(text).unwrap(), Some(25201.5));
        assert_eq!(first_departure_in("<routes/>").unwrap(), None);
        assert_eq!(
            first_departure_in(r#"<routes><flow id="f" period="5" from="a" to="b"/></routes>"#)
                .unwrap(),
            Some(0.0),
            "a flow without begin starts at the simulation's begin"
        );
        assert!(first_departure_in("<routes><trip").is_err());
    }

    #[test]
    fn a_run_starts_at_begin_or_at_a_later_first_departure_on_the_step_grid() {
        assert_eq!(start_time(0.0, Some(25201.57), 0.1), 25201.5);
        assert_eq!(start_time(54000.0, Some(53997.0), 0.1), 54000.0);
        assert_eq!(start_time(100.0, None, 0.1), 100.0);
        assert_eq!(start_time(0.0, Some(0.3), 0.1), 0.3);
    }
}
