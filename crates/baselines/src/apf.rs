//! The artificial potential field planner (paper 5.2).
//!
//! Attractive potential `U_a = k_att d² / 2` in the distance `d` to the target; repulsive
//! potential `U_r = k_rep (rho0 - rho)² / 2` for every sensed boundary cell at distance
//! `rho < rho0` (the paper's parabolic potentials). The heading command is the direction of the
//! total force `-grad(U_a + U_r)`; the speed command falls linearly from `v_max` (nothing within
//! `rho0`) to `v_min` (an obstacle at zero distance). It uses the same sensor, vehicle and step
//! as the FLC, and no memory: only what is in view now.

use fuzzypilot_sim::math::Vec2;
use fuzzypilot_sim::{Command, Observation, Planner, SensorNeeds, SimError, require_positive};
use serde::{Deserialize, Serialize};

/// APF gains. The defaults come from the sweep of `examples/tune_apf.rs` over 90 tuning
/// environments (master seed 1000, disjoint from the study's): failures fall from 55/90 at
/// k_rep = 1 to a plateau of 22-24/90 from k_rep = 20 up; we take k_rep = 100, rho0 = 30 m
/// inside the plateau rather than its noisy minimum (docs/baselines.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApfConfig {
    /// Attractive gain (1/s² per metre of distance; only its ratio to `k_rep` matters).
    pub k_att: f64,
    /// Repulsive gain per sensed cell.
    pub k_rep: f64,
    /// Influence distance of obstacles (m), at most the sensing range.
    pub rho0_m: f64,
}

impl Default for ApfConfig {
    fn default() -> Self {
        ApfConfig {
            k_att: 1.0,
            k_rep: 100.0,
            rho0_m: 30.0,
        }
    }
}

impl ApfConfig {
    /// Checks the gains.
    pub fn validate(&self) -> Result<(), SimError> {
        require_positive(
            "apf",
            &[
                ("k_att", self.k_att),
                ("k_rep", self.k_rep),
                ("rho0_m", self.rho0_m),
            ],
        )
    }
}

/// The APF planner.
#[derive(Debug, Clone)]
pub struct ApfPlanner {
    cfg: ApfConfig,
}

impl ApfPlanner {
    /// A planner with the given gains.
    pub fn new(cfg: ApfConfig) -> Result<Self, SimError> {
        cfg.validate()?;
        Ok(ApfPlanner { cfg })
    }

    /// The total force at the observation.
    pub fn force(&self, obs: &Observation<'_>) -> (Vec2, f64) {
        let pos = obs.state.pos;
        let mut f = (obs.target - pos) * self.cfg.k_att;
        let rho0 = self.cfg.rho0_m.min(obs.params.r_s);
        let mut nearest = f64::INFINITY;
        for p in obs.visible {
            let v = pos - p;
            let rho = v.norm();
            if rho < rho0 && rho > 0.0 {
                f += v * (self.cfg.k_rep * (rho0 - rho) / rho);
                nearest = nearest.min(rho);
            }
        }
        (f, nearest)
    }
}

impl Planner for ApfPlanner {
    fn name(&self) -> &str {
        "apf"
    }

    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: false,
            visible: true,
        }
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let (f, nearest) = self.force(obs);
        let p = obs.params;
        let rho0 = self.cfg.rho0_m.min(p.r_s);
        let frac = if nearest.is_finite() {
            (nearest / rho0).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let heading = if f.norm() > 0.0 {
            f.y.atan2(f.x)
        } else {
            obs.state.heading
        };
        Command {
            speed: p.v_min + (p.v_max - p.v_min) * frac,
            heading,
        }
    }
}
