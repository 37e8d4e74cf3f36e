//! VFH+ (Ulrich and Borenstein 1998): the vector field histogram with enlarged obstacles,
//! hysteresis and the vehicle's turning circles.
//!
//! The planner keeps its own histogram grid: every cell in view raises the certainty of its
//! grid cell by one, up to `certainty_max` (the method's memory; nothing is redefined). Every
//! step, the cells within r_s (the active window) build the polar histogram: a cell of
//! certainty `c` at distance `d` adds `(c / c_max)² (a − b d²)` (with `a − b r_s² = 1`) to
//! every sector within `asin(radius_m / d)` of its direction (the enlargement by the
//! vehicle's radius plus the safety distance). Then:
//! 1. binary histogram with hysteresis: blocked above `threshold_high`, free below
//!    `threshold_low`, else as the step before;
//! 2. masked histogram: the turning circles of radius `v / ω_lim` on either side block every
//!    direction beyond the first obstacle cell that lies within `radius_m` of them;
//! 3. valleys (runs of free sectors): a narrow one (at most `wide_valley_sectors`) offers its
//!    middle, a wide one its two edges moved in by half that width, and the target's
//!    direction when it lies inside;
//! 4. the candidate of least `mu_target·Δ(target) + mu_heading·Δ(heading) +
//!    mu_previous·Δ(previous choice)` (sector distances) is flown, at a speed that falls
//!    from v_max to v_min as the polar density in that direction reaches `threshold_high`.
//!
//! With every sector blocked it holds its previous direction at v_min.

use std::f64::consts::{PI, TAU};

use fuzzypilot_sim::math::{Point, sqrt_lt, wrap_angle};
use fuzzypilot_sim::{Command, Observation, Planner, SensorNeeds, SimError, require_positive};
use serde::{Deserialize, Serialize};

use crate::local_map::{PointMemory, view};
use crate::sectors::HalfAngles;
use fuzzypilot_sim::require_count;

/// VFH+ settings (`[vfh]`). The sector width and the wide-valley width are Ulrich and
/// Borenstein's; the three cost weights and `threshold_high` come from CMA-ES on the tuning
/// seed (`python -m fuzzypilot.tune --target vfh`, the APF's procedure and budget), started
/// from their μ1 = 5, μ2 = 2, μ3 = 2 and our threshold 3 (`examples/local_anchors.toml`).
/// `radius_m` is r_f / 2 as for the other planners; the thresholds are in units of one fully
/// certain cell at the window's edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VfhConfig {
    /// Cell of the histogram grid (m).
    pub cell_m: f64,
    /// Sector width of the polar histogram (degrees).
    pub sector_deg: f64,
    /// Enlargement radius r_{r+s} (m).
    pub radius_m: f64,
    /// Certainty at which a grid cell saturates.
    pub certainty_max: u8,
    /// Weight `a` of a cell at distance 0 (a cell at the window's edge weighs 1).
    pub a: f64,
    /// Hysteresis: a sector below this is free.
    pub threshold_low: f64,
    /// Hysteresis: a sector above this is blocked.
    pub threshold_high: f64,
    /// Sectors of a valley above which it is wide (s_max).
    pub wide_valley_sectors: usize,
    /// Weight of the distance to the target's direction.
    pub mu_target: f64,
    /// Weight of the distance to the current heading.
    pub mu_heading: f64,
    /// Weight of the distance to the previous choice.
    pub mu_previous: f64,
}

impl Default for VfhConfig {
    fn default() -> Self {
        VfhConfig {
            cell_m: 2.0,
            sector_deg: 5.0,
            radius_m: 12.5,
            certainty_max: 15,
            a: 2.0,
            threshold_low: 1.0,
            threshold_high: 1.56,
            wide_valley_sectors: 16,
            mu_target: 1.23,
            mu_heading: 1.05,
            mu_previous: 0.315,
        }
    }
}

impl VfhConfig {
    /// Checks the settings; the error names the key.
    ///
    /// ```
    /// use fuzzypilot_baselines::VfhConfig;
    /// let bad = VfhConfig { mu_target: -5.0, ..VfhConfig::default() };
    /// assert_eq!(bad.validate().unwrap_err().to_string(),
    ///            "vfh: mu_target must be a non-negative number, got -5");
    /// ```
    pub fn validate(&self) -> Result<(), SimError> {
        require_positive(
            "vfh",
            &[
                ("cell_m", self.cell_m),
                ("sector_deg", self.sector_deg),
                ("radius_m", self.radius_m),
                ("threshold_low", self.threshold_low),
                ("threshold_high", self.threshold_high),
            ],
        )?;
        fuzzypilot_sim::require_in_range(
            "vfh",
            &[
                ("mu_target", self.mu_target, f64::INFINITY),
                ("mu_heading", self.mu_heading, f64::INFINITY),
                ("mu_previous", self.mu_previous, f64::INFINITY),
                ("sector_deg", self.sector_deg, 90.0),
            ],
        )?;
        if !(self.a.is_finite() && self.a >= 1.0) {
            return Err(SimError::Params(format!(
                "vfh: a must be a number of at least 1, got {}",
                self.a
            )));
        }
        if self.threshold_low > self.threshold_high {
            return Err(SimError::Params(format!(
                "vfh: threshold_low ({}) must not exceed threshold_high ({})",
                self.threshold_low, self.threshold_high
            )));
        }
        require_count("vfh", "certainty_max", self.certainty_max as usize, 1, 255)?;
        require_count(
            "vfh",
            "wide_valley_sectors",
            self.wide_valley_sectors,
            1,
            360,
        )?;
        Ok(())
    }

