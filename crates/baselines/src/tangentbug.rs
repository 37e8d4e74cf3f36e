//! TangentBug (Kamon, Rivlin and Rimon 1998) with the vehicle's range sensor.
//!
//! The planner remembers the boundary cells it has seen (on its own grid of `cell_m`) and reads
//! those within r_s as its range scan: our sensor sees only ±90°, while TangentBug assumes a
//! full circle, so what was seen and is still within range stands in for the rear half. Every
//! obstacle is grown by `radius_m` (the ray stops where it comes within `radius_m` of a cell),
//! so that gaps narrower than twice that are closed as the FLC's redefinition closes them.
//!
//! - **Motion to goal**: when the ray to the target is free up to the target (or to r_s), fly
//!   straight at it. Otherwise, of the scan's discontinuities (where the range jumps, or a
//!   blocked ray meets a free one), fly to the one of least heuristic distance
//!   `|x − O| + |O − target|`. When that heuristic rises more than `switch_m` above its least
//!   value of this motion-to-goal phase, the vehicle is at a local minimum:
//! - **Boundary following**: follow the grown boundary on the side of the last chosen
//!   discontinuity, keeping the nearest cell at `follow_m`, while recording `d_followed`, the
//!   least target distance of any boundary point seen while following. Leave when some point
//!   of the visible free set is nearer the target than that: `d_reach < d_followed −
//!   leave_m` (the method's leaving rule), and return to motion to goal.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use fuzzypilot_sim::math::{Point, Vec2, heading_vec, least, wrap_angle};
use fuzzypilot_sim::{Command, Observation, Planner, SensorNeeds, SimError, require_positive};
use serde::{Deserialize, Serialize};

use crate::local_map::{PointMemory, view};
use crate::sectors::{Circle, HalfAngles, OpenRays, runs};

/// TangentBug settings (`[tangentbug]`). `radius_m` is r_f / 2 as for the other planners; the
/// method itself has no gains, only these tolerances of a sampled sensor. The four
/// following and switching settings come from CMA-ES on the tuning seed (`python -m
/// fuzzypilot.tune --target tangentbug`, the APF's procedure and budget), started from our
/// first values 18 m, 0.1, 5 m, 2 m (`examples/local_anchors.toml`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TangentBugConfig {
    /// Cell of the boundary memory (m).
    pub cell_m: f64,
    /// Angular resolution of the range scan (degrees).
    pub bin_deg: f64,
    /// Obstacles are grown by this radius (m).
    pub radius_m: f64,
    /// Distance kept from the nearest boundary cell while following (m), above `radius_m`.
    pub follow_m: f64,
    /// Heading correction per metre of distance error while following (rad/m).
    pub follow_gain: f64,
    /// Rise of the heuristic distance that starts boundary following (m).
    pub switch_m: f64,
    /// Margin of the leaving rule (m).
    pub leave_m: f64,
}

impl Default for TangentBugConfig {
    fn default() -> Self {
        TangentBugConfig {
            cell_m: 2.0,
            bin_deg: 2.0,
            radius_m: 12.5,
            follow_m: 21.7,
            follow_gain: 0.220,
            switch_m: 32.4,
            leave_m: 1.57,
        }
    }
}

