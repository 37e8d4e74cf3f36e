//! The dynamic window approach (Fox, Burgard and Thrun 1997), as PythonRobotics' DWA states it.
//!
//! Every `period_s` the planner samples (speed, turn rate) pairs in the window the vehicle can
//! reach: speeds within `a_max * period_s` of the current one (and in `[v_min, v_max]`), turn
//! rates within `min(ω_max, θ_max / τ_θ)` (the vehicle has no angular-acceleration limit, only
//! the turn-rate and per-step heading-change limits). Each pair is rolled forward on its arc
//! for `horizon_s` and scored
//!
//! `cost = heading_weight · |bearing of the target from the arc's end| + speed_weight ·
//! (v_max − v) / v_max + clearance_weight · radius_m / min_r`,
//!
//! where `min_r` is the arc's closest approach to a boundary cell in view. An arc that comes
//! within `radius_m` is inadmissible. The cheapest arc is flown until the next update; when
//! none is admissible, the one with the largest `min_r` at the lowest speed. DWA keeps no
//! memory: it sees only what is in view now, like the APF.

use crate::sectors::{ATAN_ERROR, atan2_near};
use fuzzypilot_sim::math::{Point, Vec2, floor, least, sqrt_lt, wrap_angle};
use fuzzypilot_sim::{Command, Observation, Planner, SensorNeeds, SimError, require_in_range};
use serde::{Deserialize, Serialize};

use fuzzypilot_sim::require_count;

/// DWA settings (`[dwa]`). The defaults of the four tuned settings come from CMA-ES on the
/// tuning seed (`python -m fuzzypilot.tune --target dwa --trials 200 --runs 50 --seed 1000`,
/// the APF's procedure and budget; docs/baselines.md), started from PythonRobotics' gains
/// (`to_goal_cost_gain` 0.15, `speed_cost_gain` 1, `obstacle_cost_gain` 1, `predict_time`
/// 3 s, with its speed term normalised by v_max and its obstacle term by the radius;
/// `examples/local_anchors.toml`). `radius_m` is r_f / 2, so that a gap narrower than r_f is
/// closed as the FLC's redefinition closes it; the 0.25 s period is Fox et al.'s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DwaConfig {
    /// Rollout horizon (s).
    pub horizon_s: f64,
    /// Spacing of the checked points along a rollout (s).
    pub rollout_step_s: f64,
    /// Time between two decisions (s); the chosen (v, ω) is held in between.
    pub period_s: f64,
    /// Speeds sampled across the window.
    pub speed_samples: usize,
    /// Turn rates sampled across the window.
    pub turn_samples: usize,
    /// Weight of the target's bearing at the end of the rollout (rad).
    pub heading_weight: f64,
    /// Weight of the speed shortfall (fraction of v_max).
    pub speed_weight: f64,
    /// Weight of `radius_m / min_r`.
    pub clearance_weight: f64,
    /// Safety radius (m): arcs closer than this to a sensed cell are inadmissible.
    pub radius_m: f64,
}

impl Default for DwaConfig {
    fn default() -> Self {
        DwaConfig {
            horizon_s: 1.94,
            rollout_step_s: 0.25,
            period_s: 0.25,
            speed_samples: 5,
            turn_samples: 15,
            heading_weight: 0.0302,
            speed_weight: 0.962,
            clearance_weight: 0.527,
            radius_m: 12.5,
        }
    }
}

impl DwaConfig {
    /// Checks the settings; the error names the key.
    ///
    /// ```
    /// use fuzzypilot_baselines::DwaConfig;
    /// let bad = DwaConfig { horizon_s: 0.0, ..DwaConfig::default() };
    /// assert_eq!(bad.validate().unwrap_err().to_string(),
    ///            "dwa: horizon_s must be a positive number, got 0");
    /// ```
    pub fn validate(&self) -> Result<(), SimError> {
        fuzzypilot_sim::require_positive(
            "dwa",
            &[
                ("horizon_s", self.horizon_s),
                ("rollout_step_s", self.rollout_step_s),
                ("period_s", self.period_s),
                ("radius_m", self.radius_m),
            ],
        )?;
        require_in_range(
            "dwa",
            &[
                ("heading_weight", self.heading_weight, f64::INFINITY),
                ("speed_weight", self.speed_weight, f64::INFINITY),
                ("clearance_weight", self.clearance_weight, f64::INFINITY),
            ],
        )?;
        require_count("dwa", "speed_samples", self.speed_samples, 1, 101)?;
        require_count("dwa", "turn_samples", self.turn_samples, 1, 361)?;
        if self.horizon_s / self.rollout_step_s > 1000.0 {
            return Err(SimError::Params(format!(
                "dwa: horizon_s / rollout_step_s must be at most 1000, got {}",
                self.horizon_s / self.rollout_step_s
            )));
        }
        Ok(())
    }
}

