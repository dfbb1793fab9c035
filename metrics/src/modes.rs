//! Per-mode diagnostics of multi-modal forecasts: which submitted mode wins
//! (has the smallest FDE), how probable and how drivable each mode is, and
//! whether the winner's final error is along the true path (speed) or
//! across it (path). They say why minFDE, miss rate or DAC are what they
//! are: dead modes that never win, modes that leave the road, misses that
//! are timing errors rather than wrong paths.
//!
//! Only forecasts with a complete future count (the AV1 convention of the
//! main table).

use crate::excursion::{ExcursionReport, ExcursionStats};
use serde::{Deserialize, Serialize};
use trafficloop_core::{AgentKind, Forecast, Map, P2};

/// Minimum true displacement over the last step (m) for the final heading
/// to be defined; slower agents count in neither along- nor cross-track sums.
const MIN_HEADING_STEP_M: f64 = 1e-3;

/// Sums over forecasts, per submitted mode index.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ModeDiagnostics {
    forecasts: u64,
    /// Forecasts that have mode j (predictors may submit fewer than K).
    present: Vec<u64>,
    wins: Vec<u64>,
    probability: Vec<f64>,
    fde: Vec<f64>,
    dac_present: Vec<u64>,
    drivable: Vec<u64>,
    excursions: ExcursionStats,
    headed: u64,
    along_abs: f64,
    along_signed: f64,
    cross_abs: f64,
    misses: u64,
    misses_along: u64,
    miss_threshold_m: f64,
}

/// One submitted mode index over all forecasts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeRow {
    /// Submitted index (0 = first).
    pub mode: usize,
    /// Share of forecasts in which this mode has the smallest FDE.
    pub best_share: f64,
    /// Forecasts that submit this mode.
    pub forecasts: u64,
    /// Mean probability given to this mode (over the forecasts that submit it).
    pub mean_probability: f64,
    /// Mean FDE of this mode (m; over the forecasts that submit it).
    pub mean_fde: f64,
    /// Share of the on-road forecasts submitting this mode in which it lies
    /// entirely in the drivable area (`None` without a map).
    pub drivable_share: Option<f64>,
}

/// The diagnostics as numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeReport {
    /// Forecasts counted.
    pub forecasts: u64,
    /// One row per submitted mode index.
    pub modes: Vec<ModeRow>,
    /// Mean |along-track| final error of the min-FDE mode (m): ahead of or
    /// behind the true end point along the true final heading.
    pub best_along_abs_m: Option<f64>,
    /// Mean signed along-track final error (m): > 0 means the forecast ran ahead.
    pub best_along_signed_m: Option<f64>,
    /// Mean |cross-track| final error of the min-FDE mode (m).
    pub best_cross_abs_m: Option<f64>,
    /// Misses (min FDE above the threshold) among forecasts with a heading.
    pub misses: u64,
    /// Share of those misses whose error is mostly along-track (timing/speed
    /// rather than path).
    pub misses_along_share: Option<f64>,
    /// How deep and how early the on-road modes that leave the drivable
    /// area leave it (all submitted modes together).
    pub excursions: ExcursionReport,
}

impl ModeDiagnostics {
    /// Empty sums; a miss is a min FDE above `miss_threshold_m`.
    pub fn new(miss_threshold_m: f64) -> Self {
        Self {
            miss_threshold_m,
            ..Self::default()
        }
    }

    /// Adds one forecast against its complete ground truth `gt` (one point
    /// per future step, at least as many as every mode has); `map` scores
    /// drivability for on-road kinds.
    pub fn add(&mut self, forecast: &Forecast, gt: &[P2], kind: AgentKind, map: Option<&Map>) {
        let n = forecast.modes.len();
        let Some(last) = gt.len().checked_sub(1) else {
            return;
        };
        if n == 0 || forecast.modes.iter().any(|m| m.len() != gt.len()) {
            return;
        }
        if self.wins.len() < n {
            for v in [
                &mut self.present,
                &mut self.wins,
                &mut self.dac_present,
                &mut self.drivable,
            ] {
                v.resize(n, 0);
            }
            self.probability.resize(n, 0.0);
            self.fde.resize(n, 0.0);
        }
        self.forecasts += 1;
        let fde: Vec<f64> = forecast
            .modes
            .iter()
            .map(|m| dist(&m[last], &gt[last]))
            .collect();
        let best = (1..n).fold(0, |b, j| if fde[j] < fde[b] { j } else { b });
        self.wins[best] += 1;
        for (j, d) in fde.iter().enumerate() {
            self.present[j] += 1;
            self.fde[j] += d;
            self.probability[j] += forecast.probabilities.get(j).copied().unwrap_or(0.0);
        }
        if let Some(map) = map.filter(|_| kind.is_on_road()) {
            for (j, m) in forecast.modes.iter().enumerate() {
                self.dac_present[j] += 1;
                if self.excursions.add_mode(map, m) {
                    self.drivable[j] += 1;
                }
            }
        }
        if last == 0 {
            return;
        }
        let (hx, hy) = (gt[last].x - gt[last - 1].x, gt[last].y - gt[last - 1].y);
        let h = (hx * hx + hy * hy).sqrt();
        if h < MIN_HEADING_STEP_M {
            return;
        }
        let p = &forecast.modes[best][last];
        let (ex, ey) = (p.x - gt[last].x, p.y - gt[last].y);
        let along = (ex * hx + ey * hy) / h;
        let cross = (hx * ey - hy * ex) / h;
        self.headed += 1;
        self.along_abs += along.abs();
        self.along_signed += along;
        self.cross_abs += cross.abs();
        if fde[best] > self.miss_threshold_m {
            self.misses += 1;
            if along.abs() > cross.abs() {
                self.misses_along += 1;
            }
        }
    }

