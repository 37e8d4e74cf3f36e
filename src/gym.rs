//! A batch of learning environments over the study's worlds (`fuzzypilot.gym`,
//! docs/learning.md): environment `j` of a batch of `n` flies the study's environments
//! `j, j + n, j + 2n, ...` of one density and master seed, byte for byte, under the study's
//! config and judged by the study's rules. A step takes one action per environment (heading
//! change and speed, each in [-1, 1]) and writes observations, rewards and episode ends into
//! the caller's buffers; an environment whose episode ended resets at once (same-step
//! autoreset) and reports its final observation.

use fuzzypilot_sim::math::wrap_angle;
use fuzzypilot_sim::{
    Command, Density, Flight, FlightConfig, Inputs, Observation, Outcome, Planner, SensorNeeds,
    UavParams, World, env_seed,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use fuzzypilot_baselines::optimal_path;

use crate::error::StudyError;
use crate::planners::{PlannerKind, Planners, optimality};
use crate::rows::{EnvKey, Flown, Row, RunRow};
use crate::study::StudyConfig;

/// The values of the `"paper"` observation, in order: the FLC's four inputs, then the speed
/// (m/s) and the heading (deg).
pub const PAPER_OBSERVATION: [&str; 6] = [
    "obstacle_distance",
    "obstacle_angle",
    "target_distance",
    "target_angle",
    "speed_mps",
    "heading_deg",
];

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

type Owned = Flight<fuzzypilot_sim::Scenario, World>;

/// One environment of the batch: its flight, and what it reads from the flight's
/// observations (apart, so that an observation, which borrows the flight, can be read).
struct Slot {
    flight: Owned,
    env_index: u64,
    reader: Reader,
    /// Scoring: the environment's seed, optimal route length and obstacle area.
    score: Option<(u64, Option<f64>, f64)>,
}

struct Reader {
    inputs: Inputs,
    features: [f64; 6],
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
    slots: Vec<Slot>,
    flight: FlightConfig,
    uav: UavParams,
    /// Keep each ended episode's row (`fuzzypilot.gym.evaluate`).
    scoring: bool,
    rows: Vec<RunRow>,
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

impl Reader {
    /// Reads an observation into the features (and the expert's action).
    fn read(&mut self, obs: &Observation<'_>) {
        let mut x = [0.0; 4];
        let d = (obs.target - obs.state.pos).norm();
        self.inputs.fill(obs, obs.target, d, &mut x);
        let s = obs.state;
        self.features = [
            x[0],
            x[1],
            x[2],
            x[3],
            s.speed,
            wrap_angle(s.heading).to_degrees(),
        ];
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
        reward: RewardWeights,
        expert: Option<PlannerKind>,
    ) -> Result<NavBatch, StudyError> {
        if n == 0 {
            return Err(StudyError::Options("num_envs must be at least 1".into()));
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
            slots: Vec::with_capacity(n),
            flight,
            uav: cfg.uav,
            scoring: false,
            rows: Vec::new(),
        };
        for j in 0..n {
            let slot = b.episode(j as u64)?;
            b.slots.push(slot);
        }
        Ok(b)
    }

    /// Starts the episode of study environment `index`.
    fn episode(&self, index: u64) -> Result<Slot, StudyError> {
        let cfg = self.planners.config();
        let seed = env_seed(self.seed, self.density, index);
        let g = cfg.generate(self.density, seed)?;
        let far = g.scenario.uav.r_s * 2.0;
        let score = self.scoring.then(|| {
            let d_o = optimal_path(&g.scenario).ok().map(|o| o.length);
            (seed, d_o, g.world.obstacle_area_frac)
        });
        let expert = match self.expert {
            Some(k) => Some(self.planners.local(k)?),
            None => None,
        };
        let needs = SensorNeeds {
            memory: true,
            visible: expert.as_ref().is_some_and(|e| e.needs().visible),
        };
        let flight = Flight::start(
            g.scenario,
            g.world,
            needs,
            true,
            &self.flight,
            &cfg.uncertainty(),
            seed,
        )?;
        let mut slot = Slot {
            flight,
            env_index: index,
            reader: Reader {
                inputs: Inputs::new([
                    ("obstacle_distance", far),
                    ("obstacle_angle", 0.0),
                    ("target_distance", 0.0),
                    ("target_angle", 0.0),
                ])?,
                features: [0.0; 6],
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
        PAPER_OBSERVATION.len()
    }

    /// The observation space's bounds, per value: `(low, high)`.
    pub fn obs_bounds(&self) -> Vec<(f64, f64)> {
        let p = &self.uav;
        let w = self.planners.config().generator.world;
        vec![
            (0.0, 2.0 * p.r_s),
            (-p.fov_half_deg, p.fov_half_deg),
            (0.0, w.width_m.hypot(w.height_m)),
            (-180.0, 180.0),
            (p.v_min, p.v_max),
            (-180.0, 180.0),
        ]
    }

    /// Restarts every environment from the study's environment `j` (a new master seed when
    /// given) and writes the first observations.
    pub fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), StudyError> {
        if obs.len() != 6 * self.n {
            return Err(StudyError::Options(format!(
                "`obs` must hold {} values for {} environments, got {}",
                6 * self.n,
                self.n,
                obs.len()
            )));
        }
        if let Some(s) = seed {
            self.seed = s;
        }
        let slots: Result<Vec<Slot>, StudyError> =
            (0..self.n).map(|j| self.episode(j as u64)).collect();
        self.slots = slots?;
        self.write_obs(obs);
        Ok(())
    }

    fn write_obs(&self, obs: &mut [f64]) {
        for (o, s) in obs.chunks_mut(6).zip(&self.slots) {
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
        let n = self.n;
        for (name, len, want) in [
            ("obs", obs.len(), 6 * n),
            ("final_obs", final_obs.len(), 6 * n),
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
        let (w, p) = (self.reward, self.uav);
        // The slots step apart from the batch, so that an ended episode's next one can be
        // generated in the same (parallel) pass.
        let mut slots = std::mem::take(&mut self.slots);
        let this = &*self;
        type Stepped = Result<(f64, StepEnd, Option<[f64; 6]>, Option<RunRow>), StudyError>;
        let work = |(j, slot): (usize, &mut Slot)| -> Stepped {
            let st = *slot.flight.state();
            let before = (slot.reader.target - st.pos).norm();
            slot.flight.act(action_to_command(
                [actions[2 * j], actions[2 * j + 1]],
                st.heading,
                &p,
            ));
            let now = *slot.flight.state();
            let mut r = w.progress * (before - (slot.reader.target - now.pos).norm())
                - w.effort * now.turn_rate * now.turn_rate * p.dt;
            match slot.flight.observe() {
                Some(o) => {
                    slot.reader.read(&o);
                    let end = StepEnd {
                        env_index: slot.env_index,
                        ..StepEnd::default()
                    };
                    Ok((r, end, None, None))
                }
                None => {
                    let outcome = slot
                        .flight
                        .outcome()
                        .expect("an ended flight has its outcome");
                    r += match outcome {
                        Outcome::Reached => w.reached,
                        Outcome::Collision => w.collision,
                        _ => 0.0,
                    };
                    // The final observation: the last sensed one, with the vehicle's own
                    // state and the target's distance and bearing brought up to date.
                    let f = &mut slot.reader.features;
                    let v = slot.reader.target - now.pos;
                    f[2] = v.norm();
                    f[3] = wrap_angle(v.y.atan2(v.x) - now.heading).to_degrees();
                    f[4] = now.speed;
                    f[5] = wrap_angle(now.heading).to_degrees();
                    let terminated = matches!(outcome, Outcome::Reached | Outcome::Collision);
                    let end = StepEnd {
                        terminated,
                        truncated: !terminated,
                        outcome: Some(outcome),
                        env_index: slot.env_index,
                    };
                    let last = *f;
                    let next = this.episode(slot.env_index + this.n as u64)?;
                    let old = std::mem::replace(slot, next);
                    Ok((r, end, Some(last), this.row(old)))
                }
            }
        };
        let results: Vec<Stepped> = if self.n >= 64 {
            slots.par_iter_mut().enumerate().map(work).collect()
        } else {
            slots.iter_mut().enumerate().map(work).collect()
        };
        self.slots = slots;
        for (j, res) in results.into_iter().enumerate() {
            let (r, e, last, row) = res?;
            self.rows.extend(row);
            reward[j] = r;
            ends[j] = e;
            if let Some(f) = last {
                final_obs[6 * j..6 * j + 6].copy_from_slice(&f);
            }
        }
        self.write_obs(obs);
        Ok(())
    }
}
