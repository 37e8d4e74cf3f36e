//! The Monte Carlo study: environments per density, every planner on each, Table 3 metrics.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Arc;

use fuzzypilot_baselines::{
    ApfConfig, DwaConfig, MapError, OptimalPath, OrcaConfig, TangentBugConfig, VfhConfig,
    optimal_path,
};
use fuzzypilot_fuzzy::Engine;
use fuzzypilot_sim::{
    Density, FlcPlanner, FlightConfig, Generated, GeneratorConfig, MemoryConfig, MovingConfig,
    PositionNoise, RouteConfig, Scenario, SensorNoise, UavParams, Uncertainty, Wind, World,
    env_seed, generate, is_default, require_positive,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::StudyError;
use crate::planners::{PlannerKind, Planners, Problem};
use crate::rows::{EnvKey, Row, RunRow, sort_rows};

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
    /// ORCA settings (beyond the paper).
    pub orca: OrcaConfig,
    /// Environment generator.
    pub generator: GeneratorConfig,
    /// Path follower of the optimal reference.
    pub follower: FollowerConfig,
    /// A FIS file (.fll, .fis, .json) to fly instead of the paper's controller.
    pub controller: Option<PathBuf>,
    /// The FLC's route extension (off by default: the paper's FLC).
    pub flc_route: RouteConfig,
    /// The FLC adapter's options (none by default: the paper's FLC).
    #[serde(skip_serializing_if = "is_default")]
    pub flc: FlcConfig,
    /// A noisy sensor (off by default; docs/robustness.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor_noise: Option<SensorNoise>,
    /// A wrong position estimate (off by default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_noise: Option<PositionNoise>,
    /// Wind (off by default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<Wind>,
    /// How the FLC's memory believes a noisy sensor (`model = "paper"` by default).
    #[serde(skip_serializing_if = "is_default")]
    pub memory: MemoryConfig,
    /// A wrong a-priori map for the optimal planner, whose flight is then judged (off by
    /// default: the optimal is the unjudged reference).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map_error: Option<MapError>,
    /// Moving obstacles added to every generated environment (off by default; docs/moving.md).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moving: Option<MovingConfig>,
}

/// `[flc]`: options of the FLC adapter beyond the paper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct FlcConfig {
    /// The least speed the FLC commands (m/s, within `[v_min, v_max]`), for flights in wind
    /// (docs/robustness.md). Absent: the paper's speeds, "very slow" included.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_floor_mps: Option<f64>,
    /// What the obstacle inputs read: the memory map in view (`"memory"`, the paper's) or the
    /// boundary cells in view this step (`"view"`: no memory, no redefinition).
    #[serde(skip_serializing_if = "is_default")]
    pub obstacles: FlcObstacles,
}

/// `[flc] obstacles`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FlcObstacles {
    /// The memory map with redefinition (the paper's).
    #[default]
    Memory,
    /// The cells in view now.
    View,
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
        self.orca.validate()?;
        self.flc_route.validate()?;
        if let Some(f) = self.flc.speed_floor_mps
            && !(f.is_finite() && f >= 0.0 && f <= self.uav.v_max)
        {
            return Err(StudyError::Config(format!(
                "flc: speed_floor_mps must lie within [0, v_max] = [0, {}], got {f}",
                self.uav.v_max
            )));
        }
        require_positive("follower", &[("lookahead_m", self.follower.lookahead_m)])?;
        self.uncertainty().validate()?;
        if let Some(m) = &self.map_error {
            m.validate()?;
        }
        if let Some(m) = &self.moving {
            m.validate()?;
        }
        Ok(())
    }

    /// Environment `seed` of `density`, with the threats of `[moving]` when it is on.
    pub fn generate(&self, density: Density, seed: u64) -> Result<Generated, StudyError> {
        let mut g = generate(density, seed, &self.generator, &self.uav)?;
        if let Some(m) = &self.moving {
            g.scenario.moving = m.draw(&g.scenario, density, seed)?;
            g.scenario.validate()?;
        }
        Ok(g)
    }

    /// The uncertainty models of every flight.
    pub fn uncertainty(&self) -> Uncertainty {
        Uncertainty {
            sensor_noise: self.sensor_noise,
            position_noise: self.position_noise,
            wind: self.wind,
            memory: self.memory,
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
        Ok(FlcPlanner::new(engine)?
            .with_route(self.flc_route)?
            .with_speed_floor(self.flc.speed_floor_mps)
            .with_view_only(self.flc.obstacles == FlcObstacles::View)?)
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
    /// Every environment of the spec as `(density, index)`, density by density.
    pub fn environments(&self) -> impl Iterator<Item = (Density, u64)> + '_ {
        let indices = self.first..self.first + self.runs as u64;
        self.densities
            .iter()
            .flat_map(move |&d| indices.clone().map(move |i| (d, i)))
    }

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

/// Generates environment `index` of `density` and flies every planner on it.
pub fn run_environment(
    spec: &StudySpec,
    planners: &Planners,
    density: Density,
    index: u64,
) -> Result<Vec<RunRow>, StudyError> {
    let cfg = planners.config();
    let seed = env_seed(spec.seed, density, index);
    let g = cfg.generate(density, seed)?;
    let route = optimal_path(&g.scenario).ok();
    let problem = problem_of(cfg, &g.scenario, &g.world, route.as_ref(), seed);
    let key = EnvKey {
        density,
        env_index: index,
        env_seed: seed,
    };
    Ok(Row::of_problem(
        key,
        planners.fly_problem(&problem, &spec.planners)?,
    ))
}

/// The problem every planner flies on a generated environment of seed `seed`.
pub(crate) fn problem_of<'a>(
    cfg: &'a StudyConfig,
    scenario: &'a Scenario,
    world: &'a World,
    route: Option<&'a OptimalPath>,
    seed: u64,
) -> Problem<'a> {
    Problem {
        scenario,
        world,
        route,
        map_error: cfg.map_error.as_ref(),
        seed,
        area: world.obstacle_area_frac,
        moving: cfg.moving.is_some(),
    }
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
    let jobs: Vec<(Density, u64)> = spec.environments().filter(|k| !skip.contains(k)).collect();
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
