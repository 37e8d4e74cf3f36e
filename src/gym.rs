//! A batch of learning environments over the study's worlds (`fuzzypilot.gym`,
//! docs/learning.md): environment `j` of a batch of `n` flies the study's environments
//! `j, j + n, j + 2n, ...` of one density and master seed, byte for byte, under the study's
//! config and judged by the study's rules. A step takes one action per environment (heading
//! change and speed, each in [-1, 1]) and writes observations, rewards and episode ends into
//! the caller's buffers; an environment whose episode ended resets at once (same-step
//! autoreset) and reports its final observation. With a pool of `M`
//! ([`NavBatch::pooled`]), episode `k` flies study environment `k mod M`, generated once.

use fuzzypilot_sim::math::wrap_angle;
use fuzzypilot_sim::{
    Command, Density, Flight, FlightConfig, Inputs, Observation, Outcome, Planner, Scenario,
    SensorNeeds, UavParams, World, env_seed,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use smallvec::SmallVec;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

use fuzzypilot_baselines::optimal_path;

use crate::error::StudyError;
use crate::planners::{PlannerKind, Planners, optimality};
use crate::rows::{EnvKey, Flown, Row, RunRow};
use crate::study::StudyConfig;

mod lanes;
mod pacing;
use lanes::Lanes;
use pacing::Pacer;
pub use pacing::Stepping;

/// An observation, chosen by name. Every kind ends with the target's distance (m) and
/// bearing (deg), the speed (m/s) and the heading (deg).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObservationKind {
    /// `"paper"`: the nearest remembered obstacle cell in view (distance, bearing) first.
    Paper,
    /// `"rays:K"`: `K` rays evenly over the sensor's field of view, right to left, each the
    /// distance to the first remembered obstacle cell it meets (a cell is met when the ray
    /// passes within its half-diagonal), `r_s` when none.
    Rays(usize),
    /// `"patch:R"`: the `(2R + 1)²` cells of the memory map around the vehicle's cell, map
    /// axes, row by row from the lowest y and x: 1 for a remembered obstacle (or off the map),
    /// else 0.
    Patch(usize),
}

impl ObservationKind {
    /// Parses `paper`, `rays:K` (2 <= K <= 360) or `patch:R` (1 <= R <= 32).
    pub fn parse(s: &str) -> Result<ObservationKind, StudyError> {
        let bad = || {
            StudyError::Options(format!(
                "unknown observation `{s}` (known: paper, rays:K with 2 <= K <= 360, patch:R with 1 <= R <= 32)"
            ))
        };
        match s.split_once(':') {
            None if s == "paper" => Ok(ObservationKind::Paper),
            Some(("rays", k)) => match k.parse::<usize>() {
                Ok(k) if (2..=360).contains(&k) => Ok(ObservationKind::Rays(k)),
                _ => Err(bad()),
            },
            Some(("patch", r)) => match r.parse::<usize>() {
                Ok(r) if (1..=32).contains(&r) => Ok(ObservationKind::Patch(r)),
                _ => Err(bad()),
            },
            _ => Err(bad()),
        }
    }

    /// Values per observation.
    pub fn len(self) -> usize {
        match self {
            ObservationKind::Paper => 6,
            ObservationKind::Rays(k) => k + 4,
            ObservationKind::Patch(r) => (2 * r + 1) * (2 * r + 1) + 4,
        }
    }

    /// Always false (an observation has values).
    pub fn is_empty(self) -> bool {
        false
    }
}

/// The reward's weights (docs/learning.md): per step, `progress` times the metres gained on
/// the target, minus `effort` times ω² dt; at the end, `reached` or `collision` once.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardWeights {
    /// Per metre gained towards the current target.
    pub progress: f64,
    /// Per (rad/s)² s of turning.
    pub effort: f64,
    /// On reaching the last target.
    pub reached: f64,
    /// On a collision (usually negative).
    pub collision: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        RewardWeights {
            progress: 0.01,
            effort: 0.1,
            reached: 10.0,
            collision: -10.0,
        }
    }
}

/// What one environment's step ended in.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepEnd {
    /// The episode ended with a target reached or a collision.
    pub terminated: bool,
    /// The episode ended by the time limit or the stuck rule.
    pub truncated: bool,
    /// How it ended (when it did).
    pub outcome: Option<Outcome>,
    /// The study environment the episode flew.
    pub env_index: u64,
}