/// The DWA planner.
#[derive(Debug, Clone)]
pub struct DwaPlanner {
    cfg: DwaConfig,
    /// The held (speed, turn rate) and the time of the next decision.
    held: Option<(f64, f64)>,
    next_t: f64,
    /// The thinned cells in view with their distance from the vehicle, nearest first.
    cells: Vec<(f64, Point)>,
    /// Scratch of a decision: the cells' squares, the turn rates and their last end-heading
    /// trigonometry, the arcs, their order.
    keys: Vec<(i64, i64, usize)>,
    turns: Vec<(f64, f64, f64)>,
    trig: Vec<(f64, f64, f64)>,
    arcs: Vec<ArcPlan>,
    order: Vec<usize>,
}

impl DwaPlanner {
    /// A planner with the given settings.
    pub fn new(cfg: DwaConfig) -> Result<Self, SimError> {
        cfg.validate()?;
        Ok(DwaPlanner {
            cfg,
            held: None,
            next_t: 0.0,
            cells: Vec::new(),
            keys: Vec::new(),
            turns: Vec::new(),
            trig: Vec::new(),
            arcs: Vec::new(),
            order: Vec::new(),
        })
    }

    /// The chosen (speed, turn rate) for an observation.
    pub fn choose(&mut self, obs: &Observation<'_>) -> (f64, f64) {
        self.choose_with(obs, true)
    }

    /// [`DwaPlanner::choose`]. With `cut`, the arc of least cost but the clearance is rolled
    /// out first, and an arc is passed over once its cost provably exceeds the best so far;
    /// without it every arc is rolled out in sample order and takes libm's
    /// bearing (the tests' reference). Both choose the same arc: the least cost, the first
    /// in sample order among equals.
    fn choose_with(&mut self, obs: &Observation<'_>, cut: bool) -> (f64, f64) {
        let p = obs.params;
        let s = obs.state;
        self.thin_cells(obs);
        let c = &self.cfg;
        let w_lim = p.omega_max.min(p.theta_max_deg.to_radians() / p.tau_theta);
        let dv = p.a_max * c.period_s;
        let (v_lo, v_hi) = ((s.speed - dv).max(p.v_min), (s.speed + dv).min(p.v_max));
        let n_pts = (c.horizon_s / c.rollout_step_s).ceil() as usize;
        let dt_pt = c.horizon_s / n_pts as f64;
        let r2 = c.radius_m * c.radius_m;
        // With finite weights every cost is finite, so that the least is well defined
        // whatever the order (an infinite weight can make costs NaN: sample order decides).
        let cut = cut
            && [c.heading_weight, c.speed_weight, c.clearance_weight]
                .iter()
                .all(|w| w.is_finite());
        let dir0 = self.plan_arcs(obs, (v_lo, v_hi), w_lim, dt_pt, cut);
        let c = &self.cfg;
        let mut best: Option<(f64, usize)> = None; // (cost, arc)
        let mut fallback: Option<(f64, f64, usize)> = None; // (-min_r, v, arc)
        for &k in &self.order {
            let a = &self.arcs[k];
            // The least squared clearance at which this arc's cost would exceed the best
            // so far (see `exceeds_at`); a rollout that comes that near stops there.
            let thr = match best {
                Some((cost, _)) if cut => match exceeds_at(c, cost, a.lower()) {
                    Some(t) => t,
                    None => continue,
                },
                _ => f64::NEG_INFINITY,
            };
            let min2 = rollout(&self.cells, (s.pos, dir0), a, n_pts, dt_pt, thr.max(r2));
            if min2 <= r2 {
                let key = (-min2.sqrt(), a.v, k);
                if fallback.is_none_or(|f| key < f) {
                    fallback = Some(key);
                }
                continue;
            }
            if min2 <= thr {
                continue;
            }
            let min_r = min2.sqrt();
            let clearance = if min_r.is_finite() {
                c.clearance_weight * c.radius_m / min_r
            } else {
                0.0
            };
            // `near` (the series' bearing) is within `a.margin` of the cost by libm's: an
            // arc more than that above the best can neither win nor tie.
            let near = a.cost_without_clearance + clearance;
            if let Some((b, _)) = best
                && cut
                && near - a.margin - 1e-12 * near.abs() > b
            {
                continue;
            }
            let cost = a.exact_cost(c, p, clearance);
            if best.is_none_or(|(b, j)| cost < b || (cost == b && k < j)) {
                best = Some((cost, k));
            }
        }
        match (best, fallback) {
            (Some((_, k)), _) => (self.arcs[k].v, self.arcs[k].w),
            (None, Some((_, _, k))) => (v_lo, self.arcs[k].w),
            (None, None) => (s.speed, 0.0),
        }
    }

