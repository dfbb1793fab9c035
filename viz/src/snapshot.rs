//! PNG snapshots for reports: a top-down picture of one step of a scene with
//! the drivable area, lanes, agents, their history, ground truth and forecasts
//! (plotters, bitmap backend; same colours as the recording).

use crate::VizError;
use crate::recording::footprint;
use crate::style::{self, Rgba};
use plotters::prelude::*;
use std::path::Path;
use trafficloop_core::{Forecast, Map, P2, Track};
use trafficloop_rundir::log::rank_modes;

/// What to draw and how big.
#[derive(Debug, Clone)]
pub struct Snapshot<'a> {
    /// The map.
    pub map: &'a Map,
    /// Agent tracks (the agents valid at `step` are drawn).
    pub tracks: &'a [Track],
    /// The step shown.
    pub step: u64,
    /// Forecasts made at `step` (any predictor; modes coloured by rank).
    pub forecasts: &'a [Forecast],
    /// Observed-history length drawn behind each agent (steps, incl. present).
    pub history_steps: usize,
    /// Ground-truth future drawn ahead of each agent (steps).
    pub future_steps: usize,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// World rectangle to show (min, max corner); `None` fits the agents at
    /// `step`, their trails and forecasts (or the whole map when none is present).
    pub view: Option<(P2, P2)>,
    /// Title drawn at the top (scenario, seed, time); none when `None`.
    pub title: Option<String>,
    /// The predictor whose forecasts are drawn, for the legend.
    pub predictor: Option<String>,
}

/// Pixel transform: uniform metres-per-pixel, +y up in the world = up in the image.
#[derive(Debug, Clone, Copy)]
struct Frame {
    center: P2,
    m_per_px: f64,
    width: u32,
    height: u32,
}

impl Frame {
    fn px(&self, p: &P2) -> (i32, i32) {
        let x = (p.x - self.center.x) / self.m_per_px + self.width as f64 / 2.0;
        let y = self.height as f64 / 2.0 - (p.y - self.center.y) / self.m_per_px;
        (
            x.round().clamp(-1e6, 1e6) as i32,
            y.round().clamp(-1e6, 1e6) as i32,
        )
    }
}

impl<'a> Snapshot<'a> {
    /// An 800 x 800 snapshot of `step` with 2 s of history and 3 s of future
    /// (at 10 Hz), fitted to the agents.
    pub fn new(map: &'a Map, tracks: &'a [Track], step: u64, forecasts: &'a [Forecast]) -> Self {
        Self {
            map,
            tracks,
            step,
            forecasts,
            history_steps: 20,
            future_steps: 30,
            width: 800,
            height: 800,
            view: None,
            title: None,
            predictor: None,
        }
    }

    fn content_points(&self) -> Vec<P2> {
        let mut pts: Vec<P2> = Vec::new();
        for t in self.tracks {
            if let Some(s) = t.at(self.step) {
                pts.extend(footprint(s));
                pts.extend(self.trail(t).iter().chain(self.future(t).iter()));
            }
        }
        for f in self.forecasts {
            pts.extend(f.modes.iter().flatten());
        }
        if pts.is_empty() {
            pts.extend(self.map.drivable_areas().iter().flatten());
            pts.extend(
                self.map
                    .lanes()
                    .iter()
                    .flat_map(|l| l.centerline.points().iter().copied()),
            );
        }
        pts
    }

    fn frame(&self) -> Frame {
        let (lo, hi) = match self.view {
            Some(v) => v,
            None => {
                let pts = self.content_points();
                let mut lo = P2::new(f64::INFINITY, f64::INFINITY);
                let mut hi = P2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
                for p in &pts {
                    lo = P2::new(lo.x.min(p.x), lo.y.min(p.y));
                    hi = P2::new(hi.x.max(p.x), hi.y.max(p.y));
                }
                if pts.is_empty() {
                    (P2::new(-25.0, -25.0), P2::new(25.0, 25.0))
                } else {
                    let margin = 8.0;
                    (
                        P2::new(lo.x - margin, lo.y - margin),
                        P2::new(hi.x + margin, hi.y + margin),
                    )
                }
            }
        };
        let (w, h) = ((hi.x - lo.x).abs().max(1.0), (hi.y - lo.y).abs().max(1.0));
        let m_per_px = (w / self.width as f64).max(h / self.height as f64);
        Frame {
            center: P2::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0),
            m_per_px,
            width: self.width,
            height: self.height,
        }
    }

    /// Pixel (column, row) where world point `p` lands, if inside the image;
    /// lets callers (and tests) find agents in the picture.
    pub fn pixel_of(&self, p: &P2) -> Option<(u32, u32)> {
        let (x, y) = self.frame().px(p);
        (x >= 0 && y >= 0 && (x as u32) < self.width && (y as u32) < self.height)
            .then_some((x as u32, y as u32))
    }

    fn trail(&self, t: &Track) -> Vec<P2> {
        let from = self
            .step
            .saturating_sub(self.history_steps.saturating_sub(1) as u64);
        (from..=self.step)
            .filter_map(|k| t.at(k))
            .map(|s| s.position)
            .collect()
    }

    fn future(&self, t: &Track) -> Vec<P2> {
        (self.step..=self.step + self.future_steps as u64)
            .map_while(|k| t.at(k))
            .map(|s| s.position)
            .collect()
    }
}

fn rgba(c: Rgba) -> RGBAColor {
    RGBAColor(c[0], c[1], c[2], c[3] as f64 / 255.0)
}

