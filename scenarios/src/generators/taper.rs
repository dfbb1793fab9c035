//! One-way carriageways where a lane ends by tapering into its neighbour:
//! the on-ramp `merge` (a ramp joins as an acceleration lane) and the
//! `lane_drop`. Both run along +x; the merge area (the ending lane's taper
//! and the lane it merges beside) is marked as junction lanes so the lane
//! map records the merge conflict.

use super::builder::{GeneratedMap, MapBuilder};
use super::curves::bezier;
use super::params::{ParamError, count, lane_and_speed, range};
use serde::Deserialize;
use trafficloop_core::geom::unit;
use trafficloop_core::{LaneId, LaneKind, P2};

/// Builds lanes along x in consecutive sections. `y[i]` is the lateral
/// position of main lane i (0 = leftmost).
struct Carriageway<'a> {
    b: &'a mut MapBuilder,
    width: f64,
    speed: f64,
}

impl Carriageway<'_> {
    /// A section of straight lanes from `x0` to `x1`, linked to `prev`
    /// (same index), as a neighbour chain. `junction[i]` marks merge lanes.
    fn section(
        &mut self,
        ys: &[f64],
        x0: f64,
        x1: f64,
        prev: &[LaneId],
        junction: &[bool],
    ) -> Vec<LaneId> {
        let ids: Vec<LaneId> = ys
            .iter()
            .enumerate()
            .map(|(i, y)| {
                let pts = vec![P2::new(x0, *y), P2::new(x1, *y)];
                self.b.lane(
                    pts,
                    self.width,
                    self.speed,
                    LaneKind::Vehicle,
                    junction.get(i).copied().unwrap_or(false),
                )
            })
            .collect();
        self.b.neighbour_chain(&ids);
        for (p, n) in prev.iter().zip(&ids) {
            self.b.link(*p, *n);
        }
        ids
    }

    /// A taper lane from (x0, y0) to (x1, y1), heading +x at both ends.
    fn taper(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) -> LaneId {
        let pts = bezier(P2::new(x0, y0), 0.0, P2::new(x1, y1), 0.0);
        self.b
            .lane(pts, self.width, self.speed, LaneKind::Vehicle, true)
    }
}

fn lane_ys(n: usize, w: f64) -> Vec<f64> {
    (0..n)
        .map(|i| ((n as f64 - 1.0) / 2.0 - i as f64) * w)
        .collect()
}

/// `generator = "merge"`: a motorway with an on-ramp from the right.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MergeParams {
    /// Main-road lanes.
    pub lanes: usize,
    /// Lane width (m).
    pub lane_width: f64,
    /// Main-road speed limit (m/s).
    pub speed: f64,
    /// Ramp speed limit (m/s).
    pub ramp_speed: f64,
    /// Main road before the ramp joins (m).
    pub upstream_length: f64,
    /// Ramp length (m).
    pub ramp_length: f64,
    /// Angle between ramp and main road where the ramp starts (degrees).
    pub ramp_angle_deg: f64,
    /// Parallel acceleration lane (m).
    pub accel_length: f64,
    /// Taper at the end of the acceleration lane (m).
    pub taper_length: f64,
    /// Main road after the taper (m).
    pub downstream_length: f64,
}

impl Default for MergeParams {
    fn default() -> Self {
        Self {
            lanes: 2,
            lane_width: 3.6,
            speed: 27.8,
            ramp_speed: 19.4,
            upstream_length: 250.0,
            ramp_length: 150.0,
            ramp_angle_deg: 15.0,
            accel_length: 200.0,
            taper_length: 70.0,
            downstream_length: 250.0,
        }
    }
}

