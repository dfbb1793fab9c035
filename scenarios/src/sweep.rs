//! A suite's `[sweep]`: scenario parameters varied over a grid or a list,
//! each point a scenario of its own.
//!
//! ```toml
//! [sweep]
//! mode = "grid"                          # every combination (default); "list": i-th values together
//! drivers.time_headway = [1.0, 1.5, 2.0] # any scenario field, as a dotted path
//! "demand.default_per_hour" = [300, 600]
//! ```
//!
//! Every scenario of the suite is expanded: the values are written into the
//! scenario's own table before it is checked, so a swept value is checked
//! like one written in the file, and any field the scenario format has can
//! be swept. Parameters are taken in the order of their paths. A point's
//! scenario is named `{scenario}-{parameter}_{value}-...` (the last part of
//! each path) and carries its [`SweepValue`]s into the run's results.

use crate::error::{ScenarioError, Source};
use crate::file::{DemandFile, DriversFile, MixFile};
use crate::spec::{ScenarioSpec, parse_scenario};
use std::borrow::Cow;
use std::sync::Arc;
use toml::Spanned;
use toml::de::{DeTable, DeValue};
use trafficloop_core::SweepValue;

/// How the parameters' values combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    /// Every combination.
    Grid,
    /// The i-th value of every parameter together (equal lengths).
    List,
}

/// A parsed `[sweep]` table.
#[derive(Debug, Clone)]
pub(crate) struct Sweep {
    mode: Mode,
    /// (dotted path, its values as TOML text), in path order.
    parameters: Vec<(String, Vec<String>)>,
}

/// Most scenario runs one sweep may make per scenario.
const MAX_POINTS: usize = 10_000;

/// The TOML text of a value.
pub(crate) fn text(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => format!("{s:?}"),
        DeValue::Integer(i) => i.as_str().to_string(),
        DeValue::Float(f) => f.as_str().to_string(),
        DeValue::Boolean(b) => b.to_string(),
        DeValue::Datetime(d) => d.to_string(),
        DeValue::Array(a) => {
            let items: Vec<String> = a.iter().map(|x| text(x.get_ref())).collect();
            format!("[{}]", items.join(", "))
        }
        DeValue::Table(_) => "{...}".to_string(),
    }
}

/// The numbers in a value's TOML text (one for a number, several for an
/// array of numbers); `None` for anything else.
fn numbers(text: &str) -> Option<Vec<f64>> {
    let inner = text.trim().trim_start_matches('[').trim_end_matches(']');
    inner
        .split(',')
        .map(|x| x.trim().replace('_', "").parse::<f64>().ok())
        .collect()
}

impl Sweep {
    /// Reads `[sweep]` of `source` (the suite).
    pub(crate) fn parse(source: &Source, value: &DeValue<'_>) -> Result<Sweep, ScenarioError> {
        let DeValue::Table(t) = value else {
            return Err(source.error("sweep", "must be a table: [sweep] with field = [values]"));
        };
        let mut mode = Mode::Grid;
        let mut parameters = Vec::new();
        for (k, v) in t.iter() {
            if k.get_ref() == "mode" {
                mode = match v.get_ref().as_str() {
                    Some("grid") => Mode::Grid,
                    Some("list") => Mode::List,
                    _ => {
                        return Err(source.error(
                            "sweep.mode",
                            format!("is {}; write \"grid\" or \"list\"", text(v.get_ref())),
                        ));
                    }
                };
                continue;
            }
            collect(source, k.get_ref(), v.get_ref(), &mut parameters)?;
        }
        if parameters.is_empty() {
            return Err(source.error(
                "sweep",
                "names no parameter: add e.g. drivers.time_headway = [1.0, 1.5]",
            ));
        }
        if mode == Mode::List {
            let n = parameters[0].1.len();
            if let Some((p, v)) = parameters.iter().find(|(_, v)| v.len() != n) {
                return Err(source.error(
                    &format!("sweep.{p}"),
                    format!(
                        "has {} values but sweep.{} has {n}; with mode = \"list\" every parameter lists as many",
                        v.len(),
                        parameters[0].0
                    ),
                ));
            }
        }
        let sweep = Sweep { mode, parameters };
        let points = sweep.points_len();
        if points > MAX_POINTS {
            return Err(source.error(
                "sweep",
                format!("makes {points} points per scenario; at most {MAX_POINTS}: sweep fewer values or use mode = \"list\""),
            ));
        }
        Ok(sweep)
    }

