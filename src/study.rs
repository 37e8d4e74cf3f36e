//! The Monte Carlo study: environments per density, every planner on each, Table 3 metrics.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::Arc;

use fuzzypilot_baselines::{
    ApfConfig, ApfPlanner, DwaConfig, DwaPlanner, MapError, OptimalPath, PathFollower,
    TangentBugConfig, TangentBugPlanner, VfhConfig, VfhPlanner, optimal_path,
};
use fuzzypilot_fuzzy::Engine;
use fuzzypilot_sim::{
    Density, FailureMode, FlcPlanner, FlightConfig, FlightResult, GeneratorConfig, Outcome,
    PositionNoise, RouteConfig, Scenario, SensorNoise, UavParams, Uncertainty, Wind, World,
    env_seed, fly_uncertain, generate, require_positive,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::StudyError;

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
}

impl PlannerKind {
    /// All, in table order.
    pub const ALL: [PlannerKind; 6] = [
        PlannerKind::Optimal,
        PlannerKind::Flc,
        PlannerKind::Apf,
        PlannerKind::Dwa,
        PlannerKind::Vfh,
        PlannerKind::TangentBug,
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
        }
    }

    /// Parses a lower-case name.
    pub fn parse(s: &str) -> Result<PlannerKind, StudyError> {
        PlannerKind::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| {
                StudyError::Options(format!(
                    "unknown planner `{s}` (expected flc, apf, dwa, vfh, tangentbug or optimal)"
                ))
            })
    }
}

/// Every tunable of a study, read from `--config FILE` (TOML; unknown keys are errors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct StudyConfig {
    /// Vehicle parameters (Table 2).
    pub uav: UavParams,
    /// Termination rules of a flight.
    pub flight: FlightConfig,
    /// APF gains.
    pub apf: ApfConfig,
    /// DWA settings (beyond the paper).
    pub dwa: DwaConfig,
    /// VFH+ settings (beyond the paper).
    pub vfh: VfhConfig,
    /// TangentBug settings (beyond the paper).
    pub tangentbug: TangentBugConfig,
    /// Environment generator.
    pub generator: GeneratorConfig,
    /// Path follower of the optimal reference.
    pub follower: FollowerConfig,
    /// A FIS file (.fll, .fis, .json) to fly instead of the paper's controller.
    pub controller: Option<PathBuf>,
    /// The FLC's route extension (off by default: the paper's FLC).
    pub flc_route: RouteConfig,
    /// A noisy sensor (off by default; docs/robustness.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor_noise: Option<SensorNoise>,
    /// A wrong position estimate (off by default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_noise: Option<PositionNoise>,
    /// Wind (off by default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<Wind>,
    /// A wrong a-priori map for the optimal planner, whose flight is then judged (off by
    /// default: the optimal is the unjudged reference).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map_error: Option<MapError>,
}

/// Path follower settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FollowerConfig {
    /// Pure-pursuit look-ahead (m).
    pub lookahead_m: f64,
}

impl Default for FollowerConfig {
    fn default() -> Self {
        FollowerConfig { lookahead_m: 15.0 }
    }
}

impl StudyConfig {
    /// Reads a TOML config.
    pub fn load(path: &std::path::Path) -> Result<StudyConfig, StudyError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| StudyError::Io(format!("{}: {e}", path.display())))?;
        let mut cfg: StudyConfig = toml::from_str(&text)
            .map_err(|e| StudyError::Config(format!("{}: {e}", path.display())))?;
        // A relative controller path is read from the config file's folder, so that a preset
        // and its controller travel together.
        if let (Some(c), Some(dir)) = (&cfg.controller, path.parent())
            && c.is_relative()
        {
            cfg.controller = Some(dir.join(c));
        }
        cfg.validate()
            .map_err(|e| StudyError::Config(format!("{}: {e}", path.display())))?;
        Ok(cfg)
    }

    /// Checks every section.
    pub fn validate(&self) -> Result<(), StudyError> {
        self.uav.validate()?;
        self.generator.validate()?;
        let g = &self.generator;
        self.uav
            .check_world("generator: ", g.world.cell_m, g.start.speed_mps)?;
        self.flight.validate()?;
        self.apf.validate()?;
        self.dwa.validate()?;
        self.vfh.validate()?;
        self.tangentbug.validate()?;
        self.flc_route.validate()?;
        require_positive("follower", &[("lookahead_m", self.follower.lookahead_m)])?;
        self.uncertainty().validate()?;
        if let Some(m) = &self.map_error {
            m.validate()?;
        }
        Ok(())
    }

    /// The uncertainty models of every flight.
    pub fn uncertainty(&self) -> Uncertainty {
        Uncertainty {
            sensor_noise: self.sensor_noise,
            position_noise: self.position_noise,
            wind: self.wind,
        }
    }

    /// The FLC engine: the configured controller or the paper's.
    pub fn engine(&self) -> Result<Arc<Engine>, StudyError> {
        let fis = match &self.controller {
            Some(p) => fuzzypilot_fuzzy::load(p)?,
            None => fuzzypilot_sim::paper_fis(),
        };
        Ok(Arc::new(Engine::new(fis)?))
    }

    /// The FLC around `engine`, with the route extension when `[flc_route]` enables it.
    pub fn flc(&self, engine: Arc<Engine>) -> Result<FlcPlanner, StudyError> {
        Ok(FlcPlanner::new(engine)?.with_route(self.flc_route)?)
    }
}

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct StudySpec {
    /// Environments per density.
    pub runs: usize,
    /// Densities, in order.
    pub densities: Vec<Density>,
    /// Planners, in order.
    pub planners: Vec<PlannerKind>,
    /// Master seed.
    pub seed: u64,
    /// Index of the first environment of each density (a chunk of a larger study: indices
    /// `first..first + runs`, with the seeds the whole study would give them).
    pub first: u64,
}

