//! The planner interface: what the vehicle knows in, a command out.

use crate::dynamics::{Command, State};
use crate::math::Point;
use crate::params::UavParams;
use crate::scenario::WorldSpec;
use crate::sensor::{MemoryMap, Nearest};

/// What a planner is given every step.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Time since the start (s).
    pub t: f64,
    /// The vehicle state.
    pub state: &'a State,
    /// The current target position.
    pub target: Point,
    /// Index of the current target in the active list.
    pub target_index: usize,
    /// The vehicle parameters.
    pub params: &'a UavParams,
    /// Nearest memory obstacle in the field of view (None when nothing is within `r_s`).
    pub nearest: Option<Nearest>,
    /// Boundary cells the sensor sees this step (filled only for planners that ask).
    pub visible: &'a [Point],
    /// Whether the sensor updated this step (a noisy sensor reports at its own rate and keeps
    /// its last report in between; the exact one skips passes far from every obstacle). A
    /// memory that counts misses counts them only on such steps.
    pub sensed: bool,
    /// The memory map (empty for planners that do not learn).
    pub memory: &'a MemoryMap,
    /// The map's bounds and cell size, which a real vehicle has from its mission. The true
    /// obstacles are never part of an observation: a planner allowed to know the map (the
    /// optimal path follower) is given it when it is built.
    pub bounds: WorldSpec,
}

/// What a planner needs from the sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SensorNeeds {
    /// Keep the memory map and run obstacle redefinition (the FLC).
    pub memory: bool,
    /// Fill `Observation::visible` with the cells in view (the APF).
    pub visible: bool,
}

/// A motion planner. Implementations keep their own state (a fuzzy workspace, a path index).
pub trait Planner {
    /// Short name (`flc`, `apf`, `optimal`).
    fn name(&self) -> &str;

    /// What it needs sensed.
    fn needs(&self) -> SensorNeeds;

    /// The command for this step.
    fn command(&mut self, obs: &Observation<'_>) -> Command;

    /// Whether collisions of this planner's flight end it (false for the optimal reference,
    /// which ignores the vehicle's size, as in the paper).
    fn judged_for_collisions(&self) -> bool {
        true
    }

    /// The planner reads `Observation::visible` only for cells nearer than this (m), so the
    /// sensor may leave farther ones out of it (on the exact path: without sensor noise,
    /// position noise or moving obstacles). The default, infinite, lists every cell in view;
    /// NaN or a negative radius lists none.
    fn visible_within(&self) -> f64 {
        f64::INFINITY
    }
}
