//! # fuzzypilot
//!
//! The Monte Carlo study of the paper "Fuzzy Logic Unmanned Air Vehicle Motion Planning":
//! random environments of three densities, the fuzzy controller, the APF planner and the
//! optimal reference flown on each, and the paper's Table 4 and Figures 17-19 computed from the
//! runs. Used by the `fuzzypilot` CLI and the Python package.
//!
//! ```
//! use fuzzypilot::{run_study, summarize, StudyConfig, StudySpec, PlannerKind};
//! use fuzzypilot_sim::Density;
//! let spec = StudySpec { runs: 2, densities: vec![Density::Simple], planners: vec![PlannerKind::Optimal], seed: 1, first: 0 };
//! let rows = run_study(&spec, &StudyConfig::default(), &Default::default(), |_| Ok(())).unwrap();
//! assert_eq!(rows.len(), 2);
//! let s = summarize(&rows, 1, 2);
//! assert_eq!(s.cells[0].failures, 0); // the optimal reference never fails on generated maps
//! ```

mod environments;
mod error;
mod fis_csv;
pub mod gym;
pub mod maps_study;
pub mod output;
mod planners;
pub mod rows;
mod study;
pub mod summary;

pub use environments::Environments;
pub use error::StudyError;
pub use fis_csv::eval_csv;
pub use planners::{PlannerKind, Planners, Problem, optimality};
pub use rows::{EnvKey, Flown, MapKey, MapRow, Row, RowKey, RunRow, complete_keys, sort_rows};
pub use study::{
    FlcConfig, FlcObstacles, FollowerConfig, StudyConfig, StudySpec, run_environment, run_study,
};
pub use summary::{Summary, render_tables, summarize};

/// The local planners' settings where their tuning started (examples/local_anchors.toml):
/// the one record of those starting points, read by the CLI user and by `fuzzypilot.tune`.
pub const LOCAL_ANCHORS: &str = include_str!("../examples/local_anchors.toml");
