//! The sweep report: each metric as a function of each swept parameter,
//! per predictor (`summary.json` `sweep`, a table per parameter in
//! `summary.md`). A point's value merges every run where the parameter took
//! that value (over the other parameters, scenarios and seeds), exactly.

use indexmap::IndexMap;
use serde::Serialize;
use trafficloop_metrics::PredictionAccumulator;
use trafficloop_metrics::closed_loop::ClosedLoopStats;
use trafficloop_rundir::RunResult;

/// One predictor's metrics at one value of a parameter.
#[derive(Debug, Clone, Serialize)]
pub struct SweepMetrics {
    /// Scored forecasts (complete futures).
    pub forecasts: u64,
    /// minFDE, K = 6 (m).
    pub min_fde_k6: Option<f64>,
    /// Miss rate, K = 6.
    pub miss_rate_k6: Option<f64>,
    /// Drivable-area compliance, K = 6.
    pub dac_k6: Option<f64>,
    /// brier-minFDE, K = 6.
    pub brier_min_fde_k6: Option<f64>,
    /// Ego collisions per km in the closed-loop runs (`null` without an ego).
    pub collision_rate_per_km: Option<f64>,
}

/// One value of a swept parameter.
#[derive(Debug, Clone, Serialize)]
pub struct SweepPoint {
    /// The value as written in the suite.
    pub value: String,
    /// The value as a number, where it is one (orders the points, places
    /// them in the plots; summary.json has `value`).
    #[serde(skip)]
    pub number: Option<f64>,
    /// Whether it is the scenarios' own value (the in-distribution point).
    pub in_distribution: bool,
    /// Scenario runs at this value.
    pub runs: usize,
    /// Per predictor, in the order they were named.
    pub predictors: IndexMap<String, SweepMetrics>,
}

/// One swept parameter and its values, in order (numeric values ascending).
#[derive(Debug, Clone, Serialize)]
pub struct SweepParameter {
    /// The dotted scenario field.
    pub parameter: String,
    /// Its values.
    pub points: Vec<SweepPoint>,
}

/// The sweep block of summary.json; `None` when no run is a sweep point.
pub fn build(predictors: &[String], runs: &[RunResult]) -> Option<Vec<SweepParameter>> {
    let mut params: Vec<String> = Vec::new();
    for r in runs {
        for v in &r.sweep {
            if !params.contains(&v.parameter) {
                params.push(v.parameter.clone());
            }
        }
    }
    if params.is_empty() {
        return None;
    }
    let out = params
        .into_iter()
        .map(|parameter| {
            let points = values_of(&parameter, runs)
                .into_iter()
                .map(|(value, number, in_distribution)| {
                    let at: Vec<&RunResult> = runs
                        .iter()
                        .filter(|r| {
                            r.sweep
                                .iter()
                                .any(|v| v.parameter == parameter && v.value == value)
                        })
                        .collect();
                    SweepPoint {
                        predictors: predictors
                            .iter()
                            .map(|p| (p.clone(), metrics_of(p, &at)))
                            .collect(),
                        runs: at.len(),
                        value,
                        number,
                        in_distribution,
                    }
                })
                .collect();
            SweepParameter { parameter, points }
        })
        .collect();
    Some(out)
}

/// The distinct values of `parameter` over `runs`: (value, number, in
/// distribution), numeric values ascending, others in first-seen order.
fn values_of(parameter: &str, runs: &[RunResult]) -> Vec<(String, Option<f64>, bool)> {
    let mut vals: Vec<(String, Option<f64>, bool)> = Vec::new();
    for v in runs.iter().flat_map(|r| &r.sweep) {
        if v.parameter == parameter && !vals.iter().any(|(x, _, _)| *x == v.value) {
            vals.push((v.value.clone(), v.number, v.in_distribution));
        }
    }
    if vals.iter().all(|(_, n, _)| n.is_some()) {
        vals.sort_by(|a, b| a.1.unwrap().total_cmp(&b.1.unwrap()));
    }
    vals
}

fn metrics_of(predictor: &str, runs: &[&RunResult]) -> SweepMetrics {
    let mut acc = PredictionAccumulator::new();
    let mut ego = ClosedLoopStats::default();
    for r in runs {
        if let Some(p) = r.predictors.iter().find(|p| p.name == predictor) {
            acc.merge(&p.accumulator);
            if r.has_ego {
                ego.merge(&r.closed_loop);
            }
        }
    }
    let b = acc.summary().overall.complete;
    SweepMetrics {
        forecasts: b.forecasts,
        min_fde_k6: b.min_fde_k6,
        miss_rate_k6: b.miss_rate_k6,
        dac_k6: b.dac_k6,
        brier_min_fde_k6: b.brier_min_fde_k6,
        collision_rate_per_km: ego.summary().0.collision_rate_per_km,
    }
}

