//! Moving obstacles (the paper's first future work): rigid circles and polygons that translate
//! by one of four motions, sensed only as the cells they cover now, judged for collisions by a
//! swept test so that no obstacle can jump over the vehicle between two steps.
//!
//! Every motion starts at `start` at t = 0 and is stepped with the flight's control step, so a
//! flight and its recorded tracks are deterministic. `constant` and `random_walk` reflect at
//! the map's border (the shape's extent stays inside); `waypoints` patrol a list of points;
//! `pursuit` steers straight at the vehicle's true position. Nothing about an obstacle's motion
//! reaches a planner: the sensor reports cells, as it does for the static world.
//!
//! ```
//! use fuzzypilot_sim::{Scenario, Threats};
//! let s = Scenario::from_json(r#"{"world": {"width_m": 500, "height_m": 500},
//!   "moving": [{"circle_m": 10, "start": [50, 250], "motion": {"constant": {"velocity": [-10, 0]}}}],
//!   "start": {"x": 250, "y": 100}, "targets": [{"x": 250, "y": 400}]}"#).unwrap();
//! let mut threats = Threats::new(&s);
//! for _ in 0..120 { threats.step(0.05, [250.0, 100.0].into()); } // 6 s
//! // 4 s to the border (its edge at x = 0), 2 s back: x = 10 + 20.
//! assert!((threats.position(0).x - 30.0).abs() < 1e-9);
//! ```

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::grid::cell_center;
use crate::math::{Point, Vec2};
use crate::scenario::{WorldSpec, finite, point_in_polygon, segments_touch, validate_polygon};
use crate::uncertainty::normal;

/// A moving obstacle of scenario JSON (SPEC section 6.2): a circle of radius `circle_m`
/// centred on its reference point, or a polygon whose `vertices` are relative to it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingObstacle {
    /// Radius of a circle (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub circle_m: Option<f64>,
    /// A polygon's vertices relative to the reference point (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices: Option<Vec<[f64; 2]>>,
    /// The reference point at t = 0 (m).
    pub start: [f64; 2],
    /// How it moves.
    pub motion: Motion,
}

/// The motion of a moving obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// A constant velocity (m/s), reflecting at the border.
    Constant {
        /// `[vx, vy]` (m/s).
        velocity: [f64; 2],
    },
    /// A patrol through `points` at `speed_mps`, from `start` to the first point; with `loop`
    /// it returns to the first point after the last, without it it stops at the last.
    Waypoints {
        /// At least two points (m).
        points: Vec<[f64; 2]>,
        /// Speed (m/s).
        speed_mps: f64,
        /// Cycle through the points.
        #[serde(default)]
        r#loop: bool,
    },
    /// A constant speed whose heading diffuses: `turn_sigma_deg` is the standard deviation of
    /// the heading change over one second (deg), so the walk's law does not depend on the
    /// step. The first heading and every turn are drawn from `seed`. Reflects at the border.
    RandomWalk {
        /// Speed (m/s).
        speed_mps: f64,
        /// Heading diffusion (deg per square root of a second).
        turn_sigma_deg: f64,
        /// Seed of its own random stream.
        #[serde(default)]
        seed: u64,
    },
    /// Steers straight at the vehicle's true position at `speed_mps`.
    Pursuit {
        /// Speed (m/s).
        speed_mps: f64,
    },
}

impl Motion {
    /// The motion's name, as written in JSON.
    pub fn name(&self) -> &'static str {
        match self {
            Motion::Constant { .. } => "constant",
            Motion::Waypoints { .. } => "waypoints",
            Motion::RandomWalk { .. } => "random_walk",
            Motion::Pursuit { .. } => "pursuit",
        }
    }

    /// The largest speed the motion reaches (m/s).
    pub fn max_speed(&self) -> f64 {
        match self {
            Motion::Constant { velocity } => velocity[0].hypot(velocity[1]),
            Motion::Waypoints { speed_mps, .. }
            | Motion::RandomWalk { speed_mps, .. }
            | Motion::Pursuit { speed_mps } => *speed_mps,
        }
    }
}

