//! # fuzzypilot-sim
//!
//! The world and the vehicle of the paper "Fuzzy Logic Unmanned Air Vehicle Motion Planning":
//! discretized UAV dynamics with the paper's limits, polygon obstacles rasterized into a 1 m
//! occupancy grid, a ±90° range sensor, the vehicle's memory map with obstacle redefinition,
//! the random environment generator of the Monte Carlo study, and one flight with its metrics.
//! Planners plug in through [`Planner`]; the paper's fuzzy controller is [`FlcPlanner`]. Beyond
//! the paper, [`FlcPlanner::with_route`] lets it steer for a route planned on its own memory map
//! ([`RouteConfig`], off by default), which escapes C pockets of any width ([`c_pocket`]).
//! Beyond generated environments, [`maps`] reads real maps (Moving AI, ROS map_server, images)
//! as scenarios at an explicit scale.
//!
//! ```
//! use fuzzypilot_sim::{fly, FlcPlanner, FlightConfig, Outcome, Scenario, World};
//! let s = Scenario::from_json(r#"{
//!   "world": {"width_m": 600, "height_m": 600},
//!   "obstacles": [{"vertices": [[250, 200], [350, 200], [350, 400], [250, 400]]}],
//!   "start": {"x": 100, "y": 300, "heading_deg": 0},
//!   "targets": [{"x": 500, "y": 300}]}"#).unwrap();
//! let world = World::build(&s);
//! let r = fly(&s, &world, &mut FlcPlanner::paper(), &FlightConfig::default()).unwrap();
//! assert_eq!(r.outcome, Outcome::Reached);
//! assert!(r.distance_m > 390.0); // it went around the block, not through it
//! ```

pub mod astar;
mod blocks;
mod dynamics;
mod error;
mod failure;
mod flc;
mod flight;
mod generator;
mod grid;
mod logodds;
pub mod maps;
pub mod math;
mod moving;
mod params;
mod planner;
mod raster;
mod reach;
mod route;
mod scenario;
mod scenes;
mod sensor;
mod stages;
mod stepper;
mod threat_draw;
mod uncertainty;
mod vocabulary;

pub use dynamics::{Command, State, limit_command, step};
pub use error::SimError;
pub use failure::{FailureMode, LOOK_BACK_S, PoseTail, Poses, classify_failure};
pub use flc::{FlcPlanner, PAPER_FLL, paper_engine, paper_fis};
pub use flight::{
    FlightConfig, FlightResult, Outcome, Trajectory, fly, fly_uncertain, fly_with_memory,
};
pub use generator::{
    Density, Generated, GeneratorConfig, ObstacleType, TypePer, env_seed, generate, obstacle_types,
};
pub use grid::{BLOCK, BitGrid, World, for_each_cell_on_segment};
pub use logodds::{LogOdds, MemoryConfig, MemoryModel, Redefinition};
pub use moving::{Motion, MovingObstacle, Threats, Track};
pub use params::{
    MAX_CELL_OF_RF, MAX_STEP_OF_RF, UavParams, is_default, require_count, require_in_range,
    require_positive,
};
pub use planner::{Observation, Planner, SensorNeeds};
pub use raster::{Spans, polygon_spans, rasterize_polygon};
pub use reach::Reachability;
pub use route::{MemoryRoute, RouteConfig};
pub use scenario::{
    Obstacle, Retask, Scenario, Start, Target, WorldSpec, point_in_polygon, signed_area,
    validate_polygon,
};
pub use scenes::c_pocket;
pub use sensor::{
    MemoryMap, Nearest, Quiet, QuietBounds, SensePass, SenseSummary, nearest_of, sense,
};
pub use stepper::Flight;
pub use threat_draw::{MotionMix, MovingConfig, PerDensity, Placement};
pub use uncertainty::{PositionNoise, SensorNoise, Uncertainty, Wind};
pub use vocabulary::{
    CLOSING_JUMP_M, CLOSING_TAU_S, GAP_CLEARANCE_M, GAP_MARGIN_SECTORS, GAP_MIN_SECTORS, Input,
    Inputs, SECTOR_DEG,
};
