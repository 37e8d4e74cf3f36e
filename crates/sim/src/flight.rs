//! One flight: a planner flies a scenario until the last target, a collision, the time limit or
//! a lack of progress; the trajectory and the metrics of the paper's Table 3 are recorded.

use serde::{Deserialize, Serialize};

use crate::dynamics::{Command, State};
use crate::error::SimError;
use crate::failure::FailureMode;
use crate::grid::World;
use crate::moving::Track;
use crate::params::require_positive;
use crate::planner::Planner;
use crate::scenario::Scenario;
use crate::sensor::MemoryMap;
use crate::stepper::Flight;
use crate::uncertainty::Uncertainty;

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
    pub(crate) fn push(&mut self, t: f64, s: &State, omega: f64, c: Command) {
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
    fly_uncertain(scenario, world, planner, cfg, &Uncertainty::default(), 0)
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
    let needs = planner.needs();
    let judged = planner.judged_for_collisions();
    let mut f = Flight::start(scenario, world, needs, judged, cfg, u, seed)?;
    f.visible_within(planner.visible_within());
    while let Some(obs) = f.observe() {
        let cmd = planner.command(&obs);
        f.act(cmd);
    }
    Ok(f.finish(planner.name()))
}