fn err(path: String, what: impl std::fmt::Display) -> SimError {
    SimError::Scenario(format!("{path}: {what}"))
}

fn finite_at(path: &str, v: &[f64]) -> Result<(), SimError> {
    v.iter().try_for_each(|&x| finite(path, x))
}

fn speed_at(path: &str, v: f64) -> Result<(), SimError> {
    finite_at(path, &[v])?;
    if v < 0.0 {
        return Err(err(path.into(), format!("must not be negative, got {v}")));
    }
    Ok(())
}

fn on_map(path: &str, p: [f64; 2], w: &WorldSpec) -> Result<(), SimError> {
    finite_at(path, &p)?;
    match w.off_map(p[0], p[1]) {
        Some(off) => Err(err(path.into(), off)),
        None => Ok(()),
    }
}

impl MovingObstacle {
    /// Checks the obstacle `moving[i]` of a scenario on map `w`; errors name the field's path.
    pub fn validate(&self, i: usize, w: &WorldSpec) -> Result<(), SimError> {
        let at = |f: &str| format!("moving[{i}].{f}");
        match (self.circle_m, &self.vertices) {
            (Some(r), None) => {
                finite_at(&at("circle_m"), &[r])?;
                if r < w.cell_m {
                    return Err(err(
                        at("circle_m"),
                        format!(
                            "a radius of {r} m is below the cell size ({} m): no cell would show it",
                            w.cell_m
                        ),
                    ));
                }
            }
            (None, Some(v)) => validate_polygon(&at("vertices"), v)?,
            _ => {
                return Err(err(
                    format!("moving[{i}]"),
                    "give exactly one shape: circle_m or vertices",
                ));
            }
        }
        on_map(&at("start"), self.start, w)?;
        let body = Body::new(self);
        if body.hi.x - body.lo.x >= w.width_m || body.hi.y - body.lo.y >= w.height_m {
            return Err(err(
                format!("moving[{i}]"),
                "the shape is as wide as the map",
            ));
        }
        let m = at("motion");
        match &self.motion {
            Motion::Constant { velocity } => finite_at(&format!("{m}.constant.velocity"), velocity),
            Motion::Waypoints {
                points, speed_mps, ..
            } => {
                speed_at(&format!("{m}.waypoints.speed_mps"), *speed_mps)?;
                let path = format!("{m}.waypoints.points");
                if points.len() < 2 {
                    return Err(err(
                        path,
                        format!(
                            "a patrol needs at least two waypoints, got {}",
                            points.len()
                        ),
                    ));
                }
                for (k, p) in points.iter().enumerate() {
                    on_map(&format!("{path}[{k}]"), *p, w)?;
                }
                if points.iter().all(|p| *p == points[0]) {
                    return Err(err(path, "the waypoints all coincide"));
                }
                Ok(())
            }
            Motion::RandomWalk {
                speed_mps,
                turn_sigma_deg,
                ..
            } => {
                speed_at(&format!("{m}.random_walk.speed_mps"), *speed_mps)?;
                speed_at(&format!("{m}.random_walk.turn_sigma_deg"), *turn_sigma_deg)
            }
            Motion::Pursuit { speed_mps } => {
                speed_at(&format!("{m}.pursuit.speed_mps"), *speed_mps)
            }
        }
    }
}

/// A rigid shape relative to its reference point, with its extent.
#[derive(Debug, Clone)]
struct Body {
    circle: Option<f64>,
    vertices: Vec<[f64; 2]>,
    /// The shape's bounding box relative to the reference point.
    lo: Vec2,
    hi: Vec2,
    /// Distance from the reference point to the farthest point of the shape.
    reach: f64,
}

