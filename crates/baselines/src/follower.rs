//! Pure-pursuit path follower: flies the optimal polyline with the same vehicle, giving the
//! optimal reference's control effort (paper Table 4's "Optimal" row).

use fuzzypilot_sim::math::{Point, Vec2};
use fuzzypilot_sim::{Command, Observation, Planner, SensorNeeds};

/// Follows a polyline by steering at the point `lookahead_m` ahead along it.
#[derive(Debug, Clone)]
pub struct PathFollower {
    path: Vec<Point>,
    cum: Vec<f64>,
    lookahead: f64,
    progress: f64,
    judged: bool,
}

impl PathFollower {
    /// A follower of `path` (at least one point) with the given look-ahead (m).
    pub fn new(path: &[[f64; 2]], lookahead_m: f64) -> Self {
        let path: Vec<Point> = path.iter().map(|p| Point::new(p[0], p[1])).collect();
        let mut cum = vec![0.0];
        for w in path.windows(2) {
            cum.push(cum.last().copied().unwrap_or(0.0) + (w[1] - w[0]).norm());
        }
        PathFollower {
            path,
            cum,
            lookahead: lookahead_m,
            progress: 0.0,
            judged: false,
        }
    }

    /// Judged for collisions like any planner (the route came from a map that may be wrong);
    /// the plain reference is not (SPEC section 4).
    pub fn judged(mut self, judged: bool) -> Self {
        self.judged = judged;
        self
    }

    fn point_at(&self, s: f64) -> Point {
        let s = s.clamp(0.0, *self.cum.last().unwrap_or(&0.0));
        let k = self
            .cum
            .partition_point(|c| *c <= s)
            .clamp(1, self.path.len().max(2) - 1);
        if self.path.len() < 2 {
            return self.path[0];
        }
        let (a, b) = (self.path[k - 1], self.path[k]);
        let seg = self.cum[k] - self.cum[k - 1];
        if seg <= 0.0 {
            return b;
        }
        a + (b - a) * ((s - self.cum[k - 1]) / seg)
    }

    /// Arc length of the point of the path nearest to `p`, searched forward from the progress
    /// so far (never backwards, so loops in the path are followed in order).
    fn project(&mut self, p: Point) -> f64 {
        let mut best = (f64::INFINITY, self.progress);
        for k in 1..self.path.len() {
            if self.cum[k] < self.progress {
                continue;
            }
            let (a, b) = (self.path[k - 1], self.path[k]);
            let ab: Vec2 = b - a;
            let l2 = ab.norm_squared();
            let t = if l2 > 0.0 {
                ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let s = (self.cum[k - 1] + t * l2.sqrt()).max(self.progress);
            let d = (self.point_at(s) - p).norm();
            if d < best.0 {
                best = (d, s);
            }
            if self.cum[k - 1] > self.progress + 4.0 * self.lookahead {
                break;
            }
        }
        self.progress = best.1;
        best.1
    }
}

impl Planner for PathFollower {
    fn name(&self) -> &str {
        "optimal"
    }

    fn needs(&self) -> SensorNeeds {
        SensorNeeds {
            memory: false,
            visible: false,
        }
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let s = self.project(obs.state.pos);
        let aim = self.point_at(s + self.lookahead);
        let v = aim - obs.state.pos;
        let heading = if v.norm() > 1e-9 {
            v.y.atan2(v.x)
        } else {
            obs.state.heading
        };
        Command {
            speed: obs.params.v_max,
            heading,
        }
    }

    fn judged_for_collisions(&self) -> bool {
        self.judged
    }
}
