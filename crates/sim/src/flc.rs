//! The paper's fuzzy controller wired to the sensor (paper section 4.1).
//!
//! The adapter lives here, not in the fuzzy crate, because it is the one place that knows both
//! what a UAV senses and what the FIS's inputs mean; the fuzzy crate stays free of UAVs.

use std::sync::Arc;

use fuzzypilot_fuzzy::{Engine, Fis, Workspace};

use crate::dynamics::Command;
use crate::error::SimError;
use crate::planner::{Observation, Planner, SensorNeeds};
use crate::route::{MemoryRoute, RouteConfig};
use crate::sensor::nearest_of;
use crate::vocabulary::Inputs;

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

/// Flies with a FIS whose inputs are named from the adapter's vocabulary ([`crate::Input`]: the
/// paper's obstacle distance and angle, target distance and angle, and more) and whose two
/// outputs are `speed` (a fraction of `v_max`) and `heading_change` (deg).
pub struct FlcPlanner {
    engine: Arc<Engine>,
    ws: Workspace,
    inputs: Inputs,
    x: Vec<f64>,
    out: Vec<f64>,
    /// Positions of `speed` and `heading_change` among the outputs.
    speed_out: usize,
    heading_out: usize,
    route: Option<MemoryRoute>,
    /// The least speed it commands (m/s; `[flc] speed_floor_mps`): none in the paper.
    speed_floor: f64,
    /// Reads the nearest cell in view now instead of its memory map (`[flc] obstacles =
    /// "view"`).
    view_only: bool,
}

impl FlcPlanner {
    /// A planner around `engine`. Its inputs must be named from the vocabulary (the error
    /// names the one that is not and lists the vocabulary); its outputs `speed` and
    /// `heading_change`.
    pub fn new(engine: Arc<Engine>) -> Result<Self, SimError> {
        let fis = engine.fis();
        // "Very far" is the top of a distance input's range, beyond the sensing range.
        let inputs = Inputs::new(fis.inputs.iter().map(|v| (v.name.as_str(), v.max)))?;
        let output = |name: &str| {
            fis.outputs.iter().position(|o| o.name == name).ok_or_else(|| {
                let have: Vec<&str> = fis.outputs.iter().map(|o| o.name.as_str()).collect();
                SimError::Params(format!(
                    "flc: the controller needs the outputs `speed` (a fraction of v_max) and `heading_change` (deg); it has {}",
                    have.join(", ")
                ))
            })
        };
        let (speed_out, heading_out) = (output("speed")?, output("heading_change")?);
        let ws = engine.workspace();
        Ok(FlcPlanner {
            x: vec![0.0; engine.n_inputs()],
            out: vec![0.0; engine.n_outputs()],
            engine,
            ws,
            inputs,
            speed_out,
            heading_out,
            route: None,
            speed_floor: 0.0,
            view_only: false,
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

    /// Never commands less than `floor` m/s (still within `[v_min, v_max]`): a vehicle in a
    /// wind as fast as its "very slow" otherwise makes no headway. None: the paper's speeds.
    pub fn with_speed_floor(mut self, floor: Option<f64>) -> Self {
        self.speed_floor = floor.unwrap_or(0.0);
        self
    }

    /// With `on`, the obstacle inputs read the nearest boundary cell in view this step: no
    /// memory and no redefinition, the rules alone (issue 26's "rules or memory?"). Only the
    /// inputs that read the nearest cell work without a memory: a controller that reads the
    /// memory's scan (`free_ahead`, the gaps, the halves), or the route extension, is an error.
    pub fn with_view_only(mut self, on: bool) -> Result<Self, SimError> {
        if on {
            let scanning = self.inputs.scanning();
            if !scanning.is_empty() {
                return Err(SimError::Params(format!(
                    "flc: obstacles = \"view\" reads only the nearest cell in view; the controller's inputs {} read the memory map",
                    scanning.join(", ")
                )));
            }
            if self.route.is_some() {
                return Err(SimError::Params(
                    "flc: obstacles = \"view\" keeps no memory for the route extension to plan on"
                        .into(),
                ));
            }
        }
        self.view_only = on;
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

    /// The controller's inputs for an observation, in its variables' order, steering for the
    /// target itself.
    pub fn inputs(&mut self, obs: &Observation<'_>) -> Vec<f64> {
        let d = (obs.target - obs.state.pos).norm();
        self.inputs.fill(obs, obs.target, d, &mut self.x);
        self.x.clone()
    }

    /// The input values of the last command, in the controller's variables' order.
    pub fn last_inputs(&self) -> &[f64] {
        &self.x
    }

    /// The names of the inputs the controller reads, in order.
    pub fn input_names(&self) -> Vec<&'static str> {
        self.inputs.names()
    }
}

impl Planner for FlcPlanner {
    fn name(&self) -> &str {
        "flc"
    }

    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: !self.view_only,
            visible: self.view_only,
        }
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let view;
        let obs = if self.view_only {
            view = Observation {
                nearest: nearest_of(obs.visible, obs.state.pos, obs.state.heading),
                ..*obs
            };
            &view
        } else {
            obs
        };
        let (goal, distance) = match self.route.as_mut() {
            Some(r) => r.subgoal(obs),
            None => (obs.target, (obs.target - obs.state.pos).norm()),
        };
        self.inputs.fill(obs, goal, distance, &mut self.x);
        self.engine.process(&self.x, &mut self.ws, &mut self.out);
        let p = obs.params;
        let mut speed = self.out[self.speed_out] * p.v_max;
        if self.speed_floor > 0.0 {
            speed = speed.max(self.speed_floor);
        }
        let speed = speed.clamp(p.v_min, p.v_max);
        Command {
            speed,
            heading: obs.state.heading + self.out[self.heading_out].to_radians(),
        }
    }
}
