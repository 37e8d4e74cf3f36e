//! One flight as a state machine: [`Flight::observe`] judges the mission and senses, giving
//! what a planner sees this step; [`Flight::act`] applies a command for one step and judges
//! collisions; [`Flight::finish`] gives the result. [`crate::fly`] is this loop with a
//! planner; a learning environment drives the same machine one step at a time, so both are
//! judged by the same rules. The flight borrows or owns its scenario and world (`S`, `W`).

use std::borrow::Borrow;

use crate::dynamics::{Command, State, limit_command, step_along};
use crate::error::SimError;
use crate::failure::{FailureMode, PoseTail, classify_poses};
use crate::flight::{FlightConfig, FlightResult, Outcome, Trajectory};
use crate::grid::World;
use crate::logodds::MemoryConfig;
use crate::math::Point;
use crate::moving::{Threats, Track};
use crate::planner::{Observation, SensorNeeds};
use crate::scenario::Scenario;
use crate::sensor::MemoryMap;
use crate::stages::{Metrics, Mission, Sensing};
use crate::uncertainty::NoiseState;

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

/// A flight in progress.
pub struct Flight<S: Borrow<Scenario>, W: Borrow<World>> {
    scenario: S,
    world: W,
    cfg: FlightConfig,
    judged: bool,
    sensing: Sensing,
    mission: Mission,
    state: State,
    /// The state as the planner believes it (its position from the noise models).
    seen: State,
    moving: Moving,
    metrics: Metrics,
    /// Boxed, as is `noise`: a step reads neither's contents unless the flight records or is
    /// noisy, and inline they were 720 of the flight's 1,728 bytes, between the fields a step
    /// reads (a learning batch of a thousand flights misses the cache on each line it reads).
    traj: Box<Trajectory>,
    tail: PoseTail,
    noise: Option<Box<NoiseState>>,
    t: f64,
    hit_moving: bool,
    outcome: Option<Outcome>,
}

impl<S: Borrow<Scenario>, W: Borrow<World>> Flight<S, W> {
    /// A flight of `scenario` over its rasterized `world` for a planner that needs `needs`,
    /// whose collisions end it when `judged`, under the noise models of `noise`.
    pub(crate) fn new(
        scenario: S,
        world: W,
        needs: SensorNeeds,
        judged: bool,
        cfg: &FlightConfig,
        noise: Option<NoiseState>,
        memory: &MemoryConfig,
    ) -> Result<Self, SimError> {
        cfg.validate()?;
        let (s, w) = (scenario.borrow(), world.borrow());
        let p = s.uav;
        p.validate()?;
        let sensing = Sensing::new(s, w, needs, noise.as_ref(), memory);
        let state = State {
            pos: Point::new(s.start.x, s.start.y),
            heading: s.start.heading_deg.to_radians(),
            speed: s.start.speed_mps.clamp(p.v_min, p.v_max),
            turn_rate: 0.0,
            accel: 0.0,
        };
        Ok(Flight {
            mission: Mission::new(s, cfg),
            moving: Moving::new(s, state.pos),
            tail: PoseTail::new(cfg, p.dt),
            scenario,
            world,
            cfg: *cfg,
            judged,
            sensing,
            state,
            seen: state,
            metrics: Metrics::default(),
            traj: Box::default(),
            noise: noise.map(Box::new),
            t: 0.0,
            hit_moving: false,
            outcome: None,
        })
    }

    /// A flight under the uncertainty models of `u` drawn from `seed` (as
    /// [`crate::fly_uncertain`] flies), for a caller that steps it itself.
    ///
    /// ```
    /// use fuzzypilot_sim::{fly, Flight, FlcPlanner, FlightConfig, Planner, Scenario, Uncertainty, World};
    /// let s = Scenario::from_json(r#"{"world": {"width_m": 600, "height_m": 600},
    ///   "start": {"x": 100, "y": 300}, "targets": [{"x": 500, "y": 300}]}"#).unwrap();
    /// let (w, cfg) = (World::build(&s), FlightConfig::default());
    /// let mut flc = FlcPlanner::paper();
    /// let mut f = Flight::start(&s, &w, flc.needs(), true, &cfg, &Uncertainty::default(), 0).unwrap();
    /// while let Some(obs) = f.observe() {
    ///     let cmd = flc.command(&obs);
    ///     f.act(cmd);
    /// }
    /// let (stepped, _) = f.finish("flc");
    /// assert_eq!(stepped, fly(&s, &w, &mut FlcPlanner::paper(), &cfg).unwrap());
    /// ```
    pub fn start(
        scenario: S,
        world: W,
        needs: SensorNeeds,
        judged: bool,
        cfg: &FlightConfig,
        u: &crate::Uncertainty,
        seed: u64,
    ) -> Result<Self, SimError> {
        u.validate()?;
        let dt = scenario.borrow().uav.dt;
        let noise = u.any().then(|| NoiseState::new(*u, seed, dt));
        Flight::new(scenario, world, needs, judged, cfg, noise, &u.memory)
    }

