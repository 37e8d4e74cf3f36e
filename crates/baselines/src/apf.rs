//! The artificial potential field planner (paper 5.2).
//!
//! Attractive potential `U_a = k_att d² / 2` in the distance `d` to the target; repulsive
//! potential `U_r = k_rep (rho0 - rho)² / 2` for every sensed boundary cell at distance
//! `rho < rho0` (the paper's parabolic potentials). The heading command is the direction of the
//! total force `-grad(U_a + U_r)`; the speed command falls linearly from `v_max` (nothing within
//! `rho0`) to `v_min` (an obstacle at zero distance). It uses the same sensor, vehicle and step
//! as the FLC, and no memory: only what is in view now.
//!
//! Two opt-in readings (issue 26, docs/reproduction.md): `memory = true` reads the FLC's
//! memory map with its redefinition (the remembered cells in view, as the FLC reads them)
//! instead of the cells in view now; `repulsion = "nearest_per_obstacle"` takes the paper's
//! potential "in the distance to an object" literally: one term per obstacle, for its nearest
//! cell, where an obstacle is a group of cells that touch (8-neighbours), since the vehicle
//! knows cells, not polygons.

use fuzzypilot_sim::math::{Point, Vec2, floor};
use fuzzypilot_sim::{
    Command, Observation, Planner, SensorNeeds, SimError, is_default, require_positive,
};
use rustc_hash::FxHashMap;
use serde::{Deserialize, Serialize};

/// Which cells push the vehicle away (`[apf] repulsion`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Repulsion {
    /// Every cell within `rho0` (the study's default).
    #[default]
    Cells,
    /// The nearest cell of each obstacle (a group of touching cells) within `rho0`.
    NearestPerObstacle,
}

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
    /// Read the FLC's memory map (with `[memory] redefinition`) instead of the cells in view.
    #[serde(skip_serializing_if = "is_default")]
    pub memory: bool,
    /// Every cell, or the nearest cell per obstacle.
    #[serde(skip_serializing_if = "is_default")]
    pub repulsion: Repulsion,
}

impl Default for ApfConfig {
    fn default() -> Self {
        ApfConfig {
            k_att: 1.0,
            k_rep: 100.0,
            rho0_m: 30.0,
            memory: false,
            repulsion: Repulsion::Cells,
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
    /// Cells within `rho0` this step, and their groups (reused between steps).
    near: Vec<(Point, f64)>,
    groups: Groups,
}

impl ApfPlanner {
    /// A planner with the given gains.
    pub fn new(cfg: ApfConfig) -> Result<Self, SimError> {
        cfg.validate()?;
        Ok(ApfPlanner {
            cfg,
            near: Vec::new(),
            groups: Groups::default(),
        })
    }

    /// The total force at the observation, and the distance of the nearest cell within
    /// `rho0` (infinite when none is).
    pub fn force(&mut self, obs: &Observation<'_>) -> (Vec2, f64) {
        let pos = obs.state.pos;
        let f = (obs.target - pos) * self.cfg.k_att;
        let rho0 = self.cfg.rho0_m.min(obs.params.r_s);
        let k_rep = self.cfg.k_rep;
        let push = |p: Point, rho: f64| (pos - p) * (k_rep * (rho0 - rho) / rho);
        self.near.clear();
        if self.cfg.memory {
            let p = obs.params;
            let fov = p.fov_half_deg.to_radians();
            let near = &mut self.near;
            obs.memory
                .for_each_in_view(pos, obs.state.heading, p.r_s, fov, |q, rho, _| {
                    if rho < rho0 && rho > 0.0 {
                        near.push((q, rho));
                    }
                });
        } else {
            for &q in obs.visible {
                let rho = (pos - q).norm();
                if rho < rho0 && rho > 0.0 {
                    self.near.push((q, rho));
                }
            }
        }
        let nearest = self.near.iter().map(|n| n.1).fold(f64::INFINITY, f64::min);
        let mut f = f;
        match self.cfg.repulsion {
            Repulsion::Cells => {
                for &(q, rho) in &self.near {
                    f += push(q, rho);
                }
            }
            Repulsion::NearestPerObstacle => {
                for &k in self.groups.nearest(&self.near, obs.bounds.cell_m) {
                    let (q, rho) = self.near[k];
                    f += push(q, rho);
                }
            }
        }
        (f, nearest)
    }
}

/// Groups of touching cells (8-neighbours) by union-find, and each group's nearest cell.
#[derive(Debug, Clone, Default)]
struct Groups {
    index: FxHashMap<(i64, i64), usize>,
    parent: Vec<usize>,
    best: Vec<usize>,
}

impl Groups {
    fn root(&mut self, mut a: usize) -> usize {
        while self.parent[a] != a {
            self.parent[a] = self.parent[self.parent[a]];
            a = self.parent[a];
        }
        a
    }

    /// For each group of `cells` (centres with distances), the index of its nearest cell (the
    /// first such in `cells` on a tie), in the order of the groups' first cells.
    fn nearest(&mut self, cells: &[(Point, f64)], cell_m: f64) -> &[usize] {
        self.index.clear();
        self.parent.clear();
        self.best.clear();
        for (k, (p, _)) in cells.iter().enumerate() {
            let key = (floor(p.x / cell_m) as i64, floor(p.y / cell_m) as i64);
            self.index.insert(key, k);
            self.parent.push(k);
        }
        for (k, (p, _)) in cells.iter().enumerate() {
            let (i, j) = (floor(p.x / cell_m) as i64, floor(p.y / cell_m) as i64);
            for (di, dj) in [(1, -1), (1, 0), (1, 1), (0, 1)] {
                if let Some(&n) = self.index.get(&(i + di, j + dj)) {
                    let (a, b) = (self.root(k), self.root(n));
                    // The smaller index is the root, so a group is named by its first cell.
                    self.parent[a.max(b)] = a.min(b);
                }
            }
        }
        let mut at: FxHashMap<usize, usize> = FxHashMap::default();
        for k in 0..cells.len() {
            let r = self.root(k);
            match at.get(&r) {
                Some(&g) => {
                    if cells[k].1 < cells[self.best[g]].1 {
                        self.best[g] = k;
                    }
                }
                None => {
                    at.insert(r, self.best.len());
                    self.best.push(k);
                }
            }
        }
        &self.best
    }
}

impl Planner for ApfPlanner {
    fn name(&self) -> &str {
        "apf"
    }

    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: self.cfg.memory,
            visible: !self.cfg.memory,
        }
    }

    /// Only cells nearer than `rho0` push (`force`); with the memory it reads no visible list.
    fn visible_within(&self) -> f64 {
        self.cfg.rho0_m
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
