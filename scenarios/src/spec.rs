//! Parsing and checking one scenario (a file or a table inside a suite)
//! into a [`ScenarioSpec`]. Every problem is a [`ScenarioError`] naming the
//! file, the line and the field.

use crate::ForecastSettings;
use crate::error::{ScenarioError, Source};
use crate::file::{BackendName, RangeValue, RouteFile, ScenarioFile};
use crate::generators::{GENERATORS, MapParams};
use crate::sumo::{SumoNet, SumoSettings};
use crate::sumocfg::SumoCfg;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::Spanned;
use toml::de::{DeValue, ValueDeserializer};
use trafficloop_core::AgentKind;
use trafficloop_core::traffic::{AgentMix, DriverDistributions};

/// The backend of a scenario, with its settings.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // one per scenario; boxing buys nothing
pub enum Backend {
    /// rapier2d on the scenario's generated or custom map.
    Rapier,
    /// SUMO on a SUMO network.
    Sumo(SumoSettings),
}

impl Backend {
    /// `rapier` or `sumo`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Rapier => "rapier",
            Self::Sumo(_) => "sumo",
        }
    }
}

/// Demand as written: veh/h per named entry group.
#[derive(Debug, Clone, PartialEq)]
pub struct Demand {
    /// Vehicles per hour for every entry group not listed in `flows`.
    pub default_per_hour: f64,
    /// (entry group name, vehicles per hour), in file order.
    pub flows: Vec<(String, f64)>,
    /// Pedestrians per hour per sidewalk entry.
    pub pedestrians_per_hour: f64,
    /// Fraction of each flow that is cyclists (on bike lanes where the entry
    /// has them, else in the vehicle lanes).
    pub cyclist_share: f64,
}

/// The ego vehicle as written.
#[derive(Debug, Clone, PartialEq)]
pub struct EgoSettings {
    /// Entry -> exit names, or explicit lane ids.
    pub route: RouteFile,
    /// Start arc length on the first lane (m).
    pub start_s: f64,
    /// Desired speed (m/s); `None` = the first lane's speed limit.
    pub desired_speed: Option<f64>,
    /// Start time after the run begins (s).
    pub start_time: f64,
}

/// Where a scenario was written, for error messages after loading.
#[derive(Debug, Clone)]
pub(crate) struct Origin {
    pub source: Arc<Source>,
    /// Field path of the scenario table ("" for a scenario file,
    /// `scenarios[2]` for one inline in a suite).
    pub prefix: String,
}

impl Origin {
    pub fn path(&self, field: &str) -> String {
        if self.prefix.is_empty() {
            field.to_string()
        } else {
            format!("{}.{field}", self.prefix)
        }
    }

    pub fn error(&self, field: &str, message: impl Into<String>) -> ScenarioError {
        self.source.error(&self.path(field), message)
    }
}

/// A checked scenario, ready to be instantiated for a seed.
#[derive(Debug, Clone)]
pub struct ScenarioSpec {
    /// Name (unique within a suite; used in run names).
    pub name: String,
    /// Free text.
    pub description: String,
    /// Backend and its settings.
    pub backend: Backend,
    /// Map generator and parameters (rapier backend).
    pub map: Option<MapParams>,
    /// Demand.
    pub demand: Demand,
    /// Relative weights of motorised kinds.
    pub mix: AgentMix,
    /// Driver-model parameter distributions.
    pub drivers: DriverDistributions,
    /// Scored simulation time after the warm-up (s).
    pub duration_s: f64,
    /// Warm-up before scoring starts (s).
    pub warmup_s: f64,
    /// Step length (always 0.1 s).
    pub dt: f64,
    /// Seeds to run.
    pub seeds: Vec<u64>,
    /// Forecasting settings.
    pub forecasting: ForecastSettings,
    /// Optional ego vehicle.
    pub ego: Option<EgoSettings>,
    /// The values of a suite's `[sweep]` this scenario is a point of
    /// (empty outside sweeps).
    pub sweep: Vec<trafficloop_core::SweepValue>,
    /// The values drawn for this member of a `[randomize]` family, as
    /// (path, TOML text); empty for a scenario that is no member.
    pub randomized: Vec<(String, String)>,
    /// The scenario's `[randomize]`: a family, whose runs are one member
    /// per seed (a suite holds the members, [`crate::load_suite`]).
    pub(crate) randomize: Option<crate::randomize::Randomize>,
    pub(crate) origin: Origin,
}

