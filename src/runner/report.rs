//! `summary.md`: the tables a person reads, predictors side by side.

use super::summary::{Summary, group_names};
use std::fmt::Write;
use trafficloop_core::RunId;
use trafficloop_metrics::{MetricBlock, PredictionSummary};

fn num(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.3}")).unwrap_or_else(|| "–".into())
}

fn table(out: &mut String, header: &[&str], rows: Vec<Vec<String>>) {
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(
        out,
        "|{}",
        header
            .iter()
            .map(|h| if h.is_empty() { "---|" } else { "---:|" })
            .collect::<String>()
    );
    for r in rows {
        let _ = writeln!(out, "| {} |", r.join(" | "));
    }
    out.push('\n');
}

fn main_row(name: &str, b: &MetricBlock) -> Vec<String> {
    vec![
        name.to_string(),
        b.forecasts.to_string(),
        num(b.min_ade_k1),
        num(b.min_fde_k1),
        num(b.miss_rate_k1),
        num(b.min_ade_k6),
        num(b.min_fde_k6),
        num(b.miss_rate_k6),
        num(b.brier_min_fde_k6),
        num(b.dac_k6),
    ]
}

const MAIN_HEADER: [&str; 10] = [
    "",
    "forecasts",
    "minADE₁",
    "minFDE₁",
    "MR₁",
    "minADE₆",
    "minFDE₆",
    "MR₆",
    "brier-minFDE₆",
    "DAC₆",
];

/// One breakdown table: rows are groups, columns minFDE₆ / MR₆ per predictor.
fn breakdown(
    out: &mut String,
    title: &str,
    s: &Summary,
    groups: &[String],
    get: impl Fn(&PredictionSummary, &str) -> Option<MetricBlock>,
) {
    if groups.is_empty() {
        return;
    }
    let _ = writeln!(out, "## {title}\n");
    let mut header = vec![String::new()];
    for name in s.predictors.keys() {
        header.push(format!("{name} n"));
        header.push(format!("{name} minADE₆"));
        header.push(format!("{name} minFDE₆"));
        header.push(format!("{name} MR₆"));
    }
    let rows = groups
        .iter()
        .map(|g| {
            let mut row = vec![g.clone()];
            for p in s.predictors.values() {
                let b = get(&p.metrics, g).unwrap_or_default();
                row.extend([
                    b.forecasts.to_string(),
                    num(b.min_ade_k6),
                    num(b.min_fde_k6),
                    num(b.miss_rate_k6),
                ]);
            }
            row
        })
        .collect();
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    table(out, &h, rows);
}

