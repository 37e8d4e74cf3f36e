//! A reactive planner's own memory of what its sensor saw: the boundary points in view, kept on
//! a grid of the planner's own cell size with a certainty count per cell (VFH's histogram grid;
//! TangentBug's record of the boundary it follows). It is filled only from
//! `Observation::visible`, never from the true world. With `[memory] model = "logodds"` a
//! cell also keeps a log-odds of occupancy: a sensor update that looks at it and does not
//! report it is a miss, and a cell whose log-odds falls to 0 is forgotten (its count too), as
//! in the FLC's memory map.

use fuzzypilot_sim::math::{Point, Vec2, floor};
use fuzzypilot_sim::{BitGrid, LogOdds, MemoryConfig, MemoryModel, WorldSpec};

/// Cells per bucket side: queries visit the buckets that overlap their disc.
const BUCKET: usize = 8;

/// Sensed points on a grid of `cell_m`, with a saturating count per cell.
#[derive(Debug, Clone)]
pub(crate) struct PointMemory {
    cell_m: f64,
    w: usize,
    h: usize,
    count: Vec<u8>,
    bw: usize,
    bh: usize,
    buckets: Vec<Vec<(u32, Point)>>,
    /// One bit per bucket that holds a cell: a query's disc spans a hundred or more buckets,
    /// most of them empty, and visits only these.
    filled: BitGrid,
    scratch: Vec<u32>,
    /// The log-odds model and each cell's belief (None: counts only, the default).
    belief: Option<(LogOdds, Vec<f32>)>,
}

/// What the sensor looked at in an update: the vehicle's position and heading, the range and
/// the half field of view (radians).
#[derive(Debug, Clone, Copy)]
pub(crate) struct View {
    pub pos: Point,
    pub heading: f64,
    pub r_s: f64,
    pub fov_half: f64,
}

/// The view of an observation whose sensor updated (None otherwise).
pub(crate) fn view(obs: &fuzzypilot_sim::Observation<'_>) -> Option<View> {
    obs.sensed.then(|| View {
        pos: obs.state.pos,
        heading: obs.state.heading,
        r_s: obs.params.r_s,
        fov_half: obs.params.fov_half_deg.to_radians(),
    })
}

impl PointMemory {
    /// An empty memory; it takes the map's size at the first observation.
    pub(crate) fn new(cell_m: f64) -> Self {
        PointMemory {
            cell_m,
            w: 0,
            h: 0,
            count: Vec::new(),
            bw: 0,
            bh: 0,
            buckets: Vec::new(),
            filled: BitGrid::new(0, 0),
            scratch: Vec::new(),
            belief: None,
        }
    }

    /// An empty memory with the model of `[memory]`.
    pub(crate) fn with_model(cell_m: f64, m: &MemoryConfig) -> Self {
        let mut p = PointMemory::new(cell_m);
        if m.model == MemoryModel::LogOdds {
            p.belief = Some((LogOdds::new(m), Vec::new()));
        }
        p
    }

    fn size_to(&mut self, map: &WorldSpec) {
        let w = (map.width_m / self.cell_m).ceil().max(1.0) as usize;
        let h = (map.height_m / self.cell_m).ceil().max(1.0) as usize;
        if (w, h) != (self.w, self.h) {
            self.w = w;
            self.h = h;
            self.count = vec![0; w * h];
            self.bw = w.div_ceil(BUCKET);
            self.bh = h.div_ceil(BUCKET);
            self.buckets = vec![Vec::new(); self.bw * self.bh];
            self.filled = BitGrid::new(self.bw, self.bh);
            if let Some((_, l)) = self.belief.as_mut() {
                *l = vec![0.0; w * h];
            }
        }
    }

