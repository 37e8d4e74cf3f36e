//! # fuzzypilot-baselines
//!
//! The two references of the paper's comparison: an artificial potential field planner
//! ([`ApfPlanner`]) flying the same vehicle with the same sensor as the FLC, and the optimal
//! route over the visibility graph of the true obstacles ([`optimal_path`]), flown by a
//! pure-pursuit [`PathFollower`] to measure its control effort.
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

mod apf;
mod follower;
mod map_error;
mod visibility;

pub use apf::{ApfConfig, ApfPlanner};
pub use follower::PathFollower;
pub use map_error::MapError;
pub use visibility::{FreeSpace, OptimalError, OptimalPath, optimal_path};