type Owned = Flight<Arc<Scenario>, Arc<World>>;

/// A generated environment, shared by every episode that flies it (a pool's); None when
/// its generation failed.
type Shared = Option<(Arc<Scenario>, Arc<World>)>;

/// One environment of the batch: its flight, and what it reads from the flight's
/// observations (apart, so that an observation, which borrows the flight, can be read).
struct Slot {
    flight: Owned,
    /// The episode's place in the environment's sequence (`j`, `j + n`, ...).
    episode: u64,
    env_index: u64,
    reader: Reader,
    /// Scoring: the environment's seed, optimal route length and obstacle area.
    score: Option<(u64, Option<f64>, f64)>,
}

struct Reader {
    kind: ObservationKind,
    inputs: Inputs,
    features: Vec<f64>,
    target: fuzzypilot_sim::math::Point,
    expert: Option<Box<dyn Planner + Send + Sync>>,
    expert_action: [f64; 2],
}

/// A batch of environments.
pub struct NavBatch {
    planners: Planners,
    density: Density,
    seed: u64,
    n: usize,
    reward: RewardWeights,
    expert: Option<PlannerKind>,
    observation: ObservationKind,
    /// Boxed, so that a step hands them to its lanes and back by pointer (a slot is 1.7 kB).
    #[allow(clippy::vec_box)]
    slots: Vec<Box<Slot>>,
    flight: FlightConfig,
    uav: UavParams,
    /// Keep each ended episode's row (`fuzzypilot.gym.evaluate`).
    scoring: bool,
    rows: Vec<RunRow>,
    /// With a pool of `M` environments, episode `k` flies study environment `k mod M`,
    /// generated once: `pool[k mod M]`, filled on first use. Empty without a pool.
    pool: Vec<OnceLock<Shared>>,
    /// Environments generated so far (the cost a pool saves).
    generated: AtomicU64,
    /// Serial or parallel steps (`pacing`).
    pacer: Pacer,
    /// The helper threads of parallel steps (`lanes`).
    lanes: Lanes<StepCtx, Item, Stepped>,
}

/// What every environment's step reads: the reward's weights and the vehicle.
type StepCtx = (RewardWeights, UavParams);
/// An environment and its action, as a step's lanes take it.
type Item = (Box<Slot>, [f64; 2]);
/// One environment's step: its reward, its end, and its observation (the final one when it
/// ended) when that fits inline (empty otherwise: the caller reads the slot's).
type Stepped = (f64, StepEnd, Carried);

/// An observation carried back from a step's lane in its result, when it holds at most
/// [`CARRIED`] values (the `"paper"` observation holds 6). The calling thread then reads the
/// results in order rather than each slot's feature vector: at N = 1024 half of those were
/// in the other core's cache, two dependent misses an environment.
type Carried = SmallVec<[f64; CARRIED]>;
const CARRIED: usize = 8;

/// The features of `r`, carried when they fit (see [`Carried`]).
fn carried(r: &Reader) -> Carried {
    match r.features.len() <= CARRIED {
        true => SmallVec::from_slice(&r.features),
        false => SmallVec::new(),
    }
}

/// Steps one environment with its action (the same whichever lane runs it).
fn step_slot(&(w, p): &StepCtx, (slot, action): &mut Item) -> Stepped {
    let st = *slot.flight.state();
    let before = (slot.reader.target - st.pos).norm();
    slot.flight.act(action_to_command(*action, st.heading, &p));
    let now = *slot.flight.state();
    let mut r = w.progress * (before - (slot.reader.target - now.pos).norm())
        - w.effort * now.turn_rate * now.turn_rate * p.dt;
    let mut end = StepEnd {
        env_index: slot.env_index,
        ..StepEnd::default()
    };
    if let Some(o) = slot.flight.observe() {
        slot.reader.read(&o);
        return (r, end, carried(&slot.reader));
    }
    let outcome = slot
        .flight
        .outcome()
        .expect("an ended flight has its outcome");
    r += match outcome {
        Outcome::Reached => w.reached,
        Outcome::Collision => w.collision,
        _ => 0.0,
    };
    // The final observation: the last sensed one, with the vehicle's own state and the
    // target's distance and bearing brought up to date.
    let f = &mut slot.reader.features;
    let v = slot.reader.target - now.pos;
    let l = f.len();
    f[l - 4] = v.norm();
    f[l - 3] = wrap_angle(v.y.atan2(v.x) - now.heading).to_degrees();
    f[l - 2] = now.speed;
    f[l - 1] = wrap_angle(now.heading).to_degrees();
    end.terminated = matches!(outcome, Outcome::Reached | Outcome::Collision);
    end.truncated = !end.terminated;
    end.outcome = Some(outcome);
    (r, end, carried(&slot.reader))
}

