//! One `python -m trafficloop.serve` child process: started, greeted, asked
//! and answered over its stdin/stdout, with a time limit on every answer.
//!
//! Writes go through a thread and answers come back through another, so a
//! child that hangs (or stops reading) is noticed by the time limit rather
//! than blocking the caller; its stderr is passed through to ours and the
//! last lines are kept for error messages.

use super::PROTOCOL_VERSION;
use super::frame::FrameMode;
use super::request::MapCache;
use super::spec::PythonSpec;
use super::wire::{Message, ReadError, read_message, write_bytes};
use crate::lane_completion::LaneCompletionConfig;
use crate::lane_projection::LaneProjectionConfig;
use crate::mode_ranking::ModeRankingConfig;
use crate::refinement::Refinements;
use std::collections::VecDeque;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Lines of the child's stderr kept for error messages.
const STDERR_TAIL: usize = 40;

/// What went wrong talking to the child.
#[derive(Debug)]
pub enum CallError {
    /// The user's code raised: its exception and traceback.
    Raised(String),
    /// The process is unusable (exited, hung, spoke garbage); it was stopped.
    Dead(String),
}

/// A running server process and what the session knows of it.
pub struct Session {
    child: Child,
    to_child: Sender<Vec<u8>>,
    from_child: Receiver<Result<Message, ReadError>>,
    stderr: Arc<Mutex<VecDeque<String>>>,
    /// Maps the child already holds.
    pub maps: MapCache,
    /// The frame the predictor asked for.
    pub frame: FrameMode,
    /// What trafficloop does to its forecasts: the lane projection (its
    /// class attribute `lane_projection`: the largest offset in m, a pair
    /// with the off-road one, or `None`), the lane completion
    /// (`lane_completion`: `(modes, min_separation_m)`, or `None`) and the
    /// mode ranking (`mode_ranking`: `(spread_m, lane_follow_m,
    /// lane_follow_weight)`, or `None`).
    pub refinements: Refinements,
    /// Call time limit.
    timeout: Duration,
    python: PathBuf,
    name: String,
}

impl Session {
    /// Starts the child and waits for its `ready` (the predictor constructed).
    pub fn start(python: &Path, spec: &PythonSpec, timeout: Duration) -> Result<Self, CallError> {
        let mut child = Command::new(python)
            .args(["-u", "-m", "trafficloop.serve", "--predictor"])
            .arg(spec.serve_argument())
            .arg("--options")
            .arg(spec.options_json())
            .env("PYTHONUNBUFFERED", "1")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| {
                CallError::Dead(format!(
                    "cannot start `{}` ({e}); name an interpreter with --python PATH or $TRAFFICLOOP_PYTHON",
                    python.display()
                ))
            })?;
        let stdin = child.stdin.take().expect("piped stdin");
        let stdout = child.stdout.take().expect("piped stdout");
        let stderr = child.stderr.take().expect("piped stderr");
        let tail = Arc::new(Mutex::new(VecDeque::new()));
        forward_stderr(stderr, tail.clone(), spec.class.clone());
        let to_child = writer_thread(stdin);
        let (tx, from_child) = channel();
        std::thread::spawn(move || {
            let mut r = BufReader::with_capacity(1 << 16, stdout);
            loop {
                let m = read_message(&mut r);
                let stop = m.is_err();
                if tx.send(m).is_err() || stop {
                    break;
                }
            }
        });
        let mut s = Self {
            child,
            to_child,
            from_child,
            stderr: tail,
            maps: MapCache::default(),
            frame: FrameMode::Translate,
            refinements: Refinements::default(),
            timeout,
            python: python.to_path_buf(),
            name: spec.name.clone(),
        };
        let hello = Message::new(
            "hello",
            &[("protocol_version", PROTOCOL_VERSION.to_string())],
        );
        let ready = s.call(&hello)?;
        let version = ready
            .field("protocol_version")
            .unwrap_or("none")
            .to_string();
        if version != PROTOCOL_VERSION.to_string() {
            let msg = format!(
                "its trafficloop package speaks protocol {version}, this binary {PROTOCOL_VERSION}: \
                 reinstall the package of this trafficloop ({})",
                install_hint(python)
            );
            s.kill();
            return Err(CallError::Dead(msg));
        }
        s.refinements = Refinements {
            projection: lane_projection(ready.field("lane_projection_max_offset_m"))
                .map_err(CallError::Dead)?,
            completion: lane_completion(ready.field("lane_completion")).map_err(CallError::Dead)?,
            ranking: mode_ranking(ready.field("mode_ranking")).map_err(CallError::Dead)?,
        };
        let frame = ready.field("frame").unwrap_or("translate").to_string();
        s.frame = FrameMode::parse(&frame).ok_or_else(|| {
            CallError::Dead(format!(
                "its class declares frame = {frame:?}; expected \"translate\" or \"focal-heading\""
            ))
        })?;
        Ok(s)
    }

    /// Sends `msg` and waits for the answer.
    pub fn call(&mut self, msg: &Message) -> Result<Message, CallError> {
        let bytes = msg
            .encode()
            .map_err(|e| CallError::Dead(format!("encoding the request: {e}")))?;
        if self.to_child.send(bytes).is_err() {
            return Err(self.died("its stdin closed"));
        }
        let reply = match self.from_child.recv_timeout(self.timeout) {
            Ok(Ok(m)) => m,
            Ok(Err(ReadError::Closed)) | Err(RecvTimeoutError::Disconnected) => {
                return Err(self.died("it exited before answering"));
            }
            Ok(Err(ReadError::Bad(e))) => {
                return Err(self.died(&format!("its answer is not a protocol message ({e})")));
            }
            Err(RecvTimeoutError::Timeout) => {
                self.kill();
                return Err(CallError::Dead(format!(
                    "no answer within {:.0} s (--python-timeout); the process was stopped{}",
                    self.timeout.as_secs_f64(),
                    self.tail_text()
                )));
            }
        };
        if reply.kind() == "error" {
            let text = reply
                .field("traceback")
                .or_else(|| reply.field("message"))
                .unwrap_or("an exception without a message");
            return Err(CallError::Raised(text.to_string()));
        }
        Ok(reply)
    }

    fn died(&mut self, what: &str) -> CallError {
        // Give the exit status and the last stderr lines a moment to arrive.
        let status = wait_briefly(&mut self.child);
        let tail = self.tail_text();
        let lines = self
            .stderr
            .lock()
            .map(|t| t.iter().cloned().collect::<Vec<_>>().join("\n"));
        let hint = lines
            .ok()
            .and_then(|t| missing_module_hint(&t, &self.python));
        self.kill();
        let status = status.map(|s| format!(" ({s})")).unwrap_or_default();
        CallError::Dead(match hint {
            Some(h) => format!("{what}{status}: {h}"),
            None => format!("{what}{status}{tail}"),
        })
    }

    fn tail_text(&self) -> String {
        let t = self
            .stderr
            .lock()
            .map(|t| t.iter().cloned().collect::<Vec<_>>());
        match t {
            Ok(lines) if !lines.is_empty() => {
                format!("; its stderr ended with:\n{}", lines.join("\n"))
            }
            _ => String::new(),
        }
    }

    /// Stops the child.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// The predictor name the session serves.
    pub fn name(&self) -> &str {
        &self.name
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        self.kill();
    }
}

