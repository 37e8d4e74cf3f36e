//! `[moving]`: moving obstacles drawn for a generated environment (docs/moving.md). The draw
//! has its own random stream, seeded from the environment's seed, so the static part of an
//! environment is the same with and without threats, and a threat never depends on the
//! thread that drew it.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::generator::Density;
use crate::math::Point;
use crate::moving::{Motion, MovingObstacle};
use crate::scenario::Scenario;

/// Threats per density.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerDensity {
    /// Simple environments.
    pub simple: usize,
    /// Moderate environments.
    pub moderate: usize,
    /// Complex environments.
    pub complex: usize,
}

/// Relative weights of the motions a threat is drawn with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MotionMix {
    /// A constant velocity in a uniform direction.
    pub constant: f64,
    /// A looped patrol through three uniform points.
    pub waypoints: f64,
    /// A random walk.
    pub random_walk: f64,
    /// Pursuit of the vehicle.
    pub pursuit: f64,
}

impl Default for MotionMix {
    fn default() -> Self {
        MotionMix {
            constant: 1.0,
            waypoints: 1.0,
            random_walk: 1.0,
            pursuit: 0.0,
        }
    }
}

/// Where drawn threats start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// Uniformly on the map, at least `keep_clear_m` plus the radius from the start, with a
    /// motion drawn from `mix`.
    #[default]
    Uniform,
    /// After DynaBARN: each threat patrols back and forth across the straight route to the
    /// first target, at right angles, `crossing_span_m` to either side (less where the map
    /// ends) of a uniform point of the route's middle 60 %, at its speed, in the phase that
    /// puts it on the route when a vehicle flying the route at `crossing_speed_mps` is there
    /// (`mix` is not used).
    Crossing,
}

/// `[moving]`: how many threats each generated environment gets, and of what kind. Threats
/// are discs of a uniform radius in `radius_m`, at a uniform speed in `speed_mps`, placed by
/// `placement`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingConfig {
    /// Threats per environment, per density.
    pub count: PerDensity,
    /// Speed range `[lo, hi]` (m/s).
    #[serde(default = "default_speed")]
    pub speed_mps: [f64; 2],
    /// Radius range `[lo, hi]` (m).
    #[serde(default = "default_radius")]
    pub radius_m: [f64; 2],
    /// No threat starts nearer the vehicle's start than this plus its radius (m).
    #[serde(default = "default_keep_clear")]
    pub keep_clear_m: f64,
    /// A random walk's heading diffusion (deg per square root of a second).
    #[serde(default = "default_sigma")]
    pub turn_sigma_deg: f64,
    /// Weights of the motions.
    #[serde(default)]
    pub mix: MotionMix,
    /// Where threats start.
    #[serde(default)]
    pub placement: Placement,
    /// The vehicle speed a crossing is timed for (m/s).
    #[serde(default = "default_crossing_speed")]
    pub crossing_speed_mps: f64,
    /// How far to either side of the route a crossing threat patrols (m).
    #[serde(default = "default_crossing_span")]
    pub crossing_span_m: f64,
}

fn default_crossing_span() -> f64 {
    200.0
}

fn default_crossing_speed() -> f64 {
    8.9
}

fn default_speed() -> [f64; 2] {
    [2.0, 6.0]
}
fn default_radius() -> [f64; 2] {
    [10.0, 25.0]
}
fn default_keep_clear() -> f64 {
    150.0
}
fn default_sigma() -> f64 {
    20.0
}

fn bad(what: String) -> SimError {
    SimError::Params(format!("moving: {what}"))
}

fn range(name: &str, r: [f64; 2]) -> Result<(), SimError> {
    if !(r[0].is_finite() && r[1].is_finite() && r[0] >= 0.0 && r[0] <= r[1]) {
        return Err(bad(format!(
            "{name} must be [lo, hi] with 0 <= lo <= hi, finite, got [{}, {}]",
            r[0], r[1]
        )));
    }
    Ok(())
}

impl MovingConfig {
    /// The threat count of `d`.
    pub fn count(&self, d: Density) -> usize {
        match d {
            Density::Simple => self.count.simple,
            Density::Moderate => self.count.moderate,
            Density::Complex => self.count.complex,
        }
    }

    /// Checks the section; messages name the key.
    pub fn validate(&self) -> Result<(), SimError> {
        for d in Density::ALL {
            if self.count(d) > 100 {
                return Err(bad(format!(
                    "count.{} must be at most 100, got {}",
                    d.as_str(),
                    self.count(d)
                )));
            }
        }
        range("speed_mps", self.speed_mps)?;
        range("radius_m", self.radius_m)?;
        if self.radius_m[0] <= 0.0 {
            return Err(bad("radius_m must be positive".into()));
        }
        crate::params::require_in_range(
            "moving",
            &[
                ("keep_clear_m", self.keep_clear_m, f64::INFINITY),
                ("turn_sigma_deg", self.turn_sigma_deg, f64::INFINITY),
            ],
        )?;
        crate::params::require_positive(
            "moving",
            &[("crossing_speed_mps", self.crossing_speed_mps)],
        )?;
        let m = self.mix;
        let w = [m.constant, m.waypoints, m.random_walk, m.pursuit];
        if w.iter().any(|x| !(x.is_finite() && *x >= 0.0)) || w.iter().sum::<f64>() <= 0.0 {
            return Err(bad(
                "mix weights must be finite, non-negative, and not all zero".into(),
            ));
        }
        Ok(())
    }