/// Renders summary.md. `snapshots` maps run names to PNG paths relative to the run dir.
/// `sweep_plots` are the sweep's PNGs (file, parameter), or why none was drawn.
pub fn render(
    s: &Summary,
    snapshots: &[(String, String)],
    sweep_plots: &Result<Vec<(String, String)>, String>,
) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# trafficloop run: suite `{}`\n", s.suite);
    let _ = writeln!(
        out,
        "Backend {}, {} scenario runs, seeds {:?}, {} simulated steps, {} agent-steps, {:.1} s wall.\n",
        s.backend, s.scenarios, s.seeds, s.sim_steps, s.agent_steps, s.wall_s
    );
    let _ = writeln!(
        out,
        "Complete futures only (Argoverse-1 style); K = 1 and K = 6, miss = minFDE > 2 m, DAC over on-road agents.\n"
    );
    let _ = writeln!(out, "## Overall\n");
    let mut rows: Vec<Vec<String>> = s
        .predictors
        .iter()
        .map(|(n, p)| main_row(n, &p.metrics.overall.complete))
        .collect();
    for (row, p) in rows.iter_mut().zip(s.predictors.values()) {
        row.push(format!("{:.2}", p.latency_ms_per_scene));
    }
    let mut header = MAIN_HEADER.to_vec();
    header.push("ms/scene");
    table(&mut out, &header, rows);

    if s.predictors
        .values()
        .any(|p| p.metrics.overall.partial.forecasts > 0)
    {
        let _ = writeln!(
            out,
            "## Partial futures (agents that left the map early; scored on their valid steps)\n"
        );
        let rows = s
            .predictors
            .iter()
            .map(|(n, p)| main_row(n, &p.metrics.overall.partial))
            .collect();
        table(&mut out, &MAIN_HEADER, rows);
    }

    let _ = writeln!(out, "## Per horizon (K = 6)\n");
    let rows = s
        .predictors
        .iter()
        .map(|(n, p)| {
            let b = &p.metrics.overall.complete;
            vec![
                n.clone(),
                num(b.ade_1s_k6),
                num(b.fde_1s_k6),
                num(b.ade_2s_k6),
                num(b.fde_2s_k6),
                num(b.ade_3s_k6),
                num(b.fde_3s_k6),
            ]
        })
        .collect();
    table(
        &mut out,
        &[
            "", "ADE 1 s", "FDE 1 s", "ADE 2 s", "FDE 2 s", "ADE 3 s", "FDE 3 s",
        ],
        rows,
    );

    if s.predictors.values().any(|p| p.stability.pairs > 0) {
        let _ = writeln!(
            out,
            "## Forecast stability (consecutive forecasts of an agent, on their overlap)\n"
        );
        let rows = s
            .predictors
            .iter()
            .map(|(n, p)| {
                let st = &p.stability;
                vec![
                    n.clone(),
                    st.pairs.to_string(),
                    num(st.top_mode_change_m),
                    num(st.best_match_change_m),
                    num(st.top_mode_switch_rate),
                ]
            })
            .collect();
        table(
            &mut out,
            &[
                "",
                "pairs",
                "top-mode change (m)",
                "best-match change (m)",
                "manoeuvre switches",
            ],
            rows,
        );
    }

    let _ = writeln!(out, "## Per scenario (K = 6)\n");
    let mut header = vec!["scenario".to_string(), "seed".to_string()];
    for name in s.predictors.keys() {
        header.push(format!("{name} minFDE₆"));
        header.push(format!("{name} MR₆"));
    }
    if !snapshots.is_empty() {
        header.push("snapshot".into());
    }
    let first = s.predictors.values().next();
    let rows = first
        .map(|p0| {
            p0.per_scenario
                .iter()
                .enumerate()
                .map(|(i, e)| {
                    let mut row = vec![e.name.clone(), e.seed.to_string()];
                    for p in s.predictors.values() {
                        let b = p
                            .per_scenario
                            .get(i)
                            .map(|x| x.metrics.overall.complete.clone())
                            .unwrap_or_default();
                        row.push(num(b.min_fde_k6));
                        row.push(num(b.miss_rate_k6));
                    }
                    let run = RunId::new(e.name.as_str(), e.seed).to_string();
                    if let Some((_, png)) = snapshots.iter().find(|(r, _)| *r == run) {
                        row.push(format!("[png]({png})"));
                    } else if !snapshots.is_empty() {
                        row.push(String::new());
                    }
                    row
                })
                .collect()
        })
        .unwrap_or_default();
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    table(&mut out, &h, rows);

    let kinds = group_names(s, |m| m.by_kind.keys().cloned().collect());
    breakdown(&mut out, "Per agent kind", s, &kinds, |m, g| {
        m.by_kind.get(g).map(|x| x.complete.clone())
    });
    let maneuvers = group_names(s, |m| m.by_maneuver.keys().cloned().collect());
    breakdown(
        &mut out,
        "Per maneuver (label at the forecast's present step)",
        s,
        &maneuvers,
        |m, g| m.by_maneuver.get(g).map(|x| x.complete.clone()),
    );

    if s.predictors.values().any(|p| p.closed_loop.episodes > 0) {
        let _ = writeln!(
            out,
            "## Closed loop (the ego plans with each predictor's forecasts)\n"
        );
        let rows = s
            .predictors
            .iter()
            .map(|(n, p)| {
                let c = &p.closed_loop;
                vec![
                    n.clone(),
                    c.episodes.to_string(),
                    c.collisions.to_string(),
                    num(c.collision_rate_per_km),
                    c.at_fault_collisions.to_string(),
                    c.ttc_violations.to_string(),
                    num(c.offroad_rate),
                    num(c.progress_m),
                    format!("{:.2}", c.distance_km),
                ]
            })
            .collect();
        table(
            &mut out,
            &[
                "",
                "episodes",
                "collisions",
                "per km",
                "at fault",
                "TTC < 0.95 s steps",
                "off-road",
                "progress (m)",
                "km",
            ],
            rows,
        );
    }
    if let Some(sweep) = &s.sweep {
        super::sweep::render(&mut out, sweep, sweep_plots);
    }
    let t = &s.traffic;
    let _ = writeln!(out, "## Traffic\n");
    table(
        &mut out,
        &["", "value"],
        vec![
            vec![
                "background collisions".into(),
                t.background_collisions.to_string(),
            ],
            vec!["collisions per km".into(), num(t.collision_rate_per_km)],
            vec![
                "off-road agent-steps".into(),
                t.offroad_agent_steps.to_string(),
            ],
            vec!["off-road rate".into(), num(t.offroad_rate)],
            vec![
                "distance driven (km)".into(),
                format!("{:.1}", t.distance_km),
            ],
        ],
    );
    demand(&mut out, &s.demand);
    if !s.failed.is_empty() {
        let _ = writeln!(out, "## Failed runs\n");
        for f in &s.failed {
            let _ = writeln!(out, "- `{}`: {}", f.run, f.error.replace('\n', " "));
        }
        out.push('\n');
    }
    out
}

/// The demand table: requested and admitted per hour, per scenario.
fn demand(out: &mut String, demand: &[super::summary::ScenarioDemand]) {
    if demand.is_empty() {
        return;
    }
    let _ = writeln!(out, "## Demand (per hour, warm-up included)\n");
    let rate = |v: Option<f64>| v.map_or("SUMO routes".to_string(), |v| format!("{v:.0}"));
    let rows = demand
        .iter()
        .map(|d| {
            vec![
                d.scenario.clone(),
                rate(d.requested_vehicles_per_hour),
                format!("{:.0}", d.admitted_vehicles_per_hour),
                d.vehicle_share()
                    .map_or("-".into(), |s| format!("{:.0}%", s * 100.0)),
                rate(d.requested_pedestrians_per_hour),
                format!("{:.0}", d.admitted_pedestrians_per_hour),
            ]
        })
        .collect();
    table(
        out,
        &[
            "scenario",
            "vehicles requested",
            "admitted",
            "share",
            "pedestrians requested",
            "admitted",
        ],
        rows,
    );
    let saturated: Vec<&str> = demand
        .iter()
        .filter(|d| d.saturated())
        .map(|d| d.scenario.as_str())
        .collect();
    if !saturated.is_empty() {
        let _ = writeln!(
            out,
            "Admitted below {:.0}% of the requested vehicles (beyond the Poisson spread of the arrivals): {}. An arrival enters only when its spawn place on the entry lane is free, so a saturated entry queues the rest: the traffic is as dense as the entries allow, not as the request says.\n",
            super::summary::SATURATED_SHARE * 100.0,
            saturated.join(", ")
        );
    }
}
