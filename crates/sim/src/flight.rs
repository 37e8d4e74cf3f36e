//! One flight: a planner flies a scenario until the last target, a collision, the time limit or
//! a lack of progress; the trajectory and the metrics of the paper's Table 3 are recorded.

use serde::{Deserialize, Serialize};

use crate::dynamics::{Command, State, limit_command, step};
use crate::error::SimError;
use crate::grid::World;
use crate::math::Point;
use crate::params::require_positive;
use crate::planner::{Observation, Planner};
use crate::scenario::{Scenario, Target};
use crate::sensor::{MemoryMap, SensePass, sense};
use crate::uncertainty::{NoiseState, Uncertainty};

/// How a flight ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// The last target was reached.
    Reached,
    /// The vehicle entered an occupied cell or left the map.
    Collision,
    /// The time limit passed.
    Timeout,
    /// No progress towards the current target for `stuck_window_s`.
    Stuck,
}

impl Outcome {
    /// The CSV / JSON spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Reached => "reached",
            Outcome::Collision => "collision",
            Outcome::Timeout => "timeout",
            Outcome::Stuck => "stuck",
        }
    }
}

/// Termination rules of a flight (documented in docs/simulation.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlightConfig {
    /// A target is reached within this distance (m).
    pub target_radius_m: f64,
    /// Time limit (s); when absent, `60 + 4 * straight route length / v_max`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_limit_s: Option<f64>,
    /// A flight is `stuck` when its distance to the current target has not fallen below its
    /// best by `progress_m` for this long (s).
    pub stuck_window_s: f64,
    /// Progress that counts (m).
    pub progress_m: f64,
    /// Keep the trajectory (off in Monte Carlo studies).
    pub record: bool,
}

impl Default for FlightConfig {
    fn default() -> Self {
        FlightConfig {
            target_radius_m: 10.0,
            time_limit_s: None,
            stuck_window_s: 300.0,
            progress_m: 1.0,
            record: true,
        }
    }
}

impl FlightConfig {
    /// Checks the values.
    pub fn validate(&self) -> Result<(), SimError> {
        require_positive(
            "flight",
            &[
                ("target_radius_m", self.target_radius_m),
                ("stuck_window_s", self.stuck_window_s),
                ("progress_m", self.progress_m),
            ],
        )?;
        match self.time_limit_s {
            Some(t) => require_positive("flight", &[("time_limit_s", t)]),
            None => Ok(()),
        }
    }

    /// The time limit for a scenario.
    pub fn time_limit(&self, s: &Scenario) -> f64 {
        self.time_limit_s
            .unwrap_or(60.0 + 4.0 * s.straight_route_length() / s.uav.v_max)
    }
}

/// The recorded trajectory, as columns. Row k is the state at `t[k]` with the command chosen
/// then and the turn rate applied over the next step.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Time (s).
    pub t: Vec<f64>,
    /// x (m).
    pub x: Vec<f64>,
    /// y (m).
    pub y: Vec<f64>,
    /// Heading (deg).
    pub heading_deg: Vec<f64>,
    /// Speed (m/s).
    pub speed_mps: Vec<f64>,
    /// Turn rate ω (rad/s).
    pub turn_rate_rad_s: Vec<f64>,
    /// Heading command after the vehicle's limits (deg).
    pub heading_cmd_deg: Vec<f64>,
    /// Speed command after the vehicle's limits (m/s).
    pub speed_cmd_mps: Vec<f64>,
}