    fn points_len(&self) -> usize {
        match self.mode {
            Mode::List => self.parameters[0].1.len(),
            Mode::Grid => self
                .parameters
                .iter()
                .fold(1usize, |n, (_, v)| n.saturating_mul(v.len())),
        }
    }

    /// The value index of each parameter, per point, in order (the last
    /// parameter varies fastest).
    fn points(&self) -> Vec<Vec<usize>> {
        let n = self.points_len();
        (0..n)
            .map(|mut i| match self.mode {
                Mode::List => vec![i; self.parameters.len()],
                Mode::Grid => {
                    let mut idx = vec![0; self.parameters.len()];
                    for (slot, (_, values)) in idx.iter_mut().zip(&self.parameters).rev() {
                        *slot = i % values.len();
                        i /= values.len();
                    }
                    idx
                }
            })
            .collect()
    }

    /// The scenarios of every point of the scenario `table` (at `prefix`
    /// of `scenario_source`); `suite` names the sweep in errors.
    pub(crate) fn expand(
        &self,
        suite: &Source,
        scenario_source: &Arc<Source>,
        prefix: &str,
        table: &Spanned<DeValue<'_>>,
    ) -> Result<Vec<ScenarioSpec>, ScenarioError> {
        let base = parse_scenario(scenario_source, prefix, table.clone())?;
        let mut out = Vec::new();
        for point in self.points() {
            let mut t = table.clone();
            let mut name = base.name.clone();
            let mut values = Vec::new();
            for ((path, options), &i) in self.parameters.iter().zip(&point) {
                let value = &options[i];
                let parsed = DeValue::parse(value).map_err(|e| {
                    suite.error(&format!("sweep.{path}"), format!("value {value}: {e}"))
                })?;
                let own = value_at(table.get_ref(), path).map(|v| text(v.get_ref()));
                let in_distribution = match own {
                    Some(own) => same_value(&own, value),
                    None => default_of(path).is_some_and(|d| same_value(&d, value)),
                };
                if !set_path(&mut t, path, parsed) {
                    return Err(suite.error(
                        &format!("sweep.{path}"),
                        format!(
                            "scenario `{}` has a value at a part of `{path}` that is not a table",
                            base.name
                        ),
                    ));
                }
                let short = path.rsplit('.').next().unwrap_or(path);
                name.push_str(&format!("-{short}_{}", name_part(value)));
                values.push(SweepValue {
                    parameter: path.clone(),
                    value: value.clone(),
                    number: numbers(value).filter(|n| n.len() == 1).map(|n| n[0]),
                    in_distribution,
                });
            }
            set_path(
                &mut t,
                "name",
                Spanned::new(0..0, DeValue::String(Cow::Owned(name.clone()))),
            );
            let mut spec = parse_scenario(scenario_source, prefix, t).map_err(|e| {
                suite.error(
                    "sweep",
                    format!("point {} of scenario `{}`: {e}", name, base.name),
                )
            })?;
            spec.sweep = values;
            out.push(spec);
        }
        Ok(out)
    }
}

/// Flattens `[sweep]`'s tables into (dotted path, values).
fn collect(
    source: &Source,
    path: &str,
    v: &DeValue<'_>,
    out: &mut Vec<(String, Vec<String>)>,
) -> Result<(), ScenarioError> {
    match v {
        DeValue::Table(t) => {
            for (k, v) in t.iter() {
                collect(source, &format!("{path}.{}", k.get_ref()), v.get_ref(), out)?;
            }
            Ok(())
        }
        DeValue::Array(a) if !a.is_empty() => {
            let values: Vec<String> = a.iter().map(|x| text(x.get_ref())).collect();
            if let Some((i, _)) = values
                .iter()
                .enumerate()
                .find(|(i, x)| values[..*i].contains(x))
            {
                return Err(source.error(
                    &format!("sweep.{path}[{i}]"),
                    format!("value {} is listed twice", values[i]),
                ));
            }
            if path == "name" || path == "seeds" || path.starts_with("sweep") {
                return Err(source.error(
                    &format!("sweep.{path}"),
                    "cannot be swept: names are made from the values, and seeds are the suite's `seeds`",
                ));
            }
            out.push((path.to_string(), values));
            Ok(())
        }
        other => Err(source.error(
            &format!("sweep.{path}"),
            format!(
                "is {}; a swept parameter lists its values: {path} = [a, b, ...]",
                text(other)
            ),
        )),
    }
}

