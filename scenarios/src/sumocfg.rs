//! A SUMO configuration file (`.sumocfg`) as SUMO users write it, read for
//! what a trafficloop run takes from it: the input files (network, routes,
//! additional files), the time window and every other simulation option.
//!
//! What a run does with each part:
//! - `<input>`: `net-file`, `route-files` and `additional-files` (and the
//!   file options `weight-files`, `load-state`) are resolved against the
//!   `.sumocfg`'s folder and must exist; other input options pass through.
//! - `<time>`: `begin` and `end` are read (seconds, `h:m:s` or `d:h:m:s`);
//!   `step-length` is read but SUMO runs at trafficloop's step (0.1 s), so
//!   every run samples traffic at the same rate.
//! - `<output>`, `<report>`, `<gui_only>`, `<traci_server>`, every option
//!   that names an output or log file, and the random seed are left out:
//!   a run writes only into its `--out` folder, and its seed is the run's.
//! - Every other option (`<processing>`, `<routing>`, `<pedestrian>`, ...)
//!   passes to SUMO unchanged, so SUMO validates it as it would.
//!
//! Options may sit in sections or at the top level, with their long names
//! or the short ones SUMO knows (`n`, `r`, `a`, `b`, `e`).

use quick_xml::Reader;
use quick_xml::events::Event;
use std::path::{Path, PathBuf};

use crate::ScenarioError;
use crate::sumo_time::parse_time;

/// A read `.sumocfg`: its files resolved, its options sorted out.
#[derive(Debug, Clone, PartialEq)]
pub struct SumoCfg {
    /// The `.sumocfg` itself (as the scenario names it, joined to the
    /// scenario's folder).
    pub path: PathBuf,
    /// `net-file`.
    pub net: PathBuf,
    /// `route-files`, in order.
    pub routes: Vec<PathBuf>,
    /// `additional-files`, in order.
    pub additional: Vec<PathBuf>,
    /// `begin` (s), 0 when absent.
    pub begin_s: f64,
    /// `end` (s), when given.
    pub end_s: Option<f64>,
    /// `step-length` (s), when given (SUMO runs at 0.1 s regardless).
    pub step_length_s: Option<f64>,
    /// Options passed to SUMO as `--name value`, in file order.
    pub options: Vec<(String, String)>,
    /// Options left out (outputs, logs, GUI, seed), in file order.
    pub left_out: Vec<String>,
}

/// Sections whose options never reach SUMO: outputs, console reports, the
/// GUI and the TraCI server.
const LEFT_OUT_SECTIONS: [&str; 4] = ["output", "report", "gui_only", "traci_server"];

/// Input options that name files, resolved like the three main ones.
const INPUT_FILES: [&str; 2] = ["weight-files", "load-state"];

/// The long name of an option given by a SUMO synonym.
fn long_name(name: &str) -> &str {
    match name {
        "n" | "net" => "net-file",
        "r" | "routes" => "route-files",
        "a" | "additional" => "additional-files",
        "b" => "begin",
        "e" => "end",
        "c" => "configuration-file",
        other => other,
    }
}

/// Whether an option writes a file (an output, a log or a saved state):
/// such options are left out wherever they sit.
fn writes_a_file(name: &str) -> bool {
    let parts: Vec<&str> = name.split(['.', '-']).collect();
    parts.contains(&"output")
        || matches!(name, "log" | "message-log" | "error-log" | "l")
        || name.starts_with("save-state")
        || name.starts_with("save-configuration")
        || name.ends_with(".file")
        || name.ends_with(".filename")
}

/// One `<option value="..."/>` as found: section, name, value, line.
struct RawOption {
    section: Option<String>,
    name: String,
    value: String,
    line: usize,
}

/// A problem in the `.sumocfg` at `line`, naming `field`.
fn cfg_error(path: &Path, line: Option<usize>, field: &str, message: String) -> ScenarioError {
    ScenarioError {
        file: path.to_path_buf(),
        line,
        field: field.to_string(),
        message,
    }
}

/// The 1-based line of byte offsets read in increasing order, counting
/// each byte once (a line count from the start per element would make a
/// large file quadratic).
struct LineCounter<'a> {
    text: &'a [u8],
    pos: usize,
    line: usize,
}

impl LineCounter<'_> {
    fn at(&mut self, pos: usize) -> usize {
        let pos = pos.min(self.text.len());
        if pos > self.pos {
            self.line += self.text[self.pos..pos]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            self.pos = pos;
        }
        self.line
    }
}