    /// The cells in view, thinned to one per 2 m square (the clearance is a heuristic term,
    /// and this keeps the rollout checks proportional to the length of wall in view), with
    /// their distance from the vehicle, nearest first: a rollout point at distance e from
    /// the vehicle is at least `d − e` from a cell at distance d, so the scan of cells stops
    /// early (an exact minimum).
    fn thin_cells(&mut self, obs: &Observation<'_>) {
        let pos = obs.state.pos;
        let q = 2.0;
        self.keys.clear();
        self.keys.extend(
            obs.visible
                .iter()
                .enumerate()
                .map(|(k, v)| (floor(v.x / q) as i64, floor(v.y / q) as i64, k)),
        );
        self.keys.sort_unstable();
        self.keys.dedup_by(|a, b| (a.0, a.1) == (b.0, b.1));
        self.cells.clear();
        self.cells.extend(self.keys.iter().map(|&(_, _, k)| {
            let q = obs.visible[k];
            ((q - pos).norm(), q)
        }));
        self.cells.sort_by(|a, b| a.0.total_cmp(&b.0));
    }

    /// Every sampled (speed, turn rate) of this decision with its cost but the clearance,
    /// and the order to roll them out in: sample order, with `cut` the cheapest first (and
    /// the end headings' trigonometry shared between speeds). Returns the start heading's
    /// `(cos, sin)`, which every rollout starts from.
    fn plan_arcs(
        &mut self,
        obs: &Observation<'_>,
        (v_lo, v_hi): (f64, f64),
        w_lim: f64,
        dt_pt: f64,
        cut: bool,
    ) -> (f64, f64) {
        let (p, s, c) = (obs.params, obs.state, &self.cfg);
        let lerp = |lo: f64, hi: f64, k: usize, n: usize| {
            if n == 1 {
                0.5 * (lo + hi)
            } else {
                lo + (hi - lo) * k as f64 / (n - 1) as f64
            }
        };
        // The heading's cosine and sine, and each turn rate's rotation per point, are the
        // same for every arc that uses them: computed once a decision, not once an arc.
        let dir0 = (s.heading.cos(), s.heading.sin());
        self.turns.clear();
        self.turns.extend((0..c.turn_samples).map(|iw| {
            let w = lerp(-w_lim, w_lim, iw, c.turn_samples);
            let (sd, cd) = (w * dt_pt).sin_cos();
            (w, sd, cd)
        }));
        let d_target = (obs.target - s.pos).norm();
        self.arcs.clear();
        // Each turn rate's last (time, sin, cos) of its heading at the bearing point: that
        // time is the horizon for every speed while the target is farther than the arcs
        // run, so one sin_cos serves all of a turn rate's speeds.
        self.trig.clear();
        self.trig.resize(self.turns.len(), (f64::NAN, 0.0, 0.0));
        for iv in 0..c.speed_samples {
            let v = lerp(v_lo, v_hi, iv, c.speed_samples);
            for (&(w, sd, cd), trig) in self.turns.iter().zip(&mut self.trig) {
                // The bearing is judged where the arc has run as far as the target is away
                // (or at the horizon): a full-horizon arc past a near target would make
                // every arc but a circle around it look wrong.
                let t_h = c.horizon_s.min(d_target / v);
                let (pos_h, th_h) = arc_from(s.pos, s.heading, dir0, v, w, t_h, |th| {
                    // (The reference, without `cut`, takes each afresh.)
                    if !cut || trig.0.to_bits() != t_h.to_bits() {
                        *trig = (t_h, th.sin(), th.cos());
                    }
                    (trig.1, trig.2)
                });
                let to_target = obs.target - pos_h;
                let speed_cost = c.speed_weight * (p.v_max - v) / p.v_max;
                let mut a = ArcPlan {
                    v,
                    w,
                    sd,
                    cd,
                    to_target,
                    th_h,
                    cost_without_clearance: c.heading_weight * 0.0 + speed_cost,
                    margin: 0.0,
                };
                if !a.at_target() {
                    // The series' bearing is within ATAN_ERROR of libm's, and the cost
                    // by it within `margin` (a few ulps of room for the wrap and sums).
                    let turn = atan2_near(to_target.y, to_target.x) - th_h;
                    a.cost_without_clearance =
                        c.heading_weight * wrap_angle(turn).abs() + speed_cost;
                    a.margin = c.heading_weight.abs() * (ATAN_ERROR + 1e-12 * (1.0 + turn.abs()))
                        + 1e-12 * (1.0 + a.cost_without_clearance.abs());
                }
                self.arcs.push(a);
            }
        }
        self.order.clear();
        self.order.extend(0..self.arcs.len());
        if cut {
            // The arc of least cost but the clearance first (a sort of every arc cost more
            // than it saved): its cost bounds the rest, rolled out in sample order.
            let arcs = &self.arcs;
            let first = (0..arcs.len()).fold(0, |m, k| {
                if arcs[k].lower() < arcs[m].lower() {
                    k
                } else {
                    m
                }
            });
            self.order[..=first].rotate_right(1);
        }
        dir0
    }
}

