//! The dataset report: counts (scenes per split, agents by kind, maneuver
//! labels) and distributions (speed, acceleration, curvature) of every
//! valid state, written as `summary.md` and PNG histograms.

use crate::error::{DatasetError, Result};
use crate::split::Split;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;
use trafficloop_core::{AgentKind, Maneuver, Scene};

/// A fixed-bin histogram with running mean and maximum (values past the last
/// bin land in it, so nothing is dropped).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Histogram {
    /// What is measured, with unit (axis label; not stored: a stored
    /// histogram is read back into [`DatasetStats::default`]'s).
    #[serde(skip, default)]
    pub label: &'static str,
    /// Upper end of the binned range (the lower end is 0).
    pub max_range: f64,
    /// Counts per bin.
    pub bins: Vec<u64>,
    /// Sum of values (for the mean).
    pub sum: f64,
    /// Largest value.
    pub max: f64,
}

impl Histogram {
    /// `n` bins over `[0, max_range)`.
    pub fn new(label: &'static str, max_range: f64, n: usize) -> Self {
        Self {
            label,
            max_range,
            bins: vec![0; n],
            sum: 0.0,
            max: 0.0,
        }
    }

    /// Adds a value (negative values count in the first bin).
    pub fn add(&mut self, v: f64) {
        if !v.is_finite() {
            return;
        }
        let n = self.bins.len();
        let i = ((v / self.max_range * n as f64).floor().max(0.0) as usize).min(n - 1);
        self.bins[i] += 1;
        self.sum += v;
        self.max = self.max.max(v);
    }

    /// Number of values.
    pub fn count(&self) -> u64 {
        self.bins.iter().sum()
    }

    /// Mean value (0 when empty).
    pub fn mean(&self) -> f64 {
        let c = self.count();
        if c == 0 { 0.0 } else { self.sum / c as f64 }
    }

    /// Adds the values of `other`, a histogram of the same bins.
    pub fn merge(&mut self, other: &Histogram) {
        for (a, b) in self.bins.iter_mut().zip(&other.bins) {
            *a += b;
        }
        self.sum += other.sum;
        self.max = self.max.max(other.max);
    }

    /// Value below which fraction `q` of the values lie (upper bin edge).
    pub fn quantile(&self, q: f64) -> f64 {
        let target = (self.count() as f64 * q).ceil() as u64;
        let w = self.max_range / self.bins.len() as f64;
        let mut acc = 0;
        for (i, c) in self.bins.iter().enumerate() {
            acc += c;
            if acc >= target && acc > 0 {
                return (i + 1) as f64 * w;
            }
        }
        self.max_range
    }
}

/// Everything the report shows, accumulated scene by scene. A dataset's
/// stats are its runs' stats merged in run order, so a dataset generated in
/// shards reports the same numbers as one generated at once.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DatasetStats {
    /// Scenes per split.
    pub scenes: BTreeMap<Split, usize>,
    /// Agent tracks (one per agent per scene) by kind.
    pub agents: BTreeMap<AgentKind, usize>,
    /// Scored agents (focal included).
    pub scored: usize,
    /// Valid states by maneuver label, all agents.
    pub maneuvers: BTreeMap<Maneuver, u64>,
    /// Valid states by maneuver label, focal agents only.
    pub focal_maneuvers: BTreeMap<Maneuver, u64>,
    /// Speed (m/s) of valid states.
    pub speed: Histogram,
    /// Acceleration magnitude (m/s^2) of valid states.
    pub accel: Histogram,
    /// Path curvature (1/m) of valid states at >= 1 m/s.
    pub curvature: Histogram,
}

impl Default for DatasetStats {
    fn default() -> Self {
        Self {
            scenes: BTreeMap::new(),
            agents: BTreeMap::new(),
            scored: 0,
            maneuvers: BTreeMap::new(),
            focal_maneuvers: BTreeMap::new(),
            speed: Histogram::new("speed (m/s)", 40.0, 80),
            accel: Histogram::new("acceleration magnitude (m/s^2)", 10.0, 40),
            curvature: Histogram::new("curvature (1/m)", 0.5, 50),
        }
    }
}

impl<'de> serde::Deserialize<'de> for DatasetStats {
    /// Reads stats written by `Serialize`, with the labels and bins of
    /// [`DatasetStats::default`]; other bin counts are an error.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        struct Stored {
            scenes: BTreeMap<Split, usize>,
            agents: BTreeMap<AgentKind, usize>,
            scored: usize,
            maneuvers: BTreeMap<Maneuver, u64>,
            focal_maneuvers: BTreeMap<Maneuver, u64>,
            speed: Histogram,
            accel: Histogram,
            curvature: Histogram,
        }
        let s = Stored::deserialize(d)?;
        let mut out = DatasetStats {
            scenes: s.scenes,
            agents: s.agents,
            scored: s.scored,
            maneuvers: s.maneuvers,
            focal_maneuvers: s.focal_maneuvers,
            ..DatasetStats::default()
        };
        for (slot, stored) in [
            (&mut out.speed, s.speed),
            (&mut out.accel, s.accel),
            (&mut out.curvature, s.curvature),
        ] {
            if stored.bins.len() != slot.bins.len() || stored.max_range != slot.max_range {
                return Err(serde::de::Error::custom(format!(
                    "histogram `{}` has {} bins over [0, {}), this trafficloop uses {} over [0, {})",
                    slot.label,
                    stored.bins.len(),
                    stored.max_range,
                    slot.bins.len(),
                    slot.max_range
                )));
            }
            *slot = Histogram {
                label: slot.label,
                ..stored
            };
        }
        Ok(out)
    }
}

