//! The ablation's Markdown table: the paper's columns per (row, seed) on the
//! test split and on the held-out set, then every row's minFDE6 against the
//! full model's seeds, per seed and over all of a row's seeds.

use super::rows::{AblationRow, FULL, row_dir};
use crate::evaluate::{PredictorScores, table_header, table_row};
use serde::Serialize;

/// One trained (row, seed) and its scores.
#[derive(Serialize)]
pub struct RowResult {
    /// The row's `--rows` name.
    pub row: &'static str,
    /// The row's label in the paper.
    #[serde(skip)]
    pub label: &'static str,
    /// The seed it was trained with.
    pub seed: u64,
    /// The folder under `--out` it trained into.
    #[serde(skip)]
    pub dir: String,
    /// Scores on the test split.
    pub test: PredictorScores,
    /// Scores on `--heldout`, when given.
    pub heldout: Option<PredictorScores>,
}

impl RowResult {
    /// A result of `row` trained with `seed`.
    pub fn new(row: &AblationRow, seed: u64, test: PredictorScores) -> Self {
        Self {
            row: row.name,
            label: row.label,
            seed,
            dir: row_dir(row, seed),
            test,
            heldout: None,
        }
    }
}

/// What the table's title says about the runs.
pub struct TableContext {
    /// Epochs per row.
    pub epochs: usize,
    /// Training scenes per epoch.
    pub train_scenes: usize,
    /// Scenes of the test split.
    pub test_scenes: usize,
    /// The held-out set's folder and scene count, when scored.
    pub heldout: Option<(String, usize)>,
}

/// The whole table.
pub fn ablation_table(results: &[RowResult], ctx: &TableContext) -> String {
    let mut s = format!(
        "DF-RNN ablation (Table II rows), {} epochs on {} training scenes, \
         scored on {} test scenes (complete futures)\n\n",
        ctx.epochs, ctx.train_scenes, ctx.test_scenes
    );
    s.push_str(&scores_section(results, |r| Some(&r.test)));
    if let Some((root, scenes)) = &ctx.heldout {
        s.push_str(&format!(
            "\nOn the held-out set {root} ({scenes} scenes, every split)\n\n"
        ));
        s.push_str(&scores_section(results, |r| r.heldout.as_ref()));
    }
    s.push_str(&against_full(results, ctx.heldout.is_some()));
    s.push_str(&row_verdicts(results, ctx.heldout.is_some()));
    s
}

fn scores_section(
    results: &[RowResult],
    scores: impl Fn(&RowResult) -> Option<&PredictorScores>,
) -> String {
    let mut s = table_header("row");
    for r in results {
        if let Some(sc) = scores(r) {
            s.push_str(&format!(
                "| {} {}\n",
                label(r, results),
                table_row(&sc.metrics.overall.complete)
            ));
        }
    }
    s
}

/// The row's label, with its seed where the row has more than seed 0.
fn label(r: &RowResult, results: &[RowResult]) -> String {
    let seeded = results.iter().any(|o| o.row == r.row && o.seed != 0);
    if seeded {
        format!("{}, seed {}", r.label, r.seed)
    } else {
        r.label.to_string()
    }
}

fn min_fde6(s: &PredictorScores) -> Option<f64> {
    s.metrics.overall.complete.min_fde_k6
}

/// The full model's minFDE6 over its seeds: mean, lowest and highest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedSpread {
    /// Mean over the seeds.
    pub mean: f64,
    /// Lowest.
    pub low: f64,
    /// Highest.
    pub high: f64,
    /// How many seeds.
    pub seeds: usize,
}

impl SeedSpread {
    /// The spread of `values` (`None` when empty).
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let low = values.iter().copied().fold(f64::INFINITY, f64::min);
        let high = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        Some(Self {
            mean,
            low,
            high,
            seeds: values.len(),
        })
    }

    /// How `value` reads against the spread: its change from the mean and
    /// whether it lies outside every seed.
    pub fn compare(&self, value: f64) -> String {
        let change = 100.0 * (value - self.mean) / self.mean;
        let verdict = if self.seeds < 2 {
            "one full seed: no spread yet"
        } else if value > self.high {
            "worse than every full seed"
        } else if value < self.low {
            "better than every full seed"
        } else {
            "within the full seeds"
        };
        format!("{value:.3} ({change:+.1}%, {verdict})")
    }

    fn describe(&self) -> String {
        if self.seeds < 2 {
            return format!("{:.3}, one seed", self.mean);
        }
        format!(
            "{:.3} over {} seeds, {:.3} to {:.3}",
            self.mean, self.seeds, self.low, self.high
        )
    }
}

fn full_spread(
    results: &[RowResult],
    scores: impl Fn(&RowResult) -> Option<&PredictorScores>,
) -> Option<SeedSpread> {
    let values: Vec<f64> = results
        .iter()
        .filter(|r| r.row == FULL)
        .filter_map(|r| scores(r).and_then(min_fde6))
        .collect();
    SeedSpread::of(&values)
}

