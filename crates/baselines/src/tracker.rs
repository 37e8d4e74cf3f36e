//! Obstacle velocities estimated from what the sensor reports, never from the truth: the cells
//! in view at each sensor update are joined into clusters (cells within `link_m` of each
//! other), each small cluster is matched to the nearest track of the update before, and a
//! track's velocity follows its centroid's displacement, smoothed. A cluster wider than
//! `max_radius_m` is a wall seen in part: its centroid slides as the view moves, so it is
//! given no velocity.
//!
//! A partly seen disc's centroid also shifts as the view changes, so estimates are biased
//! towards the vehicle's own motion; tracks younger than `min_age` updates report no velocity.

use fuzzypilot_sim::math::{Point, Vec2};

/// A cluster of cells in view, with its estimated velocity.
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    /// Centroid of its cells (m).
    pub centre: Point,
    /// Largest distance of a cell from the centroid (m).
    pub radius: f64,
    /// Estimated velocity (m/s; zero for walls and young tracks).
    pub velocity: Vec2,
    /// Its cells.
    pub points: Vec<Point>,
    /// Updates it has been tracked for.
    pub age: u32,
}

/// Settings of the tracker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerConfig {
    /// Cells nearer than this are one cluster (m).
    pub link_m: f64,
    /// Clusters wider than this are walls (m).
    pub max_radius_m: f64,
    /// A cluster matches a track whose centroid is within this distance per second of the
    /// time between updates, plus `link_m` (m/s).
    pub gate_mps: f64,
    /// Weight of a new displacement in the velocity estimate.
    pub smoothing: f64,
    /// Updates before a track reports a velocity.
    pub min_age: u32,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        TrackerConfig {
            link_m: 2.5,
            max_radius_m: 30.0,
            gate_mps: 20.0,
            smoothing: 0.3,
            min_age: 3,
        }
    }
}

/// The tracker's state between updates.
#[derive(Debug, Clone, Default)]
pub struct Tracker {
    cfg: TrackerConfig,
    clusters: Vec<Cluster>,
    last_t: Option<f64>,
    parent: Vec<usize>,
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

impl Tracker {
    /// A tracker with settings `cfg`.
    pub fn new(cfg: TrackerConfig) -> Tracker {
        Tracker {
            cfg,
            ..Tracker::default()
        }
    }

    /// The clusters of the last update.
    pub fn clusters(&self) -> &[Cluster] {
        &self.clusters
    }

    /// One sensor update at time `t` with the cells in view.
    pub fn update(&mut self, t: f64, visible: &[Point]) {
        let mut next = self.cluster(visible);
        let dt = self.last_t.map_or(0.0, |l| t - l);
        let c = self.cfg;
        let mut taken = vec![false; self.clusters.len()];
        for n in &mut next {
            if n.radius > c.max_radius_m || dt <= 0.0 {
                continue;
            }
            let gate = c.gate_mps * dt + c.link_m;
            let best = self
                .clusters
                .iter()
                .enumerate()
                .filter(|(k, o)| !taken[*k] && o.radius <= c.max_radius_m)
                .map(|(k, o)| (k, (o.centre - n.centre).norm()))
                .filter(|(_, d)| *d <= gate)
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            if let Some((k, _)) = best {
                taken[k] = true;
                let o = &self.clusters[k];
                let measured = (n.centre - o.centre) / dt;
                n.age = o.age + 1;
                n.velocity = match o.age {
                    0 => measured,
                    _ => o.velocity * (1.0 - c.smoothing) + measured * c.smoothing,
                };
            }
        }
        self.clusters = next;
        self.last_t = Some(t);
    }

    /// The velocity a cluster reports to a planner: none for walls and young tracks.
    pub fn reported_velocity(&self, c: &Cluster) -> Vec2 {
        if c.radius > self.cfg.max_radius_m || c.age < self.cfg.min_age {
            Vec2::zeros()
        } else {
            c.velocity
        }
    }

    /// Joins the points into clusters (union-find over a hash of `link_m` cells).
    fn cluster(&mut self, pts: &[Point]) -> Vec<Cluster> {
        let link = self.cfg.link_m;
        let key = |p: &Point| ((p.x / link).floor() as i64, (p.y / link).floor() as i64);
        let mut order: Vec<usize> = (0..pts.len()).collect();
        order.sort_by_key(|&i| (key(&pts[i]), i));
        let cells: Vec<(i64, i64)> = order.iter().map(|&i| key(&pts[i])).collect();
        self.parent.clear();
        self.parent.extend(0..pts.len());
        // Every point against the points of its own and the neighbouring hash cells.
        for (a, &ia) in order.iter().enumerate() {
            let (ci, cj) = cells[a];
            for dj in -1..=1 {
                for di in -1..=1 {
                    let k = (ci + di, cj + dj);
                    let lo = cells.partition_point(|c| *c < k);
                    for b in lo..cells.len() {
                        if cells[b] != k {
                            break;
                        }
                        let ib = order[b];
                        if ib > ia && (pts[ia] - pts[ib]).norm() <= link {
                            let (ra, rb) = (find(&mut self.parent, ia), find(&mut self.parent, ib));
                            if ra != rb {
                                self.parent[ra.max(rb)] = ra.min(rb);
                            }
                        }
                    }
                }
            }
        }
        let mut groups: Vec<Vec<Point>> = Vec::new();
        let mut slot = vec![usize::MAX; pts.len()];
        for (i, p) in pts.iter().enumerate() {
            let r = find(&mut self.parent, i);
            if slot[r] == usize::MAX {
                slot[r] = groups.len();
                groups.push(Vec::new());
            }
            groups[slot[r]].push(*p);
        }
        groups
            .into_iter()
            .map(|points| {
                let n = points.len() as f64;
                let centre = Point::from(points.iter().map(|p| p.coords).sum::<Vec2>() / n);
                let radius = points
                    .iter()
                    .map(|p| (p - centre).norm())
                    .fold(0.0, f64::max);
                Cluster {
                    centre,
                    radius,
                    velocity: Vec2::zeros(),
                    points,
                    age: 0,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(c: Point, r: f64) -> Vec<Point> {
        (0..24)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 24.0;
                c + Vec2::new(a.cos(), a.sin()) * r
            })
            .collect()
    }

    #[test]
    fn a_moving_ring_is_tracked_at_its_speed_and_a_wall_gets_none() {
        let mut t = Tracker::new(TrackerConfig::default());
        let wall: Vec<Point> = (0..80).map(|k| Point::new(k as f64, 50.0)).collect();
        for k in 0..40 {
            let time = k as f64 * 0.05;
            let mut pts = ring(Point::new(10.0 + 3.0 * time, -4.0 * time), 6.0);
            pts.extend(&wall);
            t.update(time, &pts);
        }
        assert_eq!(t.clusters().len(), 2);
        let ring = t.clusters().iter().find(|c| c.radius < 10.0).unwrap();
        let v = t.reported_velocity(ring);
        assert!((v - Vec2::new(3.0, -4.0)).norm() < 1e-6, "{v}");
        let wall = t.clusters().iter().find(|c| c.radius > 30.0).unwrap();
        assert_eq!(t.reported_velocity(wall), Vec2::zeros());
    }
}
