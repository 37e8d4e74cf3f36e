//! A reactive planner's own memory of what its sensor saw: the boundary points in view, kept on
//! a grid of the planner's own cell size with a certainty count per cell (VFH's histogram grid;
//! TangentBug's record of the boundary it follows). It is filled only from
//! `Observation::visible`, never from the true world.

use fuzzypilot_sim::WorldSpec;
use fuzzypilot_sim::math::Point;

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
    buckets: Vec<Vec<u32>>,
    scratch: Vec<u32>,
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
            scratch: Vec::new(),
        }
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
            let (i, j) = ((p.x / self.cell_m).floor(), (p.y / self.cell_m).floor());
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
                self.buckets[(j / BUCKET) * self.bw + i / BUCKET].push(c);
            }
            *v = v.saturating_add(inc).min(cap.max(1));
        }
    }

    /// Calls `f(centre, count)` for every remembered cell whose centre is within `r` of `p`, in
    /// bucket order (deterministic).
    pub(crate) fn for_each_within(&self, p: Point, r: f64, mut f: impl FnMut(Point, u8)) {
        if self.buckets.is_empty() {
            return;
        }
        let bs = BUCKET as f64 * self.cell_m;
        let clamp = |v: f64, n: usize| (v.floor().max(0.0) as usize).min(n - 1);
        let (bi0, bi1) = (
            clamp((p.x - r) / bs, self.bw),
            clamp((p.x + r) / bs, self.bw),
        );
        let (bj0, bj1) = (
            clamp((p.y - r) / bs, self.bh),
            clamp((p.y + r) / bs, self.bh),
        );
        let r2 = r * r;
        for bj in bj0..=bj1 {
            for bi in bi0..=bi1 {
                for &c in &self.buckets[bj * self.bw + bi] {
                    let (i, j) = (c as usize % self.w, c as usize / self.w);
                    let q = Point::new(
                        (i as f64 + 0.5) * self.cell_m,
                        (j as f64 + 0.5) * self.cell_m,
                    );
                    if (q - p).norm_squared() <= r2 {
                        f(q, self.count[c as usize]);
                    }
                }
            }
        }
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
}