    /// Judges the mission (the target to steer for, or the end of the flight) and senses from
    /// the true pose into the believed frame: what the planner sees this step, never the true
    /// map. None once the flight has ended.
    // Always inlined, as is `act`: the flight loops (`fly_uncertain`, a learning batch's
    // step) call each once a step, and whether the compiler inlined them hung on the size of
    // unrelated set-up code. Out of line, the two cost 1 % more instructions in the default
    // study (the observation copied out through memcpy).
    #[inline(always)]
    pub fn observe(&mut self) -> Option<Observation<'_>> {
        if self.outcome.is_some() {
            return None;
        }
        let (s, world) = (self.scenario.borrow(), self.world.borrow());
        let p = &s.uav;
        let target = match self.mission.judge(self.t, self.state.pos) {
            Ok(target) => target,
            Err(outcome) => {
                self.outcome = Some(outcome);
                return None;
            }
        };
        let believed = match self.noise.as_deref_mut() {
            Some(n) => n.believed(self.state.pos, p.dt),
            None => self.state.pos,
        };
        let nearest = self.sensing.sense(
            world,
            &self.state,
            believed,
            self.metrics.steps,
            self.noise.as_deref_mut(),
            &self.moving.threats,
        );
        self.seen = State {
            pos: believed,
            ..self.state
        };
        Some(Observation {
            t: self.t,
            state: &self.seen,
            target,
            target_index: self.mission.idx,
            params: p,
            nearest,
            visible: &self.sensing.visible,
            sensed: self.sensing.updated,
            memory: &self.sensing.memory,
            bounds: world.spec,
        })
    }

    /// Lists in the observations' visible cells only those nearer than `r` (m; see
    /// [`Planner::visible_within`](crate::Planner::visible_within)).
    pub fn visible_within(&mut self, r: f64) {
        self.sensing.visible_within(r);
    }

    /// One step with `cmd` (bounded by the vehicle's limits): the vehicle and the moving
    /// obstacles move, the step is recorded, and the new pose is judged for a collision.
    #[inline(always)]
    pub fn act(&mut self, cmd: Command) {
        let (s, world) = (self.scenario.borrow(), self.world.borrow());
        let p = s.uav;
        let state = self.state;
        let cmd = limit_command(&p, &state, cmd);
        // Wind drifts the ground track; the limits held for the motion through the air.
        let mut next = step_along(&p, &state, cmd, self.sensing.aim(state.heading).dir);
        if let Some(n) = self.noise.as_deref_mut() {
            next.pos += n.wind(p.dt) * p.dt;
        }
        if self.cfg.record {
            self.traj.push(self.t, &state, next.turn_rate, cmd);
            self.moving.record();
        }
        self.hit_moving = self.moving.step(p.dt, state.pos, next.pos, self.judged);
        self.tail
            .push(state.pos.x, state.pos.y, state.heading.to_degrees());
        let ds = (next.pos - state.pos).norm();
        self.sensing.moved(ds);
        self.metrics.add(ds, next.turn_rate);
        self.t = self.metrics.steps as f64 * p.dt;
        self.state = next;
        if self.hit_moving {
            self.outcome = Some(Outcome::Collision);
        } else if self.judged && !self.sensing.surely_free() && world.blocked(next.pos) {
            self.sensing.min_clear = 0.0;
            self.outcome = Some(Outcome::Collision);
        }
    }

    /// The true state now.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// How the flight ended (None while it goes on).
    pub fn outcome(&self) -> Option<Outcome> {
        self.outcome
    }

    /// Time flown (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Steps flown.
    pub fn steps(&self) -> u64 {
        self.metrics.steps
    }

    /// The result, with `planner` as its name, and the vehicle's memory at the end.
    pub fn finish(self, planner: &str) -> (FlightResult, MemoryMap) {
        let (s, world) = (self.scenario.borrow(), self.world.borrow());
        let outcome = self.outcome.unwrap_or(Outcome::Timeout);
        let (state, mut traj, mut tail, mut moving) =
            (self.state, *self.traj, self.tail, self.moving);
        if self.cfg.record {
            let hold = Command {
                speed: state.speed,
                heading: state.heading,
            };
            traj.push(self.t, &state, 0.0, hold);
            moving.record();
        }
        tail.push(state.pos.x, state.pos.y, state.heading.to_degrees());
        let failure_mode = match self.hit_moving {
            true => Some(FailureMode::Moving),
            false => self
                .judged
                .then(|| classify_poses(s, world, outcome, &tail, &self.cfg))
                .flatten(),
        };
        let result = FlightResult {
            planner: planner.to_string(),
            outcome,
            targets_reached: self.mission.idx,
            steps: self.metrics.steps,
            time_s: self.t,
            distance_m: self.metrics.distance,
            control_effort: self.metrics.effort(),
            optimal_length_m: None,
            optimality: None,
            min_clearance_m: self.sensing.min_clear,
            failure_mode,
            trajectory: traj,
            min_moving_clearance_m: (!moving.threats.is_empty()).then_some(moving.min_clear),
            moving: moving.tracks,
        };
        (result, self.sensing.memory)
    }
}