/// Draws `snapshot` into the PNG file `path`.
pub fn snapshot_png(path: &Path, snapshot: &Snapshot<'_>) -> Result<(), VizError> {
    let fail = |reason: String| VizError::Snapshot {
        path: path.to_path_buf(),
        reason,
    };
    if path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
        != Some("png")
    {
        return Err(fail("the file name must end in .png".to_owned()));
    }
    let (w, h) = (snapshot.width, snapshot.height);
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        return Err(fail(format!(
            "image size {w} x {h} is outside 16..=8192 pixels per side"
        )));
    }
    let frame = snapshot.frame();
    let px = |pts: &[P2]| pts.iter().map(|p| frame.px(p)).collect::<Vec<_>>();
    let draw_err = |e: &dyn std::fmt::Display| fail(e.to_string());
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&rgba(style::BACKGROUND))
        .map_err(|e| draw_err(&e))?;
    let map = snapshot.map;
    for area in map.drivable_areas() {
        root.draw(&Polygon::new(px(area), rgba(style::DRIVABLE_FILL).filled()))
            .map_err(|e| draw_err(&e))?;
    }
    for c in map.crosswalks() {
        root.draw(&Polygon::new(
            px(&c.polygon),
            rgba(style::CROSSWALK).mix(0.9).filled(),
        ))
        .map_err(|e| draw_err(&e))?;
    }
    let line = |pts: Vec<(i32, i32)>, c: Rgba, width: u32| {
        PathElement::new(pts, rgba(c).stroke_width(width))
    };
    for lane in map.lanes() {
        let (left, right) = lane.boundaries();
        root.draw(&line(px(&left), style::BOUNDARY, 1))
            .map_err(|e| draw_err(&e))?;
        root.draw(&line(px(&right), style::BOUNDARY, 1))
            .map_err(|e| draw_err(&e))?;
        root.draw(&line(
            px(lane.centerline.points()),
            style::lane_color(lane.kind),
            1,
        ))
        .map_err(|e| draw_err(&e))?;
    }
    for s in map.stop_lines() {
        root.draw(&line(px(&s.segment), [60, 60, 60, 255], 2))
            .map_err(|e| draw_err(&e))?;
    }
    for t in snapshot
        .tracks
        .iter()
        .filter(|t| t.at(snapshot.step).is_some())
    {
        root.draw(&line(px(&snapshot.trail(t)), style::HISTORY, 2))
            .map_err(|e| draw_err(&e))?;
        root.draw(&line(px(&snapshot.future(t)), style::GROUND_TRUTH, 2))
            .map_err(|e| draw_err(&e))?;
    }
    for f in snapshot.forecasts {
        let start = snapshot
            .tracks
            .iter()
            .find(|t| t.id == f.agent)
            .and_then(|t| t.at(snapshot.step));
        for (rank, &k) in rank_modes(&f.probabilities).iter().enumerate().rev() {
            let p = f.probabilities[k];
            let pts: Vec<P2> = start
                .map(|s| s.position)
                .into_iter()
                .chain(f.modes[k].iter().copied())
                .collect();
            let width = (1.0 + 3.0 * p.clamp(0.0, 1.0)).round() as u32;
            root.draw(&line(px(&pts), style::mode_color(rank, p), width))
                .map_err(|e| draw_err(&e))?;
        }
    }
    for t in snapshot.tracks {
        if let Some(s) = t.at(snapshot.step) {
            let corners = footprint(s);
            let c = style::agent_color(s.kind, s.is_ego);
            root.draw(&Polygon::new(px(&corners), rgba(c).filled()))
                .map_err(|e| draw_err(&e))?;
            let tip = s.position
                + trafficloop_core::geom::unit(s.heading) * crate::recording::arrow_length(s);
            root.draw(&line(px(&[s.position, tip]), [0, 0, 0, 255], 2))
                .map_err(|e| draw_err(&e))?;
        }
    }
    crate::annotate::annotate(&root, snapshot, frame.m_per_px).map_err(fail)?;
    root.present().map_err(|e| draw_err(&e))?;
    Ok(())
}

/// Draws the most telling step of a scenario run for a report: the forecast
/// step of `predictor` (or of the first predictor by name) with the most
/// forecasts, earliest on ties; the middle of the run when nothing was
/// forecast. Returns the step drawn.
pub fn snapshot_scenario(
    path: &Path,
    log: &crate::ScenarioLog<'_>,
    predictor: Option<&str>,
) -> Result<u64, VizError> {
    let chosen = predictor
        .map(str::to_owned)
        .or_else(|| log.forecasts.iter().map(|s| s.predictor.clone()).min());
    let best = log
        .forecasts
        .iter()
        .filter(|s| Some(&s.predictor) == chosen.as_ref())
        .max_by(|a, b| {
            a.forecasts
                .len()
                .cmp(&b.forecasts.len())
                .then(b.made_at_step.cmp(&a.made_at_step))
        });
    let (step, forecasts): (u64, &[Forecast]) = match best {
        Some(set) => (set.made_at_step, &set.forecasts),
        None => {
            let first = log.tracks.iter().map(|t| t.start_step).min().unwrap_or(0);
            let last = log.tracks.iter().map(|t| t.end_step()).max().unwrap_or(0);
            (first + (last - first) / 2, &[])
        }
    };
    let mut snap = Snapshot::new(log.map, log.tracks, step, forecasts);
    snap.history_steps = log.history_steps;
    snap.future_steps = log.future_steps;
    snap.title = Some(format!(
        "{}, seed {}, t = {:.1} s (step {step})",
        log.name,
        log.seed,
        step as f64 * log.dt
    ));
    snap.predictor = if forecasts.is_empty() { None } else { chosen };
    snapshot_png(path, &snap)?;
    Ok(step)
}
