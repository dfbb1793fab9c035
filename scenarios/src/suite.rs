//! Suite files: a named list of scenarios (files relative to the suite, or
//! inline `[[scenarios]]` tables) x seeds, with optional overrides.

use crate::error::{ScenarioError, Source};
use crate::scenario::Scenario;
use crate::spec::{ScenarioSpec, load_scenario, parse_scenario};
use crate::sweep::Sweep;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::Spanned;
use toml::de::{DeValue, ValueDeserializer};
use trafficloop_core::RunId;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SuiteFile {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    scenario_files: Vec<String>,
    #[serde(default)]
    seeds: Option<Vec<u64>>,
    #[serde(default)]
    duration_s: Option<f64>,
    #[serde(default)]
    warmup_s: Option<f64>,
}

/// A loaded suite.
#[derive(Debug, Clone)]
pub struct Suite {
    /// Suite name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The suite file.
    pub path: PathBuf,
    /// Scenarios (files first, in listed order, then inline ones), with the
    /// suite's overrides applied.
    pub scenarios: Vec<ScenarioSpec>,
}

/// One scenario x seed of a suite.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// The scenario.
    pub scenario: Arc<ScenarioSpec>,
    /// Seed of this run.
    pub seed: u64,
}

impl RunSpec {
    /// The run's identity, e.g. `intersection4__seed3`.
    pub fn run_id(&self) -> RunId {
        RunId::new(self.scenario.name.clone(), self.seed)
    }

    /// Instantiates the scenario for this run's seed.
    pub fn instantiate(&self) -> Result<Scenario, ScenarioError> {
        self.scenario.instantiate(self.seed)
    }
}

impl Suite {
    /// Every scenario x seed, scenarios in suite order, seeds in listed order.
    pub fn runs(&self) -> Vec<RunSpec> {
        self.scenarios
            .iter()
            .flat_map(|s| {
                let s = Arc::new(s.clone());
                s.seeds.clone().into_iter().map(move |seed| RunSpec {
                    scenario: s.clone(),
                    seed,
                })
            })
            .collect()
    }
}

/// Reads a suite and every scenario it lists; the first problem found is
/// returned with its file, line and field.
pub fn load_suite(path: &Path) -> Result<Suite, ScenarioError> {
    let source = Source::read(path)?;
    let doc = source.document();
    let span = doc.span();
    let mut table = doc.into_inner();
    let inline = table.remove("scenarios");
    let sweep = table
        .remove("sweep")
        .map(|v| Sweep::parse(&source, v.get_ref()))
        .transpose()?;
    let file = SuiteFile::deserialize(ValueDeserializer::from(Spanned::new(
        span,
        DeValue::Table(table),
    )))
    .map_err(|e| source.serde_error("", &e))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut scenarios = Vec::new();
    for (i, f) in file.scenario_files.iter().enumerate() {
        let p = dir.join(f);
        if !p.is_file() {
            let message = if p.is_dir() {
                format!("`{}` is a folder; name a scenario .toml file", p.display())
            } else {
                format!(
                    "file `{}` does not exist (paths are relative to the suite file)",
                    p.display()
                )
            };
            return Err(source.error(&format!("scenario_files[{i}]"), message));
        }
        match &sweep {
            None => scenarios.push(load_scenario(&p)?),
            Some(sw) => {
                let scenario = Source::read(&p)?;
                let doc = scenario.document();
                let span = doc.span();
                let t = Spanned::new(span, DeValue::Table(doc.into_inner()));
                scenarios.extend(sw.expand(&source, &scenario, "", &t)?);
            }
        }
    }
    if let Some(v) = inline {
        let DeValue::Array(items) = v.into_inner() else {
            return Err(source.error("scenarios", "must be an array of tables: [[scenarios]]"));
        };
        for (i, item) in items.iter().enumerate() {
            let prefix = format!("scenarios[{i}]");
            match &sweep {
                None => scenarios.push(parse_scenario(&source, &prefix, item.clone())?),
                Some(sw) => scenarios.extend(sw.expand(&source, &source, &prefix, item)?),
            }
        }
    }
    if scenarios.is_empty() {
        return Err(source.error(
            "scenario_files",
            "the suite lists no scenarios: add scenario_files = [...] or [[scenarios]]",
        ));
    }
    for (i, s) in scenarios.iter().enumerate() {
        if scenarios[..i].iter().any(|o| o.name == s.name) {
            return Err(s.error(
                "name",
                format!(
                    "scenario name `{}` is used twice in suite `{}`",
                    s.name, file.name
                ),
            ));
        }
    }
    if let Some(seeds) = &file.seeds {
        if seeds.is_empty() {
            return Err(source.error("seeds", "must list at least one seed"));
        }
        for (i, s) in seeds.iter().enumerate() {
            if seeds[..i].contains(s) {
                return Err(
                    source.error(&format!("seeds[{i}]"), format!("seed {s} is listed twice"))
                );
            }
        }
    }
    for (field, v, hi) in [
        ("duration_s", file.duration_s, 86_400.0),
        ("warmup_s", file.warmup_s, 3_600.0),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && (0.0..=hi).contains(&v) && (field == "warmup_s" || v > 0.0))
        {
            let low = if field == "warmup_s" { ">= 0" } else { "> 0" };
            return Err(source.error(field, format!("must be {low} and <= {hi} s, got {v}")));
        }
    }
    for s in &mut scenarios {
        if let Some(seeds) = &file.seeds {
            s.seeds = seeds.clone();
        }
        if let Some(d) = file.duration_s {
            s.duration_s = d;
        }
        if let Some(w) = file.warmup_s {
            s.warmup_s = w;
        }
    }
    // A `[randomize]` family runs one member per seed, each drawn and
    // checked now, so a bad draw fails the load, not a run.
    let mut members = Vec::with_capacity(scenarios.len());
    for s in &scenarios {
        members.extend(s.members()?);
    }
    Ok(Suite {
        name: file.name,
        description: file.description,
        path: path.to_path_buf(),
        scenarios: members,
    })
}
