//! # fuzzypilot-baselines
//!
//! The references of the comparison. From the paper: an artificial potential field planner
//! ([`ApfPlanner`]) flying the same vehicle with the same sensor as the FLC, and the optimal
//! route over the visibility graph of the true obstacles ([`optimal_path`]), flown by a
//! pure-pursuit [`PathFollower`] to measure its control effort. Beyond the paper, the local
//! planners a robotics stack would offer instead, on the same vehicle and sensor: the dynamic
//! window approach ([`DwaPlanner`]), VFH+ ([`VfhPlanner`]) and TangentBug
//! ([`TangentBugPlanner`]); and, for moving obstacles, ORCA ([`OrcaPlanner`]) fed by a
//! [`Tracker`] of the sensed cells.
//!
//! ```
//! use fuzzypilot_baselines::{optimal_path, PathFollower};
//! use fuzzypilot_sim::{fly, FlightConfig, Outcome, Scenario, World};
//! let s = Scenario::from_json(r#"{"world": {"width_m": 400, "height_m": 400},
//!   "obstacles": [{"vertices": [[150, 100], [250, 100], [250, 300], [150, 300]]}],
//!   "start": {"x": 50, "y": 200}, "targets": [{"x": 350, "y": 200}]}"#).unwrap();
//! let opt = optimal_path(&s).unwrap();
//! assert_eq!(opt.path.len(), 4); // start, two corners, target
//! let r = fly(&s, &World::build(&s), &mut PathFollower::new(&opt.path, 15.0), &FlightConfig::default()).unwrap();
//! assert_eq!(r.outcome, Outcome::Reached);
//! assert!(r.distance_m < opt.length + 5.0);
//! ```
//!
//! The local planners fly like the FLC:
//!
//! ```
//! use fuzzypilot_baselines::{TangentBugConfig, TangentBugPlanner};
//! use fuzzypilot_sim::{fly, FlightConfig, Outcome, Scenario, World};
//! let s = Scenario::from_json(r#"{"world": {"width_m": 600, "height_m": 600},
//!   "obstacles": [{"vertices": [[250, 150], [300, 150], [300, 450], [250, 450]]}],
//!   "start": {"x": 50, "y": 300}, "targets": [{"x": 550, "y": 300}]}"#).unwrap();
//! let mut tb = TangentBugPlanner::new(TangentBugConfig::default()).unwrap();
//! let r = fly(&s, &World::build(&s), &mut tb, &FlightConfig::default()).unwrap();
//! assert_eq!(r.outcome, Outcome::Reached);
//! ```

mod apf;
mod dwa;
mod follower;
mod grid_route;
mod local_map;
mod map_error;
mod orca;
mod sectors;
mod tangentbug;
mod tracker;
mod vfh;
mod visibility;

pub use apf::{ApfConfig, ApfPlanner, Repulsion};
pub use dwa::{DwaConfig, DwaPlanner};
pub use follower::PathFollower;
pub use grid_route::{GridRoute, any_angle_path, line_of_sight, octile_length};
pub use map_error::MapError;
pub use orca::{OrcaConfig, OrcaPlanner};
pub use tangentbug::{TangentBugConfig, TangentBugPlanner};
pub use tracker::{Cluster, Tracker, TrackerConfig, View};
pub use vfh::{VfhConfig, VfhPlanner};
pub use visibility::{FreeSpace, OptimalError, OptimalPath, optimal_path};
