//! Hand-built run data for the viz tests (no simulator involved): a two-lane
//! road with a crosswalk, a stop line and a signal; three agents (one ego,
//! one with a gap); two predictors forecasting at two steps.
#![allow(dead_code)]

use std::path::PathBuf;
use trafficloop_core::map::{
    Crosswalk, LaneSpec, SignalController, SignalHead, SignalId, SignalPhase, SignalState, StopLine,
};
use trafficloop_core::{
    AgentId, AgentKind, AgentState, Forecast, LaneId, LaneKind, Maneuver, Map, MapSpec, P2,
    SimEvent, Track, V2,
};
use trafficloop_viz::{
    EgoPlan, MetricSeries, PredictorForecasts, ScenarioLog, ScoreLabel, SignalSample,
};

/// Everything a [`ScenarioLog`] borrows.
pub struct Fixture {
    pub name: String,
    pub seed: u64,
    pub map: Map,
    pub tracks: Vec<Track>,
    pub signals: Vec<SignalSample>,
    pub forecasts: Vec<PredictorForecasts>,
    pub events: Vec<SimEvent>,
    pub ego_plans: Vec<EgoPlan>,
    pub series: Vec<MetricSeries>,
}

/// Steps covered by the fixture tracks.
pub const STEPS: u64 = 60;
/// Modes per predictor.
pub const MODES: [(&str, usize); 2] = [("cv", 3), ("lane-follow", 2)];
/// Forecasting steps.
pub const FORECAST_STEPS: [u64; 2] = [20, 30];
/// Forecast horizon.
pub const HORIZON: usize = 30;

fn lane(y: f64) -> LaneSpec {
    LaneSpec {
        centerline: vec![P2::new(0.0, y), P2::new(50.0, y), P2::new(100.0, y + 2.0)],
        width: 3.5,
        speed_limit: 13.9,
        kind: LaneKind::Vehicle,
        is_intersection: false,
        predecessors: vec![],
        successors: vec![],
        left: None,
        right: None,
    }
}

/// The test map.
pub fn map() -> Map {
    let mut a = lane(0.0);
    let mut b = lane(3.5);
    a.left = Some(LaneId(1));
    b.right = Some(LaneId(0));
    let spec = MapSpec {
        name: "test-road".into(),
        lanes: vec![a, b],
        junction_areas: vec![vec![
            P2::new(60.0, -2.0),
            P2::new(70.0, -2.0),
            P2::new(70.0, -6.0),
            P2::new(60.0, -6.0),
        ]],
        crosswalks: vec![Crosswalk {
            polygon: vec![
                P2::new(40.0, -2.0),
                P2::new(40.0, 5.5),
                P2::new(43.0, 5.5),
                P2::new(43.0, -2.0),
            ],
            lane: None,
            crossing_lanes: vec![LaneId(0), LaneId(1)],
        }],
        stop_lines: vec![StopLine {
            lane: LaneId(0),
            s: 38.0,
            segment: [P2::new(38.0, -1.75), P2::new(38.0, 1.75)],
        }],
        signal_heads: vec![SignalHead {
            id: SignalId(0),
            lane: LaneId(0),
            position: P2::new(38.0, -3.0),
            controller: 0,
            group: 0,
        }],
        signal_controllers: vec![SignalController {
            phases: vec![
                SignalPhase {
                    duration: 3.0,
                    states: vec![SignalState::Green],
                },
                SignalPhase {
                    duration: 3.0,
                    states: vec![SignalState::Red],
                },
            ],
            offset: 0.0,
        }],
        entries: vec![],
    };
    Map::build(spec).expect("test map builds")
}

/// A straight-line track at `speed` from `start` along `heading`, valid over
/// `steps` except `gap`.
#[allow(clippy::too_many_arguments)] // one call per agent in the fixtures, each argument named there
fn track(
    id: u32,
    kind: AgentKind,
    start: P2,
    heading: f64,
    speed: f64,
    steps: std::ops::Range<u64>,
    gap: Option<std::ops::Range<u64>>,
    ego: bool,
) -> Track {
    let (length, width) = kind.default_size();
    let dir = V2::new(heading.cos(), heading.sin());
    let states = steps
        .clone()
        .map(|k| {
            let valid = gap.as_ref().is_none_or(|g| !g.contains(&k));
            let t = (k - steps.start) as f64 * 0.1;
            AgentState {
                id: AgentId(id),
                kind,
                position: start + dir * speed * t,
                heading,
                velocity: dir * speed,
                acceleration: V2::new(0.0, 0.0),
                length,
                width,
                lane: (kind != AgentKind::Pedestrian).then_some(LaneId(0)),
                valid,
                maneuver: Maneuver::Straight,
                is_ego: ego,
            }
        })
        .collect();
    Track {
        id: AgentId(id),
        kind,
        start_step: steps.start,
        states,
    }
}

