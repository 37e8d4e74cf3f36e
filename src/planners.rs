//! The planner registry (names, order, colours) and the one factory that builds a planner from
//! its kind and the study's config, with the flight-per-problem stage that the study and the
//! map runner share: every planner flown on one problem, each giving its row's columns.

use std::sync::Arc;

use fuzzypilot_baselines::{
    ApfPlanner, DwaPlanner, MapError, OptimalPath, OrcaPlanner, PathFollower, TangentBugPlanner,
    VfhPlanner, optimal_path,
};
use fuzzypilot_fuzzy::Engine;
use fuzzypilot_sim::{
    FailureMode, FlightConfig, FlightResult, Outcome, Planner, Scenario, World, fly_uncertain,
};
use serde::{Deserialize, Serialize};

use crate::error::StudyError;
use crate::rows::Flown;
use crate::study::StudyConfig;

/// A planner of the study. The order is the table's and `runs.csv`'s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlannerKind {
    /// The optimal reference (visibility graph + path follower).
    Optimal,
    /// The fuzzy logic controller.
    Flc,
    /// The artificial potential field planner.
    Apf,
    /// The dynamic window approach (beyond the paper).
    Dwa,
    /// VFH+ (beyond the paper).
    Vfh,
    /// TangentBug (beyond the paper).
    TangentBug,
    /// ORCA, velocity obstacles on tracked clusters of sensed cells (beyond the paper).
    Orca,
    /// A learned policy scored like a planner (`fuzzypilot.gym.evaluate`); not flown by the
    /// study, so not in [`PlannerKind::ALL`].
    Policy,
}

impl PlannerKind {
    /// All, in table order.
    pub const ALL: [PlannerKind; 7] = [
        PlannerKind::Optimal,
        PlannerKind::Flc,
        PlannerKind::Apf,
        PlannerKind::Dwa,
        PlannerKind::Vfh,
        PlannerKind::TangentBug,
        PlannerKind::Orca,
    ];

    /// The paper's three: the default of `montecarlo`.
    pub const PAPER: [PlannerKind; 3] = [PlannerKind::Optimal, PlannerKind::Flc, PlannerKind::Apf];

    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            PlannerKind::Optimal => "optimal",
            PlannerKind::Flc => "flc",
            PlannerKind::Apf => "apf",
            PlannerKind::Dwa => "dwa",
            PlannerKind::Vfh => "vfh",
            PlannerKind::TangentBug => "tangentbug",
            PlannerKind::Orca => "orca",
            PlannerKind::Policy => "policy",
        }
    }

    /// The planner's colour in every figure (a matplotlib colour name), so that a planner
    /// looks the same in the CLI's figures and the Python plots.
    pub fn colour(self) -> &'static str {
        match self {
            PlannerKind::Optimal => "tab:green",
            PlannerKind::Flc => "tab:blue",
            PlannerKind::Apf => "tab:orange",
            PlannerKind::Dwa => "tab:red",
            PlannerKind::Vfh => "tab:purple",
            PlannerKind::TangentBug => "tab:brown",
            PlannerKind::Orca => "tab:pink",
            PlannerKind::Policy => "black",
        }
    }

    /// Every kind a row may carry, in table order: the planners, then `policy`.
    pub fn row_kinds() -> impl Iterator<Item = PlannerKind> {
        PlannerKind::ALL.into_iter().chain([PlannerKind::Policy])
    }

    /// Parses a row's planner name (a planner, or `policy`).
    pub fn parse_row(s: &str) -> Result<PlannerKind, StudyError> {
        match s {
            "policy" => Ok(PlannerKind::Policy),
            _ => PlannerKind::parse(s),
        }
    }

    /// Parses a lower-case name.
    pub fn parse(s: &str) -> Result<PlannerKind, StudyError> {
        PlannerKind::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.as_str()).collect();
                StudyError::Options(format!(
                    "unknown planner `{s}` (expected one of {})",
                    names.join(", ")
                ))
            })
    }
}