    /// Adds `inc` (saturating at `cap`) to every distinct cell holding one of `points`.
    pub(crate) fn observe(&mut self, map: &WorldSpec, points: &[Point], inc: u8, cap: u8) {
        if points.is_empty() {
            return;
        }
        self.size_to(map);
        self.scratch.clear();
        for p in points {
            let (i, j) = (floor(p.x / self.cell_m), floor(p.y / self.cell_m));
            if i >= 0.0 && j >= 0.0 && (i as usize) < self.w && (j as usize) < self.h {
                self.scratch.push((j as usize * self.w + i as usize) as u32);
            }
        }
        self.scratch.sort_unstable();
        self.scratch.dedup();
        for &c in &self.scratch {
            let v = &mut self.count[c as usize];
            if *v == 0 {
                let (i, j) = (c as usize % self.w, c as usize / self.w);
                let q = Point::new(
                    (i as f64 + 0.5) * self.cell_m,
                    (j as f64 + 0.5) * self.cell_m,
                );
                self.buckets[(j / BUCKET) * self.bw + i / BUCKET].push((c, q));
                self.filled.set(i / BUCKET, j / BUCKET);
            }
            *v = v.saturating_add(inc).min(cap.max(1));
        }
    }

    /// [`PointMemory::observe`], then, on a step whose sensor updated (`view`), the log-odds
    /// update: each reported cell a hit, each remembered cell in view that no report fell on a
    /// miss; a cell whose belief falls to 0 is forgotten. Without the log-odds model this is
    /// `observe`.
    pub(crate) fn observe_in(
        &mut self,
        map: &WorldSpec,
        points: &[Point],
        inc: u8,
        cap: u8,
        view: Option<View>,
    ) {
        self.observe(map, points, inc, cap);
        let Some(v) = view else { return };
        // Sized first, so that the beliefs are sized with the counts.
        self.size_to(map);
        let Some((w, mut l)) = self.belief.take() else {
            return;
        };
        // `observe` left the distinct reported cells, sorted, in `scratch` (it leaves it
        // untouched when nothing was reported).
        if points.is_empty() {
            self.scratch.clear();
        }
        let hits = std::mem::take(&mut self.scratch);
        for &c in &hits {
            l[c as usize] = w.hit(f64::from(l[c as usize])) as f32;
        }
        let (dir, cos_fov) = (
            Vec2::new(v.heading.cos(), v.heading.sin()),
            v.fov_half.cos(),
        );
        let mut in_view = Vec::new();
        self.for_each_within(v.pos, v.r_s, |q, _| {
            let d = q - v.pos;
            let n = d.norm();
            if n > 0.0 && d.dot(&dir) < cos_fov * n {
                return;
            }
            let (i, j) = ((q.x / self.cell_m) as usize, (q.y / self.cell_m) as usize);
            in_view.push((j * self.w + i) as u32);
        });
        for c in in_view {
            if hits.binary_search(&c).is_ok() {
                continue;
            }
            let b = w.miss(f64::from(l[c as usize]));
            l[c as usize] = b as f32;
            if b <= 0.0 {
                self.forget(c);
                l[c as usize] = 0.0;
            }
        }
        self.scratch = hits;
        self.belief = Some((w, l));
    }

    fn forget(&mut self, c: u32) {
        self.count[c as usize] = 0;
        let (i, j) = (c as usize % self.w, c as usize / self.w);
        let bucket = &mut self.buckets[(j / BUCKET) * self.bw + i / BUCKET];
        bucket.retain(|&(k, _)| k != c);
        if bucket.is_empty() {
            self.filled.unset(i / BUCKET, j / BUCKET);
        }
    }