    /// The threats of an environment of `density` drawn from `seed` (the environment's seed)
    /// for scenario `s` (its map and start).
    pub fn draw(
        &self,
        s: &Scenario,
        density: Density,
        seed: u64,
    ) -> Result<Vec<MovingObstacle>, SimError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7EA7_5EED_D1CE);
        let w = s.world;
        let start = Point::new(s.start.x, s.start.y);
        let uniform =
            |rng: &mut ChaCha8Rng, r: [f64; 2]| r[0] + (r[1] - r[0]) * rng.random::<f64>();
        let mut out = Vec::new();
        for k in 0..self.count(density) {
            let radius = uniform(&mut rng, self.radius_m);
            let speed = uniform(&mut rng, self.speed_mps);
            if 2.0 * radius >= w.width_m.min(w.height_m) {
                return Err(bad(format!(
                    "radius_m: a {radius} m disc does not fit the {} x {} m map",
                    w.width_m, w.height_m
                )));
            }
            let on_map = |rng: &mut ChaCha8Rng| {
                [
                    radius + (w.width_m - 2.0 * radius) * rng.random::<f64>(),
                    radius + (w.height_m - 2.0 * radius) * rng.random::<f64>(),
                ]
            };
            if self.placement == Placement::Crossing {
                out.push(self.crossing(&mut rng, s, radius, speed, k)?);
                continue;
            }
            let clear = self.keep_clear_m + radius;
            let Some(at) = (0..1000)
                .map(|_| on_map(&mut rng))
                .find(|p| (Point::new(p[0], p[1]) - start).norm() >= clear)
            else {
                return Err(bad(format!(
                    "keep_clear_m: no start for threat {k} lies {clear} m from the vehicle's start"
                )));
            };
            let motion = match self.pick(&mut rng) {
                0 => {
                    let a = std::f64::consts::TAU * rng.random::<f64>();
                    Motion::Constant {
                        velocity: [speed * a.cos(), speed * a.sin()],
                    }
                }
                1 => Motion::Waypoints {
                    points: (0..3).map(|_| on_map(&mut rng)).collect(),
                    speed_mps: speed,
                    r#loop: true,
                },
                2 => Motion::RandomWalk {
                    speed_mps: speed,
                    turn_sigma_deg: self.turn_sigma_deg,
                    seed: rng.random(),
                },
                _ => Motion::Pursuit { speed_mps: speed },
            };
            out.push(MovingObstacle {
                circle_m: Some(radius),
                vertices: None,
                start: at,
                motion,
            });
        }
        Ok(out)
    }

    /// A threat crossing the route to the first target (see [`Placement::Crossing`]).
    fn crossing(
        &self,
        rng: &mut ChaCha8Rng,
        s: &Scenario,
        radius: f64,
        speed: f64,
        k: usize,
    ) -> Result<MovingObstacle, SimError> {
        let (a, t) = (
            Point::new(s.start.x, s.start.y),
            Point::new(s.targets[0].x, s.targets[0].y),
        );
        let route = t - a;
        let len = route.norm();
        let dir = route / len;
        let normal = crate::math::Vec2::new(-dir.y, dir.x);
        let w = s.world;
        // How far from `p` along `d` the disc stays on the map.
        let reach = |p: Point, d: crate::math::Vec2| {
            let axis = |x: f64, dx: f64, size: f64| match dx {
                dx if dx > 0.0 => (size - radius - x) / dx,
                dx if dx < 0.0 => (radius - x) / dx,
                _ => f64::INFINITY,
            };
            axis(p.x, d.x, w.width_m).min(axis(p.y, d.y, w.height_m))
        };
        for _ in 0..1000 {
            let u = 0.2 + 0.6 * rng.random::<f64>();
            let meet = a + route * u;
            // Each side's span, shortened where the map ends; the threat must clear the route.
            let sm = self.crossing_span_m.min(reach(meet, -normal));
            let sp = self.crossing_span_m.min(reach(meet, normal));
            if sm < 2.0 * radius || sp < 2.0 * radius {
                continue;
            }
            let (minus, plus) = (meet - normal * sm, meet + normal * sp);
            // The patrol as a cycle of length 2 L: s = 0 at `minus`, out to `plus` at L, back.
            // It is on the route at s = sm (going out) or L + sp (coming back).
            let l = sm + sp;
            let s_meet = if rng.random::<bool>() { sm } else { l + sp };
            let t_meet = u * len / self.crossing_speed_mps;
            let s0 = (s_meet - speed * t_meet).rem_euclid(2.0 * l);
            let (at, points) = if s0 < l {
                (minus + normal * s0, [plus, minus])
            } else {
                (plus - normal * (s0 - l), [minus, plus])
            };
            if (at - a).norm() < self.keep_clear_m + radius {
                continue;
            }
            return Ok(MovingObstacle {
                circle_m: Some(radius),
                vertices: None,
                start: [at.x, at.y],
                motion: Motion::Waypoints {
                    points: points.iter().map(|p| [p.x, p.y]).collect(),
                    speed_mps: speed,
                    r#loop: true,
                },
            });
        }
        Err(bad(format!(
            "crossing_span_m: no crossing of the route fits the map for threat {k}"
        )))
    }

    /// A motion index drawn by the mix's weights.
    fn pick(&self, rng: &mut ChaCha8Rng) -> usize {
        let m = self.mix;
        let w = [m.constant, m.waypoints, m.random_walk, m.pursuit];
        let mut u = rng.random::<f64>() * w.iter().sum::<f64>();
        for (k, x) in w.iter().enumerate() {
            if u < *x {
                return k;
            }
            u -= x;
        }
        // Rounding at the top end: the last motion with weight.
        w.iter().rposition(|x| *x > 0.0).unwrap_or(0)
    }
}