/// One sampled arc of a decision.
#[derive(Debug, Clone, Copy)]
struct ArcPlan {
    v: f64,
    w: f64,
    /// sin and cos of the turn between rollout points.
    sd: f64,
    cd: f64,
    /// From the arc's bearing point to the target, and the heading there.
    to_target: Vec2,
    th_h: f64,
    /// The cost but the clearance, by the series' bearing, within `margin` of libm's.
    cost_without_clearance: f64,
    margin: f64,
}

impl ArcPlan {
    /// `cost_without_clearance − margin`: no lower cost is possible for the arc.
    fn lower(&self) -> f64 {
        self.cost_without_clearance - self.margin
    }

    /// Whether the bearing point is at the target (within 1e-6 m), where the bearing is
    /// taken as 0: `|to_target| < 1e-6`, decided on squares (see `sqrt_lt`).
    fn at_target(&self) -> bool {
        sqrt_lt(self.to_target.norm_squared(), 1e-6)
    }

    /// The arc's cost by libm's bearing, as the method states it.
    fn exact_cost(&self, c: &DwaConfig, p: &fuzzypilot_sim::UavParams, clearance: f64) -> f64 {
        let bearing = if self.at_target() {
            0.0
        } else {
            wrap_angle(self.to_target.y.atan2(self.to_target.x) - self.th_h).abs()
        };
        c.heading_weight * bearing + c.speed_weight * (p.v_max - self.v) / p.v_max + clearance
    }
}

/// The squared clearance at or below which an arc whose cost is at least `lower` plus its
/// clearance term exceeds `best` (so that it can neither win nor tie); `None` when it already
/// does with no clearance. The clearance term `w r / min_r` only grows as a rollout comes
/// nearer, so a rollout whose running minimum falls to this cannot win. The factors of
/// 1e-9 and 1e-12 leave room for every rounding on the way (each under 1e-15 relative).
fn exceeds_at(c: &DwaConfig, best: f64, lower: f64) -> Option<f64> {
    let need = best + 1e-12 * (1.0 + best.abs()) - lower;
    if need <= 0.0 {
        return None;
    }
    let q = c.clearance_weight * c.radius_m / (need * (1.0 + 1e-9));
    let t = q * q * (1.0 - 1e-9);
    // Infinite weights or costs give no bound: roll out in full.
    Some(if t.is_finite() { t } else { f64::NEG_INFINITY })
}