fn action_to_command(a: [f64; 2], heading: f64, p: &UavParams) -> Command {
    let (h, v) = (a[0].clamp(-1.0, 1.0), a[1].clamp(-1.0, 1.0));
    Command {
        heading: heading + h * p.theta_max_deg.to_radians(),
        speed: p.v_min + 0.5 * (v + 1.0) * (p.v_max - p.v_min),
    }
}

fn command_to_action(c: Command, heading: f64, p: &UavParams) -> [f64; 2] {
    let h = wrap_angle(c.heading - heading) / p.theta_max_deg.to_radians();
    let v = 2.0 * (c.speed - p.v_min) / (p.v_max - p.v_min) - 1.0;
    [h.clamp(-1.0, 1.0), v.clamp(-1.0, 1.0)]
}

/// The rays of a `"rays:K"` observation (see [`ObservationKind::Rays`]).
fn rays(obs: &Observation<'_>, out: &mut [f64]) {
    let p = obs.params;
    let (fov, k) = (p.fov_half_deg.to_radians(), out.len());
    let step = 2.0 * fov / (k - 1) as f64;
    let half = obs.bounds.cell_m * std::f64::consts::FRAC_1_SQRT_2;
    out.fill(p.r_s);
    let s = obs.state;
    obs.memory
        .for_each_in_view(s.pos, s.heading, p.r_s, fov, |_, d, bearing| {
            let a = if d > half {
                (half / d).asin()
            } else {
                std::f64::consts::FRAC_PI_2
            };
            let lo = ((bearing - a + fov) / step).ceil().max(0.0) as usize;
            let hi = ((bearing + a + fov) / step).floor();
            if hi < 0.0 {
                return;
            }
            for r in out.iter_mut().take((hi as usize).min(k - 1) + 1).skip(lo) {
                *r = r.min(d);
            }
        });
}

/// The cells of a `"patch:R"` observation (see [`ObservationKind::Patch`]).
fn patch(obs: &Observation<'_>, r: usize, out: &mut [f64]) {
    let cell = obs.bounds.cell_m;
    let (ci, cj) = (
        (obs.state.pos.x / cell).floor() as i64,
        (obs.state.pos.y / cell).floor() as i64,
    );
    let (w, h) = obs.bounds.cells();
    let r = r as i64;
    let mut k = 0;
    for j in cj - r..=cj + r {
        for i in ci - r..=ci + r {
            let off = i < 0 || j < 0 || i >= w as i64 || j >= h as i64;
            out[k] = if off || obs.memory.is_obstacle(i, j) {
                1.0
            } else {
                0.0
            };
            k += 1;
        }
    }
}

impl Reader {
    /// Reads an observation into the features (and the expert's action).
    fn read(&mut self, obs: &Observation<'_>) {
        let mut x = [0.0; 4];
        let d = (obs.target - obs.state.pos).norm();
        self.inputs.fill(obs, obs.target, d, &mut x);
        let s = obs.state;
        let n = self.features.len();
        match self.kind {
            ObservationKind::Paper => self.features[..2].copy_from_slice(&x[..2]),
            ObservationKind::Rays(k) => rays(obs, &mut self.features[..k]),
            ObservationKind::Patch(r) => patch(obs, r, &mut self.features[..n - 4]),
        }
        self.features[n - 4..].copy_from_slice(&[
            x[2],
            x[3],
            s.speed,
            wrap_angle(s.heading).to_degrees(),
        ]);
        self.target = obs.target;
        if let Some(e) = self.expert.as_mut() {
            self.expert_action = command_to_action(e.command(obs), s.heading, obs.params);
        }
    }
}

