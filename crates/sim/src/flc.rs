//! The paper's fuzzy controller wired to the sensor (paper section 4.1).
//!
//! The adapter lives here, not in the fuzzy crate, because it is the one place that knows both
//! what a UAV senses and what the FIS's inputs mean; the fuzzy crate stays free of UAVs.

use std::sync::Arc;

use fuzzypilot_fuzzy::{Engine, Fis, Workspace};

use crate::dynamics::Command;
use crate::error::SimError;
use crate::math::{Point, wrap_angle};
use crate::planner::{Observation, Planner, SensorNeeds};
use crate::route::{MemoryRoute, RouteConfig};

/// The paper's controller as FLL text (`crates/sim/data/paper_flc.fll`).
pub const PAPER_FLL: &str = include_str!("../data/paper_flc.fll");

/// The paper's controller description.
///
/// ```
/// let fis = fuzzypilot_sim::paper_fis();
/// assert_eq!(fis.inputs.len(), 4);
/// assert_eq!(fis.rule_blocks[0].rules.len(), 40);
/// ```
pub fn paper_fis() -> Fis {
    fuzzypilot_fuzzy::fll::parse_str(PAPER_FLL, "paper_flc.fll")
        .expect("the shipped controller parses")
}

/// The paper's controller, compiled.
pub fn paper_engine() -> Engine {
    Engine::new(paper_fis()).expect("the shipped controller compiles")
}

/// Flies with a 4-input, 2-output FIS laid out as the paper's: inputs obstacle distance (m),
/// obstacle angle (deg), target distance (m), target angle error (deg); outputs speed as a
/// fraction of `v_max` and heading change (deg).
pub struct FlcPlanner {
    engine: Arc<Engine>,
    ws: Workspace,
    very_far: f64,
    out: [f64; 2],
    route: Option<MemoryRoute>,
}

impl FlcPlanner {
    /// A planner around `engine`, which must have the paper's 4 inputs and 2 outputs.
    pub fn new(engine: Arc<Engine>) -> Result<Self, SimError> {
        if engine.n_inputs() != 4 || engine.n_outputs() != 2 {
            return Err(SimError::Params(format!(
                "flc: the controller needs 4 inputs (obstacle distance, obstacle angle, target distance, target angle) and 2 outputs (speed fraction, heading change), got {} and {}",
                engine.n_inputs(),
                engine.n_outputs()
            )));
        }
        // "Very far" is the top of the obstacle-distance range, beyond the sensing range.
        let very_far = engine.fis().inputs[0].max;
        let ws = engine.workspace();
        Ok(FlcPlanner {
            engine,
            ws,
            very_far,
            out: [0.0; 2],
            route: None,
        })
    }

    /// With the route extension (`crates/sim/src/route.rs`) when `cfg.enabled`; the paper's
    /// controller otherwise.
    ///
    /// ```
    /// use fuzzypilot_sim::{c_pocket, fly, FlcPlanner, FlightConfig, Outcome, RouteConfig, World};
    /// let s = c_pocket(300.0, 200.0); // the paper's FLC patrols this pocket until it is stuck
    /// let route = RouteConfig { enabled: true, ..RouteConfig::default() };
    /// let mut flc = FlcPlanner::paper().with_route(route).unwrap();
    /// let r = fly(&s, &World::build(&s), &mut flc, &FlightConfig::default()).unwrap();
    /// assert_eq!(r.outcome, Outcome::Reached);
    /// ```
    pub fn with_route(mut self, cfg: RouteConfig) -> Result<Self, SimError> {
        self.route = if cfg.enabled {
            Some(MemoryRoute::new(cfg)?)
        } else {
            None
        };
        Ok(self)
    }

    /// The route state, when the extension is on.
    pub fn route(&self) -> Option<&MemoryRoute> {
        self.route.as_ref()
    }

    /// The paper's controller.
    pub fn paper() -> Self {
        FlcPlanner::new(Arc::new(paper_engine())).expect("paper controller has the right shape")
    }

    /// The FIS inputs for an observation (the paper's: steering for the target itself).
    pub fn inputs(&self, obs: &Observation<'_>) -> [f64; 4] {
        let d = (obs.target - obs.state.pos).norm();
        self.inputs_toward(obs, obs.target, d)
    }

    /// The FIS inputs when steering for `goal` with `distance` left to go.
    fn inputs_toward(&self, obs: &Observation<'_>, goal: Point, distance: f64) -> [f64; 4] {
        let s = obs.state;
        let (od, oa) = match obs.nearest {
            Some(n) => (n.distance, n.bearing.to_degrees()),
            None => (self.very_far, 0.0),
        };
        let v = goal - s.pos;
        let ta = wrap_angle(v.y.atan2(v.x) - s.heading).to_degrees();
        [od, oa, distance, ta]
    }
}

impl Planner for FlcPlanner {
    fn name(&self) -> &str {
        "flc"
    }

    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: true,
            visible: false,
        }
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let x = match self.route.as_mut() {
            Some(r) => {
                let (goal, distance) = r.subgoal(obs);
                self.inputs_toward(obs, goal, distance)
            }
            None => self.inputs(obs),
        };
        self.engine.process(&x, &mut self.ws, &mut self.out);
        let p = obs.params;
        let speed = (self.out[0] * p.v_max).clamp(p.v_min, p.v_max);
        Command {
            speed,
            heading: obs.state.heading + self.out[1].to_radians(),
        }
    }
}