/// The least squared distance from the arc's rollout points to the cells, stopping at the
/// first point where it is at most `stop`; the arc starts at `start` heading `(cos, sin)`
/// = `dir0`.
fn rollout(
    cells: &[(f64, Point)],
    (start, dir0): (Point, (f64, f64)),
    a: &ArcPlan,
    n_pts: usize,
    dt_pt: f64,
    stop: f64,
) -> f64 {
    let mut min2 = f64::INFINITY;
    // The arc's points by rotation (one sin_cos per turn rate, not per point).
    let (mut cs, mut sn) = dir0;
    let mut pos = start;
    let (v, w) = (a.v, a.w);
    for _ in 0..n_pts {
        if w.abs() < 1e-9 {
            pos.x += v * dt_pt * cs;
            pos.y += v * dt_pt * sn;
        } else {
            let r = v / w;
            let (c2, s2) = (cs * a.cd - sn * a.sd, sn * a.cd + cs * a.sd);
            pos.x += r * (s2 - sn);
            pos.y -= r * (c2 - cs);
            (cs, sn) = (c2, s2);
        }
        let e = (pos - start).norm();
        for (d, cell) in cells {
            let lb = d - e;
            if lb > 0.0 && lb * lb >= min2 {
                break;
            }
            // `least`, not `f64::min`: its NaN handling doubled this chain through every
            // cell, and no distance is NaN.
            min2 = least(min2, (cell - pos).norm_squared());
        }
        if min2 <= stop {
            break;
        }
    }
    min2
}

#[cfg(test)]
fn arc(p0: Point, th0: f64, v: f64, w: f64, t: f64) -> (Point, f64) {
    arc_from(p0, th0, (th0.cos(), th0.sin()), v, w, t, |th| {
        (th.sin(), th.cos())
    })
}

/// [`arc`], given `(cos th0, sin th0)` and the sine and cosine of the end heading `th` by
/// `trig(th)` (called only on a turn).
fn arc_from(
    p0: Point,
    th0: f64,
    (cos0, sin0): (f64, f64),
    v: f64,
    w: f64,
    t: f64,
    trig: impl FnOnce(f64) -> (f64, f64),
) -> (Point, f64) {
    let th = th0 + w * t;
    if w.abs() < 1e-9 {
        (Point::new(p0.x + v * t * cos0, p0.y + v * t * sin0), th)
    } else {
        let r = v / w;
        let (sin, cos) = trig(th);
        (
            Point::new(p0.x + r * (sin - sin0), p0.y - r * (cos - cos0)),
            th,
        )
    }
}