    fn sectors(&self) -> usize {
        ((360.0 / self.sector_deg).round() as usize).max(4)
    }
}

/// The VFH+ planner.
#[derive(Debug, Clone)]
pub struct VfhPlanner {
    cfg: VfhConfig,
    grid: PointMemory,
    polar: Vec<f64>,
    binary: Vec<bool>,
    /// Scratch: the sectors free of the binary histogram and of the turning limits.
    free: Vec<bool>,
    /// The previous chosen direction (absolute, rad).
    previous: Option<f64>,
    /// `(c / c_max)²` of every certainty `c`, as the histogram's sum takes it: a table, not
    /// a division per cell on the sum's chain.
    weight: Vec<f64>,
    /// Scratch: the remembered cells within r_s, with their count, distance and span.
    cells: Vec<(Point, u8, f64, (i64, i64))>,
    /// The enlarged cells' half-angles, for `radius_m` out to r_s (built at the first step).
    half: Option<HalfAngles>,
}

impl VfhPlanner {
    /// A planner with the given settings.
    pub fn new(cfg: VfhConfig) -> Result<Self, SimError> {
        cfg.validate()?;
        let n = cfg.sectors();
        Ok(VfhPlanner {
            cfg,
            grid: PointMemory::new(cfg.cell_m),
            polar: vec![0.0; n],
            binary: vec![false; n],
            free: Vec::with_capacity(n),
            previous: None,
            cells: Vec::new(),
            weight: {
                let cmax2 = (cfg.certainty_max as f64).powi(2);
                (0..=255u8).map(|k| (k as f64).powi(2) / cmax2).collect()
            },
            half: None,
        })
    }

    /// With the memory model of `[memory]` for its local map (the paper's counts by default;
    /// `logodds` forgets what updates stop reporting).
    pub fn with_memory(mut self, m: &fuzzypilot_sim::MemoryConfig) -> Self {
        self.grid = PointMemory::with_model(self.cfg.cell_m, m);
        self
    }

    fn sector_of(&self, angle: f64) -> usize {
        let n = self.polar.len();
        let alpha = TAU / n as f64;
        ((angle.rem_euclid(TAU) / alpha).round() as usize) % n
    }