impl Body {
    fn new(o: &MovingObstacle) -> Body {
        match (o.circle_m, &o.vertices) {
            (Some(r), _) => Body {
                circle: Some(r),
                vertices: Vec::new(),
                lo: Vec2::new(-r, -r),
                hi: Vec2::new(r, r),
                reach: r,
            },
            (None, v) => {
                let v = v.clone().unwrap_or_default();
                let fold = |f: fn(f64, f64) -> f64, k: usize, init: f64| {
                    v.iter().map(|p| p[k]).fold(init, f)
                };
                Body {
                    circle: None,
                    lo: Vec2::new(fold(f64::min, 0, 0.0), fold(f64::min, 1, 0.0)),
                    hi: Vec2::new(fold(f64::max, 0, 0.0), fold(f64::max, 1, 0.0)),
                    reach: v.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max),
                    vertices: v,
                }
            }
        }
    }

    /// Is the point `q`, relative to the reference point, inside the shape?
    fn contains(&self, q: Vec2) -> bool {
        match self.circle {
            Some(r) => q.norm_squared() <= r * r,
            None => point_in_polygon([q.x, q.y], &self.vertices),
        }
    }

    /// Distance from `q` (relative) to the shape, 0 inside.
    fn distance(&self, q: Vec2) -> f64 {
        if let Some(r) = self.circle {
            return (q.norm() - r).max(0.0);
        }
        if self.contains(q) {
            return 0.0;
        }
        let n = self.vertices.len();
        (0..n)
            .map(|k| {
                let (a, b) = (self.vertices[k], self.vertices[(k + 1) % n]);
                segment_distance(q, Vec2::new(a[0], a[1]), Vec2::new(b[0], b[1]))
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Does the segment `a -> b` (relative) touch the shape?
    fn swept(&self, a: Vec2, b: Vec2) -> bool {
        if let Some(r) = self.circle {
            return segment_distance(Vec2::zeros(), a, b) <= r;
        }
        if self.contains(a) || self.contains(b) {
            return true;
        }
        let n = self.vertices.len();
        (0..n).any(|k| {
            segments_touch(
                [a.x, a.y],
                [b.x, b.y],
                self.vertices[k],
                self.vertices[(k + 1) % n],
            )
        })
    }
}

/// Distance from `q` to the segment `a b`.
fn segment_distance(q: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let s = if l2 > 0.0 {
        ((q - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * s - q).norm()
}

/// The running state of one moving obstacle.
#[derive(Debug, Clone)]
struct Mover {
    body: Body,
    motion: Motion,
    pos: Point,
    /// Constant: the current velocity (its signs flip at the border).
    vel: Vec2,
    /// Random walk: the heading (rad) and its stream.
    heading: f64,
    rng: Option<ChaCha8Rng>,
    /// Waypoints: the index of the point steered for (None once a patrol has stopped).
    leg: Option<usize>,
}

impl Mover {
    fn new(o: &MovingObstacle) -> Mover {
        let mut m = Mover {
            body: Body::new(o),
            motion: o.motion.clone(),
            pos: Point::new(o.start[0], o.start[1]),
            vel: Vec2::zeros(),
            heading: 0.0,
            rng: None,
            leg: Some(0),
        };
        match &o.motion {
            Motion::Constant { velocity } => m.vel = Vec2::new(velocity[0], velocity[1]),
            Motion::RandomWalk { seed, .. } => {
                let mut rng = ChaCha8Rng::seed_from_u64(*seed);
                m.heading = std::f64::consts::TAU * rng.random::<f64>();
                m.rng = Some(rng);
            }
            _ => {}
        }
        m
    }

    fn step(&mut self, dt: f64, vehicle: Point, w: &WorldSpec) {
        match &self.motion {
            Motion::Constant { .. } => {
                self.pos += self.vel * dt;
                let (fx, fy) = self.reflect(w);
                if fx {
                    self.vel.x = -self.vel.x;
                }
                if fy {
                    self.vel.y = -self.vel.y;
                }
            }
            Motion::RandomWalk {
                speed_mps,
                turn_sigma_deg,
                ..
            } => {
                let rng = self.rng.as_mut().expect("a random walk has its stream");
                self.heading += turn_sigma_deg.to_radians() * dt.sqrt() * normal(rng);
                let v = Vec2::new(self.heading.cos(), self.heading.sin()) * *speed_mps;
                self.pos += v * dt;
                let (fx, fy) = self.reflect(w);
                if fx {
                    self.heading = std::f64::consts::PI - self.heading;
                }
                if fy {
                    self.heading = -self.heading;
                }
            }
            Motion::Pursuit { speed_mps } => {
                let to = vehicle - self.pos;
                let d = to.norm();
                let s = (speed_mps * dt).min(d);
                if d > 0.0 {
                    self.pos += to * (s / d);
                }
            }
            Motion::Waypoints {
                points,
                speed_mps,
                r#loop,
            } => patrol(
                &mut self.pos,
                &mut self.leg,
                points,
                speed_mps * dt,
                *r#loop,
            ),
        }
    }
}

/// Moves the reference point `pos` `s` metres along the patrol `points`, steering for point
/// `leg` (None once a patrol without `looped` has stopped at its last point).
fn patrol(pos: &mut Point, leg: &mut Option<usize>, points: &[[f64; 2]], mut s: f64, looped: bool) {
    if looped {
        // A step longer than the whole cycle goes round it whole times first.
        let n = points.len();
        let cycle: f64 = (0..n)
            .map(|k| {
                let (a, b) = (points[k], points[(k + 1) % n]);
                (a[0] - b[0]).hypot(a[1] - b[1])
            })
            .sum();
        if s > cycle {
            s %= cycle;
        }
    }
    // Each pass reaches a point or spends the step, and a cycle has positive length.
    for _ in 0..=2 * points.len() + 1 {
        let Some(k) = *leg else { return };
        let target = Point::new(points[k][0], points[k][1]);
        let to = target - *pos;
        let d = to.norm();
        if d > s {
            *pos += to * (s / d);
            return;
        }
        *pos = target;
        s -= d;
        *leg = match k + 1 {
            n if n < points.len() => Some(n),
            _ if looped => Some(0),
            _ => None,
        };
    }
}

impl Mover {
    /// Mirrors the reference point back inside the border; says which components flipped.
    fn reflect(&mut self, w: &WorldSpec) -> (bool, bool) {
        let flip = |x: &mut f64, lo: f64, hi: f64| {
            if *x < lo {
                *x = 2.0 * lo - *x;
                true
            } else if *x > hi {
                *x = 2.0 * hi - *x;
                true
            } else {
                false
            }
        };
        let (b, p) = (&self.body, &mut self.pos);
        let fx = flip(&mut p.x, -b.lo.x, w.width_m - b.hi.x);
        let fy = flip(&mut p.y, -b.lo.y, w.height_m - b.hi.y);
        (fx, fy)
    }
}

/// The moving obstacles of one flight, stepped with it.
#[derive(Debug, Clone)]
pub struct Threats {
    movers: Vec<Mover>,
    spec: WorldSpec,
    /// Reference points at the start of the last step (for the swept test).
    before: Vec<Point>,
}

impl Threats {
    /// The moving obstacles of scenario `s` at t = 0.
    pub fn new(s: &crate::Scenario) -> Threats {
        let movers: Vec<Mover> = s.moving.iter().map(Mover::new).collect();
        let before = movers.iter().map(|m| m.pos).collect();
        Threats {
            movers,
            spec: s.world,
            before,
        }
    }

    /// No moving obstacle.
    pub fn is_empty(&self) -> bool {
        self.movers.is_empty()
    }

    /// Number of moving obstacles.
    pub fn len(&self) -> usize {
        self.movers.len()
    }

    /// Reference point of obstacle `k` now.
    pub fn position(&self, k: usize) -> Point {
        self.movers[k].pos
    }

    /// Advances every obstacle by `dt`; a pursuer steers at `vehicle` (the true position at
    /// the start of the step).
    pub fn step(&mut self, dt: f64, vehicle: Point) {
        for (m, b) in self.movers.iter_mut().zip(self.before.iter_mut()) {
            *b = m.pos;
            m.step(dt, vehicle, &self.spec);
        }
    }

    /// The first obstacle that the vehicle's step from `p0` to `p1` touched while the
    /// obstacles made their last step: the relative motion over the step is swept as a
    /// segment against each shape, so a fast obstacle cannot pass through the vehicle
    /// between two poses.
    pub fn swept_hit(&self, p0: Point, p1: Point) -> Option<usize> {
        self.movers.iter().zip(&self.before).position(|(m, &c0)| {
            let (a, b) = (p0 - c0, p1 - m.pos);
            // Far apart at both ends by more than the step: no contact.
            let slack = m.body.reach + (a - b).norm();
            (a.norm() <= slack || b.norm() <= slack) && m.body.swept(a, b)
        })
    }

    /// Distance from `p` to the nearest moving obstacle now (infinite when there is none).
    pub fn clearance(&self, p: Point) -> f64 {
        self.movers
            .iter()
            .map(|m| m.body.distance(p - m.pos))
            .fold(f64::INFINITY, f64::min)
    }

    /// Appends to `out` the centres of the cells on the outline of a moving obstacle now (a
    /// covered cell beside an uncovered one) within `r_s` of `pos` and `fov_half` of
    /// `heading`: what the sensor sees of them. Only cells near the shapes are visited.
    pub fn cells_in_view(
        &self,
        pos: Point,
        heading: f64,
        r_s: f64,
        fov_half: f64,
        out: &mut Vec<Point>,
    ) {
        let cell = self.spec.cell_m;
        let (w, h) = self.spec.cells();
        let dir = Vec2::new(heading.cos(), heading.sin());
        let cos_fov = fov_half.cos();
        for m in &self.movers {
            if (m.pos - pos).norm() > r_s + m.body.reach {
                continue;
            }
            let lo = (m.pos + m.body.lo)
                .coords
                .sup(&(pos.coords - Vec2::new(r_s, r_s)));
            let hi = (m.pos + m.body.hi)
                .coords
                .inf(&(pos.coords + Vec2::new(r_s, r_s)));
            let span = |a: f64, b: f64, n: usize| {
                let i0 = (a / cell).floor().max(0.0) as usize;
                let i1 = ((b / cell).floor().max(0.0) as usize).min(n.saturating_sub(1));
                (i0, i1)
            };
            let (i0, i1) = span(lo.x, hi.x, w);
            let (j0, j1) = span(lo.y, hi.y, h);
            let covered = |i: i64, j: i64| {
                i >= 0
                    && j >= 0
                    && (i as usize) < w
                    && (j as usize) < h
                    && m.body
                        .contains(cell_center(i as usize, j as usize, cell) - m.pos)
            };
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let q = cell_center(i, j, cell);
                    let v = q - pos;
                    let d = v.norm();
                    if d > r_s || (d > 0.0 && v.dot(&dir) < cos_fov * d) {
                        continue;
                    }
                    let (ii, jj) = (i as i64, j as i64);
                    if !covered(ii, jj) {
                        continue;
                    }
                    let inner = covered(ii - 1, jj)
                        && covered(ii + 1, jj)
                        && covered(ii, jj - 1)
                        && covered(ii, jj + 1);
                    if !inner {
                        out.push(q);
                    }
                }
            }
        }
    }
}

/// The tracks of the moving obstacles, one per obstacle, aligned with the trajectory's `t`
/// (result JSON `moving`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Track {
    /// Reference point x (m).
    pub x: Vec<f64>,
    /// Reference point y (m).
    pub y: Vec<f64>,
}

impl Threats {
    /// Appends every obstacle's reference point to its track.
    pub fn record(&self, tracks: &mut Vec<Track>) {
        tracks.resize_with(self.movers.len(), Track::default);
        for (t, m) in tracks.iter_mut().zip(&self.movers) {
            t.x.push(m.pos.x);
            t.y.push(m.pos.y);
        }
    }
}