impl Planner for DwaPlanner {
    fn name(&self) -> &str {
        "dwa"
    }

    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: false,
            visible: true,
        }
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        if self.held.is_none() || obs.t + 1e-9 >= self.next_t {
            self.held = Some(self.choose(obs));
            self.next_t = obs.t + self.cfg.period_s;
        }
        let (v, w) = self.held.expect("set above");
        // A heading command of θ + ω τ_θ makes the vehicle's lag turn at ω (eq. 1).
        Command {
            speed: v,
            heading: obs.state.heading + w * obs.params.tau_theta,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arcs_integrate_exactly() {
        let (p, th) = arc(Point::new(0.0, 0.0), 0.0, 10.0, 0.0, 2.0);
        assert!((p.x - 20.0).abs() < 1e-12 && p.y.abs() < 1e-12 && th == 0.0);
        // A quarter circle of radius 10 m.
        let w = 1.0;
        let (p, th) = arc(
            Point::new(0.0, 0.0),
            0.0,
            10.0,
            w,
            std::f64::consts::FRAC_PI_2,
        );
        assert!((p.x - 10.0).abs() < 1e-9 && (p.y - 10.0).abs() < 1e-9);
        assert!((th - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    /// Arcs passed over (by their series bearing, or by a rollout that comes too near to beat
    /// the best) and the cheapest arc rolled out first change no decision: scenes at random,
    /// with targets near and far and walls in view, mirror-image scenes whose arcs tie in
    /// pairs, and walls so near that no arc is admissible, choose bit for bit as every arc
    /// rolled out in sample order with libm's bearing does. So do scenes without a heading
    /// weight or cells in view, where every arc of one speed ties: the first in sample order
    /// wins, though the least bound found first may be another.
    #[test]
    fn pruned_and_reordered_arcs_change_no_decision() {
        use fuzzypilot_sim::math::Vec2;
        use fuzzypilot_sim::{MemoryMap, State, UavParams, WorldSpec};
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let params = UavParams::default();
        let memory = MemoryMap::empty();
        let bounds = WorldSpec {
            width_m: 500.0,
            height_m: 500.0,
            cell_m: 1.0,
        };
        let (mut fallbacks, mut turns, mut ties) = (0, 0, 0);
        for scene in 0..1600 {
            let kind = scene % 4;
            let mut state = State {
                pos: Point::new(
                    rng.random_range(100.0..400.0),
                    rng.random_range(100.0..400.0),
                ),
                heading: rng.random_range(-4.0..4.0),
                speed: rng.random_range(params.v_min..params.v_max),
                turn_rate: 0.0,
                accel: 0.0,
            };
            let mut target = state.pos
                + Vec2::new(
                    rng.random_range(-300.0..300.0),
                    rng.random_range(-300.0..300.0),
                ) * if rng.random_bool(0.2) { 0.01 } else { 1.0 };
            let n = rng.random_range(0..60);
            let visible: Vec<Point> = match kind {
                // A wall of cells in view across a random line.
                0 => {
                    let (a, b) = (rng.random_range(-40.0..40.0), rng.random_range(5.0..40.0));
                    (0..n)
                        .map(|k| state.pos + Vec2::new(a + k as f64 * 0.7, b))
                        .collect()
                }
                // Heading along +x at the target, a wall across the track, symmetric about
                // it (the samples of ±w differ by roundings, so these costs do not tie).
                1 => {
                    state.heading = 0.0;
                    target = state.pos + Vec2::new(rng.random_range(20.0..300.0), 0.0);
                    let ahead = rng.random_range(15.0..45.0);
                    (0..2 * n)
                        .map(|k| {
                            let across = (k / 2) as f64 * 0.7;
                            let across = if k % 2 == 0 { across } else { -across };
                            state.pos + Vec2::new(ahead, across)
                        })
                        .collect()
                }
                // Cells within 8 m all round a part of the vehicle: every arc's first point
                // (2.5 m on) is within the grown radius of 12.5 m, so none is admissible.
                2 => {
                    let (from, r) = (rng.random_range(-4.0..4.0), rng.random_range(1.0..8.0));
                    (0..n)
                        .map(|k| {
                            state.pos
                                + fuzzypilot_sim::math::heading_vec(from + 0.05 * k as f64) * r
                        })
                        .collect()
                }
                _ => Vec::new(),
            };
            let obs = Observation {
                t: 0.0,
                state: &state,
                target,
                target_index: 0,
                params: &params,
                nearest: None,
                visible: &visible,
                sensed: true,
                memory: &memory,
                bounds,
            };
            let cfg = DwaConfig {
                heading_weight: if kind == 3 { 0.0 } else { 0.0302 },
                ..DwaConfig::default()
            };
            let mut planner = DwaPlanner::new(cfg).unwrap();
            let want = planner.choose_with(&obs, false);
            let got = planner.choose_with(&obs, true);
            assert_eq!(
                (got.0.to_bits(), got.1.to_bits()),
                (want.0.to_bits(), want.1.to_bits()),
                "state {state:?}, target {target:?}"
            );
            let v_lo = (state.speed - params.a_max * 0.25).max(params.v_min);
            fallbacks += usize::from(kind == 2 && n > 0 && want.0 == v_lo);
            turns += usize::from(kind == 1 && want.1 != 0.0);
            ties += usize::from(kind == 3 && want.1 < 0.0);
        }
        // The scenes reach the fallback, turn away from walls ahead, and break ties.
        assert!(
            fallbacks > 300 && turns > 200 && ties == 400,
            "{fallbacks} fallbacks, {turns} turns, {ties} ties"
        );
    }

    #[test]
    fn bad_settings_name_the_key() {
        let e = |c: DwaConfig| c.validate().unwrap_err().to_string();
        assert_eq!(
            e(DwaConfig {
                heading_weight: -1.0,
                ..Default::default()
            }),
            "dwa: heading_weight must be a non-negative number, got -1"
        );
        assert_eq!(
            e(DwaConfig {
                turn_samples: 0,
                ..Default::default()
            }),
            "dwa: turn_samples must be between 1 and 361, got 0"
        );
        assert_eq!(
            e(DwaConfig {
                rollout_step_s: f64::NAN,
                ..Default::default()
            }),
            "dwa: rollout_step_s must be a positive number, got NaN"
        );
    }
}
