//! Obstacle velocities estimated from what the sensor reports, never from the truth: the cells
//! in view at each sensor update are joined into clusters (cells within `link_m` of each
//! other), each small cluster is matched to the nearest track of the update before, and a
//! track's velocity follows its centroid's displacement over at least `baseline_s`, smoothed.
//!
//! The sensor sees every outline cell in range and in view (no occlusion), so a shape wholly
//! in view has the centroid of its outline. A cluster that touches the edge of the view (its
//! range or its field of view) is cut by it and its centroid slides as the view moves: it
//! gives no measurement, and its track starts its baseline again. A cluster wider than
//! `max_radius_m` is a wall seen in part, given no velocity.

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
    /// Velocity measurements made (a track reports a velocity after one).
    pub measured: u32,
    /// Where the current baseline started: (time, centroid).
    anchor: Option<(f64, Point)>,
}

/// What the sensor saw from: position, heading, range and half field of view (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The vehicle's position.
    pub pos: Point,
    /// Its heading (rad).
    pub heading: f64,
    /// The sensor's range (m).
    pub r_s: f64,
    /// The sensor's half field of view (rad).
    pub fov_half: f64,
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
    /// Weight of a new measurement in the velocity estimate.
    pub smoothing: f64,
    /// Least time a measurement spans (s): cells move in whole cells, so a longer baseline
    /// averages the steps of the outline.
    pub baseline_s: f64,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        TrackerConfig {
            link_m: 2.5,
            max_radius_m: 30.0,
            gate_mps: 20.0,
            smoothing: 0.5,
            baseline_s: 0.5,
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

    /// One sensor update at time `t` with the cells in view seen from `view`.
    pub fn update(&mut self, t: f64, visible: &[Point], view: View) {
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
            let cut = self.cut(n, &view);
            let Some((k, _)) = best else {
                n.anchor = (!cut).then_some((t, n.centre));
                continue;
            };
            taken[k] = true;
            let o = &self.clusters[k];
            n.age = o.age + 1;
            n.velocity = o.velocity;
            n.measured = o.measured;
            n.anchor = match (cut, o.anchor) {
                (true, _) => None,
                (false, None) => Some((t, n.centre)),
                (false, Some((ta, ca))) if t - ta >= c.baseline_s => {
                    let m = (n.centre - ca) / (t - ta);
                    n.velocity = match o.measured {
                        0 => m,
                        _ => o.velocity * (1.0 - c.smoothing) + m * c.smoothing,
                    };
                    n.measured += 1;
                    Some((t, n.centre))
                }
                (false, a) => a,
            };
        }
        self.clusters = next;
        self.last_t = Some(t);
    }

    /// Does cluster `n` touch the edge of the view (within `link_m` of the range or of the
    /// field of view's sides)?
    fn cut(&self, n: &Cluster, v: &View) -> bool {
        let link = self.cfg.link_m;
        n.points.iter().any(|p| {
            let d = (p - v.pos).norm();
            if d >= v.r_s - link {
                return true;
            }
            let bearing =
                fuzzypilot_sim::math::wrap_angle((p.y - v.pos.y).atan2(p.x - v.pos.x) - v.heading);
            // The distance from the side of the view, along the arc.
            d > 0.0 && (v.fov_half - bearing.abs()) * d <= link
        })
    }

    /// The velocity a cluster reports to a planner: none for walls and unmeasured tracks.
    pub fn reported_velocity(&self, c: &Cluster) -> Vec2 {
        if c.radius > self.cfg.max_radius_m || c.measured == 0 {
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
                    measured: 0,
                    anchor: None,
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
        let view = View {
            pos: Point::new(40.0, -200.0),
            heading: std::f64::consts::FRAC_PI_2,
            r_s: 1000.0,
            fov_half: std::f64::consts::FRAC_PI_2,
        };
        for k in 0..40 {
            let time = k as f64 * 0.05;
            let mut pts = ring(Point::new(10.0 + 3.0 * time, -4.0 * time), 6.0);
            pts.extend(&wall);
            t.update(time, &pts, view);
        }
        assert_eq!(t.clusters().len(), 2);
        let ring = t.clusters().iter().find(|c| c.radius < 10.0).unwrap();
        let v = t.reported_velocity(ring);
        assert!((v - Vec2::new(3.0, -4.0)).norm() < 1e-6, "{v}");
        let wall = t.clusters().iter().find(|c| c.radius > 30.0).unwrap();
        assert_eq!(t.reported_velocity(wall), Vec2::zeros());
    }
}