impl NavBatch {
    /// `n` environments of `density` from master seed `seed` under `cfg`, rewarded by
    /// `reward`, with the actions of the planner `expert` computed alongside when given.
    pub fn new(
        cfg: &StudyConfig,
        density: Density,
        seed: u64,
        n: usize,
        observation: ObservationKind,
        reward: RewardWeights,
        expert: Option<PlannerKind>,
    ) -> Result<NavBatch, StudyError> {
        NavBatch::pooled(cfg, density, seed, n, observation, reward, expert, None)
    }

    /// [`NavBatch::new`] over a pool of the study's first `pool` environments when given:
    /// episode `k` of the batch (`k = j, j + n, ...` for environment `j`) flies study
    /// environment `k mod pool`. Each is generated once, when first flown, and kept
    /// (about 2.3 MB a world on the default map), so that a reset costs no generation.
    #[allow(clippy::too_many_arguments)]
    pub fn pooled(
        cfg: &StudyConfig,
        density: Density,
        seed: u64,
        n: usize,
        observation: ObservationKind,
        reward: RewardWeights,
        expert: Option<PlannerKind>,
        pool: Option<usize>,
    ) -> Result<NavBatch, StudyError> {
        if n == 0 {
            return Err(StudyError::Options("num_envs must be at least 1".into()));
        }
        if pool == Some(0) {
            return Err(StudyError::Options(
                "pool must hold at least 1 environment (or be None: a new one every episode)"
                    .into(),
            ));
        }
        if expert == Some(PlannerKind::Optimal) {
            return Err(StudyError::Options(
                "the optimal reference is not an expert: it flies a route planned on the true map"
                    .into(),
            ));
        }
        for (k, v) in [
            ("progress", reward.progress),
            ("effort", reward.effort),
            ("reached", reward.reached),
            ("collision", reward.collision),
        ] {
            if !v.is_finite() {
                return Err(StudyError::Options(format!(
                    "reward weight `{k}` must be finite, got {v}"
                )));
            }
        }
        let planners = Planners::new(cfg)?;
        let flight = FlightConfig {
            record: false,
            ..cfg.flight
        };
        let mut b = NavBatch {
            planners,
            density,
            seed,
            n,
            reward,
            expert,
            observation,
            slots: Vec::with_capacity(n),
            flight,
            uav: cfg.uav,
            scoring: false,
            rows: Vec::new(),
            pool: (0..pool.unwrap_or(0)).map(|_| OnceLock::new()).collect(),
            generated: AtomicU64::new(0),
            pacer: Pacer::default(),
            lanes: Lanes::new(step_slot),
        };
        b.slots = b.first_episodes()?;
        Ok(b)
    }

    /// Every environment's first episode, generated in parallel (each is a function of its
    /// index alone, so the order of the work does not matter).
    #[allow(clippy::vec_box)]
    fn first_episodes(&self) -> Result<Vec<Box<Slot>>, StudyError> {
        (0..self.n as u64)
            .into_par_iter()
            .map(|j| self.episode(j).map(Box::new))
            .collect()
    }

    /// The study environment of episode `k`, with its scenario and world: from the pool
    /// (generated on first use) or generated now.
    fn environment(&self, k: u64) -> Result<(u64, Arc<Scenario>, Arc<World>), StudyError> {
        let generate = |index: u64| {
            let g = self
                .planners
                .config()
                .generate(self.density, env_seed(self.seed, self.density, index))?;
            self.generated.fetch_add(1, Ordering::Relaxed);
            Ok::<_, StudyError>((Arc::new(g.scenario), Arc::new(g.world)))
        };
        if self.pool.is_empty() {
            let (s, w) = generate(k)?;
            return Ok((k, s, w));
        }
        let index = k % self.pool.len() as u64;
        // Once: a thread that needs an environment another is generating waits for it
        // (generation starts no parallel work of its own, so the wait cannot deadlock).
        match self.pool[index as usize].get_or_init(|| generate(index).ok()) {
            Some((s, w)) => Ok((index, s.clone(), w.clone())),
            // A generation that failed fails the same way again: its error.
            None => generate(index).map(|(s, w)| (index, s, w)),
        }
    }

    /// Whether starting episode `k` generates a world (always without a pool).
    fn generates(&self, k: u64) -> bool {
        self.pool.is_empty()
            || self.pool[(k % self.pool.len() as u64) as usize]
                .get()
                .is_none()
    }