impl Default for StudySpec {
    fn default() -> Self {
        StudySpec {
            runs: 300,
            densities: Density::ALL.to_vec(),
            planners: PlannerKind::PAPER.to_vec(),
            seed: 0,
            first: 0,
        }
    }
}

impl StudySpec {
    /// Checks the options.
    pub fn validate(&self) -> Result<(), StudyError> {
        if self.runs == 0 {
            return Err(StudyError::Options("--runs must be at least 1".into()));
        }
        if self.densities.is_empty() || self.planners.is_empty() {
            return Err(StudyError::Options(
                "at least one density and one planner are needed".into(),
            ));
        }
        Ok(())
    }
}

/// One row of `runs.csv`: one planner on one environment. Only what the seed determines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRow {
    /// Density name.
    pub density: Density,
    /// Environment index within the density.
    pub env_index: u64,
    /// The environment's seed (`fuzzypilot generate --density D --seed S` rebuilds it).
    pub env_seed: u64,
    /// Planner name.
    pub planner: PlannerKind,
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
    /// Obstacle area fraction OA.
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
}

/// The planners of one environment, built from a config (cheap: the engine is shared).
pub struct Planners {
    engine: Arc<Engine>,
    cfg: StudyConfig,
}

impl Planners {
    /// Builds from a config.
    pub fn new(cfg: &StudyConfig) -> Result<Planners, StudyError> {
        cfg.validate()?;
        let engine = cfg.engine()?;
        cfg.flc(engine.clone())?;
        Ok(Planners {
            engine,
            cfg: cfg.clone(),
        })
    }

    /// Flies one planner on a scenario. For `optimal`, the path follower on the optimal path;
    /// the result's `distance_m` is then the flown distance (see [`run_environment`] for D_o).
    pub fn fly(
        &self,
        kind: PlannerKind,
        s: &Scenario,
        world: &World,
        record: bool,
    ) -> Result<FlightResult, StudyError> {
        let opt = optimal_path(s);
        let opt = match (kind, opt) {
            (PlannerKind::Optimal, Err(e)) => return Err(e.into()),
            (_, opt) => opt.ok(),
        };
        // A single flight draws its noise and map errors from seed 0.
        if kind == PlannerKind::Optimal
            && let Some(me) = &self.cfg.map_error
        {
            let route = me.route(s, 0)?;
            let mut r = self.fly_route(&route, s, world, record, 0, true)?;
            r.optimal_length_m = opt.as_ref().map(|o| o.length);
            return Ok(r);
        }
        self.fly_with_optimal(kind, s, world, opt.as_ref(), record, 0)
    }

    /// Flies one planner on a scenario whose optimal route is already known (`None`: there is
    /// none; the `optimal` planner then cannot fly). Used for maps, whose routes come from
    /// the grid search instead of [`optimal_path`].
    pub fn fly_known_route(
        &self,
        kind: PlannerKind,
        s: &Scenario,
        world: &World,
        route: Option<&OptimalPath>,
        record: bool,
    ) -> Result<FlightResult, StudyError> {
        self.fly_with_optimal(kind, s, world, route, record, 0)
    }