impl Trajectory {
    fn push(&mut self, t: f64, s: &State, omega: f64, c: Command) {
        self.t.push(t);
        self.x.push(s.pos.x);
        self.y.push(s.pos.y);
        self.heading_deg.push(s.heading.to_degrees());
        self.speed_mps.push(s.speed);
        self.turn_rate_rad_s.push(omega);
        self.heading_cmd_deg.push(c.heading.to_degrees());
        self.speed_cmd_mps.push(c.speed);
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Result of one flight (SPEC section 6, result JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightResult {
    /// Planner name.
    pub planner: String,
    /// How the flight ended.
    pub outcome: Outcome,
    /// Targets reached (of the list active at the end).
    pub targets_reached: usize,
    /// Steps flown.
    pub steps: u64,
    /// Flight time (s).
    pub time_s: f64,
    /// Distance flown D (m).
    pub distance_m: f64,
    /// Control effort C: mean of ω² over the steps ((rad/s)²).
    pub control_effort: f64,
    /// Optimal route length D_o (m), when computed.
    pub optimal_length_m: Option<f64>,
    /// J = D / D_o, when D_o is known and the flight reached its targets.
    pub optimality: Option<f64>,
    /// Smallest distance from the vehicle to a true obstacle cell centre (m), capped at r_s.
    pub min_clearance_m: f64,
    /// The trajectory (empty when not recorded).
    pub trajectory: Trajectory,
}

impl FlightResult {
    /// A flight that never started (no route to fly): `stuck` after 0 steps.
    pub fn not_flown(planner: &str) -> FlightResult {
        FlightResult {
            planner: planner.into(),
            outcome: Outcome::Stuck,
            targets_reached: 0,
            steps: 0,
            time_s: 0.0,
            distance_m: 0.0,
            control_effort: 0.0,
            optimal_length_m: None,
            optimality: None,
            min_clearance_m: 0.0,
            trajectory: Trajectory::default(),
        }
    }
}

/// Flies `planner` through `scenario` over the rasterized `world`.
pub fn fly(
    scenario: &Scenario,
    world: &World,
    planner: &mut dyn Planner,
    cfg: &FlightConfig,
) -> Result<FlightResult, SimError> {
    fly_with_memory(scenario, world, planner, cfg).map(|(r, _)| r)
}

/// Like [`fly`], and also returns the vehicle's memory map at the end (what it sensed and
/// redefined), for inspection and plots.
pub fn fly_with_memory(
    scenario: &Scenario,
    world: &World,
    planner: &mut dyn Planner,
    cfg: &FlightConfig,
) -> Result<(FlightResult, MemoryMap), SimError> {
    fly_inner(scenario, world, planner, cfg, None)
}

/// Like [`fly_with_memory`] under the uncertainty models of `u` (docs/robustness.md), drawn
/// from `seed` (the environment's seed in a study). With every model off it is
/// [`fly_with_memory`], bit for bit.
///
/// ```
/// use fuzzypilot_sim::{fly_uncertain, FlcPlanner, FlightConfig, Scenario, Uncertainty, Wind, World};
/// let s = Scenario::from_json(r#"{"world": {"width_m": 1000, "height_m": 1000}, "obstacles": [],
///   "start": {"x": 100, "y": 500}, "targets": [{"x": 900, "y": 500}]}"#).unwrap();
/// let wind = Uncertainty { wind: Some(Wind { mean_mps: 1.0, direction_deg: 90.0, ..Default::default() }), ..Default::default() };
/// let (r, _) = fly_uncertain(&s, &World::build(&s), &mut FlcPlanner::paper(), &FlightConfig::default(), &wind, 7).unwrap();
/// assert_eq!(r.outcome.as_str(), "reached"); // it crabs into a 1 m/s cross wind
/// ```
pub fn fly_uncertain(
    scenario: &Scenario,
    world: &World,
    planner: &mut dyn Planner,
    cfg: &FlightConfig,
    u: &Uncertainty,
    seed: u64,
) -> Result<(FlightResult, MemoryMap), SimError> {
    u.validate()?;
    if !u.any() {
        return fly_inner(scenario, world, planner, cfg, None);
    }
    let mut noise = NoiseState::new(*u, seed, scenario.uav.dt);
    fly_inner(scenario, world, planner, cfg, Some(&mut noise))
}

fn fly_inner(
    scenario: &Scenario,
    world: &World,
    planner: &mut dyn Planner,
    cfg: &FlightConfig,
    mut noise: Option<&mut NoiseState>,
) -> Result<(FlightResult, MemoryMap), SimError> {
    cfg.validate()?;
    let p = scenario.uav;
    p.validate()?;
    let needs = planner.needs();
    let judged = planner.judged_for_collisions();
    let mut memory = if needs.memory {
        MemoryMap::new(world)
    } else {
        MemoryMap::empty()
    };
    let mut state = State {
        pos: Point::new(scenario.start.x, scenario.start.y),
        heading: scenario.start.heading_deg.to_radians(),
        speed: scenario.start.speed_mps.clamp(p.v_min, p.v_max),
        turn_rate: 0.0,
        accel: 0.0,
    };
    let limit = cfg.time_limit(scenario);
    let mut targets: &[Target] = &scenario.targets;
    let mut retask = scenario.retask.iter().peekable();
    let (mut idx, mut t, mut steps) = (0usize, 0.0f64, 0u64);
    let (mut distance, mut effort_sum) = (0.0, 0.0);
    let mut min_clear = p.r_s;
    let mut traj = Trajectory::default();
    let mut visible: Vec<Point> = Vec::new();
    let mut scratch = Vec::new();
    let pass = SensePass {
        r_s: p.r_s,
        r_f: p.r_f,
        fov_half: p.fov_half_deg.to_radians(),
        learn: needs.memory,
    };
    // Sensing is skipped while no obstacle can be within r_s (plus r_f/2 for redefined cells).
    let margin = if needs.memory { 0.5 * p.r_f } else { 0.0 };
    let (mut budget, mut travelled) = (0.0f64, 0.0f64);
    let mut best = f64::INFINITY;
    let mut last_progress = 0.0;
    // Under sensor or position noise the sensor reports into the believed frame on every
    // update (false detections defeat the skipping of far-from-obstacle passes).
    let noisy_sensing = noise
        .as_deref()
        .is_some_and(|n| n.u.sensor_noise.is_some() || n.u.position_noise.is_some());
    let mut seen: Vec<Point> = Vec::new();
    let outcome = loop {
        while let Some(r) = retask.peek() {
            if r.t_s <= t {
                targets = &r.targets;
                idx = 0;
                best = f64::INFINITY;
                last_progress = t;
                retask.next();
            } else {
                break;
            }
        }
        let target = targets[idx].position(t);
        let d = (target - state.pos).norm();
        if d <= cfg.target_radius_m {
            idx += 1;
            best = f64::INFINITY;
            last_progress = t;
            if idx == targets.len() {
                break Outcome::Reached;
            }
            continue;
        }
        if d < best - cfg.progress_m || best.is_infinite() {
            best = d;
            last_progress = t;
        } else if t - last_progress > cfg.stuck_window_s {
            break Outcome::Stuck;
        }
        if t >= limit {
            break Outcome::Timeout;
        }
        let believed = match noise.as_deref_mut() {
            Some(n) => n.believed(state.pos, p.dt),
            None => state.pos,
        };
        let mut nearest = None;
        if noisy_sensing {
            let n = noise.as_deref_mut().expect("noisy sensing implies noise");
            if steps % n.sense_every == 0 {
                let s = sense(
                    world,
                    None,
                    state.pos,
                    state.heading,
                    SensePass {
                        learn: false,
                        ..pass
                    },
                    Some(&mut seen),
                    &mut scratch,
                );
                if let Some(c) = s.clearance {
                    min_clear = min_clear.min(c);
                }
                let heading = state.heading;
                let cell = world.spec.cell_m;
                let mut reported = std::mem::take(&mut visible);
                n.report(
                    &seen,
                    state.pos,
                    believed,
                    heading,
                    p.r_s,
                    pass.fov_half,
                    cell,
                    &mut reported,
                );
                if needs.memory {
                    for &q in &reported {
                        memory.learn_point(world, q, believed, p.r_s, p.r_f);
                    }
                }
                visible = reported;
                if !needs.visible {
                    visible.clear();
                }
            }
            if needs.memory {
                nearest =
                    memory.nearest_in_view(world, believed, state.heading, p.r_s, pass.fov_half);
            }
        } else if travelled >= budget {
            let vis = if needs.visible {
                Some(&mut visible)
            } else {
                None
            };
            let mem = if needs.memory {
                Some(&mut memory)
            } else {
                None
            };
            let s = sense(
                world,
                mem,
                state.pos,
                state.heading,
                pass,
                vis,
                &mut scratch,
            );
            if let Some(c) = s.clearance {
                min_clear = min_clear.min(c);
            }
            budget = (s.lower_bound - p.r_s - margin).max(0.0);
            travelled = 0.0;
            if needs.memory {
                nearest =
                    memory.nearest_in_view(world, state.pos, state.heading, p.r_s, pass.fov_half);
            }
        } else {
            visible.clear();
        }
        let seen_state = State {
            pos: believed,
            ..state
        };
        let obs = Observation {
            t,
            state: &seen_state,
            target,
            target_index: idx,
            params: &p,
            nearest,
            visible: &visible,
            memory: &memory,
            world,
        };
        let cmd = limit_command(&p, &state, planner.command(&obs));
        let mut next = step(&p, &state, cmd);
        if let Some(n) = noise.as_deref_mut() {
            // Wind drifts the ground track; the limits held for the motion through the air.
            next.pos += n.wind(p.dt) * p.dt;
        }
        if cfg.record {
            traj.push(t, &state, next.turn_rate, cmd);
        }
        let ds = (next.pos - state.pos).norm();
        distance += ds;
        travelled += ds;
        effort_sum += next.turn_rate * next.turn_rate;
        steps += 1;
        t = steps as f64 * p.dt;
        state = next;
        if judged && world.blocked(state.pos) {
            min_clear = 0.0;
            break Outcome::Collision;
        }
    };
    if cfg.record {
        traj.push(
            t,
            &state,
            0.0,
            Command {
                speed: state.speed,
                heading: state.heading,
            },
        );
    }
    let result = FlightResult {
        planner: planner.name().to_string(),
        outcome,
        targets_reached: idx,
        steps,
        time_s: t,
        distance_m: distance,
        control_effort: if steps > 0 {
            effort_sum / steps as f64
        } else {
            0.0
        },
        optimal_length_m: None,
        optimality: None,
        min_clearance_m: min_clear,
        trajectory: traj,
    };
    Ok((result, memory))
}