fn wait_briefly(child: &mut Child) -> Option<std::process::ExitStatus> {
    for _ in 0..50 {
        if let Ok(Some(s)) = child.try_wait() {
            std::thread::sleep(Duration::from_millis(20));
            return Some(s);
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    None
}

fn writer_thread(mut stdin: ChildStdin) -> Sender<Vec<u8>> {
    let (tx, rx) = channel::<Vec<u8>>();
    std::thread::spawn(move || {
        for bytes in rx {
            if write_bytes(&mut stdin, &bytes).is_err() {
                break;
            }
        }
    });
    tx
}

fn forward_stderr(
    stderr: std::process::ChildStderr,
    tail: Arc<Mutex<VecDeque<String>>>,
    label: String,
) {
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            eprintln!("[{label}] {line}");
            if let Ok(mut t) = tail.lock() {
                if t.len() == STDERR_TAIL {
                    t.pop_front();
                }
                t.push_back(line);
            }
        }
    });
}

/// The folder of this repository's Python package, for install hints.
pub fn package_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(|p| p.join("python"))
        .unwrap_or_else(|| PathBuf::from("python"))
}

fn install_hint(python: &Path) -> String {
    format!(
        "`{} -m pip install {}`",
        python.display(),
        package_dir().display()
    )
}

fn missing_module_hint(stderr: &str, python: &Path) -> Option<String> {
    if stderr.contains("No module named trafficloop")
        || stderr.contains("No module named 'trafficloop'")
    {
        return Some(format!(
            "`{}` has no `trafficloop` package; install it with {}",
            python.display(),
            install_hint(python)
        ));
    }
    for module in ["pyarrow", "numpy"] {
        if stderr.contains(&format!("No module named '{module}'")) {
            return Some(format!(
                "`{}` has no `{module}`; install it with `{} -m pip install pyarrow numpy`",
                python.display(),
                python.display()
            ));
        }
    }
    None
}