impl MergeParams {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), ParamError> {
        count("lanes", self.lanes, 1, 4)?;
        lane_and_speed(self.lane_width, self.speed)?;
        range("ramp_speed", self.ramp_speed, 8.0, 30.0)?;
        range("upstream_length", self.upstream_length, 100.0, 2000.0)?;
        range("ramp_length", self.ramp_length, 60.0, 500.0)?;
        range("ramp_angle_deg", self.ramp_angle_deg, 5.0, 30.0)?;
        range("accel_length", self.accel_length, 80.0, 500.0)?;
        range("taper_length", self.taper_length, 40.0, 200.0)?;
        range("downstream_length", self.downstream_length, 100.0, 2000.0)
    }

    /// Builds the map. Entries `main` and `ramp`, exit `main`.
    pub fn generate(&self) -> Result<GeneratedMap, ParamError> {
        let mut b = MapBuilder::new("merge");
        let w = self.lane_width;
        let ys = lane_ys(self.lanes, w);
        let y_acc = ys[self.lanes - 1] - w;
        let x1 = self.upstream_length;
        let x2 = x1 + self.accel_length;
        let x3 = x2 + self.taper_length;
        let x4 = x3 + self.downstream_length;
        let mut merge_flags = vec![false; self.lanes];
        merge_flags[self.lanes - 1] = true;
        let mut cw = Carriageway {
            b: &mut b,
            width: w,
            speed: self.speed,
        };
        let a = cw.section(&ys, 0.0, x1, &[], &[]);
        let bsec = cw.section(&ys, x1, x2, &a, &[]);
        let merge = cw.section(&ys, x2, x3, &bsec, &merge_flags);
        let c = cw.section(&ys, x3, x4, &merge, &[]);
        let taper = cw.taper(x2, y_acc, x3, ys[self.lanes - 1]);
        // Ramp: a curve arriving tangent to the acceleration lane.
        let end = P2::new(x1, y_acc);
        let ang = self.ramp_angle_deg.to_radians();
        let start = end - unit(ang) * self.ramp_length;
        let ramp_pts = bezier(start, ang, end, 0.0);
        let ramp = b.lane(ramp_pts, w, self.ramp_speed, LaneKind::Vehicle, false);
        let accel = b.lane(
            vec![end, P2::new(x2, y_acc)],
            w,
            // An acceleration lane: drivers reach the main-road speed on it.
            self.speed,
            LaneKind::Vehicle,
            false,
        );
        b.link(ramp, accel);
        b.link(accel, taper);
        b.link(taper, c[self.lanes - 1]);
        b.neighbours(bsec[self.lanes - 1], accel);
        b.neighbours(merge[self.lanes - 1], taper);
        b.entry("main", &a);
        b.entry("ramp", &[ramp]);
        b.exit("main", &c);
        Ok(b.finish())
    }
}

/// Which side's lane ends in a lane drop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The leftmost lane ends.
    Left,
    /// The rightmost lane ends.
    Right,
}

/// `generator = "lane_drop"`: `lanes` lanes narrowing to `lanes - 1`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LaneDropParams {
    /// Lanes before the drop.
    pub lanes: usize,
    /// Which lane ends.
    pub side: Side,
    /// Lane width (m).
    pub lane_width: f64,
    /// Speed limit (m/s).
    pub speed: f64,
    /// Before the taper (m).
    pub upstream_length: f64,
    /// Taper (m).
    pub taper_length: f64,
    /// After the taper (m).
    pub downstream_length: f64,
}

impl Default for LaneDropParams {
    fn default() -> Self {
        Self {
            lanes: 3,
            side: Side::Right,
            lane_width: 3.6,
            speed: 27.8,
            upstream_length: 400.0,
            taper_length: 80.0,
            downstream_length: 300.0,
        }
    }
}

impl LaneDropParams {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), ParamError> {
        count("lanes", self.lanes, 2, 5)?;
        lane_and_speed(self.lane_width, self.speed)?;
        range("upstream_length", self.upstream_length, 100.0, 3000.0)?;
        range("taper_length", self.taper_length, 40.0, 300.0)?;
        range("downstream_length", self.downstream_length, 100.0, 3000.0)
    }

    /// Builds the map. Entry `west`, exit `east`.
    pub fn generate(&self) -> Result<GeneratedMap, ParamError> {
        let mut b = MapBuilder::new("lane_drop");
        let n = self.lanes;
        let ys = lane_ys(n, self.lane_width);
        let (drop, keep_next) = match self.side {
            Side::Left => (0, 1),
            Side::Right => (n - 1, n - 2),
        };
        let kept: Vec<usize> = (0..n).filter(|i| *i != drop).collect();
        let kept_ys: Vec<f64> = kept.iter().map(|i| ys[*i]).collect();
        let x1 = self.upstream_length;
        let x2 = x1 + self.taper_length;
        let x3 = x2 + self.downstream_length;
        let mut flags = vec![false; n - 1];
        let next_pos = kept
            .iter()
            .position(|i| *i == keep_next)
            .expect("the neighbour is kept");
        flags[next_pos] = true;
        let mut cw = Carriageway {
            b: &mut b,
            width: self.lane_width,
            speed: self.speed,
        };
        let a = cw.section(&ys, 0.0, x1, &[], &[]);
        let a_kept: Vec<LaneId> = kept.iter().map(|i| a[*i]).collect();
        let mid = cw.section(&kept_ys, x1, x2, &a_kept, &flags);
        let c = cw.section(&kept_ys, x2, x3, &mid, &[]);
        let taper = cw.taper(x1, ys[drop], x2, ys[keep_next]);
        b.link(a[drop], taper);
        b.link(taper, c[next_pos]);
        match self.side {
            Side::Left => b.neighbours(taper, mid[next_pos]),
            Side::Right => b.neighbours(mid[next_pos], taper),
        }
        b.entry("west", &a);
        b.exit("east", &c);
        Ok(b.finish())
    }
}