    /// Calls `f(centre, count)` for every remembered cell whose centre is within `r` of `p`, in
    /// bucket order (deterministic).
    pub(crate) fn for_each_within(&self, p: Point, r: f64, mut f: impl FnMut(Point, u8)) {
        if self.buckets.is_empty() {
            return;
        }
        let bs = BUCKET as f64 * self.cell_m;
        let clamp = |v: f64, n: usize| (floor(v).max(0.0) as usize).min(n - 1);
        let (bi0, bi1) = (
            clamp((p.x - r) / bs, self.bw),
            clamp((p.x + r) / bs, self.bw),
        );
        let (bj0, bj1) = (
            clamp((p.y - r) / bs, self.bh),
            clamp((p.y + r) / bs, self.bh),
        );
        let r2 = r * r;
        // The filled buckets in the order of a double loop over rows, then columns.
        self.filled.for_each_set((bi0, bi1, bj0, bj1), |bi, bj| {
            // Each cell with its centre: a query divided every cell back into coordinates
            // (two integer divisions a cell, most of VFH+'s time).
            for &(c, q) in &self.buckets[bj * self.bw + bi] {
                if (q - p).norm_squared() <= r2 {
                    f(q, self.count[c as usize]);
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fuzzypilot_sim::Scenario;

    #[test]
    fn counts_saturate_and_queries_see_only_the_disc() {
        let s = Scenario::from_json(
            r#"{"world": {"width_m": 100, "height_m": 100}, "obstacles": [],
                "start": {"x": 1, "y": 1}, "targets": [{"x": 90, "y": 90}]}"#,
        )
        .unwrap();
        let world = s.world;
        let mut m = PointMemory::new(2.0);
        // Two points in one 2 m cell count once per observation.
        let pts = [
            Point::new(10.2, 10.2),
            Point::new(11.5, 10.9),
            Point::new(60.0, 60.0),
        ];
        for _ in 0..5 {
            m.observe(&world, &pts, 1, 3);
        }
        let mut seen = Vec::new();
        m.for_each_within(Point::new(11.0, 11.0), 5.0, |q, c| seen.push((q, c)));
        assert_eq!(seen, vec![(Point::new(11.0, 11.0), 3)]);
        let mut n = 0;
        m.for_each_within(Point::new(50.0, 50.0), 20.0, |_, _| n += 1);
        assert_eq!(n, 1);
        // Points off the map are dropped.
        m.observe(
            &world,
            &[Point::new(-1.0, 5.0), Point::new(5.0, 100.5)],
            1,
            3,
        );
        let mut all = 0;
        m.for_each_within(Point::new(50.0, 50.0), 200.0, |_, _| all += 1);
        assert_eq!(all, 2);
    }

    #[test]
    fn with_log_odds_a_phantom_is_forgotten_after_three_updates_that_miss_it() {
        let s = Scenario::from_json(
            r#"{"world": {"width_m": 100, "height_m": 100}, "obstacles": [],
                "start": {"x": 1, "y": 1}, "targets": [{"x": 90, "y": 90}]}"#,
        )
        .unwrap();
        let cfg = MemoryConfig {
            model: MemoryModel::LogOdds,
            ..MemoryConfig::default()
        };
        let mut m = PointMemory::with_model(2.0, &cfg);
        let view = Some(View {
            pos: Point::new(50.0, 50.0),
            heading: 0.0,
            r_s: 30.0,
            fov_half: std::f64::consts::FRAC_PI_2,
        });
        // In buckets of their own (16 m squares), so that forgetting empties one.
        let (wall, phantom) = (Point::new(70.5, 50.5), Point::new(70.5, 66.5));
        m.observe_in(&s.world, &[wall, phantom], 1, 3, view);
        let remembered = |m: &PointMemory| {
            let mut n = 0;
            m.for_each_within(Point::new(50.0, 50.0), 40.0, |_, _| n += 1);
            n
        };
        assert_eq!(remembered(&m), 2);
        for k in 1..=3 {
            // A step without a sensor update misses nothing.
            m.observe_in(&s.world, &[wall], 1, 3, None);
            m.observe_in(&s.world, &[wall], 1, 3, view);
            assert_eq!(
                remembered(&m),
                if k < 3 { 2 } else { 1 },
                "after {k} misses"
            );
        }
        // Reported again, it is remembered again in its emptied bucket.
        m.observe_in(&s.world, &[wall, phantom], 1, 3, view);
        assert_eq!(remembered(&m), 2);
        // The paper's counts keep it.
        let mut p = PointMemory::with_model(2.0, &MemoryConfig::default());
        p.observe_in(&s.world, &[wall, phantom], 1, 3, view);
        for _ in 0..5 {
            p.observe_in(&s.world, &[wall], 1, 3, view);
        }
        assert_eq!(remembered(&p), 2);
    }
}