/// A value as part of a scenario name: letters, digits, `.`, `-` and `_` kept,
/// the rest `_`.
fn name_part(value: &str) -> String {
    let kept: String = value
        .chars()
        .filter(|c| !matches!(c, '[' | ']' | '"' | ' '))
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect();
    kept.trim_matches('_').to_string()
}

fn same_value(a: &str, b: &str) -> bool {
    match (numbers(a), numbers(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// The value at `path` of a table, if written there.
fn value_at<'a, 'i>(v: &'a DeValue<'i>, path: &str) -> Option<&'a Spanned<DeValue<'i>>> {
    let (head, rest) = match path.split_once('.') {
        Some((h, r)) => (h, Some(r)),
        None => (path, None),
    };
    let DeValue::Table(t) = v else { return None };
    let child = t.get(head)?;
    match rest {
        None => Some(child),
        Some(r) => value_at(child.get_ref(), r),
    }
}

/// Writes `value` at `path`, making the tables on the way; false when a
/// part of the path holds something other than a table.
pub(crate) fn set_path<'i>(
    v: &mut Spanned<DeValue<'i>>,
    path: &str,
    value: Spanned<DeValue<'i>>,
) -> bool {
    let DeValue::Table(t) = v.get_mut() else {
        return false;
    };
    set_in(t, path, value)
}

fn set_in<'i>(t: &mut DeTable<'i>, path: &str, value: Spanned<DeValue<'i>>) -> bool {
    let key = |k: &str| Spanned::new(0..0, Cow::Owned(k.to_string()));
    match path.split_once('.') {
        None => {
            t.insert(key(path), value);
            true
        }
        Some((head, rest)) => {
            if t.get(head).is_none() {
                t.insert(
                    key(head),
                    Spanned::new(0..0, DeValue::Table(DeTable::new())),
                );
            }
            match t.get_mut(head).map(|c| c.get_mut()) {
                Some(DeValue::Table(child)) => set_in(child, rest, value),
                _ => false,
            }
        }
    }
}

/// The default of a field the scenario file may leave out, as TOML text.
fn default_of(path: &str) -> Option<String> {
    let (section, field) = path.split_once('.')?;
    let table = match section {
        "drivers" => toml::Value::try_from(DriversFile::default()).ok()?,
        "demand" => toml::Value::try_from(DemandFile::default()).ok()?,
        "mix" => toml::Value::try_from(MixFile::default()).ok()?,
        "forecasting" => toml::Value::try_from(crate::ForecastSettings::default()).ok()?,
        _ => return None,
    };
    Some(table.get(field)?.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_numbers_of_values() {
        assert_eq!(name_part("1.5"), "1.5");
        assert_eq!(name_part("[0.9, 1.1]"), "0.9_1.1");
        assert_eq!(numbers("[0.9, 1.1]"), Some(vec![0.9, 1.1]));
        assert_eq!(numbers("1_000"), Some(vec![1000.0]));
        assert_eq!(numbers("\"x\""), None);
        assert!(same_value("1.0", "1"));
        assert_eq!(
            default_of("demand.default_per_hour").as_deref(),
            Some("400.0")
        );
        assert!(default_of("drivers.time_headway").is_some());
    }
}

#[cfg(test)]
mod suite_tests {
    use std::path::Path;

    #[test]
    fn the_shipped_behaviour_shift_suite_is_its_grid_with_the_scenarios_values_marked() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("suites/behaviour-shift.toml");
        let suite = crate::load_suite(&path).unwrap();
        assert_eq!(suite.scenarios.len(), 27);
        let names: Vec<&str> = suite.scenarios.iter().map(|s| s.name.as_str()).collect();
        assert!(names.contains(
            &"smoke_intersection-default_per_hour_300-desire_factor_0.9_1.1-time_headway_1.0_1.8"
        ));
        // The middle value of each parameter is the scenario's own.
        for s in &suite.scenarios {
            assert_eq!(s.sweep.len(), 3);
            for v in &s.sweep {
                let middle = matches!(v.value.as_str(), "300" | "[0.9, 1.1]" | "[1.0, 1.8]");
                assert_eq!(v.in_distribution, middle, "{}: {v:?}", s.name);
            }
        }
        let point = &suite.scenarios[0];
        assert_eq!(point.demand.default_per_hour, 150.0);
        assert_eq!(
            point.drivers.time_headway,
            trafficloop_core::Uniform::new(0.6, 1.0)
        );
    }
}