    /// The path follower on `route`, judged for collisions when `judged`.
    fn fly_route(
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

    /// [`Planners::fly`] with the optimal route already computed (`None`: no route exists,
    /// which the `optimal` planner cannot fly). Sets `optimal_length_m` and, for a reached
    /// flight, `optimality`.
    #[allow(clippy::too_many_arguments)]
    fn fly_with_optimal(
        &self,
        kind: PlannerKind,
        s: &Scenario,
        world: &World,
        opt: Option<&OptimalPath>,
        record: bool,
        seed: u64,
    ) -> Result<FlightResult, StudyError> {
        let fc = FlightConfig {
            record,
            ..self.cfg.flight
        };
        let u = self.cfg.uncertainty();
        let mut r = match kind {
            PlannerKind::Flc => {
                let mut flc = self.cfg.flc(self.engine.clone())?;
                fly_uncertain(s, world, &mut flc, &fc, &u, seed)?.0
            }
            PlannerKind::Apf => {
                let mut apf = ApfPlanner::new(self.cfg.apf)?;
                fly_uncertain(s, world, &mut apf, &fc, &u, seed)?.0
            }
            PlannerKind::Dwa => {
                let mut dwa = DwaPlanner::new(self.cfg.dwa)?;
                fly_uncertain(s, world, &mut dwa, &fc, &u, seed)?.0
            }
            PlannerKind::Vfh => {
                let mut vfh = VfhPlanner::new(self.cfg.vfh)?;
                fly_uncertain(s, world, &mut vfh, &fc, &u, seed)?.0
            }
            PlannerKind::TangentBug => {
                let mut tb = TangentBugPlanner::new(self.cfg.tangentbug)?;
                fly_uncertain(s, world, &mut tb, &fc, &u, seed)?.0
            }
            PlannerKind::Optimal => {
                let route = opt.ok_or_else(|| {
                    StudyError::Options("the optimal planner needs a route".into())
                })?;
                self.fly_route(route, s, world, record, seed, false)?
            }
        };
        if let Some(o) = opt {
            r.optimal_length_m = Some(o.length);
            if r.outcome == Outcome::Reached {
                r.optimality = Some(optimality(
                    r.distance_m,
                    o.length,
                    self.cfg.flight.target_radius_m,
                ));
            }
        }
        Ok(r)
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

/// Generates environment `index` of `density` and flies every planner on it.
pub fn run_environment(
    spec: &StudySpec,
    planners: &Planners,
    density: Density,
    index: u64,
) -> Result<Vec<RunRow>, StudyError> {
    let cfg = &planners.cfg;
    let seed = env_seed(spec.seed, density, index);
    let g = generate(density, seed, &cfg.generator, &cfg.uav)?;
    let opt = optimal_path(&g.scenario).ok();
    let d_o = opt.as_ref().map(|o| o.length);
    let mut rows = Vec::new();
    for &kind in &spec.planners {
        let row = |r: &FlightResult,
                   outcome: Outcome,
                   distance: f64,
                   j: Option<f64>,
                   failure_mode: Option<FailureMode>| RunRow {
            density,
            env_index: index,
            env_seed: seed,
            planner: kind,
            outcome,
            distance_m: distance,
            control_effort: r.control_effort,
            optimal_length_m: d_o,
            optimality: j,
            obstacle_area_frac: g.world.obstacle_area_frac,
            steps: r.steps,
            time_s: r.time_s,
            min_clearance_m: r.min_clearance_m,
            targets_reached: r.targets_reached,
            failure_mode,
        };
        match (kind, &opt) {
            // The reference fails only where no path exists; its flight gives C_o.
            (PlannerKind::Optimal, None) => {
                let empty = FlightResult::not_flown("optimal");
                rows.push(row(&empty, Outcome::Stuck, 0.0, None, None));
            }
            // On a wrong map the optimal plans on what it believes and is judged on the truth.
            (PlannerKind::Optimal, Some(o)) if cfg.map_error.is_some() => {
                let me = cfg.map_error.expect("guarded");
                match me.route(&g.scenario, seed).ok() {
                    Some(route) => {
                        let r =
                            planners.fly_route(&route, &g.scenario, &g.world, false, seed, true)?;
                        let j = (r.outcome == Outcome::Reached).then(|| {
                            optimality(r.distance_m, o.length, cfg.flight.target_radius_m)
                        });
                        rows.push(row(&r, r.outcome, r.distance_m, j, r.failure_mode));
                    }
                    None => {
                        let none = FlightResult::not_flown("optimal");
                        rows.push(row(
                            &none,
                            Outcome::Stuck,
                            0.0,
                            None,
                            Some(FailureMode::NoRoute),
                        ));
                    }
                }
            }
            (PlannerKind::Optimal, Some(o)) => {
                let r =
                    planners.fly_with_optimal(kind, &g.scenario, &g.world, Some(o), false, seed)?;
                rows.push(row(&r, Outcome::Reached, o.length, Some(1.0), None));
            }
            _ => {
                // A flight classifies its own failure from its last poses (no second flight).
                let r = planners.fly_with_optimal(
                    kind,
                    &g.scenario,
                    &g.world,
                    opt.as_ref(),
                    false,
                    seed,
                )?;
                rows.push(row(
                    &r,
                    r.outcome,
                    r.distance_m,
                    r.optimality,
                    r.failure_mode,
                ));
            }
        }
    }
    Ok(rows)
}

/// Runs the study on the current rayon pool. `skip` holds `(density, index)` pairs already
/// done (resume); `on_env` is called with each finished environment's rows, in completion
/// order, from the calling thread. Returns all new rows sorted by density, index, planner.
pub fn run_study(
    spec: &StudySpec,
    cfg: &StudyConfig,
    skip: &BTreeSet<(Density, u64)>,
    on_env: impl FnMut(&[RunRow]) -> Result<(), StudyError> + Send,
) -> Result<Vec<RunRow>, StudyError> {
    spec.validate()?;
    let planners = Planners::new(cfg)?;
    let jobs: Vec<(Density, u64)> = spec
        .densities
        .iter()
        .flat_map(|&d| (spec.first..spec.first + spec.runs as u64).map(move |i| (d, i)))
        .filter(|k| !skip.contains(k))
        .collect();
    let mut all = run_parallel(
        &jobs,
        |&(d, i)| run_environment(spec, &planners, d, i),
        on_env,
    )?;
    sort_rows(&mut all);
    Ok(all)
}

/// Runs `work` on every job on the caller's rayon pool (so `--threads` holds) while a plain
/// thread hands each finished job's rows to `on_done`, in completion order. Returns every
/// row, in completion order; the first error (of a job or of `on_done`) stops the result.
pub(crate) fn run_parallel<J: Sync, R: Send>(
    jobs: &[J],
    work: impl Fn(&J) -> Result<Vec<R>, StudyError> + Sync,
    mut on_done: impl FnMut(&[R]) -> Result<(), StudyError> + Send,
) -> Result<Vec<R>, StudyError> {
    let (tx, rx) = std::sync::mpsc::channel::<Result<Vec<R>, StudyError>>();
    let mut all = Vec::new();
    let mut first_err = None;
    std::thread::scope(|scope| {
        let collector = scope.spawn(|| {
            for res in rx {
                match res {
                    Ok(rows) => {
                        if first_err.is_none()
                            && let Err(e) = on_done(&rows)
                        {
                            first_err = Some(e);
                        }
                        all.extend(rows);
                    }
                    Err(e) => {
                        first_err.get_or_insert(e);
                    }
                }
            }
        });
        jobs.par_iter().for_each_with(tx, |tx, job| {
            let _ = tx.send(work(job));
        });
        collector.join().expect("the collector does not panic");
    });
    match first_err {
        Some(e) => Err(e),
        None => Ok(all),
    }
}

/// Sorts rows by density, environment, planner (the order of `runs.csv`).
pub fn sort_rows(rows: &mut [RunRow]) {
    rows.sort_by(|a, b| {
        (a.density, a.env_index, a.planner).cmp(&(b.density, b.env_index, b.planner))
    });
}

/// Environments whose rows for every planner of `spec` are present.
pub fn completed(rows: &[RunRow], spec: &StudySpec) -> BTreeSet<(Density, u64)> {
    complete_keys(
        rows,
        |r| (r.density, r.env_index),
        |r| r.planner,
        &spec.planners,
    )
}

/// The keys (environments, map problems) whose rows hold every one of `planners`.
pub fn complete_keys<R, K: Ord>(
    rows: &[R],
    key: impl Fn(&R) -> K,
    planner: impl Fn(&R) -> PlannerKind,
    planners: &[PlannerKind],
) -> BTreeSet<K> {
    let mut seen: BTreeMap<K, BTreeSet<PlannerKind>> = BTreeMap::new();
    for r in rows {
        seen.entry(key(r)).or_default().insert(planner(r));
    }
    seen.into_iter()
        .filter(|(_, p)| planners.iter().all(|k| p.contains(k)))
        .map(|(k, _)| k)
        .collect()
}