/// The completion a predictor's `ready` asks for: none when the field is
/// absent or empty, else `modes,min_separation_m` and optionally
/// `,max_acceleration_mps2`, `,max_deceleration_mps2`, `,lane_change_s`,
/// `,stop_deceleration_mps2`, `,road_speed_mps2` and `,lane_change_drift_mps`,
/// in that order.
fn lane_completion(field: Option<&str>) -> Result<LaneCompletionConfig, String> {
    let Some(text) = field.filter(|t| !t.is_empty()) else {
        return Ok(LaneCompletionConfig::default());
    };
    let limit = LaneCompletionConfig::MAX_SEPARATION_M;
    let most = LaneCompletionConfig::MAX_ACCELERATION;
    let longest = LaneCompletionConfig::MAX_LANE_CHANGE_S;
    let drift = LaneCompletionConfig::MAX_DRIFT_MPS;
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let number = |t: &str, hi: f64| t.parse::<f64>().ok().filter(|x| (0.0..=hi).contains(x));
    let parsed = match parts[..] {
        [m, d, ref rest @ ..] if rest.len() <= 6 => {
            let modes = m.parse::<usize>().ok().filter(|m| *m >= 1);
            let opt = |k: usize, hi: f64| rest.get(k).map_or(Some(0.0), |r| number(r, hi));
            let optional = [
                opt(0, most),
                opt(1, most),
                opt(2, longest),
                opt(3, most),
                opt(4, most),
                opt(5, drift),
            ];
            match (modes, number(d, limit), optional) {
                (
                    Some(modes),
                    Some(sep),
                    [
                        Some(accel),
                        Some(decel),
                        Some(change),
                        Some(stop),
                        Some(road),
                        Some(drift),
                    ],
                ) => Some(LaneCompletionConfig {
                    enabled: true,
                    modes,
                    min_separation_m: sep,
                    max_acceleration_mps2: accel,
                    max_deceleration_mps2: decel,
                    lane_change_s: change,
                    lane_change_drift_mps: drift,
                    stop_deceleration_mps2: stop,
                    road_speed_mps2: road,
                }),
                _ => None,
            }
        }
        _ => None,
    };
    parsed.ok_or_else(|| {
        format!(
            "its class declares lane_completion = ({text}); expected None or (modes, min_separation_m), \
             optionally followed by max_acceleration_mps2, max_deceleration_mps2, lane_change_s, \
             stop_deceleration_mps2, road_speed_mps2 and lane_change_drift_mps: a whole number of \
             modes >= 1, a distance in metres in [0, {limit}], rates in m/s² in [0, {most}], a \
             duration in s in [0, {longest}] and a speed in m/s in [0, {drift}] \
             (e.g. (2, 1.0) or (3, 1.0, 2.0, 6.0, 3.0, 4.0))"
        )
    })
}

/// The ranking a predictor's `ready` asks for: none when the field is
/// absent or empty, else `spread_m,lane_follow_m,lane_follow_weight` and
/// optionally `,standing_weight` (else the same as `lane_follow_weight`).
fn mode_ranking(field: Option<&str>) -> Result<ModeRankingConfig, String> {
    let Some(text) = field.filter(|t| !t.is_empty()) else {
        return Ok(ModeRankingConfig::default());
    };
    let (width, most) = (
        ModeRankingConfig::MAX_WIDTH_M,
        ModeRankingConfig::MAX_WEIGHT,
    );
    let numbers: Option<Vec<f64>> = text.split(',').map(|t| t.trim().parse().ok()).collect();
    let is_width = |w: f64| w > 0.0 && w <= width;
    let is_weight = |w: f64| (0.0..=most).contains(&w);
    let parsed = match numbers.as_deref() {
        Some(&[spread, lane, weight, ref standing @ ..])
            if standing.len() <= 1
                && is_width(spread)
                && is_width(lane)
                && is_weight(weight)
                && standing.iter().all(|w| is_weight(*w)) =>
        {
            Some(ModeRankingConfig {
                enabled: true,
                spread_m: spread,
                lane_follow_m: lane,
                lane_follow_weight: weight,
                standing_weight: standing.first().copied().unwrap_or(weight),
            })
        }
        _ => None,
    };
    parsed.ok_or_else(|| {
        format!(
            "its class declares mode_ranking = ({text}); expected None or (spread_m, lane_follow_m, \
             lane_follow_weight) or (spread_m, lane_follow_m, lane_follow_weight, standing_weight): \
             widths in metres in (0, {width}] and weights in [0, {most}] (e.g. (1.0, 0.5, 1.0))"
        )
    })
}

/// The projection a predictor's `ready` asks for: none when the field is
/// absent or empty, else on with that largest offset (m), and the largest
/// offset of a mode off the road after a comma.
fn lane_projection(field: Option<&str>) -> Result<LaneProjectionConfig, String> {
    let off = LaneProjectionConfig::default();
    let Some(text) = field.filter(|t| !t.is_empty()) else {
        return Ok(off);
    };
    let limit = LaneProjectionConfig::MAX_OFFSET_LIMIT_M;
    let number = |t: &str| t.trim().parse::<f64>().ok();
    let (max, offroad) = match text.split_once(',') {
        Some((m, o)) => (number(m), number(o)),
        None => (number(text), Some(0.0)),
    };
    match (max, offroad) {
        (Some(d), Some(o)) if d > 0.0 && d <= limit && (0.0..=limit).contains(&o) => {
            Ok(LaneProjectionConfig {
                enabled: true,
                max_offset_m: d,
                offroad_offset_m: o,
            })
        }
        _ => Err(format!(
            "its class declares lane_projection = {text}; expected None or the largest offset in metres, a number in (0, {limit}] (e.g. 2.0), \
             or that and the largest offset of a mode that leaves the road, in [0, {limit}] (e.g. (3.0, 10.0))"
        )),
    }
}
