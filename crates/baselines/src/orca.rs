//! ORCA (van den Berg, Guy, Lin and Manocha 2011, the RVO2 method) on the study's vehicle and
//! sensor, through the `dodgy_2d` crate's port of RVO2.
//!
//! Every step the cells in view become the velocity obstacles' neighbours: the [`Tracker`]
//! joins them into clusters and estimates each small cluster's velocity from its centroid's
//! motion between sensor updates (no planner reads the truth); a small cluster is one disc
//! with that velocity, a wall's cells (a cluster wider than the tracker's `max_radius_m`) are
//! small static discs, the `max_neighbours` nearest kept. Threats do not cooperate, so the
//! vehicle takes all of the avoidance (the neighbours' responsibility is 0: velocity obstacles,
//! not reciprocal ones). The preferred velocity points at the target at v_max.
//!
//! The vehicle is not holonomic: the chosen velocity becomes a heading command, which the
//! vehicle's turn-rate and heading-change limits then bound, and a speed clamped into
//! `[v_min, v_max]` (it cannot stop, so a velocity shorter than v_min is flown at v_min in
//! its direction, and a null one keeps the heading).

use std::borrow::Cow;

use dodgy_2d::{Agent, AvoidanceOptions, Vec2 as V};
use fuzzypilot_sim::math::Point;
use fuzzypilot_sim::{Command, Observation, Planner, SensorNeeds, SimError, require_positive};
use serde::{Deserialize, Serialize};

use crate::tracker::{Tracker, TrackerConfig, View};
use fuzzypilot_sim::require_count;

/// ORCA settings (`[orca]`). `radius_m` and `time_horizon_s` were chosen on the tuning seed
/// (1000, 50 environments per density, `examples/moving.toml`) from a grid of horizons 3-5 s
/// and radii 20-30 m, by failures: 30 m and 3 s; docs/moving.md has the grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrcaConfig {
    /// The vehicle's radius plus the safety distance (m).
    pub radius_m: f64,
    /// How far ahead collisions count (s).
    pub time_horizon_s: f64,
    /// Neighbours considered, nearest first.
    pub max_neighbours: usize,
    /// The tracker's link distance between cells of one cluster (m).
    pub link_m: f64,
    /// Clusters wider than this are walls, given no velocity (m).
    pub max_track_radius_m: f64,
    /// Weight of a new displacement in a track's velocity.
    pub smoothing: f64,
}

impl Default for OrcaConfig {
    fn default() -> Self {
        OrcaConfig {
            radius_m: 30.0,
            time_horizon_s: 3.0,
            max_neighbours: 48,
            link_m: 2.5,
            max_track_radius_m: 30.0,
            smoothing: 0.3,
        }
    }
}

impl OrcaConfig {
    /// Checks the settings; messages name the key.
    pub fn validate(&self) -> Result<(), SimError> {
        require_positive(
            "orca",
            &[
                ("radius_m", self.radius_m),
                ("time_horizon_s", self.time_horizon_s),
                ("link_m", self.link_m),
                ("max_track_radius_m", self.max_track_radius_m),
                ("smoothing", self.smoothing),
            ],
        )?;
        require_count("orca", "max_neighbours", self.max_neighbours, 1, 10_000)?;
        if self.smoothing > 1.0 {
            return Err(SimError::Params(format!(
                "orca: smoothing must be at most 1, got {}",
                self.smoothing
            )));
        }
        Ok(())
    }
}

/// The ORCA planner.
#[derive(Debug, Clone)]
pub struct OrcaPlanner {
    cfg: OrcaConfig,
    tracker: Tracker,
    neighbours: Vec<(f64, Agent)>,
}

fn v(x: f64, y: f64) -> V {
    V::new(x as f32, y as f32)
}