impl DatasetStats {
    /// Adds the stats of `other` (the next run's, in run order).
    pub fn merge(&mut self, other: &DatasetStats) {
        for (k, v) in &other.scenes {
            *self.scenes.entry(*k).or_default() += v;
        }
        for (k, v) in &other.agents {
            *self.agents.entry(*k).or_default() += v;
        }
        self.scored += other.scored;
        for (k, v) in &other.maneuvers {
            *self.maneuvers.entry(*k).or_default() += v;
        }
        for (k, v) in &other.focal_maneuvers {
            *self.focal_maneuvers.entry(*k).or_default() += v;
        }
        self.speed.merge(&other.speed);
        self.accel.merge(&other.accel);
        self.curvature.merge(&other.curvature);
    }

    /// Adds one scene of a split.
    pub fn add(&mut self, split: Split, scene: &Scene) {
        *self.scenes.entry(split).or_default() += 1;
        self.scored += scene.scored.len();
        for t in &scene.tracks {
            *self.agents.entry(t.kind).or_default() += 1;
            for s in t.states.iter().filter(|s| s.valid) {
                *self.maneuvers.entry(s.maneuver).or_default() += 1;
                if t.id == scene.focal {
                    *self.focal_maneuvers.entry(s.maneuver).or_default() += 1;
                }
                self.speed.add(s.speed());
                self.accel.add(s.acceleration.norm());
                if let Some(k) = crate::motion::curvature(s) {
                    self.curvature.add(k);
                }
            }
        }
    }

    /// Total scenes.
    pub fn total_scenes(&self) -> usize {
        self.scenes.values().sum()
    }

    /// The report as markdown. `title` heads it; `images` are the PNG file
    /// names written beside it (linked from the report).
    pub fn markdown(&self, title: &str, notes: &[String], images: &[(String, String)]) -> String {
        let mut m = String::new();
        let _ = writeln!(m, "# {title}\n");
        for n in notes {
            let _ = writeln!(m, "- {n}");
        }
        let _ = writeln!(m, "\n## Scenes\n\n| split | scenes |\n|---|---:|");
        for split in Split::ALL {
            let _ = writeln!(
                m,
                "| {} | {} |",
                split.as_str(),
                self.scenes.get(&split).copied().unwrap_or(0)
            );
        }
        let _ = writeln!(m, "| total | {} |", self.total_scenes());
        let _ = writeln!(
            m,
            "\n## Agents by kind (tracks, one per agent per scene)\n\n| kind | agents |\n|---|---:|"
        );
        for k in AgentKind::ALL {
            let _ = writeln!(
                m,
                "| {} | {} |",
                k.as_str(),
                self.agents.get(&k).copied().unwrap_or(0)
            );
        }
        let _ = writeln!(m, "| scored (focal included) | {} |", self.scored);
        let _ = writeln!(
            m,
            "\n## Maneuver labels (valid states)\n\n| label | all agents | focal agents |\n|---|---:|---:|"
        );
        for l in Maneuver::ALL {
            let a = self.maneuvers.get(&l).copied().unwrap_or(0);
            let f = self.focal_maneuvers.get(&l).copied().unwrap_or(0);
            let _ = writeln!(m, "| {} | {a} | {f} |", l.as_str());
        }
        let _ = writeln!(
            m,
            "\n## Distributions (valid states)\n\n| quantity | states | mean | median | p95 | max |\n|---|---:|---:|---:|---:|---:|"
        );
        for h in [&self.speed, &self.accel, &self.curvature] {
            let _ = writeln!(
                m,
                "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} |",
                h.label,
                h.count(),
                h.mean(),
                h.quantile(0.5),
                h.quantile(0.95),
                h.max
            );
        }
        let _ = writeln!(m, "\nMedian and p95 are upper bin edges of the histograms.");
        if !images.is_empty() {
            let _ = writeln!(m, "\n## Histograms\n");
            for (file, caption) in images {
                let _ = writeln!(m, "![{caption}]({file})\n");
            }
        }
        m
    }

    /// Writes `<dir>/summary.md` and the histograms
    /// (`hist_speed.png`, `hist_accel.png`, `hist_curvature.png`). Without a
    /// TrueType font for the axis labels the PNGs are left out and the report says why.
    pub fn write_report(&self, dir: &Path, title: &str, notes: &[String]) -> Result<()> {
        let mut notes = notes.to_vec();
        let mut images = Vec::new();
        match crate::plot::font_ready() {
            Ok(()) => {
                for (h, file) in [
                    (&self.speed, "hist_speed.png"),
                    (&self.accel, "hist_accel.png"),
                    (&self.curvature, "hist_curvature.png"),
                ] {
                    crate::plot::histogram_png(&dir.join(file), h)?;
                    images.push((file.to_string(), h.label.to_string()));
                }
            }
            Err(why) => notes.push(format!("histogram PNGs not drawn: {why}")),
        }
        let md = self.markdown(title, &notes, &images);
        std::fs::create_dir_all(dir).map_err(|e| DatasetError::io(dir, e))?;
        crate::atomic::write_bytes_atomic(&dir.join("summary.md"), md.as_bytes())
    }
}