impl ScenarioSpec {
    /// The file the scenario was written in.
    pub fn file(&self) -> &Path {
        &self.origin.source.path
    }

    /// An error about `field` of this scenario, with its file and line.
    pub fn error(&self, field: &str, message: impl Into<String>) -> ScenarioError {
        self.origin.error(field, message)
    }

    /// A digest of everything that determines the scenario's runs (not the
    /// file it was written in): two specs with the same fingerprint simulate
    /// the same traffic for a seed. `--resume` compares it.
    pub fn fingerprint(&self) -> String {
        let text = format!(
            "{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
            self.name,
            self.backend,
            self.map,
            self.demand,
            self.mix,
            self.drivers,
            self.duration_s,
            self.warmup_s,
            self.dt,
            self.seeds,
            self.forecasting,
            self.ego
        );
        // Only members carry drawn values; every other fingerprint stays
        // what it was before families existed.
        let text = if self.randomized.is_empty() && self.randomize.is_none() {
            text
        } else {
            format!("{text}|{:?}|{:?}", self.randomized, self.randomize)
        };
        format!("{:016x}", fnv1a(text.as_bytes()))
    }
}

/// FNV-1a, 64 bit: stable across runs, builds and platforms.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325u64, |h, b| {
        (h ^ *b as u64).wrapping_mul(0x100000001b3)
    })
}

/// Reads and checks a scenario file.
pub fn load_scenario(path: &Path) -> Result<ScenarioSpec, ScenarioError> {
    let source = Source::read(path)?;
    let doc = source.document();
    let span = doc.span();
    let table = Spanned::new(span, DeValue::Table(doc.into_inner()));
    parse_scenario(&source, "", table)
}

/// Parses one scenario table at field path `prefix` of `source`.
pub(crate) fn parse_scenario(
    source: &Arc<Source>,
    prefix: &str,
    table: Spanned<DeValue<'_>>,
) -> Result<ScenarioSpec, ScenarioError> {
    let origin = Origin {
        source: source.clone(),
        prefix: prefix.to_string(),
    };
    let span = table.span();
    let DeValue::Table(mut t) = table.into_inner() else {
        return Err(source.error(prefix, "must be a table describing a scenario"));
    };
    let map_value = t.remove("map");
    let randomize = t
        .remove("randomize")
        .map(|v| crate::randomize::Randomize::parse(source, prefix, v.get_ref()))
        .transpose()?;
    let drivers_written = t.get("drivers").is_some();
    let rest = Spanned::new(span, DeValue::Table(t));
    let file = ScenarioFile::deserialize(ValueDeserializer::from(rest))
        .map_err(|e| source.serde_error(prefix, &e))?;
    let map = match (file.backend, map_value) {
        (BackendName::Rapier, Some(v)) => Some(parse_map(&origin, v)?),
        (BackendName::Rapier, None) => {
            return Err(origin.error("map", format!(
                "is required for the rapier backend: add a [map] table with generator = one of {}",
                GENERATORS.join(", ")
            )));
        }
        (BackendName::Sumo, Some(_)) => {
            return Err(origin.error(
                "map",
                "is not used by the sumo backend (its map comes from [sumo]); remove it",
            ));
        }
        (BackendName::Sumo, None) => None,
    };
    let backend = match file.backend {
        BackendName::Rapier => {
            if file.sumo.is_some() {
                return Err(origin.error("sumo", "is only allowed with backend = \"sumo\""));
            }
            Backend::Rapier
        }
        BackendName::Sumo => {
            let mut settings = sumo_settings(&origin, file.sumo.as_ref())?;
            settings.drivers = drivers_written.then(|| drivers(&file));
            Backend::Sumo(settings)
        }
    };
    let spec = ScenarioSpec {
        name: file.name.clone(),
        description: file.description.clone(),
        backend,
        map,
        demand: Demand {
            default_per_hour: file.demand.default_per_hour,
            flows: file
                .demand
                .flows
                .iter()
                .map(|f| (f.entry.clone(), f.per_hour))
                .collect(),
            pedestrians_per_hour: file.demand.pedestrians_per_hour,
            cyclist_share: file.demand.cyclist_share,
        },
        mix: AgentMix {
            weights: vec![
                (AgentKind::Vehicle, file.mix.vehicle),
                (AgentKind::Bus, file.mix.bus),
                (AgentKind::Motorcyclist, file.mix.motorcyclist),
            ],
        },
        drivers: drivers(&file),
        duration_s: file.duration_s,
        warmup_s: file.warmup_s,
        dt: file.dt,
        seeds: file.seeds.clone(),
        forecasting: file.forecasting,
        ego: file.ego.as_ref().map(|e| EgoSettings {
            route: e.route.clone(),
            start_s: e.start_s,
            desired_speed: e.desired_speed,
            start_time: e.start_time,
        }),
        sweep: Vec::new(),
        randomized: Vec::new(),
        randomize,
        origin,
    };
    crate::check::check_spec(&spec)?;
    if let Backend::Rapier = spec.backend {
        // Entry names and the ego route depend on the map: resolve them once
        // now so a bad name fails at load time, with its line.
        spec.instantiate(spec.seeds[0])?;
    }
    Ok(spec)
}