impl TangentBugConfig {
    /// Checks the settings; the error names the key.
    ///
    /// ```
    /// use fuzzypilot_baselines::TangentBugConfig;
    /// let bad = TangentBugConfig { follow_m: 10.0, ..TangentBugConfig::default() };
    /// assert_eq!(bad.validate().unwrap_err().to_string(),
    ///            "tangentbug: follow_m (10) must exceed radius_m (12.5)");
    /// ```
    pub fn validate(&self) -> Result<(), SimError> {
        require_positive(
            "tangentbug",
            &[
                ("cell_m", self.cell_m),
                ("bin_deg", self.bin_deg),
                ("radius_m", self.radius_m),
                ("follow_m", self.follow_m),
                ("follow_gain", self.follow_gain),
                ("switch_m", self.switch_m),
            ],
        )?;
        fuzzypilot_sim::require_in_range(
            "tangentbug",
            &[
                ("leave_m", self.leave_m, f64::INFINITY),
                ("bin_deg", self.bin_deg, 45.0),
            ],
        )?;
        if self.follow_m <= self.radius_m {
            return Err(SimError::Params(format!(
                "tangentbug: follow_m ({}) must exceed radius_m ({})",
                self.follow_m, self.radius_m
            )));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    ToGoal {
        best: f64,
    },
    /// `side` +1: the boundary on the right (circling it counter-clockwise); −1: on the left.
    Follow {
        side: f64,
        d_followed: f64,
    },
}

/// The TangentBug planner.
#[derive(Debug, Clone)]
pub struct TangentBugPlanner {
    cfg: TangentBugConfig,
    memory: PointMemory,
    range: Vec<f64>,
    /// The unit vector of every ray of the scan.
    rays: Vec<Vec2>,
    /// Scratch: the remembered cells in range, as (distance, offset).
    cells: Vec<(f64, Vec2)>,
    /// Scratch: the order of `cells`, nearest first, as (distance bits << 32) | place.
    order: Vec<u128>,
    /// Scratch: the rays a farther cell could still shorten.
    open: OpenRays,
    /// Scratch: each cell's span, in the order of `order`.
    spans: Vec<(i64, i64)>,
    /// The grown cells' half-angles, for `radius_m` out to r_s + `radius_m`.
    half: Option<HalfAngles>,
    mode: Mode,
    /// Side (+1 left of the target line, −1 right) of the last chosen discontinuity.
    last_side: f64,
    target_index: usize,
}

/// The range scan of one step.
struct Scan {
    /// Range of the ray to the target (to the grown boundary, or r_s).
    to_target: f64,
    /// Nearest remembered cell within r_s.
    nearest: Option<(f64, f64)>,
}

impl TangentBugPlanner {
    /// A planner with the given settings.
    pub fn new(cfg: TangentBugConfig) -> Result<Self, SimError> {
        cfg.validate()?;
        let n = ((360.0 / cfg.bin_deg).round() as usize).max(8);
        Ok(TangentBugPlanner {
            cfg,
            memory: PointMemory::new(cfg.cell_m),
            range: vec![0.0; n],
            rays: (0..n)
                .map(|k| heading_vec(k as f64 * TAU / n as f64))
                .collect(),
            cells: Vec::new(),
            order: Vec::new(),
            open: OpenRays::default(),
            spans: Vec::new(),
            half: None,
            mode: Mode::ToGoal {
                best: f64::INFINITY,
            },
            last_side: 1.0,
            target_index: 0,
        })
    }

    /// With the memory model of `[memory]` for its local map (the paper's counts by default;
    /// `logodds` forgets what updates stop reporting).
    pub fn with_memory(mut self, m: &fuzzypilot_sim::MemoryConfig) -> Self {
        self.memory = PointMemory::with_model(self.cfg.cell_m, m);
        self
    }

    fn scan(&mut self, pos: Point, target_dir: f64, r_s: f64) -> Scan {
        let n = self.range.len();
        let circle = Circle::of(n);
        let rho = self.cfg.radius_m;
        self.range.iter_mut().for_each(|r| *r = r_s);
        let mut to_target = r_s;
        let mut nearest: Option<(f64, f64)> = None;
        // Slices, not the vectors: their lengths stay in registers through the visits' stores.
        let range: &mut [f64] = &mut self.range;
        let rays: &[Vec2] = &self.rays[..n];
        let open = &mut self.open;
        open.reset(n);
        let half = HalfAngles::cached(&mut self.half, rho, r_s + rho);
        // The distance along a ray until it comes within rho of a cell at `v` from the
        // vehicle (0 when the vehicle is already that near): with `along = u·v` and
        // `across = u×v`, the first root of |t u − v| = rho.
        let hit = |d: f64, along: f64, across: f64| {
            if d <= rho {
                0.0
            } else {
                (along - (rho * rho - across * across).max(0.0).sqrt()).max(0.0)
            }
        };
        let ut = heading_vec(target_dir);
        // Cells up to rho beyond the range grow into it: without them a ray along a wall
        // would end, free, inside the grown boundary of cells just out of range.
        let cells = &mut self.cells;
        cells.clear();
        self.memory.for_each_within(pos, r_s + rho, |q, _| {
            cells.push(((q - pos).norm(), q - pos))
        });
        // Nearest first (equal distances in the memory's order, as a stable sort would
        // leave them), so that a cell whose every ray is already shorter than its nearest
        // possible hit is skipped. Sorted as integers: a distance is never negative or NaN,
        // so its bits order as it does, and the place breaks ties.
        let order = &mut self.order;
        order.clear();
        order.extend(
            cells
                .iter()
                .enumerate()
                .map(|(k, c)| (u128::from(c.0.to_bits()) << 32) | k as u128),
        );
        order.sort_unstable();
        let sorted = order.iter().map(|&o| cells[(o as u32) as usize]);
        if let Some((d, v)) = sorted.clone().next()
            && d <= r_s
        {
            nearest = Some((d, v.y.atan2(v.x)));
        }
        // Every cell's span first, in a loop of its own: the spans do not depend on one
        // another, so their long chains (a division, a series, two floors) overlap, where
        // between the visits each waited for the one before.
        let spans = &mut self.spans;
        spans.clear();
        spans.extend(sorted.clone().map(|(d, v)| circle.span_tabled(half, v, d)));
        for ((d, v), &(k0, k1)) in sorted.zip(spans.iter()) {
            let lower = (d - rho).max(0.0);
            // One pass over the span's open rays: a ray already as short as `lower` is
            // closed (see `OpenRays`; closing it now or at a later cell changes no range),
            // the others take the hit. A cell that found no such ray and lies no nearer
            // than the target's ray is passed over, as the scan did before it visited.
            let mut touched = false;
            for s in runs(k0, k1, n) {
                open.visit(s, |k| {
                    let r = &mut range[k];
                    if *r <= lower {
                        return true;
                    }
                    touched = true;
                    // The nearer of the range and the hit, without a branch: which it is
                    // depends on the data.
                    let u = rays[k];
                    *r = least(*r, hit(d, u.dot(&v), u.perp(&v)));
                    false
                });
            }
            if lower >= to_target && !touched {
                continue;
            }
            let along = ut.dot(&v);
            if along > 0.0 || d <= rho {
                let across = ut.perp(&v);
                if across.abs() <= rho {
                    to_target = to_target.min(hit(d, along, across));
                }
            }
        }
        Scan { to_target, nearest }
    }

    /// The discontinuity of least heuristic distance, as (heuristic, direction). One on the
    /// other side of the target line than the last choice must be better by a memory cell:
    /// with a symmetric obstacle ahead the two ends tie, and alternating between them flies
    /// the vehicle straight at the middle.
    fn best_discontinuity(&self, pos: Point, target: Point, r_s: f64) -> Option<(f64, f64)> {
        let target_dir = (target - pos).y.atan2((target - pos).x);
        let n = self.range.len();
        let alpha = TAU / n as f64;
        let jump = self.cfg.radius_m;
        let mut best: Option<(f64, f64, f64)> = None;
        for k in 0..n {
            let k2 = (k + 1) % n;
            let (a, b) = (self.range[k], self.range[k2]);
            let free = |r: f64| r >= r_s;
            if free(a) == free(b) && (a - b).abs() <= jump {
                continue;
            }
            // The endpoint: at the nearer range, in the direction of the farther ray.
            let (near, far_dir) = if a < b {
                (a, k2 as f64 * alpha)
            } else {
                (b, k as f64 * alpha)
            };
            if near <= 0.0 {
                continue;
            }
            let o = pos + self.rays[if a < b { k2 } else { k }] * near;
            let h = near + (target - o).norm();
            let side = if wrap_angle(far_dir - target_dir) >= 0.0 {
                1.0
            } else {
                -1.0
            };
            let rank = if side == self.last_side {
                h
            } else {
                h + self.cfg.cell_m
            };
            if best.is_none_or(|(_, br, _)| rank < br) {
                best = Some((h, rank, far_dir));
            }
        }
        best.map(|(h, _, dir)| (h, dir))
    }

    /// The least target distance of the grown boundary points in the scan.
    fn boundary_min(&self, pos: Point, target: Point, r_s: f64) -> f64 {
        least_norm(
            self.range
                .iter()
                .zip(&self.rays)
                .filter(|(r, _)| **r < r_s)
                .map(|(r, u)| pos + u * *r - target),
        )
    }

    /// The least target distance of the visible free set's points (the ends of every ray).
    fn reach_min(&self, pos: Point, target: Point) -> f64 {
        least_norm(
            self.range
                .iter()
                .zip(&self.rays)
                .map(|(r, u)| pos + u * *r - target),
        )
    }
}

impl Planner for TangentBugPlanner {
    fn name(&self) -> &str {
        "tangentbug"
    }

    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: false,
            visible: true,
        }
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let p = obs.params;
        let s = obs.state;
        let c = self.cfg;
        self.memory
            .observe_in(&obs.bounds, obs.visible, 1, 1, view(obs));
        if obs.target_index != self.target_index {
            // A new target starts a new motion to goal.
            self.target_index = obs.target_index;
            self.mode = Mode::ToGoal {
                best: f64::INFINITY,
            };
        }
        let to_t: Vec2 = obs.target - s.pos;
        let d_t = to_t.norm();
        let target_dir = to_t.y.atan2(to_t.x);
        let scan = self.scan(s.pos, target_dir, p.r_s);
        let goal_free = scan.to_target >= d_t.min(p.r_s) - 1e-9;

        if let Mode::Follow { side, d_followed } = self.mode {
            let d_followed = d_followed.min(self.boundary_min(s.pos, obs.target, p.r_s));
            let d_reach = if goal_free && d_t <= p.r_s {
                0.0
            } else {
                self.reach_min(s.pos, obs.target)
            };
            if d_reach < d_followed - c.leave_m {
                self.mode = Mode::ToGoal {
                    best: f64::INFINITY,
                };
            } else {
                self.mode = Mode::Follow { side, d_followed };
                let heading = match scan.nearest {
                    Some((d, beta)) => {
                        let tangent = beta + side * FRAC_PI_2;
                        let e = (c.follow_gain * (d - c.follow_m)).clamp(-PI / 3.0, PI / 3.0);
                        tangent - side * e
                    }
                    // Lost the boundary (nothing within r_s): turn towards where it was.
                    None => s.heading - side * p.theta_max_deg.to_radians(),
                };
                let heading = self.clear_heading(heading, side);
                return Command {
                    speed: speed_for(p, self.range_at(heading), p.r_s),
                    heading,
                };
            }
        }

        // Motion to goal.
        let Mode::ToGoal { best } = self.mode else {
            unreachable!("follow handled above")
        };
        let (heur, dir) = if goal_free {
            (d_t, target_dir)
        } else {
            match self.best_discontinuity(s.pos, obs.target, p.r_s) {
                Some(x) => x,
                None => (f64::INFINITY, s.heading),
            }
        };
        if !goal_free {
            self.last_side = if wrap_angle(dir - target_dir) >= 0.0 {
                1.0
            } else {
                -1.0
            };
        }
        // The heuristic is tracked only while the target's ray is blocked: a boundary coming
        // into view raises it once, and only a rise while flying to a discontinuity is a
        // local minimum.
        let best = if goal_free { f64::INFINITY } else { best };
        if !goal_free && (heur > best + c.switch_m || heur.is_infinite()) {
            // A local minimum: follow the boundary, circling it on the side of the last
            // discontinuity flown to (left of the target line: the boundary on the right).
            self.mode = Mode::Follow {
                side: self.last_side,
                d_followed: self.boundary_min(s.pos, obs.target, p.r_s),
            };
            return self.command_follow_first(obs, &scan);
        }
        self.mode = Mode::ToGoal {
            best: if goal_free {
                f64::INFINITY
            } else {
                best.min(heur)
            },
        };
        Command {
            speed: speed_for(p, self.range_at(dir), p.r_s),
            heading: dir,
        }
    }
}

