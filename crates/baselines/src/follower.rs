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
    /// The first segment that ends at or after `progress` (the progress never goes back, so
    /// the search for the nearest point starts there instead of at the path's start).
    first: usize,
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
            first: 1,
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

    /// [`PathFollower::point_at`] for an `s` that may lie on segment `k` (from point `k - 1`
    /// to point `k`): there without the search, the same point.
    fn point_on(&self, k: usize, s: f64) -> Point {
        if !(self.cum[k - 1] <= s && s < self.cum[k]) {
            return self.point_at(s);
        }
        // `point_at`'s segment for this `s` is `k`, whose length is positive here.
        let (a, b) = (self.path[k - 1], self.path[k]);
        a + (b - a) * ((s - self.cum[k - 1]) / (self.cum[k] - self.cum[k - 1]))
    }

    /// Arc length of the point of segment `k` nearest to `p`, no less than the progress.
    fn arc_on(&self, k: usize, p: Point) -> f64 {
        let (a, b) = (self.path[k - 1], self.path[k]);
        let ab: Vec2 = b - a;
        let l2 = ab.norm_squared();
        let t = if l2 > 0.0 {
            ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (self.cum[k - 1] + t * l2.sqrt()).max(self.progress)
    }

    /// Arc length of the point of the path nearest to `p`, searched forward from the progress
    /// so far (never backwards, so loops in the path are followed in order).
    fn project(&mut self, p: Point) -> f64 {
        let mut best = (f64::INFINITY, self.progress);
        while self.first < self.path.len() && self.cum[self.first] < self.progress {
            self.first += 1;
        }
        for k in self.first..self.path.len() {
            let s = self.arc_on(k, p);
            let d = (self.point_on(k, s) - p).norm();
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn bits(p: Point) -> [u64; 2] {
        [p.x.to_bits(), p.y.to_bits()]
    }

    /// The projection as it was before the follower remembered its first segment and took
    /// a segment's point without the search: every segment from the path's start, each
    /// point by `point_at`.
    fn project_from_start(f: &mut PathFollower, p: Point) -> f64 {
        let mut best = (f64::INFINITY, f.progress);
        for k in 1..f.path.len() {
            if f.cum[k] < f.progress {
                continue;
            }
            let s = f.arc_on(k, p);
            let d = (f.point_at(s) - p).norm();
            if d < best.0 {
                best = (d, s);
            }
            if f.cum[k - 1] > f.progress + 4.0 * f.lookahead {
                break;
            }
        }
        f.progress = best.1;
        best.1
    }

    proptest! {
        /// A segment's point is `point_at`'s, bit for bit, whatever segment is named: arc
        /// lengths inside, at the vertices and off the path, with repeated points (segments
        /// of no length) among the vertices.
        #[test]
        fn a_segment_s_point_is_the_searched_one(
            pts in prop::collection::vec((-3i32..3, -3i32..3), 1..9),
            us in prop::collection::vec(-0.2f64..1.2, 1..8),
        ) {
            let path: Vec<[f64; 2]> =
                pts.iter().map(|&(x, y)| [x as f64 * 7.1, y as f64 * 3.3]).collect();
            let f = PathFollower::new(&path, 5.0);
            let total = *f.cum.last().unwrap();
            let ss: Vec<f64> = us.iter().map(|u| u * total).chain(f.cum.iter().copied()).collect();
            for &s in &ss {
                for k in 1..f.path.len() {
                    prop_assert_eq!(bits(f.point_on(k, s)), bits(f.point_at(s)), "k {} s {}", k, s);
                }
            }
        }

        /// Projections along a walk give the progress they gave when every call searched
        /// from the path's start.
        #[test]
        fn the_projection_is_the_one_searched_from_the_start(
            pts in prop::collection::vec((-3i32..3, -3i32..3), 1..9),
            walk in prop::collection::vec((-30.0f64..30.0, -30.0f64..30.0), 1..40),
            lookahead in 0.5f64..8.0,
        ) {
            let path: Vec<[f64; 2]> =
                pts.iter().map(|&(x, y)| [x as f64 * 7.1, y as f64 * 3.3]).collect();
            let mut f = PathFollower::new(&path, lookahead);
            let mut old = f.clone();
            for &(x, y) in &walk {
                let p = Point::new(x, y);
                prop_assert_eq!(f.project(p).to_bits(), project_from_start(&mut old, p).to_bits());
            }
        }
    }
}
