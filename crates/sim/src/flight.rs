//! One flight: a planner flies a scenario until the last target, a collision, the time limit or
//! a lack of progress; the trajectory and the metrics of the paper's Table 3 are recorded.

use serde::{Deserialize, Serialize};

use crate::dynamics::{Command, State, limit_command, step};
use crate::error::SimError;
use crate::failure::{FailureMode, PoseTail, classify_poses};
use crate::grid::World;
use crate::logodds::MemoryConfig;
use crate::math::Point;
use crate::moving::{Threats, Track};
use crate::params::require_positive;
use crate::planner::{Observation, Planner};
use crate::scenario::Scenario;
use crate::sensor::MemoryMap;
use crate::stages::{Metrics, Mission, Sensing};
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
    /// Why a failed flight failed (`classify_failure`'s rules, judged on the flight's last
    /// poses); absent for reached flights and for planners not judged for collisions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure_mode: Option<FailureMode>,
    /// The trajectory (empty when not recorded).
    pub trajectory: Trajectory,
    /// Each moving obstacle's reference point per recorded row (aligned with
    /// `trajectory.t`; absent in a static world).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub moving: Vec<Track>,
    /// Closest approach of the vehicle to a moving obstacle's true shape (m; absent in a
    /// static world).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_moving_clearance_m: Option<f64>,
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
            failure_mode: None,
            trajectory: Trajectory::default(),
            moving: Vec::new(),
            min_moving_clearance_m: None,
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
    fly_inner(
        scenario,
        world,
        planner,
        cfg,
        None,
        &MemoryConfig::default(),
    )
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
        return fly_inner(scenario, world, planner, cfg, None, &u.memory);
    }
    let mut noise = NoiseState::new(*u, seed, scenario.uav.dt);
    fly_inner(scenario, world, planner, cfg, Some(&mut noise), &u.memory)
}

/// The moving obstacles' part of a flight: their state, tracks and closest approach.
struct Moving {
    threats: Threats,
    tracks: Vec<Track>,
    min_clear: f64,
}

impl Moving {
    fn new(s: &Scenario, start: Point) -> Moving {
        let threats = Threats::new(s);
        Moving {
            min_clear: threats.clearance(start),
            threats,
            tracks: Vec::new(),
        }
    }

    /// Steps the obstacles with the vehicle's step `p0 -> p1` (a pursuer steers at `p0`) and
    /// says whether they touched it (swept over the step).
    fn step(&mut self, dt: f64, p0: Point, p1: Point, judged: bool) -> bool {
        if self.threats.is_empty() {
            return false;
        }
        self.threats.step(dt, p0);
        self.min_clear = self.min_clear.min(self.threats.clearance(p1));
        if judged && self.threats.swept_hit(p0, p1).is_some() {
            self.min_clear = 0.0;
            return true;
        }
        false
    }

    fn record(&mut self) {
        if !self.threats.is_empty() {
            self.threats.record(&mut self.tracks);
        }
    }
}

fn fly_inner(
    scenario: &Scenario,
    world: &World,
    planner: &mut dyn Planner,
    cfg: &FlightConfig,
    mut noise: Option<&mut NoiseState>,
    memory: &MemoryConfig,
) -> Result<(FlightResult, MemoryMap), SimError> {
    cfg.validate()?;
    let p = scenario.uav;
    p.validate()?;
    let judged = planner.judged_for_collisions();
    let mut sensing = Sensing::new(scenario, world, planner.needs(), noise.as_deref(), memory);
    let mut mission = Mission::new(scenario, cfg);
    let mut state = State {
        pos: Point::new(scenario.start.x, scenario.start.y),
        heading: scenario.start.heading_deg.to_radians(),
        speed: scenario.start.speed_mps.clamp(p.v_min, p.v_max),
        turn_rate: 0.0,
        accel: 0.0,
    };
    let mut moving = Moving::new(scenario, state.pos);
    let mut hit_moving = false;
    let mut metrics = Metrics::default();
    let mut traj = Trajectory::default();
    let mut tail = PoseTail::new(cfg, p.dt);
    let mut t = 0.0f64;
    let outcome = loop {
        // Judge: the target to steer for, or the end of the flight.
        let target = match mission.judge(t, state.pos) {
            Ok(target) => target,
            Err(outcome) => break outcome,
        };
        // Sense: from the true pose, into the believed frame.
        let believed = match noise.as_deref_mut() {
            Some(n) => n.believed(state.pos, p.dt),
            None => state.pos,
        };
        let nearest = sensing.sense(
            world,
            &state,
            believed,
            metrics.steps,
            noise.as_deref_mut(),
            &moving.threats,
        );
        // Decide: the planner sees what the vehicle knows, never the true map.
        let seen_state = State {
            pos: believed,
            ..state
        };
        let obs = Observation {
            t,
            state: &seen_state,
            target,
            target_index: mission.idx,
            params: &p,
            nearest,
            visible: &sensing.visible,
            sensed: sensing.updated,
            memory: &sensing.memory,
            bounds: world.spec,
        };
        let cmd = limit_command(&p, &state, planner.command(&obs));
        // Act: one step of the vehicle; wind drifts the ground track (the limits held for
        // the motion through the air).
        let mut next = step(&p, &state, cmd);
        if let Some(n) = noise.as_deref_mut() {
            next.pos += n.wind(p.dt) * p.dt;
        }
        // Record, then judge the new pose for a collision.
        if cfg.record {
            traj.push(t, &state, next.turn_rate, cmd);
            moving.record();
        }
        hit_moving = moving.step(p.dt, state.pos, next.pos, judged);
        tail.push(state.pos.x, state.pos.y, state.heading.to_degrees());
        let ds = (next.pos - state.pos).norm();
        sensing.moved(ds);
        metrics.add(ds, next.turn_rate);
        t = metrics.steps as f64 * p.dt;
        state = next;
        if hit_moving {
            break Outcome::Collision;
        }
        if judged && world.blocked(state.pos) {
            sensing.min_clear = 0.0;
            break Outcome::Collision;
        }
    };
    if cfg.record {
        let hold = Command {
            speed: state.speed,
            heading: state.heading,
        };
        traj.push(t, &state, 0.0, hold);
        moving.record();
    }
    tail.push(state.pos.x, state.pos.y, state.heading.to_degrees());
    let failure_mode = match hit_moving {
        true => Some(FailureMode::Moving),
        false => judged
            .then(|| classify_poses(scenario, world, outcome, &tail, cfg))
            .flatten(),
    };
    let result = FlightResult {
        planner: planner.name().to_string(),
        outcome,
        targets_reached: mission.idx,
        steps: metrics.steps,
        time_s: t,
        distance_m: metrics.distance,
        control_effort: metrics.effort(),
        optimal_length_m: None,
        optimality: None,
        min_clearance_m: sensing.min_clear,
        failure_mode,
        trajectory: traj,
        min_moving_clearance_m: (!moving.threats.is_empty()).then_some(moving.min_clear),
        moving: moving.tracks,
    };
    Ok((result, sensing.memory))
}