impl TangentBugPlanner {
    /// `heading`, or the first direction turning away from the followed boundary (towards
    /// `side`) whose ray is free of the grown boundary for `radius_m`: following never steers
    /// into the grown obstacles, so it cannot cut through a gap they close.
    fn clear_heading(&self, heading: f64, side: f64) -> f64 {
        let n = self.range.len();
        let alpha = TAU / n as f64;
        let need = self.cfg.radius_m;
        (0..n / 2)
            .map(|k| heading + side * k as f64 * alpha)
            .find(|h| self.range_at(*h) >= need)
            .unwrap_or(heading)
    }

    fn range_at(&self, heading: f64) -> f64 {
        let n = self.range.len();
        let k = ((heading.rem_euclid(TAU) / (TAU / n as f64)).round() as usize) % n;
        self.range[k]
    }

    fn command_follow_first(&self, obs: &Observation<'_>, scan: &Scan) -> Command {
        let p = obs.params;
        let Mode::Follow { side, .. } = self.mode else {
            unreachable!("called on entering follow")
        };
        let heading = match scan.nearest {
            Some((_, beta)) => beta + side * FRAC_PI_2,
            None => obs.state.heading,
        };
        let heading = self.clear_heading(heading, side);
        Command {
            speed: speed_for(p, self.range_at(heading), p.r_s),
            heading,
        }
    }
}

/// The least norm of `vs` (infinity for none), as the least of their norms: a norm is the
/// root of the squared norm, and a correctly rounded root never falls as its argument
/// grows, so one root of the least square gives the same bits as 180 roots.
fn least_norm(vs: impl Iterator<Item = Vec2>) -> f64 {
    vs.map(|v| v.norm_squared())
        .fold(f64::INFINITY, least)
        .sqrt()
}

/// v_max with the way ahead free to r_s, down to v_min with the grown boundary at hand.
fn speed_for(p: &fuzzypilot_sim::UavParams, ahead: f64, r_s: f64) -> f64 {
    p.v_min + (p.v_max - p.v_min) * (ahead / r_s).clamp(0.0, 1.0)
}