    /// The means.
    pub fn report(&self) -> ModeReport {
        let share = |a: u64, b: u64| (b > 0).then(|| a as f64 / b as f64);
        let mean = |a: f64, b: u64| (b > 0).then(|| a / b as f64);
        let f = self.forecasts.max(1) as f64;
        ModeReport {
            forecasts: self.forecasts,
            modes: (0..self.wins.len())
                .map(|j| {
                    let n = self.present[j].max(1) as f64;
                    ModeRow {
                        mode: j,
                        best_share: self.wins[j] as f64 / f,
                        forecasts: self.present[j],
                        mean_probability: self.probability[j] / n,
                        mean_fde: self.fde[j] / n,
                        drivable_share: share(self.drivable[j], self.dac_present[j]),
                    }
                })
                .collect(),
            best_along_abs_m: mean(self.along_abs, self.headed),
            best_along_signed_m: mean(self.along_signed, self.headed),
            best_cross_abs_m: mean(self.cross_abs, self.headed),
            misses: self.misses,
            misses_along_share: share(self.misses_along, self.misses),
            excursions: self.excursions.report(),
        }
    }
}

fn dist(a: &P2, b: &P2) -> f64 {
    ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use trafficloop_core::AgentId;

    fn line(y: f64, speed: f64) -> Vec<P2> {
        (1..=10).map(|t| P2::new(speed * t as f64, y)).collect()
    }

    #[test]
    fn winner_probability_and_error_split() {
        // Truth: straight along +x at 1 m/step. Mode 0 is 3 m to the side
        // (cross-track miss), mode 1 runs 1 m ahead at the end.
        let gt = line(0.0, 1.0);
        let f = Forecast {
            agent: AgentId(1),
            modes: vec![line(3.0, 1.0), line(0.0, 1.1)],
            probabilities: vec![0.7, 0.3],
            std_devs: None,
        };
        let mut d = ModeDiagnostics::new(2.0);
        d.add(&f, &gt, AgentKind::Vehicle, None);
        // A second forecast where mode 0 wins, 4 m behind (along-track miss).
        let f2 = Forecast {
            modes: vec![line(0.0, 0.6), line(10.0, 1.0)],
            ..f.clone()
        };
        d.add(&f2, &gt, AgentKind::Vehicle, None);
        let r = d.report();
        assert_eq!(r.forecasts, 2);
        assert_eq!(r.modes[0].best_share, 0.5);
        assert_eq!(r.modes[1].best_share, 0.5);
        assert!((r.modes[0].mean_probability - 0.7).abs() < 1e-12);
        assert!((r.modes[0].mean_fde - 3.5).abs() < 1e-9);
        assert!((r.modes[1].mean_fde - (1.0 + 10.0) / 2.0).abs() < 1e-9);
        assert!((r.best_along_abs_m.unwrap() - 2.5).abs() < 1e-9);
        assert!((r.best_along_signed_m.unwrap() - (1.0 - 4.0) / 2.0).abs() < 1e-9);
        assert!(r.best_cross_abs_m.unwrap().abs() < 1e-9);
        assert_eq!(r.misses, 1);
        assert_eq!(r.misses_along_share, Some(1.0));
        assert_eq!(r.modes[0].drivable_share, None);
        // A one-mode forecast counts for mode 0 only: mode 1's means stay
        // over the two forecasts that have it.
        d.add(
            &Forecast::single(AgentId(2), line(0.0, 1.0)),
            &gt,
            AgentKind::Vehicle,
            None,
        );
        let r = d.report();
        assert_eq!((r.modes[0].forecasts, r.modes[1].forecasts), (3, 2));
        assert!((r.modes[1].mean_fde - 5.5).abs() < 1e-9);
        assert!((r.modes[0].mean_fde - 7.0 / 3.0).abs() < 1e-9);
        assert!((r.modes[1].best_share - 1.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn forecasts_of_the_wrong_length_are_not_counted() {
        let gt = line(0.0, 1.0);
        let f = Forecast::single(AgentId(1), line(0.0, 1.0)[..5].to_vec());
        let mut d = ModeDiagnostics::new(2.0);
        d.add(&f, &gt, AgentKind::Vehicle, None);
        assert_eq!(d.report().forecasts, 0);
    }
}