/// Each other row's minFDE6 against the full model's seeds, on the test
/// split and (when scored) the held-out set.
fn against_full(results: &[RowResult], heldout: bool) -> String {
    let test = full_spread(results, |r| Some(&r.test));
    let held = full_spread(results, |r| r.heldout.as_ref());
    let Some(test) = test else {
        return String::new();
    };
    let mut s = format!(
        "\nminFDE6 against the full model's seeds (test: mean {}",
        test.describe()
    );
    if let Some(h) = held.filter(|_| heldout) {
        s.push_str(&format!("; held out: mean {}", h.describe()));
    }
    s.push_str(")\n\n| row | test | held out |\n|---|---|---|\n");
    for r in results.iter().filter(|r| r.row != FULL) {
        let cell = |spread: Option<SeedSpread>, sc: Option<&PredictorScores>| match (
            spread,
            sc.and_then(min_fde6),
        ) {
            (Some(sp), Some(v)) => sp.compare(v),
            _ => "-".to_string(),
        };
        s.push_str(&format!(
            "| {} | {} | {} |\n",
            label(r, results),
            cell(Some(test), Some(&r.test)),
            cell(held, r.heldout.as_ref())
        ));
    }
    s
}

/// How a row's seeds together read against the full model's: different
/// only where every seed of the row lies on the same side of every full
/// seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Every seed of the row has a higher minFDE6 than every full seed.
    Worse,
    /// Every seed of the row has a lower minFDE6 than every full seed.
    Better,
    /// A seed of the row lies within the full seeds, or its seeds disagree.
    NoDifference,
}

impl Verdict {
    /// The verdict on a row's seeds' minFDE6 `values` (`None` without
    /// values or with fewer than two full seeds: no spread to read against).
    pub fn of(spread: &SeedSpread, values: &[f64]) -> Option<Self> {
        if values.is_empty() || spread.seeds < 2 {
            return None;
        }
        Some(if values.iter().all(|v| *v > spread.high) {
            Self::Worse
        } else if values.iter().all(|v| *v < spread.low) {
            Self::Better
        } else {
            Self::NoDifference
        })
    }

    fn word(self) -> &'static str {
        match self {
            Self::Worse => "worse",
            Self::Better => "better",
            Self::NoDifference => "no difference",
        }
    }
}

/// Every other row over all its seeds: their mean minFDE6 and the
/// [`Verdict`], on the test split and (when scored) the held-out set.
fn row_verdicts(results: &[RowResult], heldout: bool) -> String {
    let test = full_spread(results, |r| Some(&r.test));
    let held = full_spread(results, |r| r.heldout.as_ref()).filter(|_| heldout);
    let Some(test) = test.filter(|t| t.seeds >= 2) else {
        return String::new();
    };
    let mut s = String::from(
        "\nEach row over its seeds (different only where every seed of the row is \
         outside every full seed, on the same side)\n\n\
         | row | seeds | test, mean | test | held out, mean | held out |\n|---|---|---:|---|---:|---|\n",
    );
    let mut names: Vec<&'static str> = Vec::new();
    for r in results.iter().filter(|r| r.row != FULL) {
        if !names.contains(&r.row) {
            names.push(r.row);
        }
    }
    for name in names {
        let of_row: Vec<&RowResult> = results.iter().filter(|r| r.row == name).collect();
        let seeds: Vec<String> = of_row.iter().map(|r| r.seed.to_string()).collect();
        let cells = |spread: Option<SeedSpread>, scores: &dyn Fn(&RowResult) -> Option<f64>| {
            let values: Vec<f64> = of_row.iter().filter_map(|r| scores(r)).collect();
            match spread.and_then(|sp| Verdict::of(&sp, &values)) {
                Some(v) => format!(
                    "{:.3} | {}",
                    values.iter().sum::<f64>() / values.len() as f64,
                    v.word()
                ),
                None => "- | -".to_string(),
            }
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            of_row[0].label,
            seeds.join(", "),
            cells(Some(test), &|r| min_fde6(&r.test)),
            cells(held, &|r| r.heldout.as_ref().and_then(min_fde6)),
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_is_read_against_the_lowest_and_highest_full_seed() {
        let spread = SeedSpread::of(&[1.0, 1.2, 1.1]).unwrap();
        assert!((spread.mean - 1.1).abs() < 1e-12);
        assert_eq!((spread.low, spread.high, spread.seeds), (1.0, 1.2, 3));
        assert_eq!(
            spread.compare(1.21),
            "1.210 (+10.0%, worse than every full seed)"
        );
        assert_eq!(
            spread.compare(0.99),
            "0.990 (-10.0%, better than every full seed)"
        );
        assert_eq!(spread.compare(1.1), "1.100 (+0.0%, within the full seeds)");
        let one = SeedSpread::of(&[2.0]).unwrap();
        assert_eq!(
            one.compare(3.0),
            "3.000 (+50.0%, one full seed: no spread yet)"
        );
        assert_eq!(SeedSpread::of(&[]), None);
    }

    #[test]
    fn a_row_differs_only_where_all_its_seeds_are_outside_the_full_seeds() {
        let spread = SeedSpread::of(&[1.0, 1.2, 1.1]).unwrap();
        assert_eq!(Verdict::of(&spread, &[1.25, 1.3]), Some(Verdict::Worse));
        assert_eq!(Verdict::of(&spread, &[0.9, 0.95]), Some(Verdict::Better));
        // One seed outside, one within: no difference.
        assert_eq!(
            Verdict::of(&spread, &[1.25, 1.15]),
            Some(Verdict::NoDifference)
        );
        // Seeds on both sides: no difference either.
        assert_eq!(
            Verdict::of(&spread, &[0.9, 1.3]),
            Some(Verdict::NoDifference)
        );
        assert_eq!(Verdict::of(&spread, &[]), None);
        let one = SeedSpread::of(&[1.0]).unwrap();
        assert_eq!(Verdict::of(&one, &[2.0]), None);
    }
}