/// Reads every option element of the file.
fn raw_options(path: &Path, text: &str) -> Result<Vec<RawOption>, ScenarioError> {
    let mut reader = Reader::from_str(text);
    let mut depth = 0usize;
    let mut section: Option<String> = None;
    let mut saw_root = false;
    let mut out = Vec::new();
    let mut lines = LineCounter {
        text: text.as_bytes(),
        pos: 0,
        line: 1,
    };
    loop {
        let line = lines.at(reader.buffer_position() as usize);
        let ev = reader
            .read_event()
            .map_err(|e| cfg_error(path, Some(line), "(syntax)", format!("not valid XML: {e}")))?;
        let (e, empty) = match &ev {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                if depth == 1 {
                    section = None;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        if depth == 0 {
            if name != "configuration" && name != "sumoConfiguration" {
                return Err(cfg_error(
                    path,
                    Some(line),
                    "(root)",
                    format!(
                        "is not a SUMO configuration: its root element is <{name}>, not <configuration> or <sumoConfiguration>"
                    ),
                ));
            }
            saw_root = true;
        } else {
            let mut value = None;
            for a in e.attributes() {
                let a = a.map_err(|err| {
                    cfg_error(path, Some(line), &name, format!("bad attribute: {err}"))
                })?;
                if a.key.as_ref() == b"value" {
                    value = Some(
                        a.unescape_value()
                            .map_err(|err| {
                                cfg_error(path, Some(line), &name, format!("bad value: {err}"))
                            })?
                            .into_owned(),
                    );
                }
            }
            match value {
                Some(value) => out.push(RawOption {
                    section: if depth == 2 { section.clone() } else { None },
                    name: long_name(&name).to_string(),
                    value,
                    line,
                }),
                None if depth == 1 && !empty => section = Some(name),
                None => {}
            }
        }
        if !empty {
            depth += 1;
        }
    }
    if !saw_root {
        return Err(cfg_error(
            path,
            None,
            "(root)",
            "is empty: a SUMO configuration has a <configuration> element".into(),
        ));
    }
    Ok(out)
}

/// Reads `path` (the `.sumocfg` a scenario names). Every file it names
/// must exist; an error names the `.sumocfg`, its line, the option and
/// the missing file.
pub fn read_sumocfg(path: &Path) -> Result<SumoCfg, ScenarioError> {
    if path.is_dir() {
        return Err(cfg_error(
            path,
            None,
            "(file)",
            "is a folder, not a .sumocfg file".into(),
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| {
        cfg_error(
            path,
            None,
            "(file)",
            format!("cannot read the .sumocfg: {e}"),
        )
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut cfg = SumoCfg {
        path: path.to_path_buf(),
        net: PathBuf::new(),
        routes: Vec::new(),
        additional: Vec::new(),
        begin_s: 0.0,
        end_s: None,
        step_length_s: None,
        options: Vec::new(),
        left_out: Vec::new(),
    };
    let mut have_net = false;
    for o in raw_options(path, &text)? {
        let field = match &o.section {
            Some(s) => format!("{s}.{}", o.name),
            None => o.name.clone(),
        };
        let files = |value: &str| -> Result<Vec<PathBuf>, ScenarioError> {
            value
                .split([',', ' '])
                .map(str::trim)
                .filter(|v| !v.is_empty())
                .map(|v| {
                    let full = dir.join(v);
                    if full.is_file() {
                        Ok(full)
                    } else {
                        Err(cfg_error(
                            path,
                            Some(o.line),
                            &field,
                            format!(
                                "names `{v}`, and {} is not a file (paths in a .sumocfg are relative to its folder)",
                                full.display()
                            ),
                        ))
                    }
                })
                .collect()
        };
        let time = |value: &str| {
            parse_time(value).filter(|t| *t >= 0.0).ok_or_else(|| {
                cfg_error(
                    path,
                    Some(o.line),
                    &field,
                    format!("`{value}` is not a time >= 0 (seconds, h:m:s or d:h:m:s)"),
                )
            })
        };
        let left_out = o
            .section
            .as_deref()
            .is_some_and(|s| LEFT_OUT_SECTIONS.contains(&s))
            || writes_a_file(&o.name)
            || matches!(o.name.as_str(), "seed" | "random");
        match o.name.as_str() {
            "configuration-file" => {
                return Err(cfg_error(
                    path,
                    Some(o.line),
                    &field,
                    "a .sumocfg that includes another configuration is not supported: copy its options into this file".into(),
                ));
            }
            "net-file" => {
                let mut nets = files(&o.value)?;
                if nets.len() != 1 {
                    return Err(cfg_error(
                        path,
                        Some(o.line),
                        &field,
                        format!("names {} files; SUMO takes exactly one network", nets.len()),
                    ));
                }
                cfg.net = nets.remove(0);
                have_net = true;
            }
            "route-files" => cfg.routes.extend(files(&o.value)?),
            "additional-files" => cfg.additional.extend(files(&o.value)?),
            "begin" => cfg.begin_s = time(&o.value)?,
            "end" => cfg.end_s = Some(time(&o.value)?),
            "step-length" => {
                let t = time(&o.value)?;
                if t <= 0.0 {
                    return Err(cfg_error(
                        path,
                        Some(o.line),
                        &field,
                        format!("`{}` is not a step length > 0", o.value),
                    ));
                }
                cfg.step_length_s = Some(t);
            }
            _ if left_out => cfg.left_out.push(o.name.clone()),
            name if INPUT_FILES.contains(&name) => {
                let resolved = files(&o.value)?;
                let list: Vec<String> = resolved.iter().map(|p| p.display().to_string()).collect();
                cfg.options.push((o.name.clone(), list.join(",")));
            }
            _ => {
                if let Some(i) = cfg.options.iter().position(|(n, _)| *n == o.name) {
                    cfg.options.remove(i);
                }
                cfg.options.push((o.name.clone(), o.value.clone()));
            }
        }
    }
    if !have_net {
        return Err(cfg_error(
            path,
            None,
            "input.net-file",
            "is required: a trafficloop run needs the network (<net-file value=\"x.net.xml\"/> in <input>)".into(),
        ));
    }
    if let Some(end) = cfg.end_s
        && end <= cfg.begin_s
    {
        return Err(cfg_error(
            path,
            None,
            "time.end",
            format!("{end} s is not after begin {} s", cfg.begin_s),
        ));
    }
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_logs_and_the_seed_are_left_out() {
        for name in [
            "tripinfo-output",
            "fcd-output.geo",
            "device.rerouting.output",
            "log",
            "save-state.times",
            "device.ssm.file",
        ] {
            assert!(writes_a_file(name), "{name}");
        }
        for name in [
            "time-to-teleport",
            "ignore-route-errors",
            "lateral-resolution",
        ] {
            assert!(!writes_a_file(name), "{name}");
        }
    }

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn reads_files_time_and_options_and_leaves_out_outputs() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("net")).unwrap();
        write(dir.path(), "net/a.net.xml", "<net/>");
        write(dir.path(), "r1.rou.xml", "<routes/>");
        write(dir.path(), "r2.rou.xml", "<routes/>");
        write(dir.path(), "v.add.xml", "<additional/>");
        let cfg = write(
            dir.path(),
            "x.sumocfg",
            r#"<?xml version="1.0"?>
<configuration>
  <input>
    <net-file value="net/a.net.xml"/>
    <r value="r1.rou.xml,r2.rou.xml"/>
    <additional-files value="v.add.xml"/>
  </input>
  <time><begin value="7:00:00"/><end value="25800"/><step-length value="0.5"/></time>
  <output><tripinfo-output value="trips.xml"/></output>
  <processing>
    <time-to-teleport value="0"/>
    <device.rerouting.output value="rr.xml"/>
  </processing>
  <random_number><seed value="42"/></random_number>
  <gui_only><start value="true"/></gui_only>
</configuration>"#,
        );
        let c = read_sumocfg(&cfg).unwrap();
        assert_eq!(c.net, dir.path().join("net/a.net.xml"));
        assert_eq!(
            c.routes,
            vec![dir.path().join("r1.rou.xml"), dir.path().join("r2.rou.xml")]
        );
        assert_eq!(c.additional, vec![dir.path().join("v.add.xml")]);
        assert_eq!(
            (c.begin_s, c.end_s, c.step_length_s),
            (25200.0, Some(25800.0), Some(0.5))
        );
        assert_eq!(c.options, vec![("time-to-teleport".into(), "0".into())]);
        assert_eq!(
            c.left_out,
            vec![
                "tripinfo-output",
                "device.rerouting.output",
                "seed",
                "start"
            ]
        );
    }

    #[test]
    fn a_missing_file_names_the_sumocfg_the_option_and_the_file() {
        let dir = tempfile::tempdir().unwrap();
        write(dir.path(), "a.net.xml", "<net/>");
        let cfg = write(
            dir.path(),
            "x.sumocfg",
            "<configuration>\n<input>\n<net-file value=\"a.net.xml\"/>\n<route-files value=\"gone.rou.xml\"/>\n</input>\n</configuration>",
        );
        let e = read_sumocfg(&cfg).unwrap_err();
        assert_eq!(e.file, cfg);
        assert_eq!(e.line, Some(4));
        assert_eq!(e.field, "input.route-files");
        assert!(e.message.contains("gone.rou.xml"), "{e}");
        let no_net = write(
            dir.path(),
            "y.sumocfg",
            "<configuration><input/></configuration>",
        );
        assert_eq!(read_sumocfg(&no_net).unwrap_err().field, "input.net-file");
        let bad = write(
            dir.path(),
            "z.sumocfg",
            "<configuration><time><begin value=\"noon\"/></time>",
        );
        let e = read_sumocfg(&bad).unwrap_err();
        assert!(e.field == "time.begin" || e.field == "(syntax)", "{e}");
        let other = write(dir.path(), "w.sumocfg", "<routes/>");
        assert!(
            read_sumocfg(&other)
                .unwrap_err()
                .message
                .contains("<routes>")
        );
    }
}