/// The PNG of each parameter (`sweep_<parameter>.png` in `dir`): a panel
/// per metric, a line per predictor, the in-distribution value marked.
/// Returns (file, parameter) per picture, or why none was drawn.
pub fn write_plots(
    dir: &std::path::Path,
    sweep: &[SweepParameter],
) -> Result<Vec<(String, String)>, String> {
    use trafficloop_dataset::plot::{LineChart, Series, font_ready, line_chart_png};
    font_ready()?;
    let mut files = Vec::new();
    for p in sweep {
        let numeric: Option<Vec<f64>> = p.points.iter().map(|x| x.number).collect();
        let xs: Vec<f64> = numeric
            .clone()
            .unwrap_or_else(|| (0..p.points.len()).map(|i| i as f64).collect());
        let names: Vec<String> = p
            .points
            .first()
            .map(|x| x.predictors.keys().cloned().collect())
            .unwrap_or_default();
        let panel = |label: &str, get: fn(&SweepMetrics) -> Option<f64>| {
            let series: Vec<Series> = names
                .iter()
                .map(|n| Series {
                    label: n.clone(),
                    points: xs
                        .iter()
                        .zip(&p.points)
                        .filter_map(|(x, pt)| Some((*x, get(&pt.predictors[n])?)))
                        .collect(),
                })
                .collect();
            (label.to_string(), series)
        };
        let mut panels = vec![
            panel("minFDE6 (m)", |m| m.min_fde_k6),
            panel("MR6", |m| m.miss_rate_k6),
            panel("DAC6", |m| m.dac_k6),
            panel("brier-minFDE6 (m)", |m| m.brier_min_fde_k6),
        ];
        let collisions = panel("ego collisions per km", |m| m.collision_rate_per_km);
        if collisions.1.iter().any(|s| !s.points.is_empty()) {
            panels.push(collisions);
        }
        let marker = p
            .points
            .iter()
            .zip(&xs)
            .find(|(pt, _)| pt.in_distribution)
            .map(|(pt, x)| (*x, format!("scenarios' own value ({})", pt.value)));
        let x_label = if numeric.is_some() {
            p.parameter.clone()
        } else {
            let values: Vec<&str> = p.points.iter().map(|x| x.value.as_str()).collect();
            format!(
                "{}: point 0..{} = {}",
                p.parameter,
                values.len() - 1,
                values.join(", ")
            )
        };
        let file = format!("sweep_{}.png", p.parameter.replace('.', "_"));
        line_chart_png(
            &dir.join(&file),
            &LineChart {
                title: format!("Metrics against {}", p.parameter),
                x_label,
                panels,
                marker,
            },
        )
        .map_err(|e| e.to_string())?;
        files.push((file, p.parameter.clone()));
    }
    Ok(files)
}

/// The sweep tables of summary.md: one per parameter, a row per value (the
/// in-distribution one marked `*`), each predictor's metrics side by side,
/// and the parameter's plot (`plots`: from [`write_plots`]).
pub fn render(
    out: &mut String,
    sweep: &[SweepParameter],
    plots: &Result<Vec<(String, String)>, String>,
) {
    use std::fmt::Write;
    let num = |v: Option<f64>| v.map(|x| format!("{x:.3}")).unwrap_or_else(|| "–".into());
    for p in sweep {
        let _ = writeln!(
            out,
            "## Sweep: `{}` (`*` the scenarios' own value)\n",
            p.parameter
        );
        let names: Vec<&String> = p
            .points
            .first()
            .map(|x| x.predictors.keys().collect())
            .unwrap_or_default();
        let ego = p.points.iter().any(|x| {
            x.predictors
                .values()
                .any(|m| m.collision_rate_per_km.is_some())
        });
        let mut header = vec!["value".to_string(), "runs".to_string()];
        for n in &names {
            header.extend([
                format!("{n} minFDE₆"),
                format!("{n} MR₆"),
                format!("{n} DAC₆"),
                format!("{n} brier-minFDE₆"),
            ]);
            if ego {
                header.push(format!("{n} collisions/km"));
            }
        }
        let _ = writeln!(out, "| {} |", header.join(" | "));
        let _ = writeln!(out, "|---|{}", "---:|".repeat(header.len() - 1));
        for x in &p.points {
            let mark = if x.in_distribution { " *" } else { "" };
            let mut row = vec![format!("{}{mark}", x.value), x.runs.to_string()];
            for m in x.predictors.values() {
                row.extend([
                    num(m.min_fde_k6),
                    num(m.miss_rate_k6),
                    num(m.dac_k6),
                    num(m.brier_min_fde_k6),
                ]);
                if ego {
                    row.push(num(m.collision_rate_per_km));
                }
            }
            let _ = writeln!(out, "| {} |", row.join(" | "));
        }
        out.push('\n');
        match plots {
            Ok(files) => {
                for (file, _) in files.iter().filter(|(_, q)| *q == p.parameter) {
                    let _ = writeln!(out, "![metrics against {}]({file})\n", p.parameter);
                }
            }
            Err(why) => {
                let _ = writeln!(out, "(plot not drawn: {why})\n");
            }
        }
    }
}
