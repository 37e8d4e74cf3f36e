//! `[map_error]`: the optimal planner on a wrong a-priori map (docs/robustness.md). Its route
//! is planned on a perturbed copy of the obstacles, kept `margin_m` from what it believes in,
//! and flown on the true world, where it is judged for collisions like any other flight.

use geo::algorithm::buffer::{BufferStyle, LineJoin};
use geo::{Buffer, Coord, LineString, Polygon};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use fuzzypilot_sim::{Obstacle, Scenario, SimError, require_in_range};

use crate::visibility::{OptimalError, OptimalPath, optimal_path};

/// Errors of the a-priori map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct MapError {
    /// Gaussian shift of each obstacle per axis (m).
    pub offset_sigma_m: f64,
    /// Gaussian relative error of each obstacle's size (scaled about its vertex mean).
    pub scale_sigma: f64,
    /// Probability that an obstacle is missing from the map.
    pub missing_prob: f64,
    /// Clearance the route keeps from the believed obstacles (m); default `r_f / 2`, the
    /// clearance every generated environment guarantees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin_m: Option<f64>,
}

impl MapError {
    /// Checks the levels; the message names the key.
    pub fn validate(&self) -> Result<(), SimError> {
        let inf = f64::INFINITY;
        require_in_range(
            "map_error",
            &[
                ("offset_sigma_m", self.offset_sigma_m, inf),
                ("scale_sigma", self.scale_sigma, inf),
                ("missing_prob", self.missing_prob, 1.0),
                ("margin_m", self.margin_m.unwrap_or(0.0), inf),
            ],
        )
    }

    /// The believed map: each obstacle left out with `missing_prob`, scaled and shifted by
    /// draws from `seed`, then grown by the margin (mitred corners).
    pub fn believed(&self, s: &Scenario, seed: u64) -> Scenario {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x00AA_9E77_0F00_0001);
        let normal = |rng: &mut ChaCha8Rng| {
            let u1: f64 = 1.0 - rng.random::<f64>();
            let u2: f64 = rng.random::<f64>();
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        };
        let margin = self.margin_m.unwrap_or(0.5 * s.uav.r_f);
        let mut obstacles = Vec::new();
        for o in &s.obstacles {
            // The same draws per obstacle whatever the levels, so one level does not move
            // another's.
            let keep: f64 = rng.random();
            let n_scale = normal(&mut rng);
            let dx = normal(&mut rng);
            let dy = normal(&mut rng);
            if keep < self.missing_prob {
                continue;
            }
            let n = o.vertices.len() as f64;
            let c = o
                .vertices
                .iter()
                .fold([0.0, 0.0], |a, v| [a[0] + v[0] / n, a[1] + v[1] / n]);
            let k = (1.0 + self.scale_sigma * n_scale).max(0.1);
            let (ox, oy) = (self.offset_sigma_m * dx, self.offset_sigma_m * dy);
            let ring: Vec<Coord> = o
                .vertices
                .iter()
                .map(|v| Coord {
                    x: c[0] + k * (v[0] - c[0]) + ox,
                    y: c[1] + k * (v[1] - c[1]) + oy,
                })
                .collect();
            let poly = Polygon::new(LineString::from(ring), vec![]);
            let grown = if margin > 0.0 {
                poly.buffer_with_style(BufferStyle::new(margin).line_join(LineJoin::Miter(2.0)))
                    .0
            } else {
                vec![poly]
            };
            for g in grown {
                let mut v: Vec<[f64; 2]> = g.exterior().coords().map(|c| [c.x, c.y]).collect();
                if v.len() > 1 && v.first() == v.last() {
                    v.pop();
                }
                if v.len() >= 3 {
                    obstacles.push(Obstacle { vertices: v });
                }
            }
        }
        Scenario {
            obstacles,
            ..s.clone()
        }
    }

    /// The route the optimal planner flies: the shortest on the believed map.
    pub fn route(&self, s: &Scenario, seed: u64) -> Result<OptimalPath, OptimalError> {
        optimal_path(&self.believed(s, seed))
    }
}