fn drivers(f: &ScenarioFile) -> DriverDistributions {
    let d = &f.drivers;
    let u = RangeValue::uniform;
    DriverDistributions {
        desire_factor: u(d.desire_factor),
        time_headway: u(d.time_headway),
        max_accel: u(d.max_accel),
        comfort_decel: u(d.comfort_decel),
        min_gap: u(d.min_gap),
        delta: d.delta,
        politeness: u(d.politeness),
        safe_decel: d.safe_decel,
        lane_change_threshold: u(d.lane_change_threshold),
        lane_change_duration: u(d.lane_change_duration),
        gap_acceptance: u(d.gap_acceptance),
        sigma: d.sigma,
    }
}

fn parse_map(origin: &Origin, value: Spanned<DeValue<'_>>) -> Result<MapParams, ScenarioError> {
    let span = value.span();
    let DeValue::Table(mut t) = value.into_inner() else {
        return Err(origin.error("map", "must be a table: [map] with generator = \"...\""));
    };
    let known = GENERATORS.join(", ");
    let name = match t.remove("generator").map(Spanned::into_inner) {
        Some(DeValue::String(s)) => s.to_string(),
        Some(other) => {
            return Err(origin.error(
                "map.generator",
                format!(
                    "must be a string, one of {known}; got a {}",
                    other.type_str()
                ),
            ));
        }
        None => {
            return Err(origin.error(
                "map.generator",
                format!("is required; known generators: {known}"),
            ));
        }
    };
    let rest = Spanned::new(span, DeValue::Table(t));
    match MapParams::deserialize_named(&name, ValueDeserializer::from(rest)) {
        None => Err(origin.error(
            "map.generator",
            format!("unknown generator `{name}`; known generators: {known}"),
        )),
        Some(Err(e)) => Err(origin.source.serde_error(&origin.path("map"), &e)),
        Some(Ok(p)) => Ok(p),
    }
}

