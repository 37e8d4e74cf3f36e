//! The rows of `runs.csv`: one planner's flight on one problem. A row is the problem's key
//! (a generated environment, or a map problem), the planner, and the flight's columns, which
//! are the same for every kind of problem. A new kind of problem is a new [`RowKey`]; a new
//! flight column is a field of [`Flown`].

use std::collections::{BTreeMap, BTreeSet};

use fuzzypilot_sim::{Density, FailureMode, Outcome};
use serde::de::DeserializeOwned;
use serde::ser::{Serialize, SerializeStruct, Serializer};
use serde::{Deserialize, Serialize as DeriveSerialize};

use crate::planners::PlannerKind;

/// A flight's columns: what the flight and its problem's reference give, whatever the
/// problem came from.
#[derive(Debug, Clone, PartialEq, DeriveSerialize, Deserialize)]
pub struct Flown {
    /// `reached`, `collision`, `timeout` or `stuck`.
    pub outcome: Outcome,
    /// Distance D (m); for `optimal`, the polyline length D_o.
    pub distance_m: f64,
    /// Control effort C ((rad/s)²).
    pub control_effort: f64,
    /// D_o (m); empty when no path exists.
    pub optimal_length_m: Option<f64>,
    /// J = D / D_o for flights that reached their targets.
    pub optimality: Option<f64>,
    /// Obstacle area fraction OA (a map's blocked fraction).
    pub obstacle_area_frac: f64,
    /// Steps flown.
    pub steps: u64,
    /// Flight time (s).
    pub time_s: f64,
    /// Minimum clearance (m, capped at r_s).
    pub min_clearance_m: f64,
    /// Targets reached.
    pub targets_reached: usize,
    /// Why a failed flight failed (empty for reached flights and the optimal reference);
    /// the rules are in `fuzzypilot_sim::classify_failure`, applied by the flight itself.
    pub failure_mode: Option<FailureMode>,
    /// Closest approach to a moving obstacle (m; empty where the problem has none or nothing
    /// was flown). A column only in studies with moving obstacles.
    #[serde(default)]
    pub min_moving_clearance_m: Option<f64>,
    /// Whether the row is written with the moving obstacles' column (set by the study, and
    /// on reading by the header), so that a static study's file keeps its columns.
    #[serde(skip)]
    pub moving_columns: bool,
}

/// What names a problem in its rows: the columns before `planner`, and any it adds after
/// `optimality`. Read back by column name, so a key is a plain serde struct.
pub trait RowKey: Clone + DeserializeOwned {
    /// What a problem is known by, for sorting and resuming (rows sort by it, then planner).
    type Id: Ord + Clone;
    /// The id.
    fn id(&self) -> Self::Id;
    /// Writes the columns before `planner`.
    fn head<S: SerializeStruct>(&self, s: &mut S) -> Result<(), S::Error>;
    /// Writes the columns the key adds after `optimality` (none by default).
    fn after_optimality<S: SerializeStruct>(&self, _s: &mut S) -> Result<(), S::Error> {
        Ok(())
    }
}

/// A generated environment of the study.
#[derive(Debug, Clone, PartialEq, Eq, DeriveSerialize, Deserialize)]
pub struct EnvKey {
    /// Density name.
    pub density: Density,
    /// Environment index within the density.
    pub env_index: u64,
    /// The environment's seed (`fuzzypilot generate --density D --seed S` rebuilds it).
    pub env_seed: u64,
}

impl RowKey for EnvKey {
    type Id = (Density, u64);
    fn id(&self) -> (Density, u64) {
        (self.density, self.env_index)
    }
    fn head<S: SerializeStruct>(&self, s: &mut S) -> Result<(), S::Error> {
        s.serialize_field("density", &self.density)?;
        s.serialize_field("env_index", &self.env_index)?;
        s.serialize_field("env_seed", &self.env_seed)
    }
}