/// Forecast `modes` modes for the agents valid at `step`: constant velocity
/// with the heading fanned out.
fn forecasts(predictor: &str, modes: usize, step: u64, tracks: &[Track]) -> PredictorForecasts {
    let mut out = Vec::new();
    for t in tracks {
        let Some(s) = t.at(step) else { continue };
        let mut trajs = Vec::new();
        for k in 0..modes {
            let h = s.heading + (k as f64 - (modes as f64 - 1.0) / 2.0) * 0.1;
            let d = V2::new(h.cos(), h.sin()) * s.speed().max(0.5);
            trajs.push(
                (1..=HORIZON)
                    .map(|i| s.position + d * (i as f64 * 0.1))
                    .collect(),
            );
        }
        let raw: Vec<f64> = (0..modes).map(|k| 1.0 + k as f64).collect();
        let sum: f64 = raw.iter().sum();
        out.push(Forecast {
            agent: t.id,
            modes: trajs,
            probabilities: raw.iter().map(|r| r / sum).collect(),
            std_devs: None,
        });
    }
    let scores = out
        .iter()
        .enumerate()
        .map(|(i, _)| {
            (i != 1).then_some(ScoreLabel {
                min_ade: 0.3 + 0.1 * i as f64,
                min_fde: 1.5 + i as f64,
                miss: i > 0,
            })
        })
        .collect();
    PredictorForecasts {
        predictor: predictor.into(),
        made_at_step: step,
        forecasts: out,
        scores,
    }
}

/// The fixture; `variant` shifts one agent so recordings differ.
pub fn fixture(variant: u32) -> Fixture {
    let map = map();
    let tracks = vec![
        track(
            1,
            AgentKind::Vehicle,
            P2::new(5.0 + variant as f64, 0.0),
            0.0,
            8.0,
            0..STEPS,
            None,
            true,
        ),
        track(
            2,
            AgentKind::Vehicle,
            P2::new(0.0, 3.5),
            0.0,
            10.0,
            5..STEPS,
            Some(40..45),
            false,
        ),
        track(
            3,
            AgentKind::Pedestrian,
            P2::new(41.5, -2.0),
            std::f64::consts::FRAC_PI_2,
            1.2,
            0..26,
            None,
            false,
        ),
    ];
    let mut sets = Vec::new();
    for step in FORECAST_STEPS {
        for (p, k) in MODES {
            sets.push(forecasts(p, k, step, &tracks));
        }
    }
    let signals = (0..STEPS)
        .map(|k| SignalSample {
            step: k,
            states: vec![(
                SignalId(0),
                if (k / 30) % 2 == 0 {
                    SignalState::Green
                } else {
                    SignalState::Red
                },
            )],
        })
        .collect();
    let events = vec![
        SimEvent::Spawn {
            step: 5,
            agent: AgentId(2),
            kind: AgentKind::Vehicle,
        },
        SimEvent::Signal {
            step: 30,
            signal: SignalId(0),
            state: SignalState::Red,
        },
        SimEvent::Collision {
            step: 33,
            a: AgentId(1),
            b: AgentId(2),
            kinds: (AgentKind::Vehicle, AgentKind::Vehicle),
            relative_speed: 2.0,
        },
        SimEvent::Despawn {
            step: 26,
            agent: AgentId(3),
        },
    ];
    let ego_plans = FORECAST_STEPS
        .iter()
        .map(|&s| EgoPlan {
            step: s,
            points: (0..10)
                .map(|i| P2::new(5.0 + 0.8 * s as f64 + i as f64 * 2.0, 0.0))
                .collect(),
        })
        .collect();
    let series = vec![MetricSeries {
        predictor: "cv".into(),
        name: "dac_k6".into(),
        points: vec![(20, 1.0), (30, 0.95)],
    }];
    Fixture {
        name: format!("road-{variant}"),
        seed: 7,
        map,
        tracks,
        signals,
        forecasts: sets,
        events,
        ego_plans,
        series,
    }
}

impl Fixture {
    /// The log over this fixture.
    pub fn log(&self) -> ScenarioLog<'_> {
        ScenarioLog {
            name: &self.name,
            seed: self.seed,
            dt: 0.1,
            history_steps: 20,
            future_steps: HORIZON,
            map: &self.map,
            tracks: &self.tracks,
            signals: &self.signals,
            forecasts: &self.forecasts,
            events: &self.events,
            ego_plans: &self.ego_plans,
            metric_series: &self.series,
        }
    }
}

/// The `rerun` CLI of the reference venv; fails the test with the fix when missing.
pub fn rerun_cli() -> PathBuf {
    let bin = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.venv-ref/bin/rerun");
    assert!(
        bin.is_file(),
        "{} is missing: run scripts/bootstrap (it installs rerun-sdk==0.36.3 into .venv-ref)",
        bin.display()
    );
    bin
}

/// Runs `rerun rrd <args>`; returns (success, stdout + stderr).
pub fn rrd(args: &[&std::ffi::OsStr]) -> (bool, String) {
    let out = std::process::Command::new(rerun_cli())
        .arg("rrd")
        .args(args)
        .output()
        .expect("rerun CLI runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}
