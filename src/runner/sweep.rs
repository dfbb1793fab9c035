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
                .map(|(value, _, in_distribution)| {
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

/// The sweep tables of summary.md: one per parameter, a row per value (the
/// in-distribution one marked `*`), each predictor's metrics side by side.
pub fn render(out: &mut String, sweep: &[SweepParameter]) {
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
    }
}