/// A problem of a real map: its map, index and bucket, and the problem file's own optimum.
#[derive(Debug, Clone, PartialEq, DeriveSerialize, Deserialize)]
pub struct MapKey {
    /// Map name.
    pub map: String,
    /// Problem index in its file.
    pub problem: usize,
    /// Moving AI bucket (0 for MRPB).
    pub bucket: u32,
    /// The problem file's octile optimum × cell size (m), when it gives one.
    pub octile_m: Option<f64>,
}

impl RowKey for MapKey {
    type Id = usize;
    fn id(&self) -> usize {
        self.problem
    }
    fn head<S: SerializeStruct>(&self, s: &mut S) -> Result<(), S::Error> {
        s.serialize_field("map", &self.map)?;
        s.serialize_field("problem", &self.problem)?;
        s.serialize_field("bucket", &self.bucket)
    }
    fn after_optimality<S: SerializeStruct>(&self, s: &mut S) -> Result<(), S::Error> {
        s.serialize_field("octile_m", &self.octile_m)
    }
}

/// One row: a planner on a problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Row<K> {
    /// The problem.
    pub key: K,
    /// Planner name.
    pub planner: PlannerKind,
    /// The flight's columns.
    pub flight: Flown,
}

impl<K: Clone> Row<K> {
    /// The rows of one problem: its key with each planner's flight.
    pub fn of_problem(key: K, flights: Vec<(PlannerKind, Flown)>) -> Vec<Row<K>> {
        flights
            .into_iter()
            .map(|(planner, flight)| Row {
                key: key.clone(),
                planner,
                flight,
            })
            .collect()
    }
}

/// A row of the Monte Carlo study.
pub type RunRow = Row<EnvKey>;
/// A row of a map run.
pub type MapRow = Row<MapKey>;

impl<K: RowKey> Serialize for Row<K> {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let f = &self.flight;
        let mut s = ser.serialize_struct("Row", 16)?;
        self.key.head(&mut s)?;
        s.serialize_field("planner", &self.planner)?;
        s.serialize_field("outcome", &f.outcome)?;
        s.serialize_field("distance_m", &f.distance_m)?;
        s.serialize_field("control_effort", &f.control_effort)?;
        s.serialize_field("optimal_length_m", &f.optimal_length_m)?;
        s.serialize_field("optimality", &f.optimality)?;
        self.key.after_optimality(&mut s)?;
        s.serialize_field("obstacle_area_frac", &f.obstacle_area_frac)?;
        s.serialize_field("steps", &f.steps)?;
        s.serialize_field("time_s", &f.time_s)?;
        s.serialize_field("min_clearance_m", &f.min_clearance_m)?;
        if f.moving_columns {
            s.serialize_field("min_moving_clearance_m", &f.min_moving_clearance_m)?;
        }
        s.serialize_field("targets_reached", &f.targets_reached)?;
        s.serialize_field("failure_mode", &f.failure_mode)?;
        s.end()
    }
}

/// The `planner` column, read on its own.
#[derive(Deserialize)]
pub(crate) struct PlannerColumn {
    pub(crate) planner: PlannerKind,
}

/// Sorts rows by problem, then planner (the order of `runs.csv`).
pub fn sort_rows<K: RowKey>(rows: &mut [Row<K>]) {
    rows.sort_by_key(|r| (r.key.id(), r.planner));
}

/// The problems whose rows hold every one of `planners`.
pub fn complete_keys<K: RowKey>(rows: &[Row<K>], planners: &[PlannerKind]) -> BTreeSet<K::Id> {
    let mut seen: BTreeMap<K::Id, BTreeSet<PlannerKind>> = BTreeMap::new();
    for r in rows {
        seen.entry(r.key.id()).or_default().insert(r.planner);
    }
    seen.into_iter()
        .filter(|(_, p)| planners.iter().all(|k| p.contains(k)))
        .map(|(k, _)| k)
        .collect()
}