impl OrcaPlanner {
    /// A planner with settings `cfg` (checked).
    pub fn new(cfg: OrcaConfig) -> Result<OrcaPlanner, SimError> {
        cfg.validate()?;
        let tracker = Tracker::new(TrackerConfig {
            link_m: cfg.link_m,
            max_radius_m: cfg.max_track_radius_m,
            smoothing: cfg.smoothing,
            ..TrackerConfig::default()
        });
        Ok(OrcaPlanner {
            cfg,
            tracker,
            neighbours: Vec::new(),
        })
    }

    /// The tracker (its clusters and velocity estimates), for inspection.
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    /// The neighbours around `pos`, relative to it, nearest `max_neighbours` first.
    fn gather(&mut self, pos: Point, cell_m: f64) {
        self.neighbours.clear();
        let cell_r = 0.5 * cell_m * std::f64::consts::SQRT_2;
        for c in self.tracker.clusters() {
            let vel = self.tracker.reported_velocity(c);
            let agent = |p: Point, r: f64, vx: f64, vy: f64| Agent {
                position: v(p.x - pos.x, p.y - pos.y),
                velocity: v(vx, vy),
                radius: r as f32,
                avoidance_responsibility: 0.0,
            };
            if c.radius <= self.cfg.max_track_radius_m {
                let r = c.radius + cell_r;
                let d = (c.centre - pos).norm() - r;
                self.neighbours.push((d, agent(c.centre, r, vel.x, vel.y)));
            } else {
                for &p in &c.points {
                    let d = (p - pos).norm() - cell_r;
                    self.neighbours.push((d, agent(p, cell_r, 0.0, 0.0)));
                }
            }
        }
        let k = self.cfg.max_neighbours.min(self.neighbours.len());
        if k < self.neighbours.len() {
            self.neighbours
                .select_nth_unstable_by(k, |a, b| a.0.total_cmp(&b.0));
            self.neighbours.truncate(k);
        }
        self.neighbours.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
}

impl Planner for OrcaPlanner {
    fn name(&self) -> &str {
        "orca"
    }

    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: false,
            visible: true,
        }
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let (s, p) = (obs.state, obs.params);
        if obs.sensed {
            let view = View {
                pos: s.pos,
                heading: s.heading,
                r_s: p.r_s,
                fov_half: p.fov_half_deg.to_radians(),
            };
            self.tracker.update(obs.t, obs.visible, view);
        }
        self.gather(s.pos, obs.bounds.cell_m);
        let me = Agent {
            position: V::ZERO,
            velocity: v(s.speed * s.heading.cos(), s.speed * s.heading.sin()),
            radius: self.cfg.radius_m as f32,
            avoidance_responsibility: 1.0,
        };
        let to = obs.target - s.pos;
        let d = to.norm().max(1e-9);
        let preferred = v(to.x / d * p.v_max, to.y / d * p.v_max);
        let others: Vec<Cow<'_, Agent>> = self
            .neighbours
            .iter()
            .map(|(_, a)| Cow::Borrowed(a))
            .collect();
        let opts = AvoidanceOptions {
            obstacle_margin: 0.0,
            time_horizon: self.cfg.time_horizon_s as f32,
            obstacle_time_horizon: self.cfg.time_horizon_s as f32,
        };
        let out = me.compute_avoiding_velocity(
            &others,
            &[],
            preferred,
            p.v_max as f32,
            p.dt as f32,
            &opts,
        );
        let (vx, vy) = (f64::from(out.x), f64::from(out.y));
        let speed = vx.hypot(vy);
        // A null (or NaN) velocity keeps the heading.
        if speed.is_nan() || speed <= 1e-6 {
            return Command {
                speed: p.v_min,
                heading: s.heading,
            };
        }
        Command {
            speed: speed.clamp(p.v_min, p.v_max),
            heading: vy.atan2(vx),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_name_the_key() {
        let e = |c: OrcaConfig| c.validate().unwrap_err().to_string();
        assert!(
            e(OrcaConfig {
                time_horizon_s: 0.0,
                ..Default::default()
            })
            .contains("orca: time_horizon_s")
        );
        assert!(
            e(OrcaConfig {
                smoothing: 2.0,
                ..Default::default()
            })
            .contains("smoothing must be at most 1")
        );
    }
}