    /// Starts episode `k`: study environment `k`, or `k mod pool`.
    fn episode(&self, k: u64) -> Result<Slot, StudyError> {
        let cfg = self.planners.config();
        let (index, scenario, world) = self.environment(k)?;
        let seed = env_seed(self.seed, self.density, index);
        let far = scenario.uav.r_s * 2.0;
        let score = self.scoring.then(|| {
            let d_o = optimal_path(&scenario).ok().map(|o| o.length);
            (seed, d_o, world.obstacle_area_frac)
        });
        let expert = match self.expert {
            Some(k) => Some(self.planners.local(k)?),
            None => None,
        };
        let needs = SensorNeeds {
            memory: true,
            visible: expert.as_ref().is_some_and(|e| e.needs().visible),
        };
        let mut flight = Flight::start(
            scenario,
            world,
            needs,
            true,
            &self.flight,
            &cfg.uncertainty(),
            seed,
        )?;
        // Only the expert reads the visible list: as far as it reads it (as `fly_uncertain`).
        if let Some(e) = &expert {
            flight.visible_within(e.visible_within());
        }
        let mut slot = Slot {
            flight,
            episode: k,
            env_index: index,
            reader: Reader {
                kind: self.observation,
                inputs: Inputs::new([
                    ("obstacle_distance", far),
                    ("obstacle_angle", 0.0),
                    ("target_distance", 0.0),
                    ("target_angle", 0.0),
                ])?,
                features: vec![0.0; self.observation.len()],
                target: Default::default(),
                expert,
                expert_action: [0.0; 2],
            },
            score,
        };
        // A flight always has a first observation: the generator keeps the start off the
        // targets.
        let obs = slot.flight.observe().ok_or_else(|| {
            StudyError::Options(format!("environment {index} ended before its first step"))
        })?;
        slot.reader.read(&obs);
        Ok(slot)
    }

    /// Keeps each ended episode's row from now on (the study's row, planner `policy`), from a
    /// restart of every environment.
    pub fn score(&mut self, obs: &mut [f64]) -> Result<(), StudyError> {
        self.scoring = true;
        self.rows.clear();
        self.reset(None, obs)
    }

    /// The rows of the episodes ended so far.
    pub fn rows(&self) -> &[RunRow] {
        &self.rows
    }

    /// The rows of the episodes ended so far (taken).
    pub fn take_rows(&mut self) -> Vec<RunRow> {
        std::mem::take(&mut self.rows)
    }

    /// An ended episode's row, when scoring.
    fn row(&self, old: Slot) -> Option<RunRow> {
        let (env_seed, d_o, area) = old.score?;
        let (r, _) = old.flight.finish("policy");
        let cfg = self.planners.config();
        let optimality = match d_o {
            Some(d) if r.outcome == Outcome::Reached => {
                Some(optimality(r.distance_m, d, cfg.flight.target_radius_m))
            }
            _ => None,
        };
        Some(Row {
            key: EnvKey {
                density: self.density,
                env_index: old.env_index,
                env_seed,
            },
            planner: PlannerKind::Policy,
            flight: Flown {
                outcome: r.outcome,
                distance_m: r.distance_m,
                control_effort: r.control_effort,
                optimal_length_m: d_o,
                optimality,
                obstacle_area_frac: area,
                steps: r.steps,
                time_s: r.time_s,
                min_clearance_m: r.min_clearance_m,
                targets_reached: r.targets_reached,
                failure_mode: r.failure_mode,
                min_moving_clearance_m: r.min_moving_clearance_m,
                moving_columns: cfg.moving.is_some(),
            },
        })
    }

    /// How many environments the batch has generated (resets included): one per episode
    /// without a pool, at most the pool's size with one.
    pub fn generated(&self) -> u64 {
        self.generated.load(Ordering::Relaxed)
    }