/// One problem that every planner flies: a scenario over its world with its optimal
/// reference. Generated environments and map problems both come here.
pub struct Problem<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// Its rasterized world (the truth the flight is judged on).
    pub world: &'a World,
    /// The optimal route (`None`: no route exists).
    pub route: Option<&'a OptimalPath>,
    /// A wrong a-priori map that the optimal planner plans on, judged on the truth.
    pub map_error: Option<&'a MapError>,
    /// Seed of the flights' noise and of the map error.
    pub seed: u64,
    /// Obstacle area fraction of the problem's world.
    pub area: f64,
    /// Its rows carry the moving obstacles' columns (a study with `[moving]`).
    pub moving: bool,
}

/// The planners of a study, built from a config (cheap: the engine is shared).
pub struct Planners {
    engine: Arc<Engine>,
    cfg: StudyConfig,
}

impl Planners {
    /// Builds from a config (checked, with its controller compiled once).
    pub fn new(cfg: &StudyConfig) -> Result<Planners, StudyError> {
        cfg.validate()?;
        let engine = cfg.engine()?;
        cfg.flc(engine.clone())?;
        Ok(Planners {
            engine,
            cfg: cfg.clone(),
        })
    }

    /// The config the planners were built from.
    pub fn config(&self) -> &StudyConfig {
        &self.cfg
    }

    /// A local planner of `kind` (not the optimal reference, which needs its route).
    pub fn local(&self, kind: PlannerKind) -> Result<Box<dyn Planner + Send + Sync>, StudyError> {
        let c = &self.cfg;
        Ok(match kind {
            PlannerKind::Flc => Box::new(c.flc(self.engine.clone())?),
            PlannerKind::Apf => Box::new(ApfPlanner::new(c.apf)?),
            PlannerKind::Dwa => Box::new(DwaPlanner::new(c.dwa)?),
            PlannerKind::Vfh => Box::new(VfhPlanner::new(c.vfh)?.with_memory(&c.memory)),
            PlannerKind::TangentBug => {
                Box::new(TangentBugPlanner::new(c.tangentbug)?.with_memory(&c.memory))
            }
            PlannerKind::Orca => Box::new(OrcaPlanner::new(c.orca)?),
            PlannerKind::Optimal => {
                return Err(StudyError::Options(
                    "the optimal planner needs a route".into(),
                ));
            }
            PlannerKind::Policy => {
                return Err(StudyError::Options(
                    "a policy is flown from Python (fuzzypilot.gym.evaluate), not by the study"
                        .into(),
                ));
            }
        })
    }

    /// Flies one planner on a scenario, recorded: the `run` command and `fp.simulate`.
    /// `route` is the optimal reference when it is known already (map problems); otherwise
    /// it is computed. A single flight draws its noise and map errors from seed 0. For
    /// `optimal` the result's `distance_m` is the flown distance.
    pub fn fly(
        &self,
        kind: PlannerKind,
        s: &Scenario,
        world: &World,
        route: Option<&OptimalPath>,
    ) -> Result<FlightResult, StudyError> {
        let computed;
        let route = match route {
            Some(r) => Some(r),
            None => match (kind, optimal_path(s)) {
                (PlannerKind::Optimal, Err(e)) => return Err(e.into()),
                (_, r) => {
                    computed = r.ok();
                    computed.as_ref()
                }
            },
        };
        let mut r = match (kind, &self.cfg.map_error) {
            (PlannerKind::Optimal, Some(me)) => {
                self.follow(&me.route(s, 0)?, s, world, true, 0, true)?
            }
            (PlannerKind::Optimal, None) => {
                let o = route.expect("an optimal flight has its route");
                self.follow(o, s, world, true, 0, false)?
            }
            _ => self.fly_local(kind, s, world, true, 0)?,
        };
        if let Some(o) = route {
            r.optimal_length_m = Some(o.length);
            if r.outcome == Outcome::Reached {
                r.optimality = Some(self.optimality(r.distance_m, o.length));
            }
        }
        Ok(r)
    }

