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
use fuzzypilot_sim::math::{Point, floor, least, wrap_angle};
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
        })
    }

    /// The chosen (speed, turn rate) for an observation.
    pub fn choose(&mut self, obs: &Observation<'_>) -> (f64, f64) {
        self.choose_with(obs, true)
    }

    /// [`DwaPlanner::choose`]; `cut` passes over an arc whose cost, by the series' bearing,
    /// cannot beat the best so far (without it every arc takes libm's: the test's reference).
    fn choose_with(&mut self, obs: &Observation<'_>, cut: bool) -> (f64, f64) {
        let p = obs.params;
        let s = obs.state;
        let c = &self.cfg;
        // The cells in view, thinned to one per 2 m square: the clearance is a heuristic
        // term, and this keeps the rollout checks proportional to the length of wall in view.
        self.cells.clear();
        let q = 2.0;
        let mut keys: Vec<(i64, i64, usize)> = obs
            .visible
            .iter()
            .enumerate()
            .map(|(k, v)| (floor(v.x / q) as i64, floor(v.y / q) as i64, k))
            .collect();
        keys.sort_unstable();
        keys.dedup_by(|a, b| (a.0, a.1) == (b.0, b.1));
        self.cells.extend(keys.iter().map(|&(_, _, k)| {
            let q = obs.visible[k];
            ((q - s.pos).norm(), q)
        }));
        // Nearest first: a rollout point at distance e from the vehicle is at least
        // `d − e` from a cell at distance d, so the scan of cells stops early (exact minimum).
        self.cells.sort_by(|a, b| a.0.total_cmp(&b.0));

        let w_lim = p.omega_max.min(p.theta_max_deg.to_radians() / p.tau_theta);
        let dv = p.a_max * c.period_s;
        let (v_lo, v_hi) = ((s.speed - dv).max(p.v_min), (s.speed + dv).min(p.v_max));
        let n_pts = (c.horizon_s / c.rollout_step_s).ceil() as usize;
        let dt_pt = c.horizon_s / n_pts as f64;
        let r2 = c.radius_m * c.radius_m;
        let d_target = (obs.target - s.pos).norm();
        let mut best: Option<(f64, f64, f64)> = None; // (cost, v, w)
        let mut fallback: Option<(f64, f64, f64)> = None; // (-min_r, v, w)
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
        let turns: Vec<(f64, f64, f64)> = (0..c.turn_samples)
            .map(|iw| {
                let w = lerp(-w_lim, w_lim, iw, c.turn_samples);
                let (sd, cd) = (w * dt_pt).sin_cos();
                (w, sd, cd)
            })
            .collect();
        for iv in 0..c.speed_samples {
            let v = lerp(v_lo, v_hi, iv, c.speed_samples);
            for &(w, sd, cd) in &turns {
                let mut min2 = f64::INFINITY;
                // The arc's points by rotation (one sin_cos per turn rate, not per point).
                let (mut cs, mut sn) = dir0;
                let mut pos = s.pos;
                for _ in 0..n_pts {
                    if w.abs() < 1e-9 {
                        pos.x += v * dt_pt * cs;
                        pos.y += v * dt_pt * sn;
                    } else {
                        let r = v / w;
                        let (c2, s2) = (cs * cd - sn * sd, sn * cd + cs * sd);
                        pos.x += r * (s2 - sn);
                        pos.y -= r * (c2 - cs);
                        (cs, sn) = (c2, s2);
                    }
                    let e = (pos - s.pos).norm();
                    for (d, cell) in &self.cells {
                        let lb = d - e;
                        if lb > 0.0 && lb * lb >= min2 {
                            break;
                        }
                        // `least`, not `f64::min`: its NaN handling doubled this chain
                        // through every cell, and no distance is NaN.
                        min2 = least(min2, (cell - pos).norm_squared());
                    }
                    if min2 <= r2 {
                        break;
                    }
                }
                let min_r = min2.sqrt();
                if min2 <= r2 {
                    let key = (-min_r, v, w);
                    if fallback.is_none_or(|f| (key.0, key.1) < (f.0, f.1)) {
                        fallback = Some(key);
                    }
                    continue;
                }
                // The bearing is judged where the arc has run as far as the target is away
                // (or at the horizon): a full-horizon arc past a near target would make
                // every arc but a circle around it look wrong.
                let t_h = c.horizon_s.min(d_target / v);
                let (pos_h, th_h) = arc_from(s.pos, s.heading, dir0, v, w, t_h);
                let to_target = obs.target - pos_h;
                let clearance = if min_r.is_finite() {
                    c.clearance_weight * c.radius_m / min_r
                } else {
                    0.0
                };
                let cost_of = |bearing: f64| {
                    c.heading_weight * bearing
                        + c.speed_weight * (p.v_max - v) / p.v_max
                        + clearance
                };
                let cost = if to_target.norm() < 1e-6 {
                    cost_of(0.0)
                } else {
                    // Only an arc that could beat the best so far needs libm's bearing: the
                    // series' is within ATAN_ERROR of it, so a cost that far above the best
                    // (a few ulps of room for the wrap and the sums) cannot win.
                    let turn = atan2_near(to_target.y, to_target.x) - th_h;
                    let near = cost_of(wrap_angle(turn).abs());
                    let margin = c.heading_weight.abs() * (ATAN_ERROR + 1e-12 * (1.0 + turn.abs()))
                        + 1e-12 * (1.0 + near.abs());
                    if cut && best.is_some_and(|b| near - margin >= b.0) {
                        continue;
                    }
                    cost_of(wrap_angle(to_target.y.atan2(to_target.x) - th_h).abs())
                };
                if best.is_none_or(|b| cost < b.0) {
                    best = Some((cost, v, w));
                }
            }
        }
        match (best, fallback) {
            (Some((_, v, w)), _) => (v, w),
            (None, Some((_, _, w))) => (v_lo, w),
            (None, None) => (s.speed, 0.0),
        }
    }
}