    /// The study environment each environment's current episode flies, in order: what the
    /// last observations written belong to.
    pub fn env_indices(&self) -> impl ExactSizeIterator<Item = u64> + '_ {
        self.slots.iter().map(|s| s.env_index)
    }

    /// Sets how the batch steps its environments (adaptive by default). The rollouts are the
    /// same whichever way.
    pub fn set_stepping(&mut self, stepping: Stepping) {
        self.pacer.stepping = stepping;
    }

    /// The pool's size, when the episodes cycle through one.
    pub fn pool(&self) -> Option<usize> {
        (!self.pool.is_empty()).then_some(self.pool.len())
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false (a batch has at least one environment).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Values per observation.
    pub fn obs_len(&self) -> usize {
        self.observation.len()
    }

    /// The observation space's bounds, per value: `(low, high)`.
    pub fn obs_bounds(&self) -> Vec<(f64, f64)> {
        let p = &self.uav;
        let w = self.planners.config().generator.world;
        let mut b = match self.observation {
            ObservationKind::Paper => vec![(0.0, 2.0 * p.r_s), (-p.fov_half_deg, p.fov_half_deg)],
            ObservationKind::Rays(k) => vec![(0.0, p.r_s); k],
            ObservationKind::Patch(r) => vec![(0.0, 1.0); (2 * r + 1) * (2 * r + 1)],
        };
        b.extend([
            (0.0, w.width_m.hypot(w.height_m)),
            (-180.0, 180.0),
            (p.v_min, p.v_max),
            (-180.0, 180.0),
        ]);
        b
    }

    /// Restarts every environment from the study's environment `j` (a new master seed when
    /// given) and writes the first observations.
    pub fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), StudyError> {
        let m = self.observation.len();
        if obs.len() != m * self.n {
            return Err(StudyError::Options(format!(
                "`obs` must hold {} values for {} environments, got {}",
                m * self.n,
                self.n,
                obs.len()
            )));
        }
        if let Some(s) = seed
            && s != self.seed
        {
            self.seed = s;
            // Another master seed: other worlds.
            self.pool.iter_mut().for_each(|c| *c = OnceLock::new());
        }
        self.slots = self.first_episodes()?;
        self.write_obs(obs);
        Ok(())
    }

    fn write_obs(&self, obs: &mut [f64]) {
        for (o, s) in obs.chunks_mut(self.observation.len()).zip(&self.slots) {
            o.copy_from_slice(&s.reader.features);
        }
    }

    /// The experts' actions for the current observations (zeros without an expert).
    pub fn expert_actions(&self, out: &mut [f64]) {
        for (o, s) in out.chunks_mut(2).zip(&self.slots) {
            o.copy_from_slice(&s.reader.expert_action);
        }
    }

    /// One step of every environment with `actions` (`n` x 2, row-major). Writes the next
    /// observations, rewards and ends; an ended environment's final observation goes to
    /// `final_obs` and its next episode's first observation to `obs`.
    pub fn step(
        &mut self,
        actions: &[f64],
        obs: &mut [f64],
        final_obs: &mut [f64],
        reward: &mut [f64],
        ends: &mut [StepEnd],
    ) -> Result<(), StudyError> {
        let (n, m) = (self.n, self.observation.len());
        for (name, len, want) in [
            ("obs", obs.len(), m * n),
            ("final_obs", final_obs.len(), m * n),
            ("reward", reward.len(), n),
            ("ends", ends.len(), n),
        ] {
            if len != want {
                return Err(StudyError::Options(format!(
                    "`{name}` must hold {want} values for {n} environments, got {len}"
                )));
            }
        }
        if actions.len() != 2 * self.n {
            return Err(StudyError::Options(format!(
                "actions must have shape ({}, 2), got {} values",
                self.n,
                actions.len()
            )));
        }
        if let Some(k) = actions.iter().position(|a| !a.is_finite()) {
            return Err(StudyError::Options(format!(
                "action [{}, {}] is {} (actions must be finite numbers in [-1, 1])",
                k / 2,
                k % 2,
                actions[k]
            )));
        }
        // The slots step apart from the batch, so that the restarts below can read the batch
        // (its pool and planners) while they replace slots, and the pacer can be updated.
        let items: Vec<Item> = std::mem::take(&mut self.slots)
            .into_iter()
            .zip(actions.chunks_exact(2))
            .map(|(s, a)| (s, [a[0], a[1]]))
            .collect();
        let parallel = self.pacer.parallel(self.n);
        let ctx = (self.reward, self.uav);
        let t0 = Instant::now();
        let lanes = if parallel {
            rayon::current_num_threads()
        } else {
            1
        };
        let (items, results) = self.lanes.step(ctx, items, lanes);
        let mut slots: Vec<Box<Slot>> = items.into_iter().map(|(s, _)| s).collect();
        self.pacer.record(parallel, t0.elapsed());
        let mut ended = Vec::new();
        for (j, (r, e, f)) in results.into_iter().enumerate() {
            reward[j] = r;
            let done = e.outcome.is_some();
            ends[j] = e;
            let out = match done {
                true => &mut final_obs[m * j..m * (j + 1)],
                false => &mut obs[m * j..m * (j + 1)],
            };
            if f.is_empty() {
                out.copy_from_slice(&slots[j].reader.features);
            } else {
                out.copy_from_slice(&f);
            }
            if done {
                ended.push(j);
            }
        }
        let restarted = self.restart(&mut slots, &ended);
        self.slots = slots;
        restarted?;
        // The ended environments' next episodes begin here.
        for &j in &ended {
            obs[m * j..m * (j + 1)].copy_from_slice(&self.slots[j].reader.features);
        }
        Ok(())
    }

    /// Starts the next episode of each slot in `ended` (in order), keeping the ended
    /// episodes' rows when scoring. Generating a world costs milliseconds, far more than
    /// handing work to another thread, so two or more restarts that generate go in parallel.
    fn restart(&mut self, slots: &mut [Box<Slot>], ended: &[usize]) -> Result<(), StudyError> {
        let n = self.n as u64;
        let generating = ended
            .iter()
            .filter(|&&j| self.generates(slots[j].episode + n))
            .count();
        let next: Vec<Result<Slot, StudyError>> = if generating >= 2 {
            ended
                .par_iter()
                .map(|&j| self.episode(slots[j].episode + n))
                .collect()
        } else {
            ended
                .iter()
                .map(|&j| self.episode(slots[j].episode + n))
                .collect()
        };
        for (&j, s) in ended.iter().zip(next) {
            let old = std::mem::replace(&mut slots[j], Box::new(s?));
            let row = self.row(*old);
            self.rows.extend(row);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fuzzypilot_sim::{Scenario, Uncertainty};

    #[test]
    fn rays_measure_the_remembered_wall_ahead_and_nothing_beside() {
        let s = Scenario::from_json(
            r#"{"world": {"width_m": 1000, "height_m": 1000},
            "obstacles": [{"vertices": [[130, 400], [140, 400], [140, 600], [130, 600]]}],
            "start": {"x": 100, "y": 500, "heading_deg": 0}, "targets": [{"x": 900, "y": 500}]}"#,
        )
        .unwrap();
        let w = World::build(&s);
        let needs = SensorNeeds {
            memory: true,
            visible: false,
        };
        let cfg = FlightConfig::default();
        let mut f = Flight::start(&s, &w, needs, true, &cfg, &Uncertainty::default(), 0).unwrap();
        let obs = f.observe().unwrap();
        let mut r = [0.0; 5];
        rays(&obs, &mut r);
        // Right (-90°), -45°, ahead, 45°, left: the wall's face is at x = 130, its first cells'
        // centres at 130.5; at ±45° the ray meets it at 30.5 √2.
        assert_eq!(r[0], 50.0);
        assert_eq!(r[4], 50.0);
        assert!((r[2] - 30.5).abs() < 0.5, "{r:?}");
        assert!(
            (r[1] - 30.5 * 2f64.sqrt()).abs() < 1.0 && (r[3] - r[1]).abs() < 1e-9,
            "{r:?}"
        );
        assert_eq!(
            ObservationKind::parse("rays:5").unwrap(),
            ObservationKind::Rays(5)
        );
        assert!(
            ObservationKind::parse("rays:0").is_err()
                && ObservationKind::parse("patch:33").is_err()
        );
        // The patch of radius 40 cells around (100, 500) holds the wall's first column at
        // x = 130 (30 cells east) on the vehicle's row, and nothing west of the vehicle.
        let mut p = vec![0.0; 81 * 81];
        patch(&obs, 40, &mut p);
        let at = |di: i64, dj: i64| p[((dj + 40) * 81 + di + 40) as usize];
        assert_eq!(at(30, 0), 1.0);
        assert_eq!(at(29, 0), 0.0);
        assert!((-40..0).all(|di| at(di, 0) == 0.0));
        assert_eq!(ObservationKind::parse("patch:2").unwrap().len(), 25 + 4);
    }
}