    /// Every planner of `kinds` on one problem, in order: the columns of each one's row.
    /// The optimal reference reports D_o as its distance and J = 1; it fails only where no
    /// route exists (`no_route`), or, on a wrong map, where its believed route fails.
    pub fn fly_problem(
        &self,
        p: &Problem,
        kinds: &[PlannerKind],
    ) -> Result<Vec<(PlannerKind, Flown)>, StudyError> {
        let d_o = p.route.map(|o| o.length);
        let columns = |r: &FlightResult, outcome, distance_m, optimality, failure_mode| Flown {
            outcome,
            distance_m,
            control_effort: r.control_effort,
            optimal_length_m: d_o,
            optimality,
            obstacle_area_frac: p.area,
            steps: r.steps,
            time_s: r.time_s,
            min_clearance_m: r.min_clearance_m,
            targets_reached: r.targets_reached,
            failure_mode,
            min_moving_clearance_m: r.min_moving_clearance_m,
            moving_columns: p.moving,
        };
        let no_route = || {
            let none = FlightResult::not_flown("optimal");
            columns(&none, Outcome::Stuck, 0.0, None, Some(FailureMode::NoRoute))
        };
        let mut out = Vec::with_capacity(kinds.len());
        for &kind in kinds {
            let (s, w, seed) = (p.scenario, p.world, p.seed);
            let flown = match (kind, p.route, p.map_error) {
                (PlannerKind::Optimal, None, _) => no_route(),
                // On a wrong map the optimal plans on what it believes, judged on the truth.
                (PlannerKind::Optimal, Some(o), Some(me)) => match me.route(s, seed).ok() {
                    Some(believed) => {
                        let r = self.follow(&believed, s, w, false, seed, true)?;
                        let j = (r.outcome == Outcome::Reached)
                            .then(|| self.optimality(r.distance_m, o.length));
                        columns(&r, r.outcome, r.distance_m, j, r.failure_mode)
                    }
                    None => no_route(),
                },
                (PlannerKind::Optimal, Some(o), None) => {
                    let r = self.follow(o, s, w, false, seed, false)?;
                    columns(&r, Outcome::Reached, o.length, Some(1.0), None)
                }
                // A flight classifies its own failure from its last poses (no second flight).
                _ => {
                    let r = self.fly_local(kind, s, w, false, seed)?;
                    let j = match p.route {
                        Some(o) if r.outcome == Outcome::Reached => {
                            Some(self.optimality(r.distance_m, o.length))
                        }
                        _ => None,
                    };
                    columns(&r, r.outcome, r.distance_m, j, r.failure_mode)
                }
            };
            out.push((kind, flown));
        }
        Ok(out)
    }

    /// A local planner's flight under the config's uncertainty.
    fn fly_local(
        &self,
        kind: PlannerKind,
        s: &Scenario,
        world: &World,
        record: bool,
        seed: u64,
    ) -> Result<FlightResult, StudyError> {
        let fc = FlightConfig {
            record,
            ..self.cfg.flight
        };
        let mut planner = self.local(kind)?;
        let u = self.cfg.uncertainty();
        Ok(fly_uncertain(s, world, planner.as_mut(), &fc, &u, seed)?.0)
    }

    /// The path follower on `route`, judged for collisions when `judged`.
    fn follow(
        &self,
        route: &OptimalPath,
        s: &Scenario,
        world: &World,
        record: bool,
        seed: u64,
        judged: bool,
    ) -> Result<FlightResult, StudyError> {
        let fc = FlightConfig {
            record,
            ..self.cfg.flight
        };
        let mut follower =
            PathFollower::new(&route.path, self.cfg.follower.lookahead_m).judged(judged);
        Ok(fly_uncertain(s, world, &mut follower, &fc, &self.cfg.uncertainty(), seed)?.0)
    }

    fn optimality(&self, distance: f64, d_o: f64) -> f64 {
        optimality(distance, d_o, self.cfg.flight.target_radius_m)
    }
}

/// J = D / (D_o - r): a flight ends on entering the target's radius `r`, and the last leg of
/// the optimal polyline is straight into the target, so `D_o - r` is the shortest distance
/// to where the flight ends (exact for one target; intermediate targets are passed through).
pub fn optimality(distance: f64, d_o: f64, target_radius: f64) -> f64 {
    let reference = d_o - target_radius;
    if reference > 0.0 {
        distance / reference
    } else {
        f64::NAN
    }
}