/// The pose after `t` seconds on the arc of speed `v` and turn rate `w` (exact integration).
#[cfg(test)]
fn arc(p0: Point, th0: f64, v: f64, w: f64, t: f64) -> (Point, f64) {
    arc_from(p0, th0, (th0.cos(), th0.sin()), v, w, t)
}

/// [`arc`], given `(cos th0, sin th0)`.
fn arc_from(p0: Point, th0: f64, (cos0, sin0): (f64, f64), v: f64, w: f64, t: f64) -> (Point, f64) {
    let th = th0 + w * t;
    if w.abs() < 1e-9 {
        (Point::new(p0.x + v * t * cos0, p0.y + v * t * sin0), th)
    } else {
        let r = v / w;
        (
            Point::new(p0.x + r * (th.sin() - sin0), p0.y - r * (th.cos() - cos0)),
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

    /// Arcs passed over by the series' bearing change no decision: scenes at random, with
    /// targets near and far and walls in view, choose bit for bit as with libm's bearing
    /// for every arc.
    #[test]
    fn arcs_passed_over_by_their_bearing_change_no_decision() {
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
        for _ in 0..400 {
            let state = State {
                pos: Point::new(
                    rng.random_range(100.0..400.0),
                    rng.random_range(100.0..400.0),
                ),
                heading: rng.random_range(-4.0..4.0),
                speed: rng.random_range(params.v_min..params.v_max),
                turn_rate: 0.0,
                accel: 0.0,
            };
            let target = state.pos
                + fuzzypilot_sim::math::Vec2::new(
                    rng.random_range(-300.0..300.0),
                    rng.random_range(-300.0..300.0),
                ) * if rng.random_bool(0.2) { 0.01 } else { 1.0 };
            // A wall of cells in view across a random line.
            let (a, b) = (rng.random_range(-40.0..40.0), rng.random_range(5.0..40.0));
            let visible: Vec<Point> = (0..rng.random_range(0..60))
                .map(|k| state.pos + fuzzypilot_sim::math::Vec2::new(a + k as f64 * 0.7, b))
                .collect();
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
            let mut planner = DwaPlanner::new(DwaConfig::default()).unwrap();
            let want = planner.choose_with(&obs, false);
            let got = planner.choose_with(&obs, true);
            assert_eq!(
                (got.0.to_bits(), got.1.to_bits()),
                (want.0.to_bits(), want.1.to_bits()),
                "state {state:?}, target {target:?}"
            );
        }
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