fn sumo_settings(
    origin: &Origin,
    sumo: Option<&crate::file::SumoFile>,
) -> Result<SumoSettings, ScenarioError> {
    let Some(s) = sumo else {
        return Err(origin.error(
            "sumo",
            "is required for backend = \"sumo\": give net = \"x.net.xml\" or [sumo.netgenerate]",
        ));
    };
    let dir = origin.source.path.parent().unwrap_or(Path::new("."));
    let resolve = |field: &str, p: &str| {
        let full = dir.join(p);
        if full.is_file() {
            Ok(full)
        } else if full.is_dir() {
            Err(origin.error(
                field,
                format!("`{}` is a folder, not a file", full.display()),
            ))
        } else {
            Err(origin.error(
                field,
                format!(
                    "file `{}` does not exist (paths are relative to the scenario file)",
                    full.display()
                ),
            ))
        }
    };
    let cfg = match &s.sumocfg {
        Some(p) => Some(sumocfg_of(origin, resolve("sumo.sumocfg", p)?)?),
        None => None,
    };
    let net = match (&cfg, &s.net, &s.netgenerate) {
        (Some(c), None, None) => SumoNet::File(c.net.clone()),
        (Some(_), _, _) => {
            return Err(origin.error(
                if s.net.is_some() {
                    "sumo.net"
                } else {
                    "sumo.netgenerate"
                },
                "the .sumocfg names the network (its net-file); remove this field",
            ));
        }
        (None, Some(p), None) => SumoNet::File(resolve("sumo.net", p)?),
        (None, None, Some(g)) => SumoNet::Generate(g.clone()),
        (None, Some(_), Some(_)) => {
            return Err(origin.error(
                "sumo.netgenerate",
                "give either net or [sumo.netgenerate], not both",
            ));
        }
        (None, None, None) => {
            return Err(origin.error(
                "sumo",
                "needs sumocfg = \"x.sumocfg\", net = \"x.net.xml\" or a [sumo.netgenerate] table",
            ));
        }
    };
    let mut routes: Vec<PathBuf> = cfg.iter().flat_map(|c| c.routes.clone()).collect();
    for (i, p) in s.routes.iter().enumerate() {
        routes.push(resolve(&format!("sumo.routes[{i}]"), p)?);
    }
    if cfg.is_none() && routes.is_empty() && s.random_trips.is_none() {
        return Err(origin.error(
            "sumo",
            "needs demand: routes = [\"x.rou.xml\"] or a [sumo.random_trips] table",
        ));
    }
    let start_s = start_time(origin, cfg.as_ref(), &routes, s.random_trips.is_some())?;
    Ok(SumoSettings {
        net,
        routes,
        random_trips: s.random_trips.clone(),
        drivers: None,
        sumocfg: cfg,
        start_s,
    })
}

/// SUMO's time at a run's step 0: the `.sumocfg`'s begin, or the first
/// departure of the route and additional files when that is later (random
/// trips depart from the begin on).
fn start_time(
    origin: &Origin,
    cfg: Option<&SumoCfg>,
    routes: &[PathBuf],
    random_trips: bool,
) -> Result<f64, ScenarioError> {
    let field = if cfg.is_some() {
        "sumo.sumocfg"
    } else {
        "sumo.routes"
    };
    let mut files = routes.to_vec();
    files.extend(cfg.iter().flat_map(|c| c.additional.iter().cloned()));
    let first = crate::sumo_time::first_departure(&files)
        .map_err(|e| origin.error(field, format!("cannot read the demand: {e}")))?;
    let begin = cfg.map_or(0.0, |c| c.begin_s);
    let first = if random_trips { None } else { first };
    Ok(crate::sumo_time::start_time(begin, first, 0.1))
}

/// Reads the `.sumocfg` at `path` (already resolved from `sumo.sumocfg`):
/// its own errors name it, and say which scenario field led there.
fn sumocfg_of(origin: &Origin, path: PathBuf) -> Result<SumoCfg, ScenarioError> {
    crate::sumocfg::read_sumocfg(&path).map_err(|mut e| {
        e.message = format!(
            "{} (the .sumocfg of {}, field `{}`)",
            e.message,
            origin.source.path.display(),
            origin.path("sumo.sumocfg")
        );
        e
    })
}
