//! A study's environments generated once and flown many times: a tuner scores hundreds of
//! controllers on the same worlds, and generating them (draws, reachability, the optimal route)
//! is a third of each score's time.

use fuzzypilot_baselines::{OptimalPath, optimal_path};
use fuzzypilot_sim::{Density, Generated, GeneratorConfig, MovingConfig, UavParams, env_seed};
use rayon::prelude::*;

use crate::error::StudyError;
use crate::planners::{PlannerKind, Planners};
use crate::rows::{EnvKey, Row, RunRow, sort_rows};
use crate::study::{StudyConfig, StudySpec, problem_of};

/// One environment with its grid and optimal route (`None`: no route exists). The grid is
/// held, about 2.3 MB on the default 3500 m map (2 GB for the default study's 900): building it
/// again for each flight costs about 5 ms, as much as a tenth of an FLC study's time.
struct Prepared {
    key: EnvKey,
    generated: Generated,
    route: Option<OptimalPath>,
}

/// The config sections that decide a world; a flight config must agree on them.
#[derive(Debug, Clone, PartialEq)]
struct WorldSections {
    generator: GeneratorConfig,
    uav: UavParams,
    moving: Option<MovingConfig>,
}

impl WorldSections {
    fn of(cfg: &StudyConfig) -> WorldSections {
        WorldSections {
            generator: cfg.generator.clone(),
            uav: cfg.uav,
            moving: cfg.moving,
        }
    }
}

/// The environments of a study (`runs` per density from `first`, master seed `seed`), each with
/// its optimal route, held in memory. [`Environments::fly`] gives the rows
/// [`run_study`](crate::run_study) gives for the same spec and config, byte for byte.
///
/// ```
/// use fuzzypilot::{Environments, PlannerKind, StudyConfig, StudySpec, run_study};
/// use fuzzypilot_sim::Density;
/// let spec = StudySpec { runs: 2, densities: vec![Density::Simple], planners: vec![PlannerKind::Optimal], seed: 1, first: 0 };
/// let cfg = StudyConfig::default();
/// let envs = Environments::generate(&spec, &cfg).unwrap();
/// let once = run_study(&spec, &cfg, &Default::default(), |_| Ok(())).unwrap();
/// assert_eq!(envs.fly(&cfg, &spec.planners).unwrap(), once);
/// ```
pub struct Environments {
    sections: WorldSections,
    envs: Vec<Prepared>,
}

impl Environments {
    /// Generates every environment of `spec` under `cfg`'s world sections, on the current
    /// rayon pool. `spec.planners` is not used.
    pub fn generate(spec: &StudySpec, cfg: &StudyConfig) -> Result<Environments, StudyError> {
        spec.validate()?;
        cfg.validate()?;
        let jobs: Vec<(Density, u64)> = spec.environments().collect();
        let envs = jobs
            .par_iter()
            .map(|&(density, index)| {
                let seed = env_seed(spec.seed, density, index);
                let generated = cfg.generate(density, seed)?;
                let route = optimal_path(&generated.scenario).ok();
                Ok(Prepared {
                    key: EnvKey {
                        density,
                        env_index: index,
                        env_seed: seed,
                    },
                    generated,
                    route,
                })
            })
            .collect::<Result<Vec<_>, StudyError>>()?;
        Ok(Environments {
            sections: WorldSections::of(cfg),
            envs,
        })
    }

    /// How many environments are held.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Whether none are (never, from [`Environments::generate`]).
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Flies `planners` on every environment under `cfg` (on the current rayon pool), rows
    /// sorted as the study sorts them. `cfg` may change anything but what decides a world:
    /// a different `[generator]`, `[uav]` or `[moving]` is an error naming the section.
    pub fn fly(
        &self,
        cfg: &StudyConfig,
        planners: &[PlannerKind],
    ) -> Result<Vec<RunRow>, StudyError> {
        let now = WorldSections::of(cfg);
        for (name, same) in [
            ("[generator]", now.generator == self.sections.generator),
            ("[uav]", now.uav == self.sections.uav),
            ("[moving]", now.moving == self.sections.moving),
        ] {
            if !same {
                return Err(StudyError::Options(format!(
                    "the config's {name} differs from the one these environments were \
                     generated with; generate them again"
                )));
            }
        }
        if planners.is_empty() {
            return Err(StudyError::Options("at least one planner is needed".into()));
        }
        let flyers = Planners::new(cfg)?;
        let per_env = self
            .envs
            .par_iter()
            .map(|p| {
                let g = &p.generated;
                let problem =
                    problem_of(cfg, &g.scenario, &g.world, p.route.as_ref(), p.key.env_seed);
                Ok(Row::of_problem(
                    p.key.clone(),
                    flyers.fly_problem(&problem, planners)?,
                ))
            })
            .collect::<Result<Vec<_>, StudyError>>()?;
        let mut rows: Vec<RunRow> = per_env.into_iter().flatten().collect();
        sort_rows(&mut rows);
        Ok(rows)
    }
}