    /// Builds the polar and binary histograms and the masked free set; returns the chosen
    /// direction and speed.
    fn decide(&mut self, obs: &Observation<'_>) -> (f64, f64) {
        let c = self.cfg;
        let p = obs.params;
        let s = obs.state;
        let n = self.polar.len();
        let alpha = TAU / n as f64;
        let circle = crate::sectors::Circle::of(n);
        let d_max = p.r_s;
        let b = (c.a - 1.0) / (d_max * d_max);
        let weight = &self.weight;
        // Turning circles at the current speed, for the mask.
        let w_lim = p.omega_max.min(p.theta_max_deg.to_radians() / p.tau_theta);
        let r_turn = s.speed / w_lim;
        let (sin, cos) = s.heading.sin_cos();
        let c_right = s.pos + fuzzypilot_sim::math::Vec2::new(r_turn * sin, -r_turn * cos);
        let c_left = s.pos + fuzzypilot_sim::math::Vec2::new(-r_turn * sin, r_turn * cos);
        let (mut phi_r, mut phi_l) = (-PI, PI);
        self.polar.iter_mut().for_each(|h| *h = 0.0);
        let polar = &mut self.polar;
        let reach = r_turn + c.radius_m;
        let half = HalfAngles::cached(&mut self.half, c.radius_m, d_max);
        // The cells in the memory's order, each with its span, found in a loop of its own:
        // the spans do not depend on one another, so their long chains overlap, where
        // between the sums each waited for the one before.
        let cells = &mut self.cells;
        cells.clear();
        self.grid.for_each_within(s.pos, d_max, |q, cert| {
            let v = q - s.pos;
            let d = v.norm();
            cells.push((q, cert, d, circle.span_tabled(half, v, d)));
        });
        for &(q, cert, d, (k0, k1)) in cells.iter() {
            let v = q - s.pos;
            let m = weight[usize::from(cert)] * (c.a - b * d * d);
            for s in crate::sectors::runs(k0, k1, n) {
                for h in &mut polar[s] {
                    *h += m;
                }
            }
            // On squares, a root only within a hair of `reach`: the same answers. The bearing
            // (libm's, a limit keeps it) only for a cell within reach of a turning circle.
            let near_r = sqrt_lt((q - c_right).norm_squared(), reach);
            let near_l = sqrt_lt((q - c_left).norm_squared(), reach);
            if near_r || near_l {
                let rel = wrap_angle(v.y.atan2(v.x) - s.heading);
                if rel < 0.0 && near_r {
                    phi_r = phi_r.max(rel);
                } else if rel > 0.0 && near_l {
                    phi_l = phi_l.min(rel);
                }
            }
        }
        // Hysteresis: blocked above the high threshold, free below the low one, else as
        // before. Without branches: which way a sector goes depends on the data.
        let (high, low) = (c.threshold_high, c.threshold_low);
        for (b, &h) in self.binary.iter_mut().zip(&self.polar) {
            // Not below `low` (a NaN is not below it either: it keeps the state).
            *b = h > high || (*b && (h >= low || h.is_nan()));
        }
        // A sector's direction from a finite heading wraps into (-π, π], so with neither
        // side limited (the bounds still at ±π) it passes both tests: no wrap to compute.
        let unlimited = phi_r == -PI && phi_l == PI && s.heading.is_finite();
        let binary = &self.binary;
        self.free.clear();
        self.free.extend((0..n).map(|k| {
            !binary[k]
                && (unlimited || {
                    let rel = wrap_angle(k as f64 * alpha - s.heading);
                    rel >= phi_r && rel <= phi_l
                })
        }));
        let free = &self.free;
        let to_t = obs.target - s.pos;
        let target_dir = to_t.y.atan2(to_t.x);
        let k_t = self.sector_of(target_dir);
        let k_h = self.sector_of(s.heading);
        let k_p = self.previous.map(|a| self.sector_of(a)).unwrap_or(k_h);
        let dist = |a: usize, b: usize| {
            let d = a.abs_diff(b);
            d.min(n - d) as f64
        };
        let cost = |k: usize| {
            c.mu_target * dist(k, k_t) + c.mu_heading * dist(k, k_h) + c.mu_previous * dist(k, k_p)
        };
        // Candidates as (sector, exact direction).
        let mut cands: Vec<(usize, f64)> = Vec::new();
        if free.iter().all(|f| *f) {
            cands.push((k_t, target_dir));
        } else if let Some(start) = (0..n).find(|&k| !free[k]) {
            // Walk the circle from a blocked sector so that no valley wraps around the start.
            // Every unwrapped number here is under 2n: one subtraction wraps it, where an
            // integer remainder a sector was a tenth of the planner's own time.
            let wrap = |u: usize| if u >= n { u - n } else { u };
            let mut k = 0;
            while k < n {
                if !free[wrap(start + k)] {
                    k += 1;
                    continue;
                }
                let mut len = 0;
                while k + len < n && free[wrap(start + k + len)] {
                    len += 1;
                }
                let first = start + k; // unwrapped right edge
                let last = first + len - 1; // unwrapped left edge
                let at = |u: usize| (wrap(u), wrap(u) as f64 * alpha);
                if len <= c.wide_valley_sectors {
                    cands.push(at((first + last) / 2));
                } else {
                    let half = c.wide_valley_sectors / 2;
                    cands.push(at(first + half));
                    cands.push(at(last - half));
                    let off = wrap(k_t + n - wrap(first));
                    if off < len {
                        cands.push((k_t, target_dir));
                    }
                }
                k += len;
            }
        }
        let chosen = cands
            .iter()
            .map(|&(k, a)| (cost(k), k, a))
            .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        match chosen {
            Some((_, k, dir)) => {
                let h = self.polar[k].min(c.threshold_high);
                let speed = p.v_max - (p.v_max - p.v_min) * h / c.threshold_high;
                self.previous = Some(dir);
                (dir, speed)
            }
            None => (self.previous.unwrap_or(s.heading), p.v_min),
        }
    }
}

impl Planner for VfhPlanner {
    fn name(&self) -> &str {
        "vfh"
    }

    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: false,
            visible: true,
        }
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let c = self.cfg;
        self.grid
            .observe_in(&obs.bounds, obs.visible, 1, c.certainty_max, view(obs));
        let (heading, speed) = self.decide(obs);
        Command { speed, heading }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_name_the_key() {
        let e = |c: VfhConfig| c.validate().unwrap_err().to_string();
        assert_eq!(
            e(VfhConfig {
                threshold_low: 4.0,
                ..Default::default()
            }),
            "vfh: threshold_low (4) must not exceed threshold_high (1.56)"
        );
        assert_eq!(
            e(VfhConfig {
                wide_valley_sectors: 0,
                ..Default::default()
            }),
            "vfh: wide_valley_sectors must be between 1 and 360, got 0"
        );
        assert_eq!(
            e(VfhConfig {
                sector_deg: 120.0,
                ..Default::default()
            }),
            "vfh: sector_deg must be between 0 and 90, got 120"
        );
    }
}
